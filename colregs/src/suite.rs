//! D-GPMP2 (both prediction modes) and D-GPMP2-COLREGs side by side on one problem, each plan
//! measured from its trajectory ([`planning::suite::measure`]) and judged by the same checker.

use std::time::Instant;

use planning::planner::{PlannerSettings, Problem};
use planning::suite::{CaseResult, measure, modes, run_case};

use crate::Error;
use crate::checker::{Report, check};
use crate::planner::{ColregPlanner, ColregSettings};

/// One planner's result on one problem.
#[derive(Debug, Clone)]
pub struct Row {
    /// Path, clearance, separation, success and time (mode `frozen`, `constant_velocity` or
    /// `colregs`).
    pub case: CaseResult,
    /// The checker's verdicts.
    pub report: Report,
}

impl Row {
    /// The smallest CPA over safe radius over the targets (`None` without targets).
    pub fn min_cpa_over_r(&self) -> Option<f64> {
        self.report.verdicts.iter().map(|v| v.cpa_m / v.safe_radius_m).reduce(f64::min)
    }
}

/// The three planners on `problem`: D-GPMP2 frozen, D-GPMP2 with prediction, D-GPMP2-COLREGs (with
/// prediction, `colregs` settings).
///
/// ```
/// let (name, problem, settings) = planning::suite::random_encounter(3, &Default::default());
/// let rows = colregs::suite::run_all(&name, &problem, &settings, 1.0, &Default::default())?;
/// assert_eq!(rows.iter().map(|r| r.case.mode).collect::<Vec<_>>(), ["frozen", "constant_velocity", "colregs"]);
/// # Ok::<(), colregs::Error>(())
/// ```
pub fn run_all(
    name: &str,
    problem: &Problem,
    settings: &PlannerSettings,
    cell_m: f64,
    colregs: &ColregSettings,
) -> Result<Vec<Row>, Error> {
    let mut rows = Vec::with_capacity(3);
    for mode in modes() {
        let (case, plan) = run_case(name, problem, settings, cell_m, mode)?;
        let report = check(&plan.dense, &problem.targets, &settings.dynamic, &colregs.checker);
        rows.push(Row { case, report });
    }
    let t = Instant::now();
    let c = ColregPlanner::new(settings.clone(), colregs.clone())?.plan(problem)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    rows.push(Row { case: measure(name, "colregs", problem, settings, cell_m, &c.plan, ms), report: c.report });
    Ok(rows)
}
