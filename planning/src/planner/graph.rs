//! The factor graph of a problem (paper §2, §6.2): priors on the start and the goal (or the goal's
//! line), the GP prior between support states, the stacked static- and dynamic-obstacle factors of
//! every interval, and the vessel's limits.

use std::time::Instant;

use factorgraph::{Factor, Factor1, FactorGraph, Key, NoiseModel, PriorFactor, X};

use super::{GoalLine, Planner, Problem};
use crate::Error;
use crate::interval::{IntervalFactor, IntervalPoint};

/// The key of support state `i` in the planner's graph (`X(i)`), for factors added to a plan with
/// [`PlanRequest::extra_factors`](super::PlanRequest::extra_factors).
pub fn state_key(i: usize) -> Key {
    X(i as u64)
}

impl Planner {
    /// The factor graph of `problem`: priors on start and goal, GP priors, obstacle factors, and
    /// dynamic-obstacle factors for every target at every support and interpolated state.
    pub fn build_graph(&self, problem: &Problem) -> Result<FactorGraph, Error> {
        let mut g = self.build_graph_timed(problem)?.0;
        self.add_limit_factors(&mut g, 1.0)?;
        Ok(g)
    }

    /// The vessel's limits on every interval ([`KinematicLimitFactor`](crate::vessel::KinematicLimitFactor)),
    /// their sigmas times `stiffness` (none without [`PlannerSettings::vessel`]).
    pub(super) fn add_limit_factors(&self, g: &mut FactorGraph, stiffness: f64) -> Result<(), Error> {
        let s = &self.settings;
        let Some(limits) = &s.vessel else { return Ok(()) };
        let limits = crate::vessel::VesselLimits {
            speed_sigma_mps: limits.speed_sigma_mps * stiffness,
            accel_sigma_mps2: limits.accel_sigma_mps2 * stiffness,
            yaw_rate_sigma_dps: limits.yaw_rate_sigma_dps * stiffness,
            ..*limits
        };
        let n = s.intervals;
        let dt = s.total_time_s / n as f64;
        let k = s.interpolation_points;
        let sampled = (1..=k)
            .map(|j| {
                let tau = j as f64 * dt / (k + 1) as f64;
                Ok((tau, self.prior.interpolator(dt, tau)?))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        for i in 0..n {
            let f = crate::vessel::KinematicLimitFactor::new(
                state_key(i),
                state_key(i + 1),
                dt,
                &sampled,
                i + 1 == n,
                &limits,
            )?;
            g.add(f)?;
        }
        Ok(())
    }

    pub(super) fn build_graph_timed(&self, problem: &Problem) -> Result<(FactorGraph, f64), Error> {
        let s = &self.settings;
        problem.validate(&s.dynamic)?;
        let n = s.intervals;
        let dt = s.total_time_s / n as f64;
        let mut g = FactorGraph::new();
        let boundary = NoiseModel::isotropic(4, s.boundary_sigma)?;
        g.add(PriorFactor::new(state_key(0), problem.start, boundary.clone())?)?;
        match GoalLine::new(problem.goal).filter(|_| s.free_arrival) {
            Some(line) => g.add(Factor1::new([state_key(n)], NoiseModel::isotropic(4, s.boundary_sigma)?, line)?)?,
            None => g.add(PriorFactor::new(state_key(n), problem.goal, boundary)?)?,
        };
        let taus: Vec<f64> =
            (1..=s.interpolation_points).map(|j| j as f64 * dt / (s.interpolation_points + 1) as f64).collect();
        let interps = taus.iter().map(|&tau| self.prior.interpolator(dt, tau)).collect::<Result<Vec<_>, _>>()?;
        crate::ranges::check_product(
            "planner states × targets (risk fields)",
            n * (taus.len() + 1) + 1,
            problem.targets.len(),
            crate::ranges::MAX_RISK_FIELDS,
        )?;
        // every target's field at every support and interpolated time, in time order (the dynamic
        // model, timed as one phase)
        let td = Instant::now();
        let times = (0..=n).flat_map(|i| {
            let ti = i as f64 * dt;
            std::iter::once(ti).chain(taus.iter().map(move |tau| ti + tau).take(if i < n { taus.len() } else { 0 }))
        });
        let fields: Vec<_> = times.flat_map(|t| problem.targets.iter().map(move |tg| s.dynamic.field(tg, t))).collect();
        let dynamic_ms = td.elapsed().as_secs_f64() * 1e3;
        let nt = problem.targets.len();
        let at = |step: usize| &fields[step * nt..(step + 1) * nt];
        let keys: Vec<Key> = (0..=n).map(state_key).collect();
        let mut gp_priors = gp::chain_prior_factors(&keys, &self.prior, dt)?.into_iter();
        let mut points = Vec::with_capacity(taus.len() + 1);
        for i in 0..=n {
            // the support state, then (except after the last) the interpolated states up to x_{i+1}
            let step = i * (taus.len() + 1);
            points.clear();
            points.push(IntervalPoint { interpolator: None, fields: at(step) });
            let keys = if i < n && !interps.is_empty() {
                for (j, it) in interps.iter().enumerate() {
                    points.push(IntervalPoint { interpolator: Some(*it), fields: at(step + 1 + j) });
                }
                vec![state_key(i), state_key(i + 1)]
            } else {
                vec![state_key(i)]
            };
            let f = IntervalFactor::obstacles(
                keys,
                &points,
                problem.sdf.clone(),
                &problem.body,
                s.safety_distance_m,
                s.obstacle_sigma,
                s.dynamic_sigma,
            )?;
            if f.residual_dim() > 0 {
                g.add(f)?;
            }
            if let Some(prior) = gp_priors.next() {
                g.add(prior)?;
            }
        }
        Ok((g, dynamic_ms))
    }
}
