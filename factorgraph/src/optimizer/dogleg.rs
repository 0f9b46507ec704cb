//! Powell's dogleg, a trust-region method, with GTSAM's parameters and trust-region updates
//! (`DoglegOptimizerImpl::Iterate` in mode `ONE_STEP_PER_ITERATION`, as `DoglegOptimizer` runs it).

use std::time::Instant;

use super::driver::{self, Iterate, Method, Step};
use super::{Callback, IterationInfo, MAX_TRIALS_PER_ITERATION, OptimizerParams, Solution, StopReason, param};
use crate::linear::dot;
use crate::{Error, FactorGraph, Values};

/// Parameters of [`Dogleg`], with GTSAM's names and defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoglegParams {
    /// Outer iterations (linearisations), tolerances, Jacobian check and time budget.
    pub common: OptimizerParams,
    /// The initial trust-region radius Δ, in the (unscaled) tangent coordinates.
    pub delta_initial: f64,
    /// Δ is not halved below this (GTSAM's fixed 1e-5): a step that increases the error at this
    /// radius ends the optimisation with [`StopReason::TrustRegionCollapsed`].
    pub delta_min: f64,
}

impl Default for DoglegParams {
    fn default() -> Self {
        DoglegParams { common: OptimizerParams::default(), delta_initial: 1.0, delta_min: 1e-5 }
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
        self.common.validate(o)?;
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
pub(crate) fn dogleg_point(delta: f64, dx_u: &[f64], dx_n: Option<&[f64]>, out: &mut [f64]) {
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

    /// Calls `f` after every outer iteration (its `trust_radius` is Δ after it).
    pub fn with_callback(mut self, f: impl FnMut(&IterationInfo) + Send + 'static) -> Self {
        self.callback = Some(Box::new(f));
        self
    }

    /// Optimises `graph` from `initial`.
    pub fn optimize(&mut self, graph: &FactorGraph, initial: &Values) -> Result<Solution, Error> {
        let p = self.params;
        p.validate()?;
        let mut method = TrustRegion { p, delta: p.delta_initial, dx_u: vec![], dx_d: vec![], hx: vec![] };
        driver::optimize(&mut self.workspace, &mut self.callback, &p.common, &mut method, graph, initial)
    }
}

/// Dogleg's state between iterations: the radius and the step buffers.
struct TrustRegion {
    p: DoglegParams,
    delta: f64,
    /// The Cauchy point, the dogleg step and `H x` scratch.
    dx_u: Vec<f64>,
    dx_d: Vec<f64>,
    hx: Vec<f64>,
}

impl Method for TrustRegion {
    fn start(&mut self, ws: &super::Workspace) {
        let n = ws.g.len();
        (self.dx_u, self.dx_d, self.hx) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    }

    fn iterate(&mut self, it: Iterate<'_>) -> Result<Step, Error> {
        let Iterate { ws, graph, values, candidate, offsets, times, error, .. } = it;
        let TrustRegion { p, delta, dx_u, dx_d, hx } = self;
        // Gauss-Newton step (into ws.delta) and Cauchy point
        let t = Instant::now();
        let newton = ws.solve_damped(0.0, None).is_ok() && ws.delta.iter().all(|d| d.is_finite());
        ws.pattern.symmetric_product(&ws.h, &ws.g, hx);
        let (gg, ghg) = (dot(&ws.g, &ws.g), dot(&ws.g, hx));
        let scale = if ghg > 0.0 {
            gg / ghg
        } else if gg > 0.0 {
            // negative curvature along g: go to the radius
            *delta / gg.sqrt()
        } else {
            0.0
        };
        for (u, g) in dx_u.iter_mut().zip(&ws.g) {
            *u = -scale * g;
        }
        times.solve += t.elapsed();
        let mut accepted = None;
        let mut collapsed = false;
        for _ in 0..MAX_TRIALS_PER_ITERATION {
            dogleg_point(*delta, dx_u, newton.then_some(&ws.delta[..]), dx_d);
            // model decrease −gᵀδ − ½δᵀHδ
            ws.pattern.symmetric_product(&ws.h, dx_d, hx);
            let predicted = -dot(&ws.g, dx_d) - 0.5 * dot(dx_d, hx);
            candidate.retract_from(values, dx_d, offsets);
            let t = Instant::now();
            let new_error = match ws.error(graph, candidate) {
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
            let step_norm = dot(dx_d, dx_d).sqrt();
            if rho >= 0.25 {
                if rho >= 0.75 {
                    *delta = delta.max(3.0 * step_norm);
                }
                accepted = Some(new_error);
                break;
            }
            if rho >= 0.0 {
                // a poor model but a decrease: take the step, trust less
                *delta = (0.5 * *delta).max(p.delta_min);
                accepted = Some(new_error);
                break;
            }
            // the error grew (or is not finite): shrink until it does not
            if *delta <= p.delta_min {
                collapsed = true;
                break;
            }
            *delta = (0.5 * *delta).max(p.delta_min);
        }
        let (new_error, linearized) = match accepted {
            Some(e) => {
                std::mem::swap(values, candidate);
                (e, false)
            }
            None => (error, true), // values unchanged: the linearisation still holds
        };
        let stop = if collapsed {
            Some(StopReason::TrustRegionCollapsed)
        } else if accepted.is_none() {
            // the model predicts no decrease and the step did not give one: a stationary point
            Some(StopReason::AbsoluteDecrease)
        } else {
            None
        };
        Ok(Step { error: new_error, linearized, solves: 1, stop, compare: (error, new_error) })
    }

    fn trust_radius(&self) -> Option<f64> {
        Some(self.delta)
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
