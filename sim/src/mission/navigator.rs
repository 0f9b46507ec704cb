//! The planning half of a mission, apart from the ship it plans for: a [`Navigator`] holds the
//! problem, the replanner, the route round the land and the plan being flown, and replans from an
//! own-ship state and a target picture handed to it. A simulated [`Mission`](super::Mission) hands
//! it its hull model's state and its simulated picture; a live process (`dgpmp2-live`) the boat's
//! GNSS fix and its AIS tracks: the same replans either way.

use std::time::Instant;

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target};
use planning::planner::{Plan, PlannerSettings, Problem};
use planning::route::Route;
use planning::state::position;

use super::route::MissionRoute;
use super::warm::Followed;
use super::{GOAL_TOLERANCE_HULLS, MissionSettings, Replanner, Situation, relevance};
use crate::own_ship::{CRUISE_FRACTION, Hull, PathPoint, ShipState};

/// What one [`Navigator::replan`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Replanned {
    /// Wall-clock time of the replanner's call, milliseconds.
    pub latency_ms: f64,
    /// The plan's horizon, seconds.
    pub horizon_s: f64,
    /// The picture ids of the targets planned around (those that could come near).
    pub planned: Vec<usize>,
    /// The replanner's error, if it failed (the plan being flown is kept).
    pub error: Option<String>,
}

/// The planning half of a mission (module docs).
///
/// ```
/// # use std::sync::Arc;
/// # use nalgebra::{Vector2, Vector4};
/// # use planning::map::OccupancyGrid;
/// # use planning::planner::{PlannerSettings, Problem};
/// # use planning::sdf::SignedDistanceField;
/// use sim::mission::{Dgpmp2Replanner, MissionSettings, Navigator};
/// use sim::own_ship::ShipState;
/// # let grid = OccupancyGrid::from_shapes(Vector2::new(-50.0, -50.0), 2.0, 100, 150, &[])?;
/// # let problem = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
/// #     start: Vector4::new(0.0, 0.0, 0.0, 2.0), goal: Vector4::new(0.0, 200.0, 0.0, 2.0), targets: vec![] };
/// let settings = PlannerSettings { total_time_s: 100.0, ..Default::default() };
/// let mission = MissionSettings::default();
/// let mut nav = Navigator::new(&problem, &settings, &mission, Box::new(Dgpmp2Replanner::new()), None)?;
/// let own = ShipState::new(Vector2::new(1.0, 5.0), Vector2::new(0.0, 2.0));
/// let done = nav.replan(2.5, &own, &[]);
/// assert!(done.error.is_none());
/// let path = nav.path().expect("a plan to follow");
/// assert_eq!(path[0].0, 2.5); // in the caller's time
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Navigator<'a> {
    pub(super) problem: &'a Problem,
    pub(super) settings: &'a MissionSettings,
    /// The planner's settings with the hull's limits (and its free arrival) where the mission plans
    /// with them.
    pub(super) planner_settings: PlannerSettings,
    replanner: Box<dyn Replanner>,
    pub(super) fixed: Fixed,
    pub(super) followed: Option<Followed>,
    last_known: Vec<usize>,
    /// The route round the land (`None`: the straight line to the goal).
    route: Option<MissionRoute>,
    /// Plans for a hull model (not the perfect tracker): the default look-ahead is bounded.
    has_hull: bool,
}

/// What a mission derives from its settings once.
pub(super) struct Fixed {
    pub(super) goal: Vector2<f64>,
    pub(super) cruise_mps: f64,
    pub(super) own_length_m: f64,
    pub(super) own_width_m: f64,
    /// The own hull's half-diagonal, to grow small targets by ([`covering_both_hulls`]).
    hull_margin_m: Option<f64>,
    tracking_margin_m: f64,
    pub(super) goal_tolerance_m: f64,
}

impl<'a> Navigator<'a> {
    /// A navigator for `problem` (its start is the first plan's, until a state is handed in) with
    /// `planner_settings`, the mission's `settings` and `replanner`, for `hull` (`None`: the
    /// perfect tracker, of [`MissionSettings::own_dimensions_m`]); the settings and the problem
    /// are checked, and the route round the land is found.
    pub fn new(
        problem: &'a Problem,
        planner_settings: &PlannerSettings,
        settings: &'a MissionSettings,
        replanner: Box<dyn Replanner>,
        hull: Option<&dyn Hull>,
    ) -> Result<Navigator<'a>, crate::Error> {
        let s = settings;
        s.validate()?;
        problem.validate(&planner_settings.dynamic)?;
        // the hull's limits in the plan, and a cruise speed the hull has
        let mut with_hull = planner_settings.clone();
        if s.plan_with_hull_limits && with_hull.vessel.is_none() {
            with_hull.vessel = hull.map(|h| h.limits());
        }
        if s.free_arrival && with_hull.vessel.is_some() {
            with_hull.free_arrival = true;
        }
        with_hull.validate()?;
        let cruise_mps = match &with_hull.vessel {
            Some(l) => s.cruise_mps.min(CRUISE_FRACTION * l.max_speed_mps),
            None => s.cruise_mps,
        };
        let (own_length_m, own_width_m) = hull.map_or(s.own_dimensions_m, |h| h.dimensions());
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
            hull_margin_m: (s.plan_for_hull_size && hull.is_some()).then(|| 0.5 * own_length_m.hypot(own_width_m)),
            tracking_margin_m: if hull.is_some() { s.tracking_margin_m } else { 0.0 },
            goal_tolerance_m,
        };
        let route = mission_route(problem, &with_hull, &s.waypoints)?;
        Ok(Navigator {
            problem,
            settings,
            planner_settings: with_hull,
            replanner,
            fixed,
            followed: None,
            last_known: vec![],
            route,
            has_hull: hull.is_some(),
        })
    }

    /// The planner's settings the mission plans with (the hull's limits in them where it plans
    /// with them).
    pub fn planner_settings(&self) -> &PlannerSettings {
        &self.planner_settings
    }

    /// The goal is reached within this distance, metres.
    pub fn goal_tolerance_m(&self) -> f64 {
        self.fixed.goal_tolerance_m
    }

    /// `position` is within the goal's tolerance.
    pub fn at_goal(&self, position: Vector2<f64>) -> bool {
        (self.fixed.goal - position).norm() <= self.fixed.goal_tolerance_m
    }

    /// The plan being flown and the time it was made (its time 0), if there is one.
    pub fn plan(&self) -> Option<(f64, &Plan)> {
        self.followed.as_ref().map(|f| (f.t0, &f.plan))
    }

    /// The plan being flown as `(t, position, velocity)` samples in the caller's time, for a path
    /// follower ([`crate::own_ship::guidance`]).
    pub fn path(&self) -> Option<Vec<PathPoint>> {
        self.followed.as_ref().map(|f| f.path())
    }

    /// The plan's state at time `t` (held at its end), if there is a plan.
    pub fn planned_state(&self, t: f64) -> Option<Vector4<f64>> {
        self.followed.as_ref().map(|f| f.at(t))
    }

    /// Replans at time `t_s` for the own ship at `own` among the targets of `picture` (`(id,
    /// state)`, ids stable from one call to the next); a replan that fails keeps the plan being
    /// flown and says why.
    pub fn replan(&mut self, t_s: f64, own: &ShipState, picture: &[(usize, Target)]) -> Replanned {
        let dist = (self.fixed.goal - own.position).norm();
        let progress = self.route.as_mut().map(|r| r.advance(own.position));
        let (p, ps, piece, relevant) = self.situation(t_s, own, picture, dist, progress);
        let horizon = ps.total_time_s;
        // a target new to the picture: plan afresh (the old plan may run straight at it)
        let known: Vec<usize> = relevant.iter().map(|x| x.0).collect();
        let picture_changed = known != self.last_known;
        self.last_known = known.clone();
        let n = ps.intervals;
        let flown: Option<Vec<Vector4<f64>>> = self.followed.as_ref().map(|f| {
            (0..=n)
                .map(|i| {
                    let ti = t_s + horizon * i as f64 / n as f64;
                    match ps.free_arrival {
                        true => f.continued(ti),
                        false if i == n => p.goal,
                        false => f.at(ti),
                    }
                })
                .collect()
        });
        let situation = Situation {
            t_s,
            problem: &p,
            settings: &ps,
            picture: &relevant,
            picture_changed,
            flown: flown.as_deref(),
            route: piece.as_ref(),
        };
        let clock = Instant::now();
        let result = self.replanner.replan(&situation);
        let latency_ms = clock.elapsed().as_secs_f64() * 1e3;
        let error = match result {
            Ok(plan) => {
                self.followed = Some(Followed { t0: t_s, plan });
                None
            }
            Err(e) => Some(e.to_string()),
        };
        Replanned { latency_ms, horizon_s: horizon, planned: known, error }
    }

    /// The problem and the planner's settings of a replan now, `dist` from the goal (and `progress`
    /// along the route with the distance from it, on a route): the horizon, the start, the targets
    /// as planned and the goal of this horizon, and the part of the route it flies.
    fn situation(
        &self,
        t_s: f64,
        own: &ShipState,
        picture: &[(usize, Target)],
        dist: f64,
        progress: Option<(f64, f64)>,
    ) -> (Problem, PlannerSettings, Option<Route>, Vec<(usize, Target)>) {
        let (s, f, ps) = (self.settings, &self.fixed, &self.planner_settings);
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
        p.start = self.start_state(t_s, own);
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
        let default_bound = s.max_interval_s.filter(|_| self.has_hull).map(|dt| dt * ps.intervals as f64);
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
        let relevant = self.relevant(own, picture, pace, horizon);
        p.targets = self.planned_targets(&relevant);
        (p, PlannerSettings { total_time_s: horizon, free_arrival, ..ps.clone() }, piece, relevant)
    }

    /// The targets of the picture that could come near while the ship plans ([`relevance`]).
    fn relevant(&self, own: &ShipState, picture: &[(usize, Target)], pace: f64, horizon: f64) -> Vec<(usize, Target)> {
        let speed = own.velocity().norm().max(pace);
        relevance::relevant(picture, own.position, speed, horizon, &self.planner_settings.dynamic)
    }

    /// A replan's start: where the plan has the ship now while it tracks it (the tracking error is
    /// the autopilot's to remove, not the planner's), else where the ship is (and while the plan's
    /// state is one the hull can have: a plan that broke the speed limit would otherwise pin every
    /// later plan's start to that speed).
    fn start_state(&self, t_s: f64, own: &ShipState) -> Vector4<f64> {
        let ps = &self.planner_settings;
        let within_speed = |x: &Vector4<f64>| {
            ps.vessel.as_ref().is_none_or(|l| {
                x.fixed_rows::<2>(2).norm() <= l.max_speed_mps * (1.0 + planning::vessel::LIMIT_TOLERANCE)
            })
        };
        let v = own.velocity();
        self.followed
            .as_ref()
            .map(|fl| fl.at(t_s))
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
