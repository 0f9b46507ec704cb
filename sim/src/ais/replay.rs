//! Recorded NMEA streams timed for a replay. Each line is replayed at the time of the most recent
//! time mark at or before it, the replay starting at the first mark; the marks come from the best
//! source the log has:
//!
//! 1. tag blocks' `c:` fields (UNIX seconds), when any line has a valid one ([`TimeSource::Tags`]);
//! 2. otherwise GateHouse `$PGHP` timestamp sentences (the receiver time a GateHouse base-station
//!    feed, such as the Danish Maritime Authority's, puts before each AIS sentence;
//!    [`TimeSource::Gatehouse`]);
//! 3. otherwise the UTC time of day of GNSS sentences (`RMC`, `GGA`, `GLL`, `ZDA`) recorded with the
//!    AIS, unwrapped across midnight ([`TimeSource::NmeaTime`]);
//! 4. otherwise the UTC second of the AIS position reports themselves, unwrapped across minutes
//!    (each second read in the minute nearest the clock, so a gap of 30 s or more between reports
//!    cannot be told from a late one); a report stamped behind the clock (a vessel's late fix)
//!    does not move it back ([`TimeSource::AisSecond`]);
//!    (an aggregated feed, its reports' seconds from many receivers and delays, is stretched by
//!    this: prefer a log with receiver times);
//! 5. only if the log carries no time at all, one second per line ([`TimeSource::LineOrder`]).
//!
//! A `c:` that is not a number, not finite, or outside 1970–2100 is not a time: that line is counted
//! in [`ReplayStats::bad_time`] and left out, never allowed to shift the rest of the stream (a first
//! `c:inf` used to put every other line at −∞ or NaN and replay nothing).

use crate::ais::{AisDecoder, AisMessage};

/// Where a replay's times came from (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum TimeSource {
    /// Tag blocks' `c:` fields.
    Tags,
    /// GateHouse `$PGHP` receiver timestamps.
    Gatehouse,
    /// GNSS sentences' UTC time of day.
    NmeaTime,
    /// AIS position reports' UTC second.
    AisSecond,
    /// No time in the log: one second per line.
    #[default]
    LineOrder,
}

impl TimeSource {
    /// `tags`, `gatehouse`, `nmea_time`, `ais_second` or `line_order`.
    pub fn name(&self) -> &'static str {
        match self {
            TimeSource::Tags => "tags",
            TimeSource::Gatehouse => "gatehouse",
            TimeSource::NmeaTime => "nmea_time",
            TimeSource::AisSecond => "ais_second",
            TimeSource::LineOrder => "line_order",
        }
    }
}

/// What [`timed_lines`] found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReplayStats {
    /// Non-empty lines read.
    pub lines: usize,
    /// Lines with a valid tag-block time.
    pub tagged: usize,
    /// Lines left out because their tag block's time is not a valid time.
    pub bad_time: usize,
    /// Lines that carried a time mark of the chosen source.
    pub marks: usize,
    /// The source of the times.
    pub source: TimeSource,
}

/// Latest tag time accepted, UNIX seconds (2100-01-01).
pub const MAX_TAG_TIME_S: f64 = 4_102_444_800.0;

enum Tag {
    None,
    Valid(f64),
    Bad,
}

fn tag_time(line: &str) -> Tag {
    let field = line
        .strip_prefix('\\')
        .and_then(|rest| rest.split_once('\\'))
        .and_then(|(tag, _)| tag.split(['*', ',']).find_map(|f| f.strip_prefix("c:")));
    match field.map(|c| c.trim().parse::<f64>()) {
        None => Tag::None,
        Some(Ok(c)) if (0.0..=MAX_TAG_TIME_S).contains(&c) => Tag::Valid(c),
        Some(_) => Tag::Bad,
    }
}

/// Unwraps a periodic time (seconds of the day or of the minute) into a running clock: each value
/// is read in the period that puts it nearest the clock (within half a period either way); one
/// behind the clock is a late report and leaves the clock where it is.
struct Unwrap {
    period: f64,
    clock: Option<f64>,
}

impl Unwrap {
    fn mark(&mut self, v: f64) -> f64 {
        let t = match self.clock {
            None => v,
            Some(c) => {
                let k = ((c - 0.5 * self.period - v) / self.period).ceil();
                (v + k * self.period).max(c)
            }
        };
        self.clock = Some(t);
        t
    }
}

/// `(replay time s, line)` of every line of `text` whose time is valid, in time order, and what was
/// found (module docs for the time sources).
///
/// ```
/// use sim::ais::replay::{timed_lines, TimeSource};
/// // tagged: the untagged line is replayed with the mark before it; c:inf is left out
/// let text = "\\c:1700000000*5C\\!AIVDM,1,1,,B,A,0*00\n\\c:inf*00\\!AIVDM,1,1,,B,B,0*00\n\\c:1700000003*5C\\X\nY\n";
/// let (lines, stats) = timed_lines(text);
/// assert_eq!(lines.iter().map(|l| l.0).collect::<Vec<_>>(), vec![0.0, 3.0, 3.0]);
/// assert_eq!((stats.lines, stats.tagged, stats.bad_time, stats.source), (4, 2, 1, TimeSource::Tags));
/// // no tags: GNSS time of day
/// let gga = |t: &str| {
///     let d = format!("GPGGA,{t},4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
///     format!("${d}*{:02X}", d.bytes().fold(0u8, |a, b| a ^ b))
/// };
/// let text = format!("{}\nAIS\n{}\nAIS\n", gga("235959"), gga("000004"));
/// let (lines, stats) = timed_lines(&text);
/// assert_eq!(lines.iter().map(|l| l.0).collect::<Vec<_>>(), vec![0.0, 0.0, 5.0, 5.0]);
/// assert_eq!(stats.source, TimeSource::NmeaTime);
/// ```
pub fn timed_lines(text: &str) -> (Vec<(f64, String)>, ReplayStats) {
    let mut stats = ReplayStats::default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    stats.lines = lines.len();
    let tags: Vec<Tag> = lines.iter().map(|l| tag_time(l)).collect();
    stats.tagged = tags.iter().filter(|t| matches!(t, Tag::Valid(_))).count();
    stats.bad_time = tags.iter().filter(|t| matches!(t, Tag::Bad)).count();
    // one time mark per line, or None, from the best source the log has
    let marks: Vec<Option<f64>> = if stats.tagged > 0 {
        stats.source = TimeSource::Tags;
        tags.iter().map(|t| if let Tag::Valid(c) = t { Some(*c) } else { None }).collect()
    } else if lines.iter().any(|l| crate::ais::nmea::gatehouse_time(l).is_some()) {
        stats.source = TimeSource::Gatehouse;
        lines.iter().map(|l| crate::ais::nmea::gatehouse_time(l)).collect()
    } else {
        let nmea: Vec<Option<f64>> = lines.iter().map(|l| crate::ais::nmea::utc_time_of_day(l)).collect();
        if nmea.iter().any(Option::is_some) {
            stats.source = TimeSource::NmeaTime;
            let mut u = Unwrap { period: 86_400.0, clock: None };
            nmea.into_iter().map(|m| m.map(|v| u.mark(v))).collect()
        } else {
            let mut decoder = AisDecoder::new();
            let seconds: Vec<Option<f64>> = lines
                .iter()
                .map(|l| {
                    decoder.push_line(l).iter().find_map(|m| match m {
                        AisMessage::Position(p) if p.second < 60 => Some(f64::from(p.second)),
                        _ => None,
                    })
                })
                .collect();
            if seconds.iter().any(Option::is_some) {
                stats.source = TimeSource::AisSecond;
                let mut u = Unwrap { period: 60.0, clock: None };
                seconds.into_iter().map(|m| m.map(|v| u.mark(v))).collect()
            } else {
                stats.source = TimeSource::LineOrder;
                (0..lines.len()).map(|k| Some(k as f64)).collect()
            }
        }
    };
    stats.marks = marks.iter().filter(|m| m.is_some()).count();
    let first = marks.iter().flatten().next().copied().unwrap_or(0.0);
    let mut clock = first;
    let mut out = Vec::with_capacity(lines.len());
    for ((line, tag), mark) in lines.iter().zip(&tags).zip(&marks) {
        if matches!(tag, Tag::Bad) {
            continue;
        }
        if let Some(m) = mark {
            clock = *m;
        }
        out.push((clock - first, line.to_string()));
    }
    // tag and receiver times need not be in file order; the others are monotone already
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    (out, stats)
}
