//! Reading and writing pose graphs in the g2o text format: SE(2) ([`PoseGraph2`]: `VERTEX_SE2`,
//! `EDGE_SE2`) and SE(3) ([`PoseGraph3`]: `VERTEX_SE3:QUAT`, `EDGE_SE3:QUAT`).
//!
//! An edge is a [`BetweenFactor`] from `x_i` to `x_j` whose noise is the
//! edge's information matrix (upper triangle, row by row, in the file). [`PoseGraph::read`] takes a
//! file of either kind and tells which it is from its records.
//!
//! ```
//! use factorgraph::g2o::PoseGraph;
//! let text = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n\
//!             EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n";
//! let PoseGraph::Spatial(g) = PoseGraph::parse(text)? else { panic!("a 3-D graph") };
//! assert_eq!((g.vertices.len(), g.edges.len()), (2, 1));
//! # Ok::<(), factorgraph::Error>(())
//! ```

use std::path::Path;

use nalgebra::DMatrix;

use crate::{BetweenFactor, Error, FactorGraph, Key, LieGroup, NoiseModel, PriorFactor, Values, Variable, X};

mod se2;
mod se3;

pub use se2::{Edge2, PoseGraph2};
pub use se3::{Edge3, PoseGraph3};

/// The key of g2o vertex `id`: `x{id}`.
pub fn vertex_key(id: u64) -> Key {
    X(id)
}

/// The largest vertex id: keys hold an index of 56 bits beside their symbol (see [`Key`]), so a
/// larger id would alias a smaller one.
pub const MAX_VERTEX_ID: u64 = (1 << 56) - 1;

/// A pose graph of either dimension, as found in a file.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseGraph {
    /// `VERTEX_SE2` / `EDGE_SE2` records.
    Planar(PoseGraph2),
    /// `VERTEX_SE3:QUAT` / `EDGE_SE3:QUAT` records.
    Spatial(PoseGraph3),
}

impl PoseGraph {
    /// Parses g2o text of either kind; the first record decides which (a file that mixes them is
    /// an error naming the first line of the other kind).
    pub fn parse(text: &str) -> Result<PoseGraph, Error> {
        let spatial = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .is_some_and(|l| l.starts_with("VERTEX_SE3") || l.starts_with("EDGE_SE3"));
        if spatial {
            PoseGraph3::parse(text).map(PoseGraph::Spatial)
        } else {
            PoseGraph2::parse(text).map(PoseGraph::Planar)
        }
    }

    /// Reads a g2o file of either kind.
    pub fn read(path: impl AsRef<Path>) -> Result<PoseGraph, Error> {
        PoseGraph::parse(&read_text(path.as_ref())?)
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        match self {
            PoseGraph::Planar(g) => g.vertices.len(),
            PoseGraph::Spatial(g) => g.vertices.len(),
        }
    }

    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        match self {
            PoseGraph::Planar(g) => g.edges.len(),
            PoseGraph::Spatial(g) => g.edges.len(),
        }
    }

    /// What the reader noticed but could read anyway.
    pub fn warnings(&self) -> &[String] {
        match self {
            PoseGraph::Planar(g) => &g.warnings,
            PoseGraph::Spatial(g) => &g.warnings,
        }
    }

    /// The factor graph (see [`PoseGraph2::factor_graph`], [`PoseGraph3::factor_graph`]).
    pub fn factor_graph(&self, anchor_sigma: Option<f64>) -> Result<FactorGraph, Error> {
        match self {
            PoseGraph::Planar(g) => g.factor_graph(anchor_sigma),
            PoseGraph::Spatial(g) => g.factor_graph(anchor_sigma),
        }
    }

    /// The file's poses as the initial estimate.
    pub fn initial_values(&self) -> Result<Values, Error> {
        match self {
            PoseGraph::Planar(g) => g.initial_values(),
            PoseGraph::Spatial(g) => g.initial_values(),
        }
    }

    /// g2o text of this graph with vertex poses taken from `values`.
    pub fn to_g2o(&self, values: &Values) -> String {
        match self {
            PoseGraph::Planar(g) => g.to_g2o(values),
            PoseGraph::Spatial(g) => g.to_g2o(values),
        }
    }

    /// Writes [`to_g2o`](PoseGraph::to_g2o) to a file.
    pub fn write(&self, path: impl AsRef<Path>, values: &Values) -> Result<(), Error> {
        write_text(path.as_ref(), &self.to_g2o(values))
    }
}

/// One record of a g2o file: its line number, tag and remaining fields.
pub(crate) struct Record<'a> {
    pub line: usize,
    pub tag: &'a str,
    fields: std::str::SplitWhitespace<'a>,
}

impl Record<'_> {
    /// The next field as a finite number.
    pub fn number(&mut self, what: &str) -> Result<f64, Error> {
        let line = self.line;
        let t = self.fields.next().ok_or_else(|| Error::G2o { line, message: format!("missing {what}") })?;
        let v: f64 = t.parse().map_err(|_| Error::G2o { line, message: format!("{what} '{t}' is not a number") })?;
        if !v.is_finite() {
            return Err(Error::G2o { line, message: format!("{what} '{t}' is not finite") });
        }
        Ok(v)
    }

    /// The next field as a vertex id in `0 ..= MAX_VERTEX_ID`.
    pub fn id(&mut self, what: &str) -> Result<u64, Error> {
        let line = self.line;
        let t = self.fields.next().ok_or_else(|| Error::G2o { line, message: format!("missing {what}") })?;
        let id: u64 =
            t.parse().map_err(|_| Error::G2o { line, message: format!("{what} '{t}' is not a vertex id") })?;
        if id > MAX_VERTEX_ID {
            return Err(Error::G2o {
                line,
                message: format!("{what} {id} is too large: vertex ids are 0 to {MAX_VERTEX_ID} (2^56 - 1)"),
            });
        }
        Ok(id)
    }

    /// The upper triangle of an `n × n` information matrix, row by row, as a symmetric matrix.
    pub fn information(&mut self, n: usize) -> Result<nalgebra::DMatrix<f64>, Error> {
        let mut m = nalgebra::DMatrix::zeros(n, n);
        let mut k = 0;
        for r in 0..n {
            for c in r..n {
                k += 1;
                let v = self.number(&format!("information entry {k}"))?;
                m[(r, c)] = v;
                m[(c, r)] = v;
            }
        }
        Ok(m)
    }

    fn finish(mut self) -> Result<(), Error> {
        match self.fields.next() {
            Some(extra) => Err(Error::G2o { line: self.line, message: format!("unexpected extra field '{extra}'") }),
            None => Ok(()),
        }
    }
}

/// Calls `each` on every record of `text` (blank lines and `#` comments skipped), checks that it
/// read all fields, and returns the reader's warnings.
pub(crate) fn for_each_record(
    text: &str,
    mut each: impl FnMut(&mut Record<'_>) -> Result<(), Error>,
) -> Result<Vec<String>, Error> {
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let mut fields = l.split_whitespace();
        let Some(tag) = fields.next() else { continue };
        let mut record = Record { line: i + 1, tag, fields };
        each(&mut record)?;
        record.finish()?;
    }
    let mut warnings = Vec::new();
    if !text.is_empty() && !text.ends_with('\n') {
        let last = text.lines().count();
        warnings.push(format!("line {last} has no line end: the file may have been cut short"));
    }
    Ok(warnings)
}

/// Checks that every edge's vertices were defined; `record` names the vertex record type.
pub(crate) fn check_edges(
    ends: impl Iterator<Item = (u64, u64)>,
    seen: &std::collections::HashSet<u64>,
    record: &str,
) -> Result<(), Error> {
    for (i, (from, to)) in ends.enumerate() {
        for id in [from, to] {
            if !seen.contains(&id) {
                return Err(Error::G2o {
                    line: 0,
                    message: format!("edge {} refers to vertex {id}, which has no {record}", i + 1),
                });
            }
        }
    }
    Ok(())
}

/// The factor graph of a pose graph of either dimension: a between factor per edge
/// `(from, to, measured, information)`, plus (if `anchor_sigma` is given) a prior fixing the first
/// vertex at its pose with that standard deviation in every component.
pub(crate) fn graph_of<T: LieGroup + Copy>(
    vertices: &[(u64, T)],
    edges: impl Iterator<Item = (u64, u64, T, DMatrix<f64>)>,
    anchor_sigma: Option<f64>,
) -> Result<FactorGraph, Error> {
    let mut graph = FactorGraph::new();
    if let (Some(s), Some((id, pose))) = (anchor_sigma, vertices.first()) {
        graph.add(PriorFactor::new(vertex_key(*id), *pose, NoiseModel::isotropic(pose.dim(), s)?)?)?;
    }
    for (i, (from, to, measured, info)) in edges.enumerate() {
        let noise = NoiseModel::from_information(info)
            .map_err(|err| Error::G2o { line: 0, message: format!("edge {} ({from} → {to}): {err}", i + 1) })?;
        graph.add(BetweenFactor::new(vertex_key(from), vertex_key(to), measured, noise)?)?;
    }
    Ok(graph)
}

/// Every vertex under [`vertex_key`].
pub(crate) fn values_of<T: crate::Variable + Copy>(vertices: &[(u64, T)]) -> Result<Values, Error> {
    let mut v = Values::new();
    for (id, p) in vertices {
        v.insert(vertex_key(*id), *p)?;
    }
    Ok(v)
}

pub(crate) fn read_text(p: &Path) -> Result<String, Error> {
    std::fs::read_to_string(p).map_err(|e| Error::Io { path: p.display().to_string(), message: e.to_string() })
}

pub(crate) fn write_text(p: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(p, text).map_err(|e| Error::Io { path: p.display().to_string(), message: e.to_string() })
}
