//! iSAM2 on the incremental harness (`factorgraph::isam2::harness`, issue 31): each pose graph fed
//! pose by pose with ISAM2's defaults. Prints the medians of total time and per-step p99 against
//! GTSAM 4.3's ISAM2 on the same harness as measured on this kind of machine (the medians of
//! `bench-cmp/isam2.sh`, which runs both interleaved in one run).

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use factorgraph::g2o::PoseGraph;
use factorgraph::isam2::{Isam2Params, harness::run_incremental};

/// (data set, GTSAM 4.3 ISAM2 total seconds, its per-step p99 in ms), `bench-cmp/isam2.sh` medians.
const REFERENCE: [(&str, f64, f64); 3] =
    [("M3500", 2.60, 5.6), ("manhattanOlson3500", 2.73, 6.4), ("parking-garage", 2.11, 15.0)];

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/posegraph").join(format!("{name}.g2o"))
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("isam2");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    let mut summary = Vec::new();
    for (name, gtsam_s, gtsam_p99) in REFERENCE {
        let pg = PoseGraph::read(path(name)).expect("data set readable");
        group.bench_function(format!("{name}/harness"), |b| {
            b.iter(|| run_incremental(&pg, Isam2Params::default(), 1e-3).expect("runs").final_error)
        });
        let mut runs: Vec<(f64, f64)> = (0..5)
            .map(|_| {
                let r = run_incremental(&pg, Isam2Params::default(), 1e-3).expect("runs");
                (r.total.as_secs_f64(), r.step_quantile(0.99).as_secs_f64() * 1e3)
            })
            .collect();
        runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total = runs[2].0;
        let mut p99: Vec<f64> = runs.iter().map(|r| r.1).collect();
        p99.sort_by(f64::total_cmp);
        summary.push((name, total, p99[2], gtsam_s, gtsam_p99));
    }
    group.finish();
    println!("\niSAM2 harness, ISAM2's defaults (median of 5):");
    println!(
        "{:<20} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "data set", "ours (s)", "GTSAM (s)", "ours/GTSAM", "p99 (ms)", "GTSAM", "ours/GTSAM"
    );
    for (name, total, p99, gs, gp) in summary {
        println!("{name:<20} {total:>10.3} {gs:>10.2} {:>10.2} {p99:>10.2} {gp:>10.1} {:>10.2}", total / gs, p99 / gp);
    }
    println!("(GTSAM's numbers are references from this kind of machine; bench-cmp/isam2.sh runs both interleaved)");
}

criterion_group!(benches, bench);
criterion_main!(benches);
