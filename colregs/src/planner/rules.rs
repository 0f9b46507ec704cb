//! The COLREG factors of one seed of D-GPMP2-COLREGs: the side of each give-way pass, the apparent
//! alteration along the avoidance leg, rule 17(c)'s no turn to port, the stand-on hold, and the
//! duties of rules 9 and 10 in the chart's fairways.

use factorgraph::Factor;
use nalgebra::Vector2;
use planning::interval::{IntervalFactor, PointResidual};
use planning::planner::{Planner, Problem, position, state_key};

use super::{ColregPlanner, Duty};
use crate::Error;
use crate::factor::{AlterationResidual, ColregResidual, HoldResidual, Rule};
use crate::fairway::{FairwayDuty, FairwayResidual};

impl ColregPlanner {
    /// One stacked factor per interval with a COLREG row per constrained target (head-on: pass on its
    /// port side; crossing, giving way: pass astern) at every support and interpolated time.
    pub(super) fn factors(
        &self,
        problem: &Problem,
        planner: &Planner,
        duties: &[Duty],
        leg: Option<(f64, f64, f64)>,
        hold_until: Option<(f64, Vector2<f64>)>,
        no_port: Option<(f64, Vector2<f64>)>,
    ) -> Result<Vec<Box<dyn Factor>>, Error> {
        let rules: Vec<(usize, Rule)> = duties
            .iter()
            .enumerate()
            .filter_map(|(k, d)| match d {
                Duty::Starboard(rule) => Some((k, *rule)),
                _ => None,
            })
            .collect();
        let (from, to) = (position(&problem.start), position(&problem.goal));
        let fairways: Vec<FairwayResidual> = self
            .fairways
            .iter()
            .map(|f| FairwayResidual::new(f.clone(), FairwayDuty::for_route(f, from, to)))
            .collect();
        if rules.is_empty() && leg.is_none() && hold_until.is_none() && no_port.is_none() && fairways.is_empty() {
            return Ok(vec![]);
        }
        let route = to - from;
        let s = &self.settings;
        let c = &self.colregs;
        let rows_at = |t: f64| -> Vec<(PointResidual, f64)> {
            let mut rows: Vec<(PointResidual, f64)> = rules
                .iter()
                .map(|&(k, rule)| {
                    let target = &problem.targets[k];
                    let r = s.dynamic.safe_radius(target);
                    let res = ColregResidual::new(target, t, rule, c.margin_factor * r, c.window_factor * r);
                    (Box::new(res) as PointResidual, c.factor_sigma_m)
                })
                .collect();
            // the apparent alteration along the avoidance leg
            if let Some((from, to, psi)) = leg
                && t >= from
                && t <= to
            {
                // aim 10° beyond the apparent minimum: the soft cost settles short of its aim, and a
                // replan warm-started from the last plan relaxes further towards the route (5° kept
                // the paper's timed crossing to 28° in closed loop)
                let alter = AlterationResidual::new(route, psi.signum(), c.psi_range_deg.0 + 10.0);
                rows.push((Box::new(alter), c.alteration_sigma_mps));
            }
            // rule 17(c): at most 5° to port of our course when the risk arose (the checker: 10°)
            if let Some((until, reference)) = no_port
                && t < until
            {
                rows.push((Box::new(AlterationResidual::new(reference, 1.0, -5.0)), c.alteration_sigma_mps));
            }
            // rule 17(a): course and speed held (the velocity at the start) until the hold ends
            if let Some((until, held)) = hold_until
                && t < until
                && held.norm() > crate::encounter::UNDER_WAY_MPS
            {
                for axis in [held / held.norm(), Vector2::new(-held.y, held.x) / held.norm()] {
                    rows.push((Box::new(HoldResidual::new(axis, axis.dot(&held))), c.alteration_sigma_mps));
                }
            }
            // rules 9 and 10: the duty in each fairway (metres of position or m/s of velocity)
            for f in &fairways {
                let sigma = if f.on_position() { c.factor_sigma_m } else { c.alteration_sigma_mps };
                rows.push((Box::new(f.clone()), sigma));
            }
            rows
        };
        stack(planner, &rows_at)
    }
}

/// One [`IntervalFactor`] per interval of `planner`'s plan with the rows `rows_at` gives at its
/// support time and at each interpolated time (the last support state's alone); intervals without
/// a row are left out.
fn stack(planner: &Planner, rows_at: &dyn Fn(f64) -> Vec<(PointResidual, f64)>) -> Result<Vec<Box<dyn Factor>>, Error> {
    let s = planner.settings();
    let times = planner.support_times();
    let dt = times.get(1).copied().unwrap_or(s.total_time_s);
    let taus: Vec<f64> =
        (1..=s.interpolation_points).map(|j| j as f64 * dt / (s.interpolation_points + 1) as f64).collect();
    let interps = taus.iter().map(|&tau| planner.interpolator(tau)).collect::<Result<Vec<_>, _>>()?;
    let n = s.intervals;
    let mut out: Vec<Box<dyn Factor>> = Vec::with_capacity(n + 1);
    for (i, &ti) in times.iter().enumerate() {
        let mut points = vec![(None, rows_at(ti))];
        let keys = if i < n {
            points.extend(interps.iter().zip(&taus).map(|(it, tau)| (Some(*it), rows_at(ti + tau))));
            vec![state_key(i), state_key(i + 1)]
        } else {
            vec![state_key(i)]
        };
        let f = IntervalFactor::new(keys, points)?;
        if f.residual_dim() > 0 {
            out.push(Box::new(f));
        }
    }
    Ok(out)
}
