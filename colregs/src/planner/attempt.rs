//! One seed of D-GPMP2-COLREGs: its seed trajectory (round the most urgent target by the rules,
//! or along the route), the COLREG factors it sets, the solve and the checker's verdict.

use nalgebra::{Vector2, Vector4};
use planning::dynamic::Target;
use planning::planner::{PlanRequest, Planner, Problem, position};
use planning::rng::SplitMix64;
use planning::route::Route;

use super::{Attempt, Candidate, ColregPlanner, Duty};
use crate::Error;
use crate::checker::check;
use crate::encounter::{Encounter, Geometry, OwnShip, Tracked, UNDER_WAY_MPS, unit};
use crate::factor::Rule;

/// A stand-on seed holds until the straight line is down to this fraction of the checker's hold
/// range: the smoothed turn begins a little before the seed's corner.
const HOLD_MARGIN: f64 = 0.85;

/// A give-way seed turns no later than where the straight line comes within this multiple of the
/// early range (plus R): a margin for the smooth turn to reach the checker's onset angle.
const EARLY_MARGIN: f64 = 1.15;

/// A velocity held until a time: `(until s, velocity)`.
type Held = (f64, Vector2<f64>);

/// The seed trajectory of one attempt and what it sets in the factors.
struct Seed {
    /// The support states the seed trajectory gives.
    init: Vec<Vector4<f64>>,
    /// The alteration drawn, degrees from the route (positive: to starboard).
    psi_deg: f64,
    /// The leg to the waypoint: when the seed reaches its start and its end, seconds, and the
    /// alteration.
    leg: Option<(f64, f64, f64)>,
    /// A stand-on (or not yet give-way) vessel holds this velocity until this time.
    hold_until: Option<Held>,
}

/// The context of the urgent target's seed: the straight line from the start, the encounter time
/// and the ranges the checker will judge by.
struct Approach<'a> {
    planner: &'a ColregPlanner,
    problem: &'a Problem,
    own: &'a OwnShip,
    tracked: &'a [Tracked],
    /// The start and the route to the goal.
    start: Vector2<f64>,
    route: Vector2<f64>,
    /// The encounter time (within 20–80 % of the plan).
    t_meet: f64,
}

impl Approach<'_> {
    /// When the straight line first comes within `limit` of target `j` (before `t_meet`).
    fn until(&self, j: usize, limit: f64) -> f64 {
        let (tg, total) = (&self.problem.targets[j], self.planner.settings.total_time_s);
        (0..=200)
            .map(|i| self.t_meet * i as f64 / 200.0)
            .take_while(|&t| (self.start + self.route * (t / total) - tg.position_at(t)).norm() >= limit)
            .last()
            .unwrap_or(0.0)
    }

    /// Target `j`, its safe radius and the range when its risk arose.
    fn onset_of(&self, j: usize) -> (&Target, f64, f64) {
        let tg = &self.problem.targets[j];
        let onset = self.tracked[j].onset_range_m;
        let onset = if onset > 0.0 { onset } else { (tg.position - self.start).norm() };
        (tg, self.planner.settings.dynamic.safe_radius(tg), onset)
    }

    /// The range by which a give-way vessel acts for target `j`, from the range when the risk arose.
    fn early(&self, j: usize) -> f64 {
        let (_, r, onset) = self.onset_of(j);
        self.planner.colregs.checker.early_range_m(r, onset, r)
    }

    /// Standing on for target `j`: the checker's hold range, from our velocity and the target's.
    fn hold_range(&self, j: usize) -> f64 {
        let (tg, r, onset) = self.onset_of(j);
        let relative = unit(tg.course_deg) * tg.speed_mps - self.own.velocity;
        self.planner.colregs.checker.hold_range_m(r, onset, r, self.own.velocity.norm(), relative.norm())
    }

    /// When the seed may turn off the route for the urgent target `k` (`earliest`, `latest`), and
    /// the velocity held until then where it is the route's: standing on, until the hold range;
    /// giving way, until the risk arises (or another target's does), and no later than when the
    /// straight line comes within the early range plus R.
    fn window(&self, k: usize, duties: &[Duty]) -> ((f64, f64), Option<Held>) {
        let (problem, tracked, colregs) = (self.problem, self.tracked, &self.planner.colregs);
        // a course held only where it is the route's
        let v0 = Vector2::new(problem.start[2], problem.start[3]);
        let on_route = v0.norm() > UNDER_WAY_MPS
            && self.route.norm() > 0.0
            && v0.angle(&self.route).to_degrees() <= colregs.checker.hold_course_deg;
        // (the urgent target is one we stand on for only when we give way to none)
        if duties[k] == Duty::StandOn {
            // hold only a course that is the route's, and not after giving way to another target:
            // the course is then that manoeuvre's (the checker excuses it too); with several
            // targets to stand on for, until the first may be acted for
            let hold = (0..problem.targets.len())
                .filter(|&j| duties[j] == Duty::StandOn && !tracked[j].hold_excused)
                .map(|j| self.until(j, HOLD_MARGIN * self.hold_range(j)))
                .reduce(f64::min)
                .filter(|_| on_route)
                .unwrap_or(0.0);
            // the course held is the one we had when the risk arose (as the checker judges it),
            // not whatever the last replan started from, at today's speed
            let course = tracked[k].onset_course_deg.map_or(v0, |c| unit(c) * v0.norm());
            ((hold, self.t_meet), (hold > 0.0).then_some((hold, course)))
        } else {
            // not before the risk arises (acting sooner changes the encounter the checker sees at
            // the onset), and a margin for the smooth turn to reach the checker's onset angle
            let r = self.planner.settings.dynamic.safe_radius(&problem.targets[k]);
            let latest = self.until(k, EARLY_MARGIN * self.early(k) + r);
            let arises = tracked[k].arises_in_s.min(latest);
            // and the route's course and speed held until then, or until the risk of another
            // target arises (a one-shot plan sees the risks coming; the encounter is the one it is
            // from the route)
            let others = (0..problem.targets.len())
                .filter(|&j| j != k && duties[j] != Duty::None)
                .map(|j| tracked[j].arises_in_s)
                .fold(f64::INFINITY, f64::min);
            let hold = arises.min(others);
            ((arises, latest), (hold > 0.0 && on_route).then_some((hold, v0)))
        }
    }
}

impl ColregPlanner {
    /// The alteration `ψ` for the urgent target `k`, drawn in the feasible region: to starboard,
    /// or for an overtaking either side (rule 13), but not towards another vessel in an encounter
    /// on our port side.
    fn alteration(&self, problem: &Problem, own: &OwnShip, duties: &[Duty], k: usize, rng: &mut SplitMix64) -> f64 {
        let (lo, hi) = self.colregs.psi_range_deg;
        match duties[k] {
            Duty::EitherSide => {
                let port_side_busy = (0..problem.targets.len()).any(|j| {
                    j != k
                        && duties[j] != Duty::None
                        && Geometry::new(own, &problem.targets[j]).target_relative_bearing_deg > 180.0
                });
                let draw = rng.next_u64() & 1 == 0;
                let side = if draw || port_side_busy { 1.0 } else { -1.0 };
                side * rng.uniform(lo, hi)
            }
            _ => rng.uniform(lo, hi),
        }
    }

    /// The seed round the urgent target `k`: through a waypoint at the encounter time displaced
    /// by `offset_factor · R` at the alteration drawn (module docs).
    #[allow(clippy::too_many_arguments)] // the seed's context, read-only
    fn seed_round(
        &self,
        planner: &Planner,
        problem: &Problem,
        own: &OwnShip,
        duties: &[Duty],
        tracked: &[Tracked],
        k: usize,
        rng: &mut SplitMix64,
    ) -> Seed {
        let psi = self.alteration(problem, own, duties, k, rng);
        let target = &problem.targets[k];
        let total = self.settings.total_time_s;
        let t_meet = Geometry::new(own, target).tcpa_s.clamp(0.2 * total, 0.8 * total);
        let r = self.settings.dynamic.safe_radius(target);
        let astern = matches!(duties[k], Duty::Starboard(Rule::PassAstern));
        let start = position(&problem.start);
        let approach =
            Approach { planner: self, problem, own, tracked, start, route: position(&problem.goal) - start, t_meet };
        let (window, hold_until) = approach.window(k, duties);
        let via = crate::seed::legs(
            problem,
            total,
            t_meet,
            window,
            psi,
            self.colregs.offset_factor * r,
            astern.then_some((target, 2.0 * r)),
        );
        let (init, reach) = crate::seed::through(problem, planner, &via);
        Seed { init, psi_deg: psi, leg: Some((reach[0], reach[1], psi)), hold_until }
    }

    /// One seed's attempt: the seed trajectory, its factors, the solve (from the caller's warm
    /// start where there is one) and the checker's report.
    #[allow(clippy::too_many_arguments)] // the seed's context, read-only
    pub(super) fn attempt(
        &self,
        planner: &mut Planner,
        problem: &Problem,
        own: &OwnShip,
        duties: &[Duty],
        tracked: &[Tracked],
        // the target acted for, and with none the route round the land the plan starts along
        (urgent, route): (Option<usize>, Option<&Route>),
        // the seed, and where its optimisation starts instead of the seed trajectory
        (seed, warm): (u64, Option<&[Vector4<f64>]>),
    ) -> Result<Attempt, Error> {
        let mut rng = SplitMix64::new(seed);
        let Seed { init, psi_deg, leg, hold_until } = match urgent {
            Some(k) => self.seed_round(planner, problem, own, duties, tracked, k, &mut rng),
            None => {
                let init = match route {
                    Some(r) => r.trajectory(self.settings.intervals, self.settings.total_time_s),
                    None => planner.initial_guess(problem),
                };
                Seed { init, psi_deg: 0.0, leg: None, hold_until: None }
            }
        };
        let extra = if self.colregs.use_factor {
            self.factors(problem, planner, duties, leg, hold_until, no_port_turn(problem, own, tracked))?
        } else {
            vec![]
        };
        // the seed trajectory sets the factors (the side, the leg, the hold); the optimisation
        // starts from the caller's warm start where there is one, with the limits at their
        // stiffest (module docs)
        let request = match warm {
            Some(w) => {
                PlanRequest { warm_start: Some(w), extra_factors: extra, limit_round: planning::planner::LIMIT_ROUNDS }
            }
            None => PlanRequest { warm_start: Some(&init), extra_factors: extra, limit_round: 0 },
        };
        let plan = planner.solve(problem, request)?;
        let report = check(&plan.dense, &problem.targets, &self.settings.dynamic, &self.colregs.checker);
        let candidate = Candidate {
            seed,
            psi_deg,
            compliant: report.compliant,
            score: report.score,
            final_error: plan.final_error,
        };
        Ok(Attempt { candidate, plan, report, initial: init })
    }
}

/// Rule 17(c): no turn to port while a crossing target we stand on for bears to port of us, until
/// it is past (not while giving way to another: that turn is that encounter's): until when, and
/// the course it protects.
fn no_port_turn(problem: &Problem, own: &OwnShip, tracked: &[Tracked]) -> Option<Held> {
    (0..problem.targets.len())
        .filter(|&j| tracked[j].encounter == Encounter::CrossingStandOn && !tracked[j].hold_excused)
        .filter_map(|j| {
            let g = Geometry::new(own, &problem.targets[j]);
            let reference = tracked[j].onset_course_deg.map_or(own.velocity, unit);
            (g.target_relative_bearing_deg > 180.0 && g.tcpa_s > 0.0).then_some((g.tcpa_s, reference))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
}
