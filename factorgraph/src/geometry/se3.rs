//! Rigid transforms of space: [`Pose3`] (SE(3)), generic over the scalar (`f64` by default), tangent `(ω, v)` rotation first as in GTSAM, with
//! the full exponential map as retraction and the Jacobians of its operations.

use std::fmt;
use std::ops::Mul;

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3, Vector6};

use super::so3::{
    SMALL_ANGLE, so3_inverse_left_jacobian, so3_inverse_right_jacobian, so3_left_jacobian, so3_right_jacobian,
};
use super::{Rot3, set, skew};
use crate::autodiff::Real;
use crate::{Group, LieGroup};

/// The lower-left block `Q(ρ, φ)` of SE(3)'s left Jacobian `Jl = [[Jl(φ), 0], [Q, Jl(φ)]]` in
/// tangent order `(φ, ρ)` (Barfoot, "State Estimation for Robotics", eq. 7.86).
fn q_block(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let t2 = theta * theta;
    // (θ − sin θ)/θ³, (θ² + 2 cos θ − 2)/(2θ⁴), (2θ − 3 sin θ + θ cos θ)/(2θ⁵)
    let (a, b, c) = if theta < SMALL_ANGLE {
        (1.0 / 6.0 - t2 / 120.0, 1.0 / 24.0 - t2 / 720.0, 1.0 / 120.0 - t2 / 2520.0)
    } else {
        let (s, co) = theta.sin_cos();
        let t4 = t2 * t2;
        (
            (theta - s) / (t2 * theta),
            (t2 + 2.0 * co - 2.0) / (2.0 * t4),
            (2.0 * theta - 3.0 * s + theta * co) / (2.0 * t4 * theta),
        )
    };
    let p = skew(phi);
    let r = skew(rho);
    let pr = p * r;
    let rp = r * p;
    let prp = pr * p;
    0.5 * r + a * (pr + rp + prp) + b * (p * pr + rp * p - 3.0 * prp) + c * (prp * p + p * prp)
}

/// The right Jacobian of SE(3)'s exponential, tangent `(ω, v)`: `Exp(ξ + δ) ≈ Exp(ξ) Exp(Jr(ξ) δ)`.
///
/// ```
/// use factorgraph::{Pose3, geometry::se3_right_jacobian};
/// use nalgebra::Vector6;
/// let xi = Vector6::new(0.3, -0.5, 1.1, 1.0, 2.0, -0.5);
/// let d = Vector6::new(1e-6, 2e-6, -1e-6, 3e-6, -1e-6, 1e-6);
/// let lhs = Pose3::expmap(&(xi + d));
/// let rhs = Pose3::expmap(&xi) * Pose3::expmap(&(se3_right_jacobian(&xi) * d));
/// assert!(lhs.between(&rhs).logmap().norm() < 1e-11);
/// ```
pub fn se3_right_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
    let w: Vector3<f64> = xi.fixed_rows::<3>(0).into();
    let v: Vector3<f64> = xi.fixed_rows::<3>(3).into();
    let jr = so3_right_jacobian(&w);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&jr);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&jr);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&q_block(&(-v), &(-w))); // Jr(ξ) = Jl(−ξ)
    m
}

/// The inverse of [`se3_right_jacobian`]: `Log(Exp(ξ) Exp(δ)) ≈ ξ + Jr⁻¹(ξ) δ`, from the block
/// inverse `[[J⁻¹, 0], [−J⁻¹ Q J⁻¹, J⁻¹]]`.
pub fn se3_inverse_right_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
    let w: Vector3<f64> = xi.fixed_rows::<3>(0).into();
    let v: Vector3<f64> = xi.fixed_rows::<3>(3).into();
    let ji = so3_inverse_right_jacobian(&w);
    let q = q_block(&(-v), &(-w));
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&ji);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&ji);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-ji * q * ji));
    m
}

/// A rigid transform of space: rotation `R` and translation `t`, mapping body to world as
/// `p ↦ R p + t`, over the scalar `T` (`f64` by default). Tangent `(ωx, ωy, ωz, vx, vy, vz)`,
/// rotation first (GTSAM's order).
///
/// ```
/// use factorgraph::{Pose3, Rot3, Variable};
/// use nalgebra::Vector3;
/// let a = Pose3::from_parts(Rot3::expmap(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)), Vector3::new(1.0, 2.0, 0.0));
/// let b = a.retract(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]); // one metre forward in a's frame
/// assert!((b.translation() - Vector3::new(1.0, 3.0, 0.0)).norm() < 1e-12);
/// assert!((a.local_vec(&b)[3] - 1.0).abs() < 1e-12);
/// ```
#[derive(Copy, Clone, PartialEq)]
pub struct Pose3<T = f64> {
    r: Rot3<T>,
    t: Vector3<T>,
}

impl<T: Real> Pose3<T> {
    /// From a rotation and a translation.
    pub fn from_parts(r: Rot3<T>, t: Vector3<T>) -> Pose3<T> {
        Pose3 { r, t }
    }
    /// The rotation.
    pub fn rotation(&self) -> Rot3<T> {
        self.r
    }
    /// The translation.
    pub fn translation(&self) -> Vector3<T> {
        self.t
    }
    /// The inverse transform `(Rᵀ, −Rᵀ t)`.
    pub fn inverse(&self) -> Pose3<T> {
        let ri = self.r.inverse();
        Pose3 { r: ri, t: -ri.rotate(&self.t) }
    }
    /// `self · other`.
    pub fn compose(&self, o: &Pose3<T>) -> Pose3<T> {
        Pose3 { r: self.r.compose(&o.r), t: self.t + self.r.rotate(&o.t) }
    }
    /// `self⁻¹ · other`.
    pub fn between(&self, other: &Pose3<T>) -> Pose3<T> {
        Pose3 { r: self.r.between(&other.r), t: self.r.unrotate(&(other.t - self.t)) }
    }
    /// Maps a point from this pose's frame to the world: `R p + t`.
    pub fn transform_from(&self, p: &Vector3<T>) -> Vector3<T> {
        self.r.rotate(p) + self.t
    }
    /// Maps a world point into this pose's frame: `Rᵀ (p − t)`.
    pub fn transform_to(&self, p: &Vector3<T>) -> Vector3<T> {
        self.r.unrotate(&(p - self.t))
    }
    /// The exponential map of SE(3): `(ω, v) ↦ (Exp(ω), Jl(ω) v)`.
    pub fn expmap(xi: &Vector6<T>) -> Pose3<T> {
        let w = Vector3::new(xi[0], xi[1], xi[2]);
        let v = Vector3::new(xi[3], xi[4], xi[5]);
        Pose3 { r: Rot3::expmap(&w), t: so3_left_jacobian(&w) * v }
    }
    /// The logarithm map, inverse of [`expmap`](Pose3::expmap) with `|ω| ≤ π`.
    pub fn logmap(&self) -> Vector6<T> {
        let w = self.r.logmap();
        let v = so3_inverse_left_jacobian(&w) * self.t;
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }
}

impl Pose3 {
    /// The identity transform.
    pub fn identity() -> Pose3 {
        Pose3 { r: Rot3::identity(), t: Vector3::zeros() }
    }

    /// This pose over the scalar `T`, as a constant (for residuals over dual numbers).
    pub fn cast<T: Real>(&self) -> Pose3<T> {
        Pose3 { r: self.r.cast(), t: self.t.map(T::constant) }
    }

    /// [`inverse`](Pose3::inverse) with `∂/∂self = −Ad(self)`.
    pub fn inverse_jac(&self, h: Option<&mut Matrix6<f64>>) -> Pose3 {
        set(h, || -self.adjoint());
        self.inverse()
    }

    /// `self · other` with `∂/∂self = Ad(other⁻¹)` and `∂/∂other = I`.
    pub fn compose_jac(&self, other: &Pose3, h1: Option<&mut Matrix6<f64>>, h2: Option<&mut Matrix6<f64>>) -> Pose3 {
        set(h1, || other.inverse().adjoint());
        set(h2, Matrix6::identity);
        *self * *other
    }

    /// [`between`](Pose3::between) with `∂/∂self = −Ad(g⁻¹)` (`g` the result) and `∂/∂other = I`.
    pub fn between_jac(&self, other: &Pose3, h1: Option<&mut Matrix6<f64>>, h2: Option<&mut Matrix6<f64>>) -> Pose3 {
        let g = self.between(other);
        set(h1, || -g.inverse().adjoint());
        set(h2, Matrix6::identity);
        g
    }

    /// [`transform_from`](Pose3::transform_from) with `∂/∂pose = [−R [p]×, R]` and `∂/∂p = R`.
    pub fn transform_from_jac(
        &self,
        p: &Vector3<f64>,
        h_pose: Option<&mut Matrix3x6<f64>>,
        h_p: Option<&mut Matrix3<f64>>,
    ) -> Vector3<f64> {
        let r = self.r.matrix();
        set(h_pose, || {
            let mut h = Matrix3x6::zeros();
            h.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-r * skew(p)));
            h.fixed_view_mut::<3, 3>(0, 3).copy_from(&r);
            h
        });
        set(h_p, || r);
        r * p + self.t
    }

    /// [`transform_to`](Pose3::transform_to) with `∂/∂pose = [[q]×, −I]` (`q` the result) and
    /// `∂/∂p = Rᵀ`.
    pub fn transform_to_jac(
        &self,
        p: &Vector3<f64>,
        h_pose: Option<&mut Matrix3x6<f64>>,
        h_p: Option<&mut Matrix3<f64>>,
    ) -> Vector3<f64> {
        let rt = self.r.matrix().transpose();
        let q = rt * (p - self.t);
        set(h_pose, || {
            let mut h = Matrix3x6::zeros();
            h.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&q));
            h.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-Matrix3::identity()));
            h
        });
        set(h_p, || rt);
        q
    }

    /// The distance from this pose's origin to a world point.
    pub fn range(&self, p: &Vector3<f64>) -> f64 {
        (p - self.t).norm()
    }

    /// [`range`](Pose3::range) with `∂/∂pose = [0, −dᵀR/r]` and `∂/∂p = dᵀ/r` (`d = p − t`); both
    /// zero at `r = 0`, where the range is not differentiable.
    pub fn range_jac(
        &self,
        p: &Vector3<f64>,
        h_pose: Option<&mut nalgebra::RowVector6<f64>>,
        h_p: Option<&mut nalgebra::RowVector3<f64>>,
    ) -> f64 {
        let d = p - self.t;
        let r = d.norm();
        let u = if r > 0.0 { d / r } else { Vector3::zeros() };
        set(h_pose, || {
            let g = -self.r.unrotate(&u);
            nalgebra::RowVector6::new(0.0, 0.0, 0.0, g.x, g.y, g.z)
        });
        set(h_p, || u.transpose());
        r
    }

    /// [`expmap`](Pose3::expmap) with its derivative [`se3_right_jacobian`].
    pub fn expmap_jac(xi: &Vector6<f64>, h: Option<&mut Matrix6<f64>>) -> Pose3 {
        set(h, || se3_right_jacobian(xi));
        Pose3::expmap(xi)
    }

    /// [`logmap`](Pose3::logmap) with its derivative [`se3_inverse_right_jacobian`].
    pub fn logmap_jac(&self, h: Option<&mut Matrix6<f64>>) -> Vector6<f64> {
        let xi = self.logmap();
        set(h, || se3_inverse_right_jacobian(&xi));
        xi
    }

    /// The adjoint in tangent order `(ω, v)`: `[[R, 0], [[t]× R, R]]`, with
    /// `g · Exp(δ) · g⁻¹ = Exp(Ad_g δ)`.
    pub fn adjoint(&self) -> Matrix6<f64> {
        let r = self.r.matrix();
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&self.t) * r));
        m
    }
}

impl<T: Real> Mul for Pose3<T> {
    type Output = Pose3<T>;
    fn mul(self, o: Pose3<T>) -> Pose3<T> {
        self.compose(&o)
    }
}

impl<T: Real> fmt::Debug for Pose3<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (x, y, z) = (self.t.x.value(), self.t.y.value(), self.t.z.value());
        write!(f, "Pose3(t: [{x}, {y}, {z}], {:?})", self.r)
    }
}

impl<T: Real> Group<T> for Pose3<T> {
    fn tangent_dim(&self) -> usize {
        6
    }
    fn compose(&self, other: &Self) -> Self {
        Pose3::compose(self, other)
    }
    fn inverse(&self) -> Self {
        Pose3::inverse(self)
    }
    fn between(&self, other: &Self) -> Self {
        Pose3::between(self, other)
    }
    fn exp(xi: &[T]) -> Self {
        Pose3::expmap(&Vector6::from_column_slice(xi))
    }
    fn log(&self, out: &mut [T]) {
        out.copy_from_slice(self.logmap().as_slice());
    }
}

impl LieGroup for Pose3 {
    type Jacobian = Matrix6<f64>;
    type Over<T: Real> = Pose3<T>;
    fn cast<T: Real>(&self) -> Pose3<T> {
        Pose3::cast(self)
    }
    fn is_finite(&self) -> bool {
        self.t.iter().all(|v| v.is_finite()) && LieGroup::is_finite(&self.r)
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Pose3<T> {
        let x: Pose3<T> = self.cast();
        Pose3 { r: self.r.perturbed(&d[..3]), t: x.t + x.r.rotate(&Vector3::new(d[3], d[4], d[5])) }
    }
    fn adjoint(&self) -> Matrix6<f64> {
        Pose3::adjoint(self)
    }
    fn inverse_right_jacobian(xi: &[f64]) -> Matrix6<f64> {
        se3_inverse_right_jacobian(&Vector6::from_column_slice(xi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn xi(w: [f64; 3], v: [f64; 3]) -> Vector6<f64> {
        Vector6::new(w[0], w[1], w[2], v[0], v[1], v[2])
    }

    #[test]
    fn exp_log_round_trip_and_adjoint() {
        for x in [
            xi([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]),
            xi([1e-9, -2e-9, 0.0], [0.3, -0.2, 0.1]),
            xi([0.5e-3, 0.0, 0.0], [1.0, 0.0, 0.0]),
            xi([1.0, 2.0, -0.5], [-4.0, 0.5, 2.5]),
            xi([0.0, 3.0, 0.0], [1.0, 1.0, 1.0]),
        ] {
            assert_relative_eq!(Pose3::expmap(&x).logmap(), x, epsilon = 1e-10);
        }
        let g = Pose3::expmap(&xi([0.3, -0.7, 1.2], [1.0, -2.0, 0.5]));
        let d = xi([0.2, -0.1, 0.3], [0.5, 0.1, -0.2]);
        let lhs = g * Pose3::expmap(&d) * g.inverse();
        let rhs = Pose3::expmap(&(g.adjoint() * d));
        assert_relative_eq!(lhs.logmap(), rhs.logmap(), epsilon = 1e-12);
    }

    #[test]
    fn right_jacobian_and_its_inverse() {
        for x in [
            xi([0.3, -0.5, 1.1], [1.0, 2.0, -0.5]),
            xi([1e-5, 2e-5, 0.0], [1.0, -1.0, 3.0]),
            xi([2.5, 0.1, -0.3], [0.0, 0.0, 1.0]),
        ] {
            let jr = se3_right_jacobian(&x);
            assert_relative_eq!(jr * se3_inverse_right_jacobian(&x), Matrix6::identity(), epsilon = 1e-10);
            // central differences of Log(Exp(x) Exp(δ)) at δ = 0 give Jr⁻¹
            let h = 1e-6;
            let base = Pose3::expmap(&x);
            for k in 0..6 {
                let mut d = Vector6::zeros();
                d[k] = h;
                let plus = (base * Pose3::expmap(&d)).logmap();
                let minus = (base * Pose3::expmap(&(-d))).logmap();
                let col = (plus - minus) / (2.0 * h);
                assert_relative_eq!(col, se3_inverse_right_jacobian(&x).column(k).into_owned(), epsilon = 1e-7);
            }
        }
    }
}
