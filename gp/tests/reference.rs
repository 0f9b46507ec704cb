//! The constant-velocity prior and interpolation against gpmp2's reference numbers
//! (`data/testvectors/gpmp2_reference.txt`), and Jacobians through factorgraph's checker.

use approx::assert_relative_eq;
use factorgraph::testing::{any_vector, assert_jacobians};
use factorgraph::{Factor, Factor2, FactorGraph, NoiseModel, Residual1, Values, X};
use gp::{ConstantVelocity, Cv2, Error, Interpolated};
use nalgebra::{SMatrix, SVector, Vector1, Vector4, Vector6};
use proptest::prelude::*;

type Cv3 = ConstantVelocity<3, 6>;

fn state3(p: [f64; 3], v: [f64; 3]) -> Vector6<f64> {
    Vector6::new(p[0], p[1], p[2], v[0], v[1], v[2])
}

#[test]
fn q_and_its_closed_form_inverse() {
    let prior = Cv3::isotropic(0.01).unwrap();
    let q = prior.q(0.1);
    assert_relative_eq!(q[(0, 0)], 3.33333333333333e-06, max_relative = 1e-12);
    assert_relative_eq!(q[(0, 3)], 5e-05, max_relative = 1e-12);
    assert_relative_eq!(q[(3, 3)], 0.001, max_relative = 1e-12);
    assert_eq!(q[(0, 1)], 0.0);
    let qi = prior.q_inv(0.1);
    assert_relative_eq!(qi[(0, 0)], 1_200_000.0, max_relative = 1e-12);
    assert_relative_eq!(qi[(0, 3)], -60_000.0, max_relative = 1e-12);
    assert_relative_eq!(qi[(3, 3)], 4000.0, max_relative = 1e-12);
    assert_relative_eq!(q * qi, SMatrix::<f64, 6, 6>::identity(), epsilon = 1e-9);
}

#[test]
fn prior_error_whitened_error_and_factor_error() {
    let prior = Cv3::isotropic(0.01).unwrap();
    let f = gp::prior_factor(X(1), X(2), &prior, 0.1).unwrap();
    let mut v = Values::new();
    v.insert(X(1), state3([2.0, -5.0, 7.0], [-1.0, 2.0, -9.0])).unwrap();
    v.insert(X(2), state3([-8.0, 4.0, -8.0], [3.0, -4.0, 7.0])).unwrap();
    let mut e = [0.0; 6];
    f.evaluate(&v, &mut e, None).unwrap();
    for (a, b) in e.iter().zip([9.9, -8.8, 14.1, -4.0, 6.0, -16.0]) {
        assert_relative_eq!(*a, b, epsilon = 1e-12);
    }
    f.noise_model().whiten(&mut e);
    let expected =
        [11063.9956616044, -9968.55054659403, 16322.132213654, -126.491106406735, 189.736659610103, -505.964425626941];
    for (a, b) in e.iter().zip(expected) {
        assert_relative_eq!(*a, b, max_relative = 1e-9);
    }
    let mut g = FactorGraph::new();
    g.add(f).unwrap();
    assert_relative_eq!(g.error(&v).unwrap(), 244252000.00000006, max_relative = 1e-12);
    // zero error on constant-velocity motion
    let mut cv = Values::new();
    cv.insert(X(1), state3([0.0; 3], [1.0, 0.0, 0.0])).unwrap();
    cv.insert(X(2), state3([0.1, 0.0, 0.0], [1.0, 0.0, 0.0])).unwrap();
    assert!(g.error(&cv).unwrap() < 1e-20);
}

#[test]
fn lambda_psi_and_interpolation() {
    let prior = Cv3::isotropic(0.01).unwrap();
    let it = prior.interpolator(0.1, 0.03).unwrap();
    assert_relative_eq!(it.lambda[(0, 0)], 0.784, epsilon = 1e-12);
    assert_relative_eq!(it.lambda[(0, 3)], 0.0147, epsilon = 1e-12);
    assert_relative_eq!(it.lambda[(3, 0)], -12.6, epsilon = 1e-9);
    assert_relative_eq!(it.lambda[(3, 3)], 0.0699999999999994, epsilon = 1e-9);
    assert_relative_eq!(it.psi[(0, 0)], 0.216, epsilon = 1e-12);
    assert_relative_eq!(it.psi[(0, 3)], -0.00629999999999999, epsilon = 1e-12);
    assert_relative_eq!(it.psi[(3, 0)], 12.6, epsilon = 1e-9);
    assert_relative_eq!(it.psi[(3, 3)], -0.33, epsilon = 1e-9);
    let x = it.interpolate(&state3([2.0, -5.0, 7.0], [-1.0, 2.0, -9.0]), &state3([-8.0, 4.0, -8.0], [3.0, -4.0, 7.0]));
    let expected = [-0.1936, -3.0014, 3.5836, -127.06, 114.86, -191.94];
    for (a, b) in x.iter().zip(expected) {
        assert_relative_eq!(*a, b, epsilon = 1e-9);
    }
    let fwd = it.interpolate(&state3([0.0; 3], [10.0, 0.0, 0.0]), &state3([1.0, 0.0, 0.0], [10.0, 0.0, 0.0]));
    assert_relative_eq!(fwd[0], 0.3, epsilon = 1e-12);
    assert_relative_eq!(fwd[3], 10.0, epsilon = 1e-12);
}

#[test]
fn planar_point_robot_form() {
    let prior = Cv2::isotropic(1.0).unwrap();
    let it = prior.interpolator(0.5, 0.25).unwrap();
    let lambda = SMatrix::<f64, 4, 4>::from_row_slice(&[
        0.5, 0.0, 0.0625, 0.0, 0.0, 0.5, 0.0, 0.0625, -3.0, 0.0, -0.25, 0.0, 0.0, -3.0, 0.0, -0.25,
    ]);
    let psi = SMatrix::<f64, 4, 4>::from_row_slice(&[
        0.5, 0.0, -0.0625, 0.0, 0.0, 0.5, 0.0, -0.0625, 3.0, 0.0, -0.25, 0.0, 0.0, 3.0, 0.0, -0.25,
    ]);
    assert_relative_eq!(it.lambda, lambda, epsilon = 1e-12);
    assert_relative_eq!(it.psi, psi, epsilon = 1e-12);
    let x = it.interpolate(&Vector4::new(0.0, 0.0, 1.0, 0.0), &Vector4::new(1.0, 1.0, 0.0, 1.0));
    assert_relative_eq!(x, Vector4::new(0.5625, 0.4375, 2.75, 2.75), epsilon = 1e-12);
}

#[test]
fn interpolation_ends_and_constant_velocity_are_exact() {
    let prior = Cv2::isotropic(3.0).unwrap();
    let a = Vector4::new(1.0, 2.0, 0.5, -1.0);
    let b = Vector4::new(2.0, 1.0, 0.5, -1.0);
    assert_relative_eq!(prior.interpolator(2.0, 0.0).unwrap().interpolate(&a, &b), a, epsilon = 1e-12);
    assert_relative_eq!(prior.interpolator(2.0, 2.0).unwrap().interpolate(&a, &b), b, epsilon = 1e-9);
    // a constant-velocity segment is reproduced at every τ
    let b = Vector4::new(1.0 + 0.5 * 2.0, 2.0 - 2.0, 0.5, -1.0);
    for k in 1..10 {
        let tau = 0.2 * f64::from(k);
        let x = prior.interpolator(2.0, tau).unwrap().interpolate(&a, &b);
        assert_relative_eq!(x, Vector4::new(1.0 + 0.5 * tau, 2.0 - tau, 0.5, -1.0), epsilon = 1e-9);
    }
}

#[test]
fn bad_times_and_densities_are_errors() {
    let prior = Cv2::isotropic(1.0).unwrap();
    assert!(matches!(prior.interpolator(-1.0, 0.5), Err(Error::NonPositiveTime { .. })));
    assert!(matches!(prior.interpolator(1.0, 1.5), Err(Error::TauOutOfRange { .. })));
    assert!(matches!(prior.interpolator(1.0, f64::NAN), Err(Error::TauOutOfRange { .. })));
    assert!(matches!(gp::prior_factor(X(0), X(1), &prior, 0.0), Err(Error::NonPositiveTime { .. })));
    assert_eq!(Cv2::isotropic(0.0).unwrap_err(), Error::InvalidQc);
    assert_eq!(Cv2::new(SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0)).unwrap_err(), Error::InvalidQc);
    assert!(matches!(gp::prior_factor(X(0), X(0), &prior, 1.0), Err(Error::Graph(_))));
}

/// A nonlinear residual on one planar state, to test the interpolated adapter's chain rule.
struct Nonlinear;
impl Residual1<2, 4> for Nonlinear {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 2, 4>>) -> SVector<f64, 2> {
        if let Some(j) = j {
            *j = SMatrix::<f64, 2, 4>::new(x[1], x[0], 0.0, 0.0, 0.0, 0.0, 2.0 * x[2], x[3].cos());
        }
        SVector::<f64, 2>::new(x[0] * x[1], x[3].sin() + x[2] * x[2])
    }
}

proptest! {
    #[test]
    fn gp_prior_jacobians(a in any_vector::<4>(), b in any_vector::<4>(), dt in 0.05f64..3.0) {
        let f = gp::prior_factor(X(0), X(1), &Cv2::isotropic(0.7).unwrap(), dt).unwrap();
        let mut v = Values::new();
        v.insert(X(0), a).unwrap();
        v.insert(X(1), b).unwrap();
        assert_jacobians(&f, &v)?;
    }

    #[test]
    fn interpolated_factor_jacobians(a in any_vector::<4>(), b in any_vector::<4>(), dt in 0.1f64..3.0, frac in 0.0f64..1.0) {
        let interp = Cv2::isotropic(1.3).unwrap().interpolator(dt, frac * dt).unwrap();
        let f = Factor2::new([X(0), X(1)], NoiseModel::unit(2), Interpolated::new(Nonlinear, interp)).unwrap();
        let mut v = Values::new();
        v.insert(X(0), a).unwrap();
        v.insert(X(1), b).unwrap();
        assert_jacobians(&f, &v)?;
        // its error is the inner residual at the interpolated state
        let mut e = [0.0; 2];
        f.evaluate(&v, &mut e, None).unwrap();
        let inner = Nonlinear.residual(&interp.interpolate(&a, &b), None);
        prop_assert!((e[0] - inner[0]).abs() < 1e-12 && (e[1] - inner[1]).abs() < 1e-12);
        let _ = Vector1::new(0.0);
    }
}

proptest! {
    /// The GP prior claims a constant Jacobian (the optimisers add its JᵀJ once): it is the same at
    /// any two points.
    #[test]
    fn gp_prior_jacobian_is_constant(a in any_vector::<4>(), b in any_vector::<4>(), c in any_vector::<4>(), d in any_vector::<4>(), dt in 0.05f64..3.0) {
        let f = gp::prior_factor(X(0), X(1), &Cv2::isotropic(0.7).unwrap(), dt).unwrap();
        prop_assert!(f.constant_jacobian());
        let jacobian = |x: Vector4<f64>, y: Vector4<f64>| {
            let mut v = Values::new();
            v.insert(X(0), x).unwrap();
            v.insert(X(1), y).unwrap();
            let (mut e, mut j) = ([0.0; 4], [0.0; 32]);
            f.evaluate(&v, &mut e, Some(&mut j)).unwrap();
            j
        };
        prop_assert_eq!(jacobian(a, b), jacobian(c, d));
    }
}
