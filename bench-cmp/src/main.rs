//! One timed Levenberg-Marquardt solve of a g2o pose graph (2-D or 3-D) from the file's initial
//! guess, with `factorgraph` or factrs 0.3, printed as one JSON line: `bench-cmp ours|factrs FILE`.
//! Reading the file and building the graph are not timed. `compare.py` calls it, and GTSAM, in
//! alternation (a fresh process per solve for every library) so that the machine's drift falls on
//! all three alike.

use std::time::Instant;

fn ours(path: &str) -> (f64, usize, f64) {
    let pg = factorgraph::g2o::PoseGraph::read(path).expect("readable g2o"); // ok: a benchmark tool
    let graph = pg.factor_graph(Some(1e-3)).expect("graph"); // ok: a benchmark tool
    let initial = pg.initial_values().expect("values"); // ok: a benchmark tool
    let t = Instant::now();
    let s = factorgraph::LevenbergMarquardt::default().optimize(&graph, &initial).expect("converges"); // ok: a benchmark tool
    (t.elapsed().as_secs_f64(), s.report.iterations, s.report.final_error)
}

fn factrs_lm(path: &str) -> (f64, usize, f64) {
    use factrs::traits::Optimizer;
    let (graph, init) = factrs::utils::load_g20(path);
    let mut opt = factrs::core::LevenMarquardt::new(Default::default(), graph);
    let t = Instant::now();
    let values = opt.optimize(init).expect("factrs converges"); // ok: a benchmark tool
    let dt = t.elapsed().as_secs_f64();
    (dt, 0, opt.graph().error(&values))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (lib, path) = match (args.get(1), args.get(2)) {
        (Some(l), Some(p)) => (l.as_str(), p.as_str()),
        _ => {
            eprintln!("usage: bench-cmp ours|factrs FILE.g2o");
            std::process::exit(2);
        }
    };
    let (t, it, e) = match lib {
        "ours" => ours(path),
        "factrs" => factrs_lm(path),
        other => {
            eprintln!("unknown library {other}");
            std::process::exit(2);
        }
    };
    println!("{{\"library\":\"{lib}\",\"seconds\":{t},\"iterations\":{it},\"final_error\":{e}}}");
}
