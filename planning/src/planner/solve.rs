//! The solve: Levenberg-Marquardt on the graph from the request's start, the vessel limits'
//! stiffer rounds while the plan asks more of the hull than it has, and the plan measured from its
//! dense trajectory.

use std::time::Instant;

use factorgraph::{FactorGraph, LevenbergMarquardt, Values};
use nalgebra::Vector4;

use super::plan::{Infeasibility, land_and_targets, worst_clearance};
use super::{Plan, PlanRequest, Planner, Problem, TargetReport, Timings, closest_approach, state_key};
use crate::Error;

/// How many times a plan that still breaks the vessel's limits is solved again with them ten times
/// stiffer.
pub const LIMIT_ROUNDS: usize = 2;

/// Most Levenberg-Marquardt iterations of each stiffer round ([`LIMIT_ROUNDS`]), and of a plan begun
/// stiff from a receding-horizon caller's last plan ([`PlanRequest::limit_round`](super::PlanRequest::limit_round)): such a round
/// corrects the plan it starts from, it does not solve the plan again (as a real-time iteration
/// scheme does a few iterations per sample; why ten: docs/DESIGN.md, "Measured choices").
pub const LIMIT_ROUND_ITERATIONS: usize = 10;

/// Each stiffer round multiplies the vessel limits' hinge sigmas by this (round `k`: `STIFFENING^k`).
pub const STIFFENING: f64 = 0.1;

/// One stiffer round's optimisation ([`LIMIT_ROUND_ITERATIONS`] at most).
fn optimize_capped(
    lm: &mut LevenbergMarquardt,
    graph: &FactorGraph,
    values: &Values,
) -> Result<factorgraph::Solution, Error> {
    let all = lm.params.common.max_iterations;
    lm.params.common.max_iterations = all.min(LIMIT_ROUND_ITERATIONS);
    let solution = lm.optimize(graph, values);
    lm.params.common.max_iterations = all;
    Ok(solution?)
}

/// A solve's state between the vessel limits' rounds.
struct Solved {
    solution: factorgraph::Solution,
    support: Vec<Vector4<f64>>,
    dense: Vec<(f64, Vector4<f64>)>,
    /// Iterations over every round so far.
    iterations: usize,
    /// The stiffer rounds kept.
    limit_rounds: usize,
}

impl Planner {
    /// The plan of `request` (the graph, its extra factors, the start, then the vessel limits'
    /// stiffer rounds from `request.limit_round` on: module docs of [`crate::vessel`]; round `k`
    /// has the hinges' sigmas times [`STIFFENING`]`ᵏ`).
    pub(super) fn solve_request(&mut self, problem: &Problem, request: PlanRequest<'_>) -> Result<Plan, Error> {
        let PlanRequest { warm_start, extra_factors: extra, limit_round: first_round } = request;
        let t0 = Instant::now(); // build_graph_timed validates the problem
        let (mut graph, dynamic_model_ms) = self.build_graph_timed(problem)?;
        for f in extra {
            graph.add_boxed(f)?;
        }
        let values = self.start_values(problem, warm_start)?;
        let limits_from = graph.len();
        let limit_rounds = if self.settings.vessel.is_some() { first_round.min(LIMIT_ROUNDS) } else { 0 };
        let stiffness = STIFFENING.powi(limit_rounds as i32);
        self.add_limit_factors(&mut graph, stiffness)?;
        let graph_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        // begun stiff, the solve is a stiffer round of the plan it starts from: a correction
        let solution = match limit_rounds {
            0 => self.lm.optimize(&graph, &values)?,
            _ => optimize_capped(&mut self.lm, &graph, &values)?,
        };
        let support = self.support_of(&solution.values)?;
        let dense = self.densify(&support, self.settings.total_time_s / self.settings.intervals as f64)?;
        let iterations = solution.report.iterations;
        let solved = Solved { solution, support, dense, iterations, limit_rounds };
        let solved = self.stiffer_rounds(&mut graph, limits_from, stiffness, solved)?;
        let optimize_ms = t1.elapsed().as_secs_f64() * 1e3;
        let mut plan = self.measure(problem, solved);
        plan.timings = Timings {
            sdf_ms: 0.0,
            dynamic_model_ms,
            graph_ms,
            optimize_ms,
            total_ms: t0.elapsed().as_secs_f64() * 1e3,
        };
        Ok(plan)
    }

    /// The values the optimisation starts from: the warm start (one state per support point), or
    /// the straight-line guess.
    fn start_values(&self, problem: &Problem, warm_start: Option<&[Vector4<f64>]>) -> Result<Values, Error> {
        let n = self.settings.intervals;
        let init = match warm_start {
            Some(w) if w.len() == n + 1 => w.to_vec(),
            Some(w) => {
                return Err(Error::invalid(
                    "warm_start",
                    format!("{} states for {} intervals (needs {})", w.len(), n, n + 1),
                ));
            }
            None => self.initial_guess(problem),
        };
        let mut values = Values::new();
        for (i, x) in init.iter().enumerate() {
            values.insert(state_key(i), *x)?;
        }
        Ok(values)
    }

    /// The support states of a solution.
    fn support_of(&self, values: &Values) -> Result<Vec<Vector4<f64>>, Error> {
        let n = self.settings.intervals;
        Ok((0..=n).map(|i| values.get::<Vector4<f64>>(state_key(i)).copied()).collect::<Result<_, _>>()?)
    }

    /// The limits are soft: while the plan still asks more of the vessel than it has, stiffen them
    /// tenfold and solve again from where it is (the graph keeps its shape; the limit factors from
    /// `limits_from` on are replaced). A stiffer round that leaves the plan further beyond the
    /// limits is not kept.
    fn stiffer_rounds(
        &mut self,
        graph: &mut FactorGraph,
        limits_from: usize,
        mut stiffness: f64,
        mut solved: Solved,
    ) -> Result<Solved, Error> {
        let Some(limits) = self.settings.vessel else { return Ok(solved) };
        let dt = self.settings.total_time_s / self.settings.intervals as f64;
        let mut excess = crate::vessel::excess(&solved.dense, &limits);
        for round in solved.limit_rounds..LIMIT_ROUNDS {
            if excess == 0.0 {
                break;
            }
            stiffness *= STIFFENING;
            graph.truncate(limits_from);
            self.add_limit_factors(graph, stiffness)?;
            let stiffer = optimize_capped(&mut self.lm, graph, &solved.solution.values)?;
            solved.iterations += stiffer.report.iterations;
            let s = self.support_of(&stiffer.values)?;
            let d = self.densify(&s, dt)?;
            let e = crate::vessel::excess(&d, &limits);
            if e >= excess {
                break;
            }
            (solved.solution, solved.support, solved.dense, excess) = (stiffer, s, d, e);
            solved.limit_rounds = round + 1;
        }
        Ok(solved)
    }

    /// The plan of a solve, measured from its dense trajectory (timings left for the caller).
    fn measure(&self, problem: &Problem, solved: Solved) -> Plan {
        let Solved { solution, support, dense, iterations, limit_rounds } = solved;
        let n = self.settings.intervals;
        let dt = self.settings.total_time_s / n as f64;
        let path_length_m =
            dense.windows(2).map(|w| (w[1].1.fixed_rows::<2>(0) - w[0].1.fixed_rows::<2>(0)).norm()).sum();
        let worst = worst_clearance(&dense, &problem.sdf, &problem.body);
        let min_clearance_m = worst.map_or(f64::INFINITY, |w| w.0);
        let targets = problem
            .targets
            .iter()
            .map(|t| {
                let (min_separation_m, time_of_min_s) = closest_approach(&dense, t);
                TargetReport {
                    min_separation_m,
                    time_of_min_s,
                    safe_radius_m: self.settings.dynamic.safe_radius(t),
                    on_land: problem.sdf.value(&t.position) < 0.0,
                }
            })
            .collect();
        let mut infeasibilities = land_and_targets(worst, &dense, &problem.targets, &self.settings.dynamic);
        if let Some(limits) = &self.settings.vessel {
            infeasibilities.extend(
                crate::vessel::violations(&dense, limits, crate::vessel::LIMIT_TOLERANCE)
                    .into_iter()
                    .map(Infeasibility::Limit),
            );
        }
        let r = solution.report;
        Plan {
            support_times: (0..=n).map(|i| i as f64 * dt).collect(),
            support,
            dense,
            path_length_m,
            min_clearance_m,
            iterations,
            final_error: r.final_error,
            converged: r.stop_reason.converged(),
            reused_structure: r.symbolic_reused,
            targets,
            infeasibilities,
            limit_rounds,
            timings: Timings::default(),
        }
    }

    /// The dense trajectory: `dense_points_per_interval` GP-interpolated states per interval, plus
    /// the final state.
    fn densify(&self, support: &[Vector4<f64>], dt: f64) -> Result<Vec<(f64, Vector4<f64>)>, Error> {
        let k = self.settings.dense_points_per_interval;
        let interps =
            (0..k).map(|j| self.prior.interpolator(dt, j as f64 * dt / k as f64)).collect::<Result<Vec<_>, _>>()?;
        let mut out = Vec::with_capacity(support.len() * k);
        for (i, w) in support.windows(2).enumerate() {
            for (j, it) in interps.iter().enumerate() {
                out.push(((i as f64 + j as f64 / k as f64) * dt, it.interpolate(&w[0], &w[1])));
            }
        }
        if let Some(last) = support.last() {
            out.push(((support.len() - 1) as f64 * dt, *last));
        }
        Ok(out)
    }
}
