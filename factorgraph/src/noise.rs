//! Noise models: Gaussian (square-root information), diagonal, isotropic, unit, and robust wrappers.
//!
//! A factor's unwhitened error `e` is whitened to `w = R e` with `RᵀR = Σ⁻¹`; its contribution to the
//! objective is `½‖w‖²`, or `ρ(‖w‖)` under a robust kernel. Robust kernels are applied as GTSAM
//! applies them (`mEstimator::reweight`): the whitened error and Jacobian are both scaled by
//! `√w(‖w‖)`, the iteratively-reweighted-least-squares weight of the kernel.

use nalgebra::{DMatrix, DVector};

use crate::Error;

/// An M-estimator: its loss `ρ(r)` of the whitened error norm `r` and its IRLS weight
/// `w(r) = ρ'(r)/r` (GTSAM's formulas).
///
/// The parameter is a threshold in whitened units (standard deviations); [`NoiseModel::robust`]
/// accepts it within [`RobustKernel::PARAMETER_RANGE`].
///
/// ```
/// use factorgraph::RobustKernel;
/// let h = RobustKernel::Huber(1.0);
/// assert_eq!(h.weight(0.5), 1.0);
/// assert_eq!(h.weight(4.0), 0.25);
/// assert_eq!(h.loss(4.0), 3.5); // k (|r| − k/2)
/// assert!(RobustKernel::Cauchy(1e-300).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustKernel {
    /// `ρ = r²/2` for `|r| ≤ k`, `k(|r| − k/2)` beyond.
    Huber(f64),
    /// `ρ = k²/2 · ln(1 + r²/k²)`.
    Cauchy(f64),
    /// `ρ = c²/6 · (1 − (1 − r²/c²)³)` for `|r| ≤ c`, `c²/6` beyond.
    Tukey(f64),
    /// `ρ = ½ c² r² / (c² + r²)`.
    GemanMcClure(f64),
}

impl RobustKernel {
    /// The thresholds a kernel accepts, in whitened units: below 1e-6 or above 1e6 the kernels'
    /// squares and quotients leave the range of `f64` for ordinary residuals (Cauchy at 1e-300
    /// gives `0 · ln ∞`), and no practical kernel is tuned so far from one standard deviation.
    pub const PARAMETER_RANGE: (f64, f64) = (1e-6, 1e6);

    fn param(&self) -> f64 {
        match *self {
            RobustKernel::Huber(k)
            | RobustKernel::Cauchy(k)
            | RobustKernel::Tukey(k)
            | RobustKernel::GemanMcClure(k) => k,
        }
    }

    /// Checks the parameter against [`PARAMETER_RANGE`](RobustKernel::PARAMETER_RANGE).
    pub fn validate(&self) -> Result<(), Error> {
        in_range(|| format!("the parameter of robust kernel {self:?}"), self.param(), Self::PARAMETER_RANGE)?;
        Ok(())
    }

    /// The loss `ρ(r)`.
    pub fn loss(&self, r: f64) -> f64 {
        let r2 = r * r;
        match *self {
            RobustKernel::Huber(k) => {
                if r.abs() <= k {
                    0.5 * r2
                } else {
                    k * (r.abs() - 0.5 * k)
                }
            }
            RobustKernel::Cauchy(k) => 0.5 * k * k * (r2 / (k * k)).ln_1p(),
            RobustKernel::Tukey(c) => {
                let c2 = c * c;
                if r.abs() <= c {
                    let t = 1.0 - r2 / c2;
                    c2 / 6.0 * (1.0 - t * t * t)
                } else {
                    c2 / 6.0
                }
            }
            RobustKernel::GemanMcClure(c) => {
                let c2 = c * c;
                0.5 * c2 * r2 / (c2 + r2)
            }
        }
    }

    /// The weight `w(r) = ρ'(r)/r`.
    pub fn weight(&self, r: f64) -> f64 {
        let r2 = r * r;
        match *self {
            RobustKernel::Huber(k) => {
                if r.abs() <= k {
                    1.0
                } else {
                    k / r.abs()
                }
            }
            RobustKernel::Cauchy(k) => 1.0 / (1.0 + r2 / (k * k)),
            RobustKernel::Tukey(c) => {
                if r.abs() <= c {
                    let t = 1.0 - r2 / (c * c);
                    t * t
                } else {
                    0.0
                }
            }
            RobustKernel::GemanMcClure(c) => {
                // c⁴/(c² + r²)² written as a square of a ratio, which cannot overflow
                let q = c * c / (c * c + r2);
                q * q
            }
        }
    }
}

/// How a factor's error is weighted. Built only by the checked constructors below, so every model
/// holds positive, finite weights within [`NoiseModel::SIGMA_RANGE`].
///
/// ```
/// use factorgraph::{NoiseModel, RobustKernel};
/// let n = NoiseModel::diagonal(&[0.1, 0.1, 0.05])?;
/// let mut e = [0.1, -0.2, 0.05];
/// n.whiten(&mut e);
/// assert_eq!(e, [1.0, -2.0, 1.0]);
/// assert_eq!(n.loss(&e), 3.0);
/// let robust = NoiseModel::robust(RobustKernel::Cauchy(1.0), NoiseModel::isotropic(2, 0.5)?)?;
/// assert_eq!(robust.dim(), 2);
/// assert!(NoiseModel::isotropic(2, -1.0).is_err());
/// assert!(NoiseModel::isotropic(2, 1e-300).is_err()); // outside SIGMA_RANGE
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    kind: Kind,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    /// Unit covariance.
    Unit { dim: usize },
    /// `σ² I`.
    Isotropic { dim: usize, inv_sigma: f64 },
    /// `diag(σ²)`.
    Diagonal { inv_sigmas: DVector<f64> },
    /// A full covariance, held as the upper-triangular square-root information `R` (`RᵀR = Σ⁻¹`).
    Gaussian { sqrt_info: DMatrix<f64> },
    /// A robust kernel on top of a base model (itself not robust).
    Robust { base: Box<NoiseModel>, kernel: RobustKernel },
}

/// `v` if it lies in `[lo, hi]` (so also finite), else an error naming `what` and the range.
pub(crate) fn in_range(what: impl FnOnce() -> String, v: f64, (lo, hi): (f64, f64)) -> Result<f64, Error> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        let hi = if hi == f64::MAX { "any finite value".to_string() } else { number(hi) };
        Err(Error::OutOfRange { what: what(), value: v, allowed: format!("[{}, {hi}]", number(lo)) })
    }
}

/// A number as people write it: plain near one, in exponent form far from it (as the errors of
/// this crate print them).
///
/// ```
/// assert_eq!(factorgraph::noise::number(1e308), "1e308");
/// assert_eq!(factorgraph::noise::number(0.25), "0.25");
/// ```
pub fn number(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

impl NoiseModel {
    /// The standard deviations a model accepts (for full matrices: the inverse of every diagonal
    /// entry of the square-root information). Outside it the whitened errors of ordinary residuals
    /// overflow (σ = 1e-300 turns a 1 m error into 1e300 and its square into ∞) or carry no
    /// information at all.
    pub const SIGMA_RANGE: (f64, f64) = (1e-10, 1e10);

    /// Unit covariance of dimension `dim`.
    pub fn unit(dim: usize) -> NoiseModel {
        NoiseModel { kind: Kind::Unit { dim } }
    }

    /// Isotropic: every component has standard deviation `sigma`.
    pub fn isotropic(dim: usize, sigma: f64) -> Result<NoiseModel, Error> {
        let s = in_range(|| "noise model: isotropic sigma".into(), sigma, Self::SIGMA_RANGE)?;
        Ok(NoiseModel { kind: Kind::Isotropic { dim, inv_sigma: 1.0 / s } })
    }

    /// Diagonal with the given standard deviations.
    pub fn diagonal(sigmas: &[f64]) -> Result<NoiseModel, Error> {
        let mut inv = DVector::zeros(sigmas.len());
        for (i, &s) in sigmas.iter().enumerate() {
            inv[i] = 1.0 / in_range(|| format!("noise model: sigma {i}"), s, Self::SIGMA_RANGE)?;
        }
        Ok(NoiseModel { kind: Kind::Diagonal { inv_sigmas: inv } })
    }

    /// Diagonal with the given precisions (inverse variances), as in g2o's diagonal information.
    pub fn diagonal_precisions(precisions: &[f64]) -> Result<NoiseModel, Error> {
        let (lo, hi) = Self::SIGMA_RANGE;
        let mut inv = DVector::zeros(precisions.len());
        for (i, &p) in precisions.iter().enumerate() {
            inv[i] = in_range(|| format!("noise model: precision {i}"), p, (1.0 / (hi * hi), 1.0 / (lo * lo)))?.sqrt();
        }
        Ok(NoiseModel { kind: Kind::Diagonal { inv_sigmas: inv } })
    }

    /// A full Gaussian from its information matrix `Σ⁻¹` (symmetric positive definite).
    pub fn from_information(information: DMatrix<f64>) -> Result<NoiseModel, Error> {
        check_square_finite(&information, "information")?;
        let chol = information.cholesky().ok_or(Error::NotPositiveDefinite("information"))?;
        Self::from_sqrt_info(chol.l().transpose(), "information")
    }

    /// A full Gaussian from its covariance `Σ` (symmetric positive definite).
    pub fn from_covariance(covariance: DMatrix<f64>) -> Result<NoiseModel, Error> {
        check_square_finite(&covariance, "covariance")?;
        let chol = covariance.cholesky().ok_or(Error::NotPositiveDefinite("covariance"))?;
        let info = chol.inverse();
        let info = (&info + info.transpose()) * 0.5;
        if !info.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite("the inverse of the covariance matrix".into()));
        }
        let c2 = info.cholesky().ok_or(Error::NotPositiveDefinite("covariance"))?;
        Self::from_sqrt_info(c2.l().transpose(), "covariance")
    }

    fn from_sqrt_info(sqrt_info: DMatrix<f64>, what: &'static str) -> Result<NoiseModel, Error> {
        let (lo, hi) = Self::SIGMA_RANGE;
        for i in 0..sqrt_info.nrows() {
            // R's diagonal is the inverse of each component's conditional standard deviation
            in_range(
                || format!("noise model: the {what} matrix's square-root information entry ({i}, {i})"),
                sqrt_info[(i, i)],
                (1.0 / hi, 1.0 / lo),
            )?;
        }
        Ok(NoiseModel { kind: Kind::Gaussian { sqrt_info } })
    }

    /// A robust kernel applied on top of `base` (not itself robust); the kernel's parameter must be
    /// within [`RobustKernel::PARAMETER_RANGE`].
    pub fn robust(kernel: RobustKernel, base: NoiseModel) -> Result<NoiseModel, Error> {
        kernel.validate()?;
        if base.is_robust() {
            return Err(Error::InvalidProblem("a robust noise model cannot wrap another robust model".into()));
        }
        Ok(NoiseModel { kind: Kind::Robust { base: Box::new(base), kernel } })
    }

    /// The robust kernel, if any.
    pub fn kernel(&self) -> Option<RobustKernel> {
        match &self.kind {
            Kind::Robust { kernel, .. } => Some(*kernel),
            _ => None,
        }
    }

    /// Dimension of the error it weighs.
    pub fn dim(&self) -> usize {
        match &self.kind {
            Kind::Unit { dim } | Kind::Isotropic { dim, .. } => *dim,
            Kind::Diagonal { inv_sigmas } => inv_sigmas.len(),
            Kind::Gaussian { sqrt_info } => sqrt_info.nrows(),
            Kind::Robust { base, .. } => base.dim(),
        }
    }

    /// `v ← R v` (the robust kernel, if any, is not applied here).
    pub fn whiten(&self, v: &mut [f64]) {
        self.whiten_columns(v, v.len());
    }

    /// Whitens every column of a column-major matrix with `m` rows (one dispatch for all of them:
    /// the normal equations whiten every factor's Jacobian).
    fn whiten_columns(&self, data: &mut [f64], m: usize) {
        if m == 0 {
            return;
        }
        match &self.kind {
            Kind::Unit { .. } => {}
            Kind::Isotropic { inv_sigma, .. } => data.iter_mut().for_each(|x| *x *= inv_sigma),
            Kind::Diagonal { inv_sigmas } => {
                let w = inv_sigmas.as_slice();
                for col in data.chunks_exact_mut(m) {
                    col.iter_mut().zip(w).for_each(|(x, s)| *x *= s);
                }
            }
            Kind::Gaussian { sqrt_info } => {
                // R is upper triangular: row i uses v[i..], so ascending rows can overwrite in place.
                // Column-major storage: R[i, j] = r[i + j m].
                let r = sqrt_info.as_slice();
                for v in data.chunks_exact_mut(m) {
                    for i in 0..m {
                        let mut acc = 0.0;
                        for (j, x) in v.iter().enumerate().skip(i) {
                            acc += r[i + j * m] * x;
                        }
                        v[i] = acc;
                    }
                }
            }
            Kind::Robust { base, .. } => base.whiten_columns(data, m),
        }
    }

    /// Whether a robust kernel reweighs the error (so a whitened Jacobian depends on the error).
    ///
    /// ```
    /// use factorgraph::{NoiseModel, RobustKernel};
    /// let base = NoiseModel::isotropic(2, 0.5)?;
    /// assert!(!base.is_robust());
    /// assert!(NoiseModel::robust(RobustKernel::Huber(1.0), base)?.is_robust());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn is_robust(&self) -> bool {
        matches!(self.kind, Kind::Robust { .. })
    }

    /// `½‖w‖²`, or `ρ(‖w‖)` for a robust model, of an already whitened error `w`.
    pub fn loss(&self, whitened: &[f64]) -> f64 {
        let sq: f64 = whitened.iter().map(|x| x * x).sum();
        match &self.kind {
            Kind::Robust { kernel, .. } => kernel.loss(sq.sqrt()),
            _ => 0.5 * sq,
        }
    }

    /// Whitens an error and its Jacobian (column-major, `error.len()` rows) in place, then applies the
    /// robust reweighting `√w(‖R e‖)` to both. Returns the factor's loss (before reweighting).
    pub fn whiten_system(&self, error: &mut [f64], jacobian: &mut [f64]) -> f64 {
        self.whiten(error);
        self.whiten_columns(jacobian, error.len());
        let loss = self.loss(error);
        if let Kind::Robust { kernel, .. } = &self.kind {
            let r = error.iter().map(|x| x * x).sum::<f64>().sqrt();
            let sw = kernel.weight(r).sqrt();
            error.iter_mut().for_each(|x| *x *= sw);
            jacobian.iter_mut().for_each(|x| *x *= sw);
        }
        loss
    }
}

fn check_square_finite(m: &DMatrix<f64>, what: &'static str) -> Result<(), Error> {
    if m.nrows() != m.ncols() {
        return Err(Error::DimensionMismatch {
            what: format!("{what} matrix (must be square)"),
            expected: m.nrows(),
            found: m.ncols(),
        });
    }
    if !m.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite(format!("an entry of the {what} matrix")));
    }
    let asym = (m - m.transpose()).abs().max();
    if asym > 1e-9 * m.abs().max().max(1.0) {
        return Err(Error::NotPositiveDefinite(what));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn gaussian_whitening_matches_covariance() {
        let cov = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let n = NoiseModel::from_covariance(cov.clone()).unwrap();
        let e = DVector::from_vec(vec![0.3, -1.2, 0.7]);
        let mut w = e.as_slice().to_vec();
        n.whiten(&mut w);
        let expected = e.dot(&(cov.clone().try_inverse().unwrap() * &e));
        assert_relative_eq!(w.iter().map(|x| x * x).sum::<f64>(), expected, epsilon = 1e-12);
        let n2 = NoiseModel::from_information(cov.try_inverse().unwrap()).unwrap();
        let mut w2 = e.as_slice().to_vec();
        n2.whiten(&mut w2);
        for (a, b) in w.iter().zip(&w2) {
            assert_relative_eq!(a, b, epsilon = 1e-9);
        }
    }

    #[test]
    fn bad_noise_is_an_error() {
        assert!(matches!(NoiseModel::diagonal(&[1.0, 0.0]), Err(Error::OutOfRange { .. })));
        assert!(NoiseModel::diagonal(&[f64::NAN]).is_err());
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(NoiseModel::from_covariance(indefinite), Err(Error::NotPositiveDefinite("covariance")));
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(NoiseModel::from_information(asym).is_err());
        assert!(NoiseModel::robust(RobustKernel::Huber(0.0), NoiseModel::unit(1)).is_err());
    }

    #[test]
    fn robust_reweighting_scales_by_sqrt_weight() {
        let n = NoiseModel::robust(RobustKernel::Huber(1.0), NoiseModel::isotropic(2, 0.5).unwrap()).unwrap();
        let mut e = [3.0, 4.0]; // whitened: [6, 8], norm 10
        let mut j = DMatrix::<f64>::identity(2, 2);
        let loss = n.whiten_system(&mut e, j.as_mut_slice());
        assert_relative_eq!(loss, 1.0 * (10.0 - 0.5));
        let sw = (1.0f64 / 10.0).sqrt();
        assert_relative_eq!(e[0], 6.0 * sw, epsilon = 1e-12);
        assert_relative_eq!(j[(1, 1)], 2.0 * sw, epsilon = 1e-12);
    }

    fn numeric_weight(k: &RobustKernel, r: f64) -> f64 {
        let h = 1e-6 * r.max(1e-3);
        (k.loss(r + h) - k.loss(r - h)) / (2.0 * h) / r
    }

    proptest! {
        /// w(r) = ρ'(r)/r for every kernel (the defining relation of IRLS weights), and ρ ≤ r²/2.
        #[test]
        fn robust_weights_match_their_losses(r in 0.01f64..20.0, k in 0.1f64..5.0) {
            for kernel in [RobustKernel::Huber(k), RobustKernel::Cauchy(k), RobustKernel::Tukey(k), RobustKernel::GemanMcClure(k)] {
                // skip the kink of Huber and Tukey
                if (r - k).abs() < 1e-3 { continue; }
                let w = kernel.weight(r);
                let wn = numeric_weight(&kernel, r);
                prop_assert!((w - wn).abs() < 1e-5 * (1.0 + w.abs()), "{kernel:?} r={r}: {w} vs {wn}");
                prop_assert!(kernel.loss(r) <= 0.5 * r * r + 1e-12);
                prop_assert!((0.0..=1.0).contains(&w));
            }
        }
    }
}
