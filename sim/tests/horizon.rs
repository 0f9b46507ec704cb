//! A long route at 10 m/s-class speed: with a bounded look-ahead (an intermediate goal on the
//! route, fine intervals) every plan keeps its resolution wherever the ship is, and the mission
//! still arrives clear; planning the whole remaining route in the same number of intervals leaves
//! each interval of the first plans hundreds of metres long.

use std::sync::Arc;

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::OccupancyGrid;
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;
use sim::mission::{MissionSettings, OwnModel, run};
use sim::target::{Scripted, TargetModel};

/// 15 km north at 8.2 m/s (the field's long Imazu routes); a 6 × 3 m target head-on at 8.2 m/s,
/// meeting us halfway at t = 915 s.
fn problem() -> Problem {
    let grid = OccupancyGrid::from_shapes(Vector2::new(-10000.0, -10000.0), 50.0, 400, 400, &[]).unwrap();
    let target = Target {
        position: Vector2::new(0.0, 7500.0),
        speed_mps: 8.2,
        course_deg: 180.0,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(0.0, -7500.0, 0.0, 8.2),
        goal: Vector4::new(0.0, 7500.0, 0.0, 8.2),
        targets: vec![target],
    }
}

#[test]
fn a_bounded_horizon_keeps_a_long_route_clear() {
    let p = problem();
    let settings = PlannerSettings {
        total_time_s: 15000.0 / 8.2,
        intervals: 40,
        interpolation_points: 4,
        safety_distance_m: 1.0,
        obstacle_sigma: 0.1,
        ..Default::default()
    };
    let fly = |horizon_s: Option<f64>, max_interval_s: Option<f64>| {
        let mut targets: Vec<Box<dyn TargetModel>> = vec![Box::new(Scripted::new(p.targets[0], vec![]))];
        let m = MissionSettings {
            model: OwnModel::Kinematic,
            replan_hz: 2.0,
            cruise_mps: 8.2,
            max_time_s: 2000.0,
            horizon_s,
            max_interval_s,
            ..Default::default()
        };
        run(&p, &settings, &mut targets, &m).unwrap()
    };
    let bounded = fly(Some(120.0), None); // 3 s intervals
    let whole = fly(None, None); // 46 s intervals at the start: 375 m each
    let default = fly(None, MissionSettings::default().max_interval_s); // at most 5 s intervals
    eprintln!(
        "bounded: {:.1} m ({:.2} R), goal {} in {:.0} s; whole route: {:.1} m ({:.2} R)",
        bounded.min_separation_m,
        bounded.min_separation_over_r,
        bounded.reached_goal,
        bounded.mission_time_s,
        whole.min_separation_m,
        whole.min_separation_over_r
    );
    assert!(bounded.reached_goal && !bounded.collided);
    assert!(bounded.min_separation_over_r >= 1.0, "{} m", bounded.min_separation_m);
    // every plan of the bounded mission looks 120 s ahead at most, in 3 s intervals; without the
    // bound the first plans span the whole route
    assert!(bounded.max_plan_horizon_s <= 120.0 + 1e-9, "{}", bounded.max_plan_horizon_s);
    assert!(whole.max_plan_horizon_s > 1800.0, "{}", whole.max_plan_horizon_s);
    assert!(whole.reached_goal && !whole.collided);
    // by default, intervals of at most 5 s: 200 s ahead in 40
    assert!((default.max_plan_horizon_s - 200.0).abs() < 1e-9, "{}", default.max_plan_horizon_s);
    assert!(default.reached_goal && !default.collided && default.min_separation_over_r >= 1.0);
}
