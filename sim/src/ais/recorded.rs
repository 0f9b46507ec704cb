//! The vessels of a recorded AIS stream as they went: each MMSI's reported positions and
//! velocities in time order, with its name and dimensions as heard, so that a replayed mission is
//! judged against where the traffic actually sailed (not a constant-velocity guess).

use colregs::checker::{Motion, TrackSample};
use planning::dynamic::{TargetSize, course_to_unit};

use super::{AisDecoder, AisMessage, LocalFrame};

/// One vessel of a recorded stream.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedVessel {
    /// Its MMSI.
    pub mmsi: u32,
    /// Its name, from type 5, 19 or 24 reports.
    pub name: Option<String>,
    /// Its AIS dimensions (to bow, stern, port, starboard, metres), from the same.
    pub dimensions: Option<[u16; 4]>,
    /// Every position report with a position, in time order: the position in the local frame and
    /// the velocity over ground (course over ground, else the heading; stopped without either).
    pub samples: Vec<TrackSample>,
}

impl RecordedVessel {
    /// Its size: the AIS dimensions, or `default` where none were heard.
    pub fn size(&self, default: TargetSize) -> TargetSize {
        match self.dimensions {
            Some([a, b, c, d]) => TargetSize::Ais { a: a.into(), b: b.into(), c: c.into(), d: d.into() },
            None => default,
        }
    }

    /// Its motion as recorded, for the checker ([`colregs::checker::check_motions`]), sized as
    /// [`size`](RecordedVessel::size).
    pub fn motion(&self, default: TargetSize) -> Motion {
        Motion::Recorded { size: self.size(default), samples: self.samples.clone() }
    }
}

/// The vessels of a timed stream (`(t, line)` as [`timed_lines`](super::replay::timed_lines)
/// gives them), positions in `frame`, by MMSI; a vessel with no position report is left out.
///
/// ```
/// use sim::ais::LocalFrame;
/// use sim::ais::recorded::recorded_vessels;
/// let lines = vec![(0.0, "!AIVDM,1,1,,B,181:Kjh01ewHFRPDK1s3IRcn06sd,0*08".to_string())];
/// let v = recorded_vessels(&lines, &LocalFrame::new(37.8, -122.4));
/// assert_eq!((v.len(), v[0].samples.len()), (1, 1));
/// ```
pub fn recorded_vessels(lines: &[(f64, String)], frame: &LocalFrame) -> Vec<RecordedVessel> {
    let mut decoder = AisDecoder::new();
    let mut vessels: std::collections::BTreeMap<u32, RecordedVessel> = Default::default();
    for (t, line) in lines {
        for m in decoder.push_line(line) {
            match m {
                AisMessage::Position(p) => {
                    let (Some(lat), Some(lon)) = (p.lat_deg, p.lon_deg) else { continue };
                    let speed = p.sog_knots.unwrap_or(0.0) * 1852.0 / 3600.0;
                    let velocity = match p.cog_deg.or(p.heading_deg.map(f64::from)) {
                        Some(course) => course_to_unit(course) * speed,
                        None => Default::default(),
                    };
                    let v = vessels.entry(p.mmsi).or_insert_with(|| blank(p.mmsi));
                    v.samples.push(TrackSample { t_s: *t, position: frame.to_local(lat, lon), velocity });
                }
                AisMessage::Static(s) => {
                    let v = vessels.entry(s.mmsi).or_insert_with(|| blank(s.mmsi));
                    v.name = s.name.filter(|n| !n.is_empty()).or(v.name.take());
                    v.dimensions = s.dimensions.or(v.dimensions);
                }
            }
        }
    }
    let mut out: Vec<RecordedVessel> = vessels.into_values().filter(|v| !v.samples.is_empty()).collect();
    for v in &mut out {
        // in time order, whatever order the log kept (a stable sort keeps equal times as heard)
        v.samples.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    }
    out
}

fn blank(mmsi: u32) -> RecordedVessel {
    RecordedVessel { mmsi, name: None, dimensions: None, samples: vec![] }
}
