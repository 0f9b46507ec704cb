//! The Imazu-style encounter cases (`scenarios/encounters/`): D-GPMP2-COLREGs is collision-free and
//! compliant on every one, judged by the checker and measured time-aligned.

use std::path::PathBuf;

use colregs::checker::{CheckerParams, check};
use colregs::planner::{ColregPlanner, ColregSettings};
use planning::planner::{Planner, closest_approach};
use planning::scenario::{Scenario, scenario_files};

#[test]
fn every_imazu_case_is_clear_and_compliant() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/encounters");
    let files = scenario_files(&dir).unwrap();
    assert_eq!(files.len(), 12);
    let mut plain_compliant = 0;
    for f in files {
        let s = Scenario::load(&f).unwrap();
        let c = ColregPlanner::new(s.settings.clone(), ColregSettings::default()).unwrap().plan(&s.problem).unwrap();
        assert!(c.report.compliant, "{}: {:?}", s.name, c.report);
        for t in &s.problem.targets {
            let (sep, at) = closest_approach(&c.plan.dense, t);
            assert!(sep >= s.settings.dynamic.safe_radius(t), "{}: {sep} m at {at} s", s.name);
        }
        let plain = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
        plain_compliant +=
            check(&plain.dense, &s.problem.targets, &s.settings.dynamic, &CheckerParams::default()).compliant as usize;
    }
    eprintln!("plain D-GPMP2 compliant on {plain_compliant} of 12");
    assert!(plain_compliant < 12);
}
