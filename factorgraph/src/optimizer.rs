//! Gauss-Newton and Levenberg-Marquardt with GTSAM's parameters and semantics, and marginal
//! covariances.
//!
//! Both optimisers keep a [`Workspace`] (ordering, Hessian pattern, symbolic Cholesky and every
//! buffer) between calls: optimising a graph of the same structure again, as a receding-horizon
//! planner does, skips the symbolic analysis. Inside the iteration loop nothing is allocated.

use std::time::{Duration, Instant};

use crate::graph::{check_finite, check_loss, factor_loss, finite_total};
use crate::jacobian::{JacobianCheck, check_jacobians_with};
use crate::linear::{HessianPattern, Ordering, SparseCholesky};
use crate::noise::in_range;
use crate::{Error, Factor, FactorGraph, Key, Values};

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

/// Everything an optimiser needs for one graph structure, allocated once.
pub struct Workspace {
    signature: Vec<(Key, usize)>,
    factor_rows: Vec<usize>,
    factor_cols: Vec<usize>,
    ordering: Ordering,
    pattern: HessianPattern,
    cholesky: SparseCholesky,
    h: Vec<f64>,
    g: Vec<f64>,
    /// A second `H`, `g` for LM's linearisation at a trial point, swapped in when it is accepted.
    h_trial: Vec<f64>,
    g_trial: Vec<f64>,
    damped: Vec<f64>,
    delta: Vec<f64>,
    e: Vec<f64>,
    jac: Vec<f64>,
    active_rows: Vec<usize>,
    /// Per factor, where its whitened Jacobian is kept in `constant_jac` if it is constant
    /// ([`Factor::constant_jacobian`] without a robust kernel), and the `JᵀJ` of all of them.
    constant_at: Vec<Option<usize>>,
    constant_jac: Vec<f64>,
    constant_h: Vec<f64>,
    /// Whether `constant_jac` and `constant_h` hold this optimisation's values.
    constants_cached: bool,
}

fn signature(graph: &FactorGraph, values: &Values) -> Result<Vec<(Key, usize)>, Error> {
    let mut s = Vec::new();
    for f in graph.factors() {
        for &k in f.keys() {
            s.push((k, values.dim(k)?));
        }
        s.push((Key(u64::MAX), f.residual_dim()));
    }
    Ok(s)
}

impl Workspace {
    /// Builds the ordering (ascending keys), pattern and symbolic Cholesky of `graph` at `values`.
    pub fn new(graph: &FactorGraph, values: &Values) -> Result<Workspace, Error> {
        if graph.is_empty() {
            return Err(Error::InvalidProblem("the graph has no factors".into()));
        }
        let ordering = Ordering::from_keys(&graph.keys(), values)?;
        let pattern = HessianPattern::new(graph.factors(), &ordering)?;
        let cholesky = SparseCholesky::analyze(&pattern, &ordering)?;
        let (m, n) = pattern.max_factor_shape();
        let dim = pattern.dim();
        let factor_cols: Vec<usize> = graph.factors().iter().map(|f| jac_cols(f.as_ref(), &ordering)).collect();
        let mut constant_at = Vec::with_capacity(graph.len());
        let mut constant_len = 0;
        for (f, &cols) in graph.factors().iter().zip(&factor_cols) {
            let constant = f.constant_jacobian() && !f.noise_model().is_robust();
            constant_at.push(constant.then_some(constant_len));
            if constant {
                constant_len += f.residual_dim() * cols;
            }
        }
        Ok(Workspace {
            signature: signature(graph, values)?,
            factor_rows: graph.factors().iter().map(|f| f.residual_dim()).collect(),
            factor_cols,
            h: vec![0.0; pattern.nnz()],
            damped: vec![0.0; pattern.nnz()],
            g: vec![0.0; dim],
            h_trial: vec![0.0; pattern.nnz()],
            g_trial: vec![0.0; dim],
            delta: vec![0.0; dim],
            e: vec![0.0; m],
            jac: vec![0.0; m * n],
            active_rows: Vec::with_capacity(m),
            constant_at,
            constant_jac: vec![0.0; constant_len],
            constant_h: vec![0.0; pattern.nnz()],
            constants_cached: false,
            ordering,
            pattern,
            cholesky,
        })
    }

    /// Whether this workspace fits `graph` at `values` (same factors on the same keys and dims).
    pub fn fits(&self, graph: &FactorGraph, values: &Values) -> bool {
        signature(graph, values).is_ok_and(|s| s == self.signature)
    }

    /// The variable ordering.
    pub fn ordering(&self) -> &Ordering {
        &self.ordering
    }

    /// Stored entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.cholesky.factor_nnz()
    }

    /// The total error at `values`, without allocating.
    pub fn error(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        let mut total = 0.0;
        for (i, f) in graph.factors().iter().enumerate() {
            total += factor_loss(i, f.as_ref(), values, &mut self.e[..self.factor_rows[i]])?;
        }
        finite_total(total)
    }

    /// Assembles `H = AᵀA` and `g = Aᵀb` at `values`; returns the error there.
    pub fn linearize(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        self.constants_cached = false;
        self.relinearize(graph, values)
    }

    /// [`linearize`](Workspace::linearize) within one optimisation of one graph: factors with a
    /// constant Jacobian added their `JᵀJ` at the first call (kept in `constant_h`) and now add only
    /// `Jᵀe`.
    fn relinearize(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        let cached = self.constants_cached;
        if cached {
            self.h.copy_from_slice(&self.constant_h);
        } else {
            self.h.fill(0.0);
            self.constant_h.fill(0.0);
        }
        self.g.fill(0.0);
        let mut total = 0.0;
        for (i, f) in graph.factors().iter().enumerate() {
            let m = self.factor_rows[i];
            let n = self.factor_cols[i];
            let e = &mut self.e[..m];
            if let (Some(at), true) = (self.constant_at[i], cached) {
                total += factor_loss(i, f.as_ref(), values, e)?;
                self.pattern.scatter_gradient(i, m, e, &self.constant_jac[at..at + m * n], &mut self.g);
                continue;
            }
            let jac = &mut self.jac[..m * n];
            jac.fill(0.0);
            f.evaluate(values, e, Some(jac))?;
            check_finite(i, f.as_ref(), e, jac)?;
            total += check_loss(i, f.as_ref(), f.noise_model().whiten_system(e, jac))?;
            if let Some(at) = self.constant_at[i] {
                self.constant_jac[at..at + m * n].copy_from_slice(jac);
                self.pattern.scatter(i, m, e, jac, &mut self.constant_h, &mut self.g);
                continue;
            }
            let m = drop_zero_rows(m, n, e, jac, &mut self.active_rows);
            if m > 0 {
                self.pattern.scatter(i, m, &e[..m], &jac[..m * n], &mut self.h, &mut self.g);
            }
        }
        if !cached {
            self.h.iter_mut().zip(&self.constant_h).for_each(|(h, c)| *h += c);
            self.constants_cached = true;
        }
        finite_total(total)
    }

    /// Exchanges the linearisation with the trial one (see [`LevenbergMarquardt::optimize`]).
    fn swap_trial(&mut self) {
        std::mem::swap(&mut self.h, &mut self.h_trial);
        std::mem::swap(&mut self.g, &mut self.g_trial);
    }

    /// Factorises `H + λ D` (`D = I`, or `diag(H)` clamped to `[min_diag, max_diag]`) and solves for
    /// the step `δ = −(H + λD)⁻¹ g` into `self.delta`. `Err(key)` on a non-positive pivot.
    fn solve_damped(&mut self, lambda: f64, diagonal: Option<(f64, f64)>) -> Result<(), Key> {
        self.damped.copy_from_slice(&self.h);
        if lambda > 0.0 {
            let cp = self.pattern.col_ptr();
            for &p in &cp[..self.g.len()] {
                let d = match diagonal {
                    Some((lo, hi)) => self.h[p].clamp(lo, hi),
                    None => 1.0,
                };
                self.damped[p] += lambda * d;
            }
        }
        if let Err(col) = self.cholesky.factorize(&self.pattern, &self.damped) {
            return Err(self.ordering.key_of_column(col).unwrap_or(Key(col as u64)));
        }
        for (d, g) in self.delta.iter_mut().zip(&self.g) {
            *d = -g;
        }
        // ok-ish: the workspace was reserved for one right-hand side in `analyze`, so this only fails
        // on allocation failure, which we report as an indefinite system at the first key.
        self.cholesky.solve_in_place(&mut self.delta, 1).map_err(|_| self.ordering.keys()[0])
    }

    fn check_all_jacobians(&self, graph: &FactorGraph, values: &Values, check: JacobianCheck) -> Result<(), Error> {
        for f in graph.factors() {
            check_jacobians_with(f.as_ref(), values, check)?;
        }
        Ok(())
    }
}

/// Moves the rows of the column-major `m × n` Jacobian that are not all zero (and their errors) to
/// the top, keeping their order, and returns how many there are: a zero row adds nothing to `JᵀJ`
/// or `Jᵀe`, and a hinge (obstacle) factor's rows are zero wherever it is inactive, which on a
/// plan is most of them. `rows` is scratch.
fn drop_zero_rows(m: usize, n: usize, e: &mut [f64], jac: &mut [f64], rows: &mut Vec<usize>) -> usize {
    rows.clear();
    rows.extend((0..m).filter(|&r| (0..n).any(|c| jac[c * m + r] != 0.0)));
    let active = rows.len();
    if active == m || active == 0 {
        return active;
    }
    for (k, &r) in rows.iter().enumerate() {
        e[k] = e[r];
    }
    // each column to stride `active`, in order: a write never passes a read still to come
    for c in 0..n {
        for (k, &r) in rows.iter().enumerate() {
            jac[c * active + k] = jac[c * m + r];
        }
    }
    active
}

fn jac_cols(f: &dyn Factor, ordering: &Ordering) -> usize {
    f.keys().iter().map(|k| ordering.position(*k).map_or(0, |p| ordering.dim_at(p))).sum()
}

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

fn prepare<'a>(
    slot: &'a mut Option<Workspace>,
    graph: &FactorGraph,
    values: &Values,
) -> Result<(&'a mut Workspace, Duration, bool), Error> {
    if !values.is_finite() {
        return Err(Error::NonFinite("a value of the initial estimate".into()));
    }
    let t = Instant::now();
    let reused = slot.as_ref().is_some_and(|w| w.fits(graph, values));
    if !reused {
        *slot = Some(Workspace::new(graph, values)?);
    }
    let elapsed = t.elapsed();
    let ws = slot.as_mut().ok_or_else(|| Error::InvalidProblem("internal: no workspace".into()))?;
    // the graph may hold other factors of the same shape (a new time step): linearise them afresh
    ws.constants_cached = false;
    Ok((ws, elapsed, reused))
}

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

/// Parameters of [`LevenbergMarquardt`], with GTSAM's names and defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardtParams {
    /// Most outer iterations.
    pub max_iterations: usize,
    /// Stop when the error decreases by less than this fraction of itself.
    pub relative_error_tol: f64,
    /// Stop when the error decreases by less than this.
    pub absolute_error_tol: f64,
    /// Stop when the error is below this.
    pub error_tol: f64,
    /// Initial damping.
    pub lambda_initial: f64,
    /// Factor by which lambda grows on a rejected step and shrinks on an accepted one.
    pub lambda_factor: f64,
    /// Give up when lambda reaches this.
    pub lambda_upper_bound: f64,
    /// Lambda never goes below this.
    pub lambda_lower_bound: f64,
    /// A step is accepted when actual / predicted decrease exceeds this.
    pub min_model_fidelity: f64,
    /// Damp with `diag(H)` (clamped to `[min_diagonal, max_diagonal]`) instead of the identity.
    pub diagonal_damping: bool,
    /// Lower clamp of the diagonal in diagonal damping.
    pub min_diagonal: f64,
    /// Upper clamp of the diagonal in diagonal damping.
    pub max_diagonal: f64,
    /// `true`: multiply/divide lambda by `lambda_factor`; `false`: Nielsen's update from the
    /// model fidelity.
    pub use_fixed_lambda_factor: bool,
    /// Check every factor's Jacobian numerically at the first linearisation.
    pub check_jacobians: Option<JacobianCheck>,
    /// While every step has been accepted, linearise each trial point instead of only evaluating
    /// its error: an accepted trial's linearisation serves the next iteration (one evaluation of
    /// the graph per step instead of two); the first rejected step, whose Jacobians are wasted,
    /// ends it for the rest of the optimisation. The iterates are the same either way.
    pub linearize_trials: bool,
}

impl LevenbergMarquardtParams {
    /// Checks every parameter; the error names it, its value and the allowed range. Lambda must
    /// start positive and below its upper bound and grow by a factor above one on a rejected step,
    /// or the search for an acceptable step would never end (λ = 0 stays 0 however often it is
    /// multiplied).
    ///
    /// ```
    /// use factorgraph::LevenbergMarquardtParams;
    /// assert!(LevenbergMarquardtParams::default().validate().is_ok());
    /// let bad = LevenbergMarquardtParams { lambda_initial: 0.0, ..Default::default() };
    /// let e = bad.validate().unwrap_err().to_string();
    /// assert!(e.contains("lambda_initial = 0") && e.contains("allowed range"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<(), Error> {
        let o = "LevenbergMarquardtParams";
        check_tolerances(o, self.relative_error_tol, self.absolute_error_tol, self.error_tol)?;
        let positive_up_to = |name: &str, v: f64, hi: f64| {
            if v > 0.0 && v <= hi {
                Ok(())
            } else {
                Err(Error::OutOfRange {
                    what: format!("{o}.{name}"),
                    value: v,
                    allowed: format!("(0, {}]", crate::noise::number(hi)),
                })
            }
        };
        positive_up_to("lambda_upper_bound", self.lambda_upper_bound, 1e300)?;
        positive_up_to("lambda_initial", self.lambda_initial, self.lambda_upper_bound)?;
        param(o, "lambda_lower_bound", self.lambda_lower_bound, (0.0, self.lambda_initial))?;
        if !(self.lambda_factor > 1.0 && self.lambda_factor <= 1e6) {
            return Err(Error::OutOfRange {
                what: format!("{o}.lambda_factor"),
                value: self.lambda_factor,
                allowed: "(1, 1e6]".into(),
            });
        }
        if !(self.min_model_fidelity >= 0.0 && self.min_model_fidelity < 1.0) {
            return Err(Error::OutOfRange {
                what: format!("{o}.min_model_fidelity"),
                value: self.min_model_fidelity,
                allowed: "[0, 1)".into(),
            });
        }
        positive_up_to("max_diagonal", self.max_diagonal, f64::MAX)?;
        positive_up_to("min_diagonal", self.min_diagonal, self.max_diagonal)?;
        Ok(())
    }
}

impl Default for LevenbergMarquardtParams {
    fn default() -> Self {
        LevenbergMarquardtParams {
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
            error_tol: 0.0,
            lambda_initial: 1e-5,
            lambda_factor: 10.0,
            lambda_upper_bound: 1e5,
            lambda_lower_bound: 0.0,
            min_model_fidelity: 1e-3,
            diagonal_damping: false,
            min_diagonal: 1e-6,
            max_diagonal: 1e32,
            use_fixed_lambda_factor: true,
            check_jacobians: None,
            linearize_trials: true,
        }
    }
}

/// Levenberg-Marquardt as in GTSAM: at each linearisation, try `(H + λD) δ = −g`; accept when the
/// model fidelity (actual over predicted decrease) exceeds `min_model_fidelity` and decrease λ,
/// otherwise (or when the system is not positive definite) increase λ and retry, up to
/// `lambda_upper_bound`.
///
/// ```
/// use factorgraph::{LevenbergMarquardt, LevenbergMarquardtParams};
/// let lm = LevenbergMarquardt::new(LevenbergMarquardtParams { max_iterations: 20, ..Default::default() });
/// ```
#[derive(Default)]
pub struct LevenbergMarquardt {
    /// The parameters.
    pub params: LevenbergMarquardtParams,
    workspace: Option<Workspace>,
    callback: Option<Callback>,
}

impl LevenbergMarquardt {
    /// With the given parameters.
    pub fn new(params: LevenbergMarquardtParams) -> Self {
        LevenbergMarquardt { params, workspace: None, callback: None }
    }

    /// Calls `f` after every outer iteration (progress, traces).
    pub fn with_callback(mut self, f: impl FnMut(&IterationInfo) + Send + 'static) -> Self {
        self.callback = Some(Box::new(f));
        self
    }

    /// The workspace of the last optimisation (ordering, fill-in), if any.
    pub fn workspace(&self) -> Option<&Workspace> {
        self.workspace.as_ref()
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
        // see `linearize_trials`: while `speculate`, trial points are linearised
        let mut speculate = p.linearize_trials;
        if let Some(check) = p.check_jacobians {
            ws.check_all_jacobians(graph, &values, check)?;
        }
        let t = Instant::now();
        let initial_error = ws.relinearize(graph, &values)?;
        let mut linearized = true; // ws.h, ws.g hold the linearisation at `values`
        times.linearize += t.elapsed();
        let mut error = initial_error;
        let mut lambda = p.lambda_initial;
        let mut nielsen_factor = 2.0;
        let diagonal = p.diagonal_damping.then_some((p.min_diagonal, p.max_diagonal));
        let (mut iterations, mut solves) = (0, 0);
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
            linearized = false;
            let mut gave_up = false;
            let previous = error;
            let mut trials = 0;
            loop {
                trials += 1;
                let t = Instant::now();
                let solved = ws.solve_damped(lambda, diagonal).is_ok();
                times.solve += t.elapsed();
                solves += 1;
                let (mut step_ok, mut stop_searching) = (false, false);
                let mut tried = false; // whether the trial point was evaluated
                let mut new_error = error;
                if solved {
                    // Predicted decrease of the undamped model: −gᵀδ − ½δᵀHδ, and since
                    // (H + λD)δ = −g this is ½(−gᵀδ + λ δᵀDδ).
                    let gd: f64 = ws.g.iter().zip(&ws.delta).map(|(g, d)| g * d).sum();
                    let cp = ws.pattern.col_ptr();
                    let dd: f64 = ws
                        .delta
                        .iter()
                        .enumerate()
                        .map(|(c, d)| d * d * diagonal.map_or(1.0, |(lo, hi)| ws.h[cp[c]].clamp(lo, hi)))
                        .sum();
                    let predicted = 0.5 * (-gd + lambda * dd);
                    if predicted >= 0.0 {
                        tried = true;
                        candidate.retract_from(&values, &ws.delta, &offsets);
                        let t = Instant::now();
                        let trial = if speculate {
                            ws.swap_trial();
                            let trial = ws.relinearize(graph, &candidate);
                            times.linearize += t.elapsed();
                            trial
                        } else {
                            let trial = ws.error(graph, &candidate);
                            times.error += t.elapsed();
                            trial
                        };
                        match trial {
                            Ok(e) => {
                                new_error = e;
                                let actual = error - e;
                                step_ok = if predicted > f64::EPSILON * error {
                                    actual / predicted > p.min_model_fidelity
                                } else {
                                    true
                                };
                                if step_ok && p.use_fixed_lambda_factor {
                                    // accepted below
                                } else if step_ok {
                                    let rho = actual / predicted;
                                    lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                                    nielsen_factor = 2.0;
                                }
                                if actual.abs() < p.relative_error_tol * error {
                                    stop_searching = true;
                                }
                            }
                            // A trial point where a factor is not finite is a rejected step.
                            Err(Error::NonFinite(_)) => {}
                            Err(e) => return Err(e),
                        }
                    }
                }
                if speculate && tried && !step_ok {
                    // the trial linearisation is wasted: back to the one at `values`, and no more
                    ws.swap_trial();
                    speculate = false;
                }
                if step_ok {
                    linearized = speculate;
                    std::mem::swap(&mut values, &mut candidate);
                    error = new_error;
                    if p.use_fixed_lambda_factor {
                        lambda /= p.lambda_factor;
                    }
                    // never 0 (a zero lambda cannot grow again): at least the smallest normal f64
                    lambda = lambda.max(p.lambda_lower_bound).max(f64::MIN_POSITIVE);
                    break;
                }
                if stop_searching {
                    break;
                }
                if p.use_fixed_lambda_factor {
                    lambda *= p.lambda_factor;
                } else {
                    lambda *= nielsen_factor;
                    nielsen_factor *= 2.0;
                }
                if lambda >= p.lambda_upper_bound || trials >= MAX_TRIALS_PER_ITERATION {
                    gave_up = true;
                    break;
                }
            }
            iterations += 1;
            if let Some(cb) = self.callback.as_mut() {
                cb(&IterationInfo { iteration: iterations, error, lambda, linear_solves: solves });
            }
            if gave_up {
                break StopReason::LambdaUpperBound;
            }
            if let Some(r) = check_convergence(p.relative_error_tol, p.absolute_error_tol, p.error_tol, previous, error)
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
            lambda,
            times,
            symbolic_reused,
        };
        Ok(Solution { values, report })
    }
}

/// Marginal covariances at a point: blocks of `H⁻¹` from one sparse Cholesky of the undamped
/// normal equations (GTSAM's `Marginals`).
///
/// ```
/// use factorgraph::{FactorGraph, Marginals, NoiseModel, PriorFactor, Values, X};
/// use nalgebra::Vector2;
/// let mut g = FactorGraph::new();
/// g.add(PriorFactor::new(X(0), Vector2::new(1.0, 2.0), NoiseModel::diagonal(&[0.5, 2.0])?)?)?;
/// let mut v = Values::new();
/// v.insert(X(0), Vector2::new(1.0, 2.0))?;
/// let mut m = Marginals::new(&g, &v)?;
/// let c = m.covariance(X(0))?;
/// assert!((c[(0, 0)] - 0.25).abs() < 1e-12 && (c[(1, 1)] - 4.0).abs() < 1e-12);
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct Marginals {
    ws: Workspace,
}

impl Marginals {
    /// Linearises `graph` at `values` and factorises the information matrix.
    pub fn new(graph: &FactorGraph, values: &Values) -> Result<Marginals, Error> {
        let mut ws = Workspace::new(graph, values)?;
        ws.linearize(graph, values)?;
        ws.damped.copy_from_slice(&ws.h);
        if let Err(col) = ws.cholesky.factorize(&ws.pattern, &ws.damped) {
            return Err(Error::IndefiniteSystem { key: ws.ordering.key_of_column(col).unwrap_or(Key(col as u64)) });
        }
        Ok(Marginals { ws })
    }

    /// The marginal covariance of one variable (in its tangent space).
    pub fn covariance(&mut self, key: Key) -> Result<nalgebra::DMatrix<f64>, Error> {
        self.joint_covariance(&[key])
    }

    /// The joint marginal covariance of several variables, blocks in the order given.
    pub fn joint_covariance(&mut self, keys: &[Key]) -> Result<nalgebra::DMatrix<f64>, Error> {
        let o = &self.ws.ordering;
        let mut cols = Vec::new();
        for &k in keys {
            let p = o.position(k).ok_or(Error::MissingKey(k))?;
            cols.extend(o.offset_at(p)..o.offset_at(p) + o.dim_at(p));
        }
        let n = o.total_dim();
        let mut rhs = vec![0.0; n * cols.len()];
        for (j, &c) in cols.iter().enumerate() {
            rhs[j * n + c] = 1.0;
        }
        self.ws.cholesky.solve_in_place(&mut rhs, cols.len())?;
        let k = cols.len();
        Ok(nalgebra::DMatrix::from_fn(k, k, |r, c| rhs[c * n + cols[r]]))
    }
}

#[cfg(test)]
mod tests {
    use super::drop_zero_rows;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    proptest! {
        /// Dropping the zero rows keeps `JᵀJ` and `Jᵀe` (and compacts the rest in order).
        #[test]
        fn dropping_zero_rows_keeps_the_normal_equations(
            (m, n, values, zero) in (1usize..9, 1usize..9).prop_flat_map(|(m, n)| {
                (Just(m), Just(n), proptest::collection::vec(-3.0f64..3.0, m * n + m), proptest::collection::vec(proptest::bool::ANY, m))
            })
        ) {
            let mut jac = values[..m * n].to_vec();
            let mut e = values[m * n..].to_vec();
            for (r, &z) in zero.iter().enumerate() {
                if z {
                    (0..n).for_each(|c| jac[c * m + r] = 0.0);
                }
            }
            let full = DMatrix::from_column_slice(m, n, &jac);
            let (h, g) = (full.transpose() * &full, full.transpose() * DMatrix::from_column_slice(m, 1, &e));
            let mut rows = Vec::new();
            let k = drop_zero_rows(m, n, &mut e, &mut jac, &mut rows);
            prop_assert_eq!(k, zero.iter().filter(|&&z| !z).count());
            let kept = DMatrix::from_column_slice(k, n, &jac[..k * n]);
            let (h2, g2) = (kept.transpose() * &kept, kept.transpose() * DMatrix::from_column_slice(k, 1, &e[..k]));
            prop_assert!((h - h2).abs().max() < 1e-12 && (g - g2).abs().max() < 1e-12);
        }
    }
}
