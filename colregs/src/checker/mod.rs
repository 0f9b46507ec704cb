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
use planning::state::{position, velocity};

use crate::encounter::{ClassifierParams, Encounter, EncounterTracker, OwnShip, Tracked, bearing_deg, unit};

mod failure;
mod judge;
mod motion;

pub use failure::RuleFailure;
use judge::{hold_end, judge};
use motion::Track;
pub use motion::{Motion, TrackSample};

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
    /// The checks that failed (`Display` gives each in words).
    pub failures: Vec<RuleFailure>,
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
    let motions: Vec<Motion> = targets.iter().map(|t| Motion::Constant(*t)).collect();
    check_motions(dense, &motions, model, params)
}

/// [`check`] against targets that moved as given ([`Motion`]): at constant velocity, or as an AIS
/// track recorded them (a replay is judged against where each vessel went).
///
/// ```
/// use colregs::checker::{check, check_motions, CheckerParams, Motion};
/// use nalgebra::{Vector2, Vector4};
/// use planning::dynamic::{DynamicModel, Target, TargetSize};
/// let dense: Vec<_> = (0..=100).map(|k| (k as f64, Vector4::new(0.0, 3.0 * k as f64, 0.0, 3.0))).collect();
/// let t = Target { position: Vector2::new(0.0, 300.0), speed_mps: 3.0, course_deg: 180.0,
///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
/// let (model, params) = (DynamicModel::default(), CheckerParams::default());
/// assert_eq!(check_motions(&dense, &[Motion::Constant(t)], &model, &params), check(&dense, &[t], &model, &params));
/// ```
pub fn check_motions(
    dense: &[(f64, Vector4<f64>)],
    targets: &[Motion],
    model: &DynamicModel,
    params: &CheckerParams,
) -> Report {
    let radius = |m: &Motion| model.safe_radius(&m.at(0.0));
    let reference = reference(dense);
    let timelines: Vec<Timeline> = targets.iter().map(|t| timeline(dense, t, radius(t), reference, params)).collect();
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
            Encounter::NoRisk if !unaltered.is_empty() => timeline(&unaltered, t, radius(t), reference, params),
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

/// Below this fraction of the reference speed the own ship is starting up: it has no course of
/// its own yet (the classifier puts it on the reference course) and its course is not judged.
const STARTING_UP_FRACTION: f64 = 0.2;

/// From this fraction of the reference speed on the own ship is under way: a speed change counts
/// from then (a start from rest is not one), and the stand-on hold keeps the speed it had then.
const UNDER_WAY_FRACTION: f64 = 0.8;

/// The own ship at a sample as the classifier sees it: its velocity, or while starting up (slower
/// than a fifth of the reference speed), the reference course at the reference speed.
fn own_at(x: &Vector4<f64>, (course0, speed0): (f64, f64)) -> OwnShip {
    let v = velocity(x);
    let velocity =
        if v.norm() >= STARTING_UP_FRACTION * speed0 && v.norm() > 1e-6 { v } else { unit(course0) * speed0.max(1e-9) };
    OwnShip { position: position(x), velocity }
}

fn timeline(
    dense: &[(f64, Vector4<f64>)],
    target: &Motion,
    r: f64,
    reference: (f64, f64),
    params: &CheckerParams,
) -> Timeline {
    let track = target.track();
    let mut tracker = EncounterTracker::new();
    let mut first: Option<(usize, Tracked)> = None;
    let last = dense.len().saturating_sub(1);
    for (k, (t, x)) in dense.iter().enumerate() {
        let now = track.target_at(*t);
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
