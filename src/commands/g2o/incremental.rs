//! `dgpmp2 g2o FILE --incremental`: the pose graph fed to iSAM2 pose by pose
//! (`factorgraph::isam2::harness`).

use std::fmt::Write as _;

use factorgraph::g2o::PoseGraph;
use factorgraph::isam2::harness::{IncrementalRun, run_incremental};
use factorgraph::isam2::{Isam2Optimization, Isam2Params, RelinearizeThreshold};

use super::{G2oArgs, Output, dimension, ms};

/// Runs the harness and reports it.
pub fn run(a: &G2oArgs, pg: &PoseGraph) -> Result<Output, String> {
    if let Some(what) = batch_only_option(a) {
        return Err(format!("{what} is for the batch optimisers; --incremental starts from odometry and runs iSAM2"));
    }
    let params = Isam2Params {
        relinearize_threshold: RelinearizeThreshold::Uniform(a.relinearize_threshold),
        relinearize_skip: a.relinearize_skip,
        optimization: match a.optimizer {
            super::OptimizerKind::Dogleg => Isam2Optimization::Dogleg { initial_delta: 1.0 },
            _ => Isam2Optimization::GaussNewton,
        },
        ..Isam2Params::default()
    };
    let r = run_incremental(pg, params.clone(), a.anchor_sigma).map_err(|e| e.to_string())?;
    if let Some(path) = &a.steps_csv {
        let mut csv =
            String::from("step,ms,relinearized,eliminated,cliques,solved,linearize_ms,eliminate_ms,solve_ms\n");
        for (i, s) in r.steps.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{i},{:.6},{},{},{},{},{:.6},{:.6},{:.6}",
                ms(s.time),
                s.report.relinearized,
                s.report.eliminated,
                s.report.cliques,
                s.report.solved,
                ms(s.report.times.linearize),
                ms(s.report.times.eliminate),
                ms(s.report.times.solve)
            );
        }
        std::fs::write(path, csv).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(path) = &a.out {
        pg.write(path, &r.estimate).map_err(|e| e.to_string())?;
    }
    let mut text = String::new();
    if a.json {
        say!(text, "{}", json_of(a, pg, &params, a.relinearize_threshold, &r));
    } else {
        let steps = match params.optimization {
            Isam2Optimization::GaussNewton => "Gauss-Newton",
            Isam2Optimization::Dogleg { .. } => "dogleg",
        };
        say!(
            text,
            "{}: {} poses, {} edges ({}), fed to iSAM2 pose by pose ({steps} steps)",
            a.file.display(),
            pg.vertex_count(),
            pg.edge_count(),
            dimension(pg)
        );
        say!(
            text,
            "total {:.1} ms; per step p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms; final error {:.6}",
            ms(r.total),
            ms(r.step_quantile(0.5)),
            ms(r.step_quantile(0.99)),
            ms(r.step_quantile(1.0)),
            r.final_error
        );
    }
    Ok(Output::answer(text))
}

/// A batch-only option given with --incremental.
fn batch_only_option(a: &G2oArgs) -> Option<&'static str> {
    match a.init {
        super::InitKind::Lago => Some("--init lago"),
        super::InitKind::File => None,
    }
}

fn json_of(a: &G2oArgs, pg: &PoseGraph, p: &Isam2Params, threshold: f64, r: &IncrementalRun) -> serde_json::Value {
    serde_json::json!({
        "file": a.file.display().to_string(),
        "optimizer": match p.optimization { Isam2Optimization::GaussNewton => "isam2", Isam2Optimization::Dogleg { .. } => "isam2_dogleg" },
        "dimension": dimension(pg),
        "poses": pg.vertex_count(),
        "edges": pg.edge_count(),
        "relinearize_threshold": threshold,
        "relinearize_skip": p.relinearize_skip,
        "wildfire_threshold": p.wildfire_threshold,
        "total_ms": ms(r.total),
        "step_ms": { "p50": ms(r.step_quantile(0.5)), "p99": ms(r.step_quantile(0.99)), "max": ms(r.step_quantile(1.0)) },
        "relinearized": r.steps.iter().map(|s| s.report.relinearized).sum::<usize>(),
        "final_error": r.final_error,
    })
}
