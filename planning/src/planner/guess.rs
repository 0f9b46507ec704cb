//! Where a plan's optimisation starts when no warm start is given: the straight line, bent to
//! starboard when it would meet a target.

use nalgebra::{Vector2, Vector4};

use super::{Planner, Problem, closest_approach, position};
use crate::dynamic::Target;

impl Planner {
    /// The straight line from start to goal at constant velocity `(goal − start) / T`.
    pub fn straight_line(&self, problem: &Problem) -> Vec<Vector4<f64>> {
        let n = self.settings.intervals;
        let (a, b) = (problem.start.fixed_rows::<2>(0), problem.goal.fixed_rows::<2>(0));
        let v = (b - a) / self.settings.total_time_s;
        (0..=n)
            .map(|i| {
                let p = a + (b - a) * (i as f64 / n as f64);
                Vector4::new(p.x, p.y, v.x, v.y)
            })
            .collect()
    }

    /// The initial guess: the straight line, bent to starboard when it would meet a target.
    ///
    /// A Gaussian risk has zero gradient at its centre, so a straight line that meets a target at
    /// the same time (a head-on or an exactly timed crossing) is a stationary point the optimiser
    /// cannot leave. When the straight line's time-aligned separation from a target (where the
    /// prediction mode puts it: moving, or frozen at its position) is below twice its safe radius, the interior states are displaced to starboard of the
    /// start–goal line by `2R · sin(π t / T)` (and the velocities by its derivative), the side
    /// COLREG rules 14 and 15 prefer; the optimiser then settles the actual passing distance.
    pub fn initial_guess(&self, problem: &Problem) -> Vec<Vector4<f64>> {
        let mut init = self.straight_line(problem);

        let n = self.settings.intervals;
        let total = self.settings.total_time_s;
        let dt = total / n as f64;
        let samples: Vec<(f64, Vector4<f64>)> = init.iter().enumerate().map(|(i, x)| (i as f64 * dt, *x)).collect();
        let amplitude = problem
            .targets
            .iter()
            .filter_map(|t| {
                let r = self.settings.dynamic.safe_radius(t);
                // Where the planner will see the target: a frozen field stays where it is.
                let seen = match self.settings.dynamic.prediction {
                    crate::dynamic::Prediction::Frozen => Target { speed_mps: 0.0, ..*t },
                    crate::dynamic::Prediction::ConstantVelocity { .. } => *t,
                };
                (closest_approach(&samples, &seen).0 < 2.0 * r).then_some(2.0 * r)
            })
            .fold(0.0, f64::max);
        let d = position(&problem.goal) - position(&problem.start);
        if amplitude == 0.0 || d.norm() == 0.0 {
            return init;
        }
        let starboard = Vector2::new(d.y, -d.x) / d.norm();
        for (i, x) in init.iter_mut().enumerate().take(n).skip(1) {
            let phase = std::f64::consts::PI * i as f64 / n as f64;
            let off = starboard * (amplitude * phase.sin());
            let dv = starboard * (amplitude * std::f64::consts::PI / total * phase.cos());
            *x += Vector4::new(off.x, off.y, dv.x, dv.y);
        }
        init
    }
}
