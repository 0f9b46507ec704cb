//! `dgpmp2 run`'s loop against the companion boat across real UDP sockets on loopback (the two
//! on threads of this process, exactly as the two processes of `dgpmp2 run` and `dgpmp2 boat`):
//! the same outcomes as the in-process `sim` on the same scenario (arrival, no hull contact,
//! separation ≥ R, COLREG compliance), for the paper's ROS mission and three Imazu cases on the
//! WAM-V. Time runs 20× faster than real on both sides.

use std::net::UdpSocket;
use std::path::Path;

use live::boat::BoatOptions;
use live::config::LiveMission;
use live::runner::{RunOptions, RunSummary};
use sim::mission::{MissionResult, OwnModel};
use sim::scenario::{Judged, MissionOptions};

const TIME_SCALE: f64 = 20.0;

/// One case at a time: the planner's latency is part of what is measured, and two cores shared by
/// several planners and boats at 20× real time would measure the scheduler.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

fn mission(scenario: &str, extra: &str) -> LiveMission {
    let (nmea, orders) = (free_port(), free_port());
    let text = format!(
        "scenario = \"{scenario}\"\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\norder_hz = 20.0\n{extra}\n\
         [input]\nnmea = [\"udp://127.0.0.1:{nmea}\"]\n[output]\nautopilot = \"udp://127.0.0.1:{orders}\"\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    LiveMission::from_toml(&text, &root).expect("a mission file")
}

/// Both ends on loopback: what the boat sailed, the checker's verdict, and what the planner did.
fn across(m: &LiveMission) -> (MissionResult, Option<Judged>, RunSummary) {
    let planner_side = m.clone();
    let planner = std::thread::spawn(move || {
        let options = RunOptions { time_scale: TIME_SCALE, max_time_s: Some(700.0), first_fix_timeout_s: 30.0 };
        live::runner::run(&planner_side, &options, &mut std::io::sink())
    });
    let options = BoatOptions { time_scale: TIME_SCALE, max_time_s: 700.0, fix_hz: 20.0, ..Default::default() };
    let (r, judged) = live::boat::play(m, &options).expect("the boat plays");
    let summary = planner.join().expect("the planner thread").expect("the planner runs");
    (r, judged, summary)
}

fn in_process(m: &LiveMission) -> (MissionResult, Option<Judged>) {
    let options = MissionOptions {
        model: OwnModel::ThreeDof(Default::default(), Default::default()),
        colregs: true,
        replan_hz: 10.0,
        max_time_s: 700.0,
        ais_interval_s: Some(2.0),
        ..Default::default()
    };
    sim::scenario::fly_scenario(&m.scenario, &options, None).expect("sim flies")
}

fn check(name: &str, scenario: &str, compliance_too: bool) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let m = mission(scenario, "");
    let (live, live_j, summary) = across(&m);
    let (sim, sim_j) = in_process(&m);
    let compliant = |j: &Option<Judged>| j.as_ref().is_none_or(|j| j.report.compliant);
    eprintln!(
        "{name}: across processes arrived {} in {:.1} s, {:.2} R, hulls {:.1} m, compliant {}; \
         in-process arrived {} in {:.1} s, {:.2} R, compliant {}; {} replans, p99 {:?} ms, {} orders",
        live.reached_goal,
        live.mission_time_s,
        live.min_separation_over_r,
        live.min_hull_separation_m,
        compliant(&live_j),
        sim.reached_goal,
        sim.mission_time_s,
        sim.min_separation_over_r,
        compliant(&sim_j),
        summary.replans,
        live::runner::summary_json(&summary)["latency_ms"]["p99"],
        summary.orders.0,
    );
    assert!(sim.reached_goal && !sim.collided && sim.min_separation_over_r >= 1.0, "{name}: the in-process reference");
    assert!(live.reached_goal && summary.arrived, "{name}: arrival across processes");
    assert!(!live.collided && live.min_separation_over_r >= 1.0, "{name}: separation across processes");
    assert_eq!(summary.failed_replans, 0, "{name}");
    assert_eq!((summary.fix.bad_checksum, summary.fix.malformed, summary.lines.1), (0, 0, 0), "{name}");
    if compliance_too {
        assert_eq!(compliant(&live_j), compliant(&sim_j), "{name}: compliance as in process");
    }
}

/// The paper's ROS mission (its compliance is marginal in process too: 35° of course change with
/// AIS every 2 s, 27° with the true states, against the checker's 30°; not compared).
#[test]
fn ros_mission_across_processes() {
    check("ros mission", "scenarios/missions/ros_mission.toml", false);
}

#[test]
fn imazu_01_across_processes() {
    check("imazu 01", "scenarios/encounters_wamv/imazu_01.toml", true);
}

#[test]
fn imazu_05_across_processes() {
    check("imazu 05", "scenarios/encounters_wamv/imazu_05.toml", true);
}

#[test]
fn imazu_11_across_processes() {
    check("imazu 11", "scenarios/encounters_wamv/imazu_11.toml", true);
}
