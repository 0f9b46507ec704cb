//! Scenarios in latitude and longitude: with `map.datum_deg`, start, goal, waypoints and targets
//! may be given as `lat_deg`/`lon_deg` (projected on the exact tangent plane at the datum,
//! `planning::geodesy`) and velocities as `speed_mps`/`course_deg`; bad input is named.

use std::path::Path;

use nalgebra::Vector2;
use planning::geodesy::LocalFrame;
use planning::scenario::Scenario;

fn load(text: &str) -> Result<Scenario, planning::Error> {
    Scenario::from_toml(text, Path::new("."), "latlon")
}

/// A 4 × 4 km map at the Drøbak datum, an island in its middle, and `rest` after it (its
/// top-level keys, the waypoints, first).
fn scenario(start_goal_and_more: &str) -> String {
    let (top, rest) = match start_goal_and_more.find("[start]") {
        Some(k) => start_goal_and_more.split_at(k),
        None => ("", start_goal_and_more),
    };
    format!(
        "{top}[map]\nwidth_m = 4000.0\nheight_m = 4000.0\ncell_m = 10.0\norigin_x_m = -2000.0\norigin_y_m = -2000.0\n\
         datum_deg = [59.665, 10.62]\ncircles = [{{ x_m = 0.0, y_m = 0.0, radius_m = 300.0 }}]\n\
         [planner]\ntotal_time_s = 600.0\nsafety_distance_m = 20.0\n{rest}"
    )
}

#[test]
fn latitudes_and_longitudes_land_where_the_metres_do() {
    let frame = LocalFrame::new(59.665, 10.62);
    let (slat, slon) = frame.to_geodetic(Vector2::new(-1500.0, -1200.0));
    let (glat, glon) = frame.to_geodetic(Vector2::new(1400.0, 1500.0));
    let (wlat, wlon) = frame.to_geodetic(Vector2::new(600.0, -600.0));
    let (tlat, tlon) = frame.to_geodetic(Vector2::new(-200.0, 900.0));
    let geo = load(&scenario(&format!(
        "waypoints_deg = [[{wlat}, {wlon}]]\n[start]\nlat_deg = {slat}\nlon_deg = {slon}\nspeed_mps = 5.0\ncourse_deg = 90.0\n\
         [goal]\nlat_deg = {glat}\nlon_deg = {glon}\n\
         [[targets]]\nlat_deg = {tlat}\nlon_deg = {tlon}\nspeed_mps = 3.0\ncourse_deg = 180.0\nlength_m = 20.0\nwidth_m = 5.0\n"
    )))
    .unwrap();
    let metres = load(&scenario(
        "waypoints = [[600.0, -600.0]]\n[start]\nx_m = -1500.0\ny_m = -1200.0\nvx_mps = 5.0\nvy_mps = 0.0\n\
         [goal]\nx_m = 1400.0\ny_m = 1500.0\n\
         [[targets]]\nx_m = -200.0\ny_m = 900.0\nspeed_mps = 3.0\ncourse_deg = 180.0\nlength_m = 20.0\nwidth_m = 5.0\n",
    ))
    .unwrap();
    assert!((geo.problem.start - metres.problem.start).norm() < 1e-6, "{} {}", geo.problem.start, metres.problem.start);
    assert!((geo.problem.goal - metres.problem.goal).norm() < 1e-6);
    assert!((geo.waypoints[0] - metres.waypoints[0]).norm() < 1e-6);
    assert!((geo.problem.targets[0].position - metres.problem.targets[0].position).norm() < 1e-6);
    assert_eq!(geo.datum.unwrap().datum_deg(), (59.665, 10.62));
    // 0.01° of latitude north of the datum is 1.11 km north
    let north =
        load(&scenario("[start]\nlat_deg = 59.675\nlon_deg = 10.62\n[goal]\nx_m = 0.0\ny_m = -1500.0\n")).unwrap();
    assert!(
        north.problem.start[0].abs() < 1e-6 && (north.problem.start[1] - 1113.2).abs() < 1.0,
        "{}",
        north.problem.start
    );
}

#[test]
fn bad_positions_are_named_with_what_is_allowed() {
    let err = |rest: &str| load(&scenario(rest)).unwrap_err().to_string();
    let goal = "[goal]\nx_m = 1400.0\ny_m = 1500.0\n";
    // a latitude without a datum
    let no_datum = scenario(&format!("[start]\nlat_deg = 59.66\nlon_deg = 10.61\n{goal}"))
        .replace("datum_deg = [59.665, 10.62]\n", "");
    let e = load(&no_datum).unwrap_err().to_string();
    assert!(e.contains("start.lat_deg") && e.contains("map.datum_deg"), "{e}");
    // both pairs, half a pair, none
    let e = err(&format!("[start]\nx_m = 0.0\ny_m = 1.0\nlat_deg = 59.66\nlon_deg = 10.61\n{goal}"));
    assert!(e.contains("start") && e.contains("not both"), "{e}");
    let e = err(&format!("[start]\nlat_deg = 59.66\n{goal}"));
    assert!(e.contains("start"), "{e}");
    let e = err(&format!("[start]\nspeed_mps = 1.0\ncourse_deg = 0.0\n{goal}"));
    assert!(e.contains("start") && e.contains("missing"), "{e}");
    // out of range, and off the map
    let e = err(&format!("[start]\nlat_deg = 91.0\nlon_deg = 10.61\n{goal}"));
    assert!(e.contains("start.lat_deg") && e.contains("90"), "{e}");
    let e = err(&format!("[start]\nlat_deg = 59.9\nlon_deg = 10.61\n{goal}"));
    assert!(e.contains("start") && e.contains("outside the map"), "{e}");
    let bad_datum =
        scenario(&format!("[start]\nx_m = -1500.0\ny_m = -1200.0\n{goal}")).replace("[59.665, 10.62]", "[95.0, 10.62]");
    let e = load(&bad_datum).unwrap_err().to_string();
    assert!(e.contains("map.datum_deg[0]") && e.contains("89.9"), "{e}");
    // velocities: one pair only, finite
    let e =
        err(&format!("[start]\nx_m = -1500.0\ny_m = -1200.0\nvx_mps = 1.0\nspeed_mps = 1.0\ncourse_deg = 0.0\n{goal}"));
    assert!(e.contains("start") && e.contains("speed_mps"), "{e}");
    let e = err(&format!("[start]\nx_m = -1500.0\ny_m = -1200.0\nspeed_mps = -1.0\ncourse_deg = 0.0\n{goal}"));
    assert!(e.contains("start.speed_mps"), "{e}");
    // waypoints in both forms, and one on the island
    let e = err(&format!(
        "waypoints = [[0.0, -900.0]]\nwaypoints_deg = [[59.66, 10.61]]\n[start]\nx_m = -1500.0\ny_m = -1200.0\n{goal}"
    ));
    assert!(e.contains("waypoints_deg") && e.contains("not both"), "{e}");
    let e = err(&format!("waypoints_deg = [[59.665, 10.62]]\n[start]\nx_m = -1500.0\ny_m = -1200.0\n{goal}"));
    assert!(e.contains("waypoints_deg[0]") && e.contains("on land"), "{e}");
}
