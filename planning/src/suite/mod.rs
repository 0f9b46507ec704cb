//! Benchmark suites: run scenarios in both prediction modes and measure each plan from its
//! trajectory, and make seeded random encounter suites.
//!
//! Success is measured, never taken from the planner: the time-aligned separation from every target
//! is at least its safe radius `R`, and the clearance to land is at least `ε` less half a map cell
//! (the resolution the map is known to).

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Vector2, Vector4};

use crate::Error;
use crate::dynamic::{Prediction, Target, TargetSize};
use crate::map::{OccupancyGrid, Shape};
use crate::planner::{Plan, Planner, PlannerSettings, Problem, closest_approach};
#[cfg(feature = "scenario")]
use crate::scenario::Scenario;
use crate::sdf::SignedDistanceField;

mod archipelago;

pub use archipelago::{
    ARCHIPELAGO_CELL_M, ARCHIPELAGO_SAFETY_M, ARCHIPELAGO_SIDE_M, Archipelago, LANDS, Land, archipelago_case,
    shortest_safe_route_m,
};

/// One planned case and what was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// Scenario name.
    pub scenario: String,
    /// `frozen` or `constant_velocity`.
    pub mode: &'static str,
    /// Separation ≥ R for every target and clearance ≥ ε − cell/2.
    pub success: bool,
    /// Path length, metres.
    pub path_length_m: f64,
    /// Minimum clearance to land, metres.
    pub min_clearance_m: f64,
    /// Smallest time-aligned separation over safe radius, over the targets (`None` without targets).
    pub min_separation_over_r: Option<f64>,
    /// Graph build and optimisation, milliseconds.
    pub plan_ms: f64,
}

/// The two prediction modes, in report order.
pub fn modes() -> [(&'static str, Prediction); 2] {
    [("frozen", Prediction::Frozen), ("constant_velocity", Prediction::ConstantVelocity { growth_mps: 0.0 })]
}

/// Plans `problem` with `settings` in `mode` and measures the result; the plan too.
pub fn run_case(
    name: &str,
    problem: &Problem,
    settings: &PlannerSettings,
    cell_m: f64,
    mode: (&'static str, Prediction),
) -> Result<(CaseResult, Plan), Error> {
    let mut s = settings.clone();
    s.dynamic.prediction = mode.1;
    let mut planner = Planner::new(s.clone())?;
    let t = Instant::now();
    let plan = planner.plan(problem, None)?;
    let plan_ms = t.elapsed().as_secs_f64() * 1e3;
    Ok((measure(name, mode.0, problem, &s, cell_m, &plan, plan_ms), plan))
}

/// What a plan achieved, measured from its dense trajectory (module docs), labelled `mode`.
pub fn measure(
    name: &str,
    mode: &'static str,
    problem: &Problem,
    settings: &PlannerSettings,
    cell_m: f64,
    plan: &Plan,
    plan_ms: f64,
) -> CaseResult {
    let ratio = problem
        .targets
        .iter()
        .map(|tg| closest_approach(&plan.dense, tg).0 / settings.dynamic.safe_radius(tg))
        .fold(None, |a: Option<f64>, r| Some(a.map_or(r, |a| a.min(r))));
    let clear = plan.min_clearance_m >= settings.safety_distance_m - 0.5 * cell_m;
    CaseResult {
        scenario: name.to_string(),
        mode,
        success: clear && ratio.is_none_or(|r| r >= 1.0),
        path_length_m: plan.path_length_m,
        min_clearance_m: plan.min_clearance_m,
        min_separation_over_r: ratio,
        plan_ms,
    }
}

/// Runs a loaded scenario in both prediction modes.
#[cfg(feature = "scenario")]
pub fn run_scenario(s: &Scenario) -> Result<Vec<CaseResult>, Error> {
    modes().into_iter().map(|m| Ok(run_case(&s.name, &s.problem, &s.settings, s.grid.cell(), m)?.0)).collect()
}

pub use crate::rng::SplitMix64;

/// A seeded random encounter on 200 × 200 m of open water: the own ship between two random points
/// at 2–4 m/s, and one to three targets on or near a collision course (each meets the own ship's
/// straight line at a random time within 8 m), with random course, speed 1–10 m/s and length 3–15 m.
///
/// ```
/// let a = planning::suite::random_encounter(7, &Default::default());
/// let b = planning::suite::random_encounter(7, &Default::default());
/// assert_eq!(a.1.start, b.1.start);
/// assert_eq!(a.1.targets, b.1.targets);
/// ```
pub fn random_encounter(seed: u64, base: &PlannerSettings) -> (String, Problem, PlannerSettings) {
    let mut rng = SplitMix64::new(seed);
    let (w, cell) = (200.0, 1.0);
    let grid = OccupancyGrid::from_shapes(Vector2::zeros(), cell, 200, 200, &[]).expect("open water"); // ok: constants
    let sdf = Arc::new(SignedDistanceField::from_grid(&grid));
    let angle = rng.uniform(0.0, std::f64::consts::TAU);
    let length = rng.uniform(80.0, 140.0);
    let centre = Vector2::new(w / 2.0, w / 2.0);
    let dir = Vector2::new(angle.cos(), angle.sin());
    let (a, b) = (centre - dir * length / 2.0, centre + dir * length / 2.0);
    let speed = rng.uniform(2.0, 4.0);
    let total = length / speed;
    let n_targets = 1 + (rng.next_u64() % 3) as usize;
    let targets = (0..n_targets)
        .map(|_| {
            let tm = rng.uniform(0.3, 0.7) * total;
            let meet = a + (b - a) * (tm / total) + Vector2::new(rng.uniform(-8.0, 8.0), rng.uniform(-8.0, 8.0));
            let course = rng.uniform(0.0, 360.0);
            let v = rng.uniform(1.0, 10.0);
            let len = rng.uniform(3.0, 15.0);
            let t = Target {
                position: Vector2::zeros(),
                speed_mps: v,
                course_deg: course,
                size: TargetSize::LengthWidth { length: len, width: 0.4 * len },
            };
            Target { position: meet - t.velocity() * tm, ..t }
        })
        .collect();
    let problem = Problem {
        sdf,
        body: Default::default(),
        start: Vector4::new(a.x, a.y, 0.0, 0.0),
        goal: Vector4::new(b.x, b.y, 0.0, 0.0),
        targets,
    };
    let settings = PlannerSettings { total_time_s: total, safety_distance_m: 1.0, obstacle_sigma: 0.1, ..base.clone() };
    (format!("random-{seed}"), problem, settings)
}

/// A seeded random encounter for a ship under way at `cruise_mps` (the field's harder kind): the own
/// ship runs 150 s straight on a random course at its cruise speed, under way at both ends; one to
/// three targets, each of length 1.35–15 m (width 0.35 of it) at 1–10 m/s on a random course, on a
/// true collision course (it passes within 3 m of where the own ship is at a random time in the
/// middle half of the run, so from any relative bearing), and starting at least 1.2 `R` away (from
/// just outside its safe radius to far off). The map is open water holding every track for twice
/// the run. The same seed gives the same encounter. 40 intervals of 3.75 s.
///
/// ```
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s) = planning::suite::under_way_encounter(7, 1.95, &base)?;
/// assert_eq!(name, "under-way-7");
/// assert!((p.start.fixed_rows::<2>(2).norm() - 1.95).abs() < 1e-12 && (s.total_time_s - 150.0).abs() < 1e-9);
/// assert!((1..=3).contains(&p.targets.len()));
/// // a cruise speed outside [0, 150] m/s is named
/// assert!(planning::suite::under_way_encounter(7, f64::NAN, &base).unwrap_err().to_string().contains("cruise_mps"));
/// # Ok::<(), planning::Error>(())
/// ```
pub fn under_way_encounter(
    seed: u64,
    cruise_mps: f64,
    base: &PlannerSettings,
) -> Result<(String, Problem, PlannerSettings), Error> {
    let (problem, settings) = random_under_way(seed ^ 0x0005_eed0_fa11, cruise_mps, 150.0, 40, base)?;
    Ok((format!("under-way-{seed}"), problem, settings))
}

/// The long-route kind of [`under_way_encounter`]: the same distribution of targets over a run of
/// 400 s (4 km at 10 m/s, the speed the field flies the Imazu cases at), 80 intervals of 5 s;
/// targets meet the own ship 100–300 s in, so the fast ones start kilometres away.
///
/// ```
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s) = planning::suite::long_route_encounter(7, 10.0, &base)?;
/// assert_eq!(name, "long-route-7");
/// assert!((s.total_time_s - 400.0).abs() < 1e-9 && s.intervals == 80);
/// assert!((p.goal - p.start).fixed_rows::<2>(0).norm() > 3999.0);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn long_route_encounter(
    seed: u64,
    cruise_mps: f64,
    base: &PlannerSettings,
) -> Result<(String, Problem, PlannerSettings), Error> {
    let (problem, settings) = random_under_way(seed ^ 0x0010_9a55_a9e5, cruise_mps, 400.0, 80, base)?;
    Ok((format!("long-route-{seed}"), problem, settings))
}

/// The encounter a target of a [`situation_encounter`] is made to be, by its course and speed
/// relative to ours (rules 13-15 and 17).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Made {
    /// Reciprocal course (±6°), 3-10 m/s.
    HeadOn,
    /// From our starboard side, crossing to port (its course 30-150° to port of ours): we give way.
    CrossingFromStarboard,
    /// From our port side, crossing to starboard: we stand on.
    CrossingFromPort,
    /// Ahead on our course (±10°) at 30-60 % of our speed: we overtake it.
    Overtaken,
    /// Astern on our course (±10°) at 1.4-1.9 times our speed: it overtakes us.
    Overtaking,
}

/// Every kind of [`Made`], in the order a situation's targets take them.
pub const MADE: [Made; 5] =
    [Made::HeadOn, Made::CrossingFromStarboard, Made::CrossingFromPort, Made::Overtaken, Made::Overtaking];

/// A seeded long situation planned in one shot (the field's long encounters): the own ship 900 s
/// straight on a random course at `cruise_mps` (7.2 km at 8 m/s), under way at both ends; one to
/// three targets of length 5-60 m (width a quarter of it), each on an exact collision course (it
/// is where the own ship is at a random time in the middle half of the run) and of the kind
/// [`Made`] names: the first target's kind cycles with the seed through all five, and the next
/// targets take the kinds after it. Each starts at least 1.2 `R` away. 40 intervals of 22.5 s.
///
/// ```
/// use planning::suite::{situation_encounter, MADE};
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s, made) = situation_encounter(7, 8.0, &base)?;
/// assert_eq!(name, "situation-7");
/// assert!((s.total_time_s - 900.0).abs() < 1e-9 && s.intervals == 40);
/// assert_eq!(made.len(), p.targets.len());
/// assert_eq!(made[0], MADE[7 % 5]);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn situation_encounter(
    seed: u64,
    cruise_mps: f64,
    base: &PlannerSettings,
) -> Result<(String, Problem, PlannerSettings, Vec<Made>), Error> {
    let total = 900.0;
    let (mut rng, (a, b, dir, heading)) = straight_run(seed ^ 0x0051_7a71_0a5e, cruise_mps, total, base)?;
    let n_targets = 1 + (rng.next_u64() % 3) as usize;
    let (mut targets, mut made) = (Vec::with_capacity(n_targets), Vec::with_capacity(n_targets));
    while targets.len() < n_targets {
        let kind = MADE[(seed as usize + targets.len()) % MADE.len()];
        let tm = rng.uniform(0.25, 0.75) * total;
        let t = made_target(&mut rng, kind, (a, dir, heading), cruise_mps, tm, 60.0);
        if (t.position - a).norm() >= 1.2 * base.dynamic.safe_radius(&t) {
            targets.push(t);
            made.push(kind);
        }
    }
    let (problem, settings) = open_water((a, b, dir), cruise_mps, targets, (total, 40), base)?;
    Ok((format!("situation-{seed}"), problem, settings, made))
}

/// A straight run: its start, end, unit direction and course (radians).
type Run = (Vector2<f64>, Vector2<f64>, Vector2<f64>, f64);

/// The own ship's straight run of a one-shot suite: the seeded generator, and from the origin on a
/// random course at `cruise_mps` for `total` seconds its start, end, direction and course
/// (radians); the speed and `base` checked.
fn straight_run(seed: u64, cruise_mps: f64, total: f64, base: &PlannerSettings) -> Result<(SplitMix64, Run), Error> {
    crate::ranges::check("cruise_mps", cruise_mps, crate::ranges::SPEED_MPS, "m/s")?;
    base.validate()?;
    let mut rng = SplitMix64::new(seed);
    let heading = rng.uniform(0.0, std::f64::consts::TAU);
    let dir = Vector2::new(heading.sin(), heading.cos());
    Ok((rng, (Vector2::zeros(), dir * (cruise_mps * total), dir, heading)))
}

/// A target of `kind` on an exact collision course with an own ship sailing from `a` along `dir`
/// (course `heading`, radians) at `cruise_mps`: where the own ship is at `tm` seconds, it is too;
/// 5 m to `max_len_m` long, a quarter as wide.
fn made_target(
    rng: &mut SplitMix64,
    kind: Made,
    (a, dir, heading): (Vector2<f64>, Vector2<f64>, f64),
    cruise_mps: f64,
    tm: f64,
    max_len_m: f64,
) -> Target {
    let meet = a + dir * (cruise_mps * tm);
    // the target's course relative to ours (clockwise, degrees) and its speed
    let (relative, speed) = match kind {
        Made::HeadOn => (180.0 + rng.uniform(-6.0, 6.0), rng.uniform(3.0, 10.0)),
        Made::CrossingFromStarboard => (-rng.uniform(30.0, 150.0), rng.uniform(2.0, 10.0)),
        Made::CrossingFromPort => (rng.uniform(30.0, 150.0), rng.uniform(2.0, 10.0)),
        Made::Overtaken => (rng.uniform(-10.0, 10.0), rng.uniform(0.3, 0.6) * cruise_mps),
        Made::Overtaking => (rng.uniform(-10.0, 10.0), (rng.uniform(1.4, 1.9) * cruise_mps).min(20.0)),
    };
    let len = rng.uniform(5.0, max_len_m);
    let t = Target {
        position: Vector2::zeros(),
        speed_mps: speed,
        course_deg: (heading.to_degrees() + relative).rem_euclid(360.0),
        size: TargetSize::LengthWidth { length: len, width: 0.25 * len },
    };
    Target { position: meet - t.velocity() * tm, ..t }
}

/// A seeded case of dense traffic: the own ship 600 s straight on a random course at `cruise_mps`,
/// under way at both ends, among 5 to 20 targets 5-120 m long, each on an exact collision course
/// (where the own ship is at a random time in the middle 60 % of the run) of a random kind of
/// [`Made`], at least two of them overtaking us; each starts at least 1.5 `R` away. 60 intervals
/// of 10 s.
///
/// ```
/// use planning::suite::{dense_encounter, Made};
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s, made) = dense_encounter(7, 3.0, &base)?;
/// assert_eq!(name, "dense-7");
/// assert!((5..=20).contains(&p.targets.len()) && s.intervals == 60);
/// assert!(made.iter().filter(|m| **m == Made::Overtaking).count() >= 2);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn dense_encounter(
    seed: u64,
    cruise_mps: f64,
    base: &PlannerSettings,
) -> Result<(String, Problem, PlannerSettings, Vec<Made>), Error> {
    let total = 600.0;
    let (mut rng, (a, b, dir, heading)) = straight_run(seed ^ 0x00de_05e0_7a4f, cruise_mps, total, base)?;
    let n_targets = 5 + (rng.next_u64() % 16) as usize;
    let (mut targets, mut made) = (Vec::with_capacity(n_targets), Vec::with_capacity(n_targets));
    while targets.len() < n_targets {
        let kind = if targets.len() < 2 { Made::Overtaking } else { MADE[(rng.next_u64() % 5) as usize] };
        let tm = rng.uniform(0.2, 0.8) * total;
        let t = made_target(&mut rng, kind, (a, dir, heading), cruise_mps, tm, 120.0);
        if (t.position - a).norm() >= 1.5 * base.dynamic.safe_radius(&t) {
            targets.push(t);
            made.push(kind);
        }
    }
    let (problem, settings) = open_water((a, b, dir), cruise_mps, targets, (total, 60), base)?;
    Ok((format!("dense-{seed}"), problem, settings, made))
}

fn random_under_way(
    seed: u64,
    cruise_mps: f64,
    total: f64,
    intervals: usize,
    base: &PlannerSettings,
) -> Result<(Problem, PlannerSettings), Error> {
    crate::ranges::check("cruise_mps", cruise_mps, crate::ranges::SPEED_MPS, "m/s")?;
    base.validate()?;
    let mut rng = SplitMix64::new(seed);
    let heading = rng.uniform(0.0, std::f64::consts::TAU);
    let dir = Vector2::new(heading.sin(), heading.cos());
    let length = cruise_mps * total;
    let (a, b) = (Vector2::zeros(), dir * length);
    let model = base.dynamic;
    let n_targets = 1 + (rng.next_u64() % 3) as usize;
    let mut targets = Vec::with_capacity(n_targets);
    while targets.len() < n_targets {
        let tm = rng.uniform(0.25, 0.75) * total;
        let miss = rng.uniform(0.0, 3.0);
        let miss_dir = rng.uniform(0.0, std::f64::consts::TAU);
        let meet = a + dir * (cruise_mps * tm) + Vector2::new(miss_dir.cos(), miss_dir.sin()) * miss;
        let len = rng.uniform(1.35, 15.0);
        let t = Target {
            position: Vector2::zeros(),
            speed_mps: rng.uniform(1.0, 10.0),
            course_deg: rng.uniform(0.0, 360.0),
            size: TargetSize::LengthWidth { length: len, width: 0.35 * len },
        };
        let t = Target { position: meet - t.velocity() * tm, ..t };
        if (t.position - a).norm() >= 1.2 * model.safe_radius(&t) {
            targets.push(t);
        }
    }
    open_water((a, b, dir), cruise_mps, targets, (total, intervals), base)
}

/// The problem and settings of a run from `a` to `b` at `cruise_mps` along `dir` (under way at both
/// ends) among `targets`, on open water holding every track over twice the run.
fn open_water(
    (a, b, dir): (Vector2<f64>, Vector2<f64>, Vector2<f64>),
    cruise_mps: f64,
    targets: Vec<Target>,
    (total, intervals): (f64, usize),
    base: &PlannerSettings,
) -> Result<(Problem, PlannerSettings), Error> {
    // open water around every track over twice the run, at most 1000 cells a side
    let mut lo = a.inf(&b);
    let mut hi = a.sup(&b);
    for t in &targets {
        for p in [t.position, t.position_at(2.0 * total)] {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    let margin = 100.0;
    let (lo, hi) = (lo.add_scalar(-margin), hi.add_scalar(margin));
    let span = (hi - lo).max();
    let cell = (span / 1000.0).max(1.0).ceil();
    let n = (span / cell).ceil() as usize + 1;
    // at most 150 m/s for 400 s and targets at 10 m/s: tens of kilometres at most, within the limits
    let grid = OccupancyGrid::from_shapes(lo, cell, n, n, &[])?;
    let problem = Problem {
        sdf: Arc::new(SignedDistanceField::from_grid(&grid)),
        body: Default::default(),
        start: Vector4::new(a.x, a.y, dir.x * cruise_mps, dir.y * cruise_mps),
        goal: Vector4::new(b.x, b.y, dir.x * cruise_mps, dir.y * cruise_mps),
        targets,
    };
    let settings = PlannerSettings {
        total_time_s: total,
        intervals,
        interpolation_points: 4,
        safety_distance_m: 1.0,
        obstacle_sigma: 0.1,
        ..base.clone()
    };
    Ok((problem, settings))
}

/// A random case as a scenario file (TOML) that [`Scenario::from_toml`] loads back to the same
/// problem, to fly or plot a case of a suite on its own (`dgpmp2 bench --write-scenarios`). The
/// map's land is written as `shapes` (an [`archipelago_case`]'s); without shapes only open water
/// (every cell free) can be written. The planner fields the suites set are written, the rest keep
/// their defaults.
///
/// ```
/// let base = planning::planner::PlannerSettings::default();
/// let (name, p, s) = planning::suite::under_way_encounter(7, 3.0, &base)?;
/// let text = planning::suite::scenario_toml(&name, &p, &s, &[])?;
/// let back = planning::scenario::Scenario::from_toml(&text, std::path::Path::new("."), "x")?;
/// assert_eq!(back.name, "under-way-7");
/// assert_eq!(back.problem.targets.len(), p.targets.len());
/// assert!((back.problem.start - p.start).norm() < 1e-6 && back.settings.intervals == s.intervals);
/// // an archipelago's land comes back cell for cell
/// let (name, p, s, made) = planning::suite::archipelago_case(3, 3.0, &base)?;
/// let text = planning::suite::scenario_toml(&name, &p, &s, &made.shapes)?;
/// let back = planning::scenario::Scenario::from_toml(&text, std::path::Path::new("."), "x")?;
/// assert_eq!(back.problem.sdf.values(), p.sdf.values());
/// # Ok::<(), planning::Error>(())
/// ```
pub fn scenario_toml(
    name: &str,
    problem: &Problem,
    settings: &PlannerSettings,
    shapes: &[Shape],
) -> Result<String, Error> {
    let sdf = &problem.sdf;
    if shapes.is_empty() && (0..sdf.rows()).any(|r| (0..sdf.cols()).any(|c| sdf.at(r, c) <= 0.0)) {
        return Err(Error::invalid(
            "map",
            "a map with land can be written as a scenario only with the shapes it was drawn from",
        ));
    }
    let (o, cell) = (sdf.origin(), sdf.cell());
    let state = |table: &str, x: &Vector4<f64>| {
        format!("[{table}]\nx_m = {:?}\ny_m = {:?}\nvx_mps = {:?}\nvy_mps = {:?}\n\n", x[0], x[1], x[2], x[3])
    };
    let mut out = format!(
        "# {name}: a case of dgpmp2's random suites (planning::suite), written by `dgpmp2 bench --write-scenarios`\n\
         name = {name:?}\n\n[map]\nwidth_m = {:?}\nheight_m = {:?}\ncell_m = {cell:?}\norigin_x_m = {:?}\norigin_y_m = {:?}\n\n",
        sdf.cols() as f64 * cell,
        sdf.rows() as f64 * cell,
        o.x,
        o.y
    );
    for shape in shapes {
        out += &match shape {
            Shape::Circle { centre, radius } => {
                format!("[[map.circles]]\nx_m = {:?}\ny_m = {:?}\nradius_m = {radius:?}\n\n", centre.x, centre.y)
            }
            Shape::Rectangle { min, max } => format!(
                "[[map.rectangles]]\nx_min_m = {:?}\nx_max_m = {:?}\ny_min_m = {:?}\ny_max_m = {:?}\n\n",
                min.x, max.x, min.y, max.y
            ),
            Shape::Polygon { points } => format!("[[map.polygons]]\npoints_m = {}\n\n", toml_points(points)),
            Shape::Rings { rings } => {
                let holes: Vec<String> = rings.iter().skip(1).map(|r| toml_points(r)).collect();
                let outline = rings.first().map_or("[]".into(), |r| toml_points(r));
                format!("[[map.polygons]]\npoints_m = {outline}\nholes_m = [{}]\n\n", holes.join(", "))
            }
        };
    }
    out += &state("start", &problem.start);
    out += &state("goal", &problem.goal);
    out += &format!(
        "[planner]\ntotal_time_s = {:?}\nintervals = {}\ninterpolation_points = {}\nsafety_distance_m = {:?}\nobstacle_sigma = {:?}\nmulti_start = {}\n",
        settings.total_time_s,
        settings.intervals,
        settings.interpolation_points,
        settings.safety_distance_m,
        settings.obstacle_sigma,
        settings.multi_start
    );
    for t in &problem.targets {
        out += &format!(
            "\n[[targets]]\nx_m = {:?}\ny_m = {:?}\nspeed_mps = {:?}\ncourse_deg = {:?}\n",
            t.position.x, t.position.y, t.speed_mps, t.course_deg
        );
        out += &match t.size {
            TargetSize::LengthWidth { length, width } => format!("length_m = {length:?}\nwidth_m = {width:?}\n"),
            TargetSize::Ais { a, b, c, d } => {
                format!("ais_a_m = {a:?}\nais_b_m = {b:?}\nais_c_m = {c:?}\nais_d_m = {d:?}\n")
            }
        };
    }
    Ok(out)
}

/// `[[x, y], ...]` in TOML.
fn toml_points(points: &[Vector2<f64>]) -> String {
    let pts: Vec<String> = points.iter().map(|p| format!("[{:?}, {:?}]", p.x, p.y)).collect();
    format!("[{}]", pts.join(", "))
}
