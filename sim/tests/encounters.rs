//! Random encounters (`planning::suite`, as `dgpmp2 bench --random --closed-loop --model wamv`
//! flies them) that once went wrong in closed loop, flown again with D-GPMP2-COLREGs and the WAM-V.

use planning::planner::PlannerSettings;
use sim::bench::{ClosedLoopRow, Flight, closed_loop_with};
use sim::mission::OwnModel;

/// Flies under-way case `number` at the WAM-V's cruise speed, replanning at 2 Hz.
fn fly(number: u64) -> ClosedLoopRow {
    let wamv = OwnModel::ThreeDof(Default::default(), Default::default());
    let start = sim::own_ship::ShipState::new(Default::default(), Default::default());
    let top = wamv.hull(start).map(|h| h.limits().max_speed_mps).unwrap();
    let cruise = sim::own_ship::CRUISE_FRACTION * top;
    let (name, problem, settings) =
        planning::suite::under_way_encounter(number, cruise, &PlannerSettings::default()).unwrap();
    let flight = Flight {
        model: wamv,
        replan_hz: 2.0,
        horizon_s: None,
        max_time_s: None,
        waypoints: vec![],
        fairways: vec![],
        behaviours: vec![],
    };
    closed_loop_with(&name, &problem, &settings, flight, &["dgpmp2_colregs"]).unwrap().remove(0)
}

/// Reached its goal without contact and kept every target outside R.
fn assert_clear_of_r(r: &ClosedLoopRow) {
    assert!(r.reached_goal && !r.collided, "{r:?}");
    assert!(r.min_separation_over_r.is_some_and(|s| s >= 1.0), "{r:?}");
}

#[test]
fn a_held_emergency_is_flown_on_while_a_converging_ship_closes() {
    // a 13 m ship at 1.7 m/s converging from the port quarter, 27° off our course, behind two
    // crossing targets: the emergency taken for it was dropped for a rules' plan 1.2 R clear a few
    // seconds before the pass, the WAM-V lost speed in the change of turn and the ship crossed
    // 4.5 m astern, touching (with the emergency flown on near the pass: 1.30 R; with plans whose
    // arrival is free, 0.96 R while a second ship, alongside at a constant range, was judged
    // crossing and no risk by turns as its TCPA crossed zero; with encounters held until past
    // and clear, 1.28 R)
    let r = fly(1_000_192);
    assert_clear_of_r(&r);
    // the oracle agrees it could be kept at R
    assert!(r.escape_over_r.is_some_and(|e| e >= 1.0), "{r:?}");
}

#[test]
fn a_detour_is_planned_within_the_hulls_speed() {
    // two crossing ships and one from ahead: held to arrive when the straight route at the cruise
    // speed would, the emergency's detours were planned faster than the WAM-V's top speed, it fell
    // behind them and touched a target; with the arrival time free, 2.2 R
    let r = fly(2_000_017);
    assert_clear_of_r(&r);
}

#[test]
fn a_free_arrival_does_not_fly_past_the_goal() {
    // the plan's end is free along the goal's line, but not beyond the goal: the WAM-V, coming
    // back to the route after giving way, once joined the line past the goal and flew on along
    // it until the time ran out
    let r = fly(1_000_130);
    assert!(r.reached_goal && !r.collided, "{r:?}");
    assert!(r.mission_time_s < 250.0, "{r:?}");
}

#[test]
fn replans_converge_with_the_limits_at_their_stiffest() {
    // a ship crossing from the port bow at 7.4 m/s while another closes from the south: most
    // replans stopped after one or two Levenberg-Marquardt steps (lambda past 1e5 with the limits'
    // hinges at their stiffest), each flew the last plan on, the plans' speed grew to 8 m/s of the
    // WAM-V's 2.3 and it passed at 0.79 R; converged, 1.48 R
    let r = fly(2_000_056);
    assert_clear_of_r(&r);
}

#[test]
fn an_emergency_is_a_plan_the_hull_can_fly() {
    // we stand on for a 14 m ship converging from the port beam; the emergency plan kept clear on
    // paper at 5.9 m/s, each replan then began from its speed, and the WAM-V, at 2.3 m/s at most,
    // touched (0.35 R once the replans converged); with the emergency held to plans the hull can
    // fly and replans begun from the ship when the plan is beyond its speed, 1.06 R
    let r = fly(2_000_098);
    assert_clear_of_r(&r);
}
