//! The signed distance field against brute force, gpmp2's reference values, finite differences and
//! its documented behaviour outside the map.

use approx::assert_relative_eq;
use nalgebra::Vector2;
use planning::map::OccupancyGrid;
use planning::sdf::{NO_LAND_DISTANCE_M, SignedDistanceField};
use proptest::prelude::*;

/// gpmp2's testPlanarSDF field: 5 × 5, origin (−0.2, −0.2), cell 0.1 (its rounded values, kept as given).
#[allow(clippy::approx_constant)]
fn gpmp2_field() -> SignedDistanceField {
    let data = vec![
        1.7321, 1.4142, 1.4142, 1.4142, 1.7321, //
        1.4142, 1.0, 1.0, 1.0, 1.4142, //
        1.4142, 1.0, 1.0, 1.0, 1.4142, //
        1.4142, 1.0, 1.0, 1.0, 1.4142, //
        1.7321, 1.4142, 1.4142, 1.4142, 1.7321,
    ];
    SignedDistanceField::from_data(Vector2::new(-0.2, -0.2), 0.1, 5, 5, data).unwrap()
}

#[test]
fn gpmp2_planar_sdf_reference_values() {
    let sdf = gpmp2_field();
    let cases = [
        ((0.0, 0.0), 1.0, (0.0, 0.0)),
        ((0.18, -0.17), 1.567372, (3.4679, -3.3716)),
        ((-0.13, -0.14), 1.278384, (-3.7568, -3.8531)),
        ((0.18, 0.12), 1.398792, (3.9494, 3.3716)),
    ];
    for ((x, y), d, (gx, gy)) in cases {
        let (v, g) = sdf.value_and_gradient(&Vector2::new(x, y));
        assert_relative_eq!(v, d, epsilon = 1e-9);
        assert_relative_eq!(g.x, gx, epsilon = 1e-9);
        assert_relative_eq!(g.y, gy, epsilon = 1e-9);
    }
}

#[test]
fn the_top_and_right_edges_read_the_last_cell() {
    // gpmp2 reads one row/column past the data on these edges; here the last cell is used.
    let sdf = gpmp2_field();
    let (v, g) = sdf.value_and_gradient(&Vector2::new(0.2, 0.2));
    let (corner, side) = (sdf.at(4, 4), sdf.at(4, 3));
    assert_relative_eq!(v, corner, epsilon = 1e-12);
    assert_relative_eq!(g.x, (corner - side) / 0.1, epsilon = 1e-9);
    assert_relative_eq!(g.y, (corner - sdf.at(3, 4)) / 0.1, epsilon = 1e-9);
}

#[test]
fn outside_the_map_is_finite_continuous_and_points_back_in() {
    let sdf = gpmp2_field();
    let edge = sdf.value(&Vector2::new(0.2, 0.0));
    let (v, g) = sdf.value_and_gradient(&Vector2::new(0.25, 0.0));
    assert_relative_eq!(v, edge - 0.05, epsilon = 1e-12);
    assert_relative_eq!(g.x, -1.0, epsilon = 1e-12); // moving further out lowers d
    let far = sdf.value_and_gradient(&Vector2::new(-100.0, 50.0));
    assert!(far.0.is_finite() && far.1.iter().all(|v| v.is_finite()));
    assert!(far.0 < -100.0);
    // continuity across the border
    let inside = sdf.value(&Vector2::new(0.2 - 1e-9, 0.05));
    let outside = sdf.value(&Vector2::new(0.2 + 1e-9, 0.05));
    assert!((inside - outside).abs() < 1e-6);
}

#[test]
fn a_map_without_land_has_the_documented_distance() {
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 10, 10, &[]).unwrap();
    let sdf = SignedDistanceField::from_grid(&grid);
    assert_eq!(sdf.value(&Vector2::new(5.0, 5.0)), NO_LAND_DISTANCE_M);
}

fn brute_force(occ: &[bool], rows: usize, cols: usize, r: usize, c: usize, cell: f64) -> f64 {
    let nearest = |want: bool| {
        let mut best = f64::INFINITY;
        for rr in 0..rows {
            for cc in 0..cols {
                if occ[rr * cols + cc] == want {
                    let d = ((rr as f64 - r as f64).powi(2) + (cc as f64 - c as f64).powi(2)).sqrt();
                    best = best.min(d);
                }
            }
        }
        best * cell
    };
    let d = if occ.iter().any(|&o| o) { nearest(true) } else { NO_LAND_DISTANCE_M };
    let dbar = if occ.iter().any(|&o| !o) { nearest(false) } else { 0.0 };
    d - dbar
}

fn grid_from(cells: &[bool], rows: usize, cols: usize, cell: f64) -> OccupancyGrid {
    // occupancy through shapes: a tiny square around each occupied centre
    let shapes: Vec<_> = (0..rows * cols)
        .filter(|&i| cells[i])
        .map(|i| {
            let p = Vector2::new((i % cols) as f64, (i / cols) as f64) * cell;
            planning::map::Shape::Rectangle { min: p.add_scalar(-0.1 * cell), max: p.add_scalar(0.1 * cell) }
        })
        .collect();
    OccupancyGrid::from_shapes(Vector2::zeros(), cell, rows, cols, &shapes).unwrap()
}

proptest! {
    #[test]
    fn exact_edt_equals_brute_force(
        (rows, cols, cells) in (2usize..12, 2usize..12).prop_flat_map(|(r, c)| (Just(r), Just(c), proptest::collection::vec(proptest::bool::weighted(0.3), r * c))),
        cell in 0.1f64..3.0,
    ) {
        let grid = grid_from(&cells, rows, cols, cell);
        let sdf = SignedDistanceField::from_grid(&grid);
        for r in 0..rows {
            for c in 0..cols {
                let expected = brute_force(grid.cells(), rows, cols, r, c, cell);
                prop_assert!((sdf.at(r, c) - expected).abs() < 1e-9, "cell ({r}, {c}): {} vs {expected}", sdf.at(r, c));
            }
        }
    }

    #[test]
    fn gradient_equals_finite_differences_inside_cells(fx in 0.05f64..0.95, fy in 0.05f64..0.95, r0 in 0usize..8, c0 in 0usize..8) {
        let island = planning::map::Shape::Circle { centre: Vector2::new(4.3, 5.1), radius: 2.2 };
        let grid = OccupancyGrid::from_shapes(Vector2::new(-1.0, 2.0), 0.5, 10, 10, &[island]).unwrap();
        let sdf = SignedDistanceField::from_grid(&grid);
        let p = Vector2::new(-1.0 + (c0 as f64 + fx) * 0.5, 2.0 + (r0 as f64 + fy) * 0.5);
        let (_, g) = sdf.value_and_gradient(&p);
        let h = 1e-6;
        let nx = (sdf.value(&(p + Vector2::new(h, 0.0))) - sdf.value(&(p - Vector2::new(h, 0.0)))) / (2.0 * h);
        let ny = (sdf.value(&(p + Vector2::new(0.0, h))) - sdf.value(&(p - Vector2::new(0.0, h)))) / (2.0 * h);
        prop_assert!((g.x - nx).abs() < 1e-6 && (g.y - ny).abs() < 1e-6, "{g:?} vs ({nx}, {ny})");
    }
}

/// Grids large enough to be split over threads (200 × 200 cells or more), in shapes that leave
/// uneven blocks, against brute force at sampled cells.
#[test]
fn large_grids_split_over_threads_equal_brute_force() {
    use planning::map::Shape;
    for (rows, cols) in [(203, 211), (401, 107), (7, 6001), (6001, 7)] {
        let (w, h) = (cols as f64, rows as f64);
        let shapes = [
            Shape::Circle { centre: Vector2::new(0.3 * w, 0.4 * h), radius: 0.15 * w.min(h) + 1.0 },
            Shape::Rectangle { min: Vector2::new(0.6 * w, 0.1 * h), max: Vector2::new(0.8 * w, 0.9 * h) },
            Shape::Circle { centre: Vector2::new(0.9 * w, 0.95 * h), radius: 2.5 },
        ];
        let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 0.5, rows, cols, &shapes).unwrap();
        let sdf = SignedDistanceField::from_grid(&grid);
        // a fixed scatter of cells, the corners and both sides of the shores included
        let mut seed = 12345u64;
        let mut next = |n: usize| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as usize % n
        };
        let mut cells = vec![(0, 0), (rows - 1, cols - 1), (0, cols - 1), (rows - 1, 0)];
        cells.extend((0..150).map(|_| (next(rows), next(cols))));
        for (r, c) in cells {
            let expected = brute_force(grid.cells(), rows, cols, r, c, 0.5);
            assert!(
                (sdf.at(r, c) - expected).abs() < 1e-9,
                "{rows} × {cols}, cell ({r}, {c}): {} vs {expected}",
                sdf.at(r, c)
            );
        }
    }
}
