//! The loop every optimiser shares (GTSAM's `NonlinearOptimizer::defaultOptimize`): prepare the
//! workspace, linearise, and iterate until a tolerance, the iteration limit or the time budget
//! stops it; each method supplies only its [`Method::iterate`], the step from one linearisation.

use std::time::Instant;

use super::workspace::{Workspace, prepare};
use super::{
    Callback, IterationInfo, OptimizationReport, OptimizerParams, PhaseTimes, Solution, StopReason, check_convergence,
};
use crate::{Error, FactorGraph, Values};

/// What a method works on during one iteration: the linearisation at `values` is in `ws`.
pub(super) struct Iterate<'a> {
    pub(super) ws: &'a mut Workspace,
    pub(super) graph: &'a FactorGraph,
    /// The current point; a method that takes a step swaps the new point in.
    pub(super) values: &'a mut Values,
    /// A scratch point of the same shape, for trial points.
    pub(super) candidate: &'a mut Values,
    pub(super) offsets: &'a [Vec<usize>],
    pub(super) times: &'a mut PhaseTimes,
    /// The error at `values`.
    pub(super) error: f64,
    /// This iteration's number, 1 for the first.
    pub(super) iteration: usize,
}

/// What one iteration did.
pub(super) struct Step {
    /// The error at the (possibly new) current point.
    pub(super) error: f64,
    /// Whether `ws` now holds the linearisation at the current point (else the loop relinearises).
    pub(super) linearized: bool,
    /// Linear systems solved.
    pub(super) solves: usize,
    /// The method's own reason to stop now.
    pub(super) stop: Option<StopReason>,
    /// The two errors the convergence test compares (`current`, `new`).
    pub(super) compare: (f64, f64),
}

/// One optimisation method: the step from a linearisation, and the state it reports.
pub(super) trait Method {
    /// Called once the workspace is ready, before the first linearisation.
    fn start(&mut self, _ws: &Workspace) {}
    /// One outer iteration.
    fn iterate(&mut self, it: Iterate<'_>) -> Result<Step, Error>;
    /// Levenberg-Marquardt's damping now.
    fn lambda(&self) -> Option<f64> {
        None
    }
    /// Dogleg's trust-region radius now.
    fn trust_radius(&self) -> Option<f64> {
        None
    }
}

/// Optimises `graph` from `initial` with `method`, its workspace kept in `slot`.
pub(super) fn optimize(
    slot: &mut Option<Workspace>,
    callback: &mut Option<Callback>,
    common: &OptimizerParams,
    method: &mut impl Method,
    graph: &FactorGraph,
    initial: &Values,
) -> Result<Solution, Error> {
    let start = Instant::now();
    let (ws, symbolic, symbolic_reused) = prepare(slot, graph, initial)?;
    let mut times = PhaseTimes { symbolic, ..Default::default() };
    let offsets = initial.offsets(|k| ws.ordering.offset(k));
    let mut values = initial.clone();
    let mut candidate = initial.clone();
    if let Some(check) = common.check_jacobians {
        ws.check_all_jacobians(graph, &values, check)?;
    }
    method.start(ws);
    let t = Instant::now();
    let initial_error = ws.relinearize(graph, &values)?;
    times.linearize += t.elapsed();
    let mut linearized = true; // ws.h, ws.g hold the linearisation at `values`
    let mut error = initial_error;
    let (mut iterations, mut solves) = (0, 0);
    let stop_reason = loop {
        if error <= common.error_tol {
            break StopReason::ErrorThreshold;
        }
        if iterations >= common.max_iterations {
            break StopReason::MaxIterations;
        }
        if common.time_budget.is_some_and(|b| start.elapsed() >= b) {
            break StopReason::TimeBudget;
        }
        if !linearized {
            let t = Instant::now();
            ws.relinearize(graph, &values)?;
            times.linearize += t.elapsed();
        }
        let it = Iterate {
            ws: &mut *ws,
            graph,
            values: &mut values,
            candidate: &mut candidate,
            offsets: &offsets,
            times: &mut times,
            error,
            iteration: iterations + 1,
        };
        let step = method.iterate(it)?;
        (error, linearized) = (step.error, step.linearized);
        iterations += 1;
        solves += step.solves;
        if let Some(cb) = callback.as_mut() {
            let (lambda, trust_radius) = (method.lambda(), method.trust_radius());
            cb(&IterationInfo { iteration: iterations, error, lambda, trust_radius, linear_solves: solves });
        }
        if let Some(r) = step.stop {
            break r;
        }
        let (current, new) = step.compare;
        if let Some(r) =
            check_convergence(common.relative_error_tol, common.absolute_error_tol, common.error_tol, current, new)
        {
            break r;
        }
    };
    times.total = start.elapsed();
    let report = OptimizationReport {
        iterations,
        linear_solves: solves,
        initial_error,
        final_error: error,
        stop_reason,
        lambda: method.lambda(),
        trust_radius: method.trust_radius(),
        times,
        symbolic_reused,
    };
    Ok(Solution { values, report })
}
