//! The dynamic window approach (Fox, Burgard and Thrun 1997, "The dynamic window approach to
//! collision avoidance", IEEE Robotics & Automation Magazine 4(1)) as the paper's baseline (§6.8).
//!
//! Every `dt_s` the ship (a unicycle: speed `v`, turn rate `ω`) picks, from the velocities it can
//! reach within one interval (the dynamic window), sampled at `v_res` and `ω_res`, the pair whose
//! `predict_s` rollout scores best on `heading_gain · heading + clearance_gain · clearance +
//! speed_gain · velocity` (each term normalised over the window, as Fox et al. do). A rollout is
//! admissible only if it keeps clear of every target by `safe_radius_m`, measured against the
//! target's constant-velocity prediction at the same time and in a metric stretched along the
//! target's motion (its along-track offset divided by `1 + stretch · speed`: the paper's "obstacle
//! model expanded along its movement direction").

use std::time::Instant;

use nalgebra::Vector2;
use planning::dynamic::{Target, course_to_unit};

/// DWA parameters; `dt_s`, `predict_s`, `v_res`, `w_res` and `safe_radius_m` are the paper's
/// (its Table 11); the paper gives neither the ship's limits (ours: 2 m/s, 1 rad/s, the own ship's
/// cruise) nor the weights (ours: heading 0.5, clearance 0.4, speed 0.1; on the paper's comparison
/// 0.8/0.2/0.1 and 0.3/0.6/0.1 give the same track).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwaParams {
    /// Control interval and rollout step, seconds (paper: 0.5).
    pub dt_s: f64,
    /// Rollout length, seconds (paper: 3).
    pub predict_s: f64,
    /// Speed resolution, m/s (paper: 0.05).
    pub v_res: f64,
    /// Turn-rate resolution, rad/s (paper: 0.1).
    pub w_res: f64,
    /// Safe radius about a target, metres (paper: 5).
    pub safe_radius_m: f64,
    /// Largest speed, m/s.
    pub v_max: f64,
    /// Largest turn rate, rad/s.
    pub w_max: f64,
    /// Largest acceleration, m/s².
    pub accel: f64,
    /// Largest turn-rate change, rad/s².
    pub w_accel: f64,
    /// Weight of the heading to the goal.
    pub heading_gain: f64,
    /// Weight of the clearance.
    pub clearance_gain: f64,
    /// Weight of the speed.
    pub speed_gain: f64,
    /// Stretch of the target's metric per m/s of its speed.
    pub stretch_per_mps: f64,
    /// Clearance beyond which it no longer scores, metres.
    pub clearance_cap_m: f64,
    /// The goal is reached within this distance, metres.
    pub goal_tolerance_m: f64,
    /// Give up after this long, seconds.
    pub max_time_s: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        DwaParams {
            dt_s: 0.5,
            predict_s: 3.0,
            v_res: 0.05,
            w_res: 0.1,
            safe_radius_m: 5.0,
            v_max: 2.0,
            w_max: 1.0,
            accel: 1.0,
            w_accel: 2.0,
            heading_gain: 0.5,
            clearance_gain: 0.4,
            speed_gain: 0.1,
            stretch_per_mps: 0.2,
            clearance_cap_m: 10.0,
            goal_tolerance_m: 1.0,
            max_time_s: 120.0,
        }
    }
}

/// A DWA run.
#[derive(Debug, Clone, PartialEq)]
pub struct DwaResult {
    /// The track, `(t, position)`.
    pub track: Vec<(f64, Vector2<f64>)>,
    /// Its length, metres.
    pub path_length_m: f64,
    /// Within the goal tolerance before the time limit.
    pub reached_goal: bool,
    /// Smallest time-aligned distance to any target, metres.
    pub min_separation_m: f64,
    /// Compute time over the whole run (every window evaluation), milliseconds.
    pub compute_ms: f64,
    /// Control cycles.
    pub cycles: usize,
}

/// Distance from `p` to a target at `c` moving along `u` at `speed`, the along-track part divided
/// by `1 + stretch · speed`.
fn stretched_distance(p: Vector2<f64>, c: Vector2<f64>, u: Vector2<f64>, speed: f64, stretch: f64) -> f64 {
    let d = p - c;
    let along = d.dot(&u) / (1.0 + stretch * speed);
    let across = d.x * u.y - d.y * u.x;
    along.hypot(across)
}

/// Runs DWA from `start` (at rest, facing the goal) to `goal` among constant-velocity `targets`.
///
/// ```
/// use nalgebra::Vector2;
/// let r = sim::baselines::dwa::run(Vector2::new(0.0, 0.0), Vector2::new(20.0, 0.0), &[], &Default::default());
/// assert!(r.reached_goal && (r.path_length_m - 20.0).abs() < 1.5);
/// ```
pub fn run(start: Vector2<f64>, goal: Vector2<f64>, targets: &[Target], params: &DwaParams) -> DwaResult {
    let p = params;
    let (mut pos, mut heading) = (start, (goal - start).x.atan2((goal - start).y));
    let (mut v, mut w) = (0.0f64, 0.0f64);
    let mut t = 0.0;
    let mut track = vec![(0.0, pos)];
    let (mut length, mut min_sep, mut compute, mut cycles) = (0.0, f64::INFINITY, 0.0, 0);
    let reached = loop {
        for tg in targets {
            min_sep = min_sep.min((tg.position_at(t) - pos).norm());
        }
        if (goal - pos).norm() <= p.goal_tolerance_m {
            break true;
        }
        if t >= p.max_time_s {
            break false;
        }
        let clock = Instant::now();
        let window = Window { pos, heading, t, v, w };
        (v, w) = window.choose(&window.rollouts(goal, targets, p), p);
        compute += clock.elapsed().as_secs_f64() * 1e3;
        cycles += 1;
        // move for one interval at (v, w), finely enough for the separation measure
        let fine = 10;
        for _ in 0..fine {
            let h = p.dt_s / fine as f64;
            heading += w * h;
            let step = Vector2::new(heading.sin(), heading.cos()) * (v * h);
            pos += step;
            length += step.norm();
            t += h;
            for tg in targets {
                min_sep = min_sep.min((tg.position_at(t) - pos).norm());
            }
        }
        track.push((t, pos));
    };
    DwaResult {
        track,
        path_length_m: length,
        reached_goal: reached,
        min_separation_m: min_sep,
        compute_ms: compute,
        cycles,
    }
}

/// One cycle's state: where the ship is, its heading, the time and its speed and turn rate.
struct Window {
    pos: Vector2<f64>,
    heading: f64,
    t: f64,
    v: f64,
    w: f64,
}

/// One candidate `(v, w)` of the dynamic window, rolled out: how well it heads for the goal, its
/// clearance from the targets' stretched safe discs (capped), and its speed.
#[derive(Clone, Copy)]
struct Rollout {
    v: f64,
    w: f64,
    heading: f64,
    clearance: f64,
    speed: f64,
}

impl Window {
    /// The speeds and turn rates reachable in one interval.
    fn bounds(&self, p: &DwaParams) -> ((f64, f64), (f64, f64)) {
        let v = ((self.v - p.accel * p.dt_s).max(0.0), (self.v + p.accel * p.dt_s).min(p.v_max));
        let w = ((self.w - p.w_accel * p.dt_s).max(-p.w_max), (self.w + p.w_accel * p.dt_s).min(p.w_max));
        (v, w)
    }

    /// Every candidate of the window, each rolled out over `predict_s` against the targets'
    /// motion.
    fn rollouts(&self, goal: Vector2<f64>, targets: &[Target], p: &DwaParams) -> Vec<Rollout> {
        let steps = (p.predict_s / p.dt_s).round().max(1.0) as usize;
        let ((v_lo, v_hi), (w_lo, w_hi)) = self.bounds(p);
        let nv = ((v_hi - v_lo) / p.v_res).floor() as usize;
        let nw = ((w_hi - w_lo) / p.w_res).floor() as usize;
        let mut candidates = Vec::with_capacity((nv + 1) * (nw + 1));
        for i in 0..=nv {
            for j in 0..=nw {
                let (cv, cw) = (v_lo + i as f64 * p.v_res, w_lo + j as f64 * p.w_res);
                let (mut q, mut h, mut clear) = (self.pos, self.heading, f64::INFINITY);
                for k in 1..=steps {
                    h += cw * p.dt_s;
                    q += Vector2::new(h.sin(), h.cos()) * (cv * p.dt_s);
                    let tk = self.t + k as f64 * p.dt_s;
                    for tg in targets {
                        let u = course_to_unit(tg.course_deg);
                        let d = stretched_distance(q, tg.position_at(tk), u, tg.speed_mps, p.stretch_per_mps);
                        clear = clear.min(d - p.safe_radius_m);
                    }
                }
                let to_goal = goal - q;
                let err = (to_goal.x.atan2(to_goal.y) - h + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                let clearance = if targets.is_empty() { p.clearance_cap_m } else { clear.min(p.clearance_cap_m) };
                candidates.push(Rollout {
                    v: cv,
                    w: cw,
                    heading: std::f64::consts::PI - err.abs(),
                    clearance,
                    speed: cv,
                });
            }
        }
        candidates
    }

    /// The best admissible rollout (one that keeps clear) by the weighted, normalised heading,
    /// clearance and speed; if none keeps clear, the one that comes least close.
    fn choose(&self, candidates: &[Rollout], p: &DwaParams) -> (f64, f64) {
        let norm = |f: fn(&Rollout) -> f64| {
            let s: f64 = candidates.iter().map(f).sum();
            if s > 0.0 { s } else { 1.0 }
        };
        let (sh, sc, sv) = (norm(|c| c.heading), norm(|c| c.clearance), norm(|c| c.speed));
        let fallback = candidates.iter().copied().max_by(|a, b| a.clearance.total_cmp(&b.clearance));
        let score = |c: &Rollout| {
            p.heading_gain * c.heading / sh + p.clearance_gain * c.clearance / sc + p.speed_gain * c.speed / sv
        };
        let best = candidates.iter().filter(|c| c.clearance > 0.0).max_by(|a, b| score(a).total_cmp(&score(b)));
        let v_lo = self.bounds(p).0.0;
        best.or(fallback.as_ref()).map_or((v_lo, 0.0), |c| (c.v, c.w))
    }
}
