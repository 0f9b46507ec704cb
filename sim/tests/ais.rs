//! The AIS decoder against the real sentences and decoded values in `data/ais/`.

use proptest::prelude::*;
use serde_json::Value;
use sim::ais::{AisDecoder, AisMessage, LocalFrame, TargetTable};

fn samples() -> Vec<Value> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/ais/samples.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["samples"].as_array().unwrap().clone()
}

fn decode(sentences: &[&str]) -> (Vec<AisMessage>, sim::ais::AisStats) {
    let mut d = AisDecoder::new();
    let out: Vec<AisMessage> = sentences.iter().flat_map(|s| d.push_line(s)).collect();
    (out, d.stats())
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn every_sample_decodes_to_its_expected_values() {
    for s in samples() {
        let id = s["id"].as_str().unwrap();
        let sentences: Vec<&str> = s["sentences"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        let e = &s["expected"];
        let (out, stats) = decode(&sentences);
        if !s["checksum_valid"].as_bool().unwrap() {
            assert!(out.is_empty() && stats.bad_checksum == 1, "{id}: accepted a bad checksum");
            continue;
        }
        assert!(!out.is_empty(), "{id}: nothing decoded ({stats:?})");
        let num = |k: &str| e[k].as_f64();
        for m in &out {
            match m {
                AisMessage::Position(p) => {
                    assert_eq!(p.msg_type as u64, e["msg_type"].as_u64().unwrap(), "{id}");
                    if let Some(mmsi) = e["mmsi"].as_u64() {
                        assert_eq!(p.mmsi as u64, mmsi, "{id}");
                    }
                    if let Some(v) = num("speed") {
                        assert!(close(p.sog_knots.unwrap(), v, 1e-9), "{id}: speed {:?} vs {v}", p.sog_knots);
                    }
                    if let Some(v) = num("course") {
                        // 360 = not available
                        assert_eq!(p.cog_deg.unwrap_or(360.0), v, "{id}: course");
                    }
                    if let Some(v) = e["heading"].as_u64() {
                        assert_eq!(p.heading_deg.map_or(511, u64::from), v, "{id}: heading");
                    }
                    // position to 1e-4 arc minutes (the field's resolution): 1/600000 degree
                    for (key, got) in [("lat", p.lat_deg), ("lon", p.lon_deg)] {
                        if let Some(v) = num(key) {
                            assert!(close(got.unwrap() * 60.0, v * 60.0, 1e-4), "{id}: {key} {got:?} vs {v}");
                        }
                    }
                    for (key, got, tol) in [
                        ("lat_4dp", p.lat_deg, 5e-5),
                        ("lon_4dp", p.lon_deg, 5e-5),
                        ("lat_2dp", p.lat_deg, 5e-3),
                        ("lon_2dp", p.lon_deg, 5e-3),
                    ] {
                        if let Some(v) = num(key) {
                            assert!(close(got.unwrap(), v, tol), "{id}: {key}");
                        }
                    }
                    if let Some(v) = e["second"].as_u64() {
                        assert_eq!(p.second as u64, v, "{id}: second");
                    }
                    if let Some(v) = e["status"].as_u64() {
                        assert_eq!(p.status.map(u64::from), Some(v), "{id}: status");
                    }
                    if let Some(v) = e["accuracy"].as_bool() {
                        assert_eq!(p.accuracy, v, "{id}: accuracy");
                    }
                }
                AisMessage::Static(st) => {
                    if let Some(mmsi) = e["mmsi"].as_u64() {
                        assert_eq!(st.mmsi as u64, mmsi, "{id}");
                    }
                    let dims = [("to_bow", 0), ("to_stern", 1), ("to_port", 2), ("to_starboard", 3)];
                    for (key, k) in dims {
                        if let Some(v) = e[key].as_u64() {
                            assert_eq!(st.dimensions.map_or(0, |d| d[k]) as u64, v, "{id}: {key}");
                        }
                    }
                    if let Some(v) = e["shipname"].as_str() {
                        assert_eq!(st.name.as_deref(), Some(v), "{id}: name");
                    }
                    // a blank call sign (all '@') is no call sign
                    if let Some(v) = e["callsign"].as_str() {
                        assert_eq!(st.callsign.as_deref(), (!v.is_empty()).then_some(v), "{id}: callsign");
                    }
                    if let Some(v) = e["ship_type"].as_u64() {
                        assert_eq!(st.ship_type.map(u64::from), Some(v), "{id}: ship type");
                    }
                    if let Some(v) = num("draught") {
                        assert!(close(st.draught_m.unwrap(), v, 1e-9), "{id}: draught");
                    }
                    if let Some(v) = e["destination"].as_str() {
                        assert_eq!(st.destination.as_deref(), Some(v), "{id}: destination");
                    }
                    if let Some(v) = e["imo"].as_u64() {
                        assert_eq!(st.imo.map(u64::from), Some(v), "{id}: imo");
                    }
                    if let Some(v) = e["partno"].as_u64() {
                        assert_eq!(st.part.map(u64::from), Some(v), "{id}: part");
                    }
                }
            }
        }
    }
}

#[test]
fn a_two_part_message_decodes_in_either_order() {
    for s in samples().iter().filter(|s| s["msg_type"] == 5) {
        let mut parts: Vec<&str> = s["sentences"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        let (forward, _) = decode(&parts);
        parts.reverse();
        let (backward, stats) = decode(&parts);
        assert_eq!(forward.len(), 1);
        assert_eq!(forward, backward, "{}", s["id"]);
        assert_eq!(stats.decoded, 1);
    }
}

/// `!data*hh` with the correct checksum.
fn sentence(data: &str) -> String {
    format!("!{data}*{:02X}", data.bytes().fold(0u8, |a, b| a ^ b))
}

#[test]
fn bad_lines_are_counted_and_skipped() {
    let mut d = AisDecoder::new();
    let malformed = [
        String::new(),
        "hello".into(),
        "!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0".into(), // no checksum
        sentence("AIVDM,1,1,,B,,0"),                           // empty payload
        sentence("AIVDM,0,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0"), // zero count
        sentence("AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,6"), // fill > 5
        sentence("AIVDM,1,1,,B,15M67FC000G?ufbE`Fe|T@3n00Sa,0"), // '|' is not armouring
    ];
    for line in &malformed {
        assert!(d.push_line(line).is_empty(), "{line}");
    }
    assert_eq!(d.stats().malformed, malformed.len());
    // a valid NMEA sentence of another kind is counted as such, not as malformed
    assert!(d.push_line("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47").is_empty());
    assert_eq!((d.stats().other_nmea, d.stats().malformed), (1, malformed.len()));
    assert!(d.push_line("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5D").is_empty()); // checksum
    assert!(d.push_line(&sentence("AIVDM,1,1,,B,85M67FC000G?ufbE`FepT@3n00Sa,0")).is_empty()); // type 8
    assert!(d.push_line(&sentence("AIVDM,1,1,,B,15M67FC0,0")).is_empty()); // too short for type 1
    let s = d.stats();
    assert_eq!((s.lines, s.bad_checksum, s.unknown_type, s.decoded), (malformed.len() + 4, 1, 2, 0), "{s:?}");
    // and a good line still decodes afterwards
    assert_eq!(d.push_line("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C").len(), 1);
}

#[test]
fn the_table_merges_positions_and_dimensions_and_drops_the_silent() {
    let frame = LocalFrame::new(29.54, -88.81);
    let mut table = TargetTable::new(frame, 30.0);
    let mut d = AisDecoder::new();
    // a type 19 carries both; a type 1 from another vessel has no dimensions
    for (line, t) in [
        ("!AIVDM,1,1,,B,C5N3SRgPEnJGEBT>NhWAwwo862PaLELTBJ:V00000000S0D:R220,0*0B", 0.0),
        ("!AIVDM,1,1,,B,181:Kjh01ewHFRPDK1s3IRcn06sd,0*08", 20.0),
    ] {
        for m in d.push_line(line) {
            table.update(&m, t);
        }
    }
    let targets = table.targets(25.0);
    assert_eq!(targets.len(), 2);
    let rimes = targets.iter().find(|t| t.0 == 367059850).unwrap().1;
    // 8.7 kn on 335.9°, dead-reckoned 25 s from its report
    assert!((rimes.speed_mps - 8.7 * 1852.0 / 3600.0).abs() < 1e-9);
    assert_eq!(rimes.course_deg, 335.9);
    let model = planning::dynamic::DynamicModel::default();
    assert_eq!(model.safe_radius(&rimes), 2.0 * (5.0 + 21.0 + 4.0 + 4.0) / 2.0);
    let at_report = frame.to_local(29.543695, -88.8103916667);
    assert!(((rimes.position - at_report).norm() - rimes.speed_mps * 25.0).abs() < 0.05);
    // 31 s after its only report the first vessel is gone, the second is not
    table.drop_stale(31.0);
    assert_eq!(table.targets(31.0).iter().map(|t| t.0).collect::<Vec<_>>(), vec![538090443]);
}

#[test]
fn local_frame_distances_match_the_ellipsoid() {
    // 0.01° of latitude at 50° N is 1112.3 m on WGS84, 0.01° of longitude 717.0 m
    let f = LocalFrame::new(50.0, -4.0);
    let n = f.to_local(50.01, -4.0);
    let e = f.to_local(50.0, -3.99);
    assert!((n.y - 1112.3).abs() < 0.1 && n.x.abs() < 1e-6, "{n}");
    assert!((e.x - 717.0).abs() < 0.1, "{e}");
    // a parallel is not a straight line in the tangent plane: 717 m along it, it lies
    // x² tan φ / 2N = 4.8 cm north of the plane's east axis
    assert!((e.y - 717.0f64.powi(2) * 50f64.to_radians().tan() / (2.0 * 6_390_702.0)).abs() < 1e-3, "{e}");
    // across the antimeridian
    let g = LocalFrame::new(0.0, 179.999);
    assert!((g.to_local(0.0, -179.999).x - 222.6).abs() < 0.5);
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..120)) {
        let mut d = AisDecoder::new();
        let line = String::from_utf8_lossy(&bytes).to_string();
        d.push_line(&line);
        d.push_line(&format!("!AIVDM,1,1,,A,{line},0*00"));
        prop_assert_eq!(d.stats().lines, 2);
    }

    #[test]
    fn random_payloads_with_valid_framing_never_panic(payload in "[0-9:;<=>?@A-W`a-w]{1,90}", fill in 0u8..6, count in 1u8..3) {
        // a correct checksum, so every payload reaches the bit decoder
        let mut d = AisDecoder::new();
        for number in 1..=count {
            let data = format!("AIVDM,{count},{number},7,B,{payload},{fill}");
            let cs = data.bytes().fold(0u8, |a, b| a ^ b);
            d.push_line(&format!("!{data}*{cs:02X}"));
        }
        let s = d.stats();
        prop_assert_eq!(s.bad_checksum + s.malformed, 0);
    }
}

#[test]
fn a_type_5_message_cut_before_its_destination_decodes_without_it() {
    // 70 characters, no fill: 420 bits, two short of the destination's end (found by the
    // random-payload property: it read past the message)
    let data = format!("AIVDM,1,1,,A,5{},0", "1".repeat(69));
    let cs = data.bytes().fold(0u8, |a, b| a ^ b);
    let out = AisDecoder::new().push_line(&format!("!{data}*{cs:02X}"));
    assert_eq!(out.len(), 1, "{out:?}");
    let AisMessage::Static(s) = &out[0] else { panic!("{out:?}") };
    assert_eq!(s.destination, None);
    assert!(s.name.is_some());
}

#[test]
fn broadcasts_round_trip_through_the_decoder() {
    use sim::ais::Broadcast;
    let frame = LocalFrame::new(50.3, -4.1);
    let (lat, lon) = frame.to_geodetic(nalgebra::Vector2::new(120.0, -340.0));
    let b = Broadcast {
        mmsi: 235_000_001,
        lat_deg: lat,
        lon_deg: lon,
        sog_knots: 7.4,
        cog_deg: 359.96,
        second: 59,
        name: "WAM-V 2".into(),
        dimensions: [3, 2, 1, 1],
    };
    let out = AisDecoder::new().push_line(&b.sentence());
    assert_eq!(out.len(), 2);
    let (AisMessage::Position(p), AisMessage::Static(s)) = (&out[0], &out[1]) else { panic!("{out:?}") };
    assert_eq!((p.msg_type, p.mmsi, p.sog_knots, p.second), (19, 235_000_001, Some(7.4), 59));
    assert_eq!(p.cog_deg, Some(0.0)); // 359.96 rounds to 360.0 = 0.0
    let back = frame.to_local(p.lat_deg.unwrap(), p.lon_deg.unwrap());
    assert!((back - nalgebra::Vector2::new(120.0, -340.0)).norm() < 0.2, "{back}"); // 1/10000' is 0.19 m
    assert_eq!((s.name.as_deref(), s.dimensions), (Some("WAM-V 2"), Some([3, 2, 1, 1])));
}
