//! A plan whose arrival time is free (`PlannerSettings::free_arrival`, a receding horizon's terminal
//! state): a detour is flown within the vessel's speed and ends short of the goal on its line, where
//! a plan held to arrive on time must fly it faster than the hull can.

use std::sync::Arc;

use factorgraph::testing::assert_jacobians;
use factorgraph::{Factor1, NoiseModel, Values, X};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::OccupancyGrid;
use planning::planner::{
    GoalLine, LIMIT_ROUND_ITERATIONS, LIMIT_ROUNDS, PlanRequest, Planner, PlannerSettings, Problem,
};
use planning::sdf::SignedDistanceField;
use planning::vessel::{Demands, LIMIT_TOLERANCE, VesselLimits};
use proptest::prelude::*;

/// North at 1.95 m/s (85 % of a 2.3 m/s hull) from (200, 20) for 150 s; a 40 × 12 m ship meets us
/// head-on at the half-way point.
fn head_on() -> (Problem, PlannerSettings) {
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 2.0, 200, 200, &[]).unwrap();
    let v = 1.95;
    let meet = Vector2::new(200.0, 20.0 + v * 75.0);
    let target = Target {
        position: meet + Vector2::new(0.0, 2.0 * 75.0),
        speed_mps: 2.0,
        course_deg: 180.0,
        size: TargetSize::LengthWidth { length: 40.0, width: 12.0 },
    };
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(200.0, 20.0, 0.0, v),
        goal: Vector4::new(200.0, 20.0 + v * 150.0, 0.0, v),
        targets: vec![target],
    };
    let hull = VesselLimits { max_speed_mps: 2.3, max_accel_mps2: 0.7, max_yaw_rate_dps: 15.0, ..Default::default() };
    let settings = PlannerSettings {
        total_time_s: 150.0,
        intervals: 40,
        safety_distance_m: 1.0,
        dynamic_sigma: 0.1,
        vessel: Some(hull),
        ..Default::default()
    };
    (problem, settings)
}

#[test]
fn a_detour_with_a_free_arrival_keeps_the_hulls_speed_and_ends_short_on_the_goals_line() {
    let (problem, on_time) = head_on();
    let limits = on_time.vessel.unwrap();
    let free = PlannerSettings { free_arrival: true, ..on_time.clone() };
    let held = Planner::new(on_time).unwrap().plan(&problem, None).unwrap();
    let loose = Planner::new(free).unwrap().plan(&problem, None).unwrap();
    let r = loose.targets[0].safe_radius_m;
    for (name, plan) in [("on time", &held), ("free", &loose)] {
        assert!(
            plan.targets[0].min_separation_m >= r,
            "{name}: {:.1} m of R {r:.1} m",
            plan.targets[0].min_separation_m
        );
    }
    // held to the goal's time, the detour (a tenth longer than the route) is flown faster than the
    // hull can; with a free arrival, within its speed
    let speed = |p: &planning::planner::Plan| Demands::of(&p.dense, &limits).max_speed.0;
    let top = limits.max_speed_mps * (1.0 + LIMIT_TOLERANCE);
    assert!(speed(&held) > top, "on time: {:.2} m/s", speed(&held));
    assert!(speed(&loose) <= top, "free: {:.2} m/s", speed(&loose));
    let route = 150.0 * 1.95;
    assert!(loose.path_length_m > 1.08 * route, "no detour: {:.0} m for a {route:.0} m route", loose.path_length_m);
    // the free plan ends on the goal's line, short of it, at the goal's velocity
    let end = loose.support.last().unwrap();
    let (g, v) = (problem.goal, Vector2::new(problem.goal[2], problem.goal[3]));
    let d = Vector2::new(end[0] - g[0], end[1] - g[1]);
    let along = d.dot(&v.normalize());
    assert!((d - v.normalize() * along).norm() < 0.01, "{d:?} off the goal's line");
    assert!(along < -1.0 && along > -50.0, "ends {along:.1} m along the line from the goal");
    // (within a few cm/s: the stiffer rounds are corrections of a few iterations)
    assert!((Vector2::new(end[2], end[3]) - v).norm() < 0.05, "{end:?}");
}

#[test]
fn with_nothing_in_the_way_a_free_arrival_is_the_plan_on_time() {
    let (mut problem, on_time) = head_on();
    problem.targets.clear();
    let free = PlannerSettings { free_arrival: true, ..on_time.clone() };
    let a = Planner::new(on_time).unwrap().plan(&problem, None).unwrap();
    let b = Planner::new(free).unwrap().plan(&problem, None).unwrap();
    for (x, y) in a.support.iter().zip(&b.support) {
        assert!((x - y).norm() < 1e-6, "{x:?} vs {y:?}");
    }
}

#[test]
fn a_goal_at_rest_is_held_even_with_a_free_arrival() {
    let (mut problem, on_time) = head_on();
    (problem.goal[2], problem.goal[3]) = (0.0, 0.0);
    let plan = Planner::new(PlannerSettings { free_arrival: true, ..on_time }).unwrap().plan(&problem, None).unwrap();
    assert!((plan.support.last().unwrap() - problem.goal).norm() < 1e-3);
}

proptest! {
    #[test]
    fn goal_line_jacobians(x in -50.0f64..50.0, y in -50.0f64..50.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0,
                           gvx in -3.0f64..3.0, gvy in -3.0f64..3.0) {
        prop_assume!(gvx.hypot(gvy) > 0.1);
        let goal = Vector4::new(5.0, -3.0, gvx, gvy);
        // off the kink at the goal's normal, where the hinge's derivative jumps
        prop_assume!(((x - 5.0) * gvx + (y + 3.0) * gvy).abs() / gvx.hypot(gvy) > 0.01);
        let f = Factor1::new([X(0)], NoiseModel::unit(4), GoalLine::new(goal).unwrap()).unwrap();
        let mut v = Values::new();
        v.insert(X(0), Vector4::new(x, y, vx, vy)).unwrap();
        assert_jacobians(&f, &v)?;
    }
}

#[test]
fn a_plan_continued_at_the_stiffest_limits_converges_from_a_warm_start_beyond_them() {
    // a receding-horizon replan starts from the last plan with the limits at their stiffest
    // (sigmas 1 % of the first round's) and a few iterations; from a warm start beyond them (a
    // stretch at 3.5 m/s of a 2.3 m/s hull) Levenberg-Marquardt with lambda bounded at 1e5 gave
    // up after three rejected steps, left the plan at the warm start and reported it; traced on
    // the WAM-V, most replans of a mission ended that way and their plans asked for up to 8 m/s
    let (problem, settings) = head_on();
    let limits = settings.vessel.unwrap();
    let mut planner = Planner::new(PlannerSettings { free_arrival: true, ..settings }).unwrap();
    let plan = planner.plan(&problem, None).unwrap();
    let mut warm = plan.support.clone();
    for x in warm.iter_mut().skip(14).take(12) {
        let v = Vector2::new(x[2], x[3]);
        let v = v * (3.5 / v.norm());
        (x[2], x[3]) = (v.x, v.y);
    }
    let again = planner
        .solve(&problem, PlanRequest { warm_start: Some(&warm), limit_round: LIMIT_ROUNDS, ..Default::default() })
        .unwrap();
    let d = Demands::of(&again.dense, &limits);
    assert!(
        d.max_speed.0 <= limits.max_speed_mps * (1.0 + LIMIT_TOLERANCE),
        "{:?} after {} iterations (error {:.3e})",
        d.max_speed,
        again.iterations,
        again.final_error
    );
    assert!(again.iterations <= LIMIT_ROUND_ITERATIONS, "{}", again.iterations);
    assert!(again.targets[0].min_separation_m >= again.targets[0].safe_radius_m, "{:?}", again.targets[0]);
}
