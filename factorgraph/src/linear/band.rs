//! The fixed-width band Cholesky.

use super::HessianPattern;

/// The band Cholesky (LAPACK's `pbtrf`, lower) for bands narrower than `W`: column `j` of `L` is
/// the fixed-size array `cols[j]`, rows `j..j + W` (zero past the band; `W` padding columns past
/// the last). Right-looking, column by column: the pivot, the column scaled by its inverse, then
/// the rank-one update of the next `W − 1` columns, all of fixed length, so the compiler unrolls
/// them and the updates are independent of each other (the row-by-row skyline factorisation is a
/// chain of dependent short dot products). Fill stays inside the band.
pub(super) struct Band<const W: usize> {
    pub(super) n: usize,
    /// Where each stored entry of the pattern (lower CSC) goes in `cols`, flattened.
    pub(super) map: Vec<usize>,
    pub(super) cols: Vec<[f64; W]>,
    /// `1 / L_jj`, so that the factorisation and the solves multiply instead of dividing.
    pub(super) inv_diag: Vec<f64>,
    /// A right-hand side with `W` zeros of padding.
    pub(super) x: Vec<f64>,
}

impl<const W: usize> Band<W> {
    /// For a pattern whose entries all lie less than `W` rows below the diagonal.
    pub(super) fn analyze(pattern: &HessianPattern) -> Band<W> {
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

    pub(super) fn factorize(&mut self, values: &[f64]) -> Result<(), usize> {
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

    pub(super) fn solve_in_place(&mut self, rhs: &mut [f64], cols: usize) {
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
