//! A linearisation as `sprs` matrices (feature `sprs`), for inspecting a system in other tools:
//! the whitened Jacobian `A`, the Hessian `H = AᵀA` (Gauss-Newton's), the gradient `Aᵀb`, and
//! Matrix Market files of the matrices.
//!
//! ```
//! use factorgraph::{BetweenFactor, FactorGraph, NoiseModel, Pose2, PriorFactor, Values, X};
//! let mut g = FactorGraph::new();
//! g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.1)?)?)?;
//! g.add(BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1)?)?)?;
//! let mut v = Values::new();
//! v.insert(X(0), Pose2::identity())?;
//! v.insert(X(1), Pose2::new(1.1, 0.1, 0.0))?;
//! let lin = g.linearize(&v)?;
//! let (a, h) = (lin.jacobian_sprs(), lin.hessian_sprs());
//! assert_eq!((a.rows(), a.cols(), h.rows()), (6, 6, 6));
//! let dir = std::env::temp_dir();
//! lin.write_matrix_market(dir.join("a.mtx"), dir.join("h.mtx"))?;
//! # Ok::<(), factorgraph::Error>(())
//! ```

use std::path::Path;

use sprs::CsMat;

use crate::{Error, LinearizedSystem};

impl LinearizedSystem {
    /// The whitened Jacobian `A` (rows: error components in factor order; columns: the ordering's).
    pub fn jacobian_sprs(&self) -> CsMat<f64> {
        let j = self.jacobian.as_ref();
        let (rows, cols) = (j.nrows(), j.ncols());
        let indptr = j.col_ptr().to_vec();
        let indices = j.row_idx().to_vec();
        let data = j.val().to_vec();
        // faer keeps each column's rows sorted and unique, as CSC requires
        CsMat::new_csc((rows, cols), indptr, indices, data)
    }

    /// The Gauss-Newton Hessian `H = AᵀA`, both triangles.
    pub fn hessian_sprs(&self) -> CsMat<f64> {
        let a = self.jacobian_sprs();
        let at = a.transpose_view().to_csc();
        (&at * &a).to_csc()
    }

    /// The gradient `g = Aᵀb` of `½‖A δ + b‖²` at `δ = 0` (`b` the whitened error).
    pub fn gradient(&self) -> Vec<f64> {
        let a = self.jacobian_sprs();
        let mut g = vec![0.0; a.cols()];
        for (c, col) in a.outer_iterator().enumerate() {
            g[c] = col.iter().map(|(r, v)| v * self.rhs[r]).sum();
        }
        g
    }

    /// Writes `A` and `H` as Matrix Market coordinate files.
    pub fn write_matrix_market(&self, jacobian: impl AsRef<Path>, hessian: impl AsRef<Path>) -> Result<(), Error> {
        let io = |p: &Path, e: std::io::Error| Error::Io { path: p.display().to_string(), message: e.to_string() };
        let (pj, ph) = (jacobian.as_ref(), hessian.as_ref());
        sprs::io::write_matrix_market(pj, &self.jacobian_sprs()).map_err(|e| io(pj, e))?;
        sprs::io::write_matrix_market(ph, &self.hessian_sprs()).map_err(|e| io(ph, e))
    }
}
