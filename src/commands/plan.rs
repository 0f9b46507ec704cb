//! `dgpmp2 plan`: plan one scenario with D-GPMP2 or D-GPMP2-COLREGs and report it.

use std::path::PathBuf;

use super::{Output, write_file};

/// The options of `dgpmp2 plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write the dense trajectory as CSV (t,x,y,vx,vy).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the map, its signed distance field and the trajectory (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Plan with D-GPMP2-COLREGs (encounter classification, feasible-region initialisation from
    /// several seeds, COLREG factors) instead of D-GPMP2.
    #[arg(long)]
    pub colregs: bool,
    /// D-GPMP2-COLREGs: seeds planned in parallel (1 to 64).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=colregs::planner::MAX_SEEDS as u64))]
    pub seeds: u64,
    /// D-GPMP2-COLREGs: the first seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Exit 0 even when the plan is infeasible (through land, or inside a target's safe radius
    /// after being clear of it); it is reported either way. Without it such a plan exits 3.
    #[arg(long)]
    pub allow_infeasible: bool,
}

/// Runs `dgpmp2 plan`.
pub fn run(a: &PlanArgs) -> Result<Output, String> {
    let mut out = String::new();
    let colregs = a.colregs.then(|| colregs::planner::ColregSettings {
        seeds: a.seeds as usize,
        seed: a.seed,
        ..Default::default()
    });
    let mut scenario = planning::scenario::Scenario::load(&a.scenario).map_err(|e| e.to_string())?;
    // a long plan among targets in intervals short enough to resolve each encounter
    scenario.settings = scenario.settings.resolving_encounters(&scenario.problem);
    let mut planned = sim::scenario::plan_scenario(&scenario, colregs.as_ref()).map_err(|e| e.to_string())?;
    planned.plan.timings.sdf_ms = scenario.sdf_ms;
    if let Some(csv) = &a.csv {
        write_file(csv, &csv_of(&scenario, &planned.plan)?)?;
    }
    if let Some(file) = &a.plot {
        let input = planning::plot::PlotInput {
            title: format!("{}: {} plan", scenario.name, planned.planner_name),
            sdf: &scenario.problem.sdf,
            plan: &planned.plan,
            safety_distance_m: scenario.settings.safety_distance_m,
            targets: &scenario.problem.targets,
            model: &scenario.settings.dynamic,
            fairways: &scenario.fairways,
        };
        planning::plot::plot_plan(file, &input).map_err(|e| e.to_string())?;
    }
    if a.json {
        say!(out, "{}", sim::scenario::json::plan_json(&scenario, &planned));
    } else {
        text_of(&mut out, &scenario, &planned);
    }
    let plan = &planned.plan;
    let failure = (!plan.feasible() && !a.allow_infeasible).then(|| {
        format!(
            "the plan is infeasible: {} (--allow-infeasible exits 0)",
            super::lines(&plan.infeasibilities).join("; ")
        )
    });
    Ok(Output { stdout: out, failure })
}

/// The dense trajectory as CSV (`t,x,y,vx,vy`, and with the map's datum each point's latitude and
/// longitude too).
fn csv_of(scenario: &planning::scenario::Scenario, plan: &planning::planner::Plan) -> Result<String, String> {
    // with the map's datum, each point's latitude and longitude too
    let datum = scenario.datum;
    let mut header: Vec<String> = ["t", "x", "y", "vx", "vy"].iter().map(|h| h.to_string()).collect();
    if datum.is_some() {
        header.extend(["lat_deg".to_string(), "lon_deg".to_string()]);
    }
    let rows = plan.dense.iter().map(|(t, x)| {
        let mut row = vec![t.to_string(), x[0].to_string(), x[1].to_string(), x[2].to_string(), x[3].to_string()];
        if let Some(frame) = &datum {
            let (lat, lon) = frame.to_geodetic(nalgebra::Vector2::new(x[0], x[1]));
            row.extend([format!("{lat:.7}"), format!("{lon:.7}")]);
        }
        row
    });
    super::csv_text(&header, rows)
}

/// The text summary of `plan`.
fn text_of(out: &mut String, scenario: &planning::scenario::Scenario, planned: &sim::scenario::PlannedScenario) {
    let sim::scenario::PlannedScenario { plan, report, fairways, chosen, planner_name } = planned;
    let t = &plan.timings;
    let (s, g) = (scenario.problem.start, scenario.problem.goal);
    say!(
        out,
        "{}: ({:.1}, {:.1}) -> ({:.1}, {:.1}) in {:.1} s",
        scenario.name,
        s[0],
        s[1],
        g[0],
        g[1],
        scenario.settings.total_time_s
    );
    say!(
        out,
        "path {:.2} m, minimum clearance to land {:.2} m (safety distance {:.1} m)",
        plan.path_length_m,
        plan.min_clearance_m,
        scenario.settings.safety_distance_m
    );
    for (k, r) in plan.targets.iter().enumerate() {
        say!(
            out,
            "target {k}: closest {:.2} m at t = {:.1} s (time-aligned; safe radius {:.1} m)",
            r.min_separation_m,
            r.time_of_min_s,
            r.safe_radius_m
        );
        if r.on_land {
            say!(out, "target {k}: warning: its position is on land in this map");
        }
        if let Some(v) = report.verdicts.get(k) {
            let verdict = if v.compliant { "compliant".to_string() } else { super::lines(&v.failures).join("; ") };
            say!(
                out,
                "target {k}: {}, passes on our {} side, CPA {:.1} m at {:.1} s, course change {:.0}°: {verdict}",
                v.encounter.name(),
                v.pass_side.name(),
                v.cpa_m,
                v.tcpa_s,
                v.course_change_deg
            );
        }
    }
    for (k, f) in fairways.iter().enumerate() {
        say!(out, "{}", super::fairway_line(k, f));
    }
    if let Some((c, k)) = &chosen {
        say!(out, "{planner_name}: seed {} of {k} (waypoint angle {:.1}°)", c.seed, c.psi_deg);
    }
    say!(out, "LM: {} iterations, final error {:.4}, converged: {}", plan.iterations, plan.final_error, plan.converged);
    say!(out, "time: sdf {:.2} ms, graph {:.2} ms, optimise {:.2} ms", t.sdf_ms, t.graph_ms, t.optimize_ms);
    for why in &plan.infeasibilities {
        say!(out, "INFEASIBLE: {why}");
    }
}
