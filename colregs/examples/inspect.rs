//! Plans one seeded random encounter with D-GPMP2 and D-GPMP2-COLREGs, prints the checker's verdicts
//! and draws both plans: `cargo run --release -p dgpmp2-colregs --example inspect SEED OUT_PREFIX`.

use colregs::checker::{CheckerParams, check};
use colregs::planner::{ColregPlanner, ColregSettings};
use planning::planner::Planner;
use planning::plot::{PlotInput, plot_plan};
use planning::suite::random_encounter;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seed: u64 = args.next().ok_or("SEED")?.parse()?;
    let out = args.next().unwrap_or_else(|| "inspect".into());
    let (name, problem, settings) = random_encounter(seed, &Default::default());
    let plain = Planner::new(settings.clone())?.plan(&problem, None)?;
    let report = check(&plain.dense, &problem.targets, &settings.dynamic, &CheckerParams::default());
    let col = ColregPlanner::new(settings.clone(), ColregSettings::default())?.plan(&problem)?;
    println!("candidates: {:#?}", col.candidates);
    let nofactor = ColregPlanner::new(settings.clone(), ColregSettings { use_factor: false, ..Default::default() })?
        .plan(&problem)?;
    println!("without the factor: path {:.1} m, error {:.1}", nofactor.plan.path_length_m, nofactor.plan.final_error);
    for (label, plan, report) in [("plain", &plain, &report), ("colregs", &col.plan, &col.report)] {
        println!("{name} {label}: path {:.1} m", plan.path_length_m);
        for v in &report.verdicts {
            println!("  {:?}", v);
        }
        let input = PlotInput {
            title: format!("{name}: {label}"),
            sdf: &problem.sdf,
            plan,
            safety_distance_m: 0.0,
            targets: &problem.targets,
            model: &settings.dynamic,
            fairways: &[],
        };
        plot_plan(std::path::Path::new(&format!("{out}_{label}.png")), &input)?;
    }
    Ok(())
}
