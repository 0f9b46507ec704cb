//! The Telemetron's 3-DOF model and the kinematic model: what their parameters predict, and their
//! guidance on a path.

use nalgebra::Vector2;
use sim::own_ship::ShipState;
use sim::own_ship::{Hull, Kinematic, Telemetron, TelemetronParams};

/// A path east along y = 50 at `speed`.
fn east(speed: f64) -> Vec<(f64, Vector2<f64>, Vector2<f64>)> {
    (0..=200).map(|k| (k as f64, Vector2::new(speed * k as f64, 50.0), Vector2::new(speed, 0.0))).collect()
}

/// Flies `hull` along `path` for `secs`; the largest distance from the path's position at the
/// same time after `settle` seconds.
fn fly(hull: &mut dyn Hull, path: &[(f64, Vector2<f64>, Vector2<f64>)], secs: f64, settle: f64) -> f64 {
    let dt = 0.05;
    let mut worst = 0.0f64;
    let mut t = 0.0;
    while t < secs {
        hull.step(Some(path), t, dt);
        t += dt;
        let k = path.partition_point(|q| q.0 <= t).clamp(1, path.len() - 1);
        let (a, b) = (&path[k - 1], &path[k]);
        let want = a.1 + (b.1 - a.1) * ((t - a.0) / (b.0 - a.0));
        if t > settle {
            worst = worst.max((hull.state().position - want).norm());
        }
    }
    worst
}

#[test]
fn full_surge_force_reaches_the_damping_speed() {
    let p = TelemetronParams::default();
    let mut m = Telemetron::new(p, ShipState::new(Vector2::zeros(), Vector2::new(0.0, 1.0)));
    for _ in 0..(300.0 / 0.05) as usize {
        m.step_forces(p.surge_n.1, 0.0, 0.05);
    }
    assert!((m.state.nu.x - p.top_speed()).abs() < 1e-3, "{}", m.state.nu.x);
    assert!(m.state.position.x.abs() < 1e-9);
}

#[test]
fn the_rudder_turns_the_bow_away_from_its_force_and_the_yaw_rate_is_limited() {
    let p = TelemetronParams::default();
    let mut m = Telemetron::new(p, ShipState::new(Vector2::zeros(), Vector2::new(0.0, 8.0)));
    for _ in 0..(60.0 / 0.05) as usize {
        // a port (negative) rudder force at the stern turns the bow to starboard
        m.step_forces(9000.0, -p.rudder_n, 0.05);
    }
    assert!(m.state.nu.z > 0.0, "{}", m.state.nu.z);
    assert!(m.state.nu.z <= p.max_yaw_rate_dps.to_radians() + 1e-12);
}

#[test]
fn both_models_follow_a_path_on_schedule() {
    let path = east(8.0);
    // start on the path's first point heading east at its speed
    let start = ShipState::new(Vector2::new(0.0, 50.0), Vector2::new(8.0, 0.0));
    let mut t = Telemetron::new(TelemetronParams::default(), start);
    let mut k = Kinematic::new(start);
    let (et, ek) = (fly(&mut t, &path, 150.0, 0.0), fly(&mut k, &path, 150.0, 0.0));
    assert!(et < 2.0 && ek < 2.0, "Telemetron {et:.2} m, kinematic {ek:.2} m");
    // from 40 m off to port, heading north: both join the path within a minute and then hold it
    let off = ShipState::new(Vector2::new(0.0, 10.0), Vector2::new(0.0, 8.0));
    let mut t = Telemetron::new(TelemetronParams::default(), off);
    let mut k = Kinematic::new(off);
    let (et, ek) = (fly(&mut t, &path, 150.0, 60.0), fly(&mut k, &path, 150.0, 60.0));
    assert!(et < 5.0 && ek < 5.0, "Telemetron {et:.2} m, kinematic {ek:.2} m");
}

#[test]
fn the_limits_are_what_the_models_do() {
    let t = Telemetron::new(TelemetronParams::default(), ShipState::new(Vector2::zeros(), Vector2::zeros()));
    let l = t.limits();
    assert!((l.max_speed_mps - 9.667).abs() < 1e-3 && l.max_yaw_rate_dps == 15.0);
    assert!(l.max_accel_mps2 > 0.5 && l.max_accel_mps2 < 1.5, "{}", l.max_accel_mps2);
    assert_eq!(t.dimensions(), (8.0, 3.0));
    let k = Kinematic::new(ShipState::new(Vector2::zeros(), Vector2::zeros()));
    assert_eq!(k.limits().max_speed_mps, 15.0);
}

mod contact {
    use nalgebra::Vector2;
    use proptest::prelude::*;
    use sim::contact::{distance, rectangle};

    fn boundary(r: &[Vector2<f64>; 4]) -> Vec<Vector2<f64>> {
        (0..4).flat_map(|i| (0..100).map(move |k| r[i] + (r[(i + 1) % 4] - r[i]) * (k as f64 / 100.0))).collect()
    }

    fn inside(p: Vector2<f64>, r: &[Vector2<f64>; 4]) -> bool {
        (0..4).all(|i| {
            let (a, b) = (r[i], r[(i + 1) % 4]);
            (b - a).perp(&(p - a)) <= 1e-12
        }) || (0..4).all(|i| {
            let (a, b) = (r[i], r[(i + 1) % 4]);
            (b - a).perp(&(p - a)) >= -1e-12
        })
    }

    proptest! {
        /// The hull gap equals the smallest distance between the two outlines (sampled), and is
        /// zero exactly when the rectangles overlap.
        #[test]
        fn the_gap_is_the_distance_between_the_outlines(
            (x, y, h1, h2) in (-30.0f64..30.0, -30.0f64..30.0, 0.0f64..6.3, 0.0f64..6.3),
            (l1, w1, l2, w2) in (1.0f64..15.0, 0.5f64..5.0, 1.0f64..15.0, 0.5f64..5.0),
        ) {
            let a = rectangle(Vector2::zeros(), h1, l1 / 2.0, l1 / 2.0, w1 / 2.0, w1 / 2.0);
            let b = rectangle(Vector2::new(x, y), h2, l2 / 2.0, l2 / 2.0, w2 / 2.0, w2 / 2.0);
            let d = distance(&a, &b);
            prop_assert!((d - distance(&b, &a)).abs() < 1e-9);
            let (pa, pb) = (boundary(&a), boundary(&b));
            let brute = pa.iter().flat_map(|p| pb.iter().map(move |q| (p - q).norm())).fold(f64::INFINITY, f64::min);
            let overlap = pa.iter().any(|p| inside(*p, &b)) || pb.iter().any(|q| inside(*q, &a));
            if overlap {
                prop_assert_eq!(d, 0.0);
            } else {
                prop_assert!(d > 0.0 && (d - brute).abs() < 0.2, "gap {} against sampled {}", d, brute);
            }
        }
    }
}
