//! A receding-horizon caller's warm starts ([`WarmStart`]): the kept seed from its own last plan,
//! and an emergency held on from the plan being flown.

use std::sync::Arc;

use colregs::planner::{ColregPlanner, ColregSettings, WarmStart};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::{OccupancyGrid, Shape};
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;

fn settings() -> PlannerSettings {
    PlannerSettings { total_time_s: 30.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() }
}

/// Head-on in open water, or with land to starboard from 4 m east of the route.
fn head_on(land: bool) -> Problem {
    let island = Shape::Rectangle { min: Vector2::new(54.0, 25.0), max: Vector2::new(100.0, 75.0) };
    let shapes = if land { vec![island] } else { vec![] };
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &shapes).unwrap();
    Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(50.0, 5.0, 0.0, 3.0),
        goal: Vector4::new(50.0, 95.0, 0.0, 3.0),
        targets: vec![Target {
            position: Vector2::new(50.0, 95.0),
            speed_mps: 2.0,
            course_deg: 180.0,
            size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
        }],
    }
}

#[test]
fn the_kept_seed_restarts_from_its_own_plan() {
    let problem = head_on(false);
    let one = ColregSettings { seeds: 1, seed: 3, ..Default::default() };
    let planner = ColregPlanner::new(settings(), one).unwrap();
    let cold = planner.plan(&problem).unwrap();
    assert!(cold.report.compliant, "{:?}", cold.report);
    assert!(!cold.emergency);
    assert_eq!(cold.seed_support, cold.plan.support);
    let warm = WarmStart { seed: Some(&cold.seed_support), ..Default::default() };
    let again = planner.plan_tracked(&problem, planner.classify(&problem), warm).unwrap();
    // started at its own optimum, LM stops at once, where the seed trajectory took several steps
    assert!(again.plan.iterations < cold.plan.iterations, "{} vs {}", again.plan.iterations, cold.plan.iterations);
    assert!(again.plan.iterations <= 2, "{}", again.plan.iterations);
    let moved = cold.plan.support.iter().zip(&again.plan.support).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(moved < 0.05, "{moved}");
    assert!(again.report.compliant);
    // a warm start of the wrong length is not used
    let short = WarmStart { seed: Some(&cold.seed_support[..5]), ..Default::default() };
    let fresh = planner.plan_tracked(&problem, planner.classify(&problem), short).unwrap();
    assert_eq!(fresh.plan.iterations, cold.plan.iterations);
}

#[test]
fn an_emergency_is_held_until_the_rules_plan_is_clear_by_a_margin() {
    // land to starboard: every strict seed runs into it or inside R, the emergency passes to port
    let problem = head_on(true);
    let planner = ColregPlanner::new(settings(), ColregSettings::default()).unwrap();
    let first = planner.plan(&problem).unwrap();
    assert!(first.emergency, "{:?}", first.report);
    assert_eq!(first.plan.violations(), 0);
    // held: the emergency restarts from the flown plan (one optimisation that stops at once)
    let warm = WarmStart { flown: Some(&first.plan.support), hold_emergency: true, ..Default::default() };
    let held = planner.plan_tracked(&problem, planner.classify(&problem), warm).unwrap();
    assert!(held.emergency);
    assert_eq!(held.plan.violations(), 0, "{:?}", held.plan.targets);
    assert!(held.plan.iterations <= 2, "{}", held.plan.iterations);
    // the emergency plan keeps clear, so nothing endangers it any more
    assert!(held.endangering.is_empty(), "{:?}", held.endangering);

    // open water: the rules' plan passes well clear, so a held emergency is let go
    let open = head_on(false);
    let rules = planner.plan(&open).unwrap();
    assert!(!rules.emergency && rules.report.compliant);
    let ratio = rules.plan.targets[0].min_separation_m / rules.plan.targets[0].safe_radius_m;
    assert!(ratio >= colregs::planner::EMERGENCY_RELEASE_RATIO, "{ratio}");
    let warm = WarmStart { flown: Some(&first.plan.support), hold_emergency: true, ..Default::default() };
    let released = planner.plan_tracked(&open, planner.classify(&open), warm).unwrap();
    assert!(!released.emergency && released.report.compliant, "{:?}", released.report);
}
