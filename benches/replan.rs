//! What one closed-loop replan of a hull costs: a WAM-V under way among three targets
//! (`scenarios/vessel/wamv_under_way_1000031.toml`: 40 intervals, the hull's limits in the plan, a
//! free arrival, as `sim::mission` plans it), planned afresh (the kept seed's warm start dropped),
//! continued from its own plan with the limits at their stiffest (the common warm replan), through
//! the homotopy set (an emergency no warm start keeps clear) and as D-GPMP2-COLREGs' four seeds
//! (a mission's first plan). Prints the medians, the LM iterations and the time per iteration, and
//! the reference workload's time (`benches/timing`): this machine's speed drifts up to 2x, so
//! two runs compare by their ratio to it.

mod timing;

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planning::planner::{LIMIT_ROUNDS, PlanRequest, Planner};
use planning::scenario::Scenario;
use timing::{median_ms, reference_workload};

fn load() -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/vessel/wamv_under_way_1000031.toml");
    Scenario::load(path).expect("scenario")
}

fn bench(c: &mut Criterion) {
    let s = load();
    assert!(s.settings.vessel.is_some(), "the bench scenario plans with the WAM-V's limits");
    let fresh = || Planner::new(s.settings.clone()).expect("settings").solve(&s.problem, PlanRequest::default());
    let first = fresh().expect("plan");
    let mut replanner = Planner::new(s.settings.clone()).expect("settings");
    let mut warm = || {
        replanner
            .solve(
                &s.problem,
                PlanRequest { warm_start: Some(&first.support), limit_round: LIMIT_ROUNDS, ..Default::default() },
            )
            .expect("plan")
    };
    let continued = warm();
    // every start of the homotopy set in turn (an emergency plans them two at a time)
    let guesses = Planner::new(s.settings.clone()).expect("settings").homotopy_guesses(&s.problem);
    let mut set_planner = Planner::new(s.settings.clone()).expect("settings");
    let mut homotopy = || -> usize {
        guesses
            .iter()
            .map(|g| {
                set_planner
                    .solve(&s.problem, PlanRequest { warm_start: Some(&g.states), ..Default::default() })
                    .expect("plan")
                    .iterations
            })
            .sum()
    };
    let homotopy_iterations = homotopy();
    let colregs = || {
        colregs::planner::ColregPlanner::new(s.settings.clone(), Default::default())
            .expect("settings")
            .plan(&s.problem)
            .expect("plan")
    };
    // one seed (a receding horizon's kept seed), from a new planner each time or from the one kept
    let one_seed = colregs::planner::ColregSettings { seeds: 1, ..Default::default() };
    let colregs_new = || {
        colregs::planner::ColregPlanner::new(s.settings.clone(), one_seed.clone())
            .expect("settings")
            .plan(&s.problem)
            .expect("plan")
    };
    let kept = colregs::planner::ColregPlanner::new(s.settings.clone(), one_seed.clone()).expect("settings");
    let colregs_kept = || kept.plan(&s.problem).expect("plan");
    let mut group = c.benchmark_group("replan");
    group.measurement_time(Duration::from_secs(4));
    group.bench_function("wamv_fresh", |b| b.iter(fresh));
    group.bench_function("wamv_continued_stiff", |b| b.iter(&mut warm));
    group.bench_function("wamv_homotopy_set_in_turn", |b| b.iter(&mut homotopy));
    group.bench_function("wamv_colregs_4_seeds", |b| b.iter(colregs));
    group.finish();

    let fresh_ms = median_ms(|| drop(fresh()), 31);
    let warm_ms = median_ms(|| drop(warm()), 31);
    let multi_ms = median_ms(|| _ = std::hint::black_box(homotopy()), 11);
    let colregs_ms = median_ms(|| drop(colregs()), 11);
    println!("\na WAM-V replan, 40 intervals, three targets (median, ms):");
    println!("{:<40} {:>9} {:>11} {:>14}", "", "ms", "iterations", "ms/iteration");
    let per = |ms: f64, it: usize| ms / it.max(1) as f64;
    println!(
        "{:<40} {fresh_ms:>9.3} {:>11} {:>14.3}",
        "afresh (soft, then stiffer rounds)",
        first.iterations,
        per(fresh_ms, first.iterations)
    );
    println!(
        "{:<40} {warm_ms:>9.3} {:>11} {:>14.3}",
        "continued, limits at their stiffest",
        continued.iterations,
        per(warm_ms, continued.iterations)
    );
    println!(
        "{:<40} {multi_ms:>9.3} {homotopy_iterations:>11} {:>14.3}",
        format!("homotopy set, {} starts in turn", guesses.len()),
        per(multi_ms, homotopy_iterations)
    );
    println!("{:<40} {colregs_ms:>9.3} {:>11} {:>14}", "D-GPMP2-COLREGs, 4 seeds", "-", "-");
    // interleaved, so that the machine's drift falls on both alike
    let (mut new_ms, mut kept_ms) = (vec![], vec![]);
    for _ in 0..31 {
        new_ms.push(median_ms(|| drop(colregs_new()), 1));
        kept_ms.push(median_ms(|| drop(colregs_kept()), 1));
    }
    let ratios: Vec<f64> = new_ms.iter().zip(&kept_ms).map(|(a, b)| a / b).collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "D-GPMP2-COLREGs, 1 seed: a new planner {:.3} ms, the planner kept {:.3} ms (new / kept {:.3})",
        median(new_ms),
        median(kept_ms),
        median(ratios)
    );
    println!("(the reference workload took {:.3} ms in this run)", median_ms(reference_workload, 51));
}

criterion_group!(benches, bench);
criterion_main!(benches);
