//! One planning problem: the map, the hull, start and goal, and the targets.

use std::sync::Arc;

use nalgebra::Vector4;

use crate::Error;
use crate::dynamic::{DynamicModel, Target};
use crate::obstacle::ShipBody;
use crate::sdf::SignedDistanceField;

/// One planning problem: the signed distance field of the map, the hull, start and goal states
/// `[x, y, vx, vy]` (m, m/s).
#[derive(Debug, Clone)]
pub struct Problem {
    /// The map's signed distance field (shared, never copied into factors).
    pub sdf: Arc<SignedDistanceField>,
    /// The own ship's hull.
    pub body: ShipBody,
    /// Start state.
    pub start: Vector4<f64>,
    /// Goal state.
    pub goal: Vector4<f64>,
    /// Target vessels at the start of the plan (constant velocity).
    pub targets: Vec<Target>,
}

impl Problem {
    /// Checks the start, goal, hull and targets against [`limits`](crate::limits) (and each
    /// target's field under `model`); the error names the field.
    pub fn validate(&self, model: &DynamicModel) -> Result<(), Error> {
        use crate::ranges::{self, check};
        for (name, x) in [("start", &self.start), ("goal", &self.goal)] {
            check(&format!("{name}.x_m"), x[0], ranges::COORDINATE_M, "m")?;
            check(&format!("{name}.y_m"), x[1], ranges::COORDINATE_M, "m")?;
            let (lo, hi) = ranges::SPEED_MPS;
            check(&format!("{name}.vx_mps"), x[2], (-hi, hi), "m/s")?;
            check(&format!("{name}.vy_mps"), x[3], (-hi, hi), "m/s")?;
            check(&format!("{name} speed"), x.fixed_rows::<2>(2).norm(), (lo, hi), "m/s")?;
        }
        if self.body.circles.is_empty() || self.body.circles.len() > 100 {
            return Err(Error::invalid("body", format!("{} hull circles: give 1 to 100", self.body.circles.len())));
        }
        let (lo, hi) = ranges::HULL_M;
        for (i, c) in self.body.circles.iter().enumerate() {
            check(&format!("body[{i}].radius_m"), c.radius_m, ranges::HULL_M, "m")?;
            check(&format!("body[{i}].forward_m"), c.forward_m, (lo - hi, hi), "m")?;
            check(&format!("body[{i}].left_m"), c.left_m, (lo - hi, hi), "m")?;
        }
        if self.targets.len() > ranges::MAX_TARGETS {
            return Err(Error::invalid(
                "targets",
                format!("{} targets: the limit is {}", self.targets.len(), ranges::MAX_TARGETS),
            ));
        }
        for (k, t) in self.targets.iter().enumerate() {
            let field = format!("targets[{k}]");
            t.validate(&field)?;
            model.validate_target(t, &field)?;
        }
        Ok(())
    }
}

pub use crate::state::position;
