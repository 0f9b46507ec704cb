//! The group laws of every built-in Lie group and of user groups that rely on the trait's
//! dual-number adjoint and Jacobian (`testing::assert_lie_group`), and those defaults against the
//! closed forms.

use factorgraph::autodiff::Real;
use factorgraph::testing::*;
use factorgraph::{Group, LieGroup, Pose2, TangentMatrix};
use nalgebra::{DMatrix, DMatrixViewMut, SMatrix, Vector3};
use proptest::prelude::*;

/// Four planar poses side by side (tangent dimension 12, more than one pass of the defaults'
/// eight-direction dual numbers), with no adjoint or Jacobian of its own.
#[derive(Clone, Copy, Debug)]
struct Fleet<T: Real = f64>([Pose2<T>; 4]);

impl<T: Real> Group<T> for Fleet<T> {
    fn tangent_dim(&self) -> usize {
        12
    }
    fn compose(&self, o: &Self) -> Self {
        Fleet(std::array::from_fn(|i| self.0[i].compose(&o.0[i])))
    }
    fn inverse(&self) -> Self {
        Fleet(self.0.map(|p| p.inverse()))
    }
    fn exp(xi: &[T]) -> Self {
        Fleet(std::array::from_fn(|i| Pose2::expmap(&xi[3 * i..3 * i + 3])))
    }
    fn log(&self, out: &mut [T]) {
        for (i, p) in self.0.iter().enumerate() {
            out[3 * i..3 * i + 3].copy_from_slice(p.logmap().as_slice());
        }
    }
}

impl LieGroup for Fleet {
    type Jacobian = SMatrix<f64, 12, 12>;
    type Over<T: Real> = Fleet<T>;
    fn cast<T: Real>(&self) -> Fleet<T> {
        Fleet(self.0.map(|p| p.cast()))
    }
    fn is_finite(&self) -> bool {
        self.0.iter().all(LieGroup::is_finite)
    }
}

/// The same with a dynamic Jacobian type.
#[derive(Clone, Copy, Debug)]
struct DynFleet<T: Real = f64>(Fleet<T>);

impl<T: Real> Group<T> for DynFleet<T> {
    fn tangent_dim(&self) -> usize {
        12
    }
    fn compose(&self, o: &Self) -> Self {
        DynFleet(self.0.compose(&o.0))
    }
    fn inverse(&self) -> Self {
        DynFleet(self.0.inverse())
    }
    fn exp(xi: &[T]) -> Self {
        DynFleet(Fleet::exp(xi))
    }
    fn log(&self, out: &mut [T]) {
        self.0.log(out)
    }
}

impl LieGroup for DynFleet {
    type Jacobian = DMatrix<f64>;
    type Over<T: Real> = DynFleet<T>;
    fn cast<T: Real>(&self) -> DynFleet<T> {
        DynFleet(self.0.cast())
    }
    fn is_finite(&self) -> bool {
        LieGroup::is_finite(&self.0)
    }
}

fn any_fleet() -> impl Strategy<Value = Fleet> {
    [any_pose2(), any_pose2(), any_pose2(), any_pose2()].prop_map(Fleet)
}

fn entries<M: TangentMatrix>(m: &M, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    m.write_to(DMatrixViewMut::from_slice(&mut out, n, n));
    out
}

/// The block-diagonal matrix of the four poses' closed forms.
fn block_diagonal(blocks: [nalgebra::Matrix3<f64>; 4]) -> Vec<f64> {
    let mut m = DMatrix::zeros(12, 12);
    for (i, b) in blocks.iter().enumerate() {
        m.fixed_view_mut::<3, 3>(3 * i, 3 * i).copy_from(b);
    }
    m.as_slice().to_vec()
}

fn near(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * (1.0 + x.abs()))
}

/// Rotations of the elements a law is checked at stay short of π, where `Log` is not smooth.
fn short(angle: f64) -> bool {
    angle.abs() < 3.0
}

proptest! {
    #[test]
    fn vectors(a in any_vector::<4>(), b in any_vector::<4>(), d in any_tangent(4)) {
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn dynamic_vectors(a in any_dvector(5), b in any_dvector(5), d in any_tangent(5)) {
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn rot2(a in any_rot2(), b in any_rot2(), d in any_tangent(1)) {
        prop_assume!(short(b.angle()));
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn pose2(a in any_pose2(), b in any_pose2(), d in any_tangent(3)) {
        prop_assume!(short(b.theta()));
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn rot3(a in any_rot3(), b in any_rot3(), d in any_tangent(3)) {
        prop_assume!(short(b.angle()));
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn pose3(a in any_pose3(), b in any_pose3(), d in any_tangent(6)) {
        prop_assume!(short(b.rotation().angle()));
        assert_lie_group(&a, &b, &d)?;
    }

    #[test]
    fn a_user_group_on_the_dual_defaults(a in any_fleet(), b in any_fleet(), d in any_tangent(12)) {
        prop_assume!(b.0.iter().all(|p| short(p.theta())));
        assert_lie_group(&a, &b, &d)?;
        assert_lie_group(&DynFleet(a), &DynFleet(b), &d)?;
    }

    #[test]
    fn the_dual_defaults_are_the_closed_forms(a in any_fleet(), xi in any_tangent(12)) {
        let ad = block_diagonal(a.0.map(|p| p.adjoint()));
        prop_assert!(near(&entries(&a.adjoint(), 12), &ad, 1e-12));
        prop_assert!(near(&entries(&DynFleet(a).adjoint(), 12), &ad, 1e-12));
        let jri = block_diagonal(std::array::from_fn(|i| <Pose2 as LieGroup>::inverse_right_jacobian(&xi[3 * i..3 * i + 3])));
        prop_assert!(near(&entries(&Fleet::inverse_right_jacobian(&xi), 12), &jri, 1e-9));
        prop_assert!(near(&entries(&DynFleet::inverse_right_jacobian(&xi), 12), &jri, 1e-9));
    }
}

#[test]
fn rot3_follows_nalgebra_to_the_bit() {
    use factorgraph::Rot3;
    use nalgebra::UnitQuaternion;
    let axes = [Vector3::new(0.3, -0.8, 0.52), Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.1, 0.0, 0.02)];
    for (i, w) in axes.iter().enumerate() {
        for (j, u) in axes.iter().enumerate() {
            let (a, b) = (Rot3::expmap(&(w * 0.7)), Rot3::expmap(&(u * (0.4 + i as f64))));
            let (qa, qb) = (a.quaternion(), b.quaternion());
            let p = Vector3::new(1.5, -2.0, 0.25 * j as f64);
            assert_eq!((a * b).quaternion(), UnitQuaternion::new_normalize((qa * qb).into_inner()));
            assert_eq!(a.rotate(&p), qa * p);
            assert_eq!(a.unrotate(&p), qa.inverse_transform_vector(&p));
            assert_eq!(a.matrix(), qa.to_rotation_matrix().into_inner());
            assert_eq!(a.between(&b).quaternion(), UnitQuaternion::new_normalize((qa.inverse() * qb).into_inner()));
        }
    }
}
