//! Gauss-Newton.

use std::time::Instant;

use super::workspace::{Workspace, prepare};
use super::{
    Callback, IterationInfo, OptimizationReport, PhaseTimes, Solution, StopReason, check_convergence, check_tolerances,
};
use crate::jacobian::JacobianCheck;
use crate::{Error, FactorGraph, Values};

/// Parameters of [`GaussNewton`] (GTSAM's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussNewtonParams {
    /// Most iterations.
    pub max_iterations: usize,
    /// Stop when the error decreases by less than this fraction of itself.
    pub relative_error_tol: f64,
    /// Stop when the error decreases by less than this.
    pub absolute_error_tol: f64,
    /// Stop when the error is below this.
    pub error_tol: f64,
    /// Check every factor's Jacobian numerically at the first linearisation.
    pub check_jacobians: Option<JacobianCheck>,
}

impl GaussNewtonParams {
    /// Checks every parameter; the error names it, its value and the allowed range.
    ///
    /// ```
    /// use factorgraph::GaussNewtonParams;
    /// assert!(GaussNewtonParams::default().validate().is_ok());
    /// let bad = GaussNewtonParams { relative_error_tol: f64::NAN, ..Default::default() };
    /// assert!(bad.validate().unwrap_err().to_string().contains("relative_error_tol"));
    /// ```
    pub fn validate(&self) -> Result<(), Error> {
        check_tolerances("GaussNewtonParams", self.relative_error_tol, self.absolute_error_tol, self.error_tol)
    }
}

impl Default for GaussNewtonParams {
    fn default() -> Self {
        GaussNewtonParams {
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
            error_tol: 0.0,
            check_jacobians: None,
        }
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
        let start = Instant::now();
        let p = self.params;
        p.validate()?;
        let (ws, symbolic, symbolic_reused) = prepare(&mut self.workspace, graph, initial)?;
        let mut times = PhaseTimes { symbolic, ..Default::default() };
        let offsets = initial.offsets(|k| ws.ordering.offset(k));
        let mut values = initial.clone();
        let mut candidate = initial.clone();
        // Every step is taken, so each new point is linearised at once (its error comes with
        // it) and the linearisation serves the next iteration: one evaluation of the graph per
        // step, not two.
        if let Some(check) = p.check_jacobians {
            ws.check_all_jacobians(graph, &values, check)?;
        }
        let t = Instant::now();
        let initial_error = ws.relinearize(graph, &values)?;
        times.linearize += t.elapsed();
        let mut linearized = true; // ws.h, ws.g hold the linearisation at `values`
        let mut error = initial_error;
        let mut iterations = 0;
        let stop_reason = loop {
            if error <= p.error_tol {
                break StopReason::ErrorThreshold;
            }
            if iterations >= p.max_iterations {
                break StopReason::MaxIterations;
            }
            if !linearized {
                let t = Instant::now();
                ws.relinearize(graph, &values)?;
                times.linearize += t.elapsed();
            }
            let t = Instant::now();
            ws.solve_damped(0.0, None).map_err(|key| Error::IndefiniteSystem { key })?;
            times.solve += t.elapsed();
            candidate.retract_from(&values, &ws.delta, &offsets);
            let t = Instant::now();
            // a Jacobian that is not finite where the error is still ends the run at the next
            // step, not at this one (which may be the last)
            let diverged = |e: Error| match e {
                Error::NonFinite(what) => Error::Diverged(format!("Gauss-Newton step {}: {what}", iterations + 1)),
                other => other,
            };
            let new_error;
            (new_error, linearized) = match ws.relinearize(graph, &candidate) {
                Err(Error::NonFinite(_)) => (ws.error(graph, &candidate).map_err(diverged)?, false),
                other => (other?, true),
            };
            times.linearize += t.elapsed();
            std::mem::swap(&mut values, &mut candidate);
            iterations += 1;
            if let Some(cb) = self.callback.as_mut() {
                cb(&IterationInfo { iteration: iterations, error: new_error, lambda: 0.0, linear_solves: iterations });
            }
            // Convergence on the size of the change, in either direction: unlike GTSAM, which stops
            // at the first increase, a full Gauss-Newton step may overshoot from a poor initial
            // guess and recover (intel: 3.4e6 → 9e8 → … → 107.9 in 5 steps).
            let done = check_convergence(
                p.relative_error_tol,
                p.absolute_error_tol,
                p.error_tol,
                error.max(new_error),
                error.min(new_error),
            );
            error = new_error;
            if let Some(r) = done {
                break r;
            }
        };
        times.total = start.elapsed();
        let report = OptimizationReport {
            iterations,
            linear_solves: iterations,
            initial_error,
            final_error: error,
            stop_reason,
            lambda: 0.0,
            times,
            symbolic_reused,
        };
        Ok(Solution { values, report })
    }
}
