//! Group laws of `Rot3` and `Pose3`, and every operation's Jacobian against central differences on
//! the manifold (perturbing each argument by `x · Exp(δ)` and reading the result by `local`).

use factorgraph::testing::{any_pose3, any_rot3, any_vector};
use factorgraph::{Pose3, Rot3, Variable};
use nalgebra::{DMatrix, Matrix3, Matrix3x6, Matrix6, RowVector3, RowVector6, Vector3, Vector6};
use proptest::prelude::*;

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

/// Numerical Jacobian of `f` at `x` (a variable of dimension `n`), the output read in the tangent
/// space of `f(x)` through `out_local` (`m` rows).
fn numeric<X: Variable, Y>(
    x: &X,
    m: usize,
    f: impl Fn(&X) -> Y,
    out_local: impl Fn(&Y, &Y) -> Vec<f64>,
) -> DMatrix<f64> {
    let n = x.dim();
    let y0 = f(x);
    let mut j = DMatrix::zeros(m, n);
    for k in 0..n {
        let mut d = vec![0.0; n];
        d[k] = H;
        let plus = out_local(&y0, &f(&x.retract(&d)));
        d[k] = -H;
        let minus = out_local(&y0, &f(&x.retract(&d)));
        for r in 0..m {
            j[(r, k)] = (plus[r] - minus[r]) / (2.0 * H);
        }
    }
    j
}

fn on_group<T: Variable>(a: &T, b: &T) -> Vec<f64> {
    a.local_vec(b).as_slice().to_vec()
}

fn on_vector(a: &Vector3<f64>, b: &Vector3<f64>) -> Vec<f64> {
    (b - a).as_slice().to_vec()
}

fn close(analytic: &[f64], numeric: &DMatrix<f64>, what: &str) -> Result<(), TestCaseError> {
    // nalgebra matrices are column-major, as is DMatrix
    let err = analytic.iter().zip(numeric.as_slice()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    prop_assert!(err < TOL, "{what}: analytic {analytic:?} numeric {numeric} (max difference {err:e})");
    Ok(())
}

proptest! {
    #[test]
    fn group_laws(a in any_pose3(), b in any_pose3(), c in any_pose3(), p in any_vector::<3>()) {
        let assoc = ((a * b) * c).local_vec(&(a * (b * c)));
        prop_assert!(assoc.norm() < 1e-9);
        prop_assert!((a * a.inverse()).logmap().norm() < 1e-9);
        prop_assert!(a.between(&b).local_vec(&(a.inverse() * b)).norm() < 1e-9);
        prop_assert!((a.transform_to(&a.transform_from(&p)) - p).norm() < 1e-9);
        prop_assert!(((a * b).transform_from(&p) - a.transform_from(&b.transform_from(&p))).norm() < 1e-9);
        let r = a.rotation();
        prop_assert!((r.matrix() * r.matrix().transpose() - Matrix3::identity()).norm() < 1e-12);
        prop_assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rot3_operation_jacobians(a in any_rot3(), b in any_rot3(), p in any_vector::<3>(), w in any_vector::<3>()) {
        let (mut h1, mut h2) = (Matrix3::zeros(), Matrix3::zeros());
        a.compose_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| *x * b, on_group), "compose ∂a")?;
        close(h2.as_slice(), &numeric(&b, 3, |x| a * *x, on_group), "compose ∂b")?;
        a.between_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.between(&b), on_group), "between ∂a")?;
        close(h2.as_slice(), &numeric(&b, 3, |x| a.between(x), on_group), "between ∂b")?;
        a.inverse_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.inverse(), on_group), "inverse")?;
        a.rotate_jac(&p, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.rotate(&p), on_vector), "rotate ∂R")?;
        close(h2.as_slice(), &numeric(&p, 3, |x| a.rotate(x), on_vector), "rotate ∂p")?;
        a.unrotate_jac(&p, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.unrotate(&p), on_vector), "unrotate ∂R")?;
        close(h2.as_slice(), &numeric(&p, 3, |x| a.unrotate(x), on_vector), "unrotate ∂p")?;
        // exp: the input is a vector, the output read on the group
        let w = w * 0.3; // |ω| < π
        Rot3::expmap_jac(&w, Some(&mut h1));
        close(h1.as_slice(), &numeric(&w, 3, Rot3::expmap, on_group), "expmap")?;
        prop_assume!(a.angle() < 3.0);
        a.logmap_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 3, |x| x.logmap(), on_vector), "logmap")?;
    }

    #[test]
    fn pose3_operation_jacobians(a in any_pose3(), b in any_pose3(), p in any_vector::<3>(), w in any_vector::<3>(), v in any_vector::<3>()) {
        let (mut h1, mut h2) = (Matrix6::zeros(), Matrix6::zeros());
        let on6 = |x: &Vector6<f64>, y: &Vector6<f64>| (y - x).as_slice().to_vec();
        a.compose_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 6, |x| *x * b, on_group), "compose ∂a")?;
        close(h2.as_slice(), &numeric(&b, 6, |x| a * *x, on_group), "compose ∂b")?;
        a.between_jac(&b, Some(&mut h1), Some(&mut h2));
        close(h1.as_slice(), &numeric(&a, 6, |x| x.between(&b), on_group), "between ∂a")?;
        close(h2.as_slice(), &numeric(&b, 6, |x| a.between(x), on_group), "between ∂b")?;
        a.inverse_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 6, |x| x.inverse(), on_group), "inverse")?;
        let (mut hp, mut hq) = (Matrix3x6::zeros(), Matrix3::zeros());
        a.transform_from_jac(&p, Some(&mut hp), Some(&mut hq));
        close(hp.as_slice(), &numeric(&a, 3, |x| x.transform_from(&p), on_vector), "transform_from ∂pose")?;
        close(hq.as_slice(), &numeric(&p, 3, |x| a.transform_from(x), on_vector), "transform_from ∂p")?;
        a.transform_to_jac(&p, Some(&mut hp), Some(&mut hq));
        close(hp.as_slice(), &numeric(&a, 3, |x| x.transform_to(&p), on_vector), "transform_to ∂pose")?;
        close(hq.as_slice(), &numeric(&p, 3, |x| a.transform_to(x), on_vector), "transform_to ∂p")?;
        let (mut hr, mut hs) = (RowVector6::zeros(), RowVector3::zeros());
        let on1 = |x: &f64, y: &f64| vec![y - x];
        a.range_jac(&p, Some(&mut hr), Some(&mut hs));
        close(hr.as_slice(), &numeric(&a, 1, |x| x.range(&p), on1), "range ∂pose")?;
        close(hs.as_slice(), &numeric(&p, 1, |x| a.range(x), on1), "range ∂p")?;
        let xi = Vector6::new(0.3 * w.x, 0.3 * w.y, 0.3 * w.z, v.x, v.y, v.z);
        Pose3::expmap_jac(&xi, Some(&mut h1));
        close(h1.as_slice(), &numeric(&xi, 6, Pose3::expmap, on_group), "expmap")?;
        prop_assume!(a.rotation().angle() < 3.0);
        a.logmap_jac(Some(&mut h1));
        close(h1.as_slice(), &numeric(&a, 6, |x| x.logmap(), on6), "logmap")?;
    }
}
