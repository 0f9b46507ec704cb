//! D-GPMP2-COLREGs (paper §4, Algorithm 2): classify each target, draw an intermediate waypoint at a
//! random angle `ψ` inside the feasible region of the encounter (paper Fig. 11), plan from the
//! trajectory through it, and keep the best of several seeds; beyond the paper, COLREG factors
//! ([`crate::factor`]) hold the plan on the permitted side.
//!
//! Feasible regions, as angles from the route (start to goal), positive to starboard:
//! - head-on: starboard, `ψ ∈ [ψ_min, ψ_max]` (default 30° to 50°: rule 8 wants an apparent alteration, the
//!   checker 30°); the target to be passed on its
//!   port side;
//! - crossing, giving way: starboard, and the waypoint moved astern of the target if it falls ahead;
//! - overtaking: either side (the side drawn with the angle); rule 13 names no side, so no side
//!   factor: the dynamic-obstacle factor keeps us clear;
//! - standing on (crossing from port, being overtaken): rule 17(a) first — course and speed held
//!   (a soft factor on the velocity) until the range is down to the checker's hold range (the
//!   give-way vessel's early range, or the range our own action needs: [`CheckerParams::hold_range_m`]),
//!   unless we give way to another target; then, since a
//!   target at constant velocity never gives way, we act as rule 17(b) requires, to starboard
//!   (17(c): never to port for a target on the port side), with no side factor;
//! - no risk: no waypoint.
//!
//! A one-shot plan classifies each target where its risk first arises along the straight line
//! ([`ColregPlanner::classify`]): at the start of a 15-minute situation most targets are beyond the
//! classifier's windows, and the checker judges them when they come in. A give-way seed then holds
//! the route's course and speed until that onset (or another target's), so that the encounter the
//! checker sees is the one the situation had, and turns no earlier.
//!
//! The waypoint is the straight line's point at the encounter time (the TCPA of the most urgent
//! target we give way to, kept within 20–80 % of the plan), displaced sideways by `offset_factor · R`
//! (default 4 R; for crossing, moved astern of the target if it falls ahead). The initial trajectory
//! follows the route, turns off it at angle `ψ` so as to reach the waypoint (from the start if the
//! leg is longer than the way to it; giving way, no later than when the straight line comes within
//! the checker's early range plus R of the target; standing on, no earlier than the end of the hold),
//! and runs on to the goal, at constant speed. The angle is the
//! alteration the navigator sees (rule 8: apparent, so 30° to 50° by default); the turning point
//! makes it early enough for the leg, not from the start of a long approach. `k` seeds are planned
//! in parallel (rayon); the plan kept is the compliant one (judged by [`crate::checker`]) of least
//! final error, or if none complies, the one with the fewest targets passed inside R, then of least
//! final error.
//!
//! A receding-horizon caller warm-starts the kept seed from its own last plan ([`WarmStart`]),
//! with the vessel's limits at their stiffest from the start
//! ([`PlanRequest::limit_round`](planning::planner::PlanRequest::limit_round)): from soft, each replan left the limits and the stiffer rounds
//! pulled it back (some 25 iterations for a plan that hardly moved). `sim::mission` plans the
//! seed afresh instead when an encounter begins or ends, which such a start would hold from its
//! new alteration (what both cost and saved: docs/DESIGN.md, "Measured choices").

use std::sync::{Arc, Mutex};

use nalgebra::{Vector2, Vector4};
use planning::dynamic::Target;
use planning::fairway::Fairway;
use planning::planner::{Plan, Planner, PlannerSettings, Problem, position};
use planning::route::Route;

use crate::Error;
use crate::checker::{CheckerParams, Report};
use crate::encounter::{Encounter, Geometry, OwnShip, Tracked, classify_biased};
use crate::factor::Rule;

mod attempt;
mod emergency;
mod rules;

/// [`ColregPlanner::classify`] looks for the onset of a risk along the straight line every this
/// many seconds.
pub const ONSET_STEP_S: f64 = 1.0;

/// Settings of D-GPMP2-COLREGs on top of the planner's. Defaults:
///
/// | field | default | the paper |
/// |---|---|---|
/// | `checker` | [`CheckerParams::default`] | (the checker is this crate's) |
/// | `seeds`, `seed` | 4 seeds from 0 | k seeds |
/// | `psi_range_deg` | 30° to 50° (an apparent alteration) | a feasible region per encounter |
/// | `use_factor` | **true** (the COLREG factors hold the side) | false: initialisation only |
/// | `factor_sigma_m`, `margin_factor`, `window_factor` | 1 m, 1 R, 3 R | — |
/// | `offset_factor` | 4 R | — |
/// | `alteration_sigma_mps` | 0.05 m/s | — |
/// | `emergency`, `emergency_fraction`, `emergency_within_s` | **on**, any pass inside R, at any time | no emergency plan |
#[derive(Debug, Clone, PartialEq)]
pub struct ColregSettings {
    /// Classification and compliance thresholds.
    pub checker: CheckerParams,
    /// Seeds planned (`k`), at least 1.
    pub seeds: usize,
    /// The first seed; seeds `seed .. seed + k` are used.
    pub seed: u64,
    /// Smallest and largest waypoint angle from the route for a give-way encounter, degrees.
    pub psi_range_deg: (f64, f64),
    /// Whether to add the COLREG factors (off: the paper's initialisation-only variant).
    pub use_factor: bool,
    /// Sigma of the COLREG factor's residual (metres of violation).
    pub factor_sigma_m: f64,
    /// The factor's margin, in safe radii of the target.
    pub margin_factor: f64,
    /// The factor's window length, in safe radii of the target.
    pub window_factor: f64,
    /// The waypoint's sideways offset from the route, in safe radii of the target.
    pub offset_factor: f64,
    /// Sigma of the apparent-alteration residual along the avoidance leg, m/s.
    pub alteration_sigma_mps: f64,
    /// When no seed keeps every target outside `emergency_fraction` of R (and off land), also plan
    /// plain multi-start D-GPMP2 and keep it if it keeps off land, then clearer: rule 2(b) (departure from the rules to
    /// avoid immediate danger) and 17(b) (the stand-on vessel's action that best aids to avoid
    /// collision), as SB-MPC lets its collision cost outweigh its COLREG cost.
    pub emergency: bool,
    /// The emergency plan is sought when the kept seed passes a target closer than this fraction
    /// of its R (or touches land), in (0, 1] (default 1: any pass inside R).
    pub emergency_fraction: f64,
    /// ... and only for a pass that comes within this many seconds (default: at any time, for a
    /// plan flown as it is; a receding-horizon caller sets [`REPLANNING_EMERGENCY_WITHIN_S`]).
    pub emergency_within_s: f64,
}

impl Default for ColregSettings {
    fn default() -> Self {
        ColregSettings {
            checker: CheckerParams::default(),
            seeds: 4,
            seed: 0,
            psi_range_deg: (30.0, 50.0),
            use_factor: true,
            factor_sigma_m: 1.0,
            margin_factor: 1.0,
            window_factor: 3.0,
            offset_factor: 4.0,
            alteration_sigma_mps: 0.05,
            emergency: true,
            emergency_fraction: 1.0,
            emergency_within_s: f64::INFINITY,
        }
    }
}

/// [`ColregSettings::emergency_within_s`] for a planner that replans (`sim::mission`): only a pass
/// inside R within 40 s is an immediate danger (rule 2(b)); a later one the next replans can still
/// mend by the rules (measured: docs/DESIGN.md, "Measured choices").
pub const REPLANNING_EMERGENCY_WITHIN_S: f64 = 40.0;

/// While an emergency is held ([`WarmStart::hold_emergency`]), the rules' plan must keep this
/// many R from every target to be flown again (entering needs a pass inside
/// [`ColregSettings::emergency_fraction`] R).
pub const EMERGENCY_RELEASE_RATIO: f64 = 1.2;

/// While an emergency is held and a target passes within this many seconds closer than twice its
/// R, the emergency plan is flown on unless the rules' plan does strictly better: a manoeuvre is
/// not changed for another one as the ships close (rule 8(d)).
pub const EMERGENCY_COMMIT_S: f64 = 15.0;

/// Most seeds one plan tries (each is a whole optimisation; 64 take about a second).
pub const MAX_SEEDS: usize = 64;

impl ColregSettings {
    /// Checks the numbers; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        if !(1..=MAX_SEEDS).contains(&self.seeds) {
            return Err(Error::invalid(
                "colregs.seeds (--seeds)",
                format!("{} is outside the allowed range [1, {MAX_SEEDS}]", self.seeds),
            ));
        }
        let (lo, hi) = self.psi_range_deg;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi && hi < 90.0) {
            return Err(Error::invalid(
                "colregs.psi_range_deg",
                format!("needs 0 <= min <= max < 90, got ({lo}, {hi})"),
            ));
        }
        if !(self.emergency_fraction > 0.0 && self.emergency_fraction <= 1.0) {
            return Err(Error::invalid(
                "colregs.emergency_fraction",
                format!("{} is outside the allowed range (0, 1]", self.emergency_fraction),
            ));
        }
        if self.emergency_within_s.is_nan() || self.emergency_within_s <= 0.0 {
            return Err(Error::invalid(
                "colregs.emergency_within_s",
                format!("must be positive (infinite: any time), got {}", self.emergency_within_s),
            ));
        }
        for (field, v) in [
            ("colregs.factor_sigma_m", self.factor_sigma_m),
            ("colregs.margin_factor", self.margin_factor),
            ("colregs.window_factor", self.window_factor),
            ("colregs.offset_factor", self.offset_factor),
            ("colregs.alteration_sigma_mps", self.alteration_sigma_mps),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(field, format!("must be positive and finite, got {v}")));
            }
        }
        Ok(())
    }
}

/// One seed's attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its seed.
    pub seed: u64,
    /// The waypoint angle drawn, degrees from the route (positive to starboard; 0 without waypoint).
    pub psi_deg: f64,
    /// The checker's verdict.
    pub compliant: bool,
    /// The checker's score.
    pub score: f64,
    /// LM's final error.
    pub final_error: f64,
}

/// The plan kept, its verdict, and every candidate.
#[derive(Debug, Clone)]
pub struct ColregPlan {
    /// The plan kept.
    pub plan: Plan,
    /// The checker's report on it.
    pub report: Report,
    /// The encounter of each target (at the start, or as given to
    /// [`plan_with`](ColregPlanner::plan_with)).
    pub encounters: Vec<Encounter>,
    /// Every seed's attempt, in seed order; `chosen` indexes it.
    pub candidates: Vec<Candidate>,
    /// The kept candidate.
    pub chosen: usize,
    /// The initial trajectory of the kept candidate (support states).
    pub initial: Vec<Vector4<f64>>,
    /// The plan is plain D-GPMP2's, taken because no seed kept clear
    /// ([`ColregSettings::emergency`]); `initial` is then the kept seed's.
    pub emergency: bool,
    /// The kept seed's optimised support states (those of `plan` unless it is an emergency plan):
    /// the next replan's [`WarmStart::seed`].
    pub seed_support: Vec<Vector4<f64>>,
    /// With `emergency`, the targets (indices into the problem's) the rules' plan passed
    /// dangerously close: a receding-horizon caller holds the emergency until they are past
    /// ([`WarmStart::hold_emergency`]).
    pub endangering: Vec<usize>,
}

/// Support states from a receding-horizon caller's previous plans, resampled at this plan's support
/// times (one per interval end; others are ignored).
#[derive(Debug, Clone, Copy, Default)]
pub struct WarmStart<'a> {
    /// The kept seed's own last plan ([`ColregPlan::seed_support`]): its optimisation starts there
    /// instead of at the seed trajectory, with the vessel's limits at their stiffest (module docs;
    /// used only when one seed is planned).
    pub seed: Option<&'a [Vector4<f64>]>,
    /// The plan being flown: the emergency plan's first start (planned beside the seeds while
    /// [`hold_emergency`](Self::hold_emergency)).
    pub flown: Option<&'a [Vector4<f64>]>,
    /// An emergency taken earlier is not over (its targets not yet past): the rules' plan is
    /// flown again only if it keeps every target [`EMERGENCY_RELEASE_RATIO`] R clear, as a
    /// manoeuvre to avoid collision (rule 17(b)) is not given up halfway for a rules' plan that
    /// only just keeps R (flipping between the two at every replan ran the WAM-V into a vessel
    /// overtaking it), and not at all near a pass ([`EMERGENCY_COMMIT_S`]).
    pub hold_emergency: bool,
    /// The route round the land this plan flies, from the problem's start to its goal (a
    /// mission's piece of its route): with no target to act for, the plan starts along it (not
    /// the straight line). Without one, a plan whose straight line comes closer to land than the
    /// safety distance starts along the shortest route through the water
    /// ([`Planner::land_route`]).
    pub route: Option<&'a Route>,
}

/// The D-GPMP2-COLREGs planner.
///
/// ```
/// use std::sync::Arc;
/// use colregs::planner::{ColregPlanner, ColregSettings};
/// use nalgebra::{Vector2, Vector4};
/// use planning::dynamic::{Target, TargetSize};
/// use planning::map::OccupancyGrid;
/// use planning::planner::{PlannerSettings, Problem};
/// use planning::sdf::SignedDistanceField;
/// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[])?;
/// let problem = Problem {
///     sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
///     body: Default::default(),
///     start: Vector4::new(50.0, 20.0, 0.0, 0.0),
///     goal: Vector4::new(50.0, 90.0, 0.0, 0.0),
///     targets: vec![Target { position: Vector2::new(50.0, 70.0), speed_mps: 3.0, course_deg: 180.0,
///                            size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } }],
/// };
/// let settings = PlannerSettings { total_time_s: 35.0, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..Default::default() };
/// let out = ColregPlanner::new(settings, ColregSettings::default())?.plan(&problem)?;
/// assert_eq!(out.encounters[0].name(), "head_on");
/// assert!(out.report.compliant, "{:?}", out.report);
/// # Ok::<(), colregs::Error>(())
/// ```
pub struct ColregPlanner {
    settings: PlannerSettings,
    colregs: ColregSettings,
    /// The planner of the seeds planned on the calling thread: kept between plans, so a
    /// receding-horizon caller's replans reuse its symbolic factorisation.
    planner: Mutex<Planner>,
    /// The chart's narrow channels, traffic lanes and separation zones (rules 9, 10).
    fairways: Vec<Arc<Fairway>>,
}

/// One seed's attempt: its candidate, its plan, the checker's report and the seed trajectory.
struct Attempt {
    candidate: Candidate,
    plan: Plan,
    report: Report,
    initial: Vec<Vector4<f64>>,
}

/// What the waypoint and the factors must do about one target.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Duty {
    None,
    Starboard(Rule),
    EitherSide,
    StandOn,
}

impl Duty {
    /// The duty an encounter gives.
    fn of(encounter: Encounter) -> Duty {
        match encounter {
            Encounter::HeadOn => Duty::Starboard(Rule::PassOnSide { side: 1.0 }),
            Encounter::CrossingGiveWay => Duty::Starboard(Rule::PassAstern),
            Encounter::Overtaking => Duty::EitherSide,
            Encounter::CrossingStandOn | Encounter::BeingOvertaken => Duty::StandOn,
            Encounter::NoRisk => Duty::None,
        }
    }
}

/// The target the seeds act for: the most urgent (least positive TCPA) we give way to; with none,
/// the most urgent we stand on for (a target that should give way never does at constant velocity,
/// so a stand-on vessel acts too once it has held on: rule 17(b), to starboard: 17(c)).
fn most_urgent(problem: &Problem, own: &OwnShip, duties: &[Duty]) -> Option<usize> {
    let tcpa = |k: usize| Geometry::new(own, &problem.targets[k]).tcpa_s;
    let most_urgent = |pick: &dyn Fn(Duty) -> bool| {
        (0..problem.targets.len())
            .filter(|&k| pick(duties[k]) && tcpa(k) > 0.0)
            .min_by(|&a, &b| tcpa(a).total_cmp(&tcpa(b)))
    };
    most_urgent(&|d| matches!(d, Duty::Starboard(_) | Duty::EitherSide))
        .or_else(|| most_urgent(&|d| d == Duty::StandOn))
}

/// The attempt kept: compliant first, then the fewest targets passed inside R, then the least cost.
fn best_attempt(attempts: &[Attempt]) -> usize {
    let unsafe_count = |r: &Report| r.verdicts.iter().filter(|v| v.cpa_m < v.safe_radius_m).count();
    (0..attempts.len())
        .min_by(|&a, &b| {
            let (a, b) = (&attempts[a], &attempts[b]);
            b.candidate
                .compliant
                .cmp(&a.candidate.compliant)
                .then(unsafe_count(&a.report).cmp(&unsafe_count(&b.report)))
                .then(a.candidate.final_error.total_cmp(&b.candidate.final_error))
        })
        .unwrap_or(0)
}

impl ColregPlanner {
    /// A planner with validated settings.
    pub fn new(settings: PlannerSettings, colregs: ColregSettings) -> Result<ColregPlanner, Error> {
        colregs.validate()?;
        let planner = Mutex::new(Planner::new(settings.clone())?);
        Ok(ColregPlanner { settings, colregs, planner, fairways: Vec::new() })
    }

    /// The planner that also keeps rules 9 and 10 in `fairways` (a chart's narrow channels, traffic
    /// lanes and separation zones: [`crate::fairway`]).
    pub fn with_fairways(mut self, fairways: &[Fairway]) -> ColregPlanner {
        self.fairways = fairways.iter().cloned().map(Arc::new).collect();
        self
    }

    /// The fairways it keeps the rules in.
    pub fn fairways(&self) -> impl Iterator<Item = &Fairway> {
        self.fairways.iter().map(|f| f.as_ref())
    }

    /// Plans next with `settings` and `colregs` (checked): a receding-horizon caller's next
    /// replan. The planner is kept (and with it its symbolic factorisation) when only the
    /// horizon changes.
    ///
    /// ```
    /// use colregs::planner::{ColregPlanner, ColregSettings};
    /// use planning::planner::PlannerSettings;
    /// let mut planner = ColregPlanner::new(PlannerSettings::default(), ColregSettings::default())?;
    /// planner.reconfigure(PlannerSettings { total_time_s: 60.0, ..Default::default() }, ColregSettings { seeds: 1, ..Default::default() })?;
    /// assert_eq!(planner.settings().total_time_s, 60.0);
    /// assert!(planner.reconfigure(PlannerSettings { total_time_s: -1.0, ..Default::default() }, ColregSettings::default()).is_err());
    /// # Ok::<(), colregs::Error>(())
    /// ```
    pub fn reconfigure(&mut self, settings: PlannerSettings, colregs: ColregSettings) -> Result<(), Error> {
        colregs.validate()?;
        let planner = self.planner.get_mut().map_err(|_| Error::invalid("planner", "poisoned by a panic"))?;
        let same_but_horizon = PlannerSettings { total_time_s: settings.total_time_s, ..planner.settings().clone() };
        if same_but_horizon == settings {
            planner.set_total_time_s(settings.total_time_s)?;
        } else {
            *planner = Planner::new(settings.clone())?;
        }
        (self.settings, self.colregs) = (settings, colregs);
        Ok(())
    }

    /// The planner's settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// The own ship at the start ([`own_at_start`]).
    pub fn own_at_start(&self, problem: &Problem) -> OwnShip {
        own_at_start(problem, self.settings.total_time_s)
    }

    /// The encounter of each target: at the start (arising now, at the present range), or for a
    /// target not yet a risk, where the risk first arises along the straight line to the goal
    /// flown at constant speed within the plan's time, with the range and our course then (a
    /// one-shot plan of a long situation meets targets that are beyond the classifier's time and
    /// distance windows at its start, and is judged when they come into them). A stand-on
    /// encounter is excused from holding on when we give way to another target.
    pub fn classify(&self, problem: &Problem) -> Vec<Tracked> {
        let own = self.own_at_start(problem);
        let (params, total) = (&self.colregs.checker.classifier, self.settings.total_time_s);
        let route = (position(&problem.goal) - position(&problem.start)) / total;
        let steps = (total / ONSET_STEP_S).ceil().max(1.0) as usize;
        let mut tracked: Vec<Tracked> = problem
            .targets
            .iter()
            .map(|t| {
                let r = self.settings.dynamic.safe_radius(t);
                let g = Geometry::new(&own, t);
                let encounter = classify_biased(&g, r, params, None);
                if encounter != Encounter::NoRisk {
                    return Tracked {
                        onset_course_deg: Some(own.course_deg()),
                        ..Tracked::new(encounter, 0.0, g.range_m)
                    };
                }
                (1..=steps)
                    .map(|k| total * k as f64 / steps as f64)
                    .find_map(|at| {
                        let later = OwnShip { position: own.position + route * at, velocity: route };
                        let there = Target { position: t.position_at(at), ..*t };
                        let g = Geometry::new(&later, &there);
                        let encounter = classify_biased(&g, r, params, None);
                        (encounter != Encounter::NoRisk).then(|| Tracked {
                            onset_course_deg: Some(later.course_deg()),
                            arises_in_s: at,
                            ..Tracked::new(encounter, at, g.range_m)
                        })
                    })
                    .unwrap_or_else(Tracked::none)
            })
            .collect();
        let giving_way = tracked.iter().any(|t| t.encounter.gives_way());
        for t in tracked.iter_mut().filter(|t| t.encounter != Encounter::NoRisk && !t.encounter.gives_way()) {
            t.hold_excused = giving_way;
        }
        tracked
    }

    /// Plans `k` seeds and keeps the best (module docs).
    pub fn plan(&self, problem: &Problem) -> Result<ColregPlan, Error> {
        self.plan_with(problem, self.classify(problem))
    }

    /// [`plan`](ColregPlanner::plan) with the encounters given (one per target) instead of
    /// classified from the start: a receding-horizon caller keeps an encounter until it is over
    /// ([`EncounterTracker`](crate::encounter::EncounterTracker)), where a fresh classification
    /// after our own alteration would call it no risk and give the alteration up halfway; the range
    /// at its onset sets how early a give-way action must begin and how long a stand-on vessel holds.
    pub fn plan_with(&self, problem: &Problem, tracked: Vec<Tracked>) -> Result<ColregPlan, Error> {
        self.plan_tracked(problem, tracked, WarmStart::default())
    }

    /// [`plan_with`](ColregPlanner::plan_with), warm-started by a receding-horizon caller
    /// ([`WarmStart`]): the kept seed from its own last plan, so that a replan costs a few
    /// iterations rather than a whole optimisation from the seed trajectory, and the emergency plan
    /// ([`ColregSettings::emergency`]) from the plan being flown, so that an emergency lasting
    /// several replans costs one optimisation each, not the homotopy set; a warm emergency plan
    /// that does not keep clear falls back to the multi-start. While an emergency is held, that
    /// optimisation runs beside the seed's (rayon), as it is most likely wanted again: a held
    /// replan costs the longer of the two, not their sum.
    pub fn plan_tracked(
        &self,
        problem: &Problem,
        tracked: Vec<Tracked>,
        warm: WarmStart<'_>,
    ) -> Result<ColregPlan, Error> {
        let encounters: Vec<Encounter> = tracked.iter().map(|t| t.encounter).collect();
        if encounters.len() != problem.targets.len() {
            return Err(Error::invalid(
                "encounters",
                format!("{} encounters for {} targets", encounters.len(), problem.targets.len()),
            ));
        }
        let own = self.own_at_start(problem);
        let duties: Vec<Duty> = encounters.iter().map(|e| Duty::of(*e)).collect();
        let urgent = most_urgent(problem, &own, &duties);
        let seeds: Vec<u64> = match urgent {
            Some(_) => (0..self.colregs.seeds as u64).map(|j| self.colregs.seed.wrapping_add(j)).collect(),
            None => vec![self.colregs.seed],
        };
        // the kept seed's last plan starts its optimisation when it is the only seed planned
        let seed_warm = warm.seed.filter(|w| seeds.len() == 1 && w.len() == self.settings.intervals + 1);
        // with no target to act for, the plan starts along the route round the land
        let found;
        let route = match (urgent, warm.route) {
            (None, None) => {
                let planner = self.planner.lock().map_err(|_| Error::invalid("planner", "poisoned by a panic"))?;
                found = planner.land_route(problem)?;
                found.as_ref()
            }
            (None, given) => given,
            (Some(_), _) => None,
        };
        // while an emergency is held, its plan is most likely wanted again: it is continued from the
        // plan being flown on the other core as the seeds are planned, not after them
        let speculate = self.colregs.emergency && warm.hold_emergency;
        let (attempts, flown) = rayon::join(
            || -> Result<Vec<Result<Attempt, Error>>, Error> {
                let mut planner = self.planner.lock().map_err(|_| Error::invalid("planner", "poisoned by a panic"))?;
                Ok(planning::planner::plan_in_parallel(&mut planner, &seeds, |planner, _, &seed| {
                    self.attempt(planner, problem, &own, &duties, &tracked, (urgent, route), (seed, seed_warm))
                })?)
            },
            || warm.flown.filter(|_| speculate).map(|f| self.continue_flown(problem, f)),
        );
        let attempts: Vec<_> = attempts?.into_iter().collect::<Result<_, _>>()?;
        let chosen = best_attempt(&attempts);
        let candidates = attempts.iter().map(|a| a.candidate.clone()).collect();
        let Attempt { plan, report, initial, .. } =
            attempts.into_iter().nth(chosen).ok_or_else(|| Error::invalid("seeds", "none"))?;
        let seed_support = plan.support.clone();
        let (plan, report, emergency, endangering) = self.emergency_step(problem, &warm, plan, report, flown)?;
        Ok(ColregPlan { plan, report, encounters, candidates, chosen, initial, emergency, seed_support, endangering })
    }
}

/// The own ship at the start of `problem` as the classifier sees it: its velocity, or for a start
/// from rest, the route flown in `total_time_s`.
///
/// ```
/// use std::sync::Arc;
/// use nalgebra::{Vector2, Vector4};
/// use planning::map::OccupancyGrid;
/// use planning::planner::Problem;
/// use planning::sdf::SignedDistanceField;
/// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 10, 10, &[])?;
/// let p = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
///     start: Vector4::new(0.0, 0.0, 0.0, 0.0), goal: Vector4::new(0.0, 9.0, 0.0, 0.0), targets: vec![] };
/// assert_eq!(colregs::planner::own_at_start(&p, 3.0).velocity, Vector2::new(0.0, 3.0));
/// # Ok::<(), planning::Error>(())
/// ```
pub fn own_at_start(problem: &Problem, total_time_s: f64) -> OwnShip {
    let v = Vector2::new(problem.start[2], problem.start[3]);
    let route = position(&problem.goal) - position(&problem.start);
    let velocity = if v.norm() > crate::encounter::UNDER_WAY_MPS { v } else { route / total_time_s };
    OwnShip { position: position(&problem.start), velocity }
}
