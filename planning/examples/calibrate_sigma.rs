//! Sweeps the dynamic-obstacle sigma (unit-peak risk) over the paper's scenarios and a seeded
//! random suite, in both prediction modes, and prints success rate, median separation / R and median
//! path length per sigma: the evidence for `PlannerSettings::dynamic_sigma`'s default.
//!
//! `cargo run --release -p dgpmp2-planning --example calibrate_sigma [N_RANDOM] [--stretch]`
//! (`--stretch`: keep the speed stretch under constant-velocity prediction).

use planning::scenario::{Scenario, scenario_files};
use planning::suite::{modes, random_encounter, run_case};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stretch = args.iter().any(|a| a == "--stretch");
    let n: u64 = args.iter().find(|a| !a.starts_with("--")).map(|s| s.parse()).transpose()?.unwrap_or(100);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper");
    let paper: Vec<Scenario> = scenario_files(&dir)?.iter().map(Scenario::load).collect::<Result<_, _>>()?;
    println!("sigma   mode                suite   success  sep/R  path/straight");
    for sigma in [2.0, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005] {
        for mode in modes() {
            for (suite, cases) in [("paper", true), ("random", false)] {
                let (mut ok, mut total, mut sep, mut ratio) = (0, 0, vec![], vec![]);
                let mut run =
                    |name: &str, p: &planning::planner::Problem, s: &planning::planner::PlannerSettings, cell| {
                        let mut s = s.clone();
                        s.dynamic_sigma = sigma;
                        s.dynamic.stretch_with_prediction = stretch;
                        let r = run_case(name, p, &s, cell, mode).expect("plan").0;
                        total += 1;
                        ok += r.success as usize;
                        sep.extend(r.min_separation_over_r);
                        ratio.push(r.path_length_m / (p.goal.fixed_rows::<2>(0) - p.start.fixed_rows::<2>(0)).norm());
                    };
                if cases {
                    for s in &paper {
                        run(&s.name, &s.problem, &s.settings, s.grid.cell());
                    }
                } else {
                    for k in 0..n {
                        let (name, p, s) = random_encounter(k, &Default::default());
                        run(&name, &p, &s, 1.0);
                    }
                }
                println!(
                    "{sigma:<7} {:<19} {suite:<7} {:>3}/{:<3}  {:>5.2}  {:>5.2}",
                    mode.0,
                    ok,
                    total,
                    median(&mut sep),
                    median(&mut ratio)
                );
            }
        }
    }
    Ok(())
}
