//! The dynamic-obstacle model (paper eq. 12, 19, 20) and factor, and what the planner does with a
//! target, measured time-aligned from the trajectory.

use std::sync::Arc;

use approx::assert_relative_eq;
use factorgraph::testing::assert_jacobians;
use factorgraph::{Factor1, Factor2, NoiseModel, Values, X};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, DynamicObstacle, Normalization, Prediction, Target, TargetSize, course_to_unit};
use planning::map::OccupancyGrid;
use planning::obstacle::BodyCircle;
use planning::planner::{Planner, PlannerSettings, Problem, closest_approach};
use planning::sdf::SignedDistanceField;
use proptest::prelude::*;

fn target(x: f64, y: f64, speed: f64, course: f64, length: f64, width: f64) -> Target {
    Target {
        position: Vector2::new(x, y),
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length, width },
    }
}

#[test]
fn safe_radii_of_the_paper() {
    let m = DynamicModel::default();
    assert_eq!(m.safe_radius(&target(0.0, 0.0, 0.0, 0.0, 6.0, 3.0)), 9.0);
    assert_eq!(m.safe_radius(&target(0.0, 0.0, 0.0, 0.0, 9.0, 6.0)), 15.0);
    assert_eq!(m.safe_radius(&target(0.0, 0.0, 0.0, 0.0, 15.0, 8.0)), 23.0);
    let ais =
        Target { size: TargetSize::Ais { a: 4.0, b: 2.0, c: 1.0, d: 2.0 }, ..target(0.0, 0.0, 0.0, 0.0, 1.0, 1.0) };
    assert_eq!(m.safe_radius(&ais), 9.0);
}

#[test]
fn the_along_track_growth_per_mps_never_fades() {
    // σ(v) = R √stretch(v): its increments over 0.5 m/s steps from 0 to 15 m/s do not decrease
    let m = DynamicModel::default();
    let sigma: Vec<f64> = (0..=30).map(|k| m.stretch(0.5 * f64::from(k)).sqrt()).collect();
    let inc: Vec<f64> = sigma.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(inc.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{inc:?}");
    assert_eq!(m.stretch(0.0), 1.0);
    // without the calibration (a = 1) the increments fade, the paper's Fig. 6 point
    let plain = DynamicModel { a: 1.0, ..m };
    let s: Vec<f64> = (0..=30).map(|k| plain.stretch(0.5 * f64::from(k)).sqrt()).collect();
    assert!(s[30] - s[29] < s[1] - s[0]);
}

#[test]
fn the_field_is_rotated_to_the_course_and_peaks_at_the_centre() {
    let m = DynamicModel { prediction: Prediction::Frozen, ..Default::default() };
    let t = target(10.0, 20.0, 5.0, 90.0, 6.0, 3.0); // moving east
    let f = m.field(&t, 7.0);
    let (r2, along) = (81.0, m.stretch(5.0) * 81.0);
    assert_relative_eq!(f.cov[(0, 0)], along, epsilon = 1e-9); // long axis east-west
    assert_relative_eq!(f.cov[(1, 1)], r2, epsilon = 1e-9);
    assert_relative_eq!(f.cov[(0, 1)], 0.0, epsilon = 1e-9);
    assert_eq!(f.centre, Vector2::new(10.0, 20.0)); // frozen
    assert_relative_eq!(f.value_and_gradient(&f.centre).0, 1.0);
    // one sigma across the track is e^(-1/2)
    assert_relative_eq!(f.value_and_gradient(&Vector2::new(10.0, 29.0)).0, (-0.5f64).exp(), epsilon = 1e-12);
    // a course of 225° puts the long axis along (−1, −1)/√2
    let sw = m.field(&target(0.0, 0.0, 5.0, 225.0, 6.0, 3.0), 0.0);
    let u = course_to_unit(225.0);
    assert_relative_eq!(u.dot(&(sw.cov * u)), along, epsilon = 1e-9);
    // the density normalisation is the paper's Gaussian density
    let d = DynamicModel { normalization: Normalization::Density, ..m }.field(&t, 0.0);
    assert_relative_eq!(d.scale, 1.0 / (2.0 * std::f64::consts::PI * (r2 * along).sqrt()), epsilon = 1e-15);
}

#[test]
fn constant_velocity_prediction_moves_and_optionally_widens_the_field() {
    let t = target(0.0, 0.0, 2.0, 0.0, 6.0, 3.0); // north at 2 m/s
    let cv = DynamicModel::default().field(&t, 10.0);
    assert_relative_eq!(cv.centre, Vector2::new(0.0, 20.0), epsilon = 1e-12);
    let wide = DynamicModel { prediction: Prediction::ConstantVelocity { growth_mps: 0.5 }, ..Default::default() }
        .field(&t, 10.0);
    assert_relative_eq!(wide.cov[(0, 0)], cv.cov[(0, 0)] + 25.0, epsilon = 1e-9);
}

#[test]
fn the_raster_is_the_analytic_field_at_cell_centres() {
    let f = DynamicModel::default().field(&target(5.0, 5.0, 3.0, 30.0, 6.0, 3.0), 0.0);
    let m = f.rasterize(Vector2::new(0.0, 0.0), 0.5, 21, 21);
    let peak = m.iter().enumerate().fold((0, 0.0), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
    assert_eq!(peak.0, 10 * 21 + 10); // the cell at (5, 5)
    assert_relative_eq!(m[3 * 21 + 7], f.value_and_gradient(&Vector2::new(3.5, 1.5)).0);
}

fn open_water() -> Arc<SignedDistanceField> {
    Arc::new(SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[]).unwrap()))
}

#[test]
fn a_crossing_target_is_avoided_time_aligned_with_prediction() {
    // own ship east along y = 50; the target comes from the south and crosses x = 50 at t ≈ 10 s,
    // where the straight line would put us too.
    let crossing = target(50.0, 20.0, 3.0, 0.0, 6.0, 3.0);
    let problem = Problem {
        sdf: open_water(),
        body: Default::default(),
        start: Vector4::new(20.0, 50.0, 0.0, 0.0),
        goal: Vector4::new(80.0, 50.0, 0.0, 0.0),
        targets: vec![crossing],
    };
    let straight = (0..=200).map(|k| {
        let t = 0.1 * f64::from(k);
        (t, Vector4::new(20.0 + 3.0 * t, 50.0, 3.0, 0.0))
    });
    let (straight_sep, _) = closest_approach(&straight.collect::<Vec<_>>(), &crossing);
    assert!(straight_sep < 9.0, "the test needs a colliding straight line: {straight_sep}");
    let settings = PlannerSettings {
        total_time_s: 20.0,
        safety_distance_m: 1.0,
        obstacle_sigma: 0.1,
        dynamic_sigma: 0.1,
        ..Default::default()
    };
    let plan = Planner::new(settings.clone()).unwrap().plan(&problem, None).unwrap();
    let (sep, t) = closest_approach(&plan.dense, &crossing);
    assert_eq!(plan.targets[0].min_separation_m, sep);
    assert!(sep >= 9.0, "time-aligned separation {sep} m at t = {t} s is below R = 9 m");
    // the paper's frozen field sits where the target was at t = 0 and does not protect the crossing
    let frozen =
        PlannerSettings { dynamic: DynamicModel { prediction: Prediction::Frozen, ..Default::default() }, ..settings };
    let plan = Planner::new(frozen).unwrap().plan(&problem, None).unwrap();
    assert!(plan.targets[0].min_separation_m < 9.0, "frozen: {}", plan.targets[0].min_separation_m);
}

#[test]
fn bad_targets_are_named() {
    let mut problem = Problem {
        sdf: open_water(),
        body: Default::default(),
        start: Vector4::new(20.0, 50.0, 0.0, 0.0),
        goal: Vector4::new(80.0, 50.0, 0.0, 0.0),
        targets: vec![target(50.0, 20.0, -1.0, 0.0, 6.0, 3.0)],
    };
    let e = Planner::new(PlannerSettings::default()).unwrap().plan(&problem, None).unwrap_err().to_string();
    assert!(e.contains("targets[0].speed_mps"), "{e}");
    let cases = [
        (target(50.0, f64::NAN, 1.0, 0.0, 6.0, 3.0), "targets[0].y_m"),
        (target(f64::INFINITY, 20.0, 1.0, 0.0, 6.0, 3.0), "targets[0].x_m"),
        (target(50.0, 20.0, f64::INFINITY, 0.0, 6.0, 3.0), "targets[0].speed_mps"),
        (target(50.0, 20.0, 1.0, f64::NAN, 6.0, 3.0), "targets[0].course_deg"),
        (target(50.0, 20.0, 1.0, 0.0, 0.0, 0.0), "targets[0].size"),
        (target(50.0, 20.0, 1.0, 0.0, -6.0, 3.0), "targets[0].length_m"),
        (target(50.0, 20.0, 1.0, 0.0, f64::NAN, 3.0), "targets[0].length_m"),
        (target(50.0, 20.0, 1.0, 0.0, 6.0, 1e300), "targets[0].width_m"),
        (target(50.0, 20.0, 300.0, 0.0, 6.0, 3.0), "targets[0].speed_mps"),
    ];
    for (t, field) in cases {
        problem.targets = vec![t];
        let e = Planner::new(PlannerSettings::default()).unwrap().plan(&problem, None).unwrap_err().to_string();
        assert!(e.contains(field), "{t:?}: {e}");
    }
    // a course outside [0, 360) is the same direction
    problem.targets = vec![target(50.0, 20.0, 3.0, 360.0 + 45.0, 6.0, 3.0)];
    let wrapped = Planner::new(PlannerSettings::default()).unwrap().plan(&problem, None).unwrap();
    problem.targets = vec![target(50.0, 20.0, 3.0, 45.0, 6.0, 3.0)];
    let plain = Planner::new(PlannerSettings::default()).unwrap().plan(&problem, None).unwrap();
    assert_relative_eq!(wrapped.targets[0].min_separation_m, plain.targets[0].min_separation_m, epsilon = 1e-9);
}

#[test]
fn a_target_on_land_is_planned_against_and_reported() {
    let island = planning::map::Shape::Circle { centre: Vector2::new(50.0, 80.0), radius: 8.0 };
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[island]).unwrap();
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(20.0, 50.0, 0.0, 0.0),
        goal: Vector4::new(80.0, 50.0, 0.0, 0.0),
        targets: vec![target(50.0, 80.0, 0.0, 0.0, 6.0, 3.0), target(50.0, 20.0, 0.0, 0.0, 6.0, 3.0)],
    };
    let settings =
        PlannerSettings { total_time_s: 30.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() };
    let plan = Planner::new(settings).unwrap().plan(&problem, None).unwrap();
    assert!(plan.targets[0].on_land && !plan.targets[1].on_land);
}

proptest! {
    #[test]
    fn dynamic_factor_jacobians(x in 0.0f64..40.0, y in 0.0f64..40.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0,
                                course in 0.0f64..360.0, speed in 0.0f64..10.0, fwd in -3.0f64..3.0, frac in 0.05f64..0.95) {
        prop_assume!(vx.hypot(vy) > 0.1);
        let field = DynamicModel::default().field(&target(20.0, 20.0, speed, course, 6.0, 3.0), 3.0);
        let circle = BodyCircle { forward_m: fwd, left_m: -0.5, radius_m: 1.0 };
        let f = Factor1::new([X(0)], NoiseModel::unit(1), DynamicObstacle::new(field, circle)).unwrap();
        let mut v = Values::new();
        v.insert(X(0), Vector4::new(x, y, vx, vy)).unwrap();
        assert_jacobians(&f, &v)?;
        let interp = gp::Cv2::isotropic(1.0).unwrap().interpolator(1.0, frac).unwrap();
        let fi = Factor2::new([X(0), X(1)], NoiseModel::unit(1), gp::Interpolated::new(DynamicObstacle::new(field, circle), interp)).unwrap();
        v.insert(X(1), Vector4::new(x + vx, y + vy, vx, vy)).unwrap();
        assert_jacobians(&fi, &v)?;
    }
}
