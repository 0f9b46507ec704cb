//! Missions where the straight line to the goal runs into land: the mission follows the shortest
//! route through the water (or the user's waypoints), its bounded horizon ends on that route, and
//! the ship arrives without touching land; without the route the intermediate goal lies on the
//! straight line, behind the land, and the ship never arrives.

use std::sync::Arc;

use nalgebra::{Vector2, Vector4};
use planning::map::{OccupancyGrid, Shape};
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;
use sim::mission::{MissionSettings, OwnModel, run};

/// A fjord with a bend: 2 km × 2 km, a wall from the west shore across most of the way at y = 700 m
/// and one from the east shore at y = 1300 m, so the way north zigzags east, then west.
fn fjord() -> Problem {
    let walls = [
        Shape::Rectangle { min: Vector2::new(0.0, 650.0), max: Vector2::new(1500.0, 750.0) },
        Shape::Rectangle { min: Vector2::new(500.0, 1250.0), max: Vector2::new(2000.0, 1350.0) },
    ];
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 5.0, 400, 400, &walls).unwrap();
    Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(300.0, 100.0, 0.0, 3.0),
        goal: Vector4::new(1000.0, 1900.0, 0.0, 3.0),
        targets: vec![],
    }
}

fn settings() -> PlannerSettings {
    PlannerSettings {
        total_time_s: 1300.0,
        intervals: 40,
        safety_distance_m: 20.0,
        obstacle_sigma: 0.05,
        ..Default::default()
    }
}

fn mission(model: OwnModel, waypoints: Vec<Vector2<f64>>) -> MissionSettings {
    MissionSettings {
        model,
        replan_hz: 1.0,
        cruise_mps: 3.0,
        max_time_s: 2500.0,
        horizon_s: Some(120.0),
        waypoints,
        ..Default::default()
    }
}

#[test]
fn a_bounded_horizon_follows_the_route_round_the_land() {
    let p = fjord();
    for model in [OwnModel::Perfect, OwnModel::Kinematic] {
        let r = run(&p, &settings(), &mut [], &mission(model, vec![])).unwrap();
        eprintln!(
            "{model:?}: {} in {:.0} s, {:.0} m, clearance {:.1} m",
            r.reached_goal, r.mission_time_s, r.path_length_m, r.min_clearance_m
        );
        assert!(r.reached_goal, "{model:?}: stopped at {:?}", r.log.last().map(|l| l.own));
        assert!(r.min_clearance_m > 0.0, "{model:?}: {} m into land", -r.min_clearance_m);
        // the zigzag round the walls' ends is 3.37 km: within 10 % of it
        assert!(r.path_length_m > 3370.0 && r.path_length_m < 3700.0, "{model:?}: {} m", r.path_length_m);
    }
}

#[test]
fn given_waypoints_are_followed() {
    let p = fjord();
    // by the waypoints' own way: wide of the walls' ends
    let wp = vec![
        Vector2::new(1800.0, 500.0),
        Vector2::new(1800.0, 900.0),
        Vector2::new(250.0, 1100.0),
        Vector2::new(250.0, 1500.0),
    ];
    let r = run(&p, &settings(), &mut [], &mission(OwnModel::Perfect, wp.clone())).unwrap();
    assert!(r.reached_goal && r.min_clearance_m > 0.0, "{} {}", r.reached_goal, r.min_clearance_m);
    for w in &wp {
        let nearest = r.log.iter().map(|l| (l.own - w).norm()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 60.0, "passed {w:?} at {nearest:.0} m");
    }
}

#[test]
fn a_waypoint_on_land_or_off_the_map_is_named() {
    let p = fjord();
    let on_land = run(&p, &settings(), &mut [], &mission(OwnModel::Perfect, vec![Vector2::new(800.0, 700.0)]));
    let e = on_land.unwrap_err().to_string();
    assert!(e.contains("waypoints[0]") && e.contains("on land"), "{e}");
    let off = run(
        &p,
        &settings(),
        &mut [],
        &mission(OwnModel::Perfect, vec![Vector2::new(100.0, 100.0), Vector2::new(2500.0, 0.0)]),
    );
    let e = off.unwrap_err().to_string();
    assert!(e.contains("waypoints[1]") && e.contains("outside the map"), "{e}");
    let nan = run(&p, &settings(), &mut [], &mission(OwnModel::Perfect, vec![Vector2::new(f64::NAN, 0.0)]));
    assert!(nan.unwrap_err().to_string().contains("waypoints[0].x"));
}
