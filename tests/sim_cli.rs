//! `dgpmp2 sim` as a user runs it: the paper's mission under both models, an AIS replay, errors.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dgpmp2")).args(args).output().expect("dgpmp2 runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_ros_mission_json_under_both_models() {
    let scenario = root().join("scenarios/missions/ros_mission.toml");
    let png = std::env::temp_dir().join(format!("dgpmp2-{}-story.png", std::process::id()));
    for model in ["perfect", "3dof"] {
        let v = json(&["sim", scenario.to_str().unwrap(), "--model", model, "--json", "--plot", png.to_str().unwrap()]);
        for f in ["collided", "min_separation_m", "path_length_m", "mission_time_s", "reached_goal"] {
            assert!(!v[f].is_null(), "{f} missing: {v}");
        }
        for q in ["p50", "p99", "max"] {
            assert!(v["replan_latency_ms"][q].as_f64().unwrap() > 0.0, "{v}");
        }
        assert_eq!(v["reached_goal"], true, "{model}: {v}");
        assert_eq!(v["collided"], false, "{model}: {v}");
        assert!(v["min_separation_over_r"].as_f64().unwrap() >= 1.0, "{model}: {v}");
        assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    }
}

#[test]
fn an_ais_replay_drives_the_picture() {
    use sim::ais::{Broadcast, LocalFrame};
    // a head-on target broadcasting every 2 s from t = 6 s, recorded with tag-block times
    let frame = LocalFrame::new(50.3, -4.1);
    // a line without a tag block is timed a second after the previous (here: the start)
    let mut text = String::from("!AIVDM,1,1,,A,garbage,0*00\n");
    for k in 0..30 {
        let t = 6.0 + 2.0 * k as f64;
        let (lat, lon) = frame.to_geodetic(nalgebra::Vector2::new(50.0, 50.0 - 1.0 * t));
        let b = Broadcast {
            mmsi: 235_000_009,
            lat_deg: lat,
            lon_deg: lon,
            sog_knots: 3600.0 / 1852.0,
            cog_deg: 180.0,
            second: 0,
            name: "REPLAY".into(),
            dimensions: [3, 3, 2, 1],
        };
        let tag = format!("c:{}", 1_765_000_000 + t as i64);
        let cs = tag.bytes().fold(0u8, |a, b| a ^ b);
        text.push_str(&format!("\\{tag}*{cs:02X}\\{}\n", b.sentence()));
    }
    let file = std::env::temp_dir().join(format!("dgpmp2-{}-replay.nmea", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let scenario = root().join("scenarios/missions/ros_mission.toml");
    let v =
        json(&["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap(), "--datum", "50.3,-4.1", "--json"]);
    assert_eq!(v["reached_goal"], true, "{v}");
    assert_eq!(v["collided"], false, "{v}");
    assert!(v["ais"]["decoded"].as_u64().unwrap() >= 20, "{v}");
    assert_eq!(v["ais"]["bad_checksum"].as_u64().unwrap() + v["ais"]["malformed"].as_u64().unwrap(), 1, "{v}");
    // errors name what is wrong
    let out = run(&["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--datum"));
    let out = run(&["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap(), "--datum", "north"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("LAT,LON"));
}
