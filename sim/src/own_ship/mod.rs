//! Own-ship models a mission flies: the state they share ([`ShipState`]), the [`Hull`] trait (follow
//! a plan's path with its own guidance and control, say what it can do), line-of-sight
//! [`guidance`], and three hulls: the WAM-V's 3-DOF catamaran with its thrusters ([`WamV`],
//! [`ThreeDof`], [`Autopilot`]), NTNU's Telemetron planing boat with a rudder ([`Telemetron`]) and
//! a first-order kinematic course/speed model ([`Kinematic`]). The perfect tracker (the paper's
//! "perfect autopilot") is no hull: it flies the plan exactly ([`crate::mission::OwnModel::Perfect`]).
//!
//! Frames: world x east, y north (metres); heading `ψ` clockwise from north (radians inside these
//! modules, degrees at their edges as elsewhere); body `u` forward, `v` to starboard, yaw rate `r`
//! positive turning to starboard. Kinematics: `ẋ = u sin ψ + v cos ψ`, `ẏ = u cos ψ − v sin ψ`,
//! `ψ̇ = r` (Fossen's NED equations with north and east swapped into our x, y).

use nalgebra::{Vector2, Vector3};
use planning::vessel::VesselLimits;

mod kinematic;
mod telemetron;
mod wamv;

pub use kinematic::Kinematic;
pub use telemetron::{Telemetron, TelemetronParams};
pub use wamv::{Autopilot, ThreeDof, ThreeDofParams, WamV};

/// The own ship's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipState {
    /// Position east/north, metres.
    pub position: Vector2<f64>,
    /// Heading, radians clockwise from north.
    pub heading: f64,
    /// Body velocities `(u, v, r)`: surge m/s, sway m/s (to starboard), yaw rate rad/s.
    pub nu: Vector3<f64>,
}

impl ShipState {
    /// At rest or moving along `velocity` (east/north, m/s), heading along it (north if at rest).
    pub fn new(position: Vector2<f64>, velocity: Vector2<f64>) -> ShipState {
        let heading = if velocity.norm() > 0.0 { velocity.x.atan2(velocity.y) } else { 0.0 };
        ShipState { position, heading, nu: Vector3::new(velocity.norm(), 0.0, 0.0) }
    }

    /// Velocity over ground, east/north.
    pub fn velocity(&self) -> Vector2<f64> {
        let (s, c) = self.heading.sin_cos();
        let (u, v) = (self.nu.x, self.nu.y);
        Vector2::new(u * s + v * c, u * c - v * s)
    }
}

/// The fraction of its top speed a vessel cruises at, where [`ThreeDofParams::vessel_limits`]
/// measures its spare acceleration and turn rate.
pub const CRUISE_FRACTION: f64 = 0.85;

/// An angle folded into `(−π, π]`.
pub fn wrap_pi(a: f64) -> f64 {
    let t = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if t == -std::f64::consts::PI { std::f64::consts::PI } else { t }
}

/// One sample of a plan's path: `(t, position, velocity)`.
pub type PathPoint = (f64, Vector2<f64>, Vector2<f64>);

/// A plan's path for a tracker: `(t, position, velocity)` samples, increasing `t`.
pub type Path = [PathPoint];

/// Line-of-sight guidance shared by the trackers (Fossen 2011, §10.3.2, lookahead-based): the
/// desired course points at the point `lookahead_m` along the path from the point of it closest
/// to `position`; the desired speed is the plan's speed `lead_s` ahead of `t` plus `k_along` times
/// how far the ship lags the plan's position for `t`, within `[0, max_speed]`.
/// Returns `(desired course rad, desired speed m/s)`.
///
/// ```
/// use nalgebra::Vector2;
/// let path: Vec<_> = (0..=10).map(|k| (k as f64, Vector2::new(0.0, 2.0 * k as f64), Vector2::new(0.0, 2.0))).collect();
/// let (course, speed) = sim::own_ship::guidance(Vector2::new(5.0, 0.0), 0.0, &path, 0.0, 5.0, 1.0, 0.0, 10.0);
/// assert!(course < 0.0 && (speed - 2.0).abs() < 1e-9); // steer west, back to the path
/// ```
#[allow(clippy::too_many_arguments)]
pub fn guidance(
    position: Vector2<f64>,
    heading: f64,
    path: &Path,
    t: f64,
    lookahead_m: f64,
    lead_s: f64,
    k_along: f64,
    max_speed: f64,
) -> (f64, f64) {
    if path.len() < 2 {
        return (heading, 0.0);
    }
    let (mut best, mut k_best, mut f_best) = (f64::INFINITY, 0, 0.0);
    for k in 0..path.len() - 1 {
        let (a, b) = (path[k].1, path[k + 1].1);
        let ab = b - a;
        let f =
            if ab.norm_squared() > 0.0 { ((position - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        let d = (a + ab * f - position).norm();
        if d < best {
            (best, k_best, f_best) = (d, k, f);
        }
    }
    let mut aim = path[k_best].1 + (path[k_best + 1].1 - path[k_best].1) * f_best;
    let mut left = lookahead_m;
    for q in &path[k_best + 1..] {
        let d = (q.1 - aim).norm();
        if d >= left {
            aim += (q.1 - aim) * (left / d);
            break;
        }
        left -= d;
        aim = q.1;
    }
    let to_aim = aim - position;
    let course = if to_aim.norm() > 1e-6 { to_aim.x.atan2(to_aim.y) } else { heading };
    let at = |t: f64| {
        let k = path.partition_point(|q| q.0 <= t).clamp(1, path.len() - 1);
        let (q0, q1) = (&path[k - 1], &path[k]);
        let w = if q1.0 > q0.0 { ((t - q0.0) / (q1.0 - q0.0)).clamp(0.0, 1.0) } else { 1.0 };
        (q0.1 + (q1.1 - q0.1) * w, (q0.2 + (q1.2 - q0.2) * w).norm())
    };
    let (p_ref, _) = at(t);
    let (_, v_lead) = at(t + lead_s);
    let tangent = if to_aim.norm() > 1e-6 { to_aim.normalize() } else { Vector2::new(heading.sin(), heading.cos()) };
    let lag = (p_ref - position).dot(&tangent);
    (course, (v_lead + k_along * lag).clamp(0.0, max_speed))
}

/// An own-ship model a mission can fly: it follows a plan's path with its own guidance (which
/// turns the path into a course and speed order, as a boat's navigation computer does) and control
/// (which steers and drives to the order, as its autopilot does), and says what it can do.
pub trait Hull: Send {
    /// Where it is and how it moves.
    fn state(&self) -> ShipState;
    /// The guidance's order to follow `path` at time `t` from the state now: `(course rad
    /// clockwise from north, speed m/s)`.
    fn order(&self, path: &Path, t: f64) -> (f64, f64);
    /// Advances `dt` seconds steering and driving to `order` (`(course rad, speed m/s)`; `None`:
    /// no order yet, the hull's own idle behaviour).
    fn step_order(&mut self, order: Option<(f64, f64)>, dt: f64);
    /// Advances `dt` seconds following `path` at time `t` (`None`: no plan yet, hold course and
    /// speed): [`order`](Self::order), then [`step_order`](Self::step_order).
    fn step(&mut self, path: Option<&Path>, t: f64, dt: f64) {
        let order = path.map(|p| self.order(p, t));
        self.step_order(order, dt);
    }
    /// Its limits, for the planner.
    fn limits(&self) -> VesselLimits;
    /// Length and width, metres.
    fn dimensions(&self) -> (f64, f64);
}
