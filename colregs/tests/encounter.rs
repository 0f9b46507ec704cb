//! Encounter classification, table-driven: geometries on both sides of every threshold.

use colregs::encounter::{ClassifierParams, Encounter, EncounterTracker, Geometry, OwnShip, classify, classify_biased};
use nalgebra::Vector2;
use planning::dynamic::{Target, TargetSize, course_to_unit};

const R: f64 = 9.0;

/// Own ship at the origin heading north at 3 m/s; a target at `range` on relative bearing `bearing`
/// (degrees from our bow), on course `course` at `speed`.
fn case(bearing: f64, range: f64, course: f64, speed: f64) -> (OwnShip, Target) {
    let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 3.0) };
    let t = Target {
        position: course_to_unit(bearing) * range,
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    (own, t)
}

/// A target placed so that it meets us at the origin + `(0, 3 t_meet)` at `t_meet` from relative
/// bearing `bearing` at the start (a collision course), on course `course`.
fn collision(course: f64, speed: f64, t_meet: f64) -> (OwnShip, Target) {
    let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 3.0) };
    let meet = Vector2::new(0.0, 3.0 * t_meet);
    let t = Target {
        position: meet - course_to_unit(course) * speed * t_meet,
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    (own, t)
}

fn class(c: (OwnShip, Target)) -> Encounter {
    classify(&c.0, &c.1, R, &ClassifierParams::default())
}

#[test]
fn the_table() {
    use Encounter::*;
    let rows: Vec<(&str, (OwnShip, Target), Encounter)> = vec![
        // head-on: both bearings within 6° (on a collision course at equal speeds each bearing is
        // half the courses' departure from reciprocal)
        ("reciprocal, dead ahead", collision(180.0, 3.0, 50.0), HeadOn),
        ("11.8° off reciprocal: bearings 5.9°", collision(180.0 + 11.8, 3.0, 50.0), HeadOn),
        ("12.4° off: bearing 6.2° to starboard", collision(180.0 + 12.4, 3.0, 50.0), CrossingGiveWay),
        ("12.4° off the other way: 6.2° to port", collision(180.0 - 12.4, 3.0, 50.0), CrossingStandOn),
        // crossing
        ("from starboard, course 270", collision(270.0, 3.0, 50.0), CrossingGiveWay),
        ("from port, course 090", collision(90.0, 3.0, 50.0), CrossingStandOn),
        ("from starboard, fine on the bow", collision(225.0, 3.0, 50.0), CrossingGiveWay),
        // overtaking: we come up from more than 22.5° abaft its beam (its bearing of us >= 112.5°)
        ("slower target ahead, same course", collision(0.0, 1.5, 50.0), Overtaking),
        ("slower target on course 48: we bear 114.3° from its bow", collision(48.0, 1.0, 50.0), Overtaking),
        ("slower target on course 50: we bear 112.0°, crossing from port", collision(50.0, 1.0, 50.0), CrossingStandOn),
        // being overtaken: the target comes up from more than 22.5° abaft our beam
        ("faster target astern", collision(0.0, 5.0, 50.0), BeingOvertaken),
        ("faster target from the starboard quarter", collision(340.0, 6.0, 50.0), BeingOvertaken),
        // no risk: DCPA at or beyond 2R, or the CPA past, or too far ahead
        ("passing 17.9 m off: risk", case(5.0, 200.0, 180.0, 3.0), HeadOn),
        ("opening: no risk", case(180.0, 50.0, 180.0, 3.0), NoRisk),
        ("parallel 30 m off: no risk", case(90.0, 30.0, 0.0, 3.0), NoRisk),
        ("collision in 400 s: beyond the horizon", collision(270.0, 3.0, 400.0), NoRisk),
    ];
    for (what, c, want) in rows {
        let g = Geometry::new(&c.0, &c.1);
        assert_eq!(class(c), want, "{what}: {g:?}");
    }
}

#[test]
fn the_dcpa_threshold_is_two_safe_radii() {
    // a reciprocal target offset sideways: DCPA is the offset
    for (offset, want) in [(17.9, Encounter::HeadOn), (18.1, Encounter::NoRisk)] {
        let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 3.0) };
        let t = Target {
            position: Vector2::new(offset, 400.0),
            speed_mps: 3.0,
            course_deg: 180.0,
            size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
        };
        assert_eq!(classify(&own, &t, R, &ClassifierParams::default()), want, "offset {offset}");
    }
}

#[test]
fn boundaries_go_to_the_class_the_rules_prescribe_in_doubt() {
    let p = ClassifierParams::default();
    let g = |target_rel: f64, own_rel: f64| Geometry {
        target_relative_bearing_deg: target_rel,
        own_relative_bearing_deg: own_rel,
        dcpa_m: 0.0,
        tcpa_s: 10.0,
        range_m: 50.0,
    };
    // exactly 112.5° abaft: overtaking (13(c)); just inside: not
    assert_eq!(classify_biased(&g(0.0, 112.5), R, &p, None), Encounter::Overtaking);
    assert_eq!(classify_biased(&g(0.0, 112.4), R, &p, None), Encounter::CrossingGiveWay);
    // exactly 6° on both: head-on (14(c))
    assert_eq!(classify_biased(&g(6.0, 354.0), R, &p, None), Encounter::HeadOn);
    assert_eq!(classify_biased(&g(6.1, 354.0), R, &p, None), Encounter::CrossingGiveWay);
    // dead ahead but not reciprocal: give way
    assert_eq!(classify_biased(&g(0.0, 90.0), R, &p, None), Encounter::CrossingGiveWay);
    assert_eq!(classify_biased(&g(359.9, 90.0), R, &p, None), Encounter::CrossingStandOn);
}

#[test]
fn hysteresis_keeps_the_previous_class_near_a_boundary() {
    let p = ClassifierParams::default();
    let g = |rel: f64| Geometry {
        target_relative_bearing_deg: rel,
        own_relative_bearing_deg: 360.0 - rel,
        dcpa_m: 0.0,
        tcpa_s: 10.0,
        range_m: 50.0,
    };
    // 7° is beyond head-on without memory, head-on with it; 8.5° is beyond even with it
    assert_eq!(classify_biased(&g(7.0), R, &p, None), Encounter::CrossingGiveWay);
    assert_eq!(classify_biased(&g(7.0), R, &p, Some(Encounter::HeadOn)), Encounter::HeadOn);
    assert_eq!(classify_biased(&g(8.5), R, &p, Some(Encounter::HeadOn)), Encounter::CrossingGiveWay);
    // and a crossing stays a crossing 1° inside head-on
    assert_eq!(classify_biased(&g(5.0), R, &p, Some(Encounter::CrossingGiveWay)), Encounter::CrossingGiveWay);
    // the tracker holds the encounter (and its class) from one call to the next while it lasts
    let mut tracker = EncounterTracker::new();
    let (own, t) = collision(180.0, 3.0, 50.0);
    let first = tracker.update(7, 0.0, &own, &t, R, &p);
    assert_eq!((first.encounter, first.since_s), (Encounter::HeadOn, 0.0));
    assert!((first.onset_range_m - 300.0).abs() < 1e-9);
    let (own, t) = collision(194.0, 3.0, 50.0); // bearings 7°
    assert_eq!(tracker.update(7, 1.0, &own, &t, R, &p), first);
    assert_eq!(classify(&own, &t, R, &p), Encounter::CrossingGiveWay);
    tracker.retain(&[]);
    assert_eq!(tracker.update(7, 2.0, &own, &t, R, &p).encounter, Encounter::CrossingGiveWay);
}

#[test]
fn an_encounter_lasts_until_the_target_is_past() {
    let p = ClassifierParams::default();
    let mut tracker = EncounterTracker::new();
    let (own, t) = collision(270.0, 3.0, 50.0);
    let first = tracker.update(1, 0.0, &own, &t, R, &p);
    assert_eq!(first.encounter, Encounter::CrossingGiveWay);
    // turned 60° to starboard at once, 20 s on: the CPA is 100 m off but the target still closes
    let own_later = OwnShip { position: Vector2::new(52.0, 30.0), velocity: Vector2::new(2.6, 1.5) };
    let t_later = Target { position: t.position_at(20.0), ..t };
    assert_eq!(classify(&own_later, &t_later, R, &p), Encounter::NoRisk);
    assert_eq!(tracker.update(1, 20.0, &own_later, &t_later, R, &p), first);
    // past: the range opens, the encounter is over
    let own_past = OwnShip { position: Vector2::new(0.0, 300.0), velocity: Vector2::new(0.0, 3.0) };
    let t_past = Target { position: t.position_at(100.0), ..t };
    assert_eq!(tracker.update(1, 100.0, &own_past, &t_past, R, &p).encounter, Encounter::NoRisk);
}

#[test]
fn a_planners_encounter_lasts_until_the_target_is_past_and_clear() {
    // a ship crossing from port on a collision course (we stand on), which then draws alongside:
    // TCPA crosses zero while it is 1.5 R off our beam, and it stays there
    let p = ClassifierParams::default();
    let (own, t) = collision(60.0, 3.0, 40.0);
    let (mut passing, mut clearing) = (EncounterTracker::new(), EncounterTracker::until_clear(2.0));
    let first = clearing.update(1, 0.0, &own, &t, R, &p);
    assert_ne!(first.encounter, Encounter::NoRisk);
    assert_eq!(passing.update(1, 0.0, &own, &t, R, &p), first);
    // alongside, 1.5 R to port, just past its closest approach, opening slowly
    let own_now = OwnShip { position: Vector2::new(0.0, 120.0), velocity: Vector2::new(0.0, 3.0) };
    let alongside = Target { position: Vector2::new(-1.5 * R, 120.0), speed_mps: 3.0, course_deg: 358.0, ..t };
    let g = Geometry::new(&own_now, &alongside);
    assert!(g.tcpa_s <= 0.0 && g.range_m < 2.0 * R, "{g:?}");
    assert_eq!(clearing.update(1, 30.0, &own_now, &alongside, R, &p), first, "held while alongside");
    assert_eq!(passing.update(1, 30.0, &own_now, &alongside, R, &p).encounter, classify(&own_now, &alongside, R, &p));
    // past and clear: over
    let clear = Target { position: Vector2::new(-2.5 * R, 120.0), ..alongside };
    assert_eq!(clearing.update(1, 60.0, &own_now, &clear, R, &p).encounter, classify(&own_now, &clear, R, &p));
}

#[test]
fn the_risk_windows_scale_with_speed_and_range() {
    let p = ClassifierParams::default();
    let size = TargetSize::LengthWidth { length: 8.45, width: 2.71 };
    // a 10 m/s ship, a 10 m/s target crossing from starboard 4 km out (TCPA 283 s): risk
    let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 10.0) };
    let meet = Vector2::new(0.0, 2830.0);
    let t = Target { position: meet + Vector2::new(2830.0, 0.0), speed_mps: 10.0, course_deg: 270.0, size };
    assert_eq!(classify(&own, &t, 20.0, &p), Encounter::CrossingGiveWay);
    // the same at 5 km (TCPA 354 s): not yet
    let far = Target { position: Vector2::new(3540.0, 3540.0), ..t };
    assert_eq!(classify(&own, &far, 20.0, &p), Encounter::NoRisk);
    // a slow overtaking (closing at 0.2 m/s): 80 m astern of a target is 400 s away, but within
    // the distance window of 10 R; at 100 m it is not
    let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 2.2) };
    let ahead = |d: f64| Target { position: Vector2::new(0.0, d), speed_mps: 2.0, course_deg: 0.0, size };
    assert_eq!(classify(&own, &ahead(80.0), R, &p), Encounter::Overtaking);
    assert_eq!(classify(&own, &ahead(100.0), R, &p), Encounter::NoRisk);
}
