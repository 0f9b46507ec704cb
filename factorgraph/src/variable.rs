//! Manifold variables and Lie groups.
//!
//! - [`Variable`]: anything optimised through a tangent space (`retract`, `local`). Implement it
//!   directly for a manifold that is not a group.
//! - [`Group`]: a Lie group's operations over any [`Real`] scalar (`f64` for values, [`Dual`] for
//!   derivatives): compose, inverse, between, exp and log, written once.
//! - [`LieGroup`]: a group over `f64` that the optimisers use. It is a [`Variable`] through
//!   `x ⊕ δ = x · Exp(δ)` and `local(x, y) = Log(x⁻¹ y)`, [`PriorFactor`](crate::PriorFactor) and
//!   [`BetweenFactor`](crate::BetweenFactor) apply with exact Jacobians from its adjoint and the
//!   inverse right Jacobian of its logarithm (closed forms for the built-in groups, dual-number
//!   derivatives of your `Group` code by default), and residuals over it can be differentiated
//!   automatically ([`autodiff`](crate::autodiff)).
//!
//! A variable of your own, the positive scales under multiplication, in full:
//!
//! ```
//! use factorgraph::autodiff::Real;
//! use factorgraph::{BetweenFactor, Group, LieGroup, NoiseModel, PriorFactor, Values, X, check_jacobians};
//! use factorgraph::nalgebra::Matrix1;
//!
//! #[derive(Clone, Copy, Debug, PartialEq)]
//! struct Scale<T = f64>(T);
//!
//! impl<T: Real> Group<T> for Scale<T> {
//!     fn tangent_dim(&self) -> usize { 1 }
//!     fn compose(&self, o: &Self) -> Self { Scale(self.0 * o.0) }
//!     fn inverse(&self) -> Self { Scale(T::one() / self.0) }
//!     fn exp(xi: &[T]) -> Self { Scale(xi[0].exp()) }
//!     fn log(&self, out: &mut [T]) { out[0] = self.0.ln() }
//! }
//!
//! impl LieGroup for Scale {
//!     type Jacobian = Matrix1<f64>;
//!     type Over<T: Real> = Scale<T>;
//!     fn cast<T: Real>(&self) -> Scale<T> { Scale(T::constant(self.0)) }
//!     fn is_finite(&self) -> bool { self.0.is_finite() && self.0 > 0.0 }
//! }
//!
//! let mut v = Values::new();
//! v.insert(X(0), Scale(2.0))?;
//! v.insert(X(1), Scale(3.5))?;
//! check_jacobians(&PriorFactor::new(X(0), Scale(1.5), NoiseModel::unit(1))?, &v)?;
//! check_jacobians(&BetweenFactor::new(X(0), X(1), Scale(1.5), NoiseModel::unit(1))?, &v)?;
//! # Ok::<(), factorgraph::Error>(())
//! ```

use std::fmt::Debug;
use std::ops::{Mul, Neg};

use nalgebra::{DMatrix, DMatrixViewMut, DVector, SMatrix, SVector};

use crate::autodiff::{Dual, Real};

/// An element of a manifold, optimised through its tangent space.
///
/// `retract(delta)` moves along a tangent vector of length [`dim`](Variable::dim); `local(other)` is its
/// inverse: `x.local(&x.retract(d)) == d` for small `d`. Factors differentiate with respect to `delta`
/// at `delta = 0`, so a Jacobian block of a factor on this variable has `dim()` columns. Every
/// [`LieGroup`] is a `Variable`; implement this trait yourself only for a manifold that is not a group.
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
pub trait Variable: Clone + Debug + Send + Sync + 'static {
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

/// The operations of a Lie group over the scalar `T`, written once for values (`f64`) and for
/// automatic differentiation ([`Dual`]).
///
/// `exp` and `log` map between the group and its tangent space at the identity (dimension
/// [`tangent_dim`](Group::tangent_dim)); `log` must invert `exp` near the identity. Branches on the
/// magnitude of an argument should test its [`value`](Real::value) and keep a series that is exact
/// to first order, so that derivatives at the identity come out right.
pub trait Group<T: Real>: Clone + Debug {
    /// Dimension of the tangent space.
    fn tangent_dim(&self) -> usize;
    /// `self · other`.
    fn compose(&self, other: &Self) -> Self;
    /// `self⁻¹`.
    fn inverse(&self) -> Self;
    /// `self⁻¹ · other`.
    fn between(&self, other: &Self) -> Self {
        self.inverse().compose(other)
    }
    /// The exponential map of a tangent vector.
    fn exp(xi: &[T]) -> Self;
    /// The logarithm map, written into `out` (length [`tangent_dim`](Group::tangent_dim)).
    fn log(&self, out: &mut [T]);
}

/// Square matrices on a tangent space: `SMatrix<f64, D, D>` for a fixed dimension, `DMatrix<f64>`
/// otherwise. [`LieGroup`]'s adjoint and Jacobians are of this type, so that products of them are
/// fixed-size where the dimension is.
pub trait TangentMatrix: Clone + Debug + Send + Sync + 'static + Mul<Output = Self> + Neg<Output = Self> {
    /// The identity of dimension `dim`.
    fn identity(dim: usize) -> Self;
    /// The `dim × dim` matrix with entry `(r, c) = f(r, c)`.
    fn from_fn(dim: usize, f: impl FnMut(usize, usize) -> f64) -> Self;
    /// Copies this matrix into a view of the same shape.
    fn write_to(&self, out: DMatrixViewMut<'_, f64>);
}

impl<const D: usize> TangentMatrix for SMatrix<f64, D, D> {
    fn identity(_dim: usize) -> Self {
        SMatrix::identity()
    }
    fn from_fn(_dim: usize, f: impl FnMut(usize, usize) -> f64) -> Self {
        SMatrix::from_fn(f)
    }
    fn write_to(&self, mut out: DMatrixViewMut<'_, f64>) {
        for c in 0..D {
            for r in 0..D {
                out[(r, c)] = self[(r, c)];
            }
        }
    }
}

impl TangentMatrix for DMatrix<f64> {
    fn identity(dim: usize) -> Self {
        DMatrix::identity(dim, dim)
    }
    fn from_fn(dim: usize, f: impl FnMut(usize, usize) -> f64) -> Self {
        DMatrix::from_fn(dim, dim, f)
    }
    fn write_to(&self, mut out: DMatrixViewMut<'_, f64>) {
        out.copy_from(self);
    }
}

/// A Lie group over `f64`: what the optimisers, [`PriorFactor`](crate::PriorFactor),
/// [`BetweenFactor`](crate::BetweenFactor) and the automatic differentiation of
/// [`autodiff`](crate::autodiff) need (GTSAM's conventions, right retraction):
///
/// - `x ⊕ δ = x · Exp(δ)`, `local(x, y) = Log(x⁻¹ y)` (every `LieGroup` is a [`Variable`]);
/// - prior error `e = Log(p⁻¹ x)` with `∂e/∂x = Jr⁻¹(e)`;
/// - between error `e = Log(m⁻¹ a⁻¹ b)` with `∂e/∂b = Jr⁻¹(e)` and `∂e/∂a = −Jr⁻¹(e) Ad(g⁻¹)`,
///   `g = a⁻¹ b`.
///
/// The adjoint and the inverse right Jacobian default to the dual-number derivatives of your
/// [`Group`] code at the identity (exact to rounding); the built-in groups give closed forms. See the
/// [module documentation](crate::variable) for a complete user group in twenty lines, and
/// `testing::assert_lie_group` (feature `testing`) for its law checks.
pub trait LieGroup: Group<f64> + Send + Sync + 'static {
    /// Square matrices on the tangent space (`SMatrix<f64, D, D>` for a fixed dimension `D`).
    type Jacobian: TangentMatrix;
    /// The same group over the scalar `T` (for `Pose2` it is `Pose2<T>`).
    type Over<T: Real>: Group<T>;
    /// This element over `T`, as a constant.
    fn cast<T: Real>(&self) -> Self::Over<T>;
    /// Whether every number inside is finite (and, where the group has one, the element is valid).
    fn is_finite(&self) -> bool;
    /// `self ⊕ δ` over `T`; it needs to be exact only to first order at `δ = 0`, so a group may give
    /// a cheaper form than `cast() · Exp(δ)`.
    fn perturbed<T: Real>(&self, delta: &[T]) -> Self::Over<T> {
        self.cast::<T>().compose(&<Self::Over<T> as Group<T>>::exp(delta))
    }
    /// The adjoint `Ad_g`: `g · Exp(δ) · g⁻¹ = Exp(Ad_g δ)`.
    fn adjoint(&self) -> Self::Jacobian {
        let inv = self.inverse().cast::<Dual<CHUNK>>();
        forward_jacobian(self.tangent_dim(), |d, out| self.perturbed(d).compose(&inv).log(out))
    }
    /// The inverse right Jacobian of the exponential at `xi`: `Log(Exp(ξ) Exp(δ)) ≈ ξ + Jr⁻¹(ξ) δ`.
    fn inverse_right_jacobian(xi: &[f64]) -> Self::Jacobian {
        let x = Self::exp(xi);
        forward_jacobian(xi.len(), |d, out| x.perturbed(d).log(out))
    }
    /// `self ⊕ delta` into `out`; override to avoid allocation for heap-backed groups.
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        *out = self.compose(&Self::exp(delta));
    }
}

impl<G: LieGroup> Variable for G {
    fn dim(&self) -> usize {
        self.tangent_dim()
    }
    fn retract(&self, delta: &[f64]) -> Self {
        self.compose(&G::exp(delta))
    }
    fn local(&self, other: &Self, out: &mut [f64]) {
        self.between(other).log(out);
    }
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        LieGroup::retract_into(self, delta, out);
    }
    fn is_finite(&self) -> bool {
        LieGroup::is_finite(self)
    }
}

/// Directions seeded per forward pass of the default adjoint and Jacobian.
const CHUNK: usize = 8;

/// The `dim × dim` Jacobian of `f` at `δ = 0` by forward-mode dual numbers, [`CHUNK`] directions
/// per pass.
fn forward_jacobian<M: TangentMatrix>(dim: usize, f: impl Fn(&[Dual<CHUNK>], &mut [Dual<CHUNK>])) -> M {
    let mut jac = vec![0.0; dim * dim];
    let mut seed = vec![Dual::new(0.0); dim];
    let mut out = vec![Dual::new(0.0); dim];
    for start in (0..dim).step_by(CHUNK) {
        let end = (start + CHUNK).min(dim);
        for (k, s) in seed.iter_mut().enumerate() {
            *s = if (start..end).contains(&k) { Dual::variable(0.0, k - start) } else { Dual::new(0.0) };
        }
        f(&seed, &mut out);
        for (r, o) in out.iter().enumerate() {
            for c in start..end {
                jac[c * dim + r] = o.eps[c - start];
            }
        }
    }
    M::from_fn(dim, |r, c| jac[c * dim + r])
}

impl<T: Real, const N: usize> Group<T> for SVector<T, N> {
    fn tangent_dim(&self) -> usize {
        N
    }
    fn compose(&self, other: &Self) -> Self {
        self + other
    }
    fn inverse(&self) -> Self {
        -self
    }
    fn between(&self, other: &Self) -> Self {
        other - self
    }
    fn exp(xi: &[T]) -> Self {
        SVector::from_column_slice(xi)
    }
    fn log(&self, out: &mut [T]) {
        out.copy_from_slice(self.as_slice());
    }
}

/// Vectors are the additive group: `x ⊕ δ = x + δ`, between `b − a`, every Jacobian the identity.
impl<const N: usize> LieGroup for SVector<f64, N> {
    type Jacobian = SMatrix<f64, N, N>;
    type Over<T: Real> = SVector<T, N>;
    fn cast<T: Real>(&self) -> SVector<T, N> {
        self.map(T::constant)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
    fn perturbed<T: Real>(&self, delta: &[T]) -> SVector<T, N> {
        SVector::from_fn(|i, _| delta[i] + self[i])
    }
    fn adjoint(&self) -> Self::Jacobian {
        SMatrix::identity()
    }
    fn inverse_right_jacobian(_xi: &[f64]) -> Self::Jacobian {
        SMatrix::identity()
    }
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        for i in 0..N {
            out[i] = self[i] + delta[i];
        }
    }
}

impl<T: Real> Group<T> for DVector<T> {
    fn tangent_dim(&self) -> usize {
        self.len()
    }
    fn compose(&self, other: &Self) -> Self {
        self + other
    }
    fn inverse(&self) -> Self {
        -self
    }
    fn between(&self, other: &Self) -> Self {
        other - self
    }
    fn exp(xi: &[T]) -> Self {
        DVector::from_column_slice(xi)
    }
    fn log(&self, out: &mut [T]) {
        out.copy_from_slice(self.as_slice());
    }
}

/// Dynamic vectors, the additive group of their length.
impl LieGroup for DVector<f64> {
    type Jacobian = DMatrix<f64>;
    type Over<T: Real> = DVector<T>;
    fn cast<T: Real>(&self) -> DVector<T> {
        self.map(T::constant)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
    fn perturbed<T: Real>(&self, delta: &[T]) -> DVector<T> {
        DVector::from_fn(self.len(), |i, _| delta[i] + self[i])
    }
    fn adjoint(&self) -> DMatrix<f64> {
        DMatrix::identity(self.len(), self.len())
    }
    fn inverse_right_jacobian(xi: &[f64]) -> DMatrix<f64> {
        DMatrix::identity(xi.len(), xi.len())
    }
    fn retract_into(&self, delta: &[f64], out: &mut Self) {
        if out.len() != self.len() {
            *out = self.clone();
        }
        for i in 0..self.len() {
            out[i] = self[i] + delta[i];
        }
    }
}
