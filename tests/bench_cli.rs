//! `dgpmp2 bench` on the paper's suite and on a seeded random suite.

use std::path::PathBuf;
use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dgpmp2")).args(args).output().expect("dgpmp2 runs")
}

fn json(args: &[&str]) -> Vec<serde_json::Value> {
    let out = run(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap().as_array().unwrap().clone()
}

#[test]
fn the_paper_suite_with_three_planners() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper");
    let rows = json(&["bench", dir.to_str().unwrap(), "--json"]);
    assert!(rows.len() >= 6 && rows.len().is_multiple_of(3));
    for r in &rows {
        for f in [
            "scenario",
            "mode",
            "success",
            "path_length_m",
            "min_clearance_m",
            "min_separation_over_r",
            "plan_ms",
            "compliant",
            "colregs_score",
            "encounters",
            "min_cpa_over_r",
        ] {
            assert!(!r[f].is_null(), "{f} missing in {r}");
        }
        // success is what was measured: separation at least R
        assert_eq!(r["success"].as_bool().unwrap(), r["min_separation_over_r"].as_f64().unwrap() >= 1.0, "{r}");
    }
    let modes: Vec<&str> = rows.iter().map(|r| r["mode"].as_str().unwrap()).collect();
    assert!(modes.contains(&"frozen") && modes.contains(&"constant_velocity") && modes.contains(&"colregs"));
}

#[test]
fn a_seeded_random_suite_is_reproducible() {
    let strip = |rows: Vec<serde_json::Value>| -> Vec<(String, String, f64)> {
        rows.iter()
            .map(|r| (r["scenario"].to_string(), r["mode"].to_string(), r["path_length_m"].as_f64().unwrap()))
            .collect()
    };
    let a = strip(json(&["bench", "--random", "3", "--seed", "11", "--json"]));
    let b = strip(json(&["bench", "--random", "3", "--seed", "11", "--json"]));
    let c = strip(json(&["bench", "--random", "3", "--seed", "12", "--json"]));
    assert_eq!(a.len(), 9);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn bench_needs_a_folder_or_random() {
    let out = run(&["bench"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--random"));
}

#[test]
fn the_closed_loop_bench_flies_four_planners() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/colregs");
    let rows = json(&["bench", dir.to_str().unwrap(), "--closed-loop", "--json"]);
    assert_eq!(rows.len(), 4 * 4);
    let planners: Vec<&str> = rows.iter().map(|r| r["planner"].as_str().unwrap()).collect();
    for p in ["dgpmp2_frozen", "dgpmp2", "dgpmp2_colregs", "dwa"] {
        assert_eq!(planners.iter().filter(|x| **x == p).count(), 4, "{p}");
    }
    for r in &rows {
        for f in ["reached_goal", "collided", "min_separation_over_r", "path_length_m", "mission_time_s", "compliant"] {
            assert!(!r[f].is_null(), "{f} missing in {r}");
        }
        assert!(r["latency_ms"]["p99"].as_f64().unwrap() >= r["latency_ms"]["p50"].as_f64().unwrap());
    }
    // the COLREG planner in closed loop reaches every goal without collision, and keeps R and the
    // rules on all four (the 17 m/s overtaking is replanned every 8.5 m at 2 Hz)
    for r in rows.iter().filter(|r| r["planner"] == "dgpmp2_colregs") {
        assert!(r["reached_goal"] == true && r["collided"] == false, "{r}");
        assert!(r["min_separation_over_r"].as_f64().unwrap() >= 1.0 && r["compliant"] == true, "{r}");
    }
}

#[test]
fn the_random_kinds_and_the_single_start() {
    let names = |rows: &[serde_json::Value]| -> Vec<String> {
        rows.iter().map(|r| r["scenario"].as_str().unwrap().to_string()).collect()
    };
    let long = json(&["bench", "--random", "2", "--kind", "long", "--json"]);
    assert!(names(&long).iter().all(|n| n.starts_with("long-route-")), "{:?}", names(&long));
    let rest = json(&["bench", "--random", "2", "--kind", "rest", "--json"]);
    assert!(names(&rest).iter().all(|n| n.starts_with("random-")));
    let under_way = json(&["bench", "--random", "2", "--json"]);
    assert!(names(&under_way).iter().all(|n| n.starts_with("under-way-")));
    // the paper's single start answers too, and every row has the checker's failures
    let single = json(&["bench", "--random", "2", "--single-start", "--json"]);
    assert_eq!(names(&single), names(&under_way));
    assert!(single.iter().all(|r| r["failures"].is_array()));
    // the rest kind starts from rest: not a closed-loop suite
    let out = run(&["bench", "--random", "2", "--kind", "rest", "--closed-loop"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("open loop only"));
}

#[test]
fn a_failure_of_a_random_suite_can_be_flown_again_alone_and_written_as_a_scenario() {
    // the case named under-way-1000003 is case 0 of seed 1
    let rows = json(&[
        "bench",
        "--random",
        "1",
        "--case",
        "1000003",
        "--closed-loop",
        "--planners",
        "dgpmp2_colregs",
        "--json",
    ]);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["scenario"], "under-way-1000003");
    assert_eq!(rows[0]["planner"], "dgpmp2_colregs");
    let first = json(&["bench", "--random", "1", "--closed-loop", "--planners", "dgpmp2_colregs", "--json"]);
    assert_eq!(first[0]["min_separation_over_r"], rows[0]["min_separation_over_r"], "the same case");
    // an unknown planner is named
    let out = run(&["bench", "--random", "1", "--closed-loop", "--planners", "gpmp3"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("gpmp3"));
    // written as a scenario, `sim` flies the same encounter
    let dir = std::env::temp_dir().join(format!("dgpmp2-write-scenarios-{}", std::process::id()));
    let out = run(&["bench", "--random", "2", "--write-scenarios", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let file = dir.join("under-way-1000003.toml");
    assert!(file.exists() && dir.join("under-way-1000004.toml").exists());
    let out = run(&["sim", file.to_str().unwrap(), "--colregs", "--replan-hz", "2", "--json", "--allow-collision"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let sim: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(sim["scenario"], "under-way-1000003");
    let _ = std::fs::remove_dir_all(&dir);
}
