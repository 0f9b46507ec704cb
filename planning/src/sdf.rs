//! Signed distance fields: an exact Euclidean distance transform (Felzenszwalb and Huttenlocher,
//! linear time) of the land and of the water, `d = D − D̄` in metres (paper eq. 11), with bilinear
//! value and gradient.
//!
//! `D` is the distance from a cell centre to the nearest land cell centre (zero on land), `D̄` the
//! distance to the nearest water cell centre (zero on water), as gpmp2's `signedDistanceField2D`
//! computes them: water next to land is one cell from it, land next to water minus one cell.
//!
//! Queries are defined everywhere. Inside the grid (`origin` to `origin + (n − 1) · cell`, edges
//! included) the field is bilinear in the cell containing the point (the top and right edges use the
//! last cell, not one past it). Outside, the point is clamped to the grid and the distance it lies
//! beyond is subtracted, `d(p) = d(clamp(p)) − ‖p − clamp(p)‖`, so leaving the map costs like
//! approaching land and the planner is pushed back; the field stays continuous and finite.

use nalgebra::Vector2;

use crate::Error;
use crate::map::OccupancyGrid;

/// Distance used for `D` when a map has no land at all (gpmp2's examples use the same 1000 m).
pub const NO_LAND_DISTANCE_M: f64 = 1000.0;

/// Grids of at least this many cells compute their two transforms on two threads.
const PARALLEL_CELLS: usize = 200 * 200;

/// A signed distance field on a grid: positive over water, negative over land, in metres.
///
/// ```
/// use planning::map::{OccupancyGrid, Shape};
/// use planning::sdf::SignedDistanceField;
/// use nalgebra::Vector2;
/// let island = Shape::Circle { centre: Vector2::new(20.0, 20.0), radius: 5.0 };
/// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 40, 40, &[island])?;
/// let sdf = SignedDistanceField::from_grid(&grid);
/// let (d, g) = sdf.value_and_gradient(&Vector2::new(30.0, 20.0));
/// assert!((d - 5.0).abs() < 0.1 && g.x > 0.9); // 5 m off the shore, distance grows eastwards
/// assert!(sdf.value(&Vector2::new(20.0, 20.0)) < -4.0); // inside the island
/// # Ok::<(), planning::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SignedDistanceField {
    origin: Vector2<f64>,
    cell: f64,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

/// One-dimensional squared distance transform of `f` into `d` (Felzenszwalb & Huttenlocher 2012):
/// `d[q] = min_p (q − p)² + f[p]` over the finite `f[p]`, as the lower envelope of parabolas. The
/// scratch holds, per envelope parabola, its position `v`, its `f[p] + p²` in `h`, and where it starts
/// to be lowest in `z` (`n + 1` entries); `half_inv[k] = 1/(2k)` replaces the division.
fn edt_1d(f: &[f64], d: &mut [f64], scratch: &mut Envelope, half_inv: &[f64]) {
    let Envelope { v, h, z } = scratch;
    let mut k: usize = 0; // parabolas in the envelope
    let n = f.len();
    for (q, &fq) in f.iter().enumerate() {
        // a site inside a run of sites (f = 0 on both sides) is nearer than the run's ends only
        // to itself: leave it out of the envelope and give it 0 below (on a binary map most cells
        // are such: water in the distance-to-water transform, inland cells in the other)
        if fq == f64::INFINITY || (fq == 0.0 && q > 0 && q + 1 < n && f[q - 1] == 0.0 && f[q + 1] == 0.0) {
            continue;
        }
        let hq = fq + (q * q) as f64;
        // the intersection with the last parabola; drop parabolas the new one hides
        let mut s = f64::NEG_INFINITY;
        while k > 0 {
            s = (hq - h[k - 1]) * half_inv[q - v[k - 1]];
            if s > z[k - 1] {
                break;
            }
            k -= 1;
            s = f64::NEG_INFINITY;
        }
        v[k] = q;
        h[k] = hq;
        z[k] = s;
        k += 1;
    }
    if k == 0 {
        d.fill(f64::INFINITY);
        return;
    }
    z[k] = f64::INFINITY;
    let mut j = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while z[j + 1] <= qf {
            j += 1;
        }
        let dp = qf - v[j] as f64;
        *dq = if f[q] == 0.0 { 0.0 } else { dp * dp + (h[j] - (v[j] * v[j]) as f64) };
    }
}

/// Scratch for [`edt_1d`] on lines of up to `n` cells.
struct Envelope {
    v: Vec<usize>,
    h: Vec<f64>,
    z: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Envelope {
        Envelope { v: vec![0; n], h: vec![0.0; n], z: vec![0.0; n + 1] }
    }
}

/// Squared Euclidean distance (in cells) from every cell to the nearest cell where `site` is true,
/// returned column-major (`[c * rows + r]`). First pass: the exact 1-D distance along each row by a
/// forward and a backward sweep (a binary image needs no parabolas there); second pass: the lower
/// envelope of parabolas along each column, on contiguous column copies.
fn squared_edt(rows: usize, cols: usize, site: impl Fn(usize) -> bool) -> Vec<f64> {
    const INF: f64 = f64::INFINITY;
    // row pass, written transposed (column-major) so the column pass reads contiguous memory
    let mut g = vec![INF; rows * cols];
    let mut line = vec![INF; cols];
    for r in 0..rows {
        let mut d = INF;
        for (c, l) in line.iter_mut().enumerate() {
            d = if site(r * cols + c) { 0.0 } else { d + 1.0 };
            *l = d;
        }
        let mut d = INF;
        for c in (0..cols).rev() {
            d = if line[c] == 0.0 { 0.0 } else { d + 1.0 };
            let v = line[c].min(d);
            g[c * rows + r] = v * v;
        }
    }
    let (mut d, mut env) = (vec![0.0; rows], Envelope::new(rows));
    let half_inv: Vec<f64> = (0..rows).map(|k| if k == 0 { 0.0 } else { 0.5 / k as f64 }).collect();
    for col in g.chunks_exact_mut(rows) {
        edt_1d(col, &mut d, &mut env, &half_inv);
        col.copy_from_slice(&d);
    }
    g
}

impl SignedDistanceField {
    /// The field of an occupancy grid, in linear time.
    pub fn from_grid(grid: &OccupancyGrid) -> SignedDistanceField {
        let (rows, cols, cell) = (grid.rows(), grid.cols(), grid.cell());
        let occ = grid.cells();
        // the two transforms are independent: one on each of two threads, unless the grid is so
        // small that starting a thread costs more than the transform (about 0.1 ms here)
        let (to_land, to_water) = if rows * cols < PARALLEL_CELLS {
            (squared_edt(rows, cols, |i| occ[i]), squared_edt(rows, cols, |i| !occ[i]))
        } else {
            std::thread::scope(|scope| {
                let water = scope.spawn(|| squared_edt(rows, cols, |i| !occ[i]));
                let land = squared_edt(rows, cols, |i| occ[i]);
                // the transform cannot panic on a well-formed grid (indices are in range by construction)
                (land, water.join().expect("distance transform thread")) // ok: re-raises a panic only
            })
        };
        // both transforms are column-major: combine tile by tile into the row-major field
        let mut data = vec![0.0; rows * cols];
        const TILE: usize = 64;
        for r0 in (0..rows).step_by(TILE) {
            for c0 in (0..cols).step_by(TILE) {
                for c in c0..(c0 + TILE).min(cols) {
                    for r in r0..(r0 + TILE).min(rows) {
                        let (dl, dw) = (to_land[c * rows + r], to_water[c * rows + r]);
                        let d = if dl.is_finite() { dl.sqrt() * cell } else { NO_LAND_DISTANCE_M };
                        let dbar = if dw.is_finite() { dw.sqrt() * cell } else { 0.0 };
                        data[r * cols + c] = d - dbar;
                    }
                }
            }
        }
        SignedDistanceField { origin: grid.origin(), cell, rows, cols, data }
    }

    /// A field from raw values (metres), row-major with `rows` rows along y.
    pub fn from_data(origin: Vector2<f64>, cell: f64, rows: usize, cols: usize, data: Vec<f64>) -> Result<Self, Error> {
        if !(cell.is_finite() && cell > 0.0) {
            return Err(Error::invalid("cell", format!("must be positive and finite, got {cell}")));
        }
        if rows < 2 || cols < 2 || data.len() != rows * cols {
            return Err(Error::invalid(
                "data",
                format!("{} values for {rows} × {cols} (at least 2 × 2) cells", data.len()),
            ));
        }
        if !data.iter().chain(origin.iter()).all(|v| v.is_finite()) {
            return Err(Error::invalid("data", "every value and the origin must be finite"));
        }
        Ok(SignedDistanceField { origin, cell, rows, cols, data })
    }

    /// Rows (along y).
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Columns (along x).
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
    /// The value at cell `(row, col)`.
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.cols + col]
    }
    /// The far corner of the grid (centre of the last cell).
    pub fn extent(&self) -> Vector2<f64> {
        self.origin + Vector2::new((self.cols - 1) as f64, (self.rows - 1) as f64) * self.cell
    }

    /// The signed distance at `p`.
    pub fn value(&self, p: &Vector2<f64>) -> f64 {
        self.value_and_gradient(p).0
    }

    /// The signed distance at `p` and its gradient `(∂d/∂x, ∂d/∂y)`.
    pub fn value_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let hi = self.extent();
        let q = Vector2::new(p.x.clamp(self.origin.x, hi.x), p.y.clamp(self.origin.y, hi.y));
        let (d, g) = self.bilinear(&q);
        let out = p - q;
        let beyond = out.norm();
        if beyond == 0.0 {
            return (d, g);
        }
        // outside: subtract the distance beyond the border; the clamped directions take the
        // outward derivative −(p − q)/‖p − q‖, the others keep the field's own.
        let mut grad = -out / beyond;
        if out.x == 0.0 {
            grad.x += g.x;
        }
        if out.y == 0.0 {
            grad.y += g.y;
        }
        (d - beyond, grad)
    }

    fn bilinear(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let fx = (p.x - self.origin.x) / self.cell;
        let fy = (p.y - self.origin.y) / self.cell;
        // p is clamped into the map, so fx, fy ≥ 0 and truncation is floor (and inlines, unlike
        // `floor` on baseline x86-64); the cast saturates at 0 for a rounding-negative value
        let c0 = (fx as usize).min(self.cols - 2);
        let r0 = (fy as usize).min(self.rows - 2);
        let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
        let v00 = self.at(r0, c0);
        let v01 = self.at(r0, c0 + 1);
        let v10 = self.at(r0 + 1, c0);
        let v11 = self.at(r0 + 1, c0 + 1);
        let value = (1.0 - ty) * ((1.0 - tx) * v00 + tx * v01) + ty * ((1.0 - tx) * v10 + tx * v11);
        let gx = ((1.0 - ty) * (v01 - v00) + ty * (v11 - v10)) / self.cell;
        let gy = ((1.0 - tx) * (v10 - v00) + tx * (v11 - v01)) / self.cell;
        (value, Vector2::new(gx, gy))
    }
}
