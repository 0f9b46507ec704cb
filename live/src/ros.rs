//! The ROS 1 node of `dgpmp2 run` (feature `ros`; the paper's mission ran the planner as a ROS
//! node), on `roslibrust` against a real `rosmaster`:
//!
//! - in: the own ship's `nav_msgs/Odometry` (pose in the mission's local frame, x east and y north
//!   as REP-103's ENU at the datum; twist in the body frame, x forward and y left) and the targets
//!   as `dgpmp2_msgs/TargetArray` (`ros/dgpmp2_msgs/msg/`: id, x, y, speed, course, length,
//!   width). Both are handed to the planner as the objects gpsd would send (`TPV`, `ATT`, `AIS`),
//!   so they are checked, tracked and alarmed as every other input;
//! - out: each plan as `nav_msgs/Path` (stamped with the wall-clock time each pose is planned
//!   for) and each replan's status line as `std_msgs/String` (JSON).
//!
//! The companion boat publishes the odometry and the targets ([`RosBoat`]).

#[cfg(not(feature = "ros"))]
use planning::dynamic::Target;
use sim::ais::LocalFrame;
#[cfg(not(feature = "ros"))]
use sim::own_ship::{PathPoint, ShipState};

#[cfg(not(feature = "ros"))]
use crate::Error;
#[cfg(not(feature = "ros"))]
use crate::config::RosConfig;
#[cfg(not(feature = "ros"))]
use crate::link::LineSender;

#[cfg(feature = "ros")]
mod node;
#[cfg(feature = "ros")]
pub use node::{RosBoat, RosPlanner, msgs};

/// The planner's node in a build without the feature `ros`: it says so.
#[cfg(not(feature = "ros"))]
pub struct RosPlanner;

#[cfg(not(feature = "ros"))]
fn no_ros() -> Error {
    Error::invalid("ros", "this dgpmp2 was built without ROS 1 support: build it with --features ros")
}

#[cfg(not(feature = "ros"))]
impl RosPlanner {
    /// Fails: no ROS in this build.
    pub fn start(_: &RosConfig, _: LocalFrame, _: LineSender) -> Result<RosPlanner, Error> {
        Err(no_ros())
    }

    /// Never reached.
    pub fn publish_plan(&self, _: &[PathPoint], _: impl Fn(f64) -> std::time::SystemTime) {}

    /// Never reached.
    pub fn publish_status(&self, _: &str) {}
}

/// The boat's node in a build without the feature `ros`: it says so.
#[cfg(not(feature = "ros"))]
pub struct RosBoat;

#[cfg(not(feature = "ros"))]
impl RosBoat {
    /// Fails: no ROS in this build.
    pub fn start(_: &RosConfig) -> Result<RosBoat, Error> {
        Err(no_ros())
    }

    /// Never reached.
    pub fn publish_own(&self, _: &ShipState) {}

    /// Never reached.
    pub fn publish_targets(&self, _: &[Target]) {}
}

/// An odometry message's content as gpsd's `TPV` and `ATT` objects: position `(x, y)` east/north
/// in `frame`, ENU yaw (rad, anticlockwise from east), body velocity forward and left (m/s).
///
/// ```
/// let frame = sim::ais::LocalFrame::new(50.0, -4.0);
/// // heading 090 (yaw 0), 2 m/s forward: course 090 at 2 m/s
/// let [tpv, att] = live::ros::odometry_lines(&frame, (100.0, 50.0), 0.0, (2.0, 0.0));
/// assert!(tpv.contains("\"track\":90.0") && tpv.contains("\"speed\":2.0"));
/// assert!(att.contains("\"heading\":90.0"));
/// ```
pub fn odometry_lines(frame: &LocalFrame, (x, y): (f64, f64), yaw: f64, (forward, left): (f64, f64)) -> [String; 2] {
    let (lat, lon) = frame.to_geodetic(nalgebra::Vector2::new(x, y));
    let (s, c) = yaw.sin_cos();
    let (east, north) = (c * forward - s * left, s * forward + c * left);
    let course = east.atan2(north).to_degrees().rem_euclid(360.0);
    let heading = (90.0 - yaw.to_degrees()).rem_euclid(360.0);
    let speed = east.hypot(north);
    let tpv = serde_json::json!({"class": "TPV", "mode": 3, "lat": lat, "lon": lon, "track": round6(course), "speed": round6(speed)});
    let att = serde_json::json!({"class": "ATT", "heading": round6(heading)});
    [tpv.to_string(), att.to_string()]
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// A target as gpsd's `AIS` objects: a position report (type 1) and static data (type 5).
pub fn target_lines(
    frame: &LocalFrame,
    id: u32,
    (x, y): (f64, f64),
    speed_mps: f64,
    course_deg: f64,
    size: (f64, f64),
) -> [String; 2] {
    let (lat, lon) = frame.to_geodetic(nalgebra::Vector2::new(x, y));
    let knots = speed_mps / crate::nmea::KNOT_MPS;
    let position = serde_json::json!({"class": "AIS", "type": 1, "mmsi": id, "scaled": true, "lat": lat, "lon": lon,
                                      "speed": knots, "course": course_deg.rem_euclid(360.0), "heading": 511});
    let (half_l, half_w) = ((size.0 / 2.0).round() as u64, (size.1 / 2.0).round() as u64);
    let stat = serde_json::json!({"class": "AIS", "type": 5, "mmsi": id, "scaled": true,
                                  "to_bow": half_l, "to_stern": half_l, "to_port": half_w, "to_starboard": half_w});
    [position.to_string(), stat.to_string()]
}
