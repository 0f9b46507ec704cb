//! Positions and velocities as a scenario gives them: metres in the map's frame (`x_m`, `y_m`;
//! `vx_mps`, `vy_mps`), or latitude and longitude on the local plane at the map's datum
//! (`lat_deg`, `lon_deg`, [`crate::geodesy`]) and course and speed (`course_deg` clockwise from
//! north, `speed_mps`).

use nalgebra::Vector2;

use crate::geodesy::LocalFrame;
use crate::{Error, ranges};

/// Latitudes a datum may have, degrees (the east/north plane is undefined at the poles).
const DATUM_LAT_DEG: (f64, f64) = (-89.9, 89.9);

/// Where the scenario's latitudes and longitudes are projected: the map's datum, if it has one.
pub(super) struct Places {
    pub(super) frame: Option<LocalFrame>,
}

impl Places {
    /// From `map.datum_deg`, checked.
    pub(super) fn new(datum_deg: Option<[f64; 2]>) -> Result<Places, Error> {
        let frame = match datum_deg {
            None => None,
            Some([lat, lon]) => {
                ranges::check("map.datum_deg[0] (latitude)", lat, DATUM_LAT_DEG, "degrees")?;
                ranges::check("map.datum_deg[1] (longitude)", lon, (-180.0, 180.0), "degrees")?;
                Some(LocalFrame::new(lat, lon))
            }
        };
        Ok(Places { frame })
    }

    /// The position `field` gives: `x_m` and `y_m`, or `lat_deg` and `lon_deg` (with a datum).
    pub(super) fn position(
        &self,
        field: &str,
        (x, y): (Option<f64>, Option<f64>),
        (lat, lon): (Option<f64>, Option<f64>),
    ) -> Result<Vector2<f64>, Error> {
        let finite = |name: &str, v: f64| finite(field, name, v);
        match (x, y, lat, lon) {
            (Some(x), Some(y), None, None) => Ok(Vector2::new(finite("x_m", x)?, finite("y_m", y)?)),
            (None, None, Some(lat), Some(lon)) => {
                let lat = ranges::check(&format!("{field}.lat_deg"), lat, (-90.0, 90.0), "degrees")?;
                let lon = ranges::check(&format!("{field}.lon_deg"), lon, (-180.0, 180.0), "degrees")?;
                let frame = self.frame.as_ref().ok_or_else(|| {
                    Error::invalid(
                        format!("{field}.lat_deg"),
                        "a latitude and longitude need the map's datum: map.datum_deg = [latitude, longitude]",
                    )
                })?;
                Ok(frame.to_local(lat, lon))
            }
            (None, None, None, None) => {
                Err(Error::invalid(field, "missing its position: x_m and y_m, or lat_deg and lon_deg"))
            }
            _ => Err(Error::invalid(
                field,
                "give x_m and y_m, or lat_deg and lon_deg (both of one pair, not both pairs)",
            )),
        }
    }
}

/// The velocity `field` gives: `vx_mps` and `vy_mps` (east, north), or `speed_mps` and `course_deg`
/// (clockwise from north); at rest when it gives neither.
pub(super) fn velocity(
    field: &str,
    (vx, vy): (Option<f64>, Option<f64>),
    (speed, course): (Option<f64>, Option<f64>),
) -> Result<Vector2<f64>, Error> {
    let finite = |name: &str, v: f64| finite(field, name, v);
    match (vx, vy, speed, course) {
        (None, None, None, None) => Ok(Vector2::zeros()),
        (vx, vy, None, None) => {
            Ok(Vector2::new(finite("vx_mps", vx.unwrap_or(0.0))?, finite("vy_mps", vy.unwrap_or(0.0))?))
        }
        (None, None, Some(speed), Some(course)) => {
            let speed = ranges::check(&format!("{field}.speed_mps"), speed, ranges::SPEED_MPS, "m/s")?;
            let c = ranges::check(&format!("{field}.course_deg"), course, (-360.0, 360.0), "degrees")?.to_radians();
            Ok(Vector2::new(c.sin(), c.cos()) * speed)
        }
        _ => Err(Error::invalid(
            field,
            "give vx_mps and vy_mps, or speed_mps and course_deg (both of one pair, not both pairs)",
        )),
    }
}

/// `v` when finite, else an error naming `field.name`.
fn finite(field: &str, name: &str, v: f64) -> Result<f64, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(format!("{field}.{name}"), format!("must be finite, got {v}")))
    }
}
