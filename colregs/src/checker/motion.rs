//! How a target moved during a run, as the checker judges it: at constant velocity (a scenario's
//! target) or as recorded (an AIS track).

use nalgebra::Vector2;
use planning::dynamic::{Target, TargetSize};

use crate::encounter::bearing_deg;

/// One recorded state of a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Seconds on the run's clock.
    pub t_s: f64,
    /// Where it was, metres (local frame).
    pub position: Vector2<f64>,
    /// Its velocity over ground, m/s.
    pub velocity: Vector2<f64>,
}

/// A target's motion over the run.
///
/// ```
/// use colregs::checker::{Motion, TrackSample};
/// use nalgebra::Vector2;
/// use planning::dynamic::TargetSize;
/// let s = |t: f64, x: f64| TrackSample { t_s: t, position: Vector2::new(x, 0.0), velocity: Vector2::new(1.0, 0.0) };
/// let m = Motion::Recorded { size: TargetSize::LengthWidth { length: 6.0, width: 3.0 }, samples: vec![s(0.0, 0.0), s(10.0, 10.0)] };
/// assert_eq!(m.position(5.0), Vector2::new(5.0, 0.0)); // between reports: linear
/// assert_eq!(m.position(12.0), Vector2::new(12.0, 0.0)); // after the last: dead-reckoned
/// assert_eq!(m.at(5.0).course_deg, 90.0);
/// let none = Motion::Recorded { size: TargetSize::LengthWidth { length: 6.0, width: 3.0 }, samples: vec![] };
/// assert_eq!((none.position(3.0), none.at(3.0).speed_mps), (Vector2::zeros(), 0.0)); // no panic
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// At constant velocity from its state at `t = 0`.
    Constant(Target),
    /// As recorded: samples in time order (without any, at rest at the origin). Between two samples the position is
    /// interpolated linearly and the velocity is the earlier one's; before the first and after the
    /// last the nearest sample is dead-reckoned.
    Recorded {
        /// Its size.
        size: TargetSize,
        /// The recorded states.
        samples: Vec<TrackSample>,
    },
}

impl Motion {
    /// Where it is at time `t`.
    pub fn position(&self, t: f64) -> Vector2<f64> {
        self.track().at(t)
    }

    /// The target at time `t`: its position, course and speed then, and its size.
    pub fn at(&self, t: f64) -> Target {
        self.track().target_at(t)
    }

    /// Whether it never moves (no track to cross ahead of).
    pub fn at_rest(&self) -> bool {
        match self {
            Motion::Constant(tg) => tg.speed_mps <= 0.0,
            Motion::Recorded { samples, .. } => samples.iter().all(|s| s.velocity.norm() == 0.0),
        }
    }

    /// Its position as a function of time, ready to be sampled often (a constant velocity's sine
    /// and cosine taken once).
    pub(super) fn track(&self) -> Track<'_> {
        match self {
            Motion::Constant(tg) => Track::Constant { target: tg, v: tg.velocity() },
            Motion::Recorded { size, samples } => Track::Recorded { size: *size, samples },
        }
    }
}

/// The last sample at or before `t` (the first one before them all; at rest at the origin without
/// any, as [`Track::at`] places it).
fn sample_before(samples: &[TrackSample], t: f64) -> TrackSample {
    let k = samples.partition_point(|s| s.t_s <= t);
    samples.get(k.saturating_sub(1)).copied().unwrap_or(TrackSample {
        t_s: t,
        position: Vector2::zeros(),
        velocity: Vector2::zeros(),
    })
}

/// [`Motion::track`].
pub(super) enum Track<'a> {
    Constant { target: &'a Target, v: Vector2<f64> },
    Recorded { size: TargetSize, samples: &'a [TrackSample] },
}

impl Track<'_> {
    /// The target at `t` (position, course, speed and size).
    pub(super) fn target_at(&self, t: f64) -> Target {
        match self {
            Track::Constant { target, .. } => Target { position: self.at(t), ..**target },
            Track::Recorded { size, samples } => {
                let v = sample_before(samples, t).velocity;
                let course = if v.norm() > 0.0 { bearing_deg(Vector2::zeros(), v) } else { 0.0 };
                Target { position: self.at(t), speed_mps: v.norm(), course_deg: course, size: *size }
            }
        }
    }

    /// The position at `t`.
    pub(super) fn at(&self, t: f64) -> Vector2<f64> {
        match self {
            Track::Constant { target, v } => target.position + v * t,
            Track::Recorded { samples, .. } => {
                let k = samples.partition_point(|s| s.t_s <= t);
                match (k.checked_sub(1).map(|i| samples[i]), samples.get(k)) {
                    (Some(a), Some(b)) if b.t_s > a.t_s => {
                        a.position + (b.position - a.position) * ((t - a.t_s) / (b.t_s - a.t_s))
                    }
                    (Some(a), _) => a.position + a.velocity * (t - a.t_s),
                    (None, Some(b)) => b.position + b.velocity * (t - b.t_s),
                    (None, None) => Vector2::zeros(),
                }
            }
        }
    }
}
