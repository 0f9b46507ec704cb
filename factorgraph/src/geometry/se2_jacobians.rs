//! The operations of [`Rot2`] and [`Pose2`] with their Jacobians (right perturbations, tangent
//! `(x, y, θ)`), GTSAM's `OptionalJacobian` habit: pass `Some(&mut h)` for each one wanted.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, RowVector2, RowVector3, Vector2, Vector3};

use super::se2::{inverse_right_jacobian, right_jacobian};
use super::set;
use crate::{Pose2, Rot2};

/// `J = [[0, −1], [1, 0]]`: `d/dθ R(θ) = R(θ) J`.
fn perp(p: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-p.y, p.x)
}

impl Rot2 {
    /// `self · o` with `∂/∂self = 1`, `∂/∂o = 1` (SO(2) is commutative).
    pub fn compose_jac(&self, o: &Rot2, h1: Option<&mut f64>, h2: Option<&mut f64>) -> Rot2 {
        set(h1, || 1.0);
        set(h2, || 1.0);
        *self * *o
    }
    /// `self⁻¹ · o` with `∂/∂self = −1`, `∂/∂o = 1`.
    pub fn between_jac(&self, o: &Rot2, h1: Option<&mut f64>, h2: Option<&mut f64>) -> Rot2 {
        set(h1, || -1.0);
        set(h2, || 1.0);
        self.inverse() * *o
    }
    /// `R p` with `∂/∂R = R J p` and `∂/∂p = R`.
    pub fn rotate_jac(
        &self,
        p: &Vector2<f64>,
        h_r: Option<&mut Vector2<f64>>,
        h_p: Option<&mut Matrix2<f64>>,
    ) -> Vector2<f64> {
        let q = self.rotate(p);
        set(h_r, || perp(&q));
        set(h_p, || self.matrix());
        q
    }
    /// `Rᵀ p` with `∂/∂R = −J Rᵀp` and `∂/∂p = Rᵀ`.
    pub fn unrotate_jac(
        &self,
        p: &Vector2<f64>,
        h_r: Option<&mut Vector2<f64>>,
        h_p: Option<&mut Matrix2<f64>>,
    ) -> Vector2<f64> {
        let q = self.unrotate(p);
        set(h_r, || -perp(&q));
        set(h_p, || self.matrix().transpose());
        q
    }
}

impl Pose2 {
    /// `self · o` with `∂/∂self = Ad(o⁻¹)` and `∂/∂o = I`.
    pub fn compose_jac(&self, o: &Pose2, h1: Option<&mut Matrix3<f64>>, h2: Option<&mut Matrix3<f64>>) -> Pose2 {
        set(h1, || o.inverse().adjoint());
        set(h2, Matrix3::identity);
        *self * *o
    }
    /// `self⁻¹ · o` with `∂/∂self = −Ad(g⁻¹)` (`g` the result) and `∂/∂o = I`.
    pub fn between_jac(&self, o: &Pose2, h1: Option<&mut Matrix3<f64>>, h2: Option<&mut Matrix3<f64>>) -> Pose2 {
        let g = self.between(o);
        set(h1, || -g.inverse().adjoint());
        set(h2, Matrix3::identity);
        g
    }
    /// The inverse with `∂/∂self = −Ad(self)`.
    pub fn inverse_jac(&self, h: Option<&mut Matrix3<f64>>) -> Pose2 {
        set(h, || -self.adjoint());
        self.inverse()
    }
    /// `R p + t` with `∂/∂pose = [R, R J p]` and `∂/∂p = R`.
    pub fn transform_from_jac(
        &self,
        p: &Vector2<f64>,
        h_pose: Option<&mut Matrix2x3<f64>>,
        h_p: Option<&mut Matrix2<f64>>,
    ) -> Vector2<f64> {
        let r = self.rotation().matrix();
        set(h_pose, || {
            let rj = perp(&(r * p));
            Matrix2x3::new(r[(0, 0)], r[(0, 1)], rj.x, r[(1, 0)], r[(1, 1)], rj.y)
        });
        set(h_p, || r);
        self.transform_from(p)
    }
    /// `Rᵀ (p − t)` with `∂/∂pose = [−I, −J q]` (`q` the result) and `∂/∂p = Rᵀ`.
    pub fn transform_to_jac(
        &self,
        p: &Vector2<f64>,
        h_pose: Option<&mut Matrix2x3<f64>>,
        h_p: Option<&mut Matrix2<f64>>,
    ) -> Vector2<f64> {
        let q = self.transform_to(p);
        set(h_pose, || Matrix2x3::new(-1.0, 0.0, q.y, 0.0, -1.0, -q.x));
        set(h_p, || self.rotation().matrix().transpose());
        q
    }
    /// The distance to a point, with `∂/∂pose = [−dᵀR/r, 0]` and `∂/∂p = dᵀ/r` (`d = p − t`;
    /// both zero at `r = 0`, where the range is not differentiable).
    pub fn range_jac(
        &self,
        p: &Vector2<f64>,
        h_pose: Option<&mut RowVector3<f64>>,
        h_p: Option<&mut RowVector2<f64>>,
    ) -> f64 {
        let d = p - self.translation();
        let r = d.norm();
        let u = if r > 0.0 { d / r } else { Vector2::zeros() };
        set(h_pose, || {
            let g = -self.rotation().unrotate(&u);
            RowVector3::new(g.x, g.y, 0.0)
        });
        set(h_p, || u.transpose());
        r
    }
    /// The bearing of a point in this pose's frame, `atan2(q.y, q.x)` with `q = Rᵀ(p − t)`, with
    /// `∂/∂pose = [q.y/r², −q.x/r², −1]` and `∂/∂p = [−q.y, q.x] Rᵀ / r²` (zero at `r = 0`).
    pub fn bearing_jac(
        &self,
        p: &Vector2<f64>,
        h_pose: Option<&mut RowVector3<f64>>,
        h_p: Option<&mut RowVector2<f64>>,
    ) -> Rot2 {
        let q = self.transform_to(p);
        let r2 = q.norm_squared();
        let inv = if r2 > 0.0 { 1.0 / r2 } else { 0.0 };
        set(h_pose, || RowVector3::new(q.y * inv, -q.x * inv, -1.0));
        set(h_p, || RowVector2::new(-q.y * inv, q.x * inv) * self.rotation().matrix().transpose());
        Rot2::new(q.y.atan2(q.x))
    }
    /// [`expmap`](Pose2::expmap) with its derivative, the right Jacobian `Jr(ξ)`.
    pub fn expmap_jac(xi: &[f64], h: Option<&mut Matrix3<f64>>) -> Pose2 {
        set(h, || right_jacobian(xi));
        Pose2::expmap(xi)
    }
    /// [`logmap`](Pose2::logmap) with its derivative `Jr⁻¹(ξ)`.
    pub fn logmap_jac(&self, h: Option<&mut Matrix3<f64>>) -> Vector3<f64> {
        let xi = self.logmap();
        set(h, || inverse_right_jacobian(xi.as_slice()));
        xi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_jacobian_inverts() {
        for xi in [[0.3, -0.2, 0.7], [1.0, 2.0, 1e-7], [-2.0, 0.5, -2.9]] {
            let p = right_jacobian(&xi) * inverse_right_jacobian(&xi);
            assert!((p - Matrix3::identity()).abs().max() < 1e-12, "{p}");
        }
    }
}
