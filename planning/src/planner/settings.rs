//! The planner's settings ([`PlannerSettings`]), with gpmp2's defaults and their checked ranges.

use factorgraph::LevenbergMarquardtParams;

use crate::Error;
use crate::dynamic::DynamicModel;

/// Planner settings. The defaults are gpmp2's batch planner with its LM setting and the paper's
/// lake problem, except where the table says otherwise:
///
/// | field | default | the paper / gpmp2 |
/// |---|---|---|
/// | `total_time_s` | 100 s | the lake problem |
/// | `intervals` | 20 | the lake problem |
/// | `interpolation_points` | 5 | gpmp2 |
/// | `qc` | 1 m²/s³ | gpmp2 |
/// | `boundary_sigma` | 1e-4 | gpmp2 |
/// | `obstacle_sigma` | 0.05 m | gpmp2 |
/// | `safety_distance_m` | 20 m | the lake problem |
/// | `dense_points_per_interval` | 20 | (the dense trajectory measured) |
/// | `dynamic_sigma` | 0.5 | the paper's likelihood weight |
/// | `dynamic` | [`DynamicModel::default`]: ζ = 2, η = 0.2, A = 2, B = 0.15, unit-peak Gaussians, **constant-velocity prediction** | the paper freezes each target at its current position ([`Prediction::Frozen`](crate::dynamic::Prediction::Frozen)) |
/// | `lm` | λ₀ = 100, λ ≤ 1e12, relative tolerance 1e-2, at most 50 iterations | gpmp2's (λ ≤ 1e5, GTSAM's bound) |
/// | `vessel` | `None` (a point that can do anything) | the same |
/// | `multi_start` | **true** (the homotopy set and the routes round the land compete) | false (one initial guess) |
/// | `free_arrival` | false (the goal held at the end time) | the same |
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// Duration of the trajectory, seconds.
    pub total_time_s: f64,
    /// Number of intervals between support states (`N`; there are `N + 1` states).
    pub intervals: usize,
    /// GP-interpolated obstacle factors per interval, at `τ_j = j Δt / (n + 1)`.
    pub interpolation_points: usize,
    /// Power-spectral density of the white-noise acceleration, `Qc = qc I` (m²/s³).
    pub qc: f64,
    /// Standard deviation of the start and goal priors (position m, velocity m/s).
    pub boundary_sigma: f64,
    /// Standard deviation of the static-obstacle likelihood (the paper's σ_obs), metres.
    pub obstacle_sigma: f64,
    /// Safety distance `ε` to land, metres.
    pub safety_distance_m: f64,
    /// Points per interval in the dense trajectory (the plan's output and its clearance checks).
    pub dense_points_per_interval: usize,
    /// Standard deviation of the dynamic-obstacle likelihood (the paper's "likelihood weight").
    pub dynamic_sigma: f64,
    /// The dynamic-obstacle model.
    pub dynamic: DynamicModel,
    /// The optimiser's parameters.
    pub lm: LevenbergMarquardtParams,
    /// The own vessel's limits, as hinge factors on every interval
    /// ([`KinematicLimitFactor`](crate::vessel::KinematicLimitFactor)); `None`: a point that can
    /// do anything (the paper, gpmp2).
    pub vessel: Option<crate::vessel::VesselLimits>,
    /// Plan without a warm start from a homotopy set of initial guesses as well as the planner's
    /// own, and keep the best ([`crate::homotopy`]); `false`: the paper's single initial guess.
    pub multi_start: bool,
    /// The goal's time is free ([`GoalLine`](super::GoalLine)): the plan ends on the line through the goal along
    /// the goal's velocity, at that velocity, at or before the goal, wherever the horizon's time
    /// takes it (a receding horizon's terminal state, so that a detour is flown within the
    /// vessel's speed instead of faster to arrive on time); a goal at rest is always held.
    /// `false`: the goal state is held exactly at the end time (the paper).
    pub free_arrival: bool,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            total_time_s: 100.0,
            intervals: 20,
            interpolation_points: 5,
            qc: 1.0,
            boundary_sigma: 1e-4,
            obstacle_sigma: 0.05,
            safety_distance_m: 20.0,
            dense_points_per_interval: 20,
            dynamic_sigma: 0.5,
            dynamic: DynamicModel::default(),
            lm: LevenbergMarquardtParams {
                common: factorgraph::OptimizerParams {
                    relative_error_tol: 1e-2,
                    max_iterations: 50,
                    ..Default::default()
                },
                // ten decades above the start (GTSAM: 1e-5 to 1e5): the vessel limits' stiff
                // rounds need a damped step far shorter than Gauss-Newton's; with 1e5, three
                // rejections ended most WAM-V replans at the warm start, plans at 5 m/s
                lambda_upper_bound: 1e12,
                lambda_initial: 100.0,
                ..Default::default()
            },
            vessel: None,
            multi_start: true,
            free_arrival: false,
        }
    }
}

impl PlannerSettings {
    /// Checks every number against [`limits`](crate::limits); the error names the setting, its
    /// value and the allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        use crate::ranges::{self, check, check_count, check_product};
        check("planner.total_time_s", self.total_time_s, ranges::TOTAL_TIME_S, "s")?;
        check("planner.qc", self.qc, ranges::QC, "m²/s³")?;
        check("planner.boundary_sigma", self.boundary_sigma, ranges::SIGMA, "")?;
        check("planner.obstacle_sigma", self.obstacle_sigma, ranges::SIGMA, "m")?;
        check("planner.dynamic_sigma", self.dynamic_sigma, ranges::SIGMA, "")?;
        check("planner.safety_distance_m", self.safety_distance_m, ranges::HULL_M, "m")?;
        let n = check_count("planner.intervals", self.intervals, ranges::INTERVALS)?;
        // the GP prior's information grows as 1/Δt³: a step shorter than a millisecond leaves the
        // factor graph's noise range
        check(
            "planner.total_time_s / planner.intervals (the time step)",
            self.total_time_s / n as f64,
            (1e-3, 1e5),
            "s",
        )?;
        let k = check_count("planner.interpolation_points", self.interpolation_points, ranges::INTERPOLATION_POINTS)?;
        let dense = check_count(
            "planner.dense_points_per_interval",
            self.dense_points_per_interval,
            ranges::DENSE_POINTS_PER_INTERVAL,
        )?;
        check_product("planner.intervals × (interpolation_points + 1)", n, k + 1, ranges::MAX_PLAN_STATES)?;
        check_product("planner.intervals × dense_points_per_interval", n, dense, ranges::MAX_PLAN_STATES)?;
        check_count("planner.lm_max_iterations", self.lm.common.max_iterations, ranges::LM_ITERATIONS)?;
        // the optimiser's own checks, under the scenario file's names
        self.lm.validate().map_err(|e| match e {
            factorgraph::Error::OutOfRange { what, value, allowed } => Error::invalid(
                what.replace("LevenbergMarquardtParams.", "planner.lm_"),
                format!("{} is outside the allowed range {allowed}", factorgraph::noise::number(value)),
            ),
            other => Error::Graph(other),
        })?;
        let d = &self.dynamic;
        check("dynamic_model.zeta", d.zeta, ranges::ZETA, "")?;
        check("dynamic_model.a", d.a, ranges::STRETCH_A, "")?;
        check("dynamic_model.eta", d.eta, ranges::STRETCH_RATE, "s/m")?;
        check("dynamic_model.b", d.b, ranges::STRETCH_RATE, "s/m")?;
        if let crate::dynamic::Prediction::ConstantVelocity { growth_mps } = d.prediction {
            check("dynamic_model.growth_mps", growth_mps, ranges::GROWTH_MPS, "m/s")?;
        }
        if let Some(v) = &self.vessel {
            v.validate("vessel")?;
        }
        Ok(())
    }
}

/// The longest interval a one-shot plan among targets resolves an encounter with, seconds: a hull
/// turns 45-150° in that time ([`PlannerSettings::resolving_encounters`]; a mission's default
/// horizon keeps its intervals shorter still, `sim::mission::MAX_INTERVAL_S`). Every short suite of
/// the README plans intervals of 3.75-9.2 s; a 15-minute situation in 40 intervals would plan each
/// in 22 s.
pub const ENCOUNTER_INTERVAL_S: f64 = 10.0;

impl PlannerSettings {
    /// These settings with intervals no longer than [`ENCOUNTER_INTERVAL_S`] when `problem` has
    /// targets (at most [`ranges::MAX_PLAN_STATES`](crate::ranges::MAX_PLAN_STATES) states);
    /// unchanged without targets, or when the intervals are short already: the default of one-shot
    /// `dgpmp2 plan` and `bench`.
    ///
    /// ```
    /// use planning::planner::{PlannerSettings, Problem};
    /// # use std::sync::Arc;
    /// # use nalgebra::{Vector2, Vector4};
    /// # use planning::dynamic::{Target, TargetSize};
    /// # let grid = planning::map::OccupancyGrid::from_shapes(Vector2::zeros(), 10.0, 100, 100, &[])?;
    /// # let target = Target { position: Vector2::new(500.0, 900.0), speed_mps: 5.0, course_deg: 180.0,
    /// #     size: TargetSize::LengthWidth { length: 20.0, width: 5.0 } };
    /// # let problem = Problem { sdf: Arc::new(planning::sdf::SignedDistanceField::from_grid(&grid)), body: Default::default(),
    /// #     start: Vector4::new(500.0, 10.0, 0.0, 1.0), goal: Vector4::new(500.0, 990.0, 0.0, 1.0), targets: vec![target] };
    /// let long = PlannerSettings { total_time_s: 900.0, intervals: 40, ..Default::default() };
    /// assert_eq!(long.resolving_encounters(&problem).intervals, 90); // 10 s each
    /// let short = PlannerSettings { total_time_s: 150.0, intervals: 40, ..Default::default() };
    /// assert_eq!(short.resolving_encounters(&problem).intervals, 40);
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn resolving_encounters(&self, problem: &super::Problem) -> PlannerSettings {
        let wanted = (self.total_time_s / ENCOUNTER_INTERVAL_S).ceil();
        if problem.targets.is_empty() || wanted.is_nan() || wanted <= self.intervals as f64 {
            return self.clone();
        }
        let most = crate::ranges::MAX_PLAN_STATES / (self.interpolation_points.max(self.dense_points_per_interval) + 1);
        PlannerSettings { intervals: (wanted as usize).min(most).max(self.intervals), ..self.clone() }
    }
}
