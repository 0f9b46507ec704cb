//! The grids a route search runs on, and A* over them.
//!
//! The fine lattice is the signed distance field's own grid. The coarse one groups `k × k` fine
//! cells (`k` chosen so that it has at most [`COARSE_CELLS`] cells) and gives each the largest
//! clearance of its fine cells: it is optimistic (a coarse cell is water when any of its fine cells
//! is), so no channel the fine grid has is closed on it, and every coarse route is refined on the
//! fine grid inside the coarse cells along it and their neighbours (falling back to the whole fine
//! grid when that corridor does not connect).

use std::borrow::Cow;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Vector2;

use super::RouteParams;
use crate::sdf::SignedDistanceField;

/// The coarse lattice has at most about this many cells.
pub(super) const COARSE_CELLS: usize = 40_000;

/// A grid of cells with a clearance each (metres to land).
pub(super) struct Lattice<'a> {
    pub(super) rows: usize,
    pub(super) cols: usize,
    /// The centre of cell (0, 0) and the cell size, metres.
    origin: Vector2<f64>,
    pub(super) cell: f64,
    clearance: Cow<'a, [f64]>,
}

impl<'a> Lattice<'a> {
    /// The signed distance field's own grid.
    pub(super) fn fine(sdf: &'a SignedDistanceField) -> Lattice<'a> {
        let (rows, cols) = (sdf.rows(), sdf.cols());
        Lattice { rows, cols, origin: sdf.origin(), cell: sdf.cell(), clearance: Cow::Borrowed(sdf.values()) }
    }

    /// Blocks of `k × k` cells of `fine`, each with the largest clearance among them.
    pub(super) fn coarse(fine: &Lattice<'_>, k: usize) -> Lattice<'static> {
        let (rows, cols) = (fine.rows.div_ceil(k), fine.cols.div_ceil(k));
        // each block row's column maxima first (contiguous, so vectorised), then every k of them
        let mut column_max = vec![f64::NEG_INFINITY; fine.cols];
        let mut clearance = Vec::with_capacity(rows * cols);
        for block_rows in fine.clearance.chunks(k * fine.cols) {
            column_max.fill(f64::NEG_INFINITY);
            for row in block_rows.chunks_exact(fine.cols) {
                for (m, &v) in column_max.iter_mut().zip(row) {
                    *m = if v > *m { v } else { *m };
                }
            }
            clearance.extend(column_max.chunks(k).map(|b| b.iter().copied().fold(f64::NEG_INFINITY, f64::max)));
        }
        // the centre of a block of k cells lies (k − 1) / 2 fine cells from its first
        let origin = fine.origin + Vector2::repeat(0.5 * (k as f64 - 1.0) * fine.cell);
        Lattice { rows, cols, origin, cell: fine.cell * k as f64, clearance: Cow::Owned(clearance) }
    }

    pub(super) fn len(&self) -> usize {
        self.rows * self.cols
    }

    pub(super) fn centre(&self, cell: usize) -> Vector2<f64> {
        let (r, c) = (cell / self.cols, cell % self.cols);
        self.origin + Vector2::new(c as f64, r as f64) * self.cell
    }

    pub(super) fn cell_of(&self, p: Vector2<f64>) -> usize {
        let q = (p - self.origin) / self.cell;
        let c = (q.x.round().max(0.0) as usize).min(self.cols - 1);
        let r = (q.y.round().max(0.0) as usize).min(self.rows - 1);
        r * self.cols + c
    }

    pub(super) fn clearance(&self, cell: usize) -> f64 {
        self.clearance[cell]
    }

    /// The nearest cell to `p` within `radius_m` that `water` allows.
    pub(super) fn nearest_water(&self, p: Vector2<f64>, radius_m: f64, water: &dyn Fn(usize) -> bool) -> Option<usize> {
        let at = self.cell_of(p);
        if water(at) {
            return Some(at);
        }
        let reach = (radius_m / self.cell).ceil() as isize;
        let (r0, c0) = ((at / self.cols) as isize, (at % self.cols) as isize);
        let mut best: Option<(f64, usize)> = None;
        for r in (r0 - reach).max(0)..=(r0 + reach).min(self.rows as isize - 1) {
            for c in (c0 - reach).max(0)..=(c0 + reach).min(self.cols as isize - 1) {
                let cell = r as usize * self.cols + c as usize;
                let d = (self.centre(cell) - p).norm();
                if d <= radius_m && water(cell) && best.is_none_or(|b| d < b.0) {
                    best = Some((d, cell));
                }
            }
        }
        best.map(|b| b.1)
    }

    /// The cells within `radius` cells (Chebyshev) of `cell`.
    pub(super) fn around(&self, cell: usize, radius: usize) -> impl Iterator<Item = usize> + '_ {
        let (r0, c0) = (cell / self.cols, cell % self.cols);
        let rows = r0.saturating_sub(radius)..=(r0 + radius).min(self.rows - 1);
        rows.flat_map(move |r| {
            (c0.saturating_sub(radius)..=(c0 + radius).min(self.cols - 1)).map(move |c| r * self.cols + c)
        })
    }
}

/// An entry of the search's open set, ordered by least priority `g + weight · h`; `bound` is
/// `g + h`, a lower bound of the cost of any path through it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    bound: f64,
    cell: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// What A* keeps per cell, reused from search to search on one lattice: a cell's entries are
/// valid only when its stamp is the current search's, so nothing is cleared between searches.
pub(super) struct SearchState {
    g: Vec<f64>,
    came: Vec<u32>,
    /// `2 · search`: seen in this search; `2 · search + 1`: done.
    stamp: Vec<u32>,
    search: u32,
    open: BinaryHeap<Open>,
}

impl SearchState {
    /// State for searches over `slots` cells (a lattice's, or the part of it a search may use).
    pub(super) fn new(slots: usize) -> SearchState {
        SearchState {
            g: vec![0.0; slots],
            came: vec![0; slots],
            stamp: vec![0; slots],
            search: 0,
            open: BinaryHeap::new(),
        }
    }

    fn fit(&mut self, slots: usize) {
        if self.g.len() < slots {
            self.g.resize(slots, 0.0);
            self.came.resize(slots, 0);
            self.stamp.resize(slots, 0);
        }
    }
}

/// Where a search keeps each cell's state: every cell of the lattice in its own slot, or only the
/// cells of a corridor, packed.
pub(super) enum Slots<'a> {
    /// Every cell (`water` decides which it may use).
    All,
    /// Only cells of the coarse blocks given: `base[block]` is the first slot of a `k × k` block
    /// (`u32::MAX`: not in the corridor), the cell's place in its block the rest.
    Blocks { base: &'a [u32], k: usize, coarse_cols: usize, slots: usize },
}

impl Slots<'_> {
    fn len(&self, lattice: &Lattice<'_>) -> usize {
        match self {
            Slots::All => lattice.len(),
            Slots::Blocks { slots, .. } => *slots,
        }
    }

    #[inline]
    fn of(&self, lattice: &Lattice<'_>, cell: usize) -> Option<usize> {
        self.at(lattice, cell / lattice.cols, cell % lattice.cols)
    }

    /// The slot of the cell at row `r`, column `c`.
    #[inline]
    fn at(&self, lattice: &Lattice<'_>, r: usize, c: usize) -> Option<usize> {
        match *self {
            Slots::All => Some(r * lattice.cols + c),
            Slots::Blocks { base, k, coarse_cols, .. } => {
                let b = base[(r / k) * coarse_cols + c / k];
                (b != u32::MAX).then(|| b as usize + (r % k) * k + c % k)
            }
        }
    }
}

/// A* from `from` to `to` over the cells `water` allows, 8-connected, each step its length times
/// `1 + penalty · shortfall / preferred` (module docs of [`crate::route`]); the cell path and its
/// cost, or `None` when there is none of cost at most `max_cost`. With `weight` above 1 the
/// heuristic is inflated (weighted A*: far fewer cells expanded, a path at most `weight` times
/// the cheapest).
pub(super) fn search(
    lattice: &Lattice<'_>,
    state: &mut SearchState,
    slots: &Slots<'_>,
    (from, to): (usize, usize),
    params: &RouteParams,
    water: &impl Fn(usize) -> bool,
    (max_cost, weight): (f64, f64),
) -> Option<(Vec<usize>, f64)> {
    state.fit(slots.len(lattice));
    state.search += 1;
    let (seen, done) = (2 * state.search, 2 * state.search + 1);
    let SearchState { g, came, stamp, open, .. } = state;
    open.clear();
    let goal = lattice.centre(to);
    let (s_from, _) = (slots.of(lattice, from)?, slots.of(lattice, to)?);
    g[s_from] = 0.0;
    stamp[s_from] = seen;
    let h0 = (lattice.centre(from) - goal).norm();
    open.push(Open { f: weight * h0, bound: h0, cell: from });
    let preferred = params.preferred_clearance_m;
    let step_cost = |cell: usize, length: f64| {
        let short = (preferred - lattice.clearance(cell)).max(0.0);
        if preferred > 0.0 { length * (1.0 + params.penalty * short / preferred) } else { length }
    };
    const MOVES: [(isize, isize); 8] = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)];
    while let Some(Open { bound, cell, .. }) = open.pop() {
        if bound > max_cost {
            return None; // the heuristic never overestimates: every path left costs more
        }
        let Some(at) = slots.of(lattice, cell) else { continue };
        if stamp[at] == done {
            continue;
        }
        if cell == to {
            let mut path = vec![to];
            while let Some(&last) = path.last().filter(|&&c| c != from) {
                let slot = slots.of(lattice, last)?;
                path.push(came[slot] as usize);
            }
            path.reverse();
            return Some((path, g[at]));
        }
        stamp[at] = done;
        let (r, c) = ((cell / lattice.cols) as isize, (cell % lattice.cols) as isize);
        for (dr, dc) in MOVES {
            let (nr, nc) = (r + dr, c + dc);
            if nr < 0 || nc < 0 || nr >= lattice.rows as isize || nc >= lattice.cols as isize {
                continue;
            }
            let (nr, nc) = (nr as usize, nc as usize);
            let next = nr * lattice.cols + nc;
            let Some(slot) = slots.at(lattice, nr, nc) else { continue };
            if stamp[slot] == done || !water(next) {
                continue;
            }
            let length = if dr != 0 && dc != 0 { std::f64::consts::SQRT_2 * lattice.cell } else { lattice.cell };
            let cost = g[at] + step_cost(next, length);
            if stamp[slot] != seen || cost < g[slot] {
                stamp[slot] = seen;
                g[slot] = cost;
                came[slot] = cell as u32;
                let centre = lattice.origin + Vector2::new(nc as f64, nr as f64) * lattice.cell;
                let h = (centre - goal).norm();
                open.push(Open { f: cost + weight * h, bound: cost + h, cell: next });
            }
        }
    }
    None
}
