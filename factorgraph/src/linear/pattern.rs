//! The sparsity pattern of the normal equations and the scatter of factor blocks into it.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;

use super::Ordering;
use crate::{Error, Factor};

/// The lower-triangular sparsity pattern of `H = AᵀA` for one graph structure, with, for every factor,
/// where each of its Jacobian block products lands.
#[derive(Debug, Clone)]
pub struct HessianPattern {
    /// For each factor, every lower-triangle entry of `H` it touches: (Jacobian column, Jacobian
    /// column, position in the values of `H`), flattened (`entry_start[f]..entry_start[f + 1]`).
    pub(super) entries: Vec<(u32, u32, usize)>,
    pub(super) entry_start: Vec<usize>,
    /// For each factor, the position in `g` of each Jacobian column, flattened (`factor_col_start`).
    pub(super) gpos: Vec<usize>,
    pub(super) factor_col_start: Vec<usize>,
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    /// Block-level neighbours `(rows > col)` of each block column, for the block AMD.
    pub(super) block_col_ptr: Vec<usize>,
    pub(super) block_row_idx: Vec<usize>,
    pub(super) max_rows: usize,
    pub(super) max_cols: usize,
}

/// Which block variables each factor touches, and the block structure of `H` below the diagonal.
struct Incidence {
    /// Each factor's variables (positions in the ordering), flattened (`start[f]..start[f + 1]`).
    vars: Vec<u32>,
    start: Vec<usize>,
    /// Each factor's Jacobian columns.
    cols: Vec<usize>,
    /// Block rows below the diagonal of each block column, sorted.
    neighbours: Vec<Vec<u32>>,
    max_rows: usize,
    max_cols: usize,
}

impl Incidence {
    fn of(factors: &[Box<dyn Factor>], ordering: &Ordering) -> Result<Incidence, Error> {
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); ordering.len()];
        // capacities up front: the pattern is rebuilt for every new graph (a fresh plan)
        let mut vars = Vec::with_capacity(factors.iter().map(|f| f.keys().len()).sum());
        let mut start = Vec::with_capacity(factors.len() + 1);
        start.push(0);
        let mut cols_of = Vec::with_capacity(factors.len());
        let (mut max_rows, mut max_cols) = (0, 0);
        for f in factors {
            let mut cols = 0;
            for &k in f.keys() {
                let p = ordering.position(k).ok_or(Error::MissingKey(k))?;
                vars.push(p as u32);
                cols += ordering.dim_at(p);
            }
            let fv = &vars[start[start.len() - 1]..];
            for (i, &a) in fv.iter().enumerate() {
                for &b in &fv[i + 1..] {
                    let (row, col) = if a > b { (a, b) } else { (b, a) };
                    neighbours[col as usize].push(row);
                }
            }
            start.push(vars.len());
            cols_of.push(cols);
            max_rows = max_rows.max(f.residual_dim());
            max_cols = max_cols.max(cols);
        }
        for n in &mut neighbours {
            n.sort_unstable();
            n.dedup();
        }
        Ok(Incidence { vars, start, cols: cols_of, neighbours, max_rows, max_cols })
    }

    fn factor(&self, f: usize) -> &[u32] {
        &self.vars[self.start[f]..self.start[f + 1]]
    }

    /// For each pair of a factor's variables, the row offset of their block inside its block
    /// column (past the diagonal block), flattened per factor (`(offsets, start)`).
    fn pair_offsets(&self, ordering: &Ordering) -> Result<(Vec<usize>, Vec<usize>), Error> {
        // row offsets of each neighbour block inside its block column
        let acc: Vec<Vec<usize>> = self
            .neighbours
            .iter()
            .map(|n| {
                let mut s = 0;
                n.iter()
                    .map(|&r| {
                        let o = s;
                        s += ordering.dim_at(r as usize);
                        o
                    })
                    .collect()
            })
            .collect();
        let pairs: usize = self.start.windows(2).map(|w| (w[1] - w[0]) * (w[1] - w[0]).saturating_sub(1) / 2).sum();
        let mut pair_acc = Vec::with_capacity(pairs);
        let mut pair_start = Vec::with_capacity(self.cols.len() + 1);
        pair_start.push(0);
        for f in 0..self.cols.len() {
            let vars = self.factor(f);
            for (i, &a) in vars.iter().enumerate() {
                for &b in &vars[i + 1..] {
                    let (row, col) = if a > b { (a, b) } else { (b, a) };
                    let n = &self.neighbours[col as usize];
                    let pos = n.binary_search(&row).map_err(|_| Error::InvalidProblem("internal: pattern".into()))?;
                    pair_acc.push(acc[col as usize][pos]);
                }
            }
            pair_start.push(pair_acc.len());
        }
        Ok((pair_acc, pair_start))
    }

    /// The scalar lower-triangle pattern of `H` in compressed columns: `(col_ptr, row_idx)`.
    fn lower(&self, ordering: &Ordering) -> (Vec<usize>, Vec<usize>) {
        let n = ordering.total_dim();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let lower: usize = self
            .neighbours
            .iter()
            .enumerate()
            .map(|(j, nb)| {
                let d = ordering.dim_at(j);
                d * (d + 1) / 2 + d * nb.iter().map(|&r| ordering.dim_at(r as usize)).sum::<usize>()
            })
            .sum();
        let mut row_idx = Vec::with_capacity(lower);
        col_ptr.push(0);
        for (j, nb) in self.neighbours.iter().enumerate() {
            let (oj, dj) = (ordering.offset_at(j), ordering.dim_at(j));
            for c in 0..dj {
                row_idx.extend(oj + c..oj + dj);
                for &r in nb {
                    let (or, dr) = (ordering.offset_at(r as usize), ordering.dim_at(r as usize));
                    row_idx.extend(or..or + dr);
                }
                col_ptr.push(row_idx.len());
            }
        }
        (col_ptr, row_idx)
    }

    /// The block upper triangle (faer's AMD reads it: block column `j` lists rows `i ≤ j`):
    /// `(block_col_ptr, block_row_idx)`.
    fn block_upper(&self) -> (Vec<usize>, Vec<usize>) {
        let mut upper: Vec<Vec<usize>> = (0..self.neighbours.len()).map(|j| vec![j]).collect();
        for (c, nb) in self.neighbours.iter().enumerate() {
            for &r in nb {
                upper[r as usize].push(c);
            }
        }
        let mut block_col_ptr = vec![0];
        let mut block_row_idx = Vec::new();
        for mut u in upper {
            u.sort_unstable();
            block_row_idx.extend(u);
            block_col_ptr.push(block_row_idx.len());
        }
        (block_col_ptr, block_row_idx)
    }
}

/// Where each factor's Jacobian products land, and where its Jacobian columns are in `g`.
struct Scatter {
    entries: Vec<(u32, u32, usize)>,
    entry_start: Vec<usize>,
    gpos: Vec<usize>,
    factor_col_start: Vec<usize>,
}

impl Scatter {
    /// Block (row var, col var) entry (r, c) is at `col_ptr[o_col + c] + (d_col − c) + acc + r`
    /// (past the diagonal block's lower part); diagonal entries (r ≥ c) at `col_ptr[o + c] + r − c`.
    fn of(
        inc: &Incidence,
        ordering: &Ordering,
        col_ptr: &[usize],
        (pair_acc, pair_start): (&[usize], &[usize]),
    ) -> Scatter {
        let nf = inc.cols.len();
        let mut entries = Vec::with_capacity(inc.cols.iter().map(|c| c * (c + 1) / 2).sum());
        let mut entry_start = Vec::with_capacity(nf + 1);
        entry_start.push(0);
        let mut gpos = Vec::with_capacity(inc.cols.iter().sum());
        let mut factor_col_start = Vec::with_capacity(nf + 1);
        factor_col_start.push(0);
        for f in 0..nf {
            let vars = inc.factor(f);
            let pairs = &pair_acc[pair_start[f]..pair_start[f + 1]];
            let mut pair = 0;
            let mut ca = 0;
            for (i, &va) in vars.iter().enumerate() {
                let (oa, da) = (ordering.offset_at(va as usize), ordering.dim_at(va as usize));
                gpos.extend(oa..oa + da);
                for c in 0..da {
                    for r in c..da {
                        entries.push(((ca + r) as u32, (ca + c) as u32, col_ptr[oa + c] + r - c));
                    }
                }
                let mut cb = ca + da;
                for &vb in &vars[i + 1..] {
                    let db = ordering.dim_at(vb as usize);
                    let acc = pairs[pair];
                    pair += 1;
                    let (cr, dr, vc, cc, dc) = if vb > va { (cb, db, va, ca, da) } else { (ca, da, vb, cb, db) };
                    let oc = ordering.offset_at(vc as usize);
                    for c in 0..dc {
                        let base = col_ptr[oc + c] + (dc - c) + acc;
                        for r in 0..dr {
                            entries.push(((cr + r) as u32, (cc + c) as u32, base + r));
                        }
                    }
                    cb += db;
                }
                ca += da;
            }
            entry_start.push(entries.len());
            factor_col_start.push(gpos.len());
        }
        Scatter { entries, entry_start, gpos, factor_col_start }
    }
}

impl HessianPattern {
    /// The pattern of a set of factors under an ordering.
    pub fn new(factors: &[Box<dyn Factor>], ordering: &Ordering) -> Result<HessianPattern, Error> {
        let inc = Incidence::of(factors, ordering)?;
        let (pair_acc, pair_start) = inc.pair_offsets(ordering)?;
        let (col_ptr, row_idx) = inc.lower(ordering);
        let scatter = Scatter::of(&inc, ordering, &col_ptr, (&pair_acc, &pair_start));
        let (block_col_ptr, block_row_idx) = inc.block_upper();
        Ok(HessianPattern {
            entries: scatter.entries,
            entry_start: scatter.entry_start,
            gpos: scatter.gpos,
            factor_col_start: scatter.factor_col_start,
            col_ptr,
            row_idx,
            block_col_ptr,
            block_row_idx,
            max_rows: inc.max_rows,
            max_cols: inc.max_cols,
        })
    }

    /// Scalar dimension.
    pub fn dim(&self) -> usize {
        self.col_ptr.len() - 1
    }
    /// The largest distance of a stored entry below the diagonal (0 for a diagonal pattern).
    pub fn bandwidth(&self) -> usize {
        (0..self.dim())
            .map(|c| self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]].iter().max().map_or(0, |&r| r - c))
            .max()
            .unwrap_or(0)
    }
    /// Number of stored (lower-triangle) entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// Column pointers of the lower triangle (CSC).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices of the lower triangle (CSC, sorted per column, diagonal first).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// `y = H x` for the symmetric `H` whose lower triangle `values` holds in this pattern.
    ///
    /// ```
    /// use factorgraph::{FactorGraph, NoiseModel, PriorFactor, Values, X};
    /// use factorgraph::linear::{HessianPattern, Ordering};
    /// use nalgebra::Vector2;
    /// let mut g = FactorGraph::new();
    /// g.add(PriorFactor::new(X(0), Vector2::zeros(), NoiseModel::unit(2))?)?;
    /// let mut v = Values::new();
    /// v.insert(X(0), Vector2::zeros())?;
    /// let ordering = Ordering::from_keys(&g.keys(), &v)?;
    /// let pattern = HessianPattern::new(g.factors(), &ordering)?;
    /// let h = [2.0, 1.0, 3.0]; // lower triangle of [[2, 1], [1, 3]], column by column
    /// let mut y = [0.0; 2];
    /// pattern.symmetric_product(&h, &[1.0, 1.0], &mut y);
    /// assert_eq!(y, [3.0, 4.0]);
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn symmetric_product(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.dim() {
            let (mut acc, xc) = (0.0, x[c]);
            let span = self.col_ptr[c]..self.col_ptr[c + 1];
            for (&r, &v) in self.row_idx[span.clone()].iter().zip(&values[span]) {
                y[r] += v * xc;
                if r != c {
                    acc += v * x[r];
                }
            }
            y[c] += acc;
        }
    }
    /// Largest residual dimension and Jacobian width of any factor (scratch sizes).
    pub fn max_factor_shape(&self) -> (usize, usize) {
        (self.max_rows, self.max_cols)
    }

    /// Adds one factor's whitened `Jᵀ J` and `Jᵀ e` into `h` (lower values) and `g`.
    /// `jac` is column-major with `m` rows, blocks in the factor's key order.
    pub(crate) fn scatter(&self, f: usize, m: usize, e: &[f64], jac: &[f64], h: &mut [f64], g: &mut [f64]) {
        self.scatter_gradient(f, m, e, jac, g);
        self.scatter_hessian(f, m, jac, h);
    }

    /// Adds one factor's whitened `Jᵀ e` into `g` (see [`scatter`](HessianPattern::scatter)).
    pub(crate) fn scatter_gradient(&self, f: usize, m: usize, e: &[f64], jac: &[f64], g: &mut [f64]) {
        let cols = &self.gpos[self.factor_col_start[f]..self.factor_col_start[f + 1]];
        if m == 1 {
            // one error row (obstacle factors): a plain product
            for (c, &p) in cols.iter().enumerate() {
                g[p] += jac[c] * e[0];
            }
            return;
        }
        for (c, &p) in cols.iter().enumerate() {
            g[p] += dot(&jac[c * m..(c + 1) * m], e);
        }
    }

    /// Adds one factor's whitened `Jᵀ J` into `h` (see [`scatter`](HessianPattern::scatter)).
    pub(crate) fn scatter_hessian(&self, f: usize, m: usize, jac: &[f64], h: &mut [f64]) {
        let entries = &self.entries[self.entry_start[f]..self.entry_start[f + 1]];
        if m == 1 {
            for &(a, b, p) in entries {
                h[p] += jac[a as usize] * jac[b as usize];
            }
            return;
        }
        // the common residual sizes get dot products of a fixed length, which unroll
        match m {
            2 => scatter_fixed::<2>(entries, jac, h),
            3 => scatter_fixed::<3>(entries, jac, h),
            4 => scatter_fixed::<4>(entries, jac, h),
            6 => scatter_fixed::<6>(entries, jac, h),
            _ => {
                let col = |c: usize| &jac[c * m..(c + 1) * m];
                for &(a, b, p) in entries {
                    h[p] += dot(col(a as usize), col(b as usize));
                }
            }
        }
    }

    /// A fill-reducing permutation of the scalar columns: AMD on the variable graph, each variable's
    /// columns kept together (so supernodes follow variables).
    pub(super) fn block_amd(&self, ordering: &Ordering) -> Result<(Vec<usize>, Vec<usize>), Error> {
        let nv = ordering.len();
        let mut bperm = vec![0usize; nv];
        let mut bperm_inv = vec![0usize; nv];
        let sym = SymbolicSparseColMatRef::new_checked(nv, nv, &self.block_col_ptr, None, &self.block_row_idx);
        let req = faer::sparse::linalg::amd::order_scratch::<usize>(nv, self.block_row_idx.len());
        let mut mem = MemBuffer::try_new(req).map_err(|_| Error::InvalidProblem("out of memory for AMD".into()))?;
        faer::sparse::linalg::amd::order(&mut bperm, &mut bperm_inv, sym, Default::default(), MemStack::new(&mut mem))
            .map_err(|e| Error::InvalidProblem(format!("AMD ordering failed: {e:?}")))?;
        let n = ordering.total_dim();
        let mut perm = Vec::with_capacity(n);
        for &b in &bperm {
            let (o, d) = (ordering.offset_at(b), ordering.dim_at(b));
            perm.extend(o..o + d);
        }
        let mut inv = vec![0; n];
        for (i, &p) in perm.iter().enumerate() {
            inv[p] = i;
        }
        Ok((perm, inv))
    }
}

/// [`HessianPattern::scatter_hessian`] for residuals of `M` rows.
#[inline(always)]
fn scatter_fixed<const M: usize>(entries: &[(u32, u32, usize)], jac: &[f64], h: &mut [f64]) {
    let cols: &[[f64; M]] = jac.as_chunks::<M>().0;
    for &(a, b, p) in entries {
        let (x, y) = (&cols[a as usize], &cols[b as usize]);
        let mut s = 0.0;
        for k in 0..M {
            s += x[k] * y[k];
        }
        h[p] += s;
    }
}

/// `aᵀ b` with four independent partial sums: a single running sum is a chain of dependent additions
/// (latency-bound), and the normal equations are mostly these short dot products.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len(), "dot of unequal lengths");
    let mut s = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}
