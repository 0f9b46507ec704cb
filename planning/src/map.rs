//! Occupancy grids, from shapes in metres or from an image (dark = land).
//!
//! Cell `(r, c)` has its centre at `origin + (c, r) · cell` (rows go north with y, columns east
//! with x); a cell is occupied when its centre is inside a shape, or when its pixel is dark.

use std::path::Path;

use nalgebra::Vector2;

use crate::Error;

/// A shape of land, in metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle { centre: Vector2<f64>, radius: f64 },
    /// An axis-aligned rectangle `[min.x, max.x] × [min.y, max.y]`.
    Rectangle { min: Vector2<f64>, max: Vector2<f64> },
    /// A simple polygon (even-odd rule), vertices in order.
    Polygon { points: Vec<Vector2<f64>> },
}

impl Shape {
    /// Whether `p` is inside (boundary included).
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        match self {
            Shape::Circle { centre, radius } => (p - centre).norm_squared() <= radius * radius,
            Shape::Rectangle { min, max } => p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y,
            Shape::Polygon { points } => {
                let mut inside = false;
                let n = points.len();
                for i in 0..n {
                    let (a, b) = (points[i], points[(i + n - 1) % n]);
                    if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
                        inside = !inside;
                    }
                }
                inside
            }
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
    if !(cell.is_finite() && cell > 0.0) {
        return Err(Error::invalid("map.cell_m", format!("the cell size must be positive and finite, got {cell}")));
    }
    if !origin.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("map.origin", "the origin must be finite"));
    }
    if rows < 2 || cols < 2 {
        return Err(Error::invalid("map", format!("a map needs at least 2 × 2 cells, got {cols} × {rows}")));
    }
    Ok(())
}

impl OccupancyGrid {
    /// `cols × rows` cells of size `cell` with their first centre at `origin`, occupied inside `shapes`.
    pub fn from_shapes(
        origin: Vector2<f64>,
        cell: f64,
        cols: usize,
        rows: usize,
        shapes: &[Shape],
    ) -> Result<Self, Error> {
        check_geometry(&origin, cell, rows, cols)?;
        let mut occupied = vec![false; rows * cols];
        for r in 0..rows {
            for c in 0..cols {
                let p = origin + Vector2::new(c as f64, r as f64) * cell;
                occupied[r * cols + c] = shapes.iter().any(|s| s.contains(&p));
            }
        }
        Ok(OccupancyGrid { origin, cell, rows, cols, occupied })
    }

    /// From an image file (PNG or PGM): a pixel darker than `dark_below` (0–255 grey) is land. The
    /// image's top row is the north edge of the map.
    pub fn from_image(path: &Path, origin: Vector2<f64>, cell: f64, dark_below: u8) -> Result<Self, Error> {
        let img = image::open(path)
            .map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?
            .to_luma8();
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
