//! More own-ship models: a 10 m/s planing boat ("Telemetron", 8 × 3 m) as a 3-DOF surge–sway–yaw
//! model with a rudder, and a first-order kinematic course/speed model; both follow a plan with
//! line-of-sight guidance ([`guidance`]) and hand their limits to the planner
//! ([`Hull::limits`]).
//!
//! Frames and conventions as in [`crate::vessel`]: x east, y north, heading clockwise from north,
//! body `u` forward, `v` to starboard, `r` turning to starboard.
//!
//! The Telemetron's parameters are those of NTNU's open COLAV simulator (`TelemetronParams`, from
//! the project's `data/vessels/README.md`): `M = diag(3980, 3980, 19703)` (no added mass), linear
//! damping `diag(50, 200, 1281)`, quadratic `diag(135, 2000, 0)`, cubic `diag(0, 0, 3224)`, a surge
//! force in `[−6550, 13100]` N and a rudder (sway) force in `[−645, 645]` N acting `l_r = 4` m
//! astern (yaw moment `N = −l_r Y`), a yaw-rate limit of 15 °/s. With these numbers its top speed
//! is 9.67 m/s (`50 u + 135 u² = 13100`), a little under the 10 m/s of NTNU's Imazu runs.

use nalgebra::{Vector2, Vector3};
use planning::vessel::VesselLimits;

use crate::vessel::{CRUISE_FRACTION, ShipState, wrap_pi};

/// A plan's path for a tracker: `(t, position, velocity)` samples, increasing `t`.
pub type Path = [(f64, Vector2<f64>, Vector2<f64>)];

/// Line-of-sight guidance shared by the trackers (Fossen 2011, §10.3.2, lookahead-based): the
/// desired course points at the point `lookahead_m` along the path from the point of it closest
/// to `position`; the desired speed is the plan's speed `lead_s` ahead of `t` plus `k_along` times
/// how far the ship lags the plan's position for `t`, within `[0, max_speed]`.
/// Returns `(desired course rad, desired speed m/s)`.
///
/// ```
/// use nalgebra::Vector2;
/// let path: Vec<_> = (0..=10).map(|k| (k as f64, Vector2::new(0.0, 2.0 * k as f64), Vector2::new(0.0, 2.0))).collect();
/// let (course, speed) = sim::hulls::guidance(Vector2::new(5.0, 0.0), 0.0, &path, 0.0, 5.0, 1.0, 0.0, 10.0);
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

/// An own-ship model a mission can fly: it follows a plan's path with its own guidance and
/// control, and says what it can do.
pub trait Hull: Send {
    /// Where it is and how it moves.
    fn state(&self) -> ShipState;
    /// Advances `dt` seconds following `path` at time `t` (`None`: no plan yet, hold course and
    /// speed).
    fn step(&mut self, path: Option<&Path>, t: f64, dt: f64);
    /// Its limits, for the planner.
    fn limits(&self) -> VesselLimits;
    /// Length and width, metres.
    fn dimensions(&self) -> (f64, f64);
}

/// The Telemetron's 3-DOF parameters (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TelemetronParams {
    /// `diag(M)`: mass, mass, yaw inertia (kg, kg, kg m²).
    pub mass: [f64; 3],
    /// Linear damping (N s/m, N s/m, N m s).
    pub linear: [f64; 3],
    /// Quadratic damping.
    pub quadratic: [f64; 3],
    /// Cubic damping.
    pub cubic: [f64; 3],
    /// Rudder arm, metres astern of the centre of gravity.
    pub rudder_arm_m: f64,
    /// Surge force range, N.
    pub surge_n: (f64, f64),
    /// Largest rudder (sway) force, N.
    pub rudder_n: f64,
    /// Yaw-rate limit, degrees per second.
    pub max_yaw_rate_dps: f64,
    /// Length and width, metres.
    pub dimensions: (f64, f64),
}

impl Default for TelemetronParams {
    fn default() -> Self {
        TelemetronParams {
            mass: [3980.0, 3980.0, 19703.0],
            linear: [50.0, 200.0, 1281.0],
            quadratic: [135.0, 2000.0, 0.0],
            cubic: [0.0, 0.0, 3224.0],
            rudder_arm_m: 4.0,
            surge_n: (-6550.0, 13100.0),
            rudder_n: 645.0,
            max_yaw_rate_dps: 15.0,
            dimensions: (8.0, 3.0),
        }
    }
}

impl TelemetronParams {
    /// The surge damping force at speed `u`.
    pub fn surge_drag(&self, u: f64) -> f64 {
        self.linear[0] * u + self.quadratic[0] * u.abs() * u + self.cubic[0] * u * u * u
    }

    /// The steady speed at full surge force.
    ///
    /// ```
    /// let p = sim::hulls::TelemetronParams::default();
    /// assert!((p.top_speed() - 9.667).abs() < 1e-3, "{}", p.top_speed());
    /// ```
    pub fn top_speed(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, 100.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.surge_drag(mid) < self.surge_n.1 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// The Telemetron's 3-DOF model with its course and speed autopilot.
///
/// Control: surge force = drag feed-forward at the desired speed plus `kp_u (u_d − u)`; desired
/// yaw rate `r_d = k_psi · (ψ_d − ψ)` within the yaw-rate limit; yaw moment = yaw-damping
/// feed-forward at `r_d` plus `kp_r (r_d − r)`, made by the rudder (`Y = −N / l_r`, limited).
#[derive(Debug, Clone, PartialEq)]
pub struct Telemetron {
    /// Parameters.
    pub params: TelemetronParams,
    /// State.
    pub state: ShipState,
    /// Guidance lookahead, metres.
    pub lookahead_m: f64,
    /// Heading gain, (rad/s) per rad.
    pub k_psi: f64,
    /// Surge speed gain, N per m/s.
    pub kp_u: f64,
    /// Yaw-rate gain, N m per rad/s.
    pub kp_r: f64,
    /// Desired speed and course when there is no plan.
    hold: (f64, f64),
}

impl Telemetron {
    /// At `state` with the default autopilot.
    pub fn new(params: TelemetronParams, state: ShipState) -> Telemetron {
        Telemetron {
            params,
            state,
            lookahead_m: 40.0,
            k_psi: 0.5,
            kp_u: 4000.0,
            kp_r: 20000.0,
            hold: (state.nu.x, state.heading),
        }
    }

    /// `ν̇` under surge force `x` and rudder force `y`.
    fn accel(&self, nu: &Vector3<f64>, x: f64, y: f64) -> Vector3<f64> {
        let p = &self.params;
        let (u, v, r) = (nu.x, nu.y, nu.z);
        let tau = Vector3::new(x, y, -p.rudder_arm_m * y);
        let coriolis = Vector3::new(-p.mass[1] * v * r, p.mass[0] * u * r, (p.mass[1] - p.mass[0]) * u * v);
        let d = |i: usize, w: f64| p.linear[i] * w + p.quadratic[i] * w.abs() * w + p.cubic[i] * w * w * w;
        let f = tau - coriolis - Vector3::new(d(0, u), d(1, v), d(2, r));
        Vector3::new(f.x / p.mass[0], f.y / p.mass[1], f.z / p.mass[2])
    }

    /// Advances `dt` with commanded forces (limited): RK4 on `ν`, trapezoidal heading and position.
    pub fn step_forces(&mut self, x: f64, y: f64, dt: f64) {
        let p = &self.params;
        let x = x.clamp(p.surge_n.0, p.surge_n.1);
        let y = y.clamp(-p.rudder_n, p.rudder_n);
        let nu0 = self.state.nu;
        let k1 = self.accel(&nu0, x, y);
        let k2 = self.accel(&(nu0 + k1 * (0.5 * dt)), x, y);
        let k3 = self.accel(&(nu0 + k2 * (0.5 * dt)), x, y);
        let k4 = self.accel(&(nu0 + k3 * dt), x, y);
        let mut nu1 = nu0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        let r_max = p.max_yaw_rate_dps.to_radians();
        nu1.z = nu1.z.clamp(-r_max, r_max);
        let v0 = self.state.velocity();
        self.state.heading = wrap_pi(self.state.heading + 0.5 * dt * (nu0.z + nu1.z));
        self.state.nu = nu1;
        self.state.position += (v0 + self.state.velocity()) * (0.5 * dt);
    }

    fn control(&self, course_d: f64, u_d: f64) -> (f64, f64) {
        let p = &self.params;
        let s = &self.state;
        let r_max = p.max_yaw_rate_dps.to_radians();
        let x = p.surge_drag(u_d) + self.kp_u * (u_d - s.nu.x);
        let r_d = (self.k_psi * wrap_pi(course_d - s.heading)).clamp(-r_max, r_max);
        let n = p.linear[2] * r_d + p.cubic[2] * r_d.powi(3) + self.kp_r * (r_d - s.nu.z);
        (x, -n / p.rudder_arm_m)
    }
}

impl Hull for Telemetron {
    fn state(&self) -> ShipState {
        self.state
    }

    fn step(&mut self, path: Option<&Path>, t: f64, dt: f64) {
        let (course, u_d) = match path {
            Some(path) => {
                let top = self.params.top_speed();
                guidance(self.state.position, self.state.heading, path, t, self.lookahead_m, 3.0, 0.2, top)
            }
            None => (self.hold.1, self.hold.0),
        };
        let (x, y) = self.control(course, u_d);
        self.step_forces(x, y, dt);
    }

    /// Top speed 9.67 m/s; the acceleration its spare surge force gives at
    /// [`CRUISE_FRACTION`] of it (0.89 m/s²); its 15 °/s yaw-rate limit.
    fn limits(&self) -> VesselLimits {
        let p = &self.params;
        let top = p.top_speed();
        let spare = p.surge_n.1 - p.surge_drag(CRUISE_FRACTION * top);
        VesselLimits {
            max_speed_mps: top,
            max_accel_mps2: spare / p.mass[0],
            max_yaw_rate_dps: p.max_yaw_rate_dps,
            ..Default::default()
        }
    }

    fn dimensions(&self) -> (f64, f64) {
        self.params.dimensions
    }
}

/// The first-order kinematic course/speed model (as in NTNU's COLAV simulator): the course and
/// the speed approach their desired values with time constants `T_χ` and `T_U`, the course no
/// faster than the yaw-rate limit, the speed within `[U_min, U_max]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematic {
    /// Position east/north, metres.
    pub position: Vector2<f64>,
    /// Course, radians clockwise from north.
    pub course: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Course time constant, seconds.
    pub t_chi_s: f64,
    /// Speed time constant, seconds.
    pub t_u_s: f64,
    /// Yaw-rate limit, degrees per second.
    pub max_yaw_rate_dps: f64,
    /// Speed range, m/s.
    pub speed_range: (f64, f64),
    /// Length and width, metres.
    pub dimensions: (f64, f64),
    /// Guidance lookahead, metres.
    pub lookahead_m: f64,
}

impl Kinematic {
    /// A 10 m/s-class boat (the Telemetron's size and yaw-rate limit, 0–15 m/s, `T_χ` 3 s,
    /// `T_U` 5 s) at `state`.
    pub fn new(state: ShipState) -> Kinematic {
        let v = state.velocity();
        Kinematic {
            position: state.position,
            course: if v.norm() > 1e-9 { v.x.atan2(v.y) } else { state.heading },
            speed: v.norm(),
            t_chi_s: 3.0,
            t_u_s: 5.0,
            max_yaw_rate_dps: 15.0,
            speed_range: (0.0, 15.0),
            dimensions: (8.0, 3.0),
            lookahead_m: 40.0,
        }
    }
}

impl Hull for Kinematic {
    fn state(&self) -> ShipState {
        ShipState { position: self.position, heading: self.course, nu: Vector3::new(self.speed, 0.0, 0.0) }
    }

    fn step(&mut self, path: Option<&Path>, t: f64, dt: f64) {
        let (lo, hi) = self.speed_range;
        let (course_d, u_d) = match path {
            Some(path) => guidance(self.position, self.course, path, t, self.lookahead_m, 2.0, 0.2, hi),
            None => (self.course, self.speed),
        };
        let r_max = self.max_yaw_rate_dps.to_radians();
        let before = Vector2::new(self.course.sin(), self.course.cos()) * self.speed;
        let chi_dot = (wrap_pi(course_d - self.course) / self.t_chi_s).clamp(-r_max, r_max);
        self.course = wrap_pi(self.course + chi_dot * dt);
        self.speed = (self.speed + (u_d.clamp(lo, hi) - self.speed) / self.t_u_s * dt).clamp(lo, hi);
        let after = Vector2::new(self.course.sin(), self.course.cos()) * self.speed;
        self.position += (before + after) * (0.5 * dt);
    }

    /// Its top speed and yaw-rate limit; as acceleration along the track, the rate at which it
    /// starts to close the gap from [`CRUISE_FRACTION`] of its top speed to the top,
    /// `(1 − f) U_max / T_U`.
    fn limits(&self) -> VesselLimits {
        let (_, hi) = self.speed_range;
        VesselLimits {
            max_speed_mps: hi,
            min_speed_mps: self.speed_range.0,
            max_accel_mps2: (1.0 - CRUISE_FRACTION) * hi / self.t_u_s,
            max_yaw_rate_dps: self.max_yaw_rate_dps,
            ..Default::default()
        }
    }

    fn dimensions(&self) -> (f64, f64) {
        self.dimensions
    }
}

/// The WAM-V: [`ThreeDof`](crate::vessel::ThreeDof) with its [`Autopilot`](crate::vessel::Autopilot).
#[derive(Debug, Clone, PartialEq)]
pub struct WamV {
    /// The 3-DOF model.
    pub model: crate::vessel::ThreeDof,
    /// Its autopilot.
    pub autopilot: crate::vessel::Autopilot,
}

impl Hull for WamV {
    fn state(&self) -> ShipState {
        self.model.state
    }

    fn step(&mut self, path: Option<&Path>, t: f64, dt: f64) {
        let cmd = path.map_or((0.0, 0.0), |p| self.autopilot.command(&self.model, p, t));
        self.model.step(cmd, dt);
    }

    fn limits(&self) -> VesselLimits {
        self.model.params.vessel_limits()
    }

    /// The WAM-V 16: 4.88 × 2.44 m.
    fn dimensions(&self) -> (f64, f64) {
        (4.88, 2.44)
    }
}
