//! Live operation of the planners on a boat (issue 32): the NMEA 0183 sentences in and out
//! ([`nmea`]), gpsd's JSON ([`gpsd`]), the live AIS target picture ([`tracker`]), the mission file ([`config`]), the links
//! the lines travel on ([`link`]), the long-running planner process of `dgpmp2 run` ([`runner`])
//! and the companion boat of `dgpmp2 boat` that plays a scenario to it over the same links
//! ([`boat`]), with the faults it can inject ([`faults`]).
//!
//! ```
//! let s = live::nmea::Sentence::new("GP", "HDT", &["90.0", "T"]);
//! assert_eq!(s.to_string(), "$GPHDT,90.0,T*0C");
//! ```
#![warn(missing_docs)]

pub mod boat;
pub mod config;
pub mod faults;
pub mod gpsd;
pub mod link;
pub mod nmea;
pub mod ros;
pub mod runner;
pub mod tracker;

/// Errors of live operation; each names what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A mission file's field or an option is out of its range.
    #[error("{field}: {message}")]
    Invalid {
        /// The field or option.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A socket could not be opened.
    #[error("{what}: {message}")]
    Io {
        /// The link.
        what: String,
        /// The system's words.
        message: String,
    },
    /// From the simulation and the planners.
    #[error(transparent)]
    Sim(#[from] sim::Error),
    /// From the planners' setup.
    #[error(transparent)]
    Planning(#[from] planning::Error),
}

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid { field: field.into(), message: message.into() }
    }

    pub(crate) fn io(what: impl Into<String>, e: std::io::Error) -> Error {
        Error::Io { what: what.into(), message: e.to_string() }
    }
}

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
