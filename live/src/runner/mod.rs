//! `dgpmp2 run`: the planner as a long-running process on a boat. It listens for the own fix and
//! AIS on the mission file's inputs ([`crate::link::Inbox`]), tracks the targets
//! ([`crate::tracker::Tracker`]), replans at its rate with the mission's planner from the fix and
//! the tracks (a [`sim::mission::Navigator`]: the same replans `dgpmp2 sim` makes), turns the plan
//! into an autopilot order with the hull's guidance at every new fix, and at the order rate without
//! one (`HSC` + `$PDGPS` speed, and `XTE`/`APB`/`RMB` of the plan's current leg), sends the plan to a chart plotter as a route, and
//! writes one JSON status line per replan and per alarm.
//!
//! It listens for `listen_s` after the first fix before it plans (the first plan then knows the
//! traffic), and orders nothing before its first plan.
//!
//! Faults: no fix yet, nothing is ordered; a fix older than `faults.fix_stale_s` is alarmed and
//! the plan flown from the dead-reckoned fix; older than `faults.fix_lost_s`, the fix-loss order
//! (stop, or hold the last course and speed) until a fix returns. A replan that fails keeps the plan
//! being flown; an infeasible plan is alarmed. Lines that are not sentences, fail their checksum or
//! hold fields out of range are counted, never fatal; AIS that is implausible is alarmed and not
//! planned around ([`crate::tracker`]). The process runs on the monotonic clock: the system's clock
//! or the GNSS time jumping moves nothing.

use std::io::Write;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use colregs::encounter::{ClassifierParams, OwnShip, classify};
use nalgebra::{Vector2, Vector3};
use planning::dynamic::Target;
use serde_json::{Value, json};
use sim::mission::{MissionSettings, Navigator};
use sim::own_ship::{PathPoint, ShipState};

use crate::Error;
use crate::config::{FixLoss, LiveMission};
use crate::link::{Inbox, Outlet};
use crate::nmea::{FixStats, Order, OwnShipFix, OwnShipState};
use crate::ros::RosPlanner;
use crate::tracker::{Alarm, Tracker, TrackerStats};

mod record;
mod senses;
pub use record::{KEPT_SAMPLES, KEPT_TRACK_S, KEPT_VESSELS, sailed, summary_json};
use record::{Log, Summary};
use senses::Senses;

/// How the process runs (beyond its mission file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Mission seconds per wall-clock second: 1 on a boat; more against a simulated boat that
    /// runs faster than real time (`dgpmp2 boat --time-scale`).
    pub time_scale: f64,
    /// Stop after this many mission seconds (none: at the goal).
    pub max_time_s: Option<f64>,
    /// Give up when no fix has come in this many wall-clock seconds from the start.
    pub first_fix_timeout_s: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { time_scale: 1.0, max_time_s: None, first_fix_timeout_s: 60.0 }
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The goal was reached (within the mission's tolerance, by the fix).
    pub arrived: bool,
    /// That tolerance, metres.
    pub goal_tolerance_m: f64,
    /// Mission seconds from the first fix to the end.
    pub time_s: f64,
    /// Replans made.
    pub replans: usize,
    /// Wall-clock time of each replan, milliseconds (the last [`KEPT_SAMPLES`]).
    pub replan_latency_ms: Vec<f64>,
    /// Wall-clock time from a new fix's arrival to the order made from it, milliseconds (the last
    /// [`KEPT_SAMPLES`]).
    pub order_latency_ms: Vec<f64>,
    /// Replans that failed (the plan being flown kept).
    pub failed_replans: usize,
    /// Plans that came back infeasible.
    pub infeasible_plans: usize,
    /// Alarms raised.
    pub alarms: usize,
    /// Lines received, and dropped in a burst.
    pub lines: (usize, usize),
    /// Input connections made and lost (TCP inputs).
    pub links: (usize, usize),
    /// Order sentences sent, and not sent (the link down).
    pub orders: (usize, usize),
    /// What the own fix read.
    pub fix: FixStats,
    /// What the AIS tracker did.
    pub tracker: TrackerStats,
    /// gpsd lines that were not the JSON objects expected.
    pub gpsd_rejected: usize,
    /// The own ship as the fix had it, once a second (the last [`KEPT_TRACK_S`] seconds).
    pub track: Vec<sim::mission::LogRow>,
    /// The traffic as tracked, once a second, by MMSI (the same span, the [`KEPT_VESSELS`]
    /// nearest at each sample).
    pub traffic: Vec<sim::ais::recorded::RecordedVessel>,
}

/// Plan points for the route follower and the plotter this many plan seconds apart.
pub const LEG_S: f64 = 10.0;

/// The own ship's state for the planner and the guidance from a fix: the compass heading where
/// there is one (else the course), the body velocities from the velocity over ground.
pub fn ship_state(s: &OwnShipState) -> ShipState {
    let heading = s.heading_deg.unwrap_or(s.course_deg).to_radians();
    let (sn, cs) = heading.sin_cos();
    let v = s.velocity;
    let nu = Vector3::new(v.x * sn + v.y * cs, v.x * cs - v.y * sn, s.rate_of_turn_dps.unwrap_or(0.0).to_radians());
    ShipState { position: s.position, heading, nu }
}

/// The process's clock: mission seconds since it started.
#[derive(Debug, Clone, Copy)]
struct Clock {
    start: Instant,
    scale: f64,
}

impl Clock {
    fn at(&self, t: Instant) -> f64 {
        t.saturating_duration_since(self.start).as_secs_f64() * self.scale
    }

    fn now(&self) -> f64 {
        self.at(Instant::now())
    }

    fn instant(&self, t_s: f64) -> Instant {
        self.start + Duration::from_secs_f64((t_s / self.scale).max(0.0))
    }
}

/// Writes one status line; a closed status stream stops nothing.
fn emit(status: &mut dyn Write, v: Value) {
    let _ = writeln!(status, "{v}");
    let _ = status.flush();
}

fn alarm_json(t: f64, a: &Alarm) -> Value {
    match a {
        Alarm::Jump { mmsi, metres, seconds } => {
            json!({"t_s": t, "kind": "alarm", "alarm": "ais_jump", "mmsi": mmsi, "metres": metres, "seconds": seconds})
        }
        Alarm::TooFast { mmsi, speed_mps } => {
            json!({"t_s": t, "kind": "alarm", "alarm": "ais_too_fast", "mmsi": mmsi, "speed_mps": speed_mps})
        }
        Alarm::OwnMmsiElsewhere { metres } => {
            json!({"t_s": t, "kind": "alarm", "alarm": "own_mmsi_elsewhere", "metres": metres})
        }
        Alarm::Flood { new_in_minute } => {
            json!({"t_s": t, "kind": "alarm", "alarm": "ais_flood", "new_in_minute": new_in_minute})
        }
    }
}

/// The plan's points every [`LEG_S`] from its start (and its end), in the caller's time.
fn legs(path: &[PathPoint]) -> Vec<(f64, Vector2<f64>)> {
    let (Some(first), Some(last)) = (path.first(), path.last()) else { return vec![] };
    let mut out = vec![];
    let mut t = first.0;
    let mut k = 0;
    while t < last.0 {
        while k + 1 < path.len() && path[k + 1].0 <= t {
            k += 1;
        }
        let (a, b) = (&path[k], &path[(k + 1).min(path.len() - 1)]);
        let w = if b.0 > a.0 { ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0) } else { 0.0 };
        out.push((t, a.1 + (b.1 - a.1) * w));
        t += LEG_S;
    }
    out.push((last.0, last.1));
    out
}

/// Runs the mission (module docs) until the goal, `options.max_time_s` or an error, writing status
/// lines to `status`.
///
/// ```no_run
/// let mission = live::config::LiveMission::load("scenarios/live/ros_mission.toml".as_ref())?;
/// let summary = live::runner::run(&mission, &Default::default(), &mut std::io::stdout())?;
/// println!("arrived: {}, {} replans", summary.arrived, summary.replans);
/// # Ok::<(), live::Error>(())
/// ```
pub fn run(mission: &LiveMission, options: &RunOptions, status: &mut dyn Write) -> Result<RunSummary, Error> {
    planning::ranges::check("--time-scale", options.time_scale, (0.01, 1000.0), "×")?;
    let clock = Clock { start: Instant::now(), scale: options.time_scale };
    let inbox = Inbox::open(&mission.nmea_in, 4096)?;
    let ros = mission.ros.as_ref().map(|c| RosPlanner::start(c, mission.frame, inbox.sender())).transpose()?;
    let mut senses = Senses {
        fix: OwnShipFix::new(mission.frame),
        tracker: Tracker::new(mission.frame, mission.tracker.clone()).map_err(|e| Error::invalid("tracker", e))?,
        alarms: 0,
        gpsd_rejected: 0,
    };
    let first = senses.listen(&inbox, &clock, options.first_fix_timeout_s, mission)?;
    let (problem, settings) = from_fix(mission, &first);
    let scenario = &mission.scenario;
    let hull0 = mission.hull.hull(ship_state(&first));
    let replanner = sim::mission::replanner(&settings)?;
    let nav = Navigator::new(&problem, &scenario.settings, &settings, replanner, hull0.as_deref())?;
    let t0 = clock.now();
    emit(
        status,
        json!({"t_s": t0, "kind": "start", "hull": mission.hull_name, "colregs": mission.colregs,
               "own": [first.position.x, first.position.y], "goal": [problem.goal[0], problem.goal[1]],
               "goal_tolerance_m": nav.goal_tolerance_m()}),
    );
    let mut r = Runner {
        mission,
        clock,
        inbox,
        autopilot: Outlet::open(mission.autopilot)?,
        plotter: mission.plotter.map(Outlet::open).transpose()?,
        ros,
        senses,
        nav,
        status,
        counts: Summary::default(),
        log: Log::default(),
        health: FixHealth::Fresh,
        last_order: None,
        link_up: true,
        dropped_seen: 0,
        was_feasible: Some(true),
    };
    let arrived = r.fly(t0, options.max_time_s);
    let summary = r.summary(arrived, t0);
    emit(status, summary_json(&summary));
    Ok(summary)
}

/// The problem and the mission's settings of a run whose first fix is `first`: the plan starts
/// there, and its targets are what AIS says.
fn from_fix(mission: &LiveMission, first: &OwnShipState) -> (planning::planner::Problem, MissionSettings) {
    let scenario = &mission.scenario;
    let mut problem = scenario.problem.clone();
    problem.start = nalgebra::Vector4::new(first.position.x, first.position.y, first.velocity.x, first.velocity.y);
    problem.targets.clear();
    let sim_options = sim::scenario::MissionOptions {
        model: mission.hull,
        colregs: mission.colregs,
        replan_hz: mission.replan_hz,
        ..Default::default()
    };
    (problem, sim::scenario::mission_settings(scenario, &sim_options, None))
}

/// A run in progress.
struct Runner<'a, 'w> {
    mission: &'a LiveMission,
    clock: Clock,
    inbox: Inbox,
    autopilot: Outlet,
    plotter: Option<Outlet>,
    ros: Option<RosPlanner>,
    senses: Senses,
    nav: Navigator<'a>,
    status: &'w mut dyn Write,
    counts: Summary,
    log: Log,
    health: FixHealth,
    /// The last order made from a fix: `(course rad, speed m/s)`.
    last_order: Option<(f64, f64)>,
    link_up: bool,
    dropped_seen: usize,
    was_feasible: Option<bool>,
}

impl Runner<'_, '_> {
    /// What the run did, once it ended (`arrived`) after starting at `t0`.
    fn summary(mut self, arrived: bool, t0: f64) -> RunSummary {
        let counts = self.inbox.counts();
        let load = |a: &std::sync::atomic::AtomicUsize| a.load(Ordering::Relaxed);
        let traffic = std::mem::take(&mut self.log.traffic).into_iter().map(|(mmsi, (dimensions, samples))| {
            sim::ais::recorded::RecordedVessel { mmsi, name: None, dimensions, samples: samples.into() }
        });
        RunSummary {
            arrived,
            goal_tolerance_m: self.nav.goal_tolerance_m(),
            time_s: self.clock.now() - t0,
            replans: self.counts.replans,
            replan_latency_ms: std::mem::take(&mut self.counts.latency).into(),
            order_latency_ms: std::mem::take(&mut self.counts.order_latency).into(),
            failed_replans: self.counts.failed,
            infeasible_plans: self.counts.infeasible,
            alarms: self.senses.alarms,
            lines: (load(&counts.lines), load(&counts.dropped)),
            links: (load(&counts.connects), load(&counts.disconnects)),
            orders: (self.autopilot.sent, self.autopilot.failed),
            fix: self.senses.fix.stats(),
            tracker: self.senses.tracker.stats(),
            gpsd_rejected: self.senses.gpsd_rejected,
            track: std::mem::take(&mut self.log.track).into(),
            traffic: traffic.collect(),
        }
    }

    /// Reads, replans and orders until the goal (`true`) or `max_time_s` after `t0`.
    fn fly(&mut self, t0: f64, max_time_s: Option<f64>) -> bool {
        let m = self.mission;
        let (replan_every, order_every) = (1.0 / m.replan_hz, 1.0 / m.order_hz);
        let (mut next_replan, mut next_order) = (t0, t0);
        loop {
            let fresh = self.read_until(next_order.min(next_replan));
            let now = self.clock.now();
            let Some(f) = self.senses.fix.state(now) else { continue };
            self.check_fix(now, &f);
            let own = ship_state(&f);
            if self.nav.at_goal(own.position) {
                let stop = Order::HeadingSpeed { heading_deg: own.heading.to_degrees(), speed_mps: 0.0 };
                self.autopilot.send(&stop.sentences(&m.talker));
                return true;
            }
            if max_time_s.is_some_and(|max| now - t0 >= max) {
                return false;
            }
            if now >= next_replan {
                next_replan = next_after(next_replan, now, replan_every);
                if self.health != FixHealth::Lost {
                    self.replan(now, &f, &own);
                }
            }
            // an order for every new fix, and at the order rate without one (the fix-loss order)
            if fresh.is_some() || now >= next_order {
                next_order = now + order_every;
                self.order(now, &own);
                if let Some(heard) = fresh {
                    self.counts.order_latency.push(heard.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
    }

    /// Reads the inputs until mission time `until`, or until a new own position has come in (then
    /// with what else is already queued: the rest of its cycle); `Some(arrival)` of that position.
    fn read_until(&mut self, until: f64) -> Option<Instant> {
        while let Some(r) = self.inbox.recv_until(self.clock.instant(until)) {
            let before = self.senses.fix.fixed_at();
            self.senses.read(&r.line, self.clock.at(r.at), self.status);
            if self.senses.fix.fixed_at() != before {
                while let Some(q) = self.inbox.try_recv() {
                    self.senses.read(&q.line, self.clock.at(q.at), self.status);
                }
                return Some(r.at);
            }
        }
        None
    }

    /// Alarms a change of the fix's health.
    fn check_fix(&mut self, now: f64, f: &OwnShipState) {
        let health = FixHealth::of(f.age_s, &self.mission.faults);
        if health != self.health {
            self.senses.alarms += usize::from(health != FixHealth::Fresh);
            emit(self.status, json!({"t_s": now, "kind": "alarm", "alarm": health.name(), "fix_age_s": f.age_s}));
            self.health = health;
        }
    }

    /// Replans from the fix and the tracks, and writes its status line.
    fn replan(&mut self, now: f64, f: &OwnShipState, own: &ShipState) {
        let tracker = &mut self.senses.tracker;
        tracker.expire(now);
        let picture: Vec<(usize, Target)> =
            tracker.targets(now, own.position).into_iter().map(|(m, t)| (m as usize, t)).collect();
        self.log.record(now, own, &picture);
        let done = self.nav.replan(now, own, &picture);
        self.counts.latency.push(done.latency_ms);
        self.counts.replans += 1;
        let plan = self.nav.plan().map(|(_, p)| p);
        let feasible = plan.map(|p| p.feasible());
        let why: Vec<String> = plan.map(|p| sim::scenario::json::lines(&p.infeasibilities)).unwrap_or_default();
        if done.error.is_some() {
            self.counts.failed += 1;
            self.senses.alarms += 1;
        }
        self.counts.infeasible += usize::from(feasible == Some(false));
        let dropped = self.inbox.counts().dropped.load(Ordering::Relaxed);
        let model = &self.nav.planner_settings().dynamic;
        let me = OwnShip { position: own.position, velocity: own.velocity() };
        let heard: std::collections::HashMap<u32, f64> =
            self.senses.tracker.tracks().map(|t| (t.mmsi, t.heard_s)).collect();
        let encounters: Vec<Value> = picture
            .iter()
            .filter(|(m, _)| done.planned.contains(m))
            .map(|(m, tg)| {
                let e = classify(&me, tg, model.safe_radius(tg), &ClassifierParams::default());
                let age = heard.get(&(*m as u32)).map(|h| now - h);
                json!({"mmsi": m, "encounter": e.name(), "range_m": (tg.position - own.position).norm(), "age_s": age})
            })
            .collect();
        let line = json!({"t_s": now, "kind": "replan", "fix_age_s": f.age_s, "own": [own.position.x, own.position.y],
                   "tracked": self.senses.tracker.tracks().count(), "planned": encounters,
                   "feasible": feasible, "infeasible": why, "error": done.error, "latency_ms": done.latency_ms,
                   "horizon_s": done.horizon_s, "lines_dropped": dropped});
        if let Some(ros) = &self.ros {
            ros.publish_status(&line.to_string());
            if let Some(path) = self.nav.path() {
                let (clock, now_wall) = (self.clock, std::time::SystemTime::now());
                let wall = |t: f64| {
                    let d = Duration::from_secs_f64(((t - now) / clock.scale).abs());
                    if t >= now { now_wall + d } else { now_wall.checked_sub(d).unwrap_or(now_wall) }
                };
                ros.publish_plan(&path, wall);
            }
        }
        emit(self.status, line);
        // alarms when the plan turns infeasible (not at every replan it stays so) and after a burst
        if feasible.is_some() && feasible != self.was_feasible {
            self.senses.alarms += usize::from(feasible == Some(false));
            let name = if feasible == Some(false) { "plan_infeasible" } else { "plan_feasible" };
            emit(self.status, json!({"t_s": now, "kind": "alarm", "alarm": name, "infeasible": why}));
            self.was_feasible = feasible;
        }
        if dropped > self.dropped_seen {
            self.senses.alarms += 1;
            let n = dropped - self.dropped_seen;
            emit(self.status, json!({"t_s": now, "kind": "alarm", "alarm": "input_burst", "dropped": n}));
            self.dropped_seen = dropped;
        }
        let m = self.mission;
        if let (Some(p), Some(path)) = (self.plotter.as_mut(), self.nav.path()) {
            let points = legs(&path).into_iter().map(|(_, q)| q).collect();
            p.send(&Order::Route { id: "DGPMP2".into(), points, frame: m.frame }.sentences(&m.talker));
        }
    }

    /// The autopilot's order now: the hull's guidance on the plan from the fix (with the plan's
    /// current leg), or the fix-loss order.
    fn order(&mut self, now: f64, own: &ShipState) {
        let m = self.mission;
        let mut lines = vec![];
        let order = match (self.health, self.nav.path()) {
            (FixHealth::Lost, _) => match m.faults.on_fix_loss {
                FixLoss::Stop => Some((self.last_order.map_or(own.heading, |o| o.0), 0.0)),
                FixLoss::HoldCourse => self.last_order,
            },
            (_, Some(path)) => {
                let points = legs(&path);
                if let Some(l) = points.windows(2).position(|w| w[1].0 > now) {
                    let (from, to) = (points[l].1, points[l + 1].1);
                    let leg = Order::Leg {
                        own: own.position,
                        from,
                        to,
                        to_id: format!("P{:03}", l + 1),
                        arrival_m: self.nav.goal_tolerance_m(),
                        frame: m.frame,
                    };
                    lines = leg.sentences(&m.talker);
                }
                let order = m.hull.hull(*own).map(|h| h.order(&path, now));
                if order.is_some() {
                    self.last_order = order;
                }
                order
            }
            (_, None) => None,
        };
        if let Some((course, speed)) = order {
            let hs = Order::HeadingSpeed { heading_deg: course.to_degrees(), speed_mps: speed };
            lines.splice(0..0, hs.sentences(&m.talker));
        }
        let ok = self.autopilot.send(&lines);
        if ok != self.link_up {
            self.link_up = ok;
            self.senses.alarms += usize::from(!ok);
            let name = if ok { "autopilot_link_up" } else { "autopilot_link_down" };
            emit(self.status, json!({"t_s": now, "kind": "alarm", "alarm": name}));
        }
    }
}

/// The next tick of a period after `now` (ticks missed while busy are skipped, not caught up).
fn next_after(tick: f64, now: f64, every: f64) -> f64 {
    tick + every * ((now - tick) / every).floor().max(0.0) + every
}

/// How old the fix is, against the fault settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FixHealth {
    Fresh,
    Stale,
    Lost,
}

impl FixHealth {
    fn of(age_s: f64, faults: &crate::config::Faults) -> FixHealth {
        if age_s > faults.fix_lost_s {
            FixHealth::Lost
        } else if age_s > faults.fix_stale_s {
            FixHealth::Stale
        } else {
            FixHealth::Fresh
        }
    }

    fn name(&self) -> &'static str {
        match self {
            FixHealth::Fresh => "fix_back",
            FixHealth::Stale => "fix_stale",
            FixHealth::Lost => "fix_lost",
        }
    }
}
