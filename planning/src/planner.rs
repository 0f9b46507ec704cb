//! The GPMP2 planner for a surface vessel (paper §2 and §6.2): GP prior between support states,
//! priors on the start and goal states, static-obstacle factors at every support state and
//! GP-interpolated ones between them, solved by Levenberg-Marquardt.

use std::sync::Arc;
use std::time::Instant;

use factorgraph::{
    Factor, Factor1, FactorGraph, Key, LevenbergMarquardt, LevenbergMarquardtParams, NoiseModel, PriorFactor, Values, X,
};
use gp::Cv2;
use nalgebra::{Vector2, Vector4};

use crate::Error;
use crate::dynamic::{DynamicModel, Target};
use crate::interval::{IntervalFactor, IntervalPoint};
use crate::obstacle::ShipBody;
use crate::sdf::SignedDistanceField;

/// Planner settings. The defaults are gpmp2's batch planner with its LM setting (`λ₀ = 100`, relative
/// tolerance `1e-2`, at most 50 iterations) and the paper's lake problem (T = 100 s, N = 20).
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
    /// The goal's time is free ([`GoalLine`]): the plan ends on the line through the goal along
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
        use crate::limits::{self, check, check_count, check_product};
        check("planner.total_time_s", self.total_time_s, limits::TOTAL_TIME_S, "s")?;
        check("planner.qc", self.qc, limits::QC, "m²/s³")?;
        check("planner.boundary_sigma", self.boundary_sigma, limits::SIGMA, "")?;
        check("planner.obstacle_sigma", self.obstacle_sigma, limits::SIGMA, "m")?;
        check("planner.dynamic_sigma", self.dynamic_sigma, limits::SIGMA, "")?;
        check("planner.safety_distance_m", self.safety_distance_m, limits::HULL_M, "m")?;
        let n = check_count("planner.intervals", self.intervals, limits::INTERVALS)?;
        // the GP prior's information grows as 1/Δt³: a step shorter than a millisecond leaves the
        // factor graph's noise range
        check(
            "planner.total_time_s / planner.intervals (the time step)",
            self.total_time_s / n as f64,
            (1e-3, 1e5),
            "s",
        )?;
        let k = check_count("planner.interpolation_points", self.interpolation_points, limits::INTERPOLATION_POINTS)?;
        let dense = check_count(
            "planner.dense_points_per_interval",
            self.dense_points_per_interval,
            limits::DENSE_POINTS_PER_INTERVAL,
        )?;
        check_product("planner.intervals × (interpolation_points + 1)", n, k + 1, limits::MAX_PLAN_STATES)?;
        check_product("planner.intervals × dense_points_per_interval", n, dense, limits::MAX_PLAN_STATES)?;
        check_count("planner.lm_max_iterations", self.lm.common.max_iterations, limits::LM_ITERATIONS)?;
        // the optimiser's own checks, under the scenario file's names
        self.lm.validate().map_err(|e| match e {
            factorgraph::Error::OutOfRange { what, value, allowed } => Error::invalid(
                what.replace("LevenbergMarquardtParams.", "planner.lm_"),
                format!("{} is outside the allowed range {allowed}", factorgraph::noise::number(value)),
            ),
            other => Error::Graph(other),
        })?;
        let d = &self.dynamic;
        check("dynamic_model.zeta", d.zeta, limits::ZETA, "")?;
        check("dynamic_model.a", d.a, limits::STRETCH_A, "")?;
        check("dynamic_model.eta", d.eta, limits::STRETCH_RATE, "s/m")?;
        check("dynamic_model.b", d.b, limits::STRETCH_RATE, "s/m")?;
        if let crate::dynamic::Prediction::ConstantVelocity { growth_mps } = d.prediction {
            check("dynamic_model.growth_mps", growth_mps, limits::GROWTH_MPS, "m/s")?;
        }
        if let Some(v) = &self.vessel {
            v.validate("vessel")?;
        }
        Ok(())
    }
}

/// One planning problem: the signed distance field of the map, the hull, start and goal states
/// `[x, y, vx, vy]` (m, m/s).
#[derive(Debug, Clone)]
pub struct Problem {
    /// The map's signed distance field (shared, never copied into factors).
    pub sdf: Arc<SignedDistanceField>,
    /// The own ship's hull.
    pub body: ShipBody,
    /// Start state.
    pub start: Vector4<f64>,
    /// Goal state.
    pub goal: Vector4<f64>,
    /// Target vessels at the start of the plan (constant velocity).
    pub targets: Vec<Target>,
}

impl Problem {
    /// Checks the start, goal, hull and targets against [`limits`](crate::limits) (and each
    /// target's field under `model`); the error names the field.
    pub fn validate(&self, model: &DynamicModel) -> Result<(), Error> {
        use crate::limits::{self, check};
        for (name, x) in [("start", &self.start), ("goal", &self.goal)] {
            check(&format!("{name}.x_m"), x[0], limits::COORDINATE_M, "m")?;
            check(&format!("{name}.y_m"), x[1], limits::COORDINATE_M, "m")?;
            let (lo, hi) = limits::SPEED_MPS;
            check(&format!("{name}.vx_mps"), x[2], (-hi, hi), "m/s")?;
            check(&format!("{name}.vy_mps"), x[3], (-hi, hi), "m/s")?;
            check(&format!("{name} speed"), x.fixed_rows::<2>(2).norm(), (lo, hi), "m/s")?;
        }
        if self.body.circles.is_empty() || self.body.circles.len() > 100 {
            return Err(Error::invalid("body", format!("{} hull circles: give 1 to 100", self.body.circles.len())));
        }
        let (lo, hi) = limits::HULL_M;
        for (i, c) in self.body.circles.iter().enumerate() {
            check(&format!("body[{i}].radius_m"), c.radius_m, limits::HULL_M, "m")?;
            check(&format!("body[{i}].forward_m"), c.forward_m, (lo - hi, hi), "m")?;
            check(&format!("body[{i}].left_m"), c.left_m, (lo - hi, hi), "m")?;
        }
        if self.targets.len() > limits::MAX_TARGETS {
            return Err(Error::invalid(
                "targets",
                format!("{} targets: the limit is {}", self.targets.len(), limits::MAX_TARGETS),
            ));
        }
        for (k, t) in self.targets.iter().enumerate() {
            let field = format!("targets[{k}]");
            t.validate(&field)?;
            model.validate_target(t, &field)?;
        }
        Ok(())
    }
}

/// Time spent in each phase, milliseconds (the paper's Table 9).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the signed distance field (done once per map, reported by whoever built it).
    pub sdf_ms: f64,
    /// Building the dynamic-obstacle fields of every target at every state's time.
    pub dynamic_model_ms: f64,
    /// Building the factor graph and the initial values (including the dynamic model).
    pub graph_ms: f64,
    /// Levenberg-Marquardt.
    pub optimize_ms: f64,
    /// Graph and optimisation and the dense trajectory.
    pub total_ms: f64,
}

/// A planned trajectory and what it measured.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Times of the support states, seconds from the start.
    pub support_times: Vec<f64>,
    /// The support states `[x, y, vx, vy]`.
    pub support: Vec<Vector4<f64>>,
    /// The dense trajectory by GP interpolation: `(t, state)`.
    pub dense: Vec<(f64, Vector4<f64>)>,
    /// Length of the dense path, metres.
    pub path_length_m: f64,
    /// Smallest signed distance from any hull circle's edge to land along the dense trajectory,
    /// metres (negative: a collision).
    pub min_clearance_m: f64,
    /// LM iterations.
    pub iterations: usize,
    /// Final error (GTSAM's convention).
    pub final_error: f64,
    /// Whether LM met a tolerance (not its iteration or lambda limit).
    pub converged: bool,
    /// Whether the symbolic factorisation of an earlier plan of the same shape was reused.
    pub reused_structure: bool,
    /// Per target, measured from the dense trajectory against the target's motion at the same times.
    pub targets: Vec<TargetReport>,
    /// What makes the plan unsafe to follow, measured from the dense trajectory (empty: none): it
    /// crosses land, or it comes inside a target's safe radius after being clear of it (a start
    /// already inside `R` is reported only if the plan closes in again), or it asks the vessel
    /// for more than its limits (by more than [`LIMIT_TOLERANCE`](crate::vessel::LIMIT_TOLERANCE)).
    /// See [`Plan::feasible`].
    pub infeasibilities: Vec<String>,
    /// How many stiffer rounds the vessel's limits took (0: the soft hinges held the plan, or no
    /// limits; [`LIMIT_ROUNDS`] at most): where [`Planner::plan_continuing`] from this plan
    /// starts them.
    pub limit_rounds: usize,
    /// Time per phase.
    pub timings: Timings,
}

impl Plan {
    /// Whether nothing in [`infeasibilities`](Plan::infeasibilities) was found.
    pub fn feasible(&self) -> bool {
        self.infeasibilities.is_empty()
    }

    /// Targets passed inside their safe radius, plus one if the plan touches land: what the
    /// multi-start ([`plan_multi_start`](Planner::plan_multi_start)) and D-GPMP2-COLREGs minimise
    /// first.
    pub fn violations(&self) -> usize {
        self.targets.iter().filter(|t| t.min_separation_m < t.safe_radius_m).count()
            + usize::from(self.min_clearance_m < 0.0)
    }
}

/// What makes a dense trajectory unsafe: land crossed (a hull circle's edge at negative clearance)
/// and every target whose safe radius it enters after being clear of it (or from the start, when
/// it starts clear). Each entry says what, where and when.
pub fn infeasibilities(
    dense: &[(f64, Vector4<f64>)],
    sdf: &SignedDistanceField,
    body: &ShipBody,
    targets: &[Target],
    model: &DynamicModel,
) -> Vec<String> {
    land_and_targets(worst_clearance(dense, sdf, body), dense, targets, model)
}

/// The dense state of least clearance to land: `(clearance m, t, state)` (`None` for no states).
fn worst_clearance(
    dense: &[(f64, Vector4<f64>)],
    sdf: &SignedDistanceField,
    body: &ShipBody,
) -> Option<(f64, f64, Vector4<f64>)> {
    dense.iter().map(|(t, x)| (min_clearance(sdf, body, std::iter::once(x)), *t, *x)).fold(None, |a, b| match a {
        Some(a) if a.0 <= b.0 => Some(a),
        _ => Some(b),
    })
}

/// [`infeasibilities`] given the dense trajectory's least clearance.
fn land_and_targets(
    worst: Option<(f64, f64, Vector4<f64>)>,
    dense: &[(f64, Vector4<f64>)],
    targets: &[Target],
    model: &DynamicModel,
) -> Vec<String> {
    let mut out = Vec::new();
    if let Some((d, t, x)) = worst.filter(|w| w.0 < 0.0) {
        out.push(format!("crosses land: {:.2} m into it at t = {t:.1} s near ({:.1}, {:.1})", -d, x[0], x[1]));
    }
    for (k, target) in targets.iter().enumerate() {
        let r = model.safe_radius(target);
        let mut clear = false;
        let mut inside: Option<(f64, f64)> = None; // (smallest separation, its time) once clear
        let v = target.velocity(); // once, not a sine and cosine per point
        for (t, x) in dense {
            let sep = (position(x) - (target.position + v * *t)).norm();
            if sep >= r {
                clear = true;
            } else if clear && inside.is_none_or(|w| sep < w.0) {
                inside = Some((sep, *t));
            }
        }
        if let Some((sep, t)) = inside {
            out.push(format!("inside the safe radius of target {k}: {sep:.2} m < R = {r:.2} m at t = {t:.1} s"));
        }
    }
    out
}

/// How close a plan came to one target, time-aligned: own position at `t` against the target's
/// constant-velocity position at `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetReport {
    /// The smallest distance between the own ship's reference point and the target's, metres.
    pub min_separation_m: f64,
    /// When it happened, seconds from the start.
    pub time_of_min_s: f64,
    /// The target's safe radius `R`, metres.
    pub safe_radius_m: f64,
    /// Whether the target's reported position is on land (a bad AIS fix or a vessel in a dock the
    /// map shows as land): planned against as given, and reported.
    pub on_land: bool,
}

/// The time-aligned closest approach of a dense trajectory to a constant-velocity target.
pub fn closest_approach(dense: &[(f64, Vector4<f64>)], target: &Target) -> (f64, f64) {
    let v = target.velocity(); // once, not a sine and cosine per point
    dense
        .iter()
        .map(|(t, x)| ((Vector2::new(x[0], x[1]) - (target.position + v * *t)).norm(), *t))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// The GPMP2 planner. It keeps its optimiser between calls, so re-planning a problem of the same
/// shape reuses the ordering and the symbolic factorisation.
///
/// ```
/// use std::sync::Arc;
/// use planning::map::OccupancyGrid;
/// use planning::planner::{Planner, PlannerSettings, Problem};
/// use planning::sdf::SignedDistanceField;
/// use nalgebra::{Vector2, Vector4};
/// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[])?;
/// let problem = Problem {
///     sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
///     body: Default::default(),
///     start: Vector4::new(20.0, 50.0, 0.0, 0.0),
///     goal: Vector4::new(80.0, 50.0, 0.0, 0.0),
///     targets: vec![],
/// };
/// let settings = PlannerSettings { total_time_s: 10.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() };
/// let plan = Planner::new(settings)?.plan(&problem, None)?;
/// assert!((plan.path_length_m - 60.0).abs() < 1e-6);
/// # Ok::<(), planning::Error>(())
/// ```
pub struct Planner {
    settings: PlannerSettings,
    prior: Cv2,
    lm: LevenbergMarquardt,
}

/// The goal of a plan with a free arrival time ([`PlannerSettings::free_arrival`]) as a residual of
/// the last state: its offset across the goal's velocity from the goal (`n · (p − g)`, `n` the unit
/// normal of the goal's velocity, `u` its direction), how far it ends beyond the goal
/// (`max(0, u · (p − g))`) and its velocity error (`v − v_g`). Short of the goal along the velocity
/// the position is free: the plan ends on the goal's line at or before the goal.
///
/// ```
/// use factorgraph::Residual1;
/// use nalgebra::Vector4;
/// use planning::planner::GoalLine;
/// let line = GoalLine::new(Vector4::new(0.0, 100.0, 0.0, 2.0)).unwrap(); // north through (0, 100) at 2 m/s
/// let short = line.residual(&Vector4::new(1.0, 80.0, 0.0, 2.0), None);
/// assert!((short[0].abs() - 1.0).abs() < 1e-12 && short[1] == 0.0); // 20 m short: free
/// let beyond = line.residual(&Vector4::new(0.0, 105.0, 0.0, 2.0), None);
/// assert!((beyond[1] - 5.0).abs() < 1e-12); // 5 m beyond the goal: not
/// assert!(GoalLine::new(Vector4::new(0.0, 100.0, 0.0, 0.0)).is_none()); // at rest: no line
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalLine {
    goal: Vector4<f64>,
    along: Vector2<f64>,
    normal: Vector2<f64>,
}

impl GoalLine {
    /// The line through `goal` along its velocity; `None` for a goal at rest (or a velocity that
    /// is not finite), which has no line.
    pub fn new(goal: Vector4<f64>) -> Option<GoalLine> {
        let v = Vector2::new(goal[2], goal[3]);
        let speed = v.norm();
        (speed > 1e-6 && speed.is_finite()).then(|| {
            let u = v / speed;
            GoalLine { goal, along: u, normal: Vector2::new(-u.y, u.x) }
        })
    }
}

impl factorgraph::Residual1<4, 4> for GoalLine {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut nalgebra::Matrix4<f64>>) -> Vector4<f64> {
        let d = x - self.goal;
        let beyond = self.along.x * d[0] + self.along.y * d[1];
        let (n, u) = (self.normal, if beyond > 0.0 { self.along } else { Vector2::zeros() });
        if let Some(j) = j {
            *j = nalgebra::Matrix4::new(n.x, n.y, 0.0, 0.0, u.x, u.y, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        }
        Vector4::new(n.x * d[0] + n.y * d[1], beyond.max(0.0), d[2], d[3])
    }
}

/// How many times a plan that still breaks the vessel's limits is solved again with them ten times
/// stiffer.
pub const LIMIT_ROUNDS: usize = 2;

/// Most Levenberg-Marquardt iterations of each stiffer round ([`LIMIT_ROUNDS`]), and of a plan begun
/// stiff from a receding-horizon caller's last plan ([`Planner::plan_continuing`]): such a round
/// corrects the plan it starts from, it does not solve the plan again (as a real-time iteration
/// scheme does a few iterations per sample). Uncapped (the planner's 50), a WAM-V replan took up to
/// 70 iterations (20 ms) for plans that hardly moved: on 400 random WAM-V encounters in closed loop,
/// 398 passes outside R and a p99 of 9.8 ms over every replan uncapped, 400 and 6.7 ms with the
/// stiffer rounds capped; the WAM-V Imazu cases' worst mission p99 12.1 ms uncapped, 8.7 ms with
/// the warm replans capped as well.
pub const LIMIT_ROUND_ITERATIONS: usize = 10;

/// One stiffer round's optimisation ([`LIMIT_ROUND_ITERATIONS`] at most).
fn optimize_capped(
    lm: &mut LevenbergMarquardt,
    graph: &FactorGraph,
    values: &Values,
) -> Result<factorgraph::Solution, Error> {
    let all = lm.params.common.max_iterations;
    lm.params.common.max_iterations = all.min(LIMIT_ROUND_ITERATIONS);
    let solution = lm.optimize(graph, values);
    lm.params.common.max_iterations = all;
    Ok(solution?)
}

/// The key of support state `i` in the planner's graph (`X(i)`), for factors added to a plan with
/// [`Planner::plan_with_factors`].
pub fn state_key(i: usize) -> Key {
    X(i as u64)
}

impl Planner {
    /// A planner with validated settings.
    pub fn new(settings: PlannerSettings) -> Result<Planner, Error> {
        settings.validate()?;
        let prior = Cv2::isotropic(settings.qc)?;
        let lm = LevenbergMarquardt::new(settings.lm);
        Ok(Planner { settings, prior, lm })
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// Changes the duration of the next plans (a receding horizon shrinks as the goal nears); the
    /// graph keeps its shape, so the optimiser's symbolic factorisation is still reused.
    pub fn set_total_time_s(&mut self, total_time_s: f64) -> Result<(), Error> {
        let settings = PlannerSettings { total_time_s, ..self.settings.clone() };
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// The factor graph of `problem`: priors on start and goal, GP priors, obstacle factors, and
    /// dynamic-obstacle factors for every target at every support and interpolated state.
    pub fn build_graph(&self, problem: &Problem) -> Result<FactorGraph, Error> {
        let mut g = self.build_graph_timed(problem)?.0;
        self.add_limit_factors(&mut g, 1.0)?;
        Ok(g)
    }

    /// The vessel's limits on every interval ([`KinematicLimitFactor`](crate::vessel::KinematicLimitFactor)),
    /// their sigmas times `stiffness` (none without [`PlannerSettings::vessel`]).
    fn add_limit_factors(&self, g: &mut FactorGraph, stiffness: f64) -> Result<(), Error> {
        let s = &self.settings;
        let Some(limits) = &s.vessel else { return Ok(()) };
        let limits = crate::vessel::VesselLimits {
            speed_sigma_mps: limits.speed_sigma_mps * stiffness,
            accel_sigma_mps2: limits.accel_sigma_mps2 * stiffness,
            yaw_rate_sigma_dps: limits.yaw_rate_sigma_dps * stiffness,
            ..*limits
        };
        let n = s.intervals;
        let dt = s.total_time_s / n as f64;
        let k = s.interpolation_points;
        let sampled = (1..=k)
            .map(|j| {
                let tau = j as f64 * dt / (k + 1) as f64;
                Ok((tau, self.prior.interpolator(dt, tau)?))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        for i in 0..n {
            let f = crate::vessel::KinematicLimitFactor::new(
                state_key(i),
                state_key(i + 1),
                dt,
                &sampled,
                i + 1 == n,
                &limits,
            )?;
            g.add(f)?;
        }
        Ok(())
    }

    fn build_graph_timed(&self, problem: &Problem) -> Result<(FactorGraph, f64), Error> {
        let s = &self.settings;
        problem.validate(&s.dynamic)?;
        let n = s.intervals;
        let dt = s.total_time_s / n as f64;
        let mut g = FactorGraph::new();
        let boundary = NoiseModel::isotropic(4, s.boundary_sigma)?;
        g.add(PriorFactor::new(state_key(0), problem.start, boundary.clone())?)?;
        match GoalLine::new(problem.goal).filter(|_| s.free_arrival) {
            Some(line) => g.add(Factor1::new([state_key(n)], NoiseModel::isotropic(4, s.boundary_sigma)?, line)?)?,
            None => g.add(PriorFactor::new(state_key(n), problem.goal, boundary)?)?,
        };
        let taus: Vec<f64> =
            (1..=s.interpolation_points).map(|j| j as f64 * dt / (s.interpolation_points + 1) as f64).collect();
        let interps = taus.iter().map(|&tau| self.prior.interpolator(dt, tau)).collect::<Result<Vec<_>, _>>()?;
        crate::limits::check_product(
            "planner states × targets (risk fields)",
            n * (taus.len() + 1) + 1,
            problem.targets.len(),
            crate::limits::MAX_RISK_FIELDS,
        )?;
        // every target's field at every support and interpolated time, in time order (the dynamic
        // model, timed as one phase)
        let td = Instant::now();
        let times = (0..=n).flat_map(|i| {
            let ti = i as f64 * dt;
            std::iter::once(ti).chain(taus.iter().map(move |tau| ti + tau).take(if i < n { taus.len() } else { 0 }))
        });
        let fields: Vec<_> = times.flat_map(|t| problem.targets.iter().map(move |tg| s.dynamic.field(tg, t))).collect();
        let dynamic_ms = td.elapsed().as_secs_f64() * 1e3;
        let nt = problem.targets.len();
        let at = |step: usize| &fields[step * nt..(step + 1) * nt];
        let keys: Vec<Key> = (0..=n).map(state_key).collect();
        let mut gp_priors = gp::chain_prior_factors(&keys, &self.prior, dt)?.into_iter();
        let mut points = Vec::with_capacity(taus.len() + 1);
        for i in 0..=n {
            // the support state, then (except after the last) the interpolated states up to x_{i+1}
            let step = i * (taus.len() + 1);
            points.clear();
            points.push(IntervalPoint { interpolator: None, fields: at(step) });
            let keys = if i < n && !interps.is_empty() {
                for (j, it) in interps.iter().enumerate() {
                    points.push(IntervalPoint { interpolator: Some(*it), fields: at(step + 1 + j) });
                }
                vec![state_key(i), state_key(i + 1)]
            } else {
                vec![state_key(i)]
            };
            let f = IntervalFactor::obstacles(
                keys,
                &points,
                problem.sdf.clone(),
                &problem.body,
                s.safety_distance_m,
                s.obstacle_sigma,
                s.dynamic_sigma,
            )?;
            if f.residual_dim() > 0 {
                g.add(f)?;
            }
            if let Some(prior) = gp_priors.next() {
                g.add(prior)?;
            }
        }
        Ok((g, dynamic_ms))
    }

    /// The straight line from start to goal at constant velocity `(goal − start) / T`.
    pub fn straight_line(&self, problem: &Problem) -> Vec<Vector4<f64>> {
        let n = self.settings.intervals;
        let (a, b) = (problem.start.fixed_rows::<2>(0), problem.goal.fixed_rows::<2>(0));
        let v = (b - a) / self.settings.total_time_s;
        (0..=n)
            .map(|i| {
                let p = a + (b - a) * (i as f64 / n as f64);
                Vector4::new(p.x, p.y, v.x, v.y)
            })
            .collect()
    }

    /// The initial guess: the straight line, bent to starboard when it would meet a target.
    ///
    /// A Gaussian risk has zero gradient at its centre, so a straight line that meets a target at
    /// the same time (a head-on or an exactly timed crossing) is a stationary point the optimiser
    /// cannot leave. When the straight line's time-aligned separation from a target (where the
    /// prediction mode puts it: moving, or frozen at its position) is below twice its safe radius, the interior states are displaced to starboard of the
    /// start–goal line by `2R · sin(π t / T)` (and the velocities by its derivative), the side
    /// COLREG rules 14 and 15 prefer; the optimiser then settles the actual passing distance.
    pub fn initial_guess(&self, problem: &Problem) -> Vec<Vector4<f64>> {
        let mut init = self.straight_line(problem);

        let n = self.settings.intervals;
        let total = self.settings.total_time_s;
        let dt = total / n as f64;
        let samples: Vec<(f64, Vector4<f64>)> = init.iter().enumerate().map(|(i, x)| (i as f64 * dt, *x)).collect();
        let amplitude = problem
            .targets
            .iter()
            .filter_map(|t| {
                let r = self.settings.dynamic.safe_radius(t);
                // Where the planner will see the target: a frozen field stays where it is.
                let seen = match self.settings.dynamic.prediction {
                    crate::dynamic::Prediction::Frozen => Target { speed_mps: 0.0, ..*t },
                    crate::dynamic::Prediction::ConstantVelocity { .. } => *t,
                };
                (closest_approach(&samples, &seen).0 < 2.0 * r).then_some(2.0 * r)
            })
            .fold(0.0, f64::max);
        let d = position(&problem.goal) - position(&problem.start);
        if amplitude == 0.0 || d.norm() == 0.0 {
            return init;
        }
        let starboard = Vector2::new(d.y, -d.x) / d.norm();
        for (i, x) in init.iter_mut().enumerate().take(n).skip(1) {
            let phase = std::f64::consts::PI * i as f64 / n as f64;
            let off = starboard * (amplitude * phase.sin());
            let dv = starboard * (amplitude * std::f64::consts::PI / total * phase.cos());
            *x += Vector4::new(off.x, off.y, dv.x, dv.y);
        }
        init
    }

    /// Plans from `problem.start` to `problem.goal`, from `warm_start` (support states of an earlier
    /// plan with the same number of intervals), else with `multi_start` and targets from every
    /// start of [`plan_multi_start`](Planner::plan_multi_start), else from
    /// [`initial_guess`](Planner::initial_guess).
    pub fn plan(&mut self, problem: &Problem, warm_start: Option<&[Vector4<f64>]>) -> Result<Plan, Error> {
        if warm_start.is_none() && self.settings.multi_start && !problem.targets.is_empty() {
            return Ok(self.plan_multi_start(problem)?.plan);
        }
        self.plan_with_factors(problem, warm_start, Vec::new())
    }

    /// The times of the support states, seconds from the start.
    pub fn support_times(&self) -> Vec<f64> {
        let dt = self.settings.total_time_s / self.settings.intervals as f64;
        (0..=self.settings.intervals).map(|i| i as f64 * dt).collect()
    }

    /// The GP interpolation between support states `Δt` apart to `τ` seconds after the first, for
    /// factors between support states.
    pub fn interpolator(&self, tau: f64) -> Result<gp::Interpolator<4>, Error> {
        let dt = self.settings.total_time_s / self.settings.intervals as f64;
        Ok(self.prior.interpolator(dt, tau)?)
    }

    /// [`plan`](Planner::plan) with `extra` factors on the support states ([`state_key`]) added to the
    /// graph: how other crates add their own costs (the COLREG factor).
    pub fn plan_with_factors(
        &mut self,
        problem: &Problem,
        warm_start: Option<&[Vector4<f64>]>,
        extra: Vec<Box<dyn Factor>>,
    ) -> Result<Plan, Error> {
        self.plan_from_round(problem, warm_start, extra, 0)
    }

    /// [`plan_with_factors`](Planner::plan_with_factors) from a warm start that is itself a plan
    /// whose vessel limits took `limit_rounds` stiffer rounds ([`Plan::limit_rounds`]; a
    /// receding-horizon caller's last plan; at most [`LIMIT_ROUNDS`] count): the limits start at
    /// that stiffness instead of soft.
    /// From soft, the optimiser would first leave the limits towards the soft optimum and the
    /// stiffer rounds pull the plan back: traced on a WAM-V mission, some 10 soft and 15 stiff
    /// iterations at every replan of a plan that hardly moved. Begun stiff, the plan takes at most
    /// [`LIMIT_ROUND_ITERATIONS`]. Without vessel limits, the same as
    /// [`plan_with_factors`](Planner::plan_with_factors).
    pub fn plan_continuing(
        &mut self,
        problem: &Problem,
        warm_start: &[Vector4<f64>],
        limit_rounds: usize,
        extra: Vec<Box<dyn Factor>>,
    ) -> Result<Plan, Error> {
        self.plan_from_round(problem, Some(warm_start), extra, limit_rounds)
    }

    /// The plan with the limits' stiffer rounds from `first_round` on (module docs of
    /// [`crate::vessel`]; round `k` has the hinges' sigmas times `0.1ᵏ`).
    fn plan_from_round(
        &mut self,
        problem: &Problem,
        warm_start: Option<&[Vector4<f64>]>,
        extra: Vec<Box<dyn Factor>>,
        first_round: usize,
    ) -> Result<Plan, Error> {
        let t0 = Instant::now(); // build_graph_timed validates the problem
        let n = self.settings.intervals;
        let (mut graph, dynamic_model_ms) = self.build_graph_timed(problem)?;
        for f in extra {
            graph.add_boxed(f)?;
        }
        let init = match warm_start {
            Some(w) if w.len() == n + 1 => w.to_vec(),
            Some(w) => {
                return Err(Error::invalid(
                    "warm_start",
                    format!("{} states for {} intervals (needs {})", w.len(), n, n + 1),
                ));
            }
            None => self.initial_guess(problem),
        };
        let mut values = Values::new();
        for (i, x) in init.iter().enumerate() {
            values.insert(state_key(i), *x)?;
        }
        let limits_from = graph.len();
        let mut limit_rounds = if self.settings.vessel.is_some() { first_round.min(LIMIT_ROUNDS) } else { 0 };
        let mut stiffness = 0.1f64.powi(limit_rounds as i32);
        self.add_limit_factors(&mut graph, stiffness)?;
        let graph_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        // begun stiff, the solve is a stiffer round of the plan it starts from: a correction
        let mut solution = match limit_rounds {
            0 => self.lm.optimize(&graph, &values)?,
            _ => optimize_capped(&mut self.lm, &graph, &values)?,
        };
        let dt = self.settings.total_time_s / n as f64;
        let support_of = |values: &Values| -> Result<Vec<Vector4<f64>>, Error> {
            Ok((0..=n).map(|i| values.get::<Vector4<f64>>(state_key(i)).copied()).collect::<Result<_, _>>()?)
        };
        let mut support = support_of(&solution.values)?;
        let mut dense = self.densify(&support, dt)?;
        // the limits are soft: while the plan still asks more of the vessel than it has, stiffen
        // them tenfold and solve again from where it is (the graph keeps its shape)
        // (a stiffer round that leaves the plan further beyond the limits is not kept)
        let mut iterations = solution.report.iterations;
        if let Some(limits) = &self.settings.vessel {
            let mut excess = crate::vessel::excess(&dense, limits);
            let first = limit_rounds;
            for round in first..LIMIT_ROUNDS {
                if excess == 0.0 {
                    break;
                }
                stiffness *= 0.1;
                graph.truncate(limits_from);
                self.add_limit_factors(&mut graph, stiffness)?;
                let stiffer = optimize_capped(&mut self.lm, &graph, &solution.values)?;
                iterations += stiffer.report.iterations;
                let s = support_of(&stiffer.values)?;
                let d = self.densify(&s, dt)?;
                let e = crate::vessel::excess(&d, limits);
                if e >= excess {
                    break;
                }
                (solution, support, dense, excess) = (stiffer, s, d, e);
                limit_rounds = round + 1;
            }
        }
        let optimize_ms = t1.elapsed().as_secs_f64() * 1e3;
        let path_length_m =
            dense.windows(2).map(|w| (w[1].1.fixed_rows::<2>(0) - w[0].1.fixed_rows::<2>(0)).norm()).sum();
        let worst = worst_clearance(&dense, &problem.sdf, &problem.body);
        let min_clearance_m = worst.map_or(f64::INFINITY, |w| w.0);
        let targets = problem
            .targets
            .iter()
            .map(|t| {
                let (min_separation_m, time_of_min_s) = closest_approach(&dense, t);
                TargetReport {
                    min_separation_m,
                    time_of_min_s,
                    safe_radius_m: self.settings.dynamic.safe_radius(t),
                    on_land: problem.sdf.value(&t.position) < 0.0,
                }
            })
            .collect();
        let mut infeasibilities = land_and_targets(worst, &dense, &problem.targets, &self.settings.dynamic);
        if let Some(limits) = &self.settings.vessel {
            infeasibilities.extend(crate::vessel::violations(&dense, limits, crate::vessel::LIMIT_TOLERANCE));
        }
        let r = solution.report;
        Ok(Plan {
            support_times: (0..=n).map(|i| i as f64 * dt).collect(),
            support,
            dense,
            path_length_m,
            min_clearance_m,
            iterations,
            final_error: r.final_error,
            converged: r.stop_reason.converged(),
            reused_structure: r.symbolic_reused,
            targets,
            infeasibilities,
            limit_rounds,
            timings: Timings {
                sdf_ms: 0.0,
                dynamic_model_ms,
                graph_ms,
                optimize_ms,
                total_ms: t0.elapsed().as_secs_f64() * 1e3,
            },
        })
    }

    /// The dense trajectory: `dense_points_per_interval` GP-interpolated states per interval, plus
    /// the final state.
    fn densify(&self, support: &[Vector4<f64>], dt: f64) -> Result<Vec<(f64, Vector4<f64>)>, Error> {
        let k = self.settings.dense_points_per_interval;
        let interps =
            (0..k).map(|j| self.prior.interpolator(dt, j as f64 * dt / k as f64)).collect::<Result<Vec<_>, _>>()?;
        let mut out = Vec::with_capacity(support.len() * k);
        for (i, w) in support.windows(2).enumerate() {
            for (j, it) in interps.iter().enumerate() {
                out.push(((i as f64 + j as f64 / k as f64) * dt, it.interpolate(&w[0], &w[1])));
            }
        }
        if let Some(last) = support.last() {
            out.push(((support.len() - 1) as f64 * dt, *last));
        }
        Ok(out)
    }
}

/// The smallest `d(centre) − r` over the hull circles at the given states (metres).
pub fn min_clearance<'a>(
    sdf: &SignedDistanceField,
    body: &ShipBody,
    states: impl Iterator<Item = &'a Vector4<f64>>,
) -> f64 {
    let mut best = f64::INFINITY;
    for x in states {
        for c in &body.circles {
            let (centre, _) = c.centre(x);
            best = best.min(sdf.value(&centre) - c.radius_m);
        }
    }
    best
}

/// `Vector2` of the position part of a state.
pub fn position(x: &Vector4<f64>) -> Vector2<f64> {
    Vector2::new(x[0], x[1])
}
