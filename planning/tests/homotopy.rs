//! Multi-start D-GPMP2 (`planning::homotopy`): on encounters under way the paper's single start
//! settles beside the target about half the time; the homotopy starts leave that minimum.

use planning::planner::{Planner, PlannerSettings};
use planning::suite::{measure, under_way_encounter};

#[test]
fn the_homotopy_starts_clear_what_the_single_start_does_not() {
    let (mut single, mut multi) = (0, 0);
    let n = 60;
    for k in 0..n {
        let (name, problem, settings) = under_way_encounter(1_000_003 + k, 3.0, &PlannerSettings::default()).unwrap();
        for (multi_start, count) in [(false, &mut single), (true, &mut multi)] {
            let s = PlannerSettings { multi_start, ..settings.clone() };
            let plan = Planner::new(s.clone()).unwrap().plan(&problem, None).unwrap();
            *count += measure(&name, "constant_velocity", &problem, &s, 1.0, &plan, 0.0).success as usize;
        }
    }
    eprintln!("clear of every target: single start {single} of {n}, multi-start {multi}");
    assert!(multi >= 58, "multi-start {multi} of {n}");
    assert!(single <= 45, "single start {single} of {n}");
}

#[test]
fn a_clean_first_plan_is_the_papers() {
    // the planner's own start is kept when it passes every target beyond R: the same plan as
    // without multi-start
    for k in 0..20 {
        let (_, problem, settings) = under_way_encounter(1_000_003 + k, 3.0, &PlannerSettings::default()).unwrap();
        let single = Planner::new(PlannerSettings { multi_start: false, ..settings.clone() })
            .unwrap()
            .plan(&problem, None)
            .unwrap();
        let clean =
            single.targets.iter().all(|t| t.min_separation_m >= t.safe_radius_m) && single.min_clearance_m >= 0.0;
        let mut planner = Planner::new(settings).unwrap();
        let m = planner.plan_multi_start(&problem).unwrap();
        if clean {
            assert_eq!((m.chosen, m.starts.len()), (0, 1));
            assert_eq!(m.plan.support, single.support);
        } else {
            assert!(m.starts.len() > 1, "case {k}: the homotopy set was planned");
            let best = &m.starts[m.chosen];
            assert!(m.starts.iter().all(|s| s.inside_r + s.on_land as usize >= best.inside_r + best.on_land as usize));
        }
    }
}
