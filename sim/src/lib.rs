//! # sim
//!
//! Closed-loop missions for D-GPMP2 without ROS: AIS ingestion ([`ais`]), own-ship models
//! ([`vessel`]: a perfect tracker and a 3-DOF WAM-V model with line-of-sight guidance), target
//! motion ([`target`]) and receding-horizon replanning ([`mission`]).

#![warn(missing_docs)]

pub mod ais;
pub mod bench;
pub mod contact;
pub mod dwa;
pub mod geodesy;
pub mod hulls;
pub mod mission;
pub mod nmea;
pub mod replay;
pub mod target;
pub mod vessel;

/// Errors of a simulation; each names what is wrong.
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
    /// From D-GPMP2-COLREGs.
    #[error(transparent)]
    Colregs(#[from] colregs::Error),
}

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid { field: field.into(), message: message.into() }
    }
}
