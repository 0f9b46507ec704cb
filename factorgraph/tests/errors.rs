//! Bad input gives a typed error naming what is wrong; singular systems never produce NaN.

use factorgraph::{
    BetweenFactor, Error, Factor1, FactorGraph, GaussNewton, JacobianCheck, LevenbergMarquardt,
    LevenbergMarquardtParams, Marginals, NoiseModel, Pose2, PriorFactor, Residual1, Values, X,
};
use nalgebra::{DMatrix, DVector, SMatrix, Vector1, Vector2};

fn pose_chain() -> (FactorGraph, Values) {
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.01).unwrap()).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Pose2::new(0.1, 0.0, 0.05)).unwrap();
    for i in 0..5 {
        g.add(
            BetweenFactor::new(
                X(i),
                X(i + 1),
                Pose2::new(1.0, 0.0, 0.2),
                NoiseModel::diagonal(&[0.1, 0.1, 0.02]).unwrap(),
            )
            .unwrap(),
        )
        .unwrap();
        v.insert(X(i + 1), Pose2::new(i as f64 + 1.3, 0.2 * i as f64, 0.0)).unwrap();
    }
    (g, v)
}

#[test]
fn a_factor_on_a_missing_key_is_named() {
    let (mut g, v) = pose_chain();
    g.add(BetweenFactor::new(X(5), X(77), Pose2::identity(), NoiseModel::unit(3)).unwrap()).unwrap();
    assert_eq!(LevenbergMarquardt::default().optimize(&g, &v).unwrap_err(), Error::MissingKey(X(77)));
    assert_eq!(g.error(&v).unwrap_err(), Error::MissingKey(X(77)));
}

#[test]
fn a_wrong_type_is_named() {
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Vector2::new(0.0, 0.0), NoiseModel::unit(2)).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Pose2::identity()).unwrap();
    match LevenbergMarquardt::default().optimize(&g, &v).unwrap_err() {
        Error::WrongType { key, expected, found } => {
            assert_eq!(key, X(0));
            assert!(expected.contains("Matrix") && found.contains("Pose2"), "{expected} / {found}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn dimension_mismatches_are_errors() {
    // noise of the wrong size
    let e = BetweenFactor::new(X(0), X(1), Pose2::identity(), NoiseModel::unit(2)).err().unwrap();
    assert!(matches!(e, Error::DimensionMismatch { expected: 3, found: 2, .. }), "{e}");
    // a typed factor on a dynamic vector of the wrong length
    struct Norm;
    impl Residual1<1, 2> for Norm {
        type V1 = DVector<f64>;
        fn residual(&self, x: &DVector<f64>, _j: Option<&mut SMatrix<f64, 1, 2>>) -> Vector1<f64> {
            Vector1::new(x.norm())
        }
    }
    let mut g = FactorGraph::new();
    g.add(Factor1::new([X(0)], NoiseModel::unit(1), Norm).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), DVector::from_vec(vec![1.0, 2.0, 3.0])).unwrap();
    let e = GaussNewton::default().optimize(&g, &v).unwrap_err();
    assert!(matches!(e, Error::DimensionMismatch { expected: 2, found: 3, .. }), "{e}");
    // a tangent vector of the wrong length
    assert!(matches!(v.retract_key(X(0), &[1.0]), Err(Error::DimensionMismatch { .. })));
    // a repeated key
    assert_eq!(
        BetweenFactor::new(X(3), X(3), Pose2::identity(), NoiseModel::unit(3)).err().unwrap(),
        Error::RepeatedKey(X(3))
    );
}

#[test]
fn bad_noise_parameters_are_errors() {
    assert!(matches!(NoiseModel::isotropic(3, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(NoiseModel::diagonal(&[1.0, -2.0]), Err(Error::OutOfRange { .. })));
    let not_pd = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    assert_eq!(NoiseModel::from_covariance(not_pd.clone()).unwrap_err(), Error::NotPositiveDefinite("covariance"));
    assert_eq!(NoiseModel::from_information(not_pd).unwrap_err(), Error::NotPositiveDefinite("information"));
    let nan = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
    assert!(matches!(NoiseModel::from_covariance(nan), Err(Error::NonFinite(_))));
}

#[test]
fn non_finite_values_and_errors_are_named() {
    let mut v = Values::new();
    assert!(matches!(v.insert(X(0), Vector2::new(f64::NAN, 0.0)), Err(Error::NonFinite(_))));
    assert!(matches!(v.insert(X(0), Pose2::new(0.0, f64::INFINITY, 0.0)), Err(Error::NonFinite(_))));
    // a factor whose error is NaN at the initial point
    struct Sqrt;
    impl Residual1<1, 1> for Sqrt {
        type V1 = nalgebra::Vector1<f64>;
        fn residual(&self, x: &Vector1<f64>, j: Option<&mut SMatrix<f64, 1, 1>>) -> Vector1<f64> {
            if let Some(j) = j {
                j[(0, 0)] = 0.5 / x[0].sqrt();
            }
            Vector1::new(x[0].sqrt())
        }
    }
    let mut g = FactorGraph::new();
    g.add(Factor1::new([X(1)], NoiseModel::unit(1), Sqrt).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(1), Vector1::new(-4.0)).unwrap();
    let e = LevenbergMarquardt::default().optimize(&g, &v).unwrap_err();
    assert!(matches!(&e, Error::NonFinite(m) if m.contains("factor 0") && m.contains("x1")), "{e}");
}

#[test]
fn a_singular_system_raises_lambda_in_lm_and_is_an_error_in_gn() {
    // no prior: the chain floats (gauge freedom), H is singular
    let mut g = FactorGraph::new();
    let mut v = Values::new();
    v.insert(X(0), Pose2::identity()).unwrap();
    for i in 0..4 {
        g.add(
            BetweenFactor::new(X(i), X(i + 1), Pose2::new(1.0, 0.0, 0.1), NoiseModel::isotropic(3, 0.1).unwrap())
                .unwrap(),
        )
        .unwrap();
        v.insert(X(i + 1), Pose2::new(i as f64 + 0.5, 0.3, 0.0)).unwrap();
    }
    let s = LevenbergMarquardt::default().optimize(&g, &v).unwrap();
    assert!(s.values.is_finite());
    assert!(s.report.final_error < 1e-8, "{:?}", s.report);
    assert!(matches!(GaussNewton::default().optimize(&g, &v).unwrap_err(), Error::IndefiniteSystem { .. }));
}

#[test]
fn lm_checks_jacobians_at_the_first_linearisation_when_asked() {
    struct Wrong;
    impl Residual1<1, 1> for Wrong {
        type V1 = Vector1<f64>;
        fn residual(&self, x: &Vector1<f64>, j: Option<&mut SMatrix<f64, 1, 1>>) -> Vector1<f64> {
            if let Some(j) = j {
                j[(0, 0)] = 1.0; // should be 2x
            }
            Vector1::new(x[0] * x[0] - 2.0)
        }
    }
    let mut g = FactorGraph::new();
    g.add(Factor1::new([X(2)], NoiseModel::unit(1), Wrong).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(2), Vector1::new(3.0)).unwrap();
    let params = LevenbergMarquardtParams {
        common: factorgraph::OptimizerParams { check_jacobians: Some(JacobianCheck::default()), ..Default::default() },
        ..Default::default()
    };
    match LevenbergMarquardt::new(params).optimize(&g, &v).unwrap_err() {
        Error::Jacobian(m) => {
            assert_eq!(m.key, X(2));
            assert!(m.factor.contains("Wrong"));
            assert!((m.numerical - 6.0).abs() < 1e-5);
        }
        e => panic!("{e}"),
    }
    // without the check it runs (slowly, with a wrong gradient) and stays finite
    let s = LevenbergMarquardt::default().optimize(&g, &v).unwrap();
    assert!(s.values.is_finite());
}

#[test]
fn the_symbolic_factorisation_is_reused_for_the_same_structure() {
    let (g, v) = pose_chain();
    let mut lm = LevenbergMarquardt::default();
    let a = lm.optimize(&g, &v).unwrap();
    assert!(!a.report.symbolic_reused);
    let b = lm.optimize(&g, &a.values).unwrap();
    assert!(b.report.symbolic_reused);
    let (mut g2, mut v2) = pose_chain();
    g2.add(PriorFactor::new(X(9), Pose2::identity(), NoiseModel::unit(3)).unwrap()).unwrap();
    v2.insert(X(9), Pose2::identity()).unwrap();
    assert!(!lm.optimize(&g2, &v2).unwrap().report.symbolic_reused);
}

#[test]
fn marginals_match_the_dense_inverse() {
    let (g, v) = pose_chain();
    let s = LevenbergMarquardt::default().optimize(&g, &v).unwrap();
    let lin = g.linearize(&s.values).unwrap();
    let a = lin.jacobian.to_dense();
    let a = DMatrix::from_fn(a.nrows(), a.ncols(), |r, c| a[(r, c)]);
    let cov = (a.transpose() * &a).try_inverse().unwrap();
    let mut m = Marginals::new(&g, &s.values).unwrap();
    let o = lin.ordering.offset(X(3)).unwrap();
    let c3 = m.covariance(X(3)).unwrap();
    for r in 0..3 {
        for c in 0..3 {
            assert!((c3[(r, c)] - cov[(o + r, o + c)]).abs() < 1e-9 * cov[(o + r, o + r)].abs().max(1e-12));
        }
    }
    let joint = m.joint_covariance(&[X(1), X(4)]).unwrap();
    let o1 = lin.ordering.offset(X(1)).unwrap();
    let o4 = lin.ordering.offset(X(4)).unwrap();
    assert!((joint[(0, 3)] - cov[(o1, o4)]).abs() < 1e-9);
}

#[test]
fn a_robust_kernel_rejects_an_outlier() {
    // five measurements of a 1-D position, one of them a gross outlier
    let solve = |noise: NoiseModel| {
        let mut g = FactorGraph::new();
        for z in [1.0, 1.1, 0.9, 1.05, 25.0] {
            g.add(PriorFactor::new(X(0), Vector1::new(z), noise.clone()).unwrap()).unwrap();
        }
        let mut v = Values::new();
        v.insert(X(0), Vector1::new(0.0)).unwrap();
        LevenbergMarquardt::default().optimize(&g, &v).unwrap().values.get::<Vector1<f64>>(X(0)).unwrap()[0]
    };
    let plain = solve(NoiseModel::isotropic(1, 0.1).unwrap());
    let robust = solve(
        NoiseModel::robust(factorgraph::Huber::new(1.0).unwrap(), NoiseModel::isotropic(1, 0.1).unwrap()).unwrap(),
    );
    assert!((plain - 5.81).abs() < 0.01, "least squares is pulled to the mean: {plain}");
    assert!((robust - 1.0).abs() < 0.1, "Huber stays with the inliers: {robust}");
}

#[test]
fn a_user_kernel_works_in_the_graph_and_a_broken_one_is_named() {
    use factorgraph::RobustKernel;
    /// Welsch's kernel (not a built-in): redescending, so a far outlier gets almost no weight.
    #[derive(Debug)]
    struct Welsch(f64);
    impl RobustKernel for Welsch {
        fn loss(&self, r: f64) -> f64 {
            0.5 * self.0 * self.0 * (1.0 - (-(r * r) / (self.0 * self.0)).exp())
        }
        fn weight(&self, r: f64) -> f64 {
            (-(r * r) / (self.0 * self.0)).exp()
        }
    }
    /// A kernel whose weight is NaN beyond r = 1.
    #[derive(Debug)]
    struct Broken;
    impl RobustKernel for Broken {
        fn loss(&self, r: f64) -> f64 {
            0.5 * r * r
        }
        fn weight(&self, r: f64) -> f64 {
            if r < 1.0 { 1.0 } else { f64::NAN }
        }
    }
    let graph = |noise: NoiseModel| {
        let mut g = FactorGraph::new();
        for z in [1.0, 1.1, 0.9, 1.05, 25.0] {
            g.add(PriorFactor::new(X(0), Vector1::new(z), noise.clone()).unwrap()).unwrap();
        }
        let mut v = Values::new();
        v.insert(X(0), Vector1::new(1.2)).unwrap();
        (g, v)
    };
    let (g, v) = graph(NoiseModel::robust(Welsch(3.0), NoiseModel::isotropic(1, 0.1).unwrap()).unwrap());
    let x = LevenbergMarquardt::default().optimize(&g, &v).unwrap().values.get::<Vector1<f64>>(X(0)).unwrap()[0];
    assert!((x - 1.0125).abs() < 0.01, "Welsch ignores the outlier: {x}");
    let (g, v) = graph(NoiseModel::robust(Broken, NoiseModel::isotropic(1, 0.1).unwrap()).unwrap());
    let e = LevenbergMarquardt::default().optimize(&g, &v).unwrap_err().to_string();
    assert!(e.contains("loss (NaN) of factor") && e.contains("PriorFactor on x0"), "{e}");
}

#[test]
fn the_callback_sees_every_iteration() {
    let (g, v) = pose_chain();
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let s2 = seen.clone();
    let s = LevenbergMarquardt::default()
        .with_callback(move |i| s2.lock().unwrap().push((i.iteration, i.error)))
        .optimize(&g, &v)
        .unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), s.report.iterations);
    assert_eq!(seen.last().unwrap().1, s.report.final_error);
    assert!(seen.windows(2).all(|w| w[1].1 <= w[0].1), "LM never accepts an increase");
}
