//! Closed-loop missions: the paper's ROS mission under both own-ship models, and a target that first
//! appears in the AIS stream mid-mission.

use std::path::PathBuf;

use planning::scenario::Scenario;
use sim::mission::{MissionSettings, OwnModel, run};
use sim::own_ship::{Autopilot, ThreeDofParams};
use sim::target::{Scripted, TargetModel};

fn load(name: &str) -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/missions").join(name)).unwrap()
}

fn targets(s: &Scenario) -> Vec<Box<dyn TargetModel>> {
    s.problem.targets.iter().map(|t| Box::new(Scripted::new(*t, vec![])) as Box<dyn TargetModel>).collect()
}

#[test]
fn the_ros_mission_reaches_the_goal_clear_under_both_models() {
    let s = load("ros_mission.toml");
    for model in [OwnModel::Perfect, OwnModel::ThreeDof(ThreeDofParams::default(), Autopilot::default())] {
        let settings = MissionSettings { model, ..Default::default() };
        let r = run(&s.problem, &s.settings, &mut targets(&s), &settings).unwrap();
        let (p50, p99, max) = r.latency_summary();
        eprintln!(
            "{}: goal {} in {:.1} s, path {:.1} m, min separation {:.1} m ({:.2} R), {} replans p50 {p50:.2} p99 {p99:.2} max {max:.2} ms",
            if matches!(model, OwnModel::Perfect) { "perfect" } else { "3-DOF" },
            r.reached_goal,
            r.mission_time_s,
            r.path_length_m,
            r.min_separation_m,
            r.min_separation_over_r,
            r.replan_latency_ms.len()
        );
        assert!(r.reached_goal, "{model:?}");
        assert!(!r.collided && r.min_separation_over_r >= 1.0, "{model:?}: {} m", r.min_separation_m);
        assert_eq!(r.failed_replans, 0);
        assert!(r.replan_latency_ms.len() > 100);
    }
}

#[test]
fn a_target_first_heard_mid_mission_is_replanned_around() {
    let s = load("ros_mission.toml");
    // the target is silent on AIS for the first 8 s (22 m away by then, closing at 3 m/s)
    let settings = MissionSettings { ais_interval_s: Some(2.0), appears_s: vec![8.0], ..Default::default() };
    let r = run(&s.problem, &s.settings, &mut targets(&s), &settings).unwrap();
    let seen = r.first_seen_s[0].expect("heard");
    let replanned = r.first_replan_after_seen_s[0].expect("replanned");
    eprintln!(
        "seen at {seen:.2} s, replanned at {replanned:.2} s, min separation {:.1} m, AIS {:?}",
        r.min_separation_m, r.ais
    );
    assert!((7.95..8.1).contains(&seen), "{seen}");
    // the next replan tick (10 Hz) plans with it, within 100 ms of its appearing
    assert!(replanned - seen <= 0.1 + 1e-9, "{seen} -> {replanned}");
    assert!(r.reached_goal && !r.collided && r.min_separation_over_r >= 1.0, "{} m", r.min_separation_m);
    // before it was heard the plan went straight for it: the avoidance is the replan's doing
    let before = r.log.iter().filter(|l| l.t < 8.0).map(|l| (l.own.x - 50.0).abs()).fold(0.0, f64::max);
    assert!(before < 0.5, "deviated {before} m before the target was heard");
    let stats = r.ais.unwrap();
    assert!(stats.decoded > 0 && stats.malformed + stats.bad_checksum == 0, "{stats:?}");
}
