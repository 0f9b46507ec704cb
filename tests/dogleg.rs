//! `factorgraph::Dogleg` follows GTSAM 4.3's `DoglegOptimizer` step for step (its trust-region
//! radius after every iteration on city10000, `data/posegraph/gtsam_dogleg.json`) and solves intel
//! from the file's initial guess, where GTSAM's dogleg throws and Levenberg-Marquardt stalls.

use std::path::PathBuf;

use factorgraph::g2o::PoseGraph2;
use factorgraph::{Dogleg, LevenbergMarquardt, StopReason};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph").join(name)
}

fn gtsam() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(data("gtsam_dogleg.json")).unwrap()).unwrap()
}

#[test]
fn city10000_matches_gtsam_iteration_by_iteration() {
    let pg = PoseGraph2::read(data("city10000.g2o")).unwrap();
    let graph = pg.factor_graph(Some(1e-3)).unwrap();
    let initial = pg.initial_values().unwrap();
    let trace = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let sink = trace.clone();
    let s = Dogleg::default()
        .with_callback(move |i| sink.lock().unwrap().push((i.error, i.trust_radius.unwrap_or(f64::NAN))))
        .optimize(&graph, &initial)
        .unwrap();
    let reference = gtsam();
    let city = &reference["sets"]["city10000"];
    assert_eq!(s.report.iterations as u64, city["iterations"].as_u64().unwrap());
    let expected = city["final_error"].as_f64().unwrap();
    assert!((s.report.final_error - expected).abs() / expected < 1e-6, "{} vs {expected}", s.report.final_error);
    let ours = trace.lock().unwrap();
    for (k, (row, &(error, delta))) in city["trace"].as_array().unwrap().iter().zip(ours.iter()).enumerate() {
        let (e, d) = (row["error"].as_f64().unwrap(), row["delta"].as_f64().unwrap());
        // the same radius schedule exactly; the errors within the chart's difference (GTSAM's Pose2
        // between factor approximates Jr⁻¹ by the identity, this one does not)
        assert!((delta - d).abs() / d < 1e-9, "iteration {}: delta {delta}, GTSAM {d}", k + 1);
        assert!((error - e).abs() / e < 1e-3, "iteration {}: error {error}, GTSAM {e}", k + 1);
    }
}

#[test]
fn intel_from_the_files_guess() {
    let pg = PoseGraph2::read(data("intel.g2o")).unwrap();
    let graph = pg.factor_graph(Some(1e-3)).unwrap();
    let initial = pg.initial_values().unwrap();
    let s = Dogleg::default().optimize(&graph, &initial).unwrap();
    assert!(s.report.stop_reason.converged(), "{:?}", s.report);
    assert!(s.report.final_error <= 107.93, "final error {}", s.report.final_error);
    // where Levenberg-Marquardt with GTSAM's defaults gives up far from it
    let lm = LevenbergMarquardt::default().optimize(&graph, &initial).unwrap();
    assert!(lm.report.final_error > 1e3, "LM reached {}", lm.report.final_error);
    assert!(gtsam()["sets"]["intel"]["error"].as_str().unwrap().contains("Indeterminate"));
}

#[test]
fn m3500_in_gtsams_iterations() {
    let pg = PoseGraph2::read(data("M3500.g2o")).unwrap();
    let s = Dogleg::default().optimize(&pg.factor_graph(Some(1e-3)).unwrap(), &pg.initial_values().unwrap()).unwrap();
    let m = &gtsam()["sets"]["M3500"];
    assert_eq!(s.report.iterations as u64, m["iterations"].as_u64().unwrap());
    assert!((s.report.final_error - m["final_error"].as_f64().unwrap()).abs() < 1e-4);
    assert_ne!(s.report.stop_reason, StopReason::TrustRegionCollapsed);
}
