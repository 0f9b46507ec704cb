//! Random archipelagos (`planning::suite::archipelago_case`): land across the straight line
//! (islands, a peninsula, a fjord with a bend, a mix). From the default start every plan keeps the
//! safety distance and is within 10 % of the shortest safe route the grid search finds; the paper's
//! single start (the straight line) is not.

use planning::planner::{Planner, PlannerSettings, position};
use planning::route::segment_clearance;
use planning::suite::{ARCHIPELAGO_CELL_M, LANDS, archipelago_case, shortest_safe_route_m};

const CASES: u64 = 40;

#[test]
fn every_archipelago_is_planned_through_the_water_close_to_the_shortest_safe_route() {
    let base = PlannerSettings::default();
    let (mut worst, mut single_failed) = (0.0f64, 0);
    for seed in 0..CASES {
        let (name, problem, settings, made) = archipelago_case(seed, 3.0, &base).unwrap();
        let plan = Planner::new(settings.clone()).unwrap().plan(&problem, None).unwrap();
        // feasible as the suites measure it: the safety distance, to the map's resolution
        assert!(
            plan.min_clearance_m >= settings.safety_distance_m - 0.5 * ARCHIPELAGO_CELL_M,
            "{name} ({}): clearance {:.1} m",
            made.land.name(),
            plan.min_clearance_m
        );
        let ratio = plan.path_length_m / made.shortest_route_m;
        assert!(ratio <= 1.10, "{name} ({}): {ratio:.3} of the shortest safe route", made.land.name());
        worst = worst.max(ratio);
        let safety = settings.safety_distance_m;
        let single = PlannerSettings { multi_start: false, ..settings };
        let straight = Planner::new(single).unwrap().plan(&problem, None).unwrap();
        let too_close = straight.min_clearance_m < safety - 0.5 * ARCHIPELAGO_CELL_M;
        single_failed += usize::from(too_close || straight.path_length_m > 1.10 * made.shortest_route_m);
    }
    println!(
        "{CASES} archipelagos: worst path {worst:.3} of the shortest safe route; from the straight line alone {single_failed} fail"
    );
    // the suite is hard: from the straight line alone plans cross land or go the long way round
    assert!(single_failed >= 3, "only {single_failed} of {CASES} fail from the straight line");
}

#[test]
fn archipelagos_cycle_through_every_land_and_cross_it() {
    let base = PlannerSettings::default();
    for seed in 0..8 {
        let (_, p, s, made) = archipelago_case(seed, 2.0, &base).unwrap();
        assert_eq!(made.land, LANDS[seed as usize % LANDS.len()]);
        let (a, b) = (position(&p.start), position(&p.goal));
        assert!(segment_clearance(&p.sdf, a, b) < 0.0, "{seed}: the straight line misses land");
        assert!(p.sdf.value(&a) >= 2.0 * s.safety_distance_m && p.sdf.value(&b) >= 2.0 * s.safety_distance_m);
        // the time is the shortest safe route's at the cruise speed, the route the grid search gives
        let route = shortest_safe_route_m(&p, s.safety_distance_m).unwrap();
        assert!((route - made.shortest_route_m).abs() < 1e-9);
        assert!((s.total_time_s * 2.0 - route).abs() < 1e-6);
        assert!((p.start.fixed_rows::<2>(2).norm() - 2.0).abs() < 1e-9);
        // the same seed, the same case
        assert_eq!(archipelago_case(seed, 2.0, &base).unwrap().1.sdf.values(), p.sdf.values());
    }
    // bad input is named
    let err = archipelago_case(1, f64::NAN, &base).unwrap_err().to_string();
    assert!(err.contains("cruise_mps"), "{err}");
}
