//! `dgpmp2 g2o`: optimise a 2-D or 3-D pose graph from its initial guess.

use std::path::PathBuf;

use factorgraph::g2o::PoseGraph;
use factorgraph::{Dogleg, GaussNewton, LevenbergMarquardt, Solution};

use super::Output;
use clap::ValueEnum;

mod incremental;

/// The options of `dgpmp2 g2o`.
#[derive(clap::Args)]
pub struct G2oArgs {
    /// The g2o file.
    pub file: PathBuf,
    /// Which optimiser.
    #[arg(long, value_enum, default_value_t = OptimizerKind::Lm)]
    pub optimizer: OptimizerKind,
    /// Write the optimised graph here (g2o).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Standard deviation of the prior that anchors the first pose (GTSAM's convention: 1e-3).
    #[arg(long, default_value_t = 1e-3)]
    pub anchor_sigma: f64,
    /// Where to start: the file's poses, or a LAGO estimate computed from the edges.
    #[arg(long, value_enum, default_value_t = InitKind::File)]
    pub init: InitKind,
    /// Feed the graph to iSAM2 pose by pose instead (each step adds a pose, initialised by
    /// odometry from the current estimate, and the edges that end at it) and report the steps'
    /// times and the final error; Gauss-Newton steps, or dogleg with --optimizer dogleg.
    #[arg(long)]
    pub incremental: bool,
    /// With --incremental: relinearise a variable whose delta exceeds this (GTSAM's 0.1).
    #[arg(long, default_value_t = 0.1, requires = "incremental")]
    pub relinearize_threshold: f64,
    /// With --incremental: consider relinearising every this many steps (GTSAM's 10).
    #[arg(long, default_value_t = 10, requires = "incremental")]
    pub relinearize_skip: usize,
    /// With --incremental: write one line per step (step, milliseconds, variables relinearised,
    /// re-eliminated, cliques made, variables solved, milliseconds per phase) as CSV.
    #[arg(long, requires = "incremental")]
    pub steps_csv: Option<PathBuf>,
}

/// Where `g2o` starts.
#[derive(Copy, Clone, ValueEnum)]
pub enum InitKind {
    /// The VERTEX_SE2 poses of the file.
    File,
    /// LAGO: linear orientation estimate with loop closures regularised by 2π, then positions.
    Lago,
}

/// Which optimiser `g2o` runs.
#[derive(Copy, Clone, ValueEnum)]
pub enum OptimizerKind {
    /// Levenberg-Marquardt (GTSAM's defaults).
    Lm,
    /// Gauss-Newton.
    Gn,
    /// Powell's dogleg (GTSAM's trust-region semantics and defaults).
    Dogleg,
}

/// Runs `dgpmp2 g2o`.
pub fn run(a: &G2oArgs) -> Result<Output, String> {
    let mut text = String::new();
    let pg = PoseGraph::read(&a.file).map_err(|e| e.to_string())?;
    for w in pg.warnings() {
        super::warn(&format!("{}: {w}", a.file.display()));
    }
    if a.incremental {
        return incremental::run(a, &pg);
    }
    let graph = pg.factor_graph(Some(a.anchor_sigma)).map_err(|e| e.to_string())?;
    let t_init = std::time::Instant::now();
    let initial = initial_values(&pg, a)?;
    let init_ms = t_init.elapsed().as_secs_f64() * 1e3;
    let result: Solution = match a.optimizer {
        OptimizerKind::Lm => LevenbergMarquardt::default().optimize(&graph, &initial),
        OptimizerKind::Gn => GaussNewton::default().optimize(&graph, &initial),
        OptimizerKind::Dogleg => Dogleg::default().optimize(&graph, &initial),
    }
    .map_err(|e| e.to_string())?;
    if let Some(path) = &a.out {
        pg.write(path, &result.values).map_err(|e| e.to_string())?;
    }
    if a.json {
        say!(text, "{}", json_of(a, &pg, &result.report, init_ms));
    } else {
        text_of(&mut text, a, &pg, &result.report, init_ms);
    }
    Ok(Output::answer(text))
}

/// Where the optimisation starts: the file's poses or a LAGO estimate (2-D only).
fn initial_values(pg: &PoseGraph, a: &G2oArgs) -> Result<factorgraph::Values, String> {
    match a.init {
        InitKind::File => pg.initial_values(),
        InitKind::Lago => match pg {
            PoseGraph::Planar(g) => g.lago_initial(),
            PoseGraph::Spatial(_) => {
                return Err(format!(
                    "{}: --init lago is for 2-D graphs; this one is 3-D (use --init file)",
                    a.file.display()
                ));
            }
        },
    }
    .map_err(|e| e.to_string())
}

fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn dimension(pg: &PoseGraph) -> &'static str {
    match pg {
        PoseGraph::Planar(_) => "SE(2)",
        PoseGraph::Spatial(_) => "SE(3)",
    }
}

/// The JSON object of `g2o --json`.
fn json_of(a: &G2oArgs, pg: &PoseGraph, r: &factorgraph::OptimizationReport, init_ms: f64) -> serde_json::Value {
    serde_json::json!({
        "file": a.file.display().to_string(),
        "optimizer": match a.optimizer { OptimizerKind::Lm => "lm", OptimizerKind::Gn => "gn", OptimizerKind::Dogleg => "dogleg" },
        "init": match a.init { InitKind::File => "file", InitKind::Lago => "lago" },
        "init_ms": init_ms,
        "dimension": dimension(pg),
        "poses": pg.vertex_count(),
        "edges": pg.edge_count(),
        "warnings": pg.warnings(),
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
    })
}

/// The text report of `g2o`.
fn text_of(text: &mut String, a: &G2oArgs, pg: &PoseGraph, r: &factorgraph::OptimizationReport, init_ms: f64) {
    let dimension = dimension(pg);
    say!(text, "{}: {} poses, {} edges ({dimension})", a.file.display(), pg.vertex_count(), pg.edge_count());
    if let InitKind::Lago = a.init {
        say!(text, "LAGO initial estimate in {init_ms:.1} ms");
    }
    say!(
        text,
        "iterations {} ({} linear solves), error {:.6} -> {:.6}, stopped: {:?}",
        r.iterations,
        r.linear_solves,
        r.initial_error,
        r.final_error,
        r.stop_reason
    );
    say!(
        text,
        "time {:.1} ms (symbolic {:.1}, linearize {:.1}, solve {:.1}, error {:.1})",
        ms(r.times.total),
        ms(r.times.symbolic),
        ms(r.times.linearize),
        ms(r.times.solve),
        ms(r.times.error)
    );
}
