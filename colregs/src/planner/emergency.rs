//! The emergency plan of D-GPMP2-COLREGs (rule 2(b) and 17(b); [`ColregSettings::emergency`](super::ColregSettings::emergency)):
//! plain D-GPMP2 when the rules' plan passes a target dangerously close, how danger is measured,
//! and which targets make it one.

use nalgebra::Vector4;
use planning::planner::{Plan, Planner, PlannerSettings, Problem, position};

use super::{ColregPlanner, EMERGENCY_COMMIT_S, EMERGENCY_RELEASE_RATIO, WarmStart};
use crate::Error;
use crate::checker::{Report, check};

impl ColregPlanner {
    /// Rule 2(b) / 17(b): where the rules' plan (`plan`, judged `report`) does not keep clear,
    /// collision avoidance comes before the rules. Cheapest first: the plan being flown continued
    /// (`flown`, when it was planned beside the seeds), then a plan from the COLREG plan itself
    /// (the rules' factors off), then the homotopy set; it is taken where it is off land and
    /// keeps the closest pass clearer. An emergency held on is left only for a rules' plan clear
    /// by a margin (hysteresis), and not near a pass. Returns the plan, its report, whether it is
    /// the emergency plan and the targets that made it one.
    pub(super) fn emergency_step(
        &self,
        problem: &Problem,
        warm: &WarmStart<'_>,
        plan: Plan,
        report: Report,
        mut flown: Option<Result<Plan, Error>>,
    ) -> Result<(Plan, Report, bool, Vec<usize>), Error> {
        let (on_land, ratio) = self.danger(problem, &plan);
        let (bar, enough) = match warm.hold_emergency {
            true => (EMERGENCY_RELEASE_RATIO, EMERGENCY_RELEASE_RATIO),
            false => (self.colregs.emergency_fraction, 1.0),
        };
        let committed = warm.hold_emergency
            && plan
                .targets
                .iter()
                .any(|r| r.time_of_min_s < EMERGENCY_COMMIT_S && r.min_separation_m < 2.0 * r.safe_radius_m);
        if !(self.colregs.emergency && (on_land || ratio < bar || committed)) {
            return Ok((plan, report, false, vec![]));
        }
        let continued = match flown.take() {
            Some(done) => Some(done?),
            None => warm.flown.map(|f| self.continue_flown(problem, f)).transpose()?,
        };
        let plain = self.emergency_plan(problem, continued, &plan.support)?;
        // off land first, then the closest pass of a target a plan could keep clear of
        let (plain_land, plain_ratio) = self.danger(problem, &plain);
        let (plain_danger, rules_danger) = ((plain_land, -plain_ratio.min(enough)), (on_land, -ratio.min(enough)));
        if plain_danger < rules_danger || (committed && plain_danger <= rules_danger) {
            let endangering = self.endangered(problem, &plan);
            let report = check(&plain.dense, &problem.targets, &self.settings.dynamic, &self.colregs.checker);
            return Ok((plain, report, true, endangering));
        }
        Ok((plan, report, false, vec![]))
    }

    /// The plain planner of the emergency plan (multi-start D-GPMP2 with this planner's settings).
    fn plain_planner(&self) -> Result<Planner, Error> {
        Ok(Planner::new(PlannerSettings { multi_start: true, ..self.settings.clone() })?)
    }

    /// Plain D-GPMP2 from the plan being flown (a receding-horizon caller's warm start), with the
    /// limits soft at first (why not stiff: docs/DESIGN.md, "Measured choices").
    pub(super) fn continue_flown(&self, problem: &Problem, flown: &[Vector4<f64>]) -> Result<Plan, Error> {
        Ok(self.plain_planner()?.plan(problem, Some(flown))?)
    }

    /// Whether `plan` is a plan to take: off land, every target passed outside R
    /// ([`danger`](Self::danger)), and one the vessel can fly ([`planning::vessel::flyable`]).
    fn acceptable(&self, problem: &Problem, plan: &Plan) -> bool {
        let (land, ratio) = self.danger(problem, plan);
        // (clear on paper is not enough: the hull must be able to fly it)
        !land && ratio >= 1.0 && planning::vessel::flyable(&plan.dense, self.settings.vessel.as_ref())
    }

    /// Plain multi-start D-GPMP2: the plan from the one being flown (`flown`, planned by the
    /// caller with [`continue_flown`](Self::continue_flown)) if acceptable
    /// ([`acceptable`](Self::acceptable)), else the plan from `rules` (the rules' plan, its factors
    /// off) if acceptable, else the homotopy set's best.
    pub(super) fn emergency_plan(
        &self,
        problem: &Problem,
        flown: Option<Plan>,
        rules: &[Vector4<f64>],
    ) -> Result<Plan, Error> {
        if let Some(p) = flown.filter(|p| self.acceptable(problem, p)) {
            return Ok(p);
        }
        let mut planner = self.plain_planner()?;
        let p = planner.plan(problem, Some(rules))?;
        if self.acceptable(problem, &p) {
            return Ok(p);
        }
        Ok(planner.plan_multi_start(problem)?.plan)
    }

    /// Each target's closest pass within [`ColregSettings::emergency_within_s`](super::ColregSettings::emergency_within_s) over R (over 95 %
    /// of the present range for one already inside R; infinite when the pass comes later).
    fn pass_ratios<'a>(&'a self, problem: &'a Problem, plan: &'a Plan) -> impl Iterator<Item = f64> + 'a {
        let start = position(&problem.start);
        problem.targets.iter().zip(&plan.targets).map(move |(t, r)| {
            if r.time_of_min_s <= self.colregs.emergency_within_s {
                r.min_separation_m / r.safe_radius_m.min(0.95 * (t.position - start).norm())
            } else {
                f64::INFINITY
            }
        })
    }

    /// How dangerous a plan is: whether it touches land, and its closest pass over R of the
    /// targets passed within [`ColregSettings::emergency_within_s`](super::ColregSettings::emergency_within_s) (infinite without any). A
    /// target already inside R at the start is passed inside R by every plan: its pass is measured
    /// against 95 % of the present range instead, so that a plan which closes in on it further is
    /// dangerous and one which opens from it is not.
    pub(super) fn danger(&self, problem: &Problem, plan: &Plan) -> (bool, f64) {
        (plan.min_clearance_m < 0.0, self.pass_ratios(problem, plan).fold(f64::INFINITY, f64::min))
    }

    /// The targets `plan` passes dangerously close ([`ColregSettings::emergency_fraction`](super::ColregSettings::emergency_fraction)).
    pub(super) fn endangered(&self, problem: &Problem, plan: &Plan) -> Vec<usize> {
        let f = self.colregs.emergency_fraction;
        self.pass_ratios(problem, plan).enumerate().filter(|(_, r)| *r < f).map(|(k, _)| k).collect()
    }
}
