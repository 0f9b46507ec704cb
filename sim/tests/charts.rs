//! Closed-loop missions on the real charts of `scenarios/charts/` (data/charts/README.md): every
//! straight line to the goal runs into land. With a bounded horizon (120 s in 3 s intervals) the
//! mission follows the shortest route through the water, and both hulls arrive without touching
//! land, having flown within 5 % of the route.

use std::path::PathBuf;

use planning::planner::Planner;
use planning::scenario::Scenario;
use sim::mission::{MissionSettings, run};
use sim::own_ship::{TelemetronParams, ThreeDofParams};

fn fly(name: &str, model: sim::mission::OwnModel) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/charts").join(name);
    let s = Scenario::load(&path).unwrap();
    let route = Planner::new(s.settings.clone()).unwrap().land_route(&s.problem).unwrap().unwrap();
    let settings = planning::planner::PlannerSettings { intervals: 40, ..s.settings.clone() };
    let p = &s.problem;
    let m = MissionSettings {
        model,
        replan_hz: 1.0,
        cruise_mps: (p.goal - p.start).xy().norm() / s.settings.total_time_s,
        max_time_s: 8000.0,
        horizon_s: Some(120.0),
        ..Default::default()
    };
    let r = run(p, &settings, &mut [], &m).unwrap();
    eprintln!(
        "{name} {model:?}: {} in {:.0} s, {:.0} m (route {:.0} m), clearance {:.1} m",
        r.reached_goal, r.mission_time_s, r.path_length_m, route.length_m, r.min_clearance_m
    );
    assert!(r.reached_goal, "{name}: stopped at {:?}", r.log.last().map(|l| l.own));
    assert!(r.min_clearance_m > 0.0, "{name}: {} m into land", -r.min_clearance_m);
    assert!(r.path_length_m < 1.05 * route.length_m, "{name}: {} m against {}", r.path_length_m, route.length_m);
}

fn hulls() -> [sim::mission::OwnModel; 2] {
    use sim::mission::OwnModel;
    [
        OwnModel::Telemetron(TelemetronParams::default()),
        OwnModel::ThreeDof(ThreeDofParams::default(), Default::default()),
    ]
}

#[test]
fn drobak_narrows() {
    hulls().into_iter().for_each(|m| fly("drobak_narrows.toml", m));
}

#[test]
fn trondheim_harbour() {
    hulls().into_iter().for_each(|m| fly("trondheim_harbour.toml", m));
}

#[test]
fn vaxholm_archipelago() {
    hulls().into_iter().for_each(|m| fly("vaxholm_archipelago.toml", m));
}
