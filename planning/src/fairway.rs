//! Fairways of a chart: narrow channels (COLREG rule 9), the traffic lanes and separation zones of a
//! traffic separation scheme (rule 10), each a strip of a given width about a centreline polyline.
//! This module holds their geometry; the rules' factors and their judge are `colregs::fairway`.
//!
//! A point's [`Station`] on a fairway is its nearest point on the centreline: the distance along it,
//! the signed offset across it (positive to the right of the centreline's direction, which for a
//! traffic lane is the direction of the traffic flow), the local direction, and whether the point
//! lies inside the strip (within half the width, and not beyond either end).
//!
//! ```
//! use nalgebra::Vector2;
//! use planning::fairway::{Fairway, FairwayKind};
//! // a channel 200 m wide running north along x = 0
//! let ch = Fairway::new(FairwayKind::NarrowChannel, vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 1000.0)], 200.0)?;
//! let st = ch.station(Vector2::new(60.0, 400.0));
//! assert!(st.inside && (st.offset_m - 60.0).abs() < 1e-12 && (st.along_m - 400.0).abs() < 1e-12);
//! assert!(!ch.station(Vector2::new(150.0, 400.0)).inside && !ch.station(Vector2::new(0.0, 1100.0)).inside);
//! # Ok::<(), planning::Error>(())
//! ```

use nalgebra::Vector2;

use crate::{Error, ranges};

/// What a fairway is, and so which rule applies in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FairwayKind {
    /// A narrow channel or fairway, both ways (rule 9: keep to its starboard side).
    NarrowChannel,
    /// A traffic lane of a separation scheme, one way: the centreline's direction is the traffic
    /// flow (rule 10(b): proceed in the general direction of the flow, cross at right angles).
    TrafficLane,
    /// A separation zone between two lanes (rule 10(e): do not enter it except to cross).
    SeparationZone,
}

impl FairwayKind {
    /// The name scenario files use: `narrow_channel`, `traffic_lane`, `separation_zone`.
    pub fn name(self) -> &'static str {
        match self {
            FairwayKind::NarrowChannel => "narrow_channel",
            FairwayKind::TrafficLane => "traffic_lane",
            FairwayKind::SeparationZone => "separation_zone",
        }
    }

    /// The kind of a scenario file's name.
    pub fn from_name(name: &str) -> Option<FairwayKind> {
        [FairwayKind::NarrowChannel, FairwayKind::TrafficLane, FairwayKind::SeparationZone]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

/// A fairway: a strip of `width_m` about a centreline (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Fairway {
    name: Option<String>,
    kind: FairwayKind,
    centreline: Vec<Vector2<f64>>,
    width_m: f64,
    /// Distance along the centreline at each vertex, metres.
    at_vertex: Vec<f64>,
}

/// Where a point lies on a [`Fairway`] (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Distance along the centreline of the nearest point, metres.
    pub along_m: f64,
    /// Signed distance across: positive to the right of the centreline's direction, metres.
    pub offset_m: f64,
    /// The centreline's unit direction there.
    pub direction: Vector2<f64>,
    /// The gradient of `offset_m` in the point: the right normal beside a segment, the unit vector
    /// from the vertex (signed) where the nearest point is a vertex (outside a bend).
    pub offset_gradient: Vector2<f64>,
    /// The gradient of `along_m` in the point: the direction beside a segment, zero where the
    /// nearest point is an inner vertex.
    pub along_gradient: Vector2<f64>,
    /// Whether the point is in the strip: within half the width, and not beyond an end.
    pub inside: bool,
}

impl Station {
    /// The unit normal to the right of the direction.
    pub fn right(&self) -> Vector2<f64> {
        Vector2::new(self.direction.y, -self.direction.x)
    }
}

impl Fairway {
    /// A fairway of `kind` about `centreline` (at least two points, no two consecutive the same),
    /// `width_m` wide; the error names what is wrong.
    pub fn new(kind: FairwayKind, centreline: Vec<Vector2<f64>>, width_m: f64) -> Result<Fairway, Error> {
        ranges::check("fairway.width_m", width_m, ranges::FAIRWAY_WIDTH_M, "m")?;
        if centreline.len() < 2 {
            return Err(Error::invalid("fairway.centreline", "a centreline needs at least 2 points"));
        }
        let mut at_vertex = vec![0.0];
        for (k, w) in centreline.windows(2).enumerate() {
            for p in w {
                ranges::check("fairway.centreline", p.x, ranges::COORDINATE_M, "m")?;
                ranges::check("fairway.centreline", p.y, ranges::COORDINATE_M, "m")?;
            }
            let len = (w[1] - w[0]).norm();
            if len <= 0.0 {
                return Err(Error::invalid(
                    format!("fairway.centreline[{}]", k + 1),
                    "repeats the point before it: consecutive points must differ",
                ));
            }
            at_vertex.push(at_vertex[k] + len);
        }
        Ok(Fairway { name: None, kind, centreline, width_m, at_vertex })
    }

    /// The fairway with a name (as a chart calls it), for the checker's verdicts.
    pub fn named(self, name: impl Into<String>) -> Fairway {
        Fairway { name: Some(name.into()), ..self }
    }

    /// Its name, if it has one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// What the fairway is.
    pub fn kind(&self) -> FairwayKind {
        self.kind
    }

    /// The centreline's points, metres.
    pub fn centreline(&self) -> &[Vector2<f64>] {
        &self.centreline
    }

    /// The width, metres.
    pub fn width_m(&self) -> f64 {
        self.width_m
    }

    /// The centreline's length, metres.
    pub fn length_m(&self) -> f64 {
        self.at_vertex.last().copied().unwrap_or(0.0)
    }

    /// Where `p` lies on the fairway (module docs): the nearest point of the centreline (ties to
    /// the earlier segment); the offset is the signed distance to it, so it is continuous round a
    /// bend. Beyond an end, along and offset continue the end segment's line.
    pub fn station(&self, p: Vector2<f64>) -> Station {
        let last = self.centreline.len() - 2;
        let mut best = (f64::INFINITY, 0, 0.0);
        for (k, w) in self.centreline.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let d = b - a;
            let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            let dist = (p - (a + d * t)).norm_squared();
            if dist < best.0 {
                best = (dist, k, t);
            }
        }
        let (_, k, t) = best;
        let (a, b) = (self.centreline[k], self.centreline[k + 1]);
        let len = (b - a).norm();
        let direction = (b - a) / len;
        let right = Vector2::new(direction.y, -direction.x);
        let rel = p - a;
        let side = if rel.dot(&right) >= 0.0 { 1.0 } else { -1.0 };
        // beyond an end: the projection falls off the first segment's start or the last one's end
        let before = k == 0 && rel.dot(&direction) < 0.0;
        let after = k == last && rel.dot(&direction) > len;
        let at_vertex = !before && !after && (t <= 0.0 || t >= 1.0);
        let (along_m, offset_m, offset_gradient, along_gradient) = if at_vertex {
            let q = if t <= 0.0 { a } else { b };
            let r = p - q;
            let dist = r.norm();
            let g = if dist > 0.0 { r * (side / dist) } else { right };
            (self.at_vertex[k] + t * len, side * dist, g, Vector2::zeros())
        } else {
            (self.at_vertex[k] + rel.dot(&direction), rel.dot(&right), right, direction)
        };
        let inside = !before && !after && offset_m.abs() <= 0.5 * self.width_m;
        Station { along_m, offset_m, direction, offset_gradient, along_gradient, inside }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bent_channel_has_stations_on_both_legs_and_its_ends() {
        // east 1000 m, then north 1000 m; 100 m wide
        let pts = vec![Vector2::new(0.0, 0.0), Vector2::new(1000.0, 0.0), Vector2::new(1000.0, 1000.0)];
        let f = Fairway::new(FairwayKind::NarrowChannel, pts, 100.0).unwrap();
        assert_eq!(f.length_m(), 2000.0);
        let s = f.station(Vector2::new(500.0, -30.0)); // south of the east-going leg: its right
        assert!(s.inside && (s.offset_m - 30.0).abs() < 1e-12 && (s.along_m - 500.0).abs() < 1e-12);
        let s = f.station(Vector2::new(1020.0, 600.0)); // east of the north-going leg: its right
        assert!(s.inside && (s.offset_m - 20.0).abs() < 1e-12 && (s.along_m - 1600.0).abs() < 1e-12);
        assert!((s.right() - Vector2::new(1.0, 0.0)).norm() < 1e-12);
        assert!(!f.station(Vector2::new(-10.0, 0.0)).inside, "before the start");
        assert!(!f.station(Vector2::new(1000.0, 1010.0)).inside, "beyond the end");
        assert!(!f.station(Vector2::new(500.0, 60.0)).inside, "beyond the side");
        // outside the bend (south-east of its vertex) the offset is the distance to the vertex
        let s = f.station(Vector2::new(1030.0, -40.0));
        assert!((s.offset_m - 50.0).abs() < 1e-12 && (s.along_m - 1000.0).abs() < 1e-12, "{s:?}");
        assert!((s.offset_gradient - Vector2::new(0.6, -0.8)).norm() < 1e-12);
    }

    /// Offset and along are continuous across the bend and their gradients are the derivatives.
    #[test]
    fn stations_are_continuous_with_their_gradients() {
        let pts = vec![Vector2::new(0.0, 0.0), Vector2::new(1000.0, 0.0), Vector2::new(1300.0, 900.0)];
        let f = Fairway::new(FairwayKind::TrafficLane, pts, 400.0).unwrap();
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..2000 {
            let p = Vector2::new(rng.uniform(-100.0, 1500.0), rng.uniform(-300.0, 1000.0));
            let st = f.station(p);
            let h = 1e-5;
            for (axis, e) in [(0, Vector2::new(h, 0.0)), (1, Vector2::new(0.0, h))] {
                let (a, b) = (f.station(p + e), f.station(p - e));
                let d_off = (a.offset_m - b.offset_m) / (2.0 * h);
                let d_along = (a.along_m - b.along_m) / (2.0 * h);
                // away from the ties between two segments (the bend's inner bisector)
                if (a.offset_m - b.offset_m).abs() < 1e-3 && (a.along_m - b.along_m).abs() < 1e-3 {
                    assert!((d_off - st.offset_gradient[axis]).abs() < 1e-4, "{p:?}: {d_off} {st:?}");
                    assert!((d_along - st.along_gradient[axis]).abs() < 1e-4, "{p:?}: {d_along} {st:?}");
                }
            }
        }
    }

    #[test]
    fn bad_fairways_are_named() {
        let e = Fairway::new(FairwayKind::TrafficLane, vec![Vector2::zeros()], 100.0).unwrap_err();
        assert!(e.to_string().contains("at least 2 points"), "{e}");
        let e = Fairway::new(FairwayKind::TrafficLane, vec![Vector2::zeros(), Vector2::zeros()], 100.0);
        assert!(e.unwrap_err().to_string().contains("centreline[1]"));
        let e = Fairway::new(FairwayKind::TrafficLane, vec![Vector2::zeros(), Vector2::new(1.0, 0.0)], f64::NAN);
        assert!(e.unwrap_err().to_string().contains("fairway.width_m"));
        assert_eq!(FairwayKind::from_name("traffic_lane"), Some(FairwayKind::TrafficLane));
        assert_eq!(FairwayKind::from_name("lane"), None);
    }
}
