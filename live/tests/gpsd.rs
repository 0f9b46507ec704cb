//! `dgpmp2 run` reading a real gpsd (Debian's `gpsd`, started here on loopback): the companion
//! boat feeds gpsd's UDP device with the own fix and the targets' AIS, gpsd decodes them, and the
//! planner reads its JSON (`TPV`, `ATT`, `AIS`) — the ROS mission and three Imazu cases on the
//! WAM-V, with the outcomes of the in-process `sim`.
//!
//! Without gpsd on the machine the tests say so and pass, unless `DGPMP2_REQUIRE_GPSD` is set (as
//! `.ci/run` sets it, having installed gpsd): there they fail.

use std::net::{TcpStream, UdpSocket};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use live::boat::BoatOptions;
use live::config::{Endpoint, LiveMission};
use live::runner::RunOptions;
use sim::mission::OwnModel;
use sim::scenario::MissionOptions;

const TIME_SCALE: f64 = 20.0;

static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

/// A gpsd on loopback, stopped when dropped.
struct Gpsd(Child);

impl Drop for Gpsd {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// gpsd listening on `port` for clients and on UDP `device` for NMEA; `None` without gpsd.
fn gpsd(port: u16, device: u16) -> Option<Gpsd> {
    let exe = ["/usr/sbin/gpsd", "/usr/bin/gpsd", "/usr/local/sbin/gpsd"].into_iter().find(|p| Path::new(p).exists());
    let Some(exe) = exe else {
        assert!(
            std::env::var_os("DGPMP2_REQUIRE_GPSD").is_none(),
            "DGPMP2_REQUIRE_GPSD is set but gpsd is not installed"
        );
        eprintln!("gpsd is not installed (Debian: apt-get install gpsd): skipped");
        return None;
    };
    let child = Command::new(exe)
        .args(["-N", "-n", "-S", &port.to_string(), &format!("udp://127.0.0.1:{device}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("gpsd starts");
    let g = Gpsd(child);
    let until = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < until, "gpsd did not listen on {port} within 10 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    Some(g)
}

fn check(name: &str, scenario: &str, compliance_too: bool) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (port, device, orders) = (free_port(), free_port(), free_port());
    let Some(_gpsd) = gpsd(port, device) else { return };
    let text = format!(
        "scenario = \"{scenario}\"\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\norder_hz = 20.0\n\
         [input]\ngpsd = \"127.0.0.1:{port}\"\n[output]\nautopilot = \"udp://127.0.0.1:{orders}\"\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = LiveMission::from_toml(&text, &root).expect("a mission file");
    let planner_side = m.clone();
    let planner = std::thread::spawn(move || {
        let options = RunOptions { time_scale: TIME_SCALE, max_time_s: Some(700.0), first_fix_timeout_s: 30.0 };
        live::runner::run(&planner_side, &options, &mut std::io::sink())
    });
    let feed = Some(Endpoint::Udp(format!("127.0.0.1:{device}").parse().expect("an address")));
    let options = BoatOptions { time_scale: TIME_SCALE, max_time_s: 700.0, fix_hz: 20.0, feed, ..Default::default() };
    let (boat, judged) = live::boat::play(&m, &options).expect("the boat plays");
    let summary = planner.join().expect("the planner thread").expect("the planner runs");
    let sim_options = MissionOptions {
        model: OwnModel::ThreeDof(Default::default(), Default::default()),
        colregs: true,
        replan_hz: 10.0,
        max_time_s: 700.0,
        ais_interval_s: Some(2.0),
        ..Default::default()
    };
    let (sim, sim_j) = sim::scenario::fly_scenario(&m.scenario, &sim_options, None).expect("sim flies");
    let compliant = |j: &Option<sim::scenario::Judged>| j.as_ref().is_none_or(|j| j.report.compliant);
    eprintln!(
        "{name} through gpsd: arrived {} in {:.1} s, {:.2} R, compliant {} (in process: {} in {:.1} s, {:.2} R, {}); \
         {} fixes, {} AIS positions, {} gpsd lines rejected",
        boat.reached_goal,
        boat.mission_time_s,
        boat.min_separation_over_r,
        compliant(&judged),
        sim.reached_goal,
        sim.mission_time_s,
        sim.min_separation_over_r,
        compliant(&sim_j),
        summary.fix.accepted,
        summary.tracker.positions,
        summary.gpsd_rejected,
    );
    assert!(summary.fix.accepted > 100 && summary.tracker.positions > 10, "gpsd's TPV and AIS were read");
    // gpsd 3.22 itself now and then writes a malformed ATT object (a doubled comma, a missing one,
    // uninitialised numbers) after a ROT sentence: counted and passed over, never fatal
    assert!(
        summary.gpsd_rejected * 100 <= summary.lines.0,
        "{} of {} lines rejected",
        summary.gpsd_rejected,
        summary.lines.0
    );
    assert!(boat.reached_goal && summary.arrived, "{name}: arrival");
    assert!(!boat.collided && boat.min_separation_over_r >= 1.0, "{name}: {:.2} R", boat.min_separation_over_r);
    if compliance_too {
        assert_eq!(compliant(&judged), compliant(&sim_j), "{name}: compliance as in process");
    }
}

#[test]
fn ros_mission_through_gpsd() {
    check("ros mission", "scenarios/missions/ros_mission.toml", false);
}

#[test]
fn imazu_01_through_gpsd() {
    check("imazu 01", "scenarios/encounters_wamv/imazu_01.toml", true);
}

#[test]
fn imazu_05_through_gpsd() {
    check("imazu 05", "scenarios/encounters_wamv/imazu_05.toml", true);
}

#[test]
fn imazu_11_through_gpsd() {
    check("imazu 11", "scenarios/encounters_wamv/imazu_11.toml", true);
}
