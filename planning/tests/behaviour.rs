//! Targets' behaviours in scenario files (`planning::behaviour`): course changes, a route, an
//! action for the own ship; bad input is named.

use std::path::Path;

use planning::scenario::Scenario;

fn load(target_extra: &str) -> Result<Scenario, planning::Error> {
    let text = format!(
        "[map]\nwidth_m = 2000.0\nheight_m = 2000.0\ncell_m = 5.0\norigin_x_m = -1000.0\norigin_y_m = -1000.0\n\
         [start]\nx_m = 0.0\ny_m = -600.0\n[goal]\nx_m = 0.0\ny_m = 600.0\n[planner]\ntotal_time_s = 400.0\n\
         [[targets]]\nx_m = -600.0\ny_m = 0.0\nspeed_mps = 3.0\ncourse_deg = 90.0\nlength_m = 20.0\nwidth_m = 6.0\n{target_extra}"
    );
    Scenario::from_toml(&text, Path::new("."), "behaviour")
}

#[test]
fn behaviours_are_read() {
    let s = load("").unwrap();
    assert!(s.target_behaviours[0].is_constant());
    let s = load("changes = [{ at_s = 60.0, course_deg = 45.0, speed_mps = 2.0 }]\nreaction = { range_m = 500.0, turn_deg = 30.0 }\n")
        .unwrap();
    let b = &s.target_behaviours[0];
    assert_eq!((b.changes[0].at_s, b.changes[0].course_deg, b.changes[0].speed_mps), (60.0, 45.0, 2.0));
    assert_eq!(b.reaction.unwrap().range_m, 500.0);
    let s = load("route_m = [[0.0, 0.0], [300.0, 300.0]]\n").unwrap();
    assert_eq!(s.target_behaviours[0].route.len(), 2);
}

#[test]
fn bad_behaviours_are_named() {
    let e = |extra: &str| load(extra).unwrap_err().to_string();
    let m = e("changes = [{ at_s = -1.0, course_deg = 45.0, speed_mps = 2.0 }]\n");
    assert!(m.contains("targets[0].changes[0].at_s"), "{m}");
    let m = e("changes = [{ at_s = 1.0, course_deg = 45.0, speed_mps = 1000.0 }]\n");
    assert!(m.contains("targets[0].changes[0].speed_mps"), "{m}");
    let m = e("reaction = { range_m = 500.0, turn_deg = 300.0 }\n");
    assert!(m.contains("targets[0].reaction.turn_deg") && m.contains("-180"), "{m}");
    let m = e("changes = [{ at_s = 1.0, course_deg = 45.0, speed_mps = 2.0 }]\nroute_m = [[0.0, 0.0]]\n");
    assert!(m.contains("not both"), "{m}");
    let m = e("route_deg = [[59.0, 10.0]]\n");
    assert!(m.contains("datum"), "{m}");
    let m = e("reaction = { range_m = 500.0 }\n");
    assert!(m.contains("turn_deg"), "{m}");
}
