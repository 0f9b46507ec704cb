//! Occupancy grids, from shapes in metres or from an image (dark = land).
//!
//! Cell `(r, c)` has its centre at `origin + (c, r) · cell` (rows go north with y, columns east
//! with x); a cell is occupied when its centre is inside a shape, or when its pixel is dark.

#[cfg(feature = "image")]
use std::path::Path;

use nalgebra::Vector2;

use crate::{Error, ranges};

/// A shape of land, in metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle {
        /// Centre, world frame (metres).
        centre: Vector2<f64>,
        /// Radius, metres.
        radius: f64,
    },
    /// An axis-aligned rectangle `[min.x, max.x] × [min.y, max.y]`.
    Rectangle {
        /// The corner with the smallest coordinates (metres).
        min: Vector2<f64>,
        /// The corner with the largest coordinates (metres).
        max: Vector2<f64>,
    },
    /// A simple polygon (even-odd rule), vertices in order.
    Polygon {
        /// The vertices in order (metres); the last joins the first.
        points: Vec<Vector2<f64>>,
    },
    /// Closed rings filled together by the even-odd rule: a polygon with holes (its outline, then
    /// each hole), as a chart's land polygons come (`planning::coastline`).
    Rings {
        /// Each ring's vertices in order (metres); each ring's last vertex joins its first.
        rings: Vec<Vec<Vector2<f64>>>,
    },
}

/// The x at which each edge of `ring` crosses the horizontal line at `y` (an edge crosses when its
/// ends lie on either side, the lower end counted as above: the even-odd rule's half-open test).
fn ring_crossings(ring: &[Vector2<f64>], y: f64, out: &mut Vec<f64>) {
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + n - 1) % n]);
        if (a.y > y) != (b.y > y) {
            out.push((b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x);
        }
    }
}

impl Shape {
    /// Whether `p` is inside (boundary included).
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        match self {
            Shape::Circle { centre, radius } => (p - centre).norm_squared() <= radius * radius,
            Shape::Rectangle { min, max } => p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y,
            Shape::Polygon { .. } | Shape::Rings { .. } => {
                let mut crossings = Vec::new();
                for ring in self.rings() {
                    ring_crossings(ring, p.y, &mut crossings);
                }
                crossings.iter().filter(|&&x| p.x < x).count() % 2 == 1
            }
        }
    }

    /// The rings of a polygon (one) or of `Rings`; none for a circle or a rectangle.
    fn rings(&self) -> &[Vec<Vector2<f64>>] {
        match self {
            Shape::Polygon { points } => std::slice::from_ref(points),
            Shape::Rings { rings } => rings,
            _ => &[],
        }
    }
}

/// A grid of occupied (land) and free (water) cells.
///
/// ```
/// use planning::map::{OccupancyGrid, Shape};
/// use nalgebra::Vector2;
/// let island = Shape::Circle { centre: Vector2::new(50.0, 50.0), radius: 10.0 };
/// let grid = OccupancyGrid::from_shapes(Vector2::new(0.0, 0.0), 1.0, 100, 100, &[island])?;
/// assert!(grid.is_occupied(50, 50) && !grid.is_occupied(10, 10));
/// # Ok::<(), planning::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    origin: Vector2<f64>,
    cell: f64,
    rows: usize,
    cols: usize,
    occupied: Vec<bool>,
}

fn check_geometry(origin: &Vector2<f64>, cell: f64, rows: usize, cols: usize) -> Result<(), Error> {
    ranges::check("map.cell_m", cell, ranges::CELL_M, "m")?;
    ranges::check("map.origin_x_m", origin.x, ranges::COORDINATE_M, "m")?;
    ranges::check("map.origin_y_m", origin.y, ranges::COORDINATE_M, "m")?;
    if rows < 2 || cols < 2 {
        return Err(Error::invalid(
            "map",
            format!("a map needs at least 2 × 2 cells, got {rows} rows × {cols} columns"),
        ));
    }
    ranges::check_product("map (rows × columns)", rows, cols, ranges::MAX_MAP_CELLS)?;
    for (field, o, n) in [("map.width_m", origin.x, cols), ("map.height_m", origin.y, rows)] {
        ranges::check(field, o + (n - 1) as f64 * cell, ranges::COORDINATE_M, "m (the far edge)")?;
    }
    Ok(())
}

/// The cells `lo..=hi` (clamped to `0..n`) whose centres `origin + k · cell` lie in `[a, b]`.
fn cell_span(a: f64, b: f64, origin: f64, cell: f64, n: usize) -> std::ops::Range<usize> {
    let lo = ((a - origin) / cell).ceil().max(0.0);
    let hi = ((b - origin) / cell).floor().min(n as f64 - 1.0);
    if hi < lo { 0..0 } else { lo as usize..hi as usize + 1 }
}

impl OccupancyGrid {
    /// `rows × cols` cells (rows along y north, columns along x east, the order of
    /// [`SignedDistanceField::from_data`](crate::sdf::SignedDistanceField::from_data) and of every grid
    /// in this crate) of size `cell` with their first centre at `origin`, occupied inside `shapes`.
    ///
    /// Each circle and rectangle marks only the cells of its bounding box, and each polygon is
    /// filled row by row from its edge crossings (the even-odd rule of [`Shape::contains`], exactly),
    /// so the time is about cells + rows × polygon edges, whatever the shapes.
    pub fn from_shapes(
        origin: Vector2<f64>,
        cell: f64,
        rows: usize,
        cols: usize,
        shapes: &[Shape],
    ) -> Result<Self, Error> {
        check_geometry(&origin, cell, rows, cols)?;
        let vertices: usize = shapes.iter().map(|s| s.rings().iter().map(Vec::len).sum::<usize>().max(1)).sum();
        if vertices > ranges::MAX_SHAPE_VERTICES {
            return Err(Error::invalid(
                "map",
                format!("{vertices} shapes and polygon vertices: the limit is {}", ranges::MAX_SHAPE_VERTICES),
            ));
        }
        let mut occupied = vec![false; rows * cols];
        let x_at = |c: usize| origin.x + c as f64 * cell;
        let y_at = |r: usize| origin.y + r as f64 * cell;
        let mut crossings = Vec::new();
        for shape in shapes {
            let (min, max) = match shape {
                Shape::Circle { centre, radius } => (centre.add_scalar(-radius), centre.add_scalar(*radius)),
                Shape::Rectangle { min, max } => (*min, *max),
                Shape::Polygon { .. } | Shape::Rings { .. } => shape
                    .rings()
                    .iter()
                    .flatten()
                    .fold((Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
                        (lo.inf(p), hi.sup(p))
                    }),
            };
            // one cell wider on each side than the box: a centre on its edge stays in despite rounding
            let col_span = cell_span(min.x - cell, max.x + cell, origin.x, cell, cols);
            for r in cell_span(min.y - cell, max.y + cell, origin.y, cell, rows) {
                let row = &mut occupied[r * cols..(r + 1) * cols];
                let y = y_at(r);
                match shape {
                    Shape::Polygon { .. } | Shape::Rings { .. } => {
                        // a cell centre is inside when an odd number of crossings lie at or left of it
                        crossings.clear();
                        for ring in shape.rings() {
                            ring_crossings(ring, y, &mut crossings);
                        }
                        crossings.sort_by(f64::total_cmp);
                        for pair in crossings.chunks_exact(2) {
                            for c in cell_span(pair[0] - cell, pair[1] + cell, origin.x, cell, cols) {
                                let x = x_at(c);
                                if x >= pair[0] && x < pair[1] {
                                    row[c] = true;
                                }
                            }
                        }
                    }
                    _ => {
                        for c in col_span.clone() {
                            if !row[c] {
                                row[c] = shape.contains(&Vector2::new(x_at(c), y));
                            }
                        }
                    }
                }
            }
        }
        Ok(OccupancyGrid { origin, cell, rows, cols, occupied })
    }

    /// From an image file (PNG or PGM): a pixel darker than `dark_below` (0–255 grey) is land. The
    /// image's top row is the north edge of the map. An image of more than
    /// [`ranges::MAX_MAP_CELLS`] pixels is refused before it is decoded. Feature `image`.
    #[cfg(feature = "image")]
    pub fn from_image(path: &Path, origin: Vector2<f64>, cell: f64, dark_below: u8) -> Result<Self, Error> {
        let io = |e: &dyn std::fmt::Display| Error::Io { path: path.display().to_string(), message: e.to_string() };
        let (w, h) = image::image_dimensions(path).map_err(|e| io(&e))?;
        check_geometry(&origin, cell, h as usize, w as usize)?;
        let img = image::open(path).map_err(|e| io(&e))?.to_luma8();
        let (cols, rows) = (img.width() as usize, img.height() as usize);
        check_geometry(&origin, cell, rows, cols)?;
        let mut occupied = vec![false; rows * cols];
        for (x, y, px) in img.enumerate_pixels() {
            let r = rows - 1 - y as usize;
            occupied[r * cols + x as usize] = px.0[0] < dark_below;
        }
        Ok(OccupancyGrid { origin, cell, rows, cols, occupied })
    }

    /// Number of rows (along y).
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Number of columns (along x).
    pub fn cols(&self) -> usize {
        self.cols
    }
    /// Cell size in metres.
    pub fn cell(&self) -> f64 {
        self.cell
    }
    /// Centre of cell (0, 0).
    pub fn origin(&self) -> Vector2<f64> {
        self.origin
    }
    /// Whether cell `(row, col)` is land.
    pub fn is_occupied(&self, row: usize, col: usize) -> bool {
        self.occupied[row * self.cols + col]
    }
    /// Row-major occupancy.
    pub fn cells(&self) -> &[bool] {
        &self.occupied
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = Vector2<f64>> {
        (-5.0f64..45.0, -5.0f64..35.0).prop_map(|(x, y)| Vector2::new(x, y))
    }

    fn shape() -> impl Strategy<Value = Shape> {
        prop_oneof![
            (point(), 0.0f64..15.0).prop_map(|(centre, radius)| Shape::Circle { centre, radius }),
            (point(), point()).prop_map(|(a, b)| Shape::Rectangle { min: a.inf(&b), max: a.sup(&b) }),
            // whole-cell coordinates too, so that edges and vertices fall on cell centres
            proptest::collection::vec(prop_oneof![point(), point().prop_map(|p| p.map(f64::round))], 3..9)
                .prop_map(|points| Shape::Polygon { points }),
            // an outline with holes (which may stick out of it or overlap one another)
            proptest::collection::vec(proptest::collection::vec(point(), 3..7), 1..4)
                .prop_map(|rings| Shape::Rings { rings }),
        ]
    }

    proptest! {
        /// The bounding-box and scan-line fill marks exactly the cells whose centre a shape contains.
        #[test]
        fn from_shapes_equals_the_containment_test(shapes in proptest::collection::vec(shape(), 1..5), cell in prop_oneof![Just(1.0), 0.3f64..2.0]) {
            let origin = Vector2::new(-2.0, -1.0);
            let (cols, rows) = ((44.0 / cell) as usize, (37.0 / cell) as usize);
            let grid = OccupancyGrid::from_shapes(origin, cell, rows, cols, &shapes).unwrap();
            for r in 0..rows {
                for c in 0..cols {
                    let p = origin + Vector2::new(c as f64, r as f64) * cell;
                    let expected = shapes.iter().any(|s| s.contains(&p));
                    prop_assert_eq!(grid.is_occupied(r, c), expected, "cell ({}, {}) at {:?}", r, c, p);
                }
            }
        }
    }

    #[test]
    fn sizes_beyond_the_budget_are_refused_before_allocating() {
        let e = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 1_000_000, 1_000_000, &[]).unwrap_err();
        assert!(e.to_string().contains("more than the limit"), "{e}");
        let e = OccupancyGrid::from_shapes(Vector2::zeros(), 1e-300, 10, 10, &[]).unwrap_err();
        assert!(e.to_string().contains("map.cell_m"), "{e}");
        let e = OccupancyGrid::from_shapes(Vector2::zeros(), 1e3, 100_000, 2, &[]).unwrap_err();
        assert!(e.to_string().contains("far edge"), "{e}");
    }
}
