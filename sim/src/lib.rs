//! # sim
//!
//! Closed-loop missions for D-GPMP2 without ROS (the paper's §7):
//! - [`mission`]: a [`Mission`](mission::Mission) of four steps (observe the picture, replan,
//!   measure, advance) and the [`Replanner`](mission::Replanner) trait with D-GPMP2's and
//!   D-GPMP2-COLREGs' replanners; its settings, log and result; the target picture
//!   ([`mission::picture`]: the truth, simulated AIS or a recorded stream);
//! - [`own_ship`]: the hull models a mission flies (the WAM-V, the Telemetron, a kinematic model)
//!   behind the [`Hull`](own_ship::Hull) trait, with line-of-sight guidance;
//! - [`target`]: how the targets move (scripted course and speed changes, routes, their own
//!   action for us: `planning::behaviour`);
//! - [`selfplay`]: several vessels that all run a planner and see one another as targets;
//! - [`ais`]: AIS decoding (NMEA 0183, [`ais::nmea`]), the target table, the local frame
//!   ([`ais::geodesy`]) and the timing of recorded logs ([`ais::replay`]);
//! - [`contact`]: hull contact between rectangles, what "collided" means;
//! - [`baselines`]: the paper's DWA ([`baselines::dwa`]) and the escape oracle
//!   ([`baselines::escape`]);
//! - [`bench`](mod@bench): one scenario flown by every planner, measured from the tracks.
//!
//! A 200 m mission in open water past a ship crossing from starboard, replanned at 2 Hz:
//!
//! ```
//! use std::sync::Arc;
//! use nalgebra::{Vector2, Vector4};
//! use planning::dynamic::{Target, TargetSize};
//! use planning::map::OccupancyGrid;
//! use planning::planner::{PlannerSettings, Problem};
//! use planning::sdf::SignedDistanceField;
//! use sim::mission::{run, MissionSettings};
//! use sim::target::{Scripted, TargetModel};
//! let grid = OccupancyGrid::from_shapes(Vector2::new(-150.0, -50.0), 2.0, 150, 150, &[])?;
//! let ship = Target { position: Vector2::new(90.0, 100.0), speed_mps: 2.0, course_deg: 270.0,
//!                     size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
//! let problem = Problem {
//!     sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
//!     body: Default::default(),
//!     start: Vector4::new(0.0, 0.0, 0.0, 2.0),
//!     goal: Vector4::new(0.0, 200.0, 0.0, 2.0),
//!     targets: vec![],
//! };
//! let mut targets: Vec<Box<dyn TargetModel>> = vec![Box::new(Scripted::new(ship, vec![]))];
//! let settings = PlannerSettings { total_time_s: 100.0, ..Default::default() };
//! let mission = MissionSettings { replan_hz: 2.0, cruise_mps: 2.0, max_time_s: 200.0, ..Default::default() };
//! let r = run(&problem, &settings, &mut targets, &mission)?;
//! assert!(r.reached_goal && !r.collided, "{r:?}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod ais;
pub mod baselines;
pub mod bench;
pub mod contact;
pub mod mission;
pub mod own_ship;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod selfplay;
pub mod target;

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
