//! The `sprs` export (feature `sprs`): the Hessian is `AᵀA` of the exported Jacobian, the
//! Gauss-Newton step solved from them densely is the optimiser's first step, and the Matrix Market
//! files read back unchanged.
#![cfg(feature = "sprs")]

use factorgraph::{FactorGraph, GaussNewton, GaussNewtonParams, Pose2, Values, Variable, X};
use nalgebra::{DMatrix, DVector};

fn ring() -> (FactorGraph, Values) {
    factorgraph::testing::pose_ring()
}

fn dense(m: &sprs::CsMat<f64>) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(m.rows(), m.cols());
    for (v, (r, c)) in m.iter() {
        d[(r, c)] = *v;
    }
    d
}

#[test]
fn the_exported_system_is_the_one_gauss_newton_solves() {
    let (g, v) = ring();
    let lin = g.linearize(&v).unwrap();
    let a = dense(&lin.jacobian_sprs());
    let h = dense(&lin.hessian_sprs());
    assert_eq!((a.nrows(), a.ncols()), (21, 18));
    assert!((&h - a.transpose() * &a).abs().max() < 1e-9);
    let gvec = DVector::from_vec(lin.gradient());
    assert!((&gvec - a.transpose() * DVector::from_vec(lin.rhs.clone())).abs().max() < 1e-9);
    // one Gauss-Newton step from the library equals −H⁻¹g solved here
    let step = h.clone().cholesky().unwrap().solve(&(-&gvec));
    let one = GaussNewton::new(GaussNewtonParams {
        common: factorgraph::OptimizerParams { max_iterations: 1, ..Default::default() },
    })
    .optimize(&g, &v)
    .unwrap();
    for i in 0..6 {
        let k = X(i);
        let off = lin.ordering.offset(k).unwrap();
        let moved = v.get::<Pose2>(k).unwrap().local_vec(one.values.get::<Pose2>(k).unwrap());
        for d in 0..3 {
            assert!((moved[d] - step[off + d]).abs() < 1e-9, "x{i}[{d}]: {} vs {}", moved[d], step[off + d]);
        }
    }
}

#[test]
fn matrix_market_files_read_back() {
    let (g, v) = ring();
    let lin = g.linearize(&v).unwrap();
    let dir = std::env::temp_dir().join(format!("factorgraph-mm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (pa, ph) = (dir.join("a.mtx"), dir.join("h.mtx"));
    lin.write_matrix_market(&pa, &ph).unwrap();
    let a: sprs::TriMat<f64> = sprs::io::read_matrix_market(&pa).unwrap();
    let h: sprs::TriMat<f64> = sprs::io::read_matrix_market(&ph).unwrap();
    assert!((dense(&a.to_csc()) - dense(&lin.jacobian_sprs())).abs().max() < 1e-12);
    assert!((dense(&h.to_csc()) - dense(&lin.hessian_sprs())).abs().max() < 1e-12);
    let bad = lin.write_matrix_market(dir.join("no/such/dir/a.mtx"), &ph).unwrap_err().to_string();
    assert!(bad.contains("no/such/dir"), "{bad}");
    std::fs::remove_dir_all(&dir).unwrap();
}
