//! The [`Workspace`]: ordering, Hessian pattern, symbolic Cholesky and every buffer of one graph
//! structure, and the linearisation into it.

use std::time::{Duration, Instant};

use crate::graph::{check_finite, check_loss, factor_loss, finite_total};
use crate::jacobian::{JacobianCheck, check_jacobians_with};
use crate::linear::{HessianPattern, Ordering, SparseCholesky};
use crate::{Error, Factor, FactorGraph, Key, Values};

/// Everything an optimiser needs for one graph structure, allocated once.
pub struct Workspace {
    pub(super) signature: Vec<(Key, usize)>,
    pub(super) factor_rows: Vec<usize>,
    pub(super) factor_cols: Vec<usize>,
    pub(super) ordering: Ordering,
    pub(super) pattern: HessianPattern,
    pub(super) cholesky: SparseCholesky,
    pub(super) h: Vec<f64>,
    pub(super) g: Vec<f64>,
    /// A second `H`, `g` for LM's linearisation at a trial point, swapped in when it is accepted.
    pub(super) h_trial: Vec<f64>,
    pub(super) g_trial: Vec<f64>,
    pub(super) damped: Vec<f64>,
    pub(super) delta: Vec<f64>,
    pub(super) e: Vec<f64>,
    pub(super) jac: Vec<f64>,
    pub(super) active_rows: Vec<usize>,
    /// Per factor, where its whitened Jacobian is kept in `constant_jac` if it is constant
    /// ([`Factor::constant_jacobian`] without a robust kernel), and the `JᵀJ` of all of them.
    pub(super) constant_at: Vec<Option<usize>>,
    pub(super) constant_jac: Vec<f64>,
    pub(super) constant_h: Vec<f64>,
    /// Whether `constant_jac` and `constant_h` hold this optimisation's values.
    pub(super) constants_cached: bool,
}

fn signature(graph: &FactorGraph, values: &Values) -> Result<Vec<(Key, usize)>, Error> {
    let mut s = Vec::new();
    for f in graph.factors() {
        for &k in f.keys() {
            s.push((k, values.dim(k)?));
        }
        s.push((Key(u64::MAX), f.residual_dim()));
    }
    Ok(s)
}

impl Workspace {
    /// Builds the ordering (ascending keys), pattern and symbolic Cholesky of `graph` at `values`.
    pub fn new(graph: &FactorGraph, values: &Values) -> Result<Workspace, Error> {
        if graph.is_empty() {
            return Err(Error::InvalidProblem("the graph has no factors".into()));
        }
        let ordering = Ordering::from_keys(&graph.keys(), values)?;
        let pattern = HessianPattern::new(graph.factors(), &ordering)?;
        let cholesky = SparseCholesky::analyze(&pattern, &ordering)?;
        let (m, n) = pattern.max_factor_shape();
        let dim = pattern.dim();
        let factor_cols: Vec<usize> = graph.factors().iter().map(|f| jac_cols(f.as_ref(), &ordering)).collect();
        let mut constant_at = Vec::with_capacity(graph.len());
        let mut constant_len = 0;
        for (f, &cols) in graph.factors().iter().zip(&factor_cols) {
            let constant = f.constant_jacobian() && !f.noise_model().is_robust();
            constant_at.push(constant.then_some(constant_len));
            if constant {
                constant_len += f.residual_dim() * cols;
            }
        }
        Ok(Workspace {
            signature: signature(graph, values)?,
            factor_rows: graph.factors().iter().map(|f| f.residual_dim()).collect(),
            factor_cols,
            h: vec![0.0; pattern.nnz()],
            damped: vec![0.0; pattern.nnz()],
            g: vec![0.0; dim],
            h_trial: vec![0.0; pattern.nnz()],
            g_trial: vec![0.0; dim],
            delta: vec![0.0; dim],
            e: vec![0.0; m],
            jac: vec![0.0; m * n],
            active_rows: Vec::with_capacity(m),
            constant_at,
            constant_jac: vec![0.0; constant_len],
            constant_h: vec![0.0; pattern.nnz()],
            constants_cached: false,
            ordering,
            pattern,
            cholesky,
        })
    }

    /// Whether this workspace fits `graph` at `values` (same factors on the same keys and dims).
    pub fn fits(&self, graph: &FactorGraph, values: &Values) -> bool {
        signature(graph, values).is_ok_and(|s| s == self.signature)
    }

    /// The variable ordering.
    pub fn ordering(&self) -> &Ordering {
        &self.ordering
    }

    /// Stored entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.cholesky.factor_nnz()
    }

    /// The total error at `values`, without allocating.
    pub fn error(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        let mut total = 0.0;
        for (i, f) in graph.factors().iter().enumerate() {
            total += factor_loss(i, f.as_ref(), values, &mut self.e[..self.factor_rows[i]])?;
        }
        finite_total(total)
    }

    /// Assembles `H = AᵀA` and `g = Aᵀb` at `values`; returns the error there.
    pub fn linearize(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        self.constants_cached = false;
        self.relinearize(graph, values)
    }

    /// [`linearize`](Workspace::linearize) within one optimisation of one graph: factors with a
    /// constant Jacobian added their `JᵀJ` at the first call (kept in `constant_h`) and now add only
    /// `Jᵀe`.
    pub(super) fn relinearize(&mut self, graph: &FactorGraph, values: &Values) -> Result<f64, Error> {
        let cached = self.constants_cached;
        if cached {
            self.h.copy_from_slice(&self.constant_h);
        } else {
            self.h.fill(0.0);
            self.constant_h.fill(0.0);
        }
        self.g.fill(0.0);
        let mut total = 0.0;
        for (i, f) in graph.factors().iter().enumerate() {
            let m = self.factor_rows[i];
            let n = self.factor_cols[i];
            let e = &mut self.e[..m];
            if let (Some(at), true) = (self.constant_at[i], cached) {
                total += factor_loss(i, f.as_ref(), values, e)?;
                self.pattern.scatter_gradient(i, m, e, &self.constant_jac[at..at + m * n], &mut self.g);
                continue;
            }
            let jac = &mut self.jac[..m * n];
            jac.fill(0.0);
            f.evaluate(values, e, Some(jac))?;
            check_finite(i, f.as_ref(), e, jac)?;
            total += check_loss(i, f.as_ref(), f.noise_model().whiten_system(e, jac))?;
            if let Some(at) = self.constant_at[i] {
                self.constant_jac[at..at + m * n].copy_from_slice(jac);
                self.pattern.scatter(i, m, e, jac, &mut self.constant_h, &mut self.g);
                continue;
            }
            let m = drop_zero_rows(m, n, e, jac, &mut self.active_rows);
            if m > 0 {
                self.pattern.scatter(i, m, &e[..m], &jac[..m * n], &mut self.h, &mut self.g);
            }
        }
        if !cached {
            self.h.iter_mut().zip(&self.constant_h).for_each(|(h, c)| *h += c);
            self.constants_cached = true;
        }
        finite_total(total)
    }

    /// Exchanges the linearisation with the trial one (see [`LevenbergMarquardt::optimize`]).
    pub(super) fn swap_trial(&mut self) {
        std::mem::swap(&mut self.h, &mut self.h_trial);
        std::mem::swap(&mut self.g, &mut self.g_trial);
    }

    /// Factorises `H + λ D` (`D = I`, or `diag(H)` clamped to `[min_diag, max_diag]`) and solves for
    /// the step `δ = −(H + λD)⁻¹ g` into `self.delta`. `Err(key)` on a non-positive pivot.
    pub(super) fn solve_damped(&mut self, lambda: f64, diagonal: Option<(f64, f64)>) -> Result<(), Key> {
        self.damped.copy_from_slice(&self.h);
        if lambda > 0.0 {
            let cp = self.pattern.col_ptr();
            for &p in &cp[..self.g.len()] {
                let d = match diagonal {
                    Some((lo, hi)) => self.h[p].clamp(lo, hi),
                    None => 1.0,
                };
                self.damped[p] += lambda * d;
            }
        }
        if let Err(col) = self.cholesky.factorize(&self.pattern, &self.damped) {
            return Err(self.ordering.key_of_column(col).unwrap_or(Key(col as u64)));
        }
        for (d, g) in self.delta.iter_mut().zip(&self.g) {
            *d = -g;
        }
        // ok-ish: the workspace was reserved for one right-hand side in `analyze`, so this only fails
        // on allocation failure, which we report as an indefinite system at the first key.
        self.cholesky.solve_in_place(&mut self.delta, 1).map_err(|_| self.ordering.keys()[0])
    }

    pub(super) fn check_all_jacobians(
        &self,
        graph: &FactorGraph,
        values: &Values,
        check: JacobianCheck,
    ) -> Result<(), Error> {
        for f in graph.factors() {
            check_jacobians_with(f.as_ref(), values, check)?;
        }
        Ok(())
    }
}

/// Moves the rows of the column-major `m × n` Jacobian that are not all zero (and their errors) to
/// the top, keeping their order, and returns how many there are: a zero row adds nothing to `JᵀJ`
/// or `Jᵀe`, and a hinge (obstacle) factor's rows are zero wherever it is inactive, which on a
/// plan is most of them. `rows` is scratch.
fn drop_zero_rows(m: usize, n: usize, e: &mut [f64], jac: &mut [f64], rows: &mut Vec<usize>) -> usize {
    rows.clear();
    rows.extend((0..m).filter(|&r| (0..n).any(|c| jac[c * m + r] != 0.0)));
    let active = rows.len();
    if active == m || active == 0 {
        return active;
    }
    for (k, &r) in rows.iter().enumerate() {
        e[k] = e[r];
    }
    // each column to stride `active`, in order: a write never passes a read still to come
    for c in 0..n {
        for (k, &r) in rows.iter().enumerate() {
            jac[c * active + k] = jac[c * m + r];
        }
    }
    active
}

pub(super) fn jac_cols(f: &dyn Factor, ordering: &Ordering) -> usize {
    f.keys().iter().map(|k| ordering.position(*k).map_or(0, |p| ordering.dim_at(p))).sum()
}

/// The workspace for `graph` at `values`: the one in `slot` if it fits, else a new one; with the
/// time spent and whether it was reused.
pub(super) fn prepare<'a>(
    slot: &'a mut Option<Workspace>,
    graph: &FactorGraph,
    values: &Values,
) -> Result<(&'a mut Workspace, Duration, bool), Error> {
    if !values.is_finite() {
        return Err(Error::NonFinite("a value of the initial estimate".into()));
    }
    let t = Instant::now();
    let reused = slot.as_ref().is_some_and(|w| w.fits(graph, values));
    if !reused {
        *slot = Some(Workspace::new(graph, values)?);
    }
    let elapsed = t.elapsed();
    let ws = slot.as_mut().ok_or_else(|| Error::InvalidProblem("internal: no workspace".into()))?;
    // the graph may hold other factors of the same shape (a new time step): linearise them afresh
    ws.constants_cached = false;
    Ok((ws, elapsed, reused))
}

#[cfg(test)]
mod tests {
    use super::drop_zero_rows;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    proptest! {
        /// Dropping the zero rows keeps `JᵀJ` and `Jᵀe` (and compacts the rest in order).
        #[test]
        fn dropping_zero_rows_keeps_the_normal_equations(
            (m, n, values, zero) in (1usize..9, 1usize..9).prop_flat_map(|(m, n)| {
                (Just(m), Just(n), proptest::collection::vec(-3.0f64..3.0, m * n + m), proptest::collection::vec(proptest::bool::ANY, m))
            })
        ) {
            let mut jac = values[..m * n].to_vec();
            let mut e = values[m * n..].to_vec();
            for (r, &z) in zero.iter().enumerate() {
                if z {
                    (0..n).for_each(|c| jac[c * m + r] = 0.0);
                }
            }
            let full = DMatrix::from_column_slice(m, n, &jac);
            let (h, g) = (full.transpose() * &full, full.transpose() * DMatrix::from_column_slice(m, 1, &e));
            let mut rows = Vec::new();
            let k = drop_zero_rows(m, n, &mut e, &mut jac, &mut rows);
            prop_assert_eq!(k, zero.iter().filter(|&&z| !z).count());
            let kept = DMatrix::from_column_slice(k, n, &jac[..k * n]);
            let (h2, g2) = (kept.transpose() * &kept, kept.transpose() * DMatrix::from_column_slice(k, 1, &e[..k]));
            prop_assert!((h - h2).abs().max() < 1e-12 && (g - g2).abs().max() < 1e-12);
        }
    }
}
