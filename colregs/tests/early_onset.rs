//! Encounters that begin inside the early-action range (issue 34): the range a give-way vessel must
//! act by cannot be larger than the range at which the encounter exists at all. Acting at once is
//! as early as possible and compliant; waiting is not. One test per encounter type, each target
//! 6 × 3 m (R = 9 m) and first a risk at under 3 R.

use colregs::checker::{CheckerParams, Report, check};
use colregs::encounter::Encounter;
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target, TargetSize, course_to_unit};

/// Legs of `(duration s, course deg, speed m/s)` from the origin, sampled every 0.5 s.
fn track(legs: &[(f64, f64, f64)]) -> Vec<(f64, Vector4<f64>)> {
    let dt = 0.5;
    let (mut t, mut p) = (0.0, Vector2::zeros());
    let mut out = vec![];
    for &(duration, course, speed) in legs {
        let v = course_to_unit(course) * speed;
        for _ in 0..(duration / dt).round() as usize {
            out.push((t, Vector4::new(p.x, p.y, v.x, v.y)));
            p += v * dt;
            t += dt;
        }
    }
    out
}

/// A 6 × 3 m target starting at `at` on `course` at `speed`.
fn target(at: Vector2<f64>, course: f64, speed: f64) -> Target {
    Target {
        position: at,
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    }
}

fn judge(dense: &[(f64, Vector4<f64>)], t: Target) -> Report {
    check(dense, &[t], &DynamicModel::default(), &CheckerParams::default())
}

/// North at `speed`, turning `turn` degrees to starboard after `after` seconds, for 40 s.
fn turning(speed: f64, after: f64, turn: f64) -> Vec<(f64, Vector4<f64>)> {
    track(&[(0.5, 0.0, speed), (after, 0.0, speed), (40.0, turn, speed)])
}

/// Acting at once (turning `turn` degrees to starboard) is compliant, waiting is not: for a
/// give-way vessel, turning 5 s later (late, rule 16); for a stand-on vessel, holding on (into the
/// target: rule 17(b) wants action once the give-way vessel alone cannot avoid).
fn assert_early_only(t: Target, speed: f64, turn: f64, class: Encounter) {
    let at_once = judge(&turning(speed, 0.0, turn), t);
    let v = &at_once.verdicts[0];
    assert_eq!(v.encounter, class, "{v:?}");
    assert!(v.onset_range_m.is_some_and(|d| d < 27.0), "begins inside 3 R: {v:?}");
    assert!(at_once.compliant, "acting at once: {v:?}");
    let waiting = if class.gives_way() { turning(speed, 5.0, turn) } else { turning(speed, 60.0, 0.0) };
    let waiting = judge(&waiting, t);
    assert!(!waiting.compliant, "waiting: {:?}", waiting.verdicts[0]);
}

#[test]
fn head_on_begun_at_25_m() {
    // 1 m/s north, a target 25 m ahead coming south at 0.5 m/s: 60° to starboard at once
    assert_early_only(target(Vector2::new(0.0, 25.0), 180.0, 0.5), 1.0, 60.0, Encounter::HeadOn);
}

#[test]
fn crossing_giving_way_begun_at_18_m() {
    // a target from starboard crossing westwards at 0.5 m/s, meeting us 16 m north at t = 16 s
    assert_early_only(target(Vector2::new(8.0, 16.0), 270.0, 0.5), 1.0, 60.0, Encounter::CrossingGiveWay);
}

#[test]
fn overtaking_begun_at_20_m() {
    // 2 m/s north behind a 0.5 m/s target 20 m ahead
    assert_early_only(target(Vector2::new(0.0, 20.0), 0.0, 0.5), 2.0, 45.0, Encounter::Overtaking);
}

#[test]
fn standing_on_a_crossing_target_begun_inside_the_hold_range_acts_at_once() {
    // from port, eastwards at 0.5 m/s, meeting us 16 m north at t = 16 s: the hold is over at its
    // onset (rule 17(b)); to starboard, never to port (17(c)); holding on runs into it
    assert_early_only(target(Vector2::new(-8.0, 16.0), 90.0, 0.5), 1.0, 60.0, Encounter::CrossingStandOn);
}

#[test]
fn being_overtaken_begun_inside_the_hold_range_acts_at_once() {
    // 2 m/s north, a 5 m/s target 26.5 m astern on our course: the hold range (2 R v_rel / v, 27 m)
    // is beyond it from the onset
    assert_early_only(target(Vector2::new(0.0, -26.5), 0.0, 5.0), 2.0, 60.0, Encounter::BeingOvertaken);
}
