//! Hull-to-hull distance: each vessel as the rectangle of its length and width about its reference
//! point, turned to its heading (the own ship) or its course over ground (a target, whose heading
//! AIS may not give); the distance between two such rectangles is zero when they overlap.

use nalgebra::Vector2;
use planning::dynamic::{Target, TargetSize, course_to_unit};

/// The corners of a hull rectangle: `forward` and `aft` metres along `heading` (radians clockwise
/// from north) from `reference`, `port` and `starboard` across it.
///
/// ```
/// use nalgebra::Vector2;
/// let r = sim::contact::rectangle(Vector2::zeros(), 0.0, 4.0, 2.0, 1.0, 1.0);
/// assert!(r.iter().any(|c| (c - Vector2::new(1.0, 4.0)).norm() < 1e-12)); // bow, starboard
/// ```
pub fn rectangle(
    reference: Vector2<f64>,
    heading: f64,
    forward: f64,
    aft: f64,
    port: f64,
    starboard: f64,
) -> [Vector2<f64>; 4] {
    let u = Vector2::new(heading.sin(), heading.cos()); // forward
    let w = Vector2::new(u.y, -u.x); // to starboard
    [
        reference + u * forward + w * starboard,
        reference + u * forward - w * port,
        reference - u * aft - w * port,
        reference - u * aft + w * starboard,
    ]
}

/// A target's rectangle: AIS `A`–`D` about its reported position, or its length and width about
/// its centre, along its course.
pub fn target_rectangle(t: &Target) -> [Vector2<f64>; 4] {
    let c = course_to_unit(t.course_deg);
    let heading = c.x.atan2(c.y);
    match t.size {
        TargetSize::Ais { a, b, c, d } => rectangle(t.position, heading, a, b, c, d),
        TargetSize::LengthWidth { length, width } => {
            rectangle(t.position, heading, length / 2.0, length / 2.0, width / 2.0, width / 2.0)
        }
    }
}

fn segment_distance(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let f = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * f - p).norm()
}

/// Whether the axis `n` separates the two convex polygons.
fn separates(a: &[Vector2<f64>; 4], b: &[Vector2<f64>; 4], n: Vector2<f64>) -> bool {
    let span = |q: &[Vector2<f64>; 4]| {
        q.iter().map(|p| p.dot(&n)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let ((a0, a1), (b0, b1)) = (span(a), span(b));
    a1 < b0 || b1 < a0
}

/// The distance between two rectangles (corners in order), zero when they overlap.
///
/// ```
/// use nalgebra::Vector2;
/// use sim::contact::{distance, rectangle};
/// let a = rectangle(Vector2::zeros(), 0.0, 2.0, 2.0, 1.0, 1.0);
/// let b = rectangle(Vector2::new(5.0, 0.0), 0.0, 2.0, 2.0, 1.0, 1.0);
/// assert!((distance(&a, &b) - 3.0).abs() < 1e-12);
/// let c = rectangle(Vector2::new(1.5, 0.0), std::f64::consts::FRAC_PI_4, 2.0, 2.0, 1.0, 1.0);
/// assert_eq!(distance(&a, &c), 0.0);
/// ```
pub fn distance(a: &[Vector2<f64>; 4], b: &[Vector2<f64>; 4]) -> f64 {
    let edges = |q: &[Vector2<f64>; 4]| (0..4).map(|i| (q[i], q[(i + 1) % 4])).collect::<Vec<_>>();
    let normals = edges(a).into_iter().chain(edges(b)).map(|(p, q)| Vector2::new(q.y - p.y, p.x - q.x));
    let apart = normals.clone().any(|n| n.norm_squared() > 0.0 && separates(a, b, n));
    if !apart {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (p, q) in edges(b) {
        for c in a {
            best = best.min(segment_distance(*c, p, q));
        }
    }
    for (p, q) in edges(a) {
        for c in b {
            best = best.min(segment_distance(*c, p, q));
        }
    }
    best
}
