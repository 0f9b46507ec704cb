//! A variable of your own: a positive scale factor, the Lie group (ℝ₊, ×), in twenty lines (its
//! `Group` operations over any scalar and its `LieGroup` facts), a proptest strategy, the property
//! checks of its laws and of the prior and between factors' Jacobians (`testing::assert_lie_group`);
//! then a small estimation with it.
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example user_variable
//! ```

use factorgraph::autodiff::Real;
use factorgraph::nalgebra::Matrix1;
use factorgraph::testing::assert_lie_group;
use factorgraph::testing::proptest::prelude::*;
use factorgraph::testing::proptest::test_runner::{Config, TestRunner};
use factorgraph::{
    BetweenFactor, Error, FactorGraph, Group, LevenbergMarquardt, LieGroup, NoiseModel, PriorFactor, Values, X,
};

/// A positive scale, optimised through its logarithm: `s ⊕ δ = s · exp(δ)`, `local(a, b) = ln(b/a)`.
/// Written once over any scalar, so automatic differentiation can use it too.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scale<T = f64>(T);

impl<T: Real> Group<T> for Scale<T> {
    fn tangent_dim(&self) -> usize {
        1
    }
    fn compose(&self, o: &Self) -> Self {
        Scale(self.0 * o.0)
    }
    fn inverse(&self) -> Self {
        Scale(T::one() / self.0)
    }
    fn exp(xi: &[T]) -> Self {
        Scale(xi[0].exp())
    }
    fn log(&self, out: &mut [T]) {
        out[0] = self.0.ln();
    }
}

/// The adjoint and `Jr⁻¹` (both 1 here) come from the trait's dual-number defaults.
impl LieGroup for Scale {
    type Jacobian = Matrix1<f64>;
    type Over<T: Real> = Scale<T>;
    fn cast<T: Real>(&self) -> Scale<T> {
        Scale(T::constant(self.0))
    }
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.0 > 0.0
    }
}

/// Any scale in `[1e-3, 1e3]`, drawn log-uniformly.
fn any_scale() -> impl Strategy<Value = Scale> {
    (-3.0f64..3.0).prop_map(|e| Scale(10f64.powf(e)))
}

fn main() -> Result<(), Error> {
    // the laws and Jacobians, at 256 random points
    let mut runner = TestRunner::new(Config { failure_persistence: None, ..Config::default() });
    runner
        .run(&(any_scale(), any_scale(), -0.5f64..0.5), |(a, b, d)| assert_lie_group(&a, &b, &[d]))
        .map_err(|e| Error::InvalidProblem(format!("property failed: {e}")))?;
    println!("Scale: group laws and prior/between Jacobians hold at 256 random points");

    // a chain of scales: s0 = 2, each next one measured as 1.5 times the last
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Scale(2.0), NoiseModel::isotropic(1, 1e-3)?)?)?;
    let mut v = Values::new();
    for i in 0..5 {
        v.insert(X(i), Scale(1.0))?;
        if i > 0 {
            g.add(BetweenFactor::new(X(i - 1), X(i), Scale(1.5), NoiseModel::isotropic(1, 0.01)?)?)?;
        }
    }
    let s = LevenbergMarquardt::default().optimize(&g, &v)?;
    let last = s.values.get::<Scale>(X(4))?.0;
    println!("s4 = {last:.6} (2 · 1.5⁴ = {})", 2.0 * 1.5f64.powi(4));
    assert!((last - 2.0 * 1.5f64.powi(4)).abs() < 1e-6);
    Ok(())
}
