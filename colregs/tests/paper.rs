//! The paper's COLREG scenarios (§6.9, `scenarios/colregs/`), judged by the independent checker from
//! the trajectories; the variant against plain D-GPMP2; seeds.

use std::path::PathBuf;

use colregs::checker::{CheckerParams, Report, Side, check};
use colregs::encounter::Encounter;
use colregs::planner::{ColregPlan, ColregPlanner, ColregSettings};
use planning::planner::{Planner, closest_approach};
use planning::scenario::Scenario;

fn load(path: &str) -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios").join(path)).unwrap()
}

fn colregs(s: &Scenario, settings: ColregSettings) -> ColregPlan {
    ColregPlanner::new(s.settings.clone(), settings).unwrap().plan(&s.problem).unwrap()
}

fn plain(s: &Scenario) -> Report {
    let p = Planner::new(s.settings.clone()).unwrap().plan(&s.problem, None).unwrap();
    check(&p.dense, &s.problem.targets, &s.settings.dynamic, &CheckerParams::default())
}

/// Compliant by the checker and beyond R from every target, measured time-aligned here too.
fn assert_compliant_and_clear(s: &Scenario, c: &ColregPlan) {
    assert!(c.report.compliant, "{}: {:?}", s.name, c.report);
    for t in &s.problem.targets {
        let (sep, at) = closest_approach(&c.plan.dense, t);
        assert!(sep >= s.settings.dynamic.safe_radius(t), "{}: {sep} m at {at} s", s.name);
    }
}

#[test]
fn head_on_passes_port_to_port() {
    let s = load("colregs/head_on.toml");
    let c = colregs(&s, ColregSettings::default());
    assert_eq!(c.encounters, vec![Encounter::HeadOn]);
    assert_compliant_and_clear(&s, &c);
    let v = &c.report.verdicts[0];
    assert_eq!(v.pass_side, Side::Port);
    assert!(v.course_change_deg >= 30.0, "alteration {}°", v.course_change_deg);
}

#[test]
fn crossing_passes_astern_of_the_target() {
    for name in ["colregs/crossing.toml", "colregs/crossing_timed.toml"] {
        let s = load(name);
        let c = colregs(&s, ColregSettings::default());
        assert_compliant_and_clear(&s, &c);
        let v = &c.report.verdicts[0];
        assert!(!v.crossed_ahead, "{name}");
        // measured here: where the own ship crosses the target's track, it is behind the target
        let t = &s.problem.targets[0];
        let u = planning::dynamic::course_to_unit(t.course_deg);
        let lateral = |k: usize| {
            let (ti, x) = c.plan.dense[k];
            let d = nalgebra::Vector2::new(x[0], x[1]) - t.position_at(ti);
            (u.x * d.y - u.y * d.x, d.dot(&u))
        };
        for k in 1..c.plan.dense.len() {
            let ((l0, _), (l1, along)) = (lateral(k - 1), lateral(k));
            if l0.signum() != l1.signum() {
                assert!(along < 0.0, "{name}: crossed its track {along} m ahead of it");
            }
        }
    }
    // the timed crossing is a real give-way encounter (the paper's own is no risk under prediction)
    assert_eq!(
        colregs(&load("colregs/crossing_timed.toml"), ColregSettings::default()).encounters,
        vec![Encounter::CrossingGiveWay]
    );
    assert_eq!(colregs(&load("colregs/crossing.toml"), ColregSettings::default()).encounters, vec![Encounter::NoRisk]);
}

#[test]
fn overtaking_is_compliant_and_clear() {
    let s = load("colregs/overtaking.toml");
    let c = colregs(&s, ColregSettings::default());
    assert_eq!(c.encounters, vec![Encounter::Overtaking]);
    assert_compliant_and_clear(&s, &c);
}

#[test]
fn the_variant_matters_plain_d_gpmp2_is_not_compliant_head_on() {
    // Imazu case 1, a head-on at 300 m: plain D-GPMP2 drifts 7° to starboard (not apparent, rule 8),
    // D-GPMP2-COLREGs alters by 30° or more and passes port to port
    let s = load("encounters/imazu_01.toml");
    let p = plain(&s);
    assert_eq!(p.verdicts[0].encounter, Encounter::HeadOn);
    assert!(!p.compliant, "{p:?}");
    let c = colregs(&s, ColregSettings::default());
    assert_compliant_and_clear(&s, &c);
    // and without the COLREG factors (the paper's initialisation only) the alteration fades too
    let init_only = colregs(&s, ColregSettings { use_factor: false, ..Default::default() });
    assert!(init_only.report.verdicts[0].course_change_deg < c.report.verdicts[0].course_change_deg);
}

#[test]
fn the_same_seed_gives_the_same_plan_and_seeds_differ() {
    let s = load("colregs/head_on.toml");
    let one = |seed| colregs(&s, ColregSettings { seeds: 1, seed, ..Default::default() });
    let (a, b, c) = (one(3), one(3), one(4));
    assert_eq!(a.plan.support, b.plan.support);
    assert_eq!(a.initial, b.initial);
    assert_ne!(a.initial, c.initial);
    assert_ne!(a.candidates[0].psi_deg, c.candidates[0].psi_deg);
    // and k seeds are k different initialisations
    let many = colregs(&s, ColregSettings { seeds: 4, ..Default::default() });
    let mut psi: Vec<f64> = many.candidates.iter().map(|c| c.psi_deg).collect();
    psi.dedup();
    assert_eq!(psi.len(), 4);
}

#[test]
fn bad_settings_are_named() {
    let s = load("colregs/head_on.toml");
    for (settings, field) in [
        (ColregSettings { seeds: 0, ..Default::default() }, "colregs.seeds"),
        (ColregSettings { psi_range_deg: (50.0, 30.0), ..Default::default() }, "colregs.psi_range_deg"),
        (ColregSettings { factor_sigma_m: f64::NAN, ..Default::default() }, "colregs.factor_sigma_m"),
        (ColregSettings { emergency_fraction: 0.0, ..Default::default() }, "colregs.emergency_fraction"),
        (ColregSettings { emergency_fraction: f64::NAN, ..Default::default() }, "colregs.emergency_fraction"),
        (ColregSettings { emergency_within_s: -1.0, ..Default::default() }, "colregs.emergency_within_s"),
    ] {
        let e = ColregPlanner::new(s.settings.clone(), settings).err().unwrap().to_string();
        assert!(e.contains(field), "{e}");
    }
}
