//! A batch fixed-lag smoother (GTSAM's `BatchFixedLagSmoother`): the variables of the last `lag`
//! seconds are optimised together; older ones are marginalised out, leaving a Gaussian prior on
//! the variables they were connected to.
//!
//! Each [`FixedLagSmoother::update`] adds factors and variables (each variable with its
//! timestamp), optimises the window with Levenberg-Marquardt from the current estimate, then
//! marginalises every variable older than the newest timestamp minus the lag: the factors touching
//! them are linearised at the estimate, the marginalised variables eliminated by a Schur complement,
//! and the result is one [`LinearizedPrior`] on the variables that remain (the separator), as
//! GTSAM's `LinearContainerFactor`. On a linear-Gaussian problem the window's estimate is then the
//! full batch solution, exactly; on a nonlinear one the old part stays linearised where it was
//! marginalised.
//!
//! ```
//! use factorgraph::fixed_lag::FixedLagSmoother;
//! use factorgraph::{BetweenFactor, FactorGraph, NoiseModel, Pose2, PriorFactor, Values, X};
//! let mut smoother = FixedLagSmoother::new(3.0, Default::default())?;
//! let odo = NoiseModel::diagonal(&[0.1, 0.1, 0.05])?;
//! for i in 0..10u64 {
//!     let mut graph = FactorGraph::new();
//!     let mut values = Values::new();
//!     if i == 0 {
//!         graph.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
//!         values.insert(X(0), Pose2::identity())?;
//!     } else {
//!         graph.add(BetweenFactor::new(X(i - 1), X(i), Pose2::new(1.0, 0.0, 0.0), odo.clone())?)?;
//!         values.insert(X(i), Pose2::new(i as f64 + 0.2, 0.1, 0.0))?;
//!     }
//!     let report = smoother.update(graph, &values, &[(X(i), i as f64)])?;
//!     assert!(report.variables <= 4); // the lag keeps four poses at most
//! }
//! assert!((smoother.estimate_of::<Pose2>(X(9))?.x() - 9.0).abs() < 1e-6);
//! assert!(!smoother.estimate().contains(X(5)));
//! # Ok::<(), factorgraph::Error>(())
//! ```

mod prior;

use nalgebra::{DMatrix, DVector};

pub use prior::LinearizedPrior;

use crate::key::KeyMap;
use crate::{
    Error, Factor, FactorGraph, Key, LevenbergMarquardt, LevenbergMarquardtParams, Marginals, Values, Variable,
};

/// What an update did.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedLagReport {
    /// The window's optimisation.
    pub optimization: crate::OptimizationReport,
    /// The variables marginalised out after it, oldest first.
    pub marginalized: Vec<Key>,
    /// Factors in the window afterwards (the separator's prior included).
    pub factors: usize,
    /// Variables in the window afterwards.
    pub variables: usize,
}

/// A batch fixed-lag smoother (see the module).
pub struct FixedLagSmoother {
    lag_s: f64,
    params: LevenbergMarquardtParams,
    graph: FactorGraph,
    values: Values,
    stamps: KeyMap<f64>,
}

impl std::fmt::Debug for FixedLagSmoother {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FixedLagSmoother")
            .field("lag_s", &self.lag_s)
            .field("factors", &self.graph.len())
            .field("variables", &self.values.len())
            .finish()
    }
}

impl FixedLagSmoother {
    /// A smoother keeping `lag_s` seconds (finite, > 0) of variables, optimising with `params`.
    pub fn new(lag_s: f64, params: LevenbergMarquardtParams) -> Result<FixedLagSmoother, Error> {
        if !(lag_s.is_finite() && lag_s > 0.0) {
            return Err(Error::OutOfRange { what: "lag_s".into(), value: lag_s, allowed: "(0, ∞) seconds".into() });
        }
        params.validate()?;
        Ok(FixedLagSmoother {
            lag_s,
            params,
            graph: FactorGraph::new(),
            values: Values::new(),
            stamps: KeyMap::default(),
        })
    }

    /// Adds `new_factors` and `new_values` (every new variable with its timestamp in
    /// `timestamps`, seconds; a timestamp may also move a variable already held), optimises the
    /// window and marginalises what fell out of the lag. An error changes nothing.
    pub fn update(
        &mut self,
        new_factors: FactorGraph,
        new_values: &Values,
        timestamps: &[(Key, f64)],
    ) -> Result<FixedLagReport, Error> {
        self.check(&new_factors, new_values, timestamps)?;
        let mut values = self.values.clone();
        for k in new_values.keys() {
            values.insert_from(new_values, k)?;
        }
        let mut factors = std::mem::take(&mut self.graph).into_factors();
        let old = factors.len();
        factors.extend(new_factors.into_factors());
        let mut graph = FactorGraph::new();
        for f in factors {
            graph.add_boxed(f)?;
        }
        let solution = match LevenbergMarquardt::new(self.params).optimize(&graph, &values) {
            Ok(s) => s,
            Err(e) => {
                // nothing changes: the window keeps its factors
                let mut kept = graph.into_factors();
                kept.truncate(old);
                for f in kept {
                    self.graph.add_boxed(f)?;
                }
                return Err(e);
            }
        };
        for &(k, t) in timestamps {
            self.stamps.insert(k, t);
        }
        self.values = solution.values;
        self.graph = graph;
        let marginalized = self.marginalize_old()?;
        Ok(FixedLagReport {
            optimization: solution.report,
            marginalized,
            factors: self.graph.len(),
            variables: self.values.len(),
        })
    }

    /// Every new variable has a finite timestamp, no factor touches a variable that is neither
    /// held nor new (a marginalised one, say), and new variables are new.
    fn check(&self, new_factors: &FactorGraph, new_values: &Values, timestamps: &[(Key, f64)]) -> Result<(), Error> {
        for &(k, t) in timestamps {
            if !t.is_finite() {
                return Err(Error::NonFinite(format!("the timestamp of {k}")));
            }
            if !new_values.contains(k) && !self.values.contains(k) {
                return Err(Error::MissingKey(k));
            }
        }
        for k in new_values.keys() {
            if self.values.contains(k) {
                return Err(Error::DuplicateKey(k));
            }
            if !timestamps.iter().any(|(s, _)| *s == k) {
                return Err(Error::InvalidProblem(format!("variable {k} is new but has no timestamp")));
            }
        }
        for f in new_factors.factors() {
            if let Some(&k) = f.keys().iter().find(|&&k| !self.values.contains(k) && !new_values.contains(k)) {
                return Err(Error::InvalidProblem(format!(
                    "a {} touches variable {k}, which is not in the window (marginalised, or never added)",
                    f.name()
                )));
            }
        }
        Ok(())
    }

    /// Marginalises the variables older than the newest timestamp minus the lag.
    fn marginalize_old(&mut self) -> Result<Vec<Key>, Error> {
        let newest = self.stamps.values().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut old: Vec<(f64, Key)> =
            self.stamps.iter().filter(|(_, t)| **t < newest - self.lag_s).map(|(k, t)| (*t, *k)).collect();
        if old.is_empty() {
            return Ok(vec![]);
        }
        old.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let gone: Vec<Key> = old.into_iter().map(|(_, k)| k).collect();
        let (touching, kept): (Vec<_>, Vec<_>) = std::mem::take(&mut self.graph)
            .into_factors()
            .into_iter()
            .partition(|f| f.keys().iter().any(|k| gone.contains(k)));
        let prior = marginal_prior(&touching, &self.values, &gone)?;
        for f in kept {
            self.graph.add_boxed(f)?;
        }
        if let Some(p) = prior {
            self.graph.add(p)?;
        }
        for k in &gone {
            self.values.remove(*k)?;
            self.stamps.remove(k);
        }
        Ok(gone)
    }

    /// The current estimate of the window's variables.
    pub fn estimate(&self) -> &Values {
        &self.values
    }

    /// One variable's current estimate.
    pub fn estimate_of<T: Variable>(&self, key: Key) -> Result<T, Error> {
        self.values.get::<T>(key).cloned()
    }

    /// The window's variables and their timestamps, oldest first.
    pub fn timestamps(&self) -> Vec<(Key, f64)> {
        let mut v: Vec<(Key, f64)> = self.stamps.iter().map(|(k, t)| (*k, *t)).collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        v
    }

    /// The marginal covariance of a window variable (the separator's prior included).
    pub fn marginal_covariance(&self, key: Key) -> Result<DMatrix<f64>, Error> {
        Marginals::new(&self.graph, &self.values)?.covariance(key)
    }

    /// The window's factors.
    pub fn graph(&self) -> &FactorGraph {
        &self.graph
    }

    /// The lag, seconds.
    pub fn lag_s(&self) -> f64 {
        self.lag_s
    }
}

/// The Gaussian prior on the separator that marginalising `gone` out of `factors` (linearised at
/// `values`) leaves, `None` when no variable remains connected.
fn marginal_prior(
    factors: &[Box<dyn Factor>],
    values: &Values,
    gone: &[Key],
) -> Result<Option<LinearizedPrior>, Error> {
    // the columns: the marginalised variables first, then the separator, each in first-seen order
    let mut order: Vec<Key> = gone.to_vec();
    let mut separator: Vec<Key> = vec![];
    for f in factors {
        for &k in f.keys() {
            if !order.contains(&k) && !separator.contains(&k) {
                separator.push(k);
            }
        }
    }
    order.extend(separator.iter().copied());
    let dims: Vec<usize> = order.iter().map(|&k| values.dim(k)).collect::<Result<_, _>>()?;
    let offsets: Vec<usize> = dims.iter().scan(0, |s, d| Some(std::mem::replace(s, *s + d))).collect();
    let n: usize = dims.iter().sum();
    let m_gone: usize = dims[..gone.len()].iter().sum();
    let (mut h, mut g) = (DMatrix::<f64>::zeros(n, n), DVector::<f64>::zeros(n));
    for f in factors {
        let rows = f.residual_dim();
        let kd: Vec<(usize, usize)> = f
            .keys()
            .iter()
            .map(|k| {
                let i = order.iter().position(|o| o == k).unwrap_or(0);
                (offsets[i], dims[i])
            })
            .collect();
        let cols: usize = kd.iter().map(|(_, d)| d).sum();
        let (mut e, mut j) = (vec![0.0; rows], vec![0.0; rows * cols]);
        f.evaluate(values, &mut e, Some(&mut j))?;
        f.noise_model().whiten_system(&mut e, &mut j);
        let jm = DMatrix::from_column_slice(rows, cols, &j);
        let ev = DVector::from_column_slice(&e);
        let (mut ca, mut placed) = (0, Vec::with_capacity(kd.len()));
        for &(off, d) in &kd {
            placed.push((off, ca, d));
            ca += d;
        }
        for &(oa, ca, da) in &placed {
            let ja = jm.columns(ca, da);
            let mut ga = g.rows_mut(oa, da);
            ga += ja.transpose() * &ev;
            for &(ob, cb, db) in &placed {
                let mut hab = h.view_mut((oa, ob), (da, db));
                hab += ja.transpose() * jm.columns(cb, db);
            }
        }
    }
    if separator.is_empty() {
        return Ok(None);
    }
    // Schur complement onto the separator: Λ = H_SS − H_SM H_MM⁻¹ H_MS, b = g_S − H_SM H_MM⁻¹ g_M
    let h_mm = h.view((0, 0), (m_gone, m_gone)).into_owned();
    let chol = h_mm.cholesky().ok_or_else(|| Error::IndefiniteSystem { key: gone[0] })?;
    let h_ms = h.view((0, m_gone), (m_gone, n - m_gone)).into_owned();
    let g_m = g.rows(0, m_gone).into_owned();
    let lambda = h.view((m_gone, m_gone), (n - m_gone, n - m_gone)) - h_ms.transpose() * chol.solve(&h_ms);
    let b = g.rows(m_gone, n - m_gone) - h_ms.transpose() * chol.solve(&g_m);
    let lambda = (&lambda + lambda.transpose()) * 0.5;
    let mut anchor = Values::new();
    for &k in &separator {
        anchor.insert_from(values, k)?;
    }
    LinearizedPrior::from_information(separator, anchor, &lambda, &b).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BetweenFactor, GaussNewton, NoiseModel, PriorFactor, X};
    use nalgebra::Vector2;

    /// Marginalised at a point far from the optimum, a linear problem's prior still gives the
    /// remaining variables their exact optimum: its linear term carries the gradient.
    #[test]
    fn the_prior_is_exact_away_from_the_optimum() -> Result<(), Error> {
        let mut factors: Vec<Box<dyn Factor>> = vec![
            Box::new(PriorFactor::new(X(0), Vector2::new(1.0, -2.0), NoiseModel::diagonal(&[0.5, 0.2])?)?),
            Box::new(BetweenFactor::new(X(0), X(1), Vector2::new(1.0, 0.5), NoiseModel::isotropic(2, 0.3)?)?),
            Box::new(BetweenFactor::new(X(0), X(2), Vector2::new(2.0, 0.0), NoiseModel::isotropic(2, 0.7)?)?),
            Box::new(BetweenFactor::new(X(1), X(2), Vector2::new(0.9, -0.4), NoiseModel::isotropic(2, 0.4)?)?),
        ];
        let mut far = Values::new();
        for (i, p) in [(0, [5.0, 5.0]), (1, [-3.0, 4.0]), (2, [7.0, -6.0])] {
            far.insert(X(i), Vector2::new(p[0], p[1]))?;
        }
        let mut full = FactorGraph::new();
        let touching: Vec<Box<dyn Factor>> = factors.drain(..3).collect();
        let prior = marginal_prior(&touching, &far, &[X(0)])?.expect("x1 and x2 remain");
        let mut reduced = FactorGraph::new();
        reduced.add(prior)?;
        for f in factors {
            reduced.add_boxed(f)?;
        }
        for f in touching {
            full.add_boxed(f)?;
        }
        full.add(BetweenFactor::new(X(1), X(2), Vector2::new(0.9, -0.4), NoiseModel::isotropic(2, 0.4)?)?)?;
        let all = GaussNewton::default().optimize(&full, &far)?;
        let mut rest = Values::new();
        rest.insert_from(&far, X(1))?;
        rest.insert_from(&far, X(2))?;
        let part = GaussNewton::default().optimize(&reduced, &rest)?;
        for k in [X(1), X(2)] {
            let (a, b) = (part.values.get::<Vector2<f64>>(k)?, all.values.get::<Vector2<f64>>(k)?);
            assert!((a - b).amax() < 1e-9, "{k}: {a:?} against {b:?}");
        }
        Ok(())
    }
}
