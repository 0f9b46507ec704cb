//! The own vessel's limits in the plan: a speed range, an acceleration, a yaw rate and a turning
//! radius, as hinge factors beside the GP prior (like gpmp2's velocity-limit factor, extended to
//! what a hull can do).
//!
//! A GP interval from `θᵢ` (at `0`) to `θᵢ₊₁` (at `Δt`) is sampled at the support states and at
//! the planner's interpolation times `τ₁ < … < τₖ`. The constant-velocity GP's mean between two
//! support states is the cubic Hermite curve through them, so the velocity at a sample is linear in
//! `z = [θᵢ; θᵢ₊₁]`, `v_j = V_j z` (rows 3–4 of `[Λ_j Ψ_j]`), and the acceleration is linear in
//! time between its values at the ends, `a(0) = (6 Δp − Δt (4 vᵢ + 2 vᵢ₊₁)) / Δt²` and
//! `a(Δt) = (−6 Δp + Δt (2 vᵢ + 4 vᵢ₊₁)) / Δt²` (`Δp = pᵢ₊₁ − pᵢ`): exact, and largest at an end.
//! One [`KinematicLimitFactor`] per interval stacks, each a hinge `max(g, 0)` that is zero inside
//! the limit (so the plan is unchanged where no limit binds: its rows drop out of the normal
//! equations):
//!
//! - speed, at each sample: `g = |v_j| − v_max` and, with a minimum speed, `g = v_min − |v_j|`;
//! - acceleration along the track, at both ends: `g = |v · a| / |v| − a_max` (across the track a
//!   hull is limited by its yaw rate: `|v × a| / |v|` is the yaw rate times the speed);
//! - yaw rate, at each sample: the course turns at `ω = |v × a| / |v|²`, and
//!   `g = ω − min(r_max, |v| / R_min)` (a minimum turning radius `R` caps the yaw rate at
//!   `|v| / R`). Below [`TURN_SPEED_FLOOR_MPS`] (or the minimum speed) the course is not defined
//!   and `|v|²` is held at that floor.

use factorgraph::{Error as GraphError, Factor, Key, NoiseModel, Values};
use gp::Interpolator;
use nalgebra::{SMatrix, Vector2, Vector4};

use crate::Error;

/// How far a plan may exceed a vessel limit before it is reported infeasible (a fraction; the
/// hinges are soft and a tracker has some margin).
pub const LIMIT_TOLERANCE: f64 = 0.05;

/// Below this speed (m/s) a yaw rate is measured as if the vessel moved at it (its course is not
/// defined when it stops).
pub const TURN_SPEED_FLOOR_MPS: f64 = 0.2;

/// What the own vessel can do.
///
/// ```
/// use planning::vessel::VesselLimits;
/// let wamv = VesselLimits { max_speed_mps: 2.1, max_accel_mps2: 0.5, max_yaw_rate_dps: 20.0, ..Default::default() };
/// assert!(wamv.validate("vessel").is_ok());
/// let bad = VesselLimits { max_speed_mps: -1.0, ..wamv };
/// assert!(bad.validate("vessel").unwrap_err().to_string().contains("vessel.max_speed_mps"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselLimits {
    /// Top speed over ground, m/s.
    pub max_speed_mps: f64,
    /// Least speed while under way, m/s (0: it may stop).
    pub min_speed_mps: f64,
    /// Largest acceleration along the track (speeding up or slowing down), m/s²; turns are
    /// limited by the yaw rate.
    pub max_accel_mps2: f64,
    /// Largest rate of turn, degrees per second.
    pub max_yaw_rate_dps: f64,
    /// Smallest turning radius, metres (0: only the yaw rate limits turns).
    pub min_turn_radius_m: f64,
    /// Sigma of the speed hinges, m/s.
    pub speed_sigma_mps: f64,
    /// Sigma of the acceleration hinges, m/s².
    pub accel_sigma_mps2: f64,
    /// Sigma of the yaw-rate hinges, degrees per second.
    pub yaw_rate_sigma_dps: f64,
    /// The plan keeps this fraction inside every limit (its hinges start at `(1 − margin)` of a
    /// maximum and `(1 + margin)` of the minimum speed): the hinges are soft, and a tracker
    /// needs some authority left to correct its errors.
    pub margin: f64,
}

impl Default for VesselLimits {
    /// Loose limits (30 m/s, 5 m/s², 30 °/s) with the sigmas the planner uses.
    fn default() -> Self {
        VesselLimits {
            max_speed_mps: 30.0,
            min_speed_mps: 0.0,
            max_accel_mps2: 5.0,
            max_yaw_rate_dps: 30.0,
            min_turn_radius_m: 0.0,
            speed_sigma_mps: 0.05,
            accel_sigma_mps2: 0.05,
            yaw_rate_sigma_dps: 1.0,
            margin: 0.1,
        }
    }
}

impl VesselLimits {
    /// Checks every number; the error names the field under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), Error> {
        use crate::ranges::{self, check};
        let f = |n: &str| format!("{prefix}.{n}");
        let (_, vmax) = ranges::SPEED_MPS;
        check(&f("max_speed_mps"), self.max_speed_mps, (0.01, vmax), "m/s")?;
        check(&f("min_speed_mps"), self.min_speed_mps, (0.0, self.max_speed_mps), "m/s")?;
        check(&f("max_accel_mps2"), self.max_accel_mps2, (1e-3, 100.0), "m/s²")?;
        check(&f("max_yaw_rate_dps"), self.max_yaw_rate_dps, (1e-3, 360.0), "°/s")?;
        check(&f("min_turn_radius_m"), self.min_turn_radius_m, (0.0, 1e4), "m")?;
        check(&f("speed_sigma_mps"), self.speed_sigma_mps, ranges::SIGMA, "m/s")?;
        check(&f("accel_sigma_mps2"), self.accel_sigma_mps2, ranges::SIGMA, "m/s²")?;
        check(&f("yaw_rate_sigma_dps"), self.yaw_rate_sigma_dps, ranges::SIGMA, "°/s")?;
        check(&f("margin"), self.margin, (0.0, 0.5), "")?;
        Ok(())
    }

    /// The limits the plan's hinges hold it to: every maximum times `1 − margin`, the minimum speed
    /// times `1 + margin` (at most the reduced maximum).
    pub fn with_margin(&self) -> VesselLimits {
        let k = 1.0 - self.margin;
        VesselLimits {
            max_speed_mps: self.max_speed_mps * k,
            min_speed_mps: (self.min_speed_mps * (1.0 + self.margin)).min(self.max_speed_mps * k),
            max_accel_mps2: self.max_accel_mps2 * k,
            max_yaw_rate_dps: self.max_yaw_rate_dps * k,
            min_turn_radius_m: self.min_turn_radius_m / k,
            margin: 0.0,
            ..*self
        }
    }

    /// The yaw rate a turn at `speed` may have, rad/s: `min(r_max, speed / R_min)`.
    pub fn yaw_rate_limit(&self, speed_mps: f64) -> f64 {
        let r = self.max_yaw_rate_dps.to_radians();
        if self.min_turn_radius_m > 0.0 { r.min(speed_mps / self.min_turn_radius_m) } else { r }
    }
}

/// The largest speed, acceleration and yaw rate of a dense trajectory `(t, [x, y, vx, vy])`, from
/// neighbouring samples (as a tracker would see them), against `limits`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demands {
    /// Largest speed and its time.
    pub max_speed: (f64, f64),
    /// Smallest speed strictly between the ends and its time.
    pub min_speed: (f64, f64),
    /// Largest acceleration along the track and its time.
    pub max_accel: (f64, f64),
    /// The yaw rate that most exceeds what the vessel may turn at its speed: (excess, rate, time),
    /// rad/s.
    pub worst_turn: (f64, f64, f64),
}

impl Demands {
    /// Measures `dense` against `limits` (for the yaw-rate limit at each speed).
    pub fn of(dense: &[(f64, Vector4<f64>)], limits: &VesselLimits) -> Demands {
        let vel = crate::state::velocity;
        let mut d = Demands {
            max_speed: (0.0, 0.0),
            min_speed: (f64::INFINITY, 0.0),
            max_accel: (0.0, 0.0),
            worst_turn: (f64::NEG_INFINITY, 0.0, 0.0),
        };
        let (t_first, t_last) = (dense.first().map_or(0.0, |f| f.0), dense.last().map_or(0.0, |l| l.0));
        for (t, x) in dense {
            let s = vel(x).norm();
            if s > d.max_speed.0 {
                d.max_speed = (s, *t);
            }
            if s < d.min_speed.0 && *t > t_first && *t < t_last {
                d.min_speed = (s, *t);
            }
        }
        let floor = limits.min_speed_mps.max(TURN_SPEED_FLOOR_MPS);
        for w in dense.windows(2) {
            let h = w[1].0 - w[0].0;
            if h <= 0.0 {
                continue;
            }
            let a = (vel(&w[1].1) - vel(&w[0].1)) / h;
            let vb = (vel(&w[1].1) + vel(&w[0].1)) * 0.5;
            let along = (vb.dot(&a) / vb.norm().max(floor)).abs();
            if along > d.max_accel.0 {
                d.max_accel = (along, w[0].0);
            }
            let rate = (vb.x * a.y - vb.y * a.x).abs() / vb.norm_squared().max(floor * floor);
            let over = rate - limits.yaw_rate_limit(vb.norm());
            if over > d.worst_turn.0 {
                d.worst_turn = (over, rate, w[0].0);
            }
        }
        d
    }
}

/// How far beyond its limits a dense trajectory goes, as one number: the sum of each limit's
/// relative excess (0 when every limit holds). What the planner's stiffer rounds must reduce.
pub fn excess(dense: &[(f64, Vector4<f64>)], limits: &VesselLimits) -> f64 {
    let d = Demands::of(dense, limits);
    let over = |x: f64| x.max(0.0);
    over(d.max_speed.0 / limits.max_speed_mps - 1.0)
        + if limits.min_speed_mps > 0.0 { over(1.0 - d.min_speed.0 / limits.min_speed_mps) } else { 0.0 }
        + over(d.max_accel.0 / limits.max_accel_mps2 - 1.0)
        + over(d.worst_turn.0 / limits.max_yaw_rate_dps.to_radians())
}

/// How far beyond its limits ([`excess`]) a plan may go and still count as one the vessel can fly:
/// the hinges are soft and a tracker has some margin, but a plan at three times the top speed is
/// not a manoeuvre (traced: an emergency plan at 7.7 m/s for a 2.3 m/s WAM-V, chosen because it
/// kept clear on paper).
pub const FLYABLE_EXCESS: f64 = 0.25;

/// Whether a dense trajectory is one a vessel with `limits` can fly: [`excess`] at most
/// [`FLYABLE_EXCESS`]; always with no limits.
///
/// ```
/// use nalgebra::Vector4;
/// use planning::vessel::{VesselLimits, flyable};
/// let at = |v: f64| -> Vec<_> { (0..=10).map(|k| (k as f64, Vector4::new(0.0, v * k as f64, 0.0, v))).collect() };
/// let limits = VesselLimits { max_speed_mps: 2.0, ..Default::default() };
/// assert!(flyable(&at(2.1), Some(&limits)));
/// assert!(!flyable(&at(3.0), Some(&limits)));
/// assert!(flyable(&at(3.0), None));
/// ```
pub fn flyable(dense: &[(f64, Vector4<f64>)], limits: Option<&VesselLimits>) -> bool {
    limits.is_none_or(|l| excess(dense, l) <= FLYABLE_EXCESS)
}

/// A limit a dense trajectory asks the vessel to exceed, with the worst demand and when (`Display`
/// gives the report line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LimitViolation {
    /// Faster than the vessel can go.
    SpeedAbove {
        /// The speed asked, m/s.
        speed_mps: f64,
        /// When, s.
        t_s: f64,
        /// The vessel's top speed, m/s.
        max_mps: f64,
    },
    /// Slower than the vessel can steer.
    SpeedBelow {
        /// The speed asked, m/s.
        speed_mps: f64,
        /// When, s.
        t_s: f64,
        /// The vessel's least speed, m/s.
        min_mps: f64,
    },
    /// More acceleration than the vessel has.
    AccelerationAbove {
        /// The acceleration asked, m/s².
        accel_mps2: f64,
        /// When, s.
        t_s: f64,
        /// The vessel's most, m/s².
        max_mps2: f64,
    },
    /// A faster turn than the vessel can make at that speed.
    YawRateAbove {
        /// The yaw rate asked, °/s.
        rate_dps: f64,
        /// When, s.
        t_s: f64,
        /// What the vessel can turn there, °/s.
        max_dps: f64,
    },
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            LimitViolation::SpeedAbove { speed_mps, t_s, max_mps } => {
                write!(f, "speed {speed_mps:.2} m/s at t = {t_s:.1} s above the vessel's {max_mps:.2} m/s")
            }
            LimitViolation::SpeedBelow { speed_mps, t_s, min_mps } => {
                write!(f, "speed {speed_mps:.2} m/s at t = {t_s:.1} s below the vessel's least {min_mps:.2} m/s")
            }
            LimitViolation::AccelerationAbove { accel_mps2, t_s, max_mps2 } => {
                write!(f, "acceleration {accel_mps2:.2} m/s² at t = {t_s:.1} s above the vessel's {max_mps2:.2} m/s²")
            }
            LimitViolation::YawRateAbove { rate_dps, t_s, max_dps } => {
                write!(
                    f,
                    "yaw rate {rate_dps:.1} °/s at t = {t_s:.1} s above what the vessel can turn ({max_dps:.1} °/s at most)"
                )
            }
        }
    }
}

/// What a dense trajectory `(t, [x, y, vx, vy])` asks of the vessel beyond `limits`, measured from
/// it ([`Demands`]): each limit it exceeds by more than `tolerance` (a fraction: the hinges are
/// soft).
///
/// ```
/// use nalgebra::Vector4;
/// use planning::vessel::{LimitViolation, VesselLimits, violations};
/// let fast: Vec<_> = (0..=10).map(|k| (k as f64, Vector4::new(0.0, 3.0 * k as f64, 0.0, 3.0))).collect();
/// let limits = VesselLimits { max_speed_mps: 2.0, ..Default::default() };
/// let v = violations(&fast, &limits, 0.05);
/// assert_eq!(v.len(), 1);
/// assert!(matches!(v[0], LimitViolation::SpeedAbove { max_mps: 2.0, .. }));
/// assert!(v[0].to_string().contains("speed 3.00 m/s"), "{}", v[0]);
/// ```
pub fn violations(dense: &[(f64, Vector4<f64>)], limits: &VesselLimits, tolerance: f64) -> Vec<LimitViolation> {
    let d = Demands::of(dense, limits);
    let mut out = Vec::new();
    if d.max_speed.0 > limits.max_speed_mps * (1.0 + tolerance) {
        out.push(LimitViolation::SpeedAbove {
            speed_mps: d.max_speed.0,
            t_s: d.max_speed.1,
            max_mps: limits.max_speed_mps,
        });
    }
    if limits.min_speed_mps > 0.0 && d.min_speed.0 < limits.min_speed_mps * (1.0 - tolerance) {
        out.push(LimitViolation::SpeedBelow {
            speed_mps: d.min_speed.0,
            t_s: d.min_speed.1,
            min_mps: limits.min_speed_mps,
        });
    }
    if d.max_accel.0 > limits.max_accel_mps2 * (1.0 + tolerance) {
        out.push(LimitViolation::AccelerationAbove {
            accel_mps2: d.max_accel.0,
            t_s: d.max_accel.1,
            max_mps2: limits.max_accel_mps2,
        });
    }
    let (over, rate, t) = d.worst_turn;
    if over > limits.max_yaw_rate_dps.to_radians() * tolerance {
        out.push(LimitViolation::YawRateAbove {
            rate_dps: rate.to_degrees(),
            t_s: t,
            max_dps: (rate - over).to_degrees(),
        });
    }
    out
}

/// Every limit of one GP interval as one factor on `(θᵢ, θᵢ₊₁)` (module docs).
///
/// ```
/// use factorgraph::{Factor, Values, X};
/// use nalgebra::Vector4;
/// use planning::vessel::{KinematicLimitFactor, VesselLimits};
/// let limits = VesselLimits { max_speed_mps: 2.0, margin: 0.0, ..Default::default() };
/// let f = KinematicLimitFactor::new(X(0), X(1), 10.0, &[], true, &limits)?;
/// let mut v = Values::new();
/// v.insert(X(0), Vector4::new(0.0, 0.0, 0.0, 3.0))?; // 3 m/s: 1 m/s too fast
/// v.insert(X(1), Vector4::new(0.0, 30.0, 0.0, 3.0))?;
/// let mut e = vec![0.0; f.residual_dim()];
/// f.evaluate(&v, &mut e, None)?;
/// assert!((e[0] - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct KinematicLimitFactor {
    keys: [Key; 2],
    noise: NoiseModel,
    /// `V_j`: the velocity at each sample as a linear map of `[θᵢ; θᵢ₊₁]`.
    samples: Vec<SMatrix<f64, 2, 8>>,
    /// Each sample's time as a fraction of the interval (the acceleration there is
    /// `(1 − s) a(0) + s a(Δt)`).
    fractions: Vec<f64>,
    /// `a(0)` and `a(Δt)` as linear maps of `[θᵢ; θᵢ₊₁]`.
    accel: [SMatrix<f64, 2, 8>; 2],
    /// How many samples get speed rows (all but the last, unless the interval is the plan's last).
    speed_samples: usize,
    limits: VesselLimits,
}

impl KinematicLimitFactor {
    /// The limits of the interval `a → b` of `dt` seconds, sampled also at the interpolation points
    /// `(τ, interpolator)` (increasing `τ` inside `(0, Δt)`); `last`: also the speed at `b`. The
    /// hinges hold the plan to [`VesselLimits::with_margin`].
    pub fn new(
        a: Key,
        b: Key,
        dt: f64,
        interpolated: &[(f64, Interpolator<4>)],
        last: bool,
        limits: &VesselLimits,
    ) -> Result<KinematicLimitFactor, GraphError> {
        let mut samples = Vec::with_capacity(interpolated.len() + 2);
        let mut times = Vec::with_capacity(interpolated.len() + 2);
        let mut start = SMatrix::<f64, 2, 8>::zeros();
        start[(0, 2)] = 1.0;
        start[(1, 3)] = 1.0;
        samples.push(start);
        times.push(0.0);
        for (tau, it) in interpolated {
            let mut v = SMatrix::<f64, 2, 8>::zeros();
            v.fixed_view_mut::<2, 4>(0, 0).copy_from(&it.lambda.fixed_rows::<2>(2));
            v.fixed_view_mut::<2, 4>(0, 4).copy_from(&it.psi.fixed_rows::<2>(2));
            samples.push(v);
            times.push(*tau);
        }
        let mut end = SMatrix::<f64, 2, 8>::zeros();
        end[(0, 6)] = 1.0;
        end[(1, 7)] = 1.0;
        samples.push(end);
        times.push(dt);
        if times.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            || !(dt.is_finite() && dt > 0.0)
        {
            return Err(GraphError::InvalidProblem("kinematic limits: sample times must increase".into()));
        }
        // the cubic Hermite's second derivative at both ends, as maps of [pᵢ, vᵢ, pᵢ₊₁, vᵢ₊₁]
        let (mut a0, mut a1) = (SMatrix::<f64, 2, 8>::zeros(), SMatrix::<f64, 2, 8>::zeros());
        for d in 0..2 {
            let (p0, v0, p1, v1) = (d, 2 + d, 4 + d, 6 + d);
            a0[(d, p0)] = -6.0 / (dt * dt);
            a0[(d, p1)] = 6.0 / (dt * dt);
            a0[(d, v0)] = -4.0 / dt;
            a0[(d, v1)] = -2.0 / dt;
            a1[(d, p0)] = 6.0 / (dt * dt);
            a1[(d, p1)] = -6.0 / (dt * dt);
            a1[(d, v0)] = 2.0 / dt;
            a1[(d, v1)] = 4.0 / dt;
        }
        let speed_samples = if last { samples.len() } else { samples.len() - 1 };
        let per_speed = if limits.min_speed_mps > 0.0 { 2 } else { 1 };
        let mut sigmas = vec![limits.speed_sigma_mps; speed_samples * per_speed];
        sigmas.extend([limits.accel_sigma_mps2; 2]);
        sigmas.extend(std::iter::repeat_n(limits.yaw_rate_sigma_dps.to_radians(), samples.len()));
        Ok(KinematicLimitFactor {
            keys: [a, b],
            noise: NoiseModel::diagonal(&sigmas)?,
            fractions: times.iter().map(|t| t / dt).collect(),
            samples,
            accel: [a0, a1],
            speed_samples,
            limits: limits.with_margin(),
        })
    }
}

/// The unit vector of `v` as a row (zero for a zero vector).
fn unit_row(v: &Vector2<f64>) -> SMatrix<f64, 1, 2> {
    let n = v.norm();
    if n > 1e-12 { (v / n).transpose() } else { SMatrix::zeros() }
}

impl Factor for KinematicLimitFactor {
    fn keys(&self) -> &[Key] {
        &self.keys
    }

    fn residual_dim(&self) -> usize {
        self.noise.dim()
    }

    fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }

    fn evaluate(&self, values: &Values, error: &mut [f64], mut jacobian: Option<&mut [f64]>) -> Result<(), GraphError> {
        let a = values.get::<Vector4<f64>>(self.keys[0])?;
        let b = values.get::<Vector4<f64>>(self.keys[1])?;
        let mut z = SMatrix::<f64, 8, 1>::zeros();
        z.fixed_rows_mut::<4>(0).copy_from(a);
        z.fixed_rows_mut::<4>(4).copy_from(b);
        let m = self.residual_dim();
        let l = &self.limits;
        // each row is the hinge max(g, 0); the error alone (LM's trial steps) skips every
        // gradient: `grad` is called only for an active hinge when a Jacobian is wanted
        let mut put = |row: usize, g: f64, grad: &dyn Fn() -> SMatrix<f64, 1, 8>, error: &mut [f64]| {
            error[row] = g.max(0.0);
            if let Some(jac) = jacobian.as_deref_mut() {
                let j = if g > 0.0 { grad() } else { SMatrix::zeros() };
                for c in 0..8 {
                    jac[c * m + row] = j[c];
                }
            }
        };
        // rows: the speed at each of the first `speed_samples` samples (two with a minimum speed),
        // the acceleration along the track at both ends, the yaw rate at every sample; one pass
        // over the samples computes each velocity once (the acceleration at a sample is its map,
        // interpolated between the ends, times z)
        let per_speed = if l.min_speed_mps > 0.0 { 2 } else { 1 };
        let accel_row = self.speed_samples * per_speed;
        let (acc0, acc1) = (self.accel[0] * z, self.accel[1] * z);
        let floor = l.min_speed_mps.max(TURN_SPEED_FLOOR_MPS);
        let r = l.max_yaw_rate_dps.to_radians();
        let last = self.samples.len() - 1;
        for (k, (dv, s)) in self.samples.iter().zip(&self.fractions).enumerate() {
            let v = dv * z;
            let speed = v.norm();
            if k < self.speed_samples {
                put(k * per_speed, speed - l.max_speed_mps, &|| unit_row(&v) * dv, error);
                if l.min_speed_mps > 0.0 {
                    put(k * per_speed + 1, l.min_speed_mps - speed, &|| -(unit_row(&v) * dv), error);
                }
            }
            // the acceleration along the track at both ends: a_t = v·a / |v| (|v| held at the
            // floor when slower); across the track the hull is limited by its yaw rate instead
            for (end, acc, da) in [(0, &acc0, &self.accel[0]), (last, &acc1, &self.accel[1])] {
                if k != end {
                    continue;
                }
                let s_eff = speed.max(floor);
                let along = v.dot(acc) / s_eff;
                put(
                    accel_row + usize::from(end != 0),
                    along.abs() - l.max_accel_mps2,
                    &|| {
                        let ds = if speed >= floor { unit_row(&v) * dv } else { SMatrix::zeros() };
                        let dalong =
                            (acc.transpose() * dv + v.transpose() * da) / s_eff - ds * (v.dot(acc) / (s_eff * s_eff));
                        dalong * along.signum()
                    },
                    error,
                );
            }
            // ω = |v × a| / max(|v|², floor²)
            let da = self.accel[0] * (1.0 - s) + self.accel[1] * *s;
            let acc = da * z;
            let cross = v.x * acc.y - v.y * acc.x;
            let s2 = v.norm_squared();
            let s_eff = s2.max(floor * floor);
            let omega = cross.abs() / s_eff;
            let turn_limited = l.min_turn_radius_m > 0.0 && speed / l.min_turn_radius_m < r;
            let limit = if turn_limited { speed / l.min_turn_radius_m } else { r };
            put(
                accel_row + 2 + k,
                omega - limit,
                &|| {
                    let dcross =
                        SMatrix::<f64, 1, 2>::new(acc.y, -acc.x) * dv + SMatrix::<f64, 1, 2>::new(-v.y, v.x) * da;
                    let ds = if s2 >= floor * floor { v.transpose() * dv * 2.0 } else { SMatrix::zeros() };
                    let domega = dcross * (cross.signum() / s_eff) - ds * (cross.abs() / (s_eff * s_eff));
                    let dlimit = if turn_limited { unit_row(&v) * dv / l.min_turn_radius_m } else { SMatrix::zeros() };
                    domega - dlimit
                },
                error,
            );
        }
        Ok(())
    }

    fn name(&self) -> &'static str {
        "KinematicLimitFactor"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use factorgraph::{JacobianCheck, X, check_jacobians_with};
    use proptest::prelude::*;

    fn factor(limits: &VesselLimits, k: usize, last: bool) -> KinematicLimitFactor {
        let prior = gp::Cv2::isotropic(1.0).unwrap();
        let dt = 4.0;
        let interps: Vec<_> = (1..=k)
            .map(|j| {
                let tau = j as f64 * dt / (k + 1) as f64;
                (tau, prior.interpolator(dt, tau).unwrap())
            })
            .collect();
        KinematicLimitFactor::new(X(0), X(1), dt, &interps, last, limits).unwrap()
    }

    fn state() -> impl Strategy<Value = Vector4<f64>> {
        (-20.0f64..20.0, -20.0f64..20.0, -4.0f64..4.0, -4.0f64..4.0)
            .prop_map(|(x, y, vx, vy)| Vector4::new(x, y, vx, vy))
    }

    proptest! {
        /// The analytic Jacobian of every row equals central differences, with the limits tight
        /// enough that most rows are active.
        #[test]
        fn jacobians_match_numerical_ones(a in state(), b in state(), k in 0usize..4, radius in prop_oneof![Just(0.0), 1.0f64..30.0], min in prop_oneof![Just(0.0), 0.3f64..1.5]) {
            let limits = VesselLimits { max_speed_mps: 1.5, min_speed_mps: min, max_accel_mps2: 0.3, max_yaw_rate_dps: 5.0, min_turn_radius_m: radius, margin: 0.0, ..Default::default() };
            let f = factor(&limits, k, true);
            let mut v = Values::new();
            v.insert(X(0), a).unwrap();
            v.insert(X(1), b).unwrap();
            check_jacobians_with(&f, &v, JacobianCheck { step: 1e-6, tolerance: 1e-4 }).map_err(|e| TestCaseError::fail(e.to_string()))?;
        }

        /// Inside every limit the factor is zero (a plan that respects them is not changed).
        #[test]
        fn zero_inside_the_limits(speed in 0.5f64..1.9, course in 0.0f64..std::f64::consts::TAU, k in 0usize..4) {
            let limits = VesselLimits { max_speed_mps: 2.0, min_speed_mps: 0.4, margin: 0.0, ..Default::default() };
            let v = Vector2::new(course.sin(), course.cos()) * speed;
            let a = Vector4::new(0.0, 0.0, v.x, v.y);
            let b = Vector4::new(4.0 * v.x, 4.0 * v.y, v.x, v.y);
            let f = factor(&limits, k, true);
            let mut values = Values::new();
            values.insert(X(0), a).unwrap();
            values.insert(X(1), b).unwrap();
            let mut e = vec![1.0; f.residual_dim()];
            f.evaluate(&values, &mut e, None).unwrap();
            prop_assert!(e.iter().all(|x| *x == 0.0), "{e:?}");
        }
    }

    #[test]
    fn the_acceleration_is_the_derivative_of_the_interpolated_velocity() {
        // a(τ) from the end values against central differences of the GP's velocity
        let prior = gp::Cv2::isotropic(1.0).unwrap();
        let dt = 3.0;
        let (a, b) = (Vector4::new(0.0, 0.0, 1.0, 2.0), Vector4::new(5.0, 3.0, -1.0, 0.5));
        let mut z = SMatrix::<f64, 8, 1>::zeros();
        z.fixed_rows_mut::<4>(0).copy_from(&a);
        z.fixed_rows_mut::<4>(4).copy_from(&b);
        let f3 = KinematicLimitFactor::new(X(0), X(1), dt, &[], true, &VesselLimits::default()).unwrap();
        let (a0, a1) = (f3.accel[0] * z, f3.accel[1] * z);
        for tau in [0.3, 1.0, 1.7, 2.6] {
            let v = |t: f64| prior.interpolator(dt, t).unwrap().interpolate(&a, &b).fixed_rows::<2>(2).into_owned();
            let numeric = (v(tau + 1e-5) - v(tau - 1e-5)) / 2e-5;
            let s = tau / dt;
            let exact = a0 * (1.0 - s) + a1 * s;
            assert!((numeric - exact).norm() < 1e-5, "τ {tau}: {numeric} vs {exact}");
        }
    }

    #[test]
    fn a_turn_at_speed_is_measured_as_a_yaw_rate() {
        // a quarter circle of radius 10 m at 2 m/s takes π·10/(2·2) s at ω = 0.2 rad/s
        let limits = VesselLimits {
            max_yaw_rate_dps: 5.0,
            max_speed_mps: 10.0,
            max_accel_mps2: 10.0,
            margin: 0.0,
            ..Default::default()
        };
        let f = factor(&limits, 3, false);
        let dt = 4.0;
        let omega: f64 = 0.2;
        let heading = omega * dt;
        let a = Vector4::new(0.0, 0.0, 0.0, 2.0);
        let b =
            Vector4::new(10.0 * (1.0 - heading.cos()), 10.0 * heading.sin(), 2.0 * heading.sin(), 2.0 * heading.cos());
        let mut values = Values::new();
        values.insert(X(0), a).unwrap();
        values.insert(X(1), b).unwrap();
        let mut e = vec![0.0; f.residual_dim()];
        f.evaluate(&values, &mut e, None).unwrap();
        // rows: speed at the 4 samples, the acceleration at both ends, the yaw rate at the 5
        // samples: on the GP's cubic through the ends of a 46° arc ω is within 6 % of the arc's
        for k in 0..5 {
            let measured = e[4 + 2 + k] + 5f64.to_radians();
            assert!((measured - omega).abs() < 0.06 * omega, "sample {k}: ω {measured}");
        }
        assert!(e[..4].iter().all(|x| *x == 0.0));
        // the centripetal acceleration v²/R = 0.4 m/s² is below the 10 m/s² limit
        assert_eq!((e[4], e[5]), (0.0, 0.0));
    }
}
