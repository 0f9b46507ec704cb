//! The WAM-V 16: a 3-DOF manoeuvring model of a catamaran with two fixed thrusters, and its
//! line-of-sight autopilot.
//!
//! Dynamics (Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, eq. 6.2 in
//! 3 DOF with a diagonal inertia): `M ν̇ + C(ν) ν + D(ν) ν = τ` with `M = diag(m − X_u̇, m − Y_v̇,
//! I_z − N_ṙ)`, `C(ν)ν = (−m₂₂ v r, m₁₁ u r, (m₂₂ − m₁₁) u v)` and linear plus quadratic damping
//! `D(ν)ν = (X_u u + X_uu |u| u, Y_v v + Y_vv |v| v, N_r r + N_rr |r| r)`. Two fixed thrusters
//! `±l` to port and starboard give `τ = (T_p + T_s, 0, l (T_p − T_s))` (the port thruster pushing
//! harder turns the bow to starboard), each limited in force and in rate of change.

use nalgebra::{Vector2, Vector3};
use planning::vessel::VesselLimits;

use super::{CRUISE_FRACTION, Hull, Path, ShipState, wrap_pi};

/// The 3-DOF model's parameters. The defaults are the WAM-V 16 of the Virtual RobotX simulator
/// (VRX, `wamv_gazebo` dynamics and thruster plugins; Bingham et al. 2019, "Toward maritime robotic
/// simulation in Gazebo", OCEANS), the platform the paper's Gazebo mission used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreeDofParams {
    /// Mass, kg (VRX: 180).
    pub mass_kg: f64,
    /// Yaw moment of inertia, kg m² (VRX: 446).
    pub inertia_z: f64,
    /// Added masses `−X_u̇`, `−Y_v̇` (kg) and `−N_ṙ` (kg m²) (VRX: 0; kept as parameters).
    pub added: [f64; 3],
    /// Linear damping `X_u`, `Y_v` (N s/m), `N_r` (N m s) (VRX: 51.3, 40, 400).
    pub linear: [f64; 3],
    /// Quadratic damping `X_uu`, `Y_vv` (N s²/m²), `N_rr` (N m s²) (VRX: 72.4, 0, 0).
    pub quadratic: [f64; 3],
    /// Thrusters' lateral offset from the centre line, metres (VRX: 1.03).
    pub thruster_offset_m: f64,
    /// Largest forward and reverse thrust per thruster, N (VRX: 250 and 100).
    pub max_thrust_n: (f64, f64),
    /// Largest change of thrust per second, N/s (an engine and propeller's spin-up; ours: full
    /// forward thrust in one second).
    pub thrust_rate_n_per_s: f64,
}

impl Default for ThreeDofParams {
    fn default() -> Self {
        ThreeDofParams {
            mass_kg: 180.0,
            inertia_z: 446.0,
            added: [0.0; 3],
            linear: [51.3, 40.0, 400.0],
            quadratic: [72.4, 0.0, 0.0],
            thruster_offset_m: 1.03,
            max_thrust_n: (250.0, 100.0),
            thrust_rate_n_per_s: 250.0,
        }
    }
}

impl ThreeDofParams {
    /// The steady surge speed at a total forward thrust `t_n` (N): `X_u u + X_uu u² = T`.
    ///
    /// ```
    /// let p = sim::own_ship::ThreeDofParams::default();
    /// let u = p.steady_speed(500.0);
    /// assert!((p.linear[0] * u + p.quadratic[0] * u * u - 500.0).abs() < 1e-9);
    /// ```
    pub fn steady_speed(&self, t_n: f64) -> f64 {
        let (a, b) = (self.quadratic[0], self.linear[0]);
        if a > 0.0 { (-b + (b * b + 4.0 * a * t_n).sqrt()) / (2.0 * a) } else { t_n / b }
    }

    /// The top speed at full forward thrust on both thrusters.
    pub fn top_speed(&self) -> f64 {
        self.steady_speed(2.0 * self.max_thrust_n.0)
    }

    /// What this hull can do, for the planner: its top speed; the acceleration its spare thrust
    /// gives at [`CRUISE_FRACTION`] of it (`(2 T_max − D(u)) / m`); and the yaw rate the thrust
    /// difference left at that speed holds against the yaw damping (the autopilot gives the turn
    /// priority, so at cruise the difference is what the surge leaves: `N = 2 l min(T_max − D/2,
    /// D/2 + T_rev)`, `N_r r + N_rr r² = N`).
    ///
    /// ```
    /// let l = sim::own_ship::ThreeDofParams::default().vessel_limits();
    /// assert!((l.max_speed_mps - 2.30).abs() < 0.01);
    /// assert!(l.max_accel_mps2 > 0.5 && l.max_accel_mps2 < 1.0, "{}", l.max_accel_mps2);
    /// assert!(l.max_yaw_rate_dps > 10.0 && l.max_yaw_rate_dps < 30.0, "{}", l.max_yaw_rate_dps);
    /// ```
    pub fn vessel_limits(&self) -> planning::vessel::VesselLimits {
        let top = self.top_speed();
        let u = CRUISE_FRACTION * top;
        let drag = self.linear[0] * u + self.quadratic[0] * u * u;
        let (fwd, rev) = self.max_thrust_n;
        let accel = (2.0 * fwd - drag) / (self.mass_kg + self.added[0]);
        let diff = (fwd - drag / 2.0).min(drag / 2.0 + rev).max(0.0);
        let moment = 2.0 * self.thruster_offset_m * diff;
        let (a, b) = (self.quadratic[2], self.linear[2]);
        let r = if a > 0.0 { (-b + (b * b + 4.0 * a * moment).sqrt()) / (2.0 * a) } else { moment / b };
        planning::vessel::VesselLimits {
            max_speed_mps: top,
            max_accel_mps2: accel,
            max_yaw_rate_dps: r.to_degrees(),
            ..Default::default()
        }
    }
}

/// The 3-DOF model with its thrusters' current forces `(port, starboard)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreeDof {
    /// Parameters.
    pub params: ThreeDofParams,
    /// State.
    pub state: ShipState,
    /// Current thrust, port and starboard, N.
    pub thrust: (f64, f64),
}

impl ThreeDof {
    /// The model at `state` with thrust balancing its current surge speed.
    pub fn new(params: ThreeDofParams, state: ShipState) -> ThreeDof {
        let u = state.nu.x;
        let half = 0.5 * (params.linear[0] * u + params.quadratic[0] * u.abs() * u);
        ThreeDof { params, state, thrust: (half, half) }
    }

    /// `ν̇` at body velocities `nu` under thrust `(port, starboard)`.
    fn accel(&self, nu: &Vector3<f64>, thrust: (f64, f64)) -> Vector3<f64> {
        let p = &self.params;
        let m = [p.mass_kg + p.added[0], p.mass_kg + p.added[1], p.inertia_z + p.added[2]];
        let (u, v, r) = (nu.x, nu.y, nu.z);
        let tau = Vector3::new(thrust.0 + thrust.1, 0.0, p.thruster_offset_m * (thrust.0 - thrust.1));
        let coriolis = Vector3::new(-m[1] * v * r, m[0] * u * r, (m[1] - m[0]) * u * v);
        let damping = Vector3::new(
            p.linear[0] * u + p.quadratic[0] * u.abs() * u,
            p.linear[1] * v + p.quadratic[1] * v.abs() * v,
            p.linear[2] * r + p.quadratic[2] * r.abs() * r,
        );
        let f = tau - coriolis - damping;
        Vector3::new(f.x / m[0], f.y / m[1], f.z / m[2])
    }

    /// Advances `dt` seconds with commanded thrusts `(port, starboard)` (N), limited in force and
    /// rate; fourth-order Runge-Kutta on the body velocities, the heading and the position by the
    /// trapezoidal rule.
    pub fn step(&mut self, command: (f64, f64), dt: f64) {
        let p = &self.params;
        let limit = |now: f64, want: f64| {
            let want = want.clamp(-p.max_thrust_n.1, p.max_thrust_n.0);
            let max_change = p.thrust_rate_n_per_s * dt;
            now + (want - now).clamp(-max_change, max_change)
        };
        self.thrust = (limit(self.thrust.0, command.0), limit(self.thrust.1, command.1));
        let th = self.thrust;
        let nu0 = self.state.nu;
        let k1 = self.accel(&nu0, th);
        let k2 = self.accel(&(nu0 + k1 * (0.5 * dt)), th);
        let k3 = self.accel(&(nu0 + k2 * (0.5 * dt)), th);
        let k4 = self.accel(&(nu0 + k3 * dt), th);
        let nu1 = nu0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        let v0 = self.state.velocity();
        self.state.heading = wrap_pi(self.state.heading + 0.5 * dt * (nu0.z + nu1.z));
        self.state.nu = nu1;
        // trapezoidal position update with the world velocities at both ends
        self.state.position += (v0 + self.state.velocity()) * (0.5 * dt);
    }
}

/// Line-of-sight guidance and the speed and heading controllers of the 3-DOF model.
///
/// Guidance (Fossen 2011, §10.3.2, lookahead-based LOS): the path is the planned trajectory's
/// dense polyline; the desired heading points at the aim point `Δ` metres along the path from the
/// point of it closest to the ship (no sideslip compensation: with the WAM-V's light sway damping,
/// feeding the sideslip back made the loop oscillate). The desired speed is the plan's speed
/// `lead_s` ahead of now (a plan made from the ship's own state starts at its own speed) plus
/// `k_along` times how far the ship lags the plan's position for now (it keeps the schedule the
/// separations were planned for).
///
/// Control: surge force = feed-forward of the damping at the desired speed plus `kp_u (u_d − u)`;
/// yaw moment = `kp_psi (ψ_d − ψ) − kd_psi r`; the thrusters get the difference the moment needs
/// first and the common thrust the surge needs from what is left (at full speed a turn slows it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Autopilot {
    /// Lookahead distance, metres.
    pub lookahead_m: f64,
    /// Gain on the along-track lag, 1/s.
    pub k_along: f64,
    /// How far ahead in the plan the desired speed is read, seconds.
    pub lead_s: f64,
    /// Surge speed gain, N per m/s.
    pub kp_u: f64,
    /// Heading gain, N m per rad.
    pub kp_psi: f64,
    /// Yaw-rate damping gain, N m per rad/s.
    pub kd_psi: f64,
}

impl Default for Autopilot {
    /// `Δ` = 12 m (2.5 WAM-V lengths), `kp_psi` = 2500 N m/rad (the differential thrust saturates
    /// beyond about 8° of heading error), `kd_psi` = 1000 N m s/rad (how they were chosen:
    /// docs/DESIGN.md, "Measured choices").
    fn default() -> Self {
        Autopilot { lookahead_m: 12.0, k_along: 0.3, lead_s: 2.0, kp_u: 300.0, kp_psi: 2500.0, kd_psi: 1000.0 }
    }
}

impl Autopilot {
    /// Thrust commands `(port, starboard)` to follow `path` (`(t, position, velocity)` samples of the
    /// plan, increasing `t`) at time `t` from `model`'s state: [`guide`](Self::guide), then
    /// [`control`](Self::control).
    pub fn command(&self, model: &ThreeDof, path: &[(f64, Vector2<f64>, Vector2<f64>)], t: f64) -> (f64, f64) {
        if path.len() < 2 {
            return (0.0, 0.0);
        }
        let (psi_d, u_d) = self.guide(model, path, t);
        self.control(model, psi_d, u_d)
    }

    /// The guidance's desired heading (rad) and speed (m/s) to follow `path` at time `t`.
    pub fn guide(&self, model: &ThreeDof, path: &[(f64, Vector2<f64>, Vector2<f64>)], t: f64) -> (f64, f64) {
        let s = &model.state;
        crate::own_ship::guidance(
            s.position,
            s.heading,
            path,
            t,
            self.lookahead_m,
            self.lead_s,
            self.k_along,
            model.params.top_speed(),
        )
    }

    /// Thrust commands `(port, starboard)` that steer `model` to heading `psi_d` (rad) and drive it
    /// at `u_d` (m/s).
    pub fn control(&self, model: &ThreeDof, psi_d: f64, u_d: f64) -> (f64, f64) {
        let (s, p) = (&model.state, &model.params);
        let u = s.nu.x;
        let surge = p.linear[0] * u_d + p.quadratic[0] * u_d.abs() * u_d + self.kp_u * (u_d - u);
        let yaw = self.kp_psi * wrap_pi(psi_d - s.heading) - self.kd_psi * s.nu.z;
        // allocation with the turn first: the thrust difference the yaw moment needs, then as much
        // common thrust for the surge as both thrusters still have
        let (fwd, rev) = p.max_thrust_n;
        let diff = (yaw / (2.0 * p.thruster_offset_m)).clamp(-(fwd + rev) / 2.0, (fwd + rev) / 2.0);
        let common = (0.5 * surge).clamp(-rev + diff.abs(), fwd - diff.abs());
        (common + diff, common - diff)
    }
}

/// The WAM-V: [`ThreeDof`](crate::own_ship::ThreeDof) with its [`Autopilot`](crate::own_ship::Autopilot).
#[derive(Debug, Clone, PartialEq)]
pub struct WamV {
    /// The 3-DOF model.
    pub model: crate::own_ship::ThreeDof,
    /// Its autopilot.
    pub autopilot: crate::own_ship::Autopilot,
}

impl Hull for WamV {
    fn state(&self) -> ShipState {
        self.model.state
    }

    fn order(&self, path: &Path, t: f64) -> (f64, f64) {
        self.autopilot.guide(&self.model, path, t)
    }

    /// No order: no thrust.
    fn step_order(&mut self, order: Option<(f64, f64)>, dt: f64) {
        let cmd = order.map_or((0.0, 0.0), |(psi_d, u_d)| self.autopilot.control(&self.model, psi_d, u_d));
        self.model.step(cmd, dt);
    }

    /// The plan's path through [`Autopilot::command`] (no thrust on a path of fewer than two
    /// samples).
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
