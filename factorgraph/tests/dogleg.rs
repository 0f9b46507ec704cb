//! Dogleg on graphs built here: the error never increases, a system without a Gauss-Newton step
//! (no anchor: H is singular) still descends through the Cauchy point, and bad parameters are named.

use factorgraph::{BetweenFactor, Dogleg, DoglegParams, FactorGraph, NoiseModel, Pose2, PriorFactor, Values, X};
use std::sync::{Arc, Mutex};

/// A ring of `n` poses with a loop closure, and a poor initial guess (headings off by 0.4 rad each).
fn ring(n: u64, anchored: bool) -> (FactorGraph, Values) {
    let mut g = FactorGraph::new();
    let step = Pose2::new(1.0, 0.0, std::f64::consts::TAU / n as f64);
    let noise = NoiseModel::diagonal(&[0.1, 0.1, 0.05]).unwrap();
    if anchored {
        g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3).unwrap()).unwrap()).unwrap();
    }
    for i in 0..n {
        g.add(BetweenFactor::new(X(i), X((i + 1) % n), step, noise.clone()).unwrap()).unwrap();
    }
    let mut v = Values::new();
    for i in 0..n {
        v.insert(X(i), Pose2::new(i as f64, 0.3 * i as f64, 0.4 * i as f64)).unwrap();
    }
    (g, v)
}

fn errors(params: DoglegParams, g: &FactorGraph, v: &Values) -> (Vec<f64>, factorgraph::Solution) {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let sink = seen.clone();
    let s = Dogleg::new(params).with_callback(move |i| sink.lock().unwrap().push(i.error)).optimize(g, v).unwrap();
    let e = seen.lock().unwrap().clone();
    (e, s)
}

#[test]
fn the_error_never_increases_and_reaches_the_optimum() {
    let (g, v) = ring(20, true);
    let (trace, s) = errors(DoglegParams::default(), &g, &v);
    assert!(s.report.initial_error > 1e3);
    let mut last = s.report.initial_error;
    for e in trace {
        assert!(e <= last, "error rose from {last} to {e}");
        last = e;
    }
    assert!(s.report.stop_reason.converged(), "{:?}", s.report);
    assert!(s.report.final_error < 1e-8, "{}", s.report.final_error);
    // a tiny initial radius grows threefold per good step and gets there too
    let (_, small) = errors(DoglegParams { delta_initial: 1e-3, ..Default::default() }, &g, &v);
    assert!(small.report.final_error < 1e-8 && small.report.iterations > s.report.iterations);
}

#[test]
fn without_an_anchor_it_descends_through_the_cauchy_point() {
    // H is singular (the whole ring may move): no Gauss-Newton step exists
    let (g, v) = ring(8, false);
    let gn = factorgraph::GaussNewton::default().optimize(&g, &v);
    assert!(gn.is_err(), "Gauss-Newton should find the system indefinite");
    let (_, s) = errors(
        DoglegParams {
            common: factorgraph::OptimizerParams { max_iterations: 500, ..Default::default() },
            ..Default::default()
        },
        &g,
        &v,
    );
    assert!(s.report.final_error < 1e-3 * s.report.initial_error, "{:?}", s.report);
}

#[test]
fn bad_parameters_are_named() {
    let (g, v) = ring(4, true);
    for (p, name) in [
        (DoglegParams { delta_initial: f64::NAN, ..Default::default() }, "delta_initial"),
        (DoglegParams { delta_min: 0.0, ..Default::default() }, "delta_min"),
        (
            DoglegParams {
                common: factorgraph::OptimizerParams { relative_error_tol: -1.0, ..Default::default() },
                ..Default::default()
            },
            "relative_error_tol",
        ),
    ] {
        let e = Dogleg::new(p).optimize(&g, &v).expect_err("refused").to_string();
        assert!(e.contains(name) && e.contains("allowed range"), "{e}");
    }
}
