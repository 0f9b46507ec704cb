//! The planner as a stand-on vessel (rule 17): it holds its course and speed while the give-way
//! vessel should be acting, then acts, to starboard, and the checker finds it compliant.

use std::sync::Arc;

use colregs::encounter::Encounter;
use colregs::planner::{ColregPlanner, ColregSettings};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::OccupancyGrid;
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;

#[test]
fn a_crossing_from_port_is_held_then_avoided_to_starboard() {
    // north at 3 m/s for 150 s; a 6 × 3 m target from the port side meets our track 300 m on
    let meet = Vector2::new(0.0, 300.0);
    let t = Target {
        position: Vector2::zeros(),
        speed_mps: 3.0,
        course_deg: 90.0,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    let target = Target { position: meet - t.velocity() * 100.0, ..t };
    let grid = OccupancyGrid::from_shapes(Vector2::new(-400.0, -100.0), 2.0, 350, 400, &[]).unwrap();
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(0.0, 0.0, 0.0, 3.0),
        goal: Vector4::new(0.0, 450.0, 0.0, 3.0),
        targets: vec![target],
    };
    let settings = PlannerSettings {
        total_time_s: 150.0,
        intervals: 40,
        interpolation_points: 4,
        safety_distance_m: 1.0,
        obstacle_sigma: 0.1,
        ..Default::default()
    };
    let out = ColregPlanner::new(settings, ColregSettings::default()).unwrap().plan(&problem).unwrap();
    assert_eq!(out.encounters[0], Encounter::CrossingStandOn);
    assert!(out.report.compliant, "{:?}", out.report);
    // held: within 10° of north while the range is above the give-way vessel's early range (half
    // the 424 m onset range: reached at t = 50 s)
    for (time, x) in out.plan.dense.iter().filter(|(time, _)| *time <= 45.0) {
        let course = x[2].atan2(x[3]).to_degrees();
        assert!(course.abs() < 10.0, "turned {course:.1}° at {time:.1} s");
    }
    // then to starboard (the checker, compliant above, holds it to no port turn but the return)
    let most_starboard = out.plan.dense.iter().map(|(_, x)| x[2].atan2(x[3]).to_degrees()).fold(f64::MIN, f64::max);
    assert!(most_starboard > 20.0, "largest alteration {most_starboard:.1}°");
}
