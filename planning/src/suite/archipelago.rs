//! Seeded random archipelagos: maps with land across the straight line from start to goal (issue
//! 29's islands, a peninsula, a fjord with a bend), and the shortest safe route through their water
//! that a plan is measured against.
//!
//! Every case has a route that keeps the safety distance (the grid search finds it, or the case is
//! drawn again), the straight line runs through land, and start and goal lie in open water. The own
//! ship is under way at both ends along the route's first and last legs; its time is the route's
//! length at the cruise speed.

use std::sync::Arc;

use nalgebra::{Vector2, Vector4};

use super::SplitMix64;
use crate::Error;
use crate::map::{OccupancyGrid, Shape};
use crate::planner::{PlannerSettings, Problem, position};
use crate::route::{Route, RouteParams, routes, segment_clearance};
use crate::sdf::SignedDistanceField;

/// The land of an [`archipelago_case`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Land {
    /// Three to seven rounded islands, the first across the straight line.
    Islands,
    /// A ragged peninsula from the map's edge reaching past the straight line, and up to two islets.
    Peninsula,
    /// A fjord 140-320 m wide whose channel jogs sideways by more than its width between two bends.
    Fjord,
    /// A peninsula and two to five islands.
    Mixed,
}

impl Land {
    /// The name in case names and tables.
    pub fn name(self) -> &'static str {
        match self {
            Land::Islands => "islands",
            Land::Peninsula => "peninsula",
            Land::Fjord => "fjord",
            Land::Mixed => "mixed",
        }
    }
}

/// Every kind of [`Land`], in the order the seeds take them.
pub const LANDS: [Land; 4] = [Land::Islands, Land::Peninsula, Land::Fjord, Land::Mixed];

/// The side of an archipelago's map, metres (cells of [`ARCHIPELAGO_CELL_M`]).
pub const ARCHIPELAGO_SIDE_M: f64 = 2400.0;
/// The cell of an archipelago's map, metres.
pub const ARCHIPELAGO_CELL_M: f64 = 5.0;
/// An archipelago's safety distance from land, metres.
pub const ARCHIPELAGO_SAFETY_M: f64 = 20.0;

/// What an [`archipelago_case`] is made of, beside its problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Archipelago {
    /// The kind of land.
    pub land: Land,
    /// The land's shapes (world frame), as the map was drawn from them.
    pub shapes: Vec<Shape>,
    /// The shortest route through the water keeping the safety distance ([`shortest_safe_route_m`]).
    pub shortest_route_m: f64,
}

/// The length of the shortest route from the problem's start to its goal that keeps
/// `safety_distance_m` plus the hull's reach from land, by the exact grid search (A* with nothing
/// preferred, [`crate::route`]); `None` when there is none. What a plan through land is measured
/// against (it cannot be shorter by more than the grid's resolution and still be feasible).
///
/// ```
/// use std::sync::Arc;
/// use nalgebra::{Vector2, Vector4};
/// use planning::map::{OccupancyGrid, Shape};
/// use planning::planner::Problem;
/// use planning::sdf::SignedDistanceField;
/// // a wall across the straight line, with a gap at its eastern end
/// let wall = Shape::Rectangle { min: Vector2::new(0.0, 45.0), max: Vector2::new(80.0, 55.0) };
/// let grid = OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[wall])?;
/// let problem = Problem { sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
///     start: Vector4::new(40.0, 10.0, 0.0, 0.0), goal: Vector4::new(40.0, 90.0, 0.0, 0.0), targets: vec![] };
/// let around = planning::suite::shortest_safe_route_m(&problem, 3.0).unwrap();
/// assert!(around > 110.0 && around < 130.0, "{around}"); // through the gap, 3 m off its sides
/// // a 25 m berth does not fit between the wall's end and the map's edge
/// assert!(planning::suite::shortest_safe_route_m(&problem, 25.0).is_none());
/// # Ok::<(), planning::Error>(())
/// ```
pub fn shortest_safe_route_m(problem: &Problem, safety_distance_m: f64) -> Option<f64> {
    shortest_safe_route(problem, safety_distance_m).map(|r| r.length_m)
}

fn shortest_safe_route(problem: &Problem, safety_distance_m: f64) -> Option<Route> {
    let params = RouteParams {
        min_clearance_m: safety_distance_m + problem.body.reach_m(),
        preferred_clearance_m: 0.0,
        heuristic_weight: 1.0,
        max_routes: 1,
        ..Default::default()
    };
    let (a, b) = (position(&problem.start), position(&problem.goal));
    routes(&problem.sdf, a, b, &params).ok().and_then(|r| r.into_iter().next())
}

/// A seeded random archipelago ([`Land`] cycles with the seed): 2.4 × 2.4 km at 5 m cells, the own
/// ship from one side to the other (1.4-2 km apart in a straight line through land) at
/// `cruise_mps`, under way along the shortest safe route's first and last legs, in the route's
/// time at that speed, intervals of about 10 s (20 to 80), safety distance 20 m. No targets: the
/// land is the test. The same seed gives the same case.
///
/// ```
/// use planning::suite::{archipelago_case, LANDS};
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s, made) = archipelago_case(6, 3.0, &base)?;
/// assert_eq!(name, "archipelago-6");
/// assert_eq!(made.land, LANDS[6 % 4]);
/// // the straight line runs through land, a safe route exists and sets the time
/// let (a, b) = (p.start.fixed_rows::<2>(0).into_owned(), p.goal.fixed_rows::<2>(0).into_owned());
/// assert!(planning::route::segment_clearance(&p.sdf, a, b) < 0.0);
/// assert!((s.total_time_s - made.shortest_route_m / 3.0).abs() < 1e-9);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn archipelago_case(
    seed: u64,
    cruise_mps: f64,
    base: &PlannerSettings,
) -> Result<(String, Problem, PlannerSettings, Archipelago), Error> {
    crate::ranges::check("cruise_mps", cruise_mps, (0.1, crate::ranges::SPEED_MPS.1), "m/s")?;
    base.validate()?;
    let land = LANDS[(seed % LANDS.len() as u64) as usize];
    let mut rng = SplitMix64::new(seed ^ 0x00a4_c41b_e1a6);
    let half = 0.5 * ARCHIPELAGO_SIDE_M;
    let origin = Vector2::repeat(-half);
    let n = (ARCHIPELAGO_SIDE_M / ARCHIPELAGO_CELL_M) as usize;
    // draws until start and goal are in open water, the straight line through land and a safe
    // route exists (a few draws at most; bounded so a bad generator cannot hang)
    for _ in 0..200 {
        let line = Line::draw(&mut rng);
        let shapes = line.land(land, &mut rng);
        let grid = OccupancyGrid::from_shapes(origin, ARCHIPELAGO_CELL_M, n, n, &shapes)?;
        let sdf = Arc::new(SignedDistanceField::from_grid(&grid));
        let open = |p: &Vector2<f64>| sdf.value(p) >= 2.0 * ARCHIPELAGO_SAFETY_M;
        if !open(&line.a) || !open(&line.b) || segment_clearance(&sdf, line.a, line.b) >= 0.0 {
            continue;
        }
        let at_rest = Problem {
            sdf,
            body: Default::default(),
            start: Vector4::new(line.a.x, line.a.y, 0.0, 0.0),
            goal: Vector4::new(line.b.x, line.b.y, 0.0, 0.0),
            targets: vec![],
        };
        let Some(route) = shortest_safe_route(&at_rest, ARCHIPELAGO_SAFETY_M) else {
            continue;
        };
        let pts = &route.waypoints;
        let leg = |p: Vector2<f64>, q: Vector2<f64>| (q - p).normalize() * cruise_mps;
        let (v0, v1) = (leg(pts[0], pts[1]), leg(pts[pts.len() - 2], pts[pts.len() - 1]));
        let problem = Problem {
            start: Vector4::new(line.a.x, line.a.y, v0.x, v0.y),
            goal: Vector4::new(line.b.x, line.b.y, v1.x, v1.y),
            ..at_rest
        };
        let total = route.length_m / cruise_mps;
        let settings = PlannerSettings {
            total_time_s: total,
            intervals: ((total / 10.0).round() as usize).clamp(20, 80),
            interpolation_points: 5,
            safety_distance_m: ARCHIPELAGO_SAFETY_M,
            obstacle_sigma: 0.05,
            ..base.clone()
        };
        let made = Archipelago { land, shapes, shortest_route_m: route.length_m };
        return Ok((format!("archipelago-{seed}"), problem, settings, made));
    }
    Err(Error::invalid("seed", format!("archipelago {seed}: no case with a safe route in 200 draws")))
}

/// The straight line of a case and its frame: `u` along it from its middle, `v` to its left.
struct Line {
    a: Vector2<f64>,
    b: Vector2<f64>,
    centre: Vector2<f64>,
    along: Vector2<f64>,
    left: Vector2<f64>,
    length: f64,
}

impl Line {
    fn draw(rng: &mut SplitMix64) -> Line {
        let heading = rng.uniform(0.0, std::f64::consts::TAU);
        let along = Vector2::new(heading.sin(), heading.cos());
        let left = Vector2::new(-along.y, along.x);
        let length = rng.uniform(1400.0, 2000.0);
        let centre = Vector2::new(rng.uniform(-100.0, 100.0), rng.uniform(-100.0, 100.0));
        let (a, b) = (centre - along * (0.5 * length), centre + along * (0.5 * length));
        Line { a, b, centre, along, left, length }
    }

    /// The world point at `(u, v)`.
    fn at(&self, u: f64, v: f64) -> Vector2<f64> {
        self.centre + self.along * u + self.left * v
    }

    fn land(&self, land: Land, rng: &mut SplitMix64) -> Vec<Shape> {
        let l = self.length;
        match land {
            Land::Islands => {
                let (u, v) = (rng.uniform(-0.3, 0.3) * l, rng.uniform(-60.0, 60.0));
                let mut shapes = vec![self.island(rng, u, v, 100.0, 300.0)];
                let more = 2 + (rng.next_u64() % 5) as usize;
                shapes.extend((0..more).map(|_| {
                    let (u, v) = (rng.uniform(-0.45, 0.45) * l, rng.uniform(-700.0, 700.0));
                    self.island(rng, u, v, 40.0, 250.0)
                }));
                shapes
            }
            Land::Peninsula => {
                let mut shapes = vec![self.peninsula(rng)];
                let more = (rng.next_u64() % 3) as usize;
                shapes.extend((0..more).map(|_| {
                    let (u, v) = (rng.uniform(-0.45, 0.45) * l, rng.uniform(-500.0, 500.0));
                    self.island(rng, u, v, 30.0, 120.0)
                }));
                shapes
            }
            Land::Fjord => self.fjord(rng),
            Land::Mixed => {
                let mut shapes = vec![self.peninsula(rng)];
                let more = 2 + (rng.next_u64() % 4) as usize;
                shapes.extend((0..more).map(|_| {
                    let (u, v) = (rng.uniform(-0.45, 0.45) * l, rng.uniform(-600.0, 600.0));
                    self.island(rng, u, v, 40.0, 220.0)
                }));
                shapes
            }
        }
    }

    /// A rounded island of 16 vertices at `(u, v)`, radius drawn in `[r_min, r_max]`, each vertex
    /// at 65-100 % of it.
    fn island(&self, rng: &mut SplitMix64, u: f64, v: f64, r_min: f64, r_max: f64) -> Shape {
        let r = rng.uniform(r_min, r_max);
        let centre = self.at(u, v);
        let points = (0..16)
            .map(|k| {
                let angle = (k as f64 + rng.uniform(-0.3, 0.3)) * std::f64::consts::TAU / 16.0;
                centre + Vector2::new(angle.cos(), angle.sin()) * (r * rng.uniform(0.65, 1.0))
            })
            .collect();
        Shape::Polygon { points }
    }

    /// A finger of land 120-360 m wide from beyond the map's edge on one side of the line, across
    /// it, its tip 80-400 m past it, its sides ragged by up to 30 m.
    fn peninsula(&self, rng: &mut SplitMix64) -> Shape {
        let side = if rng.next_u64().is_multiple_of(2) { 1.0 } else { -1.0 };
        let u0 = rng.uniform(-0.25, 0.25) * self.length;
        let w = rng.uniform(60.0, 180.0);
        let tip = -side * rng.uniform(80.0, 400.0);
        let root = side * 3000.0;
        let steps = 10;
        let mut points = Vec::with_capacity(2 * steps + 3);
        // down one side from the root to the tip, round it, and back up the other
        for k in 0..=steps {
            let v = root + (tip - root) * (k as f64 / steps as f64);
            points.push(self.at(u0 - w + rng.uniform(-30.0, 30.0), v));
        }
        points.push(self.at(u0, tip - side * 0.6 * w));
        for k in (0..=steps).rev() {
            let v = root + (tip - root) * (k as f64 / steps as f64);
            points.push(self.at(u0 + w + rng.uniform(-30.0, 30.0), v));
        }
        Shape::Polygon { points }
    }

    /// The two banks of a fjord along the line whose channel (half-width 70-160 m) jogs sideways
    /// by 1.2-2.5 half-widths plus 60 m between two bends, so the straight line crosses a bank.
    fn fjord(&self, rng: &mut SplitMix64) -> Vec<Shape> {
        let l = self.length;
        let w = rng.uniform(70.0, 160.0);
        let side = if rng.next_u64().is_multiple_of(2) { 1.0 } else { -1.0 };
        let d = side * (w * rng.uniform(1.2, 2.5) + 60.0);
        let (u1, u2) = (rng.uniform(-0.3, -0.1) * l, rng.uniform(0.1, 0.3) * l);
        let g = d.abs() * rng.uniform(0.6, 1.2);
        let centre = [(-l - 1500.0, 0.0), (u1, 0.0), (u1 + g, d), (u2 - g, d), (u2, 0.0), (l + 1500.0, 0.0)];
        let bank = |offset: f64, far: f64| {
            let mut points: Vec<Vector2<f64>> =
                offset_polyline(&centre, offset).into_iter().map(|(u, v)| self.at(u, v)).collect();
            points.push(self.at(l + 1500.0, far));
            points.push(self.at(-l - 1500.0, far));
            Shape::Polygon { points }
        };
        vec![bank(w, 4000.0), bank(-w, -4000.0)]
    }
}

/// The polyline `points` (in the `(u, v)` frame) moved `offset` to its left, with mitred corners.
fn offset_polyline(points: &[(f64, f64)], offset: f64) -> Vec<(f64, f64)> {
    let normal = |i: usize| {
        let (p, q) = (points[i], points[i + 1]);
        let t = Vector2::new(q.0 - p.0, q.1 - p.1).normalize();
        Vector2::new(-t.y, t.x)
    };
    (0..points.len())
        .map(|i| {
            let n = match i {
                0 => normal(0),
                i if i == points.len() - 1 => normal(i - 1),
                // the mitre: the bisector, long enough to stay `offset` from both segments
                i => {
                    let (a, b) = (normal(i - 1), normal(i));
                    (a + b) / (1.0 + a.dot(&b))
                }
            };
            (points[i].0 + offset * n.x, points[i].1 + offset * n.y)
        })
        .collect()
}
