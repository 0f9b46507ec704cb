//! The planner as a solver-only user builds it (`default-features = false`: no plots, no scenario
//! files): around an island and past a ship crossing from starboard, then the same problem
//! replanned from the first plan through `Planner::solve` with a warm start.
//!
//! `cargo run --release -p dgpmp2-planning --no-default-features --example solver_only`

use std::sync::Arc;

use planning::dynamic::{Target, TargetSize};
use planning::map::{OccupancyGrid, Shape};
use planning::nalgebra::{Vector2, Vector4};
use planning::planner::{PlanRequest, Planner, PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;

fn main() -> Result<(), planning::Error> {
    let island = Shape::Circle { centre: Vector2::new(100.0, 60.0), radius: 15.0 };
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 200, 200, &[island])?;
    let ship = Target {
        position: Vector2::new(170.0, 100.0),
        speed_mps: 2.0,
        course_deg: 270.0,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(100.0, 10.0, 0.0, 2.0),
        goal: Vector4::new(100.0, 190.0, 0.0, 2.0),
        targets: vec![ship],
    };
    let settings = PlannerSettings { total_time_s: 90.0, safety_distance_m: 5.0, ..Default::default() };
    let mut planner = Planner::new(settings)?;
    let plan = planner.plan(&problem, None)?;
    assert!(plan.feasible(), "{:?}", plan.infeasibilities);
    println!(
        "planned: {:.1} m, {:.1} m from land, {:.1} m from the ship (R = {:.1} m), {} iterations",
        plan.path_length_m,
        plan.min_clearance_m,
        plan.targets[0].min_separation_m,
        plan.targets[0].safe_radius_m,
        plan.iterations
    );
    // the same problem again from that plan: a few iterations, the symbolic analysis reused
    let again = planner.solve(&problem, PlanRequest { warm_start: Some(&plan.support), ..Default::default() })?;
    assert!(again.feasible() && again.reused_structure && again.iterations <= plan.iterations);
    println!("replanned from it: {} iterations, {:.1} m", again.iterations, again.path_length_m);
    Ok(())
}
