//! The route a mission follows where the straight line to the goal runs into land: a polyline
//! from the start to the goal (the user's waypoints, or the shortest way through the water,
//! [`planning::planner::Planner::land_route`]), the ship's progress along it, and the part of it
//! each replan flies. The horizon is the way left along the route, and a bounded horizon ends at
//! an intermediate goal on the route, not on the straight line (which on a chart lies on land).

use nalgebra::Vector2;
use planning::route::Route;

/// A mission's route and how far along it the ship is.
#[derive(Debug, Clone)]
pub(super) struct MissionRoute {
    /// The vertices, the start first and the goal last.
    points: Vec<Vector2<f64>>,
    /// The distance along the route to each vertex, metres.
    at: Vec<f64>,
    /// How far along the route the ship has come, metres (never decreases).
    progress_m: f64,
}

impl MissionRoute {
    /// The route through `points` (the start first and the goal last, at least two).
    pub(super) fn new(points: Vec<Vector2<f64>>) -> MissionRoute {
        let mut at = vec![0.0];
        for w in points.windows(2) {
            at.push(at[at.len() - 1] + (w[1] - w[0]).norm());
        }
        MissionRoute { points, at, progress_m: 0.0 }
    }

    /// The route's length, metres.
    pub(super) fn length_m(&self) -> f64 {
        self.at[self.at.len() - 1]
    }

    /// The point `s` metres along the route and the unit direction of its leg there.
    pub(super) fn point_at(&self, s: f64) -> (Vector2<f64>, Vector2<f64>) {
        let s = s.clamp(0.0, self.length_m());
        let k = self.leg_of(s);
        let (a, b) = (self.points[k], self.points[k + 1]);
        let leg = self.at[k + 1] - self.at[k];
        let dir = if leg > 0.0 { (b - a) / leg } else { Vector2::zeros() };
        (a + dir * (s - self.at[k]), dir)
    }

    /// The leg (index of its first vertex) that holds the distance `s` along the route.
    fn leg_of(&self, s: f64) -> usize {
        (self.at.partition_point(|&x| x <= s).saturating_sub(1)).min(self.points.len() - 2)
    }

    /// Moves the progress to the point of the route nearest `position` among those not behind it
    /// and not farther ahead than twice the ship's distance from where it was (plus a margin), so
    /// that a route doubling back past the ship is not skipped; returns the progress, metres, and
    /// the ship's distance from that point.
    pub(super) fn advance(&mut self, position: Vector2<f64>) -> (f64, f64) {
        let (here, _) = self.point_at(self.progress_m);
        let reach = self.progress_m + 2.0 * (position - here).norm() + MARGIN_M;
        let mut best = (self.progress_m, (position - here).norm());
        for k in self.leg_of(self.progress_m)..self.points.len() - 1 {
            if self.at[k] > reach {
                break;
            }
            let (a, b) = (self.points[k], self.points[k + 1]);
            let leg = self.at[k + 1] - self.at[k];
            let u = if leg > 0.0 { ((position - a).dot(&(b - a)) / (leg * leg)).clamp(0.0, 1.0) } else { 0.0 };
            let s = (self.at[k] + u * leg).clamp(self.progress_m, reach);
            let d = (position - self.point_at(s).0).norm();
            if d < best.1 {
                best = (s, d);
            }
        }
        self.progress_m = best.0;
        best
    }

    /// The part of the route from `from` (the plan's start) to `to_s` metres along it: `from`, the
    /// vertices after the progress and before `to_s`, and the point at `to_s`.
    pub(super) fn piece(&self, from: Vector2<f64>, to_s: f64) -> Route {
        let mut points = vec![from];
        let to_s = to_s.min(self.length_m());
        for k in 1..self.points.len() - 1 {
            if self.at[k] > self.progress_m && self.at[k] < to_s {
                points.push(self.points[k]);
            }
        }
        points.push(self.point_at(to_s).0);
        Route::new(points)
    }
}

/// The progress looks this much farther ahead than twice the ship's distance from it, metres.
const MARGIN_M: f64 = 50.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn l_shape() -> MissionRoute {
        MissionRoute::new(vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 100.0), Vector2::new(100.0, 100.0)])
    }

    #[test]
    fn points_along_the_route() {
        let r = l_shape();
        assert_eq!(r.length_m(), 200.0);
        let (p, d) = r.point_at(150.0);
        assert!((p - Vector2::new(50.0, 100.0)).norm() < 1e-12 && (d - Vector2::new(1.0, 0.0)).norm() < 1e-12);
        assert_eq!(r.point_at(-5.0).0, Vector2::new(0.0, 0.0));
        assert_eq!(r.point_at(500.0).0, Vector2::new(100.0, 100.0));
    }

    #[test]
    fn progress_follows_the_ship_and_never_goes_back() {
        let mut r = l_shape();
        let (s, off) = r.advance(Vector2::new(3.0, 40.0));
        assert!((s - 40.0).abs() < 1e-9 && (off - 3.0).abs() < 1e-9, "{s} {off}");
        // cutting the corner: nearer the second leg
        let (s, _) = r.advance(Vector2::new(20.0, 95.0));
        assert!((s - 120.0).abs() < 1e-9, "{s}");
        // back towards the start: the progress holds
        let (s, _) = r.advance(Vector2::new(0.0, 10.0));
        assert!((s - 120.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn a_route_doubling_back_is_not_skipped() {
        // a hairpin: out 1 km north, 20 m east, back south; the ship at the start's side is on the
        // first leg, not on the leg back 20 m away
        let mut r = MissionRoute::new(vec![
            Vector2::new(0.0, 0.0),
            Vector2::new(0.0, 1000.0),
            Vector2::new(20.0, 1000.0),
            Vector2::new(20.0, 0.0),
        ]);
        let (s, _) = r.advance(Vector2::new(12.0, 100.0));
        assert!((s - 100.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn the_piece_of_a_horizon() {
        let mut r = l_shape();
        r.advance(Vector2::new(0.0, 50.0));
        let piece = r.piece(Vector2::new(1.0, 50.0), 150.0);
        assert_eq!(piece.waypoints, vec![Vector2::new(1.0, 50.0), Vector2::new(0.0, 100.0), Vector2::new(50.0, 100.0)]);
        let last = r.piece(Vector2::new(1.0, 50.0), 1e9);
        assert_eq!(last.waypoints.last(), Some(&Vector2::new(100.0, 100.0)));
    }
}
