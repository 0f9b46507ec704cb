//! Property-testing support (feature `testing`): proptest strategies for every built-in variable,
//! a one-line Jacobian property check for any factor, and the laws of any [`LieGroup`]
//! ([`assert_lie_group`]).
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

/// The proptest this crate's strategies are built with, so that your tests use the same version.
pub use proptest;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DVector, SMatrix, SVector, Vector1, Vector3, Vector4};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::autodiff::Dual;
use crate::variable::TangentMatrix;
use crate::{
    BetweenFactor, Factor, Factor1, FactorGraph, Group, LieGroup, NoiseModel, Pose2, Pose3, PriorFactor, Residual1,
    Rot2, Rot3, Values, Variable, X, check_jacobians,
};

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

/// Any rotation of space: a uniformly drawn axis (a normalised vector of `[-1, 1]³`, the x axis if it
/// is near zero) and an angle in `[0, 3.1]`.
pub fn any_rot3() -> impl Strategy<Value = Rot3> {
    (any_vector::<3>(), 0.0f64..3.1).prop_map(|(a, angle)| {
        let n = a.norm();
        let axis = if n < 1e-3 { Vector3::x() } else { a / n };
        Rot3::expmap(&(axis * angle))
    })
}

/// Any pose of space with translation in `[-10, 10]³`.
pub fn any_pose3() -> impl Strategy<Value = Pose3> {
    (any_rot3(), any_vector::<3>()).prop_map(|(r, t)| Pose3::from_parts(r, t))
}

/// Small tangent vectors (entries in `[-0.5, 0.5]`) of dimension `n`.
pub fn any_tangent(n: usize) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(-0.5f64..0.5, n)
}

/// [`check_jacobians`] as a proptest assertion: fails the case with the
/// mismatch message (key, block, entry).
pub fn assert_jacobians(factor: &dyn Factor, values: &Values) -> Result<(), TestCaseError> {
    check_jacobians(factor, values).map_err(|e| TestCaseError::fail(e.to_string()))
}

/// The laws of a [`LieGroup`] at elements `a` and `b` and a small tangent vector `d` (entries
/// within ±0.5, say), as a proptest assertion; each failure names the law:
///
/// - the retraction: `local(a, a ⊕ d) = d`;
/// - the group: `Log(a · a⁻¹) = 0`, `a⁻¹ (a b) = b`, `Exp(Log(b)) = b`;
/// - the adjoint: `a · Exp(d) · a⁻¹ = Exp(Ad_a d)`;
/// - the inverse right Jacobian at `ξ = Log(b)`, against central differences of `Log(Exp(ξ) Exp(h))`;
/// - `perturbed`: value `cast()` and derivative the identity at `δ = 0` (dual numbers);
/// - the prior and between factors' Jacobians ([`check_jacobians`]).
///
/// Elements are compared through `local`, within `1e-9 (1 + |·|)`; derivatives within `1e-6`.
/// Keep `b` away from where `Log` is not smooth (rotations near π).
///
/// ```
/// use factorgraph::testing::{any_pose2, any_tangent, assert_lie_group};
/// use proptest::prelude::*;
/// proptest!(|(a in any_pose2(), b in any_pose2(), d in any_tangent(3))| {
///     prop_assume!(b.theta().abs() < 3.0);
///     assert_lie_group(&a, &b, &d)?;
/// });
/// ```
pub fn assert_lie_group<G: LieGroup>(a: &G, b: &G, d: &[f64]) -> Result<(), TestCaseError> {
    let n = a.tangent_dim();
    prop_assert_eq!(d.len(), n, "the tangent vector has the group's dimension");
    let close = |what: &str, x: &[f64], y: &[f64], tol: f64| -> Result<(), TestCaseError> {
        for (i, (p, q)) in x.iter().zip(y).enumerate() {
            prop_assert!((p - q).abs() <= tol * (1.0 + p.abs().max(q.abs())), "{what}: entry {i}: {x:?} vs {y:?}");
        }
        Ok(())
    };
    let same = |what: &str, x: &G, y: &G| close(what, x.local_vec(y).as_slice(), &vec![0.0; n], 1e-9);
    close("local(a, a ⊕ d) = d", a.local_vec(&a.retract(d)).as_slice(), d, 1e-9)?;
    let mut log = vec![0.0; n];
    a.compose(&a.inverse()).log(&mut log);
    close("Log(a a⁻¹) = 0", &log, &vec![0.0; n], 1e-9)?;
    same("a⁻¹ (a b) = b", &a.between(&a.compose(b)), b)?;
    b.log(&mut log);
    same("Exp(Log(b)) = b", &G::exp(&log), b)?;
    // a Exp(d) a⁻¹ = Exp(Ad d)
    let ad = to_matrix(&a.adjoint(), n);
    let ad_d: Vec<f64> = (0..n).map(|r| (0..n).map(|c| ad[c * n + r] * d[c]).sum()).collect();
    same("a Exp(d) a⁻¹ = Exp(Ad_a d)", &a.compose(&G::exp(d)).compose(&a.inverse()), &G::exp(&ad_d))?;
    // Jr⁻¹ at ξ = Log(b) by central differences
    let jri = to_matrix(&G::inverse_right_jacobian(&log), n);
    let h = 1e-6;
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    for k in 0..n {
        let mut e = vec![0.0; n];
        e[k] = h;
        b.compose(&G::exp(&e)).log(&mut plus);
        e[k] = -h;
        b.compose(&G::exp(&e)).log(&mut minus);
        let column: Vec<f64> = plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * h)).collect();
        close(&format!("Jr⁻¹(Log b), column {k}"), &column, &jri[k * n..(k + 1) * n], 1e-6)?;
    }
    // perturbed: Log(cast(a)⁻¹ perturbed(a, t e_k)) = t e_k to first order
    let base = a.cast::<Dual<1>>();
    let mut out = vec![Dual::<1>::new(0.0); n];
    for k in 0..n {
        let mut delta = vec![Dual::<1>::new(0.0); n];
        delta[k] = Dual::variable(0.0, 0);
        base.between(&a.perturbed(&delta)).log(&mut out);
        let value: Vec<f64> = out.iter().map(|o| o.re).collect();
        let slope: Vec<f64> = out.iter().map(|o| o.eps[0]).collect();
        let unit: Vec<f64> = (0..n).map(|r| f64::from(u8::from(r == k))).collect();
        close(&format!("perturbed(a, 0) = a, direction {k}"), &value, &vec![0.0; n], 1e-9)?;
        close(&format!("∂ perturbed(a, δ)/∂δ{k} = e{k}"), &slope, &unit, 1e-9)?;
    }
    let mut v = Values::new();
    v.insert(X(0), a.clone()).map_err(|e| TestCaseError::fail(e.to_string()))?;
    v.insert(X(1), b.clone()).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let noise = NoiseModel::unit(n);
    let prior = PriorFactor::new(X(0), b.clone(), noise.clone()).map_err(|e| TestCaseError::fail(e.to_string()))?;
    assert_jacobians(&prior, &v)?;
    let between = BetweenFactor::new(X(0), X(1), a.between(b).compose(&G::exp(d)), noise)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    assert_jacobians(&between, &v)
}

/// A tangent matrix's entries, column-major.
fn to_matrix<M: TangentMatrix>(m: &M, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    m.write_to(nalgebra::DMatrixViewMut::from_slice(&mut out, n, n));
    out
}

/// Keeps the position part of a `[x, y, vx, vy]` state at least `radius` from a centre (a smooth
/// stand-in for an obstacle cost): `e = radius − ‖p − c‖`.
pub struct Ring {
    /// The centre.
    pub centre: [f64; 2],
    /// The radius.
    pub radius: f64,
}

impl Residual1<1, 4> for Ring {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let (dx, dy) = (x[0] - self.centre[0], x[1] - self.centre[1]);
        let r = (dx * dx + dy * dy).sqrt().max(1e-9);
        if let Some(j) = j {
            *j = SMatrix::<f64, 1, 4>::new(-dx / r, -dy / r, 0.0, 0.0);
        }
        Vector1::new(self.radius - r)
    }
}

/// A six-pose ring of SE(2) between factors (each one metre and a sixth of a turn) with a prior on
/// the first pose and a poor initial guess: a small pose graph that takes every optimiser several
/// iterations. Used by the optimiser and `sprs` export tests.
///
/// ```
/// let (graph, values) = factorgraph::testing::pose_ring();
/// assert_eq!((graph.len(), values.len()), (7, 6));
/// ```
pub fn pose_ring() -> (FactorGraph, Values) {
    let fixed = |r: Result<(), crate::Error>| r.expect("fixed, valid problem"); // ok: constants
    let mut g = FactorGraph::new();
    let prior = crate::NoiseModel::isotropic(3, 1e-2).expect("valid sigma"); // ok: constant
    fixed(g.add(crate::PriorFactor::new(X(0), crate::Pose2::identity(), prior).expect("valid prior")));
    let noise = crate::NoiseModel::diagonal(&[0.1, 0.2, 0.05]).expect("valid sigmas"); // ok: constants
    for i in 0..6 {
        let m = crate::Pose2::new(1.0, 0.0, std::f64::consts::TAU / 6.0);
        fixed(g.add(crate::BetweenFactor::new(X(i), X((i + 1) % 6), m, noise.clone()).expect("valid factor")));
    }
    let mut v = Values::new();
    for i in 0..6 {
        fixed(v.insert(X(i), crate::Pose2::new(i as f64 * 0.9, 0.2 * i as f64, 0.8 * i as f64)));
    }
    (g, v)
}

/// A graph with the shape of a planning problem: `n` 4-dimensional states `x0 … x(n−1)` in a chain of
/// between factors, a prior on the first, and a nonlinear unary [`Ring`] factor on each; with an
/// initial guess off the optimum. Used by the allocation test and the `chain` benchmark.
///
/// ```
/// let (graph, values) = factorgraph::testing::chain_problem(10);
/// assert_eq!((graph.len(), values.len()), (20, 10));
/// ```
pub fn chain_problem(n: u64) -> (FactorGraph, Values) {
    let mut g = FactorGraph::new();
    let mut v = Values::new();
    let step = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let fixed = |r: Result<(), crate::Error>| r.expect("fixed, valid problem"); // ok: constants
    fixed(g.add(
        PriorFactor::new(X(0), Vector4::zeros(), NoiseModel::isotropic(4, 1e-3).expect("sigma")).expect("prior"), // ok: constants
    ));
    for i in 0..n {
        let guess = Vector4::new(i as f64, 0.3 * (i as f64 * 0.1).sin(), 1.0, 0.0);
        fixed(v.insert(X(i), guess));
        if i + 1 < n {
            let f = BetweenFactor::new(X(i), X(i + 1), step, NoiseModel::isotropic(4, 0.1).expect("sigma")); // ok: constants
            fixed(g.add(f.expect("between"))); // ok: constants
        }
        let ring = Ring { centre: [i as f64, 2.0], radius: 1.5 };
        fixed(g.add(Factor1::new([X(i)], NoiseModel::isotropic(1, 0.5).expect("sigma"), ring).expect("ring"))); // ok: constants
    }
    (g, v)
}

/// A global allocator that counts allocations made by threads that opted in with
/// [`track_allocations`] (so a test harness's own threads, which may format output at any moment,
/// are not counted). Install it in a test or benchmark binary:
///
/// ```ignore
/// #[global_allocator]
/// static GLOBAL: factorgraph::testing::CountingAllocator = factorgraph::testing::CountingAllocator;
/// ```
pub struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static TRACKED: Cell<bool> = const { Cell::new(false) };
}

fn count_allocation() {
    if TRACKED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        // SAFETY: same contract as the caller's
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_allocation();
        // SAFETY: same contract as the caller's
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Counts this thread's allocations from now on (with [`CountingAllocator`] installed).
pub fn track_allocations() {
    TRACKED.with(|t| t.set(true));
}

/// Allocations counted so far by tracked threads.
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}
