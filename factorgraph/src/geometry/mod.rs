//! Rotations and rigid transforms in the plane ([`Rot2`], [`Pose2`]) and in space ([`Rot3`],
//! [`Pose3`]), their exponential maps and the Jacobians of their operations. Each is generic over
//! its scalar (`Pose2<T = f64>`): the same type and the same code carry values (`f64`) and, in
//! [`autodiff`](crate::autodiff) residuals, dual numbers.
//!
//! Every group retracts on the right through its exponential map, GTSAM's default for all four
//! (`GTSAM_ROT3_EXPMAP`, `GTSAM_POSE3_EXPMAP`): `x ⊕ δ = x · Exp(δ)`, `local(x, y) = Log(x⁻¹ y)`.
//! Tangent orders follow GTSAM: `(x, y, θ)` for `Pose2`, `(ωx, ωy, ωz, vx, vy, vz)` (rotation
//! first) for `Pose3`. Prior and between factors use the exact Jacobian of `Log`, the inverse right
//! Jacobian `Jr⁻¹`.
//!
//! Operations that a factor differentiates come in two forms, GTSAM's `OptionalJacobian` habit:
//! `a.between(&b)` and `a.between_jac(&b, Some(&mut h_a), Some(&mut h_b))`, where each `h` is the
//! derivative of the result's tangent (or of the point) with respect to the right-retraction of
//! that argument. `None` skips a Jacobian.
//!
//! ```
//! use factorgraph::{Pose3, Rot3};
//! use nalgebra::{Matrix3x6, Vector3};
//! let pose = Pose3::from_parts(Rot3::expmap(&Vector3::new(0.0, 0.0, 1.0)), Vector3::new(1.0, 2.0, 3.0));
//! let mut h_pose = Matrix3x6::zeros();
//! let world = pose.transform_from_jac(&Vector3::new(1.0, 0.0, 0.0), Some(&mut h_pose), None);
//! assert!((world.z - 3.0).abs() < 1e-12);
//! assert_eq!(h_pose.fixed_view::<3, 3>(0, 3), pose.rotation().matrix()); // ∂/∂v is R
//! ```

use std::f64::consts::PI;

mod se2;
mod se2_jacobians;
mod se3;
mod so3;

pub use se2::{Pose2, Rot2};
pub use se3::{Pose3, se3_inverse_right_jacobian, se3_right_jacobian};
pub use so3::{Rot3, skew, so3_inverse_right_jacobian, so3_right_jacobian};

/// Wraps an angle in radians to `(−π, π]`.
///
/// ```
/// use factorgraph::geometry::wrap_angle;
/// assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
/// assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let r = (a + PI).rem_euclid(2.0 * PI) - PI;
    if r <= -PI { r + 2.0 * PI } else { r }
}

/// Writes `value` into an optional Jacobian output.
fn set<M>(h: Option<&mut M>, value: impl FnOnce() -> M) {
    if let Some(h) = h {
        *h = value();
    }
}
