//! `CustomFactor`: a factor whose error (and Jacobians) a Python function computes, in GTSAM's
//! shape: `error_func(this, values, H)` returns the unwhitened error as a 1-D array; when `H` is a
//! list (not `None`) it sets `H[i]` to `∂e/∂δᵢ` (an `m × dim(key i)` array) for each key. With
//! `numerical=True` it is always called with `H = None` and the Jacobians come from central
//! differences in each variable's tangent space. The `values` it receives hold the factor's own
//! variables. An exception raised inside comes back from the solve as that same exception, with
//! a note naming the factor.

use std::sync::{Arc, Mutex};

use factorgraph::{Error, Factor, Key, Values};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::factors::{Inner, PyFactor};
use crate::noise::PyNoiseModel;
use crate::values::PyValues;

/// Where the first exception a Python function raised during a solve is kept.
#[derive(Clone, Default)]
pub struct Slot(Arc<Mutex<Option<PyErr>>>);

impl Slot {
    fn keep(&self, e: PyErr) {
        if let Ok(mut s) = self.0.lock()
            && s.is_none()
        {
            *s = Some(e);
        }
    }

    /// Raises the kept exception, if any.
    pub fn raise(&self, _py: Python<'_>) -> PyResult<()> {
        match self.0.lock().ok().and_then(|mut s| s.take()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// What a `CustomFactor` object holds beside its keys and noise.
pub struct CustomSpec {
    func: Py<PyAny>,
    numerical: bool,
}

impl CustomSpec {
    /// The library factor for one solve.
    pub fn factor(
        &self,
        py: Python<'_>,
        this: Py<PyAny>,
        keys: Vec<Key>,
        noise: PyNoiseModel,
        slot: Slot,
    ) -> CallFactor {
        CallFactor { this, func: self.func.clone_ref(py), numerical: self.numerical, keys, noise: noise.model, slot }
    }
}

/// A factor evaluated by a Python function (attaching to the interpreter for each call).
pub struct CallFactor {
    this: Py<PyAny>,
    func: Py<PyAny>,
    numerical: bool,
    keys: Vec<Key>,
    noise: factorgraph::NoiseModel,
    slot: Slot,
}

/// An error vector and, when asked for, each key's Jacobian block (column-major).
type Evaluation = (Vec<f64>, Option<Vec<Vec<f64>>>);

/// Central-difference step in each tangent direction.
const STEP: f64 = 1e-6;

impl CallFactor {
    fn describe(&self) -> String {
        let keys: Vec<String> = self.keys.iter().map(|k| k.to_string()).collect();
        format!("CustomFactor on keys [{}]", keys.join(", "))
    }

    /// Calls the function; returns the error and, if asked, each key's Jacobian (column-major).
    fn call(&self, py: Python<'_>, values: &Values, want: bool) -> PyResult<Evaluation> {
        let m = self.noise.dim();
        let vals = Bound::new(py, PyValues(values.clone()))?;
        let h = if want { Some(PyList::new(py, self.keys.iter().map(|_| py.None()))?) } else { None };
        let out = self.func.bind(py).call1((
            self.this.bind(py),
            vals,
            h.as_ref().map_or_else(|| py.None().into_bound(py), |l| l.clone().into_any()),
        ))?;
        let e: crate::convert::VecIn<'_> = out.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "{} returned {}, not a 1-D array of numbers",
                self.describe(),
                out.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        let e = crate::convert::vector("the error", &e)?;
        if e.len() != m {
            return Err(crate::error::bad(
                &format!("the length of the error {} returned", self.describe()),
                e.len(),
                &format!("{{{m}}} (the noise model's dimension)"),
            ));
        }
        let Some(h) = h else { return Ok((e, None)) };
        let mut blocks = Vec::with_capacity(self.keys.len());
        for (i, &k) in self.keys.iter().enumerate() {
            let d = values.dim(k).map_err(crate::error::to_py)?;
            let item = h.get_item(i)?;
            if item.is_none() {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "{} did not set H[{i}] (the Jacobian for key {k})",
                    self.describe()
                )));
            }
            let a: crate::convert::MatIn<'_> = item.extract()?;
            let a = crate::convert::matrix(&format!("H[{i}]"), &a)?;
            if a.shape() != (m, d) {
                return Err(crate::error::bad(
                    &format!("the shape of H[{i}] (key {k})"),
                    format!("{:?}", a.shape()),
                    &format!("{{({m}, {d})}}"),
                ));
            }
            blocks.push(a.as_slice().to_vec());
        }
        Ok((e, Some(blocks)))
    }

    fn numerical_jacobian(&self, py: Python<'_>, values: &Values) -> PyResult<Vec<Vec<f64>>> {
        let mut blocks = Vec::with_capacity(self.keys.len());
        for &k in &self.keys {
            let d = values.dim(k).map_err(crate::error::to_py)?;
            let mut block = Vec::with_capacity(d * self.noise.dim());
            for j in 0..d {
                let mut delta = vec![0.0; d];
                let mut side = |s: f64| -> PyResult<Vec<f64>> {
                    delta[j] = s * STEP;
                    let mut v = values.clone();
                    v.retract_key(k, &delta).map_err(crate::error::to_py)?;
                    Ok(self.call(py, &v, false)?.0)
                };
                let (plus, minus) = (side(1.0)?, side(-1.0)?);
                block.extend(plus.iter().zip(&minus).map(|(p, q)| (p - q) / (2.0 * STEP)));
            }
            blocks.push(block);
        }
        Ok(blocks)
    }

    fn run(&self, py: Python<'_>, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> PyResult<()> {
        let mut own = Values::new();
        for &k in &self.keys {
            own.insert_from(values, k).map_err(crate::error::to_py)?;
        }
        let want = jacobian.is_some() && !self.numerical;
        let (e, blocks) = self.call(py, &own, want)?;
        error.copy_from_slice(&e);
        if let Some(j) = jacobian {
            let blocks = match blocks {
                Some(b) => b,
                None => self.numerical_jacobian(py, &own)?,
            };
            let mut at = 0;
            for b in blocks {
                j[at..at + b.len()].copy_from_slice(&b);
                at += b.len();
            }
        }
        Ok(())
    }
}

impl Factor for CallFactor {
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    fn residual_dim(&self) -> usize {
        self.noise.dim()
    }
    fn noise_model(&self) -> &factorgraph::NoiseModel {
        &self.noise
    }
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
        Python::attach(|py| {
            self.run(py, values, error, jacobian).map_err(|e| {
                let message = format!("{}: {e}", self.describe());
                if let Ok(add) = e.value(py).getattr("add_note") {
                    let _ = add.call1((format!("raised in {}", self.describe()),));
                }
                self.slot.keep(e);
                Error::InvalidProblem(message)
            })
        })
    }
    fn name(&self) -> &'static str {
        "CustomFactor"
    }
}

/// A factor computed by a Python function (GTSAM's `CustomFactor`).
///
///
/// >>> import numpy as np
/// >>> from dgpmp2.factorgraph import CustomFactor, Values, noiseModel
/// >>> def error(this, values, H):
/// ...     x = values.atVector(this.keys()[0])
/// ...     if H is not None:
/// ...         H[0] = np.eye(2)
/// ...     return x - np.array([1.0, 2.0])
/// >>> f = CustomFactor(noiseModel.Unit.Create(2), [0], error)
/// >>> v = Values(); v.insert(0, np.array([1.0, 4.0]))
/// >>> f.error(v)
/// 2.0
///
#[pyclass(module = "dgpmp2.factorgraph", name = "CustomFactor", extends = PyFactor, frozen)]
pub struct PyCustomFactor;

#[pymethods]
impl PyCustomFactor {
    #[new]
    #[pyo3(signature = (noise, keys, error_func, numerical = false))]
    fn new(
        py: Python<'_>,
        noise: PyNoiseModel,
        keys: Vec<u64>,
        error_func: Py<PyAny>,
        numerical: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        if !error_func.bind(py).is_callable() {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "error_func must be callable as error_func(this, values, H)",
            ));
        }
        if keys.is_empty() {
            return Err(crate::error::bad("the number of keys of a CustomFactor", 0, "[1, ∞)"));
        }
        let mut seen = keys.clone();
        seen.sort_unstable();
        if let Some(w) = seen.windows(2).find(|w| w[0] == w[1]) {
            return Err(crate::error::to_py(Error::RepeatedKey(Key(w[0]))));
        }
        let args = PyTuple::new(
            py,
            [
                noise.clone().into_pyobject(py)?.into_any(),
                keys.clone().into_pyobject(py)?.into_any(),
                error_func.bind(py).clone(),
                numerical.into_pyobject(py)?.to_owned().into_any(),
            ],
        )?;
        let base = PyFactor {
            inner: Inner::Custom(CustomSpec { func: error_func, numerical }),
            args: args.unbind(),
            keys: keys.into_iter().map(Key).collect(),
            noise,
        };
        Ok(PyClassInitializer::from(base).add_subclass(PyCustomFactor))
    }
}
