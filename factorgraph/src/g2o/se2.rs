//! SE(2) pose graphs in g2o text (`VERTEX_SE2`, `EDGE_SE2`).
//!
//! An `EDGE_SE2 i j dx dy dθ I11 I12 I13 I22 I23 I33` line is a [`BetweenFactor<Pose2>`] from `x_i`
//! to `x_j` whose noise is the given information matrix (upper triangle, row by row).

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{DMatrix, Matrix3};

use super::{check_edges, for_each_record, graph_of, read_text, values_of, vertex_key, write_text};
use crate::{BetweenFactor, Error, FactorGraph, Key, NoiseModel, Pose2, PriorFactor, Values};

/// One `EDGE_SE2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge2 {
    /// Vertex id of the first pose.
    pub from: u64,
    /// Vertex id of the second pose.
    pub to: u64,
    /// The measured `x_from⁻¹ x_to`.
    pub measured: Pose2,
    /// The information matrix, tangent order `(x, y, θ)`.
    pub information: Matrix3<f64>,
}

/// A 2-D pose graph as read from a g2o file: vertices (in file order) and edges.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseGraph2 {
    /// `(id, pose)` of each `VERTEX_SE2`, in file order.
    pub vertices: Vec<(u64, Pose2)>,
    /// Every `EDGE_SE2`, in file order.
    pub edges: Vec<Edge2>,
    /// What the reader noticed but could read anyway (a last line without a line end: the file
    /// may have been cut short).
    pub warnings: Vec<String>,
}

impl PoseGraph2 {
    /// Parses g2o text. Unknown record types are an error naming the line (3-D records are read by
    /// [`PoseGraph3`](super::PoseGraph3)); blank lines and `#` comments are skipped.
    ///
    /// ```
    /// let text = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 100 0 0 100 0 1000\n";
    /// let g = factorgraph::g2o::PoseGraph2::parse(text)?;
    /// assert_eq!((g.vertices.len(), g.edges.len()), (2, 1));
    /// let bad = factorgraph::g2o::PoseGraph2::parse("VERTEX_SE2 0 0 zero 0\n");
    /// assert_eq!(bad.unwrap_err().to_string(), "g2o line 1: vertex y 'zero' is not a number");
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn parse(text: &str) -> Result<PoseGraph2, Error> {
        let mut g = PoseGraph2::default();
        let mut seen = std::collections::HashSet::new();
        g.warnings = for_each_record(text, |r| {
            let line = r.line;
            match r.tag {
                "VERTEX_SE2" => {
                    let id = r.id("vertex id")?;
                    let x = r.number("vertex x")?;
                    let y = r.number("vertex y")?;
                    let th = r.number("vertex theta")?;
                    if !seen.insert(id) {
                        return Err(Error::G2o { line, message: format!("vertex {id} is defined twice") });
                    }
                    g.vertices.push((id, Pose2::new(x, y, th)));
                }
                "EDGE_SE2" => {
                    let from = r.id("edge source id")?;
                    let to = r.id("edge target id")?;
                    let dx = r.number("edge dx")?;
                    let dy = r.number("edge dy")?;
                    let dth = r.number("edge dtheta")?;
                    let information = Matrix3::from_column_slice(r.information(3)?.as_slice());
                    if from == to {
                        return Err(Error::G2o { line, message: format!("edge from vertex {from} to itself") });
                    }
                    g.edges.push(Edge2 { from, to, measured: Pose2::new(dx, dy, dth), information });
                }
                other => {
                    let hint = if other.starts_with("VERTEX_SE3") || other.starts_with("EDGE_SE3") {
                        " (a 3-D record in a 2-D file: read a 3-D file with PoseGraph3 or PoseGraph)"
                    } else {
                        ""
                    };
                    return Err(Error::G2o {
                        line,
                        message: format!(
                            "unsupported record '{other}' (this reader takes VERTEX_SE2 and EDGE_SE2){hint}"
                        ),
                    });
                }
            }
            Ok(())
        })?;
        check_edges(g.edges.iter().map(|e| (e.from, e.to)), &seen, "VERTEX_SE2")?;
        Ok(g)
    }

    /// Reads a g2o file.
    pub fn read(path: impl AsRef<Path>) -> Result<PoseGraph2, Error> {
        PoseGraph2::parse(&read_text(path.as_ref())?)
    }

    /// The factor graph: one between factor per edge, plus (if `anchor_sigma` is given) a prior
    /// fixing the first vertex at its initial pose with that standard deviation in every component
    /// (the reference results use `1e-3`, variance `1e-6`).
    pub fn factor_graph(&self, anchor_sigma: Option<f64>) -> Result<FactorGraph, Error> {
        let edges = self
            .edges
            .iter()
            .map(|e| (e.from, e.to, e.measured, DMatrix::from_column_slice(3, 3, e.information.as_slice())));
        graph_of(&self.vertices, edges, anchor_sigma)
    }

    /// The initial estimate: every vertex under [`vertex_key`].
    pub fn initial_values(&self) -> Result<Values, Error> {
        values_of(&self.vertices)
    }

    /// An initial estimate by LAGO (Carlone et al., "A fast and accurate approximation for planar pose
    /// graph optimization", IJRR 2014), as GTSAM's `lago::initialize`: orientations from a linear
    /// least-squares problem whose loop-closure angles are regularised by multiples of 2π against a
    /// spanning tree of the odometry, then positions from a linear problem given those orientations.
    /// Both linear problems are solved with this crate. Vertices not connected to the first one keep
    /// their file pose. Levenberg-Marquardt from this estimate converges where it stalls from a poor
    /// odometric guess (intel).
    pub fn lago_initial(&self) -> Result<Values, Error> {
        use nalgebra::{Matrix2, Vector1, Vector2};
        use std::collections::{HashMap, VecDeque};
        use std::f64::consts::TAU;
        let Some(&(root, root_pose)) = self.vertices.first() else { return Ok(Values::new()) };
        let mut adj: HashMap<u64, Vec<usize>> = HashMap::new();
        for (i, e) in self.edges.iter().enumerate() {
            adj.entry(e.from).or_default().push(i);
            adj.entry(e.to).or_default().push(i);
        }
        // spanning-tree orientations by breadth-first composition of the measured rotations
        let mut theta: HashMap<u64, f64> = HashMap::from([(root, root_pose.theta())]);
        let mut queue = VecDeque::from([root]);
        while let Some(v) = queue.pop_front() {
            for &i in adj.get(&v).map_or(&[][..], |a| a.as_slice()) {
                let e = &self.edges[i];
                let (other, th) = if e.from == v {
                    (e.to, theta[&v] + e.measured.theta())
                } else {
                    (e.from, theta[&v] - e.measured.theta())
                };
                if let std::collections::hash_map::Entry::Vacant(slot) = theta.entry(other) {
                    slot.insert(th);
                    queue.push_back(other);
                }
            }
        }
        let solve = |graph: &FactorGraph, initial: &Values| -> Result<Values, Error> {
            // linear problems: one Gauss-Newton step is exact
            let params =
                crate::GaussNewtonParams { common: crate::OptimizerParams { max_iterations: 2, ..Default::default() } };
            Ok(crate::GaussNewton::new(params).optimize(graph, initial)?.values)
        };
        let key = |id: u64| Key::symbol('o', id);
        // orientations
        let mut g = FactorGraph::new();
        let mut init = Values::new();
        for (&id, &th) in &theta {
            init.insert(key(id), Vector1::new(th))?;
        }
        g.add(PriorFactor::new(key(root), Vector1::new(root_pose.theta()), NoiseModel::isotropic(1, 1e-3)?)?)?;
        for e in &self.edges {
            let (Some(ti), Some(tj)) = (theta.get(&e.from), theta.get(&e.to)) else { continue };
            let k = ((tj - ti - e.measured.theta()) / TAU).round();
            let d = e.measured.theta() + TAU * k;
            let sigma = 1.0 / e.information[(2, 2)].max(1e-12).sqrt();
            g.add(BetweenFactor::new(key(e.from), key(e.to), Vector1::new(d), NoiseModel::isotropic(1, sigma)?)?)?;
        }
        let orientations = solve(&g, &init)?;
        let th = |id: u64| orientations.get::<Vector1<f64>>(key(id)).map(|v| v[0]);
        // positions given the orientations: t_j − t_i = R(θ_i) Δt_ij
        let mut g = FactorGraph::new();
        let mut init = Values::new();
        for &(id, p) in &self.vertices {
            if theta.contains_key(&id) {
                init.insert(key(id), p.translation())?;
            }
        }
        g.add(PriorFactor::new(key(root), root_pose.translation(), NoiseModel::isotropic(2, 1e-3)?)?)?;
        for e in &self.edges {
            if !theta.contains_key(&e.from) || !theta.contains_key(&e.to) {
                continue;
            }
            let r = crate::Rot2::new(th(e.from)?).matrix();
            let info_body: Matrix2<f64> = e.information.fixed_view::<2, 2>(0, 0).into();
            let info = r * info_body * r.transpose();
            let noise = NoiseModel::from_information(DMatrix::from_column_slice(2, 2, info.as_slice()))?;
            let d: Vector2<f64> = r * e.measured.translation();
            g.add(BetweenFactor::new(key(e.from), key(e.to), d, noise)?)?;
        }
        let positions = solve(&g, &init)?;
        let mut out = Values::new();
        for &(id, p) in &self.vertices {
            let pose = match (positions.get::<Vector2<f64>>(key(id)), th(id)) {
                (Ok(t), Ok(a)) => Pose2::new(t.x, t.y, a),
                _ => p,
            };
            out.insert(vertex_key(id), pose)?;
        }
        Ok(out)
    }

    /// g2o text of this graph with vertex poses taken from `values` (those missing keep theirs).
    pub fn to_g2o(&self, values: &Values) -> String {
        let mut s = String::new();
        for (id, p) in &self.vertices {
            let q = values.get::<Pose2>(vertex_key(*id)).copied().unwrap_or(*p);
            let _ = writeln!(s, "VERTEX_SE2 {id} {} {} {}", q.x(), q.y(), q.theta());
        }
        for e in &self.edges {
            let i = &e.information;
            let _ = writeln!(
                s,
                "EDGE_SE2 {} {} {} {} {} {} {} {} {} {} {}",
                e.from,
                e.to,
                e.measured.x(),
                e.measured.y(),
                e.measured.theta(),
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)]
            );
        }
        s
    }

    /// Writes [`to_g2o`](PoseGraph2::to_g2o) to a file.
    pub fn write(&self, path: impl AsRef<Path>, values: &Values) -> Result<(), Error> {
        write_text(path.as_ref(), &self.to_g2o(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let text = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1.5 0.25 0.5\nEDGE_SE2 0 1 1.5 0.25 0.5 100 1 2 200 3 1000\n";
        let g = PoseGraph2::parse(text).unwrap();
        let v = g.initial_values().unwrap();
        let again = PoseGraph2::parse(&g.to_g2o(&v)).unwrap();
        assert_eq!(g, again);
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("VERTEX_SE2 0 0 0\n", "g2o line 1: missing vertex theta"),
            ("\nVERTEX_SE2 a 0 0 0\n", "g2o line 2: vertex id 'a' is not a vertex id"),
            (
                "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n",
                "g2o line 1: unsupported record 'VERTEX_SE3:QUAT' (this reader takes VERTEX_SE2 and EDGE_SE2) \
                 (a 3-D record in a 2-D file: read a 3-D file with PoseGraph3 or PoseGraph)",
            ),
            ("VERTEX_SE2 0 0 0 nan\n", "g2o line 1: vertex theta 'nan' is not finite"),
            ("VERTEX_SE2 0 0 0 0 7\n", "g2o line 1: unexpected extra field '7'"),
            ("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 0 0 0\n", "g2o line 2: vertex 0 is defined twice"),
        ];
        for (text, msg) in cases {
            assert_eq!(PoseGraph2::parse(text).unwrap_err().to_string(), msg);
        }
        let dangling = PoseGraph2::parse("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 5 1 0 0 1 0 0 1 0 1\n").unwrap_err();
        assert!(dangling.to_string().contains("vertex 5"));
        let indefinite =
            PoseGraph2::parse("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0 1 5 0 1 0 1\n").unwrap();
        assert!(indefinite.factor_graph(None).unwrap_err().to_string().contains("not symmetric positive definite"));
    }
}
