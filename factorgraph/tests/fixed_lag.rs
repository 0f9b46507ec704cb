//! The batch fixed-lag smoother: on a linear-Gaussian chain its window is the full batch solution
//! (estimate and marginals) after every update; on a pose graph with loop closures inside the lag
//! it stays close to it; the window stays bounded; bad updates are refused by name and change
//! nothing.

use factorgraph::fixed_lag::FixedLagSmoother;
use factorgraph::nalgebra::Vector2;
use factorgraph::{
    BetweenFactor, Error, FactorGraph, GaussNewton, GaussNewtonParams, LevenbergMarquardtParams, Marginals, NoiseModel,
    OptimizerParams, Pose2, PriorFactor, Values, Variable, X,
};

fn tight() -> OptimizerParams {
    OptimizerParams { max_iterations: 50, relative_error_tol: 1e-14, absolute_error_tol: 1e-14, ..Default::default() }
}

/// A deterministic pseudo-random number in [-1, 1).
fn noise(i: u64, j: u64) -> f64 {
    let mut z = (i * 1_000_003 + j).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    ((z >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn a_linear_chain_is_the_batch_solution_after_every_update() -> Result<(), Error> {
    let params = LevenbergMarquardtParams { common: tight(), ..Default::default() };
    let mut smoother = FixedLagSmoother::new(5.0, params)?;
    let mut all = FactorGraph::new();
    let mut all_values = Values::new();
    let odo = NoiseModel::diagonal(&[0.1, 0.3])?;
    let fix = NoiseModel::isotropic(2, 2.0)?;
    for i in 0..40u64 {
        let mut g = FactorGraph::new();
        let mut v = Values::new();
        if i == 0 {
            g.add(PriorFactor::new(X(0), Vector2::new(0.0, 0.0), NoiseModel::isotropic(2, 0.01)?)?)?;
            all.add(PriorFactor::new(X(0), Vector2::new(0.0, 0.0), NoiseModel::isotropic(2, 0.01)?)?)?;
        } else {
            let m = Vector2::new(1.0 + 0.1 * noise(i, 0), 0.5 * noise(i, 1));
            g.add(BetweenFactor::new(X(i - 1), X(i), m, odo.clone())?)?;
            all.add(BetweenFactor::new(X(i - 1), X(i), m, odo.clone())?)?;
        }
        if i % 3 == 0 {
            // a position fix now and then
            let z = Vector2::new(i as f64 + noise(i, 2), noise(i, 3));
            g.add(PriorFactor::new(X(i), z, fix.clone())?)?;
            all.add(PriorFactor::new(X(i), z, fix.clone())?)?;
        }
        let guess = Vector2::new(i as f64 + 0.7, -0.4);
        v.insert(X(i), guess)?;
        all_values.insert(X(i), guess)?;
        let report = smoother.update(g, &v, &[(X(i), i as f64)])?;
        assert!(report.variables <= 6, "the window holds the lag: {}", report.variables);
        let batch = GaussNewton::new(GaussNewtonParams { common: tight() }).optimize(&all, &all_values)?;
        for (k, _) in smoother.timestamps() {
            let a = smoother.estimate_of::<Vector2<f64>>(k)?;
            let b = *batch.values.get::<Vector2<f64>>(k)?;
            assert!((a - b).amax() < 1e-8, "{k}: {a:?} against the batch {b:?}");
        }
        let newest = X(i);
        let ours = smoother.marginal_covariance(newest)?;
        let theirs = Marginals::new(&all, &batch.values)?.covariance(newest)?;
        assert!((ours - &theirs).amax() < 1e-8 * theirs.amax().max(1.0), "marginal of {newest}");
        all_values = batch.values;
    }
    Ok(())
}

#[test]
fn a_pose_graph_with_loop_closures_in_the_lag_stays_near_the_batch() -> Result<(), Error> {
    let mut smoother = FixedLagSmoother::new(8.0, LevenbergMarquardtParams::default())?;
    let mut all = FactorGraph::new();
    let mut guess = Values::new();
    let odo = NoiseModel::diagonal(&[0.05, 0.05, 0.02])?;
    // a circle of 12 poses per turn, driven twice; closures to the pose 6 steps back
    let step = Pose2::new(1.0, 0.0, std::f64::consts::TAU / 12.0);
    let mut truth = vec![Pose2::identity()];
    for i in 1..30 {
        truth.push(truth[i - 1] * step);
    }
    for i in 0..30u64 {
        let mut g = FactorGraph::new();
        let mut v = Values::new();
        if i == 0 {
            g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
        } else {
            let m = step * Pose2::new(0.02 * noise(i, 0), 0.02 * noise(i, 1), 0.01 * noise(i, 2));
            g.add(BetweenFactor::new(X(i - 1), X(i), m, odo.clone())?)?;
        }
        if i >= 6 {
            let c = truth[i as usize - 6].between(&truth[i as usize]);
            g.add(BetweenFactor::new(X(i - 6), X(i), c, odo.clone())?)?;
        }
        let start = truth[i as usize] * Pose2::new(0.3, -0.2, 0.05);
        v.insert(X(i), start)?;
        guess.insert(X(i), start)?;
        // the same factors for the batch
        let mut copy = FactorGraph::new();
        if i == 0 {
            copy.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3)?)?)?;
        } else {
            let m = step * Pose2::new(0.02 * noise(i, 0), 0.02 * noise(i, 1), 0.01 * noise(i, 2));
            copy.add(BetweenFactor::new(X(i - 1), X(i), m, odo.clone())?)?;
        }
        if i >= 6 {
            let c = truth[i as usize - 6].between(&truth[i as usize]);
            copy.add(BetweenFactor::new(X(i - 6), X(i), c, odo.clone())?)?;
        }
        for f in copy.into_factors() {
            all.add_boxed(f)?;
        }
        let report = smoother.update(g, &v, &[(X(i), i as f64)])?;
        assert!(report.variables <= 9 && report.factors <= 2 * 9 + 1, "{report:?}");
    }
    let batch = GaussNewton::default().optimize(&all, &guess)?;
    for (k, _) in smoother.timestamps() {
        let a = smoother.estimate_of::<Pose2>(k)?;
        let b = *batch.values.get::<Pose2>(k)?;
        let d = a.local_vec(&b);
        assert!(d.amax() < 1e-3, "{k}: {d:?}");
    }
    Ok(())
}

#[test]
fn bad_updates_are_refused_by_name_and_change_nothing() -> Result<(), Error> {
    assert!(matches!(FixedLagSmoother::new(0.0, Default::default()), Err(Error::OutOfRange { .. })));
    assert!(FixedLagSmoother::new(f64::NAN, Default::default()).is_err());
    let mut s = FixedLagSmoother::new(1.0, Default::default())?;
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.1)?)?)?;
    let mut v = Values::new();
    v.insert(X(0), Pose2::identity())?;
    let e = s.update(g, &v, &[]).unwrap_err().to_string();
    assert!(e.contains("x0") && e.contains("timestamp"), "{e}");
    assert_eq!(s.estimate().len(), 0);
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.1)?)?)?;
    assert!(s.update(g, &v, &[(X(0), f64::NAN)]).unwrap_err().to_string().contains("timestamp of x0"));
    for i in 0..4u64 {
        let mut g = FactorGraph::new();
        let mut v = Values::new();
        if i == 0 {
            g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.1)?)?)?;
        } else {
            g.add(BetweenFactor::new(X(i - 1), X(i), Pose2::new(1.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1)?)?)?;
        }
        v.insert(X(i), Pose2::new(i as f64, 0.0, 0.0))?;
        s.update(g, &v, &[(X(i), i as f64)])?;
    }
    // x0 and x1 are marginalised: a factor on x0 is refused, naming it
    let mut g = FactorGraph::new();
    g.add(BetweenFactor::new(X(0), X(3), Pose2::new(3.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1)?)?)?;
    let before = (s.graph().len(), s.estimate().len());
    let e = s.update(g, &Values::new(), &[]).unwrap_err().to_string();
    assert!(e.contains("x0") && e.contains("not in the window"), "{e}");
    assert_eq!((s.graph().len(), s.estimate().len()), before);
    let mut v = Values::new();
    v.insert(X(3), Pose2::identity())?;
    assert!(matches!(s.update(FactorGraph::new(), &v, &[(X(3), 3.0)]), Err(Error::DuplicateKey(_))));
    Ok(())
}
