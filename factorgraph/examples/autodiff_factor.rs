//! The same range factor as `custom_factor`, written once over a generic scalar: the Jacobian
//! comes from dual numbers. Its Jacobian is compared with the hand-written one of
//! `Pose2::range_jac`.
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example autodiff_factor
//! ```

use factorgraph::autodiff::{AutoResidual1, Real};
use factorgraph::nalgebra::{RowVector3, SVector, Vector2};
use factorgraph::{Error, Factor, Factor1, FactorGraph, LevenbergMarquardt, NoiseModel, Pose2, Values, X};

struct Range {
    beacon: Vector2<f64>,
    range: f64,
}

impl AutoResidual1<1, 3> for Range {
    type V1 = Pose2;
    fn residual<T: Real>(&self, x: &Pose2<T>) -> SVector<T, 1> {
        let d = self.beacon.map(T::constant) - x.translation();
        SVector::<T, 1>::new((d.x * d.x + d.y * d.y).sqrt() - self.range)
    }
}

fn main() -> Result<(), Error> {
    let truth = Pose2::new(3.0, 4.0, 0.5);
    let beacons = [Vector2::new(0.0, 0.0), Vector2::new(10.0, 0.0), Vector2::new(0.0, 10.0), Vector2::new(8.0, 9.0)];
    let start = Pose2::new(5.0, 5.0, 0.0);
    let mut g = FactorGraph::new();
    let mut v = Values::new();
    v.insert(X(0), start)?;
    for b in beacons {
        let f = Factor1::new(
            [X(0)],
            NoiseModel::isotropic(1, 0.05)?,
            Range { beacon: b, range: (b - truth.translation()).norm() },
        )?;
        let (mut e, mut j) = ([0.0], [0.0; 3]);
        f.evaluate(&v, &mut e, Some(&mut j))?;
        let mut hand = RowVector3::zeros();
        start.range_jac(&b, Some(&mut hand), None);
        println!("beacon ({}, {}): dual-number Jacobian {j:?}, hand {:?}", b.x, b.y, hand.as_slice());
        assert!(j.iter().zip(hand.iter()).all(|(a, h)| (a - h).abs() < 1e-12));
        g.add(f)?;
    }
    let s = LevenbergMarquardt::default().optimize(&g, &v)?;
    let x = s.values.get::<Pose2>(X(0))?;
    println!("position ({:.4}, {:.4}), true ({}, {})", x.x(), x.y(), truth.x(), truth.y());
    assert!((x.translation() - truth.translation()).norm() < 1e-6);
    Ok(())
}
