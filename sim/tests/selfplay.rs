//! Self-play (`sim::selfplay`): vessels on a circle, each bound for the point opposite, all running
//! D-GPMP2-COLREGs and seeing one another only as targets.

use sim::mission::{MissionSettings, OwnModel, PlannerKind};
use sim::own_ship::ThreeDofParams;
use sim::selfplay::{VesselResult, circle, fly};

fn scene(n: usize, model: OwnModel, radius_m: f64, speed_mps: f64) -> Vec<VesselResult> {
    let settings = MissionSettings {
        planner: PlannerKind::Colregs(Default::default()),
        replan_hz: 2.0,
        max_time_s: 4.0 * radius_m / speed_mps,
        model,
        ..Default::default()
    };
    let out = fly(&circle(n, radius_m, speed_mps, (6.0, 3.0)), &settings).unwrap();
    for (k, v) in out.iter().enumerate() {
        let m = &v.mission;
        eprintln!(
            "n = {n} vessel {k}: goal {} collided {} {:.2} R compliant {} {:?}",
            m.reached_goal,
            m.collided,
            m.min_separation_over_r,
            v.report.compliant,
            v.report.verdicts.iter().map(|x| (x.encounter.name(), x.failures.len())).collect::<Vec<_>>()
        );
    }
    out
}

/// Every vessel arrives, none touches another or comes inside R; how many complied.
fn safe(out: &[VesselResult]) -> usize {
    for (k, v) in out.iter().enumerate() {
        let m = &v.mission;
        assert!(
            m.reached_goal && !m.collided && m.min_separation_over_r >= 1.0,
            "vessel {k}: {:.2} R",
            m.min_separation_over_r
        );
    }
    out.iter().filter(|v| v.report.compliant).count()
}

#[test]
fn circles_of_vessels_that_all_plan_keep_clear_and_mostly_by_the_rules() {
    let wamv = OwnModel::ThreeDof(ThreeDofParams::default(), Default::default());
    let (mut vessels, mut compliant) = (0, 0);
    for (n, model) in [(2, wamv), (4, wamv), (3, OwnModel::Perfect), (6, OwnModel::Perfect)] {
        let out = scene(n, model, 300.0, if model == OwnModel::Perfect { 2.0 } else { 1.9 });
        assert_eq!(out.len(), n);
        compliant += safe(&out);
        vessels += n;
    }
    // measured: all 15 (and on circles of 8, 14 of the 16 vessels)
    assert!(compliant * 10 >= vessels * 9, "{compliant} of {vessels} compliant");
}
