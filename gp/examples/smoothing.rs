//! Gaussian-process smoothing without a planner: noisy GPS-like fixes of a boat turning at constant
//! speed, taken at irregular times, smoothed by the constant-velocity prior between one state per
//! fix. The smoothed track is several times closer to the truth than the raw fixes, and its
//! velocities, which no fix measures, come out of the prior.
//!
//! ```text
//! cargo run --release -p dgpmp2-gp --example smoothing
//! ```

use factorgraph::nalgebra::{SMatrix, Vector2, Vector4};
use factorgraph::{Factor1, FactorGraph, LevenbergMarquardt, NoiseModel, Residual1, Values, X};
use gp::Cv2;

/// A position fix of a `[x, y, vx, vy]` state: `e = p − z`.
struct Fix(Vector2<f64>);

impl Residual1<2, 4> for Fix {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 2, 4>>) -> Vector2<f64> {
        if let Some(j) = j {
            *j = SMatrix::<f64, 2, 4>::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        }
        Vector2::new(x[0] - self.0.x, x[1] - self.0.y)
    }
    fn constant_jacobian(&self) -> bool {
        true
    }
}

/// A deterministic stand-in for Gaussian noise (sums of sines), metres.
fn noise(k: usize, axis: usize) -> f64 {
    let k = k as f64 + 0.37 * axis as f64;
    3.0 * ((1.7 * k).sin() + (2.9 * k + 1.3).sin() * 0.6 + (5.3 * k + 0.4).sin() * 0.3)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // truth: 4 m/s on a circle of 150 m radius
    let truth = |t: f64| {
        let w = 4.0 / 150.0;
        Vector4::new(150.0 * (w * t).sin(), 150.0 * (1.0 - (w * t).cos()), 4.0 * (w * t).cos(), 4.0 * (w * t).sin())
    };
    let times: Vec<f64> = (0..120).map(|k| k as f64 * 1.0 + 0.3 * (k as f64 * 0.7).sin()).collect();
    let fixes: Vec<Vector2<f64>> = times
        .iter()
        .enumerate()
        .map(|(k, &t)| truth(t).fixed_rows::<2>(0) + Vector2::new(noise(k, 0), noise(k, 1)))
        .collect();
    let prior = Cv2::isotropic(0.05)?;
    let mut graph = FactorGraph::new();
    let mut initial = Values::new();
    let fix_noise = NoiseModel::isotropic(2, 3.0)?;
    for (k, (&t, z)) in times.iter().zip(&fixes).enumerate() {
        let key = X(k as u64);
        graph.add(Factor1::new([key], fix_noise.clone(), Fix(*z))?)?;
        initial.insert(key, Vector4::new(z.x, z.y, 0.0, 0.0))?;
        if k > 0 {
            graph.add(gp::prior_factor(X(k as u64 - 1), key, &prior, t - times[k - 1])?)?;
        }
    }
    let solution = LevenbergMarquardt::default().optimize(&graph, &initial)?;
    let rms =
        |e: &dyn Fn(usize) -> f64| ((0..times.len()).map(|k| e(k).powi(2)).sum::<f64>() / times.len() as f64).sqrt();
    let smoothed = |k: usize| solution.values.get::<Vector4<f64>>(X(k as u64)).copied().unwrap_or_default();
    let raw_err = rms(&|k| (fixes[k] - truth(times[k]).fixed_rows::<2>(0)).norm());
    let gp_err = rms(&|k| (smoothed(k).fixed_rows::<2>(0) - truth(times[k]).fixed_rows::<2>(0)).norm());
    let v_err = rms(&|k| (smoothed(k).fixed_rows::<2>(2) - truth(times[k]).fixed_rows::<2>(2)).norm());
    println!(
        "{} fixes over {:.0} s: position error (RMS) raw {raw_err:.2} m, smoothed {gp_err:.2} m",
        times.len(),
        times[times.len() - 1]
    );
    println!("velocity (never measured) error {v_err:.2} m/s of 4 m/s");
    assert!(gp_err < 0.5 * raw_err, "smoothing helps");
    assert!(v_err < 0.5, "velocities come out of the prior");
    Ok(())
}
