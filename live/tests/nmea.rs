//! The own-ship fix from real-world sentences (the NMEA reference examples), the refusals counted
//! by reason, jumps held until confirmed, and the outgoing sentences checksummed and read back.

use approx::assert_abs_diff_eq;
use live::nmea::{FixStats, KNOT_MPS, Order, OwnShipFix, Rejected, checksum};
use nalgebra::Vector2;
use sim::ais::LocalFrame;
use sim::ais::nmea::checked_body;

/// The NMEA 0183 reference example's place: 48°07.038' N, 11°31.000' E.
fn munich() -> LocalFrame {
    LocalFrame::new(48.0 + 7.038 / 60.0, 11.0 + 31.0 / 60.0)
}

#[test]
fn the_reference_sentences_make_a_fix() -> Result<(), Rejected> {
    let mut fix = OwnShipFix::new(munich());
    assert!(fix.state(0.0).is_none());
    fix.push("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A", 0.0)?;
    let s = fix.state(0.0).expect("a fix");
    assert_abs_diff_eq!(s.position.norm(), 0.0, epsilon = 1e-6);
    assert_abs_diff_eq!(s.speed_mps, 22.4 * KNOT_MPS, epsilon = 1e-12);
    assert_abs_diff_eq!(s.course_deg, 84.4, epsilon = 1e-12);
    // dead-reckoned: 2 s later it is 2 s along course 84.4°
    let later = fix.state(2.0).expect("a fix");
    let c = 84.4f64.to_radians();
    assert_abs_diff_eq!(later.position.x, 2.0 * 22.4 * KNOT_MPS * c.sin(), epsilon = 1e-9);
    assert_abs_diff_eq!(later.age_s, 2.0);
    fix.push("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47", 1.0)?;
    fix.push("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48", 1.0)?;
    let s = fix.state(1.0).expect("a fix");
    assert_abs_diff_eq!(s.course_deg, 54.7);
    assert_abs_diff_eq!(s.speed_mps, 5.5 * KNOT_MPS, epsilon = 1e-12);
    fix.push("$HEHDT,274.07,T*19", 1.0)?;
    fix.push("$HEROT,-120.0,A*05", 1.0)?;
    let s = fix.state(2.0).expect("a fix");
    assert_eq!(s.heading_deg, Some(274.07));
    assert_eq!(s.rate_of_turn_dps, Some(-2.0));
    // heading and rate of turn go stale
    assert_eq!(fix.state(10.0).expect("a fix").heading_deg, None);
    Ok(())
}

#[test]
fn refusals_are_counted_by_reason_and_never_fatal() {
    let mut fix = OwnShipFix::new(munich());
    let lines = [
        ("garbage", "not an NMEA sentence"),
        ("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*00", "checksum"),
        ("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C", "AIS"),
        ("$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74", "GSV"),
        ("$GPRMC,123519,V,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*7D", "no valid fix"),
    ];
    for (line, why) in lines {
        let e = fix.push(line, 0.0).unwrap_err().to_string();
        assert!(e.contains(why), "{line}: {e}");
    }
    // a latitude beyond 90°, with a good checksum
    let data = "GPGGA,123519,9107.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
    let bad = format!("${data}*{:02X}", checksum(data));
    let e = fix.push(&bad, 0.0).unwrap_err().to_string();
    assert!(e.contains("GGA field 2: '9107.038'"), "{e}");
    assert_eq!(
        fix.stats(),
        FixStats { accepted: 0, malformed: 1, bad_checksum: 1, ignored: 2, no_fix: 1, invalid: 1, jumps: 0 }
    );
    assert!(fix.state(0.0).is_none());
}

#[test]
fn a_jump_is_held_until_a_second_fix_confirms_it() -> Result<(), Rejected> {
    let frame = munich();
    let mut fix = OwnShipFix::new(frame);
    let gga = |p: Vector2<f64>| {
        let (lat, lon) = frame.to_geodetic(p);
        let m = |d: f64| (d.floor(), (d - d.floor()) * 60.0);
        let ((la, lam), (lo, lom)) = (m(lat), m(lon));
        let data = format!(
            "GPGGA,120000,{:02}{:07.4},N,{:03}{:07.4},E,1,08,0.9,0.0,M,0.0,M,,",
            la as u32, lam, lo as u32, lom
        );
        format!("${data}*{:02X}", checksum(&data))
    };
    fix.push(&gga(Vector2::new(0.0, 0.0)), 0.0)?;
    fix.push(&gga(Vector2::new(5.0, 0.0)), 1.0)?;
    // 3 km in a second: held back
    let e = fix.push(&gga(Vector2::new(3000.0, 0.0)), 2.0).unwrap_err();
    assert!(matches!(e, Rejected::Jump { .. }), "{e}");
    assert_abs_diff_eq!(fix.state(2.0).expect("a fix").position.x, 5.0, epsilon = 0.2);
    // a second fix agreeing with the jump: it was real (the receiver re-acquired)
    fix.push(&gga(Vector2::new(3004.0, 0.0)), 3.0)?;
    assert_abs_diff_eq!(fix.state(3.0).expect("a fix").position.x, 3004.0, epsilon = 0.2);
    assert_eq!(fix.stats().jumps, 1);
    Ok(())
}

#[test]
fn orders_are_checksummed_sentences_that_read_back() {
    let frame = munich();
    let all = [
        Order::HeadingSpeed { heading_deg: 365.0, speed_mps: 4.0 },
        Order::Leg {
            own: Vector2::new(10.0, 0.0),
            from: Vector2::new(0.0, -1000.0),
            to: Vector2::new(0.0, 1000.0),
            to_id: "P001".into(),
            arrival_m: 20.0,
            frame,
        },
        Order::Route {
            id: "plan".into(),
            points: (0..10).map(|i| Vector2::new(100.0 * i as f64, 50.0)).collect(),
            frame,
        },
    ];
    for order in &all {
        for s in order.sentences("EC") {
            assert!(checked_body(&s).is_ok(), "{s}");
            assert!(s.len() <= 82, "NMEA 0183 allows 82 characters: {s}");
        }
    }
    let hsc = all[0].sentences("EC");
    assert!(hsc[0].starts_with("$ECHSC,5.0,T,,M*"), "{}", hsc[0]);
    assert!(hsc[1].starts_with("$PDGPS,7.78,N,4.00,M*"), "{}", hsc[1]);
    // 10 m east of a leg running north: steer left, 10 m of cross-track error, bearing 000/about 359.4
    let leg = all[1].sentences("EC");
    assert!(leg[0].starts_with("$ECXTE,A,A,0.005,L,N,A*"), "{}", leg[0]);
    assert!(leg[1].starts_with("$ECAPB,A,A,0.005,L,N,V,V,0.0,T,P001,359.4,T,"), "{}", leg[1]);
    // the route: ten WPLs, then RTE in two sentences (8 names at most each); the WPL reads back
    let route = all[2].sentences("EC");
    assert_eq!(route.iter().filter(|s| s.starts_with("$ECWPL")).count(), 10);
    assert!(route[10].starts_with("$ECRTE,2,1,c,plan,P000,P001,P002,P003,P004,P005,P006,P007*"), "{}", route[10]);
    assert!(route[11].starts_with("$ECRTE,2,2,c,plan,P008,P009*"), "{}", route[11]);
    let mut fix = OwnShipFix::new(frame);
    let wpl = &route[3]; // P003 at (300, 50)
    let f: Vec<&str> = checked_body(wpl).expect("checksum").split(',').collect();
    let gga_data = format!("GPGGA,120000,{},{},{},{},1,08,0.9,0.0,M,0.0,M,,", f[1], f[2], f[3], f[4]);
    fix.push(&format!("${gga_data}*{:02X}", checksum(&gga_data)), 0.0).expect("a GGA of the WPL's position");
    let p = fix.state(0.0).expect("a fix").position;
    assert!((p - Vector2::new(300.0, 50.0)).norm() < 0.2, "{p:?}");
}
