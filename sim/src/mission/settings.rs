//! A mission's settings: how the own ship moves, which planner replans, the rates, the horizon and
//! the picture, each checked by [`MissionSettings::validate`].

use crate::ais::LocalFrame;
use crate::own_ship::{Autopilot, ShipState, ThreeDof, ThreeDofParams};

/// How the own ship moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OwnModel {
    /// Exactly along the latest plan (the paper's "perfect autopilot").
    Perfect,
    /// The WAM-V's 3-DOF model with its autopilot.
    ThreeDof(ThreeDofParams, Autopilot),
    /// The Telemetron's 3-DOF model with its course and speed autopilot.
    Telemetron(crate::own_ship::TelemetronParams),
    /// The kinematic first-order course/speed model.
    Kinematic,
}

impl OwnModel {
    /// The model at `state` (`None` for the perfect tracker).
    pub fn hull(&self, state: ShipState) -> Option<Box<dyn crate::own_ship::Hull>> {
        match *self {
            OwnModel::Perfect => None,
            OwnModel::ThreeDof(p, ap) => {
                Some(Box::new(crate::own_ship::WamV { model: ThreeDof::new(p, state), autopilot: ap }))
            }
            OwnModel::Telemetron(p) => Some(Box::new(crate::own_ship::Telemetron::new(p, state))),
            OwnModel::Kinematic => Some(Box::new(crate::own_ship::Kinematic::new(state))),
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

/// Mission settings. Defaults:
///
/// | field | default |
/// |---|---|
/// | `replan_hz`, `dt_s`, `max_time_s` | 10 Hz (the paper's ROS mission), 0.05 s steps, 300 s |
/// | `goal_tolerance_m` | two hull lengths, at least 3 m |
/// | `cruise_mps`, `min_horizon_s` | 2 m/s, 1 s |
/// | `horizon_s`, `max_interval_s` | the whole remaining route, in intervals of at most [`MAX_INTERVAL_S`] (5 s) |
/// | `waypoints` | none (the straight line, or the shortest route round the land) |
/// | `own_dimensions_m` | 4.88 × 2.44 m (the WAM-V 16) |
/// | `plan_with_hull_limits`, `free_arrival`, `plan_for_hull_size` | on (for a hull model; the perfect tracker plans a point, as the paper) |
/// | `tracking_margin_m`, `replan_from_plan_m` | 1 m, 3 m |
/// | `model`, `planner` | the perfect tracker, D-GPMP2 |
/// | `ais_interval_s`, `appears_s`, `ais_replay` | none (targets known exactly from the start) |
/// | `log_every` | every second step |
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
    /// Longest planning horizon, seconds (`None`: the whole remaining route, up to
    /// [`max_interval_s`](Self::max_interval_s) per interval). Beyond it each plan ends at an
    /// intermediate goal on the route (the line to the goal in open water), where the cruise takes
    /// the ship in that time, passed at the cruise speed: a long route then replans in bounded
    /// time at the same resolution.
    pub horizon_s: Option<f64>,
    /// Without a [`horizon_s`](Self::horizon_s), a hull model's horizon is at most the planner's
    /// intervals times this, seconds (default [`MAX_INTERVAL_S`], 5 s; `None`: the whole remaining
    /// route however long): a 15 km route in 40 intervals would otherwise plan its encounters in
    /// 46 s (375 m) steps. The perfect tracker plans the whole route (the paper's): bounded so, it
    /// was compliant in 9 of the 12 long Imazu routes against 11 (`imazu-01` turned 140° to port
    /// round a head-on target), which is yet to be understood.
    pub max_interval_s: Option<f64>,
    /// The route's waypoints between the start and the goal, metres: the horizon is the way left
    /// along the route and a bounded horizon ends on it. Empty: where the straight line to the
    /// goal comes closer to land than the planner's safety distance, the shortest route through
    /// the water ([`planning::planner::Planner::land_route`]), else the straight line.
    pub waypoints: Vec<nalgebra::Vector2<f64>>,
    /// The chart's narrow channels, traffic lanes and separation zones: D-GPMP2-COLREGs keeps
    /// rules 9 and 10 in them (`colregs::fairway`; scenario `[[fairways]]`).
    pub fairways: Vec<planning::fairway::Fairway>,
    /// The own ship's length and width for the collision test, metres (the WAM-V 16's,
    /// 4.88 × 2.44 m); a hull model uses its own instead.
    pub own_dimensions_m: (f64, f64),
    /// Plan with the own-ship model's limits ([`crate::own_ship::Hull::limits`]) when the planner
    /// settings have none, and cruise no faster than [`CRUISE_FRACTION`](crate::own_ship::CRUISE_FRACTION)
    /// of its top speed (default true).
    pub plan_with_hull_limits: bool,
    /// With the hull's limits in the plan, leave each plan's arrival time free
    /// ([`PlannerSettings::free_arrival`](planning::planner::PlannerSettings::free_arrival): it
    /// ends on the goal's line at or before the goal), so that a detour is flown within the hull's
    /// speed (default true). Held to arrive when the remaining distance at the cruise speed
    /// takes it, every detour asks for more than the cruise (measured: docs/DESIGN.md, "Measured
    /// choices").
    pub free_arrival: bool,
    /// With a hull model, plan each target whose safe radius is smaller than its half-diagonal plus
    /// the own hull's grown until it covers both ([`planning::dynamic::DynamicModel::grown`]), so
    /// a plan that keeps R cannot touch: a 4.88 m WAM-V otherwise touches a 1.4 m kayak (R = 1.8 m)
    /// at a centre distance above R (default true; the perfect tracker plans its point, as the
    /// paper).
    pub plan_for_hull_size: bool,
    /// With a hull model, plan every target's safe radius this much larger, metres (default 1):
    /// the hull flies its plan within a metre or two, not on it, and a plan that passes at R
    /// exactly is flown inside it (the perfect tracker plans R itself, as the paper; measured:
    /// docs/DESIGN.md, "Measured choices").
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
            max_interval_s: Some(MAX_INTERVAL_S),
            waypoints: vec![],
            fairways: vec![],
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

/// The default longest interval of a plan without a given horizon, seconds
/// ([`MissionSettings::max_interval_s`]): 200 s ahead in 40 intervals, short enough to resolve an
/// encounter, and not so far beyond the classifier's 300 s that the plan edges round a target
/// before its risk arises (measured: docs/DESIGN.md, "Measured choices").
pub const MAX_INTERVAL_S: f64 = 5.0;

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
        use planning::ranges::check;
        check("mission.dt_s", self.dt_s, (1e-3, 10.0), "s")?;
        check("mission.replan_hz (--replan-hz)", self.replan_hz, (1e-3, 1.0 / self.dt_s), "Hz")?;
        check("mission.max_time_s (--max-time)", self.max_time_s, (self.dt_s, self.dt_s * MAX_STEPS), "s")?;
        if let Some(tol) = self.goal_tolerance_m {
            check("mission.goal_tolerance_m (--goal-tolerance)", tol, (1e-3, 1e4), "m")?;
        }
        check("mission.cruise_mps", self.cruise_mps, (1e-3, planning::ranges::SPEED_MPS.1), "m/s")?;
        check("mission.min_horizon_s", self.min_horizon_s, planning::ranges::TOTAL_TIME_S, "s")?;
        if let Some(h) = self.horizon_s {
            check("mission.horizon_s (--horizon-s)", h, (self.min_horizon_s, planning::ranges::TOTAL_TIME_S.1), "s")?;
        }
        for (k, w) in self.waypoints.iter().enumerate() {
            let (lo, hi) = planning::ranges::COORDINATE_M;
            check(&format!("mission.waypoints[{k}].x"), w.x, (lo, hi), "m")?;
            check(&format!("mission.waypoints[{k}].y"), w.y, (lo, hi), "m")?;
        }
        if let Some(dt) = self.max_interval_s {
            check("mission.max_interval_s", dt, (1e-2, planning::ranges::TOTAL_TIME_S.1), "s")?;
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
