//! Every built-in factor's analytic Jacobian agrees with automatic differentiation of the same
//! residual written once over `Real` on the groups' generic operations (and with the numeric
//! adapter), at random points; a user group and an autodiff factor optimise like hand-written ones.

use factorgraph::autodiff::{AutoResidual1, AutoResidual2, AutoResidual3, Differentiation, Real};
use factorgraph::testing::*;
use factorgraph::{
    BetweenFactor, Factor, Factor1, Factor2, Factor3, Group, LevenbergMarquardt, LieGroup, NoiseModel, Pose2, Pose3,
    PriorFactor, Rot2, Rot3, Values, Variable, X,
};
use nalgebra::{Matrix1, SVector};
use proptest::prelude::*;

/// `e = Log(m⁻¹ a⁻¹ b)` over any scalar, from the group's generic operations alone: its dual-number
/// derivatives check the closed-form adjoint and `Jr⁻¹` the built-in factors use.
struct AutoBetween<G>(G);
impl<G: LieGroup, const D: usize> AutoResidual2<D, D, D> for AutoBetween<G> {
    type V1 = G;
    type V2 = G;
    fn residual<T: Real>(&self, a: &G::Over<T>, b: &G::Over<T>) -> SVector<T, D> {
        let mut e = SVector::<T, D>::zeros();
        self.0.cast::<T>().between(&a.between(b)).log(e.as_mut_slice());
        e
    }
}

/// `e = Log(p⁻¹ x)` over any scalar.
struct AutoPrior<G>(G);
impl<G: LieGroup, const D: usize> AutoResidual1<D, D> for AutoPrior<G> {
    type V1 = G;
    fn residual<T: Real>(&self, x: &G::Over<T>) -> SVector<T, D> {
        let mut e = SVector::<T, D>::zeros();
        self.0.cast::<T>().between(x).log(e.as_mut_slice());
        e
    }
}

/// The same between error by central differences.
struct NumericBetween<G>(G);
impl<G: LieGroup, const D: usize> AutoResidual2<D, D, D> for NumericBetween<G> {
    type V1 = G;
    type V2 = G;
    const DIFFERENTIATION: Differentiation = Differentiation::CentralDifferences;
    fn residual<T: Real>(&self, a: &G::Over<T>, b: &G::Over<T>) -> SVector<T, D> {
        AutoResidual2::residual(&AutoBetween(self.0.clone()), a, b)
    }
}

fn linearize(f: &dyn Factor, v: &Values) -> (Vec<f64>, Vec<f64>) {
    let m = f.residual_dim();
    let n: usize = f.keys().iter().map(|k| v.dim(*k).unwrap()).sum();
    let (mut e, mut j) = (vec![0.0; m], vec![0.0; m * n]);
    f.evaluate(v, &mut e, Some(&mut j)).unwrap();
    (e, j)
}

fn agree(analytic: &dyn Factor, other: &dyn Factor, v: &Values, tol: f64) -> Result<(), TestCaseError> {
    let (ea, ja) = linearize(analytic, v);
    let (eo, jo) = linearize(other, v);
    for (a, b) in ea.iter().zip(&eo) {
        prop_assert!((a - b).abs() < 1e-9, "errors {ea:?} vs {eo:?}");
    }
    for (a, b) in ja.iter().zip(&jo) {
        prop_assert!((a - b).abs() < tol * (1.0 + a.abs()), "Jacobians\n{ja:?}\nvs\n{jo:?}");
    }
    Ok(())
}

fn check<G: LieGroup, const D: usize>(a: G, b: G, m: G) -> Result<(), TestCaseError>
where
    AutoBetween<G>: AutoResidual2<D, D, D>,
    AutoPrior<G>: AutoResidual1<D, D>,
    NumericBetween<G>: AutoResidual2<D, D, D>,
{
    let mut v = Values::new();
    v.insert(X(0), a).unwrap();
    v.insert(X(1), b).unwrap();
    let noise = NoiseModel::unit(D);
    let between = BetweenFactor::new(X(0), X(1), m.clone(), noise.clone()).unwrap();
    let auto = Factor2::new([X(0), X(1)], noise.clone(), AutoBetween(m.clone())).unwrap();
    agree(&between, &auto, &v, 1e-9)?;
    let numeric = Factor2::new([X(0), X(1)], noise.clone(), NumericBetween(m.clone())).unwrap();
    agree(&between, &numeric, &v, 1e-5)?;
    let prior = PriorFactor::new(X(0), m.clone(), noise.clone()).unwrap();
    let auto = Factor1::new([X(0)], noise, AutoPrior(m)).unwrap();
    agree(&prior, &auto, &v, 1e-9)
}

/// Keeps rotation errors short of π, where Log is not differentiable.
fn short<G: LieGroup>(a: &G, b: &G, m: &G, angle: impl Fn(&G) -> f64) -> bool {
    angle(&m.between(&a.between(b))) < 3.0 && angle(&m.between(a)) < 3.0
}

proptest! {
    #[test]
    fn vectors(a in any_vector::<3>(), b in any_vector::<3>(), m in any_vector::<3>()) {
        check::<SVector<f64, 3>, 3>(a, b, m)?;
    }

    #[test]
    fn rot2(a in any_rot2(), b in any_rot2(), m in any_rot2()) {
        prop_assume!(short(&a, &b, &m, |r| r.angle().abs()));
        check::<Rot2, 1>(a, b, m)?;
    }

    #[test]
    fn pose2(a in any_pose2(), b in any_pose2(), m in any_pose2()) {
        prop_assume!(short(&a, &b, &m, |p| p.theta().abs()));
        check::<Pose2, 3>(a, b, m)?;
    }

    #[test]
    fn rot3(a in any_rot3(), b in any_rot3(), m in any_rot3()) {
        prop_assume!(short(&a, &b, &m, Rot3::angle));
        check::<Rot3, 3>(a, b, m)?;
    }

    #[test]
    fn pose3(a in any_pose3(), b in any_pose3(), m in any_pose3()) {
        prop_assume!(short(&a, &b, &m, |p| p.rotation().angle()));
        check::<Pose3, 6>(a, b, m)?;
    }
}

#[test]
fn at_the_identity_the_derivatives_are_finite() {
    // a prior at its own value: every error is zero, where sqrt and acos have infinite slopes
    for g in [Pose3::identity(), Pose3::from_parts(Rot3::identity(), nalgebra::Vector3::new(1.0, -2.0, 3.0))] {
        let mut v = Values::new();
        v.insert(X(0), g).unwrap();
        let prior = PriorFactor::new(X(0), g, NoiseModel::unit(6)).unwrap();
        let auto = Factor1::<_, 6, 6>::new([X(0)], NoiseModel::unit(6), AutoPrior(g)).unwrap();
        let (ea, ja) = linearize(&prior, &v);
        let (eo, jo) = linearize(&auto, &v);
        assert_eq!(ea, eo);
        assert!(jo.iter().all(|x| x.is_finite()));
        assert!(ja.iter().zip(&jo).all(|(a, b)| (a - b).abs() < 1e-12), "{ja:?} vs {jo:?}");
    }
}

/// A user variable: a positive scale, the group (ℝ₊, ×), optimised through its logarithm
/// (`s ⊕ δ = s·exp(δ)`); its adjoint and Jacobians are the trait's dual-number defaults.
#[derive(Clone, Copy, Debug)]
struct Scale<T = f64>(T);
impl<T: Real> Group<T> for Scale<T> {
    fn tangent_dim(&self) -> usize {
        1
    }
    fn compose(&self, o: &Self) -> Self {
        Scale(self.0 * o.0)
    }
    fn inverse(&self) -> Self {
        Scale(T::one() / self.0)
    }
    fn exp(xi: &[T]) -> Self {
        Scale(xi[0].exp())
    }
    fn log(&self, out: &mut [T]) {
        out[0] = self.0.ln();
    }
}
impl LieGroup for Scale {
    type Jacobian = Matrix1<f64>;
    type Over<T: Real> = Scale<T>;
    fn cast<T: Real>(&self) -> Scale<T> {
        Scale(T::constant(self.0))
    }
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.0 > 0.0
    }
}

/// A scaled distance between two points: ‖b − a‖ · s = measured.
struct ScaledRange(f64);
impl AutoResidual3<1, 2, 2, 1> for ScaledRange {
    type V1 = SVector<f64, 2>;
    type V2 = SVector<f64, 2>;
    type V3 = Scale;
    fn residual<T: Real>(&self, a: &SVector<T, 2>, b: &SVector<T, 2>, s: &Scale<T>) -> SVector<T, 1> {
        let d = b - a;
        SVector::<T, 1>::new((d.x * d.x + d.y * d.y).sqrt() * s.0 - self.0)
    }
}

#[test]
fn a_user_variable_in_an_autodiff_factor_optimises() {
    let mut g = factorgraph::FactorGraph::new();
    let noise = NoiseModel::isotropic(2, 1e-3).unwrap();
    g.add(PriorFactor::new(X(0), SVector::<f64, 2>::new(0.0, 0.0), noise.clone()).unwrap()).unwrap();
    g.add(PriorFactor::new(X(1), SVector::<f64, 2>::new(3.0, 4.0), noise).unwrap()).unwrap();
    let f = Factor3::new(
        [X(0), X(1), factorgraph::Key::symbol('s', 0)],
        NoiseModel::isotropic(1, 0.01).unwrap(),
        ScaledRange(10.0),
    )
    .unwrap();
    let mut v = Values::new();
    v.insert(X(0), SVector::<f64, 2>::new(0.1, -0.1)).unwrap();
    v.insert(X(1), SVector::<f64, 2>::new(2.9, 4.2)).unwrap();
    v.insert(factorgraph::Key::symbol('s', 0), Scale(1.6)).unwrap();
    factorgraph::check_jacobians(&f, &v).unwrap();
    g.add(f).unwrap();
    let s = LevenbergMarquardt::default().optimize(&g, &v).unwrap();
    let scale = s.values.get::<Scale>(factorgraph::Key::symbol('s', 0)).unwrap().0;
    assert!((scale - 2.0).abs() < 1e-4, "scale {scale}");
}

mod sensors {
    use super::*;
    use factorgraph::L;
    use factorgraph::sensors::{BearingRange2, BearingRange3, Position2, Position3};
    use nalgebra::{Vector2, Vector3};

    struct AutoBearingRange2(f64, f64);
    impl AutoResidual2<2, 3, 2> for AutoBearingRange2 {
        type V1 = Pose2;
        type V2 = Vector2<f64>;
        fn residual<T: Real>(&self, x: &Pose2<T>, l: &SVector<T, 2>) -> SVector<T, 2> {
            let q = x.transform_to(l);
            let n = (q.x * q.x + q.y * q.y).sqrt();
            let seen = Rot2::from_cos_sin(q.x, q.y);
            let b = Rot2::new(T::constant(self.0)).between(&seen).angle();
            SVector::<T, 2>::new(b, n - self.1)
        }
    }

    struct AutoBearingRange3(BearingRange3);
    impl AutoResidual2<3, 6, 3> for AutoBearingRange3 {
        type V1 = Pose3;
        type V2 = Vector3<f64>;
        fn residual<T: Real>(&self, x: &Pose3<T>, l: &SVector<T, 3>) -> SVector<T, 3> {
            let q = x.transform_to(l);
            let n = (q.x * q.x + q.y * q.y + q.z * q.z).sqrt();
            let d = q / n;
            let (b1, b2) = self.0.basis();
            let dot = |b: Vector3<f64>| d.x * b.x + d.y * b.y + d.z * b.z;
            SVector::<T, 3>::new(dot(b1), dot(b2), n - self.0.range())
        }
    }

    struct AutoPosition2(Vector2<f64>);
    impl AutoResidual1<2, 3> for AutoPosition2 {
        type V1 = Pose2;
        fn residual<T: Real>(&self, x: &Pose2<T>) -> SVector<T, 2> {
            x.translation() - self.0.map(T::constant)
        }
    }

    struct AutoPosition3(Vector3<f64>);
    impl AutoResidual1<3, 6> for AutoPosition3 {
        type V1 = Pose3;
        fn residual<T: Real>(&self, x: &Pose3<T>) -> SVector<T, 3> {
            x.translation() - self.0.map(T::constant)
        }
    }

    fn values<P: Variable, Q: Variable>(p: P, l: Q) -> Values {
        let mut v = Values::new();
        v.insert(X(0), p).unwrap();
        v.insert(L(0), l).unwrap();
        v
    }

    proptest! {
        #[test]
        fn bearing_range_2d(x in any_pose2(), l in any_vector::<2>(), b in -3.0f64..3.0, r in 0.1f64..20.0) {
            prop_assume!((l - x.translation()).norm() > 0.1);
            let v = values(x, l);
            let noise = NoiseModel::diagonal(&[0.01, 0.1]).unwrap();
            let hand = Factor2::new([X(0), L(0)], noise.clone(), BearingRange2::new(b, r).unwrap()).unwrap();
            assert_jacobians(&hand, &v)?;
            // away from the bearing error's wrap at ±π
            let e = linearize(&hand, &v).0[0];
            prop_assume!(e.abs() < 3.0);
            agree(&hand, &Factor2::new([X(0), L(0)], noise, AutoBearingRange2(b, r)).unwrap(), &v, 1e-9)?;
        }

        #[test]
        fn bearing_range_3d(x in any_pose3(), l in any_vector::<3>(), u in any_vector::<3>(), r in 0.1f64..20.0) {
            prop_assume!((l - x.translation()).norm() > 0.1 && u.norm() > 0.1);
            let v = values(x, l);
            let m = BearingRange3::new(u, r).unwrap();
            let noise = NoiseModel::diagonal(&[0.01, 0.01, 0.1]).unwrap();
            let hand = Factor2::new([X(0), L(0)], noise.clone(), m).unwrap();
            assert_jacobians(&hand, &v)?;
            agree(&hand, &Factor2::new([X(0), L(0)], noise, AutoBearingRange3(m)).unwrap(), &v, 1e-9)?;
        }

        #[test]
        fn positions(x2 in any_pose2(), x3 in any_pose3(), m2 in any_vector::<2>(), m3 in any_vector::<3>()) {
            let mut v = Values::new();
            v.insert(X(0), x2).unwrap();
            v.insert(X(1), x3).unwrap();
            let hand2 = Factor1::new([X(0)], NoiseModel::unit(2), Position2::new(m2).unwrap()).unwrap();
            let hand3 = Factor1::new([X(1)], NoiseModel::unit(3), Position3::new(m3).unwrap()).unwrap();
            assert_jacobians(&hand2, &v)?;
            assert_jacobians(&hand3, &v)?;
            agree(&hand2, &Factor1::new([X(0)], NoiseModel::unit(2), AutoPosition2(m2)).unwrap(), &v, 1e-12)?;
            agree(&hand3, &Factor1::new([X(1)], NoiseModel::unit(3), AutoPosition3(m3)).unwrap(), &v, 1e-12)?;
        }
    }

    #[test]
    fn slam_with_bearing_range_and_gps_recovers_the_landmarks() {
        // a robot on a square, seeing four landmarks, with a GPS fix at two poses
        let truth: Vec<Pose2> =
            (0..8).map(|i| Pose2::new((i % 4) as f64 * 2.0, (i / 4) as f64 * 2.0, 0.1 * i as f64)).collect();
        let marks = [Vector2::new(1.0, 5.0), Vector2::new(5.0, 5.0), Vector2::new(7.0, -1.0), Vector2::new(-1.0, -2.0)];
        let mut g = factorgraph::FactorGraph::new();
        let mut v = Values::new();
        for (i, p) in truth.iter().enumerate() {
            let i = i as u64;
            if i > 0 {
                let m = truth[i as usize - 1].between(p);
                g.add(BetweenFactor::new(X(i - 1), X(i), m, NoiseModel::isotropic(3, 0.05).unwrap()).unwrap()).unwrap();
            }
            for (k, l) in marks.iter().enumerate() {
                let b = p.bearing_jac(l, None, None).angle();
                let r = p.range_jac(l, None, None);
                let f = Factor2::new(
                    [X(i), L(k as u64)],
                    NoiseModel::diagonal(&[0.01, 0.05]).unwrap(),
                    BearingRange2::new(b, r).unwrap(),
                );
                g.add(f.unwrap()).unwrap();
            }
            v.insert(X(i), Pose2::new(p.x() + 0.3, p.y() - 0.2, p.theta() + 0.1)).unwrap();
        }
        for i in [0usize, 7] {
            let gps = Factor1::new(
                [X(i as u64)],
                NoiseModel::isotropic(2, 0.01).unwrap(),
                Position2::new(truth[i].translation()).unwrap(),
            );
            g.add(gps.unwrap()).unwrap();
        }
        for (k, l) in marks.iter().enumerate() {
            v.insert(L(k as u64), l + Vector2::new(0.5, -0.4)).unwrap();
        }
        let s = LevenbergMarquardt::default().optimize(&g, &v).unwrap();
        assert!(s.report.final_error < 1e-6, "{:?}", s.report);
        for (k, l) in marks.iter().enumerate() {
            let got = s.values.get::<Vector2<f64>>(L(k as u64)).unwrap();
            assert!((got - l).norm() < 1e-4, "landmark {k}: {got} vs {l}");
        }
    }
}
