//! Manifold variables: the [`Variable`] trait, the [`LieGroup`] trait that prior and between factors
//! need, and their implementations for nalgebra vectors.

use nalgebra::{DMatrixViewMut, DVector, SVector};

use crate::Error;

/// An element of a manifold, optimised through its tangent space.
///
/// `retract(delta)` moves along a tangent vector of length [`dim`](Variable::dim); `local(other)` is its
/// inverse: `x.local(&x.retract(d)) == d` for small `d`. Factors differentiate with respect to `delta`
/// at `delta = 0`, so a Jacobian block of a factor on this variable has `dim()` columns.
///
/// ```
/// use factorgraph::Variable;
/// use nalgebra::Vector2;
/// let x = Vector2::new(1.0, 2.0);
/// let y = x.retract(&[0.5, -1.0]);
/// assert_eq!(y, Vector2::new(1.5, 1.0));
/// let mut d = [0.0; 2];
/// x.local(&y, &mut d);
/// assert_eq!(d, [0.5, -1.0]);
/// ```
pub trait Variable: Clone + std::fmt::Debug + Send + Sync + 'static {
    /// Dimension of the tangent space.
    fn dim(&self) -> usize;
    /// `self ⊕ delta`; `delta.len() == self.dim()`.
    fn retract(&self, delta: &[f64]) -> Self;
    /// `other ⊖ self`, written into `out` (`out.len() == self.dim()`).
    fn local(&self, other: &Self, out: &mut [f64]);
    /// `self ⊕ delta` written into `out` (which may hold anything of the same shape); override to
    /// avoid allocation for heap-backed variables.
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        *out = self.retract(delta);
    }
    /// Whether every number inside is finite.
    fn is_finite(&self) -> bool;
    /// `local` as an owned vector.
    fn local_vec(&self, other: &Self) -> DVector<f64> {
        let mut out = DVector::zeros(self.dim());
        self.local(other, out.as_mut_slice());
        out
    }
}

/// A variable that is a Lie group, so that [`PriorFactor`](crate::PriorFactor) and
/// [`BetweenFactor`](crate::BetweenFactor) apply (GTSAM's conventions):
///
/// - prior error `e = local(prior, x)`,
/// - between error `e = local(measured, a⁻¹ b)` (for vectors: `(b − a) − measured`),
///
/// each with its exact Jacobians with respect to the retraction of the arguments.
pub trait LieGroup: Variable {
    /// `self⁻¹ · other` (for vectors: `other − self`).
    fn between(&self, other: &Self) -> Self;

    /// Prior error and, if asked, `∂e/∂x` (dim × dim).
    fn prior_error(
        prior: &Self,
        x: &Self,
        error: &mut [f64],
        jacobian: Option<DMatrixViewMut<'_, f64>>,
    ) -> Result<(), Error>;

    /// Between error and, if asked, `(∂e/∂a, ∂e/∂b)`.
    fn between_error(
        measured: &Self,
        a: &Self,
        b: &Self,
        error: &mut [f64],
        jacobians: Option<(DMatrixViewMut<'_, f64>, DMatrixViewMut<'_, f64>)>,
    ) -> Result<(), Error>;
}

impl<const N: usize> Variable for SVector<f64, N> {
    fn dim(&self) -> usize {
        N
    }
    fn retract(&self, delta: &[f64]) -> Self {
        self + SVector::<f64, N>::from_column_slice(delta)
    }
    fn local(&self, other: &Self, out: &mut [f64]) {
        for i in 0..N {
            out[i] = other[i] - self[i];
        }
    }
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        for i in 0..N {
            out[i] = self[i] + delta[i];
        }
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

impl<const N: usize> LieGroup for SVector<f64, N> {
    fn between(&self, other: &Self) -> Self {
        other - self
    }
    fn prior_error(
        prior: &Self,
        x: &Self,
        error: &mut [f64],
        jacobian: Option<DMatrixViewMut<'_, f64>>,
    ) -> Result<(), Error> {
        prior.local(x, error);
        if let Some(mut j) = jacobian {
            j.fill_with_identity();
        }
        Ok(())
    }
    fn between_error(
        measured: &Self,
        a: &Self,
        b: &Self,
        error: &mut [f64],
        jacobians: Option<(DMatrixViewMut<'_, f64>, DMatrixViewMut<'_, f64>)>,
    ) -> Result<(), Error> {
        for i in 0..N {
            error[i] = b[i] - a[i] - measured[i];
        }
        if let Some((mut ja, mut jb)) = jacobians {
            ja.fill_with_identity();
            ja.neg_mut();
            jb.fill_with_identity();
        }
        Ok(())
    }
}

impl Variable for DVector<f64> {
    fn dim(&self) -> usize {
        self.len()
    }
    fn retract(&self, delta: &[f64]) -> Self {
        DVector::from_iterator(self.len(), self.iter().zip(delta).map(|(a, b)| a + b))
    }
    fn local(&self, other: &Self, out: &mut [f64]) {
        for i in 0..self.len() {
            out[i] = other[i] - self[i];
        }
    }
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        if out.len() != self.len() {
            *out = self.clone();
        }
        for i in 0..self.len() {
            out[i] = self[i] + delta[i];
        }
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), Error> {
    if expected == found { Ok(()) } else { Err(Error::DimensionMismatch { what: what.to_string(), expected, found }) }
}

impl LieGroup for DVector<f64> {
    fn between(&self, other: &Self) -> Self {
        other - self
    }
    fn prior_error(
        prior: &Self,
        x: &Self,
        error: &mut [f64],
        jacobian: Option<DMatrixViewMut<'_, f64>>,
    ) -> Result<(), Error> {
        check_len("dynamic vector in a prior factor", prior.len(), x.len())?;
        prior.local(x, error);
        if let Some(mut j) = jacobian {
            j.fill_with_identity();
        }
        Ok(())
    }
    fn between_error(
        measured: &Self,
        a: &Self,
        b: &Self,
        error: &mut [f64],
        jacobians: Option<(DMatrixViewMut<'_, f64>, DMatrixViewMut<'_, f64>)>,
    ) -> Result<(), Error> {
        check_len("first dynamic vector in a between factor", measured.len(), a.len())?;
        check_len("second dynamic vector in a between factor", measured.len(), b.len())?;
        for i in 0..measured.len() {
            error[i] = b[i] - a[i] - measured[i];
        }
        if let Some((mut ja, mut jb)) = jacobians {
            ja.fill_with_identity();
            ja.neg_mut();
            jb.fill_with_identity();
        }
        Ok(())
    }
}
