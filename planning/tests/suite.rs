//! The random encounter suite: the prediction modes compared, measured from the trajectories.

use planning::dynamic::Prediction;
use planning::planner::PlannerSettings;
use planning::suite::{random_encounter, run_case};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Success count and median path length over straight distance on seeds `0..n`.
fn run(n: u64, mode: (&'static str, Prediction), sigma: f64) -> (usize, f64) {
    let (mut ok, mut ratio) = (0, vec![]);
    for k in 0..n {
        let (name, p, s) = random_encounter(k, &PlannerSettings { dynamic_sigma: sigma, ..Default::default() });
        let r = run_case(&name, &p, &s, 1.0, mode).unwrap().0;
        ok += r.success as usize;
        ratio.push(r.path_length_m / (p.goal - p.start).fixed_rows::<2>(0).norm());
    }
    (ok, median(ratio))
}

#[test]
fn constant_velocity_succeeds_more_often_than_frozen_at_shorter_paths() {
    let n = 60;
    let sigma = PlannerSettings::default().dynamic_sigma;
    let (cv_ok, cv_path) = run(n, ("constant_velocity", Prediction::ConstantVelocity { growth_mps: 0.0 }), sigma);
    eprintln!("constant velocity, sigma {sigma}: {cv_ok}/{n}, median path {cv_path:.3} x straight");
    // however strongly the frozen field is weighted, it protects fewer encounters, and where it
    // protects the most it takes longer paths
    let frozen: Vec<(f64, usize, f64)> = [0.5, 0.1, 0.02, 0.005]
        .into_iter()
        .map(|s| {
            let (ok, path) = run(n, ("frozen", Prediction::Frozen), s);
            eprintln!("frozen, sigma {s}: {ok}/{n}, median path {path:.3} x straight");
            (s, ok, path)
        })
        .collect();
    assert!(frozen.iter().all(|f| f.1 < cv_ok), "{frozen:?} against {cv_ok}");
    let best = frozen.iter().max_by_key(|f| f.1).unwrap();
    assert!(cv_path <= best.2, "frozen at its best ({best:?}) against {cv_path}");
    assert!(cv_ok * 10 >= n as usize * 9, "constant velocity succeeds in {cv_ok}/{n}");
}

#[test]
fn the_suite_generator_is_the_reference_splitmix64() {
    // the stream every seeded suite is drawn from: Steele, Lea and Flood's SplitMix64, seed 7,
    // computed here independently of the crate's generator
    let mut s: u64 = 7;
    let mut reference = || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let mut g = planning::suite::SplitMix64::new(7);
    for _ in 0..1000 {
        assert_eq!(g.next_u64(), reference());
    }
}
