//! A 200-state chain of 4-dimensional states (the shape of a planning graph): time per
//! Levenberg-Marquardt iteration with the cached symbolic factorisation, and heap allocations inside
//! the iteration loop (counted between per-iteration callbacks; the goal is none).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use factorgraph::testing::chain_problem;
use factorgraph::{LevenbergMarquardt, LevenbergMarquardtParams};

/// Counts allocations made by threads that opted in (so the test harness's own threads, which may
/// format output at any moment, are not counted).
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static TRACKED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if TRACKED.try_with(|t| t.get()).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn params() -> LevenbergMarquardtParams {
    // fixed work per call: five iterations, never converged early
    LevenbergMarquardtParams {
        relative_error_tol: -1.0,
        absolute_error_tol: -1.0,
        max_iterations: 5,
        ..Default::default()
    }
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

    TRACKED.with(|t| t.set(true));
    let counts = Arc::new(Mutex::new(Vec::with_capacity(64)));
    let sink = counts.clone();
    let mut counted = LevenbergMarquardt::new(params())
        .with_callback(move |_| sink.lock().expect("lock").push(ALLOCATIONS.load(Ordering::Relaxed)));
    counted.optimize(&graph, &values).expect("chain optimises");
    let c = counts.lock().expect("lock");
    let per_iteration: Vec<usize> = c.windows(2).map(|w| w[1] - w[0]).collect();
    println!("chain200: heap allocations inside each LM iteration: {per_iteration:?} (goal: all zero)");
}

criterion_group!(benches, bench);
criterion_main!(benches);
