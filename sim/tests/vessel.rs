//! The 3-DOF model against what its damping predicts, and the autopilot on a path.

use nalgebra::{Vector2, Vector3};
use sim::own_ship::{Autopilot, ShipState, ThreeDof, ThreeDofParams, wrap_pi};

#[test]
fn a_straight_run_at_constant_thrust_reaches_the_damping_speed() {
    let p = ThreeDofParams::default();
    let mut m = ThreeDof::new(p, ShipState::new(Vector2::zeros(), Vector2::zeros()));
    for thrust in [100.0, 250.0] {
        for _ in 0..(120.0 / 0.05) as usize {
            m.step((thrust, thrust), 0.05);
        }
        let want = p.steady_speed(2.0 * thrust);
        assert!((m.state.nu.x - want).abs() < 1e-3, "{thrust} N: {} m/s, damping says {want}", m.state.nu.x);
        assert!(m.state.nu.y.abs() < 1e-12 && m.state.nu.z.abs() < 1e-12);
        assert!(m.state.heading.abs() < 1e-12 && m.state.position.x.abs() < 1e-9);
    }
    // top speed of the VRX WAM-V at full thrust: 2.30 m/s
    assert!((p.top_speed() - 2.30).abs() < 0.01, "{}", p.top_speed());
}

#[test]
fn a_turn_at_constant_differential_thrust_settles_to_a_constant_yaw_rate() {
    let mut m = ThreeDof::new(ThreeDofParams::default(), ShipState::new(Vector2::zeros(), Vector2::new(0.0, 1.0)));
    let mut rates = vec![];
    for k in 0..(200.0 / 0.05) as usize {
        m.step((200.0, 100.0), 0.05);
        if k % 200 == 0 {
            rates.push(m.state.nu.z);
        }
    }
    let (a, b) = (rates[rates.len() - 2], rates[rates.len() - 1]);
    assert!(b > 0.0, "the port thruster pushing harder turns to starboard: r = {b}");
    assert!((a - b).abs() < 1e-6, "yaw rate still changing: {a} then {b}");
    // settled: the forces balance (surge thrust = damping minus the Coriolis term)
    let nu: Vector3<f64> = m.state.nu;
    assert!(nu.x > 0.0 && nu.x < m.params.top_speed());
}

#[test]
fn thrust_is_limited_in_force_and_rate() {
    let mut m = ThreeDof::new(ThreeDofParams::default(), ShipState::new(Vector2::zeros(), Vector2::zeros()));
    m.step((1e6, -1e6), 0.1);
    assert_eq!(m.thrust, (25.0, -25.0)); // 250 N/s for 0.1 s
    for _ in 0..100 {
        m.step((1e6, -1e6), 0.1);
    }
    assert_eq!(m.thrust, (250.0, -100.0));
}

#[test]
fn the_autopilot_follows_a_straight_path_on_schedule() {
    // a path east along y = 10 at 1.5 m/s; the ship starts at the origin heading north, at rest
    let path: Vec<_> =
        (0..=80).map(|k| (k as f64, Vector2::new(1.5 * k as f64, 10.0), Vector2::new(1.5, 0.0))).collect();
    let mut m = ThreeDof::new(ThreeDofParams::default(), ShipState::new(Vector2::zeros(), Vector2::zeros()));
    let ap = Autopilot::default();
    let dt = 0.05;
    for k in 0..(60.0 / dt) as usize {
        let t = k as f64 * dt;
        let cmd = ap.command(&m, &path, t);
        m.step(cmd, dt);
    }
    let s = m.state;
    assert!((s.position.y - 10.0).abs() < 1.0, "cross-track {}", s.position.y - 10.0);
    assert!((s.position.x - 90.0).abs() < 3.0, "along-track {} vs 90", s.position.x);
    assert!(wrap_pi(s.heading - std::f64::consts::FRAC_PI_2).abs() < 0.1, "heading {}", s.heading);
}
