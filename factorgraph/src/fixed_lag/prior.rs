//! The Gaussian a marginalisation leaves on the separator, as a factor (GTSAM's
//! `LinearContainerFactor`).

use nalgebra::{DMatrix, DVector};

use crate::{Error, Factor, Key, NoiseModel, Values};

/// A linearised Gaussian on some variables: with `δ = x₀ ⊖ x` per variable (in their tangent
/// spaces at the linearisation point `x₀`), the error is `R δ + r` for a square-root information
/// `R` (`Λ = RᵀR`) and `r = R⁻ᵀ b`, so that `½‖R δ + r‖² = ½ δᵀΛδ + bᵀδ` up to a constant. The
/// Jacobian is `R`, the first-order one at `x₀` (as GTSAM's).
///
/// ```
/// use factorgraph::fixed_lag::LinearizedPrior;
/// use factorgraph::nalgebra::{DMatrix, DVector, Vector2};
/// use factorgraph::{Factor, Values, X};
/// let mut at = Values::new();
/// at.insert(X(0), Vector2::new(1.0, 2.0))?;
/// // information 4 I, pulling towards x₀
/// let p = LinearizedPrior::from_information(vec![X(0)], at.clone(), &(DMatrix::identity(2, 2) * 4.0), &DVector::zeros(2))?;
/// let mut moved = Values::new();
/// moved.insert(X(0), Vector2::new(1.5, 2.0))?;
/// let mut e = [0.0; 2];
/// p.evaluate(&moved, &mut e, None)?;
/// assert!((e[0] - 1.0).abs() < 1e-12 && e[1].abs() < 1e-12);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LinearizedPrior {
    keys: Vec<Key>,
    at: Values,
    r: DMatrix<f64>,
    offset: DVector<f64>,
    noise: NoiseModel,
}

impl LinearizedPrior {
    /// From the information `Λ` and linear term `b` of `½ δᵀΛδ + bᵀδ` over `keys` (their tangent
    /// dimensions in order), linearised at `at`. `Λ` may be singular: the factor then has one row
    /// per direction it constrains (its eigenvalues above 1e-12 of the largest).
    pub fn from_information(
        keys: Vec<Key>,
        at: Values,
        lambda: &DMatrix<f64>,
        b: &DVector<f64>,
    ) -> Result<Self, Error> {
        let n = lambda.nrows();
        if lambda.ncols() != n || b.len() != n {
            return Err(Error::DimensionMismatch {
                what: "the prior's information and linear term".into(),
                expected: n,
                found: b.len(),
            });
        }
        if !lambda.iter().chain(b.iter()).all(|v| v.is_finite()) {
            return Err(Error::NonFinite("the marginal's information".into()));
        }
        // Λ = V D Vᵀ; R = √D Vᵀ on the directions with information, r = R⁺ᵀ b = D^(-1/2) Vᵀ b
        let eig = lambda.clone().symmetric_eigen();
        let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        let kept: Vec<usize> = (0..n).filter(|&i| eig.eigenvalues[i] > 1e-12 * top.max(f64::MIN_POSITIVE)).collect();
        let mut r = DMatrix::zeros(kept.len(), n);
        let mut offset = DVector::zeros(kept.len());
        for (row, &i) in kept.iter().enumerate() {
            let s = eig.eigenvalues[i].sqrt();
            let v = eig.eigenvectors.column(i);
            r.row_mut(row).copy_from(&(v.transpose() * s));
            offset[row] = v.dot(b) / s;
        }
        let noise = NoiseModel::unit(kept.len());
        Ok(LinearizedPrior { keys, at, r, offset, noise })
    }

    /// The square-root information `R`.
    pub fn sqrt_information(&self) -> &DMatrix<f64> {
        &self.r
    }

    /// The linearisation point.
    pub fn linearization_point(&self) -> &Values {
        &self.at
    }
}

impl Factor for LinearizedPrior {
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    fn residual_dim(&self) -> usize {
        self.r.nrows()
    }
    fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
        let mut delta = DVector::zeros(self.r.ncols());
        let mut at = 0;
        for &k in &self.keys {
            let d = self.at.dim(k)?;
            self.at.local_key(values, k, &mut delta.as_mut_slice()[at..at + d])?;
            at += d;
        }
        let e = &self.r * delta + &self.offset;
        error.copy_from_slice(e.as_slice());
        if let Some(j) = jacobian {
            j.copy_from_slice(self.r.as_slice());
        }
        Ok(())
    }
    fn name(&self) -> &'static str {
        "LinearizedPrior"
    }
}
