//! The crate's error type.

use crate::Key;

/// Everything that can go wrong in building or optimising a graph. Each variant names what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A factor or a query asked for a key that is not in the values.
    #[error("variable {0} is not in the values")]
    MissingKey(Key),
    /// A key was inserted twice.
    #[error("variable {0} is already in the values")]
    DuplicateKey(Key),
    /// A key holds a variable of another type than the one asked for.
    #[error("variable {key} holds a {found}, not a {expected}")]
    WrongType {
        /// The variable.
        key: Key,
        /// The type asked for.
        expected: &'static str,
        /// The type stored.
        found: &'static str,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was measured.
        what: String,
        /// The dimension required.
        expected: usize,
        /// The dimension found.
        found: usize,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(String),
    /// A number (a sigma, a precision, a robust threshold, an optimiser parameter) is outside the
    /// range where it is allowed; `allowed` states that range.
    #[error("{what} = {} is outside the allowed range {allowed}", crate::noise::number(*value))]
    OutOfRange {
        /// The quantity, named as a user would find it.
        what: String,
        /// Its value.
        value: f64,
        /// The allowed range, written out.
        allowed: String,
    },
    /// A covariance or information matrix that should be symmetric positive definite is not.
    #[error("noise model: the {0} matrix is not symmetric positive definite")]
    NotPositiveDefinite(&'static str),
    /// A factor lists the same key twice.
    #[error("a factor lists variable {0} twice")]
    RepeatedKey(Key),
    /// A factor's analytic Jacobian disagrees with the numerical one.
    #[error(transparent)]
    Jacobian(#[from] Box<crate::jacobian::JacobianMismatch>),
    /// The linear system is singular or indefinite (the pivot names the variable it failed at).
    #[error("the linear system is not positive definite at variable {key} (is it constrained?)")]
    IndefiniteSystem {
        /// The variable at whose columns the factorisation failed.
        key: Key,
    },
    /// The objective became NaN or infinite during an optimisation and no step could avoid it.
    #[error("the optimisation diverged: {0}")]
    Diverged(String),
    /// The optimiser was given an empty graph or a graph whose keys the ordering does not know.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// A g2o file could not be read.
    #[error("g2o line {line}: {message}")]
    G2o {
        /// 1-based line number (0: the file as a whole).
        line: usize,
        /// What is wrong there.
        message: String,
    },
    /// Input/output failure, with the path.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
}
