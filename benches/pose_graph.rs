//! Levenberg-Marquardt on the standard pose graphs from the file's initial guess to convergence
//! (a fresh optimiser per run, so ordering and symbolic analysis are included, as in the reference
//! timings). Prints the medians against the reference times of GTSAM 4.3 and factrs 0.3 measured on
//! this kind of machine (`data/posegraph/README.md`); `bench-cmp/run.sh` runs all three
//! side by side in one run.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use factorgraph::LevenbergMarquardt;
use factorgraph::g2o::PoseGraph;

/// (data set, GTSAM 4.3 seconds, factrs 0.3 seconds) from the data set README (the interleaved
/// `bench-cmp/run.sh` medians).
const REFERENCE: [(&str, f64, f64); 4] = [
    ("M3500", 0.290, 0.208),
    ("city10000", 1.249, 1.018),
    ("sphere2500", 0.701, 0.938),
    ("parking-garage", 0.358, 0.692),
];

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph").join(format!("{name}.g2o"))
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("pose_graph");
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    let mut summary = Vec::new();
    for (name, gtsam, factrs) in REFERENCE {
        let pg = PoseGraph::read(path(name)).expect("data set readable");
        let graph = pg.factor_graph(Some(1e-3)).expect("graph");
        let initial = pg.initial_values().expect("values");
        group.bench_function(format!("{name}/lm"), |b| {
            b.iter(|| LevenbergMarquardt::default().optimize(&graph, &initial).expect("converges"))
        });
        // A median of our own for the ratio table (criterion's estimate is in its report).
        let mut times: Vec<f64> = (0..7)
            .map(|_| {
                let t = Instant::now();
                let s = LevenbergMarquardt::default().optimize(&graph, &initial).expect("converges");
                std::hint::black_box(s.report.final_error);
                t.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        summary.push((name, times[3], gtsam, factrs));
    }
    group.finish();
    println!("\npose graphs, LM from the initial guess (median of 7):");
    println!(
        "{:<10} {:>10} {:>12} {:>12} {:>14} {:>14}",
        "data set", "ours (s)", "GTSAM (s)", "factrs (s)", "GTSAM / ours", "factrs / ours"
    );
    for (name, ours, gtsam, factrs) in summary {
        println!("{name:<10} {ours:>10.4} {gtsam:>12.3} {factrs:>12.3} {:>14.2} {:>14.2}", gtsam / ours, factrs / ours);
    }
    println!(
        "(GTSAM and factrs times are the references measured on this kind of machine; run bench-cmp/run.sh for all three in one run)"
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
