//! Encounter classification of a target against the own ship (COLREG rules 7, 13, 14, 15, 17).
//!
//! Angles are degrees clockwise from north, as everywhere in this workspace; a *relative bearing* is
//! the bearing of one vessel from the other measured from the other's course, in `[0, 360)`
//! (0 dead ahead, 90 abeam to starboard). The thresholds, each a field of [`ClassifierParams`]:
//!
//! - **Risk of collision (rule 7)**: a target is an encounter when its closest point of approach
//!   (constant velocities) is nearer than `risk_dcpa_factor · R` and still ahead (TCPA > 0), and it
//!   is near in time *or* in distance: TCPA at most `risk_tcpa_s`, or range at most
//!   `risk_range_factor · R`; otherwise [`Encounter::NoRisk`]. Defaults `2 R`, 300 s and `10 R`. The
//!   time window scales the detection range with the closing speed, as the DCPA/TCPA tests of the
//!   literature do (Kuwata et al. 2014, IEEE J. Oceanic Eng. 39(1); Johansen et al. 2016, IEEE
//!   T-CST 24(6)): a 10 m/s ship meeting a 10 m/s target head-on sees it at 6 km, crossing at 4 km,
//!   a 2 m/s USV at a few hundred metres. The distance window catches the slow approaches a time
//!   window misses (overtaking at half a metre a second closes 150 m in 300 s). The rules give no
//!   numbers; the "close quarters" distances of the literature are multiples of the ship domain, and
//!   our `R` is already ζ = 2 times the half size (paper eq. 12).
//! - **Until past and clear (rule 8(d))**: [`EncounterTracker`] keeps an encounter, and its class,
//!   from when the risk first arises until the target is past (TCPA ≤ 0, the range opening),
//!   whatever our own alteration does to the CPA meanwhile; it then looks afresh.
//! - **Overtaking (rule 13)**: "coming up with another vessel from a direction more than 22.5 degrees
//!   abaft her beam", i.e. our bearing from the target, relative to its course, is in
//!   `[112.5, 247.5]` (`overtaking_sector_deg = 112.5`, the rule's own number; the stern light's arc).
//! - **Head-on (rule 14)**: the target is "ahead or nearly ahead" and we are ahead or nearly ahead of
//!   it: both relative bearings within `head_on_deg = 6` of dead ahead. Six degrees is the common
//!   choice in the COLREG-compliance literature (e.g. Tam and Bucknall 2010, J. Navigation 63(2)):
//!   twice the 3° sidelight cut-off of Annex I §9 that makes "both sidelights visible".
//! - **Crossing (rules 15, 17)**: any other risk. A target on our starboard side (relative bearing in
//!   `(0, 180)`) makes us give way (rule 15), one on our port side makes us stand on (rule 17).
//!
//! Order and ties: overtaking is tested first (rule 13(a): it applies "notwithstanding" the rest),
//! then being overtaken, then head-on, then crossing. A geometry exactly on a boundary takes the
//! class the rules prescribe in doubt: overtaking (13(c)), head-on (14(c)), and giving way for a
//! target dead ahead or dead astern of the beam line. [`EncounterTracker`] adds hysteresis for a
//! picture that is re-classified at every replan, on top of holding an encounter until it is over.

use nalgebra::Vector2;
use planning::dynamic::{Target, course_to_unit, velocity_to_course};

/// The COLREG situation of the own ship with one target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encounter {
    /// Reciprocal courses, ahead of each other (rule 14): both alter to starboard.
    HeadOn,
    /// We come up from more than 22.5° abaft the target's beam (rule 13): we keep out of the way.
    Overtaking,
    /// The target overtakes us (rule 13): we stand on (rule 17).
    BeingOvertaken,
    /// Crossing with the target on our starboard side (rule 15): we give way, not ahead of it.
    CrossingGiveWay,
    /// Crossing with the target on our port side (rule 17): we stand on.
    CrossingStandOn,
    /// No risk of collision (rule 7) by CPA and TCPA.
    NoRisk,
}

impl Encounter {
    /// The name used in reports (`head_on`, `overtaking`, `being_overtaken`, `crossing_give_way`,
    /// `crossing_stand_on`, `no_risk`).
    pub fn name(&self) -> &'static str {
        match self {
            Encounter::HeadOn => "head_on",
            Encounter::Overtaking => "overtaking",
            Encounter::BeingOvertaken => "being_overtaken",
            Encounter::CrossingGiveWay => "crossing_give_way",
            Encounter::CrossingStandOn => "crossing_stand_on",
            Encounter::NoRisk => "no_risk",
        }
    }

    /// Whether the rules make us the vessel that keeps out of the way (rules 13, 14, 15, 16).
    pub fn gives_way(&self) -> bool {
        matches!(self, Encounter::HeadOn | Encounter::Overtaking | Encounter::CrossingGiveWay)
    }
}

/// The thresholds of the classification (defaults and their sources in the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifierParams {
    /// Risk when the CPA is nearer than this many safe radii of the target.
    pub risk_dcpa_factor: f64,
    /// Risk when the CPA is at most this many seconds ahead (the time window).
    pub risk_tcpa_s: f64,
    /// Risk, whatever the TCPA, when the range is at most this many safe radii (the distance window).
    pub risk_range_factor: f64,
    /// Half-width of "ahead or nearly ahead" for head-on, degrees.
    pub head_on_deg: f64,
    /// Relative bearing from which a vessel is abaft the other's beam by more than 22.5°, degrees.
    pub overtaking_sector_deg: f64,
    /// How far a boundary moves in favour of the previous class ([`EncounterTracker`]), degrees.
    pub hysteresis_deg: f64,
}

impl Default for ClassifierParams {
    fn default() -> Self {
        ClassifierParams {
            risk_dcpa_factor: 2.0,
            risk_tcpa_s: 300.0,
            risk_range_factor: 10.0,
            head_on_deg: 6.0,
            overtaking_sector_deg: 112.5,
            hysteresis_deg: 2.0,
        }
    }
}

/// The own ship moving faster than this has a course of its own, m/s: slower (starting from rest),
/// the checker's reference course and the planner's own ship at the start come from the route
/// instead, and a stand-on vessel has no course and speed to hold.
pub const UNDER_WAY_MPS: f64 = 0.1;

/// The own ship's position and velocity, east/north (m, m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    /// Position, metres.
    pub position: Vector2<f64>,
    /// Velocity, m/s.
    pub velocity: Vector2<f64>,
}

impl OwnShip {
    /// Course over ground, degrees clockwise from north.
    pub fn course_deg(&self) -> f64 {
        velocity_to_course(self.velocity.x, self.velocity.y)
    }
}

/// Bearing of `to` from `from`, degrees clockwise from north in `[0, 360)`.
pub fn bearing_deg(from: Vector2<f64>, to: Vector2<f64>) -> f64 {
    let d = to - from;
    velocity_to_course(d.x, d.y)
}

/// `a − b` folded into `[0, 360)`.
pub fn relative_deg(a: f64, b: f64) -> f64 {
    (a - b).rem_euclid(360.0)
}

/// The signed angle `a − b` folded into `(−180, 180]`.
pub fn signed_deg(a: f64, b: f64) -> f64 {
    let d = relative_deg(a, b);
    if d > 180.0 { d - 360.0 } else { d }
}

/// Distance and time of the closest point of approach of two constant-velocity vessels, from now:
/// `(dcpa, tcpa)`; `tcpa` is negative when they are opening (the CPA is past) and zero with no
/// relative motion.
///
/// ```
/// use nalgebra::Vector2;
/// // head-on at 10 m/s closing from 100 m, 5 m apart sideways
/// let (d, t) = colregs::encounter::cpa(Vector2::new(0.0, 0.0), Vector2::new(0.0, 5.0),
///                                      Vector2::new(5.0, 100.0), Vector2::new(0.0, -5.0));
/// assert!((d - 5.0).abs() < 1e-12 && (t - 10.0).abs() < 1e-12);
/// ```
pub fn cpa(p_own: Vector2<f64>, v_own: Vector2<f64>, p_target: Vector2<f64>, v_target: Vector2<f64>) -> (f64, f64) {
    let (dp, dv) = (p_target - p_own, v_target - v_own);
    let vv = dv.norm_squared();
    let t = if vv > 0.0 { -dp.dot(&dv) / vv } else { 0.0 };
    ((dp + dv * t.max(0.0)).norm(), t)
}

/// The geometry a classification rests on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// The target's bearing from us relative to our course, `[0, 360)`.
    pub target_relative_bearing_deg: f64,
    /// Our bearing from the target relative to its course, `[0, 360)`.
    pub own_relative_bearing_deg: f64,
    /// Closest point of approach at constant velocities, metres.
    pub dcpa_m: f64,
    /// Its time, seconds from now (negative: opening).
    pub tcpa_s: f64,
    /// The range now, metres.
    pub range_m: f64,
}

impl Geometry {
    /// The geometry of `target` seen from `own`. A vessel without speed is given the course of
    /// the other's line of sight to it, so a stationary target reads as dead ahead of itself.
    pub fn new(own: &OwnShip, target: &Target) -> Geometry {
        let b_target = bearing_deg(own.position, target.position);
        let b_own = bearing_deg(target.position, own.position);
        let own_course = if own.velocity.norm() > 0.0 { own.course_deg() } else { b_target };
        let target_course = if target.speed_mps > 0.0 { target.course_deg } else { b_own };
        let (dcpa_m, tcpa_s) = cpa(own.position, own.velocity, target.position, target.velocity());
        Geometry {
            target_relative_bearing_deg: relative_deg(b_target, own_course),
            own_relative_bearing_deg: relative_deg(b_own, target_course),
            dcpa_m,
            tcpa_s,
            range_m: (target.position - own.position).norm(),
        }
    }

    /// Whether this geometry is a risk of collision with a target of safe radius `safe_radius_m`
    /// (rule 7, module docs): CPA near and ahead, and near in time or in distance.
    pub fn at_risk(&self, safe_radius_m: f64, params: &ClassifierParams) -> bool {
        self.dcpa_m < params.risk_dcpa_factor * safe_radius_m
            && self.tcpa_s > 0.0
            && (self.tcpa_s <= params.risk_tcpa_s || self.range_m <= params.risk_range_factor * safe_radius_m)
    }
}

/// Whether a relative bearing is in the stern sector `[sector, 360 − sector]`, the sector widened
/// by `widen` degrees.
fn astern(rel: f64, sector: f64, widen: f64) -> bool {
    rel >= sector - widen && rel <= 360.0 - sector + widen
}

/// Whether a relative bearing is within `half` degrees of dead ahead.
fn ahead(rel: f64, half: f64) -> bool {
    rel <= half || rel >= 360.0 - half
}

/// Classifies `target` against `own` (module docs for the rules and the tie rule).
///
/// ```
/// use colregs::encounter::{classify, ClassifierParams, Encounter, OwnShip};
/// use planning::dynamic::{Target, TargetSize};
/// use nalgebra::Vector2;
/// let own = OwnShip { position: Vector2::new(0.0, 0.0), velocity: Vector2::new(0.0, 3.0) };
/// let size = TargetSize::LengthWidth { length: 6.0, width: 3.0 };
/// let r = 9.0;
/// let meet = Target { position: Vector2::new(0.0, 300.0), speed_mps: 3.0, course_deg: 180.0, size };
/// assert_eq!(classify(&own, &meet, r, &ClassifierParams::default()), Encounter::HeadOn);
/// let from_starboard = Target { position: Vector2::new(150.0, 150.0), speed_mps: 3.0, course_deg: 270.0, size };
/// assert_eq!(classify(&own, &from_starboard, r, &ClassifierParams::default()), Encounter::CrossingGiveWay);
/// ```
pub fn classify(own: &OwnShip, target: &Target, safe_radius_m: f64, params: &ClassifierParams) -> Encounter {
    classify_biased(&Geometry::new(own, target), safe_radius_m, params, None)
}

/// [`classify`] from a [`Geometry`], with every boundary moved `hysteresis_deg` in favour of
/// `previous` when given.
pub fn classify_biased(
    g: &Geometry,
    safe_radius_m: f64,
    params: &ClassifierParams,
    previous: Option<Encounter>,
) -> Encounter {
    let widen = |e: Encounter| if previous == Some(e) { params.hysteresis_deg } else { 0.0 };
    let narrow = |e: Encounter| if previous.is_some_and(|p| p != e) { params.hysteresis_deg } else { 0.0 };
    if !g.at_risk(safe_radius_m, params) {
        return Encounter::NoRisk;
    }
    let sector = params.overtaking_sector_deg;
    if astern(g.own_relative_bearing_deg, sector + narrow(Encounter::Overtaking), widen(Encounter::Overtaking)) {
        return Encounter::Overtaking;
    }
    if astern(
        g.target_relative_bearing_deg,
        sector + narrow(Encounter::BeingOvertaken),
        widen(Encounter::BeingOvertaken),
    ) {
        return Encounter::BeingOvertaken;
    }
    let h = params.head_on_deg + widen(Encounter::HeadOn) - narrow(Encounter::HeadOn);
    if ahead(g.target_relative_bearing_deg, h) && ahead(g.own_relative_bearing_deg, h) {
        return Encounter::HeadOn;
    }
    // starboard side (0, 180) gives way; dead ahead and dead astern are giving way too (in doubt)
    let rel = g.target_relative_bearing_deg;
    let stand_on_from = 180.0 + widen(Encounter::CrossingGiveWay) - widen(Encounter::CrossingStandOn);
    let stand_on_to = 360.0 - widen(Encounter::CrossingGiveWay) + widen(Encounter::CrossingStandOn);
    if rel > stand_on_from && rel < stand_on_to { Encounter::CrossingStandOn } else { Encounter::CrossingGiveWay }
}

/// An encounter as tracked over time: its class, when the risk arose and the range then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracked {
    /// The class, fixed when the risk arose ([`Encounter::NoRisk`]: none now).
    pub encounter: Encounter,
    /// When the risk arose, seconds (the time given to [`EncounterTracker::update`]).
    pub since_s: f64,
    /// The range when the risk arose, metres.
    pub onset_range_m: f64,
    /// For a stand-on encounter: we have given way to another target (since the tracker began),
    /// so the course it would hold is that manoeuvre's (rule 17(a) is then moot, as in
    /// [`crate::checker`]).
    pub hold_excused: bool,
    /// Our course when the risk arose, degrees (`None` if not known): the course an alteration for
    /// it is measured from, as the checker measures it, not the bearing of the goal after it.
    pub onset_course_deg: Option<f64>,
    /// Seconds from the plan's start until the risk arises along the straight line to the goal (0:
    /// it has arisen; [`ColregPlanner::classify`](crate::planner::ColregPlanner::classify) looks
    /// ahead for a one-shot plan): a give-way seed turns no earlier, so that the encounter is the
    /// one the situation had before we acted.
    pub arises_in_s: f64,
}

impl Tracked {
    /// No encounter.
    pub fn none() -> Tracked {
        Tracked::new(Encounter::NoRisk, 0.0, 0.0)
    }

    /// A new encounter of class `encounter` arising at `since_s` at range `onset_range_m`.
    pub fn new(encounter: Encounter, since_s: f64, onset_range_m: f64) -> Tracked {
        Tracked { encounter, since_s, onset_range_m, hold_excused: false, onset_course_deg: None, arises_in_s: 0.0 }
    }
}

/// Encounters that persist over time (module docs): each target, by an id such as its MMSI, keeps
/// its encounter from when the risk arises until the target is past (TCPA ≤ 0; with
/// [`until_clear`](EncounterTracker::until_clear), past and clear); between encounters
/// each look is classified with every boundary moved `hysteresis_deg` in favour of the last class.
/// Once any target has been given way to, stand-on encounters are [`Tracked::hold_excused`].
///
/// ```
/// use colregs::encounter::{ClassifierParams, Encounter, EncounterTracker, OwnShip};
/// use planning::dynamic::{Target, TargetSize};
/// use nalgebra::Vector2;
/// let size = TargetSize::LengthWidth { length: 6.0, width: 3.0 };
/// let target = Target { position: Vector2::new(150.0, 150.0), speed_mps: 3.0, course_deg: 270.0, size };
/// let mut tracker = EncounterTracker::new();
/// let p = ClassifierParams::default();
/// let own = OwnShip { position: Vector2::zeros(), velocity: Vector2::new(0.0, 3.0) };
/// let first = tracker.update(7, 0.0, &own, &target, 9.0, &p);
/// assert_eq!(first.encounter, Encounter::CrossingGiveWay);
/// // we turned 40° to starboard: a fresh look sees no risk, the encounter holds until it is past
/// let turned = OwnShip { position: Vector2::new(20.0, 40.0), velocity: Vector2::new(1.9, 2.3) };
/// let later = Target { position: target.position_at(15.0), ..target };
/// assert_eq!(colregs::encounter::classify(&turned, &later, 9.0, &p), Encounter::NoRisk);
/// assert_eq!(tracker.update(7, 15.0, &turned, &later, 9.0, &p), first);
/// ```
#[derive(Debug, Clone, Default)]
pub struct EncounterTracker {
    /// Each target's last look, by id (a few targets: a linear search beats hashing, and the
    /// checker updates a tracker at every sample of a plan).
    previous: Vec<(u64, Tracked)>,
    gave_way: bool,
    clear_r: f64,
}

impl EncounterTracker {
    /// An empty tracker: an encounter is over when its target is past (TCPA ≤ 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty tracker whose encounters last until the target is past and clear: TCPA ≤ 0 and
    /// at least `clear_r` of its safe radii away (rule 13(d)'s "finally past and clear"). A
    /// planner's tracker: past but alongside at a constant range, a fresh look at each replan
    /// judged a ship crossing and no risk by turns as its TCPA crossed zero.
    pub fn until_clear(clear_r: f64) -> Self {
        EncounterTracker { clear_r, ..Self::default() }
    }

    /// Target `id` at time `t_s`: its ongoing encounter, or a fresh classification (remembered).
    pub fn update(
        &mut self,
        id: u64,
        t_s: f64,
        own: &OwnShip,
        target: &Target,
        safe_radius_m: f64,
        params: &ClassifierParams,
    ) -> Tracked {
        let g = Geometry::new(own, target);
        let slot = self.previous.iter().position(|x| x.0 == id);
        let held = slot.map(|k| self.previous[k].1);
        let last = held.map(|h| h.encounter);
        let over = g.tcpa_s <= 0.0 && g.range_m >= self.clear_r * safe_radius_m;
        let tracked = match held.filter(|h| h.encounter != Encounter::NoRisk && !over) {
            Some(h) => h,
            None => match classify_biased(&g, safe_radius_m, params, last) {
                Encounter::NoRisk => Tracked::none(),
                e => Tracked { onset_course_deg: Some(own.course_deg()), ..Tracked::new(e, t_s, g.range_m) },
            },
        };
        // once we have given way to a target, every stand-on encounter is excused from holding on
        self.gave_way |= tracked.encounter.gives_way();
        let mut tracked = tracked;
        if tracked.encounter != Encounter::NoRisk && !tracked.encounter.gives_way() {
            tracked.hold_excused |= self.gave_way;
        }
        match slot {
            Some(k) => self.previous[k].1 = tracked,
            None => self.previous.push((id, tracked)),
        }
        tracked
    }

    /// The encounter remembered for `id` (none if never seen or over).
    pub fn get(&self, id: u64) -> Tracked {
        self.previous.iter().find(|x| x.0 == id).map_or(Tracked::none(), |x| x.1)
    }

    /// Forgets targets not in `ids` (dropped from the picture).
    pub fn retain(&mut self, ids: &[u64]) {
        self.previous.retain(|(k, _)| ids.contains(k));
    }
}

/// The unit vector of a course, east/north (re-exported for the checker and the factor).
pub(crate) fn unit(course_deg: f64) -> Vector2<f64> {
    course_to_unit(course_deg)
}
