//! The live target picture: dead reckoning, silence, range, the own MMSI, jumps, implausible
//! speeds and a flood of new MMSIs, each with its alarm, and nothing growing without bound.

use live::tracker::{Alarm, Tracker, TrackerSettings};
use nalgebra::Vector2;
use sim::ais::{Broadcast, LocalFrame};

const DATUM: (f64, f64) = (59.9, 10.6);

fn frame() -> LocalFrame {
    LocalFrame::new(DATUM.0, DATUM.1)
}

/// The type-19 sentence of a vessel at local `p`.
fn report(mmsi: u32, p: Vector2<f64>, sog_knots: f64, cog_deg: f64) -> String {
    let (lat, lon) = frame().to_geodetic(p);
    Broadcast {
        mmsi,
        lat_deg: lat,
        lon_deg: lon,
        sog_knots,
        cog_deg,
        second: 0,
        name: "T".into(),
        dimensions: [20, 10, 4, 4],
    }
    .sentence()
}

#[test]
fn tracks_are_dead_reckoned_ranged_and_expired() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings { max_range_m: 5000.0, ..Default::default() })?;
    let own = Vector2::zeros();
    assert!(t.push_line(&report(1, Vector2::new(1000.0, 0.0), 10.0, 0.0), 0.0, Some(own)).is_empty());
    t.push_line(&report(2, Vector2::new(9000.0, 0.0), 10.0, 0.0), 0.0, Some(own));
    let targets = t.targets(10.0, own);
    assert_eq!(targets.len(), 1, "the one 9 km away is out of range");
    let (mmsi, target) = &targets[0];
    assert_eq!(*mmsi, 1);
    // 10 s north at 10 kn; 30 m long from the AIS dimensions
    assert!(
        (target.position - Vector2::new(1000.0, 10.0 * 10.0 * 1852.0 / 3600.0)).norm() < 1.0,
        "{:?}",
        target.position
    );
    assert_eq!(target.size.length(), 30.0);
    // class B (type 19) at 10 kn reports every 30 s: gone after three missed reports
    t.expire(89.0);
    assert_eq!(t.tracks().count(), 2);
    t.expire(91.0);
    assert_eq!(t.tracks().count(), 0);
    assert_eq!(t.stats().expired, 2);
    Ok(())
}

/// A class A position report (type 1) of a vessel at local `p`, decoded.
fn class_a(mmsi: u32, p: Vector2<f64>, sog_knots: f64, status: u8) -> sim::ais::AisMessage {
    let (lat, lon) = frame().to_geodetic(p);
    sim::ais::AisMessage::Position(sim::ais::PositionReport {
        msg_type: 1,
        mmsi,
        lat_deg: Some(lat),
        lon_deg: Some(lon),
        lat_raw: (lat * 600_000.0) as i32,
        lon_raw: (lon * 600_000.0) as i32,
        sog_knots: Some(sog_knots),
        cog_deg: Some(90.0),
        heading_deg: None,
        second: 0,
        status: Some(status),
        accuracy: true,
    })
}

/// A silent ship is not dead-reckoned for minutes: each class and speed expires after three of
/// its own reporting intervals (ITU-R M.1371), an anchored one after the three-minute silence.
#[test]
fn silence_is_judged_by_the_reporting_rate_of_the_class_and_speed() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings::default())?;
    let own = Vector2::zeros();
    t.push_message(&class_a(1, Vector2::new(500.0, 0.0), 20.0, 0), 0.0, Some(own)); // every 6 s
    t.push_message(&class_a(2, Vector2::new(800.0, 0.0), 8.0, 0), 0.0, Some(own)); // every 10 s
    t.push_message(&class_a(3, Vector2::new(900.0, 0.0), 0.0, 1), 0.0, Some(own)); // at anchor
    t.push_line(&report(4, Vector2::new(600.0, 0.0), 8.0, 0.0), 0.0, Some(own)); // class B, 30 s
    let alive = |t: &Tracker, at: f64| {
        let mut ids: Vec<u32> = t.targets(at, own).into_iter().map(|x| x.0).collect();
        ids.sort();
        ids
    };
    assert_eq!(alive(&t, 17.0), vec![1, 2, 3, 4]);
    assert_eq!(alive(&t, 19.0), vec![2, 3, 4]);
    assert_eq!(alive(&t, 31.0), vec![3, 4]);
    assert_eq!(alive(&t, 91.0), vec![3]);
    assert_eq!(alive(&t, 181.0), Vec::<u32>::new());
    t.expire(31.0);
    assert_eq!(t.stats().expired, 2);
    Ok(())
}

#[test]
fn the_own_mmsi_is_never_a_target_and_heard_elsewhere_is_an_alarm() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings { own_mmsi: Some(7), ..Default::default() })?;
    let own = Vector2::new(10.0, 10.0);
    assert!(t.push_line(&report(7, own, 5.0, 90.0), 0.0, Some(own)).is_empty());
    let a = t.push_line(&report(7, Vector2::new(4000.0, 0.0), 5.0, 90.0), 1.0, Some(own));
    assert!(matches!(a[..], [Alarm::OwnMmsiElsewhere { metres }] if metres > 3900.0), "{a:?}");
    assert!(t.targets(1.0, own).is_empty());
    assert_eq!(t.stats().own, 2);
    Ok(())
}

#[test]
fn a_jump_is_held_until_confirmed_and_a_100_knot_target_is_not_planned() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings::default())?;
    let own = Vector2::zeros();
    t.push_line(&report(3, Vector2::new(500.0, 0.0), 0.0, 0.0), 0.0, Some(own));
    let a = t.push_line(&report(3, Vector2::new(5500.0, 0.0), 0.0, 0.0), 10.0, Some(own));
    assert!(matches!(a[..], [Alarm::Jump { mmsi: 3, .. }]), "{a:?}");
    assert!((t.targets(10.0, own)[0].1.position.x - 500.0).abs() < 1.0, "held at its last plausible place");
    t.push_line(&report(3, Vector2::new(5505.0, 0.0), 0.0, 0.0), 20.0, Some(own));
    assert!((t.targets(20.0, own)[0].1.position.x - 5505.0).abs() < 1.0, "confirmed");
    let a = t.push_line(&report(4, Vector2::new(0.0, 800.0), 100.0, 180.0), 20.0, Some(own));
    assert!(matches!(a[..], [Alarm::TooFast { mmsi: 4, .. }]), "{a:?}");
    assert_eq!(t.targets(20.0, own).iter().filter(|(m, _)| *m == 4).count(), 0);
    // alarms are kept with their times
    assert_eq!(t.alarms().count(), 2);
    Ok(())
}

#[test]
fn a_flood_of_new_mmsis_is_bounded_and_alarmed() -> Result<(), String> {
    let settings = TrackerSettings { max_tracks: 300, max_new_per_minute: 100, ..Default::default() };
    let mut t = Tracker::new(frame(), settings)?;
    let own = Vector2::zeros();
    let mut floods = 0;
    for i in 0..5000u32 {
        let p = Vector2::new(100.0 + (i % 100) as f64 * 50.0, (i / 100) as f64 * 50.0);
        let a = t.push_line(&report(100_000 + i, p, 5.0, 0.0), i as f64 * 0.01, Some(own));
        floods += a.iter().filter(|a| matches!(a, Alarm::Flood { .. })).count();
    }
    assert_eq!(t.tracks().count(), 100, "one minute's allowance");
    assert_eq!(floods, 1, "one alarm per minute");
    assert_eq!(t.stats().refused, 4900);
    // over ten minutes the cap holds the picture at 300, the nearest kept
    for i in 0..2000u32 {
        let p = Vector2::new(20_000.0 - i as f64 * 5.0, 0.0);
        t.push_line(&report(200_000 + i, p, 5.0, 0.0), 60.0 + i as f64 * 0.3, Some(own));
    }
    assert!(t.tracks().count() <= 300);
    assert!(t.alarms().count() <= 256);
    Ok(())
}

#[test]
fn bad_settings_are_named() {
    let e = Tracker::new(frame(), TrackerSettings { silence_s: -1.0, ..Default::default() }).unwrap_err();
    assert!(e.contains("silence_s = -1"), "{e}");
}

/// A busy harbour: 500 vessels heard in the first minute are all tracked (no flood alarm), and
/// the planner's picture holds those in range, nearest first.
#[test]
fn a_busy_harbour_of_500_vessels_is_tracked_and_ranged() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings { max_range_m: 3000.0, ..Default::default() })?;
    let own = Vector2::zeros();
    let mut alarms = 0;
    for i in 0..500u32 {
        let a = i as f64 * 2.399_963; // golden-angle spiral out to 10 km
        let r = 10_000.0 * ((i as f64 + 0.5) / 500.0).sqrt();
        let p = Vector2::new(r * a.sin(), r * a.cos());
        alarms += t.push_line(&report(300_000 + i, p, 3.0, 0.0), i as f64 * 0.1, Some(own)).len();
    }
    assert_eq!((alarms, t.tracks().count(), t.stats().refused), (0, 500, 0));
    let picture = t.targets(50.0, own);
    // within 3 km of the spiral's 10 km: about 9 % of 500
    assert!((40..=50).contains(&picture.len()), "{}", picture.len());
    let ranges: Vec<f64> = picture.iter().map(|(_, x)| x.position.norm()).collect();
    assert!(ranges.windows(2).all(|w| w[0] <= w[1]) && ranges.iter().all(|r| *r <= 3000.0));
    Ok(())
}

/// Our own transponder's `VDO` is never a target, and teaches the tracker our MMSI: that MMSI
/// reported from elsewhere is then alarmed.
#[test]
fn our_vdo_is_ours_without_being_told_the_mmsi() -> Result<(), String> {
    let mut t = Tracker::new(frame(), TrackerSettings::default())?;
    let own = Vector2::new(5.0, 5.0);
    let vdm = report(257_000_001, own, 4.0, 90.0);
    let body = vdm.trim_start_matches('!').split('*').next().unwrap_or("").replacen("AIVDM", "AIVDO", 1);
    let vdo = format!("!{body}*{:02X}", live::nmea::checksum(&body));
    assert!(t.push_line(&vdo, 0.0, Some(own)).is_empty());
    assert_eq!((t.tracks().count(), t.own_mmsi(), t.stats().own), (0, Some(257_000_001), 1));
    let a = t.push_line(&report(257_000_001, Vector2::new(3000.0, 0.0), 4.0, 90.0), 1.0, Some(own));
    assert!(matches!(a[..], [Alarm::OwnMmsiElsewhere { .. }]), "{a:?}");
    assert!(t.targets(1.0, own).is_empty());
    Ok(())
}
