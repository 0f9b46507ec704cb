//! `dgpmp2 run` and `dgpmp2 boat` as two processes on loopback, as a user runs them (the ROS
//! mission on the WAM-V, 20× real time), and the mission file's errors.

use std::net::UdpSocket;
use std::process::Command;

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

fn mission_file(dir: &std::path::Path, body: &str) -> std::path::PathBuf {
    let path = dir.join("mission.toml");
    std::fs::write(&path, body).expect("a temporary file");
    path
}

#[test]
fn run_and_boat_fly_the_ros_mission_as_two_processes() {
    let dir = tempdir();
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/missions/ros_mission.toml");
    let (nmea, orders) = (free_port(), free_port());
    // a chart plotter listening for the plan as a route
    let plotter = UdpSocket::bind("127.0.0.1:0").expect("a plotter socket");
    plotter.set_read_timeout(Some(std::time::Duration::from_millis(200))).expect("a timeout");
    let plotter_port = plotter.local_addr().expect("an address").port();
    let heard = std::thread::spawn(move || {
        let (mut wpl, mut rte, mut bad) = (0, 0, 0);
        let mut buf = vec![0u8; 65_536];
        let mut quiet = 0;
        while quiet < 10 {
            let Ok(n) = plotter.recv(&mut buf) else {
                quiet += 1;
                continue;
            };
            quiet = 0;
            for line in String::from_utf8_lossy(&buf[..n]).lines() {
                let ok = sim::ais::nmea::checked_body(line).is_ok();
                bad += usize::from(!ok);
                wpl += usize::from(ok && line.get(3..6) == Some("WPL"));
                rte += usize::from(ok && line.get(3..6) == Some("RTE"));
            }
        }
        (wpl, rte, bad)
    });
    let mission = mission_file(
        &dir,
        &format!(
            "scenario = {:?}\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\norder_hz = 20.0\nown_mmsi = 257000001\n\
             [input]\nnmea = [\"udp://127.0.0.1:{nmea}\"]\n[output]\nautopilot = \"udp://127.0.0.1:{orders}\"\n\
             plotter = \"udp://127.0.0.1:{plotter_port}\"\n",
            scenario.display().to_string()
        ),
    );
    let status = dir.join("status.jsonl");
    let plot = dir.join("run.png");
    let exe = env!("CARGO_BIN_EXE_dgpmp2");
    let mut run = Command::new(exe)
        .args(["run", mission.to_str().unwrap(), "--time-scale", "20", "--max-time", "300", "--status"])
        .arg(&status)
        .arg("--plot")
        .arg(&plot)
        .spawn()
        .expect("dgpmp2 run starts");
    let boat = Command::new(exe)
        .args(["boat", mission.to_str().unwrap(), "--time-scale", "20", "--fix-hz", "20", "--json"])
        .output()
        .expect("dgpmp2 boat runs");
    let run_status = run.wait().expect("dgpmp2 run ends");
    assert!(boat.status.success(), "boat: {}", String::from_utf8_lossy(&boat.stderr));
    assert!(run_status.success(), "run exit {run_status:?}");
    let sailed: serde_json::Value = serde_json::from_slice(&boat.stdout).expect("boat --json");
    assert_eq!(sailed["reached_goal"], true);
    assert_eq!(sailed["collided"], false);
    assert!(sailed["min_separation_over_r"].as_f64().unwrap() >= 1.0, "{}", sailed["min_separation_over_r"]);
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&status)
        .expect("the status file")
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON lines"))
        .collect();
    assert_eq!(lines[0]["kind"], "start");
    let end = &lines[lines.len() - 2];
    assert_eq!((end["kind"].as_str(), end["arrived"].as_bool()), (Some("end"), Some(true)));
    // the verdict on what the fix says was sailed, against the traffic as tracked
    let verdict = lines.last().expect("a verdict line");
    assert_eq!((verdict["kind"].as_str(), verdict["reached_goal"].as_bool()), (Some("verdict"), Some(true)));
    assert_eq!(verdict["colregs"]["came_into_risk"], 1);
    let (ours, boats) = (verdict["min_separation_m"].as_f64().unwrap(), sailed["min_separation_m"].as_f64().unwrap());
    assert!((ours - boats).abs() < 1.0, "the run's separation {ours} m against the boat's {boats} m");
    assert!(std::fs::metadata(&plot).map(|m| m.len() > 10_000).unwrap_or(false), "the storyboard");
    assert!(end["ais"]["own"].as_u64().unwrap() > 0, "our own !AIVDO heard as ours: {end}");
    let replans = lines.iter().filter(|l| l["kind"] == "replan").count();
    assert!(replans > 300, "{replans} replans in about 42 s at 10 Hz");
    // every replan line names each planned target's encounter, range and report age
    let planned = lines
        .iter()
        .filter(|l| l["kind"] == "replan")
        .flat_map(|l| l["planned"].as_array().cloned().unwrap_or_default());
    assert!(
        planned.clone().count() > 100
            && planned.clone().all(|p| p["age_s"].as_f64().is_some_and(|a| (0.0..10.0).contains(&a)))
    );
    // the plan went to the plotter as WPL waypoints and RTE routes, every sentence checksummed
    let (wpl, rte, bad) = heard.join().expect("the plotter thread");
    assert!(wpl > replans && rte >= replans, "{wpl} WPL and {rte} RTE for {replans} replans");
    assert_eq!(bad, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_mission_file_is_named_with_what_is_allowed() {
    let dir = tempdir();
    let exe = env!("CARGO_BIN_EXE_dgpmp2");
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/missions/ros_mission.toml");
    let cases = [
        (
            "hull = \"tanker\"\n[input]\nnmea = [\"udp://127.0.0.1:1\"]\n[output]\nautopilot = \"udp://127.0.0.1:2\"\n",
            "kinematic, wamv, telemetron",
        ),
        (
            "[input]\nnmea = [\"serial:///dev/ttyUSB0\"]\n[output]\nautopilot = \"udp://127.0.0.1:2\"\n",
            "udp://host:port",
        ),
        (
            "replan_hz = 0.0\n[input]\nnmea = [\"udp://127.0.0.1:1\"]\n[output]\nautopilot = \"udp://127.0.0.1:2\"\n",
            "replan_hz",
        ),
        ("[input]\nnmea = []\n[output]\nautopilot = \"udp://127.0.0.1:2\"\n", "at least one"),
        (
            "[input]\nnmea = [\"udp://127.0.0.1:1\"]\n[output]\nautopilot = \"udp://127.0.0.1:2\"\n[faults]\nfix_stale_s = 20.0\nfix_lost_s = 5.0\n",
            "fix_lost_s",
        ),
    ];
    for (body, expected) in cases {
        let mission = mission_file(&dir, &format!("scenario = {:?}\n{body}", scenario.display().to_string()));
        let out = Command::new(exe).args(["run", mission.to_str().unwrap()]).output().expect("dgpmp2 run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{body}: {err}");
        assert!(err.contains(expected), "{body}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn tempdir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dgpmp2-live-{}-{}", std::process::id(), free_port()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}
