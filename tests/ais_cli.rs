//! `dgpmp2 ais`: a log is inspected without a mission; counts, timing source and the vessel table,
//! and bad input named.

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dgpmp2")).args(args).output().expect("dgpmp2 runs")
}

fn nmea(lead: char, data: &str) -> String {
    format!("{lead}{data}*{:02X}", data.bytes().fold(0u8, |a, b| a ^ b))
}

/// The test log, written to a file of its own per `tag` (tests run in parallel and remove theirs).
fn log(tag: &str) -> std::path::PathBuf {
    let b = |second: u8| sim::ais::Broadcast {
        mmsi: 235_000_001,
        lat_deg: 50.1,
        lon_deg: -4.2,
        sog_knots: 7.5,
        cog_deg: 45.0,
        second,
        name: "PILOT".into(),
        dimensions: [12, 4, 2, 3],
    };
    let mut text = String::new();
    for k in 0..10u8 {
        text.push_str(&nmea('$', &format!("GPGGA,0930{k:02},5006.000,N,00412.000,W,1,08,0.9,5.0,M,46.9,M,,")));
        text.push('\n');
        text.push_str(&b(k).sentence());
        text.push('\n');
        text.push_str("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\n");
    }
    text.push_str("not nmea at all\n");
    text.push_str("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5D\n"); // bad checksum
    let path = std::env::temp_dir().join(format!("dgpmp2-ais-{tag}-{}.nmea", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_log_is_counted_timed_and_tabled() {
    let path = log("table");
    let out = run(&["ais", path.to_str().unwrap(), "--json", "--datum", "50.1,-4.2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["lines"], 32);
    assert_eq!((v["ais_sentences"].as_u64(), v["other_nmea"].as_u64()), (Some(20), Some(10)), "{v}");
    assert_eq!((v["malformed"].as_u64(), v["bad_checksum"].as_u64()), (Some(1), Some(1)));
    assert_eq!(v["timing"]["source"], "nmea_time");
    assert_eq!(v["timing"]["duration_s"], 9.0);
    let vessels = v["vessels"].as_array().unwrap();
    assert_eq!(vessels.len(), 2);
    let pilot = vessels.iter().find(|x| x["mmsi"] == 235_000_001).unwrap();
    assert_eq!(pilot["name"], "PILOT");
    assert_eq!(pilot["dimensions_m"], serde_json::json!([12, 4, 2, 3]));
    assert_eq!((pilot["first_s"].as_f64(), pilot["last_s"].as_f64()), (Some(0.0), Some(9.0)));
    assert_eq!(pilot["sog_knots"], 7.5);
    // at the datum itself: the local position is the origin
    let local = pilot["local_m"].as_array().unwrap();
    assert!(local.iter().all(|c| c.as_f64().unwrap().abs() < 0.5), "{local:?}");
    let text = run(&["ais", path.to_str().unwrap()]);
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(t.contains("timed by nmea_time") && t.contains("PILOT") && t.contains("235000001"), "{t}");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn bad_input_is_named() {
    let missing = run(&["ais", "/no/such/log.nmea"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/no/such/log.nmea"));
    let path = log("bad");
    let bad = run(&["ais", path.to_str().unwrap(), "--datum", "95,0"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("latitude -90..90"));
    let _ = std::fs::remove_file(&path);
}
