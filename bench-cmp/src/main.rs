//! Times Levenberg-Marquardt on g2o pose graphs from the file's initial guess with `factorgraph` and
//! with factrs 0.3, in one process, and prints one JSON line per (library, data set): the median of
//! the runs, the iterations and the final error. `run.sh` adds GTSAM and prints the ratios.

use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ours(path: &str, runs: usize) -> (f64, usize, f64) {
    let pg = factorgraph::g2o::PoseGraph2::read(path).expect("readable g2o"); // ok: a benchmark tool
    let graph = pg.factor_graph(Some(1e-3)).expect("graph"); // ok: a benchmark tool
    let initial = pg.initial_values().expect("values"); // ok: a benchmark tool
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let s = factorgraph::LevenbergMarquardt::default().optimize(&graph, &initial).expect("converges"); // ok: a benchmark tool
        times.push(t.elapsed().as_secs_f64());
        last = Some(s.report);
    }
    let r = last.expect("at least one run"); // ok: a benchmark tool
    (median(times), r.iterations, r.final_error)
}

fn factrs_lm(path: &str, runs: usize) -> (f64, f64) {
    use factrs::traits::Optimizer;
    let mut times = Vec::new();
    let mut error = f64::NAN;
    for _ in 0..runs {
        let (graph, init) = factrs::utils::load_g20(path);
        let mut opt = factrs::core::LevenMarquardt::new(Default::default(), graph);
        let t = Instant::now();
        let values = opt.optimize(init).expect("factrs converges"); // ok: a benchmark tool
        times.push(t.elapsed().as_secs_f64());
        error = opt.graph().error(&values);
    }
    (median(times), error)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = args.get(1).map(String::as_str).unwrap_or("../data/posegraph");
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    for set in ["M3500", "manhattanOlson3500", "city10000"] {
        let path = format!("{dir}/{set}.g2o");
        let (t, it, e) = ours(&path, runs);
        println!("{{\"library\":\"factorgraph\",\"set\":\"{set}\",\"median_s\":{t},\"iterations\":{it},\"final_error\":{e}}}");
        let (t, e) = factrs_lm(&path, runs);
        println!("{{\"library\":\"factrs\",\"set\":\"{set}\",\"median_s\":{t},\"final_error\":{e}}}");
    }
}
