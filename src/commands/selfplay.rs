//! `dgpmp2 selfplay`: vessels on a circle, each bound for the point opposite, all running the
//! planner and seeing one another only as targets (`sim::selfplay`); judged per vessel.

use super::{ModelKind, Output};

/// The options of `dgpmp2 selfplay`.
#[derive(clap::Args)]
pub struct SelfplayArgs {
    /// How many vessels (2: head-on; more converge on the centre), 2 to 16.
    #[arg(long, default_value_t = 4)]
    pub vessels: usize,
    /// The circle's radius, metres.
    #[arg(long, default_value_t = 300.0)]
    pub radius_m: f64,
    /// Each vessel's speed, m/s (a hull model cruises no faster than it can).
    #[arg(long, default_value_t = 1.9)]
    pub speed_mps: f64,
    /// Each vessel's length and width, metres, "L,W".
    #[arg(long, default_value = "6,3")]
    pub size_m: String,
    /// Every vessel's model.
    #[arg(long, value_enum, default_value = "wamv")]
    pub model: ModelKind,
    /// Plan with plain D-GPMP2 instead of D-GPMP2-COLREGs.
    #[arg(long)]
    pub no_colregs: bool,
    /// Replans per second.
    #[arg(long, default_value_t = 2.0)]
    pub replan_hz: f64,
    /// Each vessel sees the others through simulated AIS reports this often, seconds (default:
    /// their true states at every step).
    #[arg(long)]
    pub ais_interval: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `dgpmp2 selfplay`.
pub fn run(a: &SelfplayArgs) -> Result<Output, String> {
    if !(2..=16).contains(&a.vessels) {
        return Err(format!("--vessels: {} is not in 2 to 16", a.vessels));
    }
    for (name, v, range) in [("--radius-m", a.radius_m, (10.0, 1e5)), ("--speed-mps", a.speed_mps, (0.1, 30.0))] {
        if !(v >= range.0 && v <= range.1) {
            return Err(format!("{name}: {v} is not in {} to {}", range.0, range.1));
        }
    }
    let size = a
        .size_m
        .split_once(',')
        .and_then(|(l, w)| Some((l.trim().parse::<f64>().ok()?, w.trim().parse::<f64>().ok()?)))
        .filter(|&(l, w)| l > 0.0 && w > 0.0 && l <= 500.0 && w <= 100.0)
        .ok_or_else(|| {
            format!("--size-m: '{}' is not L,W: a length in (0, 500] and a width in (0, 100] metres", a.size_m)
        })?;
    let vessels = sim::selfplay::circle(a.vessels, a.radius_m, a.speed_mps, size);
    let settings = sim::mission::MissionSettings {
        planner: if a.no_colregs {
            sim::mission::PlannerKind::Dgpmp2
        } else {
            sim::mission::PlannerKind::Colregs(Default::default())
        },
        replan_hz: a.replan_hz,
        // twice the way across at the speed asked, or at a slower hull's cruise
        max_time_s: 4.0 * a.radius_m / a.speed_mps.min(1.9) + 120.0,
        model: a.model.own_model(),
        ais_interval_s: a.ais_interval,
        ..Default::default()
    };
    let out = sim::selfplay::fly(&vessels, &settings).map_err(|e| e.to_string())?;
    let (text, n, clear, apart) = report(&out, a.json);
    let unsafe_run = clear < n || apart < n;
    let failure = unsafe_run.then(|| "a vessel collided or came inside R".to_string());
    Ok(Output { stdout: text, failure })
}

/// The report of a scene, one JSON object or text lines, and how many vessels, how many kept
/// clear of contact and how many kept R.
fn report(out: &[sim::selfplay::VesselResult], json: bool) -> (String, usize, usize, usize) {
    let mut text = String::new();
    let rows: Vec<serde_json::Value> = out
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let m = &v.mission;
            serde_json::json!({
                "vessel": k,
                "reached_goal": m.reached_goal,
                "collided": m.collided,
                "min_separation_over_r": m.min_separation_over_r,
                "min_hull_separation_m": m.min_hull_separation_m,
                "mission_time_s": m.mission_time_s,
                "path_length_m": m.path_length_m,
                "compliant": v.report.compliant,
                "encounters": v.report.verdicts.iter().map(|x| x.encounter.name()).collect::<Vec<_>>(),
                "failures": v.report.verdicts.iter().flat_map(|x| super::lines(&x.failures)).collect::<Vec<_>>(),
                "replan_p99_ms": m.latency_summary().1,
            })
        })
        .collect();
    let n = out.len();
    let count = |f: &dyn Fn(&sim::selfplay::VesselResult) -> bool| out.iter().filter(|v| f(v)).count();
    let (arrived, clear, apart, compliant) = (
        count(&|v| v.mission.reached_goal),
        count(&|v| !v.mission.collided),
        count(&|v| v.mission.min_separation_over_r >= 1.0),
        count(&|v| v.report.compliant),
    );
    if json {
        let summary = serde_json::json!({
            "vessels": n, "reached_goal": arrived, "no_collision": clear, "separation_ge_r": apart,
            "compliant": compliant, "per_vessel": rows,
        });
        say!(text, "{summary}");
    } else {
        for (k, v) in out.iter().enumerate() {
            let m = &v.mission;
            let failures: Vec<String> = v.report.verdicts.iter().flat_map(|x| super::lines(&x.failures)).collect();
            say!(
                text,
                "vessel {k}: goal {}, {:.2} R (hulls {:.1} m apart){}, {}{}",
                if m.reached_goal { "reached" } else { "NOT reached" },
                m.min_separation_over_r,
                m.min_hull_separation_m,
                if m.collided { ", COLLIDED" } else { "" },
                if v.report.compliant { "compliant" } else { "not compliant" },
                if failures.is_empty() { String::new() } else { format!(": {}", failures.join("; ")) }
            );
        }
        say!(text, "{n} vessels: goal {arrived}, no collision {clear}, separation >= R {apart}, compliant {compliant}");
    }
    (text, n, clear, apart)
}
