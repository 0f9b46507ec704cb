//! `dgpmp2`: the command-line program. Each command's options and its run are in its module under
//! `commands/`.
//!
//! Exit status: 0 for an answer, 1 for an error (bad input, a file that cannot be read or
//! written), 2 for a usage error, 3 for an honest answer that is unsafe (an infeasible plan, a
//! collision) unless `--allow-infeasible` / `--allow-collision` accepts it.

#[macro_use]
mod commands;

use std::io::Write as _;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    Bench(commands::bench::BenchArgs),
    /// Plan a trajectory for a scenario file (TOML) and report it.
    Plan(commands::plan::PlanArgs),
    /// Run a closed-loop mission on a scenario: the own ship follows replanned trajectories with a
    /// vessel model while the targets move; report what was measured.
    #[command(allow_negative_numbers = true)]
    Sim(commands::sim::SimArgs),
    /// Look inside a recorded NMEA log: what the decoder counted, how the replay is timed, and the
    /// vessels heard (name, dimensions, messages, first and last time, last position, SOG, COG).
    Ais(commands::ais::AisArgs),
    /// Optimise a 2-D or 3-D pose graph (g2o VERTEX_SE2 / EDGE_SE2 or VERTEX_SE3:QUAT /
    /// EDGE_SE3:QUAT) from its initial guess.
    #[command(allow_negative_numbers = true)]
    G2o(commands::g2o::G2oArgs),
    /// Self-play: vessels on a circle, each bound for the point opposite, all running the planner
    /// and seeing one another only as targets; report each vessel as `sim` reports the own ship.
    Selfplay(commands::selfplay::SelfplayArgs),
    /// Run the planner on a boat: listen for the own fix and AIS (NMEA 0183 over UDP or TCP),
    /// replan at its rate, send autopilot orders and the plan, and stream JSON status lines.
    #[command(allow_negative_numbers = true)]
    Run(commands::live::RunArgs),
    /// Play the boat to `dgpmp2 run` from the same mission file: the hull model steers to the
    /// orders it hears, the targets move, the fix and their AIS go out; report what was sailed.
    Boat(commands::live::BoatArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Bench(a) => commands::bench::run(a),
        Command::Plan(a) => commands::plan::run(a),
        Command::Sim(a) => commands::sim::run(a),
        Command::Ais(a) => commands::ais::run(a),
        Command::G2o(a) => commands::g2o::run(a),
        Command::Selfplay(a) => commands::selfplay::run(a),
        Command::Run(a) => commands::live::run(a),
        Command::Boat(a) => commands::live::boat(a),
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
