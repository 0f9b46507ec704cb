//! `dgpmp2 bench`: run a folder of scenarios or a seeded random suite with every planner, open or
//! closed loop, and tabulate what was measured from the trajectories.

use std::path::PathBuf;

use clap::ValueEnum;

use super::{ModelKind, Output, progress};

/// The options of `dgpmp2 bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Folder of scenario files (*.toml); not with --random.
    pub suite: Option<PathBuf>,
    /// Make and run a seeded random suite of this many encounters instead (1 to 100000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub random: Option<u64>,
    /// Seed of the random suite (the same seed gives the same suite).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The kind of random suite.
    #[arg(long, value_enum, default_value_t = RandomKind::UnderWay)]
    pub kind: RandomKind,
    /// Plan D-GPMP2 from the paper's single initial guess, without the homotopy starts.
    #[arg(long)]
    pub single_start: bool,
    /// Print a JSON array, one object per scenario and mode.
    #[arg(long)]
    pub json: bool,
    /// Fly every scenario of the folder (or, with --random, encounters under way at the hull's
    /// cruise speed) in closed loop (replanning while the ships move) with D-GPMP2 (frozen and
    /// predicted), D-GPMP2-COLREGs and DWA instead.
    #[arg(long)]
    pub closed_loop: bool,
    /// Closed loop: the own ship's model.
    #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
    pub model: ModelKind,
    /// Closed loop: replans per second.
    #[arg(long, default_value_t = 2.0)]
    pub replan_hz: f64,
    /// Closed loop: the longest look-ahead, seconds (default: the whole remaining route).
    #[arg(long)]
    pub horizon_s: Option<f64>,
    /// Closed loop: time per plan interval, seconds (default: the scenario's intervals).
    #[arg(long)]
    pub interval_s: Option<f64>,
    /// Closed loop: give up after this many seconds (default: three times the scenario's
    /// duration plus 30 s).
    #[arg(long)]
    pub max_time: Option<f64>,
    /// Closed loop: fly only these planners (comma-separated: dgpmp2_frozen, dgpmp2,
    /// dgpmp2_colregs, dwa; default all).
    #[arg(long, value_delimiter = ',')]
    pub planners: Vec<String>,
    /// With --random: run only the cases with these numbers (the number in a case's name, as
    /// `under-way-1000013`, to fly a failure again), instead of the first N.
    #[arg(long, value_delimiter = ',')]
    pub case: Vec<u64>,
    /// With --random: write the cases as scenario files (NAME.toml) into this folder instead of
    /// running them (to fly one with `dgpmp2 sim --plot`); the cruise speed is --model's.
    #[arg(long)]
    pub write_scenarios: Option<PathBuf>,
}

/// Which seeded random suite `bench --random` makes (`planning::suite`).
#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum RandomKind {
    /// Under way at cruise speed at start and goal, 150 s, targets on true collision courses
    /// from every bearing (the open loop cruises at 3 m/s, the closed loop at the hull's cruise).
    UnderWay,
    /// The same over 400 s at 10 m/s (at most the hull's cruise), targets kilometres away.
    Long,
    /// A long situation planned in one shot: 900 s at 8 m/s (at most the hull's cruise), one to
    /// three targets on exact collision courses, each of a chosen encounter (head-on, crossing from
    /// either side, overtaking, being overtaken: all five in turn), in 40 intervals.
    Situation,
    /// The easier suite of earlier tables: from rest to rest at 2–4 m/s, targets within 8 m of
    /// a collision course (open loop only).
    Rest,
    /// Land across the straight line, no targets: islands, a peninsula, a fjord with a bend and a
    /// mix in turn on 2.4 × 2.4 km (5 m cells, 20 m safety distance), 1.4–2 km from start to goal
    /// at 3 m/s (the hull's cruise in closed loop), measured against the shortest safe route.
    Archipelago,
}

/// Runs `dgpmp2 bench`: writes a random suite's scenarios, or flies the cases in closed loop, or
/// plans them open loop.
pub fn run(a: &BenchArgs) -> Result<Output, String> {
    if let Some(dir) = &a.write_scenarios {
        return match a.random {
            Some(n) => write_scenarios(dir, n as usize, a.seed, &a.case, a.kind, a.model),
            None => Err("--write-scenarios writes a random suite: give --random N".to_string()),
        };
    }
    if !a.closed_loop {
        let random = a.random.map(|n| (n as usize, a.seed, a.kind));
        return run_open_loop(a.suite.as_ref(), random, a.single_start, a.json);
    }
    let horizon = super::Horizon { horizon_s: a.horizon_s, interval_s: a.interval_s, max_time_s: a.max_time };
    let cases = match (&a.suite, a.random) {
        (Some(dir), None) => Cases::Folder(dir),
        (None, Some(_)) if !a.case.is_empty() => Cases::Numbered { numbers: &a.case, kind: a.kind },
        (None, Some(n)) => Cases::Random { n: n as usize, seed: a.seed, kind: a.kind },
        _ => return Err("give a scenario folder or --random N, not both".to_string()),
    };
    run_closed_loop(cases, a.model, a.replan_hz, horizon, a.single_start, &a.planners, a.json)
}

/// Random case `k` of a suite: its name, problem and settings, the own ship cruising at
/// `cruise_mps` (the under-way kinds; the long kind at most 10 m/s).
pub fn random_case(
    kind: RandomKind,
    seed: u64,
    k: usize,
    cruise_mps: f64,
) -> Result<(String, planning::planner::Problem, planning::planner::PlannerSettings), String> {
    numbered_case(kind, case_number(seed, k as u64), cruise_mps)
}

/// The number (and name suffix) of case `k` of the suite with this seed.
fn case_number(seed: u64, k: u64) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(k)
}

/// The random case of a kind with this number (the one in its name: `under-way-1000013`).
pub fn numbered_case(
    kind: RandomKind,
    case: u64,
    cruise_mps: f64,
) -> Result<(String, planning::planner::Problem, planning::planner::PlannerSettings), String> {
    let base = planning::planner::PlannerSettings::default();
    match kind {
        RandomKind::UnderWay => planning::suite::under_way_encounter(case, cruise_mps, &base),
        RandomKind::Long => planning::suite::long_route_encounter(case, cruise_mps.min(10.0), &base),
        RandomKind::Situation => planning::suite::situation_encounter(case, cruise_mps.min(SITUATION_MPS), &base)
            .map(|(name, p, s, _)| (name, p, s)),
        RandomKind::Rest => Ok(planning::suite::random_encounter(case, &base)),
        RandomKind::Archipelago => {
            planning::suite::archipelago_case(case, cruise_mps, &base).map(|(name, p, s, _)| (name, p, s))
        }
    }
    .map_err(|e| e.to_string())
}

/// The long situations' cruise speed, m/s (at most the hull's).
const SITUATION_MPS: f64 = 8.0;

/// The perfect tracker's (and the open loop's) cruise speed on a kind of random suite: 3 m/s, 10 m/s
/// on long routes, 8 m/s in long situations.
fn perfect_cruise(kind: RandomKind) -> f64 {
    match kind {
        RandomKind::Long => 10.0,
        RandomKind::Situation => SITUATION_MPS,
        RandomKind::UnderWay | RandomKind::Rest | RandomKind::Archipelago => 3.0,
    }
}

/// The cruise speed of the random suites for a model: the hull's, or the perfect tracker's
/// ([`perfect_cruise`]).
fn suite_cruise(model: ModelKind, kind: RandomKind) -> f64 {
    let start = sim::own_ship::ShipState::new(Default::default(), Default::default());
    let perfect = perfect_cruise(kind);
    model.own_model().hull(start).map_or(perfect, |h| sim::own_ship::CRUISE_FRACTION * h.limits().max_speed_mps)
}

/// The numbers of a random suite's cases: `numbers` if given, else the first `n` of `seed`.
fn suite_numbers(n: usize, seed: u64, numbers: &[u64]) -> Vec<u64> {
    if numbers.is_empty() { (0..n as u64).map(|k| case_number(seed, k)).collect() } else { numbers.to_vec() }
}

/// `dgpmp2 bench --random N --write-scenarios DIR`: writes each case of the suite (or the numbered
/// ones) as `DIR/NAME.toml`, at `model`'s cruise speed.
pub fn write_scenarios(
    dir: &std::path::Path,
    n: usize,
    seed: u64,
    numbers: &[u64],
    kind: RandomKind,
    model: ModelKind,
) -> Result<Output, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let cruise = suite_cruise(model, kind);
    let mut out = String::new();
    for number in suite_numbers(n, seed, numbers) {
        let (name, problem, settings) = numbered_case(kind, number, cruise)?;
        let shapes = match kind {
            RandomKind::Archipelago => {
                planning::suite::archipelago_case(number, cruise, &Default::default())
                    .map_err(|e| e.to_string())?
                    .3
                    .shapes
            }
            _ => vec![],
        };
        let text = planning::suite::scenario_toml(&name, &problem, &settings, &shapes).map_err(|e| e.to_string())?;
        let path = dir.join(format!("{name}.toml"));
        super::write_file(&path, &text)?;
        say!(out, "{}", path.display());
    }
    Ok(Output::answer(out))
}

/// Runs `dgpmp2 bench` open loop: a folder of scenarios or a seeded random suite (`random`: how
/// many, the seed, the kind); `single_start`: D-GPMP2 without the homotopy starts (the paper's).
pub fn run_open_loop(
    suite: Option<&PathBuf>,
    random: Option<(usize, u64, RandomKind)>,
    single_start: bool,
    json: bool,
) -> Result<Output, String> {
    use colregs::suite::{Row, run_all};
    let mut out = String::new();
    let col = colregs::planner::ColregSettings::default();
    let mut rows: Vec<Row> = Vec::new();
    // the shortest safe route of each case whose straight line comes too close to land
    let mut shortest: std::collections::HashMap<String, f64> = Default::default();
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
    if json {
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
                    "failures": row.report.verdicts.iter().flat_map(|v| super::lines(&v.failures)).collect::<Vec<_>>(),
                })
            })
            .collect();
        say!(out, "{}", serde_json::Value::Array(v));
        return Ok(Output::answer(out));
    }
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
    for row in &rows {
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
    let quantile = |mut v: Vec<f64>, q: f64| {
        v.sort_by(f64::total_cmp);
        if v.is_empty() { f64::NAN } else { v[((v.len() as f64 * q).ceil() as usize).clamp(1, v.len()) - 1] }
    };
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
    Ok(Output::answer(out))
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

/// Runs `dgpmp2 bench --closed-loop` on a folder of scenarios or a random suite.
pub fn run_closed_loop(
    cases: Cases<'_>,
    model: ModelKind,
    replan_hz: f64,
    horizon: super::Horizon,
    single_start: bool,
    planners: &[String],
    json: bool,
) -> Result<Output, String> {
    let own = model.own_model();
    let only: Vec<&str> =
        if planners.is_empty() { sim::bench::PLANNERS.to_vec() } else { planners.iter().map(|p| p.as_str()).collect() };
    let mut out = String::new();
    let mut rows = Vec::new();
    let mut fly = |name: &str,
                   problem: &planning::planner::Problem,
                   settings: &mut planning::planner::PlannerSettings,
                   horizon: super::Horizon,
                   waypoints: Vec<nalgebra::Vector2<f64>>| {
        horizon.apply(settings)?;
        settings.multi_start &= !single_start;
        let flight = sim::bench::Flight {
            model: own,
            replan_hz,
            horizon_s: horizon.horizon_s,
            max_time_s: horizon.max_time_s,
            waypoints,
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
                let h = super::Horizon {
                    horizon_s: horizon.horizon_s.or(s.mission.horizon_s),
                    interval_s: horizon.interval_s.or(s.mission.interval_s),
                    max_time_s: horizon.max_time_s,
                };
                fly(&s.name, &s.problem, &mut s.settings, h, s.waypoints.clone())?;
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
                fly(&name, &problem, &mut settings, horizon, vec![])?;
                bar.inc(1);
            }
            bar
        }
    };
    bar.finish_and_clear();
    if json {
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
                    "failures": super::lines(&r.failures), "escape_over_r": r.escape_over_r,
                })
            })
            .collect();
        say!(out, "{}", serde_json::Value::Array(v));
        return Ok(Output::answer(out));
    }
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
    // a clearance beyond a kilometre is open water
    let land = |m: f64| if m < 1000.0 { format!("{m:.1}") } else { "-".to_string() };
    for r in &rows {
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
    say!(out);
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
    Ok(Output::answer(out))
}
