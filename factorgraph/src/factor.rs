//! Factors: the object-safe [`Factor`] trait that a [`FactorGraph`](crate::FactorGraph) stores, one
//! family of typed factors on one, two or three variables with fixed-size Jacobians, and the
//! built-in [`PriorFactor`] and [`BetweenFactor`].
//!
//! A typed factor is a residual of N variables bound to N keys and a noise model: [`Factor1`],
//! [`Factor2`], [`Factor3`] hold any [`Residual1`], [`Residual2`], [`Residual3`]. The residual
//! brings its Jacobians one of three ways: written by hand (implement `ResidualN`), by dual
//! numbers or by central differences (implement [`AutoResidualN`](crate::autodiff::AutoResidual2)
//! over a generic scalar, which makes it a `ResidualN`).

use nalgebra::{DMatrixViewMut, SMatrix, SVector};

use crate::variable::TangentMatrix;
use crate::{Error, Key, LieGroup, NoiseModel, Values, Variable};

/// A measurement on some variables: an unwhitened error `e(x)` with Jacobians, and a noise model.
///
/// The graph whitens `e` and the Jacobians with [`noise_model`](Factor::noise_model) and sums the
/// losses. Jacobians are with respect to each variable's [`retract`](Variable::retract) at zero.
/// Most users implement [`Residual1`], [`Residual2`] or [`Residual3`] instead, and wrap them in
/// [`Factor1`], [`Factor2`] or [`Factor3`].
pub trait Factor: Send + Sync {
    /// The variables, in the order of the Jacobian blocks.
    fn keys(&self) -> &[Key];
    /// Dimension of the error.
    fn residual_dim(&self) -> usize;
    /// How the error is weighed.
    fn noise_model(&self) -> &NoiseModel;
    /// Writes the unwhitened error into `error` (length [`residual_dim`](Factor::residual_dim)) and,
    /// when `jacobian` is given, `∂e/∂δ` of every key side by side into it, column-major with
    /// `residual_dim` rows and one column per tangent dimension of each key in order.
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error>;
    /// A short name for messages (the type name by default).
    fn name(&self) -> &'static str {
        std::any::type_name::<Self>()
    }
    /// Whether the Jacobian is the same at every point: an affine error of vector-space variables
    /// (GTSAM's linear factors; false by default). The optimisers then whiten it and add its `JᵀJ`
    /// once per optimisation (unless a robust kernel reweighs it) and evaluate only the error after.
    ///
    /// ```
    /// use factorgraph::{Factor, Factor1, NoiseModel, Residual1, X};
    /// use nalgebra::{SMatrix, Vector2};
    /// struct Offset(Vector2<f64>); // e = x − o: affine, its Jacobian is the identity everywhere
    /// impl Residual1<2, 2> for Offset {
    ///     type V1 = Vector2<f64>;
    ///     fn residual(&self, x: &Vector2<f64>, j: Option<&mut SMatrix<f64, 2, 2>>) -> Vector2<f64> {
    ///         if let Some(j) = j {
    ///             *j = SMatrix::identity();
    ///         }
    ///         x - self.0
    ///     }
    ///     fn constant_jacobian(&self) -> bool {
    ///         true
    ///     }
    /// }
    /// let f = Factor1::new([X(0)], NoiseModel::isotropic(2, 0.1)?, Offset(Vector2::new(1.0, 2.0)))?;
    /// assert!(f.constant_jacobian());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    fn constant_jacobian(&self) -> bool {
        false
    }
}

/// The view of block `k` (columns `col .. col + dim`) of a column-major Jacobian with `rows` rows.
///
/// ```
/// let mut j = vec![0.0; 2 * 5];
/// factorgraph::factor::jacobian_block(&mut j, 2, 3, 2)[(1, 0)] = 7.0;
/// assert_eq!(j[3 * 2 + 1], 7.0);
/// ```
pub fn jacobian_block(jacobian: &mut [f64], rows: usize, col: usize, dim: usize) -> DMatrixViewMut<'_, f64> {
    DMatrixViewMut::from_slice(&mut jacobian[col * rows..(col + dim) * rows], rows, dim)
}

pub(crate) fn check_noise_dim(noise: &NoiseModel, m: usize, what: &str) -> Result<(), Error> {
    if noise.dim() == m {
        Ok(())
    } else {
        Err(Error::DimensionMismatch { what: format!("noise model of {what}"), expected: m, found: noise.dim() })
    }
}

pub(crate) fn check_var_dim(key: Key, found: usize, expected: usize) -> Result<(), Error> {
    if found == expected {
        Ok(())
    } else {
        Err(Error::DimensionMismatch { what: format!("tangent dimension of variable {key}"), expected, found })
    }
}

pub(crate) fn check_unique(keys: &[Key]) -> Result<(), Error> {
    for (i, k) in keys.iter().enumerate() {
        if keys[..i].contains(k) {
            return Err(Error::RepeatedKey(*k));
        }
    }
    Ok(())
}

macro_rules! typed_factor {
    ($(#[$doc:meta])* $trait:ident, $wrapper:ident, $n:literal, $( ($V:ident, $D:ident, $x:ident, $j:ident, $i:tt) ),+) => {
        $(#[$doc])*
        pub trait $trait<const M: usize, $(const $D: usize),+>: Send + Sync + 'static {
            $(
                /// A variable type this residual reads.
                type $V: Variable;
            )+
            /// The error `e` (unwhitened) and, when asked, its Jacobian with respect to each variable.
            fn residual(&self, $($x: &Self::$V, $j: Option<&mut SMatrix<f64, M, $D>>),+) -> SVector<f64, M>;
            /// Whether the Jacobian is the same at every point ([`Factor::constant_jacobian`]).
            fn constant_jacobian(&self) -> bool {
                false
            }
            /// What the factor calls: the error into `error` and, when asked, the Jacobians side by
            /// side into `jacobian` (column-major, `M` rows, the variables' blocks in order). The
            /// default calls [`residual`](Self::residual) with fixed-size blocks and copies them;
            /// override it only to write them in place.
            fn evaluate_into(&self, $($x: &Self::$V),+, error: &mut [f64], jacobian: Option<&mut [f64]>) {
                match jacobian {
                    None => {
                        let e = self.residual($($x, None),+);
                        error.copy_from_slice(e.as_slice());
                    }
                    Some(jac) => {
                        $( let mut $j = SMatrix::<f64, M, $D>::zeros(); )+
                        let e = self.residual($($x, Some(&mut $j)),+);
                        error.copy_from_slice(e.as_slice());
                        let mut off = 0;
                        $(
                            jac[off..off + M * $D].copy_from_slice($j.as_slice());
                            off += M * $D;
                        )+
                        let _ = off;
                    }
                }
            }
        }

        #[doc = concat!("A [`Factor`] made from a [`", stringify!($trait), "`], its keys and a noise model.")]
        pub struct $wrapper<R, const M: usize, $(const $D: usize),+> {
            keys: [Key; $n],
            noise: NoiseModel,
            residual: R,
        }

        impl<R: $trait<M, $($D),+>, const M: usize, $(const $D: usize),+> $wrapper<R, M, $($D),+> {
            /// Binds `residual` to `keys` under `noise`; an error if the noise dimension is not `M` or
            /// a key repeats.
            pub fn new(keys: [Key; $n], noise: NoiseModel, residual: R) -> Result<Self, Error> {
                check_noise_dim(&noise, M, std::any::type_name::<R>())?;
                check_unique(&keys)?;
                Ok($wrapper { keys, noise, residual })
            }
            /// The residual inside.
            pub fn residual(&self) -> &R {
                &self.residual
            }
        }

        impl<R: $trait<M, $($D),+>, const M: usize, $(const $D: usize),+> Factor for $wrapper<R, M, $($D),+> {
            fn keys(&self) -> &[Key] {
                &self.keys
            }
            fn residual_dim(&self) -> usize {
                M
            }
            fn noise_model(&self) -> &NoiseModel {
                &self.noise
            }
            fn name(&self) -> &'static str {
                std::any::type_name::<R>()
            }
            fn constant_jacobian(&self) -> bool {
                self.residual.constant_jacobian()
            }
            fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
                $(
                    let $x = values.get::<R::$V>(self.keys[$i])?;
                    check_var_dim(self.keys[$i], $x.dim(), $D)?;
                )+
                self.residual.evaluate_into($($x),+, error, jacobian);
                Ok(())
            }
        }
    };
}

typed_factor!(
    /// A residual on one variable with fixed dimensions: `M` error rows, `D1` tangent columns.
    ///
    /// A range measurement to a known beacon, in a few lines:
    /// ```
    /// use factorgraph::{Factor1, NoiseModel, Pose2, Residual1, X};
    /// use nalgebra::{SMatrix, Vector1, Vector2};
    /// struct Range { beacon: Vector2<f64>, range: f64 }
    /// impl Residual1<1, 3> for Range {
    ///     type V1 = Pose2;
    ///     fn residual(&self, x: &Pose2, j: Option<&mut SMatrix<f64, 1, 3>>) -> Vector1<f64> {
    ///         let d = self.beacon - x.translation();
    ///         let r = d.norm();
    ///         if let Some(j) = j {
    ///             // ∂r/∂δt = −(d/r)ᵀ R (the body-frame step moves the position by R δt)
    ///             let g = -x.rotation().unrotate(&d) / r;
    ///             *j = SMatrix::<f64, 1, 3>::new(g.x, g.y, 0.0);
    ///         }
    ///         Vector1::new(r - self.range)
    ///     }
    /// }
    /// let f = Factor1::new([X(0)], NoiseModel::isotropic(1, 0.1)?, Range { beacon: Vector2::new(3.0, 4.0), range: 5.0 })?;
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    Residual1, Factor1, 1, (V1, D1, x1, j1, 0)
);
typed_factor!(
    /// A residual on two variables with fixed dimensions (see [`Residual1`] for an example).
    Residual2, Factor2, 2, (V1, D1, x1, j1, 0), (V2, D2, x2, j2, 1)
);
typed_factor!(
    /// A residual on three variables with fixed dimensions (see [`Residual1`] for an example).
    Residual3, Factor3, 3, (V1, D1, x1, j1, 0), (V2, D2, x2, j2, 1), (V3, D3, x3, j3, 2)
);

/// A prior on one variable: `e = Log(p⁻¹ x)` (GTSAM's `PriorFactor`), `∂e/∂x = Jr⁻¹(e)`.
///
/// ```
/// use factorgraph::{NoiseModel, Pose2, PriorFactor, X};
/// let f = PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?;
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct PriorFactor<T: LieGroup> {
    key: [Key; 1],
    prior: T,
    noise: NoiseModel,
}

impl<T: LieGroup> PriorFactor<T> {
    /// A prior `prior` on `key`; the noise dimension must equal the tangent dimension.
    pub fn new(key: Key, prior: T, noise: NoiseModel) -> Result<Self, Error> {
        check_noise_dim(&noise, prior.dim(), "a prior factor")?;
        if !prior.is_finite() {
            return Err(Error::NonFinite(format!("the prior on {key}")));
        }
        Ok(PriorFactor { key: [key], prior, noise })
    }
    /// The prior value.
    pub fn prior(&self) -> &T {
        &self.prior
    }
}

impl<T: LieGroup> Factor for PriorFactor<T> {
    fn keys(&self) -> &[Key] {
        &self.key
    }
    fn residual_dim(&self) -> usize {
        self.prior.dim()
    }
    fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }
    fn name(&self) -> &'static str {
        "PriorFactor"
    }
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
        let x = values.get::<T>(self.key[0])?;
        let d = self.prior.dim();
        check_var_dim(self.key[0], x.dim(), d)?;
        self.prior.between(x).log(error);
        if let Some(j) = jacobian {
            T::inverse_right_jacobian(error).write_to(jacobian_block(j, d, 0, d));
        }
        Ok(())
    }
}

/// A relative measurement between two variables: `e = Log(m⁻¹ a⁻¹ b)` (GTSAM's `BetweenFactor`;
/// for vectors `e = (b − a) − m`). With `g = a⁻¹ b`, `b · Exp(δ)` moves `e` by `Jr⁻¹(e) δ`, and
/// `a · Exp(δ)` turns `g` into `Exp(−δ) g = g · Exp(−Ad(g⁻¹) δ)`, so `∂e/∂a = −Jr⁻¹(e) Ad(g⁻¹)`.
///
/// ```
/// use factorgraph::{BetweenFactor, NoiseModel, Pose2, X};
/// let odo = BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 0.0), NoiseModel::diagonal(&[0.1, 0.1, 0.05])?)?;
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct BetweenFactor<T: LieGroup> {
    keys: [Key; 2],
    measured: T,
    noise: NoiseModel,
}

impl<T: LieGroup> BetweenFactor<T> {
    /// A measurement `measured` of `a⁻¹ b`.
    pub fn new(a: Key, b: Key, measured: T, noise: NoiseModel) -> Result<Self, Error> {
        check_noise_dim(&noise, measured.dim(), "a between factor")?;
        check_unique(&[a, b])?;
        if !measured.is_finite() {
            return Err(Error::NonFinite(format!("the measurement between {a} and {b}")));
        }
        Ok(BetweenFactor { keys: [a, b], measured, noise })
    }
    /// The measurement.
    pub fn measured(&self) -> &T {
        &self.measured
    }
}

impl<T: LieGroup> Factor for BetweenFactor<T> {
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    fn residual_dim(&self) -> usize {
        self.measured.dim()
    }
    fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }
    fn name(&self) -> &'static str {
        "BetweenFactor"
    }
    fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
        let a = values.get::<T>(self.keys[0])?;
        let b = values.get::<T>(self.keys[1])?;
        let d = self.measured.dim();
        check_var_dim(self.keys[0], a.dim(), d)?;
        check_var_dim(self.keys[1], b.dim(), d)?;
        let g = a.between(b);
        self.measured.between(&g).log(error);
        if let Some(j) = jacobian {
            let (ja, jb) = j.split_at_mut(d * d);
            let jri = T::inverse_right_jacobian(error);
            (-(jri.clone() * g.inverse().adjoint())).write_to(DMatrixViewMut::from_slice(ja, d, d));
            jri.write_to(DMatrixViewMut::from_slice(&mut jb[..d * d], d, d));
        }
        Ok(())
    }
}
