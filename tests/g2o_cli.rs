//! `dgpmp2 g2o` on the standard pose graphs reaches the reference final errors.

use std::path::PathBuf;
use std::process::Command;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph").join(name)
}

fn reference() -> serde_json::Value {
    let text =
        std::fs::read_to_string(data("reference.json")).expect("data/posegraph/reference.json ships with the project");
    serde_json::from_str(&text).expect("reference.json parses")
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dgpmp2")).args(args).output().expect("dgpmp2 runs")
}

fn optimise(set: &str) -> serde_json::Value {
    let r = reference();
    let optimizer = r[set]["optimizer"].as_str().unwrap();
    let file = data(&format!("{set}.g2o"));
    let out = run(&["g2o", file.to_str().unwrap(), "--optimizer", optimizer, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let expected = r[set]["final_error"].as_f64().unwrap();
    let got = v["final_error"].as_f64().unwrap();
    assert!((got - expected).abs() / expected <= 1e-3, "{set}: final error {got}, reference {expected}");
    for field in ["iterations", "initial_error", "time_ms"] {
        assert!(v[field].is_number(), "{field} missing: {v}");
    }
    assert!(v["initial_error"].as_f64().unwrap() > got);
    v
}

#[test]
fn m3500_lm() {
    let v = optimise("M3500");
    assert!(v["iterations"].as_u64().unwrap() <= 10);
}

#[test]
fn manhattan_olson_3500_lm() {
    optimise("manhattanOlson3500");
}

#[test]
fn city10000_lm() {
    optimise("city10000");
}

/// The 3-D sets reach the reference within 1e-5 (GTSAM 4.3 and factrs agree to that).
fn optimise_3d(set: &str) -> serde_json::Value {
    let v = optimise(set);
    let expected = reference()[set]["final_error"].as_f64().unwrap();
    let got = v["final_error"].as_f64().unwrap();
    assert!((got - expected).abs() / expected <= 1e-5, "{set}: final error {got}, reference {expected}");
    assert_eq!(v["dimension"], "SE(3)");
    v
}

#[test]
fn sphere2500_lm() {
    let v = optimise_3d("sphere2500");
    assert!(v["iterations"].as_u64().unwrap() <= 10);
}

#[test]
fn parking_garage_lm() {
    optimise_3d("parking-garage");
}

#[test]
fn a_3d_graph_round_trips_through_out() {
    let out_path = std::env::temp_dir().join(format!("dgpmp2-garage-{}.g2o", std::process::id()));
    let input = data("parking-garage.g2o");
    let out = run(&["g2o", input.to_str().unwrap(), "--out", out_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // the written graph is already optimal: optimising it again starts at the reference error
    let again = run(&["g2o", out_path.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    let expected = reference()["parking-garage"]["final_error"].as_f64().unwrap();
    assert!((v["initial_error"].as_f64().unwrap() - expected).abs() / expected < 1e-4, "{v}");
    let _ = std::fs::remove_file(&out_path);
    let lago = run(&["g2o", input.to_str().unwrap(), "--init", "lago"]);
    assert_eq!(lago.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&lago.stderr).contains("--init lago is for 2-D graphs"));
}

#[test]
fn intel_dogleg_from_the_files_guess() {
    let file = data("intel.g2o");
    let out = run(&["g2o", file.to_str().unwrap(), "--optimizer", "dogleg", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["optimizer"], "dogleg");
    assert!(v["final_error"].as_f64().unwrap() <= 107.93, "{v}");
}

#[test]
fn intel_gn() {
    optimise("intel");
}

#[test]
fn intel_lm_converges_from_a_lago_start() {
    // From the file's guess LM stalls (as GTSAM's and factrs's do); from LAGO it reaches the optimum.
    let file = data("intel.g2o");
    let out = run(&["g2o", file.to_str().unwrap(), "--init", "lago", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let expected = reference()["intel"]["final_error"].as_f64().unwrap();
    let got = v["final_error"].as_f64().unwrap();
    assert!((got - expected).abs() / expected <= 1e-3, "intel LM from LAGO: {got}, reference {expected}");
    assert_eq!(v["converged"], true);
}

#[test]
fn the_embedded_default_runs_and_writes_the_optimised_graph() {
    let out_path = std::env::temp_dir().join(format!("dgpmp2-m3500-{}.g2o", std::process::id()));
    let input = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph/M3500.g2o");
    let out = run(&["g2o", input.to_str().unwrap(), "--out", out_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("iterations") && text.contains("error"), "{text}");
    // the written graph is the optimum: optimising it again starts at the final error
    let again = run(&["g2o", out_path.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert!(v["initial_error"].as_f64().unwrap() < 69.5, "{v}");
    std::fs::remove_file(out_path).ok();
}

#[test]
fn a_bad_file_is_a_clear_error_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("dgpmp2-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.g2o");
    std::fs::write(&bad, "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 oops 1 0 0 1 0 1\n").unwrap();
    let out = run(&["g2o", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("g2o line 3") && err.contains("oops"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let missing = run(&["g2o", dir.join("nope.g2o").to_str().unwrap()]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("nope.g2o"));
    std::fs::remove_dir_all(dir).ok();
}

/// `g2o --incremental` (iSAM2, pose by pose) ends within 0.1 % of the batch reference, writes one
/// CSV line per step, and refuses the batch-only LAGO start by name.
#[test]
fn m3500_incremental_reaches_the_batch_reference() {
    let file = data("M3500.g2o");
    let csv = std::env::temp_dir().join(format!("dgpmp2-isam2-steps-{}.csv", std::process::id()));
    let out = run(&["g2o", file.to_str().unwrap(), "--incremental", "--json", "--steps-csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let expected = reference()["M3500"]["final_error"].as_f64().unwrap();
    let got = v["final_error"].as_f64().unwrap();
    assert!((got - expected).abs() / expected <= 1e-3, "final error {got}, batch {expected}");
    assert_eq!(v["optimizer"], "isam2");
    for q in ["p50", "p99", "max"] {
        assert!(v["step_ms"][q].as_f64().unwrap() > 0.0, "{v}");
    }
    let steps = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).ok();
    assert_eq!(steps.lines().count(), 3501, "a header and one line per pose");
    assert!(steps.starts_with("step,ms,relinearized,eliminated,cliques,solved,"));
    let out = run(&["g2o", file.to_str().unwrap(), "--incremental", "--init", "lago"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--init lago is for the batch optimisers"));
    let out = run(&["g2o", file.to_str().unwrap(), "--incremental", "--relinearize-skip", "0"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("relinearize_skip"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
