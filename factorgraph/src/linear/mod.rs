//! Linearisation and the sparse linear solver.
//!
//! The whitened Jacobian `A` and right-hand side `b` of a graph are never stored: each factor's
//! blocks are scattered straight into the lower triangle of the normal equations `H = AᵀA`,
//! `g = Aᵀb`, whose sparsity pattern ([`HessianPattern`]) depends only on the graph's structure.
//! The pattern, the fill-reducing ordering (AMD on the variable graph, expanded to scalars) and
//! faer's symbolic Cholesky are computed once per structure and reused for every iteration; each
//! numeric factorisation and solve then works in preallocated buffers. A system whose rows all stay
//! near the diagonal in the variables' own order (a trajectory's chain of states) is factorised in
//! that envelope instead ([`SparseCholesky`]).

mod band;
mod cholesky;
mod envelope;
mod faer_llt;
mod ordering;
mod pattern;

pub use cholesky::{ENVELOPE_MAX_WIDTH, SparseCholesky};
pub use ordering::Ordering;
pub use pattern::HessianPattern;
pub(crate) use pattern::dot;

#[cfg(test)]
mod tests {
    use super::band::Band;
    use super::cholesky::Method;
    use super::envelope::Envelope;
    use super::faer_llt::FaerCholesky;
    use super::*;
    use crate::{BetweenFactor, NoiseModel, Pose2, PriorFactor, X};
    use crate::{Factor, Key, Values};
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    /// The pattern of a chain of `n` poses with extra edges `(a, b)`, and its ordering.
    fn chain(n: u64, extra: &[(u64, u64)]) -> (HessianPattern, Ordering) {
        let noise = || NoiseModel::isotropic(3, 1.0).unwrap();
        let mut factors: Vec<Box<dyn Factor>> =
            vec![Box::new(PriorFactor::new(X(0), Pose2::identity(), noise()).unwrap())];
        let edges = (0..n - 1).map(|i| (i, i + 1)).chain(extra.iter().copied());
        for (a, b) in edges {
            factors.push(Box::new(BetweenFactor::new(X(a), X(b), Pose2::identity(), noise()).unwrap()));
        }
        let mut v = Values::new();
        for i in 0..n {
            v.insert(X(i), Pose2::identity()).unwrap();
        }
        let keys: Vec<Key> = (0..n).map(X).collect();
        let ordering = Ordering::from_keys(&keys, &v).unwrap();
        (HessianPattern::new(&factors, &ordering).unwrap(), ordering)
    }

    /// Values on the pattern of a diagonally dominant (so positive definite) matrix, and it dense.
    fn spd_values(p: &HessianPattern, seed: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
        let n = p.dim();
        let mut vals = vec![0.0; p.nnz()];
        let mut dense = DMatrix::zeros(n, n);
        for c in 0..n {
            for k in p.col_ptr[c]..p.col_ptr[c + 1] {
                let r = p.row_idx[k];
                if r != c {
                    vals[k] = seed[k % seed.len()];
                    dense[(r, c)] = vals[k];
                    dense[(c, r)] = vals[k];
                }
            }
        }
        for c in 0..n {
            let d = dense.column(c).abs().sum() + 1.0;
            dense[(c, c)] = d;
            vals[p.col_ptr[c]] = d; // the diagonal is each column's first lower entry
        }
        (vals, dense)
    }

    #[test]
    fn a_chain_takes_the_envelope_and_a_loop_closure_faer() {
        let (p, o) = chain(30, &[]);
        assert!(SparseCholesky::analyze(&p, &o).unwrap().is_envelope());
        let (p, o) = chain(30, &[(0, 29)]);
        assert!(!SparseCholesky::analyze(&p, &o).unwrap().is_envelope());
    }

    proptest! {
        /// The band, envelope and faer factorisations solve the same systems as a dense solve.
        #[test]
        fn envelope_and_faer_solve_like_dense(
            n in 2u64..25,
            near in proptest::collection::vec((0u64..25, 1u64..4), 0..6),
            seed in proptest::collection::vec(-1.0f64..1.0, 1..40),
            rhs in proptest::collection::vec(-5.0f64..5.0, 75 * 2),
        ) {
            // extra edges a few poses apart keep the envelope narrow
            let extra: Vec<(u64, u64)> = near.iter().filter(|(a, d)| a + d < n).map(|&(a, d)| (a, a + d)).collect();
            let (p, o) = chain(n, &extra);
            let (vals, dense) = spd_values(&p, &seed);
            let dim = p.dim();
            let b = DMatrix::from_column_slice(dim, 2, &rhs[..2 * dim]);
            let expected = dense.clone().cholesky().unwrap().solve(&b);
            let b = p.bandwidth();
            let mut methods = vec![Method::Envelope(Envelope::analyze(&p).unwrap()), Method::Band16(Band::analyze(&p))];
            if b < 8 {
                methods.push(Method::Band8(Band::analyze(&p)));
            }
            methods.push(Method::Faer(Box::new(FaerCholesky::analyze(&p, &o).unwrap())));
            for mut method in methods {
                let mut x = rhs[..2 * dim].to_vec();
                match &mut method {
                    Method::Band8(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Band16(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Envelope(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Faer(f) => {
                        f.factorize(&p, &vals).unwrap();
                        f.solve_in_place(&mut x, 2).unwrap();
                    }
                }
                let x = DMatrix::from_column_slice(dim, 2, &x);
                prop_assert!((&x - &expected).abs().max() < 1e-9, "{}", (&x - &expected).abs().max());
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_reported_at_its_column() {
        let (p, _) = chain(4, &[]);
        let (mut vals, _) = spd_values(&p, &[0.3, -0.2]);
        let c = 7;
        vals[p.col_ptr[c]] = -1.0;
        let mut e = Envelope::analyze(&p).unwrap();
        assert_eq!(e.factorize(&vals), Err(c));
        let mut b = Band::<8>::analyze(&p);
        assert_eq!(b.factorize(&vals), Err(c));
    }
}
