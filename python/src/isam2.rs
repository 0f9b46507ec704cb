//! `ISAM2` (GTSAM's `gtsam.ISAM2` and `ISAM2Params`): incremental smoothing on the Rust Bayes tree.

use factorgraph::isam2::{FactorId, Isam2, Isam2Optimization, Isam2Params, RelinearizeThreshold};
use factorgraph::{Key, Pose2, Pose3, Values};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::custom::Slot;
use crate::error::{IntoPy, to_py};
use crate::geometry2::PyPose2;
use crate::geometry3::PyPose3;
use crate::graph::PyGraph;
use crate::values::{PyValues, object_at};

/// iSAM2's parameters (GTSAM's `ISAM2Params`: threshold 0.1, skip 10, Gauss-Newton steps).
///
/// >>> from dgpmp2.factorgraph import ISAM2Params
/// >>> p = ISAM2Params()
/// >>> p.setRelinearizeThreshold(0.01); p.relinearizeSkip = 1
/// >>> p.relinearize_threshold, p.relinearizeSkip
/// (0.01, 1)
#[pyclass(module = "dgpmp2.factorgraph", name = "ISAM2Params", get_all, set_all, from_py_object)]
#[derive(Clone)]
pub struct PyIsam2Params {
    /// A variable is relinearised when its delta's largest component passes this.
    pub relinearize_threshold: f64,
    /// Relinearisation is considered every this many updates (GTSAM's `relinearizeSkip`).
    #[pyo3(name = "relinearizeSkip")]
    pub relinearize_skip: usize,
    /// Back-substitution stops where the solution moves less than this.
    pub wildfire_threshold: f64,
    /// Dogleg steps instead of Gauss-Newton ones (GTSAM's `ISAM2DoglegParams`).
    pub dogleg: bool,
    /// Dogleg's first trust radius.
    pub initial_delta: f64,
}

#[pymethods]
impl PyIsam2Params {
    #[new]
    fn new() -> Self {
        let d = Isam2Params::default();
        // GTSAM's default, the library's too (a uniform 0.1)
        let t = match d.relinearize_threshold {
            RelinearizeThreshold::Uniform(t) => t,
            RelinearizeThreshold::PerSymbol(_) => 0.1,
        };
        PyIsam2Params {
            relinearize_threshold: t,
            relinearize_skip: d.relinearize_skip,
            wildfire_threshold: d.wildfire_threshold,
            dogleg: false,
            initial_delta: 1.0,
        }
    }

    #[pyo3(name = "setRelinearizeThreshold")]
    fn set_relinearize_threshold(&mut self, v: f64) {
        self.relinearize_threshold = v;
    }

    #[pyo3(name = "setRelinearizeSkip")]
    fn set_relinearize_skip(&mut self, v: usize) {
        self.relinearize_skip = v;
    }

    /// Dogleg steps with this first trust radius (GTSAM's `setOptimizationParams(ISAM2DoglegParams())`).
    #[pyo3(name = "setDogleg", signature = (initial_delta = 1.0))]
    fn set_dogleg(&mut self, initial_delta: f64) {
        self.dogleg = true;
        self.initial_delta = initial_delta;
    }

    fn __repr__(&self) -> String {
        format!(
            "ISAM2Params(relinearize_threshold={}, relinearizeSkip={}, dogleg={})",
            self.relinearize_threshold, self.relinearize_skip, self.dogleg
        )
    }
}

impl PyIsam2Params {
    fn rust(&self) -> Isam2Params {
        Isam2Params {
            relinearize_threshold: RelinearizeThreshold::Uniform(self.relinearize_threshold),
            relinearize_skip: self.relinearize_skip,
            wildfire_threshold: self.wildfire_threshold,
            optimization: if self.dogleg {
                Isam2Optimization::Dogleg { initial_delta: self.initial_delta }
            } else {
                Isam2Optimization::GaussNewton
            },
        }
    }
}

/// Incremental smoothing (GTSAM's `ISAM2`): `update(new_factors, new_values, remove_factor_indices)`
/// adds factors and variables and removes factors by the indices an earlier update returned.
///
/// >>> from dgpmp2.factorgraph import *
/// >>> isam = ISAM2()
/// >>> g = NonlinearFactorGraph([PriorFactorPose2(0, Pose2(), noiseModel.Isotropic.Sigma(3, 0.1))])
/// >>> v = Values(); v.insert(0, Pose2(0.1, 0.0, 0.0))
/// >>> r = isam.update(g, v)
/// >>> r["new_factors"], round(isam.calculateEstimatePose2(0).x(), 9)
/// ([0], 0.0)
#[pyclass(module = "dgpmp2.factorgraph", name = "ISAM2")]
pub struct PyIsam2 {
    isam: Isam2,
    slot: Slot,
}

#[pymethods]
impl PyIsam2 {
    #[new]
    #[pyo3(signature = (params = None))]
    fn new(params: Option<PyIsam2Params>) -> PyResult<Self> {
        let p = params.unwrap_or_else(PyIsam2Params::new).rust();
        Ok(PyIsam2 { isam: Isam2::new(p).py()?, slot: Slot::default() })
    }

    /// Adds the graph's factors and the new variables, removes factors; returns the update's
    /// report: `new_factors` (their indices), `relinearized`, `eliminated`, `cliques`, `solved`,
    /// and `times` in seconds.
    #[pyo3(signature = (new_factors = None, new_values = None, remove_factor_indices = None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        new_factors: Option<&PyGraph>,
        new_values: Option<&PyValues>,
        remove_factor_indices: Option<Vec<usize>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut graph = factorgraph::FactorGraph::new();
        if let Some(g) = new_factors {
            for f in &g.factors {
                graph.add_boxed(f.get().build(py, f, &self.slot)).py()?;
            }
        }
        let values = new_values.map_or_else(Values::new, |v| v.0.clone());
        let remove: Vec<FactorId> = remove_factor_indices.unwrap_or_default().into_iter().map(FactorId).collect();
        let isam = &mut self.isam;
        let r = py.detach(|| isam.update(graph, &values, &remove));
        self.slot.raise(py)?;
        let r = r.map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("new_factors", r.new_factors.iter().map(|f| f.0).collect::<Vec<_>>())?;
        d.set_item("relinearized", r.relinearized)?;
        d.set_item("eliminated", r.eliminated)?;
        d.set_item("cliques", r.cliques)?;
        d.set_item("solved", r.solved)?;
        let t = PyDict::new(py);
        t.set_item("linearize", r.times.linearize.as_secs_f64())?;
        t.set_item("eliminate", r.times.eliminate.as_secs_f64())?;
        t.set_item("solve", r.times.solve.as_secs_f64())?;
        d.set_item("times", t)?;
        Ok(d)
    }

    /// The current estimate of every variable.
    #[pyo3(name = "calculateEstimate")]
    fn calculate_estimate(&self) -> PyResult<PyValues> {
        Ok(PyValues(self.isam.estimate().py()?))
    }

    /// GTSAM's `calculateBestEstimate` (the same: the tree is solved fully after each update).
    #[pyo3(name = "calculateBestEstimate")]
    fn calculate_best_estimate(&self) -> PyResult<PyValues> {
        self.calculate_estimate()
    }

    #[pyo3(name = "calculateEstimatePose2")]
    fn calculate_estimate_pose2(&self, key: u64) -> PyResult<PyPose2> {
        Ok(PyPose2(self.isam.estimate_of::<Pose2>(Key(key)).py()?))
    }

    #[pyo3(name = "calculateEstimatePose3")]
    fn calculate_estimate_pose3(&self, key: u64) -> PyResult<PyPose3> {
        Ok(PyPose3(self.isam.estimate_of::<Pose3>(Key(key)).py()?))
    }

    /// One variable's estimate, as the type it was inserted as.
    #[pyo3(name = "calculateEstimateOf")]
    fn calculate_estimate_of<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, PyAny>> {
        let mut one = Values::new();
        let k = Key(key);
        let estimate = self.isam.estimate().py()?;
        one.insert_from(&estimate, k).py()?;
        object_at(py, &one, k)
    }

    /// The marginal covariance of one variable, from the tree.
    #[pyo3(name = "marginalCovariance")]
    fn marginal_covariance<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c = self.isam.marginal_covariance(Key(key)).py()?;
        Ok(crate::convert::mat_out(py, c.nrows(), c.ncols(), c.as_slice()))
    }

    /// The variables' linearisation points.
    #[pyo3(name = "getLinearizationPoint")]
    fn get_linearization_point(&self) -> PyValues {
        PyValues(self.isam.linearization_point().clone())
    }

    /// The graph's error at `values` (the current estimate by default).
    #[pyo3(signature = (values = None))]
    fn error(&self, values: Option<&PyValues>) -> PyResult<f64> {
        match values {
            Some(v) => self.isam.error(&v.0).py(),
            None => self.isam.error(&self.isam.estimate().py()?).py(),
        }
    }

    /// Factors held (removed ones not counted).
    fn size(&self) -> usize {
        self.isam.factors().iter().filter(|f| f.is_some()).count()
    }

    /// Cliques in the Bayes tree.
    fn cliques(&self) -> usize {
        self.isam.cliques()
    }
}

/// Registers the iSAM2 classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyIsam2Params>()?;
    m.add_class::<PyIsam2>()?;
    Ok(())
}
