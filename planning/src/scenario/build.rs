//! The parts of a scenario built from its file, each checked with an error that names the field:
//! the hull's circles, positions in the water, the route's waypoints, the targets and the mission
//! table.

use nalgebra::{Vector2, Vector4};

use super::behaviour::BehaviourSpec;
use super::place::{Places, velocity};
use super::spec::{MissionSpec, ScenarioFile, StateSpec};
use crate::behaviour::TargetBehaviour;
use crate::dynamic::{Target, TargetSize};
use crate::fairway::{Fairway, FairwayKind};
use crate::obstacle::{BodyCircle, ShipBody};
use crate::sdf::SignedDistanceField;
use crate::{Error, ranges};

/// The own hull's circles from `[[body]]` (the default hull without any).
pub(super) fn ship_body(f: &ScenarioFile) -> Result<ShipBody, Error> {
    let mut body = ShipBody { circles: Vec::new() };
    for (i, c) in f.body.iter().enumerate() {
        let field = |n: &str| format!("body[{i}].{n}");
        let (lo, hi) = ranges::HULL_M;
        body.circles.push(BodyCircle {
            forward_m: ranges::check(&field("forward_m"), c.forward_m, (lo - hi, hi), "m")?,
            left_m: ranges::check(&field("left_m"), c.left_m, (lo - hi, hi), "m")?,
            radius_m: ranges::check(&field("radius_m"), c.radius_m, ranges::HULL_M, "m")?,
        });
    }
    Ok(if body.circles.is_empty() { ShipBody::default() } else { body })
}

/// `p`, if it is in the map and in the water.
pub(super) fn in_water(sdf: &SignedDistanceField, name: &str, p: Vector2<f64>) -> Result<Vector2<f64>, Error> {
    let (lo, hi) = (sdf.origin(), sdf.extent());
    if p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y {
        return Err(Error::invalid(
            name,
            format!("({:.1}, {:.1}) is outside the map [{}, {}] × [{}, {}] m", p.x, p.y, lo.x, hi.x, lo.y, hi.y),
        ));
    }
    let d = sdf.value(&p);
    if d <= 0.0 {
        return Err(Error::invalid(name, format!("({:.1}, {:.1}) is on land (signed distance {d:.2} m)", p.x, p.y)));
    }
    Ok(p)
}

/// The start's or the goal's state: its position (in the water) and velocity.
pub(super) fn state(
    sdf: &SignedDistanceField,
    name: &str,
    p: Vector2<f64>,
    s: &StateSpec,
) -> Result<Vector4<f64>, Error> {
    let p = in_water(sdf, name, p)?;
    let v = velocity(name, (s.vx_mps, s.vy_mps), (s.speed_mps, s.course_deg))?;
    Ok(Vector4::new(p.x, p.y, v.x, v.y))
}

/// The route's waypoints, in metres or in latitude and longitude (not both), each in the water.
pub(super) fn waypoints(
    f: &ScenarioFile,
    places: &Places,
    sdf: &SignedDistanceField,
) -> Result<Vec<Vector2<f64>>, Error> {
    if !f.waypoints.is_empty() && !f.waypoints_deg.is_empty() {
        return Err(Error::invalid("waypoints_deg", "give waypoints (metres) or waypoints_deg, not both"));
    }
    let mut waypoints = Vec::with_capacity(f.waypoints.len() + f.waypoints_deg.len());
    for (k, &[x, y]) in f.waypoints.iter().enumerate() {
        let field = format!("waypoints[{k}]");
        waypoints.push(in_water(sdf, &field, places.position(&field, (Some(x), Some(y)), (None, None))?)?);
    }
    for (k, &[lat, lon]) in f.waypoints_deg.iter().enumerate() {
        let field = format!("waypoints_deg[{k}]");
        waypoints.push(in_water(sdf, &field, places.position(&field, (None, None), (Some(lat), Some(lon)))?)?);
    }
    Ok(waypoints)
}

/// The fairways (`[[fairways]]`), each checked; errors name `fairways[k]`.
pub(super) fn fairways(f: &ScenarioFile, places: &Places) -> Result<Vec<Fairway>, Error> {
    let mut out = Vec::with_capacity(f.fairways.len());
    for (k, w) in f.fairways.iter().enumerate() {
        let field = format!("fairways[{k}]");
        let kind = FairwayKind::from_name(&w.kind).ok_or_else(|| {
            Error::invalid(
                format!("{field}.kind"),
                format!("{:?} is not one of narrow_channel, traffic_lane, separation_zone", w.kind),
            )
        })?;
        if !w.centreline_m.is_empty() && !w.centreline_deg.is_empty() {
            return Err(Error::invalid(
                format!("{field}.centreline_deg"),
                "give centreline_m or centreline_deg, not both",
            ));
        }
        let mut line = Vec::with_capacity(w.centreline_m.len() + w.centreline_deg.len());
        for (i, &[x, y]) in w.centreline_m.iter().enumerate() {
            line.push(places.position(&format!("{field}.centreline_m[{i}]"), (Some(x), Some(y)), (None, None))?);
        }
        for (i, &[lat, lon]) in w.centreline_deg.iter().enumerate() {
            line.push(places.position(
                &format!("{field}.centreline_deg[{i}]"),
                (None, None),
                (Some(lat), Some(lon)),
            )?);
        }
        let fairway = Fairway::new(kind, line, w.width_m).map_err(|e| match e {
            Error::Invalid { field: f, message } => Error::invalid(f.replacen("fairway", &field, 1), message),
            other => other,
        })?;
        out.push(match &w.name {
            Some(n) => fairway.named(n.clone()),
            None => fairway,
        });
    }
    Ok(out)
}

/// The targets, each with its size (length and width, or the four AIS distances) and checked, and
/// how each moves in a simulation.
pub(super) fn targets(f: &ScenarioFile, places: &Places) -> Result<(Vec<Target>, Vec<TargetBehaviour>), Error> {
    let mut targets = Vec::new();
    let mut behaviours = Vec::new();
    for (i, s) in f.targets.iter().enumerate() {
        let field = format!("targets[{i}]");
        let size = match (s.length_m, s.width_m, s.ais_a_m, s.ais_b_m, s.ais_c_m, s.ais_d_m) {
            (Some(length), Some(width), None, None, None, None) => TargetSize::LengthWidth { length, width },
            (None, None, Some(a), Some(b), Some(c), Some(d)) => TargetSize::Ais { a, b, c, d },
            _ => {
                return Err(Error::invalid(
                    format!("{field}.size"),
                    "give either length_m and width_m, or all of ais_a_m, ais_b_m, ais_c_m, ais_d_m",
                ));
            }
        };
        let position = places.position(&field, (s.x_m, s.y_m), (s.lat_deg, s.lon_deg))?;
        let t = Target { position, speed_mps: s.speed_mps, course_deg: s.course_deg, size };
        t.validate(&field)?;
        targets.push(t);
        let spec =
            BehaviourSpec { changes: &s.changes, route_m: &s.route_m, route_deg: &s.route_deg, reaction: s.reaction };
        behaviours.push(spec.build(&field, places)?);
    }
    Ok((targets, behaviours))
}

/// The `[mission]` table's numbers within their ranges, the hull's length and width together.
pub(super) fn check_mission(ms: &MissionSpec) -> Result<(), Error> {
    for (field, v, range) in [
        ("mission.horizon_s", ms.horizon_s, ranges::TOTAL_TIME_S),
        ("mission.interval_s", ms.interval_s, (0.01, 1e4)),
        ("mission.goal_tolerance_m", ms.goal_tolerance_m, (1e-3, 1e4)),
        ("mission.tracking_margin_m", ms.tracking_margin_m, (0.0, 1e3)),
        ("mission.length_m", ms.length_m, (0.1, 1e3)),
        ("mission.width_m", ms.width_m, (0.1, 1e3)),
    ] {
        if let Some(v) = v {
            ranges::check(field, v, range, if field.ends_with("_s") { "s" } else { "m" })?;
        }
    }
    if ms.length_m.is_some() != ms.width_m.is_some() {
        return Err(Error::invalid("mission.length_m", "give the own hull's length_m and width_m together"));
    }
    Ok(())
}
