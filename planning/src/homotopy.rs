//! Multi-start D-GPMP2: initial guesses that pass each side of every target within reach (a
//! homotopy set), planned in parallel, the best kept. Beyond the paper, whose D-GPMP2 starts from
//! one initial guess: the optimiser only descends, so from one start it settles in the local
//! minimum of that start's homotopy class — often beside the target, barely deviating — and a
//! better class is never seen. The cost is the paper's; only the starts differ.
//!
//! A target is *within reach* when the straight line (where the prediction mode puts the target:
//! moving, or frozen) comes within `REACH_FACTOR · R` of it; the [`MAX_TARGETS`] nearest count. For
//! each of the `2^m` choices of side, the straight line is displaced near each target's closest
//! approach, at time `t_j`, perpendicular to the relative velocity `v_own − v_target` (so a
//! head-on target is passed to port or starboard, a crossing one ahead or astern) until it passes
//! `SIDE_FACTOR · R` on the chosen side, by a Gaussian bump in time of width
//! `w = 2 A / |v_own|` for a displacement `A` (a lateral speed of at most 0.3 `|v_own|`), the
//! velocities by its derivative.
//!
//! The planner's own guess ([`Planner::initial_guess`], bent to starboard) is planned first, and
//! kept when it passes every target beyond R and stays off land, and its straight line keeps the
//! safety distance from land: the paper's answer wherever the paper's answer is safe (its open-water
//! tables keep their numbers, and a clean first plan costs no more time). Otherwise the homotopy
//! set is planned, and where the straight line comes closer to land than the safety distance, the
//! starts along the shortest route through the water ([`Planner::land_route`]; one that keeps the
//! safety distance where there is one) too; the plan kept has the fewest violations (targets
//! passed inside R, land touched), then one the vessel can fly, then one that keeps the safety
//! distance from land, then the least final error (why the routes always compete there:
//! docs/DESIGN.md, "Measured choices").

use nalgebra::{Vector2, Vector4};

use crate::Error;
use crate::dynamic::{Prediction, Target};
use crate::planner::{Plan, PlanRequest, Planner, Problem, closest_approach, position};
use crate::route::{Route, RouteParams};

/// A target is within reach when the straight line comes within this many safe radii of it.
pub const REACH_FACTOR: f64 = 3.0;
/// The guesses pass this many safe radii on the chosen side.
pub const SIDE_FACTOR: f64 = 2.5;
/// At most this many targets (the nearest to the straight line) get both sides: `2^3` starts.
pub const MAX_TARGETS: usize = 3;

/// An initial guess: the side it passes each target within reach on, and its support states.
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// Per target within reach, the side the guess passes it on ([`Start::sides`]).
    pub sides: Vec<(usize, i8)>,
    /// The support states, one per support time.
    pub states: Vec<Vector4<f64>>,
}

/// One start of a multi-start plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// Per target within reach (by index into the problem's targets), the side the guess passes it
    /// on, relative to our motion relative to it: `1` we pass to starboard of it (it is on our port
    /// side), `−1` to port; empty for the planner's own guess.
    pub sides: Vec<(usize, i8)>,
    /// Targets the plan passes inside their safe radius.
    pub inside_r: usize,
    /// Whether the plan touches land.
    pub on_land: bool,
    /// The route through the water the guess follows (an index into [`MultiStart::routes`];
    /// `None`: the straight line).
    pub route: Option<usize>,
    /// LM's final error.
    pub final_error: f64,
}

/// The plan kept and every start.
#[derive(Debug, Clone)]
pub struct MultiStart {
    /// The plan kept.
    pub plan: Plan,
    /// Every start, the planner's own guess first; `chosen` indexes it.
    pub starts: Vec<Start>,
    /// The start kept.
    pub chosen: usize,
    /// The routes through the water the starts followed (none when the straight line keeps the
    /// safety distance from land, or when the planner's own guess was kept).
    pub routes: Vec<Route>,
}

impl MultiStart {
    /// The kept plan's total time made the whole choice's, since `t0`.
    fn timed(mut self, t0: std::time::Instant) -> MultiStart {
        self.plan.timings.total_ms = t0.elapsed().as_secs_f64() * 1e3;
        self
    }
}

/// The straight line's time-aligned closest approach to `target` as the planner sees it.
fn seen(planner: &Planner, target: &Target) -> Target {
    match planner.settings().dynamic.prediction {
        Prediction::Frozen => Target { speed_mps: 0.0, ..*target },
        Prediction::ConstantVelocity { .. } => *target,
    }
}

impl Planner {
    /// The homotopy set of initial guesses (module docs), each with the sides it takes; the
    /// planner's own guess is not among them.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use nalgebra::{Vector2, Vector4};
    /// use planning::dynamic::{Target, TargetSize};
    /// use planning::map::OccupancyGrid;
    /// use planning::planner::{Planner, PlannerSettings, Problem};
    /// use planning::sdf::SignedDistanceField;
    /// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[])?;
    /// let head_on = Target { position: Vector2::new(50.0, 90.0), speed_mps: 1.0, course_deg: 180.0,
    ///                        size: TargetSize::LengthWidth { length: 4.0, width: 2.0 } };
    /// let problem = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
    ///     start: Vector4::new(50.0, 10.0, 0.0, 0.0), goal: Vector4::new(50.0, 90.0, 0.0, 0.0), targets: vec![head_on] };
    /// let planner = Planner::new(PlannerSettings { total_time_s: 40.0, ..Default::default() })?;
    /// let guesses = planner.homotopy_guesses(&problem);
    /// assert_eq!(guesses.len(), 2); // pass it to port, pass it to starboard
    /// let x_mid: Vec<f64> = guesses.iter().map(|g| g.states[g.states.len() / 2][0]).collect();
    /// assert!(x_mid[0] > 55.0 && x_mid[1] < 45.0, "{x_mid:?}");
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn homotopy_guesses(&self, problem: &Problem) -> Vec<Guess> {
        self.guesses_around(problem, None)
    }

    /// [`homotopy_guesses`](Self::homotopy_guesses) around `base` (support states, one per
    /// support time: a route's trajectory, [`crate::route::Route::trajectory`]) instead of the
    /// straight line: each guess is `base` displaced near each target within reach.
    pub fn homotopy_guesses_along(&self, problem: &Problem, base: &[Vector4<f64>]) -> Vec<Guess> {
        if base.len() != self.settings().intervals + 1 {
            return vec![];
        }
        self.guesses_around(problem, Some(base))
    }

    fn guesses_around(&self, problem: &Problem, base: Option<&[Vector4<f64>]>) -> Vec<Guess> {
        let s = self.settings();
        let straight = match base {
            Some(b) => b.to_vec(),
            None => self.straight_line(problem),
        };
        let times = self.support_times();
        let total = s.total_time_s;
        let (a, b) = (position(&problem.start), position(&problem.goal));
        let v_own = (b - a) / total;
        // where the base has the ship at time t, and its velocity there (linear between states)
        let along = |t: f64| -> (Vector2<f64>, Vector2<f64>) {
            let Some(base) = base else { return (a + v_own * t, v_own) };
            let n = base.len() - 1;
            let u = (t / total * n as f64).clamp(0.0, n as f64);
            let k = (u.floor() as usize).min(n.saturating_sub(1));
            let f = u - k as f64;
            let (x, y) = (base[k], base[(k + 1).min(n)]);
            let p = position(&x) + (position(&y) - position(&x)) * f;
            let (vx, vy) = (crate::state::velocity(&x), crate::state::velocity(&y));
            let v = vx + (vy - vx) * f;
            (p, v)
        };
        let samples: Vec<(f64, Vector4<f64>)> = (0..=400)
            .map(|k| {
                let t = total * k as f64 / 400.0;
                let (p, v) = match base {
                    None => (a + (b - a) * (k as f64 / 400.0), v_own),
                    Some(_) => along(t),
                };
                (t, Vector4::new(p.x, p.y, v.x, v.y))
            })
            .collect();
        let mut reach: Vec<(usize, f64, f64)> = problem
            .targets
            .iter()
            .enumerate()
            .filter_map(|(k, t)| {
                let (d, at) = closest_approach(&samples, &seen(self, t));
                (d < REACH_FACTOR * s.dynamic.safe_radius(t)).then_some((k, d, at))
            })
            .collect();
        reach.sort_by(|x, y| x.1.total_cmp(&y.1));
        reach.truncate(MAX_TARGETS);
        if reach.is_empty() {
            return vec![];
        }
        let n = straight.len() - 1;
        (0..1usize << reach.len())
            .map(|bits| {
                let mut guess = straight.clone();
                let mut sides = Vec::with_capacity(reach.len());
                for (j, &(k, _, at)) in reach.iter().enumerate() {
                    let side: i8 = if bits >> j & 1 == 0 { 1 } else { -1 };
                    sides.push((k, side));
                    let target = seen(self, &problem.targets[k]);
                    let (p_at, v_at) = along(at);
                    let rel = v_at - target.velocity();
                    // the starboard normal of the relative motion (the route's if there is none)
                    let route = b - a;
                    let dir = if rel.norm() > 1e-6 {
                        rel / rel.norm()
                    } else if route.norm() > 1e-6 {
                        route / route.norm()
                    } else {
                        Vector2::new(0.0, 1.0)
                    };
                    let normal = Vector2::new(dir.y, -dir.x);
                    let offset = (p_at - target.position_at(at)).dot(&normal);
                    let want = f64::from(side) * SIDE_FACTOR * s.dynamic.safe_radius(&target);
                    let d = normal * (want - offset);
                    let w = (2.0 * d.norm() / v_at.norm().max(1e-6)).max(total / n as f64);
                    for (i, x) in guess.iter_mut().enumerate().take(n).skip(1) {
                        let tau = times[i] - at;
                        let bump = (-0.5 * tau * tau / (w * w)).exp();
                        let slope = -tau / (w * w) * bump;
                        *x += Vector4::new(d.x * bump, d.y * bump, d.x * slope, d.y * slope);
                    }
                }
                Guess { sides, states: guess }
            })
            .collect()
    }

    /// Plans from the planner's own guess; if that plan passes a target inside R or touches land,
    /// also from every homotopy guess, in parallel, and keeps the plan with the fewest violations,
    /// then the least final error (module docs).
    pub fn plan_multi_start(&mut self, problem: &Problem) -> Result<MultiStart, Error> {
        let t0 = std::time::Instant::now();
        self.multi_start_from(problem).map(|m| m.timed(t0))
    }

    fn multi_start_from(&mut self, problem: &Problem) -> Result<MultiStart, Error> {
        let own =
            self.solve(problem, PlanRequest { warm_start: Some(&self.initial_guess(problem)), ..Default::default() })?;
        let first = start_of(vec![], None, &own);
        // where the straight line runs into land or its safety distance, the plan is made again
        // from the routes through the water too (pushed off land, the straight line may have gone
        // round the wrong side of a pier, the long way round an island, or bunched its states)
        let close = SAFETY_SLACK * self.settings().safety_distance_m;
        let wants_routes = !self.straight_line_clear(problem);
        if own.violations() == 0 && !wants_routes {
            return Ok(MultiStart { plan: own, starts: vec![first], chosen: 0, routes: vec![] });
        }
        let mut guesses: Vec<(Option<usize>, Guess)> =
            self.homotopy_guesses(problem).into_iter().map(|g| (None, g)).collect();
        // the straight line runs into land or the safety distance: start along the shortest route
        // through the water as well, as it is and passing each target within reach on either side
        let mut routes = if wants_routes { self.land_routes_up_to(problem, 1)? } else { vec![] };
        guesses.extend(self.guesses_along_routes(problem, &routes, 0));
        let (mut plans, mut starts) = (vec![own], vec![first]);
        self.plan_guesses(problem, guesses, &mut plans, &mut starts)?;
        // with routes among the starts, one that keeps the safety distance is preferred
        let near_land =
            |plans: &[Plan]| -> Vec<bool> { plans.iter().map(|p| wants_routes && p.min_clearance_m < close).collect() };
        let mut chosen = self.best_start(&plans, &starts, &near_land(&plans));
        // no start kept clear of land and targets: the other ways round the islands too
        if violations(&starts[chosen]) > 0 && !routes.is_empty() {
            routes = self.land_routes(problem)?;
            let more = self.guesses_along_routes(problem, &routes, 1);
            self.plan_guesses(problem, more, &mut plans, &mut starts)?;
            chosen = self.best_start(&plans, &starts, &near_land(&plans));
        }
        let plan = plans.swap_remove(chosen);
        Ok(MultiStart { plan, starts, chosen, routes })
    }

    /// Plans along `route` (waypoints from the problem's start to its goal: a route the user gives,
    /// or the part of a mission's route this horizon flies): from the trajectory that flies it at
    /// constant speed ([`Route::trajectory`]), kept when its plan passes every target beyond R and
    /// keeps the safety distance from land; else also from that trajectory displaced round each
    /// target within reach (the homotopy set along the route), and, should none of those keep
    /// clear, from every start of [`plan_multi_start`](Self::plan_multi_start) as well. The kept
    /// plan has the fewest violations, then the least final error; [`MultiStart::routes`] holds
    /// `route` first.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use nalgebra::{Vector2, Vector4};
    /// use planning::map::{OccupancyGrid, Shape};
    /// use planning::planner::{Planner, PlannerSettings, Problem};
    /// use planning::route::Route;
    /// use planning::sdf::SignedDistanceField;
    /// // a wall across the straight line with a gap at its eastern end
    /// let wall = Shape::Rectangle { min: Vector2::new(0.0, 45.0), max: Vector2::new(80.0, 55.0) };
    /// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[wall])?;
    /// let problem = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
    ///     start: Vector4::new(40.0, 10.0, 0.0, 0.0), goal: Vector4::new(40.0, 90.0, 0.0, 0.0), targets: vec![] };
    /// let route = Route::new(vec![Vector2::new(40.0, 10.0), Vector2::new(90.0, 40.0),
    ///                             Vector2::new(90.0, 60.0), Vector2::new(40.0, 90.0)]);
    /// let settings = PlannerSettings { total_time_s: 60.0, safety_distance_m: 3.0, ..Default::default() };
    /// let out = Planner::new(settings)?.plan_along(&problem, &route)?;
    /// assert!(out.plan.min_clearance_m > 0.0, "{}", out.plan.min_clearance_m);
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn plan_along(&mut self, problem: &Problem, route: &Route) -> Result<MultiStart, Error> {
        let t0 = std::time::Instant::now();
        self.along_from(problem, route).map(|m| m.timed(t0))
    }

    fn along_from(&mut self, problem: &Problem, route: &Route) -> Result<MultiStart, Error> {
        let (n, total) = (self.settings().intervals, self.settings().total_time_s);
        let base = route.trajectory(n, total);
        let own = self.solve(problem, PlanRequest { warm_start: Some(&base), ..Default::default() })?;
        let close = SAFETY_SLACK * self.settings().safety_distance_m;
        let first = start_of(vec![], Some(0), &own);
        let routes = vec![route.clone()];
        if own.violations() == 0 && own.min_clearance_m >= close {
            return Ok(MultiStart { plan: own, starts: vec![first], chosen: 0, routes });
        }
        let guesses: Vec<_> = self.homotopy_guesses_along(problem, &base).into_iter().map(|g| (Some(0), g)).collect();
        let (mut plans, mut starts) = (vec![own], vec![first]);
        self.plan_guesses(problem, guesses, &mut plans, &mut starts)?;
        let near_land = |plans: &[Plan]| -> Vec<bool> { plans.iter().map(|p| p.min_clearance_m < close).collect() };
        let chosen = self.best_start(&plans, &starts, &near_land(&plans));
        // nothing along the route keeps clear: the starts the planner finds itself compete
        if violations(&starts[chosen]) > 0 {
            let other = self.plan_multi_start(problem)?;
            let (theirs, ours) = (&other.starts[other.chosen], &starts[chosen]);
            if violations(theirs).cmp(&violations(ours)).then(theirs.final_error.total_cmp(&ours.final_error)).is_lt() {
                return Ok(other);
            }
        }
        let plan = plans.swap_remove(chosen);
        Ok(MultiStart { plan, starts, chosen, routes })
    }

    /// The shortest route through the water from the problem's start to its goal when the straight
    /// line comes closer to land than the safety distance (`None` when it does not, or when no
    /// route keeps the hull off land): the route [`plan_along`](Self::plan_along) takes.
    pub fn land_route(&self, problem: &Problem) -> Result<Option<Route>, Error> {
        Ok(self.land_routes_up_to(problem, 1)?.into_iter().next())
    }

    /// The guesses along `routes` from the `from`-th on: each route's trajectory, and it displaced
    /// round each target within reach.
    fn guesses_along_routes(&self, problem: &Problem, routes: &[Route], from: usize) -> Vec<(Option<usize>, Guess)> {
        let mut out = vec![];
        for (k, route) in routes.iter().enumerate().skip(from) {
            let base = route.trajectory(self.settings().intervals, self.settings().total_time_s);
            let around = self.homotopy_guesses_along(problem, &base);
            out.push((Some(k), Guess { sides: vec![], states: base }));
            out.extend(around.into_iter().map(|g| (Some(k), g)));
        }
        out
    }

    /// Plans every guess (in parallel) onto `plans` and `starts`.
    fn plan_guesses(
        &mut self,
        problem: &Problem,
        guesses: Vec<(Option<usize>, Guess)>,
        plans: &mut Vec<Plan>,
        starts: &mut Vec<Start>,
    ) -> Result<(), Error> {
        let results = crate::planner::plan_in_parallel(self, &guesses, |planner, _, (_, g)| {
            planner.solve(problem, PlanRequest { warm_start: Some(&g.states), ..Default::default() })
        })?;
        for ((route, Guess { sides, .. }), r) in guesses.into_iter().zip(results) {
            let plan = r?;
            starts.push(start_of(sides, route, &plan));
            plans.push(plan);
        }
        Ok(())
    }

    /// The start to keep: the fewest violations, then one the vessel can fly, then one that keeps
    /// the safety distance from land where `near_land` says it does not, then the least error.
    fn best_start(&self, plans: &[Plan], starts: &[Start], near_land: &[bool]) -> usize {
        let limits = self.settings().vessel;
        let unflyable: Vec<bool> = plans.iter().map(|p| !crate::vessel::flyable(&p.dense, limits.as_ref())).collect();
        (0..starts.len())
            .min_by(|&x, &y| {
                let (a, b) = (&starts[x], &starts[y]);
                violations(a)
                    .cmp(&violations(b))
                    .then(unflyable[x].cmp(&unflyable[y]))
                    .then(near_land[x].cmp(&near_land[y]))
                    .then(a.final_error.total_cmp(&b.final_error))
            })
            .unwrap_or(0)
    }

    /// Whether the straight line from start to goal keeps the safety distance from land (with the
    /// hull's reach).
    fn straight_line_clear(&self, problem: &Problem) -> bool {
        let (a, b) = (position(&problem.start), position(&problem.goal));
        crate::route::segment_clearance(&problem.sdf, a, b) - problem.body.reach_m()
            >= self.settings().safety_distance_m
    }

    /// The routes through the water ([`crate::route::routes`]) when the straight line from start
    /// to goal comes closer to land than the safety distance (none otherwise): at least the hull's
    /// reach from land, preferring the safety distance.
    pub fn land_routes(&self, problem: &Problem) -> Result<Vec<Route>, Error> {
        self.land_routes_up_to(problem, RouteParams::default().max_routes)
    }

    fn land_routes_up_to(&self, problem: &Problem, max_routes: usize) -> Result<Vec<Route>, Error> {
        if self.straight_line_clear(problem) {
            return Ok(vec![]);
        }
        let (a, b) = (position(&problem.start), position(&problem.goal));
        let (hull, safety) = (problem.body.reach_m(), self.settings().safety_distance_m);
        let cell = problem.sdf.cell();
        // the routes that keep the safety distance; where there are none, those that keep the hull
        // off land, preferring the safety distance (a narrower channel, or the tip of a pier that a
        // route hugging it at the hull's reach would have the plan cut)
        let safe = RouteParams {
            min_clearance_m: hull + safety,
            preferred_clearance_m: hull + safety,
            corridor_m: (hull + safety).max(3.0 * cell),
            max_routes,
            ..Default::default()
        };
        if let Ok(found) = crate::route::routes(&problem.sdf, a, b, &safe) {
            return Ok(found);
        }
        let tight = RouteParams { min_clearance_m: hull + 0.5 * cell, ..safe };
        // no route at all: the plans from the straight line are all there is
        Ok(crate::route::routes(&problem.sdf, a, b, &tight).unwrap_or_default())
    }
}

/// A plan whose clearance to land is below this fraction of the safety distance, where the
/// straight line already comes within it, is "close to land" (the multi-start then also plans
/// from the routes through the water). The hinge keeps a plan a hair inside the distance it
/// asks for (the paper's lake, Table 8: 19.98 m of 20), which is not what this is for.
pub const SAFETY_SLACK: f64 = 0.95;

fn start_of(sides: Vec<(usize, i8)>, route: Option<usize>, plan: &Plan) -> Start {
    let inside_r = plan.targets.iter().filter(|t| t.min_separation_m < t.safe_radius_m).count();
    Start { sides, inside_r, on_land: plan.min_clearance_m < 0.0, final_error: plan.final_error, route }
}

fn violations(s: &Start) -> usize {
    s.inside_r + usize::from(s.on_land)
}
