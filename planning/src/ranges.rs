//! The input ranges a user can rely on (not the hull's limits: those are [`crate::vessel`]): every
//! number that enters the planner (a scenario field, a setting,
//! a problem) is checked against these before anything is allocated or optimised, and a value
//! outside them is an [`Error::Invalid`] naming the field, the value and the allowed range.
//!
//! They are wide enough for any surface-vessel problem (a map of 4096 × 4096 cells, a plan of 10,000
//! intervals, coordinates up to 10,000 km from the origin, speeds up to 150 m/s) and narrow enough
//! that nothing overflows: squared distances, whitened errors and the stretched risk fields all
//! stay finite, and the memory a plan asks for stays within about 1 GB.
//!
//! ```
//! use planning::ranges;
//! assert!(ranges::check("planner.total_time_s", 100.0, ranges::TOTAL_TIME_S, "s").is_ok());
//! let e = ranges::check("planner.total_time_s", 1e-300, ranges::TOTAL_TIME_S, "s").unwrap_err();
//! assert_eq!(e.to_string(), "planner.total_time_s: 1e-300 s is outside the allowed range [0.001, 1e6] s");
//! ```

use crate::Error;
use factorgraph::noise::number;

/// Most cells of a map (4096²): the grid, the signed distance field and its transform's scratch
/// take about 25 bytes a cell, so at most about 0.4 GB.
pub const MAX_MAP_CELLS: usize = 1 << 24;
/// Cell size, metres.
pub const CELL_M: (f64, f64) = (1e-3, 1e4);
/// Any coordinate (map origin and extent, start, goal, targets, shapes), metres from the origin:
/// 10,000 km (use a local frame: the planner's frame is flat).
pub const COORDINATE_M: (f64, f64) = (-1e7, 1e7);
/// A fairway's width, metres (a narrow channel is tens of metres, a traffic lane a few kilometres).
pub const FAIRWAY_WIDTH_M: (f64, f64) = (1.0, 1e5);
/// Most vertices of all polygons of a map together, and most shapes.
pub const MAX_SHAPE_VERTICES: usize = 100_000;
/// Intervals of a plan.
pub const INTERVALS: (usize, usize) = (1, 10_000);
/// GP-interpolated obstacle checks per interval.
pub const INTERPOLATION_POINTS: (usize, usize) = (0, 100);
/// Points per interval of the dense output trajectory.
pub const DENSE_POINTS_PER_INTERVAL: (usize, usize) = (1, 1000);
/// Most obstacle-checked states of a plan (`intervals × (interpolation_points + 1)`) and most dense
/// points (`intervals × dense_points_per_interval`), each about 100 bytes per target or less.
pub const MAX_PLAN_STATES: usize = 1_000_000;
/// Most risk fields of a plan (obstacle-checked states × targets, about 100 bytes each).
pub const MAX_RISK_FIELDS: usize = 10_000_000;
/// Duration of a plan, seconds.
pub const TOTAL_TIME_S: (f64, f64) = (1e-3, 1e6);
/// Any standard deviation of a likelihood or prior (the factor graph's noise-model range).
pub const SIGMA: (f64, f64) = factorgraph::NoiseModel::SIGMA_RANGE;
/// The GP's power-spectral density `Qc`.
pub const QC: (f64, f64) = (1e-9, 1e9);
/// Distances of the hull and the safety margin (safety distance, circle radii and offsets), metres.
pub const HULL_M: (f64, f64) = (0.0, 1e4);
/// Any speed (own start and goal velocity components, targets), m/s.
pub const SPEED_MPS: (f64, f64) = (0.0, 150.0);
/// Each dimension of a target (length, width, AIS A–D), metres.
pub const TARGET_DIMENSION_M: (f64, f64) = (0.0, 1000.0);
/// Most targets in one problem.
pub const MAX_TARGETS: usize = 1000;
/// Levenberg-Marquardt iterations of a plan.
pub const LM_ITERATIONS: (usize, usize) = (1, 10_000);
/// The dynamic model's `ζ` (safe radius over half of length plus width).
pub const ZETA: (f64, f64) = (1e-3, 100.0);
/// The dynamic model's `a` (the base of the speed stretch).
pub const STRETCH_A: (f64, f64) = (1e-3, 100.0);
/// The dynamic model's `η` and `b` (the stretch's linear and exponential rates, per m/s).
pub const STRETCH_RATE: (f64, f64) = (0.0, 10.0);
/// The dynamic model's prediction growth, m/s.
pub const GROWTH_MPS: (f64, f64) = (0.0, 100.0);

/// `v` if it lies in `[lo, hi]` (so is finite), else an error naming the field, the value, the
/// range and the unit.
pub fn check(field: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64, Error> {
    if v >= lo && v <= hi {
        return Ok(v);
    }
    let u = if unit.is_empty() { String::new() } else { format!(" {unit}") };
    Err(Error::invalid(
        field,
        format!("{}{u} is outside the allowed range [{}, {}]{u}", number(v), number(lo), number(hi)),
    ))
}

/// `v` if it lies in `[lo, hi]`, else an error naming the field and the range.
pub fn check_count(field: &str, v: usize, (lo, hi): (usize, usize)) -> Result<usize, Error> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("{v} is outside the allowed range [{lo}, {hi}]")))
    }
}

/// `a × b`, an error naming `what` if it exceeds `max` (checked: no wrap-around).
pub fn check_product(what: &str, a: usize, b: usize, max: usize) -> Result<usize, Error> {
    match a.checked_mul(b) {
        Some(n) if n <= max => Ok(n),
        _ => Err(Error::invalid(what, format!("{a} × {b} is more than the limit of {max}"))),
    }
}
