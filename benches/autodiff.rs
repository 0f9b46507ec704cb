//! The cost of automatic differentiation: M3500 with its between factors written by hand
//! (`BetweenFactor<Pose2>`, analytic `Jr⁻¹` Jacobians) against the same residual written once over
//! `Real` (`AutoResidual2` in a `Factor2`, dual-number Jacobians). Runs alternate between the two in one process
//! (this machine's speed drifts), and the medians and their ratio are printed: the whole
//! Levenberg-Marquardt solve, and one linearisation alone.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use factorgraph::autodiff::{AutoResidual2, Real};
use factorgraph::g2o::{PoseGraph2, vertex_key};
use factorgraph::{Factor2, FactorGraph, LevenbergMarquardt, NoiseModel, Pose2, PriorFactor, Values, Workspace};
use nalgebra::{DMatrix, SVector};

struct Odometry(Pose2);
impl AutoResidual2<3, 3, 3> for Odometry {
    type V1 = Pose2;
    type V2 = Pose2;
    fn residual<T: Real>(&self, a: &Pose2<T>, b: &Pose2<T>) -> SVector<T, 3> {
        self.0.cast::<T>().between(&a.between(b)).logmap()
    }
}

fn graphs() -> (FactorGraph, FactorGraph, Values) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph/M3500.g2o");
    let pg = PoseGraph2::read(path).expect("M3500 ships with the project"); // ok: benchmark input
    let hand = pg.factor_graph(Some(1e-3)).expect("graph"); // ok: benchmark input
    let mut auto = FactorGraph::new();
    let (id, pose) = pg.vertices[0];
    let anchor = NoiseModel::isotropic(3, 1e-3).expect("sigma"); // ok: constant
    auto.add(PriorFactor::new(vertex_key(id), pose, anchor).expect("prior")).expect("add"); // ok: constant
    for e in &pg.edges {
        let noise = NoiseModel::from_information(DMatrix::from_column_slice(3, 3, e.information.as_slice()))
            .expect("information"); // ok: benchmark input
        let f = Factor2::new([vertex_key(e.from), vertex_key(e.to)], noise, Odometry(e.measured)).expect("factor"); // ok
        auto.add(f).expect("add"); // ok: benchmark input
    }
    (hand, auto, pg.initial_values().expect("values")) // ok: benchmark input
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let (hand, auto, initial) = graphs();
    let mut group = c.benchmark_group("autodiff");
    group.sample_size(10).measurement_time(Duration::from_secs(6));
    group.bench_function("M3500/hand", |b| b.iter(|| LevenbergMarquardt::default().optimize(&hand, &initial)));
    group.bench_function("M3500/autodiff", |b| b.iter(|| LevenbergMarquardt::default().optimize(&auto, &initial)));
    group.finish();

    let solve = |g: &FactorGraph| {
        let t = Instant::now();
        let s = LevenbergMarquardt::default().optimize(g, &initial).expect("converges"); // ok: benchmark
        (t.elapsed().as_secs_f64(), s.report.final_error)
    };
    let (mut wh, mut wa) = (
        Workspace::new(&hand, &initial).expect("workspace"), // ok: benchmark
        Workspace::new(&auto, &initial).expect("workspace"), // ok: benchmark
    );
    let (mut sh, mut sa, mut lh, mut la) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut eh, mut ea) = (0.0, 0.0);
    for _ in 0..15 {
        let (t, e) = solve(&hand);
        sh.push(t);
        eh = e;
        let (t, e) = solve(&auto);
        sa.push(t);
        ea = e;
        let t = Instant::now();
        wh.linearize(&hand, &initial).expect("linearize"); // ok: benchmark
        lh.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        wa.linearize(&auto, &initial).expect("linearize"); // ok: benchmark
        la.push(t.elapsed().as_secs_f64());
    }
    let (sh, sa, lh, la) = (median(sh), median(sa), median(lh), median(la));
    println!("\nM3500, hand Jacobians against dual numbers (interleaved, median of 15):");
    println!("{:<22} {:>10} {:>10} {:>8}", "", "hand", "autodiff", "ratio");
    println!("{:<22} {:>9.2}ms {:>9.2}ms {:>8.2}", "LM solve", sh * 1e3, sa * 1e3, sa / sh);
    println!("{:<22} {:>9.2}ms {:>9.2}ms {:>8.2}", "one linearisation", lh * 1e3, la * 1e3, la / lh);
    println!("final errors: hand {eh:.6}, autodiff {ea:.6}");
}

criterion_group!(benches, bench);
criterion_main!(benches);
