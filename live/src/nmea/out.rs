//! The sentences the planner sends (the autopilot's orders, the plan as a route) and those a
//! boat's GNSS compass sends (the companion boat's fix), with how a boat hears an order.

use nalgebra::Vector2;
use sim::ais::LocalFrame;
use sim::ais::nmea::checked_body;

use super::{KNOT_MPS, Sentence, field, number};

/// `ddmm.mmmm,H` of signed degrees (`hemis`: positive, negative).
fn dm(deg: f64, width: usize, hemis: (&str, &str)) -> (String, &'static str) {
    let a = deg.abs();
    let d = a.floor();
    let m = (a - d) * 60.0;
    let h = if deg < 0.0 { hemis.1 } else { hemis.0 };
    let h: &'static str = match h {
        "N" => "N",
        "S" => "S",
        "E" => "E",
        _ => "W",
    };
    (format!("{:0width$}{:07.4}", d as u32, m, width = width), h)
}

/// The bearing from `a` to `b`, degrees clockwise from north.
fn bearing(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let d = b - a;
    d.x.atan2(d.y).to_degrees().rem_euclid(360.0)
}

/// What the planner tells the boat.
#[derive(Debug, Clone, PartialEq)]
pub enum Order {
    /// Steer this heading at this speed: `HSC` (heading, true) — the speed has no standard
    /// sentence and goes as `$PDGPS,<knots>,N,<m/s>,M` beside it.
    HeadingSpeed {
        /// Heading to steer, degrees true.
        heading_deg: f64,
        /// Speed through the water to hold, m/s.
        speed_mps: f64,
    },
    /// Follow the leg `from → to` (local metres; `to` named `to_id`) from `own`: `XTE`, `APB`
    /// and `RMB` with the cross-track error, bearings, range and arrival (`arrival_m`).
    Leg {
        /// The own ship's position.
        own: Vector2<f64>,
        /// The leg's start.
        from: Vector2<f64>,
        /// The leg's end.
        to: Vector2<f64>,
        /// The end's waypoint name.
        to_id: String,
        /// The arrival circle's radius, metres.
        arrival_m: f64,
        /// The local frame's datum (for the end's latitude and longitude).
        frame: LocalFrame,
    },
    /// The plan as a route for a chart plotter: one `WPL` per point (`P000`, `P001`, …) and the
    /// `RTE` sentences listing them (at most 8 names per sentence).
    Route {
        /// The route's name.
        id: String,
        /// The points, local metres.
        points: Vec<Vector2<f64>>,
        /// The local frame's datum.
        frame: LocalFrame,
    },
}

impl Order {
    /// The sentences of this order from `talker` (`GP`, `EC`, ...).
    pub fn sentences(&self, talker: &str) -> Vec<String> {
        match self {
            Order::HeadingSpeed { heading_deg, speed_mps } => {
                let h = format!("{:.1}", heading_deg.rem_euclid(360.0));
                let kn = format!("{:.2}", speed_mps / KNOT_MPS);
                let ms = format!("{speed_mps:.2}");
                vec![
                    Sentence::new(talker, "HSC", &[&h, "T", "", "M"]).to_string(),
                    Sentence::new("", "PDGPS", &[&kn, "N", &ms, "M"]).to_string(),
                ]
            }
            Order::Leg { own, from, to, to_id, arrival_m, frame } => {
                leg_sentences(talker, *own, *from, *to, to_id, *arrival_m, frame)
            }
            Order::Route { id, points, frame } => {
                let names: Vec<String> = (0..points.len()).map(|i| format!("P{i:03}")).collect();
                let mut out: Vec<String> = points
                    .iter()
                    .zip(&names)
                    .map(|(p, n)| {
                        let (lat, lon) = frame.to_geodetic(*p);
                        let ((la, lh), (lo, oh)) = (dm(lat, 2, ("N", "S")), dm(lon, 3, ("E", "W")));
                        Sentence::new(talker, "WPL", &[&la, lh, &lo, oh, n]).to_string()
                    })
                    .collect();
                let chunks: Vec<&[String]> = names.chunks(8).collect();
                for (k, c) in chunks.iter().enumerate() {
                    let (total, index) = (chunks.len().to_string(), (k + 1).to_string());
                    let mut fields: Vec<&str> = vec![&total, &index, "c", id];
                    fields.extend(c.iter().map(String::as_str));
                    out.push(Sentence::new(talker, "RTE", &fields).to_string());
                }
                out
            }
        }
    }
}

fn leg_sentences(
    talker: &str,
    own: Vector2<f64>,
    from: Vector2<f64>,
    to: Vector2<f64>,
    to_id: &str,
    arrival_m: f64,
    frame: &LocalFrame,
) -> Vec<String> {
    let leg = to - from;
    let along = leg.norm().max(1e-9);
    let u = leg / along;
    // signed cross-track: positive when the ship is right of the leg (steer left)
    let xte_m = (own - from).perp(&u);
    let steer = if xte_m > 0.0 { "L" } else { "R" };
    let xte_nm = format!("{:.3}", xte_m.abs() / 1852.0);
    let range_m = (to - own).norm();
    let arrived = if range_m <= arrival_m { "A" } else { "V" };
    let passed = if (own - to).dot(&u) > 0.0 { "A" } else { "V" };
    let (b_leg, b_now) = (format!("{:.1}", bearing(from, to)), format!("{:.1}", bearing(own, to)));
    let (lat, lon) = frame.to_geodetic(to);
    let ((la, lh), (lo, oh)) = (dm(lat, 2, ("N", "S")), dm(lon, 3, ("E", "W")));
    let range_nm = format!("{:.3}", range_m / 1852.0);
    vec![
        Sentence::new(talker, "XTE", &["A", "A", &xte_nm, steer, "N", "A"]).to_string(),
        Sentence::new(
            talker,
            "APB",
            &["A", "A", &xte_nm, steer, "N", arrived, passed, &b_leg, "T", to_id, &b_now, "T", &b_now, "T", "A"],
        )
        .to_string(),
        Sentence::new(
            talker,
            "RMB",
            &["A", &xte_nm, steer, "", to_id, &la, lh, &lo, oh, &range_nm, &b_now, "", arrived, "A"],
        )
        .to_string(),
    ]
}

/// `ddmm.mmmmmm` of the degrees' magnitude, six decimals of minutes (0.2 mm: a simulated boat's fix is
/// not quantised).
fn dm6(deg: f64, width: usize) -> String {
    let a = deg.abs();
    let (mut d, mut m) = (a.floor(), (a - a.floor()) * 60.0);
    if (m * 1e6).round() >= 60e6 {
        (d, m) = (d + 1.0, 0.0);
    }
    format!("{:0width$}{:09.6}", d as u32, m, width = width)
}

/// The sentences a boat's GNSS compass sends for a fix at `position` (local metres) moving at
/// `velocity` (m/s east, north) on `heading_deg` turning at `rate_dps`, at `utc_s` seconds of the
/// day: `RMC` (position, speed and course over ground), `HDT` (heading) and `ROT` (rate of turn).
///
/// ```
/// use live::nmea::{OwnShipFix, fix_sentences};
/// use nalgebra::Vector2;
/// let frame = sim::ais::LocalFrame::new(50.0, -4.0);
/// let lines = fix_sentences("GP", Vector2::new(120.0, -40.0), Vector2::new(1.0, 2.0), 30.0, 0.5, &frame, 3600.0);
/// let mut fix = OwnShipFix::new(frame);
/// for l in &lines { fix.push(l, 0.0)?; }
/// let s = fix.state(0.0).expect("a fix");
/// assert!((s.position - Vector2::new(120.0, -40.0)).norm() < 0.01);
/// assert_eq!((s.heading_deg, s.rate_of_turn_dps), (Some(30.0), Some(0.5)));
/// # Ok::<(), live::nmea::Rejected>(())
/// ```
pub fn fix_sentences(
    talker: &str,
    position: Vector2<f64>,
    velocity: Vector2<f64>,
    heading_deg: f64,
    rate_dps: f64,
    frame: &LocalFrame,
    utc_s: f64,
) -> Vec<String> {
    let (lat, lon) = frame.to_geodetic(position);
    let day = utc_s.rem_euclid(86_400.0);
    let (h, m, s) = ((day / 3600.0).floor(), ((day % 3600.0) / 60.0).floor(), day % 60.0);
    let time = format!("{:02}{:02}{:05.2}", h as u32, m as u32, s);
    let (la, lo) = (dm6(lat, 2), dm6(lon, 3));
    let (ns, ew) = (if lat < 0.0 { "S" } else { "N" }, if lon < 0.0 { "W" } else { "E" });
    let sog = format!("{:.3}", velocity.norm() / KNOT_MPS);
    let cog = format!("{:.2}", bearing(Vector2::zeros(), velocity));
    let hdg = format!("{:.2}", heading_deg.rem_euclid(360.0));
    let rot = format!("{:.2}", rate_dps * 60.0);
    vec![
        Sentence::new(talker, "RMC", &[&time, "A", &la, ns, &lo, ew, &sog, &cog, "241226", "", "", "A"]).to_string(),
        Sentence::new(talker, "HDT", &[&hdg, "T"]).to_string(),
        Sentence::new(talker, "ROT", &[&rot, "A"]).to_string(),
    ]
}

/// An autopilot order as a boat hears it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Heard {
    /// `HSC`: the heading to steer, degrees true.
    Heading(f64),
    /// `$PDGPS`: the speed to hold, m/s.
    Speed(f64),
}

/// The order in `line`, if it is a checksummed `HSC` or `$PDGPS` sentence with its fields in range.
///
/// ```
/// use live::nmea::{Heard, Order, heard_order};
/// let lines = Order::HeadingSpeed { heading_deg: 95.0, speed_mps: 4.0 }.sentences("EC");
/// assert_eq!(heard_order(&lines[0]), Some(Heard::Heading(95.0)));
/// assert_eq!(heard_order(&lines[1]), Some(Heard::Speed(4.0)));
/// assert_eq!(heard_order("$ECHSC,95.0,T,,M*00"), None); // checksum
/// ```
pub fn heard_order(line: &str) -> Option<Heard> {
    let body = checked_body(line).ok()?;
    let f: Vec<&str> = body.split(',').collect();
    match f[0] {
        "PDGPS" => number("PDGPS", &f, 3, (0.0, 100.0), "m/s").ok().map(Heard::Speed),
        name if name.get(2..) == Some("HSC") && field(&f, 2) == "T" => {
            number("HSC", &f, 1, (0.0, 360.0), "degrees").ok().map(Heard::Heading)
        }
        _ => None,
    }
}
