//! Forward-mode dual numbers with `N` derivative components, and the [`Real`] trait that residuals
//! are written over.

// The element-wise loops index several fixed-length arrays at once; they unroll as written.
#![allow(clippy::needless_range_loop)]

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

/// A scalar a residual can be computed in: `f64` for values, [`Dual`] for values with derivatives.
///
/// Write residuals once, generic over `T: Real`; mix in constants with [`Real::constant`] and
/// branch on [`Real::value`] (a branch is taken by value, its derivative is that branch's).
///
/// ```
/// use factorgraph::autodiff::{Dual, Real};
/// fn f<T: Real>(x: T) -> T {
///     x * x.sin() + T::constant(2.0)
/// }
/// let y = f(Dual::<1>::variable(0.5, 0));
/// assert!((y.value() - (0.5 * 0.5f64.sin() + 2.0)).abs() < 1e-15);
/// assert!((y.derivative(0) - (0.5f64.sin() + 0.5 * 0.5f64.cos())).abs() < 1e-15);
/// ```
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + Zero
    + One
{
    /// A constant (zero derivative).
    fn constant(v: f64) -> Self;
    /// The value, without derivatives.
    fn value(self) -> f64;
    /// `sin`.
    fn sin(self) -> Self;
    /// `cos`.
    fn cos(self) -> Self;
    /// `(sin, cos)`.
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// `tan`.
    fn tan(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// `asin`.
    fn asin(self) -> Self;
    /// `acos`.
    fn acos(self) -> Self;
    /// `√self`; its derivative at 0 is infinite.
    fn sqrt(self) -> Self;
    /// `eˢᵉˡᶠ`.
    fn exp(self) -> Self;
    /// `ln`.
    fn ln(self) -> Self;
    /// `|self|` (derivative `sign(self)`).
    fn abs(self) -> Self;
    /// `selfⁿ`.
    fn powi(self, n: i32) -> Self;
}

impl Real for f64 {
    fn constant(v: f64) -> Self {
        v
    }
    fn value(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn tan(self) -> Self {
        f64::tan(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    fn asin(self) -> Self {
        f64::asin(self)
    }
    fn acos(self) -> Self {
        f64::acos(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln(self) -> Self {
        f64::ln(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
}

/// A dual number `a + Σ bᵢ εᵢ` with `εᵢ εⱼ = 0`: the value and its `N` partial derivatives,
/// carried through every operation (forward-mode automatic differentiation).
///
/// The derivatives are a plain `[f64; N]`: every operation is a fixed-length loop the compiler
/// unrolls and vectorises, with no allocation and no branch on whether derivatives are present.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub re: f64,
    /// The partial derivatives.
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant.
    pub fn new(re: f64) -> Self {
        Dual { re, eps: [0.0; N] }
    }
    /// The `i`-th independent variable at value `re` (derivative 1 in component `i`).
    pub fn variable(re: f64, i: usize) -> Self {
        let mut eps = [0.0; N];
        eps[i] = 1.0;
        Dual { re, eps }
    }
    /// `∂/∂xᵢ`.
    pub fn derivative(&self, i: usize) -> f64 {
        self.eps[i]
    }
    /// `f(self)` from `f(re)` and `f'(re)` (the chain rule).
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut eps = self.eps;
        eps.iter_mut().for_each(|e| *e *= df);
        Dual { re: f, eps }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.re += o.re;
        for i in 0..N {
            self.eps[i] += o.eps[i];
        }
        self
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.re -= o.re;
        for i in 0..N {
            self.eps[i] -= o.eps[i];
        }
        self
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut eps = [0.0; N];
        for i in 0..N {
            eps[i] = self.eps[i] * o.re + self.re * o.eps[i];
        }
        Dual { re: self.re * o.re, eps }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let re = self.re * inv;
        let mut eps = [0.0; N];
        for i in 0..N {
            eps[i] = (self.eps[i] - re * o.eps[i]) * inv;
        }
        Dual { re, eps }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        self.eps.iter_mut().for_each(|e| *e = -*e);
        self
    }
}

macro_rules! assign_ops {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl<const N: usize> $tr for Dual<N> {
            #[inline(always)]
            fn $f(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: f64) -> Self {
        self.re += o;
        self
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: f64) -> Self {
        self.re -= o;
        self
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        self.chain(self.re * o, o)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        self * (1.0 / o)
    }
}

impl<const N: usize> Zero for Dual<N> {
    fn zero() -> Self {
        Dual::new(0.0)
    }
    fn is_zero(&self) -> bool {
        self.re == 0.0 && self.eps.iter().all(|e| *e == 0.0)
    }
}

impl<const N: usize> One for Dual<N> {
    fn one() -> Self {
        Dual::new(1.0)
    }
}

impl<const N: usize> Real for Dual<N> {
    fn constant(v: f64) -> Self {
        Dual::new(v)
    }
    fn value(self) -> f64 {
        self.re
    }
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c)
    }
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    fn tan(self) -> Self {
        let t = self.re.tan();
        self.chain(t, 1.0 + t * t)
    }
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy − y dx) / (x² + y²)
        let (y, xr) = (self.re, x.re);
        let r2 = xr * xr + y * y;
        let mut eps = [0.0; N];
        for i in 0..N {
            eps[i] = (xr * self.eps[i] - y * x.eps[i]) / r2;
        }
        Dual { re: y.atan2(xr), eps }
    }
    fn asin(self) -> Self {
        self.chain(self.re.asin(), 1.0 / (1.0 - self.re * self.re).sqrt())
    }
    fn acos(self) -> Self {
        self.chain(self.re.acos(), -1.0 / (1.0 - self.re * self.re).sqrt())
    }
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.chain(s, 0.5 / s)
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    fn ln(self) -> Self {
        self.chain(self.re.ln(), 1.0 / self.re)
    }
    fn abs(self) -> Self {
        if self.re < 0.0 { -self } else { self }
    }
    fn powi(self, n: i32) -> Self {
        self.chain(self.re.powi(n), f64::from(n) * self.re.powi(n - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(f: impl Fn(Dual<1>) -> Dual<1>, g: impl Fn(f64) -> f64, x: f64) {
        let d = f(Dual::variable(x, 0));
        let h = 1e-6;
        let numeric = (g(x + h) - g(x - h)) / (2.0 * h);
        assert!((d.re - g(x)).abs() < 1e-14, "value at {x}");
        assert!((d.eps[0] - numeric).abs() < 1e-7 * (1.0 + numeric.abs()), "{} vs {numeric} at {x}", d.eps[0]);
    }

    #[test]
    fn every_operation_differentiates() {
        for x in [0.3, 0.7, -0.4, 1.3] {
            check(|v| v.sin(), f64::sin, x);
            check(|v| v.cos(), f64::cos, x);
            check(|v| v.tan(), f64::tan, x);
            check(|v| v.asin(), f64::asin, x.clamp(-0.9, 0.9));
            check(|v| v.acos(), f64::acos, x.clamp(-0.9, 0.9));
            check(|v| v.exp(), f64::exp, x);
            check(|v| v.abs(), f64::abs, x);
            check(|v| v.powi(3), |y| y.powi(3), x);
            check(|v| v * v / (v + 2.0) - v * 3.0, |y| y * y / (y + 2.0) - y * 3.0, x);
            check(|v| v.atan2(Dual::new(0.5) + v * v), |y| y.atan2(0.5 + y * y), x);
            check(|v| -(v / 4.0) - 1.0, |y| -(y / 4.0) - 1.0, x);
        }
        for x in [0.3, 2.0] {
            check(|v| v.sqrt(), f64::sqrt, x);
            check(|v| v.ln(), f64::ln, x);
        }
    }
}
