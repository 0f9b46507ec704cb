//! The verdict on one target: where it passed, whether we crossed ahead of it, what we did from
//! the onset to the closest approach, and which rules that breaks.

use nalgebra::{Vector2, Vector4};

use super::{
    CheckerParams, Motion, RuleFailure, STARTING_UP_FRACTION, Side, Timeline, Track, UNDER_WAY_FRACTION, Verdict,
    own_at, position, velocity,
};
use crate::encounter::{Encounter, bearing_deg, relative_deg, signed_deg, unit};

/// The time-aligned closest approach to `target` over the run: `(metres, sample)`.
fn closest(dense: &[(f64, Vector4<f64>)], target: &Motion) -> (f64, usize) {
    let track = target.track();
    let at = |t: f64| track.at(t);
    let (mut cpa_m, mut k_cpa) = (f64::INFINITY, 0);
    for (k, (t, x)) in dense.iter().enumerate() {
        let d = (position(x) - at(*t)).norm();
        if d < cpa_m {
            (cpa_m, k_cpa) = (d, k);
        }
    }
    (cpa_m, k_cpa)
}

/// The range until which the stand-on vessel holds on for `target` ([`CheckerParams::hold_range_m`]),
/// from the own velocity at the onset.
fn hold_range(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    tl: &Timeline,
    cpa_m: f64,
    reference: (f64, f64),
    params: &CheckerParams,
) -> f64 {
    let own = dense.get(tl.on).map_or(Vector2::zeros(), |d| own_at(&d.1, reference).velocity);
    // the target's velocity at the onset
    let tg = target.at(dense.get(tl.on).map_or(0.0, |d| d.0));
    let relative = unit(tg.course_deg) * tg.speed_mps - own;
    params.hold_range_m(tl.safe_radius_m, tl.onset_range_m, cpa_m, own.norm(), relative.norm())
}

/// The first sample from the onset at which the range is down to the hold range: the end of a
/// stand-on vessel's hold.
pub(super) fn hold_end(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    tl: &Timeline,
    reference: (f64, f64),
    params: &CheckerParams,
) -> usize {
    let track = target.track();
    let at = |t: f64| track.at(t);
    let needed = hold_range(dense, target, tl, closest(dense, target).0, reference, params);
    (tl.on..dense.len()).find(|&k| (position(&dense[k].1) - at(dense[k].0)).norm() <= needed).unwrap_or(dense.len())
}

fn course_of(v: Vector2<f64>) -> f64 {
    bearing_deg(Vector2::zeros(), v)
}

/// The closest approach and the side the target passed on there.
struct Pass {
    cpa_m: f64,
    k_cpa: usize,
    tcpa_s: f64,
    side: Side,
}

fn pass(dense: &[(f64, Vector4<f64>)], target: &Motion, course0: f64) -> Pass {
    let track = target.track();
    let at = |t: f64| track.at(t);
    let start = dense.first().map_or(Vector4::zeros(), |d| d.1);
    let (cpa_m, k_cpa) = closest(dense, target);
    let (tcpa_s, x_cpa) = dense.get(k_cpa).map_or((0.0, start), |d| (d.0, d.1));
    let own_course_cpa = if velocity(&x_cpa).norm() > 1e-6 { course_of(velocity(&x_cpa)) } else { course0 };
    let rel = relative_deg(bearing_deg(position(&x_cpa), at(tcpa_s)), own_course_cpa);
    let side = if rel > 0.0 && rel < 180.0 { Side::Starboard } else { Side::Port };
    Pass { cpa_m, k_cpa, tcpa_s, side }
}

/// Our lateral offset from the target's track at time `t` (positive: to its left of its course
/// then).
fn lateral(track: &Track<'_>, t: f64, x: &Vector4<f64>) -> f64 {
    let tg = track.target_at(t);
    let u = unit(tg.course_deg);
    let d = position(x) - tg.position;
    u.x * d.y - u.y * d.x
}

/// Whether we crossed the target's track ahead of it while the encounter lasted: the sign of our
/// lateral offset from its track changes where we are ahead of its beam.
fn crossed_ahead(dense: &[(f64, Vector4<f64>)], target: &Motion, tl: &Timeline) -> bool {
    if tl.encounter == Encounter::NoRisk || target.at_rest() || dense.is_empty() {
        return false;
    }
    let track = target.track();
    let mut crossed = false;
    for w in dense[tl.on..=tl.end].windows(2) {
        let (l0, l1) = (lateral(&track, w[0].0, &w[0].1), lateral(&track, w[1].0, &w[1].1));
        if l0 == 0.0 || l0.signum() != l1.signum() {
            let tg = track.target_at(w[1].0);
            let along = (position(&w[1].1) - tg.position).dot(&unit(tg.course_deg));
            crossed |= along > 0.0;
        }
    }
    crossed
}

/// What the own ship did from the onset to the CPA (or to the encounter's end when the CPA came
/// first): the largest alterations to starboard and to port (a heading to port while to starboard
/// of the route is a return to it, not counted), to port for a target on our port side, the
/// largest speed change and the range where the action began; and, while a stand-on vessel holds,
/// its largest course and speed changes.
struct Manoeuvre {
    starboard_deg: f64,
    port_deg: f64,
    port_near_deg: f64,
    speed_change: f64,
    action_range_m: Option<f64>,
    hold_course_deg: f64,
    hold_speed: f64,
    hold_range_m: f64,
}

impl Manoeuvre {
    /// The larger alteration, signed (positive: to starboard).
    fn course_change_deg(&self) -> f64 {
        if self.starboard_deg >= self.port_deg { self.starboard_deg } else { -self.port_deg }
    }
}

/// Where a manoeuvre is measured and what it is measured against.
struct Frame {
    /// Samples `from ..= to`.
    from: usize,
    to: usize,
    /// The first sample under way (speed changes count from there).
    under_way_from: usize,
    /// The start and the unit normal to starboard of the route.
    start: Vector2<f64>,
    starboard_normal: Vector2<f64>,
    /// The course and speed at the onset (what a stand-on vessel holds).
    course_on: f64,
    speed_on: f64,
    /// Our side of the target's track at the onset.
    lateral_on: f64,
}

fn frame(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    tl: &Timeline,
    k_cpa: usize,
    (course0, speed0): (f64, f64),
) -> Frame {
    let (from, to) = if tl.encounter == Encounter::NoRisk || dense.is_empty() {
        (0, k_cpa)
    } else if k_cpa >= tl.on {
        (tl.on, k_cpa)
    } else {
        (tl.on, tl.end)
    };
    let under_way_from = if speed0 <= 0.0 {
        0
    } else {
        dense.iter().position(|d| velocity(&d.1).norm() >= UNDER_WAY_FRACTION * speed0).unwrap_or(dense.len())
    };
    let (start, route) = match (dense.first(), dense.last()) {
        (Some(a), Some(b)) => (position(&a.1), position(&b.1) - position(&a.1)),
        _ => (Vector2::zeros(), Vector2::zeros()),
    };
    let starboard_normal =
        if route.norm() > 0.0 { Vector2::new(route.y, -route.x) / route.norm() } else { Vector2::zeros() };
    let own_on = dense.get(from).map(|d| own_at(&d.1, (course0, speed0)));
    let (course_on, speed_on) = own_on.map_or((course0, speed0), |o| {
        let s = o.velocity.norm();
        (o.course_deg(), if s >= UNDER_WAY_FRACTION * speed0 { s } else { speed0 })
    });
    let lateral_on = dense.get(from).map_or(0.0, |d| lateral(&target.track(), d.0, &d.1));
    Frame { from, to, under_way_from, start, starboard_normal, course_on, speed_on, lateral_on }
}

#[allow(clippy::too_many_arguments)]
fn manoeuvre(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    tl: &Timeline,
    giving_way: &[&Timeline],
    hold_end: Option<usize>,
    reference: (f64, f64),
    params: &CheckerParams,
    pass: &Pass,
) -> Manoeuvre {
    let (course0, speed0) = reference;
    let track = target.track();
    let at = |t: f64| track.at(t);
    let f = frame(dense, target, tl, pass.k_cpa, reference);
    let mut m = Manoeuvre {
        starboard_deg: 0.0,
        port_deg: 0.0,
        port_near_deg: 0.0,
        speed_change: 0.0,
        action_range_m: None,
        hold_course_deg: 0.0,
        hold_speed: 0.0,
        hold_range_m: hold_range(dense, target, tl, pass.cpa_m, reference, params),
    };
    // the hold is excused in a run where we give way to another target before it ends (our course
    // is then that manoeuvre's and the return from it), and ends where we may act for another
    // target we stand on for
    let hold_end = hold_end.unwrap_or(dense.len());
    let excused = giving_way.iter().any(|o| o.on < hold_end);
    for (k, (t, x)) in dense.iter().enumerate().take(f.to + 1).skip(f.from) {
        let v = velocity(x).norm();
        if v < STARTING_UP_FRACTION * speed0 || v < 1e-3 {
            continue;
        }
        let course = course_of(velocity(x));
        let dc = signed_deg(course, course0);
        let under_way = k >= f.under_way_from && speed0 > 0.0;
        let ds = if under_way { (v - speed0).abs() / speed0 } else { 0.0 };
        m.starboard_deg = m.starboard_deg.max(dc);
        let returning = (position(x) - f.start).dot(&f.starboard_normal) > 0.25 * tl.safe_radius_m;
        if !returning {
            m.port_deg = m.port_deg.max(-dc);
            // on our port side as seen from the course held at the onset, and not while giving
            // way to another target (that turn is that encounter's)
            let bearing = relative_deg(bearing_deg(position(x), at(*t)), f.course_on);
            // once we are across its track (it passes astern of us), its turn to starboard (the
            // give-way action 17(c) protects) opens away from us: the turn is navigation
            if bearing > 180.0
                && !giving_way.iter().any(|o| o.on <= k && k <= o.end)
                && lateral(&track, *t, x).signum() == f.lateral_on.signum()
            {
                m.port_near_deg = m.port_near_deg.max(-dc);
            }
        }
        m.speed_change = m.speed_change.max(ds);
        if m.action_range_m.is_none()
            && (dc.abs() >= params.action_onset_deg || ds >= 0.5 * params.min_speed_change_frac)
        {
            m.action_range_m = Some((position(x) - at(*t)).norm());
        }
        if k < hold_end && !excused {
            m.hold_course_deg = m.hold_course_deg.max(signed_deg(course, f.course_on).abs());
            if under_way {
                m.hold_speed = m.hold_speed.max((v - f.speed_on).abs() / f.speed_on);
            }
        }
    }
    m
}

/// Every check of the encounter, passed or not, with what its failure would be.
fn checks(
    tl: &Timeline,
    pass: &Pass,
    crossed_ahead: bool,
    m: &Manoeuvre,
    params: &CheckerParams,
) -> Vec<(bool, RuleFailure)> {
    let r = tl.safe_radius_m;
    let mut checks = vec![(pass.cpa_m >= r, RuleFailure::InsideSafeRadius { cpa_m: pass.cpa_m, safe_radius_m: r })];
    let hold = (
        m.hold_course_deg <= params.hold_course_deg && m.hold_speed <= params.hold_speed_frac,
        RuleFailure::HoldNotKept {
            course_deg: m.hold_course_deg,
            allowed_course_deg: params.hold_course_deg,
            speed_frac: m.hold_speed,
            allowed_speed_frac: params.hold_speed_frac,
            hold_range_m: m.hold_range_m,
        },
    );
    match tl.encounter {
        Encounter::HeadOn => {
            checks.push((pass.side == Side::Port, RuleFailure::HeadOnPassedStarboard));
            checks.push((m.starboard_deg >= m.port_deg, RuleFailure::HeadOnAlteredToPort { port_deg: m.port_deg }));
        }
        Encounter::CrossingGiveWay => checks.push((!crossed_ahead, RuleFailure::CrossedAhead)),
        Encounter::CrossingStandOn => {
            checks.push(hold);
            checks.push((
                m.port_near_deg < params.port_turn_deg,
                RuleFailure::PortTurnForPortTarget { port_deg: m.port_near_deg },
            ));
        }
        Encounter::BeingOvertaken => checks.push(hold),
        Encounter::Overtaking | Encounter::NoRisk => {}
    }
    // a CPA at the onset: the range only opened, there was nothing to give way to
    if tl.encounter.gives_way() && pass.k_cpa > tl.on {
        let apparent = m.starboard_deg.max(m.port_deg) >= params.min_course_change_deg
            || m.speed_change >= params.min_speed_change_frac;
        checks.push((
            apparent,
            RuleFailure::ActionNotApparent {
                course_change_deg: m.course_change_deg(),
                needed_deg: params.min_course_change_deg,
                speed_change_frac: m.speed_change,
            },
        ));
        // the give-way vessel's early range (never beyond the first fifth of the closing from the
        // onset: an encounter that begins close is acted on as early as it can be at its onset)
        let needed_m = params.early_range_m(r, tl.onset_range_m, pass.cpa_m);
        checks.push(match m.action_range_m {
            Some(range_m) => (range_m >= needed_m, RuleFailure::ActionLate { range_m, needed_m }),
            None => (false, RuleFailure::NoAction),
        });
    }
    checks
}

/// The verdict on one target ([`check`](super::check)).
pub(super) fn judge(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    tl: &Timeline,
    giving_way: &[&Timeline],
    hold_end: Option<usize>,
    reference: (f64, f64),
    params: &CheckerParams,
) -> Verdict {
    let risk = tl.encounter != Encounter::NoRisk;
    let pass = pass(dense, target, reference.0);
    let crossed_ahead = crossed_ahead(dense, target, tl);
    let m = manoeuvre(dense, target, tl, giving_way, hold_end, reference, params, &pass);
    let checks = checks(tl, &pass, crossed_ahead, &m, params);
    let passed = checks.iter().filter(|c| c.0).count();
    let failures: Vec<RuleFailure> = checks.iter().filter(|c| !c.0).map(|c| c.1).collect();
    Verdict {
        encounter: tl.encounter,
        onset_s: risk.then(|| dense[tl.on].0),
        onset_range_m: risk.then_some(tl.onset_range_m),
        safe_radius_m: tl.safe_radius_m,
        cpa_m: pass.cpa_m,
        tcpa_s: pass.tcpa_s,
        pass_side: pass.side,
        crossed_ahead,
        course_change_deg: m.course_change_deg(),
        speed_change_frac: m.speed_change,
        action_range_m: m.action_range_m,
        compliant: failures.is_empty(),
        score: passed as f64 / checks.len() as f64,
        failures,
    }
}
