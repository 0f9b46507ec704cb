//! # colregs
//!
//! D-GPMP2-COLREGs (paper §4) on top of `planning`: encounter classification of each target
//! ([`encounter`]: head-on, overtaking, being overtaken, crossing give-way or stand-on, no risk), a
//! compliance checker independent of the planner ([`checker`]), a COLREG factor that keeps plans on
//! the permitted side ([`factor`]), and the planner that initialises inside the feasible region of
//! each encounter from several seeds and keeps the compliant plan of least cost ([`planner`]), and
//! the three planners side by side for benchmarks ([`suite`]).
//!
//! ```
//! use colregs::checker::{check, CheckerParams};
//! use nalgebra::{Vector2, Vector4};
//! use planning::dynamic::{DynamicModel, Target, TargetSize};
//! // north at 3 m/s with a target crossing from starboard: give way, and we did not
//! let dense: Vec<_> = (0..=60).map(|k| (k as f64, Vector4::new(0.0, 3.0 * k as f64, 0.0, 3.0))).collect();
//! let t = Target { position: Vector2::new(90.0, 90.0), speed_mps: 3.0, course_deg: 270.0,
//!                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
//! let report = check(&dense, &[t], &DynamicModel::default(), &CheckerParams::default());
//! assert_eq!(report.verdicts[0].encounter.name(), "crossing_give_way");
//! assert!(!report.compliant);
//! ```

#![warn(missing_docs)]

pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod checker;
pub mod encounter;
pub mod factor;
pub mod fairway;
pub mod planner;
mod seed;
pub mod suite;

/// Errors of the COLREG layer; each names what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A setting is not acceptable.
    #[error("{field}: {message}")]
    Invalid {
        /// The field or option, as written in the file or on the command line.
        field: String,
        /// What is wrong with it and what is allowed.
        message: String,
    },
    /// From the planner.
    #[error(transparent)]
    Planning(#[from] planning::Error),
    /// From the factor graph.
    #[error(transparent)]
    Graph(#[from] factorgraph::Error),
}

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid { field: field.into(), message: message.into() }
    }
}
