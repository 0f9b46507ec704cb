//! A first-order kinematic course/speed model: the hull turns and accelerates towards the
//! guidance's orders at bounded rates.

use nalgebra::{Vector2, Vector3};
use planning::vessel::VesselLimits;

use super::{CRUISE_FRACTION, Hull, Path, ShipState, guidance, wrap_pi};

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

    fn order(&self, path: &Path, t: f64) -> (f64, f64) {
        guidance(self.position, self.course, path, t, self.lookahead_m, 2.0, 0.2, self.speed_range.1)
    }

    fn step_order(&mut self, order: Option<(f64, f64)>, dt: f64) {
        let (lo, hi) = self.speed_range;
        let (course_d, u_d) = order.unwrap_or((self.course, self.speed));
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
