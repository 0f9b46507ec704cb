//! gpsd's JSON protocol (<https://gpsd.gitlab.io/gpsd/gpsd_json.html>), as a client reads it: after
//! `?WATCH={"enable":true,"json":true,"scaled":true};` gpsd streams one object per line; the own
//! fix comes as `TPV` (mode 2 or 3: latitude, longitude, `track` degrees, `speed` m/s), the
//! compass as `ATT` (`heading`), and decoded AIS as `AIS` (types 1-3, 18, 19 positions; 5, 19, 24
//! names and dimensions; scaled: knots and degrees, with the "not available" values of the
//! standard). Everything else gpsd sends (`VERSION`, `DEVICES`, `SKY`, ...) is [`Report::Other`].

use serde_json::Value;
use sim::ais::{AisMessage, PositionReport, StaticReport};

/// The command that starts gpsd's stream of JSON objects.
pub const WATCH: &str = "?WATCH={\"enable\":true,\"json\":true,\"scaled\":true};\n";

/// What one line of gpsd's stream says.
#[derive(Debug, Clone, PartialEq)]
pub enum Report {
    /// A position fix (`TPV` of mode 2 or 3).
    Fix {
        /// Latitude, degrees.
        lat_deg: f64,
        /// Longitude, degrees.
        lon_deg: f64,
        /// Course over ground, degrees, if known.
        course_deg: Option<f64>,
        /// Speed over ground, m/s, if known.
        speed_mps: Option<f64>,
    },
    /// `TPV` without a fix (mode 0 or 1).
    NoFix,
    /// A compass heading (`ATT`), degrees.
    Heading(f64),
    /// Decoded AIS (a type 19 gives both a position and static data).
    Ais(Vec<AisMessage>),
    /// Another class.
    Other(String),
}

/// One line of gpsd's stream; the error says what is missing or wrong.
///
/// ```
/// use live::gpsd::{Report, parse};
/// let tpv = r#"{"class":"TPV","mode":2,"lat":50.0,"lon":-4.0,"track":45.0,"speed":1.543}"#;
/// assert_eq!(parse(tpv)?, Report::Fix { lat_deg: 50.0, lon_deg: -4.0, course_deg: Some(45.0), speed_mps: Some(1.543) });
/// let ais = r#"{"class":"AIS","type":1,"mmsi":366053209,"scaled":true,"speed":10.5,"lon":-122.34,"lat":37.80,"course":219.3,"heading":511,"second":59}"#;
/// let Report::Ais(m) = parse(ais)? else { panic!() };
/// let sim::ais::AisMessage::Position(p) = &m[0] else { panic!() };
/// assert_eq!((p.mmsi, p.sog_knots, p.heading_deg), (366053209, Some(10.5), None));
/// # Ok::<(), String>(())
/// ```
pub fn parse(line: &str) -> Result<Report, String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("not JSON: {e}"))?;
    let class = v["class"].as_str().ok_or("no \"class\"")?;
    let num = |k: &str| v[k].as_f64();
    match class {
        "TPV" => match v["mode"].as_u64() {
            Some(2 | 3) => Ok(Report::Fix {
                lat_deg: num("lat").ok_or("TPV of mode 2 or 3 without \"lat\"")?,
                lon_deg: num("lon").ok_or("TPV of mode 2 or 3 without \"lon\"")?,
                course_deg: num("track"),
                speed_mps: num("speed"),
            }),
            _ => Ok(Report::NoFix),
        },
        "ATT" => match num("heading") {
            Some(h) => Ok(Report::Heading(h)),
            None => Ok(Report::Other("ATT without a heading".into())),
        },
        "AIS" => ais(&v).map(Report::Ais),
        other => Ok(Report::Other(other.to_string())),
    }
}

/// An `AIS` object (scaled) as the decoder's messages.
fn ais(v: &Value) -> Result<Vec<AisMessage>, String> {
    let kind = v["type"].as_u64().ok_or("AIS without \"type\"")? as u8;
    let mmsi = v["mmsi"].as_u64().filter(|m| *m <= 999_999_999).ok_or("AIS without a 9-digit \"mmsi\"")? as u32;
    if v["scaled"] == false {
        return Err("AIS not scaled: watch with \"scaled\":true".into());
    }
    let num = |k: &str| v[k].as_f64();
    let mut out = vec![];
    if matches!(kind, 1..=3 | 18 | 19) {
        // the standard's "not available": 91° latitude, 181° longitude, 102.3 kn, 360°, heading 511
        let lat = num("lat").filter(|x| x.abs() <= 90.0);
        let lon = num("lon").filter(|x| x.abs() <= 180.0);
        out.push(AisMessage::Position(PositionReport {
            msg_type: kind,
            mmsi,
            lat_deg: lat,
            lon_deg: lon,
            lat_raw: lat.map_or(91 * 600_000, |x| (x * 600_000.0).round() as i32),
            lon_raw: lon.map_or(181 * 600_000, |x| (x * 600_000.0).round() as i32),
            sog_knots: num("speed").filter(|s| (0.0..102.25).contains(s)),
            cog_deg: num("course").filter(|c| (0.0..360.0).contains(c)),
            heading_deg: v["heading"].as_u64().filter(|h| *h < 360).map(|h| h as u16),
            second: v["second"].as_u64().unwrap_or(60).min(63) as u8,
            status: v["status"].as_u64().map(|s| s as u8),
            accuracy: v["accuracy"].as_bool().unwrap_or(false),
        }));
    }
    if matches!(kind, 5 | 19 | 24) {
        let dim = |k: &str| v[k].as_u64().map(|d| d.min(511) as u16);
        let dimensions = match (dim("to_bow"), dim("to_stern"), dim("to_port"), dim("to_starboard")) {
            (Some(a), Some(b), Some(c), Some(d)) => Some([a, b, c, d]),
            _ => None,
        };
        let text =
            |k: &str| v[k].as_str().map(|s| s.trim_end_matches(['@', ' ']).to_string()).filter(|s| !s.is_empty());
        out.push(AisMessage::Static(StaticReport {
            msg_type: kind,
            mmsi,
            name: text("shipname"),
            callsign: text("callsign"),
            ship_type: v["shiptype"].as_u64().map(|t| t as u8),
            dimensions,
            draught_m: num("draught"),
            destination: text("destination"),
            imo: v["imo"].as_u64().map(|i| i as u32),
            part: v["part"].as_u64().map(|p| p as u8),
        }));
    }
    Ok(out)
}
