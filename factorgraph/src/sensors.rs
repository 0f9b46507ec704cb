//! Measurement factors built on the geometry's Jacobians: bearing and range to a landmark in 2-D
//! and 3-D ([`BearingRange2`], [`BearingRange3`], as GTSAM's `BearingRangeFactor`), and a position
//! measurement of a pose ([`Position2`], [`Position3`], GTSAM's `GPSFactor`).
//!
//! ```
//! use factorgraph::sensors::{BearingRange2, Position2};
//! use factorgraph::{check_jacobians, Factor1, Factor2, NoiseModel, Pose2, Values, L, X};
//! use nalgebra::Vector2;
//! let seen = Factor2::new([X(0), L(0)], NoiseModel::diagonal(&[0.01, 0.1])?, BearingRange2::new(0.5, 3.0)?)?;
//! let gps = Factor1::new([X(0)], NoiseModel::isotropic(2, 1.0)?, Position2::new(Vector2::new(1.0, 2.0))?)?;
//! let mut v = Values::new();
//! v.insert(X(0), Pose2::new(1.0, 2.0, 0.1))?;
//! v.insert(L(0), Vector2::new(3.0, 3.5))?;
//! check_jacobians(&seen, &v)?;
//! check_jacobians(&gps, &v)?;
//! # Ok::<(), factorgraph::Error>(())
//! ```

use nalgebra::{Matrix2x3, Matrix3, Matrix3x6, RowVector2, RowVector3, SMatrix, Vector2, Vector3};

use crate::{Error, Pose2, Pose3, Residual1, Residual2, Rot2};

fn finite(what: &str, values: &[f64]) -> Result<(), Error> {
    if values.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(Error::NonFinite(what.to_string())) }
}

/// The bearing (radians, counter-clockwise from the pose's x axis) and range of a 2-D landmark
/// seen from a [`Pose2`]: `e = [Log(b⁻¹ b̂), r̂ − r]`, residual of a
/// [`Factor2`](crate::Factor2) on `(pose, landmark)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingRange2 {
    bearing: Rot2,
    range: f64,
}

impl BearingRange2 {
    /// A measured bearing and range; an error if either is not finite.
    pub fn new(bearing: f64, range: f64) -> Result<Self, Error> {
        finite("a bearing-range measurement", &[bearing, range])?;
        Ok(BearingRange2 { bearing: Rot2::new(bearing), range })
    }
}

impl Residual2<2, 3, 2> for BearingRange2 {
    type V1 = Pose2;
    type V2 = Vector2<f64>;
    fn residual(
        &self,
        x: &Pose2,
        jx: Option<&mut SMatrix<f64, 2, 3>>,
        l: &Vector2<f64>,
        jl: Option<&mut SMatrix<f64, 2, 2>>,
    ) -> Vector2<f64> {
        let (mut bp, mut bl, mut rp, mut rl) =
            (RowVector3::zeros(), RowVector2::zeros(), RowVector3::zeros(), RowVector2::zeros());
        let want = jx.is_some() || jl.is_some();
        let b = x.bearing_jac(l, want.then_some(&mut bp), want.then_some(&mut bl));
        let r = x.range_jac(l, want.then_some(&mut rp), want.then_some(&mut rl));
        if let Some(j) = jx {
            j.set_row(0, &bp);
            j.set_row(1, &rp);
        }
        if let Some(j) = jl {
            j.set_row(0, &bl);
            j.set_row(1, &rl);
        }
        Vector2::new((self.bearing.inverse() * b).angle(), r - self.range)
    }
}

/// An orthonormal basis `[b1, b2]` of the plane perpendicular to the unit vector `u`.
fn tangent_basis(u: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if u.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let b1 = (a - u * a.dot(u)).normalize();
    (b1, u.cross(&b1))
}

/// The direction (a unit vector in the pose's frame) and range of a 3-D landmark seen from a
/// [`Pose3`]: `e = [B(u)ᵀ d̂, r̂ − r]` with `d̂` the predicted unit direction and `B(u)` an
/// orthonormal basis of the plane perpendicular to the measured `u`, so that the first two
/// components are the direction error in radians to first order (GTSAM's `Unit3` error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingRange3 {
    direction: Vector3<f64>,
    basis: (Vector3<f64>, Vector3<f64>),
    range: f64,
}

impl BearingRange3 {
    /// A measured direction (normalised here; an error if shorter than 1e-9) and range.
    pub fn new(direction: Vector3<f64>, range: f64) -> Result<Self, Error> {
        finite("a bearing-range measurement", &[direction.x, direction.y, direction.z, range])?;
        let n = direction.norm();
        if n < 1e-9 {
            return Err(Error::OutOfRange {
                what: "the length of a measured direction".into(),
                value: n,
                allowed: "[1e-9, ∞)".into(),
            });
        }
        let u = direction / n;
        Ok(BearingRange3 { direction: u, basis: tangent_basis(&u), range })
    }
    /// The measured unit direction.
    pub fn direction(&self) -> Vector3<f64> {
        self.direction
    }
    /// The basis `(b1, b2)` of the plane perpendicular to the direction, in which the first two
    /// error components are expressed.
    pub fn basis(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.basis
    }
    /// The measured range.
    pub fn range(&self) -> f64 {
        self.range
    }
}

impl Residual2<3, 6, 3> for BearingRange3 {
    type V1 = Pose3;
    type V2 = Vector3<f64>;
    fn residual(
        &self,
        x: &Pose3,
        jx: Option<&mut SMatrix<f64, 3, 6>>,
        l: &Vector3<f64>,
        jl: Option<&mut SMatrix<f64, 3, 3>>,
    ) -> Vector3<f64> {
        let (mut qp, mut ql) = (Matrix3x6::zeros(), Matrix3::zeros());
        let want = jx.is_some() || jl.is_some();
        let q = x.transform_to_jac(l, want.then_some(&mut qp), want.then_some(&mut ql));
        let n = q.norm();
        let d = if n > 0.0 { q / n } else { self.direction };
        let (b1, b2) = self.basis;
        if want {
            // ∂e/∂q: rows b1ᵀ(I − d dᵀ)/n, b2ᵀ(I − d dᵀ)/n, dᵀ
            let inv = if n > 0.0 { 1.0 / n } else { 0.0 };
            let p = Matrix3::identity() - d * d.transpose();
            let mut de = Matrix3::zeros();
            de.set_row(0, &((b1.transpose() * p) * inv));
            de.set_row(1, &((b2.transpose() * p) * inv));
            de.set_row(2, &d.transpose());
            if let Some(j) = jx {
                *j = de * qp;
            }
            if let Some(j) = jl {
                *j = de * ql;
            }
        }
        Vector3::new(b1.dot(&d), b2.dot(&d), n - self.range)
    }
}

/// A measured position of a [`Pose2`]'s origin (world frame): `e = t − m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position2 {
    measured: Vector2<f64>,
}

impl Position2 {
    /// A measured position; an error if it is not finite.
    pub fn new(measured: Vector2<f64>) -> Result<Self, Error> {
        finite("a position measurement", measured.as_slice())?;
        Ok(Position2 { measured })
    }
}

impl Residual1<2, 3> for Position2 {
    type V1 = Pose2;
    fn residual(&self, x: &Pose2, j: Option<&mut Matrix2x3<f64>>) -> Vector2<f64> {
        if let Some(j) = j {
            // t ← t + R δt
            let r = x.rotation().matrix();
            *j = Matrix2x3::new(r[(0, 0)], r[(0, 1)], 0.0, r[(1, 0)], r[(1, 1)], 0.0);
        }
        x.translation() - self.measured
    }
}

/// A measured position of a [`Pose3`]'s origin (world frame, GTSAM's `GPSFactor`): `e = t − m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position3 {
    measured: Vector3<f64>,
}

impl Position3 {
    /// A measured position; an error if it is not finite.
    pub fn new(measured: Vector3<f64>) -> Result<Self, Error> {
        finite("a position measurement", measured.as_slice())?;
        Ok(Position3 { measured })
    }
}

impl Residual1<3, 6> for Position3 {
    type V1 = Pose3;
    fn residual(&self, x: &Pose3, j: Option<&mut Matrix3x6<f64>>) -> Vector3<f64> {
        if let Some(j) = j {
            // t ← t + R δv: ∂/∂ω = 0, ∂/∂v = R
            *j = Matrix3x6::zeros();
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&x.rotation().matrix());
        }
        x.translation() - self.measured
    }
}
