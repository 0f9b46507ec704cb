//! What the three optimisers share (`OptimizerParams` and one loop): the time budget stops each of
//! them before an iteration, and each reports its own state by name (lambda for
//! Levenberg-Marquardt, the trust radius for Dogleg, neither for Gauss-Newton).

use std::sync::{Arc, Mutex};
use std::time::Duration;

use factorgraph::{
    Dogleg, DoglegParams, FactorGraph, GaussNewton, GaussNewtonParams, IterationInfo, LevenbergMarquardt,
    LevenbergMarquardtParams, OptimizerParams, Pose2, Solution, StopReason, Values, X,
};

/// A six-pose ring from a poor guess: several iterations for each method.
fn ring() -> (FactorGraph, Values) {
    factorgraph::testing::pose_ring()
}

type Trace = Arc<Mutex<Vec<IterationInfo>>>;

/// Runs the three methods with `common`, each with a callback recording its iterations.
fn all_three(common: OptimizerParams) -> [(&'static str, Solution, Trace); 3] {
    let (g, v) = ring();
    let traces: [Trace; 3] = Default::default();
    let sink = |t: &Trace| {
        let t = t.clone();
        move |i: &IterationInfo| t.lock().unwrap().push(*i)
    };
    let gn = GaussNewton::new(GaussNewtonParams { common }).with_callback(sink(&traces[0])).optimize(&g, &v);
    let lm = LevenbergMarquardt::new(LevenbergMarquardtParams { common, ..Default::default() })
        .with_callback(sink(&traces[1]))
        .optimize(&g, &v);
    let dl =
        Dogleg::new(DoglegParams { common, ..Default::default() }).with_callback(sink(&traces[2])).optimize(&g, &v);
    let [t0, t1, t2] = traces;
    [("gauss-newton", gn.unwrap(), t0), ("levenberg-marquardt", lm.unwrap(), t1), ("dogleg", dl.unwrap(), t2)]
}

#[test]
fn a_spent_time_budget_stops_every_method_before_its_first_iteration() {
    let (_, initial) = ring();
    for (name, s, trace) in all_three(OptimizerParams { time_budget: Some(Duration::ZERO), ..Default::default() }) {
        assert_eq!(s.report.stop_reason, StopReason::TimeBudget, "{name}");
        assert!(!s.report.stop_reason.converged(), "{name}");
        assert_eq!(s.report.iterations, 0, "{name}");
        assert!(trace.lock().unwrap().is_empty(), "{name}");
        assert_eq!(s.report.final_error, s.report.initial_error, "{name}");
        assert_eq!(s.values.get::<Pose2>(X(3)).unwrap(), initial.get::<Pose2>(X(3)).unwrap(), "{name}");
    }
}

#[test]
fn an_ample_time_budget_changes_nothing() {
    let free = all_three(OptimizerParams::default());
    let budget = all_three(OptimizerParams { time_budget: Some(Duration::from_secs(600)), ..Default::default() });
    for ((name, a, _), (_, b, _)) in free.iter().zip(&budget) {
        assert!(a.report.stop_reason.converged(), "{name}: {:?}", a.report);
        assert_eq!(a.report.iterations, b.report.iterations, "{name}");
        assert_eq!(a.report.final_error.to_bits(), b.report.final_error.to_bits(), "{name}");
    }
}

#[test]
fn each_method_reports_its_own_state_by_name() {
    let [(_, gn, gn_trace), (_, lm, lm_trace), (_, dl, dl_trace)] = all_three(OptimizerParams::default());
    assert_eq!((gn.report.lambda, gn.report.trust_radius), (None, None));
    assert!(lm.report.lambda.is_some_and(|l| l > 0.0) && lm.report.trust_radius.is_none());
    assert!(dl.report.trust_radius.is_some_and(|d| d > 0.0) && dl.report.lambda.is_none());
    for (trace, iterations) in [(&gn_trace, gn.report.iterations), (&lm_trace, lm.report.iterations)] {
        assert_eq!(trace.lock().unwrap().len(), iterations);
    }
    let dl_trace = dl_trace.lock().unwrap();
    assert_eq!(dl_trace.len(), dl.report.iterations);
    assert!(dl_trace.iter().all(|i| i.trust_radius.is_some() && i.lambda.is_none()));
    assert_eq!(dl_trace.last().and_then(|i| i.trust_radius), dl.report.trust_radius);
    assert!(lm_trace.lock().unwrap().iter().all(|i| i.lambda.is_some() && i.trust_radius.is_none()));
}
