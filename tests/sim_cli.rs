//! `dgpmp2 sim` as a user runs it: the paper's mission under both models, an AIS replay, the Telemetron on long routes, errors.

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
    // the vessel is judged as a scripted target is, against where it went, and named
    let c = &v["colregs"];
    assert_eq!((c["vessels_heard"].as_u64(), c["came_into_risk"].as_u64()), (Some(1), Some(1)), "{v}");
    let verdict = &c["verdicts"][0];
    assert_eq!(verdict["mmsi"], 235_000_009, "{v}");
    assert_eq!(verdict["name"], "REPLAY", "{v}");
    assert_eq!(verdict["encounter"], "head_on", "{v}");
    assert_eq!((verdict["length_m"].as_f64(), verdict["safe_radius_m"].as_f64()), (Some(6.0), Some(9.0)), "{v}");
    // its CPA is the mission's own time-aligned closest approach to the same reports
    let (cpa, sep) = (verdict["cpa_m"].as_f64().unwrap(), v["min_separation_m"].as_f64().unwrap());
    assert!((cpa - sep).abs() < 0.5, "CPA {cpa} against the mission's {sep}: {v}");
    // the text names it too, and the storyboard draws it
    let png = std::env::temp_dir().join(format!("dgpmp2-{}-replay.png", std::process::id()));
    let args = ["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap(), "--datum", "50.3,-4.1"];
    let out = run(&[&args[..], &["--plot", png.to_str().unwrap()]].concat());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("1 came into risk") && text.contains("235000009 REPLAY: head_on"), "{text}");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // errors name what is wrong
    let out = run(&["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--datum"));
    let out = run(&["sim", scenario.to_str().unwrap(), "--ais", file.to_str().unwrap(), "--datum", "north"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("LAT,LON"));
}

#[test]
fn a_mission_table_sets_the_horizon_the_tolerance_and_the_hull() {
    let base = std::fs::read_to_string(root().join("scenarios/missions/ros_mission.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("dgpmp2-mission-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("m.toml");
    let with = |table: &str| {
        std::fs::write(&file, format!("{base}\n[mission]\n{table}\n")).unwrap();
        run(&["sim", file.to_str().unwrap(), "--json"])
    };
    let out = with(
        "horizon_s = 10.0\ninterval_s = 0.5\ngoal_tolerance_m = 4.0\ntracking_margin_m = 0.5\nlength_m = 2.0\nwidth_m = 1.0",
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["max_plan_horizon_s"].as_f64().unwrap() <= 10.0 + 1e-9, "{v}");
    assert_eq!(v["goal_tolerance_m"], 4.0);
    assert_eq!(v["reached_goal"], true);
    // the command line wins over the file
    std::fs::write(&file, format!("{base}\n[mission]\ngoal_tolerance_m = 4.0\n")).unwrap();
    let v = json(&["sim", file.to_str().unwrap(), "--json", "--goal-tolerance", "6"]);
    assert_eq!(v["goal_tolerance_m"], 6.0);
    for (table, field) in [
        ("horizon_s = -1.0", "mission.horizon_s"),
        ("goal_tolerance_m = nan", "mission.goal_tolerance_m"),
        ("tracking_margin_m = -1.0", "mission.tracking_margin_m"),
        ("length_m = 3.0", "mission.length_m"),
        ("speed = 3.0", "unknown field"),
    ] {
        let out = with(table);
        assert_eq!(out.status.code(), Some(1), "{table}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(field),
            "{table}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_json_has_the_checkers_verdicts_and_the_log_has_velocities() {
    let scenario = root().join("scenarios/encounters/imazu_05.toml");
    let log = std::env::temp_dir().join(format!("dgpmp2-{}-log.csv", std::process::id()));
    let v = json(&["sim", scenario.to_str().unwrap(), "--colregs", "--json", "--log", log.to_str().unwrap()]);
    let verdicts = v["colregs"]["verdicts"].as_array().unwrap();
    assert_eq!(verdicts.len(), 2, "{v}");
    let encounters: Vec<&str> = verdicts.iter().map(|x| x["encounter"].as_str().unwrap()).collect();
    assert_eq!(encounters, ["head_on", "crossing_give_way"]);
    for x in verdicts {
        for f in ["onset_s", "onset_range_m", "cpa_m", "tcpa_s", "pass_side", "crossed_ahead", "compliant", "failures"]
        {
            assert!(!x[f].is_null(), "{f} missing: {x}");
        }
        // the verdict's CPA is the run's separation, measured from the track
        assert!(x["cpa_m"].as_f64().unwrap() >= v["min_separation_m"].as_f64().unwrap() - 1e-9);
    }
    assert_eq!(v["colregs"]["compliant"], verdicts.iter().all(|x| x["compliant"] == true));
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,vx,vy,heading_deg,speed_mps,target0_x,target0_y,target1_x,target1_y"));
    // vx, vy agree with the speed column
    for l in lines.take(50) {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((f[3].hypot(f[4]) - f[6]).abs() < 1e-9, "{l}");
    }
    let _ = std::fs::remove_file(&log);
}

#[test]
fn the_telemetron_gives_way_by_the_rules_to_crossings_that_arise_kilometres_ahead() {
    // long-route Imazu 2 and 9 (15 km at 8.2 m/s, targets starting kilometres away), the way the
    // README's table flies them: the risk of a crossing arises mid-route, and a replan that kept
    // warm-starting the plan made before it (its limits stiff) began the alteration late (case 2)
    // or altered 9° where the rules ask 30° (case 9)
    for case in ["imazu_02", "imazu_09"] {
        let scenario = root().join(format!("scenarios/encounters_long/{case}.toml"));
        let v = json(&[
            "sim",
            scenario.to_str().unwrap(),
            "--model",
            "telemetron",
            "--colregs",
            "--replan-hz",
            "2",
            "--horizon-s",
            "120",
            "--interval-s",
            "3",
            "--max-time",
            "2000",
            "--json",
        ]);
        assert_eq!(v["reached_goal"], true, "{case}");
        assert!(v["min_separation_over_r"].as_f64().unwrap() >= 1.0, "{case}: {}", v["min_separation_over_r"]);
        assert_eq!(v["colregs"]["compliant"], true, "{case}: {}", v["colregs"]["verdicts"]);
    }
}

#[test]
fn a_real_ais_recording_is_judged_against_where_each_vessel_went() {
    use sim::ais::{AisDecoder, AisMessage, LocalFrame};
    // the Danish Maritime Authority's feed (data/ais/README.md), timed by its receiver stamps
    let log = root().join("data/ais/dma_stream_example.nmea");
    let scenario = root().join("scenarios/replays/oresund.toml");
    let a = json(&["ais", log.to_str().unwrap(), "--json"]);
    assert_eq!(a["timing"]["source"], "gatehouse", "{}", a["timing"]);
    assert!((a["timing"]["duration_s"].as_f64().unwrap() - 27.5).abs() < 0.1, "{}", a["timing"]);
    let csv = std::env::temp_dir().join(format!("dgpmp2-{}-oresund.csv", std::process::id()));
    let args = ["sim", scenario.to_str().unwrap(), "--ais", log.to_str().unwrap(), "--colregs", "--json"];
    let v = json(&[&args[..], &["--log", csv.to_str().unwrap()]].concat());
    assert_eq!((v["reached_goal"].as_bool(), v["collided"].as_bool()), (Some(true), Some(false)), "{v}");
    let c = &v["colregs"];
    assert_eq!(c["vessels_heard"], 1390, "{c}");
    let verdicts = c["verdicts"].as_array().unwrap();
    assert!(!verdicts.is_empty(), "{c}");
    // the ferry coming north, head-on: passed port to port outside R, by the rules
    let first = &verdicts[0];
    assert_eq!((first["mmsi"].as_u64(), first["encounter"].as_str()), (Some(265_861_000), Some("head_on")), "{c}");
    assert_eq!((first["pass_side"].as_str(), first["compliant"].as_bool()), (Some("port"), Some(true)), "{c}");
    assert!(first["cpa_m"].as_f64().unwrap() >= first["safe_radius_m"].as_f64().unwrap(), "{c}");
    // every verdict's CPA is the own track's time-aligned closest approach to that vessel's reports
    // (linear between them, dead-reckoned beyond), computed here from the log and the recording
    let own: Vec<(f64, f64, f64)> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').take(3).map(|x| x.parse().unwrap()).collect();
            (f[0], f[1], f[2])
        })
        .collect();
    let (lines, _) = sim::ais::replay::timed_lines(&std::fs::read_to_string(&log).unwrap());
    let frame = LocalFrame::new(56.03, 12.63);
    for verdict in verdicts {
        let mmsi = verdict["mmsi"].as_u64().unwrap() as u32;
        let mut decoder = AisDecoder::new();
        let mut reports: Vec<(f64, nalgebra::Vector2<f64>, nalgebra::Vector2<f64>)> = vec![];
        for (t, line) in &lines {
            for m in decoder.push_line(line) {
                if let AisMessage::Position(p) = m
                    && p.mmsi == mmsi
                    && let (Some(lat), Some(lon)) = (p.lat_deg, p.lon_deg)
                {
                    let course = p.cog_deg.or(p.heading_deg.map(f64::from)).unwrap_or(0.0).to_radians();
                    let speed = p.sog_knots.unwrap_or(0.0) * 1852.0 / 3600.0;
                    let v = nalgebra::Vector2::new(course.sin(), course.cos()) * speed;
                    reports.push((*t, frame.to_local(lat, lon), v));
                }
            }
        }
        reports.sort_by(|a, b| a.0.total_cmp(&b.0));
        let at = |t: f64| {
            let k = reports.partition_point(|r| r.0 <= t);
            match (k.checked_sub(1).map(|i| reports[i]), reports.get(k)) {
                (Some(a), Some(b)) if b.0 > a.0 => a.1 + (b.1 - a.1) * ((t - a.0) / (b.0 - a.0)),
                (Some(a), _) => a.1 + a.2 * (t - a.0),
                (None, Some(b)) => b.1 + b.2 * (t - b.0),
                (None, None) => unreachable!("a vessel judged has reports"),
            }
        };
        let cpa =
            own.iter().map(|&(t, x, y)| (nalgebra::Vector2::new(x, y) - at(t)).norm()).fold(f64::INFINITY, f64::min);
        let judged = verdict["cpa_m"].as_f64().unwrap();
        assert!((judged - cpa).abs() < 1.0, "{mmsi}: CPA {judged:.2} m judged, {cpa:.2} m from its reports");
    }
}
