//! The optimiser's iteration loop allocates nothing: counted with a global allocator between two
//! per-iteration callbacks, on a chain shaped like a planning graph. (One test in this binary, so no
//! other thread allocates meanwhile.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use factorgraph::testing::chain_problem;
use factorgraph::{GaussNewton, LevenbergMarquardt};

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

fn allocations_between_callbacks(run: impl FnOnce(Arc<Mutex<Vec<usize>>>) -> usize) -> (Vec<usize>, usize) {
    let counts = Arc::new(Mutex::new(Vec::with_capacity(1000)));
    let iterations = run(counts.clone());
    let c = counts.lock().unwrap().clone();
    (c.windows(2).map(|w| w[1] - w[0]).collect(), iterations)
}

#[test]
fn no_allocation_inside_the_iteration_loop() {
    TRACKED.with(|t| t.set(true));
    let (g, v) = chain_problem(200);
    // LM with tight tolerances so it runs several iterations
    let (lm_diffs, lm_iters) = allocations_between_callbacks(|counts| {
        let params = factorgraph::LevenbergMarquardtParams {
            relative_error_tol: 1e-14,
            absolute_error_tol: 1e-14,
            max_iterations: 8,
            ..Default::default()
        };
        let mut lm = LevenbergMarquardt::new(params)
            .with_callback(move |_| counts.lock().unwrap().push(ALLOCATIONS.load(Ordering::Relaxed)));
        lm.optimize(&g, &v).unwrap().report.iterations
    });
    assert!(lm_iters >= 3, "too few iterations to measure: {lm_iters}");
    assert!(lm_diffs.iter().all(|&d| d == 0), "LM allocations per iteration: {lm_diffs:?}");
    let (gn_diffs, gn_iters) = allocations_between_callbacks(|counts| {
        // negative tolerances: never converged, so all `max_iterations` run
        let params = factorgraph::GaussNewtonParams {
            relative_error_tol: -1.0,
            absolute_error_tol: -1.0,
            max_iterations: 6,
            ..Default::default()
        };
        let mut gn = GaussNewton::new(params)
            .with_callback(move |_| counts.lock().unwrap().push(ALLOCATIONS.load(Ordering::Relaxed)));
        gn.optimize(&g, &v).unwrap().report.iterations
    });
    assert!(gn_iters >= 3);
    assert!(gn_diffs.iter().all(|&d| d == 0), "GN allocations per iteration: {gn_diffs:?}");
}
