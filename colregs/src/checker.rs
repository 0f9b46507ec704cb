//! A COLREG compliance checker that knows nothing of the planner: it reads a dense own trajectory
//! `(t, [x, y, vx, vy])` and the targets' constant-velocity tracks, and judges each encounter the way
//! a navigator reviewing the track would.
//!
//! Per target it reports the encounter (classified at the start from the own ship's reference
//! course, [`crate::encounter`]), the closest point of approach and its time (time-aligned: own
//! position at `t` against the target's at `t`), the side on which the target passes (its bearing
//! from our course at the CPA: starboard in `(0, 180)`), whether we crossed its track ahead of it, and
//! our manoeuvre: the largest course change from the reference course and the largest speed change
//! before the CPA, and the range at which the manoeuvre began.
//!
//! The verdict, rule by rule (each check is a fraction of the encounter's score; compliant when all
//! pass):
//! - every encounter: the separation never falls below the target's safe radius `R` (rule 8(d): "pass
//!   at a safe distance");
//! - head-on (rule 14): the target passes on our port side;
//! - crossing, giving way (rule 15): we do not cross its track ahead of it while nearer than
//!   `ahead_range_factor · R` (default 5 R: ahead at close quarters);
//! - giving way (rules 8(b), 16), unless the range only opened from the start: the action is *apparent* — a course change of at least
//!   `min_course_change_deg` (default 30°, the alteration Cockcroft and Lameijer's *Guide to the
//!   Collision Avoidance Rules* calls readily apparent) or a speed change of at least
//!   `min_speed_change_frac` (default 0.5) — and *early*: begun (course off the reference by
//!   `action_onset_deg`, default 5°, or speed off by half the threshold) while the range is still at
//!   least `early_range_factor · R` (default 3 R), or, when the range at the start is shorter than
//!   that, within the first fifth of the closing from the start range to the CPA;
//! - standing on (rule 17(c)): no alteration to port (`port_turn_deg`, default 10°) for a target on
//!   our port side while it is within twice the early range (a turn to port for another target is
//!   that target's business).
//!
//! A heading to port of the reference while more than R/4 to starboard of the route (the line from
//! the first to the last point) is a return to the route after a starboard alteration, and is not
//! counted as an alteration to port.
//!
//! The reference course is the initial velocity's, or, for a start from rest, the bearing from the
//! first to the last point of the trajectory (the route).

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target};

use crate::encounter::{ClassifierParams, Encounter, Geometry, OwnShip, bearing_deg, classify_biased, signed_deg};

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
    /// Classification thresholds.
    pub classifier: ClassifierParams,
    /// Crossing ahead counts while nearer than this many safe radii.
    pub ahead_range_factor: f64,
    /// A course change of at least this is apparent, degrees.
    pub min_course_change_deg: f64,
    /// A speed change of at least this fraction of the reference speed is apparent.
    pub min_speed_change_frac: f64,
    /// A course change beyond this marks the start of the manoeuvre, degrees.
    pub action_onset_deg: f64,
    /// The manoeuvre must begin at a range of at least this many safe radii.
    pub early_range_factor: f64,
    /// A stand-on vessel has altered to port when its course is this far to port of the reference
    /// while the target is within twice the early range, degrees.
    pub port_turn_deg: f64,
}

impl Default for CheckerParams {
    fn default() -> Self {
        CheckerParams {
            classifier: ClassifierParams::default(),
            ahead_range_factor: 5.0,
            min_course_change_deg: 30.0,
            min_speed_change_frac: 0.5,
            action_onset_deg: 5.0,
            early_range_factor: 3.0,
            port_turn_deg: 10.0,
        }
    }
}

/// The checker's verdict on one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The situation at the start.
    pub encounter: Encounter,
    /// The target's safe radius, metres.
    pub safe_radius_m: f64,
    /// Time-aligned closest approach, metres.
    pub cpa_m: f64,
    /// Its time, seconds from the start of the trajectory.
    pub tcpa_s: f64,
    /// The side the target passes on, at the CPA.
    pub pass_side: Side,
    /// Whether we crossed the target's track ahead of it at close quarters.
    pub crossed_ahead: bool,
    /// Largest course change from the reference before the CPA, degrees (positive: to starboard).
    pub course_change_deg: f64,
    /// Largest speed change before the CPA as a fraction of the reference speed.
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
    let verdicts: Vec<Verdict> = targets.iter().map(|t| check_one(dense, t, model, params)).collect();
    let score =
        if verdicts.is_empty() { 1.0 } else { verdicts.iter().map(|v| v.score).sum::<f64>() / verdicts.len() as f64 };
    let compliant = verdicts.iter().all(|v| v.compliant);
    Report { verdicts, score, compliant }
}

/// The reference course and speed of a trajectory (module docs).
pub fn reference(dense: &[(f64, Vector4<f64>)]) -> (f64, f64) {
    let (Some(first), Some(last)) = (dense.first(), dense.last()) else { return (0.0, 0.0) };
    let v = velocity(&first.1);
    if v.norm() > 0.1 {
        return (bearing_deg(Vector2::zeros(), v), v.norm());
    }
    let route = position(&last.1) - position(&first.1);
    let duration = last.0 - first.0;
    let speed = if duration > 0.0 { route.norm() / duration } else { 0.0 };
    (bearing_deg(Vector2::zeros(), route), speed)
}

fn check_one(dense: &[(f64, Vector4<f64>)], target: &Target, model: &DynamicModel, params: &CheckerParams) -> Verdict {
    let r = model.safe_radius(target);
    let (course0, speed0) = reference(dense);
    let start = dense.first().map_or(Vector4::zeros(), |d| d.1);
    let own0 = OwnShip { position: position(&start), velocity: crate::encounter::unit(course0) * speed0.max(1e-9) };
    let encounter = classify_biased(&Geometry::new(&own0, target), r, &params.classifier, None);

    // time-aligned closest approach
    let (mut cpa_m, mut k_cpa) = (f64::INFINITY, 0);
    for (k, (t, x)) in dense.iter().enumerate() {
        let d = (position(x) - target.position_at(*t)).norm();
        if d < cpa_m {
            (cpa_m, k_cpa) = (d, k);
        }
    }
    let (tcpa_s, x_cpa) = dense.get(k_cpa).map_or((0.0, start), |d| (d.0, d.1));
    let own_course_cpa =
        if velocity(&x_cpa).norm() > 1e-6 { bearing_deg(Vector2::zeros(), velocity(&x_cpa)) } else { course0 };
    let rel = crate::encounter::relative_deg(bearing_deg(position(&x_cpa), target.position_at(tcpa_s)), own_course_cpa);
    let pass_side = if rel > 0.0 && rel < 180.0 { Side::Starboard } else { Side::Port };

    // crossing the target's track: the sign of our lateral offset from it changes
    let u = crate::encounter::unit(target.course_deg);
    let lateral = |t: f64, x: &Vector4<f64>| {
        let d = position(x) - target.position_at(t);
        u.x * d.y - u.y * d.x
    };
    let mut crossed_ahead = false;
    if target.speed_mps > 0.0 {
        for w in dense.windows(2) {
            let (l0, l1) = (lateral(w[0].0, &w[0].1), lateral(w[1].0, &w[1].1));
            if l0 == 0.0 || l0.signum() != l1.signum() {
                let d = position(&w[1].1) - target.position_at(w[1].0);
                let along = d.dot(&u);
                if along > 0.0 && d.norm() < params.ahead_range_factor * r {
                    crossed_ahead = true;
                }
            }
        }
    }

    // the manoeuvre before the CPA: course once moving (a fifth of the reference speed), speed once
    // under way (a start from rest is not a speed change); the port turn of a stand-on vessel only
    // where this target is near (another target may need one)
    let (mut starboard, mut port, mut port_near, mut speed_change, mut action_range) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, None);
    let mut under_way = speed0 <= 0.0;
    let near = 2.0 * params.early_range_factor * r;
    // a heading to port while to starboard of the route is a return to it, not an alteration to port
    let (p0, route) = match (dense.first(), dense.last()) {
        (Some(a), Some(b)) => (position(&a.1), position(&b.1) - position(&a.1)),
        _ => (Vector2::zeros(), Vector2::zeros()),
    };
    let starboard_normal =
        if route.norm() > 0.0 { Vector2::new(route.y, -route.x) / route.norm() } else { Vector2::zeros() };
    for (t, x) in &dense[..=k_cpa.min(dense.len().saturating_sub(1))] {
        let v = velocity(x).norm();
        under_way |= v >= 0.8 * speed0;
        if v < 0.2 * speed0 || v < 1e-3 {
            continue;
        }
        let dc = signed_deg(bearing_deg(Vector2::zeros(), velocity(x)), course0);
        let ds = if under_way && speed0 > 0.0 { (v - speed0).abs() / speed0 } else { 0.0 };
        let range = (position(x) - target.position_at(*t)).norm();
        starboard = starboard.max(dc);
        let returning = (position(x) - p0).dot(&starboard_normal) > 0.25 * r;
        if !returning {
            port = port.max(-dc);
            if range <= near {
                port_near = port_near.max(-dc);
            }
        }
        speed_change = speed_change.max(ds);
        if action_range.is_none() && (dc.abs() >= params.action_onset_deg || ds >= 0.5 * params.min_speed_change_frac) {
            action_range = Some(range);
        }
    }
    let course_change = if starboard >= port { starboard } else { -port };

    let mut checks: Vec<(bool, String)> = vec![(cpa_m >= r, format!("passed at {cpa_m:.1} m, inside R = {r:.1} m"))];
    match encounter {
        Encounter::HeadOn => {
            checks.push((pass_side == Side::Port, "head-on: the target passed on our starboard side".into()));
            checks.push((starboard >= port, format!("head-on: altered {port:.0}° to port")));
        }
        Encounter::CrossingGiveWay => {
            checks.push((!crossed_ahead, "crossing, giving way: crossed ahead of the target".into()))
        }
        Encounter::CrossingStandOn => checks.push((
            port_near < params.port_turn_deg,
            format!("standing on: turned {port_near:.0}° to port for a target on the port side (rule 17(c))"),
        )),
        Encounter::Overtaking | Encounter::BeingOvertaken | Encounter::NoRisk => {}
    }
    // a CPA at the very start: the range only opened, there was nothing to give way to
    if encounter.gives_way() && k_cpa > 0 {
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
        // early: at the early range, or within the first fifth of the closing if the range was
        // already shorter at the start
        let range0 = dense.first().map_or(0.0, |(t, x)| (position(x) - target.position_at(*t)).norm());
        let needed = (params.early_range_factor * r).min(range0 - 0.2 * (range0 - cpa_m));
        let early = action_range.is_some_and(|d| d >= needed);
        checks.push((
            early,
            match action_range {
                Some(d) => format!("action late: begun at {d:.1} m (needs {needed:.1} m)"),
                None => "no action".into(),
            },
        ));
    }
    let passed = checks.iter().filter(|c| c.0).count();
    let failures: Vec<String> = checks.iter().filter(|c| !c.0).map(|c| c.1.clone()).collect();
    Verdict {
        encounter,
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
