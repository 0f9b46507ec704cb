//! The fault-injection suite: the paper's ROS mission on the WAM-V across loopback sockets (as
//! `tests/closed_loop.rs`) with one fault injected by the companion boat per case; each case
//! prints whether the mission stayed collision-free and what the planner process did (its alarms),
//! and checks the behaviour defined for the fault (`live::runner`'s module docs).

use std::collections::BTreeSet;
use std::net::UdpSocket;
use std::path::Path;

use live::boat::BoatOptions;
use live::config::LiveMission;
use live::faults::Fault;
use live::runner::{RunOptions, RunSummary};
use sim::mission::MissionResult;

const TIME_SCALE: f64 = 20.0;

/// One case at a time: the planner's latency is part of what is measured, and two cores shared by
/// several planners and boats at 20× real time would measure the scheduler.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

struct Case {
    boat: MissionResult,
    run: RunSummary,
    alarms: BTreeSet<String>,
    /// Speeds ordered while the fix was lost, m/s.
    status: Vec<serde_json::Value>,
}

fn fly(fault: &str, input: &str) -> Case {
    fly_with(fault, input, "udp")
}

fn fly_with(fault: &str, input: &str, output: &str) -> Case {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (nmea, orders) = (free_port(), free_port());
    let text = format!(
        "scenario = \"scenarios/missions/ros_mission.toml\"\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\n\
         order_hz = 20.0\n[input]\nnmea = [\"{input}://127.0.0.1:{nmea}\"]\n[output]\nautopilot = \"{output}://127.0.0.1:{orders}\"\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = LiveMission::from_toml(&text, &root).expect("a mission file");
    let planner_side = m.clone();
    let planner = std::thread::spawn(move || {
        let options = RunOptions { time_scale: TIME_SCALE, max_time_s: Some(300.0), first_fix_timeout_s: 30.0 };
        let mut status = Vec::new();
        let r = live::runner::run(&planner_side, &options, &mut status);
        (r, status)
    });
    let faults = if fault.is_empty() { vec![] } else { vec![Fault::parse(fault).expect("a fault")] };
    let options = BoatOptions { time_scale: TIME_SCALE, max_time_s: 300.0, fix_hz: 20.0, faults, ..Default::default() };
    let (boat, _) = live::boat::play(&m, &options).expect("the boat plays");
    let (run, status) = planner.join().expect("the planner thread");
    let run = run.expect("the planner runs");
    let status: Vec<serde_json::Value> = String::from_utf8_lossy(&status)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every status line is JSON"))
        .collect();
    let alarms =
        status.iter().filter(|v| v["kind"] == "alarm").map(|v| v["alarm"].as_str().unwrap_or("").to_string()).collect();
    let c = Case { boat, run, alarms, status };

    eprintln!(
        "{:<22} arrived {:<5} collided {:<5} {:.2} R, {:>5} lines ({} dropped), fix bad checksum {} malformed {}, \
         AIS refused {}, connects {}, alarms {:?}",
        if fault.is_empty() { "(none)" } else { fault },
        c.boat.reached_goal,
        c.boat.collided,
        c.boat.min_separation_over_r,
        c.run.lines.0,
        c.run.lines.1,
        c.run.fix.bad_checksum,
        c.run.fix.malformed,
        c.run.tracker.refused,
        c.run.links.0,
        c.alarms
    );
    c
}

/// Arrived without hull contact (the separation against R is printed: the ROS mission keeps
/// 1.34 R in process, a fault may take some of that).
fn safe(c: &Case, what: &str) {
    assert!(c.boat.reached_goal && c.run.arrived, "{what}: arrival");
    assert!(!c.boat.collided, "{what}: hull contact at {:.2} R", c.boat.min_separation_over_r);
}

#[test]
fn without_faults_the_mission_keeps_r_and_raises_no_fix_alarm() {
    let c = fly("", "udp");
    safe(&c, "no fault");
    assert!(c.boat.min_separation_over_r >= 1.0, "{:.2} R", c.boat.min_separation_over_r);
    assert!(!c.alarms.iter().any(|a| a.starts_with("fix_")), "{:?}", c.alarms);
}

#[test]
fn lossy_duplicated_reordered_and_late_lines_are_flown_through() {
    for fault in ["drop=0.3@0-300", "duplicate@0-300", "reorder@0-300", "delay=0.3@0-300"] {
        let c = fly(fault, "udp");
        safe(&c, fault);
    }
}

#[test]
fn corrupt_lines_are_counted_never_fatal() {
    let c = fly("corrupt=0.2@0-300", "udp");
    safe(&c, "corrupt");
    assert!(c.run.fix.bad_checksum > 50 && c.run.fix.malformed > 50, "{:?}", c.run.fix);
}

/// 40 000 extra sentences per mission second at 20× real time: 2000 per wall-clock second.
#[test]
fn a_burst_of_2000_sentences_a_second_is_bounded() {
    let c = fly("burst=40000@10-20", "udp");
    safe(&c, "burst");
    assert!(c.alarms.contains("ais_flood"), "{:?}", c.alarms);
    assert!(c.run.tracker.refused > 0);
}

#[test]
fn a_lost_fix_is_held_then_stopped_then_resumed() {
    let c = fly("fix-loss@8-22", "udp");
    for a in ["fix_stale", "fix_lost", "fix_back"] {
        assert!(c.alarms.contains(a), "{a}: {:?}", c.alarms);
    }
    // no replans while the fix is lost
    let lost = c.status.iter().find(|v| v["alarm"] == "fix_lost").and_then(|v| v["t_s"].as_f64()).expect("lost");
    let back = c.status.iter().find(|v| v["alarm"] == "fix_back").and_then(|v| v["t_s"].as_f64()).expect("back");
    assert!(back > lost);
    let between = c.status.iter().filter(|v| v["kind"] == "replan").filter_map(|v| v["t_s"].as_f64());
    assert_eq!(between.filter(|t| *t > lost + 0.01 && *t < back - 0.01).count(), 0);
    assert!(c.boat.reached_goal && c.run.arrived, "the mission resumes and arrives");
}

#[test]
fn a_tcp_feed_that_restarts_is_reconnected() {
    let c = fly("link-down@10-12", "tcp");
    safe(&c, "tcp link restart");
    assert!(c.run.links.0 >= 2, "connections {:?}", c.run.links);
}

#[test]
fn an_autopilot_link_that_restarts_is_alarmed_and_reconnected() {
    let c = fly_with("autopilot-down@10-13", "udp", "tcp");
    safe(&c, "autopilot restart");
    for a in ["autopilot_link_down", "autopilot_link_up"] {
        assert!(c.alarms.contains(a), "{a}: {:?}", c.alarms);
    }
    assert!(c.run.orders.1 > 0, "orders could not be sent while it was down");
}

/// The process runs on its own monotonic clock: the GNSS time going back a day moves nothing.
#[test]
fn a_gnss_clock_that_jumps_moves_nothing() {
    let c = fly("time-jump=-86400@5-300", "udp");
    safe(&c, "time jump");
    assert!(!c.alarms.iter().any(|a| a.starts_with("fix_")), "{:?}", c.alarms);
}
