//! # factorgraph
//!
//! GTSAM-style nonlinear least squares on manifolds, for people who write their own factors.
//!
//! - [`Key`]s (`X(3)` prints `x3`) name variables in [`Values`], a typed heterogeneous container
//!   of anything that implements [`Variable`] (fixed and dynamic vectors, [`Rot2`], [`Pose2`],
//!   [`Rot3`], [`Pose3`], yours). A Lie group is written once: its [`Group`] operations over any
//!   scalar (`Pose2<T = f64>`, dual numbers for autodiff) and its [`LieGroup`] facts make it a
//!   `Variable` with prior, between and automatic differentiation ([`variable`] has a user group in
//!   twenty lines). The built-in groups' operations come with optional Jacobians ([`geometry`]).
//! - A [`Factor`] gives an unwhitened error and its Jacobians; [`Residual1`] / [`Residual2`] /
//!   [`Residual3`] with [`Factor1`] / [`Factor2`] / [`Factor3`] make a typed factor with fixed-size
//!   Jacobians in about twenty lines; [`autodiff`] takes the Jacobians of a residual written once
//!   over a generic scalar (dual numbers), or by central differences. [`PriorFactor`] and
//!   [`BetweenFactor`] cover every [`LieGroup`] with one error and one Jacobian formula (adjoint
//!   and inverse right Jacobian); [`sensors`] has bearing-range and position factors.
//! - [`NoiseModel`]s whiten errors; robust kernels (the [`RobustKernel`] trait: [`Huber`], [`Cauchy`],
//!   [`Tukey`], [`GemanMcClure`] or yours) reweight as GTSAM does.
//! - [`FactorGraph`] sums the losses; [`GaussNewton`], [`LevenbergMarquardt`] and [`Dogleg`] minimise them with a
//!   sparse Cholesky (faer) whose symbolic analysis is computed once per graph structure
//!   ([`linear`]), and report iterations, errors, the stop reason and the time per phase.
//! - [`check_jacobians`] compares analytic Jacobians with central differences on the manifold and
//!   names the key, block and entry that disagree; the `testing` feature adds proptest strategies
//!   and `assert_lie_group`, the laws any group must keep.
//! - [`g2o`] reads and writes SE(2) and SE(3) pose graphs; with the feature `sprs`, the `export` module writes
//!   a linearisation as `sprs` matrices and Matrix Market files.
//!
//! ```
//! use factorgraph::{BetweenFactor, FactorGraph, LevenbergMarquardt, NoiseModel, PriorFactor, Values, X};
//! use nalgebra::Vector2;
//! let mut graph = FactorGraph::new();
//! graph.add(PriorFactor::new(X(0), Vector2::new(0.0, 0.0), NoiseModel::isotropic(2, 0.1)?)?)?;
//! graph.add(BetweenFactor::new(X(0), X(1), Vector2::new(1.0, 0.0), NoiseModel::isotropic(2, 0.1)?)?)?;
//! let mut initial = Values::new();
//! initial.insert(X(0), Vector2::new(0.3, -0.2))?;
//! initial.insert(X(1), Vector2::new(0.0, 0.5))?;
//! let solution = LevenbergMarquardt::default().optimize(&graph, &initial)?;
//! assert!((solution.values.get::<Vector2<f64>>(X(1))?.x - 1.0).abs() < 1e-9);
//! # Ok::<(), factorgraph::Error>(())
//! ```
#![warn(missing_docs)]

pub mod autodiff;
pub mod error;
#[cfg(feature = "sprs")]
pub mod export;
pub mod factor;
pub mod fixed_lag;
pub mod g2o;
pub mod geometry;
pub mod graph;
pub mod isam2;
pub mod jacobian;
pub mod key;
pub mod linear;
pub mod noise;
pub mod optimizer;
pub mod robust;
pub mod sensors;
#[cfg(feature = "testing")]
pub mod testing;
pub mod values;
pub mod variable;

pub use error::Error;
pub use factor::{BetweenFactor, Factor, Factor1, Factor2, Factor3, PriorFactor, Residual1, Residual2, Residual3};
pub use geometry::{Pose2, Pose3, Rot2, Rot3};
pub use graph::{FactorGraph, LinearizedSystem};
pub use jacobian::{JacobianCheck, JacobianMismatch, check_jacobians, check_jacobians_with};
pub use key::{Key, L, V, X};
/// The nalgebra this crate is built with: use it for vectors and matrices that cross its API, so
/// that a different nalgebra version in your own dependencies cannot cause "trait not implemented"
/// errors between two copies.
pub use nalgebra;
pub use noise::NoiseModel;
pub use optimizer::{
    Dogleg, DoglegParams, GaussNewton, GaussNewtonParams, IterationInfo, LevenbergMarquardt, LevenbergMarquardtParams,
    Marginals, OptimizationReport, OptimizerParams, PhaseTimes, Solution, StopReason, Workspace,
};
pub use robust::{Cauchy, GemanMcClure, Huber, RobustKernel, Tukey};
pub use values::Values;
pub use variable::{Group, LieGroup, TangentMatrix, Variable};

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
