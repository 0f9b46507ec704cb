//! Numerical Jacobians by central differences on the manifold, and the Jacobian checker.

use std::fmt;

use nalgebra::DMatrix;

use crate::{Error, Factor, Key, Values};

/// Step and tolerance of a Jacobian check: entries agree when
/// `|analytic − numerical| ≤ tolerance · max(1, |numerical|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JacobianCheck {
    /// Central-difference step in tangent coordinates.
    pub step: f64,
    /// Relative tolerance (absolute below magnitude 1).
    pub tolerance: f64,
}

impl Default for JacobianCheck {
    fn default() -> Self {
        JacobianCheck { step: 1e-6, tolerance: 1e-5 }
    }
}

/// Where an analytic Jacobian disagrees with the numerical one: the factor, the key, the block (the
/// key's position in the factor) and the worst entry of that block.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianMismatch {
    /// The factor's [`name`](Factor::name).
    pub factor: &'static str,
    /// The variable whose block disagrees.
    pub key: Key,
    /// Position of the key among the factor's keys.
    pub block: usize,
    /// Row (error component) of the worst entry.
    pub row: usize,
    /// Column (tangent direction) of the worst entry within the block.
    pub col: usize,
    /// The analytic value there.
    pub analytic: f64,
    /// The numerical value there.
    pub numerical: f64,
}

impl fmt::Display for JacobianMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Jacobian of {} with respect to {} (block {}) is wrong at entry ({}, {}): analytic {:.9e}, numerical {:.9e}",
            self.factor, self.key, self.block, self.row, self.col, self.analytic, self.numerical
        )
    }
}

impl std::error::Error for JacobianMismatch {}

fn key_dims(factor: &dyn Factor, values: &Values) -> Result<Vec<usize>, Error> {
    factor.keys().iter().map(|k| values.dim(*k)).collect()
}

/// The analytic Jacobian of a factor (unwhitened), `residual_dim × Σ dims`.
pub fn analytic_jacobian(factor: &dyn Factor, values: &Values) -> Result<DMatrix<f64>, Error> {
    let m = factor.residual_dim();
    let n: usize = key_dims(factor, values)?.iter().sum();
    let mut e = vec![0.0; m];
    let mut j = DMatrix::zeros(m, n);
    factor.evaluate(values, &mut e, Some(j.as_mut_slice()))?;
    Ok(j)
}

/// The numerical Jacobian of a factor (unwhitened) by central differences of step `step` along each
/// tangent direction of each key, through [`Values::retract_key`].
pub fn numerical_jacobian(factor: &dyn Factor, values: &Values, step: f64) -> Result<DMatrix<f64>, Error> {
    let m = factor.residual_dim();
    let dims = key_dims(factor, values)?;
    let n: usize = dims.iter().sum();
    let mut jac = DMatrix::zeros(m, n);
    let (mut ep, mut em) = (vec![0.0; m], vec![0.0; m]);
    let mut col = 0;
    for (key, &d) in factor.keys().iter().zip(&dims) {
        let mut delta = vec![0.0; d];
        for c in 0..d {
            let mut vp = values.clone();
            delta[c] = step;
            vp.retract_key(*key, &delta)?;
            factor.evaluate(&vp, &mut ep, None)?;
            let mut vm = values.clone();
            delta[c] = -step;
            vm.retract_key(*key, &delta)?;
            factor.evaluate(&vm, &mut em, None)?;
            delta[c] = 0.0;
            for r in 0..m {
                jac[(r, col)] = (ep[r] - em[r]) / (2.0 * step);
            }
            col += 1;
        }
    }
    Ok(jac)
}

/// Checks a factor's analytic Jacobians against central differences with the default
/// [`JacobianCheck`]; the error names the key, the block and the worst entry.
///
/// ```
/// use factorgraph::{check_jacobians, BetweenFactor, NoiseModel, Pose2, Values, X};
/// let f = BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.2, 0.3), NoiseModel::unit(3))?;
/// let mut v = Values::new();
/// v.insert(X(0), Pose2::new(0.5, -1.0, 2.0))?;
/// v.insert(X(1), Pose2::new(1.5, 0.3, -2.5))?;
/// check_jacobians(&f, &v)?;
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub fn check_jacobians(factor: &dyn Factor, values: &Values) -> Result<(), Error> {
    check_jacobians_with(factor, values, JacobianCheck::default())
}

/// [`check_jacobians`] with an explicit step and tolerance.
pub fn check_jacobians_with(factor: &dyn Factor, values: &Values, check: JacobianCheck) -> Result<(), Error> {
    let ja = analytic_jacobian(factor, values)?;
    if !ja.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite(format!("the Jacobian of {}", factor.name())));
    }
    let jn = numerical_jacobian(factor, values, check.step)?;
    let dims = key_dims(factor, values)?;
    let mut col0 = 0;
    for (block, (&key, &d)) in factor.keys().iter().zip(&dims).enumerate() {
        let mut worst: Option<(usize, usize, f64)> = None;
        for c in 0..d {
            for r in 0..ja.nrows() {
                let (a, n) = (ja[(r, col0 + c)], jn[(r, col0 + c)]);
                let excess = (a - n).abs() - check.tolerance * n.abs().max(1.0);
                if excess > 0.0 && worst.is_none_or(|w| excess > w.2) {
                    worst = Some((r, c, excess));
                }
            }
        }
        if let Some((row, col, _)) = worst {
            return Err(Error::Jacobian(Box::new(JacobianMismatch {
                factor: factor.name(),
                key,
                block,
                row,
                col,
                analytic: ja[(row, col0 + col)],
                numerical: jn[(row, col0 + col)],
            })));
        }
        col0 += d;
    }
    Ok(())
}
