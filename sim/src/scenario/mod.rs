//! A scenario file planned once or flown in closed loop, as `dgpmp2 plan` and `dgpmp2 sim` do it,
//! for every front end (the command line and the Python package share these).
//!
//! ```
//! # fn main() -> Result<(), sim::Error> {
//! let text = r#"
//!     name = "open water"
//!     [map]
//!     width_m = 300.0
//!     height_m = 100.0
//!     cell_m = 1.0
//!     [start]
//!     x_m = 20.0
//!     y_m = 50.0
//!     [goal]
//!     x_m = 280.0
//!     y_m = 50.0
//!     [planner]
//!     total_time_s = 60.0
//!     intervals = 10
//! "#;
//! let scenario = planning::scenario::Scenario::from_toml(text, std::path::Path::new("."), "doc")?;
//! let planned = sim::scenario::plan_scenario(&scenario, None)?;
//! assert!(planned.plan.feasible());
//! let (run, judged) = sim::scenario::fly_scenario(&scenario, &sim::scenario::MissionOptions::default(), None)?;
//! assert!(run.reached_goal && judged.is_none()); // no targets, nothing to judge
//! # Ok(()) }
//! ```

pub mod json;

use colregs::checker::{CheckerParams, Motion, Report, check_motions};
use colregs::planner::{Candidate, ColregPlanner, ColregSettings};
use planning::planner::{Plan, Planner, PlannerSettings};
use planning::scenario::Scenario;

use crate::Error;
use crate::ais::LocalFrame;
use crate::ais::recorded::{RecordedVessel, recorded_vessels};
use crate::mission::{MissionResult, MissionSettings, OwnModel, PlannerKind};

/// A one-shot plan of a scenario, the checker's report on it and, for D-GPMP2-COLREGs, the seed
/// chosen of how many.
#[derive(Debug, Clone)]
pub struct PlannedScenario {
    /// The plan (dense trajectory, support states, metrics, infeasibilities).
    pub plan: Plan,
    /// The COLREG checker's verdict per target on the plan.
    pub report: Report,
    /// Rules 9 and 10 on the scenario's fairways, judged on the plan.
    pub fairways: Vec<colregs::fairway::FairwayVerdict>,
    /// D-GPMP2-COLREGs: the candidate chosen, and how many were planned.
    pub chosen: Option<(Candidate, usize)>,
    /// `"D-GPMP2"` or `"D-GPMP2-COLREGs"`.
    pub planner_name: &'static str,
}

/// Plans the scenario with D-GPMP2 (along its waypoints where it has them) or, given settings,
/// D-GPMP2-COLREGs, and judges the plan.
pub fn plan_scenario(scenario: &Scenario, colregs: Option<&ColregSettings>) -> Result<PlannedScenario, Error> {
    let checker = colregs.map(|c| c.checker).unwrap_or_default();
    let (plan, report, chosen) = match colregs {
        None => {
            let mut planner = Planner::new(scenario.settings.clone())?;
            let p = &scenario.problem;
            let plan = if scenario.waypoints.is_empty() {
                planner.plan(p, None)?
            } else {
                let points = std::iter::once(p.start.xy())
                    .chain(scenario.waypoints.iter().copied())
                    .chain(std::iter::once(p.goal.xy()))
                    .collect();
                planner.plan_along(p, &planning::route::Route::new(points))?.plan
            };
            let report = colregs::checker::check(&plan.dense, &p.targets, &scenario.settings.dynamic, &checker);
            (plan, report, None)
        }
        Some(c) => {
            let planner = ColregPlanner::new(scenario.settings.clone(), c.clone())?.with_fairways(&scenario.fairways);
            let t = std::time::Instant::now();
            let res = planner.plan(&scenario.problem)?;
            let mut plan = res.plan;
            plan.timings.total_ms = t.elapsed().as_secs_f64() * 1e3;
            (plan, res.report, Some((res.candidates[res.chosen].clone(), res.candidates.len())))
        }
    };
    let planner_name = if colregs.is_some() { "D-GPMP2-COLREGs" } else { "D-GPMP2" };
    let fairways = colregs::fairway::judge_fairways(&plan.dense, &scenario.fairways);
    Ok(PlannedScenario { plan, report, fairways, chosen, planner_name })
}

/// Sets the planner's intervals from `interval_s` seconds each (over `horizon_s`, or the scenario's
/// whole duration without one); `names` are the two options as the caller's user wrote them.
pub fn apply_interval(
    settings: &mut PlannerSettings,
    horizon_s: Option<f64>,
    interval_s: Option<f64>,
    names: (&str, &str),
) -> Result<(), Error> {
    let Some(dt) = interval_s else { return Ok(()) };
    planning::ranges::check(names.1, dt, (0.01, 1e4), "s")?;
    if let Some(h) = horizon_s.filter(|h| *h < dt) {
        return Err(Error::invalid(names.0, format!("{h} is shorter than one interval ({} {dt})", names.1)));
    }
    let h = horizon_s.unwrap_or(settings.total_time_s).min(settings.total_time_s);
    let (lo, hi) = planning::ranges::INTERVALS;
    settings.intervals = ((h / dt).ceil() as usize).clamp(lo, hi);
    Ok(())
}

/// How a scenario is flown: what `dgpmp2 sim` takes on its command line, where a scenario's
/// `[mission]` table fills what is not given.
#[derive(Debug, Clone)]
pub struct MissionOptions {
    /// The own ship's model.
    pub model: OwnModel,
    /// Replan with D-GPMP2-COLREGs instead of D-GPMP2.
    pub colregs: bool,
    /// Replans per second.
    pub replan_hz: f64,
    /// Give up after this many seconds.
    pub max_time_s: f64,
    /// The goal is reached within this many metres (default: the scenario's, else two hull lengths).
    pub goal_tolerance_m: Option<f64>,
    /// The longest look-ahead, seconds (default: the scenario's, else the whole remaining route).
    pub horizon_s: Option<f64>,
    /// Feed the targets through simulated AIS broadcasts every this many seconds.
    pub ais_interval_s: Option<f64>,
}

impl Default for MissionOptions {
    fn default() -> Self {
        MissionOptions {
            model: OwnModel::Perfect,
            colregs: false,
            replan_hz: 10.0,
            max_time_s: 300.0,
            goal_tolerance_m: None,
            horizon_s: None,
            ais_interval_s: None,
        }
    }
}

/// The mission's settings: the options', else the scenario's `[mission]` table's (`replay`: a
/// recorded AIS log's timed lines and its local frame, replayed instead of the scenario's targets).
pub fn mission_settings(
    scenario: &Scenario,
    options: &MissionOptions,
    replay: Option<(Vec<(f64, String)>, LocalFrame)>,
) -> MissionSettings {
    let (ms, p) = (scenario.mission, &scenario.problem);
    let route = (p.goal - p.start).fixed_rows::<2>(0).norm();
    MissionSettings {
        replan_hz: options.replan_hz,
        max_time_s: options.max_time_s,
        goal_tolerance_m: options.goal_tolerance_m.or(ms.goal_tolerance_m),
        tracking_margin_m: ms.tracking_margin_m.unwrap_or(MissionSettings::default().tracking_margin_m),
        horizon_s: options.horizon_s.or(ms.horizon_s),
        waypoints: scenario.waypoints.clone(),
        fairways: scenario.fairways.clone(),
        own_dimensions_m: ms.length_m.zip(ms.width_m).unwrap_or(MissionSettings::default().own_dimensions_m),
        cruise_mps: (route / scenario.settings.total_time_s).max(0.1),
        model: options.model,
        planner: if options.colregs { PlannerKind::Colregs(Default::default()) } else { PlannerKind::Dgpmp2 },
        ais_interval_s: options.ais_interval_s,
        ais_replay: replay,
        ..Default::default()
    }
}

/// Flies the scenario in closed loop and judges the track (see [`judge_run`]). The scenario's
/// planner settings are used as they are (apply a mission's interval with [`apply_interval`]
/// first).
pub fn fly_scenario(
    scenario: &Scenario,
    options: &MissionOptions,
    replay: Option<(Vec<(f64, String)>, LocalFrame)>,
) -> Result<(MissionResult, Option<Judged>), Error> {
    let recorded = replay.as_ref().map(|(lines, frame)| recorded_vessels(lines, frame));
    let settings = mission_settings(scenario, options, replay);
    let p = &scenario.problem;
    let mut targets: Vec<Box<dyn crate::target::TargetModel>> = if settings.ais_replay.is_some() {
        vec![]
    } else {
        crate::target::models(&p.targets, &scenario.target_behaviours)
    };
    let r = crate::mission::run(p, &scenario.settings, &mut targets, &settings)?;
    let judged = judge_run(scenario, &r, recorded.as_deref());
    Ok((r, judged))
}

/// The checker's verdicts on a flown track: on a scenario's targets (against the tracks they
/// sailed), or on a replay's traffic (each vessel that came into risk, judged against its reported
/// track, the closest approaches first).
#[derive(Debug, Clone)]
pub struct Judged {
    /// The verdicts.
    pub report: Report,
    /// What a storyboard draws: the motions judged and, for a replay, the other vessels that
    /// passed within [`NEAR_M`], the closest first, [`MAX_DRAWN`] at most.
    pub drawn: Vec<Motion>,
    /// A replay's vessels, one per verdict.
    pub replayed: Option<Vec<RecordedVessel>>,
    /// How many vessels the replay heard with a position.
    pub heard: usize,
}

/// A replay's vessels that pass within this of the own ship are drawn in its storyboard, metres.
pub const NEAR_M: f64 = 1000.0;

/// At most this many of a replay's vessels are drawn.
pub const MAX_DRAWN: usize = 12;

/// [`Judged`] for a run (`recorded`: a replay's vessels); none without targets.
pub fn judge_run(scenario: &Scenario, r: &MissionResult, recorded: Option<&[RecordedVessel]>) -> Option<Judged> {
    let p = &scenario.problem;
    let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let dense = crate::bench::dense(&track);
    let (model, checker) = (&scenario.settings.dynamic, CheckerParams::default());
    let Some(vessels) = recorded else {
        if p.targets.is_empty() {
            return None;
        }
        // judged against what the targets did: a manoeuvring target against its flown track
        let motions = crate::bench::motions(&r.log, &p.targets, &scenario.target_behaviours);
        let report = check_motions(&dense, &motions, model, &checker);
        return Some(Judged { report, drawn: motions, replayed: None, heard: 0 });
    };
    let motions: Vec<Motion> = vessels.iter().map(|v| v.motion(crate::ais::UNKNOWN_SIZE)).collect();
    let all = check_motions(&dense, &motions, model, &checker);
    let mut risk: Vec<usize> =
        (0..vessels.len()).filter(|&k| all.verdicts[k].encounter != colregs::encounter::Encounter::NoRisk).collect();
    risk.sort_by(|&a, &b| all.verdicts[a].cpa_m.total_cmp(&all.verdicts[b].cpa_m));
    let verdicts: Vec<_> = risk.iter().map(|&k| all.verdicts[k].clone()).collect();
    let score =
        if verdicts.is_empty() { 1.0 } else { verdicts.iter().map(|v| v.score).sum::<f64>() / verdicts.len() as f64 };
    let report = Report { compliant: verdicts.iter().all(|v| v.compliant), score, verdicts };
    // the traffic near the route is drawn too, closest first
    let mut near: Vec<usize> = (0..vessels.len()).filter(|&k| all.verdicts[k].cpa_m <= NEAR_M).collect();
    near.sort_by(|&a, &b| all.verdicts[a].cpa_m.total_cmp(&all.verdicts[b].cpa_m));
    let drawn = risk.iter().chain(near.iter().filter(|k| !risk.contains(k))).take(MAX_DRAWN);
    Some(Judged {
        report,
        drawn: drawn.map(|&k| motions[k].clone()).collect(),
        replayed: Some(risk.iter().map(|&k| vessels[k].clone()).collect()),
        heard: vessels.len(),
    })
}
