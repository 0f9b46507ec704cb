//! `NonlinearFactorGraph` and the g2o files (`read_g2o`/`write_g2o`, GTSAM's `readG2o` and
//! `writeG2o`, vertex ids as plain integer keys).

use factorgraph::g2o::{Edge2, Edge3, PoseGraph, PoseGraph2, PoseGraph3};
use factorgraph::nalgebra::{Matrix3, Matrix6};
use factorgraph::{FactorGraph, Key, Pose2, Pose3, Values};
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::custom::Slot;
use crate::error::{IntoPy, bad};
use crate::factors::{BetweenFactorPose2, BetweenFactorPose3, PyFactor};
use crate::geometry2::PyPose2;
use crate::geometry3::PyPose3;
use crate::noise::PyNoiseModel;
use crate::values::PyValues;

/// A graph of factors (GTSAM's `NonlinearFactorGraph`).
///
///
/// >>> from dgpmp2.factorgraph import NonlinearFactorGraph, Pose2, PriorFactorPose2, noiseModel
/// >>> g = NonlinearFactorGraph()
/// >>> g.add(PriorFactorPose2(0, Pose2(), noiseModel.Isotropic.Sigma(3, 0.1)))
/// >>> g.size()
/// 1
///
#[pyclass(module = "dgpmp2.factorgraph", name = "NonlinearFactorGraph")]
#[derive(Default)]
pub struct PyGraph {
    pub factors: Vec<Py<PyFactor>>,
}

impl PyGraph {
    /// The library's graph for one solve, and where a Python function's exception is kept.
    pub fn build(&self, py: Python<'_>) -> PyResult<(FactorGraph, Slot)> {
        let slot = Slot::default();
        let mut g = FactorGraph::new();
        for f in &self.factors {
            g.add_boxed(f.get().build(py, f, &slot)).py()?;
        }
        Ok((g, slot))
    }
}

#[pymethods]
impl PyGraph {
    #[new]
    #[pyo3(signature = (factors = None))]
    fn new(factors: Option<Vec<Py<PyFactor>>>) -> Self {
        PyGraph { factors: factors.unwrap_or_default() }
    }

    /// Adds a factor, or every factor of another graph.
    fn add(&mut self, py: Python<'_>, factor: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Ok(g) = factor.extract::<PyRef<'_, PyGraph>>() {
            let more: Vec<Py<PyFactor>> = g.factors.iter().map(|f| f.clone_ref(py)).collect();
            self.factors.extend(more);
            return Ok(());
        }
        self.factors.push(factor.extract()?);
        Ok(())
    }

    fn push_back(&mut self, py: Python<'_>, factor: &Bound<'_, PyAny>) -> PyResult<()> {
        self.add(py, factor)
    }

    fn size(&self) -> usize {
        self.factors.len()
    }

    fn __len__(&self) -> usize {
        self.factors.len()
    }

    fn __getitem__(&self, py: Python<'_>, i: isize) -> PyResult<Py<PyFactor>> {
        let n = self.factors.len() as isize;
        let j = if i < 0 { i + n } else { i };
        if !(0..n).contains(&j) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!("factor index {i} is outside [-{n}, {n})")));
        }
        Ok(self.factors[j as usize].clone_ref(py))
    }

    /// The sum of the factors' errors at `values`.
    fn error(&self, py: Python<'_>, values: &PyValues) -> PyResult<f64> {
        let (g, slot) = self.build(py)?;
        let r = g.error(&values.0);
        slot.raise(py)?;
        r.py()
    }

    /// Every key a factor touches, in increasing order.
    fn keys(&self) -> Vec<u64> {
        let mut k: Vec<u64> =
            self.factors.iter().flat_map(|f| f.get().keys.iter().map(|k| k.0).collect::<Vec<_>>()).collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    fn __repr__(&self) -> String {
        format!("NonlinearFactorGraph({} factors)", self.factors.len())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let list = PyList::new(py, slf.borrow().factors.iter().map(|f| f.clone_ref(py)))?;
        Ok((slf.get_type(), (list,)).into_pyobject(py)?.into_any())
    }
}

/// Reads a g2o file into a graph of between factors (no prior: add one) and the initial values,
/// keyed by the vertex ids; `is3D` is read from the file when not given.
///
/// >>> import os, tempfile
/// >>> from dgpmp2.factorgraph import read_g2o
/// >>> path = os.path.join(tempfile.mkdtemp(), "two.g2o")
/// >>> _ = open(path, "w").write("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n")
/// >>> graph, initial = read_g2o(path)
/// >>> graph.size(), initial.keys()
/// (1, [0, 1])
#[pyfunction]
#[pyo3(signature = (filename, is3D = None))]
#[allow(non_snake_case)]
pub fn read_g2o(py: Python<'_>, filename: &str, is3D: Option<bool>) -> PyResult<(PyGraph, PyValues)> {
    let pg = PoseGraph::read(filename).py()?;
    if let Some(want) = is3D
        && want != matches!(pg, PoseGraph::Spatial(_))
    {
        let found = if want { "SE(2)" } else { "SE(3)" };
        return Err(bad("is3D", want, &format!("{{{}}} for this file ({found} records)", !want)));
    }
    let mut graph = PyGraph::default();
    let mut values = Values::new();
    let information = |m: &[f64], n: usize| {
        let rows: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| m[j * n + i]).collect()).collect();
        rows
    };
    match pg {
        PoseGraph::Planar(g) => {
            for (id, p) in &g.vertices {
                values.insert(Key(*id), *p).py()?;
            }
            let cls = py.get_type::<BetweenFactorPose2>();
            for e in &g.edges {
                let noise = noise_of(py, information(e.information.as_slice(), 3))?;
                graph.factors.push(cls.call1((e.from, e.to, PyPose2(e.measured), noise))?.extract()?);
            }
        }
        PoseGraph::Spatial(g) => {
            for (id, p) in &g.vertices {
                values.insert(Key(*id), *p).py()?;
            }
            let cls = py.get_type::<BetweenFactorPose3>();
            for e in &g.edges {
                let noise = noise_of(py, information(e.information.as_slice(), 6))?;
                graph.factors.push(cls.call1((e.from, e.to, PyPose3(e.measured), noise))?.extract()?);
            }
        }
    }
    Ok((graph, PyValues(values)))
}

fn noise_of(py: Python<'_>, rows: Vec<Vec<f64>>) -> PyResult<Bound<'_, PyAny>> {
    py.get_type::<PyNoiseModel>().call_method1("gaussian_information", (rows,))
}

/// Writes the graph's `BetweenFactorPose2`/`Pose3` factors as edges and the estimate's poses as
/// vertices (GTSAM's `writeG2o`); other factors are not g2o edges and are left out.
///
/// >>> import os, tempfile
/// >>> from dgpmp2.factorgraph import *
/// >>> g = NonlinearFactorGraph([BetweenFactorPose2(0, 1, Pose2(1.0, 0.0, 0.0), noiseModel.Unit.Create(3))])
/// >>> v = Values(); v.insert(0, Pose2()); v.insert(1, Pose2(1.0, 0.0, 0.0))
/// >>> path = os.path.join(tempfile.mkdtemp(), "out.g2o")
/// >>> write_g2o(g, v, path)
/// >>> read_g2o(path)[0].size()
/// 1
#[pyfunction]
pub fn write_g2o(py: Python<'_>, graph: &PyGraph, estimate: &PyValues, filename: &str) -> PyResult<()> {
    let vertex = |k: u64| -> PyResult<u64> {
        if k > factorgraph::g2o::MAX_VERTEX_ID {
            return Err(bad(
                "a key written as a g2o vertex id",
                k,
                &format!("[0, {}]", factorgraph::g2o::MAX_VERTEX_ID),
            ));
        }
        Ok(k)
    };
    let mut g2 = PoseGraph2::default();
    let mut g3 = PoseGraph3::default();
    let mut rekeyed = Values::new();
    for k in estimate.0.keys() {
        if let Ok(p) = estimate.0.get::<Pose2>(k) {
            g2.vertices.push((vertex(k.0)?, *p));
            rekeyed.insert(factorgraph::g2o::vertex_key(k.0), *p).py()?;
        } else if let Ok(p) = estimate.0.get::<Pose3>(k) {
            g3.vertices.push((vertex(k.0)?, *p));
            rekeyed.insert(factorgraph::g2o::vertex_key(k.0), *p).py()?;
        }
    }
    g2.vertices.sort_by_key(|v| v.0);
    g3.vertices.sort_by_key(|v| v.0);
    for obj in &graph.factors {
        let (b, f) = (obj.bind(py), obj.get());
        let args = f.args.bind(py);
        let r = f.noise.sqrt_information();
        let info = r.transpose() * &r;
        if b.is_instance_of::<BetweenFactorPose2>() {
            let measured: PyRef<'_, PyPose2> = args.get_item(2)?.extract()?;
            let information = Matrix3::from_column_slice(info.as_slice());
            g2.edges.push(Edge2 {
                from: vertex(f.keys[0].0)?,
                to: vertex(f.keys[1].0)?,
                measured: measured.0,
                information,
            });
        } else if b.is_instance_of::<BetweenFactorPose3>() {
            let measured: PyRef<'_, PyPose3> = args.get_item(2)?.extract()?;
            let information = Matrix6::from_column_slice(info.as_slice());
            g3.edges.push(Edge3 {
                from: vertex(f.keys[0].0)?,
                to: vertex(f.keys[1].0)?,
                measured: measured.0,
                information,
            });
        }
    }
    let text = if g3.vertices.is_empty() && g3.edges.is_empty() { g2.to_g2o(&rekeyed) } else { g3.to_g2o(&rekeyed) };
    std::fs::write(filename, text).map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{filename}: {e}")))
}
