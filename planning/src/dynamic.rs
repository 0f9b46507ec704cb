//! The paper's dynamic-obstacle model (§3) and the dynamic-obstacle factor.
//!
//! A target vessel of AIS dimensions `A, B, C, D` gets the safe radius `R = ζ (A + B + C + D) / 2`
//! (eq. 12) and, in its own frame (across-track, along-track), the covariance
//! `diag(R², (η v + 1) a^(b v) R²)` (eq. 19): stretched along its course with its speed `v`. It is
//! rotated to the course and centred on the target (eq. 20, the paper's `f_crs_pos`). The risk at a
//! point is that Gaussian, by default scaled to 1 at its centre (so the factor's error is a number in
//! `[0, 1]` whose weight is the likelihood's sigma alone; [`Normalization::Density`] gives the paper's
//! unnormalised density instead).
//!
//! The paper does not publish `η`, `a`, `b`. The defaults `η = 0.2`, `a = 2`, `b = 0.15` make the
//! along-track standard deviation `σ(v) = R √((η v + 1) a^(b v))` convex in `v` (its growth per m/s
//! never fades, the point of the paper's Fig. 6): with `c = b ln(a) / 2`, `σ'' ≥ 0` for all `v ≥ 0`
//! exactly when `c ≥ (1/√2 − 1/2) η`, here `0.052 ≥ 0.041`. At 15 m/s the field reaches 4.4 R along
//! the track.
//!
//! Prediction: [`Prediction::Frozen`] keeps the field at the target's current position for the whole
//! plan (the paper); [`Prediction::ConstantVelocity`] centres it at the target's constant-velocity
//! position at the time of each support and interpolated state, optionally widening it by
//! `growth · t` (m per s of prediction, added in quadrature to both axes).

use factorgraph::Residual1;
use nalgebra::{Matrix2, SMatrix, Vector1, Vector2, Vector4};

use crate::Error;
use crate::obstacle::BodyCircle;

/// A course in degrees clockwise from north (0° moves +y, 90° moves +x) as a unit vector east/north.
///
/// ```
/// let v = planning::dynamic::course_to_unit(90.0);
/// assert!((v.x - 1.0).abs() < 1e-12 && v.y.abs() < 1e-12);
/// let sw = planning::dynamic::course_to_unit(225.0);
/// assert!(sw.x < 0.0 && sw.y < 0.0);
/// ```
pub fn course_to_unit(course_deg: f64) -> Vector2<f64> {
    let c = course_deg.to_radians();
    Vector2::new(c.sin(), c.cos())
}

/// The course (degrees clockwise from north, in `[0, 360)`) of a velocity east/north.
///
/// ```
/// assert!((planning::dynamic::velocity_to_course(-1.0, -1.0) - 225.0).abs() < 1e-12);
/// ```
pub fn velocity_to_course(ve: f64, vn: f64) -> f64 {
    ve.atan2(vn).to_degrees().rem_euclid(360.0)
}

/// A target's size: AIS reference-point distances or length and width (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TargetSize {
    /// AIS `A` (to bow), `B` (to stern), `C` (to port), `D` (to starboard).
    Ais {
        /// Metres from the reference point to the bow.
        a: f64,
        /// Metres from the reference point to the stern.
        b: f64,
        /// Metres from the reference point to port.
        c: f64,
        /// Metres from the reference point to starboard.
        d: f64,
    },
    /// Length and width.
    LengthWidth {
        /// Overall length, metres.
        length: f64,
        /// Beam, metres.
        width: f64,
    },
}

impl TargetSize {
    /// Length over all, `A + B` (metres).
    ///
    /// ```
    /// use planning::dynamic::TargetSize;
    /// assert_eq!(TargetSize::Ais { a: 4.0, b: 2.0, c: 1.0, d: 2.0 }.length(), 6.0);
    /// ```
    pub fn length(&self) -> f64 {
        match *self {
            TargetSize::Ais { a, b, .. } => a + b,
            TargetSize::LengthWidth { length, .. } => length,
        }
    }

    /// `A + B + C + D` (length plus width).
    pub fn length_plus_width(&self) -> f64 {
        match *self {
            TargetSize::Ais { a, b, c, d } => a + b + c + d,
            TargetSize::LengthWidth { length, width } => length + width,
        }
    }
}

/// A target vessel at the start of the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Position east/north, metres.
    pub position: Vector2<f64>,
    /// Speed over ground, m/s.
    pub speed_mps: f64,
    /// Course over ground, degrees clockwise from north.
    pub course_deg: f64,
    /// Size.
    pub size: TargetSize,
}

impl Target {
    /// Checks the numbers against [`limits`](crate::limits); the error names the field under
    /// `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), Error> {
        use crate::ranges::{self, check};
        let f = |n: &str| format!("{prefix}.{n}");
        check(&f("x_m"), self.position.x, ranges::COORDINATE_M, "m")?;
        check(&f("y_m"), self.position.y, ranges::COORDINATE_M, "m")?;
        check(&f("speed_mps"), self.speed_mps, ranges::SPEED_MPS, "m/s")?;
        check(&f("course_deg"), self.course_deg, (-3600.0, 3600.0), "°")?;
        let parts: Vec<(&str, f64)> = match self.size {
            TargetSize::Ais { a, b, c, d } => vec![("ais_a_m", a), ("ais_b_m", b), ("ais_c_m", c), ("ais_d_m", d)],
            TargetSize::LengthWidth { length, width } => vec![("length_m", length), ("width_m", width)],
        };
        for (name, v) in parts {
            check(&f(name), v, ranges::TARGET_DIMENSION_M, "m")?;
        }
        if self.size.length_plus_width() <= 0.0 {
            return Err(Error::invalid(f("size"), "the dimensions must not all be zero"));
        }
        Ok(())
    }

    /// Velocity east/north, m/s.
    pub fn velocity(&self) -> Vector2<f64> {
        course_to_unit(self.course_deg) * self.speed_mps
    }

    /// The constant-velocity position `t` seconds after the start.
    pub fn position_at(&self, t: f64) -> Vector2<f64> {
        self.position + self.velocity() * t
    }
}

/// How the risk is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalization {
    /// `exp(−½ dᵀ Σ⁻¹ d)`: 1 at the centre (default).
    #[default]
    UnitPeak,
    /// The paper's Gaussian density `exp(−½ dᵀ Σ⁻¹ d) / (2π √|Σ|)`.
    Density,
}

/// Where the field is during the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prediction {
    /// At the target's current position throughout (the paper).
    Frozen,
    /// At the target's constant-velocity position at each state's time, widened by `growth_mps · t`.
    ConstantVelocity {
        /// Growth of the position uncertainty per second of prediction, metres per second.
        growth_mps: f64,
    },
}

/// Parameters of the model. Defaults: ζ = 2, η = 0.2, A = 2, B = 0.15 (the paper's),
/// [`Normalization::UnitPeak`], **[`Prediction::ConstantVelocity`] without growth** (the paper's
/// is [`Prediction::Frozen`]: set it to reproduce the paper's tables), and no stretching with the
/// prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicModel {
    /// Safe-radius scale `ζ` (the paper uses 2).
    pub zeta: f64,
    /// Speed stretch `η`.
    pub eta: f64,
    /// Calibration base `a`.
    pub a: f64,
    /// Calibration exponent scale `b`.
    pub b: f64,
    /// Risk scaling.
    pub normalization: Normalization,
    /// Prediction mode.
    pub prediction: Prediction,
    /// Whether a constant-velocity prediction keeps the speed stretch of eq. (19). Off by default:
    /// the moving centre already carries the target's motion, and the symmetric stretch then counts
    /// it twice and reaches astern of the target, which pushes plans ahead of it (on the random
    /// suite it lengthened the median path by a tenth and doubled the median separation; see
    /// `examples/calibrate_sigma.rs`). The frozen field always has it (the paper).
    pub stretch_with_prediction: bool,
}

impl Default for DynamicModel {
    fn default() -> Self {
        DynamicModel {
            zeta: 2.0,
            eta: 0.2,
            a: 2.0,
            b: 0.15,
            normalization: Normalization::UnitPeak,
            prediction: Prediction::ConstantVelocity { growth_mps: 0.0 },
            stretch_with_prediction: false,
        }
    }
}

impl DynamicModel {
    /// The safe radius `R = ζ (A + B + C + D) / 2` (eq. 12).
    ///
    /// ```
    /// use planning::dynamic::{DynamicModel, Target, TargetSize};
    /// let t = Target { position: Default::default(), speed_mps: 0.0, course_deg: 0.0,
    ///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
    /// assert_eq!(DynamicModel::default().safe_radius(&t), 9.0);
    /// ```
    pub fn safe_radius(&self, target: &Target) -> f64 {
        self.zeta * target.size.length_plus_width() / 2.0
    }

    /// `target` grown so that its safe radius is `margin_m` larger (`margin_m / ζ` added to its
    /// length and to its width, or a quarter of `2 margin_m / ζ` to each AIS dimension): a planner
    /// that keeps the grown radius from the own ship's reference point keeps `R` from its hull when
    /// `margin_m` is the hull's half-diagonal.
    ///
    /// ```
    /// use planning::dynamic::{DynamicModel, Target, TargetSize};
    /// let m = DynamicModel::default();
    /// let t = Target { position: Default::default(), speed_mps: 3.0, course_deg: 0.0,
    ///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
    /// assert!((m.safe_radius(&m.grown(&t, 2.7)) - 11.7).abs() < 1e-12);
    /// let ais = Target { size: TargetSize::Ais { a: 4.0, b: 2.0, c: 1.0, d: 2.0 }, ..t };
    /// assert!((m.safe_radius(&m.grown(&ais, 2.7)) - 11.7).abs() < 1e-12);
    /// ```
    pub fn grown(&self, target: &Target, margin_m: f64) -> Target {
        let d = margin_m / self.zeta;
        let size = match target.size {
            TargetSize::LengthWidth { length, width } => {
                TargetSize::LengthWidth { length: length + d, width: width + d }
            }
            TargetSize::Ais { a, b, c, d: s } => {
                let q = d / 2.0;
                TargetSize::Ais { a: a + q, b: b + q, c: c + q, d: s + q }
            }
        };
        Target { size, ..*target }
    }

    /// Along-track variance factor `(η v + 1) a^(b v)` (eq. 19).
    pub fn stretch(&self, speed_mps: f64) -> f64 {
        (self.eta * speed_mps + 1.0) * self.a.powf(self.b * speed_mps)
    }

    /// Checks that `target`'s field under this model is representable: its safe radius at least a
    /// millimetre and its along-track standard deviation (after the speed stretch) within the
    /// coordinate range, so that every variance and its inverse are finite.
    ///
    /// ```
    /// use planning::dynamic::{DynamicModel, Target, TargetSize};
    /// let model = DynamicModel { a: 100.0, b: 10.0, ..Default::default() };
    /// let t = Target { position: Default::default(), speed_mps: 150.0, course_deg: 0.0,
    ///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
    /// assert!(model.validate_target(&t, "targets[0]").is_err()); // 100^1500: no finite field
    /// assert!(DynamicModel::default().validate_target(&t, "targets[0]").is_ok());
    /// ```
    pub fn validate_target(&self, target: &Target, prefix: &str) -> Result<(), Error> {
        let r = self.safe_radius(target);
        let sigma_along = r * self.stretch(target.speed_mps).sqrt();
        if !(r >= 1e-3 && sigma_along.is_finite() && sigma_along <= crate::ranges::COORDINATE_M.1) {
            return Err(Error::invalid(
                prefix,
                format!(
                    "its risk field has safe radius {r:e} m and along-track deviation {sigma_along:e} m \
                     (ζ, η, a, b with speed {} m/s): allowed are 1e-3 m to 1e7 m",
                    target.speed_mps
                ),
            ));
        }
        Ok(())
    }

    /// The risk field of `target` at time `t` seconds after the start (eq. 19–20).
    pub fn field(&self, target: &Target, t: f64) -> RiskField {
        let r = self.safe_radius(target);
        let (mut var_across, mut var_along) = (r * r, self.stretch(target.speed_mps) * r * r);
        let centre = match self.prediction {
            Prediction::Frozen => target.position,
            Prediction::ConstantVelocity { growth_mps } => {
                if !self.stretch_with_prediction {
                    var_along = r * r;
                }
                let g = growth_mps * t.max(0.0);
                var_across += g * g;
                var_along += g * g;
                target.position_at(t)
            }
        };
        let u = course_to_unit(target.course_deg); // along-track
        let w = Vector2::new(u.y, -u.x); // across-track, to starboard
        let cov = w * w.transpose() * var_across + u * u.transpose() * var_along;
        let info = w * w.transpose() / var_across + u * u.transpose() / var_along;
        let scale = match self.normalization {
            Normalization::UnitPeak => 1.0,
            Normalization::Density => 1.0 / (2.0 * std::f64::consts::PI * cov.determinant().sqrt()),
        };
        RiskField { centre, cov, info, scale }
    }
}

/// One rotated, translated Gaussian risk field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiskField {
    /// Centre, metres.
    pub centre: Vector2<f64>,
    /// Covariance in the world frame, m².
    pub cov: Matrix2<f64>,
    /// Its inverse.
    pub info: Matrix2<f64>,
    /// Value at the centre.
    pub scale: f64,
}

/// Mahalanobis distance beyond which a risk field is exactly zero: there it is below
/// `exp(−32) ≈ 1.3·10⁻¹⁴` of its peak, far below anything the optimiser can tell from zero, and
/// its rows then drop out of the normal equations (the paper's image matrix `M` is likewise finite).
pub const RISK_CUTOFF_SIGMAS: f64 = 8.0;

impl RiskField {
    /// The risk at `p` and its gradient (both zero beyond [`RISK_CUTOFF_SIGMAS`]).
    ///
    /// ```
    /// use nalgebra::{Matrix2, Vector2};
    /// use planning::dynamic::RiskField;
    /// let f = RiskField { centre: Vector2::zeros(), cov: Matrix2::identity(), info: Matrix2::identity(), scale: 1.0 };
    /// let (v, g) = f.value_and_gradient(&Vector2::new(1.0, 0.0));
    /// assert!((v - (-0.5f64).exp()).abs() < 1e-15 && (g.x + v).abs() < 1e-15);
    /// assert_eq!(f.value_and_gradient(&Vector2::new(8.5, 0.0)).0, 0.0); // beyond 8 σ
    /// ```
    pub fn value_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let d = p - self.centre;
        let id = self.info * d;
        let q = d.dot(&id);
        if q > RISK_CUTOFF_SIGMAS * RISK_CUTOFF_SIGMAS {
            return (0.0, Vector2::zeros());
        }
        let v = self.scale * (-0.5 * q).exp();
        (v, -id * v)
    }

    /// The risk on a grid (the paper's image matrix `M`): `cols × rows` cell centres from `origin`
    /// with spacing `cell`, row-major with rows along y.
    pub fn rasterize(&self, origin: Vector2<f64>, cell: f64, cols: usize, rows: usize) -> Vec<f64> {
        let mut m = Vec::with_capacity(rows * cols);
        for r in 0..rows {
            for c in 0..cols {
                m.push(self.value_and_gradient(&(origin + Vector2::new(c as f64, r as f64) * cell)).0);
            }
        }
        m
    }
}

/// The dynamic-obstacle residual of one hull circle at one state: the risk of a target's field
/// (for that state's time) at the circle's centre (eq. 21).
#[derive(Debug, Clone)]
pub struct DynamicObstacle {
    field: RiskField,
    circle: BodyCircle,
}

impl DynamicObstacle {
    /// The residual of `circle` against `field`.
    pub fn new(field: RiskField, circle: BodyCircle) -> DynamicObstacle {
        DynamicObstacle { field, circle }
    }
}

impl Residual1<1, 4> for DynamicObstacle {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let (c, jc) = self.circle.centre(x);
        let (v, g) = self.field.value_and_gradient(&c);
        if let Some(j) = j {
            *j = g.transpose() * jc;
        }
        Vector1::new(v)
    }
}
