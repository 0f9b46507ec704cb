//! Rotations of space: [`Rot3`] (SO(3)) stored as a unit quaternion, generic over the scalar
//! (`f64` by default), its exponential map and the Jacobians of its operations (right
//! perturbations `R · Exp(δ)`, tangent `ω`).

use std::fmt;
use std::ops::Mul;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::set;
use crate::autodiff::Real;
use crate::{Error, Group, LieGroup};

/// The skew-symmetric matrix `[w]×`, with `[w]× p = w × p`.
///
/// ```
/// use factorgraph::geometry::skew;
/// use nalgebra::Vector3;
/// let (w, p) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-1.0, 0.5, 2.0));
/// assert_eq!(skew(&w) * p, w.cross(&p));
/// ```
pub fn skew<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -w.z, w.y, w.z, z, -w.x, -w.y, w.x, z)
}

/// `‖w‖`, with a zero derivative at zero (where `√` has none), so that dual numbers seeded at the
/// identity stay finite; for `f64` it is nalgebra's `norm()` to the bit.
pub(crate) fn norm3<T: Real>(w: &Vector3<T>) -> T {
    let n2 = w.x * w.x + w.y * w.y + w.z * w.z;
    if n2.value() == 0.0 { T::zero() } else { n2.sqrt() }
}

/// `a × b`, in nalgebra's order of operations.
fn cross<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// Below this angle (radians) the coefficient functions use their Taylor series: their closed
/// forms cancel, but each multiplies a power of `[ω]×` that is at least as small, so the absolute
/// error of either form stays below 1e-12 at the switch.
pub(crate) const SMALL_ANGLE: f64 = 1e-3;

/// `((1 − cos θ)/θ², (θ − sin θ)/θ³)`: `Jl(ω) = I + a [ω]× + b [ω]×²` (Solà et al., "A micro Lie
/// theory", eq. 145).
pub(crate) fn jacobian_coefficients<T: Real>(theta: T) -> (T, T) {
    let t2 = theta * theta;
    if theta.value() < SMALL_ANGLE {
        (T::constant(0.5) - t2 / 24.0, T::constant(1.0 / 6.0) - t2 / 120.0)
    } else {
        let half = (theta * 0.5).sin();
        (half * 2.0 * half / t2, (theta - theta.sin()) / (t2 * theta))
    }
}

/// `(1 − (θ/2) cot(θ/2)) / θ²`: `Jl⁻¹(ω) = I − ½[ω]× + c [ω]×²` (Solà eq. 146, with
/// `(1 + cos θ)/sin θ = cot(θ/2)`, finite up to θ = π).
pub(crate) fn inverse_jacobian_coefficient<T: Real>(theta: T) -> T {
    if theta.value() < SMALL_ANGLE {
        T::constant(1.0 / 12.0) + theta * theta / 720.0
    } else {
        let h = theta * 0.5;
        (T::one() - h * h.cos() / h.sin()) / (theta * theta)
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
pub fn so3_right_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let (a, b) = jacobian_coefficients(norm3(w));
    let k = skew(w);
    Matrix3::identity() - k * a + k * b * k
}

/// The inverse of [`so3_right_jacobian`]: `Log(Exp(ω) Exp(δ)) ≈ ω + Jr⁻¹(ω) δ`.
pub fn so3_inverse_right_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let c = inverse_jacobian_coefficient(norm3(w));
    let k = skew(w);
    Matrix3::identity() + k * T::constant(0.5) + k * c * k
}

/// The left Jacobian `Jl(ω) = Jr(−ω)`, which is also the `V` of SE(3)'s exponential.
pub(crate) fn so3_left_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    so3_right_jacobian(&(-w))
}

/// `Jl⁻¹(ω)`.
pub(crate) fn so3_inverse_left_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    so3_inverse_right_jacobian(&(-w))
}

/// A rotation of space, stored as a unit quaternion `w + x i + y j + z k`, over the scalar `T`
/// (`f64` by default). Its operations follow nalgebra's `UnitQuaternion` to the bit for `f64`.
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
pub struct Rot3<T = f64> {
    w: T,
    x: T,
    y: T,
    z: T,
}

impl Rot3 {
    /// The identity rotation.
    pub fn identity() -> Rot3 {
        Rot3 { w: 1.0, x: 0.0, y: 0.0, z: 0.0 }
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
        Ok(Rot3::from_unit_quaternion(UnitQuaternion::new_unchecked(q / n)))
    }

    /// From a nalgebra unit quaternion.
    pub fn from_unit_quaternion(q: UnitQuaternion<f64>) -> Rot3 {
        Rot3 { w: q.w, x: q.i, y: q.j, z: q.k }
    }

    /// Roll about x, then pitch about y, then yaw about z: `Rz(yaw) Ry(pitch) Rx(roll)` (GTSAM's
    /// `Rot3::Ypr(yaw, pitch, roll)`).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rot3 {
        Rot3::from_unit_quaternion(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
    }

    /// This rotation over the scalar `T`, as a constant (for residuals over dual numbers).
    pub fn cast<T: Real>(&self) -> Rot3<T> {
        Rot3 { w: T::constant(self.w), x: T::constant(self.x), y: T::constant(self.y), z: T::constant(self.z) }
    }

    /// The unit quaternion.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(Quaternion::new(self.w, self.x, self.y, self.z))
    }
}

impl<T: Real> Rot3<T> {
    /// The 3 × 3 rotation matrix.
    pub fn matrix(&self) -> Matrix3<T> {
        let (i, j, k, w) = (self.x, self.y, self.z, self.w);
        let (ww, ii, jj, kk) = (w * w, i * i, j * j, k * k);
        let (ij, wk, wj) = (i * j * 2.0, w * k * 2.0, w * j * 2.0);
        let (ik, jk, wi) = (i * k * 2.0, j * k * 2.0, w * i * 2.0);
        Matrix3::new(
            ww + ii - jj - kk,
            ij - wk,
            wj + ik,
            wk + ij,
            ww - ii + jj - kk,
            jk - wi,
            ik - wj,
            wi + jk,
            ww - ii - jj + kk,
        )
    }

    /// The rotation angle in `[0, π]`.
    pub fn angle(&self) -> T {
        norm3(&self.logmap())
    }

    /// The inverse rotation (the conjugate quaternion).
    pub fn inverse(&self) -> Rot3<T> {
        Rot3 { w: self.w, x: -self.x, y: -self.y, z: -self.z }
    }

    /// `self · other`, re-normalised (compositions drift from unit length by rounding).
    pub fn compose(&self, other: &Rot3<T>) -> Rot3<T> {
        self.product(other).normalized()
    }

    /// `self⁻¹ · other`.
    pub fn between(&self, other: &Rot3<T>) -> Rot3<T> {
        self.inverse().compose(other)
    }

    /// `R p`.
    pub fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        let v = Vector3::new(self.x, self.y, self.z);
        let t = cross(&v, p) * T::constant(2.0);
        let c = cross(&v, &t);
        t * self.w + c + p
    }

    /// `Rᵀ p`.
    pub fn unrotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.inverse().rotate(p)
    }

    /// The exponential map (Rodrigues): the rotation by `|ω|` about `ω`.
    pub fn expmap(w: &Vector3<T>) -> Rot3<T> {
        let theta = norm3(w);
        let half = theta * 0.5;
        // sin(θ/2)/θ, ½ − θ²/48 below the small-angle switch
        let s = if theta.value() < SMALL_ANGLE { T::constant(0.5) - theta * theta / 48.0 } else { half.sin() / theta };
        Rot3 { w: half.cos(), x: s * w.x, y: s * w.y, z: s * w.z }.normalized()
    }

    /// The logarithm map, `ω` with `|ω| ∈ [0, π]` (the quaternion's sign is chosen so that its real
    /// part is non-negative; accurate at every angle, including π).
    pub fn logmap(&self) -> Vector3<T> {
        let (w, v) = if self.w.value() < 0.0 {
            (-self.w, Vector3::new(-self.x, -self.y, -self.z))
        } else {
            (self.w, Vector3::new(self.x, self.y, self.z))
        };
        let n = norm3(&v);
        // θ/n with θ = 2 atan2(n, w); its series 2/w − 2n²/(3w³) for tiny n
        let f = if n.value() < 1e-6 {
            T::constant(2.0) / w - n * 2.0 * n / (w * 3.0 * w * w)
        } else {
            n.atan2(w) * 2.0 / n
        };
        v * f
    }

    /// The Hamilton product of the quaternions, not normalised.
    fn product(&self, o: &Rot3<T>) -> Rot3<T> {
        let (a, b) = (self, o);
        Rot3 {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        }
    }

    /// Divides by the norm, summed as nalgebra sums a 4-vector's squares.
    fn normalized(self) -> Rot3<T> {
        let n = (self.x * self.x + self.z * self.z + (self.y * self.y + self.w * self.w)).sqrt();
        Rot3 { w: self.w / n, x: self.x / n, y: self.y / n, z: self.z / n }
    }
}

impl Rot3 {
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

    /// [`between`](Rot3::between) with `∂/∂self = −(self⁻¹ other)ᵀ` and `∂/∂other = I`.
    pub fn between_jac(&self, other: &Rot3, h1: Option<&mut Matrix3<f64>>, h2: Option<&mut Matrix3<f64>>) -> Rot3 {
        let g = self.between(other);
        set(h1, || -g.matrix().transpose());
        set(h2, Matrix3::identity);
        g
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

    /// [`expmap`](Rot3::expmap) with its derivative `Jr(ω)`.
    pub fn expmap_jac(w: &Vector3<f64>, h: Option<&mut Matrix3<f64>>) -> Rot3 {
        set(h, || so3_right_jacobian(w));
        Rot3::expmap(w)
    }

    /// [`logmap`](Rot3::logmap) with its derivative `Jr⁻¹(ω)`.
    pub fn logmap_jac(&self, h: Option<&mut Matrix3<f64>>) -> Vector3<f64> {
        let w = self.logmap();
        set(h, || so3_inverse_right_jacobian(&w));
        w
    }
}

impl<T: Real> Mul for Rot3<T> {
    type Output = Rot3<T>;
    fn mul(self, o: Rot3<T>) -> Rot3<T> {
        self.compose(&o)
    }
}

impl<T: Real> fmt::Debug for Rot3<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (w, x, y, z) = (self.w.value(), self.x.value(), self.y.value(), self.z.value());
        write!(f, "Rot3(w: {w}, x: {x}, y: {y}, z: {z})")
    }
}

impl<T: Real> Group<T> for Rot3<T> {
    fn tangent_dim(&self) -> usize {
        3
    }
    fn compose(&self, other: &Self) -> Self {
        Rot3::compose(self, other)
    }
    fn inverse(&self) -> Self {
        Rot3::inverse(self)
    }
    fn between(&self, other: &Self) -> Self {
        Rot3::between(self, other)
    }
    fn exp(xi: &[T]) -> Self {
        Rot3::expmap(&Vector3::new(xi[0], xi[1], xi[2]))
    }
    fn log(&self, out: &mut [T]) {
        out.copy_from_slice(self.logmap().as_slice());
    }
}

/// SO(3): the adjoint is the rotation matrix, `Jr⁻¹` the closed form of Solà eq. 146.
impl LieGroup for Rot3 {
    type Jacobian = Matrix3<f64>;
    type Over<T: Real> = Rot3<T>;
    fn cast<T: Real>(&self) -> Rot3<T> {
        Rot3::cast(self)
    }
    fn is_finite(&self) -> bool {
        [self.w, self.x, self.y, self.z].iter().all(|v| v.is_finite())
    }
    fn perturbed<T: Real>(&self, d: &[T]) -> Rot3<T> {
        // q ⊗ (1, δ/2): the rotation by δ to first order
        let half = Rot3 { w: T::one(), x: d[0] * 0.5, y: d[1] * 0.5, z: d[2] * 0.5 };
        self.cast::<T>().product(&half)
    }
    fn adjoint(&self) -> Matrix3<f64> {
        self.matrix()
    }
    fn inverse_right_jacobian(xi: &[f64]) -> Matrix3<f64> {
        so3_inverse_right_jacobian(&Vector3::new(xi[0], xi[1], xi[2]))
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
