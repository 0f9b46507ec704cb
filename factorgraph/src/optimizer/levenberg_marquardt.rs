//! Levenberg-Marquardt.

use std::time::Instant;

use super::driver::{self, Iterate, Method, Step};
use super::workspace::Workspace;
use super::{Callback, IterationInfo, MAX_TRIALS_PER_ITERATION, OptimizerParams, Solution, StopReason, param};
use crate::{Error, FactorGraph, Values};

/// Parameters of [`LevenbergMarquardt`], with GTSAM's names and defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardtParams {
    /// Outer iterations (linearisations), tolerances, Jacobian check and time budget.
    pub common: OptimizerParams,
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
        self.common.validate(o)?;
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
            common: OptimizerParams::default(),
            lambda_initial: 1e-5,
            lambda_factor: 10.0,
            lambda_upper_bound: 1e5,
            lambda_lower_bound: 0.0,
            min_model_fidelity: 1e-3,
            diagonal_damping: false,
            min_diagonal: 1e-6,
            max_diagonal: 1e32,
            use_fixed_lambda_factor: true,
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
/// use factorgraph::OptimizerParams;
/// let common = OptimizerParams { max_iterations: 20, ..Default::default() };
/// let lm = LevenbergMarquardt::new(LevenbergMarquardtParams { common, ..Default::default() });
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
    ///
    /// `&mut self`: the optimiser keeps its workspace (the ordering and the symbolic factorisation,
    /// reused when the next graph has the same structure) and calls its `FnMut` callback.
    pub fn optimize(&mut self, graph: &FactorGraph, initial: &Values) -> Result<Solution, Error> {
        let p = self.params;
        p.validate()?;
        let mut method = Damped {
            p,
            lambda: p.lambda_initial,
            nielsen_factor: 2.0,
            speculate: p.linearize_trials,
            diagonal: p.diagonal_damping.then_some((p.min_diagonal, p.max_diagonal)),
        };
        driver::optimize(&mut self.workspace, &mut self.callback, &p.common, &mut method, graph, initial)
    }
}

/// Levenberg-Marquardt's state between iterations.
struct Damped {
    p: LevenbergMarquardtParams,
    lambda: f64,
    /// Nielsen's growth factor of lambda (`use_fixed_lambda_factor = false`).
    nielsen_factor: f64,
    /// See [`LevenbergMarquardtParams::linearize_trials`]: while set, trial points are linearised.
    speculate: bool,
    /// Diagonal damping's clamp.
    diagonal: Option<(f64, f64)>,
}

/// One damped trial at the current lambda.
struct Trial {
    /// The step was accepted (the new point is in `candidate`).
    accepted: bool,
    /// The trial point was evaluated.
    tried: bool,
    /// The error at the trial point (the current error if it was not evaluated).
    error: f64,
    /// The decrease is below the relative tolerance: no smaller lambda will do better.
    stop_searching: bool,
}

impl Damped {
    /// Solves the damped system `(H + λD) δ = −g` at the current lambda and evaluates the trial
    /// point (GTSAM's `tryLambda`).
    fn try_lambda(&mut self, it: &mut Iterate<'_>) -> Result<Trial, Error> {
        let (p, error) = (&self.p, it.error);
        let ws = &mut *it.ws;
        let t = Instant::now();
        let solved = ws.solve_damped(self.lambda, self.diagonal).is_ok();
        it.times.solve += t.elapsed();
        let mut trial = Trial { accepted: false, tried: false, error, stop_searching: false };
        if !solved {
            return Ok(trial);
        }
        // Predicted decrease of the undamped model: −gᵀδ − ½δᵀHδ, and since (H + λD)δ = −g this
        // is ½(−gᵀδ + λ δᵀDδ).
        let gd: f64 = ws.g.iter().zip(&ws.delta).map(|(g, d)| g * d).sum();
        let cp = ws.pattern.col_ptr();
        let diagonal = self.diagonal;
        let dd: f64 = ws
            .delta
            .iter()
            .enumerate()
            .map(|(c, d)| d * d * diagonal.map_or(1.0, |(lo, hi)| ws.h[cp[c]].clamp(lo, hi)))
            .sum();
        let predicted = 0.5 * (-gd + self.lambda * dd);
        if predicted.is_nan() || predicted < 0.0 {
            return Ok(trial);
        }
        trial.tried = true;
        it.candidate.retract_from(it.values, &ws.delta, it.offsets);
        let t = Instant::now();
        let evaluated = if self.speculate {
            ws.swap_trial();
            let e = ws.relinearize(it.graph, it.candidate);
            it.times.linearize += t.elapsed();
            e
        } else {
            let e = ws.error(it.graph, it.candidate);
            it.times.error += t.elapsed();
            e
        };
        match evaluated {
            Ok(e) => {
                trial.error = e;
                let actual = error - e;
                trial.accepted =
                    if predicted > f64::EPSILON * error { actual / predicted > p.min_model_fidelity } else { true };
                if trial.accepted && !p.use_fixed_lambda_factor {
                    let rho = actual / predicted;
                    self.lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                    self.nielsen_factor = 2.0;
                }
                trial.stop_searching = actual.abs() < p.common.relative_error_tol * error;
            }
            // A trial point where a factor is not finite is a rejected step.
            Err(Error::NonFinite(_)) => {}
            Err(e) => return Err(e),
        }
        Ok(trial)
    }
}

impl Method for Damped {
    fn iterate(&mut self, mut it: Iterate<'_>) -> Result<Step, Error> {
        let previous = it.error;
        let (mut solves, mut gave_up, mut linearized) = (0, false, false);
        let mut error = previous;
        loop {
            solves += 1;
            let trial = self.try_lambda(&mut it)?;
            if self.speculate && trial.tried && !trial.accepted {
                // the trial linearisation is wasted: back to the one at `values`, and no more
                it.ws.swap_trial();
                self.speculate = false;
            }
            if trial.accepted {
                linearized = self.speculate;
                std::mem::swap(it.values, it.candidate);
                error = trial.error;
                if self.p.use_fixed_lambda_factor {
                    self.lambda /= self.p.lambda_factor;
                }
                // never 0 (a zero lambda cannot grow again): at least the smallest normal f64
                self.lambda = self.lambda.max(self.p.lambda_lower_bound).max(f64::MIN_POSITIVE);
                break;
            }
            if trial.stop_searching {
                break;
            }
            if self.p.use_fixed_lambda_factor {
                self.lambda *= self.p.lambda_factor;
            } else {
                self.lambda *= self.nielsen_factor;
                self.nielsen_factor *= 2.0;
            }
            if self.lambda >= self.p.lambda_upper_bound || solves >= MAX_TRIALS_PER_ITERATION {
                gave_up = true;
                break;
            }
        }
        let stop = gave_up.then_some(StopReason::LambdaUpperBound);
        Ok(Step { error, linearized, solves, stop, compare: (previous, error) })
    }

    fn lambda(&self) -> Option<f64> {
        Some(self.lambda)
    }
}
