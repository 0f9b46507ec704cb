//! The node itself (feature `ros`): a tokio runtime of one worker for roslibrust's ROS 1 client.

use std::time::SystemTime;

use planning::dynamic::Target;
use roslibrust::ros1::{NodeHandle, Publisher};
use sim::ais::LocalFrame;
use sim::own_ship::{PathPoint, ShipState};

use crate::Error;
use crate::config::RosConfig;
use crate::link::LineSender;

/// The message types, generated at build time from `ros/` (the standard ones copied from ROS 1).
#[allow(missing_docs, clippy::all, clippy::pedantic, unused_imports, non_snake_case)]
pub mod msgs {
    include!(concat!(env!("OUT_DIR"), "/ros_msgs.rs"));
}

use msgs::{dgpmp2_msgs, geometry_msgs, nav_msgs, std_msgs};

fn ros_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Io { what: format!("ROS 1: {what}"), message: e.to_string() }
}

fn runtime() -> Result<tokio::runtime::Runtime, Error> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(|e| ros_error("a runtime", e))
}

fn stamp(t: SystemTime) -> roslibrust::codegen::integral_types::Time {
    t.try_into().unwrap_or_default()
}

fn connect(rt: &tokio::runtime::Runtime, c: &RosConfig, name: &str) -> Result<NodeHandle, Error> {
    rt.block_on(NodeHandle::new(&c.master, name)).map_err(|e| ros_error(&format!("the master at {}", c.master), e))
}

/// The planner's node: subscribes to the odometry and the targets (their lines into the
/// planner's inbox), publishes the plans and the status.
pub struct RosPlanner {
    rt: tokio::runtime::Runtime,
    _node: NodeHandle,
    path: Publisher<nav_msgs::Path>,
    status: Publisher<std_msgs::String>,
    frame_id: String,
}

impl RosPlanner {
    /// Connects to the master, subscribes and advertises as `c` says.
    pub fn start(c: &RosConfig, frame: LocalFrame, lines: LineSender) -> Result<RosPlanner, Error> {
        let rt = runtime()?;
        let node = connect(&rt, c, &c.node)?;
        let (path, status, odom, targets) = rt.block_on(async {
            let path = node.advertise::<nav_msgs::Path>(&c.path, 4, false).await;
            let status = node.advertise::<std_msgs::String>(&c.status, 16, false).await;
            let odom = node.subscribe::<nav_msgs::Odometry>(&c.odometry, 32).await;
            let targets = node.subscribe::<dgpmp2_msgs::TargetArray>(&c.targets, 8).await;
            (path, status, odom, targets)
        });
        let path = path.map_err(|e| ros_error(&format!("advertising {}", c.path), e))?;
        let status = status.map_err(|e| ros_error(&format!("advertising {}", c.status), e))?;
        let mut odom = odom.map_err(|e| ros_error(&format!("subscribing to {}", c.odometry), e))?;
        let mut targets = targets.map_err(|e| ros_error(&format!("subscribing to {}", c.targets), e))?;
        let own_lines = lines.clone();
        rt.spawn(async move {
            while let Some(m) = odom.next().await {
                let Ok(m) = m else { continue };
                let (p, q, v) = (&m.pose.pose.position, &m.pose.pose.orientation, &m.twist.twist.linear);
                let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
                for l in super::odometry_lines(&frame, (p.x, p.y), yaw, (v.x, v.y)) {
                    own_lines.send(l);
                }
            }
        });
        rt.spawn(async move {
            while let Some(m) = targets.next().await {
                let Ok(m) = m else { continue };
                for t in &m.targets {
                    for l in super::target_lines(&frame, t.id, (t.x, t.y), t.speed, t.course, (t.length, t.width)) {
                        lines.send(l);
                    }
                }
            }
        });
        Ok(RosPlanner { rt, _node: node, path, status, frame_id: c.frame_id.clone() })
    }

    /// Publishes a plan (`wall`: the wall-clock time of a mission time, for the stamps).
    pub fn publish_plan(&self, path: &[PathPoint], wall: impl Fn(f64) -> SystemTime) {
        let header = |t: f64| std_msgs::Header { seq: 0, stamp: stamp(wall(t)), frame_id: self.frame_id.clone() };
        let poses = path
            .iter()
            .map(|(t, p, v)| {
                let yaw = v.y.atan2(v.x);
                geometry_msgs::PoseStamped {
                    header: header(*t),
                    pose: geometry_msgs::Pose {
                        position: geometry_msgs::Point { x: p.x, y: p.y, z: 0.0 },
                        orientation: geometry_msgs::Quaternion {
                            x: 0.0,
                            y: 0.0,
                            z: (yaw / 2.0).sin(),
                            w: (yaw / 2.0).cos(),
                        },
                    },
                }
            })
            .collect();
        let msg = nav_msgs::Path { header: header(path.first().map_or(0.0, |q| q.0)), poses };
        let _ = self.rt.block_on(self.path.publish(&msg));
    }

    /// Publishes a status line.
    pub fn publish_status(&self, json: &str) {
        let _ = self.rt.block_on(self.status.publish(&std_msgs::String { data: json.to_string() }));
    }
}

/// The companion boat's node: publishes its hull's odometry and the targets.
pub struct RosBoat {
    rt: tokio::runtime::Runtime,
    _node: NodeHandle,
    odom: Publisher<nav_msgs::Odometry>,
    targets: Publisher<dgpmp2_msgs::TargetArray>,
    frame_id: String,
}

impl RosBoat {
    /// Connects to the master and advertises the odometry and the targets.
    pub fn start(c: &RosConfig) -> Result<RosBoat, Error> {
        let rt = runtime()?;
        let node = connect(&rt, c, &format!("{}_boat", c.node))?;
        let (odom, targets) = rt.block_on(async {
            let o = node.advertise::<nav_msgs::Odometry>(&c.odometry, 32, false).await;
            let t = node.advertise::<dgpmp2_msgs::TargetArray>(&c.targets, 8, false).await;
            (o, t)
        });
        let odom = odom.map_err(|e| ros_error(&format!("advertising {}", c.odometry), e))?;
        let targets = targets.map_err(|e| ros_error(&format!("advertising {}", c.targets), e))?;
        Ok(RosBoat { rt, _node: node, odom, targets, frame_id: c.frame_id.clone() })
    }

    /// Publishes the own ship's odometry now.
    pub fn publish_own(&self, s: &ShipState) {
        // ENU yaw from the compass heading; body velocities forward and left (our sway is to
        // starboard) and the yaw rate anticlockwise
        let yaw = std::f64::consts::FRAC_PI_2 - s.heading;
        let header = std_msgs::Header { seq: 0, stamp: stamp(SystemTime::now()), frame_id: self.frame_id.clone() };
        let mut m = nav_msgs::Odometry { header, child_frame_id: "base_link".into(), ..Default::default() };
        m.pose.pose.position = geometry_msgs::Point { x: s.position.x, y: s.position.y, z: 0.0 };
        m.pose.pose.orientation =
            geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() };
        m.twist.twist.linear = geometry_msgs::Vector3 { x: s.nu.x, y: -s.nu.y, z: 0.0 };
        m.twist.twist.angular = geometry_msgs::Vector3 { x: 0.0, y: 0.0, z: -s.nu.z };
        let _ = self.rt.block_on(self.odom.publish(&m));
    }

    /// Publishes the targets now (ids `200000000 + k`, as the boat's AIS).
    pub fn publish_targets(&self, truth: &[Target]) {
        let header = std_msgs::Header { seq: 0, stamp: stamp(SystemTime::now()), frame_id: self.frame_id.clone() };
        let targets = truth
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let length = t.size.length();
                dgpmp2_msgs::Target {
                    id: 200_000_000 + k as u32,
                    x: t.position.x,
                    y: t.position.y,
                    speed: t.speed_mps,
                    course: t.course_deg,
                    length,
                    width: t.size.length_plus_width() - length,
                }
            })
            .collect();
        let _ = self.rt.block_on(self.targets.publish(&dgpmp2_msgs::TargetArray { header, targets }));
    }
}
