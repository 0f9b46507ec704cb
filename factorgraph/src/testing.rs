//! Property-testing support (feature `testing`): proptest strategies for every built-in variable,
//! and a one-line Jacobian property check for any factor.
//!
//! ```
//! use factorgraph::testing::{any_pose2, assert_jacobians};
//! use factorgraph::{BetweenFactor, NoiseModel, Pose2, Values, X};
//! use proptest::prelude::*;
//!
//! proptest!(|(a in any_pose2(), b in any_pose2(), m in any_pose2())| {
//!     let f = BetweenFactor::new(X(0), X(1), m, NoiseModel::unit(3)).unwrap();
//!     let mut v = Values::new();
//!     v.insert(X(0), a).unwrap();
//!     v.insert(X(1), b).unwrap();
//!     assert_jacobians(&f, &v)?;
//! });
//! ```

use nalgebra::{DVector, SVector};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::{Factor, Pose2, Rot2, Values, check_jacobians};

/// Coordinates in `[-10, 10]`.
pub fn any_coordinate() -> impl Strategy<Value = f64> {
    -10.0f64..10.0
}

/// Angles in `(−π, π)`.
pub fn any_angle() -> impl Strategy<Value = f64> {
    -3.1f64..3.1
}

/// Any fixed-size vector with entries in `[-10, 10]`.
pub fn any_vector<const N: usize>() -> impl Strategy<Value = SVector<f64, N>> {
    proptest::collection::vec(any_coordinate(), N).prop_map(|v| SVector::<f64, N>::from_column_slice(&v))
}

/// Any dynamic vector of length `n` with entries in `[-10, 10]`.
pub fn any_dvector(n: usize) -> impl Strategy<Value = DVector<f64>> {
    proptest::collection::vec(any_coordinate(), n).prop_map(DVector::from_vec)
}

/// Any rotation.
pub fn any_rot2() -> impl Strategy<Value = Rot2> {
    any_angle().prop_map(Rot2::new)
}

/// Any pose with translation in `[-10, 10]²`.
pub fn any_pose2() -> impl Strategy<Value = Pose2> {
    (any_coordinate(), any_coordinate(), any_angle()).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}

/// Small tangent vectors (entries in `[-0.5, 0.5]`) of dimension `n`.
pub fn any_tangent(n: usize) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(-0.5f64..0.5, n)
}

/// [`check_jacobians`](crate::check_jacobians) as a proptest assertion: fails the case with the
/// mismatch message (key, block, entry).
pub fn assert_jacobians(factor: &dyn Factor, values: &Values) -> Result<(), TestCaseError> {
    check_jacobians(factor, values).map_err(|e| TestCaseError::fail(e.to_string()))
}
