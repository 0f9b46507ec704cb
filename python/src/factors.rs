//! Factors: the base class `NonlinearFactor`, the built-in measurements in GTSAM's class names
//! (`PriorFactorPose2`, `BetweenFactorPose3`, `BearingRangeFactor2D`, `GPSFactor`, ...), and
//! `CustomFactor` (Python functions, see `custom.rs`).

use std::sync::Arc;

use factorgraph::nalgebra::{DVector, Vector2, Vector3};
use factorgraph::sensors::{BearingRange2, BearingRange3, Position2, Position3};
use factorgraph::{BetweenFactor, Error, Factor, Factor1, Factor2, FactorGraph, Key, PriorFactor, Values};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{VecIn, dvec_out, fixed};
use crate::custom::CustomSpec;
use crate::error::IntoPy;
use crate::geometry2::{PyPose2, PyRot2};
use crate::geometry3::{PyPose3, PyRot3};
use crate::noise::PyNoiseModel;
use crate::values::PyValues;

/// A built factor shared between the Python object and the graphs it is added to.
#[derive(Clone)]
pub struct Shared(pub Arc<dyn Factor>);

impl Factor for Shared {
    fn keys(&self) -> &[Key] {
        self.0.keys()
    }
    fn residual_dim(&self) -> usize {
        self.0.residual_dim()
    }
    fn noise_model(&self) -> &factorgraph::NoiseModel {
        self.0.noise_model()
    }
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
        self.0.evaluate(values, error, jacobian)
    }
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn constant_jacobian(&self) -> bool {
        self.0.constant_jacobian()
    }
}

/// What a factor object holds.
pub enum Inner {
    /// A Rust factor.
    Native(Shared),
    /// A Python function's factor, built for each solve.
    Custom(CustomSpec),
}

/// A measurement on some variables (GTSAM's `NonlinearFactor`): the base of every factor class.
///
/// >>> from dgpmp2.factorgraph import *
/// >>> f = BetweenFactorPose2(X(0), X(1), Pose2(1.0, 0.0, 0.0), noiseModel.Isotropic.Sigma(3, 0.5))
/// >>> isinstance(f, NonlinearFactor), f
/// (True, BetweenFactorPose2(x0, x1))
#[pyclass(module = "dgpmp2.factorgraph", name = "NonlinearFactor", subclass, frozen)]
pub struct PyFactor {
    pub inner: Inner,
    /// The constructor's arguments, for pickling and for `write_g2o`.
    pub args: Py<PyTuple>,
    pub keys: Vec<Key>,
    pub noise: PyNoiseModel,
}

impl PyFactor {
    /// The factor as the library's, for one solve (`slot` keeps a Python function's exception).
    pub fn build(&self, py: Python<'_>, this: &Py<PyFactor>, slot: &crate::custom::Slot) -> Box<dyn Factor> {
        match &self.inner {
            Inner::Native(s) => Box::new(s.clone()),
            Inner::Custom(spec) => Box::new(spec.factor(
                py,
                this.clone_ref(py).into_any(),
                self.keys.clone(),
                self.noise.clone(),
                slot.clone(),
            )),
        }
    }

    fn one(slf: &Bound<'_, Self>) -> (FactorGraph, crate::custom::Slot) {
        let py = slf.py();
        let slot = crate::custom::Slot::default();
        let mut g = FactorGraph::new();
        // the keys were checked when the factor was made, so adding cannot fail
        let _ = g.add_boxed(slf.get().build(py, &slf.clone().unbind(), &slot));
        (g, slot)
    }
}

#[pymethods]
impl PyFactor {
    /// The variables' keys, in order.
    fn keys(&self) -> Vec<u64> {
        self.keys.iter().map(|k| k.0).collect()
    }

    fn size(&self) -> usize {
        self.keys.len()
    }

    /// The error's dimension.
    fn dim(&self) -> usize {
        self.noise.model.dim()
    }

    #[pyo3(name = "noiseModel")]
    fn noise_model(&self) -> PyNoiseModel {
        self.noise.clone()
    }

    /// `½ ρ(‖R e(x)‖)` (`½ ‖R e‖²` without a robust kernel) at `values`.
    fn error(slf: &Bound<'_, Self>, values: &PyValues) -> PyResult<f64> {
        let (g, slot) = Self::one(slf);
        let r = g.error(&values.0);
        slot.raise(slf.py())?;
        r.py()
    }

    /// The error `e(x)` before whitening.
    #[pyo3(name = "unwhitenedError")]
    fn unwhitened_error<'py>(slf: &Bound<'py, Self>, values: &PyValues) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (g, slot) = Self::one(slf);
        let mut e = DVector::zeros(slf.get().noise.model.dim());
        let r = g.factors()[0].evaluate(&values.0, e.as_mut_slice(), None);
        slot.raise(slf.py())?;
        r.py()?;
        Ok(dvec_out(slf.py(), &e))
    }

    /// `∂e/∂δ` of each variable at `values` (unwhitened, `dim × dim(key)` each, in key order).
    fn jacobians<'py>(slf: &Bound<'py, Self>, values: &PyValues) -> PyResult<Vec<Bound<'py, numpy::PyArray2<f64>>>> {
        let (g, slot) = Self::one(slf);
        let this = slf.get();
        let m = this.noise.model.dim();
        let dims: Vec<usize> = this.keys.iter().map(|&k| values.0.dim(k)).collect::<Result<_, _>>().py()?;
        let mut e = vec![0.0; m];
        let mut j = vec![0.0; m * dims.iter().sum::<usize>()];
        let r = g.factors()[0].evaluate(&values.0, &mut e, Some(&mut j));
        slot.raise(slf.py())?;
        r.py()?;
        let mut at = 0;
        Ok(dims
            .iter()
            .map(|&d| {
                let block = crate::convert::mat_out(slf.py(), m, d, &j[at * m..(at + d) * m]);
                at += d;
                block
            })
            .collect())
    }

    /// `R e(x)`.
    #[pyo3(name = "whitenedError")]
    fn whitened_error<'py>(slf: &Bound<'py, Self>, values: &PyValues) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (g, slot) = Self::one(slf);
        let mut e = DVector::zeros(slf.get().noise.model.dim());
        let r = g.factors()[0].evaluate(&values.0, e.as_mut_slice(), None);
        slot.raise(slf.py())?;
        r.py()?;
        slf.get().noise.model.whiten(e.as_mut_slice());
        Ok(dvec_out(slf.py(), &e))
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let keys: Vec<String> = slf.get().keys.iter().map(|k| k.to_string()).collect();
        Ok(format!("{}({})", slf.get_type().name()?, keys.join(", ")))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        (slf.get_type(), slf.get().args.bind(slf.py())).into_pyobject(slf.py())
    }
}

/// The base object of a built-in factor.
fn native(py: Python<'_>, factor: impl Factor + 'static, args: Bound<'_, PyTuple>, noise: PyNoiseModel) -> PyFactor {
    let _ = py;
    let keys = factor.keys().to_vec();
    PyFactor { inner: Inner::Native(Shared(Arc::new(factor))), args: args.unbind(), keys, noise }
}

macro_rules! prior_and_between {
    ($prior:ident, $pname:literal, $between:ident, $bname:literal, $arg:ty, $a:literal, $b:literal, $dim:literal, |$v:ident| $value:expr) => {
        #[doc = concat!("A prior on one variable (GTSAM's `", $pname, "`): `", $pname, "(key, prior, noise)`.\n\n",
            ">>> import numpy as np\n>>> from dgpmp2.factorgraph import *\n",
            ">>> f = ", $pname, "(0, ", $a, ", noiseModel.Isotropic.Sigma(", $dim, ", 0.5))\n",
            ">>> v = Values(); v.insert(0, ", $a, ")\n>>> f.error(v)\n0.0\n")]
        #[pyclass(module = "dgpmp2.factorgraph", name = $pname, extends = PyFactor, frozen)]
        pub struct $prior;

        #[pymethods]
        impl $prior {
            #[new]
            fn new(py: Python<'_>, key: u64, prior: $arg, noise: PyNoiseModel) -> PyResult<PyClassInitializer<Self>> {
                let args = (key, prior.clone(), noise.clone()).into_pyobject(py)?;
                let $v = prior;
                let f = PriorFactor::new(Key(key), $value, noise.model.clone()).py()?;
                Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass($prior))
            }
        }

        #[doc = concat!("A relative measurement `x1⁻¹ x2` (GTSAM's `", $bname, "`): `", $bname, "(key1, key2, measured, noise)`.\n\n",
            ">>> import numpy as np\n>>> from dgpmp2.factorgraph import *\n",
            ">>> f = ", $bname, "(0, 1, ", $b, ", noiseModel.Isotropic.Sigma(", $dim, ", 0.5))\n",
            ">>> v = Values(); v.insert(0, ", $a, "); v.insert(1, ", $a, ")\n>>> f.keys(), f.dim()\n([0, 1], ", $dim, ")\n")]
        #[pyclass(module = "dgpmp2.factorgraph", name = $bname, extends = PyFactor, frozen)]
        pub struct $between;

        #[pymethods]
        impl $between {
            #[new]
            fn new(py: Python<'_>, key1: u64, key2: u64, measured: $arg, noise: PyNoiseModel) -> PyResult<PyClassInitializer<Self>> {
                let args = (key1, key2, measured.clone(), noise.clone()).into_pyobject(py)?;
                let $v = measured;
                let f = BetweenFactor::new(Key(key1), Key(key2), $value, noise.model.clone()).py()?;
                Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass($between))
            }
        }
    };
}

prior_and_between!(
    PriorFactorPose2,
    "PriorFactorPose2",
    BetweenFactorPose2,
    "BetweenFactorPose2",
    PyPose2,
    "Pose2(1.0, 2.0, 0.5)",
    "Pose2(1.0, 0.0, 0.0)",
    "3",
    |v| v.0
);
prior_and_between!(
    PriorFactorPose3,
    "PriorFactorPose3",
    BetweenFactorPose3,
    "BetweenFactorPose3",
    PyPose3,
    "Pose3(Rot3.Rz(0.5), [1.0, 2.0, 3.0])",
    "Pose3()",
    "6",
    |v| v.0
);
prior_and_between!(
    PriorFactorRot2,
    "PriorFactorRot2",
    BetweenFactorRot2,
    "BetweenFactorRot2",
    PyRot2,
    "Rot2(0.5)",
    "Rot2(0.1)",
    "1",
    |v| v.0
);
prior_and_between!(
    PriorFactorRot3,
    "PriorFactorRot3",
    BetweenFactorRot3,
    "BetweenFactorRot3",
    PyRot3,
    "Rot3.Rx(0.5)",
    "Rot3()",
    "3",
    |v| v.0
);
prior_and_between!(
    PriorFactorPoint2,
    "PriorFactorPoint2",
    BetweenFactorPoint2,
    "BetweenFactorPoint2",
    Vec<f64>,
    "np.array([1.0, 2.0])",
    "[1.0, 0.0]",
    "2",
    |v| point::<2>(&v)?
);
prior_and_between!(
    PriorFactorPoint3,
    "PriorFactorPoint3",
    BetweenFactorPoint3,
    "BetweenFactorPoint3",
    Vec<f64>,
    "np.array([1.0, 2.0, 3.0])",
    "[1.0, 0.0, 0.0]",
    "3",
    |v| point::<3>(&v)?
);

fn point<const N: usize>(v: &[f64]) -> PyResult<factorgraph::nalgebra::SVector<f64, N>> {
    if v.len() != N {
        return Err(crate::error::bad("the length of the point", v.len(), &format!("{{{N}}}")));
    }
    Ok(factorgraph::nalgebra::SVector::from_column_slice(v))
}

/// A bearing (a `Rot2` in the pose's frame) and a range from a `Pose2` to a `Point2`:
/// `BearingRangeFactor2D(pose_key, point_key, bearing, range, noise)` (noise of dimension 2).
///
/// >>> from dgpmp2.factorgraph import *
/// >>> f = BearingRangeFactor2D(X(0), L(0), Rot2(0.0), 2.0, noiseModel.Diagonal.Sigmas([0.05, 0.1]))
/// >>> v = Values(); v.insert(X(0), Pose2()); v.insert(L(0), [2.0, 0.0])
/// >>> f.error(v)
/// 0.0
#[pyclass(module = "dgpmp2.factorgraph", name = "BearingRangeFactor2D", extends = PyFactor, frozen)]
pub struct BearingRangeFactor2D;

#[pymethods]
impl BearingRangeFactor2D {
    #[new]
    fn new(
        py: Python<'_>,
        pose_key: u64,
        point_key: u64,
        bearing: PyRot2,
        range: f64,
        noise: PyNoiseModel,
    ) -> PyResult<PyClassInitializer<Self>> {
        let args = (pose_key, point_key, bearing.clone(), range, noise.clone()).into_pyobject(py)?;
        let r = BearingRange2::new(bearing.0.angle(), range).py()?;
        let f = Factor2::new([Key(pose_key), Key(point_key)], noise.model.clone(), r).py()?;
        Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass(BearingRangeFactor2D))
    }
}

/// A bearing (a direction in the pose's frame, normalised) and a range from a `Pose3` to a
/// `Point3`: `BearingRangeFactor3D(pose_key, point_key, direction, range, noise)` (dimension 3).
///
/// >>> from dgpmp2.factorgraph import *
/// >>> f = BearingRangeFactor3D(X(0), L(0), [1.0, 0.0, 0.0], 2.0, noiseModel.Isotropic.Sigma(3, 0.1))
/// >>> v = Values(); v.insert(X(0), Pose3()); v.insert(L(0), [2.0, 0.0, 0.0])
/// >>> f.error(v)
/// 0.0
#[pyclass(module = "dgpmp2.factorgraph", name = "BearingRangeFactor3D", extends = PyFactor, frozen)]
pub struct BearingRangeFactor3D;

#[pymethods]
impl BearingRangeFactor3D {
    #[new]
    fn new(
        py: Python<'_>,
        pose_key: u64,
        point_key: u64,
        direction: VecIn<'_>,
        range: f64,
        noise: PyNoiseModel,
    ) -> PyResult<PyClassInitializer<Self>> {
        let d: Vector3<f64> = fixed::<3>("direction", &direction)?;
        let args = (pose_key, point_key, d.as_slice().to_vec(), range, noise.clone()).into_pyobject(py)?;
        let r = BearingRange3::new(d, range).py()?;
        let f = Factor2::new([Key(pose_key), Key(point_key)], noise.model.clone(), r).py()?;
        Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass(BearingRangeFactor3D))
    }
}

/// A position fix of a `Pose3` (GTSAM's `GPSFactor`): `GPSFactor(key, point3, noise)`.
///
/// >>> from dgpmp2.factorgraph import *
/// >>> f = GPSFactor(X(0), [1.0, 2.0, 3.0], noiseModel.Isotropic.Sigma(3, 1.0))
/// >>> v = Values(); v.insert(X(0), Pose3(Rot3(), [1.0, 2.0, 4.0]))
/// >>> f.error(v)
/// 0.5
#[pyclass(module = "dgpmp2.factorgraph", name = "GPSFactor", extends = PyFactor, frozen)]
pub struct GpsFactor;

#[pymethods]
impl GpsFactor {
    #[new]
    fn new(py: Python<'_>, key: u64, position: VecIn<'_>, noise: PyNoiseModel) -> PyResult<PyClassInitializer<Self>> {
        let p: Vector3<f64> = fixed::<3>("position", &position)?;
        let args = (key, p.as_slice().to_vec(), noise.clone()).into_pyobject(py)?;
        let f = Factor1::new([Key(key)], noise.model.clone(), Position3::new(p).py()?).py()?;
        Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass(GpsFactor))
    }
}

/// A position fix of a `Pose2`: `GPSFactorPose2(key, point2, noise)`.
///
/// >>> from dgpmp2.factorgraph import *
/// >>> f = GPSFactorPose2(X(0), [1.0, 2.0], noiseModel.Isotropic.Sigma(2, 1.0))
/// >>> v = Values(); v.insert(X(0), Pose2(1.0, 4.0, 0.3))
/// >>> f.error(v)
/// 2.0
#[pyclass(module = "dgpmp2.factorgraph", name = "GPSFactorPose2", extends = PyFactor, frozen)]
pub struct GpsFactorPose2;

#[pymethods]
impl GpsFactorPose2 {
    #[new]
    fn new(py: Python<'_>, key: u64, position: VecIn<'_>, noise: PyNoiseModel) -> PyResult<PyClassInitializer<Self>> {
        let p: Vector2<f64> = fixed::<2>("position", &position)?;
        let args = (key, p.as_slice().to_vec(), noise.clone()).into_pyobject(py)?;
        let f = Factor1::new([Key(key)], noise.model.clone(), Position2::new(p).py()?).py()?;
        Ok(PyClassInitializer::from(native(py, f, args, noise)).add_subclass(GpsFactorPose2))
    }
}

/// Registers the factor classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFactor>()?;
    m.add_class::<PriorFactorPose2>()?;
    m.add_class::<BetweenFactorPose2>()?;
    m.add_class::<PriorFactorPose3>()?;
    m.add_class::<BetweenFactorPose3>()?;
    m.add_class::<PriorFactorRot2>()?;
    m.add_class::<BetweenFactorRot2>()?;
    m.add_class::<PriorFactorRot3>()?;
    m.add_class::<BetweenFactorRot3>()?;
    m.add_class::<PriorFactorPoint2>()?;
    m.add_class::<BetweenFactorPoint2>()?;
    m.add_class::<PriorFactorPoint3>()?;
    m.add_class::<BetweenFactorPoint3>()?;
    m.add_class::<BearingRangeFactor2D>()?;
    m.add_class::<BearingRangeFactor3D>()?;
    m.add_class::<GpsFactor>()?;
    m.add_class::<GpsFactorPose2>()?;
    m.add_class::<crate::custom::PyCustomFactor>()?;
    Ok(())
}
