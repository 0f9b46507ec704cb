//! Pose-graph SLAM from a g2o file, 2-D or 3-D:
//!
//! ```text
//! cargo run --release -p dgpmp2-factorgraph --example pose_graph_slam -- data/posegraph/sphere2500.g2o [lm|dogleg|gn]
//! ```
//!
//! Without a file it builds a small 3-D graph (a helix of poses with odometry and loop closures,
//! odometry noise accumulated into the initial guess) and optimises that.

use factorgraph::g2o::{PoseGraph, PoseGraph3};
use factorgraph::nalgebra::{Vector3, Vector6};
use factorgraph::{
    BetweenFactor, Dogleg, Error, FactorGraph, GaussNewton, LevenbergMarquardt, NoiseModel, Pose3, PriorFactor,
    Solution, Values, X,
};

fn helix() -> Result<(FactorGraph, Values), Error> {
    let n = 60u64;
    let truth: Vec<Pose3> = (0..n)
        .map(|i| {
            let a = i as f64 * 0.3;
            Pose3::expmap(&Vector6::new(0.0, 0.0, a, 0.0, 0.0, 0.0))
                * Pose3::from_parts(factorgraph::Rot3::identity(), Vector3::new(5.0, 0.0, 0.1 * i as f64))
        })
        .collect();
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), truth[0], NoiseModel::isotropic(6, 1e-3)?)?)?;
    let noise = NoiseModel::diagonal(&[0.01, 0.01, 0.01, 0.05, 0.05, 0.05])?;
    let mut guess = truth[0];
    let mut v = Values::new();
    v.insert(X(0), guess)?;
    for i in 1..n {
        let m = truth[i as usize - 1].between(&truth[i as usize]);
        g.add(BetweenFactor::new(X(i - 1), X(i), m, noise.clone())?)?;
        // a biased odometry integrated into the initial guess
        let drift = Pose3::expmap(&Vector6::new(0.002, -0.003, 0.01, 0.02, 0.01, -0.01));
        guess = guess * m * drift;
        v.insert(X(i), guess)?;
        if i >= 21 && i % 7 == 0 {
            // a loop closure to the pose one turn (21 steps) earlier
            let j = i - 21;
            g.add(BetweenFactor::new(X(j), X(i), truth[j as usize].between(&truth[i as usize]), noise.clone())?)?;
        }
    }
    Ok((g, v))
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().collect();
    let (graph, initial, what) = match args.get(1) {
        Some(path) => {
            let pg = PoseGraph::read(path)?;
            let kind = if matches!(pg, PoseGraph::Spatial(_)) { "SE(3)" } else { "SE(2)" };
            let what = format!("{path}: {} poses, {} edges, {kind}", pg.vertex_count(), pg.edge_count());
            (pg.factor_graph(Some(1e-3))?, pg.initial_values()?, what)
        }
        None => {
            let (g, v) = helix()?;
            let what = format!("a synthetic helix: {} factors, {} poses, SE(3)", g.len(), v.len());
            (g, v, what)
        }
    };
    let optimizer = args.get(2).map_or("lm", String::as_str);
    let s: Solution = match optimizer {
        "dogleg" => Dogleg::default().optimize(&graph, &initial)?,
        "gn" => GaussNewton::default().optimize(&graph, &initial)?,
        _ => LevenbergMarquardt::default().optimize(&graph, &initial)?,
    };
    let r = &s.report;
    println!("{what}");
    println!(
        "{optimizer}: error {:.6} -> {:.6} in {} iterations ({:?}), {:.1} ms",
        r.initial_error,
        r.final_error,
        r.iterations,
        r.stop_reason,
        r.times.total.as_secs_f64() * 1e3
    );
    if args.get(1).is_none() {
        // the written graph is valid g2o: read it back
        let text = PoseGraph3 { vertices: vec![(0, *s.values.get::<Pose3>(X(0))?)], edges: vec![], warnings: vec![] }
            .to_g2o(&s.values);
        assert!(PoseGraph3::parse(&text).is_ok());
    }
    Ok(())
}
