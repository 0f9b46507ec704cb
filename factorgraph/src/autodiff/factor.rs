//! Residuals whose Jacobians are computed, not written: [`AutoResidual1`], [`AutoResidual2`] and
//! [`AutoResidual3`], written once over a generic scalar. Each is a [`Residual1`](crate::Residual1)
//! (…`3`) too, so [`Factor1`](crate::Factor1) (…`3`) binds it to keys like a hand-written one;
//! [`AutoResidual1::DIFFERENTIATION`] chooses forward-mode dual numbers (exact to rounding, the
//! default) or central differences along each variable's retraction (step [`NUMERIC_STEP`]).

use nalgebra::{SMatrix, SVector};

use super::{Dual, Real};
use crate::{LieGroup, Residual1, Residual2, Residual3, Variable};

/// How an [`AutoResidual1`] (…`3`) is differentiated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Differentiation {
    /// Forward-mode dual numbers: one pass per variable with a [`Dual`] of its tangent dimension;
    /// exact to rounding.
    ForwardMode,
    /// Central differences (step [`NUMERIC_STEP`]) of the residual evaluated over `f64`: two
    /// evaluations per tangent direction and a truncation error of about 1e-10 relative. For
    /// prototyping, and for code that only runs on `f64`: compute on the arguments' `value()`s and
    /// return `T::constant(…)`, which over `f64` is the same number.
    CentralDifferences,
}

/// Step of the central differences, in tangent units.
pub const NUMERIC_STEP: f64 = 1e-6;

macro_rules! auto_residual {
    ($(#[$doc:meta])* $trait:ident, $hand:ident, $( ($V:ident, $D:ident, $x:ident, $j:ident) ),+;
     $( ($PD:ident, $px:ident, $pj:ident; $( $mode:ident $arg:ident ),+) ),+) => {
        $(#[$doc])*
        pub trait $trait<const M: usize, $(const $D: usize),+>: Send + Sync + 'static {
            $(
                /// A variable type this residual reads (its value over `T` is `<V as LieGroup>::Over<T>`:
                /// `Pose2<T>` for `Pose2`, `SVector<T, N>` for a vector).
                type $V: LieGroup;
            )+
            /// How the Jacobians are computed.
            const DIFFERENTIATION: Differentiation = Differentiation::ForwardMode;
            /// The error `e` (unwhitened), over any scalar.
            fn residual<T: Real>(&self, $($x: &<Self::$V as LieGroup>::Over<T>),+) -> SVector<T, M>;
        }

        impl<R: $trait<M, $($D),+>, const M: usize, $(const $D: usize),+> $hand<M, $($D),+> for R {
            $( type $V = R::$V; )+
            fn residual(&self, $($x: &Self::$V, $j: Option<&mut SMatrix<f64, M, $D>>),+) -> SVector<f64, M> {
                let e = $trait::residual::<f64>(self, $(&$x.cast()),+);
                $(
                    if let Some(jac) = $pj {
                        auto_residual!(@jacobian self, $trait, R, $PD, $px, jac.as_mut_slice(), $( $mode $arg ),+);
                    }
                )+
                e
            }
            fn evaluate_into(&self, $($x: &Self::$V),+, error: &mut [f64], jacobian: Option<&mut [f64]>) {
                let e = $trait::residual::<f64>(self, $(&$x.cast()),+);
                error.copy_from_slice(e.as_slice());
                let Some(jac) = jacobian else { return };
                // each variable's block in place, column-major with M rows
                let mut off = 0;
                $(
                    auto_residual!(@jacobian self, $trait, R, $PD, $px, &mut jac[off..off + M * $PD], $( $mode $arg ),+);
                    off += M * $PD;
                )+
                let _ = off;
            }
        }
    };
    // one variable's Jacobian block (column-major, M rows) into `$out`
    (@jacobian $self:ident, $trait:ident, $R:ident, $PD:ident, $px:ident, $out:expr, $( $mode:ident $arg:ident ),+) => {{
        let out: &mut [f64] = $out;
        match $R::DIFFERENTIATION {
            Differentiation::ForwardMode => {
                // seeding only this variable's tangent: the others are constants
                let seed: [Dual<$PD>; $PD] = std::array::from_fn(|k| Dual::variable(0.0, k));
                let d = $trait::residual::<Dual<$PD>>($self, $( &auto_residual!(@dual $mode $arg seed) ),+);
                for k in 0..$PD {
                    for r in 0..M {
                        out[k * M + r] = d[r].eps[k];
                    }
                }
            }
            Differentiation::CentralDifferences => {
                for k in 0..$PD {
                    let mut step = [0.0; $PD];
                    step[k] = NUMERIC_STEP;
                    let plus = $px.retract(&step);
                    step[k] = -NUMERIC_STEP;
                    let minus = $px.retract(&step);
                    let ep = $trait::residual::<f64>($self, $( &auto_residual!(@moved $mode $arg plus) ),+);
                    let em = $trait::residual::<f64>($self, $( &auto_residual!(@moved $mode $arg minus) ),+);
                    for r in 0..M {
                        out[k * M + r] = (ep[r] - em[r]) / (2.0 * NUMERIC_STEP);
                    }
                }
            }
        }
    }};
    // in a pass, the differentiated variable (p) is perturbed or moved, the others (c) constant
    (@dual p $x:ident $seed:ident) => {
        $x.perturbed(&$seed)
    };
    (@dual c $x:ident $seed:ident) => {
        $x.cast()
    };
    (@moved p $x:ident $value:ident) => {
        $value.cast()
    };
    (@moved c $x:ident $value:ident) => {
        $x.cast()
    };
}

auto_residual!(
    /// A residual on one variable, written once over any [`Real`] scalar, whose Jacobian is
    /// computed ([`Differentiation`]); as a [`Residual1`] it goes into a [`Factor1`](crate::Factor1).
    ///
    /// The range to a known beacon, without a derivative in sight:
    /// ```
    /// use factorgraph::autodiff::{AutoResidual1, Real};
    /// use factorgraph::{check_jacobians, Factor1, NoiseModel, Pose2, Values, X};
    /// use nalgebra::{SVector, Vector2};
    /// struct Range { beacon: Vector2<f64>, range: f64 }
    /// impl AutoResidual1<1, 3> for Range {
    ///     type V1 = Pose2;
    ///     fn residual<T: Real>(&self, x: &Pose2<T>) -> SVector<T, 1> {
    ///         let d = self.beacon.map(T::constant) - x.translation();
    ///         SVector::<T, 1>::new((d.x * d.x + d.y * d.y).sqrt() - self.range)
    ///     }
    /// }
    /// let f = Factor1::new([X(0)], NoiseModel::isotropic(1, 0.1)?, Range { beacon: Vector2::new(3.0, 4.0), range: 5.0 })?;
    /// let mut v = Values::new();
    /// v.insert(X(0), Pose2::new(0.5, -1.0, 0.3))?;
    /// check_jacobians(&f, &v)?; // the dual-number Jacobian agrees with central differences
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    ///
    /// The same by central differences, for code that runs on `f64` only:
    /// ```
    /// use factorgraph::autodiff::{AutoResidual1, Differentiation, Real};
    /// use factorgraph::{check_jacobians, Factor1, NoiseModel, Pose2, Values, X};
    /// use nalgebra::SVector;
    /// struct Heading(f64);
    /// impl AutoResidual1<1, 3> for Heading {
    ///     type V1 = Pose2;
    ///     const DIFFERENTIATION: Differentiation = Differentiation::CentralDifferences;
    ///     fn residual<T: Real>(&self, x: &Pose2<T>) -> SVector<T, 1> {
    ///         let e = factorgraph::geometry::wrap_angle(x.theta().value() - self.0);
    ///         SVector::<T, 1>::new(T::constant(e))
    ///     }
    /// }
    /// let f = Factor1::new([X(0)], NoiseModel::isotropic(1, 0.1)?, Heading(0.5))?;
    /// let mut v = Values::new();
    /// v.insert(X(0), Pose2::new(1.0, 2.0, 0.2))?;
    /// check_jacobians(&f, &v)?;
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    AutoResidual1, Residual1, (V1, D1, x1, j1); (D1, x1, j1; p x1)
);
auto_residual!(
    /// A residual on two variables over any [`Real`] scalar (see [`AutoResidual1`]); a
    /// [`Residual2`] for [`Factor2`](crate::Factor2).
    AutoResidual2, Residual2, (V1, D1, x1, j1), (V2, D2, x2, j2); (D1, x1, j1; p x1, c x2), (D2, x2, j2; c x1, p x2)
);
auto_residual!(
    /// A residual on three variables over any [`Real`] scalar (see [`AutoResidual1`]); a
    /// [`Residual3`] for [`Factor3`](crate::Factor3).
    AutoResidual3, Residual3, (V1, D1, x1, j1), (V2, D2, x2, j2), (V3, D3, x3, j3);
    (D1, x1, j1; p x1, c x2, c x3), (D2, x2, j2; c x1, p x2, c x3), (D3, x3, j3; c x1, c x2, p x3)
);

/// The factor of an [`AutoResidual1`]: [`Factor1`](crate::Factor1) (this alias is kept for one
/// release).
#[deprecated(note = "an AutoResidual1 is a Residual1: use Factor1")]
pub type AutoFactor1<R, const M: usize, const D1: usize> = crate::Factor1<R, M, D1>;
/// The factor of an [`AutoResidual2`]: [`Factor2`](crate::Factor2) (kept for one release).
#[deprecated(note = "an AutoResidual2 is a Residual2: use Factor2")]
pub type AutoFactor2<R, const M: usize, const D1: usize, const D2: usize> = crate::Factor2<R, M, D1, D2>;
/// The factor of an [`AutoResidual3`]: [`Factor3`](crate::Factor3) (kept for one release).
#[deprecated(note = "an AutoResidual3 is a Residual3: use Factor3")]
pub type AutoFactor3<R, const M: usize, const D1: usize, const D2: usize, const D3: usize> =
    crate::Factor3<R, M, D1, D2, D3>;
