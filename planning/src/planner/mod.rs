//! The GPMP2 planner for a surface vessel (paper §2 and §6.2): GP prior between support states,
//! priors on the start and goal states, static-obstacle factors at every support state and
//! GP-interpolated ones between them, solved by Levenberg-Marquardt.
//!
//! In reading order:
//! - [`PlannerSettings`] (`settings`): gpmp2's defaults and the checked ranges;
//! - [`Problem`] (`problem`): map, hull, start, goal and targets;
//! - the graph (`graph`): [`Planner::build_graph`], [`state_key`], the free arrival's [`GoalLine`];
//! - the start (`guess`): [`Planner::straight_line`], [`Planner::initial_guess`];
//! - the solve (`solve`): one entry point, [`Planner::solve`] with a [`PlanRequest`] (warm start,
//!   extra factors, the vessel limits' first stiffness round); [`Planner::plan`] is its shorthand,
//!   with the multi-start of [`crate::homotopy`] when there is no warm start;
//! - several starts at once (`parallel`): [`plan_in_parallel`];
//! - the result (`plan`): [`Plan`] with its [`Timings`], [`TargetReport`]s and
//!   [`infeasibilities`].

use factorgraph::{Factor, LevenbergMarquardt};
use gp::Cv2;
use nalgebra::Vector4;

use crate::Error;

mod goal_line;
mod graph;
mod guess;
mod parallel;
mod plan;
mod problem;
mod settings;
mod solve;

pub use goal_line::GoalLine;
pub use graph::state_key;
pub use parallel::plan_in_parallel;
pub use plan::{Infeasibility, Plan, TargetReport, Timings, closest_approach, infeasibilities, min_clearance};
pub use problem::{Problem, position};
pub use settings::{ENCOUNTER_INTERVAL_S, PlannerSettings};
pub use solve::{LIMIT_ROUND_ITERATIONS, LIMIT_ROUNDS, STIFFENING};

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

/// What one plan is asked for ([`Planner::solve`]): where its optimisation starts, the factors it
/// adds, and how stiff the vessel's limits begin.
///
/// ```
/// use planning::planner::PlanRequest;
/// let fresh = PlanRequest::default(); // the planner's own guess, no extra factors, soft limits
/// assert!(fresh.warm_start.is_none() && fresh.extra_factors.is_empty() && fresh.limit_round == 0);
/// ```
#[derive(Default)]
pub struct PlanRequest<'a> {
    /// Support states to start from (`N + 1` of them: an earlier plan's, or a seed trajectory);
    /// `None`: [`Planner::initial_guess`].
    pub warm_start: Option<&'a [Vector4<f64>]>,
    /// Factors on the support states ([`state_key`]) added to the graph: how other crates add
    /// their own costs (the COLREG factors).
    pub extra_factors: Vec<Box<dyn Factor>>,
    /// The vessel limits begin at this stiffer round ([`Plan::limit_rounds`] of the plan the warm
    /// start came from; at most [`LIMIT_ROUNDS`] count; 0: soft). From soft, the optimiser would
    /// first leave the limits towards the soft optimum and the stiffer rounds pull the plan back
    /// (traced on a WAM-V mission: some 10 soft and 15 stiff iterations at every replan of a plan
    /// that hardly moved); begun stiff, the plan is a correction of at most
    /// [`LIMIT_ROUND_ITERATIONS`]. Without vessel limits it changes nothing.
    pub limit_round: usize,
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

    /// Plans `problem` as `request` asks (the one entry point; [`PlanRequest`]).
    pub fn solve(&mut self, problem: &Problem, request: PlanRequest<'_>) -> Result<Plan, Error> {
        self.solve_request(problem, request)
    }

    /// Plans from `problem.start` to `problem.goal`, from `warm_start` (support states of an earlier
    /// plan with the same number of intervals), else with `multi_start` from every start of
    /// [`plan_multi_start`](Planner::plan_multi_start) (the planner's own guess first, kept when
    /// its plan is clear of land and targets; else the homotopy set around the targets and the
    /// routes through the water), else from [`initial_guess`](Planner::initial_guess).
    pub fn plan(&mut self, problem: &Problem, warm_start: Option<&[Vector4<f64>]>) -> Result<Plan, Error> {
        if warm_start.is_none() && self.settings.multi_start {
            return Ok(self.plan_multi_start(problem)?.plan);
        }
        self.solve(problem, PlanRequest { warm_start, ..Default::default() })
    }

    /// [`solve`](Planner::solve) with a warm start and extra factors.
    #[deprecated(since = "0.1.0", note = "use `solve` with a `PlanRequest`")]
    pub fn plan_with_factors(
        &mut self,
        problem: &Problem,
        warm_start: Option<&[Vector4<f64>]>,
        extra_factors: Vec<Box<dyn Factor>>,
    ) -> Result<Plan, Error> {
        self.solve(problem, PlanRequest { warm_start, extra_factors, limit_round: 0 })
    }

    /// [`solve`](Planner::solve) from a warm start with the limits begun at `limit_rounds`.
    #[deprecated(since = "0.1.0", note = "use `solve` with a `PlanRequest`")]
    pub fn plan_continuing(
        &mut self,
        problem: &Problem,
        warm_start: &[Vector4<f64>],
        limit_rounds: usize,
        extra_factors: Vec<Box<dyn Factor>>,
    ) -> Result<Plan, Error> {
        self.solve(problem, PlanRequest { warm_start: Some(warm_start), extra_factors, limit_round: limit_rounds })
    }
}
