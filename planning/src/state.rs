//! The planner's state `[x, y, vx, vy]` (east and north metres and metres a second, the local
//! frame of `docs/DESIGN.md`): its parts by name, so that call sites read `position(x)` and
//! `velocity(x)`, not indices.
//!
//! ```
//! use nalgebra::{Vector2, Vector4};
//! use planning::state::{position, state, velocity};
//! let x = state(Vector2::new(10.0, -5.0), Vector2::new(0.0, 3.0));
//! assert_eq!(x, Vector4::new(10.0, -5.0, 0.0, 3.0));
//! assert_eq!((position(&x), velocity(&x)), (Vector2::new(10.0, -5.0), Vector2::new(0.0, 3.0)));
//! ```

use nalgebra::{Vector2, Vector4};

/// The position part of a state, metres.
pub fn position(x: &Vector4<f64>) -> Vector2<f64> {
    Vector2::new(x[0], x[1])
}

/// The velocity part of a state, m/s.
pub fn velocity(x: &Vector4<f64>) -> Vector2<f64> {
    Vector2::new(x[2], x[3])
}

/// The state at `position` with `velocity`.
pub fn state(position: Vector2<f64>, velocity: Vector2<f64>) -> Vector4<f64> {
    Vector4::new(position.x, position.y, velocity.x, velocity.y)
}
