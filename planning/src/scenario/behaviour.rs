//! The `[[targets]]` keys of a target's behaviour ([`crate::behaviour`]), checked.

use super::place::Places;
use crate::behaviour::{CourseChange, Reaction, TargetBehaviour};
use crate::{Error, ranges};

/// The `[[targets]]` keys of a behaviour, as read.
pub(super) struct BehaviourSpec<'a> {
    pub(super) changes: &'a [CourseChange],
    pub(super) route_m: &'a [[f64; 2]],
    pub(super) route_deg: &'a [[f64; 2]],
    pub(super) reaction: Option<Reaction>,
}

impl BehaviourSpec<'_> {
    /// The behaviour of target `field` (`targets[k]`), checked; errors name the key.
    pub(super) fn build(&self, field: &str, places: &Places) -> Result<TargetBehaviour, Error> {
        let has_route = !self.route_m.is_empty() || !self.route_deg.is_empty();
        if !self.changes.is_empty() && has_route {
            return Err(Error::invalid(format!("{field}.changes"), "give changes or a route, not both"));
        }
        if !self.route_m.is_empty() && !self.route_deg.is_empty() {
            return Err(Error::invalid(format!("{field}.route_deg"), "give route_m or route_deg, not both"));
        }
        for (i, c) in self.changes.iter().enumerate() {
            let f = |k: &str| format!("{field}.changes[{i}].{k}");
            ranges::check(&f("at_s"), c.at_s, (0.0, ranges::TOTAL_TIME_S.1), "s")?;
            ranges::check(&f("course_deg"), c.course_deg, (-360.0, 360.0), "degrees")?;
            ranges::check(&f("speed_mps"), c.speed_mps, ranges::SPEED_MPS, "m/s")?;
        }
        let mut route = Vec::with_capacity(self.route_m.len() + self.route_deg.len());
        for (i, &[x, y]) in self.route_m.iter().enumerate() {
            route.push(places.position(&format!("{field}.route_m[{i}]"), (Some(x), Some(y)), (None, None))?);
        }
        for (i, &[lat, lon]) in self.route_deg.iter().enumerate() {
            route.push(places.position(&format!("{field}.route_deg[{i}]"), (None, None), (Some(lat), Some(lon)))?);
        }
        if let Some(r) = &self.reaction {
            ranges::check(&format!("{field}.reaction.range_m"), r.range_m, (1.0, 1e6), "m")?;
            ranges::check(&format!("{field}.reaction.turn_deg"), r.turn_deg, (-180.0, 180.0), "degrees")?;
        }
        Ok(TargetBehaviour { changes: self.changes.to_vec(), route, reaction: self.reaction })
    }
}
