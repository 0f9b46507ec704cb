//! iSAM2 against batch solves: after every update the incremental estimate is the Gauss-Newton
//! step of the whole live graph from the smoother's own linearisation point, whatever was
//! relinearised, re-eliminated or removed (wildfire 0); the marginals are the batch marginals;
//! bad updates are refused by name and change nothing.

use factorgraph::isam2::{FactorId, Isam2, Isam2Optimization, Isam2Params, RelinearizeThreshold};
use factorgraph::sensors::{BearingRange2, BearingRange3};
use factorgraph::{
    BetweenFactor, Error, Factor, Factor2, FactorGraph, L, Marginals, NoiseModel, Pose2, Pose3, PriorFactor, Rot3,
    Values, X,
};
use std::rc::Rc;

use factorgraph::Variable;
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use proptest::prelude::*;

/// A small deterministic generator (the cases come from proptest's seed).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self, s: f64) -> f64 {
        let (a, b) = (self.next().max(1e-300), self.next());
        s * (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// Builds one factor (each is built twice: for the smoother and the batch reference).
type Make = Rc<dyn Fn() -> Box<dyn Factor>>;

/// One step of a script: the factors (built twice: one for the smoother, one for the batch
/// reference), the new values, the factors removed (indices into all factors added so far).
struct Step {
    factors: Vec<Make>,
    values: Values,
    remove: Vec<usize>,
}

/// A random 2-D or 3-D SLAM run: pose by pose, odometry, loop closures, landmarks seen by
/// bearing and range, and now and then a loop closure removed again.
fn script(seed: u64, poses: usize, three_d: bool) -> Vec<Step> {
    let mut rng = Rng(seed);
    let mut steps: Vec<Step> = Vec::new();
    let mut loops: Vec<usize> = Vec::new();
    let mut n_factors = 0;
    let mut landmarks = 0u64;
    let mut truth2: Vec<Pose2> = Vec::new();
    let mut truth3: Vec<Pose3> = Vec::new();
    for i in 0..poses {
        let mut step = Step { factors: Vec::new(), values: Values::new(), remove: Vec::new() };
        let key = X(i as u64);
        if three_d {
            let p = if i == 0 {
                Pose3::identity()
            } else {
                let mv = Pose3::from_parts(
                    Rot3::from_rpy(0.0, 0.1 * rng.normal(1.0), 0.4 + 0.2 * rng.normal(1.0)),
                    Vector3::new(1.0, 0.1 * rng.normal(1.0), 0.1 * rng.normal(1.0)),
                );
                truth3[i - 1].compose(&mv)
            };
            truth3.push(p);
            let guess = p.retract(&[0.1, -0.1, 0.05, 0.05, -0.03, 0.04].map(|s| s * rng.normal(1.0)));
            step.values.insert(key, guess).unwrap();
        } else {
            let p = if i == 0 {
                Pose2::identity()
            } else {
                truth2[i - 1].compose(&Pose2::new(1.0, 0.2 * rng.normal(1.0), 0.5 + 0.3 * rng.normal(1.0)))
            };
            truth2.push(p);
            step.values
                .insert(key, Pose2::new(p.x() + rng.normal(0.2), p.y() + rng.normal(0.2), p.theta() + rng.normal(0.1)))
                .unwrap();
        }
        let mut new_loops = Vec::new();
        let mut edges: Vec<usize> = if i == 0 { vec![] } else { vec![i - 1] };
        if i >= 3 && rng.next() < 0.4 {
            edges.push(rng.below(i - 1));
        }
        if i == 0 {
            if three_d {
                let p0 = truth3[0];
                step.factors.push(Rc::new(move || {
                    Box::new(PriorFactor::new(X(0), p0, NoiseModel::isotropic(6, 1e-3).unwrap()).unwrap())
                }));
            } else {
                step.factors.push(Rc::new(|| {
                    Box::new(
                        PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3).unwrap()).unwrap(),
                    )
                }));
            }
        }
        for (e, &j) in edges.iter().enumerate() {
            let (a, b) = (X(j as u64), key);
            if three_d {
                let m = truth3[j].between(&truth3[i]).retract(&[0.01, 0.01, -0.01, 0.02, -0.02, 0.01]);
                step.factors.push(Rc::new(move || {
                    Box::new(
                        BetweenFactor::new(a, b, m, NoiseModel::diagonal(&[0.05, 0.05, 0.05, 0.1, 0.1, 0.1]).unwrap())
                            .unwrap(),
                    )
                }));
            } else {
                let m = truth2[j].between(&truth2[i]).compose(&Pose2::new(0.02, -0.01, 0.01));
                step.factors.push(Rc::new(move || {
                    Box::new(BetweenFactor::new(a, b, m, NoiseModel::diagonal(&[0.1, 0.1, 0.05]).unwrap()).unwrap())
                }));
            }
            if e > 0 {
                new_loops.push(n_factors + step.factors.len() - 1);
            }
        }
        // a new landmark seen from here, or an old one seen again
        if i >= 1 && rng.next() < 0.5 {
            let fresh = landmarks == 0 || rng.next() < 0.5;
            let l = if fresh { landmarks } else { rng.below(landmarks as usize) as u64 };
            let (bearing, range) = (rng.normal(0.5), 2.0 + rng.next() * 3.0);
            if three_d {
                let dir = Vector3::new(bearing.cos(), bearing.sin(), 0.2).normalize();
                if fresh {
                    let world = truth3[i].transform_from(&(dir * range));
                    step.values.insert(L(l), world + Vector3::new(0.1, -0.1, 0.05)).unwrap();
                }
                step.factors.push(Rc::new(move || {
                    Box::new(
                        Factor2::new(
                            [key, L(l)],
                            NoiseModel::diagonal(&[0.02, 0.02, 0.1]).unwrap(),
                            BearingRange3::new(dir, range).unwrap(),
                        )
                        .unwrap(),
                    )
                }));
            } else {
                if fresh {
                    let p = truth2[i];
                    let world = Vector2::new(
                        p.x() + range * (p.theta() + bearing).cos(),
                        p.y() + range * (p.theta() + bearing).sin(),
                    );
                    step.values.insert(L(l), world + Vector2::new(0.1, -0.1)).unwrap();
                }
                step.factors.push(Rc::new(move || {
                    Box::new(
                        Factor2::new(
                            [key, L(l)],
                            NoiseModel::diagonal(&[0.02, 0.1]).unwrap(),
                            BearingRange2::new(bearing, range).unwrap(),
                        )
                        .unwrap(),
                    )
                }));
            }
            if fresh {
                landmarks += 1;
            }
        }
        // now and then a loop closure taken back (GTSAM's removeFactorIndices)
        if !loops.is_empty() && rng.next() < 0.15 {
            step.remove.push(loops.swap_remove(rng.below(loops.len())));
        }
        loops.extend(new_loops);
        n_factors += step.factors.len();
        steps.push(step);
    }
    steps
}

/// The batch Gauss-Newton step of `graph` from `at`: `at ⊕ δ` with `(JᵀJ) δ = −Jᵀe`.
fn batch_step(graph: &FactorGraph, at: &Values) -> Values {
    let sys = graph.linearize(at).unwrap();
    let (m, n) = (sys.rhs.len(), sys.ordering.total_dim());
    let mut j = DMatrix::zeros(m, n);
    let jac = &sys.jacobian;
    for c in 0..n {
        for p in jac.col_ptr()[c]..jac.col_ptr()[c + 1] {
            j[(jac.row_idx()[p], c)] = jac.val()[p];
        }
    }
    let e = DVector::from_vec(sys.rhs.clone());
    let delta = (j.transpose() * &j).cholesky().expect("a constrained graph").solve(&(-(j.transpose() * e)));
    let mut v = at.clone();
    for (i, k) in sys.ordering.keys().iter().enumerate() {
        let (o, d) = (sys.ordering.offset_at(i), sys.ordering.dim_at(i));
        v.retract_key(*k, &delta.as_slice()[o..o + d]).unwrap();
    }
    v
}

/// The largest difference between two estimates in local coordinates.
fn gap(a: &Values, b: &Values) -> f64 {
    let mut worst: f64 = 0.0;
    for k in a.keys() {
        let mut d = vec![0.0; a.dim(k).unwrap()];
        a.local_key(b, k, &mut d).unwrap();
        worst = worst.max(d.iter().fold(0.0, |m, x| m.max(x.abs())));
    }
    worst
}

/// Runs `steps` through a smoother with `params`, checking every update against the batch step.
fn run(steps: &[Step], params: Isam2Params, tol: f64) -> Result<(Isam2, FactorGraph), TestCaseError> {
    let mut isam = Isam2::new(params).unwrap();
    let mut batch_factors: Vec<Option<Make>> = Vec::new();
    let mut ids: Vec<FactorId> = Vec::new();
    for (s, step) in steps.iter().enumerate() {
        let mut graph = FactorGraph::new();
        for f in &step.factors {
            graph.add_boxed(f()).unwrap();
        }
        let remove: Vec<FactorId> = step.remove.iter().map(|&i| ids[i]).collect();
        let report = isam.update(graph, &step.values, &remove).unwrap();
        prop_assert_eq!(report.new_factors.len(), step.factors.len());
        ids.extend(report.new_factors.iter().copied());
        batch_factors.extend(step.factors.iter().cloned().map(Some));
        for &i in &step.remove {
            batch_factors[i] = None;
        }
        let mut whole = FactorGraph::new();
        for f in batch_factors.iter().flatten() {
            whole.add_boxed(f()).unwrap();
        }
        let want = batch_step(&whole, isam.linearization_point());
        let got = isam.estimate().unwrap();
        let g = gap(&want, &got);
        prop_assert!(g <= tol, "step {}: the incremental estimate is {:e} from the batch step ({:?})", s, g, report);
    }
    let mut whole = FactorGraph::new();
    for f in batch_factors.iter().flatten() {
        whole.add_boxed(f()).unwrap();
    }
    Ok((isam, whole))
}

fn exact(threshold: f64, skip: usize) -> Isam2Params {
    Isam2Params {
        relinearize_threshold: RelinearizeThreshold::Uniform(threshold),
        relinearize_skip: skip,
        wildfire_threshold: 0.0,
        ..Isam2Params::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Threshold 0, skip 1: every update relinearises all that moved, and the estimate is the batch
    /// Gauss-Newton step from the same linearisation point, in 2-D and 3-D.
    #[test]
    fn every_update_is_the_batch_step(seed in any::<u64>(), poses in 2usize..18, three_d in any::<bool>()) {
        let steps = script(seed, poses, three_d);
        run(&steps, exact(0.0, 1), 1e-9)?;
    }

    /// With partial relinearisation (a threshold, a skip) the tree still holds the linearisation
    /// of every live factor at the smoother's linearisation point: the same equality.
    #[test]
    fn partial_relinearisation_is_still_exact(seed in any::<u64>(), poses in 2usize..18, three_d in any::<bool>(),
                                              threshold in 0.0f64..0.3, skip in 1usize..4) {
        let steps = script(seed, poses, three_d);
        run(&steps, exact(threshold, skip), 1e-9)?;
    }

    /// The marginal covariances from the tree are the batch marginals at the linearisation point.
    #[test]
    fn marginals_are_the_batch_marginals(seed in any::<u64>(), poses in 2usize..12, three_d in any::<bool>()) {
        let steps = script(seed, poses, three_d);
        let (isam, whole) = run(&steps, exact(0.0, 1), 1e-9)?;
        let mut m = Marginals::new(&whole, isam.linearization_point()).unwrap();
        for k in isam.linearization_point().keys() {
            let (a, b) = (isam.marginal_covariance(k).unwrap(), m.covariance(k).unwrap());
            prop_assert!((&a - &b).amax() <= 1e-8 * (1.0 + b.amax()), "{}: {} against {}", k, a, b);
        }
    }
}

#[test]
fn the_wildfire_threshold_bounds_how_far_the_estimate_is_from_exact() {
    let steps = script(7, 40, false);
    // a coarse wildfire leaves deltas up to about its size behind
    let params = Isam2Params { wildfire_threshold: 1e-3, ..exact(0.0, 1) };
    assert!(run(&steps, params, 0.05).is_ok());
    // GTSAM's defaults run
    run(&steps, Isam2Params::default(), 0.05).unwrap();
}

#[test]
fn a_removed_factor_has_no_effect_left() {
    let noise = NoiseModel::isotropic(3, 0.1).unwrap();
    let mut isam = Isam2::new(exact(0.0, 1)).unwrap();
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 1e-3).unwrap()).unwrap()).unwrap();
    g.add(BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 0.0), noise.clone()).unwrap()).unwrap();
    let wrong = BetweenFactor::new(X(0), X(1), Pose2::new(3.0, 0.0, 0.0), noise.clone()).unwrap();
    g.add(wrong).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Pose2::identity()).unwrap();
    v.insert(X(1), Pose2::new(1.5, 0.0, 0.0)).unwrap();
    let r = isam.update(g, &v, &[]).unwrap();
    assert!((isam.estimate_of::<Pose2>(X(1)).unwrap().x() - 2.0).abs() < 1e-6);
    isam.update(FactorGraph::new(), &Values::new(), &[r.new_factors[2]]).unwrap();
    isam.update(FactorGraph::new(), &Values::new(), &[]).unwrap();
    assert!((isam.estimate_of::<Pose2>(X(1)).unwrap().x() - 1.0).abs() < 1e-9);
    // removing it twice is refused by name
    let e = isam.update(FactorGraph::new(), &Values::new(), &[r.new_factors[2]]).unwrap_err();
    assert!(e.to_string().contains("factor 2 cannot be removed"), "{e}");
}

#[test]
fn an_unconstrained_variable_is_named_and_nothing_changes() {
    let mut isam = Isam2::new(Isam2Params::default()).unwrap();
    let mut g = FactorGraph::new();
    g.add(PriorFactor::new(X(0), Pose2::identity(), NoiseModel::isotropic(3, 0.1).unwrap()).unwrap()).unwrap();
    let mut v = Values::new();
    v.insert(X(0), Pose2::identity()).unwrap();
    isam.update(g, &v, &[]).unwrap();
    // a pose with no factor, and a landmark seen by range alone along one ray (rank 1 of 2)
    let mut v = Values::new();
    v.insert(X(1), Pose2::new(1.0, 0.0, 0.0)).unwrap();
    let e = isam.update(FactorGraph::new(), &v, &[]).unwrap_err();
    assert_eq!(e, Error::IndefiniteSystem { key: X(1) });
    assert!(e.to_string().contains("x1"), "{e}");
    let mut g = FactorGraph::new();
    g.add(BetweenFactor::new(X(0), X(1), Pose2::new(1.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1).unwrap()).unwrap())
        .unwrap();
    // the failed update left nothing behind: X(1) can be added now
    let r = isam.update(g, &v, &[]).unwrap();
    assert_eq!(r.new_factors, vec![FactorId(1)]);
    assert!((isam.estimate_of::<Pose2>(X(1)).unwrap().x() - 1.0).abs() < 1e-9);
    // unknown keys, taken keys, bad parameters
    let mut g = FactorGraph::new();
    g.add(BetweenFactor::new(X(1), X(7), Pose2::identity(), NoiseModel::isotropic(3, 0.1).unwrap()).unwrap()).unwrap();
    assert_eq!(isam.update(g, &Values::new(), &[]).unwrap_err(), Error::MissingKey(X(7)));
    assert_eq!(isam.update(FactorGraph::new(), &v, &[]).unwrap_err(), Error::DuplicateKey(X(1)));
    let bad = Isam2Params { relinearize_skip: 0, ..Isam2Params::default() };
    assert!(Isam2::new(bad).unwrap_err().to_string().contains("relinearize_skip"));
    let bad = Isam2Params { wildfire_threshold: f64::NAN, ..Isam2Params::default() };
    assert!(Isam2::new(bad).unwrap_err().to_string().contains("wildfire_threshold"));
}

fn dogleg(initial_delta: f64) -> Isam2Params {
    Isam2Params { optimization: Isam2Optimization::Dogleg { initial_delta }, ..Isam2Params::default() }
}

/// Dogleg on SLAM runs with new poses and new landmarks at every update (GTSAM #301 crashed on
/// new keys in a dogleg update): the estimate never has more error than the linearisation point,
/// and the run ends near the Gauss-Newton run's error.
#[test]
fn dogleg_never_raises_the_error_and_takes_new_keys() {
    for seed in 0..10 {
        for three_d in [false, true] {
            let steps = script(seed, 30, three_d);
            let mut isam = Isam2::new(dogleg(1.0)).unwrap();
            let mut gn = Isam2::new(Isam2Params::default()).unwrap();
            let mut ids = Vec::new();
            for step in &steps {
                let graph = || {
                    let mut g = FactorGraph::new();
                    for f in &step.factors {
                        g.add_boxed(f()).unwrap();
                    }
                    g
                };
                let remove: Vec<FactorId> = step.remove.iter().map(|&i| ids[i]).collect();
                let r = isam.update(graph(), &step.values, &remove).unwrap();
                gn.update(graph(), &step.values, &remove).unwrap();
                ids.extend(r.new_factors);
                let (at, est) = (isam.linearization_point(), isam.estimate().unwrap());
                let (e0, e1) = (isam.error(at).unwrap(), isam.error(&est).unwrap());
                assert!(e1 <= e0 * (1.0 + 1e-12) + 1e-12, "seed {seed}: the dogleg step raised the error {e0} to {e1}");
                assert!(isam.trust_radius().unwrap() >= 1e-5);
            }
            let (d, g) = (isam.error(&isam.estimate().unwrap()).unwrap(), gn.error(&gn.estimate().unwrap()).unwrap());
            assert!(d <= 1.5 * g + 1e-6, "seed {seed}: dogleg ends at {d}, Gauss-Newton at {g}");
        }
    }
}

/// On a linear problem the model is exact (ρ = 1): inside a large radius the dogleg step is the
/// Gauss-Newton step, and the radius grows; a tiny radius gives a shorter step that still helps.
#[test]
fn dogleg_on_a_linear_problem_is_gauss_newton_inside_the_radius() {
    let build = || {
        let mut g = FactorGraph::new();
        g.add(PriorFactor::new(X(0), Vector2::new(0.0, 0.0), NoiseModel::isotropic(2, 0.01).unwrap()).unwrap())
            .unwrap();
        for i in 0..5 {
            let m = Vector2::new(1.0, 0.5 * i as f64);
            g.add(BetweenFactor::new(X(i), X(i + 1), m, NoiseModel::isotropic(2, 0.1).unwrap()).unwrap()).unwrap();
        }
        g.add(BetweenFactor::new(X(0), X(5), Vector2::new(5.2, 5.0), NoiseModel::isotropic(2, 0.1).unwrap()).unwrap())
            .unwrap();
        let mut v = Values::new();
        for i in 0..6 {
            v.insert(X(i), Vector2::new(0.3 * i as f64, -0.2)).unwrap();
        }
        (g, v)
    };
    let (g, v) = build();
    let mut gn = Isam2::new(exact(0.0, 1)).unwrap();
    gn.update(g, &v, &[]).unwrap();
    let (g, v) = build();
    let mut dl = Isam2::new(dogleg(1e3)).unwrap();
    dl.update(g, &v, &[]).unwrap();
    assert!(gap(&gn.estimate().unwrap(), &dl.estimate().unwrap()) < 1e-9);
    assert!(dl.trust_radius().unwrap() >= 1e3);
    let (g, v) = build();
    let mut short = Isam2::new(dogleg(0.05)).unwrap();
    short.update(g, &v, &[]).unwrap();
    let step: f64 = (0..6).map(|i| short.delta(X(i)).unwrap().norm_squared()).sum::<f64>().sqrt();
    assert!(step <= 0.05 + 1e-12, "{step}");
    assert!(short.error(&short.estimate().unwrap()).unwrap() < short.error(short.linearization_point()).unwrap());
    let bad = dogleg(0.0);
    assert!(Isam2::new(bad).unwrap_err().to_string().contains("initial_delta"));
}

/// Two robots that never meet (two trees in the forest), updates with nothing new, and a variable
/// stripped of its only constraint (refused, naming it, nothing changed).
#[test]
fn disconnected_graphs_empty_updates_and_a_constraint_taken_away() {
    let mut isam = Isam2::new(Isam2Params::default()).unwrap();
    assert_eq!(isam.update(FactorGraph::new(), &Values::new(), &[]).unwrap().eliminated, 0);
    let noise = NoiseModel::isotropic(3, 0.1).unwrap();
    let mut g = FactorGraph::new();
    let mut v = Values::new();
    for (a, b, x) in [(X(0), X(1), 0.0), (L(0), L(1), 10.0)] {
        g.add(PriorFactor::new(a, Pose2::new(x, 0.0, 0.0), noise.clone()).unwrap()).unwrap();
        g.add(BetweenFactor::new(a, b, Pose2::new(1.0, 0.0, 0.0), noise.clone()).unwrap()).unwrap();
        v.insert(a, Pose2::new(x + 0.1, 0.0, 0.0)).unwrap();
        v.insert(b, Pose2::new(x + 1.3, 0.2, 0.0)).unwrap();
    }
    let r = isam.update(g, &v, &[]).unwrap();
    assert!(isam.cliques() >= 2, "one tree per robot");
    assert!((isam.estimate_of::<Pose2>(L(1)).unwrap().x() - 11.0).abs() < 1e-9);
    assert!((isam.estimate_of::<Pose2>(X(1)).unwrap().x() - 1.0).abs() < 1e-9);
    assert_eq!(isam.update(FactorGraph::new(), &Values::new(), &[]).unwrap().eliminated, 0);
    let before = isam.estimate().unwrap();
    let e = isam.update(FactorGraph::new(), &Values::new(), &[r.new_factors[3]]).unwrap_err();
    assert_eq!(e, Error::IndefiniteSystem { key: L(1) });
    assert!(gap(&before, &isam.estimate().unwrap()) == 0.0);
    assert_eq!(isam.factors().iter().flatten().count(), 4);
    assert!(isam.marginal_covariance(L(1)).unwrap()[(0, 0)] > 0.0);
}
