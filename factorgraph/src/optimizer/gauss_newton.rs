//! Gauss-Newton.

use std::time::Instant;

use super::driver::{self, Iterate, Method, Step};
use super::workspace::Workspace;
use super::{Callback, IterationInfo, OptimizerParams, Solution};
use crate::{Error, FactorGraph, Values};

/// Parameters of [`GaussNewton`]: only those every optimiser shares (GTSAM's defaults).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GaussNewtonParams {
    /// Iterations, tolerances, Jacobian check and time budget.
    pub common: OptimizerParams,
}

impl GaussNewtonParams {
    /// Checks every parameter; the error names it, its value and the allowed range.
    ///
    /// ```
    /// use factorgraph::{GaussNewtonParams, OptimizerParams};
    /// assert!(GaussNewtonParams::default().validate().is_ok());
    /// let bad = GaussNewtonParams { common: OptimizerParams { relative_error_tol: f64::NAN, ..Default::default() } };
    /// assert!(bad.validate().unwrap_err().to_string().contains("relative_error_tol"));
    /// ```
    pub fn validate(&self) -> Result<(), Error> {
        self.common.validate("GaussNewtonParams")
    }
}

/// Gauss-Newton: full steps `δ = −H⁻¹g`; an indefinite system is an error naming the variable.
///
/// It stops when the error changes by less than the tolerances in either direction (GTSAM also
/// stops when the error increases; a full step that overshoots is kept here, which is what lets it
/// solve the intel data set from its initial guess).
///
/// ```
/// use factorgraph::{FactorGraph, GaussNewton, NoiseModel, PriorFactor, Values, X};
/// use nalgebra::Vector2;
/// let mut g = FactorGraph::new();
/// g.add(PriorFactor::new(X(0), Vector2::new(1.0, 2.0), NoiseModel::unit(2))?)?;
/// let mut v = Values::new();
/// v.insert(X(0), Vector2::new(0.0, 0.0))?;
/// let s = GaussNewton::default().optimize(&g, &v)?;
/// assert!(s.report.final_error < 1e-20);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Default)]
pub struct GaussNewton {
    /// The parameters.
    pub params: GaussNewtonParams,
    workspace: Option<Workspace>,
    callback: Option<Callback>,
}

impl GaussNewton {
    /// With the given parameters.
    pub fn new(params: GaussNewtonParams) -> Self {
        GaussNewton { params, workspace: None, callback: None }
    }

    /// Calls `f` after every iteration (progress, traces).
    pub fn with_callback(mut self, f: impl FnMut(&IterationInfo) + Send + 'static) -> Self {
        self.callback = Some(Box::new(f));
        self
    }

    /// Optimises `graph` from `initial`.
    pub fn optimize(&mut self, graph: &FactorGraph, initial: &Values) -> Result<Solution, Error> {
        self.params.validate()?;
        let common = self.params.common;
        driver::optimize(&mut self.workspace, &mut self.callback, &common, &mut FullStep, graph, initial)
    }
}

/// Gauss-Newton's step: the full step, linearised at once at the new point.
struct FullStep;

impl Method for FullStep {
    fn iterate(&mut self, it: Iterate<'_>) -> Result<Step, Error> {
        let Iterate { ws, graph, values, candidate, offsets, times, error, iteration } = it;
        let t = Instant::now();
        ws.solve_damped(0.0, None).map_err(|key| Error::IndefiniteSystem { key })?;
        times.solve += t.elapsed();
        candidate.retract_from(values, &ws.delta, offsets);
        // Every step is taken, so each new point is linearised at once (its error comes with it)
        // and the linearisation serves the next iteration: one evaluation of the graph per step,
        // not two. A Jacobian that is not finite where the error is still ends the run at the next
        // step, not at this one (which may be the last).
        let t = Instant::now();
        let diverged = |e: Error| match e {
            Error::NonFinite(what) => Error::Diverged(format!("Gauss-Newton step {iteration}: {what}")),
            other => other,
        };
        let (new_error, linearized) = match ws.relinearize(graph, candidate) {
            Err(Error::NonFinite(_)) => (ws.error(graph, candidate).map_err(diverged)?, false),
            other => (other?, true),
        };
        times.linearize += t.elapsed();
        std::mem::swap(values, candidate);
        // Convergence on the size of the change, in either direction: unlike GTSAM, which stops
        // at the first increase, a full Gauss-Newton step may overshoot from a poor initial guess
        // and recover (intel: 3.4e6 → 9e8 → … → 107.9 in 5 steps).
        let compare = (error.max(new_error), error.min(new_error));
        Ok(Step { error: new_error, linearized, solves: 1, stop: None, compare })
    }
}
