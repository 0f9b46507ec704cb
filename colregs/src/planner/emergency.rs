//! The emergency plan of D-GPMP2-COLREGs (rule 2(b) and 17(b); [`ColregSettings::emergency`](super::ColregSettings::emergency)):
//! plain D-GPMP2 when the rules' plan passes a target dangerously close, how danger is measured,
//! and which targets make it one.

use nalgebra::Vector4;
use planning::planner::{Plan, Planner, PlannerSettings, Problem, position};

use super::ColregPlanner;
use crate::Error;

impl ColregPlanner {
    /// Plain multi-start D-GPMP2: the first plan from `starts` (in order) that keeps off land and
    /// outside every R ([`danger`](Self::danger)) and that the vessel can fly
    /// ([`planning::vessel::flyable`]), else the homotopy set's best.
    pub(super) fn emergency_plan(&self, problem: &Problem, starts: &[Option<&[Vector4<f64>]>]) -> Result<Plan, Error> {
        let mut planner = Planner::new(PlannerSettings { multi_start: true, ..self.settings.clone() })?;
        let limits = self.settings.vessel.as_ref();
        for start in starts.iter().flatten() {
            let p = planner.plan(problem, Some(start))?;
            let (land, ratio) = self.danger(problem, &p);
            // (clear on paper is not enough: the hull must be able to fly it)
            if !land && ratio >= 1.0 && planning::vessel::flyable(&p.dense, limits) {
                return Ok(p);
            }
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
