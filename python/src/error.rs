//! The library's errors as Python exceptions carrying the same message (the field, its value and
//! the allowed range): bad input is a `ValueError`, a missing variable a `KeyError`, a variable of
//! another type a `TypeError`, a file an `OSError`, an unconstrained system
//! `IndeterminantLinearSystemError` (a `RuntimeError` naming the key, GTSAM's nearest exception).

use factorgraph::Error;
use pyo3::exceptions::{PyKeyError, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    factorgraph,
    IndeterminantLinearSystemError,
    PyRuntimeError,
    "The linear system is not positive definite at a variable: the message names it (is it constrained?)."
);

/// The Python exception of a library error.
pub fn to_py(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::MissingKey(_) => PyKeyError::new_err(message),
        Error::WrongType { key, expected, found } => PyTypeError::new_err(format!(
            "variable {key} holds a {}, not a {}",
            python_type(found),
            python_type(expected)
        )),
        Error::Io { .. } => PyOSError::new_err(message),
        Error::IndefiniteSystem { .. } => IndeterminantLinearSystemError::new_err(message),
        Error::Diverged(_) => PyRuntimeError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// `Result<T, Error>` into `PyResult<T>`.
pub trait IntoPy<T> {
    /// Maps the error by [`to_py`].
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, Error> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}

/// A `ValueError` naming the argument, what it got and what it takes.
pub fn bad(what: &str, got: impl std::fmt::Display, allowed: &str) -> PyErr {
    PyValueError::new_err(format!("{what} = {got} is outside the allowed range {allowed}"))
}

/// The Python class of a Rust variable type's name (`factorgraph::geometry::se2::Pose2` is a
/// `Pose2`, a two-row nalgebra vector a `Point2`).
fn python_type(rust: &str) -> &'static str {
    for name in ["Pose2", "Pose3", "Rot2", "Rot3"] {
        if rust.ends_with(&format!("::{name}")) || rust.ends_with(&format!("::{name}<f64>")) {
            return name;
        }
    }
    if rust.contains("ArrayStorage<f64, 2, 1>") {
        "Point2"
    } else if rust.contains("ArrayStorage<f64, 3, 1>") {
        "Point3"
    } else if rust.contains("VecStorage") {
        "Vector"
    } else {
        "variable of another type"
    }
}
