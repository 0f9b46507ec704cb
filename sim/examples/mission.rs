//! Flies a scenario file in closed loop with a hull model and D-GPMP2-COLREGs, and prints what the
//! mission measured from the track it flew (`dgpmp2 sim` without the command line).
//!
//! `cargo run --release -p dgpmp2-sim --example mission [SCENARIO.toml] [wamv|telemetron|kinematic]`
//! (default: `scenarios/encounters_wamv/imazu_02.toml` on the WAM-V).

use planning::scenario::Scenario;
use sim::mission::{ColregReplanner, Mission, MissionSettings, OwnModel};
use sim::target::{Scripted, TargetModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let default = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/encounters_wamv/imazu_02.toml");
    let path = args.next().unwrap_or_else(|| default.to_string());
    let model = match args.next().as_deref() {
        None | Some("wamv") => OwnModel::ThreeDof(Default::default(), Default::default()),
        Some("telemetron") => OwnModel::Telemetron(Default::default()),
        Some("kinematic") => OwnModel::Kinematic,
        Some(other) => return Err(format!("unknown hull {other:?}: wamv, telemetron or kinematic").into()),
    };
    let s = Scenario::load(&path)?;
    let route = (s.problem.goal - s.problem.start).fixed_rows::<2>(0).norm();
    let mut targets: Vec<Box<dyn TargetModel>> =
        s.problem.targets.iter().map(|t| Box::new(Scripted::new(*t, vec![])) as Box<dyn TargetModel>).collect();
    let settings = MissionSettings {
        replan_hz: 2.0,
        cruise_mps: route / s.settings.total_time_s,
        max_time_s: 3.0 * s.settings.total_time_s + 30.0,
        model,
        ..Default::default()
    };
    let replanner = Box::new(ColregReplanner::new(Default::default())?);
    // the loop of observe, replan, measure and advance (the crate README spells it out)
    let r = Mission::new(&s.problem, &s.settings, &mut targets, &settings, replanner)?.fly();
    let (p50, p99, _) = r.latency_summary();
    println!("{}: reached the goal {}, collided {}", s.name, r.reached_goal, r.collided);
    println!(
        "{:.0} m in {:.0} s; closest {:.1} m ({:.2} R, hull gap {:.1} m); replans p50 {p50:.2} ms, p99 {p99:.2} ms",
        r.path_length_m, r.mission_time_s, r.min_separation_m, r.min_separation_over_r, r.min_hull_separation_m
    );
    // the track judged by the COLREG checker against the targets' motion
    let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let report = colregs::checker::check(
        &sim::bench::dense(&track),
        &s.problem.targets,
        &s.settings.dynamic,
        &Default::default(),
    );
    for (k, v) in report.verdicts.iter().enumerate() {
        println!(
            "target {k}: {}, CPA {:.1} m, compliant {} {:?}",
            v.encounter.name(),
            v.cpa_m,
            v.compliant,
            v.failures
        );
    }
    if !r.reached_goal || r.collided {
        return Err("the mission failed".into());
    }
    Ok(())
}
