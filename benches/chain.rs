//! A 200-state chain of 4-dimensional states (the shape of a planning graph): time per
//! Levenberg-Marquardt iteration with the cached symbolic factorisation, and heap allocations inside
//! the iteration loop (counted between per-iteration callbacks; the goal is none).

use std::sync::{Arc, Mutex};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use factorgraph::testing::chain_problem;
use factorgraph::{LevenbergMarquardt, LevenbergMarquardtParams};

#[global_allocator]
static GLOBAL: factorgraph::testing::CountingAllocator = factorgraph::testing::CountingAllocator;

fn params() -> LevenbergMarquardtParams {
    // fixed work per call: five iterations, never converged early
    let common = factorgraph::OptimizerParams {
        relative_error_tol: 0.0,
        absolute_error_tol: 0.0,
        max_iterations: 5,
        ..Default::default()
    };
    LevenbergMarquardtParams { common, ..Default::default() }
}

fn bench(c: &mut Criterion) {
    let (graph, values) = chain_problem(200);
    let mut lm = LevenbergMarquardt::new(params());
    lm.optimize(&graph, &values).expect("chain optimises"); // builds the workspace once

    c.bench_function("chain200/lm_iteration_cached_symbolic", |b| {
        b.iter_custom(|n| {
            let mut in_loop = Duration::ZERO;
            for _ in 0..n {
                let r = lm.optimize(&graph, &values).expect("chain optimises").report;
                assert!(r.symbolic_reused);
                in_loop += (r.times.linearize + r.times.solve + r.times.error) / r.iterations as u32;
            }
            in_loop
        })
    });
    c.bench_function("chain200/lm_5_iterations_whole_call", |b| b.iter(|| lm.optimize(&graph, &values)));

    factorgraph::testing::track_allocations();
    let counts = Arc::new(Mutex::new(Vec::with_capacity(64)));
    let sink = counts.clone();
    let mut counted = LevenbergMarquardt::new(params())
        .with_callback(move |_| sink.lock().expect("lock").push(factorgraph::testing::allocations()));
    counted.optimize(&graph, &values).expect("chain optimises");
    let c = counts.lock().expect("lock");
    let per_iteration: Vec<usize> = c.windows(2).map(|w| w[1] - w[0]).collect();
    println!("chain200: heap allocations inside each LM iteration: {per_iteration:?} (goal: all zero)");
}

criterion_group!(benches, bench);
criterion_main!(benches);
