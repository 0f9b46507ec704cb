//! A variable of your own: a positive scale factor, the Lie group (ℝ₊, ×), with its `Variable` and
//! `LieGroup` implementations, a proptest strategy, and property checks of its laws and of the
//! prior and between factors' Jacobians; then a small estimation with it.
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example user_variable
//! ```

use factorgraph::nalgebra::DMatrixViewMut;
use factorgraph::testing::assert_jacobians;
use factorgraph::testing::proptest::prelude::*;
use factorgraph::testing::proptest::test_runner::{Config, TestRunner};
use factorgraph::{
    BetweenFactor, Error, FactorGraph, LevenbergMarquardt, LieGroup, NoiseModel, PriorFactor, Values, Variable, X,
};

/// A positive scale, optimised through its logarithm: `s ⊕ δ = s · exp(δ)`, `local(a, b) = ln(b/a)`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scale(f64);

impl Variable for Scale {
    fn dim(&self) -> usize {
        1
    }
    fn retract(&self, d: &[f64]) -> Self {
        Scale(self.0 * d[0].exp())
    }
    fn local(&self, other: &Self, out: &mut [f64]) {
        out[0] = (other.0 / self.0).ln();
    }
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.0 > 0.0
    }
}

impl LieGroup for Scale {
    fn between(&self, other: &Self) -> Self {
        Scale(other.0 / self.0)
    }
    fn prior_error(prior: &Self, x: &Self, e: &mut [f64], j: Option<DMatrixViewMut<'_, f64>>) -> Result<(), Error> {
        // e = ln(x/p): ∂e/∂δ = 1
        prior.local(x, e);
        if let Some(mut j) = j {
            j[(0, 0)] = 1.0;
        }
        Ok(())
    }
    fn between_error(
        m: &Self,
        a: &Self,
        b: &Self,
        e: &mut [f64],
        j: Option<(DMatrixViewMut<'_, f64>, DMatrixViewMut<'_, f64>)>,
    ) -> Result<(), Error> {
        // e = ln(b / (a m)): ∂e/∂δa = −1, ∂e/∂δb = 1
        e[0] = (b.0 / (a.0 * m.0)).ln();
        if let Some((mut ja, mut jb)) = j {
            ja[(0, 0)] = -1.0;
            jb[(0, 0)] = 1.0;
        }
        Ok(())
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
        .run(&(any_scale(), any_scale(), any_scale(), -0.5f64..0.5), |(a, b, m, d)| {
            let y = a.retract(&[d]);
            prop_assert!((a.local_vec(&y)[0] - d).abs() < 1e-12);
            let mut v = Values::new();
            v.insert(X(0), a).unwrap();
            v.insert(X(1), b).unwrap();
            assert_jacobians(&PriorFactor::new(X(0), m, NoiseModel::unit(1)).unwrap(), &v)?;
            assert_jacobians(&BetweenFactor::new(X(0), X(1), m, NoiseModel::unit(1)).unwrap(), &v)
        })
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
