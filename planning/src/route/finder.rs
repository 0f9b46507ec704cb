//! One route search between two points ([`super::routes`]): the lattices, the snapped start and
//! goal, the corridors blocked so far, and the search states reused from search to search.

use nalgebra::Vector2;

use super::RouteParams;
use super::lattice::{COARSE_CELLS, Lattice, SearchState, Slots, search};
use super::shape::shortcut;
use crate::Error;
use crate::sdf::SignedDistanceField;

/// A found route: its fine cells, its cost, and its cells on the top lattice (the coarse one, or
/// the fine one on a small map).
pub(super) type Found = (Vec<usize>, f64, Vec<usize>);

pub(super) struct Finder<'a> {
    sdf: &'a SignedDistanceField,
    params: &'a RouteParams,
    fine: Lattice<'a>,
    /// Blocks of `k × k` fine cells (`None` on a small map).
    coarse: Option<Lattice<'static>>,
    k: usize,
    ends: (Vector2<f64>, Vector2<f64>),
    /// The start's and the goal's fine cells.
    cells: (usize, usize),
    /// The top lattice's cells no route may use: the corridors of those found.
    blocked: Vec<bool>,
    fine_state: SearchState,
    coarse_state: SearchState,
}

impl<'a> Finder<'a> {
    /// The lattices, and the start and goal snapped to the nearest water that keeps the clearance
    /// (an error names the end with none within reach).
    pub(super) fn new(
        sdf: &'a SignedDistanceField,
        (from, to): (Vector2<f64>, Vector2<f64>),
        params: &'a RouteParams,
    ) -> Result<Finder<'a>, Error> {
        let fine = Lattice::fine(sdf);
        let k = ((fine.len() as f64 / COARSE_CELLS as f64).sqrt().ceil() as usize).max(1);
        let coarse = (k > 1).then(|| Lattice::coarse(&fine, k));
        let min = params.min_clearance_m;
        let reach = params.corridor_m.max(params.preferred_clearance_m).max(4.0 * sdf.cell());
        let open_water = |cell: usize| fine.clearance(cell) >= min;
        let snap = |p: Vector2<f64>, what: &str| {
            fine.nearest_water(p, reach, &open_water).ok_or_else(|| {
                Error::invalid(
                    format!("route.{what}"),
                    format!("no water {min:.1} m clear of land within {reach:.0} m of the {what}"),
                )
            })
        };
        let cells = (snap(from, "start")?, snap(to, "goal")?);
        let top_len = coarse.as_ref().unwrap_or(&fine).len();
        Ok(Finder {
            sdf,
            params,
            fine,
            coarse,
            k,
            ends: (from, to),
            cells,
            blocked: vec![false; top_len],
            fine_state: SearchState::new(0),
            coarse_state: SearchState::new(0),
        })
    }

    fn coarse_of(&self, cell: usize) -> usize {
        match &self.coarse {
            Some(c) => (cell / self.fine.cols / self.k) * c.cols + (cell % self.fine.cols) / self.k,
            None => cell,
        }
    }

    /// The cheapest route (of cost at most `max_cost`) that avoids the blocked corridors.
    pub(super) fn find(&mut self, max_cost: f64) -> Option<Found> {
        match self.coarse.is_some() {
            true => self.find_coarse_then_fine(max_cost),
            false => self.find_fine(max_cost),
        }
    }

    /// On a small map: the fine lattice alone.
    fn find_fine(&mut self, max_cost: f64) -> Option<Found> {
        let (fine, blocked, min) = (&self.fine, &self.blocked, self.params.min_clearance_m);
        let water = |cell: usize| fine.clearance(cell) >= min && !blocked[cell];
        let (path, cost) =
            search(fine, &mut self.fine_state, &Slots::All, self.cells, self.params, &water, (max_cost, 1.0))?;
        Some((path.clone(), cost, path))
    }

    /// The coarse route, then the fine route inside its blocks and their neighbours (the whole fine
    /// lattice when that corridor does not connect).
    fn find_coarse_then_fine(&mut self, max_cost: f64) -> Option<Found> {
        let (params, min, k) = (self.params, self.params.min_clearance_m, self.k);
        let coarse = self.coarse.as_ref()?;
        let blocked = &self.blocked;
        let water = |cell: usize| coarse.clearance(cell) >= min && !blocked[cell];
        let ends = (self.coarse_of(self.cells.0), self.coarse_of(self.cells.1));
        let (path, _) = search(coarse, &mut self.coarse_state, &Slots::All, ends, params, &water, (max_cost, 1.0))?;
        // the fine cells of the coarse route's blocks and their neighbours, packed
        let mut base = vec![u32::MAX; coarse.len()];
        let mut slots = 0usize;
        for &c in &path {
            for n in coarse.around(c, 1) {
                if base[n] == u32::MAX && !blocked[n] {
                    base[n] = slots as u32;
                    slots += k * k;
                }
            }
        }
        let corridor = Slots::Blocks { base: &base, k, coarse_cols: coarse.cols, slots };
        let (fine, ends, state) = (&self.fine, self.cells, &mut self.fine_state);
        let (fine_cols, coarse_cols) = (fine.cols, coarse.cols);
        let coarse_of = |cell: usize| (cell / fine_cols / k) * coarse_cols + (cell % fine_cols) / k;
        let open_water = |cell: usize| fine.clearance(cell) >= min;
        let outside = |cell: usize| open_water(cell) && !blocked[coarse_of(cell)];
        let bound = (max_cost, params.heuristic_weight);
        let (cells, cost) = match search(fine, state, &corridor, ends, params, &open_water, bound) {
            Some(found) => found,
            None => search(fine, state, &Slots::All, ends, params, &outside, bound)?,
        };
        let on_top = cells.iter().map(|&c| coarse_of(c)).collect();
        Some((cells, cost, on_top))
    }

    /// Blocks the corridor (cells of the top lattice) of a route found, except near the start and
    /// the goal, so that the next search goes another way.
    pub(super) fn block(&mut self, corridor: &[usize]) {
        let top = self.coarse.as_ref().unwrap_or(&self.fine);
        let near = 2.0 * self.params.corridor_m.max(top.cell);
        let radius = (self.params.corridor_m / top.cell).ceil() as usize;
        let (from, to) = self.ends;
        for &c in corridor {
            let p = top.centre(c);
            if (p - from).norm() >= near && (p - to).norm() >= near {
                for n in top.around(c, radius) {
                    self.blocked[n] = true;
                }
            }
        }
    }

    /// A route's fine cells as a polyline from the start to the goal ([`shortcut`]).
    pub(super) fn shortcut(&self, cells: &[usize]) -> Vec<Vector2<f64>> {
        shortcut(self.sdf, &self.fine, cells, self.ends, self.params)
    }
}
