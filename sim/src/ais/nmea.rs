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
