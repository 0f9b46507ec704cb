//! Routes through the water of a map: the shortest paths from start to goal on the signed distance
//! field's grid that keep a hull's clearance from land, one per way around the islands that
//! matter, as waypoint polylines; and the trajectory that flies a polyline at constant speed, the
//! seed a plan starts from when the straight line runs into land ([`crate::homotopy`]).
//!
//! The search is A* on the grid's cells, 8-connected: a cell is water when its signed distance is
//! at least `min_clearance_m`, and a step costs its length times `1 + penalty · (shortfall /
//! preferred)` where it comes closer than `preferred_clearance_m` to land (so the route keeps the
//! safety distance where the water is wide enough, and goes through a narrower channel only when
//! that is much shorter). On a large map it runs first on a coarse grid that closes no channel,
//! then on the fine grid along the coarse route (`lattice`). The cell path is then shortened by
//! line of sight: a waypoint is dropped when the straight segment past it keeps the clearance the
//! path had there. Further routes come
//! from blocking the corridor of the routes found (cells within `corridor_m` of them, away from
//! the start and the goal) and searching again; one is kept only when it goes round land the
//! others do not (the loop it makes with each of them encloses land) and is at most
//! `max_detour` times the shortest.

use nalgebra::{Vector2, Vector4};

use crate::Error;
use crate::sdf::SignedDistanceField;

mod finder;
mod lattice;
mod shape;

use finder::Finder;
use shape::encloses_land;

/// How routes are searched ([`routes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteParams {
    /// A route's cells keep at least this distance from land, metres (the hull's radius).
    pub min_clearance_m: f64,
    /// Closer than this to land a step costs more, metres (the planner's safety distance plus the
    /// hull's radius).
    pub preferred_clearance_m: f64,
    /// How much more: a step at the land's edge costs `1 + penalty` times its length.
    pub penalty: f64,
    /// Most routes returned (the shortest first), at least 1.
    pub max_routes: usize,
    /// Half-width of the corridor blocked around the routes found, metres.
    pub corridor_m: f64,
    /// A further route is kept only when it is at most this many times the shortest.
    pub max_detour: f64,
    /// The fine search along a coarse route inflates its distance-to-go this much (weighted A*),
    /// in `[1, 2]`: it then expands a third of the cells or fewer, for a route at most this much
    /// dearer than the cheapest (1: exact). On the charts of `scenarios/charts/` the default's
    /// routes are within 1.5 % of the exact ones.
    pub heuristic_weight: f64,
}

impl Default for RouteParams {
    fn default() -> Self {
        RouteParams {
            min_clearance_m: 1.0,
            preferred_clearance_m: 20.0,
            penalty: 4.0,
            max_routes: 3,
            corridor_m: 40.0,
            max_detour: 1.5,
            heuristic_weight: 1.2,
        }
    }
}

impl RouteParams {
    /// Checks every number; the error names it and the allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(format!("route.{field}"), format!("{v} must be finite and at least 0")))
            }
        };
        positive("min_clearance_m", self.min_clearance_m)?;
        positive("preferred_clearance_m", self.preferred_clearance_m)?;
        positive("penalty", self.penalty)?;
        positive("corridor_m", self.corridor_m)?;
        if !(1..=16).contains(&self.max_routes) {
            return Err(Error::invalid("route.max_routes", format!("{} is outside [1, 16]", self.max_routes)));
        }
        if !(1.0..=2.0).contains(&self.heuristic_weight) {
            return Err(Error::invalid(
                "route.heuristic_weight",
                format!("{} is outside [1, 2]", self.heuristic_weight),
            ));
        }
        if !(self.max_detour.is_finite() && self.max_detour >= 1.0) {
            return Err(Error::invalid("route.max_detour", format!("{} must be at least 1", self.max_detour)));
        }
        Ok(())
    }
}

/// A route: waypoints from the start to the goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The polyline's vertices, the start first and the goal last.
    pub waypoints: Vec<Vector2<f64>>,
    /// Its length, metres.
    pub length_m: f64,
    /// Its cost in the search (its length, more where it comes closer than preferred), metres.
    pub cost_m: f64,
}

impl Route {
    /// A route through `waypoints` (at least two).
    pub fn new(waypoints: Vec<Vector2<f64>>) -> Route {
        let length_m = waypoints.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        Route { waypoints, length_m, cost_m: length_m }
    }

    /// The `n + 1` support states of a trajectory that flies the route in `total_time_s` at
    /// constant speed: positions at equal distances along it, each velocity along its leg (at a
    /// waypoint between legs, the mean of the two).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use planning::route::Route;
    /// let r = Route::new(vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 100.0), Vector2::new(100.0, 100.0)]);
    /// let x = r.trajectory(4, 100.0);
    /// assert_eq!(x.len(), 5);
    /// assert!((x[2] - nalgebra::Vector4::new(0.0, 100.0, 1.0, 1.0)).norm() < 1e-9); // the corner
    /// assert!((x[1][3] - 2.0).abs() < 1e-9); // 200 m in 100 s, north on the first leg
    /// ```
    pub fn trajectory(&self, n: usize, total_time_s: f64) -> Vec<Vector4<f64>> {
        let w = &self.waypoints;
        let speed = self.length_m / total_time_s;
        let legs: Vec<f64> = w.windows(2).map(|p| (p[1] - p[0]).norm()).collect();
        let unit = |k: usize| if legs[k] > 0.0 { (w[k + 1] - w[k]) / legs[k] } else { Vector2::zeros() };
        (0..=n)
            .map(|i| {
                let s = self.length_m * i as f64 / n.max(1) as f64;
                let (mut k, mut before) = (0, 0.0);
                while k + 1 < legs.len() && before + legs[k] < s {
                    before += legs[k];
                    k += 1;
                }
                let Some(&leg) = legs.get(k) else { return Vector4::new(w[0].x, w[0].y, 0.0, 0.0) };
                let u = ((s - before) / leg.max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                let p = w[k] + (w[k + 1] - w[k]) * u;
                let mut v = unit(k) * speed;
                if u == 1.0 && k + 1 < legs.len() {
                    v = (unit(k) + unit(k + 1)) * (0.5 * speed);
                }
                Vector4::new(p.x, p.y, v.x, v.y)
            })
            .collect()
    }
}

/// The smallest signed distance along the segment `a`–`b`, sampled every half cell.
///
/// ```
/// use nalgebra::Vector2;
/// use planning::map::{OccupancyGrid, Shape};
/// use planning::sdf::SignedDistanceField;
/// let island = Shape::Circle { centre: Vector2::new(50.0, 50.0), radius: 10.0 };
/// let sdf = SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[island])?);
/// let across = planning::route::segment_clearance(&sdf, Vector2::new(0.0, 50.0), Vector2::new(100.0, 50.0));
/// assert!(across < -9.0); // through the island
/// # Ok::<(), planning::Error>(())
/// ```
pub fn segment_clearance(sdf: &SignedDistanceField, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let steps = ((b - a).norm() / (0.5 * sdf.cell())).ceil().max(1.0) as usize;
    (0..=steps).map(|k| sdf.value(&(a + (b - a) * (k as f64 / steps as f64)))).fold(f64::INFINITY, f64::min)
}

/// The shortest routes from `from` to `to` (module docs), the shortest first: an error when no
/// route keeps `min_clearance_m`, or when the start or goal is on land farther than `corridor_m`
/// (or the preferred clearance) from such water.
///
/// ```
/// use nalgebra::Vector2;
/// use planning::map::{OccupancyGrid, Shape};
/// use planning::route::{routes, RouteParams};
/// use planning::sdf::SignedDistanceField;
/// // an island across the straight line: one route to each side
/// let island = Shape::Rectangle { min: Vector2::new(40.0, 30.0), max: Vector2::new(60.0, 70.0) };
/// let sdf = SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 100, 100, &[island])?);
/// let params = RouteParams { preferred_clearance_m: 5.0, corridor_m: 5.0, ..Default::default() };
/// let found = routes(&sdf, Vector2::new(50.0, 5.0), Vector2::new(50.0, 95.0), &params)?;
/// assert_eq!(found.len(), 2);
/// assert!(found[0].length_m < 110.0 && found[0].length_m > 90.0, "{}", found[0].length_m);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn routes(
    sdf: &SignedDistanceField,
    from: Vector2<f64>,
    to: Vector2<f64>,
    params: &RouteParams,
) -> Result<Vec<Route>, Error> {
    params.validate()?;
    let mut finder = Finder::new(sdf, (from, to), params)?;
    let min = params.min_clearance_m;
    let Some((cells, cost, mut corridor)) = finder.find(f64::INFINITY) else {
        return Err(Error::invalid(
            "route",
            format!("no way through the water keeps {min:.1} m from land between start and goal"),
        ));
    };
    let mut found = vec![Route { cost_m: cost, ..Route::new(finder.shortcut(&cells)) }];
    while found.len() < params.max_routes {
        finder.block(&corridor);
        // a longer detour is not kept: the searches stop at that cost
        let Some((cells, cost, next)) = finder.find(params.max_detour * found[0].cost_m) else { break };
        corridor = next;
        let route = Route { cost_m: cost, ..Route::new(finder.shortcut(&cells)) };
        if found.iter().all(|f| encloses_land(sdf, &f.waypoints, &route.waypoints)) {
            found.push(route);
        }
    }
    Ok(found)
}
