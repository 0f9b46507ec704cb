//! What replans a mission: the [`Replanner`] trait, and its two implementations, D-GPMP2
//! ([`Dgpmp2Replanner`]) and D-GPMP2-COLREGs ([`ColregReplanner`], which keeps the seed, the
//! encounters and the emergency from one replan to the next).
//!
//! The mission hands a replanner the [`Situation`] at each replan: the problem from the ship's
//! state now (the targets as planned, grown for the hull), the planner's settings for this horizon,
//! the picture as seen, and the plan being flown resampled at the new support times. A replanner
//! returns the plan to fly, its times from the replan's instant.

use nalgebra::Vector4;
use planning::dynamic::Target;
use planning::planner::{Plan, Planner, PlannerSettings, Problem};
use planning::route::Route;

use super::warm::{SEED_WARM_UNLESS, SeedPlan, within_r};
use colregs::encounter::{Encounter, EncounterTracker, Geometry};
use colregs::planner::{ColregPlanner, ColregSettings, REPLANNING_EMERGENCY_WITHIN_S, WarmStart};

/// A mission's encounters last until the target is past and this many safe radii away
/// ([`EncounterTracker::until_clear`]).
pub const ENCOUNTER_CLEAR_R: f64 = 2.0;

/// What a replanner sees at one replan.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    /// Mission time of the replan, seconds (the plan's time 0).
    pub t_s: f64,
    /// The problem: the start now, the goal of this horizon, the targets as planned (each grown by
    /// the hull's margins, index-aligned with [`picture`](Self::picture)).
    pub problem: &'a Problem,
    /// The planner's settings for this replan (its `total_time_s` is the horizon; the hull's limits
    /// are in it when the mission plans with them).
    pub settings: &'a PlannerSettings,
    /// The targets as seen: `(picture id, state)`, ids stable over the mission.
    pub picture: &'a [(usize, Target)],
    /// A target entered or left the picture since the last replan.
    pub picture_changed: bool,
    /// The plan being flown, at this plan's support times (`None` before the first plan).
    pub flown: Option<&'a [Vector4<f64>]>,
    /// The part of the mission's route this plan flies, from the problem's start to its goal
    /// (`None` where the mission flies the straight line: open water).
    pub route: Option<&'a Route>,
}

/// Plans a mission's next plan from its [`Situation`]; one per mission, called at every replan.
///
/// ```
/// use planning::planner::Plan;
/// use sim::mission::{Replanner, Situation};
/// /// Flies the plan it is flying (a replanner that never changes its mind, once it has one).
/// struct Stubborn(sim::mission::Dgpmp2Replanner, Option<Plan>);
/// impl Replanner for Stubborn {
///     fn replan(&mut self, s: &Situation<'_>) -> Result<Plan, sim::Error> {
///         match &self.1 {
///             Some(p) => Ok(p.clone()),
///             None => { let p = self.0.replan(s)?; self.1 = Some(p.clone()); Ok(p) }
///         }
///     }
/// }
/// let _ = Stubborn(Default::default(), None);
/// ```
pub trait Replanner: Send {
    /// The plan for `situation` (an error is a failed replan: the mission flies on with the plan it
    /// has and counts it).
    fn replan(&mut self, situation: &Situation<'_>) -> Result<Plan, crate::Error>;
}

/// D-GPMP2 in a receding horizon: warm-started from the plan being flown, except after the picture
/// changed or where that plan runs within R of a target (the optimiser would stay at the risk's
/// stationary point), when it plans afresh from its own guess. Its [`Planner`] (and so the
/// optimiser's symbolic factorisation) is kept across replans.
#[derive(Default)]
pub struct Dgpmp2Replanner {
    planner: Option<Planner>,
}

impl Dgpmp2Replanner {
    /// A replanner; its planner is built at the first replan.
    pub fn new() -> Dgpmp2Replanner {
        Dgpmp2Replanner::default()
    }
}

impl Replanner for Dgpmp2Replanner {
    fn replan(&mut self, s: &Situation<'_>) -> Result<Plan, crate::Error> {
        let horizon = s.settings.total_time_s;
        // the horizon changes from replan to replan; anything else is another planner
        let planner = match self.planner.take() {
            Some(mut p) if PlannerSettings { total_time_s: horizon, ..p.settings().clone() } == *s.settings => {
                p.set_total_time_s(horizon)?;
                p
            }
            _ => Planner::new(s.settings.clone())?,
        };
        let planner = self.planner.insert(planner);
        let warm = s
            .flown
            .filter(|_| !s.picture_changed)
            .filter(|w| !within_r(w, horizon, &s.problem.targets, &s.settings.dynamic, (1.0, false)));
        let Some(route) = s.route else { return Ok(planner.plan(s.problem, warm)?) };
        // along a route round the land: afresh along it, also when the warm plan ran aground (its
        // goal moved round a bend)
        if let Some(w) = warm {
            let plan = planner.plan(s.problem, Some(w))?;
            if plan.min_clearance_m >= 0.0 {
                return Ok(plan);
            }
        }
        Ok(planner.plan_along(s.problem, route)?.plan)
    }
}

/// D-GPMP2-COLREGs in a receding horizon (`colregs::planner` for the planner itself). Between
/// replans it keeps:
/// - each target's encounter from when the risk arises until the target is past and clear
///   ([`ENCOUNTER_CLEAR_R`]), whatever a fresh look after our own alteration says;
/// - the seed (so the side and the angle) drawn at the first plan, planned on from its own last
///   plan while the encounters are the same, afresh when one begins or ends (with vessel limits:
///   that plan was made for others, and its limits, begun stiff, would hold it from the new
///   alteration) or a target enters the picture, or when its last plan runs into half a target's R;
/// - an emergency ([`ColregSettings::emergency`]) until the targets it was taken for are past.
pub struct ColregReplanner {
    settings: ColregSettings,
    encounters: EncounterTracker,
    /// The targets in an encounter when the seed was drawn, with their onsets, and the seed.
    seed: Option<(Vec<(usize, u64)>, u64)>,
    seed_plan: Option<SeedPlan>,
    /// The targets (picture ids) an emergency plan was taken for, held until they are past.
    emergency_for: Vec<usize>,
    /// Kept between replans (its planner's symbolic factorisation with it).
    planner: Option<ColregPlanner>,
    /// Where rules 9 and 10 apply.
    fairways: Vec<planning::fairway::Fairway>,
}

impl ColregReplanner {
    /// A replanner with `settings` (an infinite `emergency_within_s` becomes
    /// [`REPLANNING_EMERGENCY_WITHIN_S`]: only a close pass soon is an immediate danger to a
    /// planner that replans); the settings are checked.
    pub fn new(settings: ColregSettings) -> Result<ColregReplanner, crate::Error> {
        settings.validate()?;
        let mut settings = settings;
        if settings.emergency_within_s.is_infinite() {
            settings.emergency_within_s = REPLANNING_EMERGENCY_WITHIN_S;
        }
        Ok(ColregReplanner {
            settings,
            encounters: EncounterTracker::until_clear(ENCOUNTER_CLEAR_R),
            seed: None,
            seed_plan: None,
            emergency_for: vec![],
            planner: None,
            fairways: vec![],
        })
    }

    /// The replanner that also keeps rules 9 and 10 in `fairways` (`colregs::fairway`).
    pub fn with_fairways(mut self, fairways: &[planning::fairway::Fairway]) -> ColregReplanner {
        self.fairways = fairways.to_vec();
        self.planner = None;
        self
    }
}

impl Replanner for ColregReplanner {
    fn replan(&mut self, s: &Situation<'_>) -> Result<Plan, crate::Error> {
        let (p, model) = (s.problem, &s.settings.dynamic);
        let horizon = s.settings.total_time_s;
        let own_now = colregs::planner::own_at_start(p, horizon);
        let checker = &self.settings.checker.classifier;
        let tracked: Vec<_> = s
            .picture
            .iter()
            .map(|(k, tg)| self.encounters.update(*k as u64, s.t_s, &own_now, tg, model.safe_radius(tg), checker))
            .collect();
        let active: Vec<(usize, u64)> = s
            .picture
            .iter()
            .zip(&tracked)
            .filter(|(_, tr)| tr.encounter != Encounter::NoRisk)
            .map(|((k, _), tr)| (*k, tr.since_s.to_bits()))
            .collect();
        // the kept seed alone (a fresh draw of every seed at each new encounter flew worse on the
        // WAM-V Imazu cases); the first plan draws them all
        let c = match &self.seed {
            Some((_, seed)) => ColregSettings { seeds: 1, seed: *seed, ..self.settings.clone() },
            None => self.settings.clone(),
        };
        let same_encounters = self.seed.as_ref().is_some_and(|(was, _)| *was == active);
        let n = s.settings.intervals;
        let seed_warm = self
            .seed_plan
            .as_ref()
            .filter(|_| !s.picture_changed && (same_encounters || s.settings.vessel.is_none()))
            .map(|sp| sp.resample(s.t_s, horizon, n, p, s.settings.free_arrival))
            .filter(|w| !within_r(w, horizon, &p.targets, model, SEED_WARM_UNLESS));
        self.emergency_for.retain(|k| {
            s.picture.iter().find(|x| x.0 == *k).is_some_and(|(_, tg)| Geometry::new(&own_now, tg).tcpa_s > 0.0)
        });
        // an emergency starts from the plan being flown, wherever it runs (the emergency plan is
        // checked before it is taken)
        let warm = WarmStart {
            seed: seed_warm.as_deref(),
            flown: s.flown,
            hold_emergency: !self.emergency_for.is_empty(),
            route: s.route,
        };
        let planner = match self.planner.take() {
            Some(mut planner) => {
                planner.reconfigure(s.settings.clone(), c)?;
                planner
            }
            None => ColregPlanner::new(s.settings.clone(), c)?.with_fairways(&self.fairways),
        };
        let out = self.planner.insert(planner).plan_tracked(p, tracked, warm)?;
        self.seed = Some((active, out.candidates[out.chosen].seed));
        self.seed_plan = Some(SeedPlan { t0: s.t_s, horizon, support: out.seed_support });
        if !out.emergency {
            self.emergency_for.clear();
        }
        for j in out.endangering {
            let k = s.picture[j].0;
            if !self.emergency_for.contains(&k) {
                self.emergency_for.push(k);
            }
        }
        Ok(out.plan)
    }
}
