//! Target vessels in a simulation: constant velocity, or scripted course and speed changes at given
//! times. The [`TargetModel`] trait sees the own ship at every step, so a reactive target (one that
//! gives way, say) can be added without touching the mission loop.

use planning::dynamic::Target;

use crate::own_ship::ShipState;

/// A simulated target vessel.
pub trait TargetModel: Send {
    /// Advances from `t` to `t + dt` seconds; `own` is the own ship at `t`.
    fn step(&mut self, t: f64, dt: f64, own: &ShipState);
    /// The target now, as the planner would see it with a perfect picture.
    fn now(&self) -> Target;
}

/// A course and speed change at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    /// When, seconds from the start.
    pub at_s: f64,
    /// New speed over ground, m/s.
    pub speed_mps: f64,
    /// New course, degrees clockwise from north.
    pub course_deg: f64,
}

/// A target that holds its course and speed between scripted changes (none: constant velocity).
///
/// ```
/// use sim::target::{Change, Scripted, TargetModel};
/// use planning::dynamic::{Target, TargetSize};
/// use nalgebra::Vector2;
/// let t = Target { position: Vector2::zeros(), speed_mps: 2.0, course_deg: 0.0,
///                  size: TargetSize::LengthWidth { length: 6.0, width: 3.0 } };
/// let mut s = Scripted::new(t, vec![Change { at_s: 5.0, speed_mps: 1.0, course_deg: 90.0 }]);
/// let own = sim::own_ship::ShipState::new(Vector2::new(100.0, 0.0), Vector2::zeros());
/// for k in 0..100 { s.step(k as f64 * 0.1, 0.1, &own); }
/// let p = s.now().position;
/// assert!((p.y - 10.0).abs() < 1e-9 && (p.x - 5.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scripted {
    target: Target,
    changes: Vec<Change>,
    next: usize,
}

impl Scripted {
    /// `target` at time 0, then `changes` (sorted by time here).
    pub fn new(target: Target, mut changes: Vec<Change>) -> Scripted {
        changes.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Scripted { target, changes, next: 0 }
    }
}

impl TargetModel for Scripted {
    fn step(&mut self, t: f64, dt: f64, _own: &ShipState) {
        let (target, changes) = (&mut self.target, &self.changes);
        integrate(target, changes, &mut self.next, (t, dt), |target, c| {
            target.speed_mps = c.speed_mps;
            target.course_deg = c.course_deg;
        });
    }

    fn now(&self) -> Target {
        self.target
    }
}

/// Moves `target` from `t` to `t + dt` at its velocity, applying the `changes` from `next` on that
/// fall due, each exactly at its time (`apply` sets what it changes).
fn integrate(
    target: &mut Target,
    changes: &[Change],
    next: &mut usize,
    (t, dt): (f64, f64),
    mut apply: impl FnMut(&mut Target, &Change),
) {
    let (mut t, end) = (t, t + dt);
    while let Some(c) = changes.get(*next) {
        if c.at_s > end {
            break;
        }
        let h = (c.at_s - t).max(0.0);
        target.position += target.velocity() * h;
        t += h;
        apply(target, c);
        *next += 1;
    }
    target.position += target.velocity() * (end - t);
}

/// A scenario target's motion ([`planning::behaviour`]): its course and speed changes,
/// or a route of waypoints it steers for in turn at its speed, and its own action for the own ship
/// (a turn when the own ship comes within a range ahead of its beam, held until the own ship is
/// abaft its beam and opening, then the course or route resumed).
///
/// ```
/// use nalgebra::Vector2;
/// use planning::dynamic::{Target, TargetSize};
/// use planning::behaviour::{Reaction, TargetBehaviour};
/// use sim::own_ship::ShipState;
/// use sim::target::{Behaved, TargetModel};
/// // west-bound at 4 m/s; we come from its starboard side (south), heading north
/// let t = Target { position: Vector2::new(600.0, 300.0), speed_mps: 4.0, course_deg: 270.0,
///                  size: TargetSize::LengthWidth { length: 30.0, width: 8.0 } };
/// let b = TargetBehaviour { reaction: Some(Reaction { range_m: 700.0, turn_deg: 40.0 }), ..Default::default() };
/// let mut m = Behaved::new(t, &b);
/// let own = ShipState::new(Vector2::zeros(), Vector2::new(0.0, 3.0));
/// m.step(0.0, 1.0, &own);
/// assert_eq!(m.now().course_deg, 310.0, "gives way: 40° to starboard");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Behaved {
    target: Target,
    /// The course it holds when not acting for us (its latest change's or its route's).
    course_deg: f64,
    changes: Vec<Change>,
    next: usize,
    route: Vec<nalgebra::Vector2<f64>>,
    leg: usize,
    reaction: Option<planning::behaviour::Reaction>,
    /// Acting for the own ship (turned), or done acting.
    acting: bool,
    done: bool,
}

/// A route's waypoint counts as reached within this many seconds of sailing, or 1 m.
const WAYPOINT_S: f64 = 2.0;

impl Behaved {
    /// `target` at time 0 moving as `behaviour` says.
    pub fn new(target: Target, behaviour: &planning::behaviour::TargetBehaviour) -> Behaved {
        let changes = behaviour
            .changes
            .iter()
            .map(|c| Change { at_s: c.at_s, speed_mps: c.speed_mps, course_deg: c.course_deg })
            .collect();
        let mut b = Behaved {
            target,
            course_deg: target.course_deg,
            changes: Vec::new(),
            next: 0,
            route: behaviour.route.clone(),
            leg: 0,
            reaction: behaviour.reaction,
            acting: false,
            done: false,
        };
        b.changes = changes;
        b.changes.sort_by(|a, c| a.at_s.total_cmp(&c.at_s));
        b
    }

    /// Where own is from us: ahead of our beam, and whether the range opens.
    fn own_relative(&self, own: &ShipState) -> (f64, bool, bool) {
        let d = own.position - self.target.position;
        let u = planning::dynamic::course_to_unit(self.target.course_deg);
        let opening = d.dot(&(own.velocity() - self.target.velocity())) > 0.0;
        (d.norm(), d.dot(&u) > 0.0, opening)
    }
}

impl TargetModel for Behaved {
    fn step(&mut self, t: f64, dt: f64, own: &ShipState) {
        // its own action for us, decided at the start of the step
        if let Some(r) = self.reaction
            && !self.done
        {
            let (range, ahead, opening) = self.own_relative(own);
            if !self.acting && range <= r.range_m && ahead {
                self.acting = true;
                self.target.course_deg = (self.course_deg + r.turn_deg).rem_euclid(360.0);
            } else if self.acting && !ahead && opening {
                (self.acting, self.done) = (false, true);
                self.target.course_deg = self.course_deg;
            }
        }
        // its route: the course to the next waypoint
        if !self.acting
            && let Some(w) = self.route.get(self.leg).copied()
        {
            let d = w - self.target.position;
            if d.norm() <= (self.target.speed_mps * WAYPOINT_S).max(1.0) {
                self.leg += 1;
            }
            if let Some(w) = self.route.get(self.leg) {
                let d = w - self.target.position;
                self.course_deg = d.x.atan2(d.y).to_degrees().rem_euclid(360.0);
                self.target.course_deg = self.course_deg;
            }
        }
        // its course and speed changes, exactly at their times (while acting, the course taken
        // is the one resumed)
        let (acting, mut course) = (self.acting, self.course_deg);
        integrate(&mut self.target, &self.changes, &mut self.next, (t, dt), |target, c| {
            target.speed_mps = c.speed_mps;
            course = c.course_deg;
            if !acting {
                target.course_deg = c.course_deg;
            }
        });
        self.course_deg = course;
    }

    fn now(&self) -> Target {
        self.target
    }
}

/// The models of a scenario's targets: each holds its course and speed ([`Scripted`] without
/// changes) unless its behaviour says otherwise ([`Behaved`]); a missing behaviour is constant.
pub fn models(targets: &[Target], behaviours: &[planning::behaviour::TargetBehaviour]) -> Vec<Box<dyn TargetModel>> {
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| match behaviours.get(k).filter(|b| !b.is_constant()) {
            Some(b) => Box::new(Behaved::new(*t, b)) as Box<dyn TargetModel>,
            None => Box::new(Scripted::new(*t, vec![])) as Box<dyn TargetModel>,
        })
        .collect()
}
