//! Noise models and robust kernels (GTSAM's `noiseModel` and `noiseModel.mEstimator`; the Python
//! module arranges the constructors in GTSAM's namespaces, `noiseModel.Diagonal.Sigmas(...)`).

use factorgraph::nalgebra::{DMatrix, DVector};
use factorgraph::{Cauchy, GemanMcClure, Huber, NoiseModel, Tukey};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{MatIn, VecIn, dvec_out, mat_out, matrix, vector};
use crate::error::{IntoPy, bad};

/// A robust kernel (an M-estimator) with its threshold in whitened units.
///
///
/// >>> from dgpmp2.factorgraph import noiseModel
/// >>> noiseModel.mEstimator.Huber.Create(1.345).threshold()
/// 1.345
///
#[pyclass(module = "dgpmp2.factorgraph", name = "RobustKernel", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyRobustKernel {
    kind: String,
    k: f64,
}

#[pymethods]
impl PyRobustKernel {
    /// `kind` is one of huber, cauchy, tukey, geman_mcclure.
    #[new]
    fn new(kind: &str, k: f64) -> PyResult<Self> {
        let kind = kind.to_ascii_lowercase();
        let this = PyRobustKernel { kind, k };
        this.wrap(NoiseModel::unit(1))?;
        Ok(this)
    }

    fn threshold(&self) -> f64 {
        self.k
    }

    fn kind(&self) -> &str {
        &self.kind
    }

    fn __repr__(&self) -> String {
        format!("RobustKernel({}, {})", self.kind, self.k)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let this = slf.get();
        (slf.get_type(), (this.kind.clone(), this.k)).into_pyobject(slf.py())
    }
}

impl PyRobustKernel {
    fn wrap(&self, base: NoiseModel) -> PyResult<NoiseModel> {
        match self.kind.as_str() {
            "huber" => NoiseModel::robust(Huber::new(self.k).py()?, base),
            "cauchy" => NoiseModel::robust(Cauchy::new(self.k).py()?, base),
            "tukey" => NoiseModel::robust(Tukey::new(self.k).py()?, base),
            "geman_mcclure" | "gemanmcclure" => NoiseModel::robust(GemanMcClure::new(self.k).py()?, base),
            other => return Err(bad("the robust kernel", other, "{huber, cauchy, tukey, geman_mcclure}")),
        }
        .py()
    }
}

/// A Gaussian noise model, or a robust one over a Gaussian base.
///
///
/// >>> from dgpmp2.factorgraph import noiseModel
/// >>> noiseModel.Diagonal.Sigmas([0.1, 0.1, 0.05]).sigmas().tolist()
/// [0.1, 0.1, 0.05]
///
#[pyclass(module = "dgpmp2.factorgraph", name = "NoiseModel", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyNoiseModel {
    pub model: NoiseModel,
    /// How it was made, for pickling: the constructor's name and its arguments.
    how: std::sync::Arc<(String, Vec<Py<PyAny>>)>,
}

impl PyNoiseModel {
    fn made(model: NoiseModel, how: &str, args: Vec<Py<PyAny>>) -> Self {
        PyNoiseModel { model, how: std::sync::Arc::new((how.to_string(), args)) }
    }

    /// The square-root information `R` (whitening the unit vectors), `Σ⁻¹ = RᵀR`.
    pub fn sqrt_information(&self) -> DMatrix<f64> {
        let n = self.model.dim();
        let mut r = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            self.model.whiten(&mut e);
            r.column_mut(j).copy_from_slice(&e);
        }
        r
    }
}

fn positive_dim(dim: usize) -> PyResult<usize> {
    if dim == 0 || dim > 1000 {
        return Err(bad("dim", dim, "[1, 1000]"));
    }
    Ok(dim)
}

#[pymethods]
impl PyNoiseModel {
    /// `σ I` of dimension `dim`.
    #[staticmethod]
    fn isotropic_sigma(py: Python<'_>, dim: usize, sigma: f64) -> PyResult<Self> {
        let m = NoiseModel::isotropic(positive_dim(dim)?, sigma).py()?;
        Ok(Self::made(
            m,
            "isotropic_sigma",
            vec![dim.into_pyobject(py)?.into_any().unbind(), sigma.into_pyobject(py)?.into_any().unbind()],
        ))
    }

    #[staticmethod]
    fn isotropic_variance(py: Python<'_>, dim: usize, variance: f64) -> PyResult<Self> {
        if variance.is_nan() || variance <= 0.0 {
            return Err(bad("variance", variance, "(0, ∞)"));
        }
        let m = NoiseModel::isotropic(positive_dim(dim)?, variance.sqrt()).py()?;
        Ok(Self::made(
            m,
            "isotropic_variance",
            vec![dim.into_pyobject(py)?.into_any().unbind(), variance.into_pyobject(py)?.into_any().unbind()],
        ))
    }

    #[staticmethod]
    fn isotropic_precision(py: Python<'_>, dim: usize, precision: f64) -> PyResult<Self> {
        let m = NoiseModel::diagonal_precisions(&vec![precision; positive_dim(dim)?]).py()?;
        Ok(Self::made(
            m,
            "isotropic_precision",
            vec![dim.into_pyobject(py)?.into_any().unbind(), precision.into_pyobject(py)?.into_any().unbind()],
        ))
    }

    #[staticmethod]
    fn diagonal_sigmas(py: Python<'_>, sigmas: VecIn<'_>) -> PyResult<Self> {
        let s = vector("sigmas", &sigmas)?;
        positive_dim(s.len())?;
        let m = NoiseModel::diagonal(&s).py()?;
        Ok(Self::made(m, "diagonal_sigmas", vec![s.into_pyobject(py)?.into_any().unbind()]))
    }

    #[staticmethod]
    fn diagonal_variances(py: Python<'_>, variances: VecIn<'_>) -> PyResult<Self> {
        let v = vector("variances", &variances)?;
        positive_dim(v.len())?;
        if let Some(x) = v.iter().find(|x| **x <= 0.0) {
            return Err(bad("a variance", x, "(0, ∞)"));
        }
        let m = NoiseModel::diagonal(&v.iter().map(|x| x.sqrt()).collect::<Vec<_>>()).py()?;
        Ok(Self::made(m, "diagonal_variances", vec![v.into_pyobject(py)?.into_any().unbind()]))
    }

    #[staticmethod]
    fn diagonal_precisions(py: Python<'_>, precisions: VecIn<'_>) -> PyResult<Self> {
        let p = vector("precisions", &precisions)?;
        positive_dim(p.len())?;
        let m = NoiseModel::diagonal_precisions(&p).py()?;
        Ok(Self::made(m, "diagonal_precisions", vec![p.into_pyobject(py)?.into_any().unbind()]))
    }

    #[staticmethod]
    fn gaussian_covariance(py: Python<'_>, covariance: MatIn<'_>) -> PyResult<Self> {
        let c = matrix("covariance", &covariance)?;
        positive_dim(c.nrows())?;
        let m = NoiseModel::from_covariance(c.clone()).py()?;
        Ok(Self::made(m, "gaussian_covariance", vec![rows(py, &c)?]))
    }

    #[staticmethod]
    fn gaussian_information(py: Python<'_>, information: MatIn<'_>) -> PyResult<Self> {
        let i = matrix("information", &information)?;
        positive_dim(i.nrows())?;
        let m = NoiseModel::from_information(i.clone()).py()?;
        Ok(Self::made(m, "gaussian_information", vec![rows(py, &i)?]))
    }

    /// From an upper-triangular square-root information `R` (`Σ⁻¹ = RᵀR`).
    #[staticmethod]
    fn gaussian_sqrt_information(py: Python<'_>, r: MatIn<'_>) -> PyResult<Self> {
        let r = matrix("R", &r)?;
        positive_dim(r.nrows())?;
        let m = NoiseModel::from_information(r.transpose() * &r).py()?;
        Ok(Self::made(m, "gaussian_sqrt_information", vec![rows(py, &r)?]))
    }

    #[staticmethod]
    fn unit(py: Python<'_>, dim: usize) -> PyResult<Self> {
        Ok(Self::made(NoiseModel::unit(positive_dim(dim)?), "unit", vec![dim.into_pyobject(py)?.into_any().unbind()]))
    }

    /// `kernel` over a Gaussian `base` (GTSAM's `noiseModel.Robust.Create(kernel, base)`).
    #[staticmethod]
    fn robust(py: Python<'_>, kernel: PyRef<'_, PyRobustKernel>, base: PyRef<'_, PyNoiseModel>) -> PyResult<Self> {
        let m = kernel.wrap(base.model.clone())?;
        let args = vec![kernel.into_pyobject(py)?.into_any().unbind(), base.into_pyobject(py)?.into_any().unbind()];
        Ok(Self::made(m, "robust", args))
    }

    /// Rebuilds a pickled model.
    #[staticmethod]
    fn _make(py: Python<'_>, how: &str, args: &Bound<'_, PyTuple>) -> PyResult<Py<PyAny>> {
        let cls = py.get_type::<PyNoiseModel>();
        Ok(cls.getattr(how)?.call1(args)?.unbind())
    }

    fn dim(&self) -> usize {
        self.model.dim()
    }

    /// Each component's standard deviation, `sqrt(diag(Σ))` (of the base for a robust model).
    fn sigmas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = self.sqrt_information();
        let cov =
            r.clone().try_inverse().map(|ri| &ri * ri.transpose()).ok_or_else(|| bad("R", "singular", "invertible"))?;
        Ok(dvec_out(py, &DVector::from_iterator(cov.nrows(), cov.diagonal().iter().map(|v| v.sqrt()))))
    }

    /// `Σ⁻¹`.
    fn information<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r = self.sqrt_information();
        let i = r.transpose() * r;
        mat_out(py, i.nrows(), i.ncols(), i.as_slice())
    }

    /// `Σ`.
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.sqrt_information();
        let ri = r.try_inverse().ok_or_else(|| bad("R", "singular", "invertible"))?;
        let c = &ri * ri.transpose();
        Ok(mat_out(py, c.nrows(), c.ncols(), c.as_slice()))
    }

    /// `R v`.
    fn whiten<'py>(&self, py: Python<'py>, v: VecIn<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut x = vector("v", &v)?;
        if x.len() != self.model.dim() {
            return Err(bad("the length of v", x.len(), &format!("{{{}}}", self.model.dim())));
        }
        self.model.whiten(&mut x);
        Ok(crate::convert::vec_out(py, &x))
    }

    #[pyo3(name = "isRobust")]
    fn is_robust(&self) -> bool {
        self.model.is_robust()
    }

    fn __repr__(&self) -> String {
        format!("NoiseModel.{}(dim={})", self.how.0, self.model.dim())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let make = py.get_type::<PyNoiseModel>().getattr("_make")?;
        let args = PyTuple::new(py, this.how.1.iter().map(|a| a.bind(py)))?;
        (make, (this.how.0.clone(), args)).into_pyobject(py)
    }
}

fn rows(py: Python<'_>, m: &DMatrix<f64>) -> PyResult<Py<PyAny>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect();
    Ok(rows.into_pyobject(py)?.into_any().unbind())
}
