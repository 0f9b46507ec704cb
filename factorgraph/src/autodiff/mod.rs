//! Residuals without hand-written Jacobians: write the error once over a generic [`Real`] scalar
//! ([`AutoResidual1`], [`AutoResidual2`], [`AutoResidual3`]), on the variables over that scalar
//! (`Pose2<T>`, `Rot3<T>`, `Pose3<T>`, `SVector<T, N>`, or your own [`LieGroup`](crate::LieGroup)'s
//! [`Over<T>`](crate::LieGroup::Over)), and bind it with [`Factor1`](crate::Factor1) (…`3`) like any
//! residual: every `AutoResidualN` is a [`ResidualN`](crate::Residual2). Its
//! [`Differentiation`] is one of
//!
//! - **forward-mode dual numbers** (the default): the Jacobians are the derivatives with respect to
//!   each variable's retraction at zero, exact to rounding; each variable is seeded in its own pass
//!   with a [`Dual`] of its tangent dimension, so no dimension sum has to be spelled out;
//! - **central differences** along the retraction: for prototyping, or for code that runs on `f64`
//!   only.
//!
//! The dual numbers are this crate's own [`Dual`] (a value and a fixed `[f64; N]`: every operation
//! a fixed-length loop, no allocation, no branch on whether derivatives are present), not
//! num-dual's (why: docs/DESIGN.md, "Measured choices").
//!
//! ```
//! use factorgraph::autodiff::{AutoResidual2, Real};
//! use factorgraph::{check_jacobians, Factor2, NoiseModel, Pose2, Values, X};
//! use nalgebra::SVector;
//! /// An odometry measurement, e = Log(m⁻¹ a⁻¹ b), as BetweenFactor<Pose2> computes it.
//! struct Odometry(Pose2);
//! impl AutoResidual2<3, 3, 3> for Odometry {
//!     type V1 = Pose2;
//!     type V2 = Pose2;
//!     fn residual<T: Real>(&self, a: &Pose2<T>, b: &Pose2<T>) -> SVector<T, 3> {
//!         self.0.cast::<T>().between(&a.between(b)).logmap()
//!     }
//! }
//! let f = Factor2::new([X(0), X(1)], NoiseModel::isotropic(3, 0.1)?, Odometry(Pose2::new(1.0, 0.0, 0.5)))?;
//! let mut v = Values::new();
//! v.insert(X(0), Pose2::new(0.1, 0.2, 0.3))?;
//! v.insert(X(1), Pose2::new(1.2, 0.4, 0.9))?;
//! check_jacobians(&f, &v)?;
//! # Ok::<(), factorgraph::Error>(())
//! ```

mod dual;
mod factor;

pub use dual::{Dual, Real};
#[allow(deprecated)]
pub use factor::{AutoFactor1, AutoFactor2, AutoFactor3};
pub use factor::{AutoResidual1, AutoResidual2, AutoResidual3, Differentiation, NUMERIC_STEP};
