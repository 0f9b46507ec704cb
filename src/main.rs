//! `dgpmp2`: the command-line program. The options are here; each command runs in its module
//! under `commands/`.
//!
//! Exit status: 0 for an answer, 1 for an error (bad input, a file that cannot be read or
//! written), 2 for a usage error, 3 for an honest answer that is unsafe (an infeasible plan, a
//! collision) unless `--allow-infeasible` / `--allow-collision` accepts it.

#[macro_use]
mod commands;

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(name = "dgpmp2", version, about = "Gaussian-process motion planning for unmanned surface vehicles")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every scenario of a folder (or a seeded random suite) with D-GPMP2 in both prediction
    /// modes and with D-GPMP2-COLREGs, and tabulate what was measured from the trajectories.
    #[command(allow_negative_numbers = true)]
    Bench {
        /// Folder of scenario files (*.toml); not with --random.
        suite: Option<PathBuf>,
        /// Make and run a seeded random suite of this many encounters instead (1 to 100000).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        random: Option<u64>,
        /// Seed of the random suite (the same seed gives the same suite).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The kind of random suite.
        #[arg(long, value_enum, default_value_t = RandomKind::UnderWay)]
        kind: RandomKind,
        /// Plan D-GPMP2 from the paper's single initial guess, without the homotopy starts.
        #[arg(long)]
        single_start: bool,
        /// Print a JSON array, one object per scenario and mode.
        #[arg(long)]
        json: bool,
        /// Fly every scenario of the folder (or, with --random, encounters under way at the hull's
        /// cruise speed) in closed loop (replanning while the ships move) with D-GPMP2 (frozen and
        /// predicted), D-GPMP2-COLREGs and DWA instead.
        #[arg(long)]
        closed_loop: bool,
        /// Closed loop: the own ship's model.
        #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
        model: ModelKind,
        /// Closed loop: replans per second.
        #[arg(long, default_value_t = 2.0)]
        replan_hz: f64,
        /// Closed loop: the longest look-ahead, seconds (default: the whole remaining route).
        #[arg(long)]
        horizon_s: Option<f64>,
        /// Closed loop: time per plan interval, seconds (default: the scenario's intervals).
        #[arg(long)]
        interval_s: Option<f64>,
        /// Closed loop: give up after this many seconds (default: three times the scenario's
        /// duration plus 30 s).
        #[arg(long)]
        max_time: Option<f64>,
        /// Closed loop: fly only these planners (comma-separated: dgpmp2_frozen, dgpmp2,
        /// dgpmp2_colregs, dwa; default all).
        #[arg(long, value_delimiter = ',')]
        planners: Vec<String>,
        /// With --random: run only the cases with these numbers (the number in a case's name, as
        /// `under-way-1000013`, to fly a failure again), instead of the first N.
        #[arg(long, value_delimiter = ',')]
        case: Vec<u64>,
        /// With --random: write the cases as scenario files (NAME.toml) into this folder instead of
        /// running them (to fly one with `dgpmp2 sim --plot`); the cruise speed is --model's.
        #[arg(long)]
        write_scenarios: Option<PathBuf>,
    },
    /// Plan a trajectory for a scenario file (TOML) and report it.
    Plan {
        /// The scenario file.
        scenario: PathBuf,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
        /// Write the dense trajectory as CSV (t,x,y,vx,vy).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Draw the map, its signed distance field and the trajectory (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Plan with D-GPMP2-COLREGs (encounter classification, feasible-region initialisation from
        /// several seeds, COLREG factors) instead of D-GPMP2.
        #[arg(long)]
        colregs: bool,
        /// D-GPMP2-COLREGs: seeds planned in parallel (1 to 64).
        #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=colregs::planner::MAX_SEEDS as u64))]
        seeds: u64,
        /// D-GPMP2-COLREGs: the first seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Exit 0 even when the plan is infeasible (through land, or inside a target's safe radius
        /// after being clear of it); it is reported either way. Without it such a plan exits 3.
        #[arg(long)]
        allow_infeasible: bool,
    },
    /// Run a closed-loop mission on a scenario: the own ship follows replanned trajectories with a
    /// vessel model while the targets move; report what was measured.
    #[command(allow_negative_numbers = true)]
    Sim {
        /// The scenario file (map, start, goal, planner settings, targets at constant velocity).
        scenario: PathBuf,
        /// The own ship's model.
        #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
        model: ModelKind,
        /// Replan with D-GPMP2-COLREGs instead of D-GPMP2.
        #[arg(long)]
        colregs: bool,
        /// Replay a recorded AIS stream (NMEA 0183) instead of the scenario's targets, timed by its
        /// tag blocks' `c:` (UNIX seconds), else by its GNSS sentences' UTC time, else by the AIS
        /// reports' UTC seconds (`dgpmp2 ais FILE` shows which). Needs --datum, or the scenario's
        /// map.datum_deg.
        #[arg(long)]
        ais: Option<PathBuf>,
        /// The local frame's datum for --ais, "LAT,LON" in degrees (south and west negative:
        /// `--datum -33.86,151.2`); overrides the scenario's map.datum_deg.
        #[arg(long, allow_hyphen_values = true)]
        datum: Option<String>,
        /// Feed the scenario's targets through simulated AIS broadcasts every this many seconds.
        #[arg(long)]
        ais_interval: Option<f64>,
        /// Replans per second.
        #[arg(long, default_value_t = 10.0)]
        replan_hz: f64,
        /// Give up after this many seconds.
        #[arg(long, default_value_t = 300.0)]
        max_time: f64,
        /// The goal is reached within this many metres (default: two hull lengths, at least 3 m).
        #[arg(long)]
        goal_tolerance: Option<f64>,
        /// The longest look-ahead, seconds (default: the whole remaining route); beyond it each
        /// plan ends at an intermediate goal on the route.
        #[arg(long)]
        horizon_s: Option<f64>,
        /// Time per plan interval, seconds (default: the scenario's intervals over its duration).
        #[arg(long)]
        interval_s: Option<f64>,
        /// Draw a storyboard of both vessels every 2 s, or at a spacing that keeps a long mission's marks readable (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the log as CSV (t, own x, y, vx, vy, heading, speed, then each target's x, y).
        #[arg(long)]
        log: Option<PathBuf>,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
        /// Exit 0 even when the own ship collides; it is reported either way. Without it a
        /// collision exits 3.
        #[arg(long)]
        allow_collision: bool,
    },
    /// Look inside a recorded NMEA log: what the decoder counted, how the replay is timed, and the
    /// vessels heard (name, dimensions, messages, first and last time, last position, SOG, COG).
    Ais {
        /// The log (NMEA 0183 lines, with or without tag blocks).
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Also give positions in the local frame of this datum, "LAT,LON" in degrees (east and
        /// north metres).
        #[arg(long, allow_hyphen_values = true)]
        datum: Option<String>,
    },
    /// Optimise a 2-D or 3-D pose graph (g2o VERTEX_SE2 / EDGE_SE2 or VERTEX_SE3:QUAT /
    /// EDGE_SE3:QUAT) from its initial guess.
    #[command(allow_negative_numbers = true)]
    G2o {
        /// The g2o file.
        file: PathBuf,
        /// Which optimiser.
        #[arg(long, value_enum, default_value_t = OptimizerKind::Lm)]
        optimizer: OptimizerKind,
        /// Write the optimised graph here (g2o).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Standard deviation of the prior that anchors the first pose (GTSAM's convention: 1e-3).
        #[arg(long, default_value_t = 1e-3)]
        anchor_sigma: f64,
        /// Where to start: the file's poses, or a LAGO estimate computed from the edges.
        #[arg(long, value_enum, default_value_t = InitKind::File)]
        init: InitKind,
    },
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
    /// The easier suite of earlier tables: from rest to rest at 2–4 m/s, targets within 8 m of
    /// a collision course (open loop only).
    Rest,
    /// Land across the straight line, no targets: islands, a peninsula, a fjord with a bend and a
    /// mix in turn on 2.4 × 2.4 km (5 m cells, 20 m safety distance), 1.4–2 km from start to goal
    /// at 3 m/s (the hull's cruise in closed loop), measured against the shortest safe route.
    Archipelago,
}

#[derive(Copy, Clone, ValueEnum)]
enum ModelKind {
    /// Follows the plan exactly (the paper's "perfect autopilot").
    Perfect,
    /// The WAM-V 16's 3-DOF model (2.3 m/s) with line-of-sight guidance (also `3dof`).
    #[value(name = "wamv", alias = "3dof")]
    ThreeDof,
    /// The Telemetron's 3-DOF model (8 × 3 m, 9.7 m/s) with its course and speed autopilot.
    Telemetron,
    /// The first-order kinematic course/speed model (0–15 m/s, 15 °/s).
    Kinematic,
}

impl ModelKind {
    /// The mission's own-ship model.
    fn own_model(self) -> sim::mission::OwnModel {
        match self {
            ModelKind::Perfect => sim::mission::OwnModel::Perfect,
            ModelKind::ThreeDof => sim::mission::OwnModel::ThreeDof(Default::default(), Default::default()),
            ModelKind::Telemetron => sim::mission::OwnModel::Telemetron(Default::default()),
            ModelKind::Kinematic => sim::mission::OwnModel::Kinematic,
        }
    }

    /// Its name in output.
    fn name(self) -> &'static str {
        match self {
            ModelKind::Perfect => "perfect",
            ModelKind::ThreeDof => "wamv",
            ModelKind::Telemetron => "telemetron",
            ModelKind::Kinematic => "kinematic",
        }
    }
}

#[derive(Copy, Clone, ValueEnum)]
enum InitKind {
    /// The VERTEX_SE2 poses of the file.
    File,
    /// LAGO: linear orientation estimate with loop closures regularised by 2π, then positions.
    Lago,
}

#[derive(Copy, Clone, ValueEnum)]
enum OptimizerKind {
    /// Levenberg-Marquardt (GTSAM's defaults).
    Lm,
    /// Gauss-Newton.
    Gn,
    /// Powell's dogleg (GTSAM's trust-region semantics and defaults).
    Dogleg,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Bench {
            suite,
            random,
            seed,
            kind,
            single_start,
            json,
            closed_loop,
            model,
            replan_hz,
            horizon_s,
            interval_s,
            max_time,
            planners,
            case,
            write_scenarios,
        } => {
            if let Some(dir) = write_scenarios {
                match random {
                    Some(n) => commands::bench::write_scenarios(dir, *n as usize, *seed, case, *kind, *model),
                    None => Err("--write-scenarios writes a random suite: give --random N".to_string()),
                }
            } else if *closed_loop {
                let horizon =
                    commands::Horizon { horizon_s: *horizon_s, interval_s: *interval_s, max_time_s: *max_time };
                let cases = match (suite, random) {
                    (Some(dir), None) => commands::bench::Cases::Folder(dir),
                    (None, Some(_)) if !case.is_empty() => {
                        commands::bench::Cases::Numbered { numbers: case, kind: *kind }
                    }
                    (None, Some(n)) => commands::bench::Cases::Random { n: *n as usize, seed: *seed, kind: *kind },
                    _ => {
                        let _ = writeln!(std::io::stderr(), "error: give a scenario folder or --random N, not both");
                        return ExitCode::FAILURE;
                    }
                };
                commands::bench::run_closed_loop(cases, *model, *replan_hz, horizon, *single_start, planners, *json)
            } else {
                let random = random.map(|n| (n as usize, *seed, *kind));
                commands::bench::run_open_loop(suite.as_ref(), random, *single_start, *json)
            }
        }
        Command::Plan { scenario, json, csv, plot, colregs, seeds, seed, allow_infeasible } => {
            commands::plan::run(commands::plan::PlanArgs {
                path: scenario,
                json: *json,
                csv: csv.as_ref(),
                plot: plot.as_ref(),
                colregs: colregs.then(|| colregs::planner::ColregSettings {
                    seeds: *seeds as usize,
                    seed: *seed,
                    ..Default::default()
                }),
                allow_infeasible: *allow_infeasible,
            })
        }
        Command::Sim {
            scenario,
            model,
            colregs,
            ais,
            datum,
            ais_interval,
            replan_hz,
            max_time,
            goal_tolerance,
            horizon_s,
            interval_s,
            plot,
            log,
            json,
            allow_collision,
        } => commands::sim::run(commands::sim::SimArgs {
            scenario,
            model: *model,
            colregs: *colregs,
            ais: ais.as_ref(),
            datum: datum.as_deref(),
            ais_interval: *ais_interval,
            replan_hz: *replan_hz,
            max_time: *max_time,
            goal_tolerance: *goal_tolerance,
            horizon: commands::Horizon { horizon_s: *horizon_s, interval_s: *interval_s, max_time_s: None },
            plot: plot.as_ref(),
            log: log.as_ref(),
            json: *json,
            allow_collision: *allow_collision,
        }),
        Command::Ais { file, json, datum } => {
            commands::ais::run(commands::ais::AisArgs { file, json: *json, datum: datum.as_deref() })
        }
        Command::G2o { file, optimizer, out, json, anchor_sigma, init } => commands::g2o::run(commands::g2o::G2oArgs {
            file,
            optimizer: *optimizer,
            out: out.as_ref(),
            json: *json,
            anchor_sigma: *anchor_sigma,
            init: *init,
        }),
    };
    let error = |message: &str| {
        let _ = writeln!(std::io::stderr(), "error: {message}");
        ExitCode::FAILURE
    };
    match res {
        Ok(output) => {
            let mut stdout = std::io::stdout().lock();
            if let Err(e) = stdout.write_all(output.stdout.as_bytes()).and_then(|()| stdout.flush()) {
                return error(&format!("writing to standard output: {e}"));
            }
            match output.failure {
                Some(why) => {
                    let _ = writeln!(std::io::stderr(), "unsafe: {why}");
                    ExitCode::from(commands::EXIT_UNSAFE)
                }
                None => ExitCode::SUCCESS,
            }
        }
        Err(e) => error(&e),
    }
}
