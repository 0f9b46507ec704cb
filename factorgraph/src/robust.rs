//! Robust kernels (M-estimators): the [`RobustKernel`] trait and GTSAM's four built-ins,
//! [`Huber`], [`Cauchy`], [`Tukey`] and [`GemanMcClure`].
//!
//! A kernel is applied as GTSAM applies it (`mEstimator::reweight`): a factor's whitened error
//! `w` and Jacobian are both scaled by `√weight(‖w‖)`, and its loss is `loss(‖w‖)`
//! ([`NoiseModel::robust`](crate::NoiseModel::robust)).
//!
//! A kernel of your own is a type with `loss` and `weight`; the optimisers treat it like a
//! built-in. Welsch's kernel, for example:
//!
//! ```
//! use factorgraph::{NoiseModel, RobustKernel};
//! #[derive(Debug)]
//! struct Welsch { c: f64 }
//! impl RobustKernel for Welsch {
//!     fn loss(&self, r: f64) -> f64 {
//!         0.5 * self.c * self.c * (1.0 - (-(r * r) / (self.c * self.c)).exp())
//!     }
//!     fn weight(&self, r: f64) -> f64 {
//!         (-(r * r) / (self.c * self.c)).exp()
//!     }
//! }
//! let noise = NoiseModel::robust(Welsch { c: 2.0 }, NoiseModel::isotropic(2, 0.1)?)?;
//! assert!(noise.is_robust());
//! # Ok::<(), factorgraph::Error>(())
//! ```

use std::fmt::Debug;

use crate::Error;
use crate::noise::in_range;

/// An M-estimator: its loss `ρ(r)` of the whitened error norm `r ≥ 0` and its IRLS weight
/// `w(r) = ρ'(r)/r`.
///
/// `loss` should satisfy `ρ(0) = 0` and `ρ(r) ≤ r²/2`, and `weight` should lie in `[0, 1]`; a weight
/// that is negative or not finite makes the factor's loss NaN, which the optimisers report as an
/// error naming the factor.
pub trait RobustKernel: Debug + Send + Sync + 'static {
    /// The loss `ρ(r)`.
    fn loss(&self, r: f64) -> f64;
    /// The weight `w(r) = ρ'(r)/r`.
    fn weight(&self, r: f64) -> f64;
}

/// The thresholds the built-in kernels accept, in whitened units (standard deviations): below
/// 1e-6 or above 1e6 their squares and quotients leave the range of `f64` for ordinary residuals
/// (Cauchy at 1e-300 gives `0 · ln ∞`), and no practical kernel is tuned so far from one standard
/// deviation.
pub const PARAMETER_RANGE: (f64, f64) = (1e-6, 1e6);

macro_rules! kernel {
    ($(#[$doc:meta])* $name:ident, $param:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            k: f64,
        }

        impl $name {
            #[doc = concat!("The kernel with threshold `", $param, "` in [`PARAMETER_RANGE`]; an error naming the value otherwise.")]
            pub fn new(k: f64) -> Result<$name, Error> {
                in_range(|| format!("the threshold of the {} kernel", stringify!($name)), k, PARAMETER_RANGE)?;
                Ok($name { k })
            }
            /// The threshold.
            pub fn threshold(&self) -> f64 {
                self.k
            }
        }
    };
}

kernel!(
    /// Huber: `ρ = r²/2` for `|r| ≤ k`, `k(|r| − k/2)` beyond; `w = min(1, k/|r|)`.
    ///
    /// ```
    /// use factorgraph::{Huber, RobustKernel};
    /// let h = Huber::new(1.0)?;
    /// assert_eq!((h.weight(0.5), h.weight(4.0), h.loss(4.0)), (1.0, 0.25, 3.5));
    /// assert!(Huber::new(1e-300).is_err());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    Huber,
    "k"
);
kernel!(
    /// Cauchy: `ρ = k²/2 · ln(1 + r²/k²)`; `w = 1/(1 + r²/k²)`.
    Cauchy,
    "k"
);
kernel!(
    /// Tukey's biweight: `ρ = c²/6 · (1 − (1 − r²/c²)³)` for `|r| ≤ c`, `c²/6` beyond;
    /// `w = (1 − r²/c²)²` inside, 0 beyond.
    Tukey,
    "c"
);
kernel!(
    /// Geman-McClure: `ρ = ½ c² r² / (c² + r²)`; `w = c⁴/(c² + r²)²`.
    GemanMcClure,
    "c"
);

impl RobustKernel for Huber {
    fn loss(&self, r: f64) -> f64 {
        let k = self.k;
        if r.abs() <= k { 0.5 * r * r } else { k * (r.abs() - 0.5 * k) }
    }
    fn weight(&self, r: f64) -> f64 {
        if r.abs() <= self.k { 1.0 } else { self.k / r.abs() }
    }
}

impl RobustKernel for Cauchy {
    fn loss(&self, r: f64) -> f64 {
        let k = self.k;
        0.5 * k * k * (r * r / (k * k)).ln_1p()
    }
    fn weight(&self, r: f64) -> f64 {
        1.0 / (1.0 + r * r / (self.k * self.k))
    }
}

impl RobustKernel for Tukey {
    fn loss(&self, r: f64) -> f64 {
        let c2 = self.k * self.k;
        if r.abs() <= self.k {
            let t = 1.0 - r * r / c2;
            c2 / 6.0 * (1.0 - t * t * t)
        } else {
            c2 / 6.0
        }
    }
    fn weight(&self, r: f64) -> f64 {
        if r.abs() <= self.k {
            let t = 1.0 - r * r / (self.k * self.k);
            t * t
        } else {
            0.0
        }
    }
}

impl RobustKernel for GemanMcClure {
    fn loss(&self, r: f64) -> f64 {
        let c2 = self.k * self.k;
        0.5 * c2 * r * r / (c2 + r * r)
    }
    fn weight(&self, r: f64) -> f64 {
        // c⁴/(c² + r²)² written as a square of a ratio, which cannot overflow
        let q = self.k * self.k / (self.k * self.k + r * r);
        q * q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn numeric_weight(k: &dyn RobustKernel, r: f64) -> f64 {
        let h = 1e-6 * r.max(1e-3);
        (k.loss(r + h) - k.loss(r - h)) / (2.0 * h) / r
    }

    proptest! {
        /// w(r) = ρ'(r)/r for every kernel (the defining relation of IRLS weights), and ρ ≤ r²/2.
        #[test]
        fn robust_weights_match_their_losses(r in 0.01f64..20.0, k in 0.1f64..5.0) {
            let kernels: [Box<dyn RobustKernel>; 4] = [
                Box::new(Huber::new(k).unwrap()),
                Box::new(Cauchy::new(k).unwrap()),
                Box::new(Tukey::new(k).unwrap()),
                Box::new(GemanMcClure::new(k).unwrap()),
            ];
            for kernel in &kernels {
                // skip the kink of Huber and Tukey
                if (r - k).abs() < 1e-3 { continue; }
                let w = kernel.weight(r);
                let wn = numeric_weight(kernel.as_ref(), r);
                prop_assert!((w - wn).abs() < 1e-5 * (1.0 + w.abs()), "{kernel:?} r={r}: {w} vs {wn}");
                prop_assert!(kernel.loss(r) <= 0.5 * r * r + 1e-12);
                prop_assert!((0.0..=1.0).contains(&w));
            }
        }
    }
}
