//! Powell's dogleg, a trust-region method, with GTSAM's parameters and trust-region updates
//! (`DoglegOptimizerImpl::Iterate` in mode `ONE_STEP_PER_ITERATION`, as `DoglegOptimizer` runs it).

use std::time::Instant;

use super::workspace::prepare;
use super::{
    Callback, IterationInfo, MAX_TRIALS_PER_ITERATION, OptimizationReport, PhaseTimes, Solution, StopReason,
    check_convergence, check_tolerances, param,
};
use crate::jacobian::JacobianCheck;
use crate::linear::dot;
use crate::{Error, FactorGraph, Values};

/// Parameters of [`Dogleg`], with GTSAM's names and defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoglegParams {
    /// Most outer iterations (linearisations).
    pub max_iterations: usize,
    /// Stop when the error decreases by less than this fraction of itself.
    pub relative_error_tol: f64,
    /// Stop when the error decreases by less than this.
    pub absolute_error_tol: f64,
    /// Stop when the error is below this.
    pub error_tol: f64,
    /// The initial trust-region radius Δ, in the (unscaled) tangent coordinates.
    pub delta_initial: f64,
    /// Δ is not halved below this (GTSAM's fixed 1e-5): a step that increases the error at this
    /// radius ends the optimisation with [`StopReason::TrustRegionCollapsed`].
    pub delta_min: f64,
    /// Check every factor's Jacobian numerically at the first linearisation.
    pub check_jacobians: Option<JacobianCheck>,
}

impl Default for DoglegParams {
    fn default() -> Self {
        DoglegParams {
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
            error_tol: 0.0,
            delta_initial: 1.0,
            delta_min: 1e-5,
            check_jacobians: None,
        }
    }
}

impl DoglegParams {
    /// Checks every parameter; the error names it, its value and the allowed range.
    ///
    /// ```
    /// use factorgraph::DoglegParams;
    /// assert!(DoglegParams::default().validate().is_ok());
    /// let e = DoglegParams { delta_initial: 0.0, ..Default::default() }.validate().unwrap_err();
    /// assert!(e.to_string().contains("delta_initial"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<(), Error> {
        let o = "DoglegParams";
        check_tolerances(o, self.relative_error_tol, self.absolute_error_tol, self.error_tol)?;
        param(o, "delta_min", self.delta_min, (1e-300, 1e300))?;
        param(o, "delta_initial", self.delta_initial, (self.delta_min, 1e300))?;
        Ok(())
    }
}

/// Powell's dogleg. At each linearisation it computes the Gauss-Newton step `δn = −H⁻¹g` (one
/// factorisation) and the steepest-descent (Cauchy) point `δu = −(gᵀg / gᵀHg) g`, and takes the
/// point of the dogleg path `0 → δu → δn` at distance Δ (or `δn` if it is inside). The ratio ρ of
/// actual to predicted decrease then updates Δ as GTSAM's `DoglegOptimizer` does, one step per
/// iteration: ρ ≥ 0.75 grows it to `max(Δ, 3‖δ‖)`; 0.25 ≤ ρ < 0.75 keeps it; 0 ≤ ρ < 0.25 halves
/// it (each of these takes the step); ρ < 0 halves it and tries again from the same
/// linearisation. Two departures from GTSAM: a step that increases the error is never taken (GTSAM
/// takes it once Δ is at its minimum; here the run stops with
/// [`StopReason::TrustRegionCollapsed`]), and a system that is not positive definite falls back to
/// the Cauchy point instead of failing (GTSAM throws on intel's initial guess; this converges).
///
/// Where Levenberg-Marquardt refactorises for every λ it tries, dogleg factorises once per
/// linearisation, and its steps stay inside a region where the linear model was trusted: from
/// intel's poor initial guess, where LM stalls, it converges.
///
/// ```
/// use factorgraph::{Dogleg, FactorGraph, NoiseModel, Pose2, PriorFactor, BetweenFactor, Values, X};
/// let mut g = FactorGraph::new();
/// g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
/// g.add(BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 1.5), NoiseModel::isotropic(3, 0.1)?)?)?;
/// let mut v = Values::new();
/// v.insert(X(0), Pose2::identity())?;
/// v.insert(X(1), Pose2::new(-3.0, 2.0, -2.0))?;
/// let s = Dogleg::default().optimize(&g, &v)?;
/// assert!(s.report.final_error < 1e-12, "{:?}", s.report);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Default)]
pub struct Dogleg {
    /// The parameters.
    pub params: DoglegParams,
    workspace: Option<super::Workspace>,
    callback: Option<Callback>,
}

/// The point of the dogleg path at radius `delta`, into `out` (GTSAM's `ComputeDoglegPoint`).
fn dogleg_point(delta: f64, dx_u: &[f64], dx_n: Option<&[f64]>, out: &mut [f64]) {
    let nu = dot(dx_u, dx_u).sqrt();
    match dx_n {
        Some(n) if dot(n, n).sqrt() <= delta => out.copy_from_slice(n),
        Some(n) if nu < delta => {
            // ‖u + τ(n − u)‖ = Δ for τ in (0, 1]: ‖d‖²τ² + 2(u·d)τ + ‖u‖² − Δ² = 0, d = n − u
            let (mut dd, mut ud) = (0.0, 0.0);
            for (u, n) in dx_u.iter().zip(n) {
                let d = n - u;
                dd += d * d;
                ud += u * d;
            }
            let c = nu * nu - delta * delta;
            let tau = (-ud + (ud * ud - dd * c).max(0.0).sqrt()) / dd;
            for ((o, u), n) in out.iter_mut().zip(dx_u).zip(n) {
                *o = u + tau * (n - u);
            }
        }
        _ => {
            // the Cauchy point, shortened to the radius
            let s = if nu > delta { delta / nu } else { 1.0 };
            for (o, u) in out.iter_mut().zip(dx_u) {
                *o = s * u;
            }
        }
    }
}

impl Dogleg {
    /// With the given parameters.
    pub fn new(params: DoglegParams) -> Self {
        Dogleg { params, workspace: None, callback: None }
    }

    /// Calls `f` after every outer iteration (its `lambda` field carries the radius Δ).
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
        if let Some(check) = p.check_jacobians {
            ws.check_all_jacobians(graph, &values, check)?;
        }
        let n = ws.g.len();
        let (mut dx_u, mut dx_d, mut hx) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let t = Instant::now();
        let initial_error = ws.relinearize(graph, &values)?;
        times.linearize += t.elapsed();
        let mut linearized = true;
        let mut error = initial_error;
        let mut delta = p.delta_initial;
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
            // Gauss-Newton step (into ws.delta) and Cauchy point
            let t = Instant::now();
            let newton = ws.solve_damped(0.0, None).is_ok() && ws.delta.iter().all(|d| d.is_finite());
            solves += 1;
            ws.pattern.symmetric_product(&ws.h, &ws.g, &mut hx);
            let (gg, ghg) = (dot(&ws.g, &ws.g), dot(&ws.g, &hx));
            let scale = if ghg > 0.0 {
                gg / ghg
            } else if gg > 0.0 {
                // negative curvature along g: go to the radius
                delta / gg.sqrt()
            } else {
                0.0
            };
            for (u, g) in dx_u.iter_mut().zip(&ws.g) {
                *u = -scale * g;
            }
            times.solve += t.elapsed();
            let previous = error;
            let mut accepted = None;
            let mut collapsed = false;
            for _ in 0..MAX_TRIALS_PER_ITERATION {
                dogleg_point(delta, &dx_u, newton.then_some(&ws.delta[..]), &mut dx_d);
                // model decrease −gᵀδ − ½δᵀHδ
                ws.pattern.symmetric_product(&ws.h, &dx_d, &mut hx);
                let predicted = -dot(&ws.g, &dx_d) - 0.5 * dot(&dx_d, &hx);
                candidate.retract_from(&values, &dx_d, &offsets);
                let t = Instant::now();
                let new_error = match ws.error(graph, &candidate) {
                    Ok(e) => e,
                    Err(Error::NonFinite(_)) => f64::INFINITY,
                    Err(e) => return Err(e),
                };
                times.error += t.elapsed();
                let actual = error - new_error;
                if predicted <= f64::EPSILON * error.abs() {
                    // the model sees no decrease left: converged, keep the step if it did not hurt
                    if actual >= 0.0 {
                        accepted = Some(new_error);
                    }
                    break;
                }
                let rho = actual / predicted;
                let step_norm = dot(&dx_d, &dx_d).sqrt();
                if rho >= 0.25 {
                    if rho >= 0.75 {
                        delta = delta.max(3.0 * step_norm);
                    }
                    accepted = Some(new_error);
                    break;
                }
                if rho >= 0.0 {
                    // a poor model but a decrease: take the step, trust less
                    delta = (0.5 * delta).max(p.delta_min);
                    accepted = Some(new_error);
                    break;
                }
                // the error grew (or is not finite): shrink until it does not
                if delta <= p.delta_min {
                    collapsed = true;
                    break;
                }
                delta = (0.5 * delta).max(p.delta_min);
            }
            iterations += 1;
            match accepted {
                Some(e) => {
                    std::mem::swap(&mut values, &mut candidate);
                    error = e;
                    linearized = false;
                }
                None => linearized = true, // values unchanged: the linearisation still holds
            }
            if let Some(cb) = self.callback.as_mut() {
                cb(&IterationInfo { iteration: iterations, error, lambda: delta, linear_solves: solves });
            }
            if collapsed {
                break StopReason::TrustRegionCollapsed;
            }
            if accepted.is_none() {
                // the model predicts no decrease and the step did not give one: a stationary point
                break StopReason::AbsoluteDecrease;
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
            lambda: delta,
            times,
            symbolic_reused,
        };
        Ok(Solution { values, report })
    }
}

#[cfg(test)]
mod tests {
    use super::dogleg_point;

    #[test]
    fn the_dogleg_path() {
        let u = [1.0, 0.0];
        let n = [2.0, 2.0];
        let mut out = [0.0; 2];
        dogleg_point(5.0, &u, Some(&n), &mut out); // Newton inside
        assert_eq!(out, n);
        dogleg_point(0.5, &u, Some(&n), &mut out); // Cauchy point cut to the radius
        assert_eq!(out, [0.5, 0.0]);
        dogleg_point(2.0, &u, Some(&n), &mut out); // on the second leg, at the radius
        assert!((out[0].hypot(out[1]) - 2.0).abs() < 1e-12 && out[0] > 1.0 && out[1] > 0.0);
        dogleg_point(2.0, &u, None, &mut out); // no Newton step: the Cauchy point
        assert_eq!(out, u);
    }
}
