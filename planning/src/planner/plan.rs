//! A planned trajectory ([`Plan`]) and what is measured from it: the phases' times, the closest
//! approach to each target, the clearance to land and what makes it unsafe to follow.

use nalgebra::{Vector2, Vector4};

use super::position;
use crate::dynamic::{DynamicModel, Target};
use crate::obstacle::ShipBody;
use crate::sdf::SignedDistanceField;
use crate::vessel::LimitViolation;

/// Time spent in each phase, milliseconds (the paper's Table 9).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the signed distance field (done once per map, reported by whoever built it).
    pub sdf_ms: f64,
    /// Building the dynamic-obstacle fields of every target at every state's time.
    pub dynamic_model_ms: f64,
    /// Building the factor graph and the initial values (including the dynamic model).
    pub graph_ms: f64,
    /// Levenberg-Marquardt.
    pub optimize_ms: f64,
    /// Graph and optimisation and the dense trajectory; for a plan chosen among several starts
    /// (the multi-start, a plan along a route) the whole choice, every start and route search
    /// included, while the other phases are the chosen start's.
    pub total_ms: f64,
}

/// A planned trajectory and what it measured.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Times of the support states, seconds from the start.
    pub support_times: Vec<f64>,
    /// The support states `[x, y, vx, vy]`.
    pub support: Vec<Vector4<f64>>,
    /// The dense trajectory by GP interpolation: `(t, state)`.
    pub dense: Vec<(f64, Vector4<f64>)>,
    /// Length of the dense path, metres.
    pub path_length_m: f64,
    /// Smallest signed distance from any hull circle's edge to land along the dense trajectory,
    /// metres (negative: a collision).
    pub min_clearance_m: f64,
    /// LM iterations.
    pub iterations: usize,
    /// Final error (GTSAM's convention).
    pub final_error: f64,
    /// Whether LM met a tolerance (not its iteration or lambda limit).
    pub converged: bool,
    /// Whether the symbolic factorisation of an earlier plan of the same shape was reused.
    pub reused_structure: bool,
    /// Per target, measured from the dense trajectory against the target's motion at the same times.
    pub targets: Vec<TargetReport>,
    /// What makes the plan unsafe to follow, measured from the dense trajectory (empty: none): it
    /// crosses land, or it comes inside a target's safe radius after being clear of it (a start
    /// already inside `R` is reported only if the plan closes in again), or it asks the vessel
    /// for more than its limits (by more than [`LIMIT_TOLERANCE`](crate::vessel::LIMIT_TOLERANCE)).
    /// See [`Plan::feasible`].
    pub infeasibilities: Vec<Infeasibility>,
    /// How many stiffer rounds the vessel's limits took (0: the soft hinges held the plan, or no
    /// limits; [`LIMIT_ROUNDS`](super::LIMIT_ROUNDS) at most): where [`PlanRequest::limit_round`](super::PlanRequest::limit_round) from this plan
    /// starts them.
    pub limit_rounds: usize,
    /// Time per phase.
    pub timings: Timings,
}

impl Plan {
    /// Whether nothing in [`infeasibilities`](Plan::infeasibilities) was found.
    pub fn feasible(&self) -> bool {
        self.infeasibilities.is_empty()
    }

    /// Targets passed inside their safe radius, plus one if the plan touches land: what the
    /// multi-start ([`plan_multi_start`](super::Planner::plan_multi_start)) and D-GPMP2-COLREGs minimise
    /// first.
    pub fn violations(&self) -> usize {
        self.targets.iter().filter(|t| t.min_separation_m < t.safe_radius_m).count()
            + usize::from(self.min_clearance_m < 0.0)
    }
}

/// Why a plan is unsafe to follow, measured from its dense trajectory (`Display` gives the report
/// line: what, where and when).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Infeasibility {
    /// A hull circle's edge crosses land.
    CrossesLand {
        /// How far into land, metres.
        depth_m: f64,
        /// When, s.
        t_s: f64,
        /// The own ship's reference point then.
        position: Vector2<f64>,
    },
    /// The plan enters a target's safe radius after being clear of it.
    InsideSafeRadius {
        /// The target's index in the problem.
        target: usize,
        /// The least separation once inside, metres.
        separation_m: f64,
        /// The target's safe radius `R`, metres.
        safe_radius_m: f64,
        /// When the least separation is, s.
        t_s: f64,
    },
    /// The plan asks more of the vessel than its limits.
    Limit(LimitViolation),
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Infeasibility::CrossesLand { depth_m, t_s, position } => write!(
                f,
                "crosses land: {depth_m:.2} m into it at t = {t_s:.1} s near ({:.1}, {:.1})",
                position.x, position.y
            ),
            Infeasibility::InsideSafeRadius { target, separation_m, safe_radius_m, t_s } => write!(
                f,
                "inside the safe radius of target {target}: {separation_m:.2} m < R = {safe_radius_m:.2} m at t = {t_s:.1} s"
            ),
            Infeasibility::Limit(l) => l.fmt(f),
        }
    }
}

/// What makes a dense trajectory unsafe: land crossed (a hull circle's edge at negative clearance)
/// and every target whose safe radius it enters after being clear of it (or from the start, when
/// it starts clear).
pub fn infeasibilities(
    dense: &[(f64, Vector4<f64>)],
    sdf: &SignedDistanceField,
    body: &ShipBody,
    targets: &[Target],
    model: &DynamicModel,
) -> Vec<Infeasibility> {
    land_and_targets(worst_clearance(dense, sdf, body), dense, targets, model)
}

/// The dense state of least clearance to land: `(clearance m, t, state)` (`None` for no states).
pub(super) fn worst_clearance(
    dense: &[(f64, Vector4<f64>)],
    sdf: &SignedDistanceField,
    body: &ShipBody,
) -> Option<(f64, f64, Vector4<f64>)> {
    dense.iter().map(|(t, x)| (min_clearance(sdf, body, std::iter::once(x)), *t, *x)).fold(None, |a, b| match a {
        Some(a) if a.0 <= b.0 => Some(a),
        _ => Some(b),
    })
}

/// [`infeasibilities`] given the dense trajectory's least clearance.
pub(super) fn land_and_targets(
    worst: Option<(f64, f64, Vector4<f64>)>,
    dense: &[(f64, Vector4<f64>)],
    targets: &[Target],
    model: &DynamicModel,
) -> Vec<Infeasibility> {
    let mut out = Vec::new();
    if let Some((d, t, x)) = worst.filter(|w| w.0 < 0.0) {
        out.push(Infeasibility::CrossesLand { depth_m: -d, t_s: t, position: position(&x) });
    }
    for (k, target) in targets.iter().enumerate() {
        let r = model.safe_radius(target);
        let mut clear = false;
        let mut inside: Option<(f64, f64)> = None; // (smallest separation, its time) once clear
        let v = target.velocity(); // once, not a sine and cosine per point
        for (t, x) in dense {
            let sep = (position(x) - (target.position + v * *t)).norm();
            if sep >= r {
                clear = true;
            } else if clear && inside.is_none_or(|w| sep < w.0) {
                inside = Some((sep, *t));
            }
        }
        if let Some((separation_m, t_s)) = inside {
            out.push(Infeasibility::InsideSafeRadius { target: k, separation_m, safe_radius_m: r, t_s });
        }
    }
    out
}

/// How close a plan came to one target, time-aligned: own position at `t` against the target's
/// constant-velocity position at `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetReport {
    /// The smallest distance between the own ship's reference point and the target's, metres.
    pub min_separation_m: f64,
    /// When it happened, seconds from the start.
    pub time_of_min_s: f64,
    /// The target's safe radius `R`, metres.
    pub safe_radius_m: f64,
    /// Whether the target's reported position is on land (a bad AIS fix or a vessel in a dock the
    /// map shows as land): planned against as given, and reported.
    pub on_land: bool,
}

/// The time-aligned closest approach of a dense trajectory to a constant-velocity target.
pub fn closest_approach(dense: &[(f64, Vector4<f64>)], target: &Target) -> (f64, f64) {
    let v = target.velocity(); // once, not a sine and cosine per point
    dense
        .iter()
        .map(|(t, x)| ((position(x) - (target.position + v * *t)).norm(), *t))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// The smallest `d(centre) − r` over the hull circles at the given states (metres).
pub fn min_clearance<'a>(
    sdf: &SignedDistanceField,
    body: &ShipBody,
    states: impl Iterator<Item = &'a Vector4<f64>>,
) -> f64 {
    let mut best = f64::INFINITY;
    for x in states {
        for c in &body.circles {
            let (centre, _) = c.centre(x);
            best = best.min(sdf.value(&centre) - c.radius_m);
        }
    }
    best
}
