//! NTNU's Telemetron: a 10 m/s planing boat (8 × 3 m) as a 3-DOF surge–sway–yaw model with a
//! rudder, following a plan with line-of-sight guidance ([`super::guidance`]).
//!
//! The Telemetron's parameters are those of NTNU's open COLAV simulator (`TelemetronParams`, from
//! the project's `data/vessels/README.md`): `M = diag(3980, 3980, 19703)` (no added mass), linear
//! damping `diag(50, 200, 1281)`, quadratic `diag(135, 2000, 0)`, cubic `diag(0, 0, 3224)`, a surge
//! force in `[−6550, 13100]` N and a rudder (sway) force in `[−645, 645]` N acting `l_r = 4` m
//! astern (yaw moment `N = −l_r Y`), a yaw-rate limit of 15 °/s. With these numbers its top speed
//! is 9.67 m/s (`50 u + 135 u² = 13100`), a little under the 10 m/s of NTNU's Imazu runs.

use nalgebra::Vector3;
use planning::vessel::VesselLimits;

use super::{CRUISE_FRACTION, Hull, Path, ShipState, guidance, wrap_pi};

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
    /// let p = sim::own_ship::TelemetronParams::default();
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

    fn order(&self, path: &Path, t: f64) -> (f64, f64) {
        let top = self.params.top_speed();
        guidance(self.state.position, self.state.heading, path, t, self.lookahead_m, 3.0, 0.2, top)
    }

    fn step_order(&mut self, order: Option<(f64, f64)>, dt: f64) {
        let (course, u_d) = order.unwrap_or((self.hold.1, self.hold.0));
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
