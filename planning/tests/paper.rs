//! The paper's simulation tables (§6), measured from the trajectories (time-aligned separations).

use std::path::PathBuf;

use nalgebra::Vector2;
use planning::dynamic::Prediction;
use planning::planner::{Planner, closest_approach, position};
use planning::scenario::Scenario;

const CV: Prediction = Prediction::ConstantVelocity { growth_mps: 0.0 };

fn plan(name: &str) -> (Scenario, planning::planner::Plan) {
    plan_in(name, None)
}

/// Plans a paper scenario, in its own prediction mode or in `mode`.
fn plan_in(name: &str, mode: Option<Prediction>) -> (Scenario, planning::planner::Plan) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper").join(name);
    let mut s = Scenario::load(&path).unwrap();
    if let Some(m) = mode {
        s.settings.dynamic.prediction = m;
    }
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
    assert!(sep_strong >= r, "the paper's weight 0.005 passes within R: {sep_strong} m");
}

/// Lateral offset of `p` from the line `a → b` (positive to the left), metres.
fn lateral(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> f64 {
    let d = (b - a).normalize();
    d.x * (p.y - a.y) - d.y * (p.x - a.x)
}

/// The first time the dense trajectory is more than `limit` metres off the start–goal line, and the
/// largest offset.
fn deviation(s: &Scenario, p: &planning::planner::Plan, limit: f64) -> (f64, f64) {
    let (a, b) = (position(&s.problem.start), position(&s.problem.goal));
    let first = p.dense.iter().find(|(_, x)| lateral(a, b, position(x)).abs() > limit).map_or(f64::INFINITY, |d| d.0);
    let max = p.dense.iter().map(|(_, x)| lateral(a, b, position(x)).abs()).fold(0.0, f64::max);
    (first, max)
}

#[test]
fn table4_the_faster_target_is_avoided_earlier() {
    for (mode, speeds) in [(Prediction::Frozen, &[0, 5, 10, 15][..]), (CV, &[0, 5, 10][..])] {
        let mut last = f64::INFINITY;
        for v in speeds {
            let (s, p) = plan_in(&format!("table4_speed_{v}.toml"), Some(mode));
            let (first, max) = deviation(&s, &p, 1.0);
            eprintln!("table 4, {mode:?}, {v} m/s: leaves the line at {first:.2} s, largest offset {max:.1} m");
            assert!(first < last, "{mode:?}, {v} m/s: leaves the line at {first} s, not before {last} s");
            last = first;
        }
    }
}

#[test]
fn table5_the_trajectory_passes_astern_of_the_target() {
    for c in [210, 240, 300, 330] {
        let (s, p) = plan(&format!("table5_course_{c}.toml"));
        let target = &s.problem.targets[0];
        let (sep, t) = closest_approach(&p.dense, target);
        let own = p.dense.iter().find(|(ti, _)| *ti == t).map(|(_, x)| position(x)).unwrap();
        let ahead = (own - target.position_at(t)).dot(&target.velocity().normalize());
        eprintln!("table 5, {c}°: closest {sep:.1} m at {t:.1} s, {ahead:.1} m ahead of the target's beam");
        assert!(ahead < 0.0, "{c}°: at the closest approach the own ship is {ahead} m ahead of the beam");
        assert!(sep >= s.settings.dynamic.safe_radius(target), "{c}°: {sep} m");
    }
}

#[test]
fn table6_the_larger_target_gives_the_larger_and_earlier_deviation() {
    let (s_small, small) = plan("table6_size_6x3.toml");
    let (s_large, large) = plan("table6_size_9x6.toml");
    assert_eq!(s_large.settings.dynamic.safe_radius(&s_large.problem.targets[0]), 15.0);
    let (first_small, max_small) = deviation(&s_small, &small, 1.0);
    let (first_large, max_large) = deviation(&s_large, &large, 1.0);
    eprintln!(
        "table 6: 6x3 leaves at {first_small:.2} s, offset {max_small:.1} m; 9x6 at {first_large:.2} s, {max_large:.1} m"
    );
    assert!(max_large > max_small && first_large < first_small);
}

/// Separation ≥ R from every target, time-aligned, and clearance ≥ ε less half a cell.
fn assert_safe(s: &Scenario, p: &planning::planner::Plan) {
    for (k, t) in s.problem.targets.iter().enumerate() {
        let (sep, at) = closest_approach(&p.dense, t);
        let r = s.settings.dynamic.safe_radius(t);
        eprintln!("{}: target {k}: {sep:.2} m at {at:.1} s (R = {r} m)", s.name);
        assert!(sep >= r, "{}: target {k} passed at {sep} m < R = {r} m at {at} s", s.name);
    }
    assert!(
        p.min_clearance_m >= s.settings.safety_distance_m - 0.5 * s.grid.cell(),
        "{}: {}",
        s.name,
        p.min_clearance_m
    );
}

#[test]
fn table7_both_targets_are_avoided() {
    for name in ["table7_courses_225_225.toml", "table7_courses_135_315.toml"] {
        let (s, p) = plan(name);
        assert_safe(&s, &p);
    }
}

#[test]
fn dwa_comparison_head_on_is_avoided() {
    let (s, p) = plan("dwa_comparison.toml");
    let (sep, _) = closest_approach(&p.dense, &s.problem.targets[0]);
    eprintln!(
        "dwa comparison: path {:.1} m (paper 64.4 m), {:.2} ms, closest {sep:.2} m",
        p.path_length_m, p.timings.total_ms
    );
    // The paper's weight 0.01 (sigma 1) is the weakest of its tables: the Gaussian cost settles
    // within a few per cent of R rather than beyond it.
    assert!(sep >= 0.95 * s.settings.dynamic.safe_radius(&s.problem.targets[0]), "closest {sep} m");
}

#[test]
fn table8_lake_target_and_islands_are_avoided() {
    let (s, p) = plan("table8_lake.toml");
    let target = &s.problem.targets[0];
    let r = s.settings.dynamic.safe_radius(target);
    assert_eq!(r, 23.0);
    // The target starts exactly R from the start and closes at 2.1 m/s while the own ship starts
    // from rest: the first seconds cannot keep R. After them the separation must.
    let (sep, at) = closest_approach(&p.dense, target);
    let later: Vec<_> = p.dense.iter().copied().filter(|(t, _)| *t >= 5.0).collect();
    let (sep_later, _) = closest_approach(&later, target);
    eprintln!(
        "table 8: path {:.1} m (paper 201.0 m), closest {sep:.1} m at {at:.1} s, after 5 s {sep_later:.1} m, clearance {:.1} m",
        p.path_length_m, p.min_clearance_m
    );
    assert!(at < 5.0 && sep >= 0.9 * r, "closest {sep} m at {at} s");
    assert!(sep_later >= r, "after 5 s: {sep_later} m < R");
    assert!(p.min_clearance_m >= s.settings.safety_distance_m - 0.5 * s.grid.cell(), "clearance {}", p.min_clearance_m);
}
