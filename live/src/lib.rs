//! Live operation of the planners on a boat (issue 32, first part): the NMEA 0183 sentences in and
//! out ([`nmea`]), and the live AIS target picture ([`tracker`]).
//!
//! ```
//! let s = live::nmea::Sentence::new("GP", "HDT", &["90.0", "T"]);
//! assert_eq!(s.to_string(), "$GPHDT,90.0,T*0C");
//! ```
#![warn(missing_docs)]

pub mod nmea;
pub mod tracker;

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
