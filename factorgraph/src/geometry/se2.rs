//! Planar rotations and rigid transforms: [`Rot2`] (SO(2)) and [`Pose2`] (SE(2)), generic over the
//! scalar (`f64` by default; [`Dual`](crate::autodiff::Dual) numbers for automatic differentiation).
//!
//! Both retract on the right through the exponential map: `x ⊕ δ = x · Exp(δ)`, `local(x, y) =
//! Log(x⁻¹ y)`, tangent order `(ρx, ρy, θ)` for `Pose2` as in GTSAM. Prior and between factors use
//! the exact Jacobians of `Log`, i.e. the inverse right Jacobian `Jr⁻¹` (GTSAM approximates it by
//! the identity; why this chart: docs/DESIGN.md, "Measured choices").

use std::fmt;
use std::ops::Mul;

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use crate::autodiff::Real;
use crate::{Group, LieGroup};

/// A rotation in the plane, stored as `(cos θ, sin θ)`, over the scalar `T` (`f64` by default).
///
/// ```
/// use factorgraph::Rot2;
/// let r = Rot2::new(std::f64::consts::FRAC_PI_2);
/// let p = r.rotate(&nalgebra::Vector2::new(1.0, 0.0));
/// assert!((p.y - 1.0).abs() < 1e-12);
/// ```
#[derive(Copy, Clone, PartialEq)]
pub struct Rot2<T = f64> {
    c: T,
    s: T,
}

impl Rot2 {
    /// The identity rotation.
    pub fn identity() -> Rot2 {
        Rot2 { c: 1.0, s: 0.0 }
    }
    /// This rotation over the scalar `T`, as a constant (for residuals over dual numbers).
    pub fn cast<T: Real>(&self) -> Rot2<T> {
        Rot2 { c: T::constant(self.c), s: T::constant(self.s) }
    }
}

impl<T: Real> Rot2<T> {
    /// The rotation by `theta` radians (counter-clockwise).
    pub fn new(theta: T) -> Rot2<T> {
        let (s, c) = theta.sin_cos();
        Rot2 { c, s }
    }
    /// The rotation whose cosine and sine are proportional to `(c, s)` (normalised; not both zero).
    pub fn from_cos_sin(c: T, s: T) -> Rot2<T> {
        Rot2::normalized(c, s)
    }
    /// The rotation with exactly this cosine and sine, taken as given: for restoring a stored
    /// rotation to the bit (`c² + s² = 1` is the caller's to keep; [`from_cos_sin`](Rot2::from_cos_sin)
    /// normalises).
    ///
    /// ```
    /// use factorgraph::Rot2;
    /// let r = Rot2::new(0.3);
    /// assert_eq!(Rot2::from_cos_sin_exact(r.cos(), r.sin()), r);
    /// ```
    pub fn from_cos_sin_exact(c: T, s: T) -> Rot2<T> {
        Rot2 { c, s }
    }
    /// The angle in `(−π, π]`.
    pub fn angle(&self) -> T {
        self.s.atan2(self.c)
    }
    /// `cos θ`.
    pub fn cos(&self) -> T {
        self.c
    }
    /// `sin θ`.
    pub fn sin(&self) -> T {
        self.s
    }
    /// The 2 × 2 rotation matrix.
    pub fn matrix(&self) -> Matrix2<T> {
        Matrix2::new(self.c, -self.s, self.s, self.c)
    }
    /// The inverse rotation.
    pub fn inverse(&self) -> Rot2<T> {
        Rot2 { c: self.c, s: -self.s }
    }
    /// `self · o`, re-normalised (composition drifts from unit length by rounding).
    pub fn compose(&self, o: &Rot2<T>) -> Rot2<T> {
        Rot2::normalized(self.c * o.c - self.s * o.s, self.s * o.c + self.c * o.s)
    }
    /// `self⁻¹ · o`.
    pub fn between(&self, o: &Rot2<T>) -> Rot2<T> {
        self.inverse().compose(o)
    }
    /// `R p`.
    pub fn rotate(&self, p: &Vector2<T>) -> Vector2<T> {
        Vector2::new(self.c * p.x - self.s * p.y, self.s * p.x + self.c * p.y)
    }
    /// `Rᵀ p`.
    pub fn unrotate(&self, p: &Vector2<T>) -> Vector2<T> {
        Vector2::new(self.c * p.x + self.s * p.y, -self.s * p.x + self.c * p.y)
    }
    /// Re-normalises `(cos, sin)` to unit length.
    fn normalized(c: T, s: T) -> Rot2<T> {
        let n = (c * c + s * s).sqrt();
        Rot2 { c: c / n, s: s / n }
    }
}

impl<T: Real> Mul for Rot2<T> {
    type Output = Rot2<T>;
    fn mul(self, o: Rot2<T>) -> Rot2<T> {
        self.compose(&o)
    }
}

impl<T: Real> fmt::Debug for Rot2<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Rot2({} rad)", self.angle().value())
    }
}

impl<T: Real> Group<T> for Rot2<T> {
    fn tangent_dim(&self) -> usize {
        1
    }
    fn compose(&self, other: &Self) -> Self {
        Rot2::compose(self, other)
    }
    fn inverse(&self) -> Self {
        Rot2::inverse(self)
    }
    fn exp(xi: &[T]) -> Self {
        Rot2::new(xi[0])
    }
    fn log(&self, out: &mut [T]) {
        out[0] = self.angle();
    }
}

/// SO(2) is commutative: its adjoint and the Jacobians of `Exp`/`Log` are 1.
impl LieGroup for Rot2 {
    type Jacobian = nalgebra::Matrix1<f64>;
    type Over<T: Real> = Rot2<T>;
    fn cast<T: Real>(&self) -> Rot2<T> {
        Rot2::cast(self)
    }
    fn is_finite(&self) -> bool {
        self.c.is_finite() && self.s.is_finite()
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Rot2<T> {
        // R · (1, δ): the rotation by δ to first order
        Rot2 { c: d[0] * -self.s + self.c, s: d[0] * self.c + self.s }
    }
    fn adjoint(&self) -> Self::Jacobian {
        nalgebra::Matrix1::new(1.0)
    }
    fn inverse_right_jacobian(_xi: &[f64]) -> Self::Jacobian {
        nalgebra::Matrix1::new(1.0)
    }
}

/// A rigid transform of the plane: translation `t` and rotation `R`, mapping body to world as
/// `p ↦ R p + t`, over the scalar `T` (`f64` by default). Tangent order `(x, y, θ)` as in GTSAM.
///
/// ```
/// use factorgraph::{Pose2, Variable};
/// let a = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
/// let b = a.retract(&[1.0, 0.0, 0.0]); // one metre forward in a's frame
/// assert!((b.x() - 1.0).abs() < 1e-12 && (b.y() - 3.0).abs() < 1e-12);
/// let d = a.local_vec(&b);
/// assert!((d[0] - 1.0).abs() < 1e-12);
/// ```
#[derive(Copy, Clone, PartialEq)]
pub struct Pose2<T = f64> {
    t: Vector2<T>,
    r: Rot2<T>,
}

impl Pose2 {
    /// The identity transform.
    pub fn identity() -> Pose2 {
        Pose2 { t: Vector2::zeros(), r: Rot2::identity() }
    }
    /// This pose over the scalar `T`, as a constant (for residuals over dual numbers).
    pub fn cast<T: Real>(&self) -> Pose2<T> {
        Pose2 { t: self.t.map(T::constant), r: self.r.cast() }
    }
    /// The adjoint `Ad_g` in tangent order `(ρx, ρy, θ)`: `g · Exp(δ) · g⁻¹ = Exp(Ad_g δ)`.
    pub fn adjoint(&self) -> Matrix3<f64> {
        let (c, s) = (self.r.c, self.r.s);
        Matrix3::new(c, -s, self.t.y, s, c, -self.t.x, 0.0, 0.0, 1.0)
    }
}

impl<T: Real> Pose2<T> {
    /// The pose at `(x, y)` with heading `theta` radians.
    pub fn new(x: T, y: T, theta: T) -> Pose2<T> {
        Pose2 { t: Vector2::new(x, y), r: Rot2::new(theta) }
    }
    /// From a translation and a rotation.
    pub fn from_parts(t: Vector2<T>, r: Rot2<T>) -> Pose2<T> {
        Pose2 { t, r }
    }
    /// x coordinate of the translation.
    pub fn x(&self) -> T {
        self.t.x
    }
    /// y coordinate of the translation.
    pub fn y(&self) -> T {
        self.t.y
    }
    /// Heading in `(−π, π]`.
    pub fn theta(&self) -> T {
        self.r.angle()
    }
    /// The translation.
    pub fn translation(&self) -> Vector2<T> {
        self.t
    }
    /// The rotation.
    pub fn rotation(&self) -> Rot2<T> {
        self.r
    }
    /// The inverse transform.
    pub fn inverse(&self) -> Pose2<T> {
        let ri = self.r.inverse();
        Pose2 { t: -ri.rotate(&self.t), r: ri }
    }
    /// `self · o`.
    pub fn compose(&self, o: &Pose2<T>) -> Pose2<T> {
        Pose2 { t: self.t + self.r.rotate(&o.t), r: self.r.compose(&o.r) }
    }
    /// `self⁻¹ · o`.
    pub fn between(&self, o: &Pose2<T>) -> Pose2<T> {
        let ri = self.r.inverse();
        Pose2 { t: ri.rotate(&(o.t - self.t)), r: ri.compose(&o.r) }
    }
    /// Maps a point from this pose's frame to the world: `R p + t`.
    pub fn transform_from(&self, p: &Vector2<T>) -> Vector2<T> {
        self.r.rotate(p) + self.t
    }
    /// Maps a world point into this pose's frame: `Rᵀ (p − t)`.
    pub fn transform_to(&self, p: &Vector2<T>) -> Vector2<T> {
        self.r.unrotate(&(p - self.t))
    }
    /// The exponential map of SE(2): `(ρx, ρy, θ) ↦ (V(θ) ρ, Rot(θ))`.
    ///
    /// ```
    /// use factorgraph::Pose2;
    /// let p = Pose2::expmap(&[1.0, 0.0, std::f64::consts::PI]);
    /// assert!((p.y() - 2.0 / std::f64::consts::PI).abs() < 1e-12); // a half circle of length 1
    /// ```
    pub fn expmap(v: &[T]) -> Pose2<T> {
        let w = v[2];
        let (s, c) = w.sin_cos();
        // (1 − cos θ)/θ written as 2 sin²(θ/2)/θ, which does not cancel for small θ
        let (a, b) = if w.value().abs() < 1e-4 {
            (T::one() - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
        } else {
            (s / w, (w * 0.5).sin().powi(2) * 2.0 / w)
        };
        Pose2 { t: Vector2::new(a * v[0] - b * v[1], b * v[0] + a * v[1]), r: Rot2 { c, s } }
    }
    /// The logarithm map `(ρx, ρy, θ)`, inverse of [`expmap`](Pose2::expmap) for `θ ∈ (−π, π]`.
    pub fn logmap(&self) -> Vector3<T> {
        let w = self.r.angle();
        // V(θ)⁻¹ = (θ/2) [[cot(θ/2), 1], [−1, cot(θ/2)]]
        let hc = if w.value().abs() < 1e-4 { T::one() - w * w / 12.0 } else { (w * 0.5) / (w * 0.5).tan() };
        let hw = w * 0.5;
        Vector3::new(hc * self.t.x + hw * self.t.y, -hw * self.t.x + hc * self.t.y, w)
    }
}

/// The blocks of SE(2)'s right Jacobian at `ξ = (ρ1, ρ2, θ)`: `Jr = [[a11, a12, b1], [−a12, a11, b2],
/// [0, 0, 1]]` (Solà et al., "A micro Lie theory", eq. 163), by series below θ = 1e-5.
fn right_jacobian_parts(xi: &[f64]) -> (f64, f64, f64, f64) {
    let (r1, r2, th) = (xi[0], xi[1], xi[2]);
    let s = th.sin();
    if th.abs() < 1e-5 {
        let t2 = th * th;
        (
            1.0 - t2 / 6.0,
            th / 2.0 - th * t2 / 24.0,
            -r2 / 2.0 + r1 * th / 6.0 + r2 * t2 / 24.0,
            r1 / 2.0 + r2 * th / 6.0 - r1 * t2 / 24.0,
        )
    } else {
        let t2 = th * th;
        let omc = 2.0 * (0.5 * th).sin().powi(2); // 1 − cos θ without cancellation
        (s / th, omc / th, (th * r1 - r2 * omc - r1 * s) / t2, (r1 * omc + th * r2 - r2 * s) / t2)
    }
}

/// The right Jacobian of SE(2)'s exponential: `Exp(ξ + δ) ≈ Exp(ξ) Exp(Jr(ξ) δ)`.
pub(super) fn right_jacobian(xi: &[f64]) -> Matrix3<f64> {
    let (a11, a12, b1, b2) = right_jacobian_parts(xi);
    Matrix3::new(a11, a12, b1, -a12, a11, b2, 0.0, 0.0, 1.0)
}

/// The inverse right Jacobian: `Log(Exp(ξ) Exp(δ)) ≈ ξ + Jr⁻¹(ξ) δ`. `Jr` has block structure
/// `[[A, b], [0, 1]]`, so `Jr⁻¹ = [[A⁻¹, −A⁻¹ b], [0, 1]]`.
pub(super) fn inverse_right_jacobian(xi: &[f64]) -> Matrix3<f64> {
    let (a11, a12, b1, b2) = right_jacobian_parts(xi);
    // A = [[a11, a12], [−a12, a11]]: a scaled rotation, inverse [[a11, −a12], [a12, a11]] / det.
    let det = a11 * a11 + a12 * a12;
    let (i11, i12) = (a11 / det, -a12 / det);
    let (i21, i22) = (a12 / det, a11 / det);
    Matrix3::new(i11, i12, -(i11 * b1 + i12 * b2), i21, i22, -(i21 * b1 + i22 * b2), 0.0, 0.0, 1.0)
}

impl<T: Real> Mul for Pose2<T> {
    type Output = Pose2<T>;
    fn mul(self, o: Pose2<T>) -> Pose2<T> {
        self.compose(&o)
    }
}

impl<T: Real> fmt::Debug for Pose2<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Pose2(x: {}, y: {}, θ: {})", self.t.x.value(), self.t.y.value(), self.theta().value())
    }
}

impl<T: Real> Group<T> for Pose2<T> {
    fn tangent_dim(&self) -> usize {
        3
    }
    fn compose(&self, other: &Self) -> Self {
        Pose2::compose(self, other)
    }
    fn inverse(&self) -> Self {
        Pose2::inverse(self)
    }
    fn between(&self, other: &Self) -> Self {
        Pose2::between(self, other)
    }
    fn exp(xi: &[T]) -> Self {
        Pose2::expmap(xi)
    }
    fn log(&self, out: &mut [T]) {
        out.copy_from_slice(self.logmap().as_slice());
    }
}

impl LieGroup for Pose2 {
    type Jacobian = Matrix3<f64>;
    type Over<T: Real> = Pose2<T>;
    fn cast<T: Real>(&self) -> Pose2<T> {
        Pose2::cast(self)
    }
    fn is_finite(&self) -> bool {
        self.t.iter().all(|v| v.is_finite()) && LieGroup::is_finite(&self.r)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Pose2<T> {
        let x: Pose2<T> = self.cast();
        Pose2 { t: x.t + x.r.rotate(&Vector2::new(d[0], d[1])), r: self.r.perturbed(&d[2..3]) }
    }
    fn adjoint(&self) -> Matrix3<f64> {
        Pose2::adjoint(self)
    }
    fn inverse_right_jacobian(xi: &[f64]) -> Matrix3<f64> {
        inverse_right_jacobian(xi)
    }
}

#[cfg(test)]
mod tests {
    use super::super::wrap_angle;
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = 0.3 + f64::from(k) * PI;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI);
            assert_relative_eq!(w.sin(), a.sin(), epsilon = 1e-9);
            assert_relative_eq!(w.cos(), a.cos(), epsilon = 1e-9);
        }
        assert_eq!(wrap_angle(-PI), PI);
    }

    #[test]
    fn exp_log_round_trip_and_adjoint() {
        for v in [[0.3, -0.2, 1e-9], [1.0, 2.0, 3.0], [-4.0, 0.5, -2.5], [0.1, 0.1, 1e-6]] {
            let back = Pose2::expmap(&v).logmap();
            for k in 0..3 {
                assert_relative_eq!(back[k], v[k], epsilon = 1e-9);
            }
        }
        let g = Pose2::new(1.0, -2.0, 0.8);
        let d = [0.2, -0.1, 0.3];
        let lhs = g * Pose2::expmap(&d) * g.inverse();
        let ad = g.adjoint() * nalgebra::Vector3::from_column_slice(&d);
        let rhs = Pose2::expmap(ad.as_slice());
        assert_relative_eq!(lhs.x(), rhs.x(), epsilon = 1e-12);
        assert_relative_eq!(lhs.y(), rhs.y(), epsilon = 1e-12);
        assert_relative_eq!(lhs.theta(), rhs.theta(), epsilon = 1e-12);
    }

    #[test]
    fn pose_compose_inverse() {
        let a = Pose2::new(1.0, -2.0, 0.7);
        let b = Pose2::new(-0.5, 3.0, -2.1);
        let i = a * a.inverse();
        assert_relative_eq!(i.x(), 0.0, epsilon = 1e-12);
        assert_relative_eq!(i.theta(), 0.0, epsilon = 1e-12);
        let g = a.between(&b);
        let b2 = a * g;
        assert_relative_eq!(b2.x(), b.x(), epsilon = 1e-12);
        assert_relative_eq!(b2.y(), b.y(), epsilon = 1e-12);
        assert_relative_eq!(b2.theta(), b.theta(), epsilon = 1e-12);
        let p = Vector2::new(0.3, 0.4);
        assert_relative_eq!(a.transform_to(&a.transform_from(&p)), p, epsilon = 1e-12);
    }
}
