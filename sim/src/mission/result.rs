//! What a mission measured: its log and the numbers taken from it.

use nalgebra::Vector2;

/// One logged instant.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// Mission time, seconds.
    pub t: f64,
    /// Own position, metres.
    pub own: Vector2<f64>,
    /// Own velocity over ground, east/north m/s.
    pub velocity: Vector2<f64>,
    /// Own heading, degrees clockwise from north.
    pub heading_deg: f64,
    /// Own speed over ground, m/s.
    pub speed_mps: f64,
    /// Each target's true position.
    pub targets: Vec<Vector2<f64>>,
    /// Targets in the picture the planner had.
    pub seen: usize,
}

/// What a mission did, measured from its log.
#[derive(Debug, Clone)]
pub struct MissionResult {
    /// Within the goal tolerance before the time limit.
    pub reached_goal: bool,
    /// The goal tolerance used, metres.
    pub goal_tolerance_m: f64,
    /// The two hulls touched (module docs).
    pub collided: bool,
    /// Smallest hull-to-hull gap to any target, metres (0 on contact).
    pub min_hull_separation_m: f64,
    /// Smallest distance to any target, time-aligned, metres.
    pub min_separation_m: f64,
    /// Smallest separation over that target's safe radius.
    pub min_separation_over_r: f64,
    /// Distance sailed, metres.
    pub path_length_m: f64,
    /// Time to the goal (or to the limit), seconds.
    pub mission_time_s: f64,
    /// Wall-clock latency of every replan, milliseconds.
    pub replan_latency_ms: Vec<f64>,
    /// The longest plan's duration, seconds (at most [`MissionSettings::horizon_s`](super::MissionSettings::horizon_s)).
    pub max_plan_horizon_s: f64,
    /// Replans that failed (the ship kept the previous plan).
    pub failed_replans: usize,
    /// When each target first entered the picture, seconds (`None`: never).
    pub first_seen_s: Vec<Option<f64>>,
    /// The first replan at or after each target entered the picture, seconds.
    pub first_replan_after_seen_s: Vec<Option<f64>>,
    /// Smallest clearance to land, metres.
    pub min_clearance_m: f64,
    /// The log.
    pub log: Vec<LogRow>,
    /// AIS decoder counts (AIS picture only).
    pub ais: Option<crate::ais::AisStats>,
}

impl MissionResult {
    /// `(p50, p99, max)` of the replan latency, milliseconds.
    pub fn latency_summary(&self) -> (f64, f64, f64) {
        let mut v = self.replan_latency_ms.clone();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return (0.0, 0.0, 0.0);
        }
        let q = |p: f64| v[((v.len() as f64 * p).ceil() as usize).clamp(1, v.len()) - 1];
        (q(0.5), q(0.99), v[v.len() - 1])
    }
}
