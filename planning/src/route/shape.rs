//! The shape of a route: the cell path shortened to a polyline by line of sight, and whether two
//! routes go different ways round land.

use nalgebra::Vector2;

use super::lattice::Lattice;
use super::{RouteParams, segment_clearance};
use crate::sdf::SignedDistanceField;

/// The fine cell path shortened by line of sight: from each kept point, the farthest later point
/// (found by doubling the step, then halving it) whose segment keeps the clearance the cell path
/// had between them, capped at the preferred clearance. The first and last points are `from` and
/// `to` themselves.
pub(super) fn shortcut(
    sdf: &SignedDistanceField,
    fine: &Lattice,
    cells: &[usize],
    (from, to): (Vector2<f64>, Vector2<f64>),
    params: &RouteParams,
) -> Vec<Vector2<f64>> {
    let mut points: Vec<Vector2<f64>> = cells.iter().map(|&c| fine.centre(c)).collect();
    if let Some(first) = points.first_mut() {
        *first = from;
    }
    if let Some(last) = points.last_mut() {
        *last = to;
    }
    let clear: Vec<f64> = cells.iter().map(|&c| fine.clearance(c)).collect();
    let visible = |i: usize, j: usize| {
        let path_min = clear[i..=j].iter().copied().fold(f64::INFINITY, f64::min);
        let need = path_min.min(params.preferred_clearance_m).max(params.min_clearance_m);
        segment_clearance(sdf, points[i], points[j]) >= need - 1e-9
    };
    let last = points.len() - 1;
    let mut out = vec![points[0]];
    let mut i = 0;
    while i < last {
        // double the reach while the point is visible, then halve the gap to the first that is not
        let (mut ok, mut step) = (i + 1, 1);
        let mut bad = None;
        while ok < last {
            let j = (i + 2 * step).min(last);
            if visible(i, j) {
                (ok, step) = (j, 2 * step);
            } else {
                bad = Some(j);
                break;
            }
        }
        if let Some(mut bad) = bad {
            while bad - ok > 1 {
                let mid = ok + (bad - ok) / 2;
                if visible(i, mid) { ok = mid } else { bad = mid }
            }
        }
        out.push(points[ok]);
        i = ok;
    }
    out
}

/// Whether the loop `a` then `b` reversed encloses land (the two routes go different ways round
/// something): even-odd scanlines over the loop's bounding box on the map's grid.
pub(super) fn encloses_land(sdf: &SignedDistanceField, a: &[Vector2<f64>], b: &[Vector2<f64>]) -> bool {
    let ring: Vec<Vector2<f64>> = a.iter().chain(b.iter().rev()).copied().collect();
    let (lo_y, hi_y) = ring.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.y), h.max(p.y)));
    let (cell, origin) = (sdf.cell(), sdf.origin());
    let r0 = ((lo_y - origin.y) / cell).floor().max(0.0) as usize;
    let r1 = (((hi_y - origin.y) / cell).ceil().max(0.0) as usize).min(sdf.rows() - 1);
    let mut xs = Vec::new();
    for r in r0..=r1 {
        let y = origin.y + r as f64 * cell;
        xs.clear();
        for k in 0..ring.len() {
            let (p, q) = (ring[k], ring[(k + 1) % ring.len()]);
            if (p.y <= y) != (q.y <= y) {
                xs.push(p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let c0 = ((pair[0] - origin.x) / cell).ceil().max(0.0) as usize;
            let c1 = ((pair[1] - origin.x) / cell).floor();
            if c1 < 0.0 {
                continue;
            }
            for c in c0..=(c1 as usize).min(sdf.cols() - 1) {
                if sdf.at(r, c) < 0.0 {
                    return true;
                }
            }
        }
    }
    false
}
