//! `dgpmp2 sim`: a closed-loop mission on one scenario.

use std::path::PathBuf;

use super::ModelKind;
use super::{Output, write_file};

/// The options of `dgpmp2 sim`.
#[derive(clap::Args)]
pub struct SimArgs {
    /// The scenario file (map, start, goal, planner settings, targets at constant velocity).
    pub scenario: PathBuf,
    /// The own ship's model.
    #[arg(long, value_enum, default_value_t = ModelKind::Perfect)]
    pub model: ModelKind,
    /// Replan with D-GPMP2-COLREGs instead of D-GPMP2.
    #[arg(long)]
    pub colregs: bool,
    /// Replay a recorded AIS stream (NMEA 0183) instead of the scenario's targets, timed by its
    /// tag blocks' `c:` (UNIX seconds), else by its GNSS sentences' UTC time, else by the AIS
    /// reports' UTC seconds (`dgpmp2 ais FILE` shows which). Needs --datum, or the scenario's
    /// map.datum_deg.
    #[arg(long)]
    pub ais: Option<PathBuf>,
    /// The local frame's datum for --ais, "LAT,LON" in degrees (south and west negative:
    /// `--datum -33.86,151.2`); overrides the scenario's map.datum_deg.
    #[arg(long, allow_hyphen_values = true)]
    pub datum: Option<String>,
    /// Feed the scenario's targets through simulated AIS broadcasts every this many seconds.
    #[arg(long)]
    pub ais_interval: Option<f64>,
    /// Replans per second.
    #[arg(long, default_value_t = 10.0)]
    pub replan_hz: f64,
    /// Give up after this many seconds.
    #[arg(long, default_value_t = 300.0)]
    pub max_time: f64,
    /// The goal is reached within this many metres (default: two hull lengths, at least 3 m).
    #[arg(long)]
    pub goal_tolerance: Option<f64>,
    /// The longest look-ahead, seconds (default: the whole remaining route); beyond it each
    /// plan ends at an intermediate goal on the route.
    #[arg(long)]
    pub horizon_s: Option<f64>,
    /// Time per plan interval, seconds (default: the scenario's intervals over its duration).
    #[arg(long)]
    pub interval_s: Option<f64>,
    /// Draw a storyboard of both vessels every 2 s, or at a spacing that keeps a long mission's marks readable (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write the log as CSV (t, own x, y, vx, vy, heading, speed, then each target's x, y).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Exit 0 even when the own ship collides; it is reported either way. Without it a
    /// collision exits 3.
    #[arg(long)]
    pub allow_collision: bool,
}

/// Runs `dgpmp2 sim`.
pub fn run(a: &SimArgs) -> Result<Output, String> {
    let mut out = String::new();
    let mut scenario = planning::scenario::Scenario::load(&a.scenario).map_err(|e| e.to_string())?;
    // the scenario's [mission] table, where the command line is silent
    let ms = scenario.mission;
    let horizon = super::Horizon {
        horizon_s: a.horizon_s.or(ms.horizon_s),
        interval_s: a.interval_s.or(ms.interval_s),
        max_time_s: None,
    };
    horizon.apply(&mut scenario.settings)?;
    // the command line's datum, else the scenario's
    let datum = match a.datum.as_deref() {
        Some(d) => Some(super::parse_datum(d)?),
        None => scenario.datum.map(|f| f.datum_deg()),
    };
    let (replay, replay_stats) = match (a.ais.as_ref(), datum) {
        (Some(file), Some(datum)) => {
            let (lines, stats) = replay_of(file)?;
            (Some((lines, sim::ais::LocalFrame::new(datum.0, datum.1))), Some(stats))
        }
        (Some(_), None) => return Err("--ais needs --datum LAT,LON (or the scenario's map.datum_deg)".into()),
        _ => (None, None),
    };
    let options = sim::scenario::MissionOptions {
        model: a.model.own_model(),
        colregs: a.colregs,
        replan_hz: a.replan_hz,
        max_time_s: a.max_time,
        goal_tolerance_m: a.goal_tolerance,
        horizon_s: horizon.horizon_s,
        ais_interval_s: a.ais_interval,
    };
    let (r, judged) = sim::scenario::fly_scenario(&scenario, &options, replay).map_err(|e| e.to_string())?;
    if let Some(file) = &a.log {
        write_file(file, &log_csv(&r)?)?;
    }
    if let Some(file) = &a.plot {
        storyboard(file, a.model, &scenario, &r, judged.as_ref())?;
    }
    if a.json {
        let names = (a.model.name(), if a.colregs { "D-GPMP2-COLREGs" } else { "D-GPMP2" });
        let bad_time = replay_stats.map(|x| x.bad_time);
        say!(out, "{}", sim::scenario::json::mission_json(&scenario, &r, judged.as_ref(), names, bad_time));
    } else {
        text_of(&mut out, &scenario, &r);
        if let Some(j) = judged.as_ref().filter(|j| j.replayed.is_some()) {
            traffic_text(&mut out, j);
        }
    }
    let failure = (r.collided && !a.allow_collision)
        .then(|| format!("the own ship collided (closest {:.2} m; --allow-collision exits 0)", r.min_separation_m));
    Ok(Output { stdout: out, failure })
}

/// A recorded AIS log's lines with their times (lines with a bad tag block time are left out,
/// with a warning); an error if none is left.
fn replay_of(file: &std::path::Path) -> Result<(Vec<(f64, String)>, sim::ais::replay::ReplayStats), String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let (lines, stats) = sim::ais::replay::timed_lines(&text);
    if stats.bad_time > 0 {
        super::warn(&format!(
            "{}: {} of {} lines left out: their tag block time (c:) is not a time in 1970-2100",
            file.display(),
            stats.bad_time,
            stats.lines
        ));
    }
    if lines.is_empty() {
        return Err(format!(
            "{}: no line to replay ({} read, {} with a bad time)",
            file.display(),
            stats.lines,
            stats.bad_time
        ));
    }
    Ok((lines, stats))
}

/// The mission's log as CSV (t, own x, y, vx, vy, heading, speed, then each target's x, y).
fn log_csv(r: &sim::mission::MissionResult) -> Result<String, String> {
    let n = r.log.iter().map(|l| l.targets.len()).max().unwrap_or(0);
    let mut header: Vec<String> =
        ["t", "x", "y", "vx", "vy", "heading_deg", "speed_mps"].iter().map(|h| h.to_string()).collect();
    for k in 0..n {
        header.push(format!("target{k}_x"));
        header.push(format!("target{k}_y"));
    }
    let rows = r.log.iter().map(|l| {
        let mut row: Vec<String> = [l.t, l.own.x, l.own.y, l.velocity.x, l.velocity.y, l.heading_deg, l.speed_mps]
            .iter()
            .map(|v| v.to_string())
            .collect();
        for k in 0..n {
            match l.targets.get(k) {
                Some(q) => row.extend([q.x.to_string(), q.y.to_string()]),
                None => row.extend([String::new(), String::new()]),
            }
        }
        row
    });
    super::csv_text(&header, rows)
}

/// The mission's storyboard.
pub fn storyboard(
    file: &std::path::Path,
    model: ModelKind,
    scenario: &planning::scenario::Scenario,
    r: &sim::mission::MissionResult,
    judged: Option<&sim::scenario::Judged>,
) -> Result<(), String> {
    let p = &scenario.problem;
    let own: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let (tracks, radii): (Vec<Vec<_>>, Vec<f64>) = match judged.filter(|j| j.replayed.is_some()) {
        // a replay's traffic that came into risk, where it went at the log's times
        Some(j) => j
            .drawn
            .iter()
            .map(|m| {
                let track = r.log.iter().map(|l| m.position(l.t)).collect();
                (track, scenario.settings.dynamic.safe_radius(&m.at(0.0)))
            })
            .unzip(),
        None => {
            let n = p.targets.len().min(r.log.first().map_or(0, |l| l.targets.len()));
            let tracks =
                (0..n).map(|k| r.log.iter().map(|l| l.targets.get(k).copied().unwrap_or_default()).collect()).collect();
            (tracks, p.targets.iter().take(n).map(|t| scenario.settings.dynamic.safe_radius(t)).collect())
        }
    };
    let model = match model {
        ModelKind::Perfect => "perfect tracker",
        ModelKind::ThreeDof => "3-DOF WAM-V",
        ModelKind::Telemetron => "3-DOF Telemetron",
        ModelKind::Kinematic => "kinematic model",
    };
    let mut input = planning::plot::Storyboard {
        title: String::new(),
        sdf: &p.sdf,
        own: &own,
        targets: &tracks,
        safe_radii: &radii,
        every_s: 2.0,
        goal: nalgebra::Vector2::new(p.goal[0], p.goal[1]),
        fairways: &scenario.fairways,
    };
    input.title = format!("{}: closed loop, {model}, every {} s", scenario.name, input.mark_every_s());
    planning::plot::plot_storyboard(file, &input).map_err(|e| e.to_string())?;
    Ok(())
}

/// The text summary of `sim`.
fn text_of(out: &mut String, scenario: &planning::scenario::Scenario, r: &sim::mission::MissionResult) {
    let (p50, p99, max) = r.latency_summary();
    say!(
        out,
        "{}: goal {} in {:.1} s, path {:.1} m, min separation {:.1} m ({:.2} R, hulls {:.1} m apart), clearance to land {:.1} m{}",
        scenario.name,
        if r.reached_goal { "reached" } else { "NOT reached" },
        r.mission_time_s,
        r.path_length_m,
        r.min_separation_m,
        r.min_separation_over_r,
        r.min_hull_separation_m,
        r.min_clearance_m,
        if r.collided { ", COLLIDED" } else { "" }
    );
    say!(
        out,
        "{} replans ({} failed), latency p50 {p50:.2} ms, p99 {p99:.2} ms, max {max:.2} ms",
        r.replan_latency_ms.len(),
        r.failed_replans
    );
    let track: Vec<_> = r.log.iter().map(|l| (l.t, l.own)).collect();
    let fairways = colregs::fairway::judge_fairways(&sim::bench::dense(&track), &scenario.fairways);
    for (k, f) in fairways.iter().enumerate() {
        say!(out, "{}", super::fairway_line(k, f));
    }
}

/// A replay's traffic in the text report: how many vessels came into risk, and each of them.
fn traffic_text(out: &mut String, j: &sim::scenario::Judged) {
    let vessels = j.replayed.as_deref().unwrap_or_default();
    say!(out, "AIS traffic: {} vessels heard, {} came into risk (closest first)", j.heard, vessels.len());
    for (v, vessel) in j.report.verdicts.iter().zip(vessels) {
        let verdict = if v.compliant { "compliant".to_string() } else { super::lines(&v.failures).join("; ") };
        say!(
            out,
            "  {} {}: {}, CPA {:.1} m at {:.1} s (R {:.1} m), passes on our {} side: {verdict}",
            vessel.mmsi,
            vessel.name.as_deref().unwrap_or("-"),
            v.encounter.name(),
            v.cpa_m,
            v.tcpa_s,
            v.safe_radius_m,
            v.pass_side.name()
        );
    }
}
