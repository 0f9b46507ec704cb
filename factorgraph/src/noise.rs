//! Noise models: Gaussian (square-root information), diagonal, isotropic, unit, and robust wrappers
//! (any [`RobustKernel`]).
//!
//! A factor's unwhitened error `e` is whitened to `w = R e` with `RᵀR = Σ⁻¹`; its contribution to the
//! objective is `½‖w‖²`, or `ρ(‖w‖)` under a robust kernel. Robust kernels are applied as GTSAM
//! applies them (`mEstimator::reweight`): the whitened error and Jacobian are both scaled by
//! `√w(‖w‖)`, the iteratively-reweighted-least-squares weight of the kernel.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::Error;
use crate::robust::RobustKernel;

/// How a factor's error is weighted. Built only by the checked constructors below, so every model
/// holds positive, finite weights within [`NoiseModel::SIGMA_RANGE`].
///
/// ```
/// use factorgraph::{Cauchy, NoiseModel};
/// let n = NoiseModel::diagonal(&[0.1, 0.1, 0.05])?;
/// let mut e = [0.1, -0.2, 0.05];
/// n.whiten(&mut e);
/// assert_eq!(e, [1.0, -2.0, 1.0]);
/// assert_eq!(n.loss(&e), 3.0);
/// let robust = NoiseModel::robust(Cauchy::new(1.0)?, NoiseModel::isotropic(2, 0.5)?)?;
/// assert_eq!(robust.dim(), 2);
/// assert!(NoiseModel::isotropic(2, -1.0).is_err());
/// assert!(NoiseModel::isotropic(2, 1e-300).is_err()); // outside SIGMA_RANGE
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct NoiseModel {
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// Unit covariance.
    Unit { dim: usize },
    /// `σ² I`.
    Isotropic { dim: usize, inv_sigma: f64 },
    /// `diag(σ²)`.
    Diagonal { inv_sigmas: DVector<f64> },
    /// A full covariance, held as the upper-triangular square-root information `R` (`RᵀR = Σ⁻¹`),
    /// packed by rows (row `i` holds `R[i, i..]`), so that each whitened component is one
    /// contiguous dot product.
    Gaussian { dim: usize, packed_rows: Vec<f64> },
    /// A robust kernel on top of a base model (itself not robust).
    Robust { base: Box<NoiseModel>, kernel: Arc<dyn RobustKernel> },
}

/// `v ← R v` for every column of `data`, `R` upper triangular packed by rows: row `i` uses
/// `v[i..]`, so ascending rows can overwrite `v` in place.
fn whiten_packed_any(packed_rows: &[f64], data: &mut [f64], m: usize) {
    for v in data.chunks_exact_mut(m) {
        let mut start = 0;
        for i in 0..m {
            let row = &packed_rows[start..start + m - i];
            v[i] = row.iter().zip(&v[i..]).map(|(r, x)| r * x).sum();
            start += m - i;
        }
    }
}

/// [`whiten_packed_any`] for `M` rows, with loops of fixed length that unroll.
#[inline(always)]
fn whiten_packed<const M: usize>(packed_rows: &[f64], data: &mut [f64]) {
    for v in data.as_chunks_mut::<M>().0 {
        let x = *v;
        let mut start = 0;
        for i in 0..M {
            let mut acc = 0.0;
            for j in i..M {
                acc += packed_rows[start + j - i] * x[j];
            }
            v[i] = acc;
            start += M - i;
        }
    }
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

    /// From an upper-triangular `R`; a diagonal `R` becomes a diagonal model (GTSAM's "smart"
    /// constructors do the same), which whitens in a third of the work.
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
        let m = sqrt_info.nrows();
        let diagonal = (0..m).all(|i| (i + 1..m).all(|j| sqrt_info[(i, j)] == 0.0));
        if diagonal {
            let inv_sigmas = DVector::from_iterator(m, (0..m).map(|i| sqrt_info[(i, i)]));
            return Ok(NoiseModel { kind: Kind::Diagonal { inv_sigmas } });
        }
        let packed_rows = (0..m).flat_map(|i| (i..m).map(move |j| (i, j))).map(|(i, j)| sqrt_info[(i, j)]).collect();
        Ok(NoiseModel { kind: Kind::Gaussian { dim: m, packed_rows } })
    }

    /// A robust kernel (a built-in such as [`Huber`](crate::Huber), or your own
    /// [`RobustKernel`]) applied on top of `base`, which must not itself be robust.
    pub fn robust(kernel: impl RobustKernel, base: NoiseModel) -> Result<NoiseModel, Error> {
        if base.is_robust() {
            return Err(Error::InvalidProblem("a robust noise model cannot wrap another robust model".into()));
        }
        Ok(NoiseModel { kind: Kind::Robust { base: Box::new(base), kernel: Arc::new(kernel) } })
    }

    /// The robust kernel, if any.
    pub fn kernel(&self) -> Option<&dyn RobustKernel> {
        match &self.kind {
            Kind::Robust { kernel, .. } => Some(kernel.as_ref()),
            _ => None,
        }
    }

    /// Dimension of the error it weighs.
    pub fn dim(&self) -> usize {
        match &self.kind {
            Kind::Unit { dim } | Kind::Isotropic { dim, .. } => *dim,
            Kind::Diagonal { inv_sigmas } => inv_sigmas.len(),
            Kind::Gaussian { dim, .. } => *dim,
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
            Kind::Gaussian { packed_rows, .. } => match m {
                2 => whiten_packed::<2>(packed_rows, data),
                3 => whiten_packed::<3>(packed_rows, data),
                4 => whiten_packed::<4>(packed_rows, data),
                6 => whiten_packed::<6>(packed_rows, data),
                _ => whiten_packed_any(packed_rows, data, m),
            },
            Kind::Robust { base, .. } => base.whiten_columns(data, m),
        }
    }

    /// Whether a robust kernel reweighs the error (so a whitened Jacobian depends on the error).
    ///
    /// ```
    /// use factorgraph::{Huber, NoiseModel};
    /// let base = NoiseModel::isotropic(2, 0.5)?;
    /// assert!(!base.is_robust());
    /// assert!(NoiseModel::robust(Huber::new(1.0)?, base)?.is_robust());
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
    /// robust reweighting `√w(‖R e‖)` to both. Returns the factor's loss (before reweighting); NaN
    /// if a kernel's weight is negative or not finite, which the optimisers report as that
    /// factor's non-finite loss.
    pub fn whiten_system(&self, error: &mut [f64], jacobian: &mut [f64]) -> f64 {
        self.whiten(error);
        self.whiten_columns(jacobian, error.len());
        let loss = self.loss(error);
        if let Kind::Robust { kernel, .. } = &self.kind {
            let r = error.iter().map(|x| x * x).sum::<f64>().sqrt();
            let w = kernel.weight(r);
            if !(w >= 0.0 && w.is_finite()) {
                return f64::NAN;
            }
            let sw = w.sqrt();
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
    fn a_diagonal_information_matrix_is_a_diagonal_model() {
        let info = DMatrix::from_diagonal(&DVector::from_vec(vec![4.0, 100.0, 0.25]));
        let n = NoiseModel::from_information(info).unwrap();
        assert!(matches!(n.kind, Kind::Diagonal { .. }));
        let mut e = [1.0, 1.0, 1.0];
        n.whiten(&mut e);
        assert_eq!(e, [2.0, 10.0, 0.5]);
    }

    #[test]
    fn bad_noise_is_an_error() {
        assert!(matches!(NoiseModel::diagonal(&[1.0, 0.0]), Err(Error::OutOfRange { .. })));
        assert!(NoiseModel::diagonal(&[f64::NAN]).is_err());
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(matches!(NoiseModel::from_covariance(indefinite), Err(Error::NotPositiveDefinite("covariance"))));
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(NoiseModel::from_information(asym).is_err());
        assert!(crate::Huber::new(0.0).is_err());
    }

    #[test]
    fn robust_reweighting_scales_by_sqrt_weight() {
        let n = NoiseModel::robust(crate::Huber::new(1.0).unwrap(), NoiseModel::isotropic(2, 0.5).unwrap()).unwrap();
        let mut e = [3.0, 4.0]; // whitened: [6, 8], norm 10
        let mut j = DMatrix::<f64>::identity(2, 2);
        let loss = n.whiten_system(&mut e, j.as_mut_slice());
        assert_relative_eq!(loss, 1.0 * (10.0 - 0.5));
        let sw = (1.0f64 / 10.0).sqrt();
        assert_relative_eq!(e[0], 6.0 * sw, epsilon = 1e-12);
        assert_relative_eq!(j[(1, 1)], 2.0 * sw, epsilon = 1e-12);
    }
}
