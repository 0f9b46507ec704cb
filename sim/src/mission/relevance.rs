//! Which targets a plan takes: a live or recorded feed hears every vessel of a coast (hundreds,
//! beyond what a plan takes, `planning::ranges::MAX_TARGETS`), and most of them can never come near.

use nalgebra::Vector2;
use planning::dynamic::{DynamicModel, Target};

/// A target that the ship cannot bring within [`RELEVANCE_RADII`] of its safe radius in this long
/// (or the plan's horizon, if longer) is left out of the plan (`Mission::replan`): three times the
/// encounter classifier's risk window, so that no encounter begins unseen and a plan sees a target
/// well before the rules ask for action (with 600 s, and every target heading straight at us, the
/// WAM-V's long Imazu 17 altered 27° of the 30° an apparent alteration needs).
pub const RELEVANCE_S: f64 = 900.0;

/// The margin, in safe radii, of [`RELEVANCE_S`].
pub const RELEVANCE_RADII: f64 = 10.0;

/// The targets of `picture` (id, target) that could come near a ship at `own` steering anywhere at
/// `speed`: one that keeps its course and speed (as AIS reports it) and that the ship cannot bring
/// within [`RELEVANCE_RADII`] of its safe radius in [`RELEVANCE_S`] (or `horizon`, if longer) is
/// left out.
pub(super) fn relevant(
    picture: &[(usize, Target)],
    own: Vector2<f64>,
    speed: f64,
    horizon: f64,
    model: &DynamicModel,
) -> Vec<(usize, Target)> {
    let window = horizon.max(RELEVANCE_S);
    picture
        .iter()
        .filter(|(_, t)| {
            let margin = RELEVANCE_RADII * model.safe_radius(t);
            within_reach(t.position - own, t.velocity(), speed, margin, window)
        })
        .copied()
        .collect()
}

/// Whether a point at `d` moving at `v` comes within `margin` of a ship at the origin that may steer
/// anywhere at `speed`, within `window` seconds: `|d + v t| ≤ speed t + margin` for some `t` in
/// `[0, window]`, the minimum of the quadratic `|d + v t|² − (speed t + margin)²` there.
fn within_reach(d: Vector2<f64>, v: Vector2<f64>, speed: f64, margin: f64, window: f64) -> bool {
    let a = v.norm_squared() - speed * speed;
    let b = 2.0 * (d.dot(&v) - speed * margin);
    let c = d.norm_squared() - margin * margin;
    let g = |t: f64| (a * t + b) * t + c;
    let vertex = if a > 0.0 { (-b / (2.0 * a)).clamp(0.0, window) } else { 0.0 };
    g(0.0).min(g(window)).min(g(vertex)) <= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `within_reach` against a fine search of the same condition.
    #[test]
    fn within_reach_is_the_closest_approach_a_free_ship_can_make() {
        let mut rng = planning::rng::SplitMix64::new(5);
        let mut u = |lo: f64, hi: f64| rng.uniform(lo, hi);
        for _ in 0..2000 {
            let d = Vector2::new(u(-5000.0, 5000.0), u(-5000.0, 5000.0));
            let v = Vector2::new(u(-10.0, 10.0), u(-10.0, 10.0));
            let (speed, margin, window) = (u(0.0, 8.0), u(0.0, 200.0), u(10.0, 1000.0));
            let searched = (0..=20_000).any(|k| {
                let t = window * k as f64 / 20_000.0;
                (d + v * t).norm() <= speed * t + margin
            });
            let exact = within_reach(d, v, speed, margin, window);
            if searched {
                assert!(exact, "{d:?} {v:?} {speed} {margin} {window}");
            } else if exact {
                // between two samples of the search: the margin is met only just
                let closest = (0..=20_000)
                    .map(|k| window * k as f64 / 20_000.0)
                    .map(|t| (d + v * t).norm() - speed * t - margin)
                    .fold(f64::INFINITY, f64::min);
                assert!(closest < 1.0, "{d:?} {v:?} {speed} {margin} {window}: {closest}");
            }
        }
    }

    #[test]
    fn a_target_running_away_faster_is_out_of_reach_and_one_ahead_is_in() {
        let (d, window) = (Vector2::new(0.0, 3000.0), 1800.0);
        assert!(!within_reach(d, Vector2::new(0.0, 5.0), 2.0, 90.0, window), "opens the range");
        assert!(within_reach(d, Vector2::new(0.0, -1.0), 2.0, 90.0, window), "meets us");
        // crossing 5 km ahead at 10 m/s, beyond a slow ship's reach; a fast ship gets there
        let (d, v) = (Vector2::new(-20_000.0, 5000.0), Vector2::new(10.0, 0.0));
        assert!(!within_reach(d, v, 1.0, 90.0, window) && within_reach(d, v, 8.0, 90.0, window));
    }
}
