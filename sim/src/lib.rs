//! # sim
//!
//! Closed-loop missions for D-GPMP2 without ROS: AIS ingestion ([`ais`]), own-ship models, target
//! motion, receding-horizon replanning and baselines.

pub mod ais;
