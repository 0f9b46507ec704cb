//! iSAM2: incremental smoothing on the Bayes tree (Kaess, Johannsson, Roberts, Ila, Leonard,
//! Dellaert, "iSAM2: Incremental smoothing and mapping using the Bayes tree", IJRR 31(2), 2012),
//! as GTSAM's `ISAM2`.
//!
//! The graph's linearisation is kept as a Bayes tree. An [`Isam2::update`] adds
//! factors and variables and removes factors; it relinearises only the variables whose delta has
//! moved beyond [`Isam2Params::relinearize_threshold`] (fluid relinearisation, Alg. 5), removes
//! the cliques holding the touched variables and their ancestors, re-eliminates that top in a
//! minimum-degree order with the newly touched variables last (the subtrees below it enter as
//! the factors they passed up), and solves from the root down only as far as the solution moves
//! by more than [`Isam2Params::wildfire_threshold`] (Alg. 7).
//!
//! ```
//! use factorgraph::isam2::{Isam2, Isam2Params};
//! use factorgraph::{BetweenFactor, FactorGraph, NoiseModel, Pose2, PriorFactor, Values, X};
//! let mut isam = Isam2::new(Isam2Params::default())?;
//! let odo = NoiseModel::diagonal(&[0.1, 0.1, 0.05])?;
//! // pose 0 with a prior, then one pose per step
//! let mut graph = FactorGraph::new();
//! graph.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
//! let mut values = Values::new();
//! values.insert(X(0), Pose2::new(0.05, -0.02, 0.01))?;
//! isam.update(graph, &values, &[])?;
//! for i in 1..5 {
//!     let mut graph = FactorGraph::new();
//!     graph.add(BetweenFactor::new(X(i - 1), X(i), Pose2::new(1.0, 0.0, 0.0), odo.clone())?)?;
//!     let mut values = Values::new();
//!     values.insert(X(i), isam.estimate_of::<Pose2>(X(i - 1))?.compose(&Pose2::new(1.1, 0.1, 0.0)))?;
//!     let report = isam.update(graph, &values, &[])?;
//!     assert_eq!(report.new_factors.len(), 1);
//! }
//! assert!((isam.estimate_of::<Pose2>(X(4))?.x() - 4.0).abs() < 1e-3);
//! assert!(isam.marginal_covariance(X(4))?[(0, 0)] > isam.marginal_covariance(X(1))?[(0, 0)]);
//! # Ok::<(), factorgraph::Error>(())
//! ```

mod dogleg;
mod eliminate;
pub mod harness;
mod hessian;
mod ordering;
mod tree;

use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DVector};

use crate::key::KeyMap;
use crate::{Error, Factor, FactorGraph, Key, Values, Variable};
use hessian::Hessian;
use tree::BayesTree;

/// A factor's handle in an [`Isam2`]: what [`Isam2::update`] returns for each factor added and
/// takes to remove one (GTSAM's `FactorIndex`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FactorId(pub usize);

/// When a variable is relinearised: its delta's largest component beyond this.
#[derive(Debug, Clone, PartialEq)]
pub enum RelinearizeThreshold {
    /// One threshold for every tangent component of every variable.
    Uniform(f64),
    /// One threshold per tangent component for the variables of each symbol character (GTSAM's
    /// `FastMap<char, Vector>`: `('x', vec![0.1, 0.1, 0.05])` for `Pose2` poses); a variable
    /// whose character is not listed is relinearised at any change.
    PerSymbol(Vec<(char, Vec<f64>)>),
}

/// The parameters of an [`Isam2`] (GTSAM's `ISAM2Params` with Gauss-Newton steps).
#[derive(Debug, Clone, PartialEq)]
pub struct Isam2Params {
    /// Which variables are relinearised (GTSAM's default 0.1).
    pub relinearize_threshold: RelinearizeThreshold,
    /// Relinearisation is considered at every this many updates (GTSAM's default 10), at least 1.
    pub relinearize_skip: usize,
    /// Back-substitution stops below a clique whose frontals moved by at most this (GTSAM's
    /// default 0.001); 0 solves all that moved at all.
    pub wildfire_threshold: f64,
    /// The step each update takes.
    pub optimization: Isam2Optimization,
}

/// The step an [`Isam2`] update takes from the Bayes tree (GTSAM's `ISAM2GaussNewtonParams` and
/// `ISAM2DoglegParams`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Isam2Optimization {
    /// The Gauss-Newton step: the tree's solution.
    GaussNewton,
    /// Powell's dogleg: the point between the steepest-descent (Cauchy) point and the
    /// Gauss-Newton step within a trust radius, the radius starting at `initial_delta` and adapted
    /// at each update from the whole graph's actual against predicted decrease; a step that would
    /// raise the error is shortened until it does not (GTSAM's `SEARCH_EACH_ITERATION`).
    Dogleg {
        /// The first trust radius (GTSAM's 1), in tangent units.
        initial_delta: f64,
    },
}

impl Default for Isam2Params {
    fn default() -> Self {
        Isam2Params {
            relinearize_threshold: RelinearizeThreshold::Uniform(0.1),
            relinearize_skip: 10,
            wildfire_threshold: 0.001,
            optimization: Isam2Optimization::GaussNewton,
        }
    }
}

impl Isam2Params {
    /// Checks the numbers; the error names the parameter and the allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        let range = |what: &str, v: f64| {
            if v.is_nan() || v < 0.0 {
                Err(Error::OutOfRange { what: what.into(), value: v, allowed: "[0, ∞]".into() })
            } else {
                Ok(())
            }
        };
        match &self.relinearize_threshold {
            RelinearizeThreshold::Uniform(t) => range("relinearize_threshold", *t)?,
            RelinearizeThreshold::PerSymbol(list) => {
                for (c, ts) in list {
                    for t in ts {
                        range(&format!("relinearize_threshold for '{c}'"), *t)?;
                    }
                }
            }
        }
        if self.relinearize_skip == 0 {
            return Err(Error::OutOfRange { what: "relinearize_skip".into(), value: 0.0, allowed: "[1, ∞)".into() });
        }
        if let Isam2Optimization::Dogleg { initial_delta } = self.optimization
            && !(initial_delta > 0.0 && initial_delta.is_finite())
        {
            return Err(Error::OutOfRange {
                what: "optimization Dogleg initial_delta".into(),
                value: initial_delta,
                allowed: "(0, ∞)".into(),
            });
        }
        range("wildfire_threshold", self.wildfire_threshold)
    }

    /// Whether a variable `key` with delta `d` is due for relinearisation.
    fn exceeds(&self, key: Key, d: &DVector<f64>) -> bool {
        match &self.relinearize_threshold {
            RelinearizeThreshold::Uniform(t) => d.amax() >= *t && d.amax() > 0.0,
            RelinearizeThreshold::PerSymbol(list) => match key.chr().and_then(|c| list.iter().find(|(s, _)| *s == c)) {
                Some((_, ts)) => d.iter().enumerate().any(|(i, v)| v.abs() > ts.get(i).copied().unwrap_or(0.0)),
                None => d.amax() > 0.0,
            },
        }
    }
}

/// Wall-clock time of an update's phases.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateTimes {
    /// Relinearising the variables beyond the threshold and linearising the new factors.
    pub linearize: Duration,
    /// Finding the top to re-eliminate, ordering and eliminating it.
    pub eliminate: Duration,
    /// Back-substitution (and with dogleg, choosing the step).
    pub solve: Duration,
}

/// What an [`Isam2::update`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UpdateReport {
    /// The handles of the factors added, in the order given.
    pub new_factors: Vec<FactorId>,
    /// The variables relinearised.
    pub relinearized: usize,
    /// The variables re-eliminated (the top's frontals).
    pub eliminated: usize,
    /// The cliques of the new top.
    pub cliques: usize,
    /// The variables whose delta back-substitution recomputed.
    pub solved: usize,
    /// Time per phase.
    pub times: UpdateTimes,
}

/// An incremental smoother (module docs).
pub struct Isam2 {
    params: Isam2Params,
    factors: Vec<Option<Box<dyn Factor>>>,
    linear: Vec<Option<Hessian>>,
    /// The live factors on each variable.
    var_factors: KeyMap<Vec<usize>>,
    theta: Values,
    /// The Gauss-Newton solution of the tree (kept with partial back-substitution).
    delta: KeyMap<DVector<f64>>,
    /// With dogleg, the step taken (the estimate is `theta ⊕ step`), and the trust radius.
    step: Option<(KeyMap<DVector<f64>>, f64)>,
    dims: KeyMap<usize>,
    tree: BayesTree,
    updates: usize,
}

impl std::fmt::Debug for Isam2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Isam2")
            .field("variables", &self.theta.len())
            .field("factors", &self.factors.iter().flatten().count())
            .field("cliques", &self.tree.len())
            .field("updates", &self.updates)
            .field("params", &self.params)
            .finish()
    }
}

impl Isam2 {
    /// An empty smoother; the parameters are checked.
    pub fn new(params: Isam2Params) -> Result<Isam2, Error> {
        params.validate()?;
        let step = match params.optimization {
            Isam2Optimization::GaussNewton => None,
            Isam2Optimization::Dogleg { initial_delta } => Some((KeyMap::default(), initial_delta)),
        };
        Ok(Isam2 {
            params,
            factors: Vec::new(),
            linear: Vec::new(),
            var_factors: KeyMap::default(),
            theta: Values::new(),
            delta: KeyMap::default(),
            step,
            dims: KeyMap::default(),
            tree: BayesTree::default(),
            updates: 0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Isam2Params {
        &self.params
    }

    /// Adds `new_factors` and the variables `new_values` (their initial estimates; each key must
    /// be new), removes the factors `remove`, and updates the estimate (module docs). On an error
    /// nothing changes: a key missing from both the smoother and `new_values`, a key given
    /// twice, an unknown or removed factor id, a non-finite linearisation, or a variable left
    /// without a constraint (named, as GTSAM's `IndeterminantLinearSystemException` is not).
    pub fn update(
        &mut self,
        new_factors: FactorGraph,
        new_values: &Values,
        remove: &[FactorId],
    ) -> Result<UpdateReport, Error> {
        let t0 = Instant::now();
        let new_factors = new_factors.into_factors();
        self.check_input(&new_factors, new_values, remove)?;
        // fluid relinearisation (Alg. 5): the variables whose delta moved beyond the threshold
        self.updates += 1;
        let relin: Vec<Key> = if self.updates.is_multiple_of(self.params.relinearize_skip) {
            let mut r: Vec<Key> =
                self.current().iter().filter(|(k, d)| self.params.exceeds(**k, d)).map(|(k, _)| *k).collect();
            r.sort_unstable();
            r
        } else {
            Vec::new()
        };
        let old_deltas: Vec<DVector<f64>> = relin.iter().map(|k| self.current()[k].clone()).collect();
        for (k, d) in relin.iter().zip(&old_deltas) {
            self.theta.retract_key(*k, d.as_slice())?;
        }
        let new_keys = new_values.keys();
        for k in &new_keys {
            self.theta.insert_from(new_values, *k)?;
        }
        let staged = self.stage(&new_factors, &relin, &new_keys, remove, t0);
        match staged {
            Ok(report) => {
                let first = self.factors.len();
                let ids = (first..first + new_factors.len()).map(FactorId).collect();
                for (i, f) in new_factors.into_iter().enumerate() {
                    for k in f.keys() {
                        self.var_factors.entry(*k).or_default().push(first + i);
                    }
                    self.factors.push(Some(f));
                }
                let mut times = report.times;
                if self.step.is_some() {
                    // the dogleg step weighs the whole graph's error: after the new factors are in
                    let t = Instant::now();
                    self.take_dogleg_step();
                    times.solve += t.elapsed();
                }
                Ok(UpdateReport { new_factors: ids, times, ..report })
            }
            Err(e) => {
                for k in &new_keys {
                    self.theta.remove(*k)?;
                }
                for (k, d) in relin.iter().zip(&old_deltas) {
                    self.theta.retract_key(*k, (-d).as_slice())?;
                }
                Err(e)
            }
        }
    }

    /// Checks an update's input before anything changes.
    fn check_input(
        &self,
        new_factors: &[Box<dyn Factor>],
        new_values: &Values,
        remove: &[FactorId],
    ) -> Result<(), Error> {
        for k in new_values.keys() {
            if self.theta.contains(k) {
                return Err(Error::DuplicateKey(k));
            }
        }
        for f in new_factors {
            for k in f.keys() {
                if !self.theta.contains(*k) && !new_values.contains(*k) {
                    return Err(Error::MissingKey(*k));
                }
            }
        }
        for (i, id) in remove.iter().enumerate() {
            if self.factors.get(id.0).is_none_or(|f| f.is_none()) || remove[..i].contains(id) {
                return Err(Error::InvalidProblem(format!(
                    "factor {} cannot be removed: it is not in the smoother (ids 0..{}, each once)",
                    id.0,
                    self.factors.len()
                )));
            }
        }
        Ok(())
    }

    /// The rest of an update once `theta` holds the relinearised and the new variables: new and
    /// relinearised linearisations, the top re-eliminated, back-substitution. Everything it
    /// changes it changes only once nothing can fail any more.
    fn stage(
        &mut self,
        new_factors: &[Box<dyn Factor>],
        relin: &[Key],
        new_keys: &[Key],
        remove: &[FactorId],
        t0: Instant,
    ) -> Result<UpdateReport, Error> {
        let first_new = self.factors.len();
        let removed_ids: Vec<usize> = remove.iter().map(|id| id.0).collect();
        let is_removed = |i: usize| removed_ids.contains(&i);
        // linearisations: the new factors, and every live factor on a relinearised variable
        let mut fresh: Vec<(usize, Hessian)> = Vec::new();
        for (i, f) in new_factors.iter().enumerate() {
            fresh.push((first_new + i, Hessian::linearize(first_new + i, f.as_ref(), &self.theta)?));
        }
        let relin_set: KeyMap<()> = relin.iter().map(|k| (*k, ())).collect();
        let mut relin_factors: Vec<usize> =
            relin.iter().flat_map(|k| self.var_factors.get(k).into_iter().flatten().copied()).collect();
        relin_factors.sort_unstable();
        relin_factors.dedup();
        for &i in relin_factors.iter().filter(|i| !is_removed(**i)) {
            let f = self.factors[i].as_deref().expect("live factor"); // ok: var_factors lists live ones
            fresh.push((i, Hessian::linearize(i, f, &self.theta)?));
        }
        let t1 = Instant::now();
        // the marked variables (Alg. 3 line 1): the new factors', the relinearised, the removed
        // factors'
        let mut marked: Vec<Key> = new_factors.iter().flat_map(|f| f.keys().iter().copied()).collect();
        marked.extend_from_slice(relin);
        for &i in &removed_ids {
            marked.extend(self.factors[i].as_ref().map(|f| f.keys().to_vec()).unwrap_or_default());
        }
        marked.sort_unstable();
        marked.dedup();
        let (top, orphans) = self.tree.top(&marked, &relin_set);
        let mut affected: Vec<Key> =
            (0..top.len()).filter(|&id| top[id]).flat_map(|id| self.tree.get(id).frontals.iter().copied()).collect();
        affected.extend(new_keys.iter().filter(|k| !self.tree.of_key.contains_key(k)));
        affected.sort_unstable();
        affected.dedup();
        let in_top: KeyMap<()> = affected.iter().map(|k| (*k, ())).collect();
        // the factors to eliminate: those wholly on the top's variables (the others are in the
        // orphans' cached factors), at their newest linearisation
        let fresh_index: std::collections::HashMap<usize, usize> =
            fresh.iter().enumerate().map(|(j, (i, _))| (*i, j)).collect();
        let mut ids: Vec<usize> = affected
            .iter()
            .flat_map(|k| self.var_factors.get(k).into_iter().flatten().copied())
            .chain(first_new..first_new + new_factors.len())
            .filter(|i| !is_removed(*i))
            .collect();
        ids.sort_unstable();
        ids.dedup();
        let mut gathered = Vec::with_capacity(ids.len());
        let mut structure: Vec<Vec<Key>> = Vec::with_capacity(ids.len() + orphans.len());
        for i in ids {
            let h = match fresh_index.get(&i) {
                Some(&j) => &fresh[j].1,
                None => self.linear[i].as_ref().expect("a live factor is linearised"), // ok: kept with it
            };
            if h.keys.iter().all(|k| in_top.contains_key(k)) {
                structure.push(h.keys.clone());
                gathered.push(h);
            }
        }
        let orphan_factors: Vec<(usize, &Hessian)> = orphans
            .iter()
            .map(|&o| (o, self.tree.get(o).cached.as_ref().expect("an orphan has a parent, so a cached factor"))) // ok: not a root
            .collect();
        structure.extend(orphan_factors.iter().map(|(_, h)| h.keys.clone()));
        let last: KeyMap<()> = new_factors
            .iter()
            .flat_map(|f| f.keys().iter().copied())
            .filter(|k| in_top.contains_key(k))
            .map(|k| (k, ()))
            .collect();
        let order = ordering::constrained_min_degree(&affected, &structure, &last);
        let mut dims = KeyMap::default();
        for k in &affected {
            dims.insert(*k, self.theta.dim(*k)?);
        }
        let new_top = eliminate::eliminate(&order, &dims, &gathered, &orphan_factors)?;
        let t2 = Instant::now();
        // nothing fails from here: commit
        let cliques = new_top.cliques.len();
        for &i in &removed_ids {
            if let Some(f) = self.factors[i].take() {
                for k in f.keys() {
                    if let Some(list) = self.var_factors.get_mut(k) {
                        list.retain(|&j| j != i);
                    }
                }
            }
            self.linear[i] = None;
        }
        self.linear.resize_with(first_new + new_factors.len(), || None);
        for (i, h) in fresh {
            self.linear[i] = Some(h);
        }
        for k in new_keys {
            self.dims.insert(*k, self.theta.dim(*k)?);
        }
        for k in relin.iter().chain(new_keys) {
            let zero = DVector::zeros(self.dims[k]);
            if let Some((step, _)) = &mut self.step {
                step.insert(*k, zero.clone());
            }
            self.delta.insert(*k, zero);
        }
        let new_ids = self.tree.replace_top(&top, new_top);
        let mut is_fresh = vec![false; new_ids.iter().max().map_or(0, |m| m + 1)];
        for id in new_ids {
            is_fresh[id] = true;
        }
        let solved = self.tree.solve(&is_fresh, self.params.wildfire_threshold, &mut self.delta);
        let t3 = Instant::now();
        Ok(UpdateReport {
            new_factors: Vec::new(),
            relinearized: relin.len(),
            eliminated: affected.len(),
            cliques,
            solved,
            times: UpdateTimes { linearize: t1 - t0, eliminate: t2 - t1, solve: t3 - t2 },
        })
    }

    /// The current estimate of every variable: the linearisation point moved by the delta
    /// (GTSAM's `calculateEstimate`).
    pub fn estimate(&self) -> Result<Values, Error> {
        let mut v = self.theta.clone();
        for (k, d) in self.current() {
            v.retract_key(*k, d.as_slice())?;
        }
        Ok(v)
    }

    /// The current estimate of one variable.
    pub fn estimate_of<T: Variable>(&self, key: Key) -> Result<T, Error> {
        let x = self.theta.get::<T>(key)?;
        Ok(match self.current().get(&key) {
            Some(d) => x.retract(d.as_slice()),
            None => x.clone(),
        })
    }

    /// The point the factors are linearised at (GTSAM's `getLinearizationPoint`).
    pub fn linearization_point(&self) -> &Values {
        &self.theta
    }

    /// The delta of `key` from its linearisation point (GTSAM's `getDelta`): the Gauss-Newton
    /// solution, or with dogleg the step taken.
    pub fn delta(&self, key: Key) -> Result<&DVector<f64>, Error> {
        self.current().get(&key).ok_or(Error::MissingKey(key))
    }

    /// With dogleg, the trust radius the next update starts from.
    pub fn trust_radius(&self) -> Option<f64> {
        self.step.as_ref().map(|(_, r)| *r)
    }

    /// The estimate's offset from the linearisation point, per variable.
    fn current(&self) -> &KeyMap<DVector<f64>> {
        self.step.as_ref().map_or(&self.delta, |(s, _)| s)
    }

    /// The marginal covariance of `key` in its tangent space at the linearisation point, from the
    /// Bayes tree (solved along the path from its clique to the root).
    pub fn marginal_covariance(&self, key: Key) -> Result<DMatrix<f64>, Error> {
        let d = *self.dims.get(&key).ok_or(Error::MissingKey(key))?;
        self.tree.marginal(key, d).ok_or(Error::IndefiniteSystem { key })
    }

    /// The live factors, by id (`None` where removed).
    pub fn factors(&self) -> &[Option<Box<dyn Factor>>] {
        &self.factors
    }

    /// The live factors as a graph's total error at `values` (for a check against a batch solve).
    pub fn error(&self, values: &Values) -> Result<f64, Error> {
        let mut total = 0.0;
        for (i, f) in self.factors.iter().enumerate() {
            if let Some(f) = f {
                let mut e = vec![0.0; f.residual_dim()];
                total += crate::graph::factor_loss(i, f.as_ref(), values, &mut e)?;
            }
        }
        crate::graph::finite_total(total)
    }

    /// Number of cliques in the Bayes tree.
    pub fn cliques(&self) -> usize {
        self.tree.len()
    }
}
