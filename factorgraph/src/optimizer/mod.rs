//! Gauss-Newton, Levenberg-Marquardt and Powell's dogleg with GTSAM's parameters and semantics,
//! and marginal covariances.
//!
//! The three share one loop (`driver`: linearise, step, test convergence, GTSAM's
//! `defaultOptimize`) and its parameters ([`OptimizerParams`], GTSAM's
//! `NonlinearOptimizerParams`); each method writes only its step from one linearisation.
//!
//! Every optimiser keeps a [`Workspace`] (ordering, Hessian pattern, symbolic Cholesky and every
//! buffer) between calls: optimising a graph of the same structure again, as a receding-horizon
//! planner does, skips the symbolic analysis. Inside the iteration loop nothing is allocated.

use std::time::Duration;

use crate::jacobian::JacobianCheck;
use crate::noise::in_range;
use crate::{Error, Values};

mod dogleg;
mod driver;
mod gauss_newton;
mod levenberg_marquardt;
mod marginals;
mod workspace;

pub(crate) use dogleg::dogleg_point;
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
    /// The time budget ([`OptimizerParams::time_budget`]) ran out before an iteration.
    TimeBudget,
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
    /// Final lambda (Levenberg-Marquardt only).
    pub lambda: Option<f64>,
    /// Final trust-region radius Δ (Dogleg only).
    pub trust_radius: Option<f64>,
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
    /// Lambda after the iteration (Levenberg-Marquardt only).
    pub lambda: Option<f64>,
    /// The trust-region radius Δ after the iteration (Dogleg only).
    pub trust_radius: Option<f64>,
    /// Linear solves so far.
    pub linear_solves: usize,
}

/// The parameters every optimiser shares, with GTSAM's names and defaults
/// (`NonlinearOptimizerParams`), in each method's parameters as `common`.
///
/// ```
/// use factorgraph::{LevenbergMarquardtParams, OptimizerParams};
/// let common = OptimizerParams { max_iterations: 20, time_budget: Some(std::time::Duration::from_millis(5)), ..Default::default() };
/// let p = LevenbergMarquardtParams { common, ..Default::default() };
/// assert!(p.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerParams {
    /// Most outer iterations (linearisations).
    pub max_iterations: usize,
    /// Stop when the error decreases by less than this fraction of itself.
    pub relative_error_tol: f64,
    /// Stop when the error decreases by less than this.
    pub absolute_error_tol: f64,
    /// Stop when the error is below this.
    pub error_tol: f64,
    /// Check every factor's Jacobian numerically at the first linearisation.
    pub check_jacobians: Option<JacobianCheck>,
    /// Start no iteration once this much time has passed ([`StopReason::TimeBudget`]; `None`: no
    /// limit). The answer then depends on the machine's speed.
    pub time_budget: Option<Duration>,
}

impl Default for OptimizerParams {
    fn default() -> Self {
        OptimizerParams {
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
            error_tol: 0.0,
            check_jacobians: None,
            time_budget: None,
        }
    }
}

impl OptimizerParams {
    /// The tolerances are finite and not negative; the error names `owner`'s field.
    pub(crate) fn validate(&self, owner: &str) -> Result<(), Error> {
        for (name, v) in [
            ("relative_error_tol", self.relative_error_tol),
            ("absolute_error_tol", self.absolute_error_tol),
            ("error_tol", self.error_tol),
        ] {
            param(owner, name, v, (0.0, f64::MAX))?;
        }
        Ok(())
    }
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

/// Most linear solves Levenberg-Marquardt tries at one linearisation before it gives up (as if
/// lambda had reached its upper bound): a guard, far above what valid parameters can reach.
const MAX_TRIALS_PER_ITERATION: usize = 10_000;
