//! Linear factors in information form: what iSAM2 eliminates. A factor `½‖J δ + e‖²` over its keys
//! is kept as `(H, g, c) = (JᵀJ, −Jᵀe, ½eᵀe)`, so that its value at `δ` is `½δᵀHδ − gᵀδ + c`
//! (GTSAM's `HessianFactor`): sums of them are sums of blocks, and eliminating a variable is a
//! Schur complement.

use nalgebra::{DMatrix, DVector};

use crate::graph::check_finite;
use crate::{Error, Factor, Key, Values};

/// `½δᵀHδ − gᵀδ + c` over `keys` (the blocks of `H` and `g` in the order of `keys`).
#[derive(Debug, Clone)]
pub(crate) struct Hessian {
    pub keys: Vec<Key>,
    /// Offset of each key's block.
    pub offsets: Vec<usize>,
    pub h: DMatrix<f64>,
    pub g: DVector<f64>,
    pub c: f64,
}

impl Hessian {
    /// The whitened linearisation of factor `index` at `values` (robust kernels reweigh it, as the
    /// batch optimisers do).
    pub fn linearize(index: usize, f: &dyn Factor, values: &Values) -> Result<Hessian, Error> {
        let m = f.residual_dim();
        let dims: Vec<usize> = f.keys().iter().map(|k| values.dim(*k)).collect::<Result<_, _>>()?;
        let n: usize = dims.iter().sum();
        let mut e = vec![0.0; m];
        let mut j = vec![0.0; m * n];
        f.evaluate(values, &mut e, Some(&mut j))?;
        check_finite(index, f, &e, &j)?;
        f.noise_model().whiten_system(&mut e, &mut j);
        let j = DMatrix::from_column_slice(m, n, &j);
        let e = DVector::from_column_slice(&e);
        let h = j.tr_mul(&j);
        let g = -(j.tr_mul(&e));
        Ok(Hessian { keys: f.keys().to_vec(), offsets: offsets(&dims), h, g, c: 0.5 * e.norm_squared() })
    }

    /// The dimension of key `i`'s block.
    pub fn dim_at(&self, i: usize) -> usize {
        self.offsets.get(i + 1).copied().unwrap_or(self.g.len()) - self.offsets[i]
    }
}

/// Block offsets of blocks of dimensions `dims`.
pub(crate) fn offsets(dims: &[usize]) -> Vec<usize> {
    let mut o = Vec::with_capacity(dims.len());
    let mut total = 0;
    for d in dims {
        o.push(total);
        total += d;
    }
    o
}
