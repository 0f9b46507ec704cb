//! Variables for automatic differentiation: [`AutoVariable`] (a variable's form over any
//! [`Real`] scalar, and its retraction to first order) for vectors, [`Rot2`], [`Pose2`], [`Rot3`]
//! and [`Pose3`], with the generic geometry that residuals use ([`Rot2T`], [`Pose2T`], [`Rot3T`],
//! [`Pose3T`]).

use nalgebra::{Matrix3, SVector, Vector2, Vector3};

use super::Real;
use crate::{Pose2, Pose3, Rot2, Rot3, Variable};

/// A [`Variable`] that automatic differentiation can perturb: its value over any scalar
/// ([`Repr`](AutoVariable::Repr)) and its retraction there.
///
/// `perturbed(δ)` must equal `retract(δ)` in value at `δ = 0` and in its first derivatives there
/// (a first-order expansion of the retraction suffices: only the Jacobian at `δ = 0` is taken).
/// A variable of your own implements this to be used in [`AutoFactor1`](super::AutoFactor1) and
/// friends:
///
/// ```
/// use factorgraph::autodiff::{AutoVariable, Real};
/// use factorgraph::Variable;
/// /// A positive scale, optimised through its logarithm: s ⊕ δ = s · exp(δ).
/// #[derive(Clone, Debug)]
/// struct Scale(f64);
/// impl Variable for Scale {
///     fn dim(&self) -> usize { 1 }
///     fn retract(&self, d: &[f64]) -> Self { Scale(self.0 * d[0].exp()) }
///     fn local(&self, o: &Self, out: &mut [f64]) { out[0] = (o.0 / self.0).ln() }
///     fn is_finite(&self) -> bool { self.0.is_finite() }
/// }
/// impl AutoVariable for Scale {
///     const DIM: usize = 1;
///     type Repr<T: Real> = T;
///     fn constant<T: Real>(&self) -> T { T::constant(self.0) }
///     fn perturbed<T: Real>(&self, d: &[T]) -> T { d[0].exp() * self.0 }
/// }
/// ```
pub trait AutoVariable: Variable {
    /// The tangent dimension ([`Variable::dim`] as a constant).
    const DIM: usize;
    /// This variable with scalar `T`.
    type Repr<T: Real>: Clone + std::fmt::Debug;
    /// The value over `T`, as a constant.
    fn constant<T: Real>(&self) -> Self::Repr<T>;
    /// `self ⊕ δ` over `T`, exact to first order at `δ = 0` (`delta.len() == DIM`).
    fn perturbed<T: Real>(&self, delta: &[T]) -> Self::Repr<T>;
}

impl<const N: usize> AutoVariable for SVector<f64, N> {
    const DIM: usize = N;
    type Repr<T: Real> = SVector<T, N>;
    fn constant<T: Real>(&self) -> SVector<T, N> {
        self.map(T::constant)
    }
    fn perturbed<T: Real>(&self, delta: &[T]) -> SVector<T, N> {
        SVector::from_fn(|i, _| delta[i] + self[i])
    }
}

/// A planar rotation over any scalar, as `(cos θ, sin θ)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot2T<T> {
    /// `cos θ`.
    pub c: T,
    /// `sin θ`.
    pub s: T,
}

impl<T: Real> Rot2T<T> {
    /// The rotation by `theta`.
    pub fn new(theta: T) -> Self {
        let (s, c) = theta.sin_cos();
        Rot2T { c, s }
    }
    /// From a [`Rot2`], as a constant.
    pub fn from_rot(r: &Rot2) -> Self {
        Rot2T { c: T::constant(r.cos()), s: T::constant(r.sin()) }
    }
    /// The angle, `atan2(s, c)`.
    pub fn angle(&self) -> T {
        self.s.atan2(self.c)
    }
    /// The inverse.
    pub fn inverse(&self) -> Self {
        Rot2T { c: self.c, s: -self.s }
    }
    /// `self · o`.
    pub fn compose(&self, o: &Self) -> Self {
        Rot2T { c: self.c * o.c - self.s * o.s, s: self.s * o.c + self.c * o.s }
    }
    /// `R p`.
    pub fn rotate(&self, p: &Vector2<T>) -> Vector2<T> {
        Vector2::new(self.c * p.x - self.s * p.y, self.s * p.x + self.c * p.y)
    }
    /// `Rᵀ p`.
    pub fn unrotate(&self, p: &Vector2<T>) -> Vector2<T> {
        Vector2::new(self.c * p.x + self.s * p.y, self.c * p.y - self.s * p.x)
    }
}

impl AutoVariable for Rot2 {
    const DIM: usize = 1;
    type Repr<T: Real> = Rot2T<T>;
    fn constant<T: Real>(&self) -> Rot2T<T> {
        Rot2T::from_rot(self)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Rot2T<T> {
        // R · (1, δ): the rotation by δ to first order
        let (c, s) = (self.cos(), self.sin());
        Rot2T { c: d[0] * -s + c, s: d[0] * c + s }
    }
}

/// A planar pose over any scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2T<T> {
    /// The translation.
    pub t: Vector2<T>,
    /// The rotation.
    pub r: Rot2T<T>,
}

impl<T: Real> Pose2T<T> {
    /// From a [`Pose2`], as a constant.
    pub fn from_pose(p: &Pose2) -> Self {
        Pose2T { t: p.translation().map(T::constant), r: Rot2T::from_rot(&p.rotation()) }
    }
    /// The inverse.
    pub fn inverse(&self) -> Self {
        let ri = self.r.inverse();
        Pose2T { t: -ri.rotate(&self.t), r: ri }
    }
    /// `self · o`.
    pub fn compose(&self, o: &Self) -> Self {
        Pose2T { t: self.t + self.r.rotate(&o.t), r: self.r.compose(&o.r) }
    }
    /// `self⁻¹ · o`.
    pub fn between(&self, o: &Self) -> Self {
        Pose2T { t: self.r.unrotate(&(o.t - self.t)), r: self.r.inverse().compose(&o.r) }
    }
    /// `R p + t`.
    pub fn transform_from(&self, p: &Vector2<T>) -> Vector2<T> {
        self.r.rotate(p) + self.t
    }
    /// `Rᵀ (p − t)`.
    pub fn transform_to(&self, p: &Vector2<T>) -> Vector2<T> {
        self.r.unrotate(&(p - self.t))
    }
    /// The logarithm map `(ρx, ρy, θ)` ([`Pose2::logmap`]).
    pub fn logmap(&self) -> SVector<T, 3> {
        let w = self.r.angle();
        let hw = w * 0.5;
        let hc = if w.value().abs() < 1e-4 { T::one() - w * w / 12.0 } else { hw / hw.tan() };
        SVector::<T, 3>::new(hc * self.t.x + hw * self.t.y, hc * self.t.y - hw * self.t.x, w)
    }
}

impl AutoVariable for Pose2 {
    const DIM: usize = 3;
    type Repr<T: Real> = Pose2T<T>;
    fn constant<T: Real>(&self) -> Pose2T<T> {
        Pose2T::from_pose(self)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Pose2T<T> {
        let x = Pose2T::<T>::from_pose(self);
        let r = self.rotation().perturbed(&d[2..3]);
        Pose2T { t: x.t + x.r.rotate(&Vector2::new(d[0], d[1])), r }
    }
}

/// The skew-symmetric matrix `[w]×` over any scalar.
pub fn skew_t<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -w.z, w.y, w.z, z, -w.x, -w.y, w.x, z)
}

/// A rotation of space over any scalar, as its matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot3T<T> {
    /// The rotation matrix.
    pub m: Matrix3<T>,
}

impl<T: Real> Rot3T<T> {
    /// From a [`Rot3`], as a constant.
    pub fn from_rot(r: &Rot3) -> Self {
        Rot3T { m: r.matrix().map(T::constant) }
    }
    /// The inverse.
    pub fn inverse(&self) -> Self {
        Rot3T { m: self.m.transpose() }
    }
    /// `self · o`.
    pub fn compose(&self, o: &Self) -> Self {
        Rot3T { m: self.m * o.m }
    }
    /// `self⁻¹ · o`.
    pub fn between(&self, o: &Self) -> Self {
        Rot3T { m: self.m.transpose() * o.m }
    }
    /// `R p`.
    pub fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.m * p
    }
    /// `Rᵀ p`.
    pub fn unrotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.m.tr_mul(p)
    }
    /// The logarithm map `ω` from the matrix: `θ = atan2(‖v‖/2, (tr R − 1)/2)`, `ω = θ v / ‖v‖`
    /// with `v = vee(R − Rᵀ)`, and `ω = v/2` (exact to first order) where `‖v‖ < 1e-8`. Within about
    /// 1e-6 rad of π the axis is ill-conditioned, as for any logarithm of a matrix.
    pub fn logmap(&self) -> Vector3<T> {
        let m = &self.m;
        let v = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
        let n2 = v.x * v.x + v.y * v.y + v.z * v.z;
        if n2.value() < 1e-16 {
            return v * T::constant(0.5);
        }
        let n = n2.sqrt();
        let cos = (m[(0, 0)] + m[(1, 1)] + m[(2, 2)] - 1.0) * 0.5;
        let theta = (n * 0.5).atan2(cos);
        v * (theta / n)
    }
}

impl AutoVariable for Rot3 {
    const DIM: usize = 3;
    type Repr<T: Real> = Rot3T<T>;
    fn constant<T: Real>(&self) -> Rot3T<T> {
        Rot3T::from_rot(self)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Rot3T<T> {
        // R (I + [δ]×)
        let r = Rot3T::<T>::from_rot(self);
        let k = skew_t(&Vector3::new(d[0], d[1], d[2]));
        Rot3T { m: r.m + r.m * k }
    }
}

/// A pose of space over any scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose3T<T> {
    /// The rotation.
    pub r: Rot3T<T>,
    /// The translation.
    pub t: Vector3<T>,
}

impl<T: Real> Pose3T<T> {
    /// From a [`Pose3`], as a constant.
    pub fn from_pose(p: &Pose3) -> Self {
        Pose3T { r: Rot3T::from_rot(&p.rotation()), t: p.translation().map(T::constant) }
    }
    /// The inverse.
    pub fn inverse(&self) -> Self {
        Pose3T { r: self.r.inverse(), t: -self.r.unrotate(&self.t) }
    }
    /// `self · o`.
    pub fn compose(&self, o: &Self) -> Self {
        Pose3T { r: self.r.compose(&o.r), t: self.t + self.r.rotate(&o.t) }
    }
    /// `self⁻¹ · o`.
    pub fn between(&self, o: &Self) -> Self {
        Pose3T { r: self.r.between(&o.r), t: self.r.unrotate(&(o.t - self.t)) }
    }
    /// `R p + t`.
    pub fn transform_from(&self, p: &Vector3<T>) -> Vector3<T> {
        self.r.rotate(p) + self.t
    }
    /// `Rᵀ (p − t)`.
    pub fn transform_to(&self, p: &Vector3<T>) -> Vector3<T> {
        self.r.unrotate(&(p - self.t))
    }
    /// The logarithm map `(ω, v)` ([`Pose3::logmap`]): `v = Jl(ω)⁻¹ t`.
    pub fn logmap(&self) -> SVector<T, 6> {
        let w = self.r.logmap();
        let t2 = w.x * w.x + w.y * w.y + w.z * w.z;
        // (1 − (θ/2) cot(θ/2)) / θ², by its series below the small-angle switch
        let c = if t2.value() < 1e-6 {
            T::constant(1.0 / 12.0) + t2 / 720.0
        } else {
            let h = t2.sqrt() * 0.5;
            (T::one() - h / h.tan()) / t2
        };
        let k = skew_t(&w);
        let v = self.t - k * self.t * T::constant(0.5) + k * (k * self.t) * c;
        SVector::<T, 6>::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }
}

impl AutoVariable for Pose3 {
    const DIM: usize = 6;
    type Repr<T: Real> = Pose3T<T>;
    fn constant<T: Real>(&self) -> Pose3T<T> {
        Pose3T::from_pose(self)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Pose3T<T> {
        let x = Pose3T::<T>::from_pose(self);
        let r = self.rotation().perturbed(&d[..3]);
        Pose3T { r, t: x.t + x.r.rotate(&Vector3::new(d[3], d[4], d[5])) }
    }
}
