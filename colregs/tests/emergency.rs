//! Rule 2(b) / 17(b): when no COLREG seed can keep clear, D-GPMP2-COLREGs flies plain D-GPMP2's
//! plan instead of one that passes inside R.

use std::sync::Arc;

use colregs::planner::{ColregPlanner, ColregSettings};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::{OccupancyGrid, Shape};
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;

#[test]
fn a_head_on_target_with_land_to_starboard_is_passed_to_port() {
    // head-on in a 100 m channel whose starboard side is land from 4 m east of the route
    let island = Shape::Rectangle { min: Vector2::new(54.0, 25.0), max: Vector2::new(100.0, 75.0) };
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[island]).unwrap();
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(50.0, 5.0, 0.0, 0.0),
        goal: Vector4::new(50.0, 95.0, 0.0, 0.0),
        targets: vec![Target {
            position: Vector2::new(50.0, 95.0),
            speed_mps: 2.0,
            course_deg: 180.0,
            size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
        }],
    };
    let settings =
        PlannerSettings { total_time_s: 30.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() };
    let plan = |emergency| {
        ColregPlanner::new(settings.clone(), ColregSettings { emergency, ..Default::default() })
            .unwrap()
            .plan(&problem)
            .unwrap()
    };
    let strict = plan(false);
    assert_eq!(strict.encounters[0].name(), "head_on");
    assert!(strict.plan.violations() > 0, "every seed goes to starboard, into the land or inside R");
    let out = plan(true);
    assert!(out.emergency, "{:?}", out.report);
    assert_eq!(out.plan.violations(), 0, "{:?}", out.plan.targets);
    assert!(out.plan.min_clearance_m >= 0.0);
    // it passed the target on our starboard side (to port of it): a departure from rule 14
    assert!(!out.report.compliant);
}
