//! `Rot3` and `Pose3` (SO(3) and SE(3), tangent `(ω, v)` with right perturbations, as GTSAM).
//! Operations with a derivative take `jacobians=True` and return `(result, H1[, H2])`.

use factorgraph::nalgebra::{
    Matrix3, Matrix3x6, Matrix4, Matrix6, Quaternion, Rotation3, RowVector3, RowVector6, UnitQuaternion, Vector3,
};
use factorgraph::{Pose3, Rot3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{MatIn, VecIn, fixed, fixed_matrix, smat_out, vec_out};
use crate::error::{IntoPy, bad};
use crate::geometry2::with;
use crate::group::{group_class, state};

/// A rotation in space (kept as a unit quaternion).
///
///
/// >>> import numpy as np
/// >>> from dgpmp2.factorgraph import Rot3
/// >>> bool(np.allclose(Rot3.Rz(np.pi / 2).rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]))
/// True
///
#[pyclass(module = "dgpmp2.factorgraph", name = "Rot3", from_py_object)]
#[derive(Clone)]
pub struct PyRot3(pub Rot3);

/// A pose in space: a rotation and a translation.
///
///
/// >>> from dgpmp2.factorgraph import Pose3, Rot3
/// >>> Pose3(Rot3(), [1.0, 2.0, 3.0]).translation().tolist()
/// [1.0, 2.0, 3.0]
///
#[pyclass(module = "dgpmp2.factorgraph", name = "Pose3", from_py_object)]
#[derive(Clone)]
pub struct PyPose3(pub Pose3);

fn quaternion_state(r: &Rot3) -> Vec<f64> {
    let q = r.quaternion();
    vec![q.w, q.i, q.j, q.k]
}

fn exact_rot3(w: f64, x: f64, y: f64, z: f64) -> Rot3 {
    Rot3::from_unit_quaternion(UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z)))
}

/// A rotation matrix, checked to be one (orthonormal within 1e-6, determinant +1).
fn rotation_of(m: &Matrix3<f64>) -> PyResult<Rot3> {
    let off = (m.transpose() * m - Matrix3::identity()).amax();
    if off > 1e-6 || m.determinant() < 0.0 {
        return Err(bad("RᵀR − I (largest entry) of the rotation matrix", off, "[0, 1e-6] with det R = +1"));
    }
    Ok(Rot3::from_unit_quaternion(UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m))))
}

group_class!(
    PyRot3,
    Rot3,
    3,
    quaternion_state,
    |s: &[f64]| -> PyResult<Rot3> {
        let [w, x, y, z] = state::<4>("Rot3", s)?;
        Ok(exact_rot3(w, x, y, z))
    },
    {
        /// The identity; `Rot3(R)` of a 3 × 3 rotation matrix; `Rot3(w, x, y, z)` of a quaternion.
        #[new]
        #[pyo3(signature = (*args))]
        fn new(args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<Self> {
            match args.len() {
                0 => Ok(PyRot3(Rot3::identity())),
                1 => {
                    let m: MatIn<'_> = args.get_item(0)?.extract()?;
                    Ok(PyRot3(rotation_of(&fixed_matrix::<3, 3>("R", &m)?)?))
                }
                4 => {
                    let q: Vec<f64> = args.extract()?;
                    Ok(PyRot3(Rot3::from_quaternion(q[0], q[1], q[2], q[3]).py()?))
                }
                n => Err(bad("the number of arguments to Rot3", n, "{0 (identity), 1 (a matrix), 4 (w, x, y, z)}")),
            }
        }

        /// From quaternion components `w + xi + yj + zk` (normalised).
        #[staticmethod]
        #[pyo3(name = "Quaternion")]
        fn from_quaternion(w: f64, x: f64, y: f64, z: f64) -> PyResult<Self> {
            Ok(PyRot3(Rot3::from_quaternion(w, x, y, z).py()?))
        }

        /// `Rz(yaw) Ry(pitch) Rx(roll)`.
        #[staticmethod]
        #[pyo3(name = "Ypr")]
        fn ypr(yaw: f64, pitch: f64, roll: f64) -> Self {
            PyRot3(Rot3::from_rpy(roll, pitch, yaw))
        }

        /// `Rz(z) Ry(y) Rx(x)`.
        #[staticmethod]
        #[pyo3(name = "RzRyRx")]
        fn rz_ry_rx(x: f64, y: f64, z: f64) -> Self {
            PyRot3(Rot3::from_rpy(x, y, z))
        }

        #[staticmethod]
        #[pyo3(name = "Rx")]
        fn rx(angle: f64) -> Self {
            PyRot3(Rot3::from_rpy(angle, 0.0, 0.0))
        }

        #[staticmethod]
        #[pyo3(name = "Ry")]
        fn ry(angle: f64) -> Self {
            PyRot3(Rot3::from_rpy(0.0, angle, 0.0))
        }

        #[staticmethod]
        #[pyo3(name = "Rz")]
        fn rz(angle: f64) -> Self {
            PyRot3(Rot3::from_rpy(0.0, 0.0, angle))
        }

        fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
            smat_out(py, &self.0.matrix())
        }

        /// `[w, x, y, z]`.
        fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            vec_out(py, &quaternion_state(&self.0))
        }

        /// `[roll, pitch, yaw]`.
        fn rpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            let (r, p, y) = self.0.quaternion().euler_angles();
            vec_out(py, &[r, p, y])
        }

        #[pyo3(signature = (jacobians = false))]
        fn inverse<'py>(&self, py: Python<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix3::zeros();
            let r = self.0.inverse_jac(Some(&mut h));
            with(py, PyRot3(r), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn compose<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let r = self.0.compose_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyRot3(r), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn between<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let r = self.0.between_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyRot3(r), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(signature = (p, jacobians = false))]
        fn rotate<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<3>("p", &p)?;
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let q = self.0.rotate_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(signature = (p, jacobians = false))]
        fn unrotate<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<3>("p", &p)?;
            let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
            let q = self.0.unrotate_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[staticmethod]
        #[pyo3(name = "Expmap", signature = (w, jacobians = false))]
        fn expmap<'py>(py: Python<'py>, w: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let w = fixed::<3>("w", &w)?;
            let mut h = Matrix3::zeros();
            let r = Rot3::expmap_jac(&w, Some(&mut h));
            with(py, PyRot3(r), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        #[staticmethod]
        #[pyo3(name = "Logmap", signature = (r, jacobians = false))]
        fn logmap<'py>(py: Python<'py>, r: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix3::zeros();
            let w = r.0.logmap_jac(Some(&mut h));
            with(py, vec_out(py, w.as_slice()), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        fn __repr__(&self) -> String {
            let q = self.0.quaternion();
            format!("Rot3(w={}, x={}, y={}, z={})", q.w, q.i, q.j, q.k)
        }
    }
);

group_class!(
    PyPose3,
    Pose3,
    6,
    |p: &Pose3| {
        let mut s = quaternion_state(&p.rotation());
        s.extend_from_slice(p.translation().as_slice());
        s
    },
    |s: &[f64]| -> PyResult<Pose3> {
        let [w, x, y, z, tx, ty, tz] = state::<7>("Pose3", s)?;
        Ok(Pose3::from_parts(exact_rot3(w, x, y, z), Vector3::new(tx, ty, tz)))
    },
    {
        /// The identity; `Pose3(rotation, translation)`; `Pose3(T)` of a 4 × 4 homogeneous matrix.
        #[new]
        #[pyo3(signature = (*args))]
        fn new(args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<Self> {
            match args.len() {
                0 => Ok(PyPose3(Pose3::identity())),
                1 => {
                    let m: MatIn<'_> = args.get_item(0)?.extract()?;
                    let m: Matrix4<f64> = fixed_matrix::<4, 4>("T", &m)?;
                    let r = rotation_of(&m.fixed_view::<3, 3>(0, 0).into_owned())?;
                    Ok(PyPose3(Pose3::from_parts(r, m.fixed_view::<3, 1>(0, 3).into_owned())))
                }
                2 => {
                    let r: PyRef<'_, PyRot3> = args.get_item(0)?.extract()?;
                    let t: VecIn<'_> = args.get_item(1)?.extract()?;
                    Ok(PyPose3(Pose3::from_parts(r.0, fixed::<3>("translation", &t)?)))
                }
                n => Err(bad(
                    "the number of arguments to Pose3",
                    n,
                    "{0 (identity), 1 (a 4 × 4 matrix), 2 (rotation, translation)}",
                )),
            }
        }

        fn rotation(&self) -> PyRot3 {
            PyRot3(self.0.rotation())
        }

        fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            vec_out(py, self.0.translation().as_slice())
        }

        fn x(&self) -> f64 {
            self.0.translation().x
        }

        fn y(&self) -> f64 {
            self.0.translation().y
        }

        fn z(&self) -> f64 {
            self.0.translation().z
        }

        /// The 4 × 4 homogeneous matrix.
        fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
            let mut m = Matrix4::identity();
            m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.0.rotation().matrix());
            m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.0.translation());
            smat_out(py, &m)
        }

        #[pyo3(signature = (jacobians = false))]
        fn inverse<'py>(&self, py: Python<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix6::zeros();
            let p = self.0.inverse_jac(Some(&mut h));
            with(py, PyPose3(p), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn compose<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix6::zeros(), Matrix6::zeros());
            let p = self.0.compose_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyPose3(p), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(signature = (other, jacobians = false))]
        fn between<'py>(&self, py: Python<'py>, other: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let (mut h1, mut h2) = (Matrix6::zeros(), Matrix6::zeros());
            let p = self.0.between_jac(&other.0, Some(&mut h1), Some(&mut h2));
            with(py, PyPose3(p), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(name = "transformFrom", signature = (p, jacobians = false))]
        fn transform_from<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<3>("p", &p)?;
            let (mut h1, mut h2) = (Matrix3x6::zeros(), Matrix3::zeros());
            let q = self.0.transform_from_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, vec_out(py, q.as_slice()), jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        #[pyo3(name = "transformTo", signature = (p, jacobians = false))]
        fn transform_to<'py>(&self, py: Python<'py>, p: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = fixed::<3>("p", &p)?;
            let (mut h1, mut h2) = (Matrix3x6::zeros(), Matrix3::zeros());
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

        /// The distance to a point (or another pose's position).
        #[pyo3(signature = (p, jacobians = false))]
        fn range<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let p = match p.extract::<PyRef<'_, PyPose3>>() {
                Ok(pose) => pose.0.translation(),
                Err(_) => fixed::<3>("p", &p.extract::<VecIn<'_>>()?)?,
            };
            let (mut h1, mut h2) = (RowVector6::zeros(), RowVector3::zeros());
            let r = self.0.range_jac(&p, Some(&mut h1), Some(&mut h2));
            with(py, r, jacobians.then(|| vec![smat_out(py, &h1), smat_out(py, &h2)]))
        }

        /// The pose of a tangent vector `(ω, v)`; with Jacobians `(pose, Jr)`.
        #[staticmethod]
        #[pyo3(name = "Expmap", signature = (xi, jacobians = false))]
        fn expmap<'py>(py: Python<'py>, xi: VecIn<'py>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let xi = fixed::<6>("xi", &xi)?;
            let mut h = Matrix6::zeros();
            let p = Pose3::expmap_jac(&xi, Some(&mut h));
            with(py, PyPose3(p), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        /// The tangent vector `(ω, v)` of a pose; with Jacobians `(xi, Jr⁻¹)`.
        #[staticmethod]
        #[pyo3(name = "Logmap", signature = (pose, jacobians = false))]
        fn logmap<'py>(py: Python<'py>, pose: &Self, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
            let mut h = Matrix6::zeros();
            let xi = pose.0.logmap_jac(Some(&mut h));
            with(py, vec_out(py, xi.as_slice()), jacobians.then(|| vec![smat_out(py, &h)]))
        }

        fn __repr__(&self) -> String {
            let (q, t) = (self.0.rotation().quaternion(), self.0.translation());
            format!("Pose3(R=(w={}, x={}, y={}, z={}), t=({}, {}, {}))", q.w, q.i, q.j, q.k, t.x, t.y, t.z)
        }
    }
);
