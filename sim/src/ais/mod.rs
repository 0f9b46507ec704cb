//! AIS ingestion: NMEA 0183 `!AIVDM` / `!AIVDO` sentences to a target table keyed by MMSI, in local
//! east/north metres, as the planner's [`Target`]s.
//!
//! Decoded: position reports of types 1, 2, 3 (class A), 18 and 19 (class B; 19 also carries name and
//! dimensions), static and voyage data of type 5 (two sentences) and class B static data of type 24
//! (parts A and B), after ITU-R M.1371-5 and the field tables of gpsd's "AIVDM/AIVDO protocol
//! decoding". Any other type is counted as unknown and skipped; a sentence that does not parse, has
//! a bad checksum or an armouring character out of range is counted and skipped; nothing panics
//! (property-tested on random bytes).
//!
//! Why not a crate: `ais` 0.12 (the most complete) returns positions as `f32` degrees, which at
//! 122° of longitude keeps about 6e-4 arc minutes where the message holds 1e-4; its fragment
//! reassembly rejects a second part that arrives first; and its unarmouring indexes out of bounds
//! on an empty payload with fill bits. `nmea-parser` 0.11 has no type 19. The bit tables of the
//! seven types we need are short; the NMEA layer, the out-of-order reassembly and the no-panic
//! guarantee are ours.

use std::collections::HashMap;

use nalgebra::Vector2;
use planning::dynamic::{Target, TargetSize};

pub mod nmea;
pub mod recorded;
pub mod replay;

/// The local frame of AIS positions (`planning::geodesy`, shared with the scenarios' latitudes).
pub use planning::geodesy;
pub use planning::geodesy::LocalFrame;

/// One decoded AIS message (the parts the planner uses).
#[derive(Debug, Clone, PartialEq)]
pub enum AisMessage {
    /// Types 1, 2, 3, 18, 19.
    Position(PositionReport),
    /// Types 5, 19, 24 (part A or B).
    Static(StaticReport),
}

/// A position report. `None` where the message says "not available".
#[derive(Debug, Clone, PartialEq)]
pub struct PositionReport {
    /// Message type.
    pub msg_type: u8,
    /// The vessel.
    pub mmsi: u32,
    /// Latitude, degrees north.
    pub lat_deg: Option<f64>,
    /// Longitude, degrees east.
    pub lon_deg: Option<f64>,
    /// Raw latitude, 1/10000 arc minutes.
    pub lat_raw: i32,
    /// Raw longitude, 1/10000 arc minutes.
    pub lon_raw: i32,
    /// Speed over ground, knots.
    pub sog_knots: Option<f64>,
    /// Course over ground, degrees true.
    pub cog_deg: Option<f64>,
    /// True heading, degrees.
    pub heading_deg: Option<u16>,
    /// UTC second of the report.
    pub second: u8,
    /// Navigational status (class A; 15 = not defined).
    pub status: Option<u8>,
    /// Position accuracy flag (true: better than 10 m).
    pub accuracy: bool,
}

/// Static data: name, dimensions, call sign.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticReport {
    /// Message type.
    pub msg_type: u8,
    /// The vessel.
    pub mmsi: u32,
    /// Name, trailing `@` and spaces removed.
    pub name: Option<String>,
    /// Call sign.
    pub callsign: Option<String>,
    /// Ship and cargo type.
    pub ship_type: Option<u8>,
    /// AIS dimensions A (to bow), B (to stern), C (to port), D (to starboard), metres.
    pub dimensions: Option<[u16; 4]>,
    /// Draught, metres (type 5).
    pub draught_m: Option<f64>,
    /// Destination (type 5).
    pub destination: Option<String>,
    /// IMO number (type 5).
    pub imo: Option<u32>,
    /// Type 24 part number (0 = A, 1 = B).
    pub part: Option<u8>,
}

/// What the decoder has seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AisStats {
    /// Lines offered.
    pub lines: usize,
    /// Messages decoded.
    pub decoded: usize,
    /// Lines that are neither a well-formed VDM/VDO sentence (fields, numbers, armouring) nor
    /// another NMEA sentence.
    pub malformed: usize,
    /// Well-formed NMEA sentences that are not AIS (`$GPRMC`, `$GPGGA`, …), checksum correct.
    pub other_nmea: usize,
    /// Lines whose checksum does not match.
    pub bad_checksum: usize,
    /// Messages of a type not decoded here, or too short for their type.
    pub unknown_type: usize,
    /// Multi-sentence messages abandoned incomplete.
    pub dropped_fragments: usize,
    /// Position reports whose latitude or longitude lies outside ±90° / ±180° without being the
    /// "not available" value (91° / 181°): decoded with no position.
    pub bad_position: usize,
}

/// Most partial multi-sentence messages kept at once (older ones are abandoned and counted).
const MAX_PENDING: usize = 16;

/// Decodes a stream of NMEA lines, reassembling multi-sentence messages in any order.
///
/// ```
/// let mut d = sim::ais::AisDecoder::new();
/// let m = d.push_line("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C");
/// let sim::ais::AisMessage::Position(p) = &m[0] else { panic!() };
/// assert_eq!(p.mmsi, 366053209);
/// assert!(d.push_line("!AIVDM,1,1,,B,garbage").is_empty());
/// assert_eq!(d.stats().malformed, 1);
/// ```
#[derive(Debug, Default)]
pub struct AisDecoder {
    pending: Vec<Pending>,
    stats: AisStats,
}

#[derive(Debug)]
struct Pending {
    key: (String, char, u8),
    parts: Vec<Option<(String, u8)>>,
}

impl AisDecoder {
    /// A decoder with nothing pending.
    pub fn new() -> Self {
        Self::default()
    }

    /// The counts so far.
    pub fn stats(&self) -> AisStats {
        self.stats
    }

    /// Offers one line; returns the messages it completes (none for a fragment, a bad line or an
    /// unknown type, which are counted).
    pub fn push_line(&mut self, line: &str) -> Vec<AisMessage> {
        self.stats.lines += 1;
        let s = match Sentence::parse(line) {
            Ok(s) => s,
            Err(LineError::Checksum) => {
                self.stats.bad_checksum += 1;
                return vec![];
            }
            Err(LineError::Malformed) => {
                self.stats.malformed += 1;
                return vec![];
            }
            Err(LineError::OtherNmea) => {
                self.stats.other_nmea += 1;
                return vec![];
            }
        };
        let (payload, fill) = if s.count == 1 {
            (s.payload, s.fill)
        } else {
            match self.reassemble(s) {
                Some(p) => p,
                None => return vec![],
            }
        };
        let Some(bits) = unarmor(&payload, fill) else {
            self.stats.malformed += 1;
            return vec![];
        };
        let out = decode(&bits);
        if out.is_empty() {
            self.stats.unknown_type += 1;
        }
        for m in &out {
            if let AisMessage::Position(p) = m {
                let bad_lat = p.lat_deg.is_none() && p.lat_raw != 91 * 600_000;
                let bad_lon = p.lon_deg.is_none() && p.lon_raw != 181 * 600_000;
                if bad_lat || bad_lon {
                    self.stats.bad_position += 1;
                }
            }
        }
        self.stats.decoded += out.len();
        out
    }

    /// Stores a fragment; returns the whole payload and the last fragment's fill bits when all
    /// parts of its message are in.
    fn reassemble(&mut self, s: Sentence) -> Option<(String, u8)> {
        let key = (s.seq_id.clone(), s.channel, s.count);
        let idx = match self.pending.iter().position(|p| p.key == key) {
            Some(i) => i,
            None => {
                if self.pending.len() >= MAX_PENDING {
                    self.pending.remove(0);
                    self.stats.dropped_fragments += 1;
                }
                self.pending.push(Pending { key, parts: vec![None; s.count as usize] });
                self.pending.len() - 1
            }
        };
        let slot = &mut self.pending[idx].parts[s.number as usize - 1];
        if slot.is_some() {
            // the same part twice: a new message with a reused sequence id; start over
            self.stats.dropped_fragments += 1;
            self.pending[idx].parts.iter_mut().for_each(|p| *p = None);
        }
        self.pending[idx].parts[s.number as usize - 1] = Some((s.payload, s.fill));
        if self.pending[idx].parts.iter().all(Option::is_some) {
            let p = self.pending.remove(idx);
            let mut payload = String::new();
            let mut fill = 0;
            for (text, f) in p.parts.into_iter().flatten() {
                payload.push_str(&text);
                fill = f;
            }
            return Some((payload, fill));
        }
        None
    }
}

enum LineError {
    Malformed,
    Checksum,
    /// A valid NMEA sentence of another kind.
    OtherNmea,
}

struct Sentence {
    count: u8,
    number: u8,
    seq_id: String,
    channel: char,
    payload: String,
    fill: u8,
}

impl Sentence {
    /// `[\tag block\]!xxVDM,count,number,seq,channel,payload,fill*hh`
    fn parse(line: &str) -> Result<Sentence, LineError> {
        let line = line.trim();
        let line = match line.strip_prefix('\\') {
            Some(rest) => rest.split_once('\\').map(|(_, s)| s).ok_or(LineError::Malformed)?,
            None => line,
        };
        let data = crate::ais::nmea::checked_body(line).map_err(|bad| match bad {
            crate::ais::nmea::Bad::Checksum => LineError::Checksum,
            crate::ais::nmea::Bad::Malformed => LineError::Malformed,
        })?;
        let f: Vec<&str> = data.split(',').collect();
        let ais = f[0].len() == 5 && (f[0].ends_with("VDM") || f[0].ends_with("VDO"));
        if !ais {
            return Err(if crate::ais::nmea::is_sentence_name(f[0]) {
                LineError::OtherNmea
            } else {
                LineError::Malformed
            });
        }
        if f.len() != 7 || !line.starts_with('!') {
            return Err(LineError::Malformed);
        }
        let num = |s: &str| s.parse::<u8>().map_err(|_| LineError::Malformed);
        let (count, number, fill) = (num(f[1])?, num(f[2])?, num(f[6])?);
        if !(1..=9).contains(&count) || number == 0 || number > count || fill > 5 || f[5].is_empty() {
            return Err(LineError::Malformed);
        }
        Ok(Sentence {
            count,
            number,
            seq_id: f[3].to_string(),
            channel: f[4].chars().next().unwrap_or(' '),
            payload: f[5].to_string(),
            fill,
        })
    }
}

/// The payload's bits, one `bool` per bit, the last `fill` bits dropped; `None` on a character
/// outside the armouring alphabet.
fn unarmor(payload: &str, fill: u8) -> Option<Vec<bool>> {
    let mut bits = Vec::with_capacity(payload.len() * 6);
    for b in payload.bytes() {
        let v = match b {
            48..=87 => b - 48,
            96..=119 => b - 56,
            _ => return None,
        };
        bits.extend((0..6).rev().map(|k| v >> k & 1 == 1));
    }
    bits.truncate(bits.len().saturating_sub(fill as usize));
    Some(bits)
}

struct Bits<'a>(&'a [bool]);

impl Bits<'_> {
    fn u(&self, start: usize, len: usize) -> u32 {
        self.0[start..start + len].iter().fold(0, |a, &b| a << 1 | b as u32)
    }
    fn i(&self, start: usize, len: usize) -> i32 {
        let v = self.u(start, len);
        if v >> (len - 1) & 1 == 1 { (v as i64 - (1i64 << len)) as i32 } else { v as i32 }
    }
    fn text(&self, start: usize, chars: usize) -> String {
        let s: String = (0..chars)
            .map(|k| {
                let v = self.u(start + 6 * k, 6) as u8;
                (if v < 32 { v + 64 } else { v }) as char
            })
            .collect();
        s.trim_end_matches(['@', ' ']).to_string()
    }
}

/// Where a position report's fields begin in its type's layout (ITU-R M.1371).
struct PositionLayout {
    lon: usize,
    lat: usize,
    sog: usize,
    cog: usize,
    heading: usize,
    second: usize,
}

/// Class A (types 1–3).
const CLASS_A: PositionLayout = PositionLayout { lon: 61, lat: 89, sog: 50, cog: 116, heading: 128, second: 137 };
/// Class B (types 18 and 19).
const CLASS_B: PositionLayout = PositionLayout { lon: 57, lat: 85, sog: 46, cog: 112, heading: 124, second: 133 };

impl Bits<'_> {
    /// A position report of type `msg_type` from `mmsi` laid out as `at`.
    fn position(&self, msg_type: u8, mmsi: u32, at: &PositionLayout) -> PositionReport {
        let (lon_raw, lat_raw) = (self.i(at.lon, 28), self.i(at.lat, 27));
        let (sog, cog, hdg) = (self.u(at.sog, 10), self.u(at.cog, 12), self.u(at.heading, 9));
        PositionReport {
            msg_type,
            mmsi,
            // 181° and 91° mean "not available"; anything else beyond ±180° / ±90° is no position
            // either (and counted as such by the decoder)
            lon_deg: (lon_raw.unsigned_abs() <= 180 * 600_000).then(|| lon_raw as f64 / 600_000.0),
            lat_deg: (lat_raw.unsigned_abs() <= 90 * 600_000).then(|| lat_raw as f64 / 600_000.0),
            lat_raw,
            lon_raw,
            sog_knots: (sog != 1023).then(|| sog as f64 / 10.0),
            cog_deg: (cog < 3600).then(|| cog as f64 / 10.0),
            heading_deg: (hdg < 360).then_some(hdg as u16),
            second: self.u(at.second, 6) as u8,
            status: None,
            accuracy: false,
        }
    }

    /// The AIS reference point's distances to bow, stern, port and starboard from bit `at` (none
    /// where all are zero: not available).
    fn dims(&self, at: usize) -> Option<[u16; 4]> {
        let d = [self.u(at, 9), self.u(at + 9, 9), self.u(at + 18, 6), self.u(at + 24, 6)].map(|v| v as u16);
        (d != [0; 4]).then_some(d)
    }

    /// Text from bit `at`, none where it is blank.
    fn text_opt(&self, at: usize, chars: usize) -> Option<String> {
        let s = self.text(at, chars);
        (!s.is_empty()).then_some(s)
    }
}

/// A static report with what every type gives; the rest filled by the caller.
fn statics(
    msg_type: u8,
    mmsi: u32,
    name: Option<String>,
    callsign: Option<String>,
    ship_type: Option<u8>,
    dimensions: Option<[u16; 4]>,
) -> StaticReport {
    StaticReport {
        msg_type,
        mmsi,
        name,
        callsign,
        ship_type,
        dimensions,
        draught_m: None,
        destination: None,
        imo: None,
        part: None,
    }
}

/// Decodes one reassembled message; empty for an unknown type or a message too short for its type.
fn decode(bits: &[bool]) -> Vec<AisMessage> {
    if bits.len() < 38 {
        return vec![];
    }
    let b = Bits(bits);
    let msg_type = b.u(0, 6) as u8;
    let mmsi = b.u(8, 30);
    let need = match msg_type {
        1..=3 | 18 => 168,
        19 => 312,
        5 => 420,
        24 => 40,
        _ => return vec![],
    };
    if bits.len() < need {
        return vec![];
    }
    match msg_type {
        1..=3 => {
            let mut p = b.position(msg_type, mmsi, &CLASS_A);
            p.status = Some(b.u(38, 4) as u8);
            p.accuracy = bits[60];
            vec![AisMessage::Position(p)]
        }
        18 | 19 => {
            let mut p = b.position(msg_type, mmsi, &CLASS_B);
            p.accuracy = bits[56];
            let mut out = vec![AisMessage::Position(p)];
            if msg_type == 19 {
                let s = statics(msg_type, mmsi, b.text_opt(143, 20), None, Some(b.u(263, 8) as u8), b.dims(271));
                out.push(AisMessage::Static(s));
            }
            out
        }
        5 => {
            let ship_type = Some(b.u(232, 8) as u8);
            let mut s = statics(msg_type, mmsi, b.text_opt(112, 20), b.text_opt(70, 7), ship_type, b.dims(240));
            s.imo = Some(b.u(40, 30));
            s.draught_m = Some(b.u(294, 8) as f64 / 10.0);
            // the destination ends at bit 422: a message cut at 420 (its `need`) has none
            s.destination = (bits.len() >= 422).then(|| b.text_opt(302, 20)).flatten();
            vec![AisMessage::Static(s)]
        }
        24 => match b.u(38, 2) {
            0 if bits.len() >= 160 => {
                let mut s = statics(msg_type, mmsi, b.text_opt(40, 20), None, None, None);
                s.part = Some(0);
                vec![AisMessage::Static(s)]
            }
            1 if bits.len() >= 162 => {
                let mut s = statics(msg_type, mmsi, None, b.text_opt(90, 7), Some(b.u(40, 8) as u8), b.dims(132));
                s.part = Some(1);
                vec![AisMessage::Static(s)]
            }
            _ => vec![],
        },
        _ => vec![],
    }
}

/// One vessel as last heard.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The vessel.
    pub mmsi: u32,
    /// When its last position report arrived, seconds (the caller's clock).
    pub heard_s: f64,
    /// Position at `heard_s`, east/north metres.
    pub position: Vector2<f64>,
    /// Speed over ground, m/s.
    pub speed_mps: f64,
    /// Course over ground, degrees.
    pub course_deg: f64,
    /// AIS dimensions A, B, C, D, metres, once a static report has given them.
    pub dimensions: Option<[u16; 4]>,
    /// Name, once known.
    pub name: Option<String>,
}

/// The target picture: tracks keyed by MMSI, merged from position and static reports, dropped when
/// not heard from for `timeout_s`.
///
/// ```
/// use sim::ais::{AisDecoder, LocalFrame, TargetTable};
/// let mut d = AisDecoder::new();
/// let mut table = TargetTable::new(LocalFrame::new(37.8, -122.4), 60.0);
/// for m in d.push_line("!AIVDM,1,1,,B,181:Kjh01ewHFRPDK1s3IRcn06sd,0*08") {
///     table.update(&m, 0.0);
/// }
/// assert_eq!(table.targets(10.0).len(), 1);
/// assert!(table.targets(61.0).is_empty()); // timed out
/// ```
#[derive(Debug, Clone)]
pub struct TargetTable {
    frame: LocalFrame,
    timeout_s: f64,
    /// Size of a vessel whose dimensions have not been heard (default 6 × 3 m).
    pub default_size: TargetSize,
    tracks: HashMap<u32, Track>,
    dims: HashMap<u32, ([u16; 4], Option<String>)>,
}

impl TargetTable {
    /// An empty table in `frame`, dropping tracks after `timeout_s` seconds of silence.
    pub fn new(frame: LocalFrame, timeout_s: f64) -> TargetTable {
        TargetTable { frame, timeout_s, default_size: UNKNOWN_SIZE, tracks: HashMap::new(), dims: HashMap::new() }
    }

    /// Merges one message heard at `now_s`. A position report without a position is ignored; one
    /// without course over ground uses the heading, or else counts as stopped.
    pub fn update(&mut self, msg: &AisMessage, now_s: f64) {
        match msg {
            AisMessage::Position(p) => {
                let (Some(lat), Some(lon)) = (p.lat_deg, p.lon_deg) else { return };
                let speed = p.sog_knots.unwrap_or(0.0) * 1852.0 / 3600.0;
                let course = p.cog_deg.or(p.heading_deg.map(f64::from));
                let known = self.dims.get(&p.mmsi).cloned();
                let t = Track {
                    mmsi: p.mmsi,
                    heard_s: now_s,
                    position: self.frame.to_local(lat, lon),
                    speed_mps: if course.is_some() { speed } else { 0.0 },
                    course_deg: course.unwrap_or(0.0),
                    dimensions: known.as_ref().map(|k| k.0),
                    name: known.and_then(|k| k.1),
                };
                self.tracks.insert(p.mmsi, t);
            }
            AisMessage::Static(s) => {
                let entry = self.dims.entry(s.mmsi).or_insert(([0; 4], None));
                if let Some(d) = s.dimensions {
                    entry.0 = d;
                }
                if s.name.is_some() {
                    entry.1 = s.name.clone();
                }
                let (d, name) = entry.clone();
                if let Some(t) = self.tracks.get_mut(&s.mmsi) {
                    t.dimensions = (d != [0; 4]).then_some(d);
                    t.name = name;
                }
            }
        }
    }

    /// Drops the tracks not heard from since `now_s − timeout_s`.
    pub fn drop_stale(&mut self, now_s: f64) {
        let timeout = self.timeout_s;
        self.tracks.retain(|_, t| now_s - t.heard_s <= timeout);
    }

    /// The live tracks.
    pub fn tracks(&self) -> impl Iterator<Item = &Track> {
        self.tracks.values()
    }

    /// The planner's targets at `now_s`: every track heard within the timeout, dead-reckoned from
    /// its last report to `now_s` at constant velocity, sorted by MMSI.
    pub fn targets(&self, now_s: f64) -> Vec<(u32, Target)> {
        let mut out: Vec<(u32, Target)> = self
            .tracks
            .values()
            .filter(|t| now_s - t.heard_s <= self.timeout_s)
            .map(|t| {
                let size = match t.dimensions {
                    Some([a, b, c, d]) => TargetSize::Ais { a: a as f64, b: b as f64, c: c as f64, d: d as f64 },
                    None => self.default_size,
                };
                let at_report = Target { position: t.position, speed_mps: t.speed_mps, course_deg: t.course_deg, size };
                (t.mmsi, Target { position: at_report.position_at(now_s - t.heard_s), ..at_report })
            })
            .collect();
        out.sort_by_key(|t| t.0);
        out
    }
}

/// The size taken for a vessel whose dimensions have not been heard: 6 × 3 m.
pub const UNKNOWN_SIZE: TargetSize = TargetSize::LengthWidth { length: 6.0, width: 3.0 };

/// Writes AIS bit fields most significant bit first.
#[derive(Default)]
struct BitWriter(Vec<bool>);

impl BitWriter {
    fn put(&mut self, value: i64, len: usize) {
        for k in (0..len).rev() {
            self.0.push(value >> k & 1 == 1);
        }
    }
    fn text(&mut self, s: &str, chars: usize) {
        let mut it = s.chars();
        for _ in 0..chars {
            let c = it.next().map_or('@', |c| c.to_ascii_uppercase());
            let v = match c as u32 {
                64..=95 => c as u32 - 64,
                32..=63 => c as u32,
                _ => 0,
            };
            self.put(v as i64, 6);
        }
    }
    /// The armoured payload and its fill bits.
    fn armour(mut self) -> (String, u8) {
        let fill = (6 - self.0.len() % 6) % 6;
        self.0.extend(std::iter::repeat_n(false, fill));
        let s = self
            .0
            .chunks(6)
            .map(|c| {
                let v = c.iter().fold(0u8, |a, &b| a << 1 | b as u8);
                (if v < 40 { v + 48 } else { v + 56 }) as char
            })
            .collect();
        (s, fill as u8)
    }
}

/// A vessel as an AIS transponder would report it in one class B extended position report
/// (type 19: position, speed, course, heading, name and dimensions in one sentence).
#[derive(Debug, Clone, PartialEq)]
pub struct Broadcast {
    /// The vessel.
    pub mmsi: u32,
    /// Latitude and longitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Speed over ground, knots (0.1 kn resolution).
    pub sog_knots: f64,
    /// Course over ground, degrees (0.1° resolution).
    pub cog_deg: f64,
    /// UTC second.
    pub second: u8,
    /// Name (up to 20 characters).
    pub name: String,
    /// AIS dimensions A, B, C, D, metres.
    pub dimensions: [u16; 4],
}

impl Broadcast {
    /// The report simulated target `k` sends at mission time `t` (MMSI `200000000 + k`, named
    /// `TARGET k`, its AIS dimensions or its length and width halved about its centre), positions
    /// in `frame`: what `sim`'s simulated AIS and the companion boat of `dgpmp2 boat` broadcast.
    ///
    /// ```
    /// use planning::dynamic::{Target, TargetSize};
    /// let size = TargetSize::LengthWidth { length: 6.0, width: 3.0 };
    /// let tg = Target { position: Default::default(), speed_mps: 1.0, course_deg: 90.0, size };
    /// let b = sim::ais::Broadcast::of_target(2, &tg, &sim::ais::LocalFrame::new(50.0, -4.0), 61.0);
    /// assert_eq!((b.mmsi, b.second, b.dimensions), (200_000_002, 1, [3, 3, 2, 2]));
    /// ```
    pub fn of_target(k: usize, tg: &planning::dynamic::Target, frame: &LocalFrame, t: f64) -> Broadcast {
        let (lat, lon) = frame.to_geodetic(tg.position);
        let dimensions = match tg.size {
            planning::dynamic::TargetSize::Ais { a, b, c, d } => [a, b, c, d].map(|v| v.round() as u16),
            planning::dynamic::TargetSize::LengthWidth { length, width } => {
                let (l, w) = ((length / 2.0).round() as u16, (width / 2.0).round() as u16);
                [l, l, w, w]
            }
        };
        Broadcast {
            mmsi: 200_000_000 + k as u32,
            lat_deg: lat,
            lon_deg: lon,
            sog_knots: tg.speed_mps * 3600.0 / 1852.0,
            cog_deg: tg.course_deg,
            second: (t as u64 % 60) as u8,
            name: format!("TARGET {k}"),
            dimensions,
        }
    }

    /// The `!AIVDM` sentence on channel A.
    ///
    /// ```
    /// use sim::ais::{AisDecoder, AisMessage, Broadcast};
    /// let b = Broadcast { mmsi: 123456789, lat_deg: 50.1, lon_deg: -4.2, sog_knots: 5.3, cog_deg: 271.4,
    ///                     second: 12, name: "TARGET ONE".into(), dimensions: [4, 2, 1, 2] };
    /// let out = AisDecoder::new().push_line(&b.sentence());
    /// let AisMessage::Position(p) = &out[0] else { panic!() };
    /// assert_eq!((p.mmsi, p.sog_knots, p.cog_deg), (123456789, Some(5.3), Some(271.4)));
    /// ```
    pub fn sentence(&self) -> String {
        let mut w = BitWriter::default();
        w.put(19, 6);
        w.put(0, 2);
        w.put(self.mmsi as i64, 30);
        w.put(0, 8);
        w.put(((self.sog_knots * 10.0).round() as i64).clamp(0, 1022), 10);
        w.put(1, 1);
        w.put((self.lon_deg * 600_000.0).round() as i64, 28);
        w.put((self.lat_deg * 600_000.0).round() as i64, 27);
        w.put(((self.cog_deg * 10.0).round() as i64).rem_euclid(3600), 12);
        w.put((self.cog_deg.round() as i64).rem_euclid(360), 9);
        w.put(self.second as i64 % 60, 6);
        w.put(0, 4);
        w.text(&self.name, 20);
        w.put(0, 8);
        let [a, b, c, d] = self.dimensions;
        w.put(a.min(511) as i64, 9);
        w.put(b.min(511) as i64, 9);
        w.put(c.min(63) as i64, 6);
        w.put(d.min(63) as i64, 6);
        w.put(1, 4);
        w.put(0, 4);
        w.put(0, 4);
        let (payload, fill) = w.armour();
        let data = format!("AIVDM,1,1,,A,{payload},{fill}");
        let cs = data.bytes().fold(0u8, |a, b| a ^ b);
        format!("!{data}*{cs:02X}")
    }
}
