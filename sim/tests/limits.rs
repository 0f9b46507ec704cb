//! Plans made with the WAM-V's limits are plans the WAM-V can fly: flown open loop (no replanning)
//! by the 3-DOF model and its autopilot, the ship stays within a stated distance of the plan's
//! position at the same time; a plan made without them asks for more than the hull has.

use std::sync::Arc;

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::OccupancyGrid;
use planning::planner::{Plan, PlanRequest, Planner, PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;
use planning::vessel::violations;
use sim::own_ship::{Autopilot, ShipState, ThreeDof, ThreeDofParams};
use sim::own_ship::{Hull, Kinematic, Telemetron, TelemetronParams, WamV};

/// Under way north at 1.6 m/s from (150, 20) to (150, 280); a 6 × 3 m target crosses from the
/// starboard bow at 2 m/s, timed to meet us.
fn problem() -> Problem {
    problem_with(2.0, 270.0, 50.0)
}

fn problem_with(speed: f64, course: f64, meet_s: f64) -> Problem {
    scaled(1.0, speed, course, meet_s)
}

/// The encounter of [`problem_with`] with every distance and speed times `k` (the same times).
fn scaled(k: f64, speed: f64, course: f64, meet_s: f64) -> Problem {
    let speed = speed * k;
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), k, 300, 300, &[]).unwrap();
    let meet = Vector2::new(150.0, 20.0 + 1.6 * meet_s) * k; // where we are at meet_s
    let dir = planning::dynamic::course_to_unit(course);
    let target = Target {
        position: meet - dir * speed * meet_s,
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(150.0 * k, 20.0 * k, 0.0, 1.6 * k),
        goal: Vector4::new(150.0 * k, 280.0 * k, 0.0, 1.6 * k),
        targets: vec![target],
    }
}

fn settings(limits: Option<planning::vessel::VesselLimits>) -> PlannerSettings {
    PlannerSettings {
        total_time_s: 260.0 / 1.6,
        intervals: 40,
        safety_distance_m: 1.0,
        obstacle_sigma: 0.1,
        dynamic_sigma: 0.1,
        vessel: limits,
        ..Default::default()
    }
}

/// Flies `plan` with the WAM-V model (no replanning); the largest distance between the ship and
/// the plan's position at the same time, metres.
fn fly(plan: &Plan) -> f64 {
    let x0 = plan.dense[0].1;
    let start = ShipState::new(Vector2::new(x0[0], x0[1]), Vector2::new(x0[2], x0[3]));
    let mut hull = WamV { model: ThreeDof::new(ThreeDofParams::default(), start), autopilot: Autopilot::default() };
    fly_hull(&mut hull, plan)
}

/// Flies `plan` with `hull` (no replanning); the largest distance from the plan's position at the
/// same time, metres.
fn fly_hull(hull: &mut dyn Hull, plan: &Plan) -> f64 {
    let path: Vec<_> =
        plan.dense.iter().map(|(t, x)| (*t, Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]))).collect();
    let dt = 0.05;
    let end = plan.dense.last().unwrap().0;
    let mut worst = 0.0f64;
    let mut t = 0.0;
    while t < end {
        hull.step(Some(&path), t, dt);
        t += dt;
        let k = plan.dense.partition_point(|q| q.0 <= t).clamp(1, plan.dense.len() - 1);
        let (a, b) = (&plan.dense[k - 1], &plan.dense[k]);
        let w = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
        let want = a.1 + (b.1 - a.1) * w;
        worst = worst.max((hull.state().position - Vector2::new(want[0], want[1])).norm());
    }
    worst
}

#[test]
fn plans_within_the_wamv_limits_are_flown_by_the_wamv() {
    let hull = ThreeDofParams::default().vessel_limits();
    let bound = WAMV_BOUND_M;
    // (target speed m/s, course °, when it meets the straight line s)
    for (speed, course, meet) in
        [(2.0, 270.0, 50.0), (5.0, 90.0, 30.0), (3.0, 180.0, 40.0), (5.0, 225.0, 30.0), (7.7, 135.0, 25.0)]
    {
        let p = problem_with(speed, course, meet);
        let free = Planner::new(settings(None)).unwrap().plan(&p, None).unwrap();
        let limited = Planner::new(settings(Some(hull))).unwrap().plan(&p, None).unwrap();
        let case = format!("target {speed} m/s on {course}°");
        // within the hull's limits, measured from the plan's dense trajectory
        assert!(
            violations(&limited.dense, &hull, 0.0).is_empty(),
            "{case}: {:?}",
            violations(&limited.dense, &hull, 0.0)
        );
        let (e_free, e_limited) = (fly(&free), fly(&limited));
        eprintln!("WAM-V, {case}: flown within {e_limited:.2} m (a plan without the limits {e_free:.2} m)");
        assert!(e_limited <= bound, "{case}: the WAM-V strays {e_limited:.2} m from its own plan (bound {bound} m)");
        // where the free plan asks for more speed than the hull has, the hull falls behind it
        if !violations(&free.dense, &hull, 0.0).is_empty() {
            assert!(e_free > 2.0 * e_limited, "{case}: free plan flown within {e_free:.2} m, limited {e_limited:.2} m");
        }
    }
    // the two cases where the free plan needs 2.7–2.8 m/s of a 2.3 m/s hull
    for (speed, course, meet) in [(5.0, 90.0, 30.0), (7.7, 135.0, 25.0)] {
        let free = Planner::new(settings(None)).unwrap().plan(&problem_with(speed, course, meet), None).unwrap();
        assert!(!violations(&free.dense, &hull, 0.0).is_empty());
    }
}

#[test]
fn limits_that_do_not_bind_leave_the_plan_unchanged() {
    let p = problem();
    let loose = planning::vessel::VesselLimits {
        max_speed_mps: 20.0,
        max_accel_mps2: 5.0,
        max_yaw_rate_dps: 90.0,
        ..Default::default()
    };
    let free = Planner::new(settings(None)).unwrap().plan(&p, None).unwrap();
    let limited = Planner::new(settings(Some(loose))).unwrap().plan(&p, None).unwrap();
    assert_eq!(free.support, limited.support);
    assert_eq!(free.iterations, limited.iterations);
}

#[test]
fn plans_within_the_telemetron_limits_are_flown_by_the_telemetron_and_the_kinematic_model() {
    // the same encounters five times larger and faster: 8 m/s under way, targets up to 38 m/s
    // (the five-times speeds keep the geometry; the planner only sees kinematics)
    let at_rest = ShipState::new(Vector2::zeros(), Vector2::zeros());
    type MakeHull = fn(ShipState) -> Box<dyn Hull>;
    let hulls: [(&str, MakeHull, f64); 2] = [
        ("Telemetron", |s| Box::new(Telemetron::new(TelemetronParams::default(), s)), TELEMETRON_BOUND_M),
        ("kinematic model", |s| Box::new(Kinematic::new(s)), KINEMATIC_BOUND_M),
    ];
    for (name, make, bound) in hulls {
        let limits = make(at_rest).limits();
        let mut settings = settings(Some(limits));
        settings.safety_distance_m = 5.0;
        for (speed, course, meet) in [(2.0, 270.0, 50.0), (3.0, 180.0, 40.0), (5.0, 225.0, 30.0)] {
            let p = scaled(5.0, speed, course, meet);
            let plan = Planner::new(settings.clone()).unwrap().plan(&p, None).unwrap();
            let case = format!("{name}, target {} m/s on {course}°", 5.0 * speed);
            let broken = violations(&plan.dense, &limits, 0.0);
            assert!(broken.is_empty(), "{case}: {broken:?}");
            let x0 = plan.dense[0].1;
            let mut flown = make(ShipState::new(Vector2::new(x0[0], x0[1]), Vector2::new(x0[2], x0[3])));
            let e = fly_hull(flown.as_mut(), &plan);
            eprintln!("{case}: flown within {e:.2} m");
            assert!(e <= bound, "{case}: strays {e:.2} m from its own plan (bound {bound} m)");
        }
    }
}

/// The largest distance each hull may keep from a plan made with its limits, flown open loop (the
/// worst measured with the default autopilots: WAM-V 1.8 m, Telemetron 1.8 m, kinematic 0.9 m).
const WAMV_BOUND_M: f64 = 2.0;
const TELEMETRON_BOUND_M: f64 = 2.0;
const KINEMATIC_BOUND_M: f64 = 1.0;

#[test]
fn a_replan_from_its_own_plan_starts_the_limits_as_stiff_as_they_ended() {
    // a hull turning at 4 °/s: the soft hinges do not hold some of these crossings alone
    let hull = planning::vessel::VesselLimits { max_yaw_rate_dps: 4.0, ..ThreeDofParams::default().vessel_limits() };
    let mut stiffened = 0;
    for (speed, course, meet) in
        [(2.0, 270.0, 50.0), (5.0, 90.0, 30.0), (3.0, 180.0, 40.0), (5.0, 225.0, 30.0), (7.7, 135.0, 25.0)]
    {
        let p = problem_with(speed, course, meet);
        let case = format!("target {speed} m/s on {course}°");
        let mut planner = Planner::new(settings(Some(hull))).unwrap();
        let first = planner.plan(&p, None).unwrap();
        // replanned from its own result: soft first, the plan leaves the limits and comes back
        let soft = planner.solve(&p, PlanRequest { warm_start: Some(&first.support), ..Default::default() }).unwrap();
        let again = planner
            .solve(
                &p,
                PlanRequest { warm_start: Some(&first.support), limit_round: first.limit_rounds, ..Default::default() },
            )
            .unwrap();
        assert!(
            again.iterations <= soft.iterations,
            "{case}: {} iterations, soft first {}",
            again.iterations,
            soft.iterations
        );
        if first.limit_rounds > 0 {
            stiffened += 1;
            assert!(
                again.iterations * 2 <= soft.iterations,
                "{case}: {} vs soft first {}",
                again.iterations,
                soft.iterations
            );
        }
        // it stays where it was: the same plan, as far beyond the limits as it was
        let moved = again.dense.iter().zip(&first.dense).map(|(a, b)| (a.1.xy() - b.1.xy()).norm()).fold(0.0, f64::max);
        assert!(moved < 0.1, "{case}: moved {moved:.3} m");
        let excess = |plan: &Plan| planning::vessel::excess(&plan.dense, &hull);
        assert!(excess(&again) <= excess(&first) + 1e-3, "{case}: {} vs {}", excess(&again), excess(&first));
    }
    assert!(stiffened > 0, "no case needed the stiffer rounds");
}
