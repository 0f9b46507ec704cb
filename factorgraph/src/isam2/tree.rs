//! The Bayes tree (Kaess et al. 2012, §3): the square-root information matrix `R` of a linearised
//! graph, grouped into cliques. A clique holds the conditional density of its frontal variables
//! given its separator (`R_F x_F + R_S x_S = d`, its rows of `R`), and the linear factor on its
//! separator that eliminating it and everything below it passed up (kept so that a removed top
//! can be re-eliminated with the subtrees below it summarised: Alg. 3's orphans).

use nalgebra::{DMatrix, DVector};

use super::hessian::Hessian;
use crate::Key;
use crate::key::KeyMap;

/// A clique's index in the tree's arena.
pub(crate) type CliqueId = usize;

/// A clique: `p(F | S)` as `R [x_F; x_S] = d` with `R` upper block-triangular over the frame.
#[derive(Debug, Clone)]
pub(crate) struct Clique {
    /// The frontal variables in elimination order.
    pub frontals: Vec<Key>,
    /// The separator, in elimination order (every one is eliminated after the frontals).
    pub separator: Vec<Key>,
    /// Dimension of each frame variable (frontals, then separator).
    pub dims: Vec<usize>,
    /// Rows: the frontals' dimensions; columns: the frame's.
    pub r: DMatrix<f64>,
    pub d: DVector<f64>,
    /// The linear factor on the separator that this clique's subtree passed up (`None` at a root).
    pub cached: Option<Hessian>,
    pub parent: Option<CliqueId>,
    pub children: Vec<CliqueId>,
}

impl Clique {
    /// Total frontal dimension.
    pub fn frontal_dim(&self) -> usize {
        self.dims[..self.frontals.len()].iter().sum()
    }
}

/// The Bayes tree: cliques in an arena, the clique of each variable, the roots.
#[derive(Debug, Clone, Default)]
pub(crate) struct BayesTree {
    cliques: Vec<Option<Clique>>,
    free: Vec<CliqueId>,
    /// The clique where each variable is frontal.
    pub of_key: KeyMap<CliqueId>,
    pub roots: Vec<CliqueId>,
}

/// What re-eliminating the top of the tree gives: the new cliques (parents before children within
/// each root's subtree, roots first) and, for each orphan, the new clique it hangs from.
pub(crate) struct NewTop {
    pub cliques: Vec<Clique>,
    /// `(orphan, index into cliques)`.
    pub orphan_parents: Vec<(CliqueId, usize)>,
}

impl BayesTree {
    pub fn get(&self, id: CliqueId) -> &Clique {
        self.cliques[id].as_ref().expect("live clique") // ok: ids come from the tree's own links
    }

    pub fn len(&self) -> usize {
        self.cliques.len() - self.free.len()
    }

    /// The cliques holding any of `marked` as a frontal (or, for `in_separator`, in the separator)
    /// and all their ancestors (Alg. 3 line 3, and Alg. 5's marking of cliques whose separator
    /// holds a relinearised variable), as a mask over the arena; and the orphans: children of
    /// removed cliques not themselves removed.
    pub fn top(&self, marked: &[Key], in_separator: &KeyMap<()>) -> (Vec<bool>, Vec<CliqueId>) {
        let mut removed = vec![false; self.cliques.len()];
        let mark_up = |mut c: CliqueId, removed: &mut Vec<bool>| {
            while !removed[c] {
                removed[c] = true;
                match self.get(c).parent {
                    Some(p) => c = p,
                    None => break,
                }
            }
        };
        for k in marked {
            if let Some(&c) = self.of_key.get(k) {
                mark_up(c, &mut removed);
            }
        }
        if !in_separator.is_empty() {
            for (id, c) in self.cliques.iter().enumerate() {
                if let Some(c) = c
                    && c.separator.iter().any(|k| in_separator.contains_key(k))
                {
                    mark_up(id, &mut removed);
                }
            }
        }
        let orphans = (0..self.cliques.len())
            .filter(|&id| removed[id])
            .flat_map(|id| self.get(id).children.iter().copied())
            .filter(|&c| !removed[c])
            .collect();
        (removed, orphans)
    }

    /// Replaces the cliques of `removed` by `top`, hanging the orphans from their new parents.
    pub fn replace_top(&mut self, removed: &[bool], top: NewTop) -> Vec<CliqueId> {
        for (id, gone) in removed.iter().enumerate() {
            if *gone && let Some(c) = self.cliques[id].take() {
                for k in &c.frontals {
                    self.of_key.remove(k);
                }
                self.free.push(id);
            }
        }
        self.roots.retain(|r| self.cliques[*r].is_some());
        let mut ids = Vec::with_capacity(top.cliques.len());
        for c in top.cliques {
            let id = match self.free.pop() {
                Some(id) => id,
                None => {
                    self.cliques.push(None);
                    self.cliques.len() - 1
                }
            };
            ids.push(id);
            self.cliques[id] = Some(c);
        }
        // the parents were indices into the new cliques: make them ids
        for &id in &ids {
            let c = self.cliques[id].as_mut().expect("just placed"); // ok: placed above
            c.parent = c.parent.map(|p| ids[p]);
            c.children.clear();
        }
        for &id in &ids {
            let (parent, frontals) = {
                let c = self.get(id);
                (c.parent, c.frontals.clone())
            };
            for k in frontals {
                self.of_key.insert(k, id);
            }
            match parent {
                Some(p) => self.cliques[p].as_mut().expect("live").children.push(id), // ok: new
                None => self.roots.push(id),
            }
        }
        for (orphan, parent) in top.orphan_parents {
            let p = ids[parent];
            self.cliques[orphan].as_mut().expect("orphan is live").parent = Some(p); // ok: kept
            self.cliques[p].as_mut().expect("live").children.push(orphan); // ok: new
        }
        ids
    }

    /// Solves the tree for `delta` from the roots down (partial back-substitution, Alg. 7, as
    /// GTSAM's `optimizeWildfire`): a clique is solved when it is new (`fresh`) or a variable of
    /// its separator moved by at least `wildfire` in some component; the children of a clique
    /// solved are visited. Returns the number of variables solved.
    pub fn solve(&self, fresh: &[bool], wildfire: f64, delta: &mut KeyMap<DVector<f64>>) -> usize {
        let mut solved = 0;
        let mut changed: KeyMap<()> = KeyMap::default();
        let mut stack: Vec<CliqueId> = self.roots.clone();
        while let Some(id) = stack.pop() {
            let c = self.get(id);
            let recalculate =
                fresh.get(id).copied().unwrap_or(false) || c.separator.iter().any(|k| changed.contains_key(k));
            if !recalculate {
                continue;
            }
            let x = self.solve_clique(c, delta);
            solved += c.frontals.len();
            let mut row = 0;
            for (k, d) in c.frontals.iter().zip(&c.dims) {
                let new = x.rows(row, *d).into_owned();
                if delta.insert(*k, new.clone()).is_none_or(|o| (o - &new).amax() >= wildfire) {
                    changed.insert(*k, ());
                }
                row += d;
            }
            stack.extend_from_slice(&c.children);
        }
        solved
    }

    /// The frontals of `c` given the separator's values in `delta`.
    fn solve_clique(&self, c: &Clique, delta: &KeyMap<DVector<f64>>) -> DVector<f64> {
        let nf = c.frontal_dim();
        let mut rhs = c.d.clone();
        if !c.separator.is_empty() {
            let xs = gather(c.separator.iter().zip(&c.dims[c.frontals.len()..]), delta);
            rhs.gemv(-1.0, &c.r.columns(nf, xs.len()), &xs, 1.0);
        }
        if c.r.columns(0, nf).solve_upper_triangular_mut(&mut rhs) {
            rhs
        } else {
            c.d.clone() // not reached: R's diagonal is a Cholesky factor's, positive
        }
    }

    /// `Rᵀd` per variable: the negative gradient of `½‖Rx − d‖²` at `x = 0` (GTSAM's
    /// `gradientAtZero`, negated).
    pub fn rt_d(&self) -> KeyMap<DVector<f64>> {
        let mut out = KeyMap::default();
        for c in self.cliques.iter().flatten() {
            let v = c.r.tr_mul(&c.d);
            scatter(c.frontals.iter().chain(&c.separator).zip(&c.dims), &v, &mut out, 1.0);
        }
        out
    }

    /// `(‖Rx‖², ‖Rx − d‖², ‖d‖²)` over the tree.
    pub fn norms_against_d(&self, x: &KeyMap<DVector<f64>>) -> (f64, f64, f64) {
        let (mut rx2, mut res2, mut d2) = (0.0, 0.0, 0.0);
        for c in self.cliques.iter().flatten() {
            let xs = gather(c.frontals.iter().chain(&c.separator).zip(&c.dims), x);
            let rx = &c.r * xs;
            rx2 += rx.norm_squared();
            res2 += (&rx - &c.d).norm_squared();
            d2 += c.d.norm_squared();
        }
        (rx2, res2, d2)
    }

    /// The marginal covariance of `key` (of dimension `dim`): `Σ = (RᵀR)⁻¹` restricted to it,
    /// solved along the path from its clique to the root only (where `Rᵀy = e` is non-zero), then
    /// back down that path.
    pub fn marginal(&self, key: Key, dim: usize) -> Option<DMatrix<f64>> {
        let mut path = vec![*self.of_key.get(&key)?];
        while let Some(p) = self.get(*path.last()?).parent {
            path.push(p);
        }
        let mut sigma = DMatrix::zeros(dim, dim);
        for col in 0..dim {
            // forward: Rᵀ y = e_col, from the key's clique up
            let mut rhs: KeyMap<DVector<f64>> = KeyMap::default();
            let mut e = DVector::zeros(dim);
            e[col] = 1.0;
            rhs.insert(key, e);
            let mut y: KeyMap<DVector<f64>> = KeyMap::default();
            for &id in &path {
                let c = self.get(id);
                let nf = c.frontal_dim();
                let b = gather(c.frontals.iter().zip(&c.dims), &rhs);
                let rff = c.r.columns(0, nf);
                let yf = rff.tr_solve_upper_triangular(&b)?;
                let contrib = c.r.columns(nf, c.r.ncols() - nf).tr_mul(&yf);
                scatter(c.separator.iter().zip(&c.dims[c.frontals.len()..]), &contrib, &mut rhs, -1.0);
                scatter(c.frontals.iter().zip(&c.dims), &yf, &mut y, 1.0);
            }
            // backward: R x = y, from the root down the same path
            let mut x: KeyMap<DVector<f64>> = KeyMap::default();
            for &id in path.iter().rev() {
                let c = self.get(id);
                let nf = c.frontal_dim();
                let mut b = gather(c.frontals.iter().zip(&c.dims), &y);
                let xs = gather(c.separator.iter().zip(&c.dims[c.frontals.len()..]), &x);
                b -= c.r.columns(nf, c.r.ncols() - nf) * xs;
                let xf = c.r.columns(0, nf).solve_upper_triangular(&b)?;
                scatter(c.frontals.iter().zip(&c.dims), &xf, &mut x, 1.0);
            }
            sigma.set_column(col, x.get(&key)?);
        }
        Some(sigma)
    }
}

/// The stacked vector of `keys`' entries in `map` (zeros where absent).
fn gather<'a>(keys: impl Iterator<Item = (&'a Key, &'a usize)>, map: &KeyMap<DVector<f64>>) -> DVector<f64> {
    let mut out = Vec::new();
    for (k, d) in keys {
        match map.get(k) {
            Some(v) => out.extend(v.iter()),
            None => out.extend(std::iter::repeat_n(0.0, *d)),
        }
    }
    DVector::from_vec(out)
}

/// Adds `scale · v`, split by `keys`, into `map`.
fn scatter<'a>(
    keys: impl Iterator<Item = (&'a Key, &'a usize)>,
    v: &DVector<f64>,
    map: &mut KeyMap<DVector<f64>>,
    scale: f64,
) {
    let mut row = 0;
    for (k, d) in keys {
        let part = v.rows(row, *d) * scale;
        match map.get_mut(k) {
            Some(x) => *x += part,
            None => {
                map.insert(*k, part);
            }
        }
        row += d;
    }
}
