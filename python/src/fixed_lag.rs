//! `BatchFixedLagSmoother` (GTSAM's): the last `lag` seconds of variables optimised together, older
//! ones marginalised into a Gaussian prior.

use factorgraph::fixed_lag::FixedLagSmoother;
use factorgraph::{Key, Pose2, Pose3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::custom::Slot;
use crate::error::{IntoPy, to_py};
use crate::geometry2::PyPose2;
use crate::geometry3::PyPose3;
use crate::graph::PyGraph;
use crate::optimize::PyLmParams;
use crate::values::PyValues;

/// A batch fixed-lag smoother (GTSAM's `BatchFixedLagSmoother(lag)`): `update(new_factors,
/// new_values, timestamps)` with every new variable's timestamp (a dict `{key: seconds}` or
/// GTSAM's list of `(key, seconds)` pairs), then `calculateEstimate()`.
///
/// >>> from dgpmp2.factorgraph import *
/// >>> s = BatchFixedLagSmoother(2.0)
/// >>> for i in range(6):
/// ...     g = NonlinearFactorGraph(); v = Values()
/// ...     if i == 0: g.add(PriorFactorPose2(0, Pose2(), noiseModel.Isotropic.Sigma(3, 0.01)))
/// ...     else: g.add(BetweenFactorPose2(i - 1, i, Pose2(1.0, 0.0, 0.0), noiseModel.Isotropic.Sigma(3, 0.1)))
/// ...     v.insert(i, Pose2(i + 0.1, 0.0, 0.0))
/// ...     _ = s.update(g, v, {i: float(i)})
/// >>> s.calculateEstimate().keys(), round(s.calculateEstimatePose2(5).x(), 6)
/// ([3, 4, 5], 5.0)
#[pyclass(module = "dgpmp2.factorgraph", name = "BatchFixedLagSmoother")]
pub struct PyFixedLag {
    smoother: FixedLagSmoother,
    slot: Slot,
}

#[pymethods]
impl PyFixedLag {
    #[new]
    #[pyo3(signature = (lag = 1.0, params = None))]
    fn new(lag: f64, params: Option<PyLmParams>) -> PyResult<Self> {
        let p = params.map(|p| p.rust()).transpose()?.unwrap_or_default();
        Ok(PyFixedLag { smoother: FixedLagSmoother::new(lag, p).py()?, slot: Slot::default() })
    }

    /// Adds factors and variables with their timestamps, optimises, marginalises what left the
    /// lag; returns `iterations`, `error`, `marginalized` (the keys), `factors` and `variables`.
    #[pyo3(signature = (new_factors = None, new_values = None, timestamps = None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        new_factors: Option<&PyGraph>,
        new_values: Option<&PyValues>,
        timestamps: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut graph = factorgraph::FactorGraph::new();
        if let Some(g) = new_factors {
            for f in &g.factors {
                graph.add_boxed(f.get().build(py, f, &self.slot)).py()?;
            }
        }
        let values = new_values.map_or_else(factorgraph::Values::new, |v| v.0.clone());
        let stamps: Vec<(Key, f64)> = match timestamps {
            None => vec![],
            Some(t) => match t.cast::<PyDict>() {
                Ok(d) => d.iter().map(|(k, v)| Ok((Key(k.extract()?), v.extract()?))).collect::<PyResult<_>>()?,
                Err(_) => t.extract::<Vec<(u64, f64)>>()?.into_iter().map(|(k, v)| (Key(k), v)).collect(),
            },
        };
        let smoother = &mut self.smoother;
        let r = py.detach(|| smoother.update(graph, &values, &stamps));
        self.slot.raise(py)?;
        let r = r.map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("iterations", r.optimization.iterations)?;
        d.set_item("error", r.optimization.final_error)?;
        d.set_item("marginalized", r.marginalized.iter().map(|k| k.0).collect::<Vec<_>>())?;
        d.set_item("factors", r.factors)?;
        d.set_item("variables", r.variables)?;
        Ok(d)
    }

    #[pyo3(name = "calculateEstimate")]
    fn calculate_estimate(&self) -> PyValues {
        PyValues(self.smoother.estimate().clone())
    }

    #[pyo3(name = "calculateEstimatePose2")]
    fn calculate_estimate_pose2(&self, key: u64) -> PyResult<PyPose2> {
        Ok(PyPose2(self.smoother.estimate_of::<Pose2>(Key(key)).py()?))
    }

    #[pyo3(name = "calculateEstimatePose3")]
    fn calculate_estimate_pose3(&self, key: u64) -> PyResult<PyPose3> {
        Ok(PyPose3(self.smoother.estimate_of::<Pose3>(Key(key)).py()?))
    }

    /// The window's variables and their timestamps, oldest first.
    fn timestamps(&self) -> Vec<(u64, f64)> {
        self.smoother.timestamps().into_iter().map(|(k, t)| (k.0, t)).collect()
    }

    /// The marginal covariance of a window variable.
    #[pyo3(name = "marginalCovariance")]
    fn marginal_covariance<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c = self.smoother.marginal_covariance(Key(key)).py()?;
        Ok(crate::convert::mat_out(py, c.nrows(), c.ncols(), c.as_slice()))
    }

    /// The lag, seconds.
    #[pyo3(name = "smootherLag")]
    fn smoother_lag(&self) -> f64 {
        self.smoother.lag_s()
    }
}
