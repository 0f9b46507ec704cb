//! The goal of a plan whose arrival time is free: a line, not a point.

use nalgebra::{Vector2, Vector4};

/// The goal of a plan with a free arrival time ([`PlannerSettings::free_arrival`](super::PlannerSettings::free_arrival)) as a residual of
/// the last state: its offset across the goal's velocity from the goal (`n · (p − g)`, `n` the unit
/// normal of the goal's velocity, `u` its direction), how far it ends beyond the goal
/// (`max(0, u · (p − g))`) and its velocity error (`v − v_g`). Short of the goal along the velocity
/// the position is free: the plan ends on the goal's line at or before the goal.
///
/// ```
/// use factorgraph::Residual1;
/// use nalgebra::Vector4;
/// use planning::planner::GoalLine;
/// let line = GoalLine::new(Vector4::new(0.0, 100.0, 0.0, 2.0)).unwrap(); // north through (0, 100) at 2 m/s
/// let short = line.residual(&Vector4::new(1.0, 80.0, 0.0, 2.0), None);
/// assert!((short[0].abs() - 1.0).abs() < 1e-12 && short[1] == 0.0); // 20 m short: free
/// let beyond = line.residual(&Vector4::new(0.0, 105.0, 0.0, 2.0), None);
/// assert!((beyond[1] - 5.0).abs() < 1e-12); // 5 m beyond the goal: not
/// assert!(GoalLine::new(Vector4::new(0.0, 100.0, 0.0, 0.0)).is_none()); // at rest: no line
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalLine {
    goal: Vector4<f64>,
    along: Vector2<f64>,
    normal: Vector2<f64>,
}

impl GoalLine {
    /// The line through `goal` along its velocity; `None` for a goal at rest (or a velocity that
    /// is not finite), which has no line.
    pub fn new(goal: Vector4<f64>) -> Option<GoalLine> {
        let v = crate::state::velocity(&goal);
        let speed = v.norm();
        (speed > 1e-6 && speed.is_finite()).then(|| {
            let u = v / speed;
            GoalLine { goal, along: u, normal: Vector2::new(-u.y, u.x) }
        })
    }
}

impl factorgraph::Residual1<4, 4> for GoalLine {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut nalgebra::Matrix4<f64>>) -> Vector4<f64> {
        let d = x - self.goal;
        let beyond = self.along.x * d[0] + self.along.y * d[1];
        let (n, u) = (self.normal, if beyond > 0.0 { self.along } else { Vector2::zeros() });
        if let Some(j) = j {
            *j = nalgebra::Matrix4::new(n.x, n.y, 0.0, 0.0, u.x, u.y, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        }
        Vector4::new(n.x * d[0] + n.y * d[1], beyond.max(0.0), d[2], d[3])
    }
}
