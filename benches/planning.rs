//! The planner against the C++ gpmp2 anchor (`data/anchors/README.md`, measured on this
//! kind of machine): SDF construction on the 500 × 500 P2 map, graph build + optimisation of P1 and
//! P2 (a fresh planner each time, as gpmp2's batch planner), and a warm-started re-plan of P2 that
//! reuses the graph structure and symbolic factorisation (the receding-horizon case). Prints the
//! medians and the ratios against the anchor's numbers; then the paper's Table 8 / 100 × 100 timings
//! and D-GPMP2-COLREGs.

mod timing;

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planning::planner::Planner;
use planning::scenario::Scenario;
use planning::sdf::SignedDistanceField;
use timing::{median_ms, reference_workload};

/// The paper's Table 9 (lake with a target, ms): static likelihood (SDF), dynamic model, factor
/// graph, MAP estimation; and its DWA comparison's D-GPMP2 time (§6.8).
const PAPER_T9: [f64; 4] = [3.9, 9.7, 13.9, 11.8];
const PAPER_DWA_CASE_MS: f64 = 28.9;

/// gpmp2's medians, ms: SDF (exact EDT in C++), P1 build + LM, P2 build + LM.
const ANCHOR_SDF_MS: f64 = 7.4;
const ANCHOR_P1_MS: f64 = 0.77 + 3.75;
const ANCHOR_P2_MS: f64 = 19.0 + 7.27;

fn load(name: &str) -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)).expect("scenario")
}

/// The risk fields of every target at every support and interpolated time (the dynamic model).
fn dynamic_model(s: &Scenario) -> Vec<planning::dynamic::RiskField> {
    let st = &s.settings;
    let steps = st.intervals * (st.interpolation_points + 1);
    let dt = st.total_time_s / steps as f64;
    (0..=steps).flat_map(|j| s.problem.targets.iter().map(move |t| st.dynamic.field(t, j as f64 * dt))).collect()
}

/// SDF, dynamic model and plan of a scenario from its occupancy grid (what the paper's Table 9 sums).
fn end_to_end(s: &Scenario) -> planning::planner::Plan {
    let sdf = std::sync::Arc::new(SignedDistanceField::from_grid(&s.grid));
    let problem = planning::planner::Problem { sdf, ..s.problem.clone() };
    Planner::new(s.settings.clone()).expect("settings").plan(&problem, None).expect("plan")
}

/// A scenario planned as gpmp2 plans it: from its one straight-line start (our multi-start also
/// plans from the route round the islands its straight line crosses, which gpmp2 does not have).
fn single_start(mut s: Scenario) -> Scenario {
    s.settings.multi_start = false;
    s
}

fn bench(c: &mut Criterion) {
    let p1 = single_start(load("anchors/p1.toml"));
    let p2 = single_start(load("anchors/p2.toml"));
    let t8 = load("paper/table8_lake.toml");
    let t4 = load("paper/table4_speed_5.toml");
    let mut group = c.benchmark_group("planning");
    group.measurement_time(Duration::from_secs(4));
    group.bench_function("sdf_500x500", |b| b.iter(|| SignedDistanceField::from_grid(&p2.grid)));
    group.bench_function("p1_build_and_optimise", |b| {
        b.iter(|| Planner::new(p1.settings.clone()).expect("settings").plan(&p1.problem, None).expect("plan"))
    });
    group.bench_function("p2_build_and_optimise", |b| {
        b.iter(|| Planner::new(p2.settings.clone()).expect("settings").plan(&p2.problem, None).expect("plan"))
    });
    let mut replanner = Planner::new(p2.settings.clone()).expect("settings");
    let first = replanner.plan(&p2.problem, None).expect("plan");
    group.bench_function("p2_replan_warm_start", |b| {
        b.iter(|| replanner.plan(&p2.problem, Some(&first.support)).expect("plan"))
    });
    group.bench_function("table8_dynamic_model", |b| b.iter(|| dynamic_model(&t8)));
    group.bench_function("table8_end_to_end", |b| b.iter(|| end_to_end(&t8)));
    group.bench_function("table4_5mps_plan", |b| {
        b.iter(|| Planner::new(t4.settings.clone()).expect("settings").plan(&t4.problem, None).expect("plan"))
    });
    group.bench_function("table4_5mps_end_to_end", |b| b.iter(|| end_to_end(&t4)));
    let head_on = load("colregs/head_on.toml");
    let imazu13 = load("encounters/imazu_13.toml");
    let colregs = |s: &Scenario| {
        colregs::planner::ColregPlanner::new(s.settings.clone(), Default::default())
            .expect("settings")
            .plan(&s.problem)
            .expect("plan")
    };
    group.bench_function("colregs_head_on_4_seeds", |b| b.iter(|| colregs(&head_on)));
    group.bench_function("colregs_imazu13_4_seeds", |b| b.iter(|| colregs(&imazu13)));
    group.finish();

    let sdf = median_ms(|| drop(SignedDistanceField::from_grid(&p2.grid)), 51);
    let phase = |s: &Scenario| {
        let mut plans = Vec::new();
        let ms = median_ms(
            || plans.push(Planner::new(s.settings.clone()).expect("settings").plan(&s.problem, None).expect("plan")),
            51,
        );
        (ms, plans.pop().expect("plan"))
    };
    let (p1_ms, p1_plan) = phase(&p1);
    let (p2_ms, p2_plan) = phase(&p2);
    let replan = median_ms(|| drop(replanner.plan(&p2.problem, Some(&first.support)).expect("plan")), 51);
    println!("\nplanner against the gpmp2 anchor (median of 51, ms):");
    println!("{:<34} {:>9} {:>9} {:>12}", "", "ours", "gpmp2", "gpmp2/ours");
    println!("{:<34} {:>9.3} {:>9.3} {:>12.1}", "SDF 500 x 500", sdf, ANCHOR_SDF_MS, ANCHOR_SDF_MS / sdf);
    println!(
        "{:<34} {:>9.3} {:>9.3} {:>12.1}",
        "P1 build + optimise (whole plan)",
        p1_ms,
        ANCHOR_P1_MS,
        ANCHOR_P1_MS / p1_ms
    );
    println!(
        "{:<34} {:>9.3} {:>9.3} {:>12.1}",
        "P2 build + optimise (whole plan)",
        p2_ms,
        ANCHOR_P2_MS,
        ANCHOR_P2_MS / p2_ms
    );
    println!("{:<34} {:>9.3} {:>9} {:>12}", "P2 re-plan, warm start", replan, "-", "-");
    let t8_sdf = median_ms(|| drop(SignedDistanceField::from_grid(&t8.grid)), 51);
    let t8_dyn = median_ms(|| drop(dynamic_model(&t8)), 51);
    let t8_e2e = median_ms(|| drop(end_to_end(&t8)), 51);
    let t4_plan = median_ms(|| drop(Planner::new(t4.settings.clone()).expect("settings").plan(&t4.problem, None)), 51);
    let t4_e2e = median_ms(|| drop(end_to_end(&t4)), 51);
    let mut t4_replanner = Planner::new(t4.settings.clone()).expect("settings");
    let t4_first = t4_replanner.plan(&t4.problem, None).expect("plan");
    let t4_warm = median_ms(|| drop(t4_replanner.plan(&t4.problem, Some(&t4_first.support))), 51);
    let paper_total: f64 = PAPER_T9.iter().sum();
    println!("\nD-GPMP2 against the paper (median of 51, ms):");
    println!("{:<34} {:>9} {:>9} {:>12}", "", "ours", "paper", "paper/ours");
    for (name, ours, paper) in [
        ("Table 8: SDF 500 x 500", t8_sdf, PAPER_T9[0]),
        ("Table 8: dynamic model", t8_dyn, PAPER_T9[1]),
        ("Table 8: end to end", t8_e2e, paper_total),
        ("Table 4 (5 m/s): plan", t4_plan, PAPER_DWA_CASE_MS),
        ("Table 4 (5 m/s): end to end", t4_e2e, PAPER_DWA_CASE_MS),
        ("Table 4 (5 m/s): warm re-plan", t4_warm, PAPER_DWA_CASE_MS),
    ] {
        println!("{name:<34} {ours:>9.3} {paper:>9.1} {:>12.1}", paper / ours);
    }
    println!("(the paper's 100 x 100 figure is its DWA comparison's 28.9 ms, the same map and target speed)");
    println!(
        "\nthe speed goals of the planner issues (same medians; the reference workload took {:.3} ms in this run):",
        median_ms(reference_workload, 51)
    );
    println!("{:<34} {:>9} {:>9}", "", "ours", "goal");
    for (name, ours, goal) in [
        ("SDF 500 x 500", sdf, 2.0),
        ("P1 build + optimise", p1_ms, 0.3),
        ("P2 build + optimise", p2_ms, 2.6),
        ("Table 8: dynamic model", t8_dyn, 0.05),
        ("Table 8: end to end", t8_e2e, 5.0),
        ("Table 4 (5 m/s): end to end", t4_e2e, 0.5),
    ] {
        println!("{name:<34} {ours:>9.3} {goal:>9.2} {}", if ours <= goal { "met" } else { "not met" });
    }
    let dwa_case = load("paper/dwa_comparison.toml");
    let (a, b) = (dwa_case.problem.start, dwa_case.problem.goal);
    let dwa = || {
        sim::baselines::dwa::run(
            nalgebra::Vector2::new(a[0], a[1]),
            nalgebra::Vector2::new(b[0], b[1]),
            &dwa_case.problem.targets,
            &Default::default(),
        )
    };
    let dwa_run = dwa();
    let dwa_ms = median_ms(|| drop(dwa()), 21);
    let gp_plan =
        Planner::new(dwa_case.settings.clone()).expect("settings").plan(&dwa_case.problem, None).expect("plan");
    let gp_ms = median_ms(
        || drop(Planner::new(dwa_case.settings.clone()).expect("settings").plan(&dwa_case.problem, None)),
        51,
    );
    println!("\nthe paper's DWA comparison (median, ms; DWA's time is its whole run of {} windows):", dwa_run.cycles);
    println!("{:<12} {:>9} {:>10} {:>12} {:>12}", "", "path m", "time ms", "paper path", "paper ms");
    println!("{:<12} {:>9.1} {:>10.3} {:>12} {:>12}", "D-GPMP2", gp_plan.path_length_m, gp_ms, 64.4, 28.9);
    println!("{:<12} {:>9.1} {:>10.3} {:>12} {:>12}", "DWA", dwa_run.path_length_m, dwa_ms, 67.8, 68.2);
    println!(
        "DWA / D-GPMP2: path {:.2}, time {:.1} (paper: 1.05, 2.4)",
        dwa_run.path_length_m / gp_plan.path_length_m,
        dwa_ms / gp_ms
    );
    let ho = median_ms(|| drop(colregs(&head_on)), 21);
    let im = median_ms(|| drop(colregs(&imazu13)), 21);
    let ho_plain =
        median_ms(|| drop(Planner::new(head_on.settings.clone()).expect("settings").plan(&head_on.problem, None)), 21);
    println!(
        "\nD-GPMP2-COLREGs, 4 seeds on 2 threads (median of 21, ms): head-on {ho:.3} (D-GPMP2 {ho_plain:.3}, ratio {:.1}), Imazu 13 (three ships) {im:.3}",
        ho / ho_plain
    );
    println!(
        "P1: {} iterations, error {:.7} (gpmp2 6, 21.6000009); P2: {} iterations, error {:.5}, path {:.1} m, clearance {:.3} m (gpmp2 8, 4.52412, 195.6 m, 19.955 m)",
        p1_plan.iterations,
        p1_plan.final_error,
        p2_plan.iterations,
        p2_plan.final_error,
        p2_plan.path_length_m,
        p2_plan.min_clearance_m
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
