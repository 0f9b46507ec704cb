//! # gp
//!
//! The constant-velocity Gaussian-process prior of GPMP2 (white noise on acceleration, paper §6.2)
//! for a position of any dimension `D`, with state `θ = [p; v]` of size `S = 2D`:
//!
//! - `Φ(Δt) = [[I, Δt I], [0, I]]`,
//! - `Q(Δt) = [[Δt³/3 Qc, Δt²/2 Qc], [Δt²/2 Qc, Δt Qc]]`, and its closed-form inverse
//!   `Q⁻¹(Δt) = [[12/Δt³ Qc⁻¹, −6/Δt² Qc⁻¹], [−6/Δt² Qc⁻¹, 4/Δt Qc⁻¹]]`,
//! - the prior factor between consecutive support states, error `Φ(Δt) θi − θi+1` under `Q(Δt)`,
//! - interpolation at `τ ∈ [ti, ti+1]`: `θ(τ) = Λ θi + Ψ θi+1` with
//!   `Ψ = Q(τ−ti) Φ(ti+1−τ)ᵀ Q(Δt)⁻¹` and `Λ = Φ(τ−ti) − Ψ Φ(Δt)`,
//! - [`Interpolated`]: any [`Residual1`] on one state becomes a
//!   [`Residual2`] on the two neighbouring support states, with the
//!   chain-rule Jacobians `J Λ` and `J Ψ`.
//!
//! `D` and `S` are both const parameters (stable Rust cannot write `2 * D` in a type); `S == 2 D` is
//! checked at compile time. [`Cv2`] is the planar case of the planner.
//!
//! ```
//! use gp::Cv2;
//! use factorgraph::{FactorGraph, X};
//! let prior = Cv2::isotropic(1.0)?;
//! let mut graph = FactorGraph::new();
//! graph.add(gp::prior_factor(X(0), X(1), &prior, 0.5)?)?;
//! let q_inv = prior.q_inv(0.5);
//! assert!((q_inv[(0, 0)] - 12.0 / 0.125).abs() < 1e-9);
//! # Ok::<(), gp::Error>(())
//! ```

#![warn(missing_docs)]

use factorgraph::{Factor2, Key, NoiseModel, Residual1, Residual2};
use nalgebra::{DMatrix, SMatrix, SVector};

/// Errors from building priors and interpolators.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A time step or an interpolation time that must be positive and finite is not.
    #[error("{what} must be positive and finite, got {value}")]
    NonPositiveTime {
        /// Which time.
        what: &'static str,
        /// Its value, seconds.
        value: f64,
    },
    /// `τ` is outside `[0, Δt]`.
    #[error("interpolation time {tau} s is outside the interval [0, {dt}] s")]
    TauOutOfRange {
        /// The interpolation time, seconds from the interval's start.
        tau: f64,
        /// The interval's length, seconds.
        dt: f64,
    },
    /// `Qc` is not symmetric positive definite (or not finite).
    #[error("the power-spectral density Qc is not symmetric positive definite and finite")]
    InvalidQc,
    /// From the factor graph (noise model, keys).
    #[error(transparent)]
    Graph(#[from] factorgraph::Error),
}

/// The constant-velocity prior for a `D`-dimensional position, state size `S = 2D`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantVelocity<const D: usize, const S: usize> {
    qc: SMatrix<f64, D, D>,
    qc_inv: SMatrix<f64, D, D>,
}

/// The planar constant-velocity prior: state `[x, y, vx, vy]`.
pub type Cv2 = ConstantVelocity<2, 4>;

fn positive_time(what: &'static str, v: f64) -> Result<f64, Error> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(Error::NonPositiveTime { what, value: v }) }
}

impl<const D: usize, const S: usize> ConstantVelocity<D, S> {
    const STATE_IS_TWICE_POSITION: () = assert!(S == 2 * D, "the state size S must be twice the position size D");

    /// With power-spectral density `Qc` (symmetric positive definite, units m²/s³).
    pub fn new(qc: SMatrix<f64, D, D>) -> Result<Self, Error> {
        let () = Self::STATE_IS_TWICE_POSITION;
        if !qc.iter().all(|v| v.is_finite()) || (qc - qc.transpose()).abs().max() > 1e-12 * qc.abs().max().max(1.0) {
            return Err(Error::InvalidQc);
        }
        let chol = qc.cholesky().ok_or(Error::InvalidQc)?;
        Ok(ConstantVelocity { qc, qc_inv: chol.inverse() })
    }

    /// With `Qc = qc · I`.
    pub fn isotropic(qc: f64) -> Result<Self, Error> {
        if !(qc.is_finite() && qc > 0.0) {
            return Err(Error::InvalidQc);
        }
        Self::new(SMatrix::<f64, D, D>::identity() * qc)
    }

    /// `Qc`.
    pub fn qc(&self) -> &SMatrix<f64, D, D> {
        &self.qc
    }

    fn blocks(
        a: &SMatrix<f64, D, D>,
        b: &SMatrix<f64, D, D>,
        c: &SMatrix<f64, D, D>,
        d: &SMatrix<f64, D, D>,
    ) -> SMatrix<f64, S, S> {
        let mut m = SMatrix::<f64, S, S>::zeros();
        m.fixed_view_mut::<D, D>(0, 0).copy_from(a);
        m.fixed_view_mut::<D, D>(0, D).copy_from(b);
        m.fixed_view_mut::<D, D>(D, 0).copy_from(c);
        m.fixed_view_mut::<D, D>(D, D).copy_from(d);
        m
    }

    /// The state transition `Φ(Δt)`.
    pub fn phi(&self, dt: f64) -> SMatrix<f64, S, S> {
        let i = SMatrix::<f64, D, D>::identity();
        Self::blocks(&i, &(i * dt), &SMatrix::zeros(), &i)
    }

    /// The process covariance `Q(Δt)`.
    pub fn q(&self, dt: f64) -> SMatrix<f64, S, S> {
        let q = &self.qc;
        Self::blocks(&(q * (dt.powi(3) / 3.0)), &(q * (dt * dt / 2.0)), &(q * (dt * dt / 2.0)), &(q * dt))
    }

    /// `Q(Δt)⁻¹` in closed form.
    pub fn q_inv(&self, dt: f64) -> SMatrix<f64, S, S> {
        let qi = &self.qc_inv;
        let off = qi * (-6.0 / (dt * dt));
        Self::blocks(&(qi * (12.0 / dt.powi(3))), &off, &off, &(qi * (4.0 / dt)))
    }

    /// The interpolation matrices at `tau ∈ [0, dt]` after the first support state.
    pub fn interpolator(&self, dt: f64, tau: f64) -> Result<Interpolator<S>, Error> {
        let dt = positive_time("the support interval", dt)?;
        if !(tau.is_finite() && (0.0..=dt).contains(&tau)) {
            return Err(Error::TauOutOfRange { tau, dt });
        }
        // At the ends Q(τ) or Φ(Δt−τ) degenerate gracefully: Ψ = 0 at τ = 0 and Ψ = I at τ = Δt.
        let psi =
            if tau == 0.0 { SMatrix::zeros() } else { self.q(tau) * self.phi(dt - tau).transpose() * self.q_inv(dt) };
        let lambda = self.phi(tau) - psi * self.phi(dt);
        Ok(Interpolator { lambda, psi })
    }
}

/// `θ(τ) = Λ θi + Ψ θi+1` at one `τ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interpolator<const S: usize> {
    /// `Λ = Φ(τ) − Ψ Φ(Δt)`.
    pub lambda: SMatrix<f64, S, S>,
    /// `Ψ = Q(τ) Φ(Δt−τ)ᵀ Q(Δt)⁻¹`.
    pub psi: SMatrix<f64, S, S>,
}

impl<const S: usize> Interpolator<S> {
    /// The interpolated state between `a` (at `ti`) and `b` (at `ti+1`).
    pub fn interpolate(&self, a: &SVector<f64, S>, b: &SVector<f64, S>) -> SVector<f64, S> {
        self.lambda * a + self.psi * b
    }
}

/// The GP prior residual between consecutive support states: `e = Φ(Δt) θi − θi+1`.
#[derive(Debug, Clone, PartialEq)]
pub struct GpPrior<const S: usize> {
    phi: SMatrix<f64, S, S>,
}

impl<const S: usize> Residual2<S, S, S> for GpPrior<S> {
    type V1 = SVector<f64, S>;
    type V2 = SVector<f64, S>;
    /// `Φ a − b`: linear, on vector states.
    fn constant_jacobian(&self) -> bool {
        true
    }
    fn residual(
        &self,
        a: &SVector<f64, S>,
        ja: Option<&mut SMatrix<f64, S, S>>,
        b: &SVector<f64, S>,
        jb: Option<&mut SMatrix<f64, S, S>>,
    ) -> SVector<f64, S> {
        if let Some(ja) = ja {
            *ja = self.phi;
        }
        if let Some(jb) = jb {
            *jb = -SMatrix::<f64, S, S>::identity();
        }
        self.phi * a - b
    }
}

/// The GP prior factor: [`GpPrior`] under the Gaussian noise `Q(Δt)`.
pub type GpPriorFactor<const S: usize> = Factor2<GpPrior<S>, S, S, S>;

/// The GP prior factor between support states `a` (at `t`) and `b` (at `t + dt`).
///
/// ```
/// let f = gp::prior_factor(factorgraph::X(0), factorgraph::X(1), &gp::Cv2::isotropic(0.1)?, 1.0)?;
/// # Ok::<(), gp::Error>(())
/// ```
pub fn prior_factor<const D: usize, const S: usize>(
    a: Key,
    b: Key,
    prior: &ConstantVelocity<D, S>,
    dt: f64,
) -> Result<GpPriorFactor<S>, Error> {
    let (noise, phi) = prior_noise_and_transition(prior, dt)?;
    Ok(Factor2::new([a, b], noise, GpPrior { phi })?)
}

/// The GP prior's noise `Q(dt)` (from its closed-form inverse) and transition `Φ(dt)`.
fn prior_noise_and_transition<const D: usize, const S: usize>(
    prior: &ConstantVelocity<D, S>,
    dt: f64,
) -> Result<(NoiseModel, SMatrix<f64, S, S>), Error> {
    let dt = positive_time("the GP prior's time step", dt)?;
    let info = prior.q_inv(dt);
    let noise = NoiseModel::from_information(DMatrix::from_column_slice(S, S, info.as_slice()))?;
    Ok((noise, prior.phi(dt)))
}

/// The GP prior factors along a chain of support states `keys[0], keys[1], …` spaced `dt` apart,
/// with `Φ(dt)` and the noise `Q(dt)` computed once for all of them (a planner's intervals are
/// equal).
///
/// ```
/// use factorgraph::X;
/// let fs = gp::chain_prior_factors(&[X(0), X(1), X(2)], &gp::Cv2::isotropic(0.1)?, 1.0)?;
/// assert_eq!(fs.len(), 2);
/// # Ok::<(), gp::Error>(())
/// ```
pub fn chain_prior_factors<const D: usize, const S: usize>(
    keys: &[Key],
    prior: &ConstantVelocity<D, S>,
    dt: f64,
) -> Result<Vec<GpPriorFactor<S>>, Error> {
    let (noise, phi) = prior_noise_and_transition(prior, dt)?;
    keys.windows(2).map(|w| Ok(Factor2::new([w[0], w[1]], noise.clone(), GpPrior { phi })?)).collect()
}

/// Any residual on one state, evaluated at the GP-interpolated state between two support states:
/// `e(Λ θi + Ψ θi+1)`, Jacobians `J Λ` and `J Ψ` (the chain rule).
///
/// ```
/// use factorgraph::{Factor2, NoiseModel, Residual1, X};
/// use gp::{Cv2, Interpolated};
/// use nalgebra::{SMatrix, Vector1, Vector4};
/// struct Speed; // e = vx (a toy residual on one state)
/// impl Residual1<1, 4> for Speed {
///     type V1 = Vector4<f64>;
///     fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
///         if let Some(j) = j { *j = SMatrix::<f64, 1, 4>::new(0.0, 0.0, 1.0, 0.0); }
///         Vector1::new(x[2])
///     }
/// }
/// let interp = Cv2::isotropic(1.0)?.interpolator(1.0, 0.5)?;
/// let f = Factor2::new([X(0), X(1)], NoiseModel::unit(1), Interpolated::new(Speed, interp))?;
/// # Ok::<(), gp::Error>(())
/// ```
pub struct Interpolated<R, const S: usize> {
    inner: R,
    interp: Interpolator<S>,
}

impl<R, const S: usize> Interpolated<R, S> {
    /// Wraps `inner` at the interpolation point described by `interp`.
    pub fn new(inner: R, interp: Interpolator<S>) -> Self {
        Interpolated { inner, interp }
    }
    /// The wrapped residual.
    pub fn inner(&self) -> &R {
        &self.inner
    }
    /// The interpolation matrices.
    pub fn interpolator(&self) -> &Interpolator<S> {
        &self.interp
    }
}

impl<R, const M: usize, const S: usize> Residual2<M, S, S> for Interpolated<R, S>
where
    R: Residual1<M, S, V1 = SVector<f64, S>>,
{
    type V1 = SVector<f64, S>;
    type V2 = SVector<f64, S>;
    fn residual(
        &self,
        a: &SVector<f64, S>,
        ja: Option<&mut SMatrix<f64, M, S>>,
        b: &SVector<f64, S>,
        jb: Option<&mut SMatrix<f64, M, S>>,
    ) -> SVector<f64, M> {
        let x = self.interp.interpolate(a, b);
        if ja.is_none() && jb.is_none() {
            return self.inner.residual(&x, None);
        }
        let mut j = SMatrix::<f64, M, S>::zeros();
        let e = self.inner.residual(&x, Some(&mut j));
        if let Some(ja) = ja {
            *ja = j * self.interp.lambda;
        }
        if let Some(jb) = jb {
            *jb = j * self.interp.psi;
        }
        e
    }
}
