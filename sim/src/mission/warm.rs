//! The plans a mission keeps between replans: the one being followed, and the kept COLREG seed's,
//! resampled at the next plan's support times to warm-start it.

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target};
use planning::planner::{Plan, Problem};
use planning::state::{position, velocity};

/// The plan being followed, with absolute times.
pub(super) struct Followed {
    pub(super) t0: f64,
    pub(super) plan: Plan,
}

impl Followed {
    /// The plan's state at absolute time `t` (linear between dense samples; held at the end).
    pub(super) fn at(&self, t: f64) -> Vector4<f64> {
        let d = &self.plan.dense;
        let s = t - self.t0;
        let k = d.partition_point(|q| q.0 <= s);
        match (k.checked_sub(1).and_then(|i| d.get(i)), d.get(k)) {
            (Some(a), Some(b)) if b.0 > a.0 => a.1 + (b.1 - a.1) * ((s - a.0) / (b.0 - a.0)),
            (Some(a), _) => {
                let mut x = a.1;
                if k == d.len() {
                    x[2] = 0.0;
                    x[3] = 0.0;
                }
                x
            }
            (None, Some(b)) => b.1,
            (None, None) => Vector4::zeros(),
        }
    }

    /// The plan's state at absolute time `t`, continued beyond its end at its last velocity (a warm
    /// start for a plan whose arrival time is free: its end lies on the goal's line, and the
    /// continuation stays on it).
    pub(super) fn continued(&self, t: f64) -> Vector4<f64> {
        match self.plan.dense.last() {
            Some(&(end, last)) if t - self.t0 > end => coast(last, t - self.t0 - end),
            _ => self.at(t),
        }
    }

    /// `(t, position, velocity)` samples in absolute time, for the autopilot.
    pub(super) fn path(&self) -> Vec<(f64, Vector2<f64>, Vector2<f64>)> {
        self.plan.dense.iter().map(|(t, x)| (self.t0 + t, position(x), velocity(x))).collect()
    }
}

/// State `x` carried on `dt` seconds at its own velocity (a plan continued beyond its end).
fn coast(x: Vector4<f64>, dt: f64) -> Vector4<f64> {
    let v = velocity(&x);
    let p = x.xy() + v * dt;
    Vector4::new(p.x, p.y, v.x, v.y)
}

/// Whether support states spread evenly over `horizon` seconds pass within `fraction` of a target's
/// safe radius (`entering`: only of a target they start outside of).
pub(super) fn within_r(
    support: &[Vector4<f64>],
    horizon: f64,
    targets: &[Target],
    model: &DynamicModel,
    (fraction, entering): (f64, bool),
) -> bool {
    let n = support.len().saturating_sub(1).max(1) as f64;
    let samples: Vec<(f64, Vector4<f64>)> =
        support.iter().enumerate().map(|(i, x)| (horizon * i as f64 / n, *x)).collect();
    targets.iter().any(|tg| {
        let r = model.safe_radius(tg);
        let outside = support.first().is_none_or(|x| (x.xy() - tg.position).norm() >= r);
        (outside || !entering) && planning::planner::closest_approach(&samples, tg).0 < fraction * r
    })
}

/// The kept COLREG seed's last plan warm-starts the next unless it runs into this fraction of a
/// target's R (near the centre, where the risk's gradient vanishes and the optimiser would stay).
pub(super) const SEED_WARM_UNLESS: (f64, bool) = (0.5, true);

/// The kept COLREG seed's last optimised support states, planned at `t0` over `horizon` seconds.
pub(super) struct SeedPlan {
    pub(super) t0: f64,
    pub(super) horizon: f64,
    pub(super) support: Vec<Vector4<f64>>,
}

impl SeedPlan {
    /// Its states at the `n + 1` support times of a plan from `t` over `horizon` seconds: cubic
    /// Hermite between its support states (the constant-velocity GP's mean between two states),
    /// held at its end; the first is the new start and the last the new goal. With `free_arrival`
    /// (the plans' arrival time is free, `PlannerSettings::free_arrival`), continued beyond its
    /// end at its last velocity instead, and the last state is its own.
    pub(super) fn resample(
        &self,
        t: f64,
        horizon: f64,
        n: usize,
        p: &Problem,
        free_arrival: bool,
    ) -> Vec<Vector4<f64>> {
        let m = self.support.len().saturating_sub(1).max(1);
        let dt = self.horizon / m as f64;
        (0..=n)
            .map(|i| {
                if i == 0 {
                    return p.start;
                }
                if i == n && !free_arrival {
                    return p.goal;
                }
                let s = (t + horizon * i as f64 / n as f64 - self.t0) / dt;
                if let Some(last) = self.support.last().filter(|_| free_arrival && s > m as f64) {
                    return coast(*last, (s - m as f64) * dt);
                }
                let k = (s.floor().max(0.0) as usize).min(m - 1);
                let (a, b) = (self.support[k], self.support[(k + 1).min(self.support.len() - 1)]);
                let u = (s - k as f64).clamp(0.0, 1.0);
                let (pa, va, pb, vb) = (position(&a), velocity(&a), position(&b), velocity(&b));
                let (u2, u3) = (u * u, u * u * u);
                let pos = pa * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + va * (dt * (u3 - 2.0 * u2 + u))
                    + pb * (-2.0 * u3 + 3.0 * u2)
                    + vb * (dt * (u3 - u2));
                let vel = (pa * (6.0 * u2 - 6.0 * u) + pb * (6.0 * u - 6.0 * u2)) / dt
                    + va * (3.0 * u2 - 4.0 * u + 1.0)
                    + vb * (3.0 * u2 - 2.0 * u);
                Vector4::new(pos.x, pos.y, vel.x, vel.y)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use planning::map::OccupancyGrid;
    use planning::sdf::SignedDistanceField;

    use super::*;

    #[test]
    fn a_seed_plan_resamples_its_own_line_exactly() {
        // a constant-velocity line planned at t0 = 2 s over 40 s in 8 intervals, resampled from
        // t = 5 s over 30 s in 6: the Hermite cubic of a line is the line
        let v = Vector2::new(1.0, 2.0);
        let support: Vec<Vector4<f64>> =
            (0..=8).map(|i| 5.0 * i as f64).map(|s| Vector4::new(v.x * s, v.y * s, v.x, v.y)).collect();
        let seed = SeedPlan { t0: 2.0, horizon: 40.0, support };
        let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 10, 10, &[]).unwrap();
        let p = Problem {
            sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
            body: Default::default(),
            start: Vector4::new(-1.0, -1.0, 0.0, 0.0),
            goal: Vector4::new(9.0, 9.0, 0.0, 0.0),
            targets: vec![],
        };
        let out = seed.resample(5.0, 30.0, 6, &p, false);
        assert_eq!(out.len(), 7);
        assert_eq!((out[0], out[6]), (p.start, p.goal));
        for (i, x) in out.iter().enumerate().take(6).skip(1) {
            let s = 3.0 + 5.0 * i as f64;
            let want = Vector4::new(v.x * s, v.y * s, v.x, v.y);
            assert!((x - want).norm() < 1e-9, "{i}: {x:?} vs {want:?}");
        }
        // past the plan's end: held at its last state
        let late = seed.resample(100.0, 30.0, 2, &p, false);
        assert!((late[1].xy() - Vector2::new(40.0, 80.0)).norm() < 1e-9, "{:?}", late[1]);
        // with a free arrival: continued along the line beyond its end, the last state its own
        let free = seed.resample(5.0, 60.0, 6, &p, true);
        for (i, x) in free.iter().enumerate().skip(1) {
            let s = 3.0 + 10.0 * i as f64;
            let want = Vector4::new(v.x * s, v.y * s, v.x, v.y);
            assert!((x - want).norm() < 1e-9, "{i}: {x:?} vs {want:?}");
        }
    }
}
