//! The COLREG factors' Jacobians against finite differences, through factorgraph's checker.

use colregs::factor::{AlterationResidual, ColregResidual, Rule};
use factorgraph::testing::assert_jacobians;
use factorgraph::{Factor1, NoiseModel, Residual1, Values, X};
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{Target, TargetSize};
use proptest::prelude::*;

fn check<R: Residual1<1, 4, V1 = Vector4<f64>>>(r: R, x: Vector4<f64>) -> Result<(), TestCaseError> {
    let f = Factor1::new([X(0)], NoiseModel::unit(1), r).unwrap();
    let mut v = Values::new();
    v.insert(X(0), x).unwrap();
    assert_jacobians(&f, &v)
}

proptest! {
    #[test]
    fn colreg_residual_jacobians(px in -60.0f64..60.0, py in -60.0f64..60.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0,
                                 course in 0.0f64..360.0, speed in 0.0f64..6.0, t in 0.0f64..20.0, side in prop::bool::ANY,
                                 astern in prop::bool::ANY) {
        let target = Target { position: Vector2::new(5.0, -3.0), speed_mps: speed, course_deg: course,
                              size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
        let rule = if astern { Rule::PassAstern } else { Rule::PassOnSide { side: if side { 1.0 } else { -1.0 } } };
        let r = ColregResidual::new(&target, t, rule, 9.0, 27.0);
        // away from the hinge's kink
        let d = Vector2::new(px, py) - r.centre;
        let u = r.along;
        let n = Vector2::new(-u.y, u.x);
        let arg = match rule { Rule::PassOnSide { side } => 9.0 - side * d.dot(&n), Rule::PassAstern => d.dot(&u) + 9.0 };
        prop_assume!(arg.abs() > 1e-3);
        check(r, Vector4::new(px, py, vx, vy))?;
    }

    #[test]
    fn alteration_residual_jacobians(vx in -4.0f64..4.0, vy in -4.0f64..4.0, rx in -1.0f64..1.0, ry in -1.0f64..1.0,
                                     side in prop::bool::ANY, min in 5.0f64..60.0) {
        prop_assume!(rx.hypot(ry) > 0.1);
        let sigma = if side { 1.0 } else { -1.0 };
        let r = AlterationResidual::new(Vector2::new(rx, ry), sigma, min);
        // away from the hinge's kink: the argument tan(min) (v·r̂) − σ (v·ŝ)
        let rh = Vector2::new(rx, ry).normalize();
        let g = rh * min.to_radians().tan() - Vector2::new(rh.y, -rh.x) * sigma;
        prop_assume!(g.dot(&Vector2::new(vx, vy)).abs() > 1e-3);
        check(r, Vector4::new(1.0, 2.0, vx, vy))?;
    }
}
