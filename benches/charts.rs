//! Plans on real charts (`scenarios/charts/`: the Drøbak narrows 600 × 800 cells, Trondheim
//! harbour 800 × 600, Vaxholm's archipelago 1000 × 1000) where the straight line runs into land: the route search through the
//! water alone (`Planner::land_routes`), the plan from the straight line only (the paper's single
//! start: what a plan cost before the land-aware starts, infeasible here), and the plan with them.
//! The three are timed interleaved, round by round, and the medians printed with the land-aware
//! start's cost beyond the straight-line plan.

mod timing;

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planning::planner::{Planner, PlannerSettings};
use planning::scenario::Scenario;
use timing::{median_ms, reference_workload};

fn load(name: &str) -> Scenario {
    Scenario::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/charts").join(name)).expect("scenario")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let charts = [load("drobak_narrows.toml"), load("trondheim_harbour.toml"), load("vaxholm_archipelago.toml")];
    let mut group = c.benchmark_group("charts");
    group.measurement_time(Duration::from_secs(4));
    for s in &charts {
        let planner = Planner::new(s.settings.clone()).expect("settings");
        group.bench_function(format!("{}_routes", s.name), |b| {
            b.iter(|| planner.land_routes(&s.problem).expect("routes"))
        });
        group.bench_function(format!("{}_plan", s.name), |b| {
            b.iter(|| Planner::new(s.settings.clone()).expect("settings").plan(&s.problem, None).expect("plan"))
        });
    }
    group.finish();

    println!("\nplans on real charts, interleaved, 21 rounds (median ms):");
    println!(
        "{:<22} {:>10} {:>16} {:>12} {:>14} {:>10}",
        "chart", "routes", "straight only", "land-aware", "land-aware −", "path m"
    );
    for s in &charts {
        let single = PlannerSettings { multi_start: false, ..s.settings.clone() };
        let (mut routes, mut straight, mut aware) = (vec![], vec![], vec![]);
        let mut path = 0.0;
        for _ in 0..21 {
            let planner = Planner::new(s.settings.clone()).expect("settings");
            routes.push(median_ms(|| drop(planner.land_routes(&s.problem).expect("routes")), 1));
            straight
                .push(median_ms(|| drop(Planner::new(single.clone()).expect("settings").plan(&s.problem, None)), 1));
            aware.push(median_ms(
                || {
                    let plan =
                        Planner::new(s.settings.clone()).expect("settings").plan(&s.problem, None).expect("plan");
                    assert!(plan.feasible(), "{}: {:?}", s.name, plan.infeasibilities);
                    path = plan.path_length_m;
                },
                1,
            ));
        }
        let (r, a, b) = (median(routes), median(straight), median(aware));
        println!("{:<22} {r:>10.2} {a:>16.2} {b:>12.2} {:>14.2} {path:>10.0}", s.name, b - a);
    }
    println!("(the reference workload took {:.3} ms in this run)", median_ms(reference_workload, 51));
}

criterion_group!(benches, bench);
criterion_main!(benches);
