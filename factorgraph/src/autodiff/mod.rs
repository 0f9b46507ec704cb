//! Factors without hand-written Jacobians.
//!
//! - **Automatic differentiation** ([`AutoFactor1`], [`AutoFactor2`], [`AutoFactor3`]): write the
//!   residual once, generic over a [`Real`] scalar, on the variables' generic forms ([`Pose2T`],
//!   [`Rot3T`], [`Pose3T`], `SVector<T, N>`, or your own [`AutoVariable`]); the Jacobians are its
//!   forward-mode dual-number derivatives with respect to each variable's retraction at zero,
//!   exact to rounding. Each variable is seeded in its own pass with a [`Dual`] of its tangent
//!   dimension, so no dimension sum has to be spelled out.
//! - **Numerical differences** ([`NumericFactor1`], …): write the residual on `f64` values only;
//!   the Jacobians are central differences along the retraction. For prototyping.
//!
//! The dual numbers are this crate's own [`Dual`] (a value and a fixed `[f64; N]`), not num-dual's:
//! num-dual 0.15 holds derivatives as an `Option` of a nalgebra matrix, a branch in every
//! operation, and measured on the Pose2 between residual with six derivatives (2·10⁶ evaluations,
//! inputs varying so nothing is hoisted) it took 144–185 ns per evaluation against 68–79 ns here,
//! 2.1–2.6× slower.
//!
//! ```
//! use factorgraph::autodiff::{AutoFactor2, AutoResidual2, Pose2T, Real};
//! use factorgraph::{check_jacobians, NoiseModel, Pose2, Values, X};
//! use nalgebra::SVector;
//! /// An odometry measurement, e = Log(m⁻¹ a⁻¹ b), as BetweenFactor<Pose2> computes it.
//! struct Odometry(Pose2);
//! impl AutoResidual2<3, 3, 3> for Odometry {
//!     type V1 = Pose2;
//!     type V2 = Pose2;
//!     fn residual<T: Real>(&self, a: &Pose2T<T>, b: &Pose2T<T>) -> SVector<T, 3> {
//!         Pose2T::from_pose(&self.0).between(&a.between(b)).logmap()
//!     }
//! }
//! let f = AutoFactor2::new([X(0), X(1)], NoiseModel::isotropic(3, 0.1)?, Odometry(Pose2::new(1.0, 0.0, 0.5)))?;
//! let mut v = Values::new();
//! v.insert(X(0), Pose2::new(0.1, 0.2, 0.3))?;
//! v.insert(X(1), Pose2::new(1.2, 0.4, 0.9))?;
//! check_jacobians(&f, &v)?;
//! # Ok::<(), factorgraph::Error>(())
//! ```

mod dual;
mod factor;
mod variables;

pub use dual::{Dual, Real};
pub use factor::{
    AutoFactor1, AutoFactor2, AutoFactor3, AutoResidual1, AutoResidual2, AutoResidual3, NUMERIC_STEP, NumericFactor1,
    NumericFactor2, NumericFactor3, NumericResidual1, NumericResidual2, NumericResidual3,
};
pub use variables::{AutoVariable, Pose2T, Pose3T, Rot2T, Rot3T, skew_t};
