//! # planning
//!
//! Maps ([`map`]), signed distance fields ([`sdf`]), the hull and the static-obstacle factor
//! ([`obstacle`]), the paper's dynamic-obstacle model and factor ([`dynamic`]), both stacked per GP
//! interval ([`interval`]), the D-GPMP2 planner ([`planner`]), scenario files (`scenario`, feature
//! `scenario`), benchmark suites ([`suite`]) and plots (`plot`, feature `plot`) for surface vessels.
//! Frame: x east, y north, metres, seconds; states `[x, y, vx, vy]`.
//!
//! Features (both on by default): `plot` (plotters and a font), `scenario` (TOML files through serde
//! and toml, and `image` for maps from PNG/PGM). A solver-only user sets `default-features = false`
//! and builds only `factorgraph`, `gp`, nalgebra and thiserror beside this crate.
//!
//! ```no_run
//! # #[cfg(feature = "scenario")] {
//! let scenario = planning::scenario::Scenario::load("scenarios/lake.toml")?;
//! let mut planner = planning::planner::Planner::new(scenario.settings.clone())?;
//! let plan = planner.plan(&scenario.problem, None)?;
//! println!("{:.1} m, clearance {:.1} m", plan.path_length_m, plan.min_clearance_m);
//! # }
//! # Ok::<(), planning::Error>(())
//! ```

#![warn(missing_docs)]

pub mod dynamic;
pub mod interval;
pub mod limits;
pub mod map;
pub mod obstacle;
pub mod planner;
#[cfg(feature = "plot")]
pub mod plot;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod sdf;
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
