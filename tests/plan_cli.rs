//! `dgpmp2 plan` as a user runs it: summary, JSON, CSV, plots, and clear errors.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dgpmp2")).args(args).output().expect("dgpmp2 runs")
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dgpmp2-{}-{name}", std::process::id()))
}

#[test]
fn the_lake_plan_json_csv_and_plots() {
    let scenario = root().join("scenarios/lake.toml");
    let (csv, png, svg) = (tmp("lake.csv"), tmp("lake.png"), tmp("lake.svg"));
    let out = run(&[
        "plan",
        scenario.to_str().unwrap(),
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for f in ["path_length_m", "min_clearance_m", "iterations", "final_error"] {
        assert!(v[f].is_number(), "{f}: {v}");
    }
    assert!(v["converged"].is_boolean());
    for f in ["sdf", "graph", "optimize", "total"] {
        assert!(v["timings_ms"][f].is_number(), "timings_ms.{f}: {v}");
    }
    assert!(v["min_clearance_m"].as_f64().unwrap() > 19.0);
    // the CSV is the dense trajectory from start to goal, its length the reported path length
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,vx,vy"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert!((rows[0][1] - 310.0).abs() < 1e-3 && (rows[0][2] - 130.0).abs() < 1e-3);
    let last = rows.last().unwrap();
    assert!((last[0] - 100.0).abs() < 1e-9 && (last[1] - 210.0).abs() < 1e-3 && (last[2] - 260.0).abs() < 1e-3);
    let length: f64 = rows.windows(2).map(|w| ((w[1][1] - w[0][1]).powi(2) + (w[1][2] - w[0][2]).powi(2)).sqrt()).sum();
    assert!((length - v["path_length_m"].as_f64().unwrap()).abs() < 1e-6);
    // the PNG is a 900 × 900 image
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 900);
    // SVG too
    let out = run(&["plan", scenario.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("trajectory"));
    let summary = String::from_utf8(out.stdout).unwrap();
    assert!(summary.contains("minimum clearance"), "{summary}");
    for p in [csv, png, svg] {
        std::fs::remove_file(p).ok();
    }
}

#[test]
fn bad_scenarios_and_plot_names_are_clear_errors() {
    let bad = tmp("bad.toml");
    std::fs::write(&bad, "[map]\ncell_m = 1.0\nwidth_m = 10.0\nheight_m = 10.0\n[start]\nx_m = 1.0\ny_m = 1.0\n[goal]\nx_m = 5.0\ny_m = 5.0\n[planner]\ntotal_time_s = -1.0\n").unwrap();
    let out = run(&["plan", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("planner.total_time_s") && !err.contains("panicked"), "{err}");
    let out =
        run(&["plan", root().join("scenarios/lake.toml").to_str().unwrap(), "--plot", tmp("x.bmp").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains(".png or .svg"));
    std::fs::remove_file(bad).ok();
}

#[test]
fn plan_colregs_json_judges_both_planners() {
    let scenario = root().join("scenarios/colregs/head_on.toml");
    let parse = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["plan", scenario.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    for (extra, planner) in [(&[][..], "D-GPMP2"), (&["--colregs", "--seeds", "2"][..], "D-GPMP2-COLREGs")] {
        let v = parse(extra);
        assert_eq!(v["planner"], planner);
        let t = &v["targets"][0];
        for f in ["encounter", "pass_side", "crossed_ahead", "cpa_m", "tcpa_s", "compliant", "min_separation_m"] {
            assert!(!t[f].is_null(), "{planner}: {f} missing in {t}");
        }
        assert_eq!(t["encounter"], "head_on");
        // the checker's CPA is the plan's time-aligned separation
        assert!((t["cpa_m"].as_f64().unwrap() - t["min_separation_m"].as_f64().unwrap()).abs() < 1e-9);
    }
    let c = parse(&["--colregs"]);
    assert_eq!(c["targets"][0]["pass_side"], "port");
    assert_eq!(c["targets"][0]["compliant"], true);
    assert_eq!(c["seeds"], 4);
    for seeds in ["0", "100000"] {
        let bad = run(&["plan", scenario.to_str().unwrap(), "--colregs", "--seeds", seeds]);
        assert_eq!(bad.status.code(), Some(2), "a usage error");
        assert!(String::from_utf8_lossy(&bad.stderr).contains("--seeds"));
        assert!(String::from_utf8_lossy(&bad.stderr).contains("1..=64"));
    }
}
