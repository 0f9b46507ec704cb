//! Levenberg-Marquardt.

use std::time::Instant;

use super::workspace::{Workspace, prepare};
use super::{
    Callback, IterationInfo, MAX_TRIALS_PER_ITERATION, OptimizationReport, PhaseTimes, Solution, StopReason,
    check_convergence, check_tolerances, param,
};
use crate::jacobian::JacobianCheck;
use crate::{Error, FactorGraph, Values};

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
