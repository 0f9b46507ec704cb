//! Target vessels in a simulation: constant velocity, or scripted course and speed changes at given
//! times. The [`TargetModel`] trait sees the own ship at every step, so a reactive target (one that
//! gives way, say) can be added without touching the mission loop.

use planning::dynamic::Target;

use crate::own_ship::ShipState;

/// A simulated target vessel.
pub trait TargetModel: Send {
    /// Advances from `t` to `t + dt` seconds; `own` is the own ship at `t`.
    fn step(&mut self, t: f64, dt: f64, own: &ShipState);
    /// The target now, as the planner would see it with a perfect picture.
    fn now(&self) -> Target;
}

/// A course and speed change at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    /// When, seconds from the start.
    pub at_s: f64,
    /// New speed over ground, m/s.
    pub speed_mps: f64,
    /// New course, degrees clockwise from north.
    pub course_deg: f64,
}

/// A target that holds its course and speed between scripted changes (none: constant velocity).
///
/// ```
/// use sim::target::{Change, Scripted, TargetModel};
/// use planning::dynamic::{Target, TargetSize};
/// use nalgebra::Vector2;
/// let t = Target { position: Vector2::zeros(), speed_mps: 2.0, course_deg: 0.0,
///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
/// let mut s = Scripted::new(t, vec![Change { at_s: 5.0, speed_mps: 1.0, course_deg: 90.0 }]);
/// let own = sim::own_ship::ShipState::new(Vector2::new(100.0, 0.0), Vector2::zeros());
/// for k in 0..100 { s.step(k as f64 * 0.1, 0.1, &own); }
/// let p = s.now().position;
/// assert!((p.y - 10.0).abs() < 1e-9 && (p.x - 5.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scripted {
    target: Target,
    changes: Vec<Change>,
    next: usize,
}

impl Scripted {
    /// `target` at time 0, then `changes` (sorted by time here).
    pub fn new(target: Target, mut changes: Vec<Change>) -> Scripted {
        changes.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Scripted { target, changes, next: 0 }
    }
}

impl TargetModel for Scripted {
    fn step(&mut self, t: f64, dt: f64, _own: &ShipState) {
        let mut t = t;
        let end = t + dt;
        // integrate piecewise, switching exactly at change times
        while let Some(c) = self.changes.get(self.next).copied() {
            if c.at_s > end {
                break;
            }
            let h = (c.at_s - t).max(0.0);
            self.target.position += self.target.velocity() * h;
            t += h;
            self.target.speed_mps = c.speed_mps;
            self.target.course_deg = c.course_deg;
            self.next += 1;
        }
        self.target.position += self.target.velocity() * (end - t);
    }

    fn now(&self) -> Target {
        self.target
    }
}
