//! Rotations of space: [`Rot3`] (SO(3)) stored as a unit quaternion, its exponential map and the
//! Jacobians of its operations (right perturbations `R · Exp(δ)`, tangent `ω`).

use std::fmt;
use std::ops::Mul;

use nalgebra::{DMatrixViewMut, Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::{set, write_block};
use crate::{Error, LieGroup, Variable};

/// The skew-symmetric matrix `[w]×`, with `[w]× p = w × p`.
///
/// ```
/// use factorgraph::geometry::skew;
/// use nalgebra::Vector3;
/// let (w, p) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-1.0, 0.5, 2.0));
/// assert_eq!(skew(&w) * p, w.cross(&p));
/// ```
pub fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// Below this angle (radians) the coefficient functions use their Taylor series: their closed
/// forms cancel, but each multiplies a power of `[ω]×` that is at least as small, so the absolute
/// error of either form stays below 1e-12 at the switch.
pub(crate) const SMALL_ANGLE: f64 = 1e-3;

/// `((1 − cos θ)/θ², (θ − sin θ)/θ³)`: `Jl(ω) = I + a [ω]× + b [ω]×²` (Solà et al., "A micro Lie
/// theory", eq. 145).
pub(crate) fn jacobian_coefficients(theta: f64) -> (f64, f64) {
    let t2 = theta * theta;
    if theta < SMALL_ANGLE {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let half = (0.5 * theta).sin();
        (2.0 * half * half / t2, (theta - theta.sin()) / (t2 * theta))
    }
}

/// `(1 − (θ/2) cot(θ/2)) / θ²`: `Jl⁻¹(ω) = I − ½[ω]× + c [ω]×²` (Solà eq. 146, with
/// `(1 + cos θ)/sin θ = cot(θ/2)`, finite up to θ = π).
pub(crate) fn inverse_jacobian_coefficient(theta: f64) -> f64 {
    if theta < SMALL_ANGLE {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let h = 0.5 * theta;
        (1.0 - h * h.cos() / h.sin()) / (theta * theta)
    }
}

/// The right Jacobian of SO(3)'s exponential: `Exp(ω + δ) ≈ Exp(ω) Exp(Jr(ω) δ)`.
///
/// ```
/// use factorgraph::{Rot3, geometry::so3_right_jacobian};
/// use nalgebra::Vector3;
/// let (w, d) = (Vector3::new(0.3, -0.5, 1.1), Vector3::new(1e-6, 2e-6, -1e-6));
/// let lhs = Rot3::expmap(&(w + d));
/// let rhs = Rot3::expmap(&w) * Rot3::expmap(&(so3_right_jacobian(&w) * d));
/// assert!((lhs.inverse() * rhs).logmap().norm() < 1e-11);
/// ```
pub fn so3_right_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = jacobian_coefficients(w.norm());
    let k = skew(w);
    Matrix3::identity() - a * k + b * k * k
}

/// The inverse of [`so3_right_jacobian`]: `Log(Exp(ω) Exp(δ)) ≈ ω + Jr⁻¹(ω) δ`.
pub fn so3_inverse_right_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    let c = inverse_jacobian_coefficient(w.norm());
    let k = skew(w);
    Matrix3::identity() + 0.5 * k + c * k * k
}

/// The left Jacobian `Jl(ω) = Jr(−ω)`, which is also the `V` of SE(3)'s exponential.
pub(crate) fn so3_left_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    so3_right_jacobian(&(-w))
}

/// `Jl⁻¹(ω)`.
pub(crate) fn so3_inverse_left_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    so3_inverse_right_jacobian(&(-w))
}

/// A rotation of space, stored as a unit quaternion.
///
/// ```
/// use factorgraph::{Rot3, Variable};
/// use nalgebra::Vector3;
/// let r = Rot3::expmap(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
/// assert!((r.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-12);
/// let s = r.retract(&[0.1, 0.0, 0.0]);
/// assert!((r.local_vec(&s)[0] - 0.1).abs() < 1e-12);
/// ```
#[derive(Copy, Clone, PartialEq)]
pub struct Rot3 {
    q: UnitQuaternion<f64>,
}

impl Rot3 {
    /// The identity rotation.
    pub fn identity() -> Rot3 {
        Rot3 { q: UnitQuaternion::identity() }
    }

    /// From quaternion components `w + x i + y j + z k`, normalised; an error if they are not
    /// finite or their norm is below 1e-6 (no rotation is defined by a near-zero quaternion).
    ///
    /// ```
    /// use factorgraph::Rot3;
    /// assert!(Rot3::from_quaternion(2.0, 0.0, 0.0, 0.0)?.logmap().norm() < 1e-15);
    /// assert!(Rot3::from_quaternion(0.0, 0.0, 0.0, 0.0).is_err());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn from_quaternion(w: f64, x: f64, y: f64, z: f64) -> Result<Rot3, Error> {
        let q = Quaternion::new(w, x, y, z);
        if !q.coords.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite(format!("quaternion ({w}, {x}, {y}, {z})")));
        }
        let n = q.norm();
        if n < 1e-6 {
            return Err(Error::OutOfRange {
                what: format!("the norm of quaternion ({w}, {x}, {y}, {z})"),
                value: n,
                allowed: "[1e-6, ∞)".to_string(),
            });
        }
        Ok(Rot3 { q: UnitQuaternion::new_unchecked(q / n) })
    }

    /// From a nalgebra unit quaternion.
    pub fn from_unit_quaternion(q: UnitQuaternion<f64>) -> Rot3 {
        Rot3 { q }
    }

    /// Roll about x, then pitch about y, then yaw about z: `Rz(yaw) Ry(pitch) Rx(roll)` (GTSAM's
    /// `Rot3::Ypr(yaw, pitch, roll)`).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rot3 {
        Rot3 { q: UnitQuaternion::from_euler_angles(roll, pitch, yaw) }
    }

    /// The unit quaternion.
    pub fn quaternion(&self) -> &UnitQuaternion<f64> {
        &self.q
    }

    /// The 3 × 3 rotation matrix.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    /// The rotation angle in `[0, π]`.
    pub fn angle(&self) -> f64 {
        self.logmap().norm()
    }

    /// The inverse rotation.
    pub fn inverse(&self) -> Rot3 {
        Rot3 { q: self.q.inverse() }
    }

    /// [`inverse`](Rot3::inverse) with `∂R⁻¹/∂R = −R`.
    pub fn inverse_jac(&self, h: Option<&mut Matrix3<f64>>) -> Rot3 {
        set(h, || -self.matrix());
        self.inverse()
    }

    /// `self · other` with `∂/∂self = Rₒᵀ` (the adjoint of `other⁻¹`) and `∂/∂other = I`.
    pub fn compose_jac(&self, other: &Rot3, h1: Option<&mut Matrix3<f64>>, h2: Option<&mut Matrix3<f64>>) -> Rot3 {
        set(h1, || other.matrix().transpose());
        set(h2, Matrix3::identity);
        *self * *other
    }

    /// `self⁻¹ · other`.
    pub fn between(&self, other: &Rot3) -> Rot3 {
        Rot3::normalized(self.q.inverse() * other.q)
    }

    /// [`between`](Rot3::between) with `∂/∂self = −(self⁻¹ other)ᵀ` and `∂/∂other = I`.
    pub fn between_jac(&self, other: &Rot3, h1: Option<&mut Matrix3<f64>>, h2: Option<&mut Matrix3<f64>>) -> Rot3 {
        let g = self.between(other);
        set(h1, || -g.matrix().transpose());
        set(h2, Matrix3::identity);
        g
    }

    /// `R p`.
    pub fn rotate(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.q * p
    }

    /// [`rotate`](Rot3::rotate) with `∂/∂R = −R [p]×` and `∂/∂p = R`.
    pub fn rotate_jac(
        &self,
        p: &Vector3<f64>,
        h_r: Option<&mut Matrix3<f64>>,
        h_p: Option<&mut Matrix3<f64>>,
    ) -> Vector3<f64> {
        let r = self.matrix();
        set(h_r, || -r * skew(p));
        set(h_p, || r);
        r * p
    }

    /// `Rᵀ p`.
    pub fn unrotate(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.q.inverse_transform_vector(p)
    }

    /// [`unrotate`](Rot3::unrotate) with `∂/∂R = [Rᵀp]×` and `∂/∂p = Rᵀ`.
    pub fn unrotate_jac(
        &self,
        p: &Vector3<f64>,
        h_r: Option<&mut Matrix3<f64>>,
        h_p: Option<&mut Matrix3<f64>>,
    ) -> Vector3<f64> {
        let rt = self.matrix().transpose();
        let q = rt * p;
        set(h_r, || skew(&q));
        set(h_p, || rt);
        q
    }

    /// The exponential map (Rodrigues): the rotation by `|ω|` about `ω`.
    pub fn expmap(w: &Vector3<f64>) -> Rot3 {
        let theta = w.norm();
        let half = 0.5 * theta;
        // sin(θ/2)/θ, ½ − θ²/48 below the small-angle switch
        let s = if theta < SMALL_ANGLE { 0.5 - theta * theta / 48.0 } else { half.sin() / theta };
        Rot3::normalized(UnitQuaternion::new_unchecked(Quaternion::new(half.cos(), s * w.x, s * w.y, s * w.z)))
    }

    /// [`expmap`](Rot3::expmap) with its derivative `Jr(ω)`.
    pub fn expmap_jac(w: &Vector3<f64>, h: Option<&mut Matrix3<f64>>) -> Rot3 {
        set(h, || so3_right_jacobian(w));
        Rot3::expmap(w)
    }

    /// The logarithm map, `ω` with `|ω| ∈ [0, π]` (the quaternion's sign is chosen so that its real
    /// part is non-negative; accurate at every angle, including π).
    pub fn logmap(&self) -> Vector3<f64> {
        let q = self.q.quaternion();
        let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
        let n = v.norm();
        // θ/n with θ = 2 atan2(n, w); its series 2/w − 2n²/(3w³) for tiny n
        let f = if n < 1e-6 { 2.0 / w - 2.0 * n * n / (3.0 * w * w * w) } else { 2.0 * n.atan2(w) / n };
        v * f
    }

    /// [`logmap`](Rot3::logmap) with its derivative `Jr⁻¹(ω)`.
    pub fn logmap_jac(&self, h: Option<&mut Matrix3<f64>>) -> Vector3<f64> {
        let w = self.logmap();
        set(h, || so3_inverse_right_jacobian(&w));
        w
    }

    /// Re-normalises the quaternion: compositions drift from unit length by rounding.
    fn normalized(q: UnitQuaternion<f64>) -> Rot3 {
        Rot3 { q: UnitQuaternion::new_normalize(q.into_inner()) }
    }
}

impl Mul for Rot3 {
    type Output = Rot3;
    fn mul(self, o: Rot3) -> Rot3 {
        Rot3::normalized(self.q * o.q)
    }
}

impl fmt::Debug for Rot3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let q = self.q.quaternion();
        write!(f, "Rot3(w: {}, x: {}, y: {}, z: {})", q.w, q.i, q.j, q.k)
    }
}

impl Variable for Rot3 {
    fn dim(&self) -> usize {
        3
    }
    fn retract(&self, delta: &[f64]) -> Self {
        *self * Rot3::expmap(&Vector3::new(delta[0], delta[1], delta[2]))
    }
    fn local(&self, other: &Self, out: &mut [f64]) {
        out.copy_from_slice(self.between(other).logmap().as_slice());
    }
    fn is_finite(&self) -> bool {
        self.q.coords.iter().all(|v| v.is_finite())
    }
}

impl LieGroup for Rot3 {
    fn between(&self, other: &Self) -> Self {
        Rot3::between(self, other)
    }
    fn prior_error(
        prior: &Self,
        x: &Self,
        error: &mut [f64],
        jacobian: Option<DMatrixViewMut<'_, f64>>,
    ) -> Result<(), Error> {
        let e = prior.between(x).logmap();
        error.copy_from_slice(e.as_slice());
        if let Some(j) = jacobian {
            write_block(&so3_inverse_right_jacobian(&e), j);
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
        // e = Log(m⁻¹ a⁻¹ b): ∂e/∂b = Jr⁻¹(e), ∂e/∂a = −Jr⁻¹(e) Gᵀ with G = a⁻¹ b (as for Pose2)
        let g = a.between(b);
        let e = measured.between(&g).logmap();
        error.copy_from_slice(e.as_slice());
        if let Some((ja, jb)) = jacobians {
            let jri = so3_inverse_right_jacobian(&e);
            write_block(&(-jri * g.matrix().transpose()), ja);
            write_block(&jri, jb);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn exp_log_round_trip_at_every_angle() {
        let axis = Vector3::new(0.3, -0.8, 0.52).normalize();
        for theta in [0.0, 1e-12, 1e-7, 1e-4, 9.99e-4, 1.001e-3, 0.5, 2.0, 3.0, PI - 1e-9, PI] {
            let w = axis * theta;
            let back = Rot3::expmap(&w).logmap();
            assert_relative_eq!(back, w, epsilon = 1e-12);
        }
        // the matrix agrees with nalgebra's axis-angle rotation
        let w = Vector3::new(0.4, 1.2, -0.7);
        let m = nalgebra::Rotation3::new(w).into_inner();
        assert_relative_eq!(Rot3::expmap(&w).matrix(), m, epsilon = 1e-14);
    }

    #[test]
    fn jacobian_coefficients_are_continuous_at_the_switch() {
        let (a0, b0) = jacobian_coefficients(SMALL_ANGLE * (1.0 - 1e-9));
        let (a1, b1) = jacobian_coefficients(SMALL_ANGLE * (1.0 + 1e-9));
        assert_relative_eq!(a0, a1, epsilon = 1e-12);
        assert_relative_eq!(b0, b1, epsilon = 1e-9);
        let c0 = inverse_jacobian_coefficient(SMALL_ANGLE * (1.0 - 1e-9));
        let c1 = inverse_jacobian_coefficient(SMALL_ANGLE * (1.0 + 1e-9));
        assert_relative_eq!(c0, c1, epsilon = 1e-9);
        assert_relative_eq!(inverse_jacobian_coefficient(PI), 1.0 / (PI * PI), epsilon = 1e-15);
    }

    #[test]
    fn inverse_right_jacobian_inverts() {
        for w in [Vector3::new(0.3, -0.2, 0.1), Vector3::new(1e-5, 0.0, 2e-5), Vector3::new(2.0, 1.0, -1.5)] {
            let p = so3_right_jacobian(&w) * so3_inverse_right_jacobian(&w);
            assert_relative_eq!(p, Matrix3::identity(), epsilon = 1e-12);
        }
    }
}
