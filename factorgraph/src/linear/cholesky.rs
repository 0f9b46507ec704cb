//! The sparse Cholesky front end: picks a band, envelope or faer factorisation per structure.

use super::band::Band;
use super::envelope::Envelope;
use super::faer_llt::FaerCholesky;
use super::{HessianPattern, Ordering};
use crate::Error;

/// A sparse Cholesky `LLᵀ` of a matrix with a fixed [`HessianPattern`]: symbolic analysis once, then
/// numeric factorisations and solves without allocation.
///
/// When the variables' own order already keeps every row's entries within [`ENVELOPE_MAX_WIDTH`]
/// columns of the diagonal (the chains of trajectory optimisation: each state meets only its
/// neighbours), the factor is computed in place in that envelope, fill staying inside it: no
/// reordering and no symbolic work per factorisation, which on such small banded systems is most of
/// a general sparse factorisation's time. Bands narrower than 8 or 16 (a planar GP chain is 7) take
/// a band Cholesky with fixed-size, unrolled column updates, wider ones a row-by-row skyline
/// Cholesky. Otherwise faer's sparse Cholesky under a block AMD ordering.
///
/// ```
/// use factorgraph::linear::{HessianPattern, Ordering, SparseCholesky};
/// use factorgraph::{BetweenFactor, Factor, NoiseModel, Pose2, PriorFactor, Values, X};
/// let noise = NoiseModel::isotropic(3, 0.1)?;
/// let mut factors: Vec<Box<dyn Factor>> = vec![Box::new(PriorFactor::new(X(0), Pose2::identity(), noise.clone())?)];
/// let mut values = Values::new();
/// values.insert(X(0), Pose2::identity())?;
/// for i in 1..10 {
///     factors.push(Box::new(BetweenFactor::new(X(i - 1), X(i), Pose2::identity(), noise.clone())?));
///     values.insert(X(i), Pose2::identity())?;
/// }
/// let ordering = Ordering::from_keys(&(0..10).map(X).collect::<Vec<_>>(), &values)?;
/// let pattern = HessianPattern::new(&factors, &ordering)?;
/// assert!(SparseCholesky::analyze(&pattern, &ordering)?.is_envelope()); // a chain is banded
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct SparseCholesky {
    method: Method,
}

/// Widest row (distance from the first entry to the diagonal, in scalar columns) that the
/// envelope factorisation takes: its cost grows with the square of the width.
pub const ENVELOPE_MAX_WIDTH: usize = 24;

pub(super) enum Method {
    Band8(Band<8>),
    Band16(Band<16>),
    Envelope(Envelope),
    Faer(Box<FaerCholesky>),
}

impl Method {
    /// The band or envelope factorisation of `pattern` in its own order, if it is narrow enough.
    fn banded(pattern: &HessianPattern) -> Option<Method> {
        let b = pattern.bandwidth();
        Some(match b {
            0..8 => Method::Band8(Band::analyze(pattern)),
            8..16 => Method::Band16(Band::analyze(pattern)),
            _ => Method::Envelope(Envelope::analyze(pattern)?),
        })
    }
}

impl SparseCholesky {
    /// Symbolic analysis of `pattern`: the envelope in the given order if it is narrow, else a
    /// block AMD ordering and faer's symbolic Cholesky.
    pub fn analyze(pattern: &HessianPattern, ordering: &Ordering) -> Result<SparseCholesky, Error> {
        let method = match Method::banded(pattern) {
            Some(m) => m,
            None => Method::Faer(Box::new(FaerCholesky::analyze(pattern, ordering)?)),
        };
        Ok(SparseCholesky { method })
    }

    /// Whether a band or envelope (skyline) factorisation was chosen.
    pub fn is_envelope(&self) -> bool {
        !matches!(self.method, Method::Faer(_))
    }

    /// Number of stored entries of `L` (a measure of fill-in).
    pub fn factor_nnz(&self) -> usize {
        match &self.method {
            Method::Band8(b) => b.cols.len() * 8,
            Method::Band16(b) => b.cols.len() * 16,
            Method::Envelope(e) => e.l.len(),
            Method::Faer(f) => f.l_values.len(),
        }
    }

    /// Numeric factorisation of the matrix with `pattern` and lower values `values`. On a
    /// non-positive pivot, returns the scalar column (in the original ordering) where it failed.
    pub fn factorize(&mut self, pattern: &HessianPattern, values: &[f64]) -> Result<(), usize> {
        match &mut self.method {
            Method::Band8(b) => b.factorize(values),
            Method::Band16(b) => b.factorize(values),
            Method::Envelope(e) => e.factorize(values),
            Method::Faer(f) => f.factorize(pattern, values),
        }
    }

    /// Solves `L Lᵀ x = rhs` in place for `cols` right-hand sides (column-major, `n` rows each).
    pub fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) -> Result<(), Error> {
        match &mut self.method {
            Method::Band8(b) => {
                b.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Band16(b) => {
                b.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Envelope(e) => {
                e.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Faer(f) => f.solve_in_place(rhs, cols),
        }
    }
}
