//! Manifold laws of every built-in variable and Jacobians of every built-in factor, at random points.

use factorgraph::testing::*;
use factorgraph::{BetweenFactor, LieGroup, NoiseModel, Pose2, PriorFactor, Rot2, Values, Variable, X};
use nalgebra::{DVector, SVector};
use proptest::prelude::*;

fn laws<T: Variable>(x: &T, d: &[f64]) -> Result<(), TestCaseError> {
    // local(x, retract(x, d)) == d
    let y = x.retract(d);
    let back = x.local_vec(&y);
    for (a, b) in back.iter().zip(d) {
        prop_assert!((a - b).abs() < 1e-9, "local(retract(x, d)) = {back:?}, d = {d:?}");
    }
    // retract(x, 0) == x, local(x, x) == 0
    let z = vec![0.0; x.dim()];
    let x0 = x.retract(&z);
    prop_assert!(x.local_vec(&x0).norm() < 1e-12);
    // retract(x, local(x, y)) == y
    let y2 = x.retract(back.as_slice());
    prop_assert!(y.local_vec(&y2).norm() < 1e-9);
    // retract_into agrees with retract
    let mut out = x.clone();
    x.retract_into(d, &mut out);
    prop_assert!(y.local_vec(&out).norm() < 1e-12);
    Ok(())
}

fn check_prior_between<T: LieGroup>(a: T, b: T, m: T) -> Result<(), TestCaseError> {
    let d = a.dim();
    let mut v = Values::new();
    v.insert(X(0), a).unwrap();
    v.insert(X(1), b).unwrap();
    let prior = PriorFactor::new(X(0), m.clone(), NoiseModel::unit(d)).unwrap();
    assert_jacobians(&prior, &v)?;
    let between = BetweenFactor::new(X(0), X(1), m, NoiseModel::unit(d)).unwrap();
    assert_jacobians(&between, &v)
}

/// Keeps angle errors away from ±π, where the wrap makes central differences meaningless.
fn away_from_wrap(e: f64) -> bool {
    (e.abs() - std::f64::consts::PI).abs() > 1e-3
}

proptest! {
    #[test]
    fn vector_laws(x in any_vector::<4>(), d in any_tangent(4)) { laws(&x, &d)?; }

    #[test]
    fn dvector_laws(x in any_dvector(5), d in any_tangent(5)) { laws(&x, &d)?; }

    #[test]
    fn rot2_laws(x in any_rot2(), d in any_tangent(1)) { laws(&x, &d)?; }

    #[test]
    fn pose2_laws(x in any_pose2(), d in any_tangent(3)) { laws(&x, &d)?; }

    #[test]
    fn rot3_laws(x in any_rot3(), d in any_tangent(3)) { laws(&x, &d)?; }

    #[test]
    fn pose3_laws(x in any_pose3(), d in any_tangent(6)) { laws(&x, &d)?; }

    #[test]
    fn rot3_factor_jacobians(a in any_rot3(), b in any_rot3(), m in any_rot3()) {
        // Log is not differentiable at angle π (the axis flips): keep the errors short of it
        prop_assume!(m.between(&a.between(&b)).angle() < 3.0 && m.between(&a).angle() < 3.0);
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn pose3_factor_jacobians(a in any_pose3(), b in any_pose3(), m in any_pose3()) {
        prop_assume!(m.between(&a.between(&b)).rotation().angle() < 3.0 && m.between(&a).rotation().angle() < 3.0);
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn vector_factor_jacobians(a in any_vector::<3>(), b in any_vector::<3>(), m in any_vector::<3>()) {
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn dvector_factor_jacobians(a in any_dvector(3), b in any_dvector(3), m in any_dvector(3)) {
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn rot2_factor_jacobians(a in any_rot2(), b in any_rot2(), m in any_rot2()) {
        prop_assume!(away_from_wrap(m.between(&a.between(&b)).angle()) && away_from_wrap(m.between(&a).angle()));
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn pose2_factor_jacobians(a in any_pose2(), b in any_pose2(), m in any_pose2()) {
        prop_assume!(away_from_wrap(m.between(&a.between(&b)).theta()) && away_from_wrap(m.between(&a).theta()));
        check_prior_between(a, b, m)?;
    }

    #[test]
    fn robust_factor_jacobians_are_unwhitened(a in any_pose2(), m in any_pose2()) {
        prop_assume!(away_from_wrap(m.between(&a).theta()));
        let noise = NoiseModel::robust(factorgraph::Cauchy::new(1.0).unwrap(), NoiseModel::diagonal(&[0.1, 0.2, 0.05]).unwrap()).unwrap();
        let f = PriorFactor::new(X(0), m, noise).unwrap();
        let mut v = Values::new();
        v.insert(X(0), a).unwrap();
        assert_jacobians(&f, &v)?;
    }
}

#[test]
fn a_wrong_jacobian_is_reported_with_key_block_and_entry() {
    use factorgraph::{Factor1, Residual1};
    use nalgebra::{SMatrix, Vector2};
    struct Wrong;
    impl Residual1<2, 2> for Wrong {
        type V1 = SVector<f64, 2>;
        fn residual(&self, x: &Vector2<f64>, j: Option<&mut SMatrix<f64, 2, 2>>) -> Vector2<f64> {
            if let Some(j) = j {
                *j = SMatrix::<f64, 2, 2>::new(2.0 * x.x, 0.0, 0.0, 1.0); // (1, 1) should be 3 y²
            }
            Vector2::new(x.x * x.x, x.y * x.y * x.y)
        }
    }
    let f = Factor1::new([X(4)], NoiseModel::unit(2), Wrong).unwrap();
    let mut v = Values::new();
    v.insert(X(4), Vector2::new(1.0, 2.0)).unwrap();
    let err = factorgraph::check_jacobians(&f, &v).unwrap_err();
    match err {
        factorgraph::Error::Jacobian(m) => {
            assert_eq!((m.key, m.block, m.row, m.col), (X(4), 0, 1, 1));
            assert!((m.numerical - 12.0).abs() < 1e-4);
            assert_eq!(m.analytic, 1.0);
        }
        other => panic!("expected a Jacobian mismatch, got {other}"),
    }
    let _ = DVector::<f64>::zeros(1);
    let _ = Pose2::identity();
    let _ = Rot2::identity();
}
