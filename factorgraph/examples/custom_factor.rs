//! A factor of your own with a hand-written Jacobian: the range from a pose to known beacons
//! (a "GPS-denied" localisation), checked against numerical differences before it is used.
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example custom_factor
//! ```

use factorgraph::nalgebra::{SMatrix, Vector1, Vector2};
use factorgraph::{
    Error, Factor1, FactorGraph, LevenbergMarquardt, NoiseModel, Pose2, Residual1, Values, X, check_jacobians,
};

/// `e = ‖b − t‖ − r`: one range to beacon `b`.
struct Range {
    beacon: Vector2<f64>,
    range: f64,
}

impl Residual1<1, 3> for Range {
    type V1 = Pose2;
    fn residual(&self, x: &Pose2, j: Option<&mut SMatrix<f64, 1, 3>>) -> Vector1<f64> {
        // Pose2::range_jac gives the range and its Jacobian with respect to the pose's retraction
        let mut h = factorgraph::nalgebra::RowVector3::zeros();
        let r = x.range_jac(&self.beacon, j.is_some().then_some(&mut h), None);
        if let Some(j) = j {
            *j = h;
        }
        Vector1::new(r - self.range)
    }
}

fn main() -> Result<(), Error> {
    let truth = Pose2::new(3.0, 4.0, 0.5);
    let beacons = [Vector2::new(0.0, 0.0), Vector2::new(10.0, 0.0), Vector2::new(0.0, 10.0), Vector2::new(8.0, 9.0)];
    let mut g = FactorGraph::new();
    let mut v = Values::new();
    v.insert(X(0), Pose2::new(5.0, 5.0, 0.0))?;
    for b in beacons {
        let f = Factor1::new(
            [X(0)],
            NoiseModel::isotropic(1, 0.05)?,
            Range { beacon: b, range: (b - truth.translation()).norm() },
        )?;
        check_jacobians(&f, &v)?; // an error naming the entry if the hand Jacobian were wrong
        g.add(f)?;
    }
    let s = LevenbergMarquardt::default().optimize(&g, &v)?;
    let x = s.values.get::<Pose2>(X(0))?;
    println!(
        "position ({:.4}, {:.4}), true ({}, {}); final error {:.2e}",
        x.x(),
        x.y(),
        truth.x(),
        truth.y(),
        s.report.final_error
    );
    assert!((x.translation() - truth.translation()).norm() < 1e-6);
    Ok(())
}
