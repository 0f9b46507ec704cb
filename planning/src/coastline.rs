//! Land from vector coastlines: GeoJSON (RFC 7946, WGS84 longitude and latitude in degrees) polygons
//! projected on the local plane of a datum ([`crate::geodesy`]), as [`Shape`]s for
//! [`OccupancyGrid::from_shapes`](crate::map::OccupancyGrid::from_shapes). Feature `geojson`.
//!
//! A file may be a `FeatureCollection`, a `Feature` or a bare geometry; `Polygon` and
//! `MultiPolygon` geometries (inside `GeometryCollection`s too) are land, each polygon's first ring
//! its outline and the others its holes (lakes), filled by the even-odd rule. Line strings and
//! points (an OpenStreetMap coastline way, a light) enclose no land and are refused by name: a
//! chart's land must come as polygons (`data/charts/make_coastline.py` cuts them out of
//! OpenStreetMap's land polygons for any place).
//!
//! ```
//! use planning::coastline::land_from_geojson;
//! use planning::geodesy::LocalFrame;
//! use planning::map::OccupancyGrid;
//! let text = r#"{"type": "Polygon", "coordinates": [[[10.0, 60.0], [10.002, 60.0], [10.002, 60.001], [10.0, 60.0]]]}"#;
//! let frame = LocalFrame::new(60.0, 10.0);
//! let land = land_from_geojson(text, &frame)?;
//! let grid = OccupancyGrid::from_shapes([-50.0, -50.0].into(), 5.0, 40, 40, &land)?;
//! assert!(grid.is_occupied(14, 30) && !grid.is_occupied(14, 12)); // east of the diagonal is land
//! # Ok::<(), planning::Error>(())
//! ```

use geojson::{GeoJson, Geometry, GeometryValue, PolygonType};
use nalgebra::Vector2;

use crate::Error;
use crate::geodesy::LocalFrame;
use crate::map::Shape;

/// The land polygons of a GeoJSON text on the plane of `frame`.
///
/// Errors name the feature (`features[k]`), the ring and the vertex that is wrong: text that is not
/// GeoJSON, a geometry other than a polygon, a ring of fewer than three distinct vertices, a
/// longitude outside [-180, 180] or a latitude outside [-90, 90], a point more than 1000 km from the
/// datum (the planner's plane is flat: a chart is local).
pub fn land_from_geojson(text: &str, frame: &LocalFrame) -> Result<Vec<Shape>, Error> {
    let doc: GeoJson =
        text.parse().map_err(|e: geojson::Error| Error::invalid("map.geojson", format!("not GeoJSON: {e}")))?;
    let mut shapes = Vec::new();
    match doc {
        GeoJson::Geometry(g) => add_geometry(&g, "geometry", frame, &mut shapes)?,
        GeoJson::Feature(f) => add_feature(f.geometry.as_ref(), "feature", frame, &mut shapes)?,
        GeoJson::FeatureCollection(fc) => {
            for (k, f) in fc.features.iter().enumerate() {
                add_feature(f.geometry.as_ref(), &format!("features[{k}]"), frame, &mut shapes)?;
            }
        }
    }
    Ok(shapes)
}

/// A feature's geometry (a feature without one has no land).
fn add_feature(g: Option<&Geometry>, at: &str, frame: &LocalFrame, out: &mut Vec<Shape>) -> Result<(), Error> {
    g.map_or(Ok(()), |g| add_geometry(g, at, frame, out))
}

fn add_geometry(g: &Geometry, at: &str, frame: &LocalFrame, out: &mut Vec<Shape>) -> Result<(), Error> {
    match &g.value {
        GeometryValue::Polygon { coordinates } => out.push(polygon(coordinates, at, frame)?),
        GeometryValue::MultiPolygon { coordinates } => {
            for (k, p) in coordinates.iter().enumerate() {
                out.push(polygon(p, &format!("{at}.polygons[{k}]"), frame)?);
            }
        }
        GeometryValue::GeometryCollection { geometries } => {
            for (k, g) in geometries.iter().enumerate() {
                add_geometry(g, &format!("{at}.geometries[{k}]"), frame, out)?;
            }
        }
        other => {
            return Err(Error::invalid(
                format!("map.geojson: {at}"),
                format!("a {} encloses no land: give land as Polygon or MultiPolygon", other.type_name()),
            ));
        }
    }
    Ok(())
}

/// Most distance of a chart's point from its datum, metres.
const MAX_RANGE_M: f64 = 1.0e6;

/// One polygon: its outline and holes, projected; the closing vertex (equal to the first) dropped.
fn polygon(rings: &PolygonType, at: &str, frame: &LocalFrame) -> Result<Shape, Error> {
    let mut out = Vec::with_capacity(rings.len());
    for (r, ring) in rings.iter().enumerate() {
        let field = format!("map.geojson: {at}.rings[{r}]");
        let mut pts = Vec::with_capacity(ring.len());
        for (v, pos) in ring.iter().enumerate() {
            let c = pos.as_slice();
            let (lon, lat) = (c.first().copied().unwrap_or(f64::NAN), c.get(1).copied().unwrap_or(f64::NAN));
            if !(-180.0..=180.0).contains(&lon) || !(-90.0..=90.0).contains(&lat) {
                return Err(Error::invalid(
                    format!("{field}[{v}]"),
                    format!("[{lon}, {lat}] is not a longitude in [-180, 180] and a latitude in [-90, 90] (degrees)"),
                ));
            }
            let p = frame.to_local(lat, lon);
            if p.norm() > MAX_RANGE_M {
                return Err(Error::invalid(
                    format!("{field}[{v}]"),
                    format!(
                        "[{lon}, {lat}] is {:.0} km from the datum: at most {} km",
                        p.norm() / 1e3,
                        MAX_RANGE_M / 1e3
                    ),
                ));
            }
            pts.push(p);
        }
        if pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        let mut distinct: Vec<Vector2<f64>> = pts.clone();
        distinct.dedup();
        if distinct.len() < 3 {
            return Err(Error::invalid(
                field,
                format!("a ring needs at least 3 distinct vertices, got {}", distinct.len()),
            ));
        }
        out.push(pts);
    }
    if out.is_empty() {
        return Err(Error::invalid(format!("map.geojson: {at}"), "a polygon needs an outline ring"));
    }
    Ok(if out.len() == 1 {
        Shape::Polygon { points: out.pop().unwrap_or_default() }
    } else {
        Shape::Rings { rings: out }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::OccupancyGrid;

    const FRAME: (f64, f64) = (59.665, 10.62);

    fn land(text: &str) -> Result<Vec<Shape>, Error> {
        land_from_geojson(text, &LocalFrame::new(FRAME.0, FRAME.1))
    }

    /// An island of 0.01° with a lake of 0.004° in it, as a Feature of a FeatureCollection.
    const ISLAND_WITH_LAKE: &str = r#"{"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "island"}, "geometry": {"type": "Polygon", "coordinates": [
            [[10.615, 59.66], [10.625, 59.66], [10.625, 59.67], [10.615, 59.67], [10.615, 59.66]],
            [[10.618, 59.663], [10.622, 59.663], [10.622, 59.667], [10.618, 59.667], [10.618, 59.663]]]}},
        {"type": "Feature", "properties": {}, "geometry": null}]}"#;

    #[test]
    fn an_island_with_a_lake_is_land_round_water() {
        let shapes = land(ISLAND_WITH_LAKE).unwrap();
        assert_eq!(shapes.len(), 1);
        let grid = OccupancyGrid::from_shapes(Vector2::new(-1000.0, -1000.0), 10.0, 200, 200, &shapes).unwrap();
        let at = |x: f64, y: f64| grid.is_occupied(((y + 1000.0) / 10.0) as usize, ((x + 1000.0) / 10.0) as usize);
        // the datum is in the lake; 0.004° of latitude north of it is the island's shore (445 m), and
        // 0.0035° of longitude east (197 m) is land between the lake and the sea
        assert!(!at(0.0, 0.0), "the lake is water");
        assert!(at(0.0, 400.0) && at(200.0, 0.0), "the island is land");
        assert!(!at(0.0, 700.0) && !at(400.0, 0.0), "the sea is water");
    }

    #[test]
    fn multipolygons_and_collections_add_each_polygon() {
        let sq = |x: f64| format!("[[[{x}, 59.66], [{}, 59.66], [{}, 59.661], [{x}, 59.66]]]", x + 0.001, x + 0.001);
        let text = format!(
            r#"{{"type": "GeometryCollection", "geometries": [{{"type": "MultiPolygon", "coordinates": [{}, {}]}}, {{"type": "Polygon", "coordinates": {}}}]}}"#,
            sq(10.6),
            sq(10.61),
            sq(10.62)
        );
        assert_eq!(land(&text).unwrap().len(), 3);
    }

    #[test]
    fn what_is_not_land_is_refused_by_name() {
        let line = r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry":
            {"type": "LineString", "coordinates": [[10.6, 59.6], [10.7, 59.7]]}}]}"#;
        let e = land(line).unwrap_err().to_string();
        assert!(e.contains("features[0]") && e.contains("LineString") && e.contains("Polygon"), "{e}");
        let e = land(r#"{"type": "Polygon", "coordinates": [[[10.6, 59.6], [190.0, 59.6], [10.6, 59.7]]]}"#);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("rings[0][1]") && e.contains("[-180, 180]"), "{e}");
        let e = land(r#"{"type": "Polygon", "coordinates": [[[10.6, 59.6], [10.7, 59.6], [10.6, 59.6]]]}"#);
        assert!(e.unwrap_err().to_string().contains("3 distinct"));
        let e = land(r#"{"type": "Polygon", "coordinates": [[[-70.0, 40.0], [-70.1, 40.0], [-70.0, 40.1]]]}"#);
        assert!(e.unwrap_err().to_string().contains("from the datum"));
        let e = land("{\"type\": \"Polygon\", \"coordinates\": [[[1, 2], [3").unwrap_err().to_string();
        assert!(e.starts_with("map.geojson: not GeoJSON"), "{e}");
        let e = land(r#"{"type": "Polygon", "coordinates": []}"#).unwrap_err().to_string();
        assert!(e.contains("outline"), "{e}");
    }
}
