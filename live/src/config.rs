//! The mission file of `dgpmp2 run` (and of the companion boat that plays it, `dgpmp2 boat`): a
//! scenario for the chart, the goal and the planner, the hull whose guidance and limits are
//! planned with, and where the process listens and talks.
//!
//! ```toml
//! scenario = "../encounters_wamv/imazu_01.toml"  # chart, goal, planner (relative to this file)
//! hull = "wamv"                 # kinematic | wamv | telemetron: guidance, limits and size
//! colregs = true                # plan with D-GPMP2-COLREGs (else D-GPMP2)
//! replan_hz = 2.0               # replans per second
//! listen_s = 10.0               # listen to the AIS this long after the first fix before planning
//! order_hz = 10.0               # autopilot orders per second
//! own_mmsi = 257000001          # our transponder: its reports are not a target
//! datum_deg = [50.0, -4.0]      # the local frame's origin, when the scenario's map has none
//!
//! [input]
//! nmea = ["udp://127.0.0.1:10110"]   # NMEA 0183 (own fix and AIS): listened to on UDP, read from TCP
//! # gpsd = "127.0.0.1:2947"          # and/or gpsd's JSON: TPV, ATT and its decoded AIS
//!
//! [output]
//! autopilot = "udp://127.0.0.1:10111" # HSC + $PDGPS speed, XTE/APB/RMB of the plan's next leg
//! plotter = "udp://127.0.0.1:10112"   # the plan as RTE + WPL at every replan (optional)
//! talker = "EC"
//!
//! [faults]
//! fix_stale_s = 2.0             # no fix for this long: alarm, fly the plan dead-reckoned
//! fix_lost_s = 10.0             # ... for this long: the fix-loss order
//! on_fix_loss = "stop"          # stop | hold_course
//!
//! [ros]                         # a ROS 1 node (feature `ros`): /odom and /dgpmp2/targets in,
//! master = "http://127.0.0.1:11311"  # /dgpmp2/plan (nav_msgs/Path) and /dgpmp2/status out
//!
//! [tracker]                     # live::tracker::TrackerSettings (every field optional)
//! silence_s = 180.0            # the longest silence (an anchored vessel's rate)
//! missed_reports = 3.0          # sooner: this many of the vessel's own reporting intervals
//! max_range_m = 20000.0
//! ```

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use planning::scenario::Scenario;
use serde::Deserialize;
use sim::ais::LocalFrame;
use sim::mission::OwnModel;

use crate::Error;
use crate::tracker::TrackerSettings;

/// A mission file as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    scenario: PathBuf,
    #[serde(default = "default_hull")]
    hull: String,
    #[serde(default)]
    colregs: bool,
    replan_hz: Option<f64>,
    listen_s: Option<f64>,
    order_hz: Option<f64>,
    own_mmsi: Option<u32>,
    datum_deg: Option<[f64; 2]>,
    #[serde(default)]
    input: InputSpec,
    output: OutputSpec,
    #[serde(default)]
    faults: FaultSpec,
    #[serde(default)]
    tracker: TrackerSpec,
    ros: Option<RosSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RosSpec {
    master: String,
    node: Option<String>,
    odometry: Option<String>,
    targets: Option<String>,
    path: Option<String>,
    status: Option<String>,
    frame_id: Option<String>,
}

/// The ROS 1 node's settings (`[ros]`; the node needs the feature `ros`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosConfig {
    /// The master's URI (`http://host:11311`).
    pub master: String,
    /// The node's name (`dgpmp2`).
    pub node: String,
    /// The own ship's `nav_msgs/Odometry` (`/odom`): pose in the mission's local frame (x east,
    /// y north: REP-103's ENU at the datum), twist in the body frame (x forward, y left).
    pub odometry: String,
    /// The targets, `dgpmp2_msgs/TargetArray` (`/dgpmp2/targets`).
    pub targets: String,
    /// Where each plan goes, `nav_msgs/Path` (`/dgpmp2/plan`).
    pub path: String,
    /// Where each replan's status line goes, `std_msgs/String` of JSON (`/dgpmp2/status`).
    pub status: String,
    /// The frame the plan is published in (`map`).
    pub frame_id: String,
}

fn default_hull() -> String {
    "kinematic".into()
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InputSpec {
    #[serde(default)]
    nmea: Vec<String>,
    gpsd: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    autopilot: String,
    plotter: Option<String>,
    talker: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultSpec {
    fix_stale_s: Option<f64>,
    fix_lost_s: Option<f64>,
    on_fix_loss: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackerSpec {
    silence_s: Option<f64>,
    missed_reports: Option<f64>,
    max_range_m: Option<f64>,
    max_speed_mps: Option<f64>,
    max_tracks: Option<usize>,
    max_new_per_minute: Option<usize>,
}

/// Where a stream of NMEA lines comes from or goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// UDP: listened to on this address (input), sent to it (output).
    Udp(SocketAddr),
    /// TCP: connected to as a client, reconnected with backoff when the link drops.
    Tcp(SocketAddr),
    /// A gpsd daemon: connected to as a client (reconnected the same way), its JSON watched.
    Gpsd(SocketAddr),
}

impl Endpoint {
    /// `udp://host:port` or `tcp://host:port` (`field`: the mission file's key, for the error).
    ///
    /// ```
    /// use live::config::Endpoint;
    /// assert!(matches!(Endpoint::parse("udp://127.0.0.1:10110", "input.nmea"), Ok(Endpoint::Udp(_))));
    /// assert!(Endpoint::parse("serial:///dev/ttyUSB0", "input.nmea").unwrap_err().to_string().contains("udp://"));
    /// ```
    pub fn parse(text: &str, field: &str) -> Result<Endpoint, Error> {
        let bad = |why: String| Error::invalid(field, why);
        let (scheme, rest) =
            text.split_once("://").ok_or_else(|| bad(format!("'{text}' is not udp://host:port or tcp://host:port")))?;
        if !matches!(scheme, "udp" | "tcp") {
            return Err(bad(format!("the scheme '{scheme}' is not one of udp://host:port, tcp://host:port")));
        }
        let addr: SocketAddr = std::net::ToSocketAddrs::to_socket_addrs(rest)
            .ok()
            .and_then(|mut a| a.next())
            .ok_or_else(|| bad(format!("'{rest}' is not a host:port address")))?;
        Ok(if scheme == "udp" { Endpoint::Udp(addr) } else { Endpoint::Tcp(addr) })
    }
}

/// What the process orders when the fix has been lost for [`Faults::fix_lost_s`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixLoss {
    /// Speed zero on the last heading.
    Stop,
    /// The last heading and speed ordered.
    HoldCourse,
}

/// The fault behaviours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Faults {
    /// No fix for this long: alarm, keep flying the plan from the dead-reckoned fix, seconds (2).
    pub fix_stale_s: f64,
    /// No fix for this long: order [`on_fix_loss`](Self::on_fix_loss), seconds (10).
    pub fix_lost_s: f64,
    /// The order once the fix is lost (stop).
    pub on_fix_loss: FixLoss,
}

/// A mission file, checked: everything `dgpmp2 run` and `dgpmp2 boat` need.
#[derive(Debug, Clone)]
pub struct LiveMission {
    /// The scenario (its start and targets are what the companion boat plays; `run` takes its
    /// start from the first fix and its targets from AIS).
    pub scenario: Scenario,
    /// The hull model's name (`kinematic`, `wamv`, `telemetron`).
    pub hull_name: String,
    /// The hull model.
    pub hull: OwnModel,
    /// Plan with D-GPMP2-COLREGs.
    pub colregs: bool,
    /// Replans per second (2).
    pub replan_hz: f64,
    /// Seconds of listening to the AIS after the first fix before the first plan (10: a class A
    /// vessel under way reports every 2 to 10 s), so that the first plan knows the traffic.
    pub listen_s: f64,
    /// Autopilot orders per second (10).
    pub order_hz: f64,
    /// Our MMSI.
    pub own_mmsi: Option<u32>,
    /// The local frame (the scenario map's datum, else `datum_deg`, else 50° N 4° W).
    pub frame: LocalFrame,
    /// Where NMEA (and gpsd's JSON) comes in.
    pub nmea_in: Vec<Endpoint>,
    /// Where the autopilot's orders go.
    pub autopilot: Endpoint,
    /// Where the plan goes as a route.
    pub plotter: Option<Endpoint>,
    /// The talker of the sentences sent (`EC`: electronic chart system).
    pub talker: String,
    /// The fault behaviours.
    pub faults: Faults,
    /// The AIS tracker's settings.
    pub tracker: TrackerSettings,
    /// The ROS 1 node, if any.
    pub ros: Option<RosConfig>,
}

/// The local frame: the scenario map's datum, else the mission's `datum_deg`, else the default.
fn frame(datum: Option<LocalFrame>, datum_deg: Option<[f64; 2]>) -> Result<LocalFrame, Error> {
    Ok(match (datum, datum_deg) {
        (Some(d), _) => d,
        (None, Some([lat, lon])) => {
            planning::ranges::check("datum_deg[0]", lat, (-89.0, 89.0), "°")?;
            planning::ranges::check("datum_deg[1]", lon, (-180.0, 180.0), "°")?;
            LocalFrame::new(lat, lon)
        }
        (None, None) => LocalFrame::new(DEFAULT_DATUM_DEG[0], DEFAULT_DATUM_DEG[1]),
    })
}

/// `[input]` checked (`ros`: a `[ros]` table is an input too).
fn inputs(input: &InputSpec, ros: bool) -> Result<Vec<Endpoint>, Error> {
    if input.nmea.is_empty() && input.gpsd.is_none() && !ros {
        return Err(Error::invalid(
            "input",
            "no input: give input.gpsd = \"host:port\", a [ros] master, or at least one udp:// or tcp:// address in input.nmea",
        ));
    }
    let mut nmea_in = input
        .nmea
        .iter()
        .enumerate()
        .map(|(k, e)| Endpoint::parse(e, &format!("input.nmea[{k}]")))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(g) = &input.gpsd {
        let addr =
            std::net::ToSocketAddrs::to_socket_addrs(g.as_str()).ok().and_then(|mut a| a.next()).ok_or_else(|| {
                Error::invalid("input.gpsd", format!("'{g}' is not a host:port address (gpsd's is 127.0.0.1:2947)"))
            })?;
        nmea_in.push(Endpoint::Gpsd(addr));
    }
    Ok(nmea_in)
}

/// `[faults]` checked.
fn faults(spec: &FaultSpec) -> Result<Faults, Error> {
    let fix_stale_s = spec.fix_stale_s.unwrap_or(2.0);
    planning::ranges::check("faults.fix_stale_s", fix_stale_s, (0.1, 600.0), "s")?;
    let fix_lost_s = spec.fix_lost_s.unwrap_or(10.0);
    planning::ranges::check("faults.fix_lost_s", fix_lost_s, (fix_stale_s, 3600.0), "s")?;
    let on_fix_loss = match spec.on_fix_loss.as_deref().unwrap_or("stop") {
        "stop" => FixLoss::Stop,
        "hold_course" => FixLoss::HoldCourse,
        other => {
            return Err(Error::invalid("faults.on_fix_loss", format!("'{other}' is not one of stop, hold_course")));
        }
    };
    Ok(Faults { fix_stale_s, fix_lost_s, on_fix_loss })
}

/// `[tracker]` checked, with our MMSI.
fn tracker(spec: &TrackerSpec, own_mmsi: Option<u32>) -> Result<TrackerSettings, Error> {
    let d = TrackerSettings::default();
    let tracker = TrackerSettings {
        own_mmsi,
        silence_s: spec.silence_s.unwrap_or(d.silence_s),
        missed_reports: spec.missed_reports.unwrap_or(d.missed_reports),
        max_range_m: spec.max_range_m.unwrap_or(d.max_range_m),
        max_speed_mps: spec.max_speed_mps.unwrap_or(d.max_speed_mps),
        max_tracks: spec.max_tracks.unwrap_or(d.max_tracks),
        max_new_per_minute: spec.max_new_per_minute.unwrap_or(d.max_new_per_minute),
    };
    tracker.validate().map_err(|e| Error::invalid("tracker", e))?;
    Ok(tracker)
}

/// `[ros]` checked: an `http://` master and global topic names.
fn ros_config(r: RosSpec) -> Result<RosConfig, Error> {
    if !r.master.starts_with("http://") {
        return Err(Error::invalid("ros.master", format!("'{}' is not an http://host:port URI", r.master)));
    }
    let topic = |field: &str, v: Option<String>, default: &str| -> Result<String, Error> {
        let t = v.unwrap_or_else(|| default.to_string());
        let ok = t.starts_with('/')
            && t.len() > 1
            && t.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'/')
            && !t.contains("//");
        if ok {
            Ok(t)
        } else {
            Err(Error::invalid(format!("ros.{field}"), format!("'{t}' is not a global ROS name (/a/b_c)")))
        }
    };
    let node = r.node.unwrap_or_else(|| "dgpmp2".into());
    if node.is_empty() || !node.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') {
        return Err(Error::invalid("ros.node", format!("'{node}' is not a ROS node name (letters, digits, _)")));
    }
    Ok(RosConfig {
        master: r.master,
        node,
        odometry: topic("odometry", r.odometry, "/odom")?,
        targets: topic("targets", r.targets, "/dgpmp2/targets")?,
        path: topic("path", r.path, "/dgpmp2/plan")?,
        status: topic("status", r.status, "/dgpmp2/status")?,
        frame_id: r.frame_id.unwrap_or_else(|| "map".into()),
    })
}

/// The local frame of a scenario whose map has no datum (the simulated AIS's).
pub const DEFAULT_DATUM_DEG: [f64; 2] = [50.0, -4.0];

impl LiveMission {
    /// Reads and checks the mission file at `path`; the error names the field and what it may hold.
    pub fn load(path: &Path) -> Result<LiveMission, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::invalid("mission file", format!("{}: {e}", path.display())))?;
        LiveMission::from_toml(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// The mission file in `text`, its scenario's path relative to `base`.
    ///
    /// ```
    /// use live::config::{Endpoint, LiveMission};
    /// let dir = std::env::temp_dir().join(format!("live-config-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir).unwrap();
    /// let scenario = "[map]\nwidth_m = 300.0\nheight_m = 100.0\ncell_m = 1.0\n\
    ///                 [start]\nx_m = 20.0\ny_m = 50.0\n[goal]\nx_m = 280.0\ny_m = 50.0\n";
    /// std::fs::write(dir.join("open_water.toml"), scenario).unwrap();
    /// let text = r#"
    ///     scenario = "open_water.toml"
    ///     hull = "wamv"
    ///     [input]
    ///     gpsd = "127.0.0.1:2947"
    ///     [output]
    ///     autopilot = "tcp://127.0.0.1:10111"
    /// "#;
    /// let m = LiveMission::from_toml(text, &dir)?;
    /// assert!(matches!(m.nmea_in[..], [Endpoint::Gpsd(_)]) && matches!(m.autopilot, Endpoint::Tcp(_)));
    /// assert_eq!((m.replan_hz, m.listen_s, m.talker.as_str()), (2.0, 10.0, "EC"));
    /// let bad = LiveMission::from_toml(&text.replace("wamv", "tanker"), &dir).unwrap_err();
    /// assert!(bad.to_string().contains("kinematic, wamv, telemetron"));
    /// # Ok::<(), live::Error>(())
    /// ```
    pub fn from_toml(text: &str, base: &Path) -> Result<LiveMission, Error> {
        let f: MissionFile = toml::from_str(text).map_err(|e| Error::invalid("mission file", e.to_string()))?;
        let mut scenario = Scenario::load(base.join(&f.scenario))?;
        // the scenario's [mission] table's interval, as `dgpmp2 sim` applies it
        let ms = scenario.mission;
        let names = ("scenario mission.horizon_s", "scenario mission.interval_s");
        sim::scenario::apply_interval(&mut scenario.settings, ms.horizon_s, ms.interval_s, names)?;
        let hull = match f.hull.as_str() {
            "kinematic" => OwnModel::Kinematic,
            "wamv" => OwnModel::ThreeDof(Default::default(), Default::default()),
            "telemetron" => OwnModel::Telemetron(Default::default()),
            other => {
                return Err(Error::invalid("hull", format!("'{other}' is not one of kinematic, wamv, telemetron")));
            }
        };
        let rate = |name: &str, v: Option<f64>, default: f64| -> Result<f64, Error> {
            let v = v.unwrap_or(default);
            planning::ranges::check(name, v, (0.01, 100.0), "Hz")?;
            Ok(v)
        };
        let replan_hz = rate("replan_hz", f.replan_hz, 2.0)?;
        let listen_s = f.listen_s.unwrap_or(10.0);
        planning::ranges::check("listen_s", listen_s, (0.0, 600.0), "s")?;
        let order_hz = rate("order_hz", f.order_hz, 10.0)?;
        let frame = frame(scenario.datum, f.datum_deg)?;
        let nmea_in = inputs(&f.input, f.ros.is_some())?;
        let autopilot = Endpoint::parse(&f.output.autopilot, "output.autopilot")?;
        let plotter = f.output.plotter.as_deref().map(|p| Endpoint::parse(p, "output.plotter")).transpose()?;
        let talker = f.output.talker.unwrap_or_else(|| "EC".into());
        if talker.len() != 2 || !talker.bytes().all(|b| b.is_ascii_uppercase()) {
            return Err(Error::invalid("output.talker", format!("'{talker}' is not two capital letters")));
        }
        let faults = faults(&f.faults)?;
        let tracker = tracker(&f.tracker, f.own_mmsi)?;
        let ros = f.ros.map(ros_config).transpose()?;
        Ok(LiveMission {
            scenario,
            hull_name: f.hull,
            hull,
            colregs: f.colregs,
            replan_hz,
            listen_s,
            order_hz,
            own_mmsi: f.own_mmsi,
            frame,
            nmea_in,
            autopilot,
            plotter,
            talker,
            faults,
            tracker,
            ros,
        })
    }
}
