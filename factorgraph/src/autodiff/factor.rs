//! Factors whose Jacobians are computed: by forward-mode dual numbers ([`AutoFactor1`],
//! [`AutoFactor2`], [`AutoFactor3`]) or by central differences on the manifold
//! ([`NumericFactor1`], [`NumericFactor2`], [`NumericFactor3`]).

use nalgebra::SVector;

use super::{AutoVariable, Dual, Real};
use crate::factor::{check_noise_dim, check_unique, check_var_dim};
use crate::{Error, Factor, Key, NoiseModel, Values, Variable};

macro_rules! auto_factor {
    ($(#[$doc:meta])* $trait:ident, $wrapper:ident, $n:literal, $( ($V:ident, $D:ident, $x:ident, $i:tt) ),+;
     $( ($PD:ident; $( $mode:ident $arg:ident ),+) ),+) => {
        $(#[$doc])*
        pub trait $trait<const M: usize, $(const $D: usize),+>: Send + Sync + 'static {
            $(
                /// A variable type this residual reads.
                type $V: AutoVariable;
            )+
            /// The error `e` (unwhitened), over any scalar.
            fn residual<T: Real>(&self, $($x: &<Self::$V as AutoVariable>::Repr<T>),+) -> SVector<T, M>;
        }

        #[doc = concat!("A [`Factor`] whose Jacobians are the dual-number derivatives of a [`", stringify!($trait), "`].")]
        pub struct $wrapper<R, const M: usize, $(const $D: usize),+> {
            keys: [Key; $n],
            noise: NoiseModel,
            residual: R,
        }

        impl<R: $trait<M, $($D),+>, const M: usize, $(const $D: usize),+> $wrapper<R, M, $($D),+> {
            /// Binds `residual` to `keys` under `noise`; an error if the noise dimension is not `M`, a
            /// key repeats, or a declared dimension is not its variable's.
            pub fn new(keys: [Key; $n], noise: NoiseModel, residual: R) -> Result<Self, Error> {
                check_noise_dim(&noise, M, std::any::type_name::<R>())?;
                check_unique(&keys)?;
                $( check_var_dim(keys[$i], <R::$V as AutoVariable>::DIM, $D)?; )+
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
            fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
                $( let $x = values.get::<R::$V>(self.keys[$i])?; )+
                let e = self.residual.residual::<f64>($(&$x.constant()),+);
                error.copy_from_slice(e.as_slice());
                let Some(jac) = jacobian else { return Ok(()) };
                // one pass per variable, seeding only its tangent: the others are constants
                let mut off = 0;
                $(
                    {
                        let seed: [Dual<$PD>; $PD] = std::array::from_fn(|k| Dual::variable(0.0, k));
                        let e = self.residual.residual::<Dual<$PD>>($( &auto_factor!(@arg $mode $arg seed) ),+);
                        for k in 0..$PD {
                            for r in 0..M {
                                jac[(off + k) * M + r] = e[r].eps[k];
                            }
                        }
                        off += $PD;
                    }
                )+
                let _ = off;
                Ok(())
            }
        }
    };
    // in one pass, the seeded variable is perturbed (p) and the others constant (c)
    (@arg p $x:ident $seed:ident) => {
        $x.perturbed(&$seed)
    };
    (@arg c $x:ident $seed:ident) => {
        $x.constant()
    };
}

auto_factor!(
    /// A residual on one variable, written once over any [`Real`] scalar; [`AutoFactor1`] computes
    /// its Jacobian with dual numbers.
    ///
    /// The range to a known beacon, without a derivative in sight:
    /// ```
    /// use factorgraph::autodiff::{AutoFactor1, AutoResidual1, Pose2T, Real};
    /// use factorgraph::{check_jacobians, NoiseModel, Pose2, Values, X};
    /// use nalgebra::{SVector, Vector2};
    /// struct Range { beacon: Vector2<f64>, range: f64 }
    /// impl AutoResidual1<1, 3> for Range {
    ///     type V1 = Pose2;
    ///     fn residual<T: Real>(&self, x: &Pose2T<T>) -> SVector<T, 1> {
    ///         let d = self.beacon.map(T::constant) - x.t;
    ///         SVector::<T, 1>::new((d.x * d.x + d.y * d.y).sqrt() - self.range)
    ///     }
    /// }
    /// let f = AutoFactor1::new([X(0)], NoiseModel::isotropic(1, 0.1)?, Range { beacon: Vector2::new(3.0, 4.0), range: 5.0 })?;
    /// let mut v = Values::new();
    /// v.insert(X(0), Pose2::new(0.5, -1.0, 0.3))?;
    /// check_jacobians(&f, &v)?; // the dual-number Jacobian agrees with central differences
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    AutoResidual1, AutoFactor1, 1, (V1, D1, x1, 0); (D1; p x1)
);
auto_factor!(
    /// A residual on two variables over any [`Real`] scalar (see [`AutoResidual1`]).
    AutoResidual2, AutoFactor2, 2, (V1, D1, x1, 0), (V2, D2, x2, 1); (D1; p x1, c x2), (D2; c x1, p x2)
);
auto_factor!(
    /// A residual on three variables over any [`Real`] scalar (see [`AutoResidual1`]).
    AutoResidual3, AutoFactor3, 3, (V1, D1, x1, 0), (V2, D2, x2, 1), (V3, D3, x3, 2);
    (D1; p x1, c x2, c x3), (D2; c x1, p x2, c x3), (D3; c x1, c x2, p x3)
);

/// Step of the central differences of the numeric factors, in tangent units.
pub const NUMERIC_STEP: f64 = 1e-6;

macro_rules! numeric_factor {
    ($(#[$doc:meta])* $trait:ident, $wrapper:ident, $n:literal, $( ($V:ident, $D:ident, $x:ident, $i:tt) ),+;
     $( ($PD:ident, $px:ident; $( $mode:ident $arg:ident ),+) ),+) => {
        $(#[$doc])*
        pub trait $trait<const M: usize, $(const $D: usize),+>: Send + Sync + 'static {
            $(
                /// A variable type this residual reads.
                type $V: Variable;
            )+
            /// The error `e` (unwhitened).
            fn residual(&self, $($x: &Self::$V),+) -> SVector<f64, M>;
        }

        #[doc = concat!("A [`Factor`] whose Jacobians are central differences (step [`NUMERIC_STEP`]) of a [`", stringify!($trait), "`] along each variable's retraction: for prototyping (two evaluations per tangent direction, and truncation error of about 1e-10 relative).")]
        pub struct $wrapper<R, const M: usize, $(const $D: usize),+> {
            keys: [Key; $n],
            noise: NoiseModel,
            residual: R,
        }

        impl<R: $trait<M, $($D),+>, const M: usize, $(const $D: usize),+> $wrapper<R, M, $($D),+> {
            /// Binds `residual` to `keys` under `noise`; an error if the noise dimension is not `M` or a
            /// key repeats.
            pub fn new(keys: [Key; $n], noise: NoiseModel, residual: R) -> Result<Self, Error> {
                check_noise_dim(&noise, M, std::any::type_name::<R>())?;
                check_unique(&keys)?;
                Ok($wrapper { keys, noise, residual })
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
            fn evaluate(&self, values: &Values, error: &mut [f64], jacobian: Option<&mut [f64]>) -> Result<(), Error> {
                $(
                    let $x = values.get::<R::$V>(self.keys[$i])?;
                    check_var_dim(self.keys[$i], $x.dim(), $D)?;
                )+
                let e = self.residual.residual($($x),+);
                error.copy_from_slice(e.as_slice());
                let Some(jac) = jacobian else { return Ok(()) };
                let mut off = 0;
                $(
                    for k in 0..$PD {
                        let mut d = [0.0; $PD];
                        d[k] = NUMERIC_STEP;
                        let plus = $px.retract(&d);
                        d[k] = -NUMERIC_STEP;
                        let minus = $px.retract(&d);
                        let ep = self.residual.residual($( numeric_factor!(@arg $mode $arg plus) ),+);
                        let em = self.residual.residual($( numeric_factor!(@arg $mode $arg minus) ),+);
                        for r in 0..M {
                            jac[(off + k) * M + r] = (ep[r] - em[r]) / (2.0 * NUMERIC_STEP);
                        }
                    }
                    off += $PD;
                )+
                let _ = off;
                Ok(())
            }
        }
    };
    // the moved variable (m) takes the shifted value, the others (c) their own
    (@arg m $x:ident $value:ident) => {
        &$value
    };
    (@arg c $x:ident $value:ident) => {
        $x
    };
}

numeric_factor!(
    /// A residual on one variable whose Jacobian [`NumericFactor1`] computes by central differences.
    ///
    /// ```
    /// use factorgraph::autodiff::{NumericFactor1, NumericResidual1};
    /// use factorgraph::{check_jacobians, NoiseModel, Pose2, Values, X};
    /// use nalgebra::SVector;
    /// struct Heading(f64);
    /// impl NumericResidual1<1, 3> for Heading {
    ///     type V1 = Pose2;
    ///     fn residual(&self, x: &Pose2) -> SVector<f64, 1> {
    ///         SVector::<f64, 1>::new(factorgraph::geometry::wrap_angle(x.theta() - self.0))
    ///     }
    /// }
    /// let f = NumericFactor1::new([X(0)], NoiseModel::isotropic(1, 0.1)?, Heading(0.5))?;
    /// let mut v = Values::new();
    /// v.insert(X(0), Pose2::new(1.0, 2.0, 0.2))?;
    /// check_jacobians(&f, &v)?;
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    NumericResidual1, NumericFactor1, 1, (V1, D1, x1, 0); (D1, x1; m x1)
);
numeric_factor!(
    /// A residual on two variables whose Jacobian [`NumericFactor2`] computes by central differences.
    NumericResidual2, NumericFactor2, 2, (V1, D1, x1, 0), (V2, D2, x2, 1); (D1, x1; m x1, c x2), (D2, x2; c x1, m x2)
);
numeric_factor!(
    /// A residual on three variables whose Jacobian [`NumericFactor3`] computes by central
    /// differences.
    NumericResidual3, NumericFactor3, 3, (V1, D1, x1, 0), (V2, D2, x2, 1), (V3, D3, x3, 2);
    (D1, x1; m x1, c x2, c x3), (D2, x2; c x1, m x2, c x3), (D3, x3; c x1, c x2, m x3)
);
