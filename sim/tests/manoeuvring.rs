//! Targets that manoeuvre (`scenarios/manoeuvring/`, `planning::behaviour`): a give-way target that
//! alters to starboard at 500 m, and one that turns to port across our bow at 350 m. The planner
//! sees only the targets' course and speed now and replans as they turn; each run is judged
//! against where the target went (its logged track), not where its first course would have taken it.

use std::path::PathBuf;

use colregs::checker::{CheckerParams, check_motions};
use planning::scenario::Scenario;
use sim::mission::{MissionSettings, OwnModel, PlannerKind, run};
use sim::own_ship::ThreeDofParams;

fn fly(name: &str, model: OwnModel) -> (Scenario, sim::mission::MissionResult) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/manoeuvring").join(name);
    let s = Scenario::load(&path).unwrap();
    let p = &s.problem;
    let m = MissionSettings {
        model,
        replan_hz: 2.0,
        cruise_mps: (p.goal - p.start).xy().norm() / s.settings.total_time_s,
        max_time_s: 1500.0,
        planner: PlannerKind::Colregs(Default::default()),
        ..Default::default()
    };
    let mut targets = sim::target::models(&p.targets, &s.target_behaviours);
    let r = run(p, &s.settings, &mut targets, &m).unwrap();
    (s, r)
}

/// Flown, judged against the logged tracks; the verdict's CPA is the closest the logs came.
fn check(name: &str, model: OwnModel) -> colregs::checker::Verdict {
    let (s, r) = fly(name, model);
    assert!(r.reached_goal && !r.collided, "{name}: {} {}", r.reached_goal, r.collided);
    assert!(r.min_separation_over_r >= 1.0, "{name}: {:.2} R", r.min_separation_over_r);
    let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let motions = sim::bench::motions(&r.log, &s.problem.targets, &s.target_behaviours);
    let report = check_motions(&sim::bench::dense(&track), &motions, &s.settings.dynamic, &CheckerParams::default());
    let logged = r.log.iter().map(|l| (l.own - l.targets[0]).norm()).fold(f64::INFINITY, f64::min);
    let v = report.verdicts[0].clone();
    assert!((v.cpa_m - logged).abs() < 1.0, "{name}: verdict CPA {:.1} m, logs {logged:.1} m", v.cpa_m);
    eprintln!("{name}: {:?} at {:.1} m, {:?}", v.encounter, v.cpa_m, v.failures);
    v
}

#[test]
fn a_target_that_gives_way_is_stood_on_for() {
    for model in [OwnModel::Perfect, OwnModel::ThreeDof(ThreeDofParams::default(), Default::default())] {
        let v = check("give_way_target.toml", model);
        assert_eq!(v.encounter.name(), "crossing_stand_on");
        // it passed astern: on our port side, wide (at its first course it would have met us),
        // and we held on as the stand-on vessel
        assert!(v.cpa_m > 150.0 && v.compliant, "{v:?}");
    }
}

#[test]
fn a_target_that_turns_across_our_bow_is_avoided() {
    for model in [OwnModel::Perfect, OwnModel::ThreeDof(ThreeDofParams::default(), Default::default())] {
        let v = check("wrong_way_target.toml", model);
        assert_eq!(v.encounter.name(), "crossing_stand_on");
        // kept clear; by the rules too with the perfect tracker (the WAM-V at 2 Hz turns 14° to
        // port as it slows for the target now crossing ahead: rule 17(c), left open)
        assert!(v.cpa_m > 2.0 * v.safe_radius_m, "{v:?}");
        if model == OwnModel::Perfect {
            assert!(v.compliant, "{v:?}");
        }
    }
}

#[test]
fn the_targets_turn_as_their_scenarios_say() {
    let (s, r) = fly("give_way_target.toml", OwnModel::Perfect);
    // heading east at first, then 45° to starboard (south-east) once within 500 m, then east again
    let course = |k: usize| {
        let d = r.log[k + 1].targets[0] - r.log[k].targets[0];
        d.x.atan2(d.y).to_degrees().rem_euclid(360.0)
    };
    let courses: Vec<f64> = (0..r.log.len() - 1).map(course).collect();
    assert!((courses[0] - 90.0).abs() < 1e-6);
    assert!(courses.iter().any(|c| (c - 135.0).abs() < 1e-6), "it gave way");
    assert!((courses[courses.len() - 1] - 90.0).abs() < 1e-6, "and resumed its course");
    assert_eq!(s.target_behaviours[0].reaction.unwrap().turn_deg, 45.0);
}
