//! The own ship's body as circles, the hinge loss (paper eq. 10) and the static-obstacle factor
//! (paper eq. 9) at a support state; its GP-interpolated version is
//! [`gp::Interpolated`]`<StaticObstacle, 4>`.

use std::sync::Arc;

use factorgraph::Residual1;
use nalgebra::{Matrix2, SMatrix, Vector1, Vector2, Vector4};

use crate::sdf::SignedDistanceField;

/// One circle of the hull, in the body frame (x forward along the velocity, y to port), metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyCircle {
    /// Offset forward of the reference point.
    pub forward_m: f64,
    /// Offset to port (left) of the reference point.
    pub left_m: f64,
    /// Radius.
    pub radius_m: f64,
}

/// Speed below which the heading (taken from the velocity) is undefined: offsets are then taken
/// unrotated and their velocity derivative as zero.
pub const MIN_HEADING_SPEED_MPS: f64 = 1e-3;

impl BodyCircle {
    /// A circle of radius `r` at the reference point.
    pub fn centred(radius_m: f64) -> BodyCircle {
        BodyCircle { forward_m: 0.0, left_m: 0.0, radius_m }
    }

    /// The circle's centre for state `[x, y, vx, vy]` (heading = course over ground) and
    /// `∂centre/∂state` (2 × 4).
    #[inline]
    pub fn centre(&self, x: &Vector4<f64>) -> (Vector2<f64>, SMatrix<f64, 2, 4>) {
        let p = crate::state::position(x);
        let mut j = SMatrix::<f64, 2, 4>::zeros();
        j[(0, 0)] = 1.0;
        j[(1, 1)] = 1.0;
        if self.forward_m == 0.0 && self.left_m == 0.0 {
            return (p, j);
        }
        let (vx, vy) = (x[2], x[3]);
        let s2 = vx * vx + vy * vy;
        let o = Vector2::new(self.forward_m, self.left_m);
        if s2 < MIN_HEADING_SPEED_MPS * MIN_HEADING_SPEED_MPS {
            return (p + o, j);
        }
        let s = s2.sqrt();
        let (c, sn) = (vx / s, vy / s);
        let r = Matrix2::new(c, -sn, sn, c);
        // ∂(R o)/∂ψ = R J o with J the 90° rotation; ∂ψ/∂v = (−vy, vx)/|v|²
        let dro = r * Vector2::new(-o.y, o.x);
        let dpsi = Vector2::new(-vy, vx) / s2;
        for k in 0..2 {
            j[(k, 2)] = dro[k] * dpsi.x;
            j[(k, 3)] = dro[k] * dpsi.y;
        }
        (p + r * o, j)
    }
}

/// The hull as circles. The default is gpmp2's point robot: one circle of radius 0.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipBody {
    /// The circles.
    pub circles: Vec<BodyCircle>,
}

impl Default for ShipBody {
    fn default() -> Self {
        ShipBody { circles: vec![BodyCircle::centred(0.0)] }
    }
}

impl ShipBody {
    /// How far the hull reaches from its reference point: its farthest circle's edge, metres.
    ///
    /// ```
    /// use planning::obstacle::{BodyCircle, ShipBody};
    /// let body = ShipBody { circles: vec![BodyCircle { forward_m: 3.0, left_m: 4.0, radius_m: 1.0 }] };
    /// assert_eq!(body.reach_m(), 6.0);
    /// assert_eq!(ShipBody::default().reach_m(), 0.0);
    /// ```
    pub fn reach_m(&self) -> f64 {
        self.circles.iter().map(|c| c.forward_m.hypot(c.left_m) + c.radius_m).fold(0.0, f64::max)
    }
}

/// The hinge loss `c(d) = ε − d` for `d ≤ ε`, 0 beyond (paper eq. 10), with `∂c/∂d`.
///
/// ```
/// assert_eq!(planning::obstacle::hinge(0.5, 2.0), (1.5, -1.0));
/// assert_eq!(planning::obstacle::hinge(3.0, 2.0), (0.0, 0.0));
/// ```
pub fn hinge(d: f64, epsilon: f64) -> (f64, f64) {
    if d <= epsilon { (epsilon - d, -1.0) } else { (0.0, 0.0) }
}

/// The static-obstacle residual of one hull circle at one state: `e = c(d(centre) − r)` with safety
/// distance `ε`, i.e. `ε + r − d(centre)` inside the margin.
///
/// ```
/// use std::sync::Arc;
/// use factorgraph::Residual1;
/// use planning::obstacle::{BodyCircle, StaticObstacle};
/// use planning::sdf::SignedDistanceField;
/// use nalgebra::{Vector2, Vector4};
/// let sdf = Arc::new(SignedDistanceField::from_data(Vector2::zeros(), 1.0, 2, 2, vec![1.0, 2.0, 1.0, 2.0])?);
/// let f = StaticObstacle::new(sdf, BodyCircle::centred(0.5), 1.0);
/// let e = f.residual(&Vector4::new(0.5, 0.5, 0.0, 0.0), None);
/// assert!((e[0] - 0.0).abs() < 1e-12); // d = 1.5 = ε + r: on the margin
/// # Ok::<(), planning::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct StaticObstacle {
    sdf: Arc<SignedDistanceField>,
    circle: BodyCircle,
    epsilon: f64,
}

impl StaticObstacle {
    /// For `circle` against `sdf` with safety distance `epsilon` (metres).
    pub fn new(sdf: Arc<SignedDistanceField>, circle: BodyCircle, epsilon: f64) -> StaticObstacle {
        StaticObstacle { sdf, circle, epsilon }
    }
}

impl Residual1<1, 4> for StaticObstacle {
    type V1 = Vector4<f64>;
    #[inline]
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let (c, jc) = self.circle.centre(x);
        let (d, g) = self.sdf.value_and_gradient(&c);
        let (e, de) = hinge(d, self.epsilon + self.circle.radius_m);
        if let Some(j) = j {
            // ∂e/∂x = ∂c/∂d · ∇dᵀ · ∂centre/∂x
            *j = (g.transpose() * jc) * de;
        }
        Vector1::new(e)
    }
}
