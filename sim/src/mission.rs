//! A closed-loop mission (the paper's §7 ROS mission, without ROS): the own ship follows the latest
//! plan with a vessel model, the targets move, and the planner replans at a fixed rate from the
//! current own state and the latest target picture, warm-started from its previous plan.
//!
//! The target picture ([`crate::picture`]) is either perfect (the targets' true states) or AIS:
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
use planning::planner::{Planner, PlannerSettings, Problem};

use crate::ais::LocalFrame;
use crate::target::TargetModel;
use crate::vessel::{Autopilot, ShipState, ThreeDof, ThreeDofParams};

mod warm;
use warm::{Followed, SEED_WARM_UNLESS, SeedPlan, within_r};

/// How the own ship moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OwnModel {
    /// Exactly along the latest plan (the paper's "perfect autopilot").
    Perfect,
    /// The WAM-V's 3-DOF model with its autopilot.
    ThreeDof(ThreeDofParams, Autopilot),
    /// The Telemetron's 3-DOF model with its course and speed autopilot.
    Telemetron(crate::hulls::TelemetronParams),
    /// The kinematic first-order course/speed model.
    Kinematic,
}

impl OwnModel {
    /// The model at `state` (`None` for the perfect tracker).
    pub fn hull(&self, state: ShipState) -> Option<Box<dyn crate::hulls::Hull>> {
        match *self {
            OwnModel::Perfect => None,
            OwnModel::ThreeDof(p, ap) => {
                Some(Box::new(crate::hulls::WamV { model: ThreeDof::new(p, state), autopilot: ap }))
            }
            OwnModel::Telemetron(p) => Some(Box::new(crate::hulls::Telemetron::new(p, state))),
            OwnModel::Kinematic => Some(Box::new(crate::hulls::Kinematic::new(state))),
        }
    }
}

/// Which planner replans.
// one per mission, never in a collection: the size of the COLREG settings costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum PlannerKind {
    /// D-GPMP2.
    Dgpmp2,
    /// D-GPMP2-COLREGs.
    Colregs(colregs::planner::ColregSettings),
}

/// Mission settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionSettings {
    /// Replans per second (default 10).
    pub replan_hz: f64,
    /// Simulation step, seconds (default 0.05).
    pub dt_s: f64,
    /// Give up after this long, seconds.
    pub max_time_s: f64,
    /// The goal is reached within this distance, metres (`None`: [`GOAL_TOLERANCE_HULLS`] hull
    /// lengths, at least 3 m: a hull cannot hit a point, and one that misses it by less than its
    /// turning circle would orbit it).
    pub goal_tolerance_m: Option<f64>,
    /// Cruise speed the horizon is planned at (remaining distance over it), m/s.
    pub cruise_mps: f64,
    /// Shortest planning horizon, seconds.
    pub min_horizon_s: f64,
    /// Longest planning horizon, seconds (`None`: the whole remaining route). Beyond it each plan
    /// ends at an intermediate goal on the line to the goal, where the cruise takes the ship in
    /// that time, passed at the cruise speed: a long route then replans in bounded time at the
    /// same resolution.
    pub horizon_s: Option<f64>,
    /// The own ship's length and width for the collision test, metres (the WAM-V 16's,
    /// 4.88 × 2.44 m); a hull model uses its own instead.
    pub own_dimensions_m: (f64, f64),
    /// Plan with the own-ship model's limits ([`crate::hulls::Hull::limits`]) when the planner
    /// settings have none, and cruise no faster than [`CRUISE_FRACTION`](crate::vessel::CRUISE_FRACTION)
    /// of its top speed (default true).
    pub plan_with_hull_limits: bool,
    /// With the hull's limits in the plan, leave each plan's arrival time free
    /// ([`PlannerSettings::free_arrival`](planning::planner::PlannerSettings::free_arrival): it
    /// ends on the goal's line at or before the goal), so that a detour is flown within the hull's
    /// speed (default true). Held to arrive when the remaining distance at the cruise speed
    /// takes it, every detour asked for more than the cruise, and a WAM-V cruising at 85 % of its
    /// top speed was planned at up to 3.5 m/s of its 2.3 in emergencies: it fell behind its plan
    /// half a metre a second (on 400 random encounters, 398 / 381 / 335 clear of contact /
    /// outside R / compliant held, 400 / 396 / 360 free).
    pub free_arrival: bool,
    /// With a hull model, plan each target whose safe radius is smaller than its half-diagonal plus
    /// the own hull's grown until it covers both ([`planning::dynamic::DynamicModel::grown`]), so
    /// a plan that keeps R cannot touch: a 4.88 m WAM-V otherwise touches a 1.4 m kayak (R = 1.8 m)
    /// at a centre distance above R (default true; the perfect tracker plans its point, as the
    /// paper).
    pub plan_for_hull_size: bool,
    /// With a hull model, plan every target's safe radius this much larger, metres (default 1):
    /// the hull flies its plan within a metre or two, not on it, and a plan that passes at R
    /// exactly is flown inside it (on 400 random WAM-V encounters, with the limits' stiffer rounds
    /// uncapped, 394 outside R without it and 398 with it; the perfect tracker plans R itself, as
    /// the paper).
    pub tracking_margin_m: f64,
    /// Replan from the previous plan's state for now while the ship is within this distance of
    /// it, metres (else from the ship's measured state).
    pub replan_from_plan_m: f64,
    /// The own ship's model.
    pub model: OwnModel,
    /// The planner.
    pub planner: PlannerKind,
    /// `Some`: the picture comes from AIS broadcasts every this many seconds; `None`: perfect.
    pub ais_interval_s: Option<f64>,
    /// When each target starts broadcasting (AIS picture only), seconds; missing: from the start.
    pub appears_s: Vec<f64>,
    /// Log every this many steps.
    pub log_every: usize,
    /// A recorded AIS stream to replay instead of simulated targets: `(mission time s, line)` and
    /// the datum of the local frame. The picture and the separations are then the stream's tracks.
    pub ais_replay: Option<(Vec<(f64, String)>, LocalFrame)>,
}

impl Default for MissionSettings {
    fn default() -> Self {
        MissionSettings {
            replan_hz: 10.0,
            dt_s: 0.05,
            max_time_s: 300.0,
            goal_tolerance_m: None,
            cruise_mps: 2.0,
            min_horizon_s: 1.0,
            horizon_s: None,
            own_dimensions_m: (4.88, 2.44),
            plan_with_hull_limits: true,
            free_arrival: true,
            plan_for_hull_size: true,
            tracking_margin_m: 1.0,
            replan_from_plan_m: 3.0,
            model: OwnModel::Perfect,
            planner: PlannerKind::Dgpmp2,
            ais_interval_s: None,
            appears_s: vec![],
            log_every: 2,
            ais_replay: None,
        }
    }
}

/// A mission's encounters last until the target is past and this many safe radii away
/// ([`EncounterTracker::until_clear`](colregs::encounter::EncounterTracker::until_clear)).
pub const ENCOUNTER_CLEAR_R: f64 = 2.0;

/// The default goal tolerance in hull lengths ([`MissionSettings::goal_tolerance_m`]).
pub const GOAL_TOLERANCE_HULLS: f64 = 2.0;

/// Most simulation steps of one mission (`max_time_s / dt_s`): two million (a day at 50 ms, the default step).
pub const MAX_STEPS: f64 = 2e6;

impl MissionSettings {
    /// Checks every setting; the error names it (and the `sim` option that sets it), its value and
    /// the allowed range.
    ///
    /// ```
    /// use sim::mission::MissionSettings;
    /// assert!(MissionSettings::default().validate().is_ok());
    /// let e = MissionSettings { max_time_s: f64::NAN, ..Default::default() }.validate().unwrap_err();
    /// assert!(e.to_string().contains("max_time_s"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<(), crate::Error> {
        use planning::limits::check;
        check("mission.dt_s", self.dt_s, (1e-3, 10.0), "s")?;
        check("mission.replan_hz (--replan-hz)", self.replan_hz, (1e-3, 1.0 / self.dt_s), "Hz")?;
        check("mission.max_time_s (--max-time)", self.max_time_s, (self.dt_s, self.dt_s * MAX_STEPS), "s")?;
        if let Some(tol) = self.goal_tolerance_m {
            check("mission.goal_tolerance_m (--goal-tolerance)", tol, (1e-3, 1e4), "m")?;
        }
        check("mission.cruise_mps", self.cruise_mps, (1e-3, planning::limits::SPEED_MPS.1), "m/s")?;
        check("mission.min_horizon_s", self.min_horizon_s, planning::limits::TOTAL_TIME_S, "s")?;
        if let Some(h) = self.horizon_s {
            check("mission.horizon_s (--horizon-s)", h, (self.min_horizon_s, planning::limits::TOTAL_TIME_S.1), "s")?;
        }
        check("mission.own_dimensions_m (length)", self.own_dimensions_m.0, (0.0, 1e3), "m")?;
        check("mission.own_dimensions_m (width)", self.own_dimensions_m.1, (0.0, 1e3), "m")?;
        check("mission.replan_from_plan_m", self.replan_from_plan_m, (0.0, 1e4), "m")?;
        check("mission.tracking_margin_m", self.tracking_margin_m, (0.0, 1e3), "m")?;
        if let Some(every) = self.ais_interval_s {
            check("mission.ais_interval_s (--ais-interval)", every, (self.dt_s, 3600.0), "s")?;
        }
        for (k, &t) in self.appears_s.iter().enumerate() {
            check(&format!("mission.appears_s[{k}]"), t, (0.0, self.max_time_s), "s")?;
        }
        if self.log_every == 0 {
            return Err(crate::Error::invalid("mission.log_every", "must be at least 1"));
        }
        if let Some((lines, _)) = &self.ais_replay
            && let Some((k, (t, _))) = lines.iter().enumerate().find(|(_, (t, _))| !t.is_finite())
        {
            return Err(crate::Error::invalid(format!("mission.ais_replay[{k}]"), format!("time {t} is not finite")));
        }
        Ok(())
    }
}

/// One logged instant.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// Mission time, seconds.
    pub t: f64,
    /// Own position, metres.
    pub own: Vector2<f64>,
    /// Own velocity over ground, east/north m/s.
    pub velocity: Vector2<f64>,
    /// Own heading, degrees clockwise from north.
    pub heading_deg: f64,
    /// Own speed over ground, m/s.
    pub speed_mps: f64,
    /// Each target's true position.
    pub targets: Vec<Vector2<f64>>,
    /// Targets in the picture the planner had.
    pub seen: usize,
}

/// What a mission did, measured from its log.
#[derive(Debug, Clone)]
pub struct MissionResult {
    /// Within the goal tolerance before the time limit.
    pub reached_goal: bool,
    /// The goal tolerance used, metres.
    pub goal_tolerance_m: f64,
    /// The two hulls touched (module docs).
    pub collided: bool,
    /// Smallest hull-to-hull gap to any target, metres (0 on contact).
    pub min_hull_separation_m: f64,
    /// Smallest distance to any target, time-aligned, metres.
    pub min_separation_m: f64,
    /// Smallest separation over that target's safe radius.
    pub min_separation_over_r: f64,
    /// Distance sailed, metres.
    pub path_length_m: f64,
    /// Time to the goal (or to the limit), seconds.
    pub mission_time_s: f64,
    /// Wall-clock latency of every replan, milliseconds.
    pub replan_latency_ms: Vec<f64>,
    /// The longest plan's duration, seconds (at most [`MissionSettings::horizon_s`]).
    pub max_plan_horizon_s: f64,
    /// Replans that failed (the ship kept the previous plan).
    pub failed_replans: usize,
    /// When each target first entered the picture, seconds (`None`: never).
    pub first_seen_s: Vec<Option<f64>>,
    /// The first replan at or after each target entered the picture, seconds.
    pub first_replan_after_seen_s: Vec<Option<f64>>,
    /// Smallest clearance to land, metres.
    pub min_clearance_m: f64,
    /// The log.
    pub log: Vec<LogRow>,
    /// AIS decoder counts (AIS picture only).
    pub ais: Option<crate::ais::AisStats>,
}

impl MissionResult {
    /// `(p50, p99, max)` of the replan latency, milliseconds.
    pub fn latency_summary(&self) -> (f64, f64, f64) {
        let mut v = self.replan_latency_ms.clone();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return (0.0, 0.0, 0.0);
        }
        let q = |p: f64| v[((v.len() as f64 * p).ceil() as usize).clamp(1, v.len()) - 1];
        (q(0.5), q(0.99), v[v.len() - 1])
    }
}

/// Runs a mission: the own ship from `problem.start` to `problem.goal` among `targets` (their
/// states at time 0 are theirs; `problem.targets` is ignored), planning with `planner_settings`.
pub fn run(
    problem: &Problem,
    planner_settings: &PlannerSettings,
    targets: &mut [Box<dyn TargetModel>],
    settings: &MissionSettings,
) -> Result<MissionResult, crate::Error> {
    let s = settings;
    s.validate()?;
    problem.validate(&planner_settings.dynamic)?;
    let goal = Vector2::new(problem.goal[0], problem.goal[1]);
    let start_v = Vector2::new(problem.start[2], problem.start[3]);
    let mut own = ShipState::new(Vector2::new(problem.start[0], problem.start[1]), start_v);
    let mut vessel = s.model.hull(own);
    let mut look = crate::picture::Picture::new(s, targets.len());
    // the hull's limits in the plan, and a cruise speed the hull has
    let mut with_hull = planner_settings.clone();
    if s.plan_with_hull_limits && with_hull.vessel.is_none() {
        with_hull.vessel = vessel.as_ref().map(|h| h.limits());
    }
    if s.free_arrival && with_hull.vessel.is_some() {
        with_hull.free_arrival = true;
    }
    let planner_settings = &with_hull;
    let cruise_mps = match &planner_settings.vessel {
        Some(l) => s.cruise_mps.min(crate::vessel::CRUISE_FRACTION * l.max_speed_mps),
        None => s.cruise_mps,
    };
    let (own_length, own_width) = vessel.as_ref().map_or(s.own_dimensions_m, |h| h.dimensions());
    // the own hull's half-diagonal, to grow small targets by ([`covering_both_hulls`])
    let hull_margin_m = (s.plan_for_hull_size && vessel.is_some()).then(|| 0.5 * own_length.hypot(own_width));
    let tracking_margin_m = if vessel.is_some() { s.tracking_margin_m } else { 0.0 };
    let goal_tolerance_m = s.goal_tolerance_m.unwrap_or((GOAL_TOLERANCE_HULLS * own_length).max(3.0));
    let mut min_hull = f64::INFINITY;
    let map_size = (problem.sdf.extent() - problem.sdf.origin()).norm();
    if goal_tolerance_m > map_size {
        return Err(crate::Error::invalid(
            "mission.goal_tolerance_m (--goal-tolerance)",
            format!("{goal_tolerance_m} m is larger than the map ({map_size:.0} m across)"),
        ));
    }
    let model = planner_settings.dynamic;
    let mut planner = Planner::new(planner_settings.clone())?;
    let n = planner_settings.intervals;
    let mut followed: Option<Followed> = None;
    let mut last_known: Vec<usize> = vec![];
    let mut colreg_seed: Option<(Vec<(usize, u64)>, u64)> = None;
    let mut seed_plan: Option<SeedPlan> = None;
    // the targets (picture ids) an emergency plan was taken for, held until they are past
    let mut emergency_for: Vec<usize> = vec![];
    let mut encounters = colregs::encounter::EncounterTracker::until_clear(ENCOUNTER_CLEAR_R);
    let (mut latency, mut failed) = (vec![], 0);
    let mut first_seen: Vec<Option<f64>> = vec![None; targets.len()];
    let mut replan_after: Vec<Option<f64>> = vec![None; targets.len()];
    let mut log = vec![];
    let (mut min_sep, mut min_ratio, mut collided, mut path_len) = (f64::INFINITY, f64::INFINITY, false, 0.0);
    let mut min_clear = f64::INFINITY;
    let replan_every = (1.0 / (s.replan_hz * s.dt_s)).round().max(1.0) as usize;
    let mut t = 0.0;
    let mut max_plan_horizon = 0.0f64;
    let mut step = 0usize;
    let mut reached = false;
    loop {
        // the picture
        let mut truth: Vec<Target> = targets.iter().map(|m| m.now()).collect();
        let picture = look.at(t, &mut truth);
        for (k, _) in &picture {
            if *k >= first_seen.len() {
                first_seen.resize(*k + 1, None);
                replan_after.resize(*k + 1, None);
            }
            if first_seen[*k].is_none() {
                first_seen[*k] = Some(t);
            }
        }
        // replan
        let dist = (goal - own.position).norm();
        if step.is_multiple_of(replan_every) && dist > goal_tolerance_m {
            // the remaining distance at the cruise speed, or at the mean of the present and goal
            // speeds when that is faster (a horizon too long for the way left makes the plan slow
            // down first, and a plan followed only for its first instants then never arrives)
            let v_goal = Vector2::new(problem.goal[2], problem.goal[3]).norm();
            let mut pace = cruise_mps.max(0.5 * (own.velocity().norm() + v_goal));
            if let Some(l) = &planner_settings.vessel {
                pace = pace.min(crate::vessel::CRUISE_FRACTION * l.max_speed_mps);
            }
            let mut horizon = (dist / pace).max(s.min_horizon_s);
            let v = own.velocity();
            let mut p = problem.clone();
            // plan on from where the plan has the ship now while it tracks it (the tracking error
            // is the autopilot's to remove, not the planner's), else from where the ship is
            // (and while the plan's state is one the hull can have: a plan that broke the speed
            // limit would otherwise pin every later plan's start to that speed)
            let within_speed = |x: &Vector4<f64>| {
                planner_settings.vessel.as_ref().is_none_or(|l| {
                    x.fixed_rows::<2>(2).norm() <= l.max_speed_mps * (1.0 + planning::vessel::LIMIT_TOLERANCE)
                })
            };
            p.start = followed
                .as_ref()
                .map(|f| f.at(t))
                .filter(|x| (Vector2::new(x[0], x[1]) - own.position).norm() <= s.replan_from_plan_m && within_speed(x))
                .unwrap_or(Vector4::new(own.position.x, own.position.y, v.x, v.y));
            // every R grown by the hull's tracking margin, then small ones to cover both hulls
            p.targets = picture
                .iter()
                .map(|(_, tg)| {
                    let tg = if tracking_margin_m > 0.0 { model.grown(tg, tracking_margin_m) } else { *tg };
                    hull_margin_m.map_or(tg, |own_half_diagonal| covering_both_hulls(&model, &tg, own_half_diagonal))
                })
                .collect();
            // a goal to be reached faster than the hull cruises is reached at its cruise speed
            if let Some(l) = &planner_settings.vessel {
                let cap = crate::vessel::CRUISE_FRACTION * l.max_speed_mps;
                let v = Vector2::new(p.goal[2], p.goal[3]);
                if v.norm() > cap {
                    let v = v * (cap / v.norm());
                    (p.goal[2], p.goal[3]) = (v.x, v.y);
                }
            }
            // a bounded look-ahead: beyond it, an intermediate goal on the line to the goal, as
            // far along it as the cruise takes the ship in that time, passed at the cruise speed
            if let Some(max_h) = s.horizon_s.filter(|h| horizon > *h) {
                let dir = (goal - own.position) / dist;
                let (q, w) = (own.position + dir * (pace * max_h), dir * pace);
                p.goal = Vector4::new(q.x, q.y, w.x, w.y);
                horizon = max_h;
            }
            let mut ps = planner_settings.clone();
            ps.total_time_s = horizon;
            max_plan_horizon = max_plan_horizon.max(horizon);
            // a target new to the picture: plan afresh (the old plan may run straight at it, a
            // stationary point of the risk the optimiser cannot leave); else warm-start
            let known: Vec<usize> = picture.iter().map(|x| x.0).collect();
            let fresh = known != last_known;
            last_known = known;
            let previous: Option<Vec<Vector4<f64>>> = followed.as_ref().map(|f| {
                (0..=n)
                    .map(|i| {
                        let ti = t + horizon * i as f64 / n as f64;
                        match planner_settings.free_arrival {
                            true => f.continued(ti),
                            false if i == n => p.goal,
                            false => f.at(ti),
                        }
                    })
                    .collect()
            });
            let mut warm = previous.clone().filter(|_| !fresh);
            // a warm start that runs within R of a target would hold the optimiser at the risk's
            // stationary point: start afresh from the planner's own guess (bent to starboard)
            if warm.as_ref().is_some_and(|w| within_r(w, horizon, &p.targets, &model, (1.0, false))) {
                warm = None;
            }
            let clock = Instant::now();
            let result = match &s.planner {
                PlannerKind::Dgpmp2 => {
                    planner.set_total_time_s(horizon)?;
                    planner.plan(&p, warm.as_deref()).map_err(crate::Error::from)
                }
                PlannerKind::Colregs(c) => {
                    // an encounter holds from when the risk arises until the target is past,
                    // whatever a fresh look after our alteration says
                    let own_now = colregs::planner::own_at_start(&p, ps.total_time_s);
                    let tracked: Vec<_> = picture
                        .iter()
                        .map(|(k, tg)| {
                            encounters.update(*k as u64, t, &own_now, tg, model.safe_radius(tg), &c.checker.classifier)
                        })
                        .collect();
                    // keep the seed (so the side and the angle) chosen at the first plan: a new
                    // draw at every replan could change sides halfway through (a fresh draw of
                    // every seed at each new encounter flew worse on the WAM-V Imazu cases: 10
                    // clear of 12 against 12)
                    let active: Vec<(usize, u64)> = picture
                        .iter()
                        .zip(&tracked)
                        .filter(|(_, tr)| tr.encounter != colregs::encounter::Encounter::NoRisk)
                        .map(|((k, _), tr)| (*k, tr.since_s.to_bits()))
                        .collect();
                    let mut c = match &colreg_seed {
                        Some((_, seed)) => colregs::planner::ColregSettings { seeds: 1, seed: *seed, ..c.clone() },
                        _ => c.clone(),
                    };
                    if c.emergency_within_s.is_infinite() {
                        c.emergency_within_s = colregs::planner::REPLANNING_EMERGENCY_WITHIN_S;
                    }
                    // the kept seed starts from its own last plan (not after a new target: that
                    // plan may run straight at it; with vessel limits, nor when an encounter has
                    // begun or ended: that plan was made for others, and its limits, started
                    // stiff, hold it from the alteration the new one needs), unless that runs
                    // into a target's R
                    let same_encounters = colreg_seed.as_ref().is_some_and(|(was, _)| *was == active);
                    let seed_warm = seed_plan
                        .as_ref()
                        .filter(|_| !fresh && (same_encounters || ps.vessel.is_none()))
                        .map(|sp| sp.resample(t, horizon, n, &p, planner_settings.free_arrival))
                        .filter(|w| !within_r(w, horizon, &p.targets, &model, SEED_WARM_UNLESS));
                    emergency_for.retain(|k| {
                        picture
                            .iter()
                            .find(|x| x.0 == *k)
                            .is_some_and(|(_, tg)| colregs::encounter::Geometry::new(&own_now, tg).tcpa_s > 0.0)
                    });
                    let warm = colregs::planner::WarmStart {
                        seed: seed_warm.as_deref(),
                        flown: previous.as_deref(),
                        hold_emergency: !emergency_for.is_empty(),
                    };
                    colregs::planner::ColregPlanner::new(ps.clone(), c)
                        // an emergency starts from the plan being flown, wherever it runs (the
                        // emergency plan is checked before it is taken)
                        .and_then(|planner| planner.plan_tracked(&p, tracked, warm))
                        .map(|out| {
                            colreg_seed = Some((active, out.candidates[out.chosen].seed));
                            seed_plan = Some(SeedPlan { t0: t, horizon, support: out.seed_support });
                            if !out.emergency {
                                emergency_for.clear();
                            }
                            for j in out.endangering {
                                let k = picture[j].0;
                                if !emergency_for.contains(&k) {
                                    emergency_for.push(k);
                                }
                            }
                            out.plan
                        })
                        .map_err(crate::Error::from)
                }
            };
            latency.push(clock.elapsed().as_secs_f64() * 1e3);
            match result {
                Ok(plan) => {
                    followed = Some(Followed { t0: t, plan });
                    for (k, _) in &picture {
                        if replan_after[*k].is_none() {
                            replan_after[*k] = Some(t);
                        }
                    }
                }
                Err(_) => failed += 1,
            }
        }
        // measure now
        let (l2, w2) = (own_length / 2.0, own_width / 2.0);
        let own_hull = crate::contact::rectangle(own.position, own.heading, l2, l2, w2, w2);
        for tg in &truth {
            let d = (tg.position - own.position).norm();
            let r = model.safe_radius(tg);
            min_sep = min_sep.min(d);
            min_ratio = min_ratio.min(d / r);
            let gap = crate::contact::distance(&own_hull, &crate::contact::target_rectangle(tg));
            min_hull = min_hull.min(gap);
            if gap <= 0.0 {
                collided = true;
            }
        }
        min_clear = min_clear.min(problem.sdf.value(&own.position));
        if step.is_multiple_of(s.log_every.max(1)) {
            let v = own.velocity();
            log.push(LogRow {
                t,
                own: own.position,
                velocity: v,
                heading_deg: own.heading.to_degrees().rem_euclid(360.0),
                speed_mps: v.norm(),
                targets: truth.iter().map(|x| x.position).collect(),
                seen: picture.len(),
            });
        }
        if (goal - own.position).norm() <= goal_tolerance_m {
            reached = true;
            break;
        }
        if t >= s.max_time_s {
            break;
        }
        // move
        let before = own.position;
        match (&mut vessel, &followed) {
            (None, Some(f)) => {
                let x = f.at(t + s.dt_s);
                own = ShipState::new(Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]));
                if Vector2::new(x[2], x[3]).norm() == 0.0 {
                    own.heading = (x[0] - before.x).atan2(x[1] - before.y);
                }
            }
            (Some(m), Some(f)) => {
                m.step(Some(&f.path()), t, s.dt_s);
                own = m.state();
            }
            (Some(m), None) => {
                m.step(None, t, s.dt_s);
                own = m.state();
            }
            (None, None) => {}
        }
        path_len += (own.position - before).norm();
        for m in targets.iter_mut() {
            m.step(t, s.dt_s, &own);
        }
        t += s.dt_s;
        step += 1;
    }
    Ok(MissionResult {
        reached_goal: reached,
        goal_tolerance_m,
        min_hull_separation_m: min_hull,
        collided,
        min_separation_m: min_sep,
        min_separation_over_r: min_ratio,
        path_length_m: path_len,
        mission_time_s: t,
        replan_latency_ms: latency,
        max_plan_horizon_s: max_plan_horizon,
        failed_replans: failed,
        first_seen_s: first_seen,
        first_replan_after_seen_s: replan_after,
        min_clearance_m: min_clear,
        log,
        ais: look.ais_stats(),
    })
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
