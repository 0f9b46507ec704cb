//! `dgpmp2 ais FILE`: what a recorded NMEA log holds, without flying a mission: the counts of the
//! decoder and of the replay timing, and a table of the vessels heard.

use std::collections::BTreeMap;
use std::path::PathBuf;

use sim::ais::replay::timed_lines;
use sim::ais::{AisDecoder, AisMessage, LocalFrame};

use super::Output;

/// The options of `dgpmp2 ais`.
#[derive(clap::Args)]
pub struct AisArgs {
    /// The log (NMEA 0183 lines, with or without tag blocks).
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also give positions in the local frame of this datum, "LAT,LON" in degrees (east and
    /// north metres).
    #[arg(long, allow_hyphen_values = true)]
    pub datum: Option<String>,
}

/// What the log says about one vessel.
#[derive(Default)]
struct Vessel {
    name: Option<String>,
    dimensions: Option<[u16; 4]>,
    messages: usize,
    first_s: f64,
    last_s: f64,
    position: Option<(f64, f64)>,
    sog_knots: Option<f64>,
    cog_deg: Option<f64>,
}

fn opt<T: std::fmt::Display>(v: &Option<T>) -> String {
    v.as_ref().map_or("-".to_string(), |x| x.to_string())
}

/// Runs `dgpmp2 ais`.
pub fn run(a: &AisArgs) -> Result<Output, String> {
    let text = std::fs::read_to_string(&a.file).map_err(|e| format!("{}: {e}", a.file.display()))?;
    let frame = a.datum.as_deref().map(super::parse_datum).transpose()?.map(|(lat, lon)| LocalFrame::new(lat, lon));
    let (lines, timing) = timed_lines(&text);
    let (vessels, stats) = heard(&lines);
    let log = Log { file: &a.file, stats, timing, duration: lines.last().map_or(0.0, |l| l.0), frame, vessels };
    let mut out = String::new();
    if a.json {
        say!(out, "{}", log.json());
    } else {
        log.text(&mut out);
    }
    Ok(Output::answer(out))
}

/// The vessels a log's lines tell of, by MMSI, and the decoder's counts.
fn heard(lines: &[(f64, String)]) -> (BTreeMap<u32, Vessel>, sim::ais::AisStats) {
    let mut decoder = AisDecoder::new();
    let mut vessels: BTreeMap<u32, Vessel> = BTreeMap::new();
    for (t, line) in lines {
        for m in decoder.push_line(line) {
            let mmsi = match &m {
                AisMessage::Position(p) => p.mmsi,
                AisMessage::Static(s) => s.mmsi,
            };
            let v = vessels.entry(mmsi).or_insert_with(|| Vessel { first_s: *t, ..Default::default() });
            v.messages += 1;
            v.last_s = *t;
            match m {
                AisMessage::Position(p) => {
                    if let (Some(lat), Some(lon)) = (p.lat_deg, p.lon_deg) {
                        v.position = Some((lat, lon));
                    }
                    v.sog_knots = p.sog_knots.or(v.sog_knots);
                    v.cog_deg = p.cog_deg.or(v.cog_deg);
                }
                AisMessage::Static(s) => {
                    v.name = s.name.filter(|n| !n.is_empty()).or(v.name.take());
                    v.dimensions = s.dimensions.or(v.dimensions);
                }
            }
        }
    }
    (vessels, decoder.stats())
}

/// What `dgpmp2 ais` reports on one log.
struct Log<'a> {
    file: &'a std::path::Path,
    stats: sim::ais::AisStats,
    timing: sim::ais::replay::ReplayStats,
    /// The last line's time, seconds.
    duration: f64,
    /// The local frame positions are also given in.
    frame: Option<LocalFrame>,
    vessels: BTreeMap<u32, Vessel>,
}

impl Log<'_> {
    /// AIS sentences: every line that is none of the others.
    fn ais_sentences(&self) -> usize {
        let s = &self.stats;
        s.lines - s.malformed - s.other_nmea - s.bad_checksum
    }

    /// A position in the local frame, where one is given.
    fn local(&self, p: (f64, f64)) -> Option<nalgebra::Vector2<f64>> {
        self.frame.as_ref().map(|f| f.to_local(p.0, p.1))
    }

    /// The JSON object of `ais --json`.
    fn json(&self) -> serde_json::Value {
        let (s, timing, duration, vessels) = (&self.stats, &self.timing, self.duration, &self.vessels);
        let ais_sentences = self.ais_sentences();
        let local = |p: (f64, f64)| self.local(p);
        let rows: Vec<_> = vessels
            .iter()
            .map(|(mmsi, v)| {
                serde_json::json!({
                    "mmsi": mmsi,
                    "name": v.name,
                    "dimensions_m": v.dimensions,
                    "messages": v.messages,
                    "first_s": v.first_s,
                    "last_s": v.last_s,
                    "lat_deg": v.position.map(|p| p.0),
                    "lon_deg": v.position.map(|p| p.1),
                    "local_m": v.position.and_then(local).map(|p| [p.x, p.y]),
                    "sog_knots": v.sog_knots,
                    "cog_deg": v.cog_deg,
                })
            })
            .collect();
        serde_json::json!({
            "file": self.file.display().to_string(),
            "lines": s.lines,
            "ais_sentences": ais_sentences,
            "other_nmea": s.other_nmea,
            "malformed": s.malformed,
            "bad_checksum": s.bad_checksum,
            "unknown_type": s.unknown_type,
            "dropped_fragments": s.dropped_fragments,
            "bad_position": s.bad_position,
            "decoded": s.decoded,
            "timing": {
                "source": timing.source.name(),
                "marks": timing.marks,
                "tagged": timing.tagged,
                "bad_time": timing.bad_time,
                "duration_s": duration,
            },
            "vessels": rows,
        })
    }

    /// The text report of `ais`: the counts, the timing and one line per vessel.
    fn text(&self, out: &mut String) {
        let (s, timing, duration, vessels, frame) =
            (&self.stats, &self.timing, self.duration, &self.vessels, &self.frame);
        let ais_sentences = self.ais_sentences();
        let local = |p: (f64, f64)| self.local(p);
        say!(
            out,
            "{}: {} lines over {duration:.1} s (timed by {})",
            self.file.display(),
            s.lines,
            timing.source.name()
        );
        say!(
            out,
            "AIS sentences {ais_sentences}, other NMEA {}, malformed {}, bad checksum {}, unknown type {}, dropped fragments {}, bad position {}; {} messages decoded",
            s.other_nmea,
            s.malformed,
            s.bad_checksum,
            s.unknown_type,
            s.dropped_fragments,
            s.bad_position,
            s.decoded
        );
        if timing.bad_time > 0 {
            say!(out, "{} lines left out: their tag block time (c:) is not a time in 1970-2100", timing.bad_time);
        }
        say!(
            out,
            "{:>10}  {:<20} {:>13} {:>5} {:>8} {:>8} {:>10} {:>11} {:>6} {:>6}{}",
            "MMSI",
            "name",
            "A,B,C,D (m)",
            "msgs",
            "first s",
            "last s",
            "lat",
            "lon",
            "SOG kn",
            "COG",
            if frame.is_some() { "  east m   north m" } else { "" }
        );
        for (mmsi, v) in vessels {
            let dims = v.dimensions.map_or("-".into(), |d| format!("{},{},{},{}", d[0], d[1], d[2], d[3]));
            let (lat, lon) =
                v.position.map_or(("-".into(), "-".into()), |p| (format!("{:.5}", p.0), format!("{:.5}", p.1)));
            let xy = v.position.and_then(local).map_or(String::new(), |p| format!(" {:>8.1} {:>9.1}", p.x, p.y));
            say!(
                out,
                "{mmsi:>10}  {:<20} {dims:>13} {:>5} {:>8.1} {:>8.1} {lat:>10} {lon:>11} {:>6} {:>6}{xy}",
                opt(&v.name),
                v.messages,
                v.first_s,
                v.last_s,
                opt(&v.sog_knots),
                opt(&v.cog_deg)
            );
        }
    }
}
