//! Between numpy and nalgebra: vectors and matrices in (any array-like of numbers, checked for
//! shape and finiteness) and out (new numpy arrays, row-major as numpy has them).

use factorgraph::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;

use crate::error::bad;

/// A vector argument as given: a 1-D array-like of numbers.
pub type VecIn<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A matrix argument as given: a 2-D array-like of numbers.
pub type MatIn<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// The entries of a vector argument, all finite.
pub fn vector(what: &str, v: &VecIn<'_>) -> PyResult<Vec<f64>> {
    let a = v.as_array();
    let out: Vec<f64> = a.iter().copied().collect();
    if let Some(x) = out.iter().find(|x| !x.is_finite()) {
        return Err(bad(what, format!("an array holding {x}"), "finite numbers"));
    }
    Ok(out)
}

/// A vector argument of exactly `N` finite entries.
pub fn fixed<const N: usize>(what: &str, v: &VecIn<'_>) -> PyResult<SVector<f64, N>> {
    let x = vector(what, v)?;
    if x.len() != N {
        return Err(bad(&format!("the length of {what}"), x.len(), &format!("{{{N}}}")));
    }
    Ok(SVector::from_column_slice(&x))
}

/// A matrix argument, all finite.
pub fn matrix(what: &str, m: &MatIn<'_>) -> PyResult<DMatrix<f64>> {
    let a = m.as_array();
    let (r, c) = a.dim();
    let out = DMatrix::from_fn(r, c, |i, j| a[[i, j]]);
    if let Some(x) = out.iter().find(|x| !x.is_finite()) {
        return Err(bad(what, format!("a matrix holding {x}"), "finite numbers"));
    }
    Ok(out)
}

/// A matrix argument of exactly `R × C`.
pub fn fixed_matrix<const R: usize, const C: usize>(what: &str, m: &MatIn<'_>) -> PyResult<SMatrix<f64, R, C>> {
    let x = matrix(what, m)?;
    if x.shape() != (R, C) {
        return Err(bad(&format!("the shape of {what}"), format!("{:?}", x.shape()), &format!("{{({R}, {C})}}")));
    }
    Ok(SMatrix::from_column_slice(x.as_slice()))
}

/// A new numpy vector.
pub fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new numpy vector of a nalgebra vector.
pub fn dvec_out<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    vec_out(py, v.as_slice())
}

/// A new numpy matrix of any nalgebra matrix (`rows × cols`, column-major `data`).
pub fn mat_out<'py>(py: Python<'py>, rows: usize, cols: usize, data: &[f64]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| data[j * rows + i]).into_pyarray(py)
}

/// A new numpy matrix of a fixed-size nalgebra matrix.
pub fn smat_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    mat_out(py, R, C, m.as_slice())
}
