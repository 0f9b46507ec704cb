//! Plans on real charts (`scenarios/charts/`, `data/charts/README.md`): where the straight line
//! runs into land, the plan is feasible, keeps off land, and is within 10 % of the shortest route
//! the grid search finds through the water.

use std::path::PathBuf;

use planning::planner::{Planner, PlannerSettings, position};
use planning::route::{RouteParams, routes};
use planning::scenario::Scenario;

fn load(name: &str) -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/charts").join(name)).unwrap()
}

fn check(name: &str) {
    let s = load(name);
    let single = PlannerSettings { multi_start: false, ..s.settings.clone() };
    let from_straight = Planner::new(single).unwrap().plan(&s.problem, None).unwrap();
    let mut planner = Planner::new(s.settings.clone()).unwrap();
    assert!(!planner.land_routes(&s.problem).unwrap().is_empty(), "{name}: the straight line comes too close to land");
    // the shortest route by the exact grid search: the hull's reach from land (its 1 m circle and half
    // a cell), nothing preferred
    let (a, b) = (position(&s.problem.start), position(&s.problem.goal));
    let exact = RouteParams {
        min_clearance_m: 1.0 + 0.5 * s.problem.sdf.cell(),
        preferred_clearance_m: 0.0,
        heuristic_weight: 1.0,
        max_routes: 1,
        ..Default::default()
    };
    let shortest = routes(&s.problem.sdf, a, b, &exact).unwrap()[0].length_m;
    let plan = planner.plan(&s.problem, None).unwrap();
    assert!(plan.feasible(), "{name}: {:?}", plan.infeasibilities);
    assert!(plan.min_clearance_m > 0.0, "{name}: {}", plan.min_clearance_m);
    assert!(
        plan.path_length_m <= 1.1 * shortest,
        "{name}: {:.0} m against the shortest route's {shortest:.0} m",
        plan.path_length_m
    );
    println!(
        "{name}: {:.0} m ({:.3} of the route's {shortest:.0} m), clearance {:.1} m; from the straight line only {:.0} m, clearance {:.1} m",
        plan.path_length_m,
        plan.path_length_m / shortest,
        plan.min_clearance_m,
        from_straight.path_length_m,
        from_straight.min_clearance_m
    );
}

#[test]
fn through_the_drobak_narrows() {
    // from the straight line alone, this plan ends 10 m into land
    let s = load("drobak_narrows.toml");
    let single = PlannerSettings { multi_start: false, ..s.settings.clone() };
    assert!(Planner::new(single).unwrap().plan(&s.problem, None).unwrap().min_clearance_m < 0.0);
    check("drobak_narrows.toml");
}

#[test]
fn into_trondheim_harbour() {
    check("trondheim_harbour.toml");
}

#[test]
fn across_the_vaxholm_archipelago() {
    check("vaxholm_archipelago.toml");
}

#[test]
fn the_shipped_charts_carry_their_datum() {
    for (name, datum) in [
        ("drobak_narrows", (59.665, 10.62)),
        ("trondheim_harbour", (63.445, 10.40)),
        ("vaxholm_archipelago", (59.40, 18.33)),
    ] {
        let s = load(&format!("{name}.toml"));
        assert_eq!(s.datum.unwrap().datum_deg(), datum, "{name}");
    }
}

/// Land from a vector coastline (`[map] geojson`, OpenStreetMap polygons in WGS84) with start and
/// goal in latitude and longitude: planned as the raster charts are.
#[test]
fn across_the_vaxholm_archipelago_from_geojson_polygons() {
    check("vaxholm_vector.toml");
    let s = load("vaxholm_vector.toml");
    let frame = s.datum.unwrap();
    let start = frame.to_local(59.382047, 18.277190);
    assert!((position(&s.problem.start) - start).norm() < 1e-6, "the start is where its latitude and longitude are");
    // the same polygons through roaring-landmask's own raster test (`data/charts/vaxholm_archipelago.png`,
    // which also asks its coarser mask) agree cell for cell on most of the chart: a flipped axis, a
    // swapped longitude and latitude or a misplaced datum would agree on about half of it
    let raster = load("vaxholm_archipelago.toml");
    let (a, b) = (s.grid.cells(), raster.grid.cells());
    assert_eq!((s.grid.rows(), s.grid.cols()), (raster.grid.rows(), raster.grid.cols()));
    let agree = a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64;
    let land = a.iter().filter(|&&x| x).count() as f64 / a.len() as f64;
    println!("vector and raster Vaxholm agree on {:.1} % of the cells; land {:.1} %", 100.0 * agree, 100.0 * land);
    assert!(agree > 0.9, "{agree}");
}
