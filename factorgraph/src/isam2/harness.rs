//! Feeding a pose graph to an [`Isam2`] pose by pose, as a SLAM front end does (and as GTSAM's
//! `Pose2SLAMExample_g2o`-style benchmarks do): step `i` adds pose `i` (vertices in ascending id),
//! initialised from the current estimate of pose `i − 1` composed with the odometry edge
//! `i − 1 → i` (the file's pose where there is none), and every edge whose newer end is `i`; the
//! first pose gets a prior of standard deviation `anchor_sigma`. A step is the update plus
//! reading the newest pose's estimate.

use std::time::{Duration, Instant};

use nalgebra::DMatrix;

use super::{Isam2, Isam2Params, UpdateReport};
use crate::g2o::{PoseGraph, vertex_key};
use crate::key::KeyMap;
use crate::{BetweenFactor, Error, FactorGraph, LieGroup, NoiseModel, PriorFactor, Values, Variable};

/// One step of [`run_incremental`].
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Wall-clock time of the update and the newest pose's estimate.
    pub time: Duration,
    /// What the update did.
    pub report: UpdateReport,
}

/// What [`run_incremental`] measured.
#[derive(Debug, Clone)]
pub struct IncrementalRun {
    /// Every step, in order.
    pub steps: Vec<Step>,
    /// The whole estimate at the end.
    pub estimate: Values,
    /// The whole graph's error (with the anchor prior) at the end.
    pub final_error: f64,
    /// Wall-clock time of all steps and the final estimate.
    pub total: Duration,
}

impl IncrementalRun {
    /// The `q`-quantile (0 to 1) of the step times, nearest rank.
    pub fn step_quantile(&self, q: f64) -> Duration {
        let mut t: Vec<Duration> = self.steps.iter().map(|s| s.time).collect();
        t.sort_unstable();
        match t.len() {
            0 => Duration::ZERO,
            n => t[((q.clamp(0.0, 1.0) * n as f64).ceil() as usize).clamp(1, n) - 1],
        }
    }
}

/// Runs `graph` through an [`Isam2`] with `params` (module docs).
///
/// ```
/// use factorgraph::g2o::PoseGraph;
/// use factorgraph::isam2::{Isam2Params, harness::run_incremental};
/// let text = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1.2 0 0\nVERTEX_SE2 2 2.1 0.3 0\n\
///             EDGE_SE2 0 1 1 0 0 100 0 0 100 0 1000\nEDGE_SE2 1 2 1 0 0 100 0 0 100 0 1000\n\
///             EDGE_SE2 0 2 2 0 0 100 0 0 100 0 1000\n";
/// let run = run_incremental(&PoseGraph::parse(text)?, Isam2Params::default(), 1e-3)?;
/// assert_eq!(run.steps.len(), 3);
/// assert!(run.final_error < 1e-12);
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub fn run_incremental(graph: &PoseGraph, params: Isam2Params, anchor_sigma: f64) -> Result<IncrementalRun, Error> {
    match graph {
        PoseGraph::Planar(g) => {
            let edges = g.edges.iter().map(|e| (e.from, e.to, e.measured, info(3, e.information.as_slice())));
            feed(&g.vertices, edges.collect(), graph, params, anchor_sigma)
        }
        PoseGraph::Spatial(g) => {
            let edges = g.edges.iter().map(|e| (e.from, e.to, e.measured, info(6, e.information.as_slice())));
            feed(&g.vertices, edges.collect(), graph, params, anchor_sigma)
        }
    }
}

fn info(n: usize, column_major: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(n, n, column_major)
}

type Edge<T> = (u64, u64, T, DMatrix<f64>);

fn feed<T: LieGroup + Copy>(
    vertices: &[(u64, T)],
    edges: Vec<Edge<T>>,
    whole: &PoseGraph,
    params: Isam2Params,
    anchor_sigma: f64,
) -> Result<IncrementalRun, Error> {
    let mut order: Vec<(u64, T)> = vertices.to_vec();
    order.sort_by_key(|(id, _)| *id);
    let rank: KeyMap<usize> = order.iter().enumerate().map(|(i, (id, _))| (vertex_key(*id), i)).collect();
    let rank_of = |id: u64| {
        rank.get(&vertex_key(id))
            .copied()
            .ok_or_else(|| Error::InvalidProblem(format!("an edge names vertex {id}, which the graph lacks")))
    };
    // the edges by their newer end, and each pose's odometry edge from the one before
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); order.len()];
    for (e, (from, to, _, _)) in edges.iter().enumerate() {
        let (a, b) = (rank_of(*from)?, rank_of(*to)?);
        if a != b {
            at[a.max(b)].push(e);
        }
    }
    let mut isam = Isam2::new(params)?;
    let mut steps = Vec::with_capacity(order.len());
    let start = Instant::now();
    for (i, (id, file_pose)) in order.iter().enumerate() {
        let t0 = Instant::now();
        let key = vertex_key(*id);
        let mut graph = FactorGraph::new();
        let mut guess = *file_pose;
        if i == 0 {
            graph.add(PriorFactor::new(key, *file_pose, NoiseModel::isotropic(file_pose.dim(), anchor_sigma)?)?)?;
        } else {
            let prev = order[i - 1].0;
            if let Some((from, _, m, _)) =
                at[i].iter().map(|&e| &edges[e]).find(|(f, t, _, _)| (*f, *t) == (prev, *id) || (*f, *t) == (*id, prev))
            {
                let last: T = isam.estimate_of(vertex_key(prev))?;
                guess = if *from == prev { last.compose(m) } else { last.compose(&m.inverse()) };
            }
        }
        for &e in &at[i] {
            let (from, to, m, information) = &edges[e];
            let noise = NoiseModel::from_information(information.clone())
                .map_err(|err| Error::G2o { line: 0, message: format!("edge {} ({from} → {to}): {err}", e + 1) })?;
            graph.add(BetweenFactor::new(vertex_key(*from), vertex_key(*to), *m, noise)?)?;
        }
        let mut values = Values::new();
        values.insert(key, guess)?;
        let report = isam.update(graph, &values, &[])?;
        let _newest: T = isam.estimate_of(key)?;
        steps.push(Step { time: t0.elapsed(), report });
    }
    let estimate = isam.estimate()?;
    let total = start.elapsed();
    let final_error = whole.factor_graph(Some(anchor_sigma))?.error(&estimate)?;
    Ok(IncrementalRun { steps, estimate, final_error, total })
}
