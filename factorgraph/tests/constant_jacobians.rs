//! Factors that declare a constant Jacobian (`Factor::constant_jacobian`) have their `JᵀJ` added
//! once per optimisation: the result must be the one of recomputing it every iteration, with and
//! without a robust kernel (which keeps them recomputed), and across re-used workspaces.

use factorgraph::{
    Factor1, Factor2, FactorGraph, LevenbergMarquardt, LevenbergMarquardtParams, NoiseModel, Residual1, Residual2,
    Values, X,
};
use nalgebra::{Matrix2, SMatrix, Vector2};

/// `e = A a − b` (linear), declaring its Jacobian constant or not.
struct Linear {
    a: Matrix2<f64>,
    constant: bool,
}

impl Residual2<2, 2, 2> for Linear {
    type V1 = Vector2<f64>;
    type V2 = Vector2<f64>;
    fn residual(
        &self,
        x: &Vector2<f64>,
        jx: Option<&mut SMatrix<f64, 2, 2>>,
        y: &Vector2<f64>,
        jy: Option<&mut SMatrix<f64, 2, 2>>,
    ) -> Vector2<f64> {
        if let Some(j) = jx {
            *j = self.a;
        }
        if let Some(j) = jy {
            *j = -Matrix2::identity();
        }
        self.a * x - y
    }
    fn constant_jacobian(&self) -> bool {
        self.constant
    }
}

/// `e = ‖x − c‖ − r` (nonlinear: the range to a beacon).
struct Range {
    c: Vector2<f64>,
    r: f64,
}

impl Residual1<1, 2> for Range {
    type V1 = Vector2<f64>;
    fn residual(&self, x: &Vector2<f64>, j: Option<&mut SMatrix<f64, 1, 2>>) -> nalgebra::Vector1<f64> {
        let d = x - self.c;
        if let Some(j) = j {
            *j = (d / d.norm()).transpose();
        }
        nalgebra::Vector1::new(d.norm() - self.r)
    }
}

fn graph(constant: bool, robust: bool, scale: f64) -> FactorGraph {
    let mut g = FactorGraph::new();
    let a = Matrix2::new(0.9, 0.2, -0.1, 1.1) * scale;
    for i in 0..5 {
        let noise = NoiseModel::diagonal(&[0.3, 0.5]).unwrap();
        let noise =
            if robust { NoiseModel::robust(factorgraph::Huber::new(0.5).unwrap(), noise).unwrap() } else { noise };
        g.add(Factor2::new([X(i), X(i + 1)], noise, Linear { a, constant }).unwrap()).unwrap();
        let beacon = Vector2::new(i as f64, 2.0);
        g.add(Factor1::new([X(i)], NoiseModel::isotropic(1, 0.2).unwrap(), Range { c: beacon, r: 1.5 }).unwrap())
            .unwrap();
    }
    g
}

fn initial() -> Values {
    let mut v = Values::new();
    for i in 0..6 {
        v.insert(X(i), Vector2::new(i as f64 * 0.7, 0.3 * i as f64 - 1.0)).unwrap();
    }
    v
}

#[test]
fn cached_constant_jacobians_give_the_recomputed_result() {
    for robust in [false, true] {
        let params = LevenbergMarquardtParams { lambda_initial: 10.0, ..Default::default() };
        let recomputed = LevenbergMarquardt::new(params).optimize(&graph(false, robust, 1.0), &initial()).unwrap();
        let cached = LevenbergMarquardt::new(params).optimize(&graph(true, robust, 1.0), &initial()).unwrap();
        assert!(recomputed.report.iterations > 1, "a nonlinear problem: {:?}", recomputed.report);
        assert_eq!(recomputed.report.iterations, cached.report.iterations);
        let diff = (recomputed.report.final_error - cached.report.final_error).abs();
        assert!(diff <= 1e-12 * recomputed.report.final_error.max(1.0), "robust {robust}: {diff}");
        for i in 0..6 {
            let (a, b) = (
                recomputed.values.get::<Vector2<f64>>(X(i)).unwrap(),
                cached.values.get::<Vector2<f64>>(X(i)).unwrap(),
            );
            assert!((a - b).norm() < 1e-10, "robust {robust}, x{i}: {a} vs {b}");
        }
    }
}

#[test]
fn a_reused_workspace_takes_the_new_graphs_constant_jacobians() {
    // the same optimiser (so the same workspace) on two graphs of one shape whose linear factors
    // differ: the second must not keep the first's JᵀJ
    let params = LevenbergMarquardtParams::default();
    let mut lm = LevenbergMarquardt::new(params);
    lm.optimize(&graph(true, false, 1.0), &initial()).unwrap();
    let second = lm.optimize(&graph(true, false, 2.0), &initial()).unwrap();
    assert!(second.report.symbolic_reused);
    let fresh = LevenbergMarquardt::new(params).optimize(&graph(false, false, 2.0), &initial()).unwrap();
    let diff = (second.report.final_error - fresh.report.final_error).abs();
    assert!(
        diff <= 1e-12 * fresh.report.final_error.max(1.0),
        "{} vs {}",
        second.report.final_error,
        fresh.report.final_error
    );
}
