//! Signed distance fields: an exact Euclidean distance transform (Felzenszwalb and Huttenlocher,
//! linear time) of the land and of the water, `d = D − D̄` in metres (paper eq. 11), with bilinear
//! value and gradient.
//!
//! Both transforms come from one pass down and up the columns (each cell's distance along its
//! column to the nearest cell of the other kind) and one pass along each row (the lower envelope of
//! parabolas, run by run of one kind: every cell needs only its distance to the other kind, so the
//! two transforms together cost about one); linear in the cells (`cargo bench --bench planning`
//! times a 500 × 500 map).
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

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Barrier, Mutex, OnceLock};

use nalgebra::Vector2;

use crate::Error;
use crate::map::OccupancyGrid;

/// Distance used for `D` when a map has no land at all (gpmp2's examples use the same 1000 m).
pub const NO_LAND_DISTANCE_M: f64 = 1000.0;

/// Grids of at least this many cells split their passes over threads (below it, starting a thread
/// costs more than the pass).
const PARALLEL_CELLS: usize = 200 * 200;

/// The threads this machine runs at once (asked once: the answer reads system files).
fn threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `work` on every item, the first on this thread and each other on a thread of its own (a short
/// job needs all threads at once: a pool's sleeping workers can wake after it is done).
fn in_parallel<I: Send, T: Send>(items: Vec<I>, work: impl Fn(I) -> T + Sync) -> Vec<T> {
    let mut items = items.into_iter();
    let Some(first) = items.next() else { return Vec::new() };
    std::thread::scope(|scope| {
        let others: Vec<_> = items.map(|item| scope.spawn(|| work(item))).collect();
        let mut out = vec![work(first)];
        out.extend(others.into_iter().map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))));
        out
    })
}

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
    // for queries (a plan makes thousands): 1 / cell, the far corner, the last cell's corner index
    inv_cell: f64,
    hi: Vector2<f64>,
    last: (i64, i64),
    /// The value of every cell when they are all equal (a map without land): queries skip the
    /// interpolation.
    uniform: Option<f64>,
}

/// Marks a land cell in the first pass's output; the low bits hold the distance along the column
/// to the nearest cell of the other kind, [`FAR`] or more if the column has none.
const LAND: u32 = 1 << 31;
const FAR: u32 = 1 << 30;

/// The first pass over the columns `cols` of a row-major grid of `width` columns: per cell, its kind
/// and the distance (in cells) along its column to the nearest cell of the other kind. The distance
/// back to the other kind is 1 past a change of kind and one more than the cell before otherwise,
/// so a sweep down and one up, row by row, keep every access contiguous (and vectorise).
fn column_distances(occ: &[bool], width: usize, cols: std::ops::Range<usize>) -> Vec<u32> {
    let (n, rows) = (cols.len(), occ.len() / width);
    let row = |r: usize| &occ[r * width + cols.start..r * width + cols.end];
    let mut out = vec![FAR; rows * n];
    for r in 1..rows {
        let (above, here) = out.split_at_mut(r * n);
        step(&mut here[..n], &above[(r - 1) * n..], row(r), row(r - 1));
    }
    // up, the same from below, keeping the nearer and marking land
    let mut below = vec![FAR; n];
    for r in (0..rows).rev() {
        // the last row compares with itself: its distance below grows from FAR, that is none
        let next = row((r + 1).min(rows - 1));
        step_in_place(&mut below, row(r), next);
        nearer_and_kind(&mut out[r * n..(r + 1) * n], &below, row(r));
    }
    out
}

/// `here = 1` where the kind changes from `was` to `kind`, `before + 1` where it does not (without
/// branches, so that it vectorises).
#[inline(never)]
fn step(here: &mut [u32], before: &[u32], kind: &[bool], was: &[bool]) {
    for (((h, &b), &k), &w) in here.iter_mut().zip(before).zip(kind).zip(was) {
        *h = (b & 0u32.wrapping_sub(u32::from(k == w))) + 1;
    }
}

/// [`step`] with `before` updated in place.
#[inline(never)]
fn step_in_place(before: &mut [u32], kind: &[bool], was: &[bool]) {
    for ((b, &k), &w) in before.iter_mut().zip(kind).zip(was) {
        *b = (*b & 0u32.wrapping_sub(u32::from(k == w))) + 1;
    }
}

/// `here = min(here, other)` with the land bit set on land (distances stay below 2^31: FAR plus at
/// most the number of rows; the minimum is signed, which SSE2 has).
#[inline(never)]
fn nearer_and_kind(here: &mut [u32], other: &[u32], land: &[bool]) {
    for ((h, &o), &l) in here.iter_mut().zip(other).zip(land) {
        *h = ((*h as i32).min(o as i32) as u32) | u32::from(l) << 31;
    }
}

/// The second pass along one row: per cell the squared distance to the nearest cell of the other
/// kind, as the lower envelope of parabolas `(x − p)² + f[p]` (Felzenszwalb & Huttenlocher 2012),
/// run by run. For the cells of a run of one kind, bounded by cells of the other kind at its ends,
/// the parabolas are the run's own cells with `f` their squared column distance to the other kind,
/// and the two bounding cells with `f = 0`: a parabola from beyond a bounding cell is above that
/// cell's own at every cell of the run (it is farther along the row and no nearer across it).
fn envelope_pass(line: &[u32], out: &mut [f64], env: &mut Envelope) {
    // the stack's arrays sliced once per row to their (power-of-two) length: masked indices then
    // need no bounds check
    let m = env.mask;
    let mut st = Stack { v: &mut env.v[..=m], h: &mut env.h[..=m], z: &mut env.z[..=m], m, top: 1 };
    let starts = &mut env.starts[..=m];
    let n = line.len();
    let mut start = 0;
    while start < n {
        let kind = line[start] & LAND;
        let end = run_end(line, start, kind);
        st.top = 1;
        if start > 0 {
            let b = (start - 1) as f64;
            st.push(b, b * b);
        }
        let mut x = start as f64; // counted: an unsigned conversion is several instructions
        for &e in &line[start..end] {
            let g = e & !LAND;
            if g < FAR {
                let g = f64::from(g);
                st.push(x, g * g + x * x);
            }
            x += 1.0;
        }
        if end < n {
            let b = end as f64;
            st.push(b, b * b);
        }
        // the caller handles a map without land or without water, so every run has a parabola
        st.fill(starts, start, &mut out[start..end]);
        start = end;
    }
}

/// The end of the run of cells of `kind` that starts at `start` (eight cells at a time).
fn run_end(line: &[u32], start: usize, kind: u32) -> usize {
    let mut end = start;
    for block in line[start..].chunks_exact(8) {
        if block.iter().fold(0, |acc, &e| acc | ((e & LAND) ^ kind)) != 0 {
            break;
        }
        end += 8;
    }
    end + line[end..].iter().take_while(|&&e| e & LAND == kind).count()
}

/// The storage of [`envelope_pass`]'s stack of parabolas (see [`Stack`]) and of its fill.
struct Envelope {
    v: Vec<f64>,
    h: Vec<f64>,
    z: Vec<f64>,
    /// Per cell of a run, the last parabola whose region starts there (0: none), for [`Stack::fill`].
    starts: Vec<u32>,
    mask: usize,
}

impl Envelope {
    fn new(cols: usize) -> Envelope {
        let len = (cols + 4).next_power_of_two();
        let (mut v, mut h, mut z) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        // meets every parabola at (h − 1e300) / (x + 1e300) / 2 = −½
        (v[0], h[0], z[0]) = (-1e300, 1e300, f64::NEG_INFINITY);
        Envelope { v, h, z, starts: vec![0; len], mask: len - 1 }
    }
}

/// The lower envelope as a stack: per parabola its position `v`, its `h = f + v²` and twice where
/// it starts to be lowest, `z = 2 z_start`, entries `1..top`. Entry 0 is a sentinel that is never popped (its `z`
/// is −∞ and every parabola meets it at −½, left of every cell), so the pop loop needs no emptiness
/// test. The arrays' length is a power of two, `m + 1`, and indices are masked with `m` (the stack
/// never holds more than a row + 3).
struct Stack<'a> {
    v: &'a mut [f64],
    h: &'a mut [f64],
    z: &'a mut [f64],
    m: usize,
    top: usize,
}

impl Stack<'_> {
    /// Adds the parabola at `x` with `h = f + x²`, dropping those it hides (`x` beyond every
    /// parabola on the stack).
    #[inline(always)]
    fn push(&mut self, x: f64, h: f64) {
        let m = self.m;
        let mut k = self.top;
        // it meets the parabola j below it on the stack at z = (h − h_j) / 2(x − v_j), and hides it
        // unless z > z_j: compared multiplied out (x > v_j, and the stack keeps 2z), dividing once
        // for the survivor
        let (mut num, mut den);
        loop {
            let j = (k - 1) & m;
            (num, den) = (h - self.h[j], x - self.v[j]);
            if num > den * self.z[j] {
                break;
            }
            k -= 1;
        }
        let k = k & m;
        (self.v[k], self.h[k], self.z[k]) = (x, h, num / den);
        self.top = k + 1;
    }

    /// Writes the envelope at the cells `offset..` of `out`: marks in `starts` (zero, as it is
    /// left) where each parabola's region starts, then per cell takes the latest parabola started
    /// (no data-dependent branch per cell).
    fn fill(&mut self, starts: &mut [u32], offset: usize, out: &mut [f64]) {
        let (n, m, top) = (out.len(), self.m, self.top);
        let off = offset as f64;
        self.h[1] -= self.v[1] * self.v[1]; // h − v² = f
        for i in 2..top {
            let i = i & m;
            // the first cell at or after z (the casts saturate)
            let z = 0.5 * self.z[i] - off;
            let t = z as i64;
            starts[((t + i64::from((t as f64) < z)).clamp(0, n as i64) as usize) & m] = i as u32;
            self.h[i] -= self.v[i] * self.v[i];
        }
        let mut own = 1;
        let mut x = off;
        for (o, s) in out.iter_mut().zip(starts.iter_mut()) {
            own = own.max(*s as usize);
            *s = 0;
            let dp = x - self.v[own & m];
            *o = dp * dp + self.h[own & m];
            x += 1.0;
        }
        starts[n & m] = 0; // a region starting past the run
    }
}

impl SignedDistanceField {
    fn new(origin: Vector2<f64>, cell: f64, rows: usize, cols: usize, data: Vec<f64>) -> SignedDistanceField {
        let hi = origin + Vector2::new((cols - 1) as f64, (rows - 1) as f64) * cell;
        let last = (cols as i64 - 2, rows as i64 - 2);
        let uniform = None;
        SignedDistanceField { origin, cell, rows, cols, data, inv_cell: 1.0 / cell, hi, last, uniform }
    }

    fn uniform(origin: Vector2<f64>, cell: f64, rows: usize, cols: usize, value: f64) -> SignedDistanceField {
        let uniform = Some(value);
        SignedDistanceField { uniform, ..SignedDistanceField::new(origin, cell, rows, cols, vec![value; rows * cols]) }
    }

    /// The field of an occupancy grid, in linear time: a first pass gives every cell the distance
    /// along its column to the nearest cell of the other kind, then per row two lower envelopes
    /// (to land for the water cells, to water for the land cells). Large grids split both passes
    /// over the thread pool (blocks of columns, then of rows).
    pub fn from_grid(grid: &OccupancyGrid) -> SignedDistanceField {
        let (rows, cols, cell) = (grid.rows(), grid.cols(), grid.cell());
        let occ = grid.cells();
        let origin = grid.origin();
        if !occ.contains(&true) {
            return SignedDistanceField::uniform(origin, cell, rows, cols, NO_LAND_DISTANCE_M);
        }
        if !occ.contains(&false) {
            // D = 0 everywhere and D̄ has no water to measure to: gpmp2 leaves it 0
            return SignedDistanceField::uniform(origin, cell, rows, cols, 0.0);
        }
        let threads = if rows * cols < PARALLEL_CELLS { 1 } else { threads().min(cols).min(rows) };
        // Work is shared out in blocks that each thread takes as it gets free (this VM's vCPUs
        // are sometimes held up for a while; a fixed split would wait for the slower one): blocks
        // of columns for the column distances, then blocks of rows for the field.
        let col_parts = if threads == 1 { 1 } else { (4 * threads).min(cols) };
        let col_blocks: Vec<_> = (0..col_parts).map(|i| cols * i / col_parts..cols * (i + 1) / col_parts).collect();
        let rows_per_block = if threads == 1 { rows } else { rows.div_ceil(8 * threads) };
        let mut data = vec![0.0; rows * cols];
        let columns: Vec<OnceLock<Vec<u32>>> = (0..col_parts).map(|_| OnceLock::new()).collect();
        let next_columns = AtomicUsize::new(0);
        let row_blocks = Mutex::new(data.chunks_mut(rows_per_block * cols).enumerate());
        let barrier = Barrier::new(threads);
        in_parallel((0..threads).collect(), |_| {
            loop {
                let b = next_columns.fetch_add(1, Ordering::Relaxed);
                let Some(range) = col_blocks.get(b) else { break };
                let _ = columns[b].set(column_distances(occ, cols, range.clone()));
            }
            barrier.wait();
            let blocks: Vec<&[u32]> = columns.iter().map(|c| c.get().map_or(&[][..], Vec::as_slice)).collect();
            let (mut line, mut env) = (vec![0u32; cols], Envelope::new(cols));
            // a poisoned lock means the other thread panicked, which `in_parallel` passes on
            while let Some((block, chunk)) = row_blocks.lock().ok().and_then(|mut it| it.next()) {
                for (i, out) in chunk.chunks_exact_mut(cols).enumerate() {
                    let r = block * rows_per_block + i;
                    for (cd, range) in blocks.iter().zip(&col_blocks) {
                        line[range.clone()].copy_from_slice(&cd[r * range.len()..(r + 1) * range.len()]);
                    }
                    // squared D at the water cells and squared D̄ at the land cells, then signed metres
                    envelope_pass(&line, out, &mut env);
                    for (o, &e) in out.iter_mut().zip(&line) {
                        // minus on land: the cell size with the land bit as its sign bit
                        *o = o.sqrt() * f64::from_bits(cell.to_bits() | u64::from(e & LAND) << 32);
                    }
                }
            }
        });
        SignedDistanceField::new(origin, cell, rows, cols, data)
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
        if data.iter().all(|&v| v == data[0]) {
            return Ok(SignedDistanceField::uniform(origin, cell, rows, cols, data[0]));
        }
        Ok(SignedDistanceField::new(origin, cell, rows, cols, data))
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
    /// Every cell's value, row by row (`rows × cols`).
    pub fn values(&self) -> &[f64] {
        &self.data
    }
    /// The value at cell `(row, col)`.
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.cols + col]
    }
    /// The far corner of the grid (centre of the last cell).
    pub fn extent(&self) -> Vector2<f64> {
        self.hi
    }

    /// The signed distance at `p`.
    pub fn value(&self, p: &Vector2<f64>) -> f64 {
        self.value_and_gradient(p).0
    }

    /// The signed distance at `p` and its gradient `(∂d/∂x, ∂d/∂y)`.
    #[inline]
    pub fn value_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let hi = self.hi;
        let q = Vector2::new(p.x.clamp(self.origin.x, hi.x), p.y.clamp(self.origin.y, hi.y));
        let (d, g) = match self.uniform {
            Some(v) => (v, Vector2::zeros()),
            None => self.bilinear(&q),
        };
        let out = p - q;
        if out.x == 0.0 && out.y == 0.0 {
            return (d, g);
        }
        let beyond = out.norm();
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

    #[inline]
    fn bilinear(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let fx = (p.x - self.origin.x) * self.inv_cell;
        let fy = (p.y - self.origin.y) * self.inv_cell;
        // p is clamped into the map, so fx, fy ≥ 0 and truncation is floor (and inlines, unlike
        // `floor` on baseline x86-64); signed conversions are one instruction, unsigned ones several
        let c0 = (fx as i64).min(self.last.0);
        let r0 = (fy as i64).min(self.last.1);
        let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
        let i = r0 as usize * self.cols + c0 as usize;
        let (v00, v01) = (self.data[i], self.data[i + 1]);
        let (v10, v11) = (self.data[i + self.cols], self.data[i + self.cols + 1]);
        let value = (1.0 - ty) * ((1.0 - tx) * v00 + tx * v01) + ty * ((1.0 - tx) * v10 + tx * v11);
        let gx = ((1.0 - ty) * (v01 - v00) + ty * (v11 - v10)) * self.inv_cell;
        let gy = ((1.0 - tx) * (v10 - v00) + tx * (v11 - v01)) * self.inv_cell;
        (value, Vector2::new(gx, gy))
    }
}
