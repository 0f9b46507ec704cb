//! D-GPMP2-COLREGs among islands without traffic: with no target to act for, the one-shot plan
//! starts along the shortest route through the water (not the straight line through the land), so
//! it keeps the safety distance as D-GPMP2 does (`planning::suite::archipelago_case`).

use colregs::planner::{ColregPlanner, ColregSettings};
use planning::planner::PlannerSettings;
use planning::suite::{ARCHIPELAGO_CELL_M, archipelago_case};

#[test]
fn colreg_plans_without_traffic_find_the_way_through_an_archipelago() {
    let base = PlannerSettings::default();
    for seed in 0..20 {
        let (name, problem, settings, made) = archipelago_case(seed, 3.0, &base).unwrap();
        let safety = settings.safety_distance_m;
        let planner = ColregPlanner::new(settings, ColregSettings::default()).unwrap();
        let out = planner.plan(&problem).unwrap();
        assert!(!out.emergency, "{name}");
        assert!(
            out.plan.min_clearance_m >= safety - 0.5 * ARCHIPELAGO_CELL_M,
            "{name} ({}): clearance {:.1} m",
            made.land.name(),
            out.plan.min_clearance_m
        );
        assert!(out.plan.path_length_m <= 1.10 * made.shortest_route_m, "{name}: {:.0} m", out.plan.path_length_m);
    }
}
