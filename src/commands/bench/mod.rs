//! `dgpmp2 bench`: run a folder of scenarios or a seeded random suite with every planner, open or
//! closed loop, and tabulate what was measured from the trajectories.

use std::path::PathBuf;

use clap::ValueEnum;

mod closed_loop;
mod open_loop;

pub use closed_loop::{Cases, Flying, run_closed_loop};
pub use open_loop::run_open_loop;

use super::{ModelKind, Output};

/// The options of `dgpmp2 bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Folder of scenario files (*.toml); not with --random.
    pub suite: Option<PathBuf>,
    /// Make and run a seeded random suite of this many encounters instead (1 to 100000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub random: Option<u64>,
    /// Seed of the random suite (the same seed gives the same suite).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The kind of random suite.
    #[arg(long, value_enum, default_value_t = RandomKind::UnderWay)]
    pub kind: RandomKind,
    /// Plan D-GPMP2 from the paper's single initial guess, without the homotopy starts.
    #[arg(long)]
    pub single_start: bool,
    /// Print a JSON array, one object per scenario and mode.
    #[arg(long)]
    pub json: bool,
    /// Fly every scenario of the folder (or, with --random, encounters under way at the hull's
    /// cruise speed) in closed loop (replanning while the ships move) with D-GPMP2 (frozen and
    /// predicted), D-GPMP2-COLREGs and DWA instead.
    #[arg(long)]
    pub closed_loop: bool,
    /// Closed loop: the own ship's model.
    #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
    pub model: ModelKind,
    /// Closed loop: replans per second.
    #[arg(long, default_value_t = 2.0)]
    pub replan_hz: f64,
    /// Closed loop: the longest look-ahead, seconds (default: the whole remaining route).
    #[arg(long)]
    pub horizon_s: Option<f64>,
    /// Closed loop: time per plan interval, seconds (default: the scenario's intervals).
    #[arg(long)]
    pub interval_s: Option<f64>,
    /// Closed loop: give up after this many seconds (default: three times the scenario's
    /// duration plus 30 s).
    #[arg(long)]
    pub max_time: Option<f64>,
    /// Closed loop: fly only these planners (comma-separated: dgpmp2_frozen, dgpmp2,
    /// dgpmp2_colregs, dwa; default all).
    #[arg(long, value_delimiter = ',')]
    pub planners: Vec<String>,
    /// With --random: run only the cases with these numbers (the number in a case's name, as
    /// `under-way-1000013`, to fly a failure again), instead of the first N.
    #[arg(long, value_delimiter = ',')]
    pub case: Vec<u64>,
    /// With --random: write the cases as scenario files (NAME.toml) into this folder instead of
    /// running them (to fly one with `dgpmp2 sim --plot`); the cruise speed is --model's.
    #[arg(long)]
    pub write_scenarios: Option<PathBuf>,
}

/// Which seeded random suite `bench --random` makes (`planning::suite`).
#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum RandomKind {
    /// Under way at cruise speed at start and goal, 150 s, targets on true collision courses
    /// from every bearing (the open loop cruises at 3 m/s, the closed loop at the hull's cruise).
    UnderWay,
    /// The same over 400 s at 10 m/s (at most the hull's cruise), targets kilometres away.
    Long,
    /// A long situation planned in one shot: 900 s at 8 m/s (at most the hull's cruise), one to
    /// three targets on exact collision courses, each of a chosen encounter (head-on, crossing from
    /// either side, overtaking, being overtaken: all five in turn), in 40 intervals.
    Situation,
    /// Dense traffic: 600 s straight at 3 m/s (the hull's cruise in closed loop) among 5 to 20
    /// targets 5-120 m long on exact collision courses, of every kind, at least two overtaking us.
    Dense,
    /// The easier suite of earlier tables: from rest to rest at 2–4 m/s, targets within 8 m of
    /// a collision course (open loop only).
    Rest,
    /// Land across the straight line, no targets: islands, a peninsula, a fjord with a bend and a
    /// mix in turn on 2.4 × 2.4 km (5 m cells, 20 m safety distance), 1.4–2 km from start to goal
    /// at 3 m/s (the hull's cruise in closed loop), measured against the shortest safe route.
    Archipelago,
}

/// Runs `dgpmp2 bench`: writes a random suite's scenarios, or flies the cases in closed loop, or
/// plans them open loop.
pub fn run(a: &BenchArgs) -> Result<Output, String> {
    if let Some(dir) = &a.write_scenarios {
        return match a.random {
            Some(n) => write_scenarios(dir, n as usize, a.seed, &a.case, a.kind, a.model),
            None => Err("--write-scenarios writes a random suite: give --random N".to_string()),
        };
    }
    if !a.closed_loop {
        let random = a.random.map(|n| (n as usize, a.seed, a.kind));
        return run_open_loop(a.suite.as_ref(), random, a.single_start, a.json);
    }
    let horizon = super::Horizon { horizon_s: a.horizon_s, interval_s: a.interval_s, max_time_s: a.max_time };
    let cases = match (&a.suite, a.random) {
        (Some(dir), None) => Cases::Folder(dir),
        (None, Some(_)) if !a.case.is_empty() => Cases::Numbered { numbers: &a.case, kind: a.kind },
        (None, Some(n)) => Cases::Random { n: n as usize, seed: a.seed, kind: a.kind },
        _ => return Err("give a scenario folder or --random N, not both".to_string()),
    };
    let how =
        Flying { model: a.model, replan_hz: a.replan_hz, horizon, single_start: a.single_start, planners: &a.planners };
    run_closed_loop(cases, &how, a.json)
}

/// Random case `k` of a suite: its name, problem and settings, the own ship cruising at
/// `cruise_mps` (the under-way kinds; the long kind at most 10 m/s).
pub fn random_case(
    kind: RandomKind,
    seed: u64,
    k: usize,
    cruise_mps: f64,
) -> Result<(String, planning::planner::Problem, planning::planner::PlannerSettings), String> {
    numbered_case(kind, case_number(seed, k as u64), cruise_mps)
}

/// The number (and name suffix) of case `k` of the suite with this seed.
fn case_number(seed: u64, k: u64) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(k)
}

/// The random case of a kind with this number (the one in its name: `under-way-1000013`).
pub fn numbered_case(
    kind: RandomKind,
    case: u64,
    cruise_mps: f64,
) -> Result<(String, planning::planner::Problem, planning::planner::PlannerSettings), String> {
    let base = planning::planner::PlannerSettings::default();
    match kind {
        RandomKind::UnderWay => planning::suite::under_way_encounter(case, cruise_mps, &base),
        RandomKind::Long => planning::suite::long_route_encounter(case, cruise_mps.min(10.0), &base),
        RandomKind::Situation => planning::suite::situation_encounter(case, cruise_mps.min(SITUATION_MPS), &base)
            .map(|(name, p, s, _)| (name, p, s)),
        RandomKind::Dense => {
            planning::suite::dense_encounter(case, cruise_mps, &base).map(|(name, p, s, _)| (name, p, s))
        }
        RandomKind::Rest => Ok(planning::suite::random_encounter(case, &base)),
        RandomKind::Archipelago => {
            planning::suite::archipelago_case(case, cruise_mps, &base).map(|(name, p, s, _)| (name, p, s))
        }
    }
    .map_err(|e| e.to_string())
}

/// The long situations' cruise speed, m/s (at most the hull's).
const SITUATION_MPS: f64 = 8.0;

/// The perfect tracker's (and the open loop's) cruise speed on a kind of random suite: 3 m/s, 10 m/s
/// on long routes, 8 m/s in long situations.
fn perfect_cruise(kind: RandomKind) -> f64 {
    match kind {
        RandomKind::Long => 10.0,
        RandomKind::Situation => SITUATION_MPS,
        RandomKind::UnderWay | RandomKind::Rest | RandomKind::Archipelago | RandomKind::Dense => 3.0,
    }
}

/// The cruise speed of the random suites for a model: the hull's, or the perfect tracker's
/// ([`perfect_cruise`]).
fn suite_cruise(model: ModelKind, kind: RandomKind) -> f64 {
    let start = sim::own_ship::ShipState::new(Default::default(), Default::default());
    let perfect = perfect_cruise(kind);
    model.own_model().hull(start).map_or(perfect, |h| sim::own_ship::CRUISE_FRACTION * h.limits().max_speed_mps)
}

/// The numbers of a random suite's cases: `numbers` if given, else the first `n` of `seed`.
fn suite_numbers(n: usize, seed: u64, numbers: &[u64]) -> Vec<u64> {
    if numbers.is_empty() { (0..n as u64).map(|k| case_number(seed, k)).collect() } else { numbers.to_vec() }
}

/// `dgpmp2 bench --random N --write-scenarios DIR`: writes each case of the suite (or the numbered
/// ones) as `DIR/NAME.toml`, at `model`'s cruise speed.
pub fn write_scenarios(
    dir: &std::path::Path,
    n: usize,
    seed: u64,
    numbers: &[u64],
    kind: RandomKind,
    model: ModelKind,
) -> Result<Output, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let cruise = suite_cruise(model, kind);
    let mut out = String::new();
    for number in suite_numbers(n, seed, numbers) {
        let (name, problem, settings) = numbered_case(kind, number, cruise)?;
        let shapes = match kind {
            RandomKind::Archipelago => {
                planning::suite::archipelago_case(number, cruise, &Default::default())
                    .map_err(|e| e.to_string())?
                    .3
                    .shapes
            }
            _ => vec![],
        };
        let text = planning::suite::scenario_toml(&name, &problem, &settings, &shapes).map_err(|e| e.to_string())?;
        let path = dir.join(format!("{name}.toml"));
        super::write_file(&path, &text)?;
        say!(out, "{}", path.display());
    }
    Ok(Output::answer(out))
}
