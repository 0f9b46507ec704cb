//! Self-play: several vessels that all run a planner (each its own [`Mission`], hull model and
//! replanner) and see one another only as targets (their picture, perfect or simulated AIS as the
//! mission settings say), as the paper's two USVs of the ROS mission may both act. They step in
//! lockstep: every vessel observes, replans and measures at `t`, then every vessel advances to
//! `t + dt`, then each one's new state is what the others see. A vessel that has arrived stops
//! where it is (and is still seen). Each is judged by the checker against the others' tracks as
//! they sailed.
//!
//! ```
//! use nalgebra::Vector2;
//! use sim::mission::{MissionSettings, PlannerKind};
//! use sim::selfplay::{circle, fly};
//! // two vessels head-on on a 300 m circle at 2 m/s, both running D-GPMP2-COLREGs
//! let vessels = circle(2, 300.0, 2.0, (6.0, 3.0));
//! let settings = MissionSettings { planner: PlannerKind::Colregs(Default::default()), replan_hz: 2.0,
//!                                  max_time_s: 600.0, ..Default::default() };
//! let out = fly(&vessels, &settings)?;
//! assert!(out.iter().all(|v| v.mission.reached_goal && !v.mission.collided));
//! assert!(out.iter().all(|v| v.mission.min_separation_over_r >= 1.0));
//! # Ok::<(), sim::Error>(())
//! ```

use std::sync::{Arc, Mutex};

use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use planning::map::OccupancyGrid;
use planning::planner::{PlannerSettings, Problem};
use planning::sdf::SignedDistanceField;

use crate::mission::{LogRow, Mission, MissionResult, MissionSettings};
use crate::target::TargetModel;

/// One vessel of a self-play scene: where it starts and where it goes (states `[x, y, vx, vy]`)
/// and its length and width (what the others plan around).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vessel {
    /// Start state.
    pub start: Vector4<f64>,
    /// Goal state.
    pub goal: Vector4<f64>,
    /// Length and width, metres.
    pub size_m: (f64, f64),
}

/// What one vessel did: its mission and the checker's verdict on it against the others' tracks.
#[derive(Debug, Clone)]
pub struct VesselResult {
    /// Its mission, measured against the others (its targets).
    pub mission: MissionResult,
    /// The checker's verdict, one per other vessel.
    pub report: colregs::checker::Report,
}

/// `n` vessels evenly on a circle of `radius_m` about the origin, each bound for the point
/// opposite at `speed_mps` (two are head-on; more converge on the centre), all `size_m`.
///
/// ```
/// let v = sim::selfplay::circle(4, 500.0, 3.0, (10.0, 4.0));
/// assert_eq!(v.len(), 4);
/// assert!((v[0].start.xy() + v[0].goal.xy()).norm() < 1e-9, "bound for the opposite point");
/// ```
pub fn circle(n: usize, radius_m: f64, speed_mps: f64, size_m: (f64, f64)) -> Vec<Vessel> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let p = Vector2::new(a.sin(), -a.cos()) * radius_m;
            let v = -p / radius_m * speed_mps;
            Vessel { start: Vector4::new(p.x, p.y, v.x, v.y), goal: Vector4::new(-p.x, -p.y, v.x, v.y), size_m }
        })
        .collect()
}

/// Another vessel as one mission's target: the state the scene last published for it (it does
/// not move by itself).
struct Seen(Arc<Mutex<Target>>);

impl TargetModel for Seen {
    fn step(&mut self, _t: f64, _dt: f64, _own: &crate::own_ship::ShipState) {}
    fn now(&self) -> Target {
        // a poisoned lock only means another vessel's step panicked: its last state stands
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Flies `vessels` together in open water (module docs), each with `settings` (its hull model,
/// planner, replan rate, AIS) and the planner's defaults timed at the vessel's own speed; each
/// result in the order of `vessels`.
pub fn fly(vessels: &[Vessel], settings: &MissionSettings) -> Result<Vec<VesselResult>, crate::Error> {
    if vessels.len() < 2 {
        return Err(crate::Error::invalid(
            "selfplay.vessels",
            format!("needs at least 2 vessels, got {}", vessels.len()),
        ));
    }
    let sdf = Arc::new(open_water(vessels)?);
    let states: Vec<Arc<Mutex<Target>>> = vessels.iter().map(|v| Arc::new(Mutex::new(as_target(v, v.start)))).collect();
    let problems: Vec<Problem> = vessels
        .iter()
        .map(|v| Problem { sdf: sdf.clone(), body: Default::default(), start: v.start, goal: v.goal, targets: vec![] })
        .collect();
    let mut seen: Vec<Vec<Box<dyn TargetModel>>> = (0..vessels.len())
        .map(|i| {
            (0..vessels.len())
                .filter(|&j| j != i)
                .map(|j| Box::new(Seen(states[j].clone())) as Box<dyn TargetModel>)
                .collect()
        })
        .collect();
    let planner_settings: Vec<PlannerSettings> = vessels
        .iter()
        .map(|v| {
            let speed = v.start.fixed_rows::<2>(2).norm().max(0.5);
            PlannerSettings { total_time_s: (v.goal - v.start).xy().norm() / speed, ..Default::default() }
        })
        .collect();
    // each vessel cruises its route in the time its planner is given
    let owned: Vec<MissionSettings> = problems
        .iter()
        .zip(&planner_settings)
        .map(|(p, ps)| MissionSettings {
            cruise_mps: (p.goal - p.start).xy().norm() / ps.total_time_s,
            ..settings.clone()
        })
        .collect();
    let mut flying: Vec<Option<Mission<'_>>> = Vec::with_capacity(vessels.len());
    for (((p, targets), ps), own) in problems.iter().zip(seen.iter_mut()).zip(&planner_settings).zip(&owned) {
        flying.push(Some(Mission::new(p, ps, targets, own, own.planner.replanner()?)?));
    }
    let done = lockstep(flying, &states, vessels);
    Ok(done
        .into_iter()
        .enumerate()
        .filter_map(|(i, r)| r.map(|r| (i, r)))
        .map(|(i, mission)| {
            let others: Vec<&Vessel> = vessels.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, v)| v).collect();
            let report = judge(&mission.log, &others, &planner_settings[i]);
            VesselResult { mission, report }
        })
        .collect())
}

/// Steps the missions together to their ends (module docs): each observes, replans and measures
/// at `t`, then all advance, then each one's new state is published to `states` for the others;
/// each result where its mission ended.
fn lockstep(
    mut flying: Vec<Option<Mission<'_>>>,
    states: &[Arc<Mutex<Target>>],
    vessels: &[Vessel],
) -> Vec<Option<MissionResult>> {
    let mut done: Vec<Option<MissionResult>> = vec![None; vessels.len()];
    while flying.iter().any(Option::is_some) {
        for (k, slot) in flying.iter_mut().enumerate() {
            let Some(m) = slot.as_mut() else { continue };
            let seen = m.observe();
            m.replan(&seen);
            m.measure(&seen);
            if m.arrived() || m.out_of_time() {
                // it stops where it is, still seen by the others
                let own = m.own();
                *states[k].lock().unwrap_or_else(|e| e.into_inner()) = Target {
                    speed_mps: 0.0,
                    ..as_target(&vessels[k], Vector4::new(own.position.x, own.position.y, 0.0, 0.0))
                };
                done[k] = slot.take().map(Mission::finish);
            }
        }
        for m in flying.iter_mut().flatten() {
            m.advance();
        }
        for (k, m) in flying.iter().enumerate() {
            if let Some(m) = m {
                let own = m.own();
                let v = own.velocity();
                *states[k].lock().unwrap_or_else(|e| e.into_inner()) =
                    as_target(&vessels[k], Vector4::new(own.position.x, own.position.y, v.x, v.y));
            }
        }
    }
    done
}

/// A vessel at state `x` as the others see it.
fn as_target(v: &Vessel, x: Vector4<f64>) -> Target {
    let vel = Vector2::new(x[2], x[3]);
    let course_deg = if vel.norm() > 0.0 { vel.x.atan2(vel.y).to_degrees().rem_euclid(360.0) } else { 0.0 };
    Target {
        position: x.xy(),
        speed_mps: vel.norm(),
        course_deg,
        size: TargetSize::LengthWidth { length: v.size_m.0, width: v.size_m.1 },
    }
}

/// The open water the scene is flown in: the box of every start and goal, a third larger each way.
fn open_water(vessels: &[Vessel]) -> Result<SignedDistanceField, crate::Error> {
    let (mut lo, mut hi) = (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY));
    for v in vessels {
        for p in [v.start.xy(), v.goal.xy()] {
            (lo, hi) = (lo.inf(&p), hi.sup(&p));
        }
    }
    let pad = ((hi - lo).max() / 3.0).max(50.0);
    let (lo, hi) = (lo.add_scalar(-pad), hi.add_scalar(pad));
    let cell = ((hi - lo).max() / 400.0).max(1.0);
    let (cols, rows) = (((hi.x - lo.x) / cell).ceil() as usize + 1, ((hi.y - lo.y) / cell).ceil() as usize + 1);
    Ok(SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(lo, cell, rows, cols, &[])?))
}

/// The checker on one vessel's flown track against the others' logged tracks.
fn judge(log: &[LogRow], others: &[&Vessel], settings: &PlannerSettings) -> colregs::checker::Report {
    use colregs::checker::{CheckerParams, Motion, TrackSample, check_motions};
    let own: Vec<_> = log.iter().map(|l| (l.t, l.own)).collect();
    let motions: Vec<Motion> = others
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let track: Vec<(f64, Vector2<f64>)> =
                log.iter().filter_map(|l| l.targets.get(k).map(|p| (l.t, *p))).collect();
            let samples = crate::bench::dense(&track)
                .into_iter()
                .map(|(t_s, x)| TrackSample { t_s, position: x.xy(), velocity: Vector2::new(x[2], x[3]) })
                .collect();
            Motion::Recorded { size: TargetSize::LengthWidth { length: v.size_m.0, width: v.size_m.1 }, samples }
        })
        .collect();
    check_motions(&crate::bench::dense(&own), &motions, &settings.dynamic, &CheckerParams::default())
}
