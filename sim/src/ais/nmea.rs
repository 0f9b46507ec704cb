//! The NMEA 0183 sentence frame shared by AIS and other instruments: the checksum, the sentence
//! name, and the UTC time of day carried by the GNSS sentences (`RMC`, `GGA`, `GLL`, `ZDA`), which
//! times a recorded log that has no tag blocks ([`crate::ais::replay`]).

/// Why a line is not a sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bad {
    /// Not of the form `$data*hh` or `!data*hh`.
    Malformed,
    /// The checksum does not match.
    Checksum,
}

/// Strips a leading tag block (`\\...\\`).
pub fn without_tag_block(line: &str) -> Option<&str> {
    let line = line.trim();
    match line.strip_prefix('\\') {
        Some(rest) => rest.split_once('\\').map(|(_, s)| s),
        None => Some(line),
    }
}

/// The data between `$`/`!` and `*` of a sentence whose checksum (the XOR of that data) matches.
///
/// ```
/// use sim::ais::nmea::{checked_body, Bad};
/// let rmc = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
/// assert!(checked_body(rmc)?.starts_with("GPRMC,123519"));
/// assert_eq!(checked_body("$GPRMC,123519*00"), Err(Bad::Checksum));
/// assert_eq!(checked_body("hello"), Err(Bad::Malformed));
/// # Ok::<(), Bad>(())
/// ```
pub fn checked_body(line: &str) -> Result<&str, Bad> {
    let line = without_tag_block(line).ok_or(Bad::Malformed)?;
    let body = line.strip_prefix('!').or_else(|| line.strip_prefix('$')).ok_or(Bad::Malformed)?;
    let (data, cs) = body.rsplit_once('*').ok_or(Bad::Malformed)?;
    let cs = u8::from_str_radix(cs.get(..2).ok_or(Bad::Malformed)?, 16).map_err(|_| Bad::Malformed)?;
    if data.bytes().fold(0u8, |a, b| a ^ b) != cs {
        return Err(Bad::Checksum);
    }
    Ok(data)
}

/// Whether `name` is an NMEA sentence address: a two-letter talker and a three-letter formatter
/// (`GPRMC`), or a proprietary `P…` address, upper-case letters and digits.
pub fn is_sentence_name(name: &str) -> bool {
    let ok = !name.is_empty() && name.bytes().all(|b| b.is_ascii_uppercase() || b.is_ascii_digit());
    ok && (name.len() == 5 || (name.starts_with('P') && name.len() <= 9))
}

/// The receiver time of a GateHouse `$PGHP,1,…` timestamp sentence (the proprietary sentence that
/// precedes each AIS sentence in GateHouse base-station feeds, the Danish Maritime Authority's among
/// them): `$PGHP,1,YYYY,M,D,h,m,s,ms,…` as UNIX seconds; `None` for any other line, a bad
/// checksum or a date outside 1970–2099.
///
/// ```
/// let t = sim::ais::nmea::gatehouse_time("$PGHP,1,2010,6,11,11,46,11,390,231,45,992190934,1,2B*5B");
/// assert_eq!(t, Some(1_276_256_771.39)); // 2010-06-11 11:46:11.390 UTC
/// assert_eq!(sim::ais::nmea::gatehouse_time("$PGHP,1,2010,6,11,11,46,11,390,231,45,992190934,1,2B*00"), None);
/// ```
pub fn gatehouse_time(line: &str) -> Option<f64> {
    let data = checked_body(line).ok()?;
    let f: Vec<&str> = data.split(',').collect();
    if f.first() != Some(&"PGHP") || f.get(1) != Some(&"1") {
        return None;
    }
    let num = |k: usize| f.get(k).and_then(|v| v.trim().parse::<i64>().ok());
    let (y, mo, d, h, mi, s, ms) = (num(2)?, num(3)?, num(4)?, num(5)?, num(6)?, num(7)?, num(8).unwrap_or(0));
    let ok = (1970..2100).contains(&y)
        && (1..=12).contains(&mo)
        && (1..=31).contains(&d)
        && (0..24).contains(&h)
        && (0..60).contains(&mi)
        && (0..=60).contains(&s)
        && (0..1000).contains(&ms);
    ok.then(|| (days_from_civil(y, mo, d) * 86_400 + h * 3600 + mi * 60 + s) as f64 + ms as f64 / 1000.0)
}

/// Days from 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if m > 2 { -3 } else { 9 }) + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// `hhmmss[.ss]` as seconds of the day.
fn time_of_day(field: &str) -> Option<f64> {
    if field.len() < 6 || !field.is_char_boundary(6) {
        return None;
    }
    let (h, m, s) =
        (field[..2].parse::<u32>().ok()?, field[2..4].parse::<u32>().ok()?, field[4..].parse::<f64>().ok()?);
    (h < 24 && m < 60 && (0.0..61.0).contains(&s)).then(|| f64::from(h * 3600 + m * 60) + s)
}

/// The UTC time of day, seconds, carried by a valid `RMC`, `GGA`, `GLL` or `ZDA` sentence (any
/// talker), or `None`.
///
/// ```
/// let t = sim::ais::nmea::utc_time_of_day("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
/// assert_eq!(t, Some(12.0 * 3600.0 + 35.0 * 60.0 + 19.0));
/// ```
pub fn utc_time_of_day(line: &str) -> Option<f64> {
    let data = checked_body(line).ok()?;
    let f: Vec<&str> = data.split(',').collect();
    let name = f.first()?;
    if name.len() != 5 {
        return None;
    }
    match &name[2..] {
        "RMC" | "GGA" | "ZDA" => time_of_day(f.get(1)?),
        "GLL" => time_of_day(f.get(5)?),
        _ => None,
    }
}
