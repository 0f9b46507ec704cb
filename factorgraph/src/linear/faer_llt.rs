//! faer's supernodal/simplicial sparse Cholesky under a block AMD ordering.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::{HessianPattern, Ordering};
use crate::Error;

/// faer picks its supernodal factorisation when the flops per stored entry of `L` exceed this times
/// its own constant (its default is 1). Half of its default: a factor graph's variables are dense
/// blocks of 3 or 6 columns, which make supernodes at least that wide, so the supernodal kernel pays
/// off earlier than faer's scalar rule assumes (measured: docs/DESIGN.md, "Measured choices").
const SUPERNODAL_THRESHOLD: f64 = 0.5;

/// faer's sparse Cholesky under a block AMD ordering.
pub(super) struct FaerCholesky {
    pub(super) symbolic: SymbolicCholesky<usize>,
    pub(super) l_values: Vec<f64>,
    pub(super) mem: MemBuffer,
    pub(super) solve_cols: usize,
}

impl FaerCholesky {
    pub(super) fn analyze(pattern: &HessianPattern, ordering: &Ordering) -> Result<FaerCholesky, Error> {
        let n = pattern.dim();
        let (perm, inv) = pattern.block_amd(ordering)?;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        // ok: perm is a permutation of 0..n by construction
        let p = faer::perm::PermRef::new_checked(&perm, &inv, n);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Custom(p),
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold(SUPERNODAL_THRESHOLD),
                ..Default::default()
            },
        )
        .map_err(|e| Error::InvalidProblem(format!("symbolic Cholesky failed: {e:?}")))?;
        let l_values = vec![0.0; symbolic.len_val()];
        let mut s = FaerCholesky { symbolic, l_values, mem: MemBuffer::new(StackReq::empty()), solve_cols: 0 };
        s.reserve(1)?;
        Ok(s)
    }

    pub(super) fn reserve(&mut self, rhs_cols: usize) -> Result<(), Error> {
        if rhs_cols <= self.solve_cols {
            return Ok(());
        }
        let req = StackReq::any_of(&[
            self.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            self.symbolic.solve_in_place_scratch::<f64>(rhs_cols, Par::Seq),
        ]);
        self.mem = MemBuffer::try_new(req)
            .map_err(|_| Error::InvalidProblem("out of memory for the Cholesky workspace".into()))?;
        self.solve_cols = rhs_cols;
        Ok(())
    }

    pub(super) fn factorize(&mut self, pattern: &HessianPattern, values: &[f64]) -> Result<(), usize> {
        let n = pattern.dim();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut self.mem);
        match self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(_) => Ok(()),
            Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
                let col = self.symbolic.perm().map(|p| p.arrays().0[index.min(n.saturating_sub(1))]).unwrap_or(index);
                Err(col)
            }
        }
    }

    pub(super) fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) -> Result<(), Error> {
        let n = self.symbolic.nrows();
        self.reserve(cols)?;
        let llt = faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic, &self.l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, cols);
        llt.solve_in_place_with_conj(Conj::No, mat, Par::Seq, MemStack::new(&mut self.mem));
        Ok(())
    }
}
