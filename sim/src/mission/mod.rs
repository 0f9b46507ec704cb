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

use nalgebra::Vector2;
use planning::dynamic::Target;
use planning::planner::{PlannerSettings, Problem};
use planning::state::{position, velocity};

use crate::mission::picture::Picture;
use crate::own_ship::Hull;
use crate::own_ship::ShipState;
use crate::target::TargetModel;

pub mod picture;

pub use relevance::{RELEVANCE_RADII, RELEVANCE_S};
mod relevance;
mod replanner;
mod result;
mod route;
mod settings;
mod warm;

pub use navigator::{Navigator, Replanned};
mod navigator;

pub use replanner::{ColregReplanner, Dgpmp2Replanner, ENCOUNTER_CLEAR_R, Replanner, Situation};
pub use result::{LogRow, MissionResult};
pub use settings::{GOAL_TOLERANCE_HULLS, MAX_INTERVAL_S, MAX_STEPS, MissionSettings, OwnModel, PlannerKind};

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
    Ok(Mission::new(problem, planner_settings, targets, settings, replanner(settings)?)?.fly())
}

/// The replanner of [`MissionSettings::planner`], D-GPMP2-COLREGs with the mission's fairways.
pub fn replanner(settings: &MissionSettings) -> Result<Box<dyn Replanner>, crate::Error> {
    Ok(match &settings.planner {
        PlannerKind::Colregs(c) => Box::new(ColregReplanner::new(c.clone())?.with_fairways(&settings.fairways)),
        PlannerKind::Dgpmp2 => settings.planner.replanner()?,
    })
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
    nav: Navigator<'a>,
    settings: &'a MissionSettings,
    targets: &'a mut [Box<dyn TargetModel>],
    look: Picture,
    vessel: Option<Box<dyn Hull>>,
    own: ShipState,
    t: f64,
    step: usize,
    replan_every: usize,
    measured: Measured,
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
        let start_v = Vector2::new(problem.start[2], problem.start[3]);
        let own = ShipState::new(Vector2::new(problem.start[0], problem.start[1]), start_v);
        let vessel = s.model.hull(own);
        let nav = Navigator::new(problem, planner_settings, settings, replanner, vessel.as_deref())?;
        let n = targets.len();
        Ok(Mission {
            nav,
            settings,
            look: Picture::new(s, n),
            targets,
            vessel,
            own,
            t: 0.0,
            step: 0,
            replan_every: (1.0 / (s.replan_hz * s.dt_s)).round().max(1.0) as usize,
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
        self.nav.planner_settings()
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
        if !self.step.is_multiple_of(self.replan_every) || self.nav.at_goal(self.own.position) {
            return;
        }
        let done = self.nav.replan(self.t, &self.own, &seen.picture);
        let m = &mut self.measured;
        m.max_plan_horizon = m.max_plan_horizon.max(done.horizon_s);
        m.latency.push(done.latency_ms);
        match done.error {
            None => {
                for k in &done.planned {
                    m.replan_after[*k].get_or_insert(self.t);
                }
            }
            Some(_) => m.failed += 1,
        }
    }

    /// Measures the true separations, the hull gaps and the clearance to land now, logs the step
    /// (every [`MissionSettings::log_every`]) and notes an arrival.
    pub fn measure(&mut self, seen: &Observation) {
        let (own, f, m) = (&self.own, &self.nav.fixed, &mut self.measured);
        let model = &self.nav.planner_settings.dynamic;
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
        m.min_clear = m.min_clear.min(self.nav.problem.sdf.value(&own.position));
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
        self.step_all(None);
    }

    /// Moves the own ship by one step steering to `order` (`(course rad, speed m/s)`, `None`: no
    /// order yet) instead of along its own plan, and the targets: the own ship of a companion boat
    /// whose planner runs elsewhere (`dgpmp2 boat`). The perfect tracker has no autopilot to
    /// order: it stays where it is.
    pub fn advance_by(&mut self, order: Option<(f64, f64)>) {
        self.step_all(Some(order));
    }

    /// One step (`external`: an order from outside instead of the plan).
    fn step_all(&mut self, external: Option<Option<(f64, f64)>>) {
        let dt = self.settings.dt_s;
        let before = self.own.position;
        match (&mut self.vessel, &self.nav.followed) {
            (Some(hull), _) if external.is_some() => {
                hull.step_order(external.flatten(), dt);
                self.own = hull.state();
            }
            (None, _) if external.is_some() => {}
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
            goal_tolerance_m: self.nav.fixed.goal_tolerance_m,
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
