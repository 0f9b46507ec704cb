//! `dgpmp2 g2o`: optimise a 2-D or 3-D pose graph from its initial guess.

use std::path::PathBuf;

use factorgraph::g2o::PoseGraph;
use factorgraph::{Dogleg, GaussNewton, LevenbergMarquardt, Solution};

use super::Output;
use clap::ValueEnum;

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
    let G2oArgs { file, optimizer, out, json, anchor_sigma, init } = a;
    let (optimizer, out, json, anchor_sigma, init) = (*optimizer, out.as_ref(), *json, *anchor_sigma, *init);
    let pg = PoseGraph::read(file).map_err(|e| e.to_string())?;
    for w in pg.warnings() {
        super::warn(&format!("{}: {w}", file.display()));
    }
    let graph = pg.factor_graph(Some(anchor_sigma)).map_err(|e| e.to_string())?;
    let t_init = std::time::Instant::now();
    let initial = match init {
        InitKind::File => pg.initial_values(),
        InitKind::Lago => match &pg {
            PoseGraph::Planar(g) => g.lago_initial(),
            PoseGraph::Spatial(_) => {
                return Err(format!(
                    "{}: --init lago is for 2-D graphs; this one is 3-D (use --init file)",
                    file.display()
                ));
            }
        },
    }
    .map_err(|e| e.to_string())?;
    let init_ms = t_init.elapsed().as_secs_f64() * 1e3;
    let result: Solution = match optimizer {
        OptimizerKind::Lm => LevenbergMarquardt::default().optimize(&graph, &initial),
        OptimizerKind::Gn => GaussNewton::default().optimize(&graph, &initial),
        OptimizerKind::Dogleg => Dogleg::default().optimize(&graph, &initial),
    }
    .map_err(|e| e.to_string())?;
    let r = &result.report;
    if let Some(path) = out {
        pg.write(path, &result.values).map_err(|e| e.to_string())?;
    }
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let dimension = match pg {
        PoseGraph::Planar(_) => "SE(2)",
        PoseGraph::Spatial(_) => "SE(3)",
    };
    if json {
        let v = serde_json::json!({
            "file": file.display().to_string(),
            "optimizer": match optimizer { OptimizerKind::Lm => "lm", OptimizerKind::Gn => "gn", OptimizerKind::Dogleg => "dogleg" },
            "init": match init { InitKind::File => "file", InitKind::Lago => "lago" },
            "init_ms": init_ms,
            "dimension": dimension,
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
        });
        say!(text, "{v}");
    } else {
        say!(text, "{}: {} poses, {} edges ({dimension})", file.display(), pg.vertex_count(), pg.edge_count());
        if let InitKind::Lago = init {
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
    Ok(Output::answer(text))
}
