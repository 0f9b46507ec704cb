//! Rules 9 and 10 on a chart's fairways ([`planning::fairway`]): the factor D-GPMP2-COLREGs plans
//! by, and the judge of a flown track.
//!
//! What a plan must do in a fairway ([`FairwayDuty::for_route`], from the plan's route `r̂`, start to
//! goal, against the fairway's direction `u` where the route's midpoint lies nearest):
//! - a narrow channel: keep to its starboard side (rule 9(a)), at least a quarter of its width right
//!   of the centreline in the direction we travel it (`σ = sign(r̂·u)` over the whole channel);
//! - a traffic lane whose flow the route follows (`r̂·u ≥ cos 45°`): the velocity within 45° of the
//!   flow (rule 10(b)(i), (iii)); one it crosses (`|r̂·u| < cos 45°`): cross at right angles (10(c),
//!   the velocity within 20° of the lane's normal); one it would sail against: keep out of it;
//! - a separation zone: keep out (10(e)) unless crossing it, then at right angles.
//!
//! With the state's station (offset `l` right of the centreline, direction `u`, `n = ∂l/∂p`: the
//! right normal, or outside a bend the unit vector from its vertex)
//! and `h(x) = max(0, x)`, each [`FairwayResidual`] is a hinge: keep starboard `e = h(m − σ l)`
//! (`∂e/∂p = −σ n`); with the flow `e = h(cos 45° |v| − v·u)`; cross
//! `e = h(|v·u| − tan 20° σ v·n̂)` (`n̂` the right normal, `σ` the side crossed to: within 20° of
//! the normal and never back); keep out `e = h(1.1 w/2 − |l|)` (10 % beyond the edge) (`∂e/∂p = −sign(l) n`), times a window
//! that fades in over the fairway's first width along the centreline and out over its last (a
//! smoothstep: a step where the strip begins jerks the plan) and, for the velocity duties, over a
//! fifth of the half width beyond each edge. Checked against central differences in the tests.
//!
//! The judge ([`judge_fairways`]) times the track inside each fairway and the part of it that breaks
//! the rule: on the port half of a channel in our direction of travel (more than
//! [`CHANNEL_PORT_FRACTION`] of the time in it fails rule 9(a): a vessel joins from either side and
//! may have to overtake or give way), in a lane heading neither within 45° of the flow nor across
//! it (60° to 120° off the flow), or in a separation zone not crossing it (more than
//! [`LANE_WRONG_FRACTION`] fails rule 10).

use std::sync::Arc;

use factorgraph::Residual1;
use nalgebra::{SMatrix, Vector1, Vector2, Vector4};
use planning::fairway::{Fairway, FairwayKind};
use planning::state::{position, velocity};

/// The cosine of the widest angle between a route (or a heading) and a lane's flow for it to
/// follow the lane: 45° (rule 10(b)(iii): join and leave "at as small an angle to the general
/// direction of traffic flow as practicable").
pub const FOLLOW_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The cosine of the narrowest angle between a heading and a lane's flow for the judge to call it
/// crossing: 60° (30° off the normal; the planner aims within [`CROSSING_TOLERANCE_DEG`]).
pub const CROSSING_COS: f64 = 0.5;

/// A crossing's velocity may lie this far off the fairway's normal, degrees (rule 10(c): "as
/// nearly as practicable at right angles").
pub const CROSSING_TOLERANCE_DEG: f64 = 20.0;

/// The share of the time in a narrow channel that may be spent on its port half (joining from the
/// other side, overtaking, giving way) before rule 9(a) fails.
pub const CHANNEL_PORT_FRACTION: f64 = 0.25;

/// The share of the time in a traffic lane (against the flow) or a separation zone (not crossing)
/// before rule 10 fails.
pub const LANE_WRONG_FRACTION: f64 = 0.1;

/// How far beyond its edge a plan that keeps out of a fairway stays, in half widths (the hinge
/// settles on its zero: at the edge itself the track would be judged inside).
pub const KEEP_OUT_MARGIN: f64 = 0.1;

/// The velocity duties fade out over this many half widths beyond the strip's edge (within it
/// they hold in full: a gap at the edge between two strips would let a plan run along it).
const FADE: f64 = 0.2;

/// Slower than this the direction of travel is not judged, m/s.
const UNDER_WAY_MPS: f64 = 0.3;

/// What a plan must do in one fairway (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FairwayDuty {
    /// Rule 9(a): at least `margin_m` right of the centreline in the direction `sense` (`1`: along
    /// the centreline, `−1`: against it).
    KeepStarboard {
        /// `1` along the centreline's direction, `−1` against it.
        sense: f64,
        /// The least offset to starboard, metres.
        margin_m: f64,
    },
    /// Rule 10(b)(i): the velocity within 45° of the lane's flow.
    WithFlow,
    /// Rules 10(c), 10(e)(i): cross at right angles, to the right of the fairway's direction
    /// (`side = 1`) or to its left (`−1`).
    Cross {
        /// `1`: towards the right of the centreline's direction; `−1`: the left.
        side: f64,
    },
    /// A lane the route would sail against, a separation zone it runs along: keep out.
    KeepOut,
}

impl FairwayDuty {
    /// The duty in `fairway` of a plan from `start` to `goal` (module docs).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use planning::fairway::{Fairway, FairwayKind};
    /// use colregs::fairway::FairwayDuty;
    /// let lane = Fairway::new(FairwayKind::TrafficLane, vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 5000.0)], 1000.0)?;
    /// let north = FairwayDuty::for_route(&lane, Vector2::new(0.0, 0.0), Vector2::new(200.0, 4000.0));
    /// let east = FairwayDuty::for_route(&lane, Vector2::new(-2000.0, 2000.0), Vector2::new(2000.0, 2500.0));
    /// let south = FairwayDuty::for_route(&lane, Vector2::new(0.0, 4000.0), Vector2::new(0.0, 0.0));
    /// assert_eq!((north, east, south), (FairwayDuty::WithFlow, FairwayDuty::Cross { side: 1.0 }, FairwayDuty::KeepOut));
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn for_route(fairway: &Fairway, start: Vector2<f64>, goal: Vector2<f64>) -> FairwayDuty {
        let r = goal - start;
        let r = if r.norm() > 0.0 { r / r.norm() } else { Vector2::new(0.0, 1.0) };
        let mid = fairway.station(0.5 * (start + goal));
        let c = r.dot(&mid.direction);
        match fairway.kind() {
            FairwayKind::NarrowChannel => {
                let line = fairway.centreline();
                let overall = line[line.len() - 1] - line[0];
                let sense = if r.dot(&overall) >= 0.0 { 1.0 } else { -1.0 };
                FairwayDuty::KeepStarboard { sense, margin_m: 0.1 * fairway.width_m() }
            }
            FairwayKind::TrafficLane if c >= FOLLOW_COS => FairwayDuty::WithFlow,
            FairwayKind::TrafficLane if c <= -FOLLOW_COS => FairwayDuty::KeepOut,
            FairwayKind::SeparationZone if c.abs() >= FOLLOW_COS => FairwayDuty::KeepOut,
            FairwayKind::TrafficLane | FairwayKind::SeparationZone => {
                FairwayDuty::Cross { side: if r.dot(&mid.right()) >= 0.0 { 1.0 } else { -1.0 } }
            }
        }
    }
}

/// The residual of one state against one fairway's duty (module docs).
#[derive(Debug, Clone)]
pub struct FairwayResidual {
    fairway: Arc<Fairway>,
    duty: FairwayDuty,
}

impl FairwayResidual {
    /// The residual of `duty` in `fairway`.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use factorgraph::Residual1;
    /// use nalgebra::{Vector2, Vector4};
    /// use planning::fairway::{Fairway, FairwayKind};
    /// use colregs::fairway::{FairwayDuty, FairwayResidual};
    /// let ch = Fairway::new(FairwayKind::NarrowChannel, vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 2000.0)], 400.0)?;
    /// let r = FairwayResidual::new(Arc::new(ch), FairwayDuty::KeepStarboard { sense: 1.0, margin_m: 100.0 });
    /// // northbound 150 m east of the centreline: on the starboard side, free
    /// assert_eq!(r.residual(&Vector4::new(150.0, 500.0, 0.0, 3.0), None)[0], 0.0);
    /// // 50 m west of it: 150 m short of the starboard margin
    /// assert_eq!(r.residual(&Vector4::new(-50.0, 500.0, 0.0, 3.0), None)[0], 150.0);
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn new(fairway: Arc<Fairway>, duty: FairwayDuty) -> FairwayResidual {
        FairwayResidual { fairway, duty }
    }

    /// Whether the residual is of the position (metres: keep starboard, keep out) rather than of
    /// the velocity (m/s: with the flow, cross).
    pub fn on_position(&self) -> bool {
        matches!(self.duty, FairwayDuty::KeepStarboard { .. } | FairwayDuty::KeepOut)
    }
}

impl Residual1<1, 4> for FairwayResidual {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let f = &self.fairway;
        let st = f.station(position(x));
        let (u, n, v, half) = (st.direction, st.offset_gradient, velocity(x), 0.5 * f.width_m());
        // the duty's hinge and its gradients in position and velocity
        let zero = (0.0, Vector2::zeros(), Vector2::zeros());
        let (e, gp, gv) = match self.duty {
            FairwayDuty::KeepStarboard { sense, margin_m } => {
                let arg = margin_m - sense * st.offset_m;
                if arg > 0.0 { (arg, -n * sense, Vector2::zeros()) } else { zero }
            }
            FairwayDuty::WithFlow => {
                let speed = v.norm();
                let arg = FOLLOW_COS * speed - v.dot(&u);
                if arg > 0.0 && speed > 0.0 { (arg, Vector2::zeros(), v * (FOLLOW_COS / speed) - u) } else { zero }
            }
            FairwayDuty::Cross { side } => {
                // within the tolerance of the normal, and across (never back)
                let across = st.right() * side;
                let (k, along) = (CROSSING_TOLERANCE_DEG.to_radians().tan(), v.dot(&u));
                let arg = along.abs() - k * v.dot(&across);
                if arg > 0.0 { (arg, Vector2::zeros(), u * along.signum() - across * k) } else { zero }
            }
            FairwayDuty::KeepOut => {
                let side = if st.offset_m >= 0.0 { 1.0 } else { -1.0 };
                let arg = half * (1.0 + KEEP_OUT_MARGIN) - st.offset_m.abs();
                if arg > 0.0 { (arg, -n * side, Vector2::zeros()) } else { zero }
            }
        };
        // the window: in over the first width along the centreline, out over the last; across, to
        // the strip's edge (keep out: its hinge is zero there already), or for keep starboard a
        // width either side of the centreline (beyond it is the bank: a step where the strip ends
        // would jerk the plan)
        let ramp = f.width_m();
        let (w_in, dw_in) = smoothstep(st.along_m / ramp);
        let (w_out, dw_out) = smoothstep((f.length_m() - st.along_m) / ramp);
        let (w_along, dw_along) = (w_in * w_out, (dw_in * w_out - w_in * dw_out) / ramp);
        let (w_across, dw_across) = match self.duty {
            FairwayDuty::KeepOut => (if st.offset_m.abs() < half * (1.0 + KEEP_OUT_MARGIN) { 1.0 } else { 0.0 }, 0.0),
            FairwayDuty::KeepStarboard { .. } => (if st.offset_m.abs() < 2.0 * half { 1.0 } else { 0.0 }, 0.0),
            FairwayDuty::WithFlow | FairwayDuty::Cross { .. } => {
                let (w, dw) = smoothstep((half * (1.0 + FADE) - st.offset_m.abs()) / (FADE * half));
                (w, -dw * st.offset_m.signum() / (FADE * half))
            }
        };
        let w = w_along * w_across;
        if let Some(j) = j {
            let dw = st.along_gradient * (dw_along * w_across) + n * (w_along * dw_across);
            let gp = gp * w + dw * e;
            let gv = gv * w;
            *j = SMatrix::<f64, 1, 4>::new(gp.x, gp.y, gv.x, gv.y);
        }
        Vector1::new(e * w)
    }
}

/// `3x² − 2x³` on `[0, 1]` (0 below, 1 above) and its derivative.
fn smoothstep(x: f64) -> (f64, f64) {
    let x_c = x.clamp(0.0, 1.0);
    let inner = if x > 0.0 && x < 1.0 { 6.0 * x * (1.0 - x) } else { 0.0 };
    (x_c * x_c * (3.0 - 2.0 * x_c), inner)
}

/// How a flown track kept one fairway's rule ([`judge_fairways`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FairwayVerdict {
    /// The fairway's name, if it has one.
    pub name: Option<String>,
    /// `narrow_channel`, `traffic_lane` or `separation_zone`.
    pub kind: &'static str,
    /// The rule judged: `9(a)` or `10(b)(i)` or `10(e)`.
    pub rule: &'static str,
    /// Time inside the fairway, seconds.
    pub inside_s: f64,
    /// Of it, the time against the rule (on the port half; neither with the flow nor across it;
    /// along the zone), seconds.
    pub wrong_s: f64,
    /// Whether the rule was kept (module docs).
    pub compliant: bool,
}

/// The verdict on each fairway for a dense track `(t, [x, y, vx, vy])` (module docs).
///
/// ```
/// use nalgebra::{Vector2, Vector4};
/// use planning::fairway::{Fairway, FairwayKind};
/// use colregs::fairway::judge_fairways;
/// let ch = Fairway::new(FairwayKind::NarrowChannel, vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 2000.0)], 400.0)?;
/// // northbound 100 m west of the centreline the whole way: its port side
/// let track: Vec<(f64, Vector4<f64>)> = (0..=400).map(|k| (k as f64, Vector4::new(-100.0, 5.0 * k as f64, 0.0, 5.0))).collect();
/// let v = judge_fairways(&track, &[ch]);
/// assert!(!v[0].compliant && v[0].rule == "9(a)" && (v[0].wrong_s - v[0].inside_s).abs() < 1e-9);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn judge_fairways(track: &[(f64, Vector4<f64>)], fairways: &[Fairway]) -> Vec<FairwayVerdict> {
    fairways
        .iter()
        .map(|f| {
            let (mut inside_s, mut wrong_s) = (0.0, 0.0);
            for w in track.windows(2) {
                let ((t0, x), (t1, _)) = (w[0], w[1]);
                let st = f.station(position(&x));
                if !st.inside {
                    continue;
                }
                let dt = t1 - t0;
                inside_s += dt;
                let v = velocity(&x);
                if v.norm() < UNDER_WAY_MPS {
                    continue;
                }
                let c = v.dot(&st.direction) / v.norm();
                let crossing = c.abs() <= CROSSING_COS;
                let wrong = match f.kind() {
                    FairwayKind::NarrowChannel => c.signum() * st.offset_m < 0.0,
                    FairwayKind::TrafficLane => !(crossing || c >= FOLLOW_COS),
                    FairwayKind::SeparationZone => !crossing,
                };
                if wrong {
                    wrong_s += dt;
                }
            }
            let (rule, allowed) = match f.kind() {
                FairwayKind::NarrowChannel => ("9(a)", CHANNEL_PORT_FRACTION),
                FairwayKind::TrafficLane => ("10(b)(i)", LANE_WRONG_FRACTION),
                FairwayKind::SeparationZone => ("10(e)", LANE_WRONG_FRACTION),
            };
            FairwayVerdict {
                name: f.name().map(str::to_string),
                kind: f.kind().name(),
                rule,
                inside_s,
                wrong_s,
                compliant: wrong_s <= allowed * inside_s,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bent(kind: FairwayKind) -> Arc<Fairway> {
        let pts = vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 1000.0), Vector2::new(800.0, 1600.0)];
        Arc::new(Fairway::new(kind, pts, 300.0).unwrap())
    }

    /// Each duty's Jacobian against central differences, at points inside the strip away from its
    /// kinks (the hinge's corner, the centreline, a bend's bisector).
    #[test]
    fn jacobians_match_central_differences() {
        let duties = [
            FairwayDuty::KeepStarboard { sense: 1.0, margin_m: 75.0 },
            FairwayDuty::KeepStarboard { sense: -1.0, margin_m: 75.0 },
            FairwayDuty::WithFlow,
            FairwayDuty::Cross { side: 1.0 },
            FairwayDuty::Cross { side: -1.0 },
            FairwayDuty::KeepOut,
        ];
        let states = [
            Vector4::new(-40.0, 300.0, 0.5, -2.0),
            Vector4::new(30.0, 600.0, 2.0, 1.0),
            Vector4::new(-120.0, 200.0, -1.0, -3.0),
            Vector4::new(350.0, 1300.0, 1.5, 0.2),
        ];
        let mut active = 0;
        for duty in duties {
            let r = FairwayResidual::new(bent(FairwayKind::TrafficLane), duty);
            for x in states {
                let mut j = SMatrix::<f64, 1, 4>::zeros();
                let e = r.residual(&x, Some(&mut j))[0];
                active += usize::from(e > 0.0);
                for k in 0..4 {
                    let h = 1e-6;
                    let (mut a, mut b) = (x, x);
                    a[k] += h;
                    b[k] -= h;
                    let num = (r.residual(&a, None)[0] - r.residual(&b, None)[0]) / (2.0 * h);
                    assert!((num - j[k]).abs() < 1e-6, "{duty:?} at {x:?}, d/dx{k}: {num} against {}", j[k]);
                }
            }
        }
        assert!(active >= 10, "most of the cases test an active residual: {active}");
    }

    #[test]
    fn outside_the_strip_nothing_is_asked() {
        let r = FairwayResidual::new(bent(FairwayKind::SeparationZone), FairwayDuty::KeepOut);
        assert_eq!(r.residual(&Vector4::new(200.0, 500.0, 0.0, 1.0), None)[0], 0.0);
        assert_eq!(r.residual(&Vector4::new(0.0, -10.0, 0.0, 1.0), None)[0], 0.0);
        assert!(r.residual(&Vector4::new(20.0, 500.0, 0.0, 1.0), None)[0] > 100.0);
    }

    #[test]
    fn the_judge_times_each_rule() {
        let track = |x: f64, vy: f64| -> Vec<(f64, Vector4<f64>)> {
            (0..=100).map(|k| (k as f64, Vector4::new(x, 100.0 + vy.abs() * k as f64, 0.0, vy))).collect()
        };
        let lane =
            Fairway::new(FairwayKind::TrafficLane, vec![Vector2::zeros(), Vector2::new(0.0, 2000.0)], 300.0).unwrap();
        let against: Vec<_> = track(0.0, 5.0)
            .into_iter()
            .map(|(t, mut x)| {
                x[3] = -5.0;
                (t, x)
            })
            .collect();
        assert!(judge_fairways(&track(0.0, 5.0), std::slice::from_ref(&lane))[0].compliant, "with the flow");
        let v = &judge_fairways(&against, std::slice::from_ref(&lane))[0];
        assert!(!v.compliant && v.rule == "10(b)(i)" && (v.inside_s - 100.0).abs() < 1e-9, "{v:?}");
        let zone = Fairway::new(FairwayKind::SeparationZone, vec![Vector2::zeros(), Vector2::new(0.0, 2000.0)], 300.0)
            .unwrap();
        assert!(!judge_fairways(&track(50.0, 5.0), std::slice::from_ref(&zone))[0].compliant, "along the zone");
        let ch =
            Fairway::new(FairwayKind::NarrowChannel, vec![Vector2::zeros(), Vector2::new(0.0, 2000.0)], 300.0).unwrap();
        assert!(judge_fairways(&track(60.0, 5.0), std::slice::from_ref(&ch))[0].compliant, "starboard half northbound");
        assert!(!judge_fairways(&track(-60.0, 5.0), std::slice::from_ref(&ch))[0].compliant, "port half northbound");
        let outside = judge_fairways(&track(500.0, 5.0), &[ch]);
        assert!(outside[0].compliant && outside[0].inside_s == 0.0);
    }
}
