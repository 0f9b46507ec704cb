//! Logs without tag blocks are timed from their own contents: a 40 s recording of 1,500 lines
//! (1 Hz GNSS fixes among AIS reports, as a deck receiver logs them) replays in 40 s, not 1,500;
//! without GNSS sentences the AIS reports' UTC seconds time it, across a minute boundary and with
//! late reports; and the decoder counts the GNSS sentences as other NMEA, not as malformed.

use sim::ais::replay::{TimeSource, timed_lines};
use sim::ais::{AisDecoder, Broadcast};

fn nmea(data: &str) -> String {
    format!("${data}*{:02X}", data.bytes().fold(0u8, |a, b| a ^ b))
}

fn rmc(t: u32) -> String {
    let (h, m, s) = (t / 3600, t / 60 % 60, t % 60);
    nmea(&format!("GPRMC,{h:02}{m:02}{s:02}.00,A,5006.000,N,00412.000,W,5.0,270.0,151226,,,A"))
}

fn report(mmsi: u32, second: u8) -> String {
    Broadcast {
        mmsi,
        lat_deg: 50.1,
        lon_deg: -4.2,
        sog_knots: 8.0,
        cog_deg: 90.0,
        second,
        name: "T".into(),
        dimensions: [10, 5, 2, 2],
    }
    .sentence()
}

/// 40 s starting at 23:59:40 (so the log crosses midnight), 37 AIS lines after each fix.
fn deck_log() -> String {
    let start = 23 * 3600 + 59 * 60 + 40;
    let mut text = String::new();
    for k in 0..40 {
        text.push_str(&rmc((start + k) % 86_400));
        text.push('\n');
        for j in 0..36 {
            text.push_str(&report(200_000_000 + j, ((40 + k) % 60) as u8));
            text.push('\n');
        }
        text.push_str("$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74\n");
    }
    text
}

#[test]
fn a_gnss_and_ais_log_without_tags_replays_in_its_own_time() {
    let text = deck_log();
    let (lines, stats) = timed_lines(&text);
    assert_eq!(stats.lines, 1_520);
    assert_eq!(stats.source, TimeSource::NmeaTime);
    assert_eq!(stats.marks, 40);
    let last = lines.last().unwrap().0;
    assert_eq!(last, 39.0, "the replay spans the recording's 39 s, not one second per line");
    // every AIS line is replayed at the fix before it
    assert!(lines.windows(2).all(|w| w[1].0 >= w[0].0));
    let mut d = AisDecoder::new();
    for (_, l) in &lines {
        d.push_line(l);
    }
    let s = d.stats();
    assert_eq!((s.decoded, s.other_nmea, s.malformed, s.bad_checksum), (2_880, 80, 0, 0), "{s:?}"); // type 19: a position and a static message each
}

#[test]
fn without_gnss_the_ais_seconds_time_the_log() {
    // seconds 55..59, then 0..4 of the next minute; one report 20 s late among them
    let mut text = String::new();
    for s in (55..60).chain(0..5) {
        text.push_str(&report(1, s));
        text.push('\n');
        if s == 2 {
            text.push_str(&report(2, 42)); // a vessel's stale fix: does not move the clock back
            text.push('\n');
        }
    }
    let (lines, stats) = timed_lines(&text);
    assert_eq!(stats.source, TimeSource::AisSecond);
    let times: Vec<f64> = lines.iter().map(|l| l.0).collect();
    assert_eq!(times, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.0, 8.0, 9.0]);
}

#[test]
fn a_log_with_no_time_at_all_falls_back_to_line_order() {
    let (lines, stats) = timed_lines("hello\nworld\n!AIVDM,1,1,,B,X,0*00\n");
    assert_eq!(stats.source, TimeSource::LineOrder);
    assert_eq!(lines.iter().map(|l| l.0).collect::<Vec<_>>(), vec![0.0, 1.0, 2.0]);
}
