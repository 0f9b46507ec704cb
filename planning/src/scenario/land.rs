//! The land of a scenario's map in metres: circles, rectangles, polygons with holes, and the
//! polygons of a GeoJSON coastline projected at the datum.

use std::path::Path;

use nalgebra::Vector2;

use super::spec::MapSpec;
use crate::geodesy::LocalFrame;
use crate::map::Shape;
use crate::{Error, ranges};

fn coordinate(field: &str, v: f64) -> Result<f64, Error> {
    ranges::check(field, v, ranges::COORDINATE_M, "m")
}

/// Every shape of land the map's table gives (`base`: where a GeoJSON file is looked up; `frame`:
/// the datum it is projected at), checked; errors name the shape.
pub(super) fn shapes(m: &MapSpec, base: &Path, frame: Option<&LocalFrame>) -> Result<Vec<Shape>, Error> {
    let mut shapes = Vec::new();
    circles_and_rectangles(m, &mut shapes)?;
    polygons(m, &mut shapes)?;
    if let Some(file) = &m.geojson {
        let frame = frame.ok_or_else(|| {
            Error::invalid(
                "map.geojson",
                "longitudes and latitudes need the map's datum: map.datum_deg = [latitude, longitude]",
            )
        })?;
        let path = base.join(file);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?;
        shapes.extend(crate::coastline::land_from_geojson(&text, frame)?);
    }
    Ok(shapes)
}

fn circles_and_rectangles(m: &MapSpec, shapes: &mut Vec<Shape>) -> Result<(), Error> {
    for (i, c) in m.circles.iter().enumerate() {
        let field = |n: &str| format!("map.circles[{i}].{n}");
        let r = ranges::check(&field("radius_m"), c.radius_m, (0.0, ranges::COORDINATE_M.1), "m")?;
        if r <= 0.0 {
            return Err(Error::invalid(field("radius_m"), format!("must be positive, got {r}")));
        }
        shapes.push(Shape::Circle {
            centre: Vector2::new(coordinate(&field("x_m"), c.x_m)?, coordinate(&field("y_m"), c.y_m)?),
            radius: r,
        });
    }
    for (i, r) in m.rectangles.iter().enumerate() {
        let field = |n: &str| format!("map.rectangles[{i}].{n}");
        let (x0, x1) = (coordinate(&field("x_min_m"), r.x_min_m)?, coordinate(&field("x_max_m"), r.x_max_m)?);
        let (y0, y1) = (coordinate(&field("y_min_m"), r.y_min_m)?, coordinate(&field("y_max_m"), r.y_max_m)?);
        if x1 < x0 || y1 < y0 {
            return Err(Error::invalid(format!("map.rectangles[{i}]"), "max must not be below min"));
        }
        shapes.push(Shape::Rectangle { min: Vector2::new(x0, y0), max: Vector2::new(x1, y1) });
    }
    Ok(())
}

/// The polygons, each with its holes (`holes_m`) as one even-odd shape.
fn polygons(m: &MapSpec, shapes: &mut Vec<Shape>) -> Result<(), Error> {
    for (i, p) in m.polygons.iter().enumerate() {
        let field = format!("map.polygons[{i}].points_m");
        if p.points_m.len() < 3 {
            return Err(Error::invalid(field, "a polygon needs at least 3 points"));
        }
        let ring = |field: &str, points: &[[f64; 2]]| -> Result<Vec<Vector2<f64>>, Error> {
            points.iter().map(|q| Ok(Vector2::new(coordinate(field, q[0])?, coordinate(field, q[1])?))).collect()
        };
        let outline = ring(&field, &p.points_m)?;
        if p.holes_m.is_empty() {
            shapes.push(Shape::Polygon { points: outline });
            continue;
        }
        let mut rings = vec![outline];
        for (k, h) in p.holes_m.iter().enumerate() {
            let field = format!("map.polygons[{i}].holes_m[{k}]");
            if h.len() < 3 {
                return Err(Error::invalid(field, "a hole needs at least 3 points"));
            }
            rings.push(ring(&field, h)?);
        }
        shapes.push(Shape::Rings { rings });
    }
    Ok(())
}
