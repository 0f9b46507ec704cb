//! The planner's claims, measured from the trajectories it returns, and its errors on bad input.

use std::path::PathBuf;
use std::sync::Arc;

use factorgraph::testing::assert_jacobians;
use factorgraph::{Factor1, Factor2, NoiseModel, Values, X};
use nalgebra::{Vector2, Vector4};
use planning::Error;
use planning::map::{OccupancyGrid, Shape};
use planning::obstacle::{BodyCircle, StaticObstacle};
use planning::planner::{Planner, PlannerSettings, Problem, min_clearance};
use planning::scenario::Scenario;
use planning::sdf::SignedDistanceField;
use proptest::prelude::*;

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

fn problem(shapes: &[Shape], start: (f64, f64), goal: (f64, f64)) -> Problem {
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, shapes).unwrap();
    Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(start.0, start.1, 0.0, 0.0),
        goal: Vector4::new(goal.0, goal.1, 0.0, 0.0),
        targets: vec![],
    }
}

#[test]
fn an_empty_map_keeps_the_straight_line() {
    let p = problem(&[], (20.0, 50.0), (80.0, 30.0));
    let settings =
        PlannerSettings { total_time_s: 10.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() };
    let plan = Planner::new(settings).unwrap().plan(&p, None).unwrap();
    let distance = (60.0f64 * 60.0 + 20.0 * 20.0).sqrt();
    assert!((plan.path_length_m - distance).abs() < 1e-6, "{} vs {distance}", plan.path_length_m);
    // every dense point on the segment
    for (_, x) in &plan.dense {
        let t = (x[0] - 20.0) / 60.0;
        assert!((x[1] - (50.0 - 20.0 * t)).abs() < 1e-6);
    }
}

#[test]
fn an_island_between_start_and_goal_is_avoided_with_the_safety_distance() {
    let island = Shape::Circle { centre: Vector2::new(50.0, 50.0), radius: 10.0 };
    let p = problem(&[island], (15.0, 51.0), (85.0, 49.0));
    let settings =
        PlannerSettings { total_time_s: 20.0, safety_distance_m: 5.0, obstacle_sigma: 0.05, ..Default::default() };
    let mut planner = Planner::new(settings).unwrap();
    let plan = planner.plan(&p, None).unwrap();
    // measured on the dense trajectory, independently of the planner's own number
    let measured = min_clearance(&p.sdf, &p.body, plan.dense.iter().map(|(_, x)| x));
    assert_eq!(measured, plan.min_clearance_m);
    assert!(measured >= 5.0 - 0.1, "clearance {measured} m for ε = 5 m");
    // it went round: the closest pass is not through the island's centre
    let closest = plan
        .dense
        .iter()
        .map(|(_, x)| (Vector2::new(x[0], x[1]) - Vector2::new(50.0, 50.0)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(closest >= 15.0 - 0.1, "{closest}");
    assert!(plan.path_length_m > 70.0);
    // warm start from the plan, same structure: the symbolic factorisation is reused
    let again = planner.plan(&p, Some(&plan.support)).unwrap();
    assert!(again.reused_structure);
    assert!(again.iterations <= plan.iterations);
}

#[test]
fn the_lake_scenario_is_clear_of_land() {
    let s = Scenario::load(scenarios().join("lake.toml")).unwrap();
    let plan = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    assert!(plan.min_clearance_m > 0.0, "touches land: {}", plan.min_clearance_m);
    assert!(plan.min_clearance_m >= s.settings.safety_distance_m - 0.5, "{}", plan.min_clearance_m);
    let start = plan.dense.first().unwrap().1;
    let goal = plan.dense.last().unwrap().1;
    assert!((start[0] - 310.0).abs() < 1e-3 && (start[1] - 130.0).abs() < 1e-3);
    assert!((goal[0] - 210.0).abs() < 1e-3 && (goal[1] - 260.0).abs() < 1e-3);
}

#[test]
fn the_anchor_problems_reproduce_gpmp2() {
    // gpmp2 on GTSAM (data/anchors/README.md): P1 error 21.6000009 in 6 iterations;
    // P2 error 4.52412 in 8 iterations, path 195.6 m, clearance 19.955 m.
    let p1 = Scenario::load(scenarios().join("anchors/p1.toml")).unwrap();
    let plan = Planner::new(p1.settings.clone()).unwrap().plan(&p1.problem, None).unwrap();
    assert!((plan.final_error - 21.6).abs() < 1e-4, "{}", plan.final_error);
    // gpmp2 plans from its one start (ours, single-start, is the paper's algorithm)
    let p2 = Scenario::load(scenarios().join("anchors/p2.toml")).unwrap();
    let single = PlannerSettings { multi_start: false, ..p2.settings.clone() };
    let plan = Planner::new(single).unwrap().plan(&p2.problem, None).unwrap();
    assert!(plan.final_error <= 4.52412 * 1.001, "{}", plan.final_error);
    assert!((plan.path_length_m - 195.6).abs() < 1.0, "{}", plan.path_length_m);
    assert!(plan.min_clearance_m >= 19.9, "{}", plan.min_clearance_m);
    // the default planner also starts along the route round the islands the straight line
    // crosses: a lower cost, a shorter path, the safety distance kept
    let ours = Planner::new(p2.settings.clone()).unwrap().plan(&p2.problem, None).unwrap();
    assert!(ours.final_error < plan.final_error, "{} against {}", ours.final_error, plan.final_error);
    assert!(ours.path_length_m < plan.path_length_m - 10.0, "{}", ours.path_length_m);
    assert!(ours.min_clearance_m >= 19.9, "{}", ours.min_clearance_m);
}

#[test]
fn linearised_trials_leave_the_iterates_unchanged() {
    // P2 and the lake reject steps (P2: 14 solves in 8 iterations), so both the speculative
    // linearisations and the fallback after the first rejection are exercised
    for name in ["anchors/p2.toml", "lake.toml", "paper/table4_speed_5.toml"] {
        let s = Scenario::load(scenarios().join(name)).unwrap();
        let planner = Planner::new(s.settings.clone()).unwrap();
        let graph = planner.build_graph(&s.problem).unwrap();
        let mut v = Values::new();
        for (i, x) in planner.initial_guess(&s.problem).iter().enumerate() {
            v.insert(planning::planner::state_key(i), *x).unwrap();
        }
        let run = |linearize_trials| {
            let params = factorgraph::LevenbergMarquardtParams { linearize_trials, ..s.settings.lm };
            factorgraph::LevenbergMarquardt::new(params).optimize(&graph, &v).unwrap()
        };
        let (fast, plain) = (run(true), run(false));
        let (a, b) = (&fast.report, &plain.report);
        assert_eq!((a.iterations, a.linear_solves), (b.iterations, b.linear_solves), "{name}");
        assert!((a.final_error - b.final_error).abs() <= 1e-12 * b.final_error, "{name}: {a:?} vs {b:?}");
        for i in 0..=s.settings.intervals {
            let k = planning::planner::state_key(i);
            let (x, y) = (fast.values.get::<Vector4<f64>>(k).unwrap(), plain.values.get::<Vector4<f64>>(k).unwrap());
            assert!((x - y).norm() <= 1e-9, "{name}: state {i}: {x} vs {y}");
        }
        if name == "anchors/p2.toml" {
            assert!(b.linear_solves > b.iterations, "P2 should reject steps: {b:?}");
        }
    }
}

fn scenario_error(text: &str) -> String {
    Scenario::from_toml(text, &scenarios(), "test").unwrap_err().to_string()
}

const GOOD: &str = r#"
[map]
width_m = 100.0
height_m = 100.0
cell_m = 1.0
circles = [{ x_m = 50.0, y_m = 50.0, radius_m = 10.0 }]
[start]
x_m = 20.0
y_m = 50.0
[goal]
x_m = 80.0
y_m = 50.0
[planner]
total_time_s = 10.0
"#;

#[test]
fn bad_scenarios_are_errors_that_name_the_field() {
    assert!(Scenario::from_toml(GOOD, &scenarios(), "test").is_ok());
    let cases = [
        (GOOD.replace("x_m = 20.0", "x_m = 50.0"), "start"),
        (GOOD.replace("x_m = 80.0", "x_m = 180.0"), "goal"),
        (GOOD.replace("total_time_s = 10.0", "total_time_s = 0.0"), "planner.total_time_s"),
        (GOOD.replace("total_time_s = 10.0", "total_time_s = -3.0"), "planner.total_time_s"),
        (GOOD.replace("cell_m = 1.0", "cell_m = 0.0"), "map.cell_m"),
        (GOOD.replace("cell_m = 1.0", "cell_m = nan"), "map.cell_m"),
        (GOOD.replace("y_m = 50.0\n[goal]", "y_m = inf\n[goal]"), "start.y_m"),
        (GOOD.replace("radius_m = 10.0", "radius_m = -1.0"), "map.circles[0].radius_m"),
        (GOOD.replace("[planner]", "[planner]\nspeed = 3.0"), "unknown field `speed`"),
        (GOOD.replace("cell_m = 1.0", "cell_m = 1.0\nimage = \"nope.png\""), "image"),
        (GOOD.replace("width_m = 100.0", "width_m = 100.5"), "map.width_m"),
    ];
    for (text, expected) in cases {
        let e = scenario_error(&text);
        assert!(e.contains(expected), "expected '{expected}' in: {e}");
    }
    let missing = Scenario::load(scenarios().join("no-such-file.toml")).unwrap_err();
    assert!(matches!(missing, Error::Io { .. }) && missing.to_string().contains("no-such-file.toml"));
    let image =
        GOOD.replace("circles = [{ x_m = 50.0, y_m = 50.0, radius_m = 10.0 }]", "image = \"does-not-exist.pgm\"");
    assert!(scenario_error(&image).contains("does-not-exist.pgm"));
}

#[test]
fn start_equal_to_goal_with_zero_time_is_an_error() {
    let text = GOOD.replace("x_m = 80.0", "x_m = 20.0").replace("total_time_s = 10.0", "total_time_s = 0.0");
    assert!(scenario_error(&text).contains("planner.total_time_s"));
}

proptest! {
    #[test]
    fn obstacle_factor_jacobians(x in 5.0f64..95.0, y in 5.0f64..95.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0, fwd in -4.0f64..4.0, frac in 0.05f64..0.95) {
        prop_assume!(vx.hypot(vy) > 0.1);
        let island = Shape::Circle { centre: Vector2::new(50.0, 50.0), radius: 15.0 };
        let p = problem(&[island], (1.0, 1.0), (2.0, 2.0));
        let circle = BodyCircle { forward_m: fwd, left_m: 0.5, radius_m: 1.0 };
        let residual = StaticObstacle::new(p.sdf.clone(), circle, 30.0);
        // stay away from cell edges (the bilinear field has kinks there) and the hinge's kink
        let (c, _) = circle.centre(&Vector4::new(x, y, vx, vy));
        prop_assume!((c.x - c.x.round()).abs() > 0.01 && (c.y - c.y.round()).abs() > 0.01);
        prop_assume!((p.sdf.value(&c) - 31.0).abs() > 0.05);
        let f = Factor1::new([X(0)], NoiseModel::unit(1), residual.clone()).unwrap();
        let mut v = Values::new();
        v.insert(X(0), Vector4::new(x, y, vx, vy)).unwrap();
        assert_jacobians(&f, &v)?;
        // the GP-interpolated version, between two states
        let interp = gp::Cv2::isotropic(1.0).unwrap().interpolator(1.0, frac).unwrap();
        let fi = Factor2::new([X(0), X(1)], NoiseModel::unit(1), gp::Interpolated::new(residual, interp)).unwrap();
        v.insert(X(1), Vector4::new(x + vx, y + vy, vx, vy)).unwrap();
        let xi = interp.interpolate(&Vector4::new(x, y, vx, vy), &Vector4::new(x + vx, y + vy, vx, vy));
        let (ci, _) = circle.centre(&xi);
        prop_assume!((ci.x - ci.x.round()).abs() > 0.01 && (ci.y - ci.y.round()).abs() > 0.01);
        prop_assume!((p.sdf.value(&ci) - 31.0).abs() > 0.05);
        assert_jacobians(&fi, &v)?;
    }
}

/// The error of one factor alone.
fn loss(values: &Values, f: impl factorgraph::Factor + 'static) -> f64 {
    let mut g = factorgraph::FactorGraph::new();
    g.add(f).unwrap();
    g.error(values).unwrap()
}

proptest! {
    /// The stacked interval factor: Jacobians by finite differences, and its cost equal to the
    /// separate static and dynamic factors it replaces.
    #[test]
    fn interval_factor_jacobians_and_cost(x in 10.0f64..90.0, y in 10.0f64..90.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0,
                                           frac in 0.05f64..0.95, tx in 20.0f64..80.0, ty in 20.0f64..80.0, course in 0.0f64..360.0) {
        prop_assume!(vx.hypot(vy) > 0.1);
        use factorgraph::Factor;
        use planning::dynamic::{DynamicModel, DynamicObstacle, Target, TargetSize};
        use planning::interval::{IntervalFactor, IntervalPoint};
        use planning::obstacle::ShipBody;
        let island = Shape::Circle { centre: Vector2::new(50.0, 50.0), radius: 15.0 };
        let p = problem(&[island], (1.0, 1.0), (2.0, 2.0));
        let body = ShipBody { circles: vec![
            BodyCircle { forward_m: 2.0, left_m: 0.0, radius_m: 1.0 },
            BodyCircle { forward_m: -2.0, left_m: 0.5, radius_m: 1.0 },
        ] };
        let target = Target { position: Vector2::new(tx, ty), speed_mps: 3.0, course_deg: course,
                              size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
        let model = DynamicModel::default();
        let interp = gp::Cv2::isotropic(1.0).unwrap().interpolator(1.0, frac).unwrap();
        let (a, b) = (Vector4::new(x, y, vx, vy), Vector4::new(x + vx, y + vy, vx, vy));
        let eps = 30.0;
        for state in [a, interp.interpolate(&a, &b)] {
            for c in &body.circles {
                let (centre, _) = c.centre(&state);
                prop_assume!((centre.x - centre.x.round()).abs() > 0.01 && (centre.y - centre.y.round()).abs() > 0.01);
                prop_assume!((p.sdf.value(&centre) - eps - c.radius_m).abs() > 0.05);
            }
        }
        let points = [
            IntervalPoint { interpolator: None, fields: &[model.field(&target, 0.0)] },
            IntervalPoint { interpolator: Some(interp), fields: &[model.field(&target, frac)] },
        ];
        let f = IntervalFactor::obstacles(vec![X(0), X(1)], &points, p.sdf.clone(), &body, eps, 0.1, 0.5).unwrap();
        prop_assert_eq!(f.residual_dim(), 8);
        let mut v = Values::new();
        v.insert(X(0), a).unwrap();
        v.insert(X(1), b).unwrap();
        assert_jacobians(&f, &v)?;
        // the same cost as one factor per circle, target and point
        let (so, dy) = (NoiseModel::isotropic(1, 0.1).unwrap(), NoiseModel::isotropic(1, 0.5).unwrap());
        let mut separate = 0.0;
        for c in &body.circles {
            let st = StaticObstacle::new(p.sdf.clone(), *c, eps);
            separate += loss(&v, Factor1::new([X(0)], so.clone(), st.clone()).unwrap());
            separate += loss(&v, Factor2::new([X(0), X(1)], so.clone(), gp::Interpolated::new(st, interp)).unwrap());
            let d0 = DynamicObstacle::new(points[0].fields[0], *c);
            let d1 = DynamicObstacle::new(points[1].fields[0], *c);
            separate += loss(&v, Factor1::new([X(0)], dy.clone(), d0).unwrap());
            separate += loss(&v, Factor2::new([X(0), X(1)], dy.clone(), gp::Interpolated::new(d1, interp)).unwrap());
        }
        let fused = loss(&v, f);
        prop_assert!((fused - separate).abs() <= 1e-9 * (1.0 + separate), "{} vs {}", fused, separate);
    }
}
