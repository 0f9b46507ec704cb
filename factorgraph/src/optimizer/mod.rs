//! Gauss-Newton, Levenberg-Marquardt and Powell's dogleg with GTSAM's parameters and semantics,
//! and marginal covariances.
//!
//! Every optimiser keeps a [`Workspace`] (ordering, Hessian pattern, symbolic Cholesky and every
//! buffer) between calls: optimising a graph of the same structure again, as a receding-horizon
//! planner does, skips the symbolic analysis. Inside the iteration loop nothing is allocated.

use std::time::Duration;

use crate::noise::in_range;
use crate::{Error, Values};

mod dogleg;
mod gauss_newton;
mod levenberg_marquardt;
mod marginals;
mod workspace;

pub use dogleg::{Dogleg, DoglegParams};
pub use gauss_newton::{GaussNewton, GaussNewtonParams};
pub use levenberg_marquardt::{LevenbergMarquardt, LevenbergMarquardtParams};
pub use marginals::Marginals;
pub use workspace::Workspace;

/// Why an optimisation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The error fell below `error_tol`.
    ErrorThreshold,
    /// The error decreased by less than `absolute_error_tol`.
    AbsoluteDecrease,
    /// The error decreased by less than `relative_error_tol` times itself.
    RelativeDecrease,
    /// `max_iterations` were done.
    MaxIterations,
    /// Levenberg-Marquardt raised lambda past its upper bound without finding a better point.
    LambdaUpperBound,
    /// Dogleg shrank its trust region to `delta_min` without finding a better point.
    TrustRegionCollapsed,
}

impl StopReason {
    /// Whether this counts as convergence (a tolerance was met).
    pub fn converged(self) -> bool {
        matches!(self, StopReason::ErrorThreshold | StopReason::AbsoluteDecrease | StopReason::RelativeDecrease)
    }
}

/// Time spent in each phase of an optimisation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Ordering, Hessian pattern and symbolic Cholesky (zero when reused).
    pub symbolic: Duration,
    /// Evaluating factors and Jacobians and assembling the normal equations.
    pub linearize: Duration,
    /// Numeric factorisations and triangular solves.
    pub solve: Duration,
    /// Evaluating the error at trial points.
    pub error: Duration,
    /// Everything.
    pub total: Duration,
}

/// What an optimisation did.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizationReport {
    /// Outer iterations (linearisations), as GTSAM counts them.
    pub iterations: usize,
    /// Linear systems solved (more than `iterations` when Levenberg-Marquardt rejects steps).
    pub linear_solves: usize,
    /// Error at the initial values.
    pub initial_error: f64,
    /// Error at the returned values.
    pub final_error: f64,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Final lambda (Levenberg-Marquardt; zero for Gauss-Newton).
    pub lambda: f64,
    /// Time per phase.
    pub times: PhaseTimes,
    /// Whether the symbolic analysis of an earlier call on a graph of the same structure was reused.
    pub symbolic_reused: bool,
}

/// The optimised values and the report.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The values at the end.
    pub values: Values,
    /// What happened.
    pub report: OptimizationReport,
}

/// Passed to the per-iteration callback after each outer iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationInfo {
    /// 1 for the first iteration.
    pub iteration: usize,
    /// Error after the iteration.
    pub error: f64,
    /// Lambda after the iteration (zero for Gauss-Newton).
    pub lambda: f64,
    /// Linear solves so far.
    pub linear_solves: usize,
}

type Callback = Box<dyn FnMut(&IterationInfo) + Send>;

/// GTSAM's convergence test between two successive errors.
fn check_convergence(rel: f64, abs: f64, err_tol: f64, current: f64, new: f64) -> Option<StopReason> {
    if new <= err_tol {
        return Some(StopReason::ErrorThreshold);
    }
    let dec = current - new;
    if dec <= abs {
        return Some(StopReason::AbsoluteDecrease);
    }
    if dec / current <= rel {
        return Some(StopReason::RelativeDecrease);
    }
    None
}

/// `v` must lie in `[lo, hi]` (so be finite); the error names the parameter.
fn param(owner: &str, name: &str, v: f64, range: (f64, f64)) -> Result<(), Error> {
    in_range(|| format!("{owner}.{name}"), v, range).map(|_| ())
}

/// The tolerances shared by both optimisers: finite and not negative.
fn check_tolerances(owner: &str, rel: f64, abs: f64, err: f64) -> Result<(), Error> {
    for (name, v) in [("relative_error_tol", rel), ("absolute_error_tol", abs), ("error_tol", err)] {
        param(owner, name, v, (0.0, f64::MAX))?;
    }
    Ok(())
}

/// Most linear solves Levenberg-Marquardt tries at one linearisation before it gives up (as if
/// lambda had reached its upper bound): a guard, far above what valid parameters can reach.
const MAX_TRIALS_PER_ITERATION: usize = 10_000;
