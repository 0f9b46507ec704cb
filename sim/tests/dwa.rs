//! DWA against D-GPMP2 on the paper's comparison (§6.8): (20, 50) → (80, 50), a 6 × 3 m target at
//! (50, 50) coming head-on at 5 m/s.

use std::path::PathBuf;

use nalgebra::Vector2;
use planning::planner::{Planner, closest_approach};
use planning::scenario::Scenario;
use sim::baselines::dwa::{DwaParams, run};

#[test]
fn dwa_and_d_gpmp2_on_the_papers_comparison() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper/dwa_comparison.toml");
    let s = Scenario::load(&path).unwrap();
    let (start, goal) =
        (Vector2::new(s.problem.start[0], s.problem.start[1]), Vector2::new(s.problem.goal[0], s.problem.goal[1]));
    let dwa = run(start, goal, &s.problem.targets, &DwaParams::default());
    let t = std::time::Instant::now();
    let plan = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    let gp_ms = t.elapsed().as_secs_f64() * 1e3;
    let (gp_sep, _) = closest_approach(&plan.dense, &s.problem.targets[0]);
    eprintln!(
        "DWA: path {:.1} m, {:.2} ms over {} cycles, closest {:.1} m; D-GPMP2: path {:.1} m, {:.2} ms, closest {:.1} m (paper: DWA 67.8 m 68.2 ms, D-GPMP2 64.4 m 28.9 ms)",
        dwa.path_length_m, dwa.compute_ms, dwa.cycles, dwa.min_separation_m, plan.path_length_m, gp_ms, gp_sep
    );
    assert!(dwa.reached_goal);
    // DWA keeps its 5 m safe radius (the stretched metric is at least as far as the plain one
    // across the track), measured time-aligned from its track
    assert!(dwa.min_separation_m >= DwaParams::default().safe_radius_m * 0.95, "{}", dwa.min_separation_m);
    assert!(dwa.path_length_m > 60.0 && plan.path_length_m > 60.0);
}
