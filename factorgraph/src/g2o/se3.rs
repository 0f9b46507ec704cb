//! SE(3) pose graphs in g2o text (`VERTEX_SE3:QUAT`, `EDGE_SE3:QUAT`).
//!
//! `VERTEX_SE3:QUAT id x y z qx qy qz qw` is a [`Pose3`]; `EDGE_SE3:QUAT i j x y z qx qy qz qw` and
//! 21 numbers (the upper triangle of a 6 × 6 information matrix, row by row) is a
//! [`BetweenFactor<Pose3>`]. g2o orders the information as `(x, y, z, qx, qy, qz)`, translation
//! first; [`Pose3`]'s tangent is rotation first, so the reader permutes it to `(ω, v)` (and the
//! writer back). As GTSAM's `readG2o` and factrs do, the rotation block weighs the rotation vector
//! `ω` unchanged; g2o itself weighs the quaternion's vector part, which is about `ω/2`. The
//! reference errors (GTSAM 4.3, factrs) are under this reading.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{DMatrix, Matrix6, Vector3};

use super::{check_edges, for_each_record, graph_of, read_text, values_of, vertex_key, write_text};
use crate::{Error, FactorGraph, Pose3, Rot3, Values};

/// Index in g2o's order `(x, y, z, qx, qy, qz)` of each tangent coordinate `(ωx, ωy, ωz, vx, vy, vz)`;
/// swapping the two halves is its own inverse, so it also maps g2o's indices to the tangent's.
const FROM_G2O: [usize; 6] = [3, 4, 5, 0, 1, 2];

/// One `EDGE_SE3:QUAT`.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge3 {
    /// Vertex id of the first pose.
    pub from: u64,
    /// Vertex id of the second pose.
    pub to: u64,
    /// The measured `x_from⁻¹ x_to`.
    pub measured: Pose3,
    /// The information matrix in [`Pose3`]'s tangent order `(ω, v)`.
    pub information: Matrix6<f64>,
}

/// A 3-D pose graph as read from a g2o file: vertices (in file order) and edges.
///
/// ```
/// use factorgraph::g2o::PoseGraph3;
/// let text = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n\
///             EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 400 0 0 400 0 400\n";
/// let g = PoseGraph3::parse(text)?;
/// assert_eq!(g.edges[0].information[(0, 0)], 400.0); // the rotation block comes first
/// assert_eq!(PoseGraph3::parse(&g.to_g2o(&g.initial_values()?))?, g);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseGraph3 {
    /// `(id, pose)` of each `VERTEX_SE3:QUAT`, in file order.
    pub vertices: Vec<(u64, Pose3)>,
    /// Every `EDGE_SE3:QUAT`, in file order.
    pub edges: Vec<Edge3>,
    /// What the reader noticed but could read anyway (a last line without a line end).
    pub warnings: Vec<String>,
}

fn pose(r: &mut super::Record<'_>, what: &str) -> Result<Pose3, Error> {
    let line = r.line;
    let mut v = [0.0; 7];
    for (k, name) in ["x", "y", "z", "qx", "qy", "qz", "qw"].iter().enumerate() {
        v[k] = r.number(&format!("{what} {name}"))?;
    }
    let rot = Rot3::from_quaternion(v[6], v[3], v[4], v[5])
        .map_err(|e| Error::G2o { line, message: format!("{what} rotation: {e}") })?;
    Ok(Pose3::from_parts(rot, Vector3::new(v[0], v[1], v[2])))
}

impl PoseGraph3 {
    /// Parses g2o text; errors name the line, as [`PoseGraph2::parse`](super::PoseGraph2::parse).
    /// Quaternions are normalised; one of norm below 1e-6 is an error.
    pub fn parse(text: &str) -> Result<PoseGraph3, Error> {
        let mut g = PoseGraph3::default();
        let mut seen = std::collections::HashSet::new();
        g.warnings = for_each_record(text, |r| {
            let line = r.line;
            match r.tag {
                "VERTEX_SE3:QUAT" => {
                    let id = r.id("vertex id")?;
                    let p = pose(r, "vertex")?;
                    if !seen.insert(id) {
                        return Err(Error::G2o { line, message: format!("vertex {id} is defined twice") });
                    }
                    g.vertices.push((id, p));
                }
                "EDGE_SE3:QUAT" => {
                    let from = r.id("edge source id")?;
                    let to = r.id("edge target id")?;
                    let measured = pose(r, "edge")?;
                    let info = r.information(6)?;
                    if from == to {
                        return Err(Error::G2o { line, message: format!("edge from vertex {from} to itself") });
                    }
                    let information = Matrix6::from_fn(|i, j| info[(FROM_G2O[i], FROM_G2O[j])]);
                    g.edges.push(Edge3 { from, to, measured, information });
                }
                other => {
                    return Err(Error::G2o {
                        line,
                        message: format!(
                            "unsupported record '{other}' (this reader takes VERTEX_SE3:QUAT and EDGE_SE3:QUAT)"
                        ),
                    });
                }
            }
            Ok(())
        })?;
        check_edges(g.edges.iter().map(|e| (e.from, e.to)), &seen, "VERTEX_SE3:QUAT")?;
        Ok(g)
    }

    /// Reads a g2o file.
    pub fn read(path: impl AsRef<Path>) -> Result<PoseGraph3, Error> {
        PoseGraph3::parse(&read_text(path.as_ref())?)
    }

    /// The factor graph: one between factor per edge, plus (if `anchor_sigma` is given) a prior
    /// fixing the first vertex at its initial pose with that standard deviation in every component.
    pub fn factor_graph(&self, anchor_sigma: Option<f64>) -> Result<FactorGraph, Error> {
        let edges = self
            .edges
            .iter()
            .map(|e| (e.from, e.to, e.measured, DMatrix::from_column_slice(6, 6, e.information.as_slice())));
        graph_of(&self.vertices, edges, anchor_sigma)
    }

    /// The initial estimate: every vertex under [`vertex_key`].
    pub fn initial_values(&self) -> Result<Values, Error> {
        values_of(&self.vertices)
    }

    /// g2o text of this graph with vertex poses taken from `values` (those missing keep theirs).
    pub fn to_g2o(&self, values: &Values) -> String {
        let mut s = String::new();
        let write_pose = |s: &mut String, p: &Pose3| {
            let t = p.translation();
            let q = p.rotation().quaternion().into_inner();
            let _ = write!(s, "{} {} {} {} {} {} {}", t.x, t.y, t.z, q.i, q.j, q.k, q.w);
        };
        for (id, p) in &self.vertices {
            let q = values.get::<Pose3>(vertex_key(*id)).copied().unwrap_or(*p);
            let _ = write!(s, "VERTEX_SE3:QUAT {id} ");
            write_pose(&mut s, &q);
            s.push('\n');
        }
        for e in &self.edges {
            let _ = write!(s, "EDGE_SE3:QUAT {} {} ", e.from, e.to);
            write_pose(&mut s, &e.measured);
            // back to g2o's order (the permutation is an involution)
            for (k, &r) in FROM_G2O.iter().enumerate() {
                for &c in &FROM_G2O[k..] {
                    let _ = write!(s, " {}", e.information[(r, c)]);
                }
            }
            s.push('\n');
        }
        s
    }

    /// Writes [`to_g2o`](PoseGraph3::to_g2o) to a file.
    pub fn write(&self, path: impl AsRef<Path>, values: &Values) -> Result<(), Error> {
        write_text(path.as_ref(), &self.to_g2o(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EDGE: &str = "EDGE_SE3:QUAT 0 1 1 2 3 0.1 0.2 0.3 0.9 \
        1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21\n";

    #[test]
    fn information_is_permuted_to_rotation_first_and_back() {
        let text = format!("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 2 3 0 0 0 1\n{EDGE}");
        let g = PoseGraph3::parse(&text).unwrap();
        let i = &g.edges[0].information;
        // g2o (row, col) → tangent: I_g2o(x,x) = 1 is (vx,vx) = (3,3); I_g2o(qx,qx) = 16 is (0,0);
        // I_g2o(x,qx) = 4 couples vx and ωx
        assert_eq!((i[(3, 3)], i[(0, 0)], i[(3, 0)], i[(0, 3)]), (1.0, 16.0, 4.0, 4.0));
        assert_eq!((i[(5, 5)], i[(2, 2)]), (12.0, 21.0));
        let again = PoseGraph3::parse(&g.to_g2o(&g.initial_values().unwrap())).unwrap();
        assert_eq!(again, g);
        // the quaternion was normalised
        let q = g.edges[0].measured.rotation().quaternion().into_inner();
        assert!((q.norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("VERTEX_SE3:QUAT 0 0 0 0 0 0 0\n", "g2o line 1: missing vertex qw"),
            (
                "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n",
                "g2o line 1: vertex rotation: the norm of quaternion (0, 0, 0, 0) = 0 is outside the allowed range [1e-6, ∞)",
            ),
            (
                "VERTEX_SE2 0 0 0 0\n",
                "g2o line 1: unsupported record 'VERTEX_SE2' (this reader takes VERTEX_SE3:QUAT and EDGE_SE3:QUAT)",
            ),
            ("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1 9\n", "g2o line 1: unexpected extra field '9'"),
        ];
        for (text, msg) in cases {
            assert_eq!(PoseGraph3::parse(text).unwrap_err().to_string(), msg);
        }
        let dangling = PoseGraph3::parse(&format!("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n{EDGE}")).unwrap_err();
        assert!(dangling.to_string().contains("vertex 1, which has no VERTEX_SE3:QUAT"), "{dangling}");
    }
}
