//! The JSON of a planned or flown scenario, as `dgpmp2 plan --json` and `dgpmp2 sim --json` print it
//! (the Python package returns the same objects as dicts).

use planning::scenario::Scenario;
use serde_json::{Value, json};

use super::{Judged, PlannedScenario};
use crate::mission::MissionResult;

/// Each item's report line (`Display`), as JSON and text print them.
pub fn lines<T: ToString>(items: &[T]) -> Vec<String> {
    items.iter().map(ToString::to_string).collect()
}

/// One fairway's verdict (rules 9 and 10) as JSON.
pub fn fairway_json(f: &colregs::fairway::FairwayVerdict) -> Value {
    json!({
        "name": f.name,
        "kind": f.kind,
        "rule": f.rule,
        "inside_s": f.inside_s,
        "wrong_s": f.wrong_s,
        "compliant": f.compliant,
    })
}

/// The JSON object of `dgpmp2 plan --json`: the plan's metrics, its feasibility, the checker's
/// verdict per target and per fairway, and the time per phase.
pub fn plan_json(scenario: &Scenario, planned: &PlannedScenario) -> Value {
    let PlannedScenario { plan, report, fairways, chosen, planner_name } = planned;
    let t = &plan.timings;
    json!({
        "scenario": scenario.name,
        "path_length_m": plan.path_length_m,
        "min_clearance_m": plan.min_clearance_m,
        "safety_distance_m": scenario.settings.safety_distance_m,
        "iterations": plan.iterations,
        "final_error": plan.final_error,
        "converged": plan.converged,
        "feasible": plan.feasible(),
        "infeasibilities": lines(&plan.infeasibilities),
        "support_states": plan.support.len(),
        "planner": planner_name,
        "colregs_compliant": report.compliant && fairways.iter().all(|f| f.compliant),
        "colregs_score": report.score,
        "seed": chosen.as_ref().map(|c| c.0.seed),
        "seeds": chosen.as_ref().map(|c| c.1),
        "psi_deg": chosen.as_ref().map(|c| c.0.psi_deg),
        "targets": plan.targets.iter().zip(&report.verdicts).map(|(r, v)| json!({
            "min_separation_m": r.min_separation_m,
            "time_of_min_s": r.time_of_min_s,
            "safe_radius_m": r.safe_radius_m,
            "on_land": r.on_land,
            "encounter": v.encounter.name(),
            "pass_side": v.pass_side.name(),
            "crossed_ahead": v.crossed_ahead,
            "cpa_m": v.cpa_m,
            "tcpa_s": v.tcpa_s,
            "course_change_deg": v.course_change_deg,
            "compliant": v.compliant,
            "score": v.score,
            "failures": lines(&v.failures),
        })).collect::<Vec<_>>(),
        "fairways": fairways.iter().map(fairway_json).collect::<Vec<_>>(),
        "timings_ms": {
            "sdf": t.sdf_ms,
            "dynamic_model": t.dynamic_model_ms,
            "graph": t.graph_ms,
            "optimize": t.optimize_ms,
            "total": t.total_ms + t.sdf_ms,
        },
    })
}

/// One target's verdict by the COLREG checker as JSON (as `sim --json` lists them).
pub fn verdict_json(v: &colregs::checker::Verdict) -> Value {
    json!({
        "encounter": v.encounter.name(),
        "onset_s": v.onset_s,
        "onset_range_m": v.onset_range_m,
        "safe_radius_m": v.safe_radius_m,
        "cpa_m": v.cpa_m,
        "tcpa_s": v.tcpa_s,
        "pass_side": v.pass_side.name(),
        "crossed_ahead": v.crossed_ahead,
        "course_change_deg": v.course_change_deg,
        "speed_change_frac": v.speed_change_frac,
        "action_range_m": v.action_range_m,
        "compliant": v.compliant,
        "failures": lines(&v.failures),
    })
}

/// The JSON object of `dgpmp2 sim --json`: arrival, separations (time-aligned and hull to hull),
/// the checker's verdicts, the fairways, the replans' latency and, for a replay, its AIS counts
/// (`names`: the own-ship model's and the planner's names; `bad_time`: a replay's lines left out
/// for a bad time).
pub fn mission_json(
    scenario: &Scenario,
    r: &MissionResult,
    judged: Option<&Judged>,
    names: (&str, &str),
    bad_time: Option<usize>,
) -> Value {
    let (p50, p99, max) = r.latency_summary();
    let colregs_json = judged.map(|j| {
        let rep = &j.report;
        let mut verdicts: Vec<Value> = rep.verdicts.iter().map(verdict_json).collect();
        // a replay's verdicts name the vessel: MMSI, name and size as heard
        for (v, vessel) in verdicts.iter_mut().zip(j.replayed.iter().flatten()) {
            let size = vessel.size(crate::ais::UNKNOWN_SIZE);
            v["mmsi"] = vessel.mmsi.into();
            v["name"] = vessel.name.clone().into();
            v["length_m"] = size.length().into();
            v["dimensions_m"] = vessel.dimensions.map(|d| d.to_vec()).into();
        }
        let mut c = json!({ "compliant": rep.compliant, "score": rep.score, "verdicts": verdicts });
        if let Some(vessels) = &j.replayed {
            c["vessels_heard"] = j.heard.into();
            c["came_into_risk"] = vessels.len().into();
        }
        c
    });
    let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let fairways = colregs::fairway::judge_fairways(&crate::bench::dense(&track), &scenario.fairways);
    json!({
        "scenario": scenario.name,
        "colregs": colregs_json,
        "fairways": fairways.iter().map(fairway_json).collect::<Vec<_>>(),
        "model": names.0,
        "planner": names.1,
        "reached_goal": r.reached_goal,
        "goal_tolerance_m": r.goal_tolerance_m,
        "collided": r.collided,
        "min_hull_separation_m": r.min_hull_separation_m,
        "min_separation_m": r.min_separation_m,
        "min_separation_over_r": r.min_separation_over_r,
        "path_length_m": r.path_length_m,
        "mission_time_s": r.mission_time_s,
        "min_clearance_m": r.min_clearance_m,
        "replans": r.replan_latency_ms.len(),
        "max_plan_horizon_s": r.max_plan_horizon_s,
        "failed_replans": r.failed_replans,
        "replan_latency_ms": { "p50": p50, "p99": p99, "max": max },
        "ais": r.ais.map(|s| json!({
            "lines": s.lines, "decoded": s.decoded, "malformed": s.malformed,
            "bad_checksum": s.bad_checksum, "unknown_type": s.unknown_type,
            "dropped_fragments": s.dropped_fragments, "bad_position": s.bad_position,
            "bad_time": bad_time,
        })),
    })
}
