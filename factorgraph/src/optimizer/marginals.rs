//! Marginal covariances.

use super::Workspace;
use crate::{Error, FactorGraph, Key, Values};

/// Marginal covariances at a point: blocks of `H⁻¹` from one sparse Cholesky of the undamped
/// normal equations (GTSAM's `Marginals`).
///
/// ```
/// use factorgraph::{FactorGraph, Marginals, NoiseModel, PriorFactor, Values, X};
/// use nalgebra::Vector2;
/// let mut g = FactorGraph::new();
/// g.add(PriorFactor::new(X(0), Vector2::new(1.0, 2.0), NoiseModel::diagonal(&[0.5, 2.0])?)?)?;
/// let mut v = Values::new();
/// v.insert(X(0), Vector2::new(1.0, 2.0))?;
/// let mut m = Marginals::new(&g, &v)?;
/// let c = m.covariance(X(0))?;
/// assert!((c[(0, 0)] - 0.25).abs() < 1e-12 && (c[(1, 1)] - 4.0).abs() < 1e-12);
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct Marginals {
    ws: Workspace,
}

impl Marginals {
    /// Linearises `graph` at `values` and factorises the information matrix.
    pub fn new(graph: &FactorGraph, values: &Values) -> Result<Marginals, Error> {
        let mut ws = Workspace::new(graph, values)?;
        ws.linearize(graph, values)?;
        ws.damped.copy_from_slice(&ws.h);
        if let Err(col) = ws.cholesky.factorize(&ws.pattern, &ws.damped) {
            return Err(Error::IndefiniteSystem { key: ws.ordering.key_of_column(col).unwrap_or(Key(col as u64)) });
        }
        Ok(Marginals { ws })
    }

    /// The marginal covariance of one variable (in its tangent space).
    pub fn covariance(&mut self, key: Key) -> Result<nalgebra::DMatrix<f64>, Error> {
        self.joint_covariance(&[key])
    }

    /// The joint marginal covariance of several variables, blocks in the order given.
    pub fn joint_covariance(&mut self, keys: &[Key]) -> Result<nalgebra::DMatrix<f64>, Error> {
        let o = &self.ws.ordering;
        let mut cols = Vec::new();
        for &k in keys {
            let p = o.position(k).ok_or(Error::MissingKey(k))?;
            cols.extend(o.offset_at(p)..o.offset_at(p) + o.dim_at(p));
        }
        let n = o.total_dim();
        let mut rhs = vec![0.0; n * cols.len()];
        for (j, &c) in cols.iter().enumerate() {
            rhs[j * n + c] = 1.0;
        }
        self.ws.cholesky.solve_in_place(&mut rhs, cols.len())?;
        let k = cols.len();
        Ok(nalgebra::DMatrix::from_fn(k, k, |r, c| rhs[c * n + cols[r]]))
    }
}
