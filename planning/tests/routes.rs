//! Routes through the water (`planning::route`) and the plans that start from them when the
//! straight line runs into land (`Planner::plan_multi_start`).

use std::sync::Arc;

use nalgebra::{Vector2, Vector4};
use planning::map::{OccupancyGrid, Shape};
use planning::planner::{Planner, PlannerSettings, Problem};
use planning::route::{Route, RouteParams, routes, segment_clearance};
use planning::sdf::SignedDistanceField;

fn sdf_of(shapes: &[Shape], size: usize) -> Arc<SignedDistanceField> {
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, size, size, shapes).unwrap();
    Arc::new(SignedDistanceField::from_grid(&grid))
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Shape {
    Shape::Rectangle { min: Vector2::new(x0, y0), max: Vector2::new(x1, y1) }
}

/// Every segment of a route keeps `clearance` from land.
fn assert_clear(sdf: &SignedDistanceField, r: &Route, clearance: f64) {
    for w in r.waypoints.windows(2) {
        let c = segment_clearance(sdf, w[0], w[1]);
        assert!(c >= clearance - 1e-9, "segment {:?} -> {:?} comes {c:.2} m from land", w[0], w[1]);
    }
}

#[test]
fn around_a_round_island_the_route_is_the_taut_string() {
    // a disc of radius 30 across the line from (100, 10) to (100, 190): the shortest path keeping
    // 5 m runs tangent to the disc of radius 35, along its arc, and tangent again
    let sdf = sdf_of(&[Shape::Circle { centre: Vector2::new(100.0, 100.0), radius: 30.0 }], 200);
    let params =
        RouteParams { min_clearance_m: 5.0, preferred_clearance_m: 5.0, corridor_m: 10.0, ..Default::default() };
    let (a, b) = (Vector2::new(100.0, 10.0), Vector2::new(100.0, 190.0));
    let found = routes(&sdf, a, b, &params).unwrap();
    assert_eq!(found.len(), 2, "one route each way round: {found:?}");
    let (d, r) = (90.0f64, 35.0f64);
    let taut = 2.0 * (d * d - r * r).sqrt() + 2.0 * r * (std::f64::consts::FRAC_PI_2 - (r / d).acos());
    for route in &found {
        assert_clear(&sdf, route, 5.0 - 1.0); // within a cell of the clearance asked
        assert!((route.length_m - taut).abs() / taut < 0.03, "{:.1} m against the taut {taut:.1} m", route.length_m);
        assert_eq!((route.waypoints[0], *route.waypoints.last().unwrap()), (a, b));
    }
    // they go different ways round: one east of the island, one west
    let east = |r: &Route| r.waypoints.iter().map(|p| p.x).fold(f64::MIN, f64::max) > 130.0;
    assert_ne!(east(&found[0]), east(&found[1]));
}

#[test]
fn a_wall_with_a_gap_is_passed_through_the_gap_and_a_wall_without_one_is_an_error() {
    let gap = sdf_of(&[rect(0.0, 95.0, 140.0, 105.0), rect(160.0, 95.0, 200.0, 105.0)], 200);
    let params =
        RouteParams { min_clearance_m: 2.0, preferred_clearance_m: 5.0, corridor_m: 5.0, ..Default::default() };
    let (a, b) = (Vector2::new(20.0, 10.0), Vector2::new(20.0, 190.0));
    let found = routes(&gap, a, b, &params).unwrap();
    assert_eq!(found.len(), 1, "only one way: through the gap");
    let through = found[0].waypoints.iter().any(|p| (p.x - 150.0).abs() < 8.0 && (p.y - 100.0).abs() < 15.0);
    assert!(through, "{:?}", found[0].waypoints);
    assert_clear(&gap, &found[0], 2.0 - 1.0);
    let closed = sdf_of(&[rect(0.0, 95.0, 200.0, 105.0)], 200);
    let e = routes(&closed, a, b, &params).unwrap_err().to_string();
    assert!(e.contains("no way through the water") && e.contains("2.0 m"), "{e}");
    // a gap narrower than the clearance asked is closed too
    let narrow = RouteParams { min_clearance_m: 12.0, ..params };
    assert!(routes(&gap, a, b, &narrow).is_err());
}

#[test]
fn a_start_on_land_far_from_water_is_named() {
    let sdf = sdf_of(&[rect(0.0, 0.0, 200.0, 100.0)], 200);
    let params = RouteParams { corridor_m: 5.0, preferred_clearance_m: 5.0, ..Default::default() };
    let e = routes(&sdf, Vector2::new(100.0, 20.0), Vector2::new(100.0, 180.0), &params).unwrap_err().to_string();
    assert!(e.starts_with("route.start"), "{e}");
    // just inside the shore: the nearest water cell starts it
    let ok = routes(&sdf, Vector2::new(100.0, 98.0), Vector2::new(100.0, 180.0), &params).unwrap();
    assert!(ok[0].length_m > 80.0 && ok[0].length_m < 90.0, "{}", ok[0].length_m);
    let bad = RouteParams { max_routes: 0, ..params };
    assert!(
        routes(&sdf, Vector2::new(100.0, 150.0), Vector2::new(100.0, 180.0), &bad)
            .unwrap_err()
            .to_string()
            .contains("max_routes")
    );
}

#[test]
fn a_route_is_flown_at_constant_speed() {
    let r = Route::new(vec![Vector2::new(0.0, 0.0), Vector2::new(30.0, 40.0), Vector2::new(30.0, 90.0)]);
    assert!((r.length_m - 100.0).abs() < 1e-12);
    let x = r.trajectory(10, 50.0);
    assert_eq!(x.len(), 11);
    for w in x.windows(2) {
        assert!(((w[1].xy() - w[0].xy()).norm() - 10.0).abs() < 1e-9, "equal spacing along a straight leg");
    }
    for s in &x {
        assert!((Vector2::new(s[2], s[3]).norm() - 2.0).abs() < 0.2, "about 2 m/s everywhere: {s:?}");
    }
    assert_eq!((x[0].xy(), x[10].xy()), (Vector2::new(0.0, 0.0), Vector2::new(30.0, 90.0)));
}

/// The three blocks of the issue: the straight line runs through a 30 m-thick block.
fn three_blocks() -> Problem {
    let blocks = [rect(60.0, 100.0, 240.0, 130.0), rect(0.0, 180.0, 120.0, 200.0), rect(170.0, 220.0, 300.0, 240.0)];
    Problem {
        sdf: sdf_of(&blocks, 300),
        body: Default::default(),
        start: Vector4::new(150.0, 20.0, 0.0, 0.0),
        goal: Vector4::new(150.0, 280.0, 0.0, 0.0),
        targets: vec![],
    }
}

#[test]
fn land_across_the_straight_line_is_planned_round_from_the_routes() {
    let p = three_blocks();
    let settings = PlannerSettings { total_time_s: 130.0, intervals: 30, safety_distance_m: 5.0, ..Default::default() };
    // the paper's single start runs into the block and stays there
    let single =
        Planner::new(PlannerSettings { multi_start: false, ..settings.clone() }).unwrap().plan(&p, None).unwrap();
    assert!(single.min_clearance_m < 0.0, "{}", single.min_clearance_m);
    let mut planner = Planner::new(settings).unwrap();
    let routes = planner.land_routes(&p).unwrap();
    assert!(!routes.is_empty());
    let out = planner.plan_multi_start(&p).unwrap();
    assert!(out.plan.feasible(), "{:?}", out.plan.infeasibilities);
    assert!(out.starts[out.chosen].route.is_some(), "the plan kept started from a route");
    // within 10 % of the shortest route through the water
    let shortest = routes.iter().map(|r| r.length_m).fold(f64::INFINITY, f64::min);
    assert!(
        out.plan.path_length_m < 1.1 * shortest,
        "{:.1} m against the route's {shortest:.1} m",
        out.plan.path_length_m
    );
    // plan() takes the same way without targets
    let plain = planner.plan(&p, None).unwrap();
    assert_eq!(plain.path_length_m.to_bits(), out.plan.path_length_m.to_bits());
}

#[test]
fn a_straight_line_clear_of_land_is_planned_as_before() {
    let mut p = three_blocks();
    p.start = Vector4::new(280.0, 20.0, 0.0, 0.0);
    p.goal = Vector4::new(280.0, 90.0, 0.0, 0.0);
    let planner =
        Planner::new(PlannerSettings { total_time_s: 40.0, safety_distance_m: 5.0, ..Default::default() }).unwrap();
    assert!(planner.land_routes(&p).unwrap().is_empty());
}
