//! The seeded initial trajectories of D-GPMP2-COLREGs (paper Fig. 11): the straight route bent
//! off at the drawn angle `ψ` to a waypoint beside (or astern of) the most urgent target, and back
//! to the goal, at constant speed.

use nalgebra::{Vector2, Vector4};
use planning::dynamic::Target;
use planning::planner::{Planner, Problem, position};

/// The avoidance legs of the initial trajectory: the straight line's point at `t_meet` displaced
/// `offset` metres sideways (to the side of `psi_deg`'s sign, positive to starboard) is the waypoint,
/// reached on a leg at angle `psi_deg` from the route that leaves the route at the turning point (the
/// start, if the leg would begin before it; within the route's points at `turn_window` seconds,
/// holding the offset from where it is reached up to the waypoint). With
/// `astern = Some((target, gap))` the waypoint is moved along the target's track until it is at
/// least `gap` astern of the target at `t_meet`. Returns `[turning point, offset reached, waypoint]`.
pub(crate) fn legs(
    problem: &Problem,
    total: f64,
    t_meet: f64,
    turn_window: (f64, f64),
    psi_deg: f64,
    offset: f64,
    astern: Option<(&Target, f64)>,
) -> Vec<Vector2<f64>> {
    let (a, b) = (position(&problem.start), position(&problem.goal));
    let route = b - a;
    let dir = if route.norm() > 0.0 { route / route.norm() } else { Vector2::new(0.0, 1.0) };
    let starboard = Vector2::new(dir.y, -dir.x);
    let tan = psi_deg.abs().max(1.0).to_radians().tan();
    let meet_along = route.norm() * t_meet / total;
    // turn `offset / tan ψ` before the meeting point, but within the turn window; if that leaves
    // too little way for the offset at angle ψ, take the offset the angle gives (the paper's angle
    // from the start)
    let (earliest, latest) = (route.norm() * turn_window.0 / total, route.norm() * turn_window.1 / total);
    let turn = (meet_along - offset / tan).min(latest).max(earliest).min(meet_along);
    let lateral = offset.min((meet_along - turn) * tan);
    let mut wp = a + dir * meet_along + starboard * (psi_deg.signum() * lateral);
    if let Some((target, gap)) = astern
        && target.speed_mps > 0.0
    {
        let u = crate::encounter::unit(target.course_deg);
        let s = (wp - target.position_at(t_meet)).dot(&u);
        if s > -gap {
            wp += u * (-gap - s);
        }
    }
    // the leg at angle ψ reaches the waypoint's offset, which is then held up to the waypoint
    let lateral = (wp - a).dot(&starboard);
    let wp_along = (wp - a).dot(&dir);
    let reached = a + dir * (turn + lateral.abs() / tan).min(wp_along) + starboard * lateral;
    vec![a + dir * turn.min(wp_along), reached, wp]
}

/// Support states at constant speed along the polyline start → `via` → goal, and the times at which
/// it reaches each point of `via`.
pub(crate) fn through(problem: &Problem, planner: &Planner, via: &[Vector2<f64>]) -> (Vec<Vector4<f64>>, Vec<f64>) {
    let mut pts = vec![position(&problem.start)];
    pts.extend_from_slice(via);
    pts.push(position(&problem.goal));
    let lens: Vec<f64> = pts.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total_len: f64 = lens.iter().sum();
    let times = planner.support_times();
    let total_t = times.last().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let speed = total_len / total_t;
    let reach: Vec<f64> = lens
        .iter()
        .scan(0.0, |acc, l| {
            *acc += l;
            Some(*acc / speed.max(f64::MIN_POSITIVE))
        })
        .take(via.len())
        .collect();
    let states = times
        .iter()
        .map(|&t| {
            let mut s = speed * t;
            for (k, &len) in lens.iter().enumerate() {
                if (s <= len || k + 1 == lens.len()) && len > 0.0 {
                    let d = (pts[k + 1] - pts[k]) / len;
                    let p = pts[k] + d * s.min(len);
                    return Vector4::new(p.x, p.y, d.x * speed, d.y * speed);
                }
                s -= len;
            }
            let g = position(&problem.goal);
            Vector4::new(g.x, g.y, 0.0, 0.0)
        })
        .collect();
    (states, reach)
}
