//! Land from GeoJSON in scenario files (`[map] geojson`), polygons with holes (`holes_m`), and the
//! errors that name what is wrong.

use std::path::PathBuf;

use nalgebra::Vector2;
use planning::geodesy::LocalFrame;
use planning::scenario::Scenario;

/// A folder of its own for a test's files.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dgpmp2-coastline-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// An island 1010 m square about the datum with a 410 m lake in it, as GeoJSON (edges between the
/// test maps' cell centres).
fn island_with_lake(frame: &LocalFrame) -> String {
    let ring = |h: f64| {
        let corners = [(-h, -h), (h, -h), (h, h), (-h, h), (-h, -h)];
        let pts: Vec<String> = corners
            .iter()
            .map(|&(x, y)| {
                let (lat, lon) = frame.to_geodetic(Vector2::new(x, y));
                format!("[{lon}, {lat}]")
            })
            .collect();
        format!("[{}]", pts.join(", "))
    };
    format!(
        r#"{{"type": "FeatureCollection", "features": [{{"type": "Feature", "properties": {{}},
            "geometry": {{"type": "Polygon", "coordinates": [{}, {}]}}}}]}}"#,
        ring(505.0),
        ring(205.0)
    )
}

const MAP: &str = "width_m = 3000.0\nheight_m = 3000.0\ncell_m = 10.0\norigin_x_m = -1500.0\norigin_y_m = -1500.0\n";
const ENDS: &str =
    "[start]\nx_m = -1200.0\ny_m = 0.0\n[goal]\nx_m = 1200.0\ny_m = 0.0\n[planner]\ntotal_time_s = 600.0\n";

#[test]
fn a_geojson_island_is_land_and_its_lake_water_and_the_plan_goes_round() {
    let dir = folder("island");
    let frame = LocalFrame::new(59.665, 10.62);
    std::fs::write(dir.join("island.geojson"), island_with_lake(&frame)).unwrap();
    let text = format!("[map]\n{MAP}datum_deg = [59.665, 10.62]\ngeojson = \"island.geojson\"\n{ENDS}");
    let s = Scenario::from_toml(&text, &dir, "island").unwrap();
    let land = |x: f64, y: f64| s.grid.is_occupied(((y + 1500.0) / 10.0) as usize, ((x + 1500.0) / 10.0) as usize);
    assert!(land(300.0, 0.0) && land(0.0, -450.0), "the island");
    assert!(!land(0.0, 0.0) && !land(100.0, 100.0), "its lake");
    assert!(!land(700.0, 0.0) && !land(0.0, 1000.0), "the sea");
    let plan = planning::planner::Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    assert!(plan.feasible() && plan.min_clearance_m > 0.0, "{:?}", plan.infeasibilities);
    assert!(plan.path_length_m > 2400.0 + 100.0, "round the island, not across it: {}", plan.path_length_m);
}

#[test]
fn a_polygon_with_holes_in_metres_is_the_same_land() {
    let text = format!(
        "[map]\n{MAP}[[map.polygons]]\npoints_m = [[-505.0, -505.0], [505.0, -505.0], [505.0, 505.0], [-505.0, 505.0]]\n\
         holes_m = [[[-205.0, -205.0], [205.0, -205.0], [205.0, 205.0], [-205.0, 205.0]]]\n{ENDS}"
    );
    let metres = Scenario::from_toml(&text, std::path::Path::new("."), "holes").unwrap();
    let dir = folder("same");
    let frame = LocalFrame::new(59.665, 10.62);
    std::fs::write(dir.join("island.geojson"), island_with_lake(&frame)).unwrap();
    let text = format!("[map]\n{MAP}datum_deg = [59.665, 10.62]\ngeojson = \"island.geojson\"\n{ENDS}");
    let geo = Scenario::from_toml(&text, &dir, "island").unwrap();
    let (a, b) = (metres.grid.cells(), geo.grid.cells());
    // the projected square's edges bow by millimetres, far less than the 5 m to the nearest centre
    let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert_eq!(differ, 0, "cells that differ");
    assert!(!metres.grid.is_occupied(150, 150) && metres.grid.is_occupied(150, 180), "lake and island");
}

#[test]
fn bad_coastline_input_is_named() {
    let dir = folder("bad");
    let err = |map_lines: &str| {
        Scenario::from_toml(&format!("[map]\n{MAP}{map_lines}{ENDS}"), &dir, "bad").unwrap_err().to_string()
    };
    let e = err("geojson = \"land.geojson\"\n");
    assert!(e.contains("map.geojson") && e.contains("datum_deg"), "{e}");
    let e = err("datum_deg = [59.665, 10.62]\ngeojson = \"missing.geojson\"\n");
    assert!(e.contains("missing.geojson"), "{e}");
    std::fs::write(dir.join("line.geojson"), r#"{"type": "LineString", "coordinates": [[10.6, 59.6], [10.7, 59.7]]}"#)
        .unwrap();
    let e = err("datum_deg = [59.665, 10.62]\ngeojson = \"line.geojson\"\n");
    assert!(e.contains("LineString") && e.contains("Polygon"), "{e}");
    let e = err(
        "[[map.polygons]]\npoints_m = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]\nholes_m = [[[1.0, 1.0], [2.0, 1.0]]]\n",
    );
    assert!(e.contains("map.polygons[0].holes_m[0]") && e.contains("3 points"), "{e}");
}
