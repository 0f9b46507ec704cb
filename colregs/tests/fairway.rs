//! Rule 9 on a real chart: the Drøbak narrows' eastern passage declared a narrow channel
//! (`scenarios/charts/drobak_channel.toml`). D-GPMP2-COLREGs keeps to the starboard half both ways
//! and passes the ferry coming south port to port; plain D-GPMP2, which knows no rules, takes the
//! shortest way and spends much of the channel on its port half.

use std::path::PathBuf;

use colregs::fairway::{FairwayVerdict, judge_fairways};
use colregs::planner::{ColregPlanner, ColregSettings};
use planning::planner::Planner;
use planning::scenario::Scenario;

fn load() -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/charts/drobak_channel.toml")).unwrap()
}

/// The scenario reversed (south through the channel) and without its ferry.
fn southbound(mut s: Scenario) -> Scenario {
    let p = &mut s.problem;
    (p.start, p.goal) = (p.goal, p.start);
    for x in [&mut p.start, &mut p.goal] {
        x[3] = -x[3];
    }
    p.targets.clear();
    s
}

fn colregs_plan(s: &Scenario) -> (planning::planner::Plan, colregs::checker::Report, Vec<FairwayVerdict>) {
    let planner = ColregPlanner::new(s.settings.clone(), ColregSettings::default()).unwrap().with_fairways(&s.fairways);
    let out = planner.plan(&s.problem).unwrap();
    let verdicts = judge_fairways(&out.plan.dense, &s.fairways);
    (out.plan, out.report, verdicts)
}

#[test]
fn northbound_past_the_ferry_on_the_starboard_half() {
    let s = load();
    assert_eq!(s.fairways.len(), 1);
    let (plan, report, fairways) = colregs_plan(&s);
    assert!(plan.feasible(), "{:?}", plan.infeasibilities);
    assert!(fairways[0].compliant && fairways[0].inside_s > 300.0, "{:?}", fairways[0]);
    assert!(report.compliant, "{report:?}");
    assert_eq!(report.verdicts[0].encounter.name(), "head_on");
    assert!(plan.targets[0].min_separation_m > plan.targets[0].safe_radius_m);
    // plain D-GPMP2 on the same water: the shortest way, on the port half for long
    let plain = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    let v = &judge_fairways(&plain.dense, &s.fairways)[0];
    assert!(!v.compliant, "{v:?}");
}

#[test]
fn southbound_on_the_other_half() {
    let s = southbound(load());
    let (plan, _, fairways) = colregs_plan(&s);
    assert!(plan.feasible(), "{:?}", plan.infeasibilities);
    let v = &fairways[0];
    assert!(v.compliant && v.wrong_s < 0.15 * v.inside_s, "{v:?}");
    let plain = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    let p = &judge_fairways(&plain.dense, &s.fairways)[0];
    assert!(!p.compliant && p.wrong_s > 0.8 * p.inside_s, "{p:?}");
}

/// A traffic separation scheme in open water: a northbound lane east of a separation zone, a
/// southbound lane west of it (each 800 m wide, 5 km long); start and goal as given.
fn tss(start: (f64, f64), goal: (f64, f64), vel: (f64, f64)) -> Scenario {
    let text = format!(
        "[map]\nwidth_m = 7000.0\nheight_m = 7000.0\ncell_m = 10.0\norigin_x_m = -3500.0\norigin_y_m = -3500.0\n\
         [[fairways]]\nname = \"northbound lane\"\nkind = \"traffic_lane\"\nwidth_m = 800.0\ncentreline_m = [[600.0, -2500.0], [600.0, 2500.0]]\n\
         [[fairways]]\nkind = \"separation_zone\"\nwidth_m = 400.0\ncentreline_m = [[0.0, -2500.0], [0.0, 2500.0]]\n\
         [[fairways]]\nname = \"southbound lane\"\nkind = \"traffic_lane\"\nwidth_m = 800.0\ncentreline_m = [[-600.0, 2500.0], [-600.0, -2500.0]]\n\
         [start]\nx_m = {}\ny_m = {}\nvx_mps = {}\nvy_mps = {}\n[goal]\nx_m = {}\ny_m = {}\nvx_mps = {}\nvy_mps = {}\n\
         [planner]\ntotal_time_s = 1200.0\nintervals = 40\n",
        start.0, start.1, vel.0, vel.1, goal.0, goal.1, vel.0, vel.1
    );
    Scenario::from_toml(&text, std::path::Path::new("."), "tss").unwrap()
}

#[test]
fn a_route_against_a_lane_moves_to_the_other_lane_or_out() {
    // south down the northbound lane: the straight line sails against its flow all the way
    let s = tss((600.0, 2400.0), (600.0, -2400.0), (0.0, -4.0));
    let plain = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    let v = judge_fairways(&plain.dense, &s.fairways);
    assert!(!v[0].compliant && v[0].rule == "10(b)(i)", "{:?}", v[0]);
    let (plan, _, v) = colregs_plan(&s);
    assert!(plan.feasible(), "{:?}", plan.infeasibilities);
    assert!(v.iter().all(|f| f.compliant), "{v:?}");
    assert!(v[0].wrong_s < 0.1 * 1200.0, "{:?}", v[0]);
}

#[test]
fn a_route_across_the_scheme_crosses_at_right_angles() {
    // 26° off the lanes' normal: inside the lanes the crossing turns to within 20° of it
    let s = tss((-2500.0, -1200.0), (2500.0, 1200.0), (4.0, 1.9));
    let (plan, _, v) = colregs_plan(&s);
    assert!(plan.feasible(), "{:?}", plan.infeasibilities);
    assert!(v.iter().all(|f| f.compliant), "{v:?}");
    let mut worst: f64 = 0.0;
    for (_, x) in &plan.dense {
        let inside = s.fairways.iter().any(|f| f.station(x.fixed_rows::<2>(0).into()).inside);
        if inside && x[2].hypot(x[3]) > 0.5 {
            worst = worst.max(x[3].atan2(x[2]).to_degrees().abs());
        }
    }
    assert!(worst < 22.0, "the crossing heading is {worst:.1}° off the lanes' normal");
}

#[test]
fn the_shipped_scheme_is_crossed_at_right_angles_and_not_obliquely() {
    // scenarios/fairways/tss_crossing.toml: the route runs 50° off the lanes' flow
    let s = Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/fairways/tss_crossing.toml"))
        .unwrap();
    let plain = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    assert!(judge_fairways(&plain.dense, &s.fairways).iter().all(|f| !f.compliant), "the straight line is oblique");
    let (plan, report, v) = colregs_plan(&s);
    assert!(plan.feasible() && report.compliant, "{:?}", plan.infeasibilities);
    assert!(v.iter().all(|f| f.compliant && f.wrong_s == 0.0), "{v:?}");
}
