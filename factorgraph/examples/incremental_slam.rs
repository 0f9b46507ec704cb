//! Incremental SLAM with iSAM2: a g2o file fed pose by pose (each pose initialised by odometry from
//! the current estimate), or without a file a small 2-D run built here: a robot driving a square
//! loop four times with a loop closure whenever it passes its starting corner. Prints what each
//! update re-eliminated and the final error, and checks the result against a batch solve.
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example incremental_slam -- data/posegraph/M3500.g2o
//! ```

use factorgraph::g2o::PoseGraph;
use factorgraph::isam2::{Isam2, Isam2Params, harness::run_incremental};
use factorgraph::{BetweenFactor, Error, FactorGraph, LevenbergMarquardt, NoiseModel, Pose2, PriorFactor, Values, X};

fn main() -> Result<(), Error> {
    if let Some(path) = std::env::args().nth(1) {
        let pg = PoseGraph::read(&path)?;
        let run = run_incremental(&pg, Isam2Params::default(), 1e-3)?;
        let batch = LevenbergMarquardt::default().optimize(&pg.factor_graph(Some(1e-3))?, &pg.initial_values()?)?;
        println!(
            "{path}: {} steps in {:.2} s (p99 {:.2} ms), final error {:.4} (batch LM {:.4})",
            run.steps.len(),
            run.total.as_secs_f64(),
            run.step_quantile(0.99).as_secs_f64() * 1e3,
            run.final_error,
            batch.report.final_error
        );
        return Ok(());
    }
    let odometry = NoiseModel::diagonal(&[0.05, 0.05, 0.02])?;
    let step = Pose2::new(1.0, 0.0, 0.0);
    let turn = Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2);
    let mut isam = Isam2::new(Isam2Params::default())?;
    let mut all = FactorGraph::new();
    let mut first = FactorGraph::new();
    let prior = || PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?);
    first.add(prior()?)?;
    all.add(prior()?)?;
    let mut values = Values::new();
    values.insert(X(0), Pose2::identity())?;
    isam.update(first, &values, &[])?;
    let mut initial = values;
    for i in 1..=64u64 {
        // four moves per side of a 4 m square: straight, straight, straight, turn; measured with
        // a few centimetres and milliradians of error
        let x = i as f64;
        let noise = Pose2::new(0.03 * x.sin(), 0.03 * (1.7 * x).cos(), 0.01 * (2.3 * x).sin());
        let m = if i % 4 == 0 { turn } else { step }.compose(&noise);
        let mut graph = FactorGraph::new();
        graph.add(BetweenFactor::new(X(i - 1), X(i), m, odometry.clone())?)?;
        all.add(BetweenFactor::new(X(i - 1), X(i), m, odometry.clone())?)?;
        if i % 16 == 0 {
            // back at the start corner: close the loop
            graph.add(BetweenFactor::new(X(0), X(i), Pose2::identity(), odometry.clone())?)?;
            all.add(BetweenFactor::new(X(0), X(i), Pose2::identity(), odometry.clone())?)?;
        }
        // a drifting odometry guess
        let guess = isam.estimate_of::<Pose2>(X(i - 1))?.compose(&m).compose(&Pose2::new(0.02, 0.01, 0.015));
        let mut values = Values::new();
        values.insert(X(i), guess)?;
        initial.insert(X(i), guess)?;
        let r = isam.update(graph, &values, &[])?;
        if i % 16 == 0 {
            println!("pose {i:2} closes the loop: {} variables re-eliminated in {} cliques", r.eliminated, r.cliques);
        }
    }
    let estimate = isam.estimate()?;
    let batch = LevenbergMarquardt::default().optimize(&all, &initial)?;
    let (e_inc, e_batch) = (all.error(&estimate)?, batch.report.final_error);
    println!(
        "final error {e_inc:.6} (batch LM {e_batch:.6}); x64 σ_x = {:.3} m",
        isam.marginal_covariance(X(64))?[(0, 0)].sqrt()
    );
    assert!(e_batch > 0.1 && e_inc <= 1.01 * e_batch, "iSAM2 ends at {e_inc}, batch at {e_batch}");
    let end = isam.estimate_of::<Pose2>(X(64))?;
    assert!(end.x().abs() < 0.2 && end.y().abs() < 0.2, "the last pose is back at the start: {end:?}");
    Ok(())
}
