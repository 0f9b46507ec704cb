//! `dgpmp2 bench` open loop: every case planned once by D-GPMP2 (frozen and predicted) and
//! D-GPMP2-COLREGs, judged by the checker, tabulated and summarised per planner mode.

use std::collections::HashMap;
use std::path::PathBuf;

use colregs::suite::{Row, run_all};

use super::{RandomKind, perfect_cruise, random_case};
use crate::commands::{Output, progress};

/// Runs `dgpmp2 bench` open loop: a folder of scenarios or a seeded random suite (`random`: how
/// many, the seed, the kind); `single_start`: D-GPMP2 without the homotopy starts (the paper's).
pub fn run_open_loop(
    suite: Option<&PathBuf>,
    random: Option<(usize, u64, RandomKind)>,
    single_start: bool,
    json: bool,
) -> Result<Output, String> {
    let mut out = String::new();
    let (rows, shortest) = plan_all(suite, random, single_start)?;
    if json {
        say!(out, "{}", json_of(&rows, &shortest));
        return Ok(Output::answer(out));
    }
    table(&mut out, &rows);
    summary(&mut out, &rows, &shortest);
    Ok(Output::answer(out))
}

/// Every case's rows, and the shortest safe route of each case whose straight line comes too
/// close to land.
fn plan_all(
    suite: Option<&PathBuf>,
    random: Option<(usize, u64, RandomKind)>,
    single_start: bool,
) -> Result<(Vec<Row>, HashMap<String, f64>), String> {
    let col = colregs::planner::ColregSettings::default();
    let mut rows: Vec<Row> = Vec::new();
    // the shortest safe route of each case whose straight line comes too close to land
    let mut shortest: HashMap<String, f64> = Default::default();
    let mut note_land =
        |name: &str, problem: &planning::planner::Problem, settings: &planning::planner::PlannerSettings| {
            if let Some(m) = shortest_route_through_land(problem, settings) {
                shortest.insert(name.to_string(), m);
            }
        };
    match (suite, random) {
        (Some(_), Some(_)) | (None, None) => return Err("give a scenario folder or --random N, not both".into()),
        (Some(dir), None) => {
            let files = planning::scenario::scenario_files(dir).map_err(|e| e.to_string())?;
            if files.is_empty() {
                return Err(format!("{}: no scenario files (*.toml)", dir.display()));
            }
            let bar = progress(files.len(), "scenarios");
            for f in &files {
                bar.set_message(f.display().to_string());
                let mut s = planning::scenario::Scenario::load(f).map_err(|e| e.to_string())?;
                s.settings.multi_start &= !single_start;
                s.settings = s.settings.resolving_encounters(&s.problem);
                note_land(&s.name, &s.problem, &s.settings);
                let r = run_all(&s.name, &s.problem, &s.settings, s.grid.cell(), &col);
                rows.extend(r.map_err(|e| format!("{}: {e}", f.display()))?);
                bar.inc(1);
            }
            bar.finish_and_clear();
        }
        (None, Some((n, seed, kind))) => {
            let bar = progress(n, "random encounters");
            for k in 0..n {
                let (name, problem, mut settings) = random_case(kind, seed, k, perfect_cruise(kind))?;
                settings.multi_start = !single_start;
                settings = settings.resolving_encounters(&problem);
                note_land(&name, &problem, &settings);
                let cell = problem.sdf.cell();
                rows.extend(run_all(&name, &problem, &settings, cell, &col).map_err(|e| format!("{name}: {e}"))?);
                bar.inc(1);
            }
            bar.finish_and_clear();
        }
    }
    Ok((rows, shortest))
}

/// The JSON array of `bench --json`: one object per case and mode.
fn json_of(rows: &[Row], shortest: &HashMap<String, f64>) -> serde_json::Value {
    let v: Vec<_> = rows
            .iter()
            .map(|row| {
                let r = &row.case;
                serde_json::json!({
                    "scenario": r.scenario, "mode": r.mode, "success": r.success,
                    "path_length_m": r.path_length_m, "min_clearance_m": r.min_clearance_m,
                    "min_separation_over_r": r.min_separation_over_r, "plan_ms": r.plan_ms,
                    "compliant": row.report.compliant, "colregs_score": row.report.score,
                    "encounters": row.report.verdicts.iter().map(|v| v.encounter.name()).collect::<Vec<_>>(),
                    "pass_sides": row.report.verdicts.iter().map(|v| v.pass_side.name()).collect::<Vec<_>>(),
                    "crossed_ahead": row.report.verdicts.iter().map(|v| v.crossed_ahead).collect::<Vec<_>>(),
                    "min_cpa_over_r": row.min_cpa_over_r(),
                    "shortest_route_m": shortest.get(&r.scenario),
                    "failures": row.report.verdicts.iter().flat_map(|v| crate::commands::lines(&v.failures)).collect::<Vec<_>>(),
                })
            })
            .collect();
    serde_json::Value::Array(v)
}

/// One line per case and mode.
fn table(out: &mut String, rows: &[Row]) {
    say!(
        out,
        "{:<28} {:<18} {:>9} {:>10} {:>8} {:>8} {:>10} {:>6} {:>9}",
        "scenario",
        "mode",
        "path m",
        "clear m",
        "sep/R",
        "success",
        "compliant",
        "score",
        "plan ms"
    );
    for row in rows {
        let r = &row.case;
        let sep = r.min_separation_over_r.map_or("-".to_string(), |v| format!("{v:.2}"));
        say!(
            out,
            "{:<28} {:<18} {:>9.1} {:>10.1} {:>8} {:>8} {:>10} {:>6.2} {:>9.2}",
            r.scenario,
            r.mode,
            r.path_length_m,
            r.min_clearance_m,
            sep,
            r.success,
            row.report.compliant,
            row.report.score,
            r.plan_ms
        );
    }
}

/// The value at quantile `q` of `v` (nearest rank; NaN for none).
fn quantile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[((v.len() as f64 * q).ceil() as usize).clamp(1, v.len()) - 1] }
}

/// Per planner mode: success, compliance, medians and plan times; compliance by encounter; and
/// where land crosses the straight line, the path against the shortest safe route.
fn summary(out: &mut String, rows: &[Row], shortest: &HashMap<String, f64>) {
    say!(out);
    for mode in ["frozen", "constant_velocity", "colregs"] {
        let m: Vec<&Row> = rows.iter().filter(|r| r.case.mode == mode).collect();
        let ok = m.iter().filter(|r| r.case.success).count();
        let comp = m.iter().filter(|r| r.report.compliant).count();
        let pct = |k: usize| 100.0 * k as f64 / m.len().max(1) as f64;
        say!(
            out,
            "{mode:<18} success {ok}/{} ({:.0} %), compliant {comp} ({:.0} %), median sep/R {:.2}, median path {:.1} m, plan p50 {:.2} ms, p99 {:.2} ms",
            m.len(),
            pct(ok),
            pct(comp),
            quantile(m.iter().filter_map(|r| r.case.min_separation_over_r).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.path_length_m).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.plan_ms).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.plan_ms).collect(), 0.99),
        );
        let met = by_encounter(&m);
        if !met.is_empty() {
            say!(out, "{:<18} compliant by encounter: {met}", "");
        }
        let ratios: Vec<f64> =
            m.iter().filter_map(|r| shortest.get(&r.case.scenario).map(|s| r.case.path_length_m / s)).collect();
        if !ratios.is_empty() {
            say!(
                out,
                "{:<18} land across the straight line in {}: success {}, path / shortest safe route median {:.3}, max {:.3}, within 1.10 in {}",
                "",
                ratios.len(),
                m.iter().filter(|r| r.case.success && shortest.contains_key(&r.case.scenario)).count(),
                quantile(ratios.clone(), 0.5),
                ratios.iter().copied().fold(f64::NAN, f64::max),
                ratios.iter().filter(|&&x| x <= 1.10).count(),
            );
        }
    }
}

/// The shortest safe route's length (`planning::suite::shortest_safe_route_m`) where the straight
/// line from start to goal comes closer to land than the safety distance.
fn shortest_route_through_land(
    problem: &planning::planner::Problem,
    settings: &planning::planner::PlannerSettings,
) -> Option<f64> {
    use planning::planner::position;
    let line = planning::route::segment_clearance(&problem.sdf, position(&problem.start), position(&problem.goal));
    if line - problem.body.reach_m() >= settings.safety_distance_m {
        return None;
    }
    planning::suite::shortest_safe_route_m(problem, settings.safety_distance_m)
}

/// Per encounter type (the checker's, risk only), how many of the targets met so were passed
/// compliant: `head_on 38/40, crossing_give_way 40/40, …`.
fn by_encounter(rows: &[&colregs::suite::Row]) -> String {
    let mut by: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    for v in rows.iter().flat_map(|r| &r.report.verdicts) {
        if v.encounter != colregs::encounter::Encounter::NoRisk {
            let e = by.entry(v.encounter.name()).or_default();
            e.0 += usize::from(v.compliant);
            e.1 += 1;
        }
    }
    by.iter().map(|(name, (ok, n))| format!("{name} {ok}/{n}")).collect::<Vec<_>>().join(", ")
}
