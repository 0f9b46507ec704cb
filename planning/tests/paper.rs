//! The paper's simulation tables (§6), measured from the trajectories (time-aligned separations).

use std::path::PathBuf;

use planning::planner::{Planner, closest_approach};
use planning::scenario::Scenario;

fn plan(name: &str) -> (Scenario, planning::planner::Plan) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper").join(name);
    let s = Scenario::load(&path).unwrap();
    let p = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    (s, p)
}

#[test]
fn table3_the_smaller_sigma_gives_the_larger_separation() {
    let (s_weak, weak) = plan("table3_weight_0.5.toml");
    let (s_strong, strong) = plan("table3_weight_0.005.toml");
    let (sep_weak, _) = closest_approach(&weak.dense, &s_weak.problem.targets[0]);
    let (sep_strong, _) = closest_approach(&strong.dense, &s_strong.problem.targets[0]);
    assert!(sep_strong > sep_weak, "sigma 0.005: {sep_strong} m, sigma 0.5: {sep_weak} m");
    let r = s_weak.settings.dynamic.safe_radius(&s_weak.problem.targets[0]);
    assert_eq!(r, 9.0);
    assert!(sep_weak >= r, "sigma 0.5 passes within R: {sep_weak} m");
}
