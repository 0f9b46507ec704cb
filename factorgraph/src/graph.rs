//! [`FactorGraph`]: a list of factors, its total error and its linearisation.

use faer::sparse::{SparseColMat, Triplet};

use crate::linear::Ordering;
use crate::{Error, Factor, Key, Values};

/// A nonlinear factor graph: the objective `Σ ρ_i(‖R_i e_i(x)‖)` (`½‖·‖²` without a robust kernel).
///
/// ```
/// use factorgraph::{BetweenFactor, FactorGraph, LevenbergMarquardt, NoiseModel, Pose2, PriorFactor, Values, X};
/// let mut graph = FactorGraph::new();
/// graph.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
/// graph.add(BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 0.1), NoiseModel::isotropic(3, 0.1)?)?)?;
/// let mut initial = Values::new();
/// initial.insert(X(0), Pose2::new(0.1, 0.1, 0.0))?;
/// initial.insert(X(1), Pose2::new(0.8, -0.3, 0.3))?;
/// let result = LevenbergMarquardt::default().optimize(&graph, &initial)?;
/// assert!(result.report.final_error < 1e-12);
/// assert!((result.values.get::<Pose2>(X(1))?.x() - 1.0).abs() < 1e-6);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Default)]
pub struct FactorGraph {
    factors: Vec<Box<dyn Factor>>,
}

/// A graph's whitened linearisation at a point: `A δ ≈ −b` in the least-squares sense, with `A`
/// sparse (columns by [`Ordering`]) and `b` the whitened error (robust-reweighted as GTSAM does).
pub struct LinearizedSystem {
    /// The whitened Jacobian, one row per error component.
    pub jacobian: SparseColMat<usize, f64>,
    /// The whitened error.
    pub rhs: Vec<f64>,
    /// Which columns belong to which variable.
    pub ordering: Ordering,
}

impl std::fmt::Debug for FactorGraph {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut l = f.debug_list();
        for factor in &self.factors {
            let keys: Vec<String> = factor.keys().iter().map(|k| k.to_string()).collect();
            l.entry(&format_args!("{}({})", factor.name(), keys.join(", ")));
        }
        l.finish()
    }
}

impl FactorGraph {
    /// An empty graph.
    pub fn new() -> FactorGraph {
        FactorGraph::default()
    }

    /// Adds a factor; an error if its noise model's dimension differs from its residual's or if it
    /// lists a key twice.
    pub fn add<F: Factor + 'static>(&mut self, factor: F) -> Result<(), Error> {
        self.add_boxed(Box::new(factor))
    }

    /// Adds a boxed factor (see [`add`](FactorGraph::add)).
    pub fn add_boxed(&mut self, factor: Box<dyn Factor>) -> Result<(), Error> {
        if factor.noise_model().dim() != factor.residual_dim() {
            return Err(Error::DimensionMismatch {
                what: format!("noise model of {}", factor.name()),
                expected: factor.residual_dim(),
                found: factor.noise_model().dim(),
            });
        }
        let keys = factor.keys();
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k) {
                return Err(Error::RepeatedKey(*k));
            }
        }
        self.factors.push(factor);
        Ok(())
    }

    /// Keeps the first `len` factors and drops the rest (nothing when `len` is at least
    /// [`len`](FactorGraph::len)): how a caller replaces the factors it added last.
    ///
    /// ```
    /// use factorgraph::{FactorGraph, NoiseModel, PriorFactor, X};
    /// use nalgebra::Vector1;
    /// let mut g = FactorGraph::new();
    /// g.add(PriorFactor::new(X(0), Vector1::new(1.0), NoiseModel::unit(1))?)?;
    /// g.add(PriorFactor::new(X(0), Vector1::new(2.0), NoiseModel::unit(1))?)?;
    /// g.truncate(1);
    /// assert_eq!(g.len(), 1);
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn truncate(&mut self, len: usize) {
        self.factors.truncate(len);
    }

    /// Number of factors.
    pub fn len(&self) -> usize {
        self.factors.len()
    }

    /// Whether the graph has no factor.
    pub fn is_empty(&self) -> bool {
        self.factors.is_empty()
    }

    /// The factors.
    pub fn factors(&self) -> &[Box<dyn Factor>] {
        &self.factors
    }

    /// The factors, moved out (how [`Isam2::update`](crate::isam2::Isam2::update) takes a graph of
    /// new factors).
    pub fn into_factors(self) -> Vec<Box<dyn Factor>> {
        self.factors
    }

    /// Every key any factor touches, ascending.
    pub fn keys(&self) -> Vec<Key> {
        let mut k: Vec<Key> = self.factors.iter().flat_map(|f| f.keys().iter().copied()).collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    /// The total error at `values`: half the sum of squared whitened errors (robust losses where
    /// a factor has a robust kernel), as GTSAM's `NonlinearFactorGraph::error`.
    pub fn error(&self, values: &Values) -> Result<f64, Error> {
        let m = self.factors.iter().map(|f| f.residual_dim()).max().unwrap_or(0);
        let mut e = vec![0.0; m];
        let mut total = 0.0;
        for (i, f) in self.factors.iter().enumerate() {
            total += factor_loss(i, f.as_ref(), values, &mut e[..f.residual_dim()])?;
        }
        finite_total(total)
    }

    /// The whitened sparse linearisation at `values`, variables in ascending key order.
    pub fn linearize(&self, values: &Values) -> Result<LinearizedSystem, Error> {
        let ordering = Ordering::from_keys(&self.keys(), values)?;
        let mut triplets = Vec::new();
        let mut rhs = Vec::new();
        for (i, f) in self.factors.iter().enumerate() {
            let m = f.residual_dim();
            let dims: Vec<usize> = f.keys().iter().map(|k| values.dim(*k)).collect::<Result<_, _>>()?;
            let n: usize = dims.iter().sum();
            let mut e = vec![0.0; m];
            let mut j = vec![0.0; m * n];
            f.evaluate(values, &mut e, Some(&mut j))?;
            check_finite(i, f.as_ref(), &e, &j)?;
            f.noise_model().whiten_system(&mut e, &mut j);
            let row0 = rhs.len();
            let mut c = 0;
            for (k, d) in f.keys().iter().zip(&dims) {
                let off = ordering.offset(*k).ok_or(Error::MissingKey(*k))?;
                for cc in 0..*d {
                    for r in 0..m {
                        let v = j[(c + cc) * m + r];
                        if v != 0.0 {
                            triplets.push(Triplet::new(row0 + r, off + cc, v));
                        }
                    }
                }
                c += d;
            }
            rhs.extend_from_slice(&e);
        }
        let jacobian = SparseColMat::try_new_from_triplets(rhs.len(), ordering.total_dim(), &triplets)
            .map_err(|e| Error::InvalidProblem(format!("sparse Jacobian: {e:?}")))?;
        Ok(LinearizedSystem { jacobian, rhs, ordering })
    }
}

/// The loss of factor `index` at `values`, with `e` as scratch of its residual dimension.
pub(crate) fn factor_loss(index: usize, f: &dyn Factor, values: &Values, e: &mut [f64]) -> Result<f64, Error> {
    f.evaluate(values, e, None)?;
    check_finite(index, f, e, &[])?;
    f.noise_model().whiten(e);
    check_loss(index, f, f.noise_model().loss(e))
}

/// The sum of finite factor losses, unless it overflows.
pub(crate) fn finite_total(total: f64) -> Result<f64, Error> {
    if total.is_finite() {
        Ok(total)
    } else {
        Err(Error::NonFinite("the total error (a sum of finite factor losses that overflows)".into()))
    }
}

/// `loss` if it is finite, else an error naming the factor (a finite error whose whitened square
/// overflows: a huge residual under a small sigma).
pub(crate) fn check_loss(index: usize, f: &dyn Factor, loss: f64) -> Result<f64, Error> {
    if loss.is_finite() {
        return Ok(loss);
    }
    let keys: Vec<String> = f.keys().iter().map(|k| k.to_string()).collect();
    Err(Error::NonFinite(format!("the loss ({loss}) of factor {index} ({} on {})", f.name(), keys.join(", "))))
}

/// An error naming the factor if its error or Jacobian holds NaN or infinity.
pub(crate) fn check_finite(index: usize, f: &dyn Factor, e: &[f64], j: &[f64]) -> Result<(), Error> {
    // one pass without an early exit over a boolean `and` (associative, so it vectorises, where
    // a floating-point sum must keep its order)
    let finite = |v: &[f64]| v.iter().fold(true, |acc, x| acc & x.is_finite());
    if finite(e) & finite(j) {
        return Ok(());
    }
    let keys: Vec<String> = f.keys().iter().map(|k| k.to_string()).collect();
    let what = if e.iter().all(|v| v.is_finite()) { "Jacobian" } else { "error" };
    Err(Error::NonFinite(format!("the {what} of factor {index} ({} on {})", f.name(), keys.join(", "))))
}
