//! `Rot2` and `Pose2` (SE(2), tangent `(x, y, θ)`, right perturbations as GTSAM). Every operation
//! that has a derivative takes `jacobians=True` and then returns `(result, H1[, H2])` as numpy
//! arrays.

use factorgraph::nalgebra::{Matrix2, Matrix2x3, Matrix3, RowVector2, RowVector3, Vector2, Vector3};
use factorgraph::{Pose2, Rot2};
use numpy::{PyArray1, PyArray2};
use pyo3::BoundObject;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{VecIn, dvec_out, fixed, smat_out, vec_out};
use crate::group::{group_class, state};

/// A planar rotation.
///
///
/// >>> from dgpmp2.factorgraph import Rot2
/// >>> Rot2(0.5).compose(Rot2(0.25)).theta()
/// 0.75
///
#[pyclass(module = "dgpmp2.factorgraph", name = "Rot2", from_py_object)]
#[derive(Clone)]
pub struct PyRot2(pub Rot2);

/// A planar pose: a translation and a rotation.
///
///
/// >>> from dgpmp2.factorgraph import Pose2
/// >>> Pose2(1.0, 0.0, 0.0).between(Pose2(2.0, 0.0, 0.0)).x()
/// 1.0
///
#[pyclass(module = "dgpmp2.factorgraph", name = "Pose2", from_py_object)]
#[derive(Clone)]
pub struct PyPose2(pub Pose2);

pub fn scalar<'py>(py: Python<'py>, h: f64) -> Bound<'py, PyArray2<f64>> {
    smat_out(py, &factorgraph::nalgebra::Matrix1::new(h))
}

/// An object, or `(object, H...)` when Jacobians were asked for.
pub fn with<'py, T: IntoPyObject<'py>>(
    py: Python<'py>,
    value: T,
    jacobians: Option<Vec<Bound<'py, PyArray2<f64>>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let value = value.into_pyobject(py).map_err(Into::into)?.into_any().into_bound();
    match jacobians {
        None => Ok(value),
        Some(hs) => {
            let mut items = vec![value];
            items.extend(hs.into_iter().map(Bound::into_any));
            Ok(PyTuple::new(py, items)?.into_any())
        }
    }
}

group_class!(
    PyRot2,
    Rot2,
    1,
    |r: &Rot2| vec![r.cos(), r.sin()],
    |s: &[f64]| -> PyResult<Rot2> {
        let [c, s] = state::<2>("Rot2", s)?;
        Ok(Rot2::from_cos_sin_exact(c, s))
    },
    {
        /// The rotation by `theta` radians.
        #[new]
        #[pyo3(signature = (theta = 0.0))]
        fn new(theta: f64) -> PyResult<Self> {
            if !theta.is_finite() {
                return Err(crate::error::bad("theta", theta, "finite radians"));
            }
            Ok(PyRot2(Rot2::new(theta)))
        }

        /// From a cosine and a sine (normalised; an error at a zero vector).
        #[staticmethod]
        #[pyo3(name = "fromCosSin")]
        fn from_cos_sin(c: f64, s: f64) -> PyResult<Self> {
            let n = c.hypot(s);
            if !(n.is_finite() && n > 1e-12) {
                return Err(crate::error::bad("the norm of (c, s)", n, "(1e-12, ∞)"));
            }
            Ok(PyRot2(Rot2::from_cos_sin(c / n, s / n)))
        }

        /// The angle in (−π, π].
        fn theta(&self) -> f64 {
            self.0.angle()
        }

        fn c(&self) -> f64 {
            self.0.cos()
        }

        fn s(&self) -> f64 {
            self.0.sin()
        }

        /// The 2 × 2 rotation matrix.
        fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
            smat_out(py, &self.0.matrix())
        }

        #[pyo3(signature = (jacobians = false))]
        fn inverse<'py>(&self, py: Python<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            with(py, PyRot2(self.0.inverse()), jacobians.then(|| vec![scalar(py, -1.0)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn compose<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (0.0, 0.0);
            let r = self.0.compose_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyRot2(r), jacobians.then(|| vec![scalar(py, h1), scalar(py, h2)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn between<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (0.0, 0.0);
            let r = self.0.between_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyRot2(r), jacobians.then(|| vec![scalar(py, h1), scalar(py, h2)]))
        }

        /// `R p`; with Jacobians `(q, H_rot (2×1), H_p (2×2))`.
        #[pyo3(signature = (p, jacobians = false))]
        fn rotate<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<2>("p", &p)?;
            let (mut hr, mut hp) = (Vector2::zeros(), Matrix2::zeros());
            let q = self.0.rotate_jac(&p, Some(&mut hr), Some(&mut hp));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &hr), smat_out(py, &hp)]))
        }

        /// `Rᵀ p`; with Jacobians `(q, H_rot, H_p)`.
        #[pyo3(signature = (p, jacobians = false))]
        fn unrotate<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<2>("p", &p)?;
            let (mut hr, mut hp) = (Vector2::zeros(), Matrix2::zeros());
            let q = self.0.unrotate_jac(&p, Some(&mut hr), Some(&mut hp));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &hr), smat_out(py, &hp)]))
        }

        #[staticmethod]
        #[pyo3(name = "Expmap")]
        fn expmap(v: VecIn<'_>) -> PyResult<Self> {
            Ok(PyRot2(Rot2::new(fixed::<1>("v", &v)?[0])))
        }

        #[staticmethod]
        #[pyo3(name = "Logmap")]
        fn logmap<'py>(py: Python<'py>, r: &Self) -> Bound<'py, PyArray1<f64>> {
            vec_out(py, &[r.0.angle()])
        }

        fn __repr__(&self) -> String {
            format!("Rot2(theta={})", self.0.angle())
        }
    }
);

group_class!(
    PyPose2,
    Pose2,
    3,
    |p: &Pose2| vec![p.x(), p.y(), p.rotation().cos(), p.rotation().sin()],
    |s: &[f64]| -> PyResult<Pose2> {
        let [x, y, c, s] = state::<4>("Pose2", s)?;
        Ok(Pose2::from_parts(Vector2::new(x, y), Rot2::from_cos_sin_exact(c, s)))
    },
    {
        /// The pose at `(x, y)` with heading `theta` radians (the identity by default); or
        /// `Pose2(rotation, translation)`.
        #[new]
        #[pyo3(signature = (x = None, y = None, theta = 0.0))]
        fn new(x: Option<&Bound<'_, PyAny>>, y: Option<&Bound<'_, PyAny>>, theta: f64) -> PyResult<Self> {
            if let Some(Ok(r)) = x.map(|x| x.extract::<PyRef<'_, PyRot2>>()) {
                let t: VecIn<'_> = y
                    .ok_or_else(|| crate::error::bad("translation", "missing", "a 2-vector after the rotation"))?
                    .extract()?;
                return Ok(PyPose2(Pose2::from_parts(fixed::<2>("translation", &t)?, r.0)));
            }
            let x: f64 = x.map_or(Ok(0.0), |x| x.extract())?;
            let y: f64 = y.map_or(Ok(0.0), |y| y.extract())?;
            for (what, v) in [("x", x), ("y", y), ("theta", theta)] {
                if !v.is_finite() {
                    return Err(crate::error::bad(what, v, "finite numbers"));
                }
            }
            Ok(PyPose2(Pose2::new(x, y, theta)))
        }

        /// From a 3 × 3 homogeneous matrix (its rotation block checked to be one).
        #[staticmethod]
        fn from_matrix(m: crate::convert::MatIn<'_>) -> PyResult<Self> {
            let m = crate::convert::fixed_matrix::<3, 3>("T", &m)?;
            let r = m.fixed_view::<2, 2>(0, 0);
            let off = (r.transpose() * r - Matrix2::identity()).amax();
            let last = m.row(2).iter().zip([0.0, 0.0, 1.0]).all(|(a, b)| (a - b).abs() <= 1e-9);
            if off > 1e-6 || r.determinant() < 0.0 || !last {
                let allowed = "a homogeneous SE(2) matrix (RᵀR = I within 1e-6, det R = +1, last row 0 0 1)";
                return Err(crate::error::bad("the 3 × 3 matrix T", format!("{m}"), allowed));
            }
            let t = Vector2::new(m[(0, 2)], m[(1, 2)]);
            Ok(PyPose2(Pose2::from_parts(t, Rot2::from_cos_sin(m[(0, 0)], m[(1, 0)]))))
        }

        fn x(&self) -> f64 {
            self.0.x()
        }

        fn y(&self) -> f64 {
            self.0.y()
        }

        fn theta(&self) -> f64 {
            self.0.theta()
        }

        fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            vec_out(py, self.0.translation().as_slice())
        }

        fn rotation(&self) -> PyRot2 {
            PyRot2(self.0.rotation())
        }

        /// The 3 × 3 homogeneous matrix.
        fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
            let (r, t) = (self.0.rotation().matrix(), self.0.translation());
            smat_out(py, &Matrix3::new(r[(0, 0)], r[(0, 1)], t.x, r[(1, 0)], r[(1, 1)], t.y, 0.0, 0.0, 1.0))
        }

        #[pyo3(signature = (jacobians = false))]
        fn inverse<'py>(&self, py: Python<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix3::zeros();
            let p = self.0.inverse_jac(Some(&mut h));
            with(py, PyPose2(p), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn compose<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let p = self.0.compose_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyPose2(p), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// `self⁻¹ other`.
        #[pyo3(signature = (other, jacobians = false))]
        fn between<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let p = self.0.between_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyPose2(p), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// A point in this pose's frame to the world's; with Jacobians `(q, H_pose (2×3), H_p (2×2))`.
        #[pyo3(name = "transformFrom", signature = (p, jacobians = false))]
        fn transform_from<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<2>("p", &p)?;
            let (mut h1, mut h2) = (Matrix2x3::zeros(), Matrix2::zeros());
            let q = self.0.transform_from_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// A world point in this pose's frame; with Jacobians `(q, H_pose, H_p)`.
        #[pyo3(name = "transformTo", signature = (p, jacobians = false))]
        fn transform_to<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<2>("p", &p)?;
            let (mut h1, mut h2) = (Matrix2x3::zeros(), Matrix2::zeros());
            let q = self.0.transform_to_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// `transformFrom` by its snake-case name.
        #[pyo3(name = "transform_from", signature = (p, jacobians = false))]
        fn transform_from_alias<'py>(
            &self,
            py: Python<'py>,
            p: VecIn<'py>,
            jacobians: bool,
        ) -> PyResult<Bound<'py, PyAny>> {
            self.transform_from(py, p, jacobians)
        }

        /// `transformTo` by its snake-case name.
        #[pyo3(name = "transform_to", signature = (p, jacobians = false))]
        fn transform_to_alias<'py>(
            &self,
            py: Python<'py>,
            p: VecIn<'py>,
            jacobians: bool,
        ) -> PyResult<Bound<'py, PyAny>> {
            self.transform_to(py, p, jacobians)
        }

        /// The distance to a point (or to another pose's position).
        #[pyo3(signature = (p, jacobians = false))]
        fn range<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = point_of(p)?;
            let (mut h1, mut h2) = (RowVector3::zeros(), RowVector2::zeros());
            let r = self.0.range_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, r, jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// The bearing of a point in this pose's frame, as a `Rot2`.
        #[pyo3(signature = (p, jacobians = false))]
        fn bearing<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = point_of(p)?;
            let (mut h1, mut h2) = (RowVector3::zeros(), RowVector2::zeros());
            let b = self.0.bearing_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, PyRot2(b), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// The pose of a tangent vector `(x, y, θ)`; with Jacobians `(pose, Jr)`.
        #[staticmethod]
        #[pyo3(name = "Expmap", signature = (v, jacobians = false))]
        fn expmap<'py>(py: Python<'py>, v: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let v = fixed::<3>("v", &v)?;
            let mut h = Matrix3::zeros();
            let p = Pose2::expmap_jac(v.as_slice(), Some(&mut h));
            with(py, PyPose2(p), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        /// The tangent vector of a pose; with Jacobians `(v, Jr⁻¹)`.
        #[staticmethod]
        #[pyo3(name = "Logmap", signature = (pose, jacobians = false))]
        fn logmap<'py>(py: Python<'py>, pose: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix3::zeros();
            let v: Vector3<f64> = pose.0.logmap_jac(Some(&mut h));
            with(
                py,
                dvec_out(py, &factorgraph::nalgebra::DVector::from_column_slice(v.as_slice())),
                jacobians.then(|| vec![smat_out(py, &h)]),
            )
        }

        fn __repr__(&self) -> String {
            format!("Pose2(x={}, y={}, theta={})", self.0.x(), self.0.y(), self.0.theta())
        }
    }
);

/// A 2-D point given as an array-like or as a `Pose2` (its position).
fn point_of(p: &Bound<'_, PyAny>) -> PyResult<Vector2<f64>> {
    if let Ok(pose) = p.extract::<PyRef<'_, PyPose2>>() {
        return Ok(pose.0.translation());
    }
    let v: VecIn<'_> = p.extract()?;
    fixed::<2>("p", &v)
}
