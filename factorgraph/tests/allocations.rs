//! The optimiser's iteration loop allocates nothing: counted on the optimising thread with
//! `factorgraph::testing::CountingAllocator` between two per-iteration callbacks, on a chain shaped
//! like a planning graph.

use std::sync::Arc;
use std::sync::Mutex;

use factorgraph::testing::chain_problem;
use factorgraph::{GaussNewton, LevenbergMarquardt};

#[global_allocator]
static GLOBAL: factorgraph::testing::CountingAllocator = factorgraph::testing::CountingAllocator;

fn allocations_between_callbacks(run: impl FnOnce(Arc<Mutex<Vec<usize>>>) -> usize) -> (Vec<usize>, usize) {
    let counts = Arc::new(Mutex::new(Vec::with_capacity(1000)));
    let iterations = run(counts.clone());
    let c = counts.lock().unwrap().clone();
    (c.windows(2).map(|w| w[1] - w[0]).collect(), iterations)
}

#[test]
fn no_allocation_inside_the_iteration_loop() {
    factorgraph::testing::track_allocations();
    let (g, v) = chain_problem(200);
    // LM with tight tolerances so it runs several iterations
    let (lm_diffs, lm_iters) = allocations_between_callbacks(|counts| {
        let common = factorgraph::OptimizerParams {
            relative_error_tol: 1e-14,
            absolute_error_tol: 1e-14,
            max_iterations: 8,
            ..Default::default()
        };
        let params = factorgraph::LevenbergMarquardtParams { common, ..Default::default() };
        let mut lm = LevenbergMarquardt::new(params)
            .with_callback(move |_| counts.lock().unwrap().push(factorgraph::testing::allocations()));
        lm.optimize(&g, &v).unwrap().report.iterations
    });
    assert!(lm_iters >= 3, "too few iterations to measure: {lm_iters}");
    assert!(lm_diffs.iter().all(|&d| d == 0), "LM allocations per iteration: {lm_diffs:?}");
    let (gn_diffs, gn_iters) = allocations_between_callbacks(|counts| {
        // zero tolerances: converged only when the error stops changing
        let common = factorgraph::OptimizerParams {
            relative_error_tol: 0.0,
            absolute_error_tol: 0.0,
            max_iterations: 6,
            ..Default::default()
        };
        let params = factorgraph::GaussNewtonParams { common };
        let mut gn = GaussNewton::new(params)
            .with_callback(move |_| counts.lock().unwrap().push(factorgraph::testing::allocations()));
        gn.optimize(&g, &v).unwrap().report.iterations
    });
    assert!(gn_iters >= 3);
    assert!(gn_diffs.iter().all(|&d| d == 0), "GN allocations per iteration: {gn_diffs:?}");
}
