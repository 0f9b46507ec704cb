//! The COLREG factor: a soft cost on being on the forbidden side of a target, so that compliance
//! does not rest on the initial trajectory alone (beyond the paper, whose D-GPMP2-COLREGs only
//! initialises on the right side).
//!
//! In the target's frame at time `t` (its constant-velocity position `c(t)`, course unit `u`, port
//! normal `n = (−u_y, u_x)`), the own position `p` has the offset `d = p − c`, along-track
//! `s = d·u` (positive ahead of the target) and lateral `l = d·n` (positive on its port side). With
//! the hinge `h(x) = max(0, x)`, a margin `m`, a window length `L` and
//! `g(x, a) = exp(−x² / 2a²)`:
//!
//! - [`Rule::PassOnSide`] (head-on: on its port side; overtaking: on the chosen side `σ = ±1`):
//!   `e = g(s, m) g(l, L) · h(m − σ l)`: while we are abeam of the target (|s| within about `m`) and
//!   near it (|l| within about `L`), we must be at least `m` on side `σ`. Astern of it, ahead of
//!   it, or far abeam, nothing is asked (the start of an overtaking is behind the target).
//! - [`Rule::PassAstern`] (crossing, giving way: rule 15's "avoid crossing ahead", at any range):
//!   `e = g(l, m) g₋(s, L) · min(h(s + m), L)` with `g₋(s, L) = g(s, L)` astern of the target
//!   (`s < 0`) and `1` ahead of it: while we are on its track (|l| within about `m`) we must be at
//!   least `m` astern; ahead of it, however far, its track is a wall of height `L` (the cost no
//!   longer grows with the distance ahead, so its gradient there only pushes off the track).
//!
//! Gradient in `p` (the velocity part of the state has none):
//! `∂e/∂p = −w h (s/a_s² u + l/a_l² n) + w h' ∂a/∂p` with the window `w`, its widths `a_s`, `a_l`,
//! the hinge's argument `a` (`∂a/∂p = −σ n` or `u`) and `h' = 1` where the hinge is active.
//! Property-tested against finite differences.

use factorgraph::Residual1;
use nalgebra::{SMatrix, Vector1, Vector2, Vector4};
use planning::dynamic::Target;

/// Which constraint a [`ColregResidual`] imposes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Be at least the margin on the target's port side (`side = 1`) or starboard side
    /// (`side = −1`) while near it.
    PassOnSide {
        /// `1`: the target's port side; `−1`: its starboard side.
        side: f64,
    },
    /// Be at least the margin astern of the target's beam while near it.
    PassAstern,
}

/// The COLREG residual of the own position at one time against one target (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColregResidual {
    /// The target's position at the state's time.
    pub centre: Vector2<f64>,
    /// The target's course unit vector.
    pub along: Vector2<f64>,
    /// The constraint.
    pub rule: Rule,
    /// Margin `m`, metres.
    pub margin_m: f64,
    /// Window length `L`, metres.
    pub window_m: f64,
}

impl ColregResidual {
    /// The residual against `target` at time `t` seconds (its constant-velocity position then).
    ///
    /// ```
    /// use colregs::factor::{ColregResidual, Rule};
    /// use factorgraph::Residual1;
    /// use nalgebra::{Vector2, Vector4};
    /// use planning::dynamic::{Target, TargetSize};
    /// let t = Target { position: Vector2::new(0.0, 0.0), speed_mps: 3.0, course_deg: 180.0,
    ///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
    /// let r = ColregResidual::new(&t, 0.0, Rule::PassOnSide { side: 1.0 }, 9.0, 27.0);
    /// // abeam, 20 m east of a south-bound target: its port side, beyond the margin
    /// assert_eq!(r.residual(&Vector4::new(20.0, 0.0, 0.0, 3.0), None)[0], 0.0);
    /// // 20 m west: its starboard side, a cost
    /// assert!(r.residual(&Vector4::new(-20.0, 0.0, 0.0, 3.0), None)[0] > 0.0);
    /// ```
    pub fn new(target: &Target, t: f64, rule: Rule, margin_m: f64, window_m: f64) -> ColregResidual {
        let along = crate::encounter::unit(target.course_deg);
        ColregResidual { centre: target.position_at(t), along, rule, margin_m, window_m }
    }
}

impl Residual1<1, 4> for ColregResidual {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let d = planning::state::position(x) - self.centre;
        let (u, n) = (self.along, Vector2::new(-self.along.y, self.along.x));
        let (s, l) = (d.dot(&u), d.dot(&n));
        let (m, wl) = (self.margin_m, self.window_m);
        // window widths along and across the target's track, and the hinge's argument
        let (a_s, a_l, arg, arg_grad) = match self.rule {
            Rule::PassOnSide { side } => (m, wl, m - side * l, -side * n),
            Rule::PassAstern => (wl, m, s + m, u),
        };
        // PassAstern: no window along the track ahead of the target, and a capped hinge
        let (ahead_unbounded, cap) = match self.rule {
            Rule::PassOnSide { .. } => (false, f64::INFINITY),
            Rule::PassAstern => (true, wl),
        };
        let s_w = if ahead_unbounded && s >= 0.0 { 0.0 } else { s };
        let w = (-0.5 * (s_w * s_w / (a_s * a_s) + l * l / (a_l * a_l))).exp();
        let h = arg.clamp(0.0, cap);
        if let Some(j) = j {
            let dh = if arg > 0.0 && arg < cap { 1.0 } else { 0.0 };
            let g = (u * (s_w / (a_s * a_s)) + n * (l / (a_l * a_l))) * (-w * h) + arg_grad * (w * dh);
            *j = SMatrix::<f64, 1, 4>::new(g.x, g.y, 0.0, 0.0);
        }
        Vector1::new(w * h)
    }
}

/// An apparent alteration of course (rules 8(b), 16): during the avoidance leg the own velocity must
/// point at least `ψ_min` to the chosen side of the route. With the route direction `r̂` and its
/// starboard normal `ŝ` (side `σ = 1` starboard, `−1` port), the residual on the velocity `v` is
/// `e = h(tan ψ_min · (v·r̂) − σ (v·ŝ))` (m/s; zero once the heading is `ψ_min` or more off the route
/// to that side, or when not moving along it), with the gradient `tan ψ_min r̂ − σ ŝ` where active.
///
/// ```
/// use colregs::factor::AlterationResidual;
/// use factorgraph::Residual1;
/// use nalgebra::{Vector2, Vector4};
/// let r = AlterationResidual::new(Vector2::new(0.0, 1.0), 1.0, 30.0);
/// // north at 3 m/s: 30° to starboard is missing
/// assert!(r.residual(&Vector4::new(0.0, 0.0, 0.0, 3.0), None)[0] > 1.0);
/// // 40° to starboard (east of north): satisfied
/// let v = Vector2::new(40f64.to_radians().sin(), 40f64.to_radians().cos()) * 3.0;
/// assert_eq!(r.residual(&Vector4::new(0.0, 0.0, v.x, v.y), None)[0], 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlterationResidual {
    route: Vector2<f64>,
    side: f64,
    tan_min: f64,
}

impl AlterationResidual {
    /// The residual for a route of direction `route` (any length), to `side` (`1` starboard, `−1`
    /// port), by at least `min_deg` degrees.
    pub fn new(route: Vector2<f64>, side: f64, min_deg: f64) -> AlterationResidual {
        let n = route.norm();
        let route = if n > 0.0 { route / n } else { Vector2::new(0.0, 1.0) };
        AlterationResidual { route, side: side.signum(), tan_min: min_deg.to_radians().tan() }
    }
}

impl Residual1<1, 4> for AlterationResidual {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        let v = planning::state::velocity(x);
        let stbd = Vector2::new(self.route.y, -self.route.x);
        let g = self.route * self.tan_min - stbd * self.side;
        let arg = g.dot(&v);
        if let Some(j) = j {
            *j = if arg > 0.0 { SMatrix::<f64, 1, 4>::new(0.0, 0.0, g.x, g.y) } else { SMatrix::zeros() };
        }
        Vector1::new(arg.max(0.0))
    }
}

/// Course and speed held (rule 17(a)): one component of the velocity, `e = a·v − c` (m/s) for a unit
/// `axis` `a` and the value `c` it should keep; two of them (along and across the course) hold a
/// velocity. Linear, so its Jacobian is `[0, 0, aₓ, a_y]`.
///
/// ```
/// use colregs::factor::HoldResidual;
/// use factorgraph::Residual1;
/// use nalgebra::{Vector2, Vector4};
/// // hold 3 m/s north: a velocity 0.5 m/s east of it costs 0.5 across
/// let across = HoldResidual::new(Vector2::new(1.0, 0.0), 0.0);
/// assert_eq!(across.residual(&Vector4::new(0.0, 0.0, 0.5, 3.0), None)[0], 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldResidual {
    axis: Vector2<f64>,
    value: f64,
}

impl HoldResidual {
    /// The residual `axis · v − value` (`axis` is used as given: a unit vector gives m/s).
    pub fn new(axis: Vector2<f64>, value: f64) -> HoldResidual {
        HoldResidual { axis, value }
    }
}

impl Residual1<1, 4> for HoldResidual {
    type V1 = Vector4<f64>;
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> Vector1<f64> {
        if let Some(j) = j {
            *j = SMatrix::<f64, 1, 4>::new(0.0, 0.0, self.axis.x, self.axis.y);
        }
        Vector1::new(self.axis.x * x[2] + self.axis.y * x[3] - self.value)
    }
}
