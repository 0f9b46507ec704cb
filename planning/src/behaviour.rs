//! How a scenario's targets move beyond their state at the start, for simulations (`sim` flies
//! them: `sim::target::Behaved`; a planner sees only what AIS gives, the course and speed now). A
//! target may change course and speed at given times, follow a route of waypoints at its speed, and act on the own ship by
//! the rules (a give-way vessel altering to starboard at a stated range) or against them.
//!
//! ```toml
//! [[targets]]
//! x_m = 800.0
//! y_m = 0.0
//! speed_mps = 4.0
//! course_deg = 270.0
//! length_m = 30.0
//! width_m = 8.0
//! changes = [{ at_s = 120.0, course_deg = 240.0, speed_mps = 3.0 }]   # or route_m = [[x, y], ...]
//! reaction = { range_m = 1000.0, turn_deg = 35.0 }                     # to starboard; negative: to port
//! ```

use nalgebra::Vector2;

/// A course and speed a target takes at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Deserialize), serde(deny_unknown_fields))]
pub struct CourseChange {
    /// When, seconds from the start.
    pub at_s: f64,
    /// The new course, degrees clockwise from north.
    pub course_deg: f64,
    /// The new speed over ground, m/s.
    pub speed_mps: f64,
}

/// A target's own action for the own ship: once the own ship is within `range_m` and ahead of its
/// beam, it turns `turn_deg` (positive: to starboard, as rules 14-16 ask of it; negative: to port,
/// the wrong thing) and holds that course until the own ship is abaft its beam and opening, then
/// resumes its course or route.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Deserialize), serde(deny_unknown_fields))]
pub struct Reaction {
    /// The range at which it acts, metres.
    pub range_m: f64,
    /// Its alteration, degrees (positive: to starboard).
    pub turn_deg: f64,
}

/// How one target moves (module docs); the default holds its course and speed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TargetBehaviour {
    /// Course and speed changes, by time.
    pub changes: Vec<CourseChange>,
    /// Waypoints it steers for in turn at its speed, metres (after the last it holds its course).
    pub route: Vec<Vector2<f64>>,
    /// Its action for the own ship, if it takes one.
    pub reaction: Option<Reaction>,
}

impl TargetBehaviour {
    /// Whether it only ever holds its course and speed.
    pub fn is_constant(&self) -> bool {
        self.changes.is_empty() && self.route.is_empty() && self.reaction.is_none()
    }
}
