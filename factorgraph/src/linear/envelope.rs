//! The envelope (skyline) Cholesky.

use super::pattern::dot;
use super::{ENVELOPE_MAX_WIDTH, HessianPattern};

/// The envelope ("skyline") Cholesky: row `i` of `L` is stored densely from its first column
/// `first[i]` to the diagonal, at `l[start[i]..start[i + 1]]`.
pub(super) struct Envelope {
    pub(super) first: Vec<usize>,
    pub(super) start: Vec<usize>,
    /// Where each stored entry of the pattern (lower CSC) goes in `l`.
    pub(super) map: Vec<usize>,
    pub(super) l: Vec<f64>,
}

impl Envelope {
    pub(super) fn analyze(pattern: &HessianPattern) -> Option<Envelope> {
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
    pub(super) fn row(&self, i: usize, from: usize, to: usize) -> &[f64] {
        let base = self.start[i] - self.first[i];
        &self.l[base + from..base + to]
    }

    pub(super) fn factorize(&mut self, values: &[f64]) -> Result<(), usize> {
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

    pub(super) fn solve_in_place(&self, rhs: &mut [f64], cols: usize) {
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
