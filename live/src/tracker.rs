//! Targets from a live AIS feed (issue 32 items 2-3): tracks by MMSI, dead-reckoned between
//! reports, expired after a silence, the own MMSI kept out, and what is implausible flagged and
//! bounded instead of planned around: a report implying more than `max_speed_mps` over the last
//! one (held until a second report confirms it), a reported speed beyond it, our own MMSI heard
//! from elsewhere, a flood of new MMSIs. Nothing grows without bound: tracks, static data and alarms
//! are capped.

use std::collections::{HashMap, VecDeque};

use nalgebra::Vector2;
use planning::dynamic::{Target, TargetSize};
use sim::ais::{AisDecoder, AisMessage, LocalFrame, UNKNOWN_SIZE};

/// How the tracker filters (defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerSettings {
    /// The own ship's MMSI: its reports are not targets (none: learnt from the first `VDO`).
    pub own_mmsi: Option<u32>,
    /// A track not heard for this long is dropped whatever it is, seconds (180: the longest
    /// reporting interval of ITU-R M.1371, a vessel at anchor or a slow class B).
    pub silence_s: f64,
    /// A track is dropped sooner, after this many of its own reporting intervals without a report
    /// ([`reporting_interval_s`]: a class A vessel under way at 10 kn every 10 s, a class B every
    /// 30 s), so a silent fast ship is not dead-reckoned for minutes (3).
    pub missed_reports: f64,
    /// Tracks farther than this from the own ship are not planned, metres (20 km).
    pub max_range_m: f64,
    /// Faster than this, reported or implied, is implausible, m/s (50 kn).
    pub max_speed_mps: f64,
    /// Most tracks held (1000); beyond it the farthest is dropped for a nearer one.
    pub max_tracks: usize,
    /// Most new MMSIs accepted per minute (1000: a receiver in a large port hears several hundred
    /// in its first minutes; a spoofer makes thousands a second); more is a flood, refused and
    /// alarmed.
    pub max_new_per_minute: usize,
}

impl Default for TrackerSettings {
    fn default() -> Self {
        TrackerSettings {
            own_mmsi: None,
            silence_s: 180.0,
            missed_reports: 3.0,
            max_range_m: 20_000.0,
            max_speed_mps: 50.0 * crate::nmea::KNOT_MPS,
            max_tracks: 1000,
            max_new_per_minute: 1000,
        }
    }
}

impl TrackerSettings {
    /// Checks each setting; the error names it and its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{what} = {v} is outside the allowed range (0, ∞)"))
            }
        };
        positive("silence_s", self.silence_s)?;
        positive("missed_reports", self.missed_reports)?;
        positive("max_range_m", self.max_range_m)?;
        positive("max_speed_mps", self.max_speed_mps)?;
        if self.max_tracks == 0 || self.max_new_per_minute == 0 {
            return Err("max_tracks and max_new_per_minute must be at least 1".into());
        }
        Ok(())
    }
}

/// Something implausible in the feed.
#[derive(Debug, Clone, PartialEq)]
pub enum Alarm {
    /// A vessel's report is farther from its last than it could have gone (held back).
    Jump {
        /// The vessel.
        mmsi: u32,
        /// How far, metres.
        metres: f64,
        /// In how long, seconds.
        seconds: f64,
    },
    /// A vessel reports a speed beyond the plausible one (not planned around until it drops).
    TooFast {
        /// The vessel.
        mmsi: u32,
        /// The reported speed, m/s.
        speed_mps: f64,
    },
    /// Our own MMSI heard from somewhere we are not.
    OwnMmsiElsewhere {
        /// How far from the own ship, metres.
        metres: f64,
    },
    /// More new MMSIs in the last minute than allowed: the new ones are refused.
    Flood {
        /// New MMSIs heard in the last minute.
        new_in_minute: usize,
    },
}

/// One vessel as tracked.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveTrack {
    /// The vessel.
    pub mmsi: u32,
    /// When its last accepted position report arrived, seconds.
    pub heard_s: f64,
    /// Position then, local metres.
    pub position: Vector2<f64>,
    /// Speed over ground, m/s.
    pub speed_mps: f64,
    /// Course over ground, degrees.
    pub course_deg: f64,
    /// Reports a speed beyond the plausible one: not planned.
    pub too_fast: bool,
    /// How long it may go unheard before it is dropped, seconds.
    pub expires_after_s: f64,
    /// A report held back as a jump, waiting for a second to confirm it.
    pending: Option<(Vector2<f64>, f64)>,
}

/// What the tracker has done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrackerStats {
    /// Position reports accepted.
    pub positions: usize,
    /// Reports of our own MMSI (never targets).
    pub own: usize,
    /// Reports held back as jumps.
    pub jumps: usize,
    /// New MMSIs refused in a flood.
    pub refused: usize,
    /// Tracks dropped for silence.
    pub expired: usize,
    /// Tracks dropped for a nearer one at the cap.
    pub evicted: usize,
}

/// The interval at which a vessel reports its position, seconds, after ITU-R M.1371-5 (Annex 1,
/// Tables 1 and 2): class A at anchor or moored (navigational status 1 or 5) and not faster than
/// 3 kn every 3 min, under way every 10 s up to 14 kn, 6 s up to 23 kn, 2 s beyond; class B (a
/// carrier-sense unit, types 18 and 19) every 3 min up to 2 kn, else every 30 s.
///
/// ```
/// use live::tracker::reporting_interval_s;
/// assert_eq!(reporting_interval_s(false, 12.0, Some(0)), 10.0);
/// assert_eq!(reporting_interval_s(false, 0.5, Some(1)), 180.0);
/// assert_eq!(reporting_interval_s(true, 6.0, None), 30.0);
/// ```
pub fn reporting_interval_s(class_b: bool, speed_knots: f64, status: Option<u8>) -> f64 {
    match (class_b, speed_knots) {
        (true, v) if v <= 2.0 => 180.0,
        (true, _) => 30.0,
        (false, v) if v <= 3.0 && matches!(status, Some(1 | 5)) => 180.0,
        (false, v) if v <= 14.0 => 10.0,
        (false, v) if v <= 23.0 => 6.0,
        (false, _) => 2.0,
    }
}

/// A `!xxVDO` sentence (after any tag block): the own vessel's own report.
fn is_vdo(line: &str) -> bool {
    sim::ais::nmea::without_tag_block(line).and_then(|l| l.get(3..6)) == Some("VDO")
}

/// Most alarms kept (the oldest go first).
const MAX_ALARMS: usize = 256;

/// A report within this of where the own ship is counts as ours, metres.
const OWN_TOLERANCE_M: f64 = 200.0;

/// The live target picture (see the module).
#[derive(Debug)]
pub struct Tracker {
    settings: TrackerSettings,
    frame: LocalFrame,
    decoder: AisDecoder,
    tracks: HashMap<u32, LiveTrack>,
    sizes: HashMap<u32, [u16; 4]>,
    new_times: VecDeque<f64>,
    last_flood_alarm_s: f64,
    alarms: VecDeque<(f64, Alarm)>,
    stats: TrackerStats,
}

impl Tracker {
    /// An empty picture in `frame`.
    pub fn new(frame: LocalFrame, settings: TrackerSettings) -> Result<Tracker, String> {
        settings.validate()?;
        Ok(Tracker {
            settings,
            frame,
            decoder: AisDecoder::new(),
            tracks: HashMap::new(),
            sizes: HashMap::new(),
            new_times: VecDeque::new(),
            last_flood_alarm_s: f64::NEG_INFINITY,
            alarms: VecDeque::new(),
            stats: TrackerStats::default(),
        })
    }

    /// Reads one line heard at `now_s` with the own ship at `own` (if known); returns the alarms
    /// it raised. Lines that are not AIS are counted by the decoder and ignored.
    pub fn push_line(&mut self, line: &str, now_s: f64, own: Option<Vector2<f64>>) -> Vec<Alarm> {
        // `VDO` is our own transponder's report: never a target, and its MMSI is ours
        let ours = is_vdo(line);
        let mut raised = vec![];
        for m in self.decoder.push_line(line) {
            let mmsi = match &m {
                AisMessage::Position(p) => p.mmsi,
                AisMessage::Static(s) => s.mmsi,
            };
            if ours {
                self.settings.own_mmsi.get_or_insert(mmsi);
                self.stats.own += usize::from(matches!(m, AisMessage::Position(_)));
                continue;
            }
            raised.extend(self.push_message(&m, now_s, own));
        }
        raised
    }

    /// The own ship's MMSI: the settings', else the one our transponder's `VDO` reports carry.
    pub fn own_mmsi(&self) -> Option<u32> {
        self.settings.own_mmsi
    }

    /// Takes one decoded message heard at `now_s` (from gpsd's JSON, say) as [`push_line`](Self::push_line)
    /// takes a sentence's; returns the alarms it raised.
    pub fn push_message(&mut self, m: &AisMessage, now_s: f64, own: Option<Vector2<f64>>) -> Vec<Alarm> {
        let mut raised = vec![];
        match m {
            AisMessage::Position(p) => {
                let (Some(lat), Some(lon)) = (p.lat_deg, p.lon_deg) else { return raised };
                let at = self.frame.to_local(lat, lon);
                let speed = p.sog_knots.unwrap_or(0.0) * crate::nmea::KNOT_MPS;
                let course = p.cog_deg.or(p.heading_deg.map(f64::from));
                let (speed, course) = if course.is_some() { (speed, course.unwrap_or(0.0)) } else { (0.0, 0.0) };
                let interval =
                    reporting_interval_s(matches!(p.msg_type, 18 | 19), speed / crate::nmea::KNOT_MPS, p.status);
                let expires = (self.settings.missed_reports * interval).min(self.settings.silence_s);
                raised.extend(self.position(p.mmsi, at, (speed, course), expires, now_s, own));
            }
            AisMessage::Static(s) => {
                if let Some(d) = s.dimensions
                    && (self.tracks.contains_key(&s.mmsi) || self.sizes.len() < self.settings.max_tracks)
                {
                    self.sizes.insert(s.mmsi, d);
                }
            }
        }
        for a in &raised {
            if self.alarms.len() == MAX_ALARMS {
                self.alarms.pop_front();
            }
            self.alarms.push_back((now_s, a.clone()));
        }
        raised
    }

    /// One position report: our own, a known vessel's, or a new one's.
    fn position(
        &mut self,
        mmsi: u32,
        at: Vector2<f64>,
        (speed, course): (f64, f64),
        expires_after_s: f64,
        now_s: f64,
        own: Option<Vector2<f64>>,
    ) -> Vec<Alarm> {
        if Some(mmsi) == self.settings.own_mmsi {
            self.stats.own += 1;
            return match own.map(|o| (o - at).norm()).filter(|d| *d > OWN_TOLERANCE_M) {
                Some(metres) => vec![Alarm::OwnMmsiElsewhere { metres }],
                None => vec![],
            };
        }
        let heard = LiveTrack {
            mmsi,
            heard_s: now_s,
            position: at,
            speed_mps: speed,
            course_deg: course,
            too_fast: speed > self.settings.max_speed_mps,
            expires_after_s,
            pending: None,
        };
        if self.tracks.contains_key(&mmsi) {
            return self.known(heard);
        }
        if let Some(refused) = self.admit(&heard, own) {
            return refused;
        }
        let alarms = if heard.too_fast { vec![Alarm::TooFast { mmsi, speed_mps: speed }] } else { vec![] };
        self.tracks.insert(mmsi, heard);
        self.stats.positions += 1;
        alarms
    }

    /// A known vessel's report: held back if it jumped (until a second report confirms it), else
    /// the track's new state.
    fn known(&mut self, heard: LiveTrack) -> Vec<Alarm> {
        let max = self.settings.max_speed_mps;
        let Some(t) = self.tracks.get_mut(&heard.mmsi) else { return vec![] };
        let plausible = |from: (Vector2<f64>, f64)| {
            let dt = (heard.heard_s - from.1).max(0.1);
            let d = (heard.position - from.0).norm();
            (d, dt, d <= max * dt + 50.0)
        };
        let (metres, seconds, ok) = plausible((t.position, t.heard_s));
        if !ok && !t.pending.is_some_and(|p| plausible(p).2) {
            t.pending = Some((heard.position, heard.heard_s));
            self.stats.jumps += 1;
            return vec![Alarm::Jump { mmsi: heard.mmsi, metres, seconds }];
        }
        let alarms = if heard.too_fast && !t.too_fast {
            vec![Alarm::TooFast { mmsi: heard.mmsi, speed_mps: heard.speed_mps }]
        } else {
            vec![]
        };
        *t = heard;
        self.stats.positions += 1;
        alarms
    }

    /// Room for a new vessel: within the minute's allowance of new MMSIs, and within the cap (the
    /// farthest track makes room for a nearer one). `Some(alarms)` when it is refused.
    fn admit(&mut self, heard: &LiveTrack, own: Option<Vector2<f64>>) -> Option<Vec<Alarm>> {
        let now_s = heard.heard_s;
        while self.new_times.front().is_some_and(|t| now_s - t > 60.0) {
            self.new_times.pop_front();
        }
        if self.new_times.len() >= self.settings.max_new_per_minute {
            self.stats.refused += 1;
            let mut alarms = vec![];
            if now_s - self.last_flood_alarm_s >= 60.0 {
                self.last_flood_alarm_s = now_s;
                alarms.push(Alarm::Flood { new_in_minute: self.new_times.len() + 1 });
            }
            return Some(alarms);
        }
        if self.tracks.len() >= self.settings.max_tracks {
            let centre = own.unwrap_or_else(Vector2::zeros);
            let range = |p: Vector2<f64>| (p - centre).norm();
            let farthest = self.tracks.values().max_by(|a, b| range(a.position).total_cmp(&range(b.position)));
            match farthest {
                Some(f) if range(f.position) > range(heard.position) => {
                    let k = f.mmsi;
                    self.tracks.remove(&k);
                    self.sizes.remove(&k);
                    self.stats.evicted += 1;
                }
                _ => return Some(vec![]),
            }
        }
        self.new_times.push_back(now_s);
        None
    }

    /// Drops the tracks silent for longer than the setting.
    pub fn expire(&mut self, now_s: f64) {
        let before = self.tracks.len();
        self.tracks.retain(|_, t| now_s - t.heard_s <= t.expires_after_s);
        self.stats.expired += before - self.tracks.len();
        let tracks = &self.tracks;
        self.sizes.retain(|k, _| tracks.contains_key(k));
    }

    /// The planner's targets at `now_s`: every plausible track heard within the silence,
    /// dead-reckoned to `now_s`, within range of `own`, nearest first.
    pub fn targets(&self, now_s: f64, own: Vector2<f64>) -> Vec<(u32, Target)> {
        let s = &self.settings;
        let mut out: Vec<(f64, u32, Target)> = self
            .tracks
            .values()
            .filter(|t| !t.too_fast && now_s - t.heard_s <= t.expires_after_s)
            .filter_map(|t| {
                let c = t.course_deg.to_radians();
                let p = t.position + Vector2::new(c.sin(), c.cos()) * t.speed_mps * (now_s - t.heard_s).max(0.0);
                let d = (p - own).norm();
                let size = match self.sizes.get(&t.mmsi) {
                    Some(&[a, b, c, dd]) if a + b > 0 => {
                        TargetSize::Ais { a: a.into(), b: b.into(), c: c.into(), d: dd.into() }
                    }
                    _ => UNKNOWN_SIZE,
                };
                (d <= s.max_range_m).then_some((
                    d,
                    t.mmsi,
                    Target { position: p, speed_mps: t.speed_mps, course_deg: t.course_deg, size },
                ))
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out.into_iter().map(|(_, m, t)| (m, t)).collect()
    }

    /// The tracks held.
    pub fn tracks(&self) -> impl Iterator<Item = &LiveTrack> {
        self.tracks.values()
    }

    /// The last alarms with their times, oldest first (at most 256).
    pub fn alarms(&self) -> impl Iterator<Item = &(f64, Alarm)> {
        self.alarms.iter()
    }

    /// What the tracker has done.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// The AIS decoder's counts (malformed, bad checksums, ...).
    pub fn ais_stats(&self) -> sim::ais::AisStats {
        self.decoder.stats()
    }
}
