//! `Values`: the variables of a problem by key, as GTSAM's. A value is a `Pose2`, `Pose3`,
//! `Rot2`, `Rot3`, or a numpy vector (a `Point2` of length 2, a `Point3` of length 3, a `Vector`
//! of any other length).

use factorgraph::nalgebra::{DVector, Vector2, Vector3};
use factorgraph::{Key, Pose2, Pose3, Rot2, Rot3, Values};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::convert::{VecIn, mat_out, vec_out, vector};
use crate::error::IntoPy;
use crate::geometry2::{PyPose2, PyRot2};
use crate::geometry3::{PyPose3, PyRot3};

/// One value as Python passes it.
#[derive(Clone)]
pub enum Value {
    Pose2(Pose2),
    Pose3(Pose3),
    Rot2(Rot2),
    Rot3(Rot3),
    Point2(Vector2<f64>),
    Point3(Vector3<f64>),
    Vector(DVector<f64>),
}

impl Value {
    /// A Python object as a value: one of the geometry classes or a vector.
    pub fn of(v: &Bound<'_, PyAny>) -> PyResult<Value> {
        if let Ok(p) = v.extract::<PyRef<'_, PyPose2>>() {
            return Ok(Value::Pose2(p.0));
        }
        if let Ok(p) = v.extract::<PyRef<'_, PyPose3>>() {
            return Ok(Value::Pose3(p.0));
        }
        if let Ok(r) = v.extract::<PyRef<'_, PyRot2>>() {
            return Ok(Value::Rot2(r.0));
        }
        if let Ok(r) = v.extract::<PyRef<'_, PyRot3>>() {
            return Ok(Value::Rot3(r.0));
        }
        let Ok(a) = v.extract::<VecIn<'_>>() else {
            return Err(PyTypeError::new_err(format!(
                "a value is a Pose2, Pose3, Rot2, Rot3 or a 1-D array of numbers, not a {}",
                v.get_type().name()?
            )));
        };
        let x = vector("the value", &a)?;
        Ok(match x.len() {
            2 => Value::Point2(Vector2::from_column_slice(&x)),
            3 => Value::Point3(Vector3::from_column_slice(&x)),
            _ => Value::Vector(DVector::from_vec(x)),
        })
    }

    fn insert(self, values: &mut Values, key: Key, update: bool) -> PyResult<()> {
        macro_rules! put {
            ($v:expr) => {
                if update { values.update(key, $v) } else { values.insert(key, $v) }
            };
        }
        match self {
            Value::Pose2(p) => put!(p),
            Value::Pose3(p) => put!(p),
            Value::Rot2(r) => put!(r),
            Value::Rot3(r) => put!(r),
            Value::Point2(p) => put!(p),
            Value::Point3(p) => put!(p),
            Value::Vector(v) => put!(v),
        }
        .py()
    }
}

/// The value at `key` as its Python object, whatever its type.
pub fn object_at<'py>(py: Python<'py>, values: &Values, key: Key) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(p) = values.get::<Pose2>(key) {
        return Ok(Bound::new(py, PyPose2(*p))?.into_any());
    }
    if let Ok(p) = values.get::<Pose3>(key) {
        return Ok(Bound::new(py, PyPose3(*p))?.into_any());
    }
    if let Ok(r) = values.get::<Rot2>(key) {
        return Ok(Bound::new(py, PyRot2(*r))?.into_any());
    }
    if let Ok(r) = values.get::<Rot3>(key) {
        return Ok(Bound::new(py, PyRot3(*r))?.into_any());
    }
    if let Ok(p) = values.get::<Vector2<f64>>(key) {
        return Ok(vec_out(py, p.as_slice()).into_any());
    }
    if let Ok(p) = values.get::<Vector3<f64>>(key) {
        return Ok(vec_out(py, p.as_slice()).into_any());
    }
    Ok(vec_out(py, values.get::<DVector<f64>>(key).py()?.as_slice()).into_any())
}

/// Variables by key (GTSAM's `Values`).
///
///
/// >>> from dgpmp2.factorgraph import Pose2, Values, X
/// >>> v = Values()
/// >>> v.insert(X(0), Pose2(1.0, 2.0, 0.5))
/// >>> v.atPose2(X(0)).y()
/// 2.0
///
#[pyclass(module = "dgpmp2.factorgraph", name = "Values", from_py_object)]
#[derive(Clone, Default)]
pub struct PyValues(pub Values);

#[pymethods]
impl PyValues {
    #[new]
    fn new() -> Self {
        PyValues(Values::new())
    }

    /// Adds a variable (an error if the key is taken), or every variable of another `Values`.
    #[pyo3(signature = (key, value = None))]
    fn insert(&mut self, key: &Bound<'_, PyAny>, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        match value {
            Some(v) => Value::of(v)?.insert(&mut self.0, Key(key.extract()?), false),
            None => {
                let other: PyRef<'_, PyValues> = key.extract()?;
                for k in other.0.keys() {
                    self.0.insert_from(&other.0, k).py()?;
                }
                Ok(())
            }
        }
    }

    /// Replaces a variable with a value of the same type.
    fn update(&mut self, key: u64, value: &Bound<'_, PyAny>) -> PyResult<()> {
        Value::of(value)?.insert(&mut self.0, Key(key), true)
    }

    /// Inserts or replaces.
    fn insert_or_assign(&mut self, key: u64, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let update = self.0.contains(Key(key));
        if update {
            self.0.remove(Key(key)).py()?;
        }
        Value::of(value)?.insert(&mut self.0, Key(key), false)
    }

    /// The variable at `key`, as the type it was inserted as.
    fn at<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, PyAny>> {
        object_at(py, &self.0, Key(key))
    }

    #[pyo3(name = "atPose2")]
    fn at_pose2(&self, key: u64) -> PyResult<PyPose2> {
        Ok(PyPose2(*self.0.get::<Pose2>(Key(key)).py()?))
    }

    #[pyo3(name = "atPose3")]
    fn at_pose3(&self, key: u64) -> PyResult<PyPose3> {
        Ok(PyPose3(*self.0.get::<Pose3>(Key(key)).py()?))
    }

    #[pyo3(name = "atRot2")]
    fn at_rot2(&self, key: u64) -> PyResult<PyRot2> {
        Ok(PyRot2(*self.0.get::<Rot2>(Key(key)).py()?))
    }

    #[pyo3(name = "atRot3")]
    fn at_rot3(&self, key: u64) -> PyResult<PyRot3> {
        Ok(PyRot3(*self.0.get::<Rot3>(Key(key)).py()?))
    }

    #[pyo3(name = "atPoint2")]
    fn at_point2<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, self.0.get::<Vector2<f64>>(Key(key)).py()?.as_slice()))
    }

    #[pyo3(name = "atPoint3")]
    fn at_point3<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, self.0.get::<Vector3<f64>>(Key(key)).py()?.as_slice()))
    }

    /// A vector variable of any length (a `Point2` or `Point3` too).
    #[pyo3(name = "atVector")]
    fn at_vector<'py>(&self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = Key(key);
        if self.0.get::<Pose2>(k).is_ok() || self.0.get::<Pose3>(k).is_ok() {
            return Err(self
                .0
                .get::<DVector<f64>>(k)
                .py()
                .err()
                .unwrap_or_else(|| PyTypeError::new_err("not a vector")));
        }
        Ok(object_at(py, &self.0, k)?.cast_into::<PyArray1<f64>>()?)
    }

    fn exists(&self, key: u64) -> bool {
        self.0.contains(Key(key))
    }

    fn __contains__(&self, key: u64) -> bool {
        self.0.contains(Key(key))
    }

    /// Removes a variable.
    fn erase(&mut self, key: u64) -> PyResult<()> {
        self.0.remove(Key(key)).py()
    }

    /// The keys, in increasing order.
    fn keys(&self) -> Vec<u64> {
        let mut k: Vec<u64> = self.0.keys().into_iter().map(|k| k.0).collect();
        k.sort_unstable();
        k
    }

    fn size(&self) -> usize {
        self.0.len()
    }

    fn __len__(&self) -> usize {
        self.0.len()
    }

    fn empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The total tangent dimension.
    fn dim(&self) -> PyResult<usize> {
        self.0.keys().into_iter().map(|k| self.0.dim(k)).sum::<Result<usize, _>>().py()
    }

    fn __repr__(&self) -> String {
        format!("Values({} variables)", self.0.len())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.borrow();
        let items = PyList::empty(py);
        for k in this.keys() {
            items.append((k, object_at(py, &this.0, Key(k))?))?;
        }
        Ok((slf.get_type(), pyo3::types::PyTuple::empty(py), items).into_pyobject(py)?.into_any())
    }

    fn __setstate__(&mut self, items: Vec<(u64, Bound<'_, PyAny>)>) -> PyResult<()> {
        let mut v = Values::new();
        for (k, value) in items {
            Value::of(&value)?.insert(&mut v, Key(k), false)?;
        }
        self.0 = v;
        Ok(())
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }
}

/// The `Pose2` variables as an `N × 3` array of `(x, y, θ)`, in key order (GTSAM's
/// `utilities.extractPose2`).
///
/// >>> from dgpmp2.factorgraph import Pose2, Values, extract_pose2
/// >>> v = Values(); v.insert(1, Pose2(3.0, 4.0, 0.5)); v.insert(0, Pose2())
/// >>> extract_pose2(v).tolist()
/// [[0.0, 0.0, 0.0], [3.0, 4.0, 0.5]]
#[pyfunction]
pub fn extract_pose2<'py>(py: Python<'py>, values: &PyValues) -> Bound<'py, PyArray2<f64>> {
    let mut poses: Vec<(Key, &Pose2)> = values.0.iter_type::<Pose2>().collect();
    poses.sort_unstable_by_key(|(k, _)| *k);
    let data: Vec<f64> = poses.iter().flat_map(|(_, p)| [p.x(), p.y(), p.theta()]).collect();
    // row-major N × 3 is column-major 3 × N: transpose through mat_out's indexing
    let n = poses.len();
    mat_out(py, n, 3, &(0..3 * n).map(|i| data[(i % n) * 3 + i / n]).collect::<Vec<_>>())
}

/// The `Pose3` variables as an `N × 4 × 4` array of homogeneous matrices, in key order.
///
/// >>> from dgpmp2.factorgraph import Pose3, Rot3, Values, extract_pose3
/// >>> v = Values(); v.insert(0, Pose3(Rot3(), [1.0, 2.0, 3.0]))
/// >>> extract_pose3(v)[0, :3, 3].tolist()
/// [1.0, 2.0, 3.0]
#[pyfunction]
pub fn extract_pose3<'py>(py: Python<'py>, values: &PyValues) -> Bound<'py, PyArray3<f64>> {
    let mut poses: Vec<(Key, &Pose3)> = values.0.iter_type::<Pose3>().collect();
    poses.sort_unstable_by_key(|(k, _)| *k);
    Array3::from_shape_fn((poses.len(), 4, 4), |(n, i, j)| {
        let p = poses[n].1;
        match (i, j) {
            (3, 3) => 1.0,
            (3, _) => 0.0,
            (_, 3) => p.translation()[i],
            _ => p.rotation().matrix()[(i, j)],
        }
    })
    .into_pyarray(py)
}
