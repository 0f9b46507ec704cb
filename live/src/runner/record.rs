//! What a run keeps of itself: its counts, its latencies (the last [`KEPT_SAMPLES`]), its track
//! and the traffic once a second, and what is made of them at the end (the verdicts, the summary
//! line).

use colregs::checker::TrackSample;
use planning::dynamic::Target;
use serde_json::{Value, json};
use sim::own_ship::ShipState;

use super::RunSummary;
use crate::config::LiveMission;

/// How much of the run's track and traffic is kept for the storyboard and the verdicts at its
/// end, seconds of mission time (six hours, at one sample a second, of the own ship and the
/// [`KEPT_VESSELS`] nearest vessels: 40 MB at most).
pub const KEPT_TRACK_S: f64 = 21_600.0;

/// The nearest vessels whose tracks are kept, at each sample.
pub const KEPT_VESSELS: usize = 50;

#[derive(Default)]
pub(super) struct Summary {
    pub(super) replans: usize,
    pub(super) latency: Recent,
    pub(super) order_latency: Recent,
    pub(super) failed: usize,
    pub(super) infeasible: usize,
}

/// The track and the traffic, once a second, for the end of the run.
#[derive(Default)]
pub(super) struct Log {
    pub(super) last_s: f64,
    pub(super) track: std::collections::VecDeque<sim::mission::LogRow>,
    pub(super) traffic: std::collections::BTreeMap<u32, (Option<[u16; 4]>, std::collections::VecDeque<TrackSample>)>,
}

impl Log {
    pub(super) fn record(&mut self, t: f64, own: &ShipState, picture: &[(usize, Target)]) {
        if !self.track.is_empty() && t - self.last_s < 1.0 {
            return;
        }
        self.last_s = t;
        let v = own.velocity();
        self.track.push_back(sim::mission::LogRow {
            t,
            own: own.position,
            velocity: v,
            heading_deg: own.heading.to_degrees().rem_euclid(360.0),
            speed_mps: v.norm(),
            targets: vec![],
            seen: picture.len(),
        });
        for (id, tg) in picture.iter().take(KEPT_VESSELS) {
            let dims = match tg.size {
                planning::dynamic::TargetSize::Ais { a, b, c, d } => Some([a, b, c, d].map(|x| x.round() as u16)),
                _ => None,
            };
            let velocity = planning::dynamic::course_to_unit(tg.course_deg) * tg.speed_mps;
            let entry = self.traffic.entry(*id as u32).or_default();
            entry.0 = dims.or(entry.0);
            entry.1.push_back(TrackSample { t_s: t, position: tg.position, velocity });
        }
        // the span kept: older samples go, and vessels left with none
        let oldest = t - KEPT_TRACK_S;
        while self.track.front().is_some_and(|r| r.t < oldest) {
            self.track.pop_front();
        }
        for (_, samples) in self.traffic.values_mut() {
            while samples.front().is_some_and(|s| s.t_s < oldest) {
                samples.pop_front();
            }
        }
        self.traffic.retain(|_, v| !v.1.is_empty());
    }
}

/// The last [`KEPT_SAMPLES`] of a measurement (a run of days would otherwise grow without bound).
#[derive(Default)]
pub(super) struct Recent(std::collections::VecDeque<f64>);

/// How many replan and order latencies a run keeps: the last 65 536 (nearly two hours at 10 Hz).
pub const KEPT_SAMPLES: usize = 65_536;

impl Recent {
    pub(super) fn push(&mut self, v: f64) {
        if self.0.len() == KEPT_SAMPLES {
            self.0.pop_front();
        }
        self.0.push_back(v);
    }
}

impl From<Recent> for Vec<f64> {
    fn from(r: Recent) -> Vec<f64> {
        r.0.into()
    }
}

/// What a run sailed, measured as `sim` measures a mission from its log (separations and hull
/// gaps to the traffic as tracked, at the log's times) and judged as a replay is (every vessel
/// against its tracked motion; those that came into risk listed): for `dgpmp2 run --plot` and
/// its verdicts.
pub fn sailed(mission: &LiveMission, s: &RunSummary) -> (sim::mission::MissionResult, Option<sim::scenario::Judged>) {
    let scenario = &mission.scenario;
    let model = &scenario.settings.dynamic;
    let motions: Vec<_> = s.traffic.iter().map(|v| v.motion(sim::ais::UNKNOWN_SIZE)).collect();
    let (l, w) = s
        .track
        .first()
        .and_then(|r| mission.hull.hull(ShipState::new(r.own, r.velocity)))
        .map_or((4.0, 2.0), |h| h.dimensions());
    let (mut min_sep, mut min_ratio, mut min_hull) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut path = 0.0;
    for (k, row) in s.track.iter().enumerate() {
        if k > 0 {
            path += (row.own - s.track[k - 1].own).norm();
        }
        let own = sim::contact::rectangle(row.own, row.heading_deg.to_radians(), l / 2.0, l / 2.0, w / 2.0, w / 2.0);
        for (v, m) in s.traffic.iter().zip(&motions) {
            let (first, last) = (v.samples.first().map_or(0.0, |x| x.t_s), v.samples.last().map_or(0.0, |x| x.t_s));
            if row.t < first || row.t > last {
                continue;
            }
            let tg = m.at(row.t);
            let d = (tg.position - row.own).norm();
            min_sep = min_sep.min(d);
            min_ratio = min_ratio.min(d / model.safe_radius(&tg));
            min_hull = min_hull.min(sim::contact::distance(&own, &sim::contact::target_rectangle(&tg)));
        }
    }
    let r = sim::mission::MissionResult {
        reached_goal: s.arrived,
        goal_tolerance_m: s.goal_tolerance_m,
        collided: min_hull <= 0.0,
        min_hull_separation_m: min_hull,
        min_separation_m: min_sep,
        min_separation_over_r: min_ratio,
        path_length_m: path,
        mission_time_s: s.time_s,
        replan_latency_ms: s.replan_latency_ms.clone(),
        max_plan_horizon_s: 0.0,
        failed_replans: s.failed_replans,
        first_seen_s: vec![],
        first_replan_after_seen_s: vec![],
        min_clearance_m: s.track.iter().map(|r| scenario.problem.sdf.value(&r.own)).fold(f64::INFINITY, f64::min),
        log: s.track.clone(),
        ais: None,
    };
    let judged = sim::scenario::judge_run(scenario, &r, Some(&s.traffic));
    (r, judged)
}

/// The run's last status line.
pub fn summary_json(s: &RunSummary) -> Value {
    let sorted = |v: &[f64]| {
        let mut l = v.to_vec();
        l.sort_by(f64::total_cmp);
        l
    };
    let (l, o) = (sorted(&s.replan_latency_ms), sorted(&s.order_latency_ms));
    let q = |l: &[f64], p: f64| l.get(((l.len() as f64 - 1.0) * p).round() as usize).copied();
    let f = &s.fix;
    json!({"kind": "end", "arrived": s.arrived, "time_s": s.time_s, "replans": s.replans,
           "failed_replans": s.failed_replans, "infeasible_plans": s.infeasible_plans,
           "latency_ms": {"p50": q(&l, 0.5), "p99": q(&l, 0.99), "max": l.last()},
           "order_latency_ms": {"p50": q(&o, 0.5), "p99": q(&o, 0.99), "max": o.last(), "orders": o.len()},
           "alarms": s.alarms, "lines": s.lines.0, "lines_dropped": s.lines.1,
           "input_connects": s.links.0, "input_disconnects": s.links.1, "gpsd_rejected": s.gpsd_rejected,
           "orders_sent": s.orders.0, "orders_unsent": s.orders.1,
           "fix": {"accepted": f.accepted, "malformed": f.malformed, "bad_checksum": f.bad_checksum,
                   "ignored": f.ignored, "no_fix": f.no_fix, "invalid": f.invalid, "jumps": f.jumps},
           "ais": {"positions": s.tracker.positions, "own": s.tracker.own, "jumps": s.tracker.jumps,
                   "refused": s.tracker.refused, "expired": s.tracker.expired}})
}
