//! `dgpmp2 run` (the planner as a long-running process on a boat, `live::runner`) and `dgpmp2
//! boat` (a companion that plays the boat to it from the same mission file, `live::boat`).

use std::io::Write as _;
use std::path::PathBuf;

use super::Output;

/// The options of `dgpmp2 run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The mission file (TOML: the scenario, the hull, the inputs and outputs; `live::config`).
    pub mission: PathBuf,
    /// Write the status lines (JSON, one per replan and per alarm) to this file instead of
    /// standard output.
    #[arg(long)]
    pub status: Option<PathBuf>,
    /// Stop after this many mission seconds (default: at the goal).
    #[arg(long)]
    pub max_time: Option<f64>,
    /// Mission seconds per wall-clock second: 1 on a boat, more against `dgpmp2 boat
    /// --time-scale` (the same factor).
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
    /// Give up if no own fix comes in this many seconds.
    #[arg(long, default_value_t = 60.0)]
    pub first_fix_timeout: f64,
    /// At the end, draw a storyboard of the track sailed and the traffic as tracked (PNG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Runs `dgpmp2 run`: the status lines stream as they come; the exit status is 0 at the goal.
pub fn run(a: &RunArgs) -> Result<Output, String> {
    let mission = live::config::LiveMission::load(&a.mission).map_err(|e| e.to_string())?;
    let options = live::runner::RunOptions {
        time_scale: a.time_scale,
        max_time_s: a.max_time,
        first_fix_timeout_s: a.first_fix_timeout,
    };
    let mut status: Box<dyn std::io::Write> = match &a.status {
        Some(path) => {
            let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
            Box::new(std::io::BufWriter::new(file))
        }
        None => Box::new(std::io::stdout()),
    };
    let summary = live::runner::run(&mission, &options, &mut status).map_err(|e| e.to_string())?;
    // the verdicts on what was sailed, against the traffic as tracked: the last status line
    let (sailed, judged) = live::runner::sailed(&mission, &summary);
    let names = (mission.hull_name.as_str(), if mission.colregs { "D-GPMP2-COLREGs" } else { "D-GPMP2" });
    let mut verdict = sim::scenario::json::mission_json(&mission.scenario, &sailed, judged.as_ref(), names, None);
    verdict["kind"] = "verdict".into();
    verdict.as_object_mut().map(|o| o.remove("replan_latency_ms"));
    writeln!(status, "{verdict}").and_then(|()| status.flush()).map_err(|e| format!("writing the status: {e}"))?;
    if let Some(file) = &a.plot {
        let model = match mission.hull_name.as_str() {
            "wamv" => super::ModelKind::ThreeDof,
            "telemetron" => super::ModelKind::Telemetron,
            _ => super::ModelKind::Kinematic,
        };
        super::sim::storyboard(file, model, &mission.scenario, &sailed, judged.as_ref())?;
    }
    let failure = (!summary.arrived).then(|| format!("the goal was not reached in {:.1} s", summary.time_s));
    Ok(Output { stdout: String::new(), failure })
}

/// The options of `dgpmp2 boat`.
#[derive(clap::Args)]
pub struct BoatArgs {
    /// The mission file `dgpmp2 run` runs: the boat plays its scenario (start, targets, hull),
    /// sends NMEA to its input and takes orders from its autopilot output.
    pub mission: PathBuf,
    /// Mission seconds per wall-clock second (give `dgpmp2 run` the same).
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
    /// Give up after this many mission seconds.
    #[arg(long, default_value_t = 600.0)]
    pub max_time: f64,
    /// Each target's AIS report this often, seconds.
    #[arg(long, default_value_t = 2.0)]
    pub ais_interval: f64,
    /// Own fixes per second.
    #[arg(long, default_value_t = 10.0)]
    pub fix_hz: f64,
    /// Give up if no order comes in this many seconds.
    #[arg(long, default_value_t = 60.0)]
    pub first_order_timeout: f64,
    /// Inject a fault into what is sent, `KIND[=VALUE]@FROM-TO` mission seconds (repeatable):
    /// fix-loss, drop=P, duplicate, corrupt=P, reorder, delay=S, burst=N (per second), link-down,
    /// autopilot-down, time-jump=S.
    #[arg(long)]
    pub fault: Vec<String>,
    /// Seed of the random faults.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the fix and the AIS go, udp://host:port or tcp://host:port (default: the mission's
    /// first NMEA input; gpsd's device when `run` reads gpsd).
    #[arg(long)]
    pub feed: Option<String>,
    /// Print one JSON object (as `sim --json`) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Exit 0 even if the own ship touched a target.
    #[arg(long)]
    pub allow_collision: bool,
}

/// Runs `dgpmp2 boat` and reports what the boat sailed as `sim` reports a mission.
pub fn boat(a: &BoatArgs) -> Result<Output, String> {
    let mission = live::config::LiveMission::load(&a.mission).map_err(|e| e.to_string())?;
    let options = live::boat::BoatOptions {
        time_scale: a.time_scale,
        max_time_s: a.max_time,
        ais_interval_s: a.ais_interval,
        fix_hz: a.fix_hz,
        first_order_timeout_s: a.first_order_timeout,
        own_mmsi: mission.own_mmsi,
        faults: a
            .fault
            .iter()
            .map(|f| live::faults::Fault::parse(f))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?,
        seed: a.seed,
        feed: a
            .feed
            .as_deref()
            .map(|f| live::config::Endpoint::parse(f, "--feed"))
            .transpose()
            .map_err(|e| e.to_string())?,
    };
    let (r, judged) = live::boat::play(&mission, &options).map_err(|e| e.to_string())?;
    let mut out = String::new();
    let names = (mission.hull_name.as_str(), if mission.colregs { "D-GPMP2-COLREGs" } else { "D-GPMP2" });
    if a.json {
        say!(out, "{}", sim::scenario::json::mission_json(&mission.scenario, &r, judged.as_ref(), names, None));
    } else {
        say!(
            out,
            "{} (boat, {}): goal {} in {:.1} s, path {:.1} m, min separation {:.1} m ({:.2} R, hulls {:.1} m apart){}",
            mission.scenario.name,
            names.0,
            if r.reached_goal { "reached" } else { "NOT reached" },
            r.mission_time_s,
            r.path_length_m,
            r.min_separation_m,
            r.min_separation_over_r,
            r.min_hull_separation_m,
            if r.collided { ", COLLIDED" } else { "" }
        );
        if let Some(j) = &judged {
            say!(
                out,
                "COLREGs: {} (score {:.2})",
                if j.report.compliant { "compliant" } else { "NOT compliant" },
                j.report.score
            );
            for (k, v) in j.report.verdicts.iter().enumerate() {
                let verdict = if v.compliant { "compliant".to_string() } else { super::lines(&v.failures).join("; ") };
                say!(
                    out,
                    "  target {k}: {}, CPA {:.1} m at {:.1} s (R {:.1} m), passes on our {} side: {verdict}",
                    v.encounter.name(),
                    v.cpa_m,
                    v.tcpa_s,
                    v.safe_radius_m,
                    v.pass_side.name()
                );
            }
        }
    }
    let failure = (r.collided && !a.allow_collision).then(|| "the own ship touched a target".to_string());
    Ok(Output { stdout: out, failure })
}
