//! # planning
//!
//! Maps ([`map`]), signed distance fields ([`sdf`]), the hull and the static-obstacle factor
//! ([`obstacle`]), the paper's dynamic-obstacle model and factor ([`dynamic`]), both stacked per GP
//! interval ([`interval`]), the own hull's limits as factors ([`vessel`]), the D-GPMP2 planner
//! ([`planner`]) with its multi-start ([`homotopy`]) and routes through the water ([`route`]),
//! positions in latitude and longitude ([`geodesy`]), land from GeoJSON coastlines (`coastline`, feature `geojson`), narrow channels and traffic lanes ([`fairway`]), scenario files (`scenario`, feature
//! `scenario`), benchmark suites ([`suite`]) and plots (`plot`, feature `plot`) for surface vessels;
//! every input is checked against [`ranges`]; [`rng`] has the seeded random numbers. Frame: x east, y north, metres, seconds; states
//! `[x, y, vx, vy]` ([`state`] names their parts).
//!
//! Features (both on by default): `plot` (plotters and a font), `scenario` (TOML files through serde
//! and toml, `image` for maps from PNG/PGM and `geojson` for vector coastlines). A solver-only user sets `default-features = false`
//! and builds only `factorgraph`, `gp`, nalgebra, thiserror and `rand_xoshiro` beside this crate.
//!
//! Around an island, past a ship crossing from starboard (a TOML scenario file says the same with
//! `planning::scenario::Scenario::load`):
//!
//! ```
//! use std::sync::Arc;
//! use nalgebra::{Vector2, Vector4};
//! use planning::dynamic::{Target, TargetSize};
//! use planning::map::{OccupancyGrid, Shape};
//! use planning::planner::{Planner, PlannerSettings, Problem};
//! use planning::sdf::SignedDistanceField;
//! let island = Shape::Circle { centre: Vector2::new(100.0, 60.0), radius: 15.0 };
//! let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 200, 200, &[island])?;
//! let ship = Target { position: Vector2::new(170.0, 100.0), speed_mps: 2.0, course_deg: 270.0,
//!                     size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
//! let problem = Problem {
//!     sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
//!     body: Default::default(),
//!     start: Vector4::new(100.0, 10.0, 0.0, 2.0),
//!     goal: Vector4::new(100.0, 190.0, 0.0, 2.0),
//!     targets: vec![ship],
//! };
//! let settings = PlannerSettings { total_time_s: 90.0, safety_distance_m: 5.0, ..Default::default() };
//! let plan = Planner::new(settings)?.plan(&problem, None)?;
//! assert!(plan.min_clearance_m > 0.0, "the plan keeps off the island");
//! println!("{:.1} m, clearance {:.1} m", plan.path_length_m, plan.min_clearance_m);
//! # Ok::<(), planning::Error>(())
//! ```

#![warn(missing_docs)]

pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod behaviour;
#[cfg(feature = "geojson")]
pub mod coastline;
pub mod dynamic;
pub mod fairway;
pub mod geodesy;
pub mod homotopy;
pub mod interval;
pub mod map;
pub mod obstacle;
pub mod planner;
#[cfg(feature = "plot")]
pub mod plot;
pub mod ranges;
pub mod rng;
pub mod route;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod sdf;
pub mod state;
pub mod suite;
pub mod vessel;

/// Errors from maps, scenarios and planning; each names what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A value of a scenario or a setting is not acceptable.
    #[error("{field}: {message}")]
    Invalid {
        /// The field or option, as written in the file or on the command line.
        field: String,
        /// What is wrong with it and what is allowed.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A scenario file does not parse (the message names the line and the key).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// From the factor graph.
    #[error(transparent)]
    Graph(#[from] factorgraph::Error),
    /// From the GP prior.
    #[error(transparent)]
    Gp(#[from] gp::Error),
}

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid { field: field.into(), message: message.into() }
    }
}

/// The input ranges' old name ([`ranges`]; kept for one release).
#[deprecated(note = "the input ranges are planning::ranges (planning::vessel has the hull's limits)")]
pub mod limits {
    pub use crate::ranges::*;
}
