//! Hostile inputs (the reproducers of `data/robustness/`, library side): every optimisation ends,
//! in time, with a named error or a finite answer; no parameter or noise model lets a NaN through.

use std::sync::mpsc;
use std::time::Duration;

use factorgraph::g2o::PoseGraph2;
use factorgraph::{
    BetweenFactor, Cauchy, Error, Factor1, FactorGraph, GaussNewton, GaussNewtonParams, GemanMcClure, Huber,
    LevenbergMarquardt, LevenbergMarquardtParams, NoiseModel, OptimizerParams, PriorFactor, Residual1, Solution, Tukey,
    Values, X,
};
use nalgebra::{DMatrix, SMatrix, Vector1, Vector2};

/// Runs `f` on another thread and fails the test if it takes longer than 10 s (a hang).
fn within_time<T: Send + 'static>(name: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(10)).unwrap_or_else(|_| panic!("{name}: no answer within 10 s (a hang)"))
}

/// A named error, or an answer whose error and values are all finite.
fn honest(name: &str, r: &Result<Solution, Error>) {
    if let Ok(s) = r {
        assert!(s.report.final_error.is_finite(), "{name}: Ok with final error {}", s.report.final_error);
        assert!(s.report.initial_error.is_finite(), "{name}: Ok with initial error {}", s.report.initial_error);
        assert!(s.values.is_finite(), "{name}: Ok with non-finite values");
    }
}

fn vals(pairs: &[(u64, [f64; 2])]) -> Values {
    let mut v = Values::new();
    for (k, p) in pairs {
        v.insert(X(*k), Vector2::new(p[0], p[1])).unwrap();
    }
    v
}

fn gauge_free() -> (FactorGraph, Values) {
    let mut g = FactorGraph::new();
    g.add(BetweenFactor::new(X(0), X(1), Vector2::new(1.0, 0.0), NoiseModel::unit(2)).unwrap()).unwrap();
    (g, vals(&[(0, [0.0, 0.0]), (1, [5.0, 0.0])]))
}

/// Finite near the start, NaN once the variable passes `limit` (every full step is NaN).
struct NanAfter(f64);
impl Residual1<1, 1> for NanAfter {
    type V1 = Vector1<f64>;
    fn residual(&self, x: &Vector1<f64>, j: Option<&mut SMatrix<f64, 1, 1>>) -> Vector1<f64> {
        let bad = x[0] > self.0;
        if let Some(j) = j {
            j[(0, 0)] = if bad { f64::NAN } else { 1.0 };
        }
        Vector1::new(if bad { f64::NAN } else { x[0] - 10.0 })
    }
}

fn nan_trials() -> (FactorGraph, Values) {
    let mut g = FactorGraph::new();
    g.add(Factor1::new([X(0)], NoiseModel::unit(1), NanAfter(0.5)).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Vector1::new(0.0)).unwrap();
    (g, v)
}

#[test]
fn lambda_parameters_that_used_to_hang_are_named_errors() {
    let cases: Vec<(&str, LevenbergMarquardtParams)> = vec![
        ("lambda_initial", LevenbergMarquardtParams { lambda_initial: 0.0, ..Default::default() }),
        ("lambda_factor", LevenbergMarquardtParams { lambda_factor: 1.0, ..Default::default() }),
        ("lambda_initial", LevenbergMarquardtParams { lambda_initial: f64::NAN, ..Default::default() }),
        ("lambda_initial", LevenbergMarquardtParams { lambda_initial: 1e308, ..Default::default() }),
        ("lambda_upper_bound", LevenbergMarquardtParams { lambda_upper_bound: f64::INFINITY, ..Default::default() }),
        (
            "relative_error_tol",
            LevenbergMarquardtParams {
                common: OptimizerParams { relative_error_tol: -1.0, ..Default::default() },
                ..Default::default()
            },
        ),
        ("min_model_fidelity", LevenbergMarquardtParams { min_model_fidelity: f64::NAN, ..Default::default() }),
        ("min_diagonal", LevenbergMarquardtParams { min_diagonal: 0.0, ..Default::default() }),
    ];
    for (field, p) in cases {
        for (g, v) in [gauge_free(), nan_trials()] {
            let r = within_time(field, move || LevenbergMarquardt::new(p).optimize(&g, &v));
            match r {
                Err(Error::OutOfRange { what, allowed, .. }) => {
                    assert!(what.ends_with(field), "{what} for {field}");
                    assert!(!allowed.is_empty());
                }
                other => panic!("{field}: expected a range error, got {other:?}"),
            }
        }
    }
    let bad = GaussNewtonParams { common: OptimizerParams { absolute_error_tol: f64::NAN, ..Default::default() } };
    let (g, v) = gauge_free();
    assert!(matches!(GaussNewton::new(bad).optimize(&g, &v), Err(Error::OutOfRange { .. })));
}

#[test]
fn every_trial_non_finite_ends_with_lambda_at_its_bound() {
    let (g, v) = nan_trials();
    let s = within_time("nan trials", move || LevenbergMarquardt::default().optimize(&g, &v)).unwrap();
    honest("nan trials", &Ok(s.clone()));
    assert!(!s.report.stop_reason.converged(), "{:?}", s.report.stop_reason);
    // Gauss-Newton takes the NaN step and says so
    let (g, v) = nan_trials();
    let e = GaussNewton::default().optimize(&g, &v).unwrap_err();
    assert!(matches!(&e, Error::Diverged(m) if m.contains("step 1")), "{e}");
}

#[test]
fn many_accepted_steps_never_drive_lambda_to_zero() {
    // λ/10 per accepted step underflows to 0 after ~330 steps, and 0 · 10 stays 0 on the next
    // rejection: a zero floor hung the search. A slowly converging problem with tolerances off.
    struct Slow;
    impl Residual1<1, 1> for Slow {
        type V1 = Vector1<f64>;
        fn residual(&self, x: &Vector1<f64>, j: Option<&mut SMatrix<f64, 1, 1>>) -> Vector1<f64> {
            if let Some(j) = j {
                j[(0, 0)] = 4.0 * x[0].powi(3);
            }
            Vector1::new(x[0].powi(4))
        }
    }
    let mut g = FactorGraph::new();
    g.add(Factor1::new([X(0)], NoiseModel::unit(1), Slow).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Vector1::new(1.0)).unwrap();
    let common = OptimizerParams {
        max_iterations: 2000,
        relative_error_tol: 0.0,
        absolute_error_tol: 0.0,
        ..Default::default()
    };
    let p = LevenbergMarquardtParams { common, lambda_initial: 1e-5, ..Default::default() };
    let r = within_time("lambda underflow", move || LevenbergMarquardt::new(p).optimize(&g, &v));
    honest("lambda underflow", &r);
    assert!(r.unwrap().report.lambda.is_some_and(|l| l > 0.0));
}

#[test]
fn noise_models_outside_their_range_are_refused() {
    for s in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300, 1e300] {
        let e = NoiseModel::isotropic(2, s).unwrap_err();
        assert!(matches!(&e, Error::OutOfRange { what, .. } if what.contains("sigma")), "{s}: {e}");
        assert!(NoiseModel::diagonal(&[1.0, s]).is_err(), "{s}");
    }
    for p in [0.0, 1e-320, 1e300, f64::NAN] {
        assert!(NoiseModel::diagonal_precisions(&[p, 1.0]).is_err(), "precision {p}");
    }
    assert!(NoiseModel::from_covariance(DMatrix::from_diagonal_element(2, 2, 1e-300)).is_err());
    assert!(NoiseModel::from_information(DMatrix::from_diagonal_element(2, 2, 1e-320)).is_err());
    assert!(NoiseModel::from_information(DMatrix::zeros(2, 2)).is_err());
    for k in [0.0, -1.0, f64::NAN, 1e-300, 1e300] {
        let errors = [Huber::new(k).err(), Cauchy::new(k).err(), Tukey::new(k).err(), GemanMcClure::new(k).err()];
        for e in errors {
            let e = e.expect("refused");
            assert!(e.to_string().contains("allowed range"), "{k}: {e}");
        }
    }
    let robust = NoiseModel::robust(Huber::new(1.0).unwrap(), NoiseModel::unit(2)).unwrap();
    assert!(NoiseModel::robust(Cauchy::new(1.0).unwrap(), robust).is_err());
}

#[test]
fn kernels_at_the_ends_of_their_range_give_finite_answers() {
    let (lo, hi) = factorgraph::robust::PARAMETER_RANGE;
    for k in [lo, hi] {
        let kernels: [(&str, NoiseModel); 4] = [
            ("Huber", NoiseModel::robust(Huber::new(k).unwrap(), NoiseModel::unit(2)).unwrap()),
            ("Cauchy", NoiseModel::robust(Cauchy::new(k).unwrap(), NoiseModel::unit(2)).unwrap()),
            ("Tukey", NoiseModel::robust(Tukey::new(k).unwrap(), NoiseModel::unit(2)).unwrap()),
            ("GemanMcClure", NoiseModel::robust(GemanMcClure::new(k).unwrap(), NoiseModel::unit(2)).unwrap()),
        ];
        for (kernel, noise) in kernels {
            for start in [[5.0, 3.0], [1.0, 0.0]] {
                let mut g = FactorGraph::new();
                g.add(PriorFactor::new(X(0), Vector2::zeros(), NoiseModel::isotropic(2, 10.0).unwrap()).unwrap())
                    .unwrap();
                g.add(BetweenFactor::new(X(0), X(1), Vector2::new(1.0, 0.0), noise.clone()).unwrap()).unwrap();
                let v = vals(&[(0, [0.0, 0.0]), (1, start)]);
                let name = format!("{kernel}({k}) from {start:?}");
                let (g2, v2) = (g, v.clone());
                honest(&name, &within_time(&name, move || LevenbergMarquardt::default().optimize(&g2, &v2)));
            }
        }
    }
}

#[test]
fn an_overflowing_error_is_named_not_returned() {
    // a prior at 1e308 from -1e308: the residual is finite, its square is not
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Vector2::new(1e308, -1e308), NoiseModel::unit(2)).unwrap()).unwrap();
    let v = vals(&[(0, [-1e308, 1e308])]);
    for r in [LevenbergMarquardt::default().optimize(&g, &v), GaussNewton::default().optimize(&g, &v)] {
        let e = r.unwrap_err();
        assert!(e.to_string().contains("factor 0"), "{e}");
    }
    // the smallest allowed sigma on a huge residual: the same
    let mut g = FactorGraph::new();
    let (lo, _) = NoiseModel::SIGMA_RANGE;
    g.add(PriorFactor::new(X(0), Vector2::new(1e300, 0.0), NoiseModel::isotropic(2, lo).unwrap()).unwrap()).unwrap();
    let e = LevenbergMarquardt::default().optimize(&g, &vals(&[(0, [0.0, 0.0])])).unwrap_err();
    assert!(matches!(&e, Error::NonFinite(m) if m.contains("loss")), "{e}");
}

#[test]
fn g2o_ids_that_would_alias_and_cut_files_are_reported() {
    let text = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 72057594037927936 1 0 0\n";
    let e = PoseGraph2::parse(text).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("too large") && e.contains("2^56"), "{e}");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/g2o_id_2pow56_aliases_x0.g2o"))
        .unwrap();
    assert!(PoseGraph2::parse(&text).unwrap_err().to_string().contains("too large"));
    // cut mid-number: readable, but the reader says so
    let cut = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 100 0 0 100 0 10";
    let g = PoseGraph2::parse(cut).unwrap();
    assert_eq!(g.warnings.len(), 1, "{:?}", g.warnings);
    assert!(g.warnings[0].contains("line 3") && g.warnings[0].contains("cut short"));
    assert!(PoseGraph2::parse(&format!("{cut}\n")).unwrap().warnings.is_empty());
}

#[test]
fn g2o_with_an_overflowing_vertex_is_an_error() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/g2o_lm_inf_rc0.g2o");
    let pg = PoseGraph2::read(path).unwrap();
    let graph = pg.factor_graph(Some(1e-3)).unwrap();
    let v = pg.initial_values().unwrap();
    for r in [LevenbergMarquardt::default().optimize(&graph, &v), GaussNewton::default().optimize(&graph, &v)] {
        assert!(matches!(r, Err(Error::NonFinite(_))), "{r:?}");
    }
}
