//! The rules a run can break, as data: [`RuleFailure`] (its `Display` is the checker's sentence).

use std::fmt;

/// A check of [`check`](super::check) that failed, with the numbers that show it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RuleFailure {
    /// The target passed inside its safe radius.
    InsideSafeRadius {
        /// The time-aligned closest approach, metres.
        cpa_m: f64,
        /// `R`, metres.
        safe_radius_m: f64,
    },
    /// Head-on: the target passed on our starboard side (rule 14).
    HeadOnPassedStarboard,
    /// Head-on: we altered to port (rule 14).
    HeadOnAlteredToPort {
        /// The largest alteration to port, degrees.
        port_deg: f64,
    },
    /// Crossing, giving way: we crossed ahead of the target (rule 15).
    CrossedAhead,
    /// Standing on: course or speed changed before the range was down to the hold range (rule
    /// 17(a)).
    HoldNotKept {
        /// The largest course change while holding, degrees.
        course_deg: f64,
        /// The course change allowed, degrees.
        allowed_course_deg: f64,
        /// The largest speed change while holding, a fraction of the speed at the onset.
        speed_frac: f64,
        /// The speed change allowed, a fraction.
        allowed_speed_frac: f64,
        /// The range the hold lasts to, metres.
        hold_range_m: f64,
    },
    /// Standing on: we turned to port for a target on our port side (rule 17(c)).
    PortTurnForPortTarget {
        /// The largest such turn to port, degrees.
        port_deg: f64,
    },
    /// Giving way: the action was not large enough to be apparent (rule 8(b)).
    ActionNotApparent {
        /// The course change, degrees (negative: to port).
        course_change_deg: f64,
        /// The course change that is apparent, degrees.
        needed_deg: f64,
        /// The speed change, a fraction of the reference speed.
        speed_change_frac: f64,
    },
    /// Giving way: the action began too close (rule 16).
    ActionLate {
        /// The range when it began, metres.
        range_m: f64,
        /// The range it should have begun at, metres.
        needed_m: f64,
    },
    /// Giving way: no action at all (rule 16).
    NoAction,
    /// In a fairway, too long against its rule (rule 9(a) or 10: `crate::fairway`).
    Fairway {
        /// The rule: `9(a)`, `10(b)(i)` or `10(e)`.
        rule: &'static str,
        /// The fairway's kind: `narrow_channel`, `traffic_lane` or `separation_zone`.
        kind: &'static str,
        /// Time against the rule, seconds.
        wrong_s: f64,
        /// Time in the fairway, seconds.
        inside_s: f64,
    },
}

impl From<&crate::fairway::FairwayVerdict> for RuleFailure {
    fn from(v: &crate::fairway::FairwayVerdict) -> RuleFailure {
        RuleFailure::Fairway { rule: v.rule, kind: v.kind, wrong_s: v.wrong_s, inside_s: v.inside_s }
    }
}

impl fmt::Display for RuleFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RuleFailure::InsideSafeRadius { cpa_m, safe_radius_m } => {
                write!(f, "passed at {cpa_m:.1} m, inside R = {safe_radius_m:.1} m")
            }
            RuleFailure::HeadOnPassedStarboard => write!(f, "head-on: the target passed on our starboard side"),
            RuleFailure::HeadOnAlteredToPort { port_deg } => write!(f, "head-on: altered {port_deg:.0}° to port"),
            RuleFailure::CrossedAhead => write!(f, "crossing, giving way: crossed ahead of the target (rule 15)"),
            RuleFailure::HoldNotKept {
                course_deg,
                allowed_course_deg,
                speed_frac,
                allowed_speed_frac,
                hold_range_m,
            } => {
                write!(
                    f,
                    "standing on: course changed {course_deg:.0}° (allowed {allowed_course_deg:.0}°) or speed {:.0} % (allowed {:.0} %) before the range was down to {hold_range_m:.0} m (rule 17(a))",
                    100.0 * speed_frac,
                    100.0 * allowed_speed_frac
                )
            }
            RuleFailure::PortTurnForPortTarget { port_deg } => {
                write!(f, "standing on: turned {port_deg:.0}° to port for a target on the port side (rule 17(c))")
            }
            RuleFailure::ActionNotApparent { course_change_deg, needed_deg, speed_change_frac } => write!(
                f,
                "action not apparent: course change {course_change_deg:.0}° (needs {needed_deg:.0}°), speed change {:.0} %",
                100.0 * speed_change_frac
            ),
            RuleFailure::ActionLate { range_m, needed_m } => {
                write!(f, "action late: begun at {range_m:.1} m (needs {needed_m:.1} m, rule 16)")
            }
            RuleFailure::NoAction => write!(f, "no action (rule 16)"),
            RuleFailure::Fairway { rule, kind, wrong_s, inside_s } => {
                let what = match kind {
                    "narrow_channel" => "on the port half of the narrow channel",
                    "traffic_lane" => "in the traffic lane neither with its flow nor across it",
                    _ => "in the separation zone, not crossing it",
                };
                write!(f, "{wrong_s:.0} s of {inside_s:.0} s {what} (rule {rule})")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_failure_reads_as_the_checker_wrote_it() {
        let cases = [
            (RuleFailure::InsideSafeRadius { cpa_m: 6.71, safe_radius_m: 23.0 }, "passed at 6.7 m, inside R = 23.0 m"),
            (RuleFailure::HeadOnPassedStarboard, "head-on: the target passed on our starboard side"),
            (RuleFailure::HeadOnAlteredToPort { port_deg: 15.2 }, "head-on: altered 15° to port"),
            (RuleFailure::CrossedAhead, "crossing, giving way: crossed ahead of the target (rule 15)"),
            (
                RuleFailure::HoldNotKept {
                    course_deg: 12.4,
                    allowed_course_deg: 5.0,
                    speed_frac: 0.031,
                    allowed_speed_frac: 0.1,
                    hold_range_m: 412.3,
                },
                "standing on: course changed 12° (allowed 5°) or speed 3 % (allowed 10 %) before the range was down to 412 m (rule 17(a))",
            ),
            (
                RuleFailure::PortTurnForPortTarget { port_deg: 20.0 },
                "standing on: turned 20° to port for a target on the port side (rule 17(c))",
            ),
            (
                RuleFailure::ActionNotApparent { course_change_deg: -9.0, needed_deg: 30.0, speed_change_frac: 0.05 },
                "action not apparent: course change -9° (needs 30°), speed change 5 %",
            ),
            (
                RuleFailure::ActionLate { range_m: 120.04, needed_m: 300.0 },
                "action late: begun at 120.0 m (needs 300.0 m, rule 16)",
            ),
            (RuleFailure::NoAction, "no action (rule 16)"),
            (
                RuleFailure::Fairway { rule: "9(a)", kind: "narrow_channel", wrong_s: 337.2, inside_s: 385.0 },
                "337 s of 385 s on the port half of the narrow channel (rule 9(a))",
            ),
        ];
        for (failure, text) in cases {
            assert_eq!(failure.to_string(), text);
        }
    }
}
