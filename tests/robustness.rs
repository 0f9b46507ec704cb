//! Every reproducer of `data/robustness/` (panics, aborts, hangs and silent non-finite answers
//! found by a hostile-user review) run as its README says: each now ends at once with a named error
//! or an honest answer.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `dgpmp2 args` from the project root; fails on a hang (20 s).
fn dgpmp2(args: &[&str]) -> Output {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dgpmp2"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("dgpmp2 {}: still running after 20 s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

/// Exit 1 and an `error:` line naming every one of `words`.
fn named_error(args: &[&str], words: &[&str]) {
    let out = dgpmp2(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "dgpmp2 {}: {err}", args.join(" "));
    let line = err.lines().find(|l| l.starts_with("error: ")).unwrap_or_else(|| panic!("no error line: {err}"));
    for w in words {
        assert!(line.contains(w), "dgpmp2 {}: '{line}' does not name '{w}'", args.join(" "));
    }
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

#[test]
fn panics_and_aborts_are_named_errors() {
    let r = |f: &str| format!("data/robustness/{f}");
    named_error(&["plan", &r("panic_cell_tiny.toml")], &["map.cell_m", "1e-300", "allowed range"]);
    named_error(&["plan", &r("panic_width_1e300.toml")], &["map.width_m", "1e300", "allowed range"]);
    named_error(&["plan", &r("panic_capacity_overflow.toml")], &["map.width_m", "1e20"]);
    named_error(&["plan", &r("panic_interp_points_max.toml")], &["planner.interpolation_points", "[0, 100]"]);
    named_error(&["plan", &r("abort_alloc_grid_1e6.toml")], &["map", "more than the limit"]);
    for f in ["abort_0d406d8d10.toml", "abort_0f295f54fd.toml", "abort_0fabed8a3d.toml", "hang_021f2e133d.toml"] {
        named_error(&["plan", &r(&format!("fuzz/{f}"))], &["map"]);
    }
    named_error(&["plan", &r("fuzz/hang_4b78d97ba8.toml")], &["planner.intervals"]);
    for f in ["panic_046b393483.toml", "panic_0641b28896.toml", "panic_2570edbd02.toml"] {
        named_error(&["plan", &r(&format!("fuzz/{f}"))], &["map.", "allowed range"]);
    }
}

#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    let full = std::fs::File::options().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dgpmp2"))
        .args(["plan", "scenarios/colregs/head_on.toml", "--json"])
        .current_dir(root())
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("error: writing to standard output"), "{err}");
}

#[test]
fn what_used_to_hang_ends_with_a_named_error() {
    named_error(&["plan", "data/robustness/hang_lm_lambda0_p2.toml"], &["planner.lm_lambda_initial", "(0, 1e12]"]);
    named_error(&["plan", "data/robustness/hang_lm_lambda0_lake.toml"], &["planner.lm_lambda_initial"]);
    for t in ["nan", "inf", "-1", "1e300"] {
        named_error(
            &["sim", "data/robustness/hang_sim_maxtime_nan.toml", "--max-time", t],
            &["--max-time", "allowed range"],
        );
    }
}

#[test]
fn silent_non_finite_answers_are_named_errors() {
    named_error(&["plan", "data/robustness/plan_inf_error_rc0_body_radius.toml"], &["body[0].radius_m", "1e300"]);
    named_error(
        &["plan", "data/robustness/plan_inf_error_rc0_boundary_sigma.toml"],
        &["planner.boundary_sigma", "1e-300"],
    );
    named_error(
        &["plan", "data/robustness/plan_converged_true_not_moved.toml"],
        &["planner.lm_lambda_initial", "1e308"],
    );
    named_error(&["g2o", "data/robustness/g2o_lm_inf_rc0.g2o", "--json"], &["not finite"]);
    named_error(&["g2o", "data/robustness/g2o_id_2pow56_aliases_x0.g2o"], &["line 2", "too large"]);
    for f in ["ok_nonfinite_05bd280dcc.toml", "ok_nonfinite_4130a0a524.toml", "ok_nonfinite_41766f846e.toml"] {
        named_error(&["plan", &format!("data/robustness/fuzz/{f}")], &["_mps", "allowed range"]);
    }
    for e in std::fs::read_dir(root().join("data/robustness/fuzz")).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "g2o") {
            let out = dgpmp2(&["g2o", p.to_str().unwrap(), "--json"]);
            match out.status.code() {
                Some(1) => assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: ")),
                Some(0) => {
                    let v = json(&out);
                    assert!(v["final_error"].is_number() && v["initial_error"].is_number(), "{}: {v}", p.display());
                }
                c => panic!("{}: exit {c:?}", p.display()),
            }
        }
    }
}

#[test]
fn a_path_through_land_is_reported_and_exits_3() {
    let f = "data/robustness/plan_through_land_rc0.toml";
    let out = dgpmp2(&["plan", f, "--json"]);
    assert_eq!(out.status.code(), Some(3));
    let v = json(&out);
    assert_eq!(v["feasible"], false);
    let why = v["infeasibilities"][0].as_str().unwrap();
    assert!(why.contains("crosses land") && why.contains("2.81 m"), "{why}");
    assert!(v["min_clearance_m"].as_f64().unwrap() < 0.0);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unsafe: the plan is infeasible"));
    let text = dgpmp2(&["plan", f]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("INFEASIBLE: crosses land"));
    assert_eq!(dgpmp2(&["plan", f, "--allow-infeasible"]).status.code(), Some(0));
    // a feasible plan says so
    let ok = dgpmp2(&["plan", "scenarios/lake.toml", "--json"]);
    assert_eq!(ok.status.code(), Some(0));
    assert_eq!(json(&ok)["feasible"], true);
}

#[test]
fn bad_ais_times_and_positions_are_counted_and_skipped() {
    // a first tag block c:inf used to shift every line to NaN: nothing was replayed
    let out = dgpmp2(&[
        "sim",
        "scenarios/missions/ros_mission.toml",
        "--ais",
        "data/robustness/ais_first_tag_inf_drops_stream.nmea",
        "--datum",
        "50.0,-4.0",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let v = json(&out);
    assert_eq!(v["ais"]["bad_time"], 1);
    assert!(v["ais"]["decoded"].as_u64().unwrap() >= 10, "the rest of the stream is replayed: {v}");
    assert!(v["min_separation_m"].is_number(), "the target was replayed: {v}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 of 20 lines left out"));
    // latitudes of 111.8° and longitudes of 223.7° are no position; a southern datum parses
    for datum in ["50,-4", "-33.86,151.2"] {
        let out = dgpmp2(&[
            "sim",
            "scenarios/missions/ros_mission.toml",
            "--ais",
            "data/robustness/ais_lat_111deg_accepted.nmea",
            "--datum",
            datum,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let v = json(&out);
        // three reports at 111.8° / 223.7° (or the raw extremes); two valid ones make the target
        assert_eq!(v["ais"]["bad_position"], 3, "{v}");
        assert_eq!(v["ais"]["decoded"], 5, "{v}");
    }
    // a log of nothing but bad times is an error, not an empty replay
    let dir = std::env::temp_dir().join(format!("dgpmp2-ais-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.nmea");
    std::fs::write(&bad, "\\c:nan*00\\!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\n").unwrap();
    let args = ["sim", "scenarios/missions/ros_mission.toml", "--ais", bad.to_str().unwrap(), "--datum", "50,-4"];
    named_error(&args, &["no line to replay"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unbounded_options_are_usage_errors_naming_the_range() {
    for (args, words) in [
        (&["bench", "--random", "0"][..], &["--random", "1..=100000"][..]),
        (&["bench", "--random", "10000000"], &["--random", "1..=100000"]),
        (&["plan", "scenarios/lake.toml", "--colregs", "--seeds", "100000"], &["--seeds", "1..=64"]),
    ] {
        let out = dgpmp2(args);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        for w in words {
            assert!(err.contains(w), "{err}");
        }
    }
}

#[test]
fn a_horizon_shorter_than_an_interval_and_a_tolerance_beyond_the_map_are_named() {
    let m = "scenarios/missions/ros_mission.toml";
    named_error(&["sim", m, "--horizon-s", "5", "--interval-s", "10"], &["--horizon-s 5", "one interval"]);
    named_error(&["sim", m, "--goal-tolerance", "1000"], &["--goal-tolerance", "larger than the map"]);
    named_error(&["sim", m, "--goal-tolerance", "nan"], &["--goal-tolerance", "allowed range"]);
    named_error(&["sim", m, "--horizon-s", "-1"], &["--horizon-s", "allowed range"]);
}
