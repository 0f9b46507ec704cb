//! The checker, rule by rule: for each rule a trajectory that keeps it and one that breaks it, the
//! breach caught and named. Own ship north from the origin unless said otherwise; tracks are
//! piecewise-constant legs sampled every half second.

use colregs::checker::{CheckerParams, Report, RuleFailure, check};
use colregs::encounter::Encounter;
use nalgebra::{Vector2, Vector4};
use planning::dynamic::{DynamicModel, Target, TargetSize, course_to_unit};

/// Legs of `(duration s, course deg, speed m/s)` from `start`, sampled every 0.5 s (the first leg's
/// course is the reference course the checker measures alterations from).
fn track(start: Vector2<f64>, legs: &[(f64, f64, f64)]) -> Vec<(f64, Vector4<f64>)> {
    let dt = 0.5;
    let (mut t, mut p) = (0.0, start);
    let mut out = vec![];
    for &(duration, course, speed) in legs {
        let v = course_to_unit(course) * speed;
        let steps = (duration / dt).round() as usize;
        for _ in 0..steps {
            out.push((t, Vector4::new(p.x, p.y, v.x, v.y)));
            p += v * dt;
            t += dt;
        }
    }
    let v = legs.last().map_or(Vector2::zeros(), |l| course_to_unit(l.1) * l.2);
    out.push((t, Vector4::new(p.x, p.y, v.x, v.y)));
    out
}

/// A 6 × 3 m target (R = 9 m) that is at `meet` at `t_meet` on `course` at `speed`.
fn target(meet: Vector2<f64>, t_meet: f64, course: f64, speed: f64) -> Target {
    let t = Target {
        position: Vector2::zeros(),
        speed_mps: speed,
        course_deg: course,
        size: TargetSize::LengthWidth { length: 6.0, width: 3.0 },
    };
    Target { position: meet - t.velocity() * t_meet, ..t }
}

fn judge(dense: &[(f64, Vector4<f64>)], targets: &[Target]) -> Report {
    check(dense, targets, &DynamicModel::default(), &CheckerParams::default())
}

fn failed(r: &Report, what: impl Fn(&RuleFailure) -> bool) -> bool {
    r.verdicts.iter().any(|v| v.failures.iter().any(&what))
}

fn inside_r(f: &RuleFailure) -> bool {
    matches!(f, RuleFailure::InsideSafeRadius { .. })
}

fn hold_broken(f: &RuleFailure) -> bool {
    matches!(f, RuleFailure::HoldNotKept { .. })
}

fn port_turn(f: &RuleFailure) -> bool {
    matches!(f, RuleFailure::PortTurnForPortTarget { .. })
}

/// Either failure of a stand-on vessel.
fn standing_on(f: &RuleFailure) -> bool {
    hold_broken(f) || port_turn(f)
}

#[test]
fn rule_8d_a_pass_inside_r_is_caught() {
    let t = target(Vector2::new(0.0, 150.0), 50.0, 180.0, 3.0);
    let r = judge(&track(Vector2::zeros(), &[(100.0, 0.0, 3.0)]), &[t]);
    assert!(!r.compliant && failed(&r, inside_r), "{r:?}");
}

#[test]
fn rule_14_head_on_passes_port_to_port() {
    let t = target(Vector2::new(0.0, 300.0), 50.0, 180.0, 3.0);
    // 40° to starboard at once, for 40 s, then back: port to port, early and apparent
    let good = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (40.0, 40.0, 3.0), (60.0, 0.0, 3.0)]), &[t]);
    assert_eq!(good.verdicts[0].encounter, Encounter::HeadOn);
    assert!(good.compliant, "{good:?}");
    // the same to port: starboard to starboard, and an alteration to port
    let bad = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (40.0, 320.0, 3.0), (60.0, 0.0, 3.0)]), &[t]);
    assert!(
        failed(&bad, |f| *f == RuleFailure::HeadOnPassedStarboard)
            && failed(&bad, |f| matches!(f, RuleFailure::HeadOnAlteredToPort { .. })),
        "{bad:?}"
    );
}

#[test]
fn rule_15_crossing_ahead_is_caught_at_any_range_once_the_risk_arises() {
    // the field's long route: 10 m/s, a 10 m/s target from starboard meeting us 4.5 km on at
    // t = 450 s; at the start the CPA is 450 s off (no risk yet), so the encounter arises later
    let t = Target {
        size: TargetSize::LengthWidth { length: 8.45, width: 2.71 },
        ..target(Vector2::new(0.0, 4500.0), 450.0, 270.0, 10.0)
    };
    // we speed up to 14 m/s at t = 200 s and cross its track 1.2 km ahead of it
    let ahead = judge(&track(Vector2::zeros(), &[(200.0, 0.0, 10.0), (400.0, 0.0, 14.0)]), &[t]);
    let v = &ahead.verdicts[0];
    assert_eq!(v.encounter, Encounter::CrossingGiveWay);
    assert!(v.onset_s.is_some_and(|s| s > 100.0), "{v:?}");
    assert!(v.crossed_ahead && failed(&ahead, |f| *f == RuleFailure::CrossedAhead), "{v:?}");
    assert!(v.cpa_m > 500.0, "far from the target, and still crossing ahead: {v:?}");
    // the give-way vessel's way: 60° to starboard once the risk has arisen, astern of it
    let astern = judge(&track(Vector2::zeros(), &[(160.0, 0.0, 10.0), (200.0, 60.0, 10.0), (300.0, 0.0, 10.0)]), &[t]);
    assert!(!astern.verdicts[0].crossed_ahead, "{astern:?}");
    assert!(astern.compliant, "{astern:?}");
}

#[test]
fn rule_16_action_must_be_early_and_apparent() {
    let t = target(Vector2::new(0.0, 150.0), 50.0, 270.0, 3.0);
    // early and apparent: 45° to starboard at once
    let good = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (50.0, 45.0, 3.0), (50.0, 0.0, 3.0)]), &[t]);
    assert!(good.compliant, "{good:?}");
    // late: straight on until 30 s (range 85 m of a 212 m onset), then the same turn
    let late = judge(&track(Vector2::zeros(), &[(30.0, 0.0, 3.0), (40.0, 45.0, 3.0), (30.0, 0.0, 3.0)]), &[t]);
    assert!(failed(&late, |f| matches!(f, RuleFailure::ActionLate { .. })), "{late:?}");
    // not apparent: 15° at once
    let slight = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (50.0, 15.0, 3.0), (50.0, 0.0, 3.0)]), &[t]);
    assert!(failed(&slight, |f| matches!(f, RuleFailure::ActionNotApparent { .. })), "{slight:?}");
}

#[test]
fn rule_17a_the_stand_on_vessel_holds_then_acts() {
    // crossing from port, meeting at 150 m on at t = 50 s; the give-way vessel's early range is
    // half the 212 m onset range, reached at t = 25 s
    let t = target(Vector2::new(0.0, 150.0), 50.0, 90.0, 3.0);
    let held = judge(&track(Vector2::zeros(), &[(26.0, 0.0, 3.0), (60.0, 90.0, 3.0)]), &[t]);
    assert_eq!(held.verdicts[0].encounter, Encounter::CrossingStandOn);
    assert!(held.compliant, "{held:?}");
    // acting at once breaks 17(a)(i)
    let eager = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (60.0, 40.0, 3.0)]), &[t]);
    assert!(failed(&eager, hold_broken), "{eager:?}");
    // so does slowing down at once
    let slowed = judge(&track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (80.0, 0.0, 1.5)]), &[t]);
    assert!(failed(&slowed, standing_on), "{slowed:?}");
}

#[test]
fn rule_17c_no_turn_to_port_for_a_target_on_the_port_side() {
    let t = target(Vector2::new(0.0, 150.0), 50.0, 90.0, 3.0);
    // holds, then turns to port towards the target's stern
    let port = judge(
        &track(Vector2::zeros(), &[(26.0, 0.0, 3.0), (20.0, 300.0, 3.0), (20.0, 60.0, 3.0), (60.0, 0.0, 3.0)]),
        &[t],
    );
    assert!(failed(&port, port_turn), "{port:?}");
}

#[test]
fn rule_17c_a_port_turn_after_crossing_ahead_of_the_target_is_not_its_action() {
    // held on, then to starboard (17(b)) across its track ahead of it, then to port back onto the
    // route while it still bears to port: it passes astern of us, so the turn is not for it
    let legs = [(30.0, 0.0, 3.0), (40.0, 60.0, 3.0), (10.0, 330.0, 3.0)];
    let t = target(Vector2::new(0.0, 150.0), 50.0, 90.0, 2.0);
    let r = judge(&track(Vector2::zeros(), &legs), &[t]);
    assert_eq!(r.verdicts[0].encounter, Encounter::CrossingStandOn);
    assert!(!failed(&r, port_turn), "{r:?}");
    // a target that meets us later is still ahead of us (we have not crossed its track) when we
    // turn to port: caught
    let t = target(Vector2::new(0.0, 200.0), 67.0, 90.0, 2.0);
    let r = judge(&track(Vector2::zeros(), &legs), &[t]);
    assert!(failed(&r, port_turn), "{r:?}");
}

#[test]
fn being_overtaken_the_stand_on_vessel_keeps_course() {
    // a 5 m/s target 100 m astern on our course: it overtakes us
    let t = Target { position: Vector2::new(2.0, -100.0), ..target(Vector2::zeros(), 0.0, 0.0, 5.0) };
    let held = judge(&track(Vector2::zeros(), &[(120.0, 0.0, 3.0)]), &[t]);
    assert_eq!(held.verdicts[0].encounter, Encounter::BeingOvertaken);
    assert!(failed(&held, inside_r), "it runs us down; holding on is not a defence: {held:?}");
    let veered = judge(&track(Vector2::zeros(), &[(10.0, 0.0, 3.0), (110.0, 30.0, 3.0)]), &[t]);
    assert!(failed(&veered, hold_broken), "{veered:?}");
}

#[test]
fn giving_way_to_one_target_excuses_the_hold_for_another() {
    // a head-on target we give way to, and a crossing target from port we stand on for
    let head_on = target(Vector2::new(0.0, 300.0), 50.0, 180.0, 3.0);
    let from_port = target(Vector2::new(0.0, 450.0), 150.0, 90.0, 3.0);
    let r = judge(
        &track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (40.0, 40.0, 3.0), (160.0, 0.0, 3.0)]),
        &[head_on, from_port],
    );
    assert_eq!(r.verdicts[0].encounter, Encounter::HeadOn);
    assert_eq!(r.verdicts[1].encounter, Encounter::CrossingStandOn);
    assert!(!failed(&r, standing_on), "{r:?}");
}

#[test]
fn giving_way_early_to_a_target_that_never_becomes_a_risk_excuses_the_hold_for_another() {
    // a crossing target from starboard whose risk would arise some 100 s in had we held on (it
    // meets our course 1.2 km on at t = 400 s), and a crossing target from port we stand on for
    // from the start; we turn 40° to starboard at 50 s for the first, which then never becomes a
    // risk: the turn is that give-way action, and the hold for the second is excused
    let from_starboard = target(Vector2::new(0.0, 1200.0), 400.0, 270.0, 3.0);
    let from_port = target(Vector2::new(0.0, 600.0), 200.0, 90.0, 3.0);
    let dense = track(Vector2::zeros(), &[(50.0, 0.0, 3.0), (150.0, 40.0, 3.0), (200.0, 0.0, 3.0)]);
    let r = judge(&dense, &[from_starboard, from_port]);
    assert_eq!(r.verdicts[0].encounter, Encounter::NoRisk, "{:?}", r.verdicts[0]);
    assert_eq!(r.verdicts[1].encounter, Encounter::CrossingStandOn);
    assert!(!failed(&r, standing_on), "{r:?}");
    // alone, the same turn breaks the hold
    let alone = judge(&dense, &[from_port]);
    assert!(failed(&alone, standing_on), "{alone:?}");
}

#[test]
fn an_empty_or_single_point_trajectory_is_judged_without_a_panic() {
    let t = target(Vector2::new(0.0, 150.0), 50.0, 180.0, 3.0);
    let empty = judge(&[], &[t]);
    assert_eq!(empty.verdicts.len(), 1);
    let one = judge(&track(Vector2::zeros(), &[]), &[t]);
    assert!(one.verdicts[0].cpa_m > 100.0, "{one:?}");
}

#[test]
fn a_port_turn_while_giving_way_to_another_target_is_that_encounters() {
    // a crossing target from port far off (stand on), and a head-on one we give way to by a turn
    // to port (wrong for the head-on, but not a rule 17(c) breach for the other)
    let head_on = target(Vector2::new(0.0, 300.0), 50.0, 180.0, 3.0);
    let from_port = target(Vector2::new(0.0, 450.0), 150.0, 90.0, 3.0);
    let r = judge(
        &track(Vector2::zeros(), &[(1.0, 0.0, 3.0), (40.0, 320.0, 3.0), (160.0, 0.0, 3.0)]),
        &[head_on, from_port],
    );
    assert!(failed(&r, |f| matches!(f, RuleFailure::HeadOnAlteredToPort { .. })), "{r:?}");
    assert!(!r.verdicts[1].failures.iter().any(port_turn), "{r:?}");
}

#[test]
fn a_recorded_track_is_judged_where_it_went_not_where_it_was_heading() {
    use colregs::checker::{Motion, TrackSample, check_motions};
    // north at 3 m/s; a head-on target that turns off to the east at t = 30 s, 120 m ahead
    let own = track(Vector2::zeros(), &[(0.0, 0.0, 3.0), (100.0, 0.0, 3.0)]);
    let head_on = target(Vector2::new(0.0, 150.0), 50.0, 180.0, 3.0);
    let samples: Vec<TrackSample> = (0..=100)
        .map(|k| {
            let t = k as f64;
            let (position, velocity) = if t <= 30.0 {
                (head_on.position_at(t), head_on.velocity())
            } else {
                (head_on.position_at(30.0) + Vector2::new(3.0 * (t - 30.0), 0.0), Vector2::new(3.0, 0.0))
            };
            TrackSample { t_s: t, position, velocity }
        })
        .collect();
    let (model, params) = (DynamicModel::default(), CheckerParams::default());
    let guessed = check(&own, &[head_on], &model, &params);
    let recorded = check_motions(&own, &[Motion::Recorded { size: head_on.size, samples }], &model, &params);
    // dead-reckoned it runs us down; as it sailed it passed well clear
    assert!(guessed.verdicts[0].cpa_m < 1.0, "{guessed:?}");
    assert!(recorded.verdicts[0].cpa_m > 50.0, "{recorded:?}");
    assert_eq!(recorded.verdicts[0].encounter, Encounter::HeadOn, "{recorded:?}");
    // and a recorded constant-velocity track is judged as the constant velocity is
    let straight: Vec<TrackSample> = (0..=100)
        .map(|k| TrackSample { t_s: k as f64, position: head_on.position_at(k as f64), velocity: head_on.velocity() })
        .collect();
    let same = check_motions(&own, &[Motion::Recorded { size: head_on.size, samples: straight }], &model, &params);
    assert!((same.verdicts[0].cpa_m - guessed.verdicts[0].cpa_m).abs() < 1e-6);
    assert_eq!(same.verdicts[0].encounter, guessed.verdicts[0].encounter);
}
