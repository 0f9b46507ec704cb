//! `dgpmp2 bench --closed-loop`: every case flown by each planner with the own ship's model,
//! measured from the tracks, tabulated and summarised per planner.

use std::path::PathBuf;

use sim::bench::ClosedLoopRow;

use super::{RandomKind, numbered_case, suite_cruise, suite_numbers};
use crate::commands::{ModelKind, Output, progress};

/// Where the closed-loop cases come from: a folder of scenarios, or a seeded random suite of
/// encounters under way at the hull's cruise speed.
pub enum Cases<'a> {
    /// Every scenario file of the folder.
    Folder(&'a PathBuf),
    /// `n` encounters of a kind (`planning::suite`) from `seed`.
    Random {
        /// How many.
        n: usize,
        /// The suite's seed.
        seed: u64,
        /// Which suite.
        kind: RandomKind,
    },
    /// The random cases of a kind with these numbers (as in their names).
    Numbered {
        /// The numbers.
        numbers: &'a [u64],
        /// Which suite.
        kind: RandomKind,
    },
}

/// How the cases are flown: the own ship's model, the replan rate, the horizon, D-GPMP2 without
/// its homotopy starts, and which planners (empty: all).
pub struct Flying<'a> {
    /// The own ship's model.
    pub model: ModelKind,
    /// Replans per second.
    pub replan_hz: f64,
    /// The receding horizon's options.
    pub horizon: crate::commands::Horizon,
    /// D-GPMP2 from the paper's single initial guess.
    pub single_start: bool,
    /// The planners to fly (`sim::bench::PLANNERS` names).
    pub planners: &'a [String],
}

/// Runs `dgpmp2 bench --closed-loop` on a folder of scenarios or a random suite.
pub fn run_closed_loop(cases: Cases<'_>, how: &Flying<'_>, json: bool) -> Result<Output, String> {
    let mut out = String::new();
    let rows = fly_all(cases, how)?;
    if json {
        say!(out, "{}", json_of(&rows));
        return Ok(Output::answer(out));
    }
    table(&mut out, &rows);
    say!(out);
    summary(&mut out, &rows);
    Ok(Output::answer(out))
}

/// A scenario's route, fairways and target behaviours (none for a random case).
type Chart = (Vec<nalgebra::Vector2<f64>>, Vec<planning::fairway::Fairway>, Vec<planning::behaviour::TargetBehaviour>);

/// Flies every case with each planner asked for.
fn fly_all(cases: Cases<'_>, how: &Flying<'_>) -> Result<Vec<ClosedLoopRow>, String> {
    let Flying { model, replan_hz, horizon, single_start, planners } = *how;
    let own = model.own_model();
    let only: Vec<&str> =
        if planners.is_empty() { sim::bench::PLANNERS.to_vec() } else { planners.iter().map(|p| p.as_str()).collect() };
    let mut rows = Vec::new();
    let mut fly = |name: &str,
                   problem: &planning::planner::Problem,
                   settings: &mut planning::planner::PlannerSettings,
                   horizon: crate::commands::Horizon,
                   (waypoints, fairways, behaviours): Chart| {
        horizon.apply(settings)?;
        settings.multi_start &= !single_start;
        let flight = sim::bench::Flight {
            model: own,
            replan_hz,
            horizon_s: horizon.horizon_s,
            max_time_s: horizon.max_time_s,
            waypoints,
            fairways,
            behaviours,
        };
        rows.extend(
            sim::bench::closed_loop_with(name, problem, settings, flight, &only).map_err(|e| format!("{name}: {e}"))?,
        );
        Ok::<(), String>(())
    };
    let bar = match cases {
        Cases::Folder(dir) => {
            let files = planning::scenario::scenario_files(dir).map_err(|e| e.to_string())?;
            if files.is_empty() {
                return Err(format!("{}: no scenario files (*.toml)", dir.display()));
            }
            let bar = progress(files.len(), "scenarios in closed loop");
            for f in &files {
                bar.set_message(f.display().to_string());
                let mut s = planning::scenario::Scenario::load(f).map_err(|e| e.to_string())?;
                // the scenario's [mission] table where the command line is silent
                let h = crate::commands::Horizon {
                    horizon_s: horizon.horizon_s.or(s.mission.horizon_s),
                    interval_s: horizon.interval_s.or(s.mission.interval_s),
                    max_time_s: horizon.max_time_s,
                };
                fly(
                    &s.name,
                    &s.problem,
                    &mut s.settings,
                    h,
                    (s.waypoints.clone(), s.fairways.clone(), s.target_behaviours.clone()),
                )?;
                bar.inc(1);
            }
            bar
        }
        Cases::Random { kind: RandomKind::Rest, .. } | Cases::Numbered { kind: RandomKind::Rest, .. } => {
            return Err("--kind rest starts and ends at rest: open loop only (under-way or long in closed loop)".into());
        }
        Cases::Random { kind, .. } | Cases::Numbered { kind, .. } => {
            let cruise = suite_cruise(model, kind);
            let numbers = match cases {
                Cases::Random { n, seed, .. } => suite_numbers(n, seed, &[]),
                Cases::Numbered { numbers, .. } => numbers.to_vec(),
                Cases::Folder(_) => vec![],
            };
            let bar = progress(numbers.len(), "random encounters in closed loop");
            for &number in &numbers {
                let (name, problem, mut settings) = numbered_case(kind, number, cruise)?;
                fly(&name, &problem, &mut settings, horizon, (vec![], vec![], vec![]))?;
                bar.inc(1);
            }
            bar
        }
    };
    bar.finish_and_clear();
    Ok(rows)
}

/// The JSON array of `bench --closed-loop --json`: one object per case and planner.
fn json_of(rows: &[ClosedLoopRow]) -> serde_json::Value {
    let v: Vec<_> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "scenario": r.scenario, "planner": r.planner, "reached_goal": r.reached_goal,
                "collided": r.collided, "min_separation_over_r": r.min_separation_over_r,
                "min_hull_gap_m": r.min_hull_gap_m,
                "min_clearance_m": r.min_clearance_m.is_finite().then_some(r.min_clearance_m),
                "path_length_m": r.path_length_m, "mission_time_s": r.mission_time_s,
                "latency_ms": { "p50": r.latency_ms.0, "p99": r.latency_ms.1 }, "compliant": r.compliant,
                "failures": crate::commands::lines(&r.failures), "escape_over_r": r.escape_over_r,
            })
        })
        .collect();
    serde_json::Value::Array(v)
}

/// A clearance beyond a kilometre is open water.
fn land(m: f64) -> String {
    if m < 1000.0 { format!("{m:.1}") } else { "-".to_string() }
}

/// One line per case and planner.
fn table(out: &mut String, rows: &[ClosedLoopRow]) {
    say!(
        out,
        "{:<26} {:<15} {:>6} {:>9} {:>7} {:>7} {:>7} {:>8} {:>8} {:>10} {:>9} {:>9}",
        "scenario",
        "planner",
        "goal",
        "collided",
        "sep/R",
        "hull m",
        "land m",
        "path m",
        "time s",
        "compliant",
        "p50 ms",
        "p99 ms"
    );
    for r in rows {
        let sep = r.min_separation_over_r.map_or("-".to_string(), |v| format!("{v:.2}"));
        let gap = r.min_hull_gap_m.map_or("-".to_string(), |v| format!("{v:.1}"));
        say!(
            out,
            "{:<26} {:<15} {:>6} {:>9} {:>7} {:>7} {:>7} {:>8.1} {:>8.1} {:>10} {:>9.2} {:>9.2}",
            r.scenario,
            r.planner,
            r.reached_goal,
            r.collided,
            sep,
            gap,
            land(r.min_clearance_m),
            r.path_length_m,
            r.mission_time_s,
            r.compliant,
            r.latency_ms.0,
            r.latency_ms.1
        );
    }
}

/// Per planner: arrivals, collisions, separation, compliance, hull gap, land, path and latency.
fn summary(out: &mut String, rows: &[ClosedLoopRow]) {
    for planner in sim::bench::PLANNERS {
        let m: Vec<_> = rows.iter().filter(|r| r.planner == planner).collect();
        if m.is_empty() {
            continue;
        }
        let count = |f: &dyn Fn(&&sim::bench::ClosedLoopRow) -> bool| m.iter().filter(|r| f(r)).count();
        let mut paths: Vec<f64> = m.iter().map(|r| r.path_length_m).collect();
        paths.sort_by(f64::total_cmp);
        let mut p99: Vec<f64> = m.iter().map(|r| r.latency_ms.1).collect();
        p99.sort_by(f64::total_cmp);
        let mut pooled: Vec<f64> = m.iter().flat_map(|r| r.replan_ms.iter().copied()).collect();
        pooled.sort_by(f64::total_cmp);
        // nearest rank, as each mission's own p99 (`MissionResult::latency_summary`)
        let rank = ((0.99 * pooled.len() as f64).ceil() as usize).clamp(1, pooled.len().max(1)) - 1;
        let pooled_p99 = pooled.get(rank).copied().unwrap_or(f64::NAN);
        // how many cases the hull could keep at R at all (`sim::baselines::escape`), where it was measured
        let escapes: Vec<f64> = m.iter().filter_map(|r| r.escape_over_r).collect();
        let escapable = match escapes.iter().copied().reduce(f64::min) {
            Some(worst) => format!(
                " (an escape keeps R in {} of {}, the hardest at {worst:.2} R)",
                escapes.iter().filter(|e| **e >= 1.0).count(),
                escapes.len()
            ),
            None => String::new(),
        };
        say!(
            out,
            "{planner:<15} goal {}/{}, no collision {}, separation >= R {}{}, compliant {}, min hull gap {}, off land {} (min clearance {}), median path {:.1} m, worst p99 {:.2} ms, p99 over all replans {:.2} ms",
            count(&|r| r.reached_goal),
            m.len(),
            count(&|r| !r.collided),
            count(&|r| r.min_separation_over_r.is_none_or(|v| v >= 1.0)),
            escapable,
            count(&|r| r.compliant),
            m.iter().filter_map(|r| r.min_hull_gap_m).reduce(f64::min).map_or("-".into(), |g| format!("{g:.1} m")),
            count(&|r| r.min_clearance_m > 0.0),
            land(m.iter().map(|r| r.min_clearance_m).fold(f64::INFINITY, f64::min)),
            paths.get(paths.len() / 2).copied().unwrap_or(f64::NAN),
            p99.last().copied().unwrap_or(f64::NAN),
            pooled_p99,
        );
    }
}
