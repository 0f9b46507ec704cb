//! NMEA 0183 for a boat's own instruments and autopilot: the own ship's fix from `RMC`, `GGA`,
//! `VTG`, `HDT` and `ROT` ([`OwnShipFix`]), and the sentences the planner sends out ([`Order`]):
//! `HSC` (heading to steer), `APB`/`RMB`/`XTE` (a route follower's leg), `RTE` + `WPL` (the plan as
//! a route for a chart plotter). Every sentence is checksummed; every line refused is counted with
//! its reason ([`FixStats`]), never fatal.
//!
//! Positions are in the local frame of a [`LocalFrame`] (x east, y north, metres); courses and
//! headings in degrees clockwise from north; speeds in m/s (knots on the wire).

use nalgebra::Vector2;
use sim::ais::LocalFrame;
use sim::ais::nmea::{Bad, checked_body};

/// Metres per second in a knot.
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// Fastest own-ship speed a fix may imply over the last one (50 kn): a fix further away is a jump,
/// held back until a second fix confirms it.
pub const MAX_PLAUSIBLE_MPS: f64 = 50.0 * KNOT_MPS;

/// Why a line gave no own-ship information.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejected {
    /// Not of the form `$data*hh`.
    #[error("not an NMEA sentence")]
    Malformed,
    /// The checksum does not match.
    #[error("checksum mismatch")]
    Checksum,
    /// A sentence this fix does not read (AIS, or another instrument's).
    #[error("{0} sentences carry no own-ship fix")]
    Ignored(String),
    /// The receiver says it has no fix (`RMC` status `V`, `GGA` quality 0, `ROT` status `V`).
    #[error("{0}: the receiver reports no valid fix")]
    NoFix(String),
    /// A field is missing or outside its range.
    #[error("{sentence} field {field}: '{value}' is not {allowed}")]
    Invalid {
        /// The sentence's formatter (`RMC`).
        sentence: String,
        /// 1-based field number.
        field: usize,
        /// What it held.
        value: String,
        /// What it may hold.
        allowed: &'static str,
    },
    /// The position is further from the last one than the ship could have gone.
    #[error("the fix jumped {metres:.0} m in {seconds:.1} s (faster than {max_kn:.0} kn): held until confirmed")]
    Jump {
        /// How far.
        metres: f64,
        /// In how long.
        seconds: f64,
        /// The plausibility limit, knots.
        max_kn: f64,
    },
}

/// A sentence to send: talker, formatter and fields; `Display` writes it with its checksum.
#[derive(Debug, Clone, PartialEq)]
pub struct Sentence {
    address: String,
    fields: Vec<String>,
}

impl Sentence {
    /// `$` + talker + formatter + fields.
    pub fn new(talker: &str, formatter: &str, fields: &[&str]) -> Sentence {
        Sentence { address: format!("{talker}{formatter}"), fields: fields.iter().map(|f| f.to_string()).collect() }
    }
}

impl std::fmt::Display for Sentence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let data = std::iter::once(self.address.as_str())
            .chain(self.fields.iter().map(String::as_str))
            .collect::<Vec<_>>()
            .join(",");
        write!(f, "${data}*{:02X}", checksum(&data))
    }
}

/// The XOR of the bytes between `$` and `*`.
pub fn checksum(data: &str) -> u8 {
    data.bytes().fold(0, |a, b| a ^ b)
}

/// What [`OwnShipFix`] has read, by outcome.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FixStats {
    /// Sentences that updated the fix.
    pub accepted: usize,
    /// Lines that are not sentences.
    pub malformed: usize,
    /// Checksum mismatches.
    pub bad_checksum: usize,
    /// Sentences of other kinds.
    pub ignored: usize,
    /// "No fix" reports.
    pub no_fix: usize,
    /// Fields out of range.
    pub invalid: usize,
    /// Positions held back as jumps.
    pub jumps: usize,
}

/// The own ship as the instruments report it, dead-reckoned to a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShipState {
    /// Position in the local frame, metres.
    pub position: Vector2<f64>,
    /// Velocity over ground, m/s (east, north).
    pub velocity: Vector2<f64>,
    /// Speed over ground, m/s.
    pub speed_mps: f64,
    /// Course over ground, degrees.
    pub course_deg: f64,
    /// Heading (`HDT`), degrees, when one was heard within [`HEADING_TIMEOUT_S`].
    pub heading_deg: Option<f64>,
    /// Rate of turn (`ROT`), degrees per second, when heard within [`HEADING_TIMEOUT_S`].
    pub rate_of_turn_dps: Option<f64>,
    /// Seconds since the last position.
    pub age_s: f64,
}

/// A heading or rate of turn older than this is not reported, seconds.
pub const HEADING_TIMEOUT_S: f64 = 5.0;

/// The own ship's fix fused from GNSS and compass sentences.
#[derive(Debug, Clone)]
pub struct OwnShipFix {
    frame: LocalFrame,
    position: Option<(Vector2<f64>, f64)>,
    pending_jump: Option<(Vector2<f64>, f64)>,
    sog_mps: f64,
    cog_deg: f64,
    heading: Option<(f64, f64)>,
    rot: Option<(f64, f64)>,
    stats: FixStats,
}

fn field<'a>(f: &[&'a str], i: usize) -> &'a str {
    f.get(i).copied().unwrap_or("")
}

fn number(sentence: &str, f: &[&str], i: usize, range: (f64, f64), allowed: &'static str) -> Result<f64, Rejected> {
    let s = field(f, i);
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= range.0 && v <= range.1 => Ok(v),
        _ => Err(Rejected::Invalid { sentence: sentence.into(), field: i, value: s.into(), allowed }),
    }
}

/// `ddmm.mmmm` (or `dddmm.mmmm`) with its hemisphere, as signed degrees.
fn angle(sentence: &str, f: &[&str], i: usize, max_deg: f64, negative: &str) -> Result<f64, Rejected> {
    let raw = number(sentence, f, i, (0.0, max_deg * 100.0), "degrees and minutes (ddmm.mmm)")?;
    let (deg, min) = ((raw / 100.0).floor(), raw % 100.0);
    if min >= 60.0 || deg + min / 60.0 > max_deg {
        return Err(Rejected::Invalid {
            sentence: sentence.into(),
            field: i,
            value: field(f, i).into(),
            allowed: "degrees and minutes (ddmm.mmm)",
        });
    }
    let hemi = field(f, i + 1);
    let sign = match hemi {
        h if h == negative => -1.0,
        "N" | "E" => 1.0,
        _ => {
            return Err(Rejected::Invalid {
                sentence: sentence.into(),
                field: i + 1,
                value: hemi.into(),
                allowed: "a hemisphere (N/S, E/W)",
            });
        }
    };
    Ok(sign * (deg + min / 60.0))
}

impl OwnShipFix {
    /// No fix yet, in `frame`.
    pub fn new(frame: LocalFrame) -> OwnShipFix {
        OwnShipFix {
            frame,
            position: None,
            pending_jump: None,
            sog_mps: 0.0,
            cog_deg: 0.0,
            heading: None,
            rot: None,
            stats: FixStats::default(),
        }
    }

    /// Reads one line received at `now_s` (seconds on the process's clock); the error says why it
    /// gave nothing (and is counted in [`stats`](Self::stats)).
    pub fn push(&mut self, line: &str, now_s: f64) -> Result<(), Rejected> {
        let r = self.read(line, now_s);
        self.count(&r);
        r
    }

    /// Takes a fix already decoded (gpsd's `TPV`): latitude and longitude in degrees, speed over
    /// ground in m/s and course over ground in degrees where known, heard at `now_s`; checked
    /// and counted as a sentence's.
    pub fn push_fix(
        &mut self,
        lat_deg: f64,
        lon_deg: f64,
        sog_mps: Option<f64>,
        cog_deg: Option<f64>,
        now_s: f64,
    ) -> Result<(), Rejected> {
        let r = self.read_fix(lat_deg, lon_deg, sog_mps, cog_deg, now_s);
        self.count(&r);
        r
    }

    fn read_fix(
        &mut self,
        lat_deg: f64,
        lon_deg: f64,
        sog_mps: Option<f64>,
        cog_deg: Option<f64>,
        now_s: f64,
    ) -> Result<(), Rejected> {
        let invalid = |field: usize, v: f64, allowed: &'static str| Rejected::Invalid {
            sentence: "TPV".into(),
            field,
            value: v.to_string(),
            allowed,
        };
        if !(-90.0..=90.0).contains(&lat_deg) {
            return Err(invalid(1, lat_deg, "a latitude in [-90, 90]"));
        }
        if !(-180.0..=180.0).contains(&lon_deg) {
            return Err(invalid(2, lon_deg, "a longitude in [-180, 180]"));
        }
        if let Some(v) = sog_mps.filter(|v| !(0.0..=500.0).contains(v)) {
            return Err(invalid(3, v, "a speed in [0, 500] m/s"));
        }
        if let Some(c) = cog_deg.filter(|c| !(0.0..=360.0).contains(c)) {
            return Err(invalid(4, c, "a course in [0, 360]"));
        }
        self.position_at(self.frame.to_local(lat_deg, lon_deg), now_s)?;
        if let Some(v) = sog_mps {
            self.sog_mps = v;
        }
        if let Some(c) = cog_deg {
            self.cog_deg = c;
        }
        Ok(())
    }

    /// Takes a compass heading already decoded (gpsd's `ATT`), degrees, heard at `now_s`.
    pub fn push_heading(&mut self, heading_deg: f64, now_s: f64) -> Result<(), Rejected> {
        let r = if (0.0..=360.0).contains(&heading_deg) {
            self.heading = Some((heading_deg, now_s));
            Ok(())
        } else {
            Err(Rejected::Invalid {
                sentence: "ATT".into(),
                field: 1,
                value: heading_deg.to_string(),
                allowed: "a heading in [0, 360]",
            })
        };
        self.count(&r);
        r
    }

    fn count(&mut self, r: &Result<(), Rejected>) {
        let s = &mut self.stats;
        match r {
            Ok(()) => s.accepted += 1,
            Err(Rejected::Malformed) => s.malformed += 1,
            Err(Rejected::Checksum) => s.bad_checksum += 1,
            Err(Rejected::Ignored(_)) => s.ignored += 1,
            Err(Rejected::NoFix(_)) => s.no_fix += 1,
            Err(Rejected::Invalid { .. }) => s.invalid += 1,
            Err(Rejected::Jump { .. }) => s.jumps += 1,
        }
    }

    fn read(&mut self, line: &str, now_s: f64) -> Result<(), Rejected> {
        let body = checked_body(line).map_err(|b| match b {
            Bad::Malformed => Rejected::Malformed,
            Bad::Checksum => Rejected::Checksum,
        })?;
        if line.trim_start().starts_with('!') {
            return Err(Rejected::Ignored("AIS".into()));
        }
        let f: Vec<&str> = body.split(',').collect();
        let name = f[0];
        let formatter = name.get(2..).unwrap_or("");
        match formatter {
            "RMC" => {
                if field(&f, 2) != "A" {
                    return Err(Rejected::NoFix("RMC".into()));
                }
                let lat = angle("RMC", &f, 3, 90.0, "S")?;
                let lon = angle("RMC", &f, 5, 180.0, "W")?;
                let sog = number("RMC", &f, 7, (0.0, 1000.0), "a speed in knots")?;
                let cog = if field(&f, 8).is_empty() {
                    self.cog_deg
                } else {
                    number("RMC", &f, 8, (0.0, 360.0), "a course in degrees")?
                };
                self.position_at(self.frame.to_local(lat, lon), now_s)?;
                self.sog_mps = sog * KNOT_MPS;
                self.cog_deg = cog;
            }
            "GGA" => {
                if field(&f, 6) == "0" || field(&f, 6).is_empty() {
                    return Err(Rejected::NoFix("GGA".into()));
                }
                let lat = angle("GGA", &f, 2, 90.0, "S")?;
                let lon = angle("GGA", &f, 4, 180.0, "W")?;
                self.position_at(self.frame.to_local(lat, lon), now_s)?;
            }
            "VTG" => {
                let cog = number("VTG", &f, 1, (0.0, 360.0), "a course in degrees")?;
                let sog = number("VTG", &f, 5, (0.0, 1000.0), "a speed in knots")?;
                self.cog_deg = cog;
                self.sog_mps = sog * KNOT_MPS;
            }
            "HDT" => {
                let h = number("HDT", &f, 1, (0.0, 360.0), "a heading in degrees")?;
                self.heading = Some((h, now_s));
            }
            "ROT" => {
                if field(&f, 2) != "A" {
                    return Err(Rejected::NoFix("ROT".into()));
                }
                let r = number("ROT", &f, 1, (-3600.0, 3600.0), "a rate of turn in degrees per minute")?;
                self.rot = Some((r / 60.0, now_s));
            }
            other => return Err(Rejected::Ignored(other.to_string())),
        }
        Ok(())
    }

    /// Takes a position unless it jumped; a jump is taken when the next fix agrees with it.
    fn position_at(&mut self, p: Vector2<f64>, now_s: f64) -> Result<(), Rejected> {
        let plausible = |from: (Vector2<f64>, f64)| {
            let dt = (now_s - from.1).max(0.1);
            ((p - from.0).norm(), dt, (p - from.0).norm() <= MAX_PLAUSIBLE_MPS * dt + 20.0)
        };
        if let Some(last) = self.position {
            let (metres, seconds, ok) = plausible(last);
            let confirmed = self.pending_jump.is_some_and(|j| plausible(j).2);
            if !ok && !confirmed {
                self.pending_jump = Some((p, now_s));
                return Err(Rejected::Jump { metres, seconds, max_kn: MAX_PLAUSIBLE_MPS / KNOT_MPS });
            }
        }
        self.pending_jump = None;
        self.position = Some((p, now_s));
        Ok(())
    }

    /// The own ship dead-reckoned to `now_s` along its course and speed; `None` before a fix.
    pub fn state(&self, now_s: f64) -> Option<OwnShipState> {
        let (p, t) = self.position?;
        let c = self.cog_deg.to_radians();
        let velocity = Vector2::new(c.sin(), c.cos()) * self.sog_mps;
        let age_s = (now_s - t).max(0.0);
        let fresh = |x: Option<(f64, f64)>| x.filter(|(_, at)| now_s - at <= HEADING_TIMEOUT_S).map(|(v, _)| v);
        Some(OwnShipState {
            position: p + velocity * age_s,
            velocity,
            speed_mps: self.sog_mps,
            course_deg: self.cog_deg,
            heading_deg: fresh(self.heading),
            rate_of_turn_dps: fresh(self.rot),
            age_s,
        })
    }

    /// When the last position was taken, seconds on the caller's clock (`None` before one).
    pub fn fixed_at(&self) -> Option<f64> {
        self.position.map(|p| p.1)
    }

    /// What has been read.
    pub fn stats(&self) -> FixStats {
        self.stats
    }
}

mod out;
pub use out::{Heard, Order, fix_sentences, heard_order};
