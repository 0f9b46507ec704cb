//! Whether an encounter can be escaped at all by a given hull: an oracle that knows every target's
//! whole motion flies a family of escape manoeuvres from the start and keeps the best.
//!
//! A random suite that starts targets just outside their safe radius `R` at up to 10 m/s may hold
//! encounters no planner can keep at `R` with a 2 m/s hull. To tell a planner's miss from an
//! impossible case, each case gets the best separation an *escape* achieves: from the first
//! instant, the hull's own guidance and control steer it along a straight line on a fixed course
//! at a fixed speed ([`COURSE_STEP_DEG`] apart all round, at [`SPEED_FRACTIONS`] of the hull's top
//! speed), flown by the same model the mission flies, until every target is past. Separation is
//! measured as the mission measures it: centre distance over the target's `R` at the same times,
//! and the gap between the hull rectangles ([`crate::contact`]).
//!
//! An escape found proves the case escapable (a trajectory the hull flew keeps that separation).
//! None found is evidence, not proof: a manoeuvre outside the family (a turn and a later turn
//! back, a stop) might still do better.

use nalgebra::Vector2;
use planning::dynamic::{DynamicModel, Target};
use planning::planner::Problem;
use rayon::prelude::*;

use crate::contact::{distance, rectangle, target_rectangle};
use crate::mission::OwnModel;
use crate::own_ship::ShipState;

/// Courses are tried this many degrees apart, all round.
pub const COURSE_STEP_DEG: f64 = 5.0;
/// Speeds tried, as fractions of the hull's top speed.
pub const SPEED_FRACTIONS: [f64; 3] = [1.0, 0.6, 0.3];
/// Time step of the oracle's flights, seconds (the missions' default).
pub const DT_S: f64 = 0.05;
/// A flight ends once every target's range opens after this long (the hull has turned by then)...
pub const SETTLE_S: f64 = 60.0;
/// ...or after this long at most (a target still closing then counts at its range then).
pub const MAX_S: f64 = 1200.0;

/// The best escape of an encounter ([`best_escape`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Escape {
    /// The course steered, degrees clockwise from north.
    pub course_deg: f64,
    /// The speed asked, m/s.
    pub speed_mps: f64,
    /// Its smallest separation over `R`, over the targets.
    pub min_separation_over_r: f64,
    /// Its smallest hull-to-hull gap, metres.
    pub min_hull_gap_m: f64,
}

/// The escape (module docs) that keeps the largest smallest separation over `R` from `problem`'s
/// targets (at constant velocity, `R` as `dynamic` sizes it), flown by `model` from the problem's
/// start state; `None` for the perfect tracker (it has no limits to escape with) or without
/// targets.
///
/// ```
/// use std::sync::Arc;
/// use nalgebra::{Vector2, Vector4};
/// use planning::dynamic::{Target, TargetSize};
/// use planning::map::OccupancyGrid;
/// use planning::planner::Problem;
/// use planning::sdf::SignedDistanceField;
/// let grid = OccupancyGrid::from_shapes(Vector2::new(-500.0, -500.0), 10.0, 100, 100, &[])?;
/// let problem = |target: Target| Problem {
///     sdf: Arc::new(SignedDistanceField::from_grid(&grid)), body: Default::default(),
///     start: Vector4::new(0.0, 0.0, 0.0, 1.9), goal: Vector4::new(0.0, 290.0, 0.0, 1.9), targets: vec![target] };
/// let size = TargetSize::LengthWidth { length: 6.0, width: 2.0 };
/// let wamv = sim::mission::OwnModel::ThreeDof(Default::default(), Default::default());
/// // a ship 150 m off dead ahead at 2 m/s, head-on: a turn away keeps it beyond R
/// let far = Target { position: Vector2::new(0.0, 150.0), speed_mps: 2.0, course_deg: 180.0, size };
/// let e = sim::baselines::escape::best_escape(&problem(far), &Default::default(), &wamv).unwrap();
/// assert!(e.min_separation_over_r > 1.0, "{e:?}");
/// // a 10 m/s ship 15 m off on the beam, closing: nothing the WAM-V does keeps R
/// let near = Target { position: Vector2::new(15.0, 3.0), speed_mps: 10.0, course_deg: 270.0, size };
/// let e = sim::baselines::escape::best_escape(&problem(near), &Default::default(), &wamv).unwrap();
/// assert!(e.min_separation_over_r < 1.0, "{e:?}");
/// # Ok::<(), planning::Error>(())
/// ```
pub fn best_escape(problem: &Problem, dynamic: &DynamicModel, model: &OwnModel) -> Option<Escape> {
    if problem.targets.is_empty() {
        return None;
    }
    let start = ShipState::new(
        Vector2::new(problem.start[0], problem.start[1]),
        Vector2::new(problem.start[2], problem.start[3]),
    );
    let top = model.hull(start)?.limits().max_speed_mps;
    let courses = (360.0 / COURSE_STEP_DEG).round() as usize;
    let manoeuvres: Vec<(f64, f64)> =
        (0..courses).flat_map(|k| SPEED_FRACTIONS.map(|f| (k as f64 * COURSE_STEP_DEG, f * top))).collect();
    manoeuvres
        .par_iter()
        .filter_map(|&(course_deg, speed_mps)| fly(problem, dynamic, model, start, course_deg, speed_mps))
        .max_by(|a, b| {
            a.min_separation_over_r
                .total_cmp(&b.min_separation_over_r)
                .then(a.min_hull_gap_m.total_cmp(&b.min_hull_gap_m))
        })
}

/// One escape: the line from the start on `course_deg` at `speed_mps`, flown by `model`.
fn fly(
    problem: &Problem,
    dynamic: &DynamicModel,
    model: &OwnModel,
    start: ShipState,
    course_deg: f64,
    speed_mps: f64,
) -> Option<Escape> {
    let mut hull = model.hull(start)?;
    let (length, width) = hull.dimensions();
    let v = planning::dynamic::course_to_unit(course_deg) * speed_mps;
    // the line as a tracker's path: a sample a second, rebuilt as the flight outruns it
    let line = |from: f64| -> Vec<(f64, Vector2<f64>, Vector2<f64>)> {
        (0..=120).map(|k| from + k as f64).map(|t| (t, start.position + v * t, v)).collect()
    };
    let mut path: Vec<_> = line(0.0);
    let targets: &[Target] = &problem.targets;
    let radii: Vec<f64> = targets.iter().map(|t| dynamic.safe_radius(t)).collect();
    let (mut ratio, mut gap) = (f64::INFINITY, f64::INFINITY);
    let mut range: Vec<f64> = vec![f64::INFINITY; targets.len()];
    let steps = (MAX_S / DT_S).round() as usize;
    for step in 0..=steps {
        let t = step as f64 * DT_S;
        let own = hull.state();
        let (l2, w2) = (length / 2.0, width / 2.0);
        let own_rect = rectangle(own.position, own.heading, l2, l2, w2, w2);
        let mut opening = true;
        for (k, tg) in targets.iter().enumerate() {
            let now = Target { position: tg.position_at(t), ..*tg };
            let d = (now.position - own.position).norm();
            ratio = ratio.min(d / radii[k]);
            gap = gap.min(distance(&own_rect, &target_rectangle(&now)));
            opening &= d > range[k];
            range[k] = d;
        }
        if t >= SETTLE_S && opening {
            break;
        }
        if t + 60.0 > path[path.len() - 1].0 {
            path = line(t.floor());
        }
        hull.step(Some(&path), t, DT_S);
    }
    Some(Escape { course_deg, speed_mps, min_separation_over_r: ratio, min_hull_gap_m: gap })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    use nalgebra::Vector4;
    use planning::dynamic::TargetSize;
    use planning::map::OccupancyGrid;
    use planning::sdf::SignedDistanceField;

    fn problem(targets: Vec<Target>) -> Problem {
        let grid = OccupancyGrid::from_shapes(Vector2::new(-500.0, -500.0), 10.0, 100, 100, &[]).unwrap();
        Problem {
            sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
            body: Default::default(),
            start: Vector4::new(0.0, 0.0, 0.0, 1.9),
            goal: Vector4::new(0.0, 290.0, 0.0, 1.9),
            targets,
        }
    }

    fn overtaking() -> Target {
        // a 4 m/s boat 60 m astern on our own track: standing on, it runs us down in 29 s
        Target {
            position: Vector2::new(0.0, -60.0),
            speed_mps: 4.0,
            course_deg: 0.0,
            size: TargetSize::LengthWidth { length: 3.0, width: 1.0 },
        }
    }

    #[test]
    fn no_hull_or_no_target_has_no_escape() {
        let wamv = OwnModel::ThreeDof(Default::default(), Default::default());
        assert_eq!(best_escape(&problem(vec![overtaking()]), &Default::default(), &OwnModel::Perfect), None);
        assert_eq!(best_escape(&problem(vec![]), &Default::default(), &wamv), None);
    }

    #[test]
    fn the_escape_turns_off_the_track_of_a_boat_running_us_down_and_beats_standing_on() {
        let dynamic = DynamicModel::default();
        let p = problem(vec![overtaking()]);
        // the WAM-V cannot outrun it (the kinematic model's 15 m/s could)
        let wamv = OwnModel::ThreeDof(Default::default(), Default::default());
        let start = ShipState::new(Vector2::zeros(), Vector2::new(0.0, 1.9));
        let stand_on = fly(&p, &dynamic, &wamv, start, 0.0, 1.9).unwrap();
        assert!(stand_on.min_hull_gap_m <= 0.0, "standing on is run down: {stand_on:?}");
        let e = best_escape(&p, &dynamic, &wamv).unwrap();
        assert!(e.min_separation_over_r >= 1.0 && e.min_hull_gap_m > 0.0, "{e:?}");
        // off the boat's track: no course within 30 degrees of ours or of the reverse
        let off = (e.course_deg.rem_euclid(180.0) - 90.0).abs();
        assert!(off < 60.0, "{e:?}");
    }
}
