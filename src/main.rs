//! `dgpmp2`: the command-line program.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use factorgraph::g2o::PoseGraph2;
use factorgraph::{GaussNewton, LevenbergMarquardt, Solution};

#[derive(Parser)]
#[command(name = "dgpmp2", version, about = "Gaussian-process motion planning for unmanned surface vehicles")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every scenario of a folder (or a seeded random suite) with D-GPMP2 in both prediction
    /// modes and with D-GPMP2-COLREGs, and tabulate what was measured from the trajectories.
    Bench {
        /// Folder of scenario files (*.toml); not with --random.
        suite: Option<PathBuf>,
        /// Make and run a seeded random suite of this many encounters instead.
        #[arg(long)]
        random: Option<usize>,
        /// Seed of the random suite (the same seed gives the same suite).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print a JSON array, one object per scenario and mode.
        #[arg(long)]
        json: bool,
        /// Fly every scenario of the folder in closed loop (replanning while the ships move) with
        /// D-GPMP2 (frozen and predicted), D-GPMP2-COLREGs and DWA instead.
        #[arg(long)]
        closed_loop: bool,
        /// Closed loop: the own ship's model.
        #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
        model: ModelKind,
        /// Closed loop: replans per second.
        #[arg(long, default_value_t = 2.0)]
        replan_hz: f64,
    },
    /// Plan a trajectory for a scenario file (TOML) and report it.
    Plan {
        /// The scenario file.
        scenario: PathBuf,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
        /// Write the dense trajectory as CSV (t,x,y,vx,vy).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Draw the map, its signed distance field and the trajectory (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Plan with D-GPMP2-COLREGs (encounter classification, feasible-region initialisation from
        /// several seeds, COLREG factors) instead of D-GPMP2.
        #[arg(long)]
        colregs: bool,
        /// D-GPMP2-COLREGs: seeds planned in parallel.
        #[arg(long, default_value_t = 4)]
        seeds: usize,
        /// D-GPMP2-COLREGs: the first seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Run a closed-loop mission on a scenario: the own ship follows replanned trajectories with a
    /// vessel model while the targets move; report what was measured.
    Sim {
        /// The scenario file (map, start, goal, planner settings, targets at constant velocity).
        scenario: PathBuf,
        /// The own ship's model.
        #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
        model: ModelKind,
        /// Replan with D-GPMP2-COLREGs instead of D-GPMP2.
        #[arg(long)]
        colregs: bool,
        /// Replay a recorded AIS stream (NMEA 0183) instead of the scenario's targets: each line's
        /// time from its tag block `c:` (UNIX seconds; the mission starts at the first), lines without
        /// one a second after the previous. Needs --datum.
        #[arg(long)]
        ais: Option<PathBuf>,
        /// The local frame's datum for --ais, "LAT,LON" in degrees.
        #[arg(long)]
        datum: Option<String>,
        /// Feed the scenario's targets through simulated AIS broadcasts every this many seconds.
        #[arg(long)]
        ais_interval: Option<f64>,
        /// Replans per second.
        #[arg(long, default_value_t = 10.0)]
        replan_hz: f64,
        /// Give up after this many seconds.
        #[arg(long, default_value_t = 300.0)]
        max_time: f64,
        /// Draw a storyboard of both vessels every 2 s (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the log as CSV (t, own x, y, heading, speed, then each target's x, y).
        #[arg(long)]
        log: Option<PathBuf>,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
    },
    /// Optimise a 2-D pose graph (g2o VERTEX_SE2 / EDGE_SE2) from its initial guess.
    G2o {
        /// The g2o file.
        file: PathBuf,
        /// Which optimiser.
        #[arg(long, value_enum, default_value_t = OptimizerKind::Lm)]
        optimizer: OptimizerKind,
        /// Write the optimised graph here (g2o).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Standard deviation of the prior that anchors the first pose (GTSAM's convention: 1e-3).
        #[arg(long, default_value_t = 1e-3)]
        anchor_sigma: f64,
        /// Where to start: the file's poses, or a LAGO estimate computed from the edges.
        #[arg(long, value_enum, default_value_t = InitKind::File)]
        init: InitKind,
    },
}

#[derive(Copy, Clone, ValueEnum)]
enum ModelKind {
    /// Follows the plan exactly (the paper's "perfect autopilot").
    Perfect,
    /// The 3-DOF WAM-V model with line-of-sight guidance.
    #[value(name = "3dof")]
    ThreeDof,
}

#[derive(Copy, Clone, ValueEnum)]
enum InitKind {
    /// The VERTEX_SE2 poses of the file.
    File,
    /// LAGO: linear orientation estimate with loop closures regularised by 2π, then positions.
    Lago,
}

#[derive(Copy, Clone, ValueEnum)]
enum OptimizerKind {
    /// Levenberg-Marquardt (GTSAM's defaults).
    Lm,
    /// Gauss-Newton.
    Gn,
}

struct G2oArgs<'a> {
    file: &'a PathBuf,
    optimizer: OptimizerKind,
    out: Option<&'a PathBuf>,
    json: bool,
    anchor_sigma: f64,
    init: InitKind,
}

fn run_g2o(a: G2oArgs<'_>) -> Result<(), String> {
    let G2oArgs { file, optimizer, out, json, anchor_sigma, init } = a;
    let pg = PoseGraph2::read(file).map_err(|e| e.to_string())?;
    let graph = pg.factor_graph(Some(anchor_sigma)).map_err(|e| e.to_string())?;
    let t_init = std::time::Instant::now();
    let initial = match init {
        InitKind::File => pg.initial_values(),
        InitKind::Lago => pg.lago_initial(),
    }
    .map_err(|e| e.to_string())?;
    let init_ms = t_init.elapsed().as_secs_f64() * 1e3;
    let result: Solution = match optimizer {
        OptimizerKind::Lm => LevenbergMarquardt::default().optimize(&graph, &initial),
        OptimizerKind::Gn => GaussNewton::default().optimize(&graph, &initial),
    }
    .map_err(|e| e.to_string())?;
    let r = &result.report;
    if let Some(path) = out {
        pg.write(path, &result.values).map_err(|e| e.to_string())?;
    }
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    if json {
        let v = serde_json::json!({
            "file": file.display().to_string(),
            "optimizer": match optimizer { OptimizerKind::Lm => "lm", OptimizerKind::Gn => "gn" },
            "init": match init { InitKind::File => "file", InitKind::Lago => "lago" },
            "init_ms": init_ms,
            "poses": pg.vertices.len(),
            "edges": pg.edges.len(),
            "iterations": r.iterations,
            "linear_solves": r.linear_solves,
            "initial_error": r.initial_error,
            "final_error": r.final_error,
            "converged": r.stop_reason.converged(),
            "stop_reason": format!("{:?}", r.stop_reason),
            "time_ms": ms(r.times.total),
            "timings_ms": {
                "symbolic": ms(r.times.symbolic),
                "linearize": ms(r.times.linearize),
                "solve": ms(r.times.solve),
                "error": ms(r.times.error),
            },
        });
        println!("{v}");
    } else {
        println!("{}: {} poses, {} edges", file.display(), pg.vertices.len(), pg.edges.len());
        if let InitKind::Lago = init {
            println!("LAGO initial estimate in {init_ms:.1} ms");
        }
        println!(
            "iterations {} ({} linear solves), error {:.6} -> {:.6}, stopped: {:?}",
            r.iterations, r.linear_solves, r.initial_error, r.final_error, r.stop_reason
        );
        println!(
            "time {:.1} ms (symbolic {:.1}, linearize {:.1}, solve {:.1}, error {:.1})",
            ms(r.times.total),
            ms(r.times.symbolic),
            ms(r.times.linearize),
            ms(r.times.solve),
            ms(r.times.error)
        );
    }
    Ok(())
}

struct PlanArgs<'a> {
    path: &'a PathBuf,
    json: bool,
    csv: Option<&'a PathBuf>,
    plot: Option<&'a PathBuf>,
    colregs: Option<colregs::planner::ColregSettings>,
}

fn run_plan(a: PlanArgs<'_>) -> Result<(), String> {
    let PlanArgs { path, json, csv, plot, colregs } = a;
    let scenario = planning::scenario::Scenario::load(path).map_err(|e| e.to_string())?;
    let checker = colregs.as_ref().map(|c| c.checker).unwrap_or_default();
    let (mut plan, report, chosen) = match &colregs {
        None => {
            let mut planner = planning::planner::Planner::new(scenario.settings.clone()).map_err(|e| e.to_string())?;
            let plan = planner.plan(&scenario.problem, None).map_err(|e| e.to_string())?;
            let report =
                colregs::checker::check(&plan.dense, &scenario.problem.targets, &scenario.settings.dynamic, &checker);
            (plan, report, None)
        }
        Some(c) => {
            let planner = colregs::planner::ColregPlanner::new(scenario.settings.clone(), c.clone())
                .map_err(|e| e.to_string())?;
            let t = std::time::Instant::now();
            let out = planner.plan(&scenario.problem).map_err(|e| e.to_string())?;
            let mut plan = out.plan;
            plan.timings.total_ms = t.elapsed().as_secs_f64() * 1e3;
            (plan, out.report, Some((out.candidates[out.chosen].clone(), out.candidates.len())))
        }
    };
    let planner_name = if colregs.is_some() { "D-GPMP2-COLREGs" } else { "D-GPMP2" };
    plan.timings.sdf_ms = scenario.sdf_ms;
    if let Some(csv) = csv {
        let mut text = String::from("t,x,y,vx,vy\n");
        for (t, x) in &plan.dense {
            text.push_str(&format!("{t},{},{},{},{}\n", x[0], x[1], x[2], x[3]));
        }
        std::fs::write(csv, text).map_err(|e| format!("{}: {e}", csv.display()))?;
    }
    if let Some(file) = plot {
        let input = planning::plot::PlotInput {
            title: format!("{}: {planner_name} plan", scenario.name),
            sdf: &scenario.problem.sdf,
            plan: &plan,
            safety_distance_m: scenario.settings.safety_distance_m,
            targets: &scenario.problem.targets,
            model: &scenario.settings.dynamic,
        };
        planning::plot::plot_plan(file, &input).map_err(|e| e.to_string())?;
    }
    let t = &plan.timings;
    if json {
        let v = serde_json::json!({
            "scenario": scenario.name,
            "path_length_m": plan.path_length_m,
            "min_clearance_m": plan.min_clearance_m,
            "safety_distance_m": scenario.settings.safety_distance_m,
            "iterations": plan.iterations,
            "final_error": plan.final_error,
            "converged": plan.converged,
            "support_states": plan.support.len(),
            "planner": planner_name,
            "colregs_compliant": report.compliant,
            "colregs_score": report.score,
            "seed": chosen.as_ref().map(|c| c.0.seed),
            "seeds": chosen.as_ref().map(|c| c.1),
            "psi_deg": chosen.as_ref().map(|c| c.0.psi_deg),
            "targets": plan.targets.iter().zip(&report.verdicts).map(|(r, v)| serde_json::json!({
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
                "failures": v.failures,
            })).collect::<Vec<_>>(),
            "timings_ms": {
                "sdf": t.sdf_ms,
                "dynamic_model": t.dynamic_model_ms,
                "graph": t.graph_ms,
                "optimize": t.optimize_ms,
                "total": t.total_ms + t.sdf_ms,
            },
        });
        println!("{v}");
    } else {
        let (s, g) = (scenario.problem.start, scenario.problem.goal);
        println!(
            "{}: ({:.1}, {:.1}) -> ({:.1}, {:.1}) in {:.1} s",
            scenario.name, s[0], s[1], g[0], g[1], scenario.settings.total_time_s
        );
        println!(
            "path {:.2} m, minimum clearance to land {:.2} m (safety distance {:.1} m)",
            plan.path_length_m, plan.min_clearance_m, scenario.settings.safety_distance_m
        );
        for (k, r) in plan.targets.iter().enumerate() {
            println!(
                "target {k}: closest {:.2} m at t = {:.1} s (time-aligned; safe radius {:.1} m)",
                r.min_separation_m, r.time_of_min_s, r.safe_radius_m
            );
            if r.on_land {
                println!("target {k}: warning: its position is on land in this map");
            }
            if let Some(v) = report.verdicts.get(k) {
                let verdict = if v.compliant { "compliant".to_string() } else { v.failures.join("; ") };
                println!(
                    "target {k}: {}, passes on our {} side, CPA {:.1} m at {:.1} s, course change {:.0}°: {verdict}",
                    v.encounter.name(),
                    v.pass_side.name(),
                    v.cpa_m,
                    v.tcpa_s,
                    v.course_change_deg
                );
            }
        }
        if let Some((c, k)) = &chosen {
            println!("{planner_name}: seed {} of {k} (waypoint angle {:.1}°)", c.seed, c.psi_deg);
        }
        println!(
            "LM: {} iterations, final error {:.4}, converged: {}",
            plan.iterations, plan.final_error, plan.converged
        );
        println!("time: sdf {:.2} ms, graph {:.2} ms, optimise {:.2} ms", t.sdf_ms, t.graph_ms, t.optimize_ms);
    }
    Ok(())
}

fn run_bench(suite: Option<&PathBuf>, random: Option<usize>, seed: u64, json: bool) -> Result<(), String> {
    use colregs::suite::{Row, run_all};
    use planning::suite::random_encounter;
    use std::io::IsTerminal;
    let progress = std::io::stderr().is_terminal();
    let col = colregs::planner::ColregSettings::default();
    let mut rows: Vec<Row> = Vec::new();
    match (suite, random) {
        (Some(_), Some(_)) | (None, None) => return Err("give a scenario folder or --random N, not both".into()),
        (Some(dir), None) => {
            let files = planning::scenario::scenario_files(dir).map_err(|e| e.to_string())?;
            if files.is_empty() {
                return Err(format!("{}: no scenario files (*.toml)", dir.display()));
            }
            for (k, f) in files.iter().enumerate() {
                if progress {
                    eprint!("\r[{}/{}] {}          ", k + 1, files.len(), f.display());
                }
                let s = planning::scenario::Scenario::load(f).map_err(|e| e.to_string())?;
                let r = run_all(&s.name, &s.problem, &s.settings, s.grid.cell(), &col);
                rows.extend(r.map_err(|e| format!("{}: {e}", f.display()))?);
            }
        }
        (None, Some(n)) => {
            let base = planning::planner::PlannerSettings::default();
            for k in 0..n {
                if progress {
                    eprint!("\r[{}/{n}] random encounters", k + 1);
                }
                let (name, problem, settings) =
                    random_encounter(seed.wrapping_mul(1_000_003).wrapping_add(k as u64), &base);
                rows.extend(run_all(&name, &problem, &settings, 1.0, &col).map_err(|e| format!("{name}: {e}"))?);
            }
        }
    }
    if progress {
        eprintln!();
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
                })
            })
            .collect();
        println!("{}", serde_json::Value::Array(v));
        return Ok(());
    }
    println!(
        "{:<28} {:<18} {:>9} {:>10} {:>8} {:>8} {:>10} {:>6} {:>9}",
        "scenario", "mode", "path m", "clear m", "sep/R", "success", "compliant", "score", "plan ms"
    );
    for row in &rows {
        let r = &row.case;
        let sep = r.min_separation_over_r.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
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
    println!();
    for mode in ["frozen", "constant_velocity", "colregs"] {
        let m: Vec<&Row> = rows.iter().filter(|r| r.case.mode == mode).collect();
        let ok = m.iter().filter(|r| r.case.success).count();
        let comp = m.iter().filter(|r| r.report.compliant).count();
        let pct = |k: usize| 100.0 * k as f64 / m.len().max(1) as f64;
        println!(
            "{mode:<18} success {ok}/{} ({:.0} %), compliant {comp} ({:.0} %), median sep/R {:.2}, median path {:.1} m, plan p50 {:.2} ms, p99 {:.2} ms",
            m.len(),
            pct(ok),
            pct(comp),
            quantile(m.iter().filter_map(|r| r.case.min_separation_over_r).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.path_length_m).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.plan_ms).collect(), 0.5),
            quantile(m.iter().map(|r| r.case.plan_ms).collect(), 0.99),
        );
    }
    Ok(())
}

fn run_closed_loop_bench(suite: Option<&PathBuf>, model: ModelKind, replan_hz: f64, json: bool) -> Result<(), String> {
    use std::io::IsTerminal;
    let dir = suite.ok_or("--closed-loop needs a scenario folder")?;
    let files = planning::scenario::scenario_files(dir).map_err(|e| e.to_string())?;
    if files.is_empty() {
        return Err(format!("{}: no scenario files (*.toml)", dir.display()));
    }
    let own = match model {
        ModelKind::Perfect => sim::mission::OwnModel::Perfect,
        ModelKind::ThreeDof => sim::mission::OwnModel::ThreeDof(Default::default(), Default::default()),
    };
    let progress = std::io::stderr().is_terminal();
    let mut rows = Vec::new();
    for (k, f) in files.iter().enumerate() {
        if progress {
            eprint!("\r[{}/{}] {}          ", k + 1, files.len(), f.display());
        }
        let s = planning::scenario::Scenario::load(f).map_err(|e| e.to_string())?;
        rows.extend(
            sim::bench::closed_loop(&s.name, &s.problem, &s.settings, own, replan_hz)
                .map_err(|e| format!("{}: {e}", f.display()))?,
        );
    }
    if progress {
        eprintln!();
    }
    if json {
        let v: Vec<_> = rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "scenario": r.scenario, "planner": r.planner, "reached_goal": r.reached_goal,
                    "collided": r.collided, "min_separation_over_r": r.min_separation_over_r,
                    "path_length_m": r.path_length_m, "mission_time_s": r.mission_time_s,
                    "latency_ms": { "p50": r.latency_ms.0, "p99": r.latency_ms.1 }, "compliant": r.compliant,
                    "failures": r.failures,
                })
            })
            .collect();
        println!("{}", serde_json::Value::Array(v));
        return Ok(());
    }
    println!(
        "{:<26} {:<15} {:>6} {:>9} {:>7} {:>8} {:>8} {:>10} {:>9} {:>9}",
        "scenario", "planner", "goal", "collided", "sep/R", "path m", "time s", "compliant", "p50 ms", "p99 ms"
    );
    for r in &rows {
        let sep = r.min_separation_over_r.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "{:<26} {:<15} {:>6} {:>9} {:>7} {:>8.1} {:>8.1} {:>10} {:>9.2} {:>9.2}",
            r.scenario,
            r.planner,
            r.reached_goal,
            r.collided,
            sep,
            r.path_length_m,
            r.mission_time_s,
            r.compliant,
            r.latency_ms.0,
            r.latency_ms.1
        );
    }
    println!();
    for planner in ["dgpmp2_frozen", "dgpmp2", "dgpmp2_colregs", "dwa"] {
        let m: Vec<_> = rows.iter().filter(|r| r.planner == planner).collect();
        let count = |f: &dyn Fn(&&sim::bench::ClosedLoopRow) -> bool| m.iter().filter(|r| f(r)).count();
        let mut paths: Vec<f64> = m.iter().map(|r| r.path_length_m).collect();
        paths.sort_by(f64::total_cmp);
        let mut p99: Vec<f64> = m.iter().map(|r| r.latency_ms.1).collect();
        p99.sort_by(f64::total_cmp);
        println!(
            "{planner:<15} goal {}/{}, no collision {}, separation >= R {}, compliant {}, median path {:.1} m, worst p99 {:.2} ms",
            count(&|r| r.reached_goal),
            m.len(),
            count(&|r| !r.collided),
            count(&|r| r.min_separation_over_r.is_none_or(|v| v >= 1.0)),
            count(&|r| r.compliant),
            paths.get(paths.len() / 2).copied().unwrap_or(f64::NAN),
            p99.last().copied().unwrap_or(f64::NAN),
        );
    }
    Ok(())
}

struct SimArgs<'a> {
    scenario: &'a PathBuf,
    model: ModelKind,
    colregs: bool,
    ais: Option<&'a PathBuf>,
    datum: Option<&'a str>,
    ais_interval: Option<f64>,
    replan_hz: f64,
    max_time: f64,
    plot: Option<&'a PathBuf>,
    log: Option<&'a PathBuf>,
    json: bool,
}

/// `(mission time, line)` of a recorded NMEA stream (see `dgpmp2 sim --help`).
fn read_ais(path: &PathBuf) -> Result<Vec<(f64, String)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (mut out, mut first, mut last) = (Vec::new(), None::<f64>, -1.0f64);
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let stamp = line
            .strip_prefix('\\')
            .and_then(|rest| rest.split_once('\\'))
            .and_then(|(tag, _)| tag.split(['*', ',']).find_map(|f| f.strip_prefix("c:")))
            .and_then(|c| c.parse::<f64>().ok());
        let t = match stamp {
            Some(c) => c - *first.get_or_insert(c),
            None => last + 1.0,
        };
        last = t.max(last);
        out.push((t, line.to_string()));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

fn run_sim(a: SimArgs<'_>) -> Result<(), String> {
    use sim::mission::{MissionSettings, OwnModel, PlannerKind, run};
    let scenario = planning::scenario::Scenario::load(a.scenario).map_err(|e| e.to_string())?;
    let p = &scenario.problem;
    let route = (p.goal - p.start).fixed_rows::<2>(0).norm();
    let replay = match (a.ais, a.datum) {
        (Some(file), Some(datum)) => {
            let (lat, lon) = datum
                .split_once(',')
                .and_then(|(x, y)| Some((x.trim().parse::<f64>().ok()?, y.trim().parse::<f64>().ok()?)))
                .filter(|(x, y)| x.is_finite() && y.is_finite() && x.abs() <= 90.0 && y.abs() <= 180.0)
                .ok_or_else(|| format!("--datum: '{datum}' is not LAT,LON in degrees"))?;
            Some((read_ais(file)?, sim::ais::LocalFrame::new(lat, lon)))
        }
        (Some(_), None) => return Err("--ais needs --datum LAT,LON".into()),
        _ => None,
    };
    let settings = MissionSettings {
        replan_hz: a.replan_hz,
        max_time_s: a.max_time,
        cruise_mps: (route / scenario.settings.total_time_s).max(0.1),
        model: match a.model {
            ModelKind::Perfect => OwnModel::Perfect,
            ModelKind::ThreeDof => OwnModel::ThreeDof(Default::default(), Default::default()),
        },
        planner: if a.colregs { PlannerKind::Colregs(Default::default()) } else { PlannerKind::Dgpmp2 },
        ais_interval_s: a.ais_interval,
        ais_replay: replay,
        ..Default::default()
    };
    let mut targets: Vec<Box<dyn sim::target::TargetModel>> = if settings.ais_replay.is_some() {
        vec![]
    } else {
        p.targets
            .iter()
            .map(|t| Box::new(sim::target::Scripted::new(*t, vec![])) as Box<dyn sim::target::TargetModel>)
            .collect()
    };
    let r = run(p, &scenario.settings, &mut targets, &settings).map_err(|e| e.to_string())?;
    let (p50, p99, max) = r.latency_summary();
    if let Some(file) = a.log {
        let n = r.log.iter().map(|l| l.targets.len()).max().unwrap_or(0);
        let mut text = String::from("t,x,y,heading_deg,speed_mps");
        for k in 0..n {
            text.push_str(&format!(",target{k}_x,target{k}_y"));
        }
        text.push('\n');
        for l in &r.log {
            text.push_str(&format!("{},{},{},{},{}", l.t, l.own.x, l.own.y, l.heading_deg, l.speed_mps));
            for k in 0..n {
                match l.targets.get(k) {
                    Some(q) => text.push_str(&format!(",{},{}", q.x, q.y)),
                    None => text.push_str(",,"),
                }
            }
            text.push('\n');
        }
        std::fs::write(file, text).map_err(|e| format!("{}: {e}", file.display()))?;
    }
    if let Some(file) = a.plot {
        let own: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
        let n = p.targets.len().min(r.log.first().map_or(0, |l| l.targets.len()));
        let tracks: Vec<Vec<_>> =
            (0..n).map(|k| r.log.iter().map(|l| l.targets.get(k).copied().unwrap_or_default()).collect()).collect();
        let radii: Vec<f64> = p.targets.iter().take(n).map(|t| scenario.settings.dynamic.safe_radius(t)).collect();
        let model = match a.model {
            ModelKind::Perfect => "perfect tracker",
            ModelKind::ThreeDof => "3-DOF WAM-V",
        };
        let input = planning::plot::Storyboard {
            title: format!("{}: closed loop, {model}, every 2 s", scenario.name),
            sdf: &p.sdf,
            own: &own,
            targets: &tracks,
            safe_radii: &radii,
            every_s: 2.0,
            goal: nalgebra::Vector2::new(p.goal[0], p.goal[1]),
        };
        planning::plot::plot_storyboard(file, &input).map_err(|e| e.to_string())?;
    }
    if a.json {
        let v = serde_json::json!({
            "scenario": scenario.name,
            "model": match a.model { ModelKind::Perfect => "perfect", ModelKind::ThreeDof => "3dof" },
            "planner": if a.colregs { "D-GPMP2-COLREGs" } else { "D-GPMP2" },
            "reached_goal": r.reached_goal,
            "collided": r.collided,
            "min_separation_m": r.min_separation_m,
            "min_separation_over_r": r.min_separation_over_r,
            "path_length_m": r.path_length_m,
            "mission_time_s": r.mission_time_s,
            "min_clearance_m": r.min_clearance_m,
            "replans": r.replan_latency_ms.len(),
            "failed_replans": r.failed_replans,
            "replan_latency_ms": { "p50": p50, "p99": p99, "max": max },
            "ais": r.ais.map(|s| serde_json::json!({
                "lines": s.lines, "decoded": s.decoded, "malformed": s.malformed,
                "bad_checksum": s.bad_checksum, "unknown_type": s.unknown_type,
            })),
        });
        println!("{v}");
    } else {
        println!(
            "{}: goal {} in {:.1} s, path {:.1} m, min separation {:.1} m ({:.2} R), clearance to land {:.1} m{}",
            scenario.name,
            if r.reached_goal { "reached" } else { "NOT reached" },
            r.mission_time_s,
            r.path_length_m,
            r.min_separation_m,
            r.min_separation_over_r,
            r.min_clearance_m,
            if r.collided { ", COLLIDED" } else { "" }
        );
        println!(
            "{} replans ({} failed), latency p50 {p50:.2} ms, p99 {p99:.2} ms, max {max:.2} ms",
            r.replan_latency_ms.len(),
            r.failed_replans
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Bench { suite, random, seed, json, closed_loop, model, replan_hz } => {
            if *closed_loop {
                run_closed_loop_bench(suite.as_ref(), *model, *replan_hz, *json)
            } else {
                run_bench(suite.as_ref(), *random, *seed, *json)
            }
        }
        Command::Plan { scenario, json, csv, plot, colregs, seeds, seed } => run_plan(PlanArgs {
            path: scenario,
            json: *json,
            csv: csv.as_ref(),
            plot: plot.as_ref(),
            colregs: colregs.then(|| colregs::planner::ColregSettings {
                seeds: *seeds,
                seed: *seed,
                ..Default::default()
            }),
        }),
        Command::Sim { scenario, model, colregs, ais, datum, ais_interval, replan_hz, max_time, plot, log, json } => {
            run_sim(SimArgs {
                scenario,
                model: *model,
                colregs: *colregs,
                ais: ais.as_ref(),
                datum: datum.as_deref(),
                ais_interval: *ais_interval,
                replan_hz: *replan_hz,
                max_time: *max_time,
                plot: plot.as_ref(),
                log: log.as_ref(),
                json: *json,
            })
        }
        Command::G2o { file, optimizer, out, json, anchor_sigma, init } => run_g2o(G2oArgs {
            file,
            optimizer: *optimizer,
            out: out.as_ref(),
            json: *json,
            anchor_sigma: *anchor_sigma,
            init: *init,
        }),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
