//! Every operation of `Rot2` and `Pose2` with a Jacobian, against central differences on the
//! manifold.

use factorgraph::testing::{any_pose2, any_rot2, any_vector};
use factorgraph::{Pose2, Variable};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Matrix3, RowVector2, RowVector3, Vector2};
use proptest::prelude::*;

const H: f64 = 1e-6;

fn numeric<X: Variable, Y>(x: &X, m: usize, f: impl Fn(&X) -> Y, diff: impl Fn(&Y, &Y) -> Vec<f64>) -> DMatrix<f64> {
    let n = x.dim();
    let y0 = f(x);
    let mut j = DMatrix::zeros(m, n);
    for k in 0..n {
        let mut d = vec![0.0; n];
        d[k] = H;
        let plus = diff(&y0, &f(&x.retract(&d)));
        d[k] = -H;
        let minus = diff(&y0, &f(&x.retract(&d)));
        for r in 0..m {
            j[(r, k)] = (plus[r] - minus[r]) / (2.0 * H);
        }
    }
    j
}

fn group<T: Variable>(a: &T, b: &T) -> Vec<f64> {
    a.local_vec(b).as_slice().to_vec()
}
fn vec2(a: &Vector2<f64>, b: &Vector2<f64>) -> Vec<f64> {
    (b - a).as_slice().to_vec()
}
fn scalar(a: &f64, b: &f64) -> Vec<f64> {
    vec![b - a]
}

fn close(analytic: &[f64], numeric: &DMatrix<f64>, what: &str) -> Result<(), TestCaseError> {
    let err = analytic.iter().zip(numeric.as_slice()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    prop_assert!(err < 1e-6, "{what}: analytic {analytic:?} numeric {numeric} (max difference {err:e})");
    Ok(())
}

proptest! {
    #[test]
    fn rot2_operation_jacobians(a in any_rot2(), b in any_rot2(), p in any_vector::<2>()) {
        let (mut h1, mut h2) = (0.0, 0.0);
        a.compose_jac(&b, Some(&mut h1), Some(&mut h2));
        close(&[h1], &numeric(&a, 1, |x| *x * b, group), "compose ∂a")?;
        close(&[h2], &numeric(&b, 1, |x| a * *x, group), "compose ∂b")?;
        a.between_jac(&b, Some(&mut h1), Some(&mut h2));
        close(&[h1], &numeric(&a, 1, |x| x.between(&b), group), "between ∂a")?;
        close(&[h2], &numeric(&b, 1, |x| a.between(x), group), "between ∂b")?;
        let (mut hr, mut hp) = (Vector2::zeros(), Matrix2::zeros());
        a.rotate_jac(&p, Some(&mut hr), Some(&mut hp));
        close(hr.as_slice(), &numeric(&a, 2, |x| x.rotate(&p), vec2), "rotate ∂R")?;
        close(hp.as_slice(), &numeric(&p, 2, |x| a.rotate(x), vec2), "rotate ∂p")?;
        a.unrotate_jac(&p, Some(&mut hr), Some(&mut hp));
        close(hr.as_slice(), &numeric(&a, 2, |x| x.unrotate(&p), vec2), "unrotate ∂R")?;
        close(hp.as_slice(), &numeric(&p, 2, |x| a.unrotate(x), vec2), "unrotate ∂p")?;
    }

    #[test]
    fn pose2_operation_jacobians(a in any_pose2(), b in any_pose2(), p in any_vector::<2>(), xi in any_vector::<3>()) {
        let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
        a.compose_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| *x * b, group), "compose ∂a")?;
        close(h2.as_slice(), &numeric(&b, 3, |x| a * *x, group), "compose ∂b")?;
        a.between_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.between(&b), group), "between ∂a")?;
        close(h2.as_slice(), &numeric(&b, 3, |x| a.between(x), group), "between ∂b")?;
        a.inverse_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.inverse(), group), "inverse")?;
        let (mut hp, mut hq) = (Matrix2x3::zeros(), Matrix2::zeros());
        a.transform_from_jac(&p, Some(&mut hp), Some(&mut hq));
        close(hp.as_slice(), &numeric(&a, 2, |x| x.transform_from(&p), vec2), "transform_from ∂pose")?;
        close(hq.as_slice(), &numeric(&p, 2, |x| a.transform_from(x), vec2), "transform_from ∂p")?;
        a.transform_to_jac(&p, Some(&mut hp), Some(&mut hq));
        close(hp.as_slice(), &numeric(&a, 2, |x| x.transform_to(&p), vec2), "transform_to ∂pose")?;
        close(hq.as_slice(), &numeric(&p, 2, |x| a.transform_to(x), vec2), "transform_to ∂p")?;
        let (mut hr, mut hs) = (RowVector3::zeros(), RowVector2::zeros());
        a.range_jac(&p, Some(&mut hr), Some(&mut hs));
        close(hr.as_slice(), &numeric(&a, 1, |x| x.range_jac(&p, None, None), scalar), "range ∂pose")?;
        close(hs.as_slice(), &numeric(&p, 1, |x| a.range_jac(x, None, None), scalar), "range ∂p")?;
        a.bearing_jac(&p, Some(&mut hr), Some(&mut hs));
        close(hr.as_slice(), &numeric(&a, 1, |x| x.bearing_jac(&p, None, None), group), "bearing ∂pose")?;
        close(hs.as_slice(), &numeric(&p, 1, |x| a.bearing_jac(x, None, None), group), "bearing ∂p")?;
        let xi = [xi.x, xi.y, 0.3 * xi.z];
        Pose2::expmap_jac(&xi, Some(&mut h1));
        let xv = nalgebra::Vector3::from_column_slice(&xi);
        close(h1.as_slice(), &numeric(&xv, 3, |x| Pose2::expmap(x.as_slice()), group), "expmap")?;
        prop_assume!(a.theta().abs() < 3.0);
        a.logmap_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.logmap(), |u, v| (v - u).as_slice().to_vec()), "logmap")?;
    }
}
