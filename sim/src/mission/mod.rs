//! A closed-loop mission (the paper's §7 ROS mission, without ROS): the own ship follows the latest
//! plan with a vessel model, the targets move, and the planner replans at a fixed rate from the
//! current own state and the latest target picture, warm-started from its previous plan.
//!
//! A [`Mission`] is a loop of four steps, each a method: [`observe`](Mission::observe) the target
//! picture, [`replan`](Mission::replan) when one is due (through a [`Replanner`]: D-GPMP2,
//! D-GPMP2-COLREGs or your own), [`measure`](Mission::measure) the true separations, and
//! [`advance`](Mission::advance) the own ship and the targets by one step; [`run`] is that loop.
//!
//! The target picture ([`crate::mission::picture`]) is either perfect (the targets' true states) or AIS:
//! simulated type 19 broadcasts every `ais_interval_s` once a target's `appears_s` has passed (a
//! target can first appear mid-mission), or a recorded stream, decoded exactly as a live feed.
//!
//! Every replan's wall-clock latency is recorded. "Collided" is measured at every step from the
//! true states: the own hull's rectangle (its length and width about its position, turned to its
//! heading) and the target's (its AIS dimensions or length and width, along its course) touch
//! ([`crate::contact`]); the smallest hull-to-hull gap is reported beside the centre distance.

use std::time::Instant;

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target};
use planning::planner::{PlannerSettings, Problem};
use planning::route::Route;
use planning::state::{position, velocity};

use crate::mission::picture::Picture;
use crate::own_ship::Hull;
use crate::own_ship::{CRUISE_FRACTION, ShipState};
use crate::target::TargetModel;

pub mod picture;

pub use relevance::{RELEVANCE_RADII, RELEVANCE_S};
mod relevance;
mod replanner;
mod result;
mod route;
mod settings;
mod warm;

pub use replanner::{ColregReplanner, Dgpmp2Replanner, ENCOUNTER_CLEAR_R, Replanner, Situation};
pub use result::{LogRow, MissionResult};
use route::MissionRoute;
pub use settings::{GOAL_TOLERANCE_HULLS, MAX_INTERVAL_S, MAX_STEPS, MissionSettings, OwnModel, PlannerKind};
use warm::Followed;

impl PlannerKind {
    /// The replanner of this kind.
    pub fn replanner(&self) -> Result<Box<dyn Replanner>, crate::Error> {
        Ok(match self {
            PlannerKind::Dgpmp2 => Box::new(Dgpmp2Replanner::new()),
            PlannerKind::Colregs(c) => Box::new(ColregReplanner::new(c.clone())?),
        })
    }
}

/// Runs a mission: the own ship from `problem.start` to `problem.goal` among `targets` (their
/// states at time 0 are theirs; `problem.targets` is ignored), planning with `planner_settings`
/// and the replanner of [`MissionSettings::planner`].
pub fn run(
    problem: &Problem,
    planner_settings: &PlannerSettings,
    targets: &mut [Box<dyn TargetModel>],
    settings: &MissionSettings,
) -> Result<MissionResult, crate::Error> {
    let replanner: Box<dyn Replanner> = match &settings.planner {
        PlannerKind::Colregs(c) => Box::new(ColregReplanner::new(c.clone())?.with_fairways(&settings.fairways)),
        PlannerKind::Dgpmp2 => settings.planner.replanner()?,
    };
    Ok(Mission::new(problem, planner_settings, targets, settings, replanner)?.fly())
}

/// What the own ship knows of the targets at one step, and what they truly are.
#[derive(Debug, Clone)]
pub struct Observation {
    /// The targets' true states (a replayed AIS stream's own tracks in replay).
    pub truth: Vec<Target>,
    /// The picture: `(picture id, state)`.
    pub picture: Vec<(usize, Target)>,
}

/// A mission in progress (module docs): the own ship, its hull model, the targets, the replanner
/// and what has been measured so far.
///
/// ```
/// # use std::sync::Arc;
/// # use nalgebra::{Vector2, Vector4};
/// # use planning::map::OccupancyGrid;
/// # use planning::planner::{PlannerSettings, Problem};
/// # use planning::sdf::SignedDistanceField;
/// use sim::mission::{Dgpmp2Replanner, Mission, MissionSettings};
/// # let grid = OccupancyGrid::from_shapes(Vector2::new(-50.0, -50.0), 2.0, 100, 150, &[])?;
/// # let problem = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
/// #     start: Vector4::new(0.0, 0.0, 0.0, 2.0), goal: Vector4::new(0.0, 200.0, 0.0, 2.0), targets: vec![] };
/// let settings = PlannerSettings { total_time_s: 100.0, ..Default::default() };
/// let mission = MissionSettings { replan_hz: 2.0, max_time_s: 200.0, ..Default::default() };
/// let mut m = Mission::new(&problem, &settings, &mut [], &mission, Box::new(Dgpmp2Replanner::new()))?;
/// loop {
///     let seen = m.observe();
///     m.replan(&seen);
///     m.measure(&seen);
///     if m.arrived() || m.out_of_time() { break; }
///     m.advance();
/// }
/// assert!(m.finish().reached_goal);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Mission<'a> {
    problem: &'a Problem,
    settings: &'a MissionSettings,
    /// The planner's settings with the hull's limits (and its free arrival) where the mission plans
    /// with them.
    planner_settings: PlannerSettings,
    targets: &'a mut [Box<dyn TargetModel>],
    replanner: Box<dyn Replanner>,
    look: Picture,
    vessel: Option<Box<dyn Hull>>,
    own: ShipState,
    fixed: Fixed,
    t: f64,
    step: usize,
    followed: Option<Followed>,
    last_known: Vec<usize>,
    /// The route round the land (`None`: the straight line to the goal).
    route: Option<MissionRoute>,
    measured: Measured,
}

/// What a mission derives from its settings once.
struct Fixed {
    goal: Vector2<f64>,
    cruise_mps: f64,
    own_length_m: f64,
    own_width_m: f64,
    /// The own hull's half-diagonal, to grow small targets by ([`covering_both_hulls`]).
    hull_margin_m: Option<f64>,
    tracking_margin_m: f64,
    goal_tolerance_m: f64,
    replan_every: usize,
}

/// What a mission has measured so far.
struct Measured {
    min_hull: f64,
    min_sep: f64,
    min_ratio: f64,
    collided: bool,
    path_len: f64,
    min_clear: f64,
    latency: Vec<f64>,
    failed: usize,
    first_seen: Vec<Option<f64>>,
    replan_after: Vec<Option<f64>>,
    max_plan_horizon: f64,
    log: Vec<LogRow>,
    reached: bool,
}

impl<'a> Mission<'a> {
    /// A mission at time 0 (the arguments as [`run`]'s), replanned by `replanner`; the settings and
    /// the problem are checked.
    pub fn new(
        problem: &'a Problem,
        planner_settings: &PlannerSettings,
        targets: &'a mut [Box<dyn TargetModel>],
        settings: &'a MissionSettings,
        replanner: Box<dyn Replanner>,
    ) -> Result<Mission<'a>, crate::Error> {
        let s = settings;
        s.validate()?;
        problem.validate(&planner_settings.dynamic)?;
        let start_v = Vector2::new(problem.start[2], problem.start[3]);
        let own = ShipState::new(Vector2::new(problem.start[0], problem.start[1]), start_v);
        let vessel = s.model.hull(own);
        // the hull's limits in the plan, and a cruise speed the hull has
        let mut with_hull = planner_settings.clone();
        if s.plan_with_hull_limits && with_hull.vessel.is_none() {
            with_hull.vessel = vessel.as_ref().map(|h| h.limits());
        }
        if s.free_arrival && with_hull.vessel.is_some() {
            with_hull.free_arrival = true;
        }
        with_hull.validate()?;
        let cruise_mps = match &with_hull.vessel {
            Some(l) => s.cruise_mps.min(CRUISE_FRACTION * l.max_speed_mps),
            None => s.cruise_mps,
        };
        let (own_length_m, own_width_m) = vessel.as_ref().map_or(s.own_dimensions_m, |h| h.dimensions());
        let goal_tolerance_m = s.goal_tolerance_m.unwrap_or((GOAL_TOLERANCE_HULLS * own_length_m).max(3.0));
        let map_size = (problem.sdf.extent() - problem.sdf.origin()).norm();
        if goal_tolerance_m > map_size {
            return Err(crate::Error::invalid(
                "mission.goal_tolerance_m (--goal-tolerance)",
                format!("{goal_tolerance_m} m is larger than the map ({map_size:.0} m across)"),
            ));
        }
        let fixed = Fixed {
            goal: Vector2::new(problem.goal[0], problem.goal[1]),
            cruise_mps,
            own_length_m,
            own_width_m,
            hull_margin_m: (s.plan_for_hull_size && vessel.is_some()).then(|| 0.5 * own_length_m.hypot(own_width_m)),
            tracking_margin_m: if vessel.is_some() { s.tracking_margin_m } else { 0.0 },
            goal_tolerance_m,
            replan_every: (1.0 / (s.replan_hz * s.dt_s)).round().max(1.0) as usize,
        };
        let route = mission_route(problem, &with_hull, &s.waypoints)?;
        let n = targets.len();
        Ok(Mission {
            problem,
            settings,
            planner_settings: with_hull,
            look: Picture::new(s, n),
            targets,
            replanner,
            vessel,
            own,
            fixed,
            t: 0.0,
            step: 0,
            followed: None,
            last_known: vec![],
            route,
            measured: Measured {
                min_hull: f64::INFINITY,
                min_sep: f64::INFINITY,
                min_ratio: f64::INFINITY,
                collided: false,
                path_len: 0.0,
                min_clear: f64::INFINITY,
                latency: vec![],
                failed: 0,
                first_seen: vec![None; n],
                replan_after: vec![None; n],
                max_plan_horizon: 0.0,
                log: vec![],
                reached: false,
            },
        })
    }

    /// Mission time, seconds.
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// The own ship's state now.
    pub fn own(&self) -> ShipState {
        self.own
    }

    /// The planner's settings the mission plans with (the hull's limits in them where it plans
    /// with them).
    pub fn planner_settings(&self) -> &PlannerSettings {
        &self.planner_settings
    }

    /// The targets' true states and the picture of them now (the AIS picture advances its clock).
    pub fn observe(&mut self) -> Observation {
        let mut truth: Vec<Target> = self.targets.iter().map(|m| m.now()).collect();
        let picture = self.look.at(self.t, &mut truth);
        let m = &mut self.measured;
        for (k, _) in &picture {
            if *k >= m.first_seen.len() {
                m.first_seen.resize(*k + 1, None);
                m.replan_after.resize(*k + 1, None);
            }
            m.first_seen[*k].get_or_insert(self.t);
        }
        Observation { truth, picture }
    }

    /// Replans from `seen` if a replan is due (every `1 / replan_hz` seconds, until the goal is
    /// within its tolerance); a replan that fails is counted and the plan being flown kept.
    pub fn replan(&mut self, seen: &Observation) {
        let dist = (self.fixed.goal - self.own.position).norm();
        if !self.step.is_multiple_of(self.fixed.replan_every) || dist <= self.fixed.goal_tolerance_m {
            return;
        }
        let progress = self.route.as_mut().map(|r| r.advance(self.own.position));
        let (p, ps, piece, relevant) = self.situation(&seen.picture, dist, progress);
        let horizon = ps.total_time_s;
        self.measured.max_plan_horizon = self.measured.max_plan_horizon.max(horizon);
        // a target new to the picture: plan afresh (the old plan may run straight at it)
        let known: Vec<usize> = relevant.iter().map(|x| x.0).collect();
        let picture_changed = known != self.last_known;
        self.last_known = known;
        let n = ps.intervals;
        let flown: Option<Vec<Vector4<f64>>> = self.followed.as_ref().map(|f| {
            (0..=n)
                .map(|i| {
                    let ti = self.t + horizon * i as f64 / n as f64;
                    match ps.free_arrival {
                        true => f.continued(ti),
                        false if i == n => p.goal,
                        false => f.at(ti),
                    }
                })
                .collect()
        });
        let situation = Situation {
            t_s: self.t,
            problem: &p,
            settings: &ps,
            picture: &relevant,
            picture_changed,
            flown: flown.as_deref(),
            route: piece.as_ref(),
        };
        let clock = Instant::now();
        let result = self.replanner.replan(&situation);
        self.measured.latency.push(clock.elapsed().as_secs_f64() * 1e3);
        match result {
            Ok(plan) => {
                self.followed = Some(Followed { t0: self.t, plan });
                for (k, _) in &relevant {
                    self.measured.replan_after[*k].get_or_insert(self.t);
                }
            }
            Err(_) => self.measured.failed += 1,
        }
    }

    /// The problem and the planner's settings of a replan now, `dist` from the goal (and `progress`
    /// along the route with the distance from it, on a route): the horizon, the start, the targets
    /// as planned and the goal of this horizon, and the part of the route it flies.
    fn situation(
        &self,
        picture: &[(usize, Target)],
        dist: f64,
        progress: Option<(f64, f64)>,
    ) -> (Problem, PlannerSettings, Option<Route>, Vec<(usize, Target)>) {
        let (s, f, ps) = (self.settings, &self.fixed, &self.planner_settings);
        let own = &self.own;
        // the remaining distance at the cruise speed, or at the mean of the present and goal speeds
        // when that is faster (a horizon too long for the way left makes the plan slow down first,
        // and a plan followed only for its first instants then never arrives)
        let v_goal = Vector2::new(self.problem.goal[2], self.problem.goal[3]).norm();
        let mut pace = f.cruise_mps.max(0.5 * (own.velocity().norm() + v_goal));
        if let Some(l) = &ps.vessel {
            pace = pace.min(CRUISE_FRACTION * l.max_speed_mps);
        }
        // on a route, the way left along it
        let route = self.route.as_ref().zip(progress);
        let way_left = route.map_or(dist, |(r, (at, off))| r.length_m() - at + off);
        let mut horizon = (way_left / pace).max(s.min_horizon_s);
        let mut p = self.problem.clone();
        p.start = self.start_state();
        // a goal to be reached faster than the hull cruises is reached at its cruise speed
        if let Some(l) = &ps.vessel {
            let cap = CRUISE_FRACTION * l.max_speed_mps;
            let v = Vector2::new(p.goal[2], p.goal[3]);
            if v.norm() > cap {
                let v = v * (cap / v.norm());
                (p.goal[2], p.goal[3]) = (v.x, v.y);
            }
        }
        // a bounded look-ahead: beyond it, an intermediate goal on the route (the line to the goal
        // in open water), as far along it as the cruise takes the ship in that time, passed at the
        // cruise speed
        let mut to_s = f64::INFINITY;
        // (the default bound is a hull's: the perfect tracker plans the whole route, as the paper)
        let default_bound = s.max_interval_s.filter(|_| self.vessel.is_some()).map(|dt| dt * ps.intervals as f64);
        let longest = s.horizon_s.or(default_bound);
        // (at the cruise speed, not at the pace: a ship faster than the cruise would put the goal
        // farther, plan faster to reach it, and be faster still at the next replan)
        if let Some(max_h) = longest.filter(|h| horizon > *h) {
            let cruise = f.cruise_mps;
            let (q, dir) = match route {
                Some((r, (at, _))) => {
                    to_s = at + cruise * max_h;
                    r.point_at(to_s)
                }
                None => {
                    let dir = (f.goal - own.position) / dist;
                    (own.position + dir * (cruise * max_h), dir)
                }
            };
            let w = dir * cruise;
            p.goal = Vector4::new(q.x, q.y, w.x, w.y);
            horizon = max_h;
        }
        let piece = route.map(|(r, _)| r.piece(p.start.xy(), to_s));
        // an intermediate goal on a route is reached at its time: free, a plan may end anywhere on
        // the goal's line short of it, and round a bend that line runs back past the ship (which
        // then stays where it is); the goal moves on along the route at every replan
        let free_arrival = ps.free_arrival && !(route.is_some() && to_s.is_finite());
        let relevant = self.relevant(picture, pace, horizon);
        p.targets = self.planned_targets(&relevant);
        (p, PlannerSettings { total_time_s: horizon, free_arrival, ..ps.clone() }, piece, relevant)
    }

    /// The targets of the picture that could come near while the ship plans ([`relevance`]).
    fn relevant(&self, picture: &[(usize, Target)], pace: f64, horizon: f64) -> Vec<(usize, Target)> {
        let speed = self.own.velocity().norm().max(pace);
        relevance::relevant(picture, self.own.position, speed, horizon, &self.planner_settings.dynamic)
    }

    /// A replan's start: where the plan has the ship now while it tracks it (the tracking error is
    /// the autopilot's to remove, not the planner's), else where the ship is (and while the plan's
    /// state is one the hull can have: a plan that broke the speed limit would otherwise pin every
    /// later plan's start to that speed).
    fn start_state(&self) -> Vector4<f64> {
        let (own, ps) = (&self.own, &self.planner_settings);
        let within_speed = |x: &Vector4<f64>| {
            ps.vessel.as_ref().is_none_or(|l| {
                x.fixed_rows::<2>(2).norm() <= l.max_speed_mps * (1.0 + planning::vessel::LIMIT_TOLERANCE)
            })
        };
        let v = own.velocity();
        self.followed
            .as_ref()
            .map(|fl| fl.at(self.t))
            .filter(|x| (position(x) - own.position).norm() <= self.settings.replan_from_plan_m && within_speed(x))
            .unwrap_or(Vector4::new(own.position.x, own.position.y, v.x, v.y))
    }

    /// The targets as planned: every R grown by the hull's tracking margin, then small ones to
    /// cover both hulls.
    fn planned_targets(&self, picture: &[(usize, Target)]) -> Vec<Target> {
        let (f, model) = (&self.fixed, &self.planner_settings.dynamic);
        picture
            .iter()
            .map(|(_, tg)| {
                let tg = if f.tracking_margin_m > 0.0 { model.grown(tg, f.tracking_margin_m) } else { *tg };
                f.hull_margin_m.map_or(tg, |own_half_diagonal| covering_both_hulls(model, &tg, own_half_diagonal))
            })
            .collect()
    }

    /// Measures the true separations, the hull gaps and the clearance to land now, logs the step
    /// (every [`MissionSettings::log_every`]) and notes an arrival.
    pub fn measure(&mut self, seen: &Observation) {
        let (own, f, m) = (&self.own, &self.fixed, &mut self.measured);
        let model = &self.planner_settings.dynamic;
        let (l2, w2) = (f.own_length_m / 2.0, f.own_width_m / 2.0);
        let own_hull = crate::contact::rectangle(own.position, own.heading, l2, l2, w2, w2);
        for tg in &seen.truth {
            let d = (tg.position - own.position).norm();
            m.min_sep = m.min_sep.min(d);
            m.min_ratio = m.min_ratio.min(d / model.safe_radius(tg));
            let gap = crate::contact::distance(&own_hull, &crate::contact::target_rectangle(tg));
            m.min_hull = m.min_hull.min(gap);
            m.collided |= gap <= 0.0;
        }
        m.min_clear = m.min_clear.min(self.problem.sdf.value(&own.position));
        if self.step.is_multiple_of(self.settings.log_every.max(1)) {
            let v = own.velocity();
            m.log.push(LogRow {
                t: self.t,
                own: own.position,
                velocity: v,
                heading_deg: own.heading.to_degrees().rem_euclid(360.0),
                speed_mps: v.norm(),
                targets: seen.truth.iter().map(|x| x.position).collect(),
                seen: seen.picture.len(),
            });
        }
        m.reached |= (f.goal - own.position).norm() <= f.goal_tolerance_m;
    }

    /// The goal was within its tolerance at the last [`measure`](Self::measure).
    pub fn arrived(&self) -> bool {
        self.measured.reached
    }

    /// The mission's time is up ([`MissionSettings::max_time_s`]).
    pub fn out_of_time(&self) -> bool {
        self.t >= self.settings.max_time_s
    }

    /// Moves the own ship along the plan being flown (exactly, or by its hull model) and the
    /// targets by one step.
    pub fn advance(&mut self) {
        let dt = self.settings.dt_s;
        let before = self.own.position;
        match (&mut self.vessel, &self.followed) {
            (None, Some(f)) => {
                let x = f.at(self.t + dt);
                self.own = ShipState::new(position(&x), velocity(&x));
                if velocity(&x).norm() == 0.0 {
                    self.own.heading = (x[0] - before.x).atan2(x[1] - before.y);
                }
            }
            (Some(hull), followed) => {
                hull.step(followed.as_ref().map(|f| f.path()).as_deref(), self.t, dt);
                self.own = hull.state();
            }
            (None, None) => {}
        }
        self.measured.path_len += (self.own.position - before).norm();
        for m in self.targets.iter_mut() {
            m.step(self.t, dt, &self.own);
        }
        self.t += dt;
        self.step += 1;
    }

    /// Flies the mission to its end (the goal or the time limit): observe, replan, measure and
    /// advance, step after step.
    pub fn fly(mut self) -> MissionResult {
        loop {
            let seen = self.observe();
            self.replan(&seen);
            self.measure(&seen);
            if self.arrived() || self.out_of_time() {
                return self.finish();
            }
            self.advance();
        }
    }

    /// What the mission did.
    pub fn finish(self) -> MissionResult {
        let m = self.measured;
        MissionResult {
            reached_goal: m.reached,
            goal_tolerance_m: self.fixed.goal_tolerance_m,
            min_hull_separation_m: m.min_hull,
            collided: m.collided,
            min_separation_m: m.min_sep,
            min_separation_over_r: m.min_ratio,
            path_length_m: m.path_len,
            mission_time_s: self.t,
            replan_latency_ms: m.latency,
            max_plan_horizon_s: m.max_plan_horizon,
            failed_replans: m.failed,
            first_seen_s: m.first_seen,
            first_replan_after_seen_s: m.replan_after,
            min_clearance_m: m.min_clear,
            log: m.log,
            ais: self.look.ais_stats(),
        }
    }
}

/// The route a mission follows: through `waypoints` when there are any (each in the map and in the
/// water), else the shortest route through the water where the straight line comes closer to land
/// than the safety distance, else none.
fn mission_route(
    problem: &Problem,
    settings: &PlannerSettings,
    waypoints: &[Vector2<f64>],
) -> Result<Option<MissionRoute>, crate::Error> {
    let (start, goal) = (problem.start.xy(), problem.goal.xy());
    if waypoints.is_empty() {
        let route = planning::planner::Planner::new(settings.clone())?.land_route(problem)?;
        return Ok(route.map(|r| MissionRoute::new(r.waypoints)));
    }
    let (lo, hi) = (problem.sdf.origin(), problem.sdf.extent());
    for (k, w) in waypoints.iter().enumerate() {
        let field = format!("mission.waypoints[{k}]");
        if w.x < lo.x || w.x > hi.x || w.y < lo.y || w.y > hi.y {
            let range = format!("[{}, {}] × [{}, {}] m", lo.x, hi.x, lo.y, hi.y);
            return Err(crate::Error::invalid(field, format!("({}, {}) is outside the map {range}", w.x, w.y)));
        }
        let d = problem.sdf.value(w);
        if d <= 0.0 {
            return Err(crate::Error::invalid(
                field,
                format!("({}, {}) is on land (signed distance {d:.2} m)", w.x, w.y),
            ));
        }
    }
    let points = std::iter::once(start).chain(waypoints.iter().copied()).chain(std::iter::once(goal)).collect();
    Ok(Some(MissionRoute::new(points)))
}

/// `target` as planned for an own hull of half-diagonal `own_half_diagonal_m`: grown just enough that
/// its safe radius covers both hulls' half-diagonals (no two rectangles touch while their centres are
/// farther apart than that), else unchanged.
fn covering_both_hulls(model: &DynamicModel, target: &Target, own_half_diagonal_m: f64) -> Target {
    let length = target.size.length();
    let width = target.size.length_plus_width() - length;
    let needed = 0.5 * length.hypot(width) + own_half_diagonal_m - model.safe_radius(target);
    if needed > 0.0 { model.grown(target, needed) } else { *target }
}
