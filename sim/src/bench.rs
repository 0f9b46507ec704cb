//! Closed-loop benchmark rows: one scenario flown by D-GPMP2 (frozen and predicted fields),
//! D-GPMP2-COLREGs and DWA, each measured from the track it sailed and judged by the same COLREG
//! checker.

use colregs::checker::RuleFailure;
use nalgebra::{Vector2, Vector4};
use planning::dynamic::Prediction;
use planning::planner::{PlannerSettings, Problem};

use crate::Error;
use crate::mission::{MissionSettings, OwnModel, PlannerKind, run};

/// One planner's closed-loop run on one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRow {
    /// Scenario name.
    pub scenario: String,
    /// `dgpmp2_frozen`, `dgpmp2`, `dgpmp2_colregs` or `dwa`.
    pub planner: &'static str,
    /// Reached the goal within the time limit.
    pub reached_goal: bool,
    /// The hulls touched ([`crate::contact`]).
    pub collided: bool,
    /// Smallest hull-to-hull gap, metres (`None` without targets).
    pub min_hull_gap_m: Option<f64>,
    /// Smallest time-aligned separation over the target's safe radius (`None` without targets).
    pub min_separation_over_r: Option<f64>,
    /// Smallest clearance of the sailed track to land, metres (infinite without land).
    pub min_clearance_m: f64,
    /// Distance sailed, metres.
    pub path_length_m: f64,
    /// Mission time, seconds.
    pub mission_time_s: f64,
    /// Median and 99th-percentile time per replan (DWA: per window), milliseconds.
    pub latency_ms: (f64, f64),
    /// Every replan's time, milliseconds (DWA: the mean per window, once), to pool a suite's
    /// percentiles over all its replans.
    pub replan_ms: Vec<f64>,
    /// The COLREG checker's verdict on the sailed track.
    pub compliant: bool,
    /// The checks that failed, per target.
    pub failures: Vec<RuleFailure>,
    /// The best separation over `R` an escape of the hull keeps ([`crate::baselines::escape::best_escape`]:
    /// whether the case can be kept at `R` at all; `None` for the perfect tracker or without
    /// targets), the same for every planner of a scenario.
    pub escape_over_r: Option<f64>,
}

/// The sailed track as a dense trajectory `(t, [x, y, vx, vy])` for the checker, velocities by
/// central differences of the positions (as `dgpmp2 sim --json` and `bench --closed-loop` judge it).
///
/// ```
/// let track = [(0.0, nalgebra::Vector2::new(0.0, 0.0)), (1.0, nalgebra::Vector2::new(0.0, 2.0))];
/// assert_eq!(sim::bench::dense(&track)[0].1[3], 2.0);
/// ```
pub fn dense(track: &[(f64, Vector2<f64>)]) -> Vec<(f64, Vector4<f64>)> {
    (0..track.len())
        .map(|k| {
            let (a, b) = (track[k.saturating_sub(1)], track[(k + 1).min(track.len() - 1)]);
            let v = if b.0 > a.0 { (b.1 - a.1) / (b.0 - a.0) } else { Vector2::zeros() };
            (track[k].0, Vector4::new(track[k].1.x, track[k].1.y, v.x, v.y))
        })
        .collect()
}

/// The targets' motions to judge a run by: a target that holds its course and speed at constant
/// velocity, one that manoeuvres ([`planning::behaviour`]) as the log recorded it.
pub fn motions(
    log: &[crate::mission::LogRow],
    targets: &[planning::dynamic::Target],
    behaviours: &[planning::behaviour::TargetBehaviour],
) -> Vec<colregs::checker::Motion> {
    use colregs::checker::{Motion, TrackSample};
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            if behaviours.get(k).is_none_or(|b| b.is_constant()) {
                return Motion::Constant(*t);
            }
            let track: Vec<(f64, Vector2<f64>)> =
                log.iter().filter_map(|row| row.targets.get(k).map(|p| (row.t, *p))).collect();
            let samples = dense(&track)
                .into_iter()
                .map(|(t_s, x)| TrackSample { t_s, position: x.xy(), velocity: Vector2::new(x[2], x[3]) })
                .collect();
            Motion::Recorded { size: t.size, samples }
        })
        .collect()
}

/// How a closed-loop benchmark flies: the own ship's model, replans per second, the longest
/// planning horizon (`None`: the whole remaining route) and the route's waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// The own ship.
    pub model: OwnModel,
    /// Replans per second.
    pub replan_hz: f64,
    /// [`MissionSettings::horizon_s`].
    pub horizon_s: Option<f64>,
    /// Give up after this long (`None`: three times the scenario's duration plus 30 s).
    pub max_time_s: Option<f64>,
    /// [`MissionSettings::waypoints`] (a scenario's `waypoints`; empty: the mission finds its route).
    pub waypoints: Vec<Vector2<f64>>,
    /// [`MissionSettings::fairways`] (a scenario's `[[fairways]]`): D-GPMP2-COLREGs keeps rules 9
    /// and 10 in them, and every planner's track is judged by them.
    pub fairways: Vec<planning::fairway::Fairway>,
    /// How each target moves (a scenario's `target_behaviours`; empty: all at constant velocity);
    /// a run is judged against what they did. DWA plans among them at constant velocity.
    pub behaviours: Vec<planning::behaviour::TargetBehaviour>,
}

/// The names of the planners a closed-loop benchmark flies, in the order of its rows.
pub const PLANNERS: [&str; 4] = ["dgpmp2_frozen", "dgpmp2", "dgpmp2_colregs", "dwa"];

/// The four planners on `problem` (its targets at constant velocity), flown as `flight` says.
///
/// ```no_run
/// let s = planning::scenario::Scenario::load("scenarios/missions/ros_mission.toml")?;
/// let flight = sim::bench::Flight { model: sim::mission::OwnModel::Perfect, replan_hz: 10.0, horizon_s: None, max_time_s: None, waypoints: vec![], fairways: vec![], behaviours: vec![] };
/// let rows = sim::bench::closed_loop(&s.name, &s.problem, &s.settings, flight)?;
/// assert_eq!(rows.len(), 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn closed_loop(
    name: &str,
    problem: &Problem,
    settings: &PlannerSettings,
    flight: Flight,
) -> Result<Vec<ClosedLoopRow>, Error> {
    closed_loop_with(name, problem, settings, flight, &PLANNERS)
}

/// [`closed_loop`] with only the planners named in `only` (names from [`PLANNERS`]; an unknown
/// name is an error).
///
/// ```no_run
/// let s = planning::scenario::Scenario::load("scenarios/missions/ros_mission.toml")?;
/// let flight = sim::bench::Flight { model: sim::mission::OwnModel::Perfect, replan_hz: 10.0, horizon_s: None, max_time_s: None, waypoints: vec![], fairways: vec![], behaviours: vec![] };
/// let rows = sim::bench::closed_loop_with(&s.name, &s.problem, &s.settings, flight, &["dgpmp2_colregs"])?;
/// assert_eq!(rows[0].planner, "dgpmp2_colregs");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn closed_loop_with(
    name: &str,
    problem: &Problem,
    settings: &PlannerSettings,
    flight: Flight,
    only: &[&str],
) -> Result<Vec<ClosedLoopRow>, Error> {
    if let Some(bad) = only.iter().find(|p| !PLANNERS.contains(p)) {
        return Err(Error::invalid("planners", format!("unknown planner {bad:?}; the planners are {PLANNERS:?}")));
    }
    let route = (problem.goal - problem.start).fixed_rows::<2>(0).norm();
    let case = Case {
        name,
        problem,
        settings,
        cruise: (route / settings.total_time_s).max(0.1),
        max_time: flight.max_time_s.unwrap_or(3.0 * settings.total_time_s + 30.0),
        checker: colregs::checker::CheckerParams::default(),
        escape: crate::baselines::escape::best_escape(problem, &settings.dynamic, &flight.model)
            .map(|e| e.min_separation_over_r),
    };
    let variants: [(&'static str, Prediction, PlannerKind); 3] = [
        ("dgpmp2_frozen", Prediction::Frozen, PlannerKind::Dgpmp2),
        ("dgpmp2", Prediction::ConstantVelocity { growth_mps: 0.0 }, PlannerKind::Dgpmp2),
        ("dgpmp2_colregs", Prediction::ConstantVelocity { growth_mps: 0.0 }, PlannerKind::Colregs(Default::default())),
    ];
    let mut rows = Vec::with_capacity(4);
    for (label, prediction, planner) in variants.into_iter().filter(|v| only.contains(&v.0)) {
        rows.push(case.mission_row(&flight, label, prediction, planner)?);
    }
    if only.contains(&"dwa") {
        rows.push(case.dwa_row(&flight.fairways));
    }
    Ok(rows)
}

/// One scenario of a closed-loop suite, and what every planner's row of it shares.
struct Case<'a> {
    name: &'a str,
    problem: &'a Problem,
    settings: &'a PlannerSettings,
    /// The mission's cruise speed: the route over the scenario's duration.
    cruise: f64,
    /// When a mission gives up, seconds.
    max_time: f64,
    checker: colregs::checker::CheckerParams,
    /// The escape oracle's best separation over `R`.
    escape: Option<f64>,
}

impl Case<'_> {
    /// The mission of one planner variant, measured.
    fn mission_row(
        &self,
        flight: &Flight,
        label: &'static str,
        prediction: Prediction,
        planner: PlannerKind,
    ) -> Result<ClosedLoopRow, Error> {
        let (problem, settings) = (self.problem, self.settings);
        let mut s = settings.clone();
        s.dynamic.prediction = prediction;
        let mut targets = crate::target::models(&problem.targets, &flight.behaviours);
        let m = MissionSettings {
            replan_hz: flight.replan_hz,
            cruise_mps: self.cruise,
            max_time_s: self.max_time,
            horizon_s: flight.horizon_s,
            model: flight.model,
            planner,
            waypoints: flight.waypoints.clone(),
            fairways: flight.fairways.clone(),
            ..Default::default()
        };
        let r = run(problem, &s, &mut targets, &m)?;
        let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
        let motions = motions(&r.log, &problem.targets, &flight.behaviours);
        let (compliant, failures) = self.judge(&dense(&track), &motions, &flight.fairways);
        let (p50, p99, _) = r.latency_summary();
        Ok(ClosedLoopRow {
            scenario: self.name.to_string(),
            planner: label,
            reached_goal: r.reached_goal,
            collided: r.collided,
            min_hull_gap_m: (!problem.targets.is_empty()).then_some(r.min_hull_separation_m),
            min_separation_over_r: (!problem.targets.is_empty()).then_some(r.min_separation_over_r),
            min_clearance_m: r.min_clearance_m,
            path_length_m: r.path_length_m,
            mission_time_s: r.mission_time_s,
            latency_ms: (p50, p99),
            replan_ms: r.replan_latency_ms.clone(),
            compliant,
            failures,
            escape_over_r: self.escape,
        })
    }

    /// The checker's verdict on a flown track: every target's, and rules 9 and 10 in `fairways`.
    fn judge(
        &self,
        track: &[(f64, nalgebra::Vector4<f64>)],
        motions: &[colregs::checker::Motion],
        fairways: &[planning::fairway::Fairway],
    ) -> (bool, Vec<colregs::checker::RuleFailure>) {
        let report = colregs::checker::check_motions(track, motions, &self.settings.dynamic, &self.checker);
        let lanes = colregs::fairway::judge_fairways(track, fairways);
        let mut failures: Vec<_> = report.verdicts.iter().flat_map(|v| v.failures.clone()).collect();
        failures.extend(lanes.iter().filter(|f| !f.compliant).map(colregs::checker::RuleFailure::from));
        (report.compliant && lanes.iter().all(|f| f.compliant), failures)
    }

    /// The DWA baseline's run, measured the same way (DWA, Fox et al., plans among the targets
    /// only; its track is measured against the land too).
    fn dwa_row(&self, fairways: &[planning::fairway::Fairway]) -> ClosedLoopRow {
        let (problem, settings) = (self.problem, self.settings);
        let params = crate::baselines::dwa::DwaParams {
            v_max: self.cruise.max(0.5),
            max_time_s: self.max_time,
            ..Default::default()
        };
        let (a, b) = (Vector2::new(problem.start[0], problem.start[1]), Vector2::new(problem.goal[0], problem.goal[1]));
        let d = crate::baselines::dwa::run(a, b, &problem.targets, &params);
        let constant: Vec<_> = problem.targets.iter().map(|t| colregs::checker::Motion::Constant(*t)).collect();
        let (compliant, failures) = self.judge(&dense(&d.track), &constant, fairways);
        let sep = problem
            .targets
            .iter()
            .map(|t| {
                let r = settings.dynamic.safe_radius(t);
                d.track.iter().map(|(ti, p)| (t.position_at(*ti) - p).norm() / r).fold(f64::INFINITY, f64::min)
            })
            .reduce(f64::min);
        let per_window = d.compute_ms / d.cycles.max(1) as f64;
        let gap = dwa_hull_gap(&problem.targets, &d.track);
        ClosedLoopRow {
            scenario: self.name.to_string(),
            planner: "dwa",
            reached_goal: d.reached_goal,
            collided: gap.is_some_and(|g| g <= 0.0),
            min_hull_gap_m: gap,
            min_separation_over_r: sep,
            min_clearance_m: d.track.iter().map(|(_, p)| problem.sdf.value(p)).fold(f64::INFINITY, f64::min),
            path_length_m: d.path_length_m,
            mission_time_s: d.track.last().map_or(0.0, |x| x.0),
            latency_ms: (per_window, per_window),
            replan_ms: vec![per_window],
            compliant,
            failures,
            escape_over_r: self.escape,
        }
    }
}

/// The least hull-to-hull distance of DWA's track to the targets (its hull: the perfect tracker's
/// dimensions, heading along its track).
fn dwa_hull_gap(targets: &[planning::dynamic::Target], track: &[(f64, Vector2<f64>)]) -> Option<f64> {
    let (len, wid) = MissionSettings::default().own_dimensions_m;
    let track = dense(track);
    targets
        .iter()
        .map(|t| {
            track
                .iter()
                .map(|(ti, x)| {
                    let heading = x[2].atan2(x[3]);
                    let own = crate::contact::rectangle(
                        Vector2::new(x[0], x[1]),
                        heading,
                        len / 2.0,
                        len / 2.0,
                        wid / 2.0,
                        wid / 2.0,
                    );
                    let tg = planning::dynamic::Target { position: t.position_at(*ti), ..*t };
                    crate::contact::distance(&own, &crate::contact::target_rectangle(&tg))
                })
                .fold(f64::INFINITY, f64::min)
        })
        .reduce(f64::min)
}
