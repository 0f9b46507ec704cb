//! iSAM2's dogleg step (GTSAM's `ISAM2DoglegParams`, `DoglegOptimizerImpl::Iterate`): from the
//! tree's Gauss-Newton solution `δ_n` and the steepest-descent (Cauchy) point
//! `δ_u = (‖g‖² / ‖R g‖²) g` with `g = Rᵀd` (the negative gradient of `½‖Rδ − d‖²` at 0), the
//! dogleg point within the trust radius; the radius grows when the whole graph's actual decrease
//! matches the model's (ρ ≥ 0.75) and shrinks when it does not (ρ < 0.25), and a step that raises
//! the error is shortened until it does not, as the batch [`Dogleg`](crate::Dogleg) does.

use nalgebra::DVector;

use super::Isam2;
use crate::Key;
use crate::key::KeyMap;
use crate::optimizer::dogleg_point;

/// The smallest trust radius (GTSAM's `deltaMin`-like floor): below it the step is zero.
const DELTA_MIN: f64 = 1e-5;

/// The most radii one update tries.
const MAX_TRIALS: usize = 40;

impl Isam2 {
    /// Replaces the dogleg step (and radius) from the tree as it now is.
    pub(super) fn take_dogleg_step(&mut self) {
        let Some((_, mut radius)) = self.step.take() else { return };
        let mut keys: Vec<Key> = self.delta.keys().copied().collect();
        keys.sort_unstable();
        let flat = |m: &KeyMap<DVector<f64>>| -> Vec<f64> {
            keys.iter()
                .flat_map(|k| m.get(k).map_or_else(|| vec![0.0; self.dims[k]], |v| v.as_slice().to_vec()))
                .collect()
        };
        let unflat = |x: &[f64]| -> KeyMap<DVector<f64>> {
            let mut m = KeyMap::default();
            let mut o = 0;
            for k in &keys {
                let d = self.dims[k];
                m.insert(*k, DVector::from_column_slice(&x[o..o + d]));
                o += d;
            }
            m
        };
        let g_map = self.tree.rt_d();
        let g = flat(&g_map);
        let gg: f64 = g.iter().map(|v| v * v).sum();
        let rg = self.tree.norms_against_d(&g_map).0;
        let alpha = if rg > 0.0 { gg / rg } else { 0.0 };
        let dx_u: Vec<f64> = g.iter().map(|v| alpha * v).collect();
        let dx_n = flat(&self.delta);
        let error_at = |step: &KeyMap<DVector<f64>>| -> f64 {
            let mut v = self.theta.clone();
            for (k, d) in step {
                if v.retract_key(*k, d.as_slice()).is_err() {
                    return f64::INFINITY;
                }
            }
            self.error(&v).unwrap_or(f64::INFINITY)
        };
        let error0 = self.error(&self.theta).unwrap_or(f64::INFINITY);
        let mut dx_d = vec![0.0; g.len()];
        let mut taken = None;
        for _ in 0..MAX_TRIALS {
            dogleg_point(radius, &dx_u, Some(&dx_n), &mut dx_d);
            let step = unflat(&dx_d);
            let (_, residual, d2) = self.tree.norms_against_d(&step);
            let predicted = 0.5 * d2 - 0.5 * residual;
            let new_error = error_at(&step);
            let norm = dx_d.iter().map(|v| v * v).sum::<f64>().sqrt();
            if predicted <= f64::EPSILON * error0.abs() {
                if new_error <= error0 {
                    taken = Some(step);
                }
                break;
            }
            let rho = (error0 - new_error) / predicted;
            if rho >= 0.25 {
                if rho >= 0.75 {
                    radius = radius.max(3.0 * norm);
                }
                taken = Some(step);
                break;
            }
            if rho >= 0.0 {
                radius = (0.5 * radius).max(DELTA_MIN);
                taken = Some(step);
                break;
            }
            if radius <= DELTA_MIN {
                break;
            }
            radius = (0.5 * radius).max(DELTA_MIN);
        }
        let step = taken.unwrap_or_else(|| keys.iter().map(|k| (*k, DVector::zeros(self.dims[k]))).collect());
        self.step = Some((step, radius));
    }
}
