//! `dgpmp2 run`'s ROS 1 node against a real `rosmaster` (Debian's `python3-rosmaster`, started here
//! on loopback), as the paper ran its mission: the companion boat publishes the WAM-V's
//! `nav_msgs/Odometry` and the targets (`dgpmp2_msgs/TargetArray`), the planner subscribes to
//! both, publishes each plan as `nav_msgs/Path` and each replan's status, and orders the boat's
//! autopilot over UDP. The outcomes are the in-process `sim`'s.
//!
//! Without rosmaster the test says so and passes, unless `DGPMP2_REQUIRE_ROS` is set (as `.ci/run`
//! sets it, having installed it): there it fails.
#![cfg(feature = "ros")]

use std::net::{TcpStream, UdpSocket};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use live::boat::BoatOptions;
use live::config::LiveMission;
use live::ros::msgs::{nav_msgs, std_msgs};
use live::runner::RunOptions;
use sim::mission::OwnModel;
use sim::scenario::MissionOptions;

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

struct Master(Child);

impl Drop for Master {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn rosmaster(port: u16) -> Option<Master> {
    let exe = ["/usr/bin/rosmaster", "/opt/ros/noetic/bin/rosmaster"].into_iter().find(|p| Path::new(p).exists());
    let Some(exe) = exe else {
        assert!(
            std::env::var_os("DGPMP2_REQUIRE_ROS").is_none(),
            "DGPMP2_REQUIRE_ROS is set but rosmaster is not installed"
        );
        eprintln!("rosmaster is not installed (Debian: apt-get install python3-rosmaster): skipped");
        return None;
    };
    let child = Command::new(exe)
        .args(["--core", "-p", &port.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("rosmaster starts");
    let m = Master(child);
    let until = Instant::now() + Duration::from_secs(20);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < until, "rosmaster did not listen on {port} within 20 s");
        std::thread::sleep(Duration::from_millis(100));
    }
    Some(m)
}

static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn ros_mission_through_rosmaster() {
    through_rosmaster("ros mission", "scenarios/missions/ros_mission.toml", 10.0, false);
}

#[test]
fn imazu_01_through_rosmaster() {
    through_rosmaster("imazu 01", "scenarios/encounters_wamv/imazu_01.toml", 20.0, true);
}

#[test]
fn imazu_05_through_rosmaster() {
    through_rosmaster("imazu 05", "scenarios/encounters_wamv/imazu_05.toml", 20.0, true);
}

#[test]
fn imazu_11_through_rosmaster() {
    through_rosmaster("imazu 11", "scenarios/encounters_wamv/imazu_11.toml", 20.0, true);
}

/// The mission across ROS with the in-process outcomes (arrival, no contact, ≥ R; compliance too
/// where it is not a coin toss in process).
fn through_rosmaster(name: &str, scenario: &str, time_scale: f64, compliance_too: bool) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (port, orders) = (free_port(), free_port());
    let Some(_master) = rosmaster(port) else { return };
    let master = format!("http://127.0.0.1:{port}");
    let text = format!(
        "scenario = \"{scenario}\"\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\n\
         order_hz = 20.0\n[output]\nautopilot = \"udp://127.0.0.1:{orders}\"\n[ros]\nmaster = \"{master}\"\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = LiveMission::from_toml(&text, &root).expect("a mission file");
    // a third node listens to what the planner publishes
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().expect("a runtime");
    let (plans, statuses, poses) =
        (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
    let listener = rt.block_on(roslibrust::ros1::NodeHandle::new(&master, "listener")).expect("a listener node");
    let mut path_sub = rt.block_on(listener.subscribe::<nav_msgs::Path>("/dgpmp2/plan", 8)).expect("subscribed");
    let mut status_sub = rt.block_on(listener.subscribe::<std_msgs::String>("/dgpmp2/status", 64)).expect("subscribed");
    let (p, q) = (plans.clone(), poses.clone());
    rt.spawn(async move {
        while let Some(Ok(path)) = path_sub.next().await {
            p.fetch_add(1, Ordering::Relaxed);
            q.store(path.poses.len(), Ordering::Relaxed);
        }
    });
    let s = statuses.clone();
    rt.spawn(async move {
        while let Some(Ok(line)) = status_sub.next().await {
            if serde_json::from_str::<serde_json::Value>(&line.data).is_ok_and(|v| v["kind"] == "replan") {
                s.fetch_add(1, Ordering::Relaxed);
            }
        }
    });
    let planner_side = m.clone();
    let planner = std::thread::spawn(move || {
        let options = RunOptions { time_scale, max_time_s: Some(700.0), first_fix_timeout_s: 30.0 };
        live::runner::run(&planner_side, &options, &mut std::io::sink())
    });
    let options = BoatOptions { time_scale, max_time_s: 700.0, fix_hz: 20.0, ..Default::default() };
    let (boat, judged) = live::boat::play(&m, &options).expect("the boat plays");
    let summary = planner.join().expect("the planner thread").expect("the planner runs");
    std::thread::sleep(Duration::from_millis(300));
    let sim_options = MissionOptions {
        model: OwnModel::ThreeDof(Default::default(), Default::default()),
        colregs: true,
        replan_hz: 10.0,
        max_time_s: 700.0,
        ais_interval_s: Some(2.0),
        ..Default::default()
    };
    let (sim, sim_j) = sim::scenario::fly_scenario(&m.scenario, &sim_options, None).expect("sim flies");
    let (plans, statuses) = (plans.load(Ordering::Relaxed), statuses.load(Ordering::Relaxed));
    eprintln!(
        "{name} through rosmaster: arrived {} in {:.1} s, {:.2} R, compliant {:?} (in process {} in {:.1} s, {:.2} R); \
         {} odometry fixes, {} target reports; {} plans heard ({} poses in the last), {} status lines, {} replans",
        boat.reached_goal,
        boat.mission_time_s,
        boat.min_separation_over_r,
        judged.as_ref().map(|j| j.report.compliant),
        sim.reached_goal,
        sim.mission_time_s,
        sim.min_separation_over_r,
        summary.fix.accepted,
        summary.tracker.positions,
        plans,
        poses.load(Ordering::Relaxed),
        statuses,
        summary.replans,
    );
    assert!(summary.fix.accepted > 100 && summary.tracker.positions > 10, "odometry and targets came over ROS");
    assert!(boat.reached_goal && summary.arrived, "arrival");
    assert!(!boat.collided && boat.min_separation_over_r >= 1.0, "{:.2} R", boat.min_separation_over_r);
    assert!(plans * 10 >= summary.replans * 9, "{plans} plans heard of {} replans", summary.replans);
    assert!(statuses * 10 >= summary.replans * 9, "{statuses} status lines heard of {} replans", summary.replans);
    if compliance_too {
        let compliant = |j: &Option<sim::scenario::Judged>| j.as_ref().is_none_or(|j| j.report.compliant);
        assert_eq!(compliant(&judged), compliant(&sim_j), "{name}: compliance as in process");
    }
}
