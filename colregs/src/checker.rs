//! A COLREG compliance checker that knows nothing of the planner: it reads a dense own trajectory
//! `(t, [x, y, vx, vy])` and the targets' constant-velocity tracks, and judges each encounter over
//! the whole run the way a navigator reviewing the track would.
//!
//! **When.** The checker follows each target along the run with an
//! [`EncounterTracker`]: the encounter is classified when the risk first arises (the classifier's
//! time and distance windows, [`crate::encounter`]) from the own velocity then, and lasts until the
//! target is past. A target that never becomes a risk is `no_risk` and is only held to the safe
//! distance.
//!
//! **What is measured.** Per target: the closest point of approach and its time (time-aligned: own
//! position at `t` against the target's at `t`), the side on which the target passes (its bearing
//! from our course at the CPA: starboard in `(0, 180)`), whether we crossed its track ahead of it
//! during the encounter, our manoeuvre from the onset to the CPA (the largest course change from the
//! reference course, the largest speed change, and the range at which it began), and the onset.
//!
//! **The verdict**, rule by rule (each check a fraction of the encounter's score; compliant when all
//! pass), every threshold a field of [`CheckerParams`]:
//! - every target (rule 8(d), "pass at a safe distance"): the separation never falls below its safe
//!   radius `R`;
//! - head-on (rule 14): the target passes on our port side, and we do not alter to port;
//! - crossing, giving way (rule 15): we do not cross its track ahead of it, at any range, while the
//!   encounter lasts;
//! - giving way (head-on, crossing, overtaking; rules 8(b), 16), unless the CPA is at the onset (the
//!   range only opened): the action is *apparent* — a course change of at least
//!   `min_course_change_deg` (default 30°, the alteration Cockcroft and Lameijer's *Guide to the
//!   Collision Avoidance Rules* calls readily apparent) or a speed change of at least
//!   `min_speed_change_frac` (default 0.5) — and *early*: begun (course off the reference by
//!   `action_onset_deg`, default 5°, or speed off by half the apparent change) while the range is at
//!   least [`CheckerParams::early_range_m`]: `early_range_factor · R` (default 3 R) or
//!   `early_onset_fraction` (default ½) of the range at the onset, whichever is longer — the action
//!   comes before the range has halved since the risk arose — but never more than the range after
//!   the first fifth of the closing from the onset to the CPA (an encounter that starts close:
//!   acting at once is then as early as it can be; the stand-on vessel's longer hold range, which
//!   may exceed the range at the onset, is not asked of the give-way vessel). A ship already off
//!   its reference course at the onset has begun at the onset;
//! - standing on (crossing from port, being overtaken; rule 17(a)(i)): course and speed are kept —
//!   within `hold_course_deg` (default 10°) of the course at the onset and `hold_speed_frac`
//!   (default 0.2) of the speed — from the onset until the range is down to the give-way vessel's
//!   early range (by then it is "apparent that the vessel required to keep out of the way is not
//!   taking appropriate action", 17(a)(ii), and the stand-on vessel may and then must act, 17(b)),
//!   or, if longer, to the range from which our own action alone can only just keep R
//!   ([`CheckerParams::hold_range_m`]: `escape_factor · R · v_rel / v_own`, default factor 2 — a
//!   2 m/s boat meeting a 10 m/s ship cannot wait for 3 R);
//!   excused in a run where we give way to another target before the hold ends (our course is then
//!   that manoeuvre's and the return from it; rule 17 does not lift our duty to that target) —
//!   also a target our early action kept from ever becoming a risk, that would have been one we give
//!   way to had we held the reference course and speed — and
//!   over where the hold for another target we stand on for ends (we may act for that one);
//! - crossing, standing on (rule 17(c)): no alteration to port (`port_turn_deg`, default 10°) while
//!   the target bears on our port side (of the course held at the onset) and we have not crossed
//!   its track (once it passes astern of us, its give-way turn to starboard, which 17(c) protects,
//!   opens away from us), the whole encounter, except while we give way to another target (that
//!   turn is that encounter's).
//!
//! A heading to port of the reference while more than R/4 to starboard of the route (the line from
//! the first to the last point) is a return to the route after a starboard alteration, and is not
//! counted as an alteration to port.
//!
//! The reference course is the initial velocity's, or, for a start from rest, the bearing from the
//! first to the last point of the trajectory (the route); its speed the initial speed or the route's
//! mean speed. While slower than a fifth of it (starting up) the ship is taken to be on the route at
//! that speed.

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target};

use crate::encounter::{
    ClassifierParams, Encounter, EncounterTracker, OwnShip, Tracked, bearing_deg, relative_deg, signed_deg, unit,
};

/// The side of the own ship a target passes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// On our port side (port to port for a head-on).
    Port,
    /// On our starboard side.
    Starboard,
}

impl Side {
    /// `port` or `starboard`.
    pub fn name(&self) -> &'static str {
        match self {
            Side::Port => "port",
            Side::Starboard => "starboard",
        }
    }
}

/// The checker's thresholds (defaults and sources in the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckerParams {
    /// Classification thresholds (risk windows, sectors).
    pub classifier: ClassifierParams,
    /// A course change of at least this is apparent, degrees.
    pub min_course_change_deg: f64,
    /// A speed change of at least this fraction of the reference speed is apparent.
    pub min_speed_change_frac: f64,
    /// A course change beyond this marks the start of the manoeuvre, degrees.
    pub action_onset_deg: f64,
    /// The manoeuvre must begin at a range of at least this many safe radii, or
    /// `early_onset_fraction` of the range at the onset, whichever is longer.
    pub early_range_factor: f64,
    /// See `early_range_factor`.
    pub early_onset_fraction: f64,
    /// A stand-on vessel keeps its course within this many degrees of its course at the onset.
    pub hold_course_deg: f64,
    /// A stand-on vessel keeps its speed within this fraction of its speed at the onset.
    pub hold_speed_frac: f64,
    /// A stand-on vessel has altered to port when its course is this far to port of the reference
    /// while the target bears on its port side, degrees.
    pub port_turn_deg: f64,
    /// A stand-on vessel's hold also ends where its own action alone can only just keep the safe
    /// radius: at `escape_factor · R · v_rel / v_own` (turning away at its own speed `v_own` moves
    /// the CPA by about `range · v_own / v_rel`; the factor allows for the turn), so a slow vessel
    /// meeting a fast one acts in time (rules 17(a)(ii) and 17(b)).
    pub escape_factor: f64,
}

impl Default for CheckerParams {
    fn default() -> Self {
        CheckerParams {
            classifier: ClassifierParams::default(),
            min_course_change_deg: 30.0,
            min_speed_change_frac: 0.5,
            action_onset_deg: 5.0,
            early_range_factor: 3.0,
            early_onset_fraction: 0.5,
            hold_course_deg: 10.0,
            hold_speed_frac: 0.2,
            port_turn_deg: 10.0,
            escape_factor: 2.0,
        }
    }
}

impl CheckerParams {
    /// The range by which a give-way vessel has begun to act (module docs), for a target of safe
    /// radius `r` whose encounter arose at `onset_range_m` and whose CPA is `cpa_m` (the stand-on vessel holds on at least this long:
    /// [`hold_range_m`](CheckerParams::hold_range_m)).
    ///
    /// ```
    /// let p = colregs::checker::CheckerParams::default();
    /// assert_eq!(p.early_range_m(20.0, 4000.0, 30.0), 2000.0); // half the range at the onset
    /// assert_eq!(p.early_range_m(20.0, 150.0, 20.0), 75.0);    // half again
    /// assert_eq!(p.early_range_m(20.0, 100.0, 20.0), 60.0);    // 3 R
    /// assert_eq!(p.early_range_m(20.0, 60.0, 20.0), 52.0);     // started close: the first fifth
    /// ```
    pub fn early_range_m(&self, r: f64, onset_range_m: f64, cpa_m: f64) -> f64 {
        let wanted = (self.early_range_factor * r).max(self.early_onset_fraction * onset_range_m);
        wanted.min(onset_range_m - 0.2 * (onset_range_m - cpa_m).max(0.0))
    }

    /// The range until which a stand-on vessel holds course and speed: the give-way vessel's
    /// [`early_range_m`](CheckerParams::early_range_m), or the range from which the stand-on vessel's
    /// own action alone can only just keep `r` ([`escape_factor`](CheckerParams::escape_factor),
    /// own speed `own_speed_mps`, relative speed `relative_speed_mps`), whichever is longer, at
    /// most the range at the onset (the hold is then over at once).
    ///
    /// ```
    /// let p = colregs::checker::CheckerParams::default();
    /// // a 3 m/s ship and a slow target: the give-way vessel's early range (3 R)
    /// assert_eq!(p.hold_range_m(20.0, 100.0, 20.0, 3.0, 4.0), 60.0);
    /// // a 2 m/s ship and a 10 m/s target: 2 · 20 · 10 / 2 = 200 m, the whole encounter from 150 m
    /// assert_eq!(p.hold_range_m(20.0, 1000.0, 20.0, 2.0, 10.0), 500.0);
    /// assert_eq!(p.hold_range_m(20.0, 150.0, 20.0, 2.0, 10.0), 150.0);
    /// ```
    pub fn hold_range_m(
        &self,
        r: f64,
        onset_range_m: f64,
        cpa_m: f64,
        own_speed_mps: f64,
        relative_speed_mps: f64,
    ) -> f64 {
        let early = self.early_range_m(r, onset_range_m, cpa_m);
        let escape = if own_speed_mps > 0.0 {
            self.escape_factor * r * relative_speed_mps / own_speed_mps
        } else {
            onset_range_m
        };
        early.max(escape).min(onset_range_m)
    }
}

/// The checker's verdict on one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The situation when the risk first arose (`no_risk`: it never did).
    pub encounter: Encounter,
    /// When the risk arose, seconds from the start of the trajectory.
    pub onset_s: Option<f64>,
    /// The range then, metres.
    pub onset_range_m: Option<f64>,
    /// The target's safe radius, metres.
    pub safe_radius_m: f64,
    /// Time-aligned closest approach, metres.
    pub cpa_m: f64,
    /// Its time, seconds from the start of the trajectory.
    pub tcpa_s: f64,
    /// The side the target passes on, at the CPA.
    pub pass_side: Side,
    /// Whether we crossed the target's track ahead of it during the encounter.
    pub crossed_ahead: bool,
    /// Largest course change from the reference from the onset to the CPA, degrees (positive: to
    /// starboard).
    pub course_change_deg: f64,
    /// Largest speed change from the onset to the CPA, as a fraction of the reference speed.
    pub speed_change_frac: f64,
    /// Range to the target when the manoeuvre began (`None`: no manoeuvre), metres.
    pub action_range_m: Option<f64>,
    /// Every check passed.
    pub compliant: bool,
    /// The fraction of this encounter's checks passed.
    pub score: f64,
    /// The checks that failed, in words.
    pub failures: Vec<String>,
}

/// The verdicts on every target and the total score (the mean of the encounters' scores).
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// One per target, in order.
    pub verdicts: Vec<Verdict>,
    /// Mean score, 1 without targets.
    pub score: f64,
    /// Every verdict compliant.
    pub compliant: bool,
}

fn position(x: &Vector4<f64>) -> Vector2<f64> {
    Vector2::new(x[0], x[1])
}

fn velocity(x: &Vector4<f64>) -> Vector2<f64> {
    Vector2::new(x[2], x[3])
}

/// Checks a dense trajectory against constant-velocity targets (module docs for the rules).
///
/// ```
/// use colregs::checker::{check, CheckerParams};
/// use colregs::encounter::Encounter;
/// use nalgebra::{Vector2, Vector4};
/// use planning::dynamic::{DynamicModel, Target, TargetSize};
/// // straight north at 3 m/s through a head-on target: a collision, judged non-compliant
/// let dense: Vec<_> = (0..=100).map(|k| (k as f64, Vector4::new(0.0, 3.0 * k as f64, 0.0, 3.0))).collect();
/// let t = Target { position: Vector2::new(0.0, 300.0), speed_mps: 3.0, course_deg: 180.0,
///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
/// let r = check(&dense, &[t], &DynamicModel::default(), &CheckerParams::default());
/// assert_eq!(r.verdicts[0].encounter, Encounter::HeadOn);
/// assert!(!r.compliant && r.verdicts[0].cpa_m < 1.0);
/// ```
pub fn check(
    dense: &[(f64, Vector4<f64>)],
    targets: &[Target],
    model: &DynamicModel,
    params: &CheckerParams,
) -> Report {
    let reference = reference(dense);
    let timelines: Vec<Timeline> =
        targets.iter().map(|t| timeline(dense, t, model.safe_radius(t), reference, params)).collect();
    // when each stand-on encounter's hold ends (the vessel may act for that target from then on)
    let hold_ends: Vec<Option<usize>> = targets
        .iter()
        .zip(&timelines)
        .map(|(t, tl)| {
            let stand_on = matches!(tl.encounter, Encounter::CrossingStandOn | Encounter::BeingOvertaken);
            stand_on.then(|| hold_end(dense, t, tl, reference, params))
        })
        .collect();
    // a target our action kept from ever becoming a risk, that would have been one we give way to
    // had we held the reference course and speed: we gave way to it, early
    // (the dead-reckoned track is made only when such a target is there to look for)
    let unaltered = match timelines.iter().any(|tl| tl.encounter == Encounter::NoRisk) && targets.len() > 1 {
        true => dead_reckoned(dense, reference),
        false => vec![],
    };
    let given_way: Vec<Timeline> = targets
        .iter()
        .zip(&timelines)
        .map(|(t, tl)| match tl.encounter {
            Encounter::NoRisk if !unaltered.is_empty() => {
                timeline(&unaltered, t, model.safe_radius(t), reference, params)
            }
            _ => *tl,
        })
        .collect();
    let verdicts: Vec<Verdict> = targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let giving_way: Vec<&Timeline> = given_way
                .iter()
                .enumerate()
                .filter(|(j, tl)| *j != k && tl.encounter.gives_way())
                .map(|(_, tl)| tl)
                .collect();
            // a stand-on hold ends at its own end or where another stand-on target's hold ends
            let hold_end = hold_ends.iter().filter_map(|e| *e).min();
            judge(dense, t, &timelines[k], &giving_way, hold_end, reference, params)
        })
        .collect();
    let score =
        if verdicts.is_empty() { 1.0 } else { verdicts.iter().map(|v| v.score).sum::<f64>() / verdicts.len() as f64 };
    let compliant = verdicts.iter().all(|v| v.compliant);
    Report { verdicts, score, compliant }
}

/// The trajectory had the own ship held the reference course and speed from its first point, at
/// the same times.
fn dead_reckoned(dense: &[(f64, Vector4<f64>)], (course0, speed0): (f64, f64)) -> Vec<(f64, Vector4<f64>)> {
    let Some(&(t0, x0)) = dense.first() else { return vec![] };
    let v = unit(course0) * speed0;
    dense
        .iter()
        .map(|(t, _)| {
            let p = position(&x0) + v * (t - t0);
            (*t, Vector4::new(p.x, p.y, v.x, v.y))
        })
        .collect()
}

/// The reference course and speed of a trajectory (module docs).
pub fn reference(dense: &[(f64, Vector4<f64>)]) -> (f64, f64) {
    let (Some(first), Some(last)) = (dense.first(), dense.last()) else { return (0.0, 0.0) };
    let v = velocity(&first.1);
    if v.norm() > crate::encounter::UNDER_WAY_MPS {
        return (bearing_deg(Vector2::zeros(), v), v.norm());
    }
    let route = position(&last.1) - position(&first.1);
    let duration = last.0 - first.0;
    let speed = if duration > 0.0 { route.norm() / duration } else { 0.0 };
    (bearing_deg(Vector2::zeros(), route), speed)
}

/// When one target's encounter lasts along the trajectory: samples `on ..= end`.
#[derive(Debug, Clone, Copy)]
struct Timeline {
    encounter: Encounter,
    on: usize,
    end: usize,
    onset_range_m: f64,
    safe_radius_m: f64,
}

/// A target's constant-velocity position at a time (its course's sine and cosine taken once, not
/// at every sample as [`Target::position_at`] would).
fn track(target: &Target) -> impl Fn(f64) -> Vector2<f64> + '_ {
    let v = target.velocity();
    move |t| target.position + v * t
}

/// The own ship at a sample as the classifier sees it: its velocity, or while starting up (slower
/// than a fifth of the reference speed), the reference course at the reference speed.
fn own_at(x: &Vector4<f64>, (course0, speed0): (f64, f64)) -> OwnShip {
    let v = velocity(x);
    let velocity = if v.norm() >= 0.2 * speed0 && v.norm() > 1e-6 { v } else { unit(course0) * speed0.max(1e-9) };
    OwnShip { position: position(x), velocity }
}

fn timeline(
    dense: &[(f64, Vector4<f64>)],
    target: &Target,
    r: f64,
    reference: (f64, f64),
    params: &CheckerParams,
) -> Timeline {
    let at = track(target);
    let mut tracker = EncounterTracker::new();
    let mut first: Option<(usize, Tracked)> = None;
    let last = dense.len().saturating_sub(1);
    for (k, (t, x)) in dense.iter().enumerate() {
        let now = Target { position: at(*t), ..*target };
        let tracked = tracker.update(0, *t, &own_at(x, reference), &now, r, &params.classifier);
        match first {
            None if tracked.encounter != Encounter::NoRisk => first = Some((k, tracked)),
            Some((on, f)) if tracked != f => {
                return Timeline {
                    encounter: f.encounter,
                    on,
                    end: k.saturating_sub(1),
                    onset_range_m: f.onset_range_m,
                    safe_radius_m: r,
                };
            }
            _ => {}
        }
    }
    match first {
        Some((on, f)) => {
            Timeline { encounter: f.encounter, on, end: last, onset_range_m: f.onset_range_m, safe_radius_m: r }
        }
        None => Timeline { encounter: Encounter::NoRisk, on: 0, end: last, onset_range_m: 0.0, safe_radius_m: r },
    }
}

/// The time-aligned closest approach to `target` over the run: `(metres, sample)`.
fn closest(dense: &[(f64, Vector4<f64>)], target: &Target) -> (f64, usize) {
    let at = track(target);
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
    target: &Target,
    tl: &Timeline,
    cpa_m: f64,
    reference: (f64, f64),
    params: &CheckerParams,
) -> f64 {
    let own = dense.get(tl.on).map_or(Vector2::zeros(), |d| own_at(&d.1, reference).velocity);
    let relative = unit(target.course_deg) * target.speed_mps - own;
    params.hold_range_m(tl.safe_radius_m, tl.onset_range_m, cpa_m, own.norm(), relative.norm())
}

/// The first sample from the onset at which the range is down to the hold range: the end of a
/// stand-on vessel's hold.
fn hold_end(
    dense: &[(f64, Vector4<f64>)],
    target: &Target,
    tl: &Timeline,
    reference: (f64, f64),
    params: &CheckerParams,
) -> usize {
    let at = track(target);
    let needed = hold_range(dense, target, tl, closest(dense, target).0, reference, params);
    (tl.on..dense.len()).find(|&k| (position(&dense[k].1) - at(dense[k].0)).norm() <= needed).unwrap_or(dense.len())
}

fn course_of(v: Vector2<f64>) -> f64 {
    bearing_deg(Vector2::zeros(), v)
}

fn judge(
    dense: &[(f64, Vector4<f64>)],
    target: &Target,
    tl: &Timeline,
    giving_way: &[&Timeline],
    hold_end: Option<usize>,
    reference: (f64, f64),
    params: &CheckerParams,
) -> Verdict {
    let at = track(target);
    let (r, encounter) = (tl.safe_radius_m, tl.encounter);
    let risk = encounter != Encounter::NoRisk;
    let (course0, speed0) = reference;
    let start = dense.first().map_or(Vector4::zeros(), |d| d.1);
    let range_at = |k: usize| (position(&dense[k].1) - at(dense[k].0)).norm();

    // time-aligned closest approach over the whole run
    let (cpa_m, k_cpa) = closest(dense, target);
    let (tcpa_s, x_cpa) = dense.get(k_cpa).map_or((0.0, start), |d| (d.0, d.1));
    let own_course_cpa = if velocity(&x_cpa).norm() > 1e-6 { course_of(velocity(&x_cpa)) } else { course0 };
    let rel = relative_deg(bearing_deg(position(&x_cpa), at(tcpa_s)), own_course_cpa);
    let pass_side = if rel > 0.0 && rel < 180.0 { Side::Starboard } else { Side::Port };

    // crossing the target's track ahead of it while the encounter lasts: the sign of our lateral
    // offset from its track changes where we are ahead of its beam
    let u = unit(target.course_deg);
    let lateral = |t: f64, x: &Vector4<f64>| {
        let d = position(x) - at(t);
        u.x * d.y - u.y * d.x
    };
    let mut crossed_ahead = false;
    if risk && target.speed_mps > 0.0 && !dense.is_empty() {
        for w in dense[tl.on..=tl.end].windows(2) {
            let (l0, l1) = (lateral(w[0].0, &w[0].1), lateral(w[1].0, &w[1].1));
            if l0 == 0.0 || l0.signum() != l1.signum() {
                let along = (position(&w[1].1) - at(w[1].0)).dot(&u);
                crossed_ahead |= along > 0.0;
            }
        }
    }

    // the manoeuvre from the onset to the CPA (or to the encounter's end when the CPA came first):
    // course once moving (a fifth of the reference speed), speed once under way (a start from rest
    // is not a speed change)
    let (from, to) = if !risk || dense.is_empty() {
        (0, k_cpa)
    } else if k_cpa >= tl.on {
        (tl.on, k_cpa)
    } else {
        (tl.on, tl.end)
    };
    let under_way_from = if speed0 <= 0.0 {
        0
    } else {
        dense.iter().position(|d| velocity(&d.1).norm() >= 0.8 * speed0).unwrap_or(dense.len())
    };
    // a heading to port while to starboard of the route is a return to it, not an alteration to port
    let (p0, route) = match (dense.first(), dense.last()) {
        (Some(a), Some(b)) => (position(&a.1), position(&b.1) - position(&a.1)),
        _ => (Vector2::zeros(), Vector2::zeros()),
    };
    let starboard_normal =
        if route.norm() > 0.0 { Vector2::new(route.y, -route.x) / route.norm() } else { Vector2::zeros() };
    // the stand-on vessel's course and speed at the onset, held until the hold range
    let needed = hold_range(dense, target, tl, cpa_m, reference, params);
    let own_on = dense.get(from).map(|d| own_at(&d.1, reference));
    let (course_on, speed_on) = own_on.map_or((course0, speed0), |o| {
        let s = o.velocity.norm();
        (o.course_deg(), if s >= 0.8 * speed0 { s } else { speed0 })
    });
    // our side of the target's track at the onset
    let lateral_on = dense.get(from).map_or(0.0, |d| lateral(d.0, &d.1));
    let (mut starboard, mut port, mut port_near, mut speed_change, mut action_range) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, None);
    let (mut hold_course, mut hold_speed) = (0.0f64, 0.0f64);
    // the hold is excused in a run where we give way to another target before it ends (our course
    // is then that manoeuvre's and the return from it), and ends where we may act for another
    // target we stand on for
    let hold_end = hold_end.unwrap_or(dense.len());
    let excused = giving_way.iter().any(|o| o.on < hold_end);
    for (k, (t, x)) in dense.iter().enumerate().take(to + 1).skip(from) {
        let v = velocity(x).norm();
        if v < 0.2 * speed0 || v < 1e-3 {
            continue;
        }
        let course = course_of(velocity(x));
        let dc = signed_deg(course, course0);
        let under_way = k >= under_way_from && speed0 > 0.0;
        let ds = if under_way { (v - speed0).abs() / speed0 } else { 0.0 };
        let range = range_at(k);
        starboard = starboard.max(dc);
        let returning = (position(x) - p0).dot(&starboard_normal) > 0.25 * r;
        if !returning {
            port = port.max(-dc);
            // on our port side as seen from the course held at the onset, and not while giving
            // way to another target (that turn is that encounter's)
            let bearing = relative_deg(bearing_deg(position(x), at(*t)), course_on);
            if bearing > 180.0 && !giving_way.iter().any(|o| o.on <= k && k <= o.end) {
                // once we are across its track (it passes astern of us), its turn to starboard
                // (the give-way action 17(c) protects) opens away from us: the turn is navigation
                if lateral(*t, x).signum() == lateral_on.signum() {
                    port_near = port_near.max(-dc);
                }
            }
        }
        speed_change = speed_change.max(ds);
        if action_range.is_none() && (dc.abs() >= params.action_onset_deg || ds >= 0.5 * params.min_speed_change_frac) {
            action_range = Some(range);
        }
        if k < hold_end && !excused {
            hold_course = hold_course.max(signed_deg(course, course_on).abs());
            if under_way {
                hold_speed = hold_speed.max((v - speed_on).abs() / speed_on);
            }
        }
    }
    let course_change = if starboard >= port { starboard } else { -port };

    let mut checks: Vec<(bool, String)> = vec![(cpa_m >= r, format!("passed at {cpa_m:.1} m, inside R = {r:.1} m"))];
    let hold = || {
        (
            hold_course <= params.hold_course_deg && hold_speed <= params.hold_speed_frac,
            format!(
                "standing on: course changed {hold_course:.0}° (allowed {:.0}°) or speed {:.0} % (allowed {:.0} %) before the range was down to {needed:.0} m (rule 17(a))",
                params.hold_course_deg,
                100.0 * hold_speed,
                100.0 * params.hold_speed_frac
            ),
        )
    };
    match encounter {
        Encounter::HeadOn => {
            checks.push((pass_side == Side::Port, "head-on: the target passed on our starboard side".into()));
            checks.push((starboard >= port, format!("head-on: altered {port:.0}° to port")));
        }
        Encounter::CrossingGiveWay => {
            checks.push((!crossed_ahead, "crossing, giving way: crossed ahead of the target (rule 15)".into()))
        }
        Encounter::CrossingStandOn => {
            checks.push(hold());
            checks.push((
                port_near < params.port_turn_deg,
                format!("standing on: turned {port_near:.0}° to port for a target on the port side (rule 17(c))"),
            ));
        }
        Encounter::BeingOvertaken => checks.push(hold()),
        Encounter::Overtaking | Encounter::NoRisk => {}
    }
    // a CPA at the onset: the range only opened, there was nothing to give way to
    if encounter.gives_way() && k_cpa > tl.on {
        let apparent =
            starboard.max(port) >= params.min_course_change_deg || speed_change >= params.min_speed_change_frac;
        checks.push((
            apparent,
            format!(
                "action not apparent: course change {course_change:.0}° (needs {:.0}°), speed change {:.0} %",
                params.min_course_change_deg,
                100.0 * speed_change
            ),
        ));
        // the give-way vessel's early range (never beyond the first fifth of the closing from the
        // onset: an encounter that begins close is acted on as early as it can be at its onset)
        let needed = params.early_range_m(r, tl.onset_range_m, cpa_m);
        let early = action_range.is_some_and(|d| d >= needed);
        checks.push((
            early,
            match action_range {
                Some(d) => format!("action late: begun at {d:.1} m (needs {needed:.1} m, rule 16)"),
                None => "no action (rule 16)".into(),
            },
        ));
    }
    let passed = checks.iter().filter(|c| c.0).count();
    let failures: Vec<String> = checks.iter().filter(|c| !c.0).map(|c| c.1.clone()).collect();
    Verdict {
        encounter,
        onset_s: risk.then(|| dense[tl.on].0),
        onset_range_m: risk.then_some(tl.onset_range_m),
        safe_radius_m: r,
        cpa_m,
        tcpa_s,
        pass_side,
        crossed_ahead,
        course_change_deg: course_change,
        speed_change_frac: speed_change,
        action_range_m: action_range,
        compliant: failures.is_empty(),
        score: passed as f64 / checks.len() as f64,
        failures,
    }
}
