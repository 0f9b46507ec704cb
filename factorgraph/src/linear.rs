//! Linearisation and the sparse linear solver.
//!
//! The whitened Jacobian `A` and right-hand side `b` of a graph are never stored: each factor's
//! blocks are scattered straight into the lower triangle of the normal equations `H = AᵀA`,
//! `g = Aᵀb`, whose sparsity pattern ([`HessianPattern`]) depends only on the graph's structure.
//! The pattern, the fill-reducing ordering (AMD on the variable graph, expanded to scalars) and
//! faer's symbolic Cholesky are computed once per structure and reused for every iteration; each
//! numeric factorisation and solve then works in preallocated buffers. A system whose rows all stay
//! near the diagonal in the variables' own order (a trajectory's chain of states) is factorised in
//! that envelope instead ([`SparseCholesky`]).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use crate::key::KeyMap;
use crate::{Error, Factor, Key, Values};

/// The order of the variables in the linear system: each key's column offset and dimension.
///
/// ```
/// use factorgraph::{linear::Ordering, Values, X};
/// use nalgebra::Vector2;
/// let mut v = Values::new();
/// v.insert(X(1), Vector2::new(0.0, 0.0))?;
/// v.insert(X(0), Vector2::new(0.0, 0.0))?;
/// let o = Ordering::from_keys(&[X(0), X(1)], &v)?;
/// assert_eq!(o.offset(X(1)), Some(2));
/// assert_eq!(o.total_dim(), 4);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Ordering {
    keys: Vec<Key>,
    offsets: Vec<usize>,
    dims: Vec<usize>,
    index: KeyMap<usize>,
    total: usize,
}

impl Ordering {
    /// The given keys in the given order, with dimensions from `values`.
    pub fn from_keys(keys: &[Key], values: &Values) -> Result<Ordering, Error> {
        let mut index = KeyMap::default();
        let (mut offsets, mut dims) = (Vec::with_capacity(keys.len()), Vec::with_capacity(keys.len()));
        let mut total = 0;
        for (i, &k) in keys.iter().enumerate() {
            let d = values.dim(k)?;
            if index.insert(k, i).is_some() {
                return Err(Error::RepeatedKey(k));
            }
            offsets.push(total);
            dims.push(d);
            total += d;
        }
        Ok(Ordering { keys: keys.to_vec(), offsets, dims, index, total })
    }
    /// Number of variables.
    pub fn len(&self) -> usize {
        self.keys.len()
    }
    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
    /// The keys in order.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Position of `key`.
    pub fn position(&self, key: Key) -> Option<usize> {
        self.index.get(&key).copied()
    }
    /// Scalar offset of `key`.
    pub fn offset(&self, key: Key) -> Option<usize> {
        self.position(key).map(|i| self.offsets[i])
    }
    /// Tangent dimension of the variable at position `i`.
    pub fn dim_at(&self, i: usize) -> usize {
        self.dims[i]
    }
    /// Scalar offset of the variable at position `i`.
    pub fn offset_at(&self, i: usize) -> usize {
        self.offsets[i]
    }
    /// Total scalar dimension.
    pub fn total_dim(&self) -> usize {
        self.total
    }
    /// The key owning scalar column `col`.
    pub fn key_of_column(&self, col: usize) -> Option<Key> {
        let i = self.offsets.partition_point(|&o| o <= col);
        (i > 0 && col < self.total).then(|| self.keys[i - 1])
    }
}

/// The lower-triangular sparsity pattern of `H = AᵀA` for one graph structure, with, for every factor,
/// where each of its Jacobian block products lands.
#[derive(Debug, Clone)]
pub struct HessianPattern {
    /// For each factor, every lower-triangle entry of `H` it touches: (Jacobian column, Jacobian
    /// column, position in the values of `H`), flattened (`entry_start[f]..entry_start[f + 1]`).
    entries: Vec<(u32, u32, usize)>,
    entry_start: Vec<usize>,
    /// For each factor, the position in `g` of each Jacobian column, flattened (`factor_col_start`).
    gpos: Vec<usize>,
    factor_col_start: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Block-level neighbours `(rows > col)` of each block column, for the block AMD.
    block_col_ptr: Vec<usize>,
    block_row_idx: Vec<usize>,
    max_rows: usize,
    max_cols: usize,
}

impl HessianPattern {
    /// The pattern of a set of factors under an ordering.
    pub fn new(factors: &[Box<dyn Factor>], ordering: &Ordering) -> Result<HessianPattern, Error> {
        let nv = ordering.len();
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); nv];
        // capacities up front: the pattern is rebuilt for every new graph (a fresh plan)
        let mut factor_vars = Vec::with_capacity(factors.iter().map(|f| f.keys().len()).sum());
        let mut factor_start = Vec::with_capacity(factors.len() + 1);
        factor_start.push(0);
        let mut factor_cols = Vec::with_capacity(factors.len());
        let (mut max_rows, mut max_cols) = (0, 0);
        for f in factors {
            let mut cols = 0;
            for &k in f.keys() {
                let p = ordering.position(k).ok_or(Error::MissingKey(k))?;
                factor_vars.push(p as u32);
                cols += ordering.dim_at(p);
            }
            let vars = &factor_vars[factor_start[factor_start.len() - 1]..];
            for (i, &a) in vars.iter().enumerate() {
                for &b in &vars[i + 1..] {
                    let (row, col) = if a > b { (a, b) } else { (b, a) };
                    neighbours[col as usize].push(row);
                }
            }
            factor_start.push(factor_vars.len());
            factor_cols.push(cols);
            max_rows = max_rows.max(f.residual_dim());
            max_cols = max_cols.max(cols);
        }
        for n in &mut neighbours {
            n.sort_unstable();
            n.dedup();
        }
        // Row offsets of each neighbour block inside its block column (past the diagonal block).
        let acc: Vec<Vec<usize>> = neighbours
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
        let pairs: usize = factor_start.windows(2).map(|w| (w[1] - w[0]) * (w[1] - w[0]).saturating_sub(1) / 2).sum();
        let mut pair_acc = Vec::with_capacity(pairs);
        let mut pair_start = Vec::with_capacity(factors.len() + 1);
        pair_start.push(0);
        for f in 0..factors.len() {
            let vars = &factor_vars[factor_start[f]..factor_start[f + 1]];
            for (i, &a) in vars.iter().enumerate() {
                for &b in &vars[i + 1..] {
                    let (row, col) = if a > b { (a, b) } else { (b, a) };
                    let n = &neighbours[col as usize];
                    let pos = n.binary_search(&row).map_err(|_| Error::InvalidProblem("internal: pattern".into()))?;
                    pair_acc.push(acc[col as usize][pos]);
                }
            }
            pair_start.push(pair_acc.len());
        }
        let n = ordering.total_dim();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let lower: usize = neighbours
            .iter()
            .enumerate()
            .map(|(j, nb)| {
                let d = ordering.dim_at(j);
                d * (d + 1) / 2 + d * nb.iter().map(|&r| ordering.dim_at(r as usize)).sum::<usize>()
            })
            .sum();
        let mut row_idx = Vec::with_capacity(lower);
        col_ptr.push(0);
        for (j, nb) in neighbours.iter().enumerate() {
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
        // Build the upper pattern (transpose of the lower neighbour lists).
        let mut upper: Vec<Vec<usize>> = (0..nv).map(|j| vec![j]).collect();
        for (c, nb) in neighbours.iter().enumerate() {
            for &r in nb {
                upper[r as usize].push(c);
            }
        }
        // Where each factor's Jacobian products land: positions of lower-triangle entries of H.
        // Block (row var, col var) entry (r, c) is at col_ptr[o_col + c] + (d_col − c) + acc + r
        // (past the diagonal block's lower part); diagonal entries (r ≥ c) at col_ptr[o + c] + r − c.
        let mut entries = Vec::with_capacity(factor_cols.iter().map(|c| c * (c + 1) / 2).sum());
        let mut entry_start = Vec::with_capacity(factors.len() + 1);
        entry_start.push(0);
        let mut gpos = Vec::with_capacity(factor_cols.iter().sum());
        let mut factor_col_start = Vec::with_capacity(factors.len() + 1);
        factor_col_start.push(0);
        for f in 0..factors.len() {
            let vars = &factor_vars[factor_start[f]..factor_start[f + 1]];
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
        // faer's AMD reads the upper triangle: block column j lists rows i ≤ j.
        let mut block_col_ptr = vec![0];
        let mut block_row_idx = Vec::new();
        for mut u in upper {
            u.sort_unstable();
            block_row_idx.extend(u);
            block_col_ptr.push(block_row_idx.len());
        }
        Ok(HessianPattern {
            entries,
            entry_start,
            gpos,
            factor_col_start,
            col_ptr,
            row_idx,
            block_col_ptr,
            block_row_idx,
            max_rows,
            max_cols,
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
        let col = |c: usize| &jac[c * m..(c + 1) * m];
        for &(a, b, p) in entries {
            h[p] += dot(col(a as usize), col(b as usize));
        }
    }

    /// A fill-reducing permutation of the scalar columns: AMD on the variable graph, each variable's
    /// columns kept together (so supernodes follow variables).
    fn block_amd(&self, ordering: &Ordering) -> Result<(Vec<usize>, Vec<usize>), Error> {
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

/// `aᵀ b` with four independent partial sums: a single running sum is a chain of dependent additions
/// (latency-bound), and the normal equations are mostly these short dot products.
fn dot(a: &[f64], b: &[f64]) -> f64 {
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

/// A sparse Cholesky `LLᵀ` of a matrix with a fixed [`HessianPattern`]: symbolic analysis once, then
/// numeric factorisations and solves without allocation.
///
/// When the variables' own order already keeps every row's entries within [`ENVELOPE_MAX_WIDTH`]
/// columns of the diagonal (the chains of trajectory optimisation: each state meets only its
/// neighbours), the factor is computed in place in that envelope, fill staying inside it: no
/// reordering and no symbolic work per factorisation, which on such small banded systems is most of
/// a general sparse factorisation's time. Bands narrower than 8 or 16 (a planar GP chain is 7) take
/// a band Cholesky with fixed-size, unrolled column updates, wider ones a row-by-row skyline
/// Cholesky. Otherwise faer's sparse Cholesky under a block AMD ordering.
///
/// ```
/// use factorgraph::linear::{HessianPattern, Ordering, SparseCholesky};
/// use factorgraph::{BetweenFactor, Factor, NoiseModel, Pose2, PriorFactor, Values, X};
/// let noise = NoiseModel::isotropic(3, 0.1)?;
/// let mut factors: Vec<Box<dyn Factor>> = vec![Box::new(PriorFactor::new(X(0), Pose2::identity(), noise.clone())?)];
/// let mut values = Values::new();
/// values.insert(X(0), Pose2::identity())?;
/// for i in 1..10 {
///     factors.push(Box::new(BetweenFactor::new(X(i - 1), X(i), Pose2::identity(), noise.clone())?));
///     values.insert(X(i), Pose2::identity())?;
/// }
/// let ordering = Ordering::from_keys(&(0..10).map(X).collect::<Vec<_>>(), &values)?;
/// let pattern = HessianPattern::new(&factors, &ordering)?;
/// assert!(SparseCholesky::analyze(&pattern, &ordering)?.is_envelope()); // a chain is banded
/// # Ok::<(), factorgraph::Error>(())
/// ```
pub struct SparseCholesky {
    method: Method,
}

/// Widest row (distance from the first entry to the diagonal, in scalar columns) that the
/// envelope factorisation takes: its cost grows with the square of the width.
pub const ENVELOPE_MAX_WIDTH: usize = 24;

enum Method {
    Band8(Band<8>),
    Band16(Band<16>),
    Envelope(Envelope),
    Faer(Box<FaerCholesky>),
}

impl Method {
    /// The band or envelope factorisation of `pattern` in its own order, if it is narrow enough.
    fn banded(pattern: &HessianPattern) -> Option<Method> {
        let b = pattern.bandwidth();
        Some(match b {
            0..8 => Method::Band8(Band::analyze(pattern)),
            8..16 => Method::Band16(Band::analyze(pattern)),
            _ => Method::Envelope(Envelope::analyze(pattern)?),
        })
    }
}

impl SparseCholesky {
    /// Symbolic analysis of `pattern`: the envelope in the given order if it is narrow, else a
    /// block AMD ordering and faer's symbolic Cholesky.
    pub fn analyze(pattern: &HessianPattern, ordering: &Ordering) -> Result<SparseCholesky, Error> {
        let method = match Method::banded(pattern) {
            Some(m) => m,
            None => Method::Faer(Box::new(FaerCholesky::analyze(pattern, ordering)?)),
        };
        Ok(SparseCholesky { method })
    }

    /// Whether a band or envelope (skyline) factorisation was chosen.
    pub fn is_envelope(&self) -> bool {
        !matches!(self.method, Method::Faer(_))
    }

    /// Number of stored entries of `L` (a measure of fill-in).
    pub fn factor_nnz(&self) -> usize {
        match &self.method {
            Method::Band8(b) => b.cols.len() * 8,
            Method::Band16(b) => b.cols.len() * 16,
            Method::Envelope(e) => e.l.len(),
            Method::Faer(f) => f.l_values.len(),
        }
    }

    /// Numeric factorisation of the matrix with `pattern` and lower values `values`. On a
    /// non-positive pivot, returns the scalar column (in the original ordering) where it failed.
    pub fn factorize(&mut self, pattern: &HessianPattern, values: &[f64]) -> Result<(), usize> {
        match &mut self.method {
            Method::Band8(b) => b.factorize(values),
            Method::Band16(b) => b.factorize(values),
            Method::Envelope(e) => e.factorize(values),
            Method::Faer(f) => f.factorize(pattern, values),
        }
    }

    /// Solves `L Lᵀ x = rhs` in place for `cols` right-hand sides (column-major, `n` rows each).
    pub fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) -> Result<(), Error> {
        match &mut self.method {
            Method::Band8(b) => {
                b.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Band16(b) => {
                b.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Envelope(e) => {
                e.solve_in_place(rhs, cols);
                Ok(())
            }
            Method::Faer(f) => f.solve_in_place(rhs, cols),
        }
    }
}

/// The band Cholesky (LAPACK's `pbtrf`, lower) for bands narrower than `W`: column `j` of `L` is
/// the fixed-size array `cols[j]`, rows `j..j + W` (zero past the band; `W` padding columns past
/// the last). Right-looking, column by column: the pivot, the column scaled by its inverse, then
/// the rank-one update of the next `W − 1` columns, all of fixed length, so the compiler unrolls
/// them and the updates are independent of each other (the row-by-row skyline factorisation is a
/// chain of dependent short dot products). Fill stays inside the band.
struct Band<const W: usize> {
    n: usize,
    /// Where each stored entry of the pattern (lower CSC) goes in `cols`, flattened.
    map: Vec<usize>,
    cols: Vec<[f64; W]>,
    /// `1 / L_jj`, so that the factorisation and the solves multiply instead of dividing.
    inv_diag: Vec<f64>,
    /// A right-hand side with `W` zeros of padding.
    x: Vec<f64>,
}

impl<const W: usize> Band<W> {
    /// For a pattern whose entries all lie less than `W` rows below the diagonal.
    fn analyze(pattern: &HessianPattern) -> Band<W> {
        let n = pattern.dim();
        let mut map = Vec::with_capacity(pattern.row_idx.len());
        for c in 0..n {
            for &r in &pattern.row_idx[pattern.col_ptr[c]..pattern.col_ptr[c + 1]] {
                debug_assert!(r - c < W, "entry outside the band");
                map.push(c * W + r - c);
            }
        }
        Band { n, map, cols: vec![[0.0; W]; n + W], inv_diag: vec![0.0; n], x: vec![0.0; n + W] }
    }

    fn factorize(&mut self, values: &[f64]) -> Result<(), usize> {
        self.cols.fill([0.0; W]);
        let flat = self.cols.as_flattened_mut();
        for (&at, &v) in self.map.iter().zip(values) {
            flat[at] = v;
        }
        for j in 0..self.n {
            let (head, tail) = self.cols.split_at_mut(j + 1);
            let col = &mut head[j];
            let d = col[0];
            if !(d > 0.0 && d.is_finite()) {
                return Err(j);
            }
            col[0] = d.sqrt();
            let inv = 1.0 / col[0];
            self.inv_diag[j] = inv;
            for l in &mut col[1..] {
                *l *= inv;
            }
            let col = *col;
            // A(j + r, j + c) −= L(j + r, j) L(j + c, j) for 1 ≤ c ≤ r < W: column j + c holds
            // row j + r at offset r − c (past the last column, padding takes the zero updates)
            let tail = &mut tail[..W - 1];
            for c in 1..W {
                let (t, lc) = (&mut tail[c - 1], col[c]);
                for r in c..W {
                    t[r - c] -= col[r] * lc;
                }
            }
        }
        Ok(())
    }

    fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) {
        let n = self.n;
        for b in rhs.chunks_exact_mut(n).take(cols) {
            let x = &mut self.x;
            x[..n].copy_from_slice(b);
            // L y = b column by column, then Lᵀ x = y (column j of L is row j of Lᵀ)
            for j in 0..n {
                let xj = x[j] * self.inv_diag[j];
                x[j] = xj;
                let (col, next) = (&self.cols[j], &mut x[j + 1..j + W]);
                for r in 1..W {
                    next[r - 1] -= col[r] * xj;
                }
            }
            for j in (0..n).rev() {
                let (col, next) = (&self.cols[j], &x[j + 1..j + W]);
                let s: f64 = (1..W).map(|r| col[r] * next[r - 1]).sum();
                x[j] = (x[j] - s) * self.inv_diag[j];
            }
            b.copy_from_slice(&x[..n]);
        }
    }
}

/// The envelope ("skyline") Cholesky: row `i` of `L` is stored densely from its first column
/// `first[i]` to the diagonal, at `l[start[i]..start[i + 1]]`.
struct Envelope {
    first: Vec<usize>,
    start: Vec<usize>,
    /// Where each stored entry of the pattern (lower CSC) goes in `l`.
    map: Vec<usize>,
    l: Vec<f64>,
}

impl Envelope {
    fn analyze(pattern: &HessianPattern) -> Option<Envelope> {
        let n = pattern.dim();
        let mut first: Vec<usize> = (0..n).collect();
        for c in 0..n {
            for &r in &pattern.row_idx[pattern.col_ptr[c]..pattern.col_ptr[c + 1]] {
                first[r] = first[r].min(c);
            }
        }
        if (0..n).any(|i| i - first[i] > ENVELOPE_MAX_WIDTH) {
            return None;
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for i in 0..n {
            start.push(start[i] + i - first[i] + 1);
        }
        let mut map = Vec::with_capacity(pattern.row_idx.len());
        for c in 0..n {
            for &r in &pattern.row_idx[pattern.col_ptr[c]..pattern.col_ptr[c + 1]] {
                map.push(start[r] + c - first[r]);
            }
        }
        Some(Envelope { l: vec![0.0; start[n]], first, start, map })
    }

    /// Row `i` of `L` over columns `from..to` (within its envelope).
    fn row(&self, i: usize, from: usize, to: usize) -> &[f64] {
        let base = self.start[i] - self.first[i];
        &self.l[base + from..base + to]
    }

    fn factorize(&mut self, values: &[f64]) -> Result<(), usize> {
        self.l.fill(0.0);
        for (&at, &v) in self.map.iter().zip(values) {
            self.l[at] = v;
        }
        let n = self.first.len();
        for i in 0..n {
            let fi = self.first[i];
            for j in fi..i {
                // L_ij = (A_ij − Σ_k L_ik L_jk) / L_jj over the columns both rows hold
                let k0 = fi.max(self.first[j]);
                let s = dot(self.row(i, k0, j), self.row(j, k0, j));
                let ljj = self.row(j, j, j + 1)[0];
                let at = self.start[i] - fi + j;
                self.l[at] = (self.l[at] - s) / ljj;
            }
            let row = self.row(i, fi, i);
            let d = self.row(i, i, i + 1)[0] - dot(row, row);
            if !(d > 0.0 && d.is_finite()) {
                return Err(i);
            }
            let at = self.start[i + 1] - 1;
            self.l[at] = d.sqrt();
        }
        Ok(())
    }

    fn solve_in_place(&self, rhs: &mut [f64], cols: usize) {
        let n = self.first.len();
        for x in rhs.chunks_exact_mut(n).take(cols) {
            // L y = b by rows, then Lᵀ x = y by columns (row i of L is column i of Lᵀ)
            for i in 0..n {
                let fi = self.first[i];
                let s = dot(self.row(i, fi, i), &x[fi..i]);
                x[i] = (x[i] - s) / self.l[self.start[i + 1] - 1];
            }
            for i in (0..n).rev() {
                let fi = self.first[i];
                x[i] /= self.l[self.start[i + 1] - 1];
                let xi = x[i];
                for (xk, &lik) in x[fi..i].iter_mut().zip(self.row(i, fi, i)) {
                    *xk -= lik * xi;
                }
            }
        }
    }
}

/// faer's sparse Cholesky under a block AMD ordering.
struct FaerCholesky {
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    solve_cols: usize,
}

impl FaerCholesky {
    fn analyze(pattern: &HessianPattern, ordering: &Ordering) -> Result<FaerCholesky, Error> {
        let n = pattern.dim();
        let (perm, inv) = pattern.block_amd(ordering)?;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        // ok: perm is a permutation of 0..n by construction
        let p = faer::perm::PermRef::new_checked(&perm, &inv, n);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Custom(p),
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| Error::InvalidProblem(format!("symbolic Cholesky failed: {e:?}")))?;
        let l_values = vec![0.0; symbolic.len_val()];
        let mut s = FaerCholesky { symbolic, l_values, mem: MemBuffer::new(StackReq::empty()), solve_cols: 0 };
        s.reserve(1)?;
        Ok(s)
    }

    fn reserve(&mut self, rhs_cols: usize) -> Result<(), Error> {
        if rhs_cols <= self.solve_cols {
            return Ok(());
        }
        let req = StackReq::any_of(&[
            self.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            self.symbolic.solve_in_place_scratch::<f64>(rhs_cols, Par::Seq),
        ]);
        self.mem = MemBuffer::try_new(req)
            .map_err(|_| Error::InvalidProblem("out of memory for the Cholesky workspace".into()))?;
        self.solve_cols = rhs_cols;
        Ok(())
    }

    fn factorize(&mut self, pattern: &HessianPattern, values: &[f64]) -> Result<(), usize> {
        let n = pattern.dim();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut self.mem);
        match self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(_) => Ok(()),
            Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
                let col = self.symbolic.perm().map(|p| p.arrays().0[index.min(n.saturating_sub(1))]).unwrap_or(index);
                Err(col)
            }
        }
    }

    fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) -> Result<(), Error> {
        let n = self.symbolic.nrows();
        self.reserve(cols)?;
        let llt = faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic, &self.l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, cols);
        llt.solve_in_place_with_conj(Conj::No, mat, Par::Seq, MemStack::new(&mut self.mem));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BetweenFactor, NoiseModel, Pose2, PriorFactor, X};
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    /// The pattern of a chain of `n` poses with extra edges `(a, b)`, and its ordering.
    fn chain(n: u64, extra: &[(u64, u64)]) -> (HessianPattern, Ordering) {
        let noise = || NoiseModel::isotropic(3, 1.0).unwrap();
        let mut factors: Vec<Box<dyn Factor>> =
            vec![Box::new(PriorFactor::new(X(0), Pose2::identity(), noise()).unwrap())];
        let edges = (0..n - 1).map(|i| (i, i + 1)).chain(extra.iter().copied());
        for (a, b) in edges {
            factors.push(Box::new(BetweenFactor::new(X(a), X(b), Pose2::identity(), noise()).unwrap()));
        }
        let mut v = Values::new();
        for i in 0..n {
            v.insert(X(i), Pose2::identity()).unwrap();
        }
        let keys: Vec<Key> = (0..n).map(X).collect();
        let ordering = Ordering::from_keys(&keys, &v).unwrap();
        (HessianPattern::new(&factors, &ordering).unwrap(), ordering)
    }

    /// Values on the pattern of a diagonally dominant (so positive definite) matrix, and it dense.
    fn spd_values(p: &HessianPattern, seed: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
        let n = p.dim();
        let mut vals = vec![0.0; p.nnz()];
        let mut dense = DMatrix::zeros(n, n);
        for c in 0..n {
            for k in p.col_ptr[c]..p.col_ptr[c + 1] {
                let r = p.row_idx[k];
                if r != c {
                    vals[k] = seed[k % seed.len()];
                    dense[(r, c)] = vals[k];
                    dense[(c, r)] = vals[k];
                }
            }
        }
        for c in 0..n {
            let d = dense.column(c).abs().sum() + 1.0;
            dense[(c, c)] = d;
            vals[p.col_ptr[c]] = d; // the diagonal is each column's first lower entry
        }
        (vals, dense)
    }

    #[test]
    fn a_chain_takes_the_envelope_and_a_loop_closure_faer() {
        let (p, o) = chain(30, &[]);
        assert!(SparseCholesky::analyze(&p, &o).unwrap().is_envelope());
        let (p, o) = chain(30, &[(0, 29)]);
        assert!(!SparseCholesky::analyze(&p, &o).unwrap().is_envelope());
    }

    proptest! {
        /// The band, envelope and faer factorisations solve the same systems as a dense solve.
        #[test]
        fn envelope_and_faer_solve_like_dense(
            n in 2u64..25,
            near in proptest::collection::vec((0u64..25, 1u64..4), 0..6),
            seed in proptest::collection::vec(-1.0f64..1.0, 1..40),
            rhs in proptest::collection::vec(-5.0f64..5.0, 75 * 2),
        ) {
            // extra edges a few poses apart keep the envelope narrow
            let extra: Vec<(u64, u64)> = near.iter().filter(|(a, d)| a + d < n).map(|&(a, d)| (a, a + d)).collect();
            let (p, o) = chain(n, &extra);
            let (vals, dense) = spd_values(&p, &seed);
            let dim = p.dim();
            let b = DMatrix::from_column_slice(dim, 2, &rhs[..2 * dim]);
            let expected = dense.clone().cholesky().unwrap().solve(&b);
            let b = p.bandwidth();
            let mut methods = vec![Method::Envelope(Envelope::analyze(&p).unwrap()), Method::Band16(Band::analyze(&p))];
            if b < 8 {
                methods.push(Method::Band8(Band::analyze(&p)));
            }
            methods.push(Method::Faer(Box::new(FaerCholesky::analyze(&p, &o).unwrap())));
            for mut method in methods {
                let mut x = rhs[..2 * dim].to_vec();
                match &mut method {
                    Method::Band8(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Band16(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Envelope(e) => {
                        e.factorize(&vals).unwrap();
                        e.solve_in_place(&mut x, 2);
                    }
                    Method::Faer(f) => {
                        f.factorize(&p, &vals).unwrap();
                        f.solve_in_place(&mut x, 2).unwrap();
                    }
                }
                let x = DMatrix::from_column_slice(dim, 2, &x);
                prop_assert!((&x - &expected).abs().max() < 1e-9, "{}", (&x - &expected).abs().max());
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_reported_at_its_column() {
        let (p, _) = chain(4, &[]);
        let (mut vals, _) = spd_values(&p, &[0.3, -0.2]);
        let c = 7;
        vals[p.col_ptr[c]] = -1.0;
        let mut e = Envelope::analyze(&p).unwrap();
        assert_eq!(e.factorize(&vals), Err(c));
        let mut b = Band::<8>::analyze(&p);
        assert_eq!(b.factorize(&vals), Err(c));
    }
}
