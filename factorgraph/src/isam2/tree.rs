//! The Bayes tree (Kaess et al. 2012, §3): the square-root information matrix `R` of a linearised
//! graph, grouped into cliques. A clique holds the conditional density of its frontal variables
//! given its separator (`R_F x_F + R_S x_S = d`, its rows of `R`), and the linear factor on its
//! separator that eliminating it and everything below it passed up (kept so that a removed top
//! can be re-eliminated with the subtrees below it summarised: Alg. 3's orphans).

use nalgebra::{DMatrix, DVector};

use super::hessian::{Hessian, offsets};
use crate::key::KeyMap;
use crate::{Error, Key};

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

/// One variable's conditional from elimination: `R_jj x_j + T x_S = d`.
struct Conditional {
    key: Key,
    dim: usize,
    /// The separator in elimination order, with dimensions.
    sep: Vec<(Key, usize)>,
    r: DMatrix<f64>,
    t: DMatrix<f64>,
    d: DVector<f64>,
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
        let mut col = nf;
        for (k, d) in c.separator.iter().zip(&c.dims[c.frontals.len()..]) {
            if let Some(x) = delta.get(k) {
                rhs -= c.r.columns(col, *d) * x;
            }
            col += d;
        }
        c.r.columns(0, nf).solve_upper_triangular(&rhs).unwrap_or(rhs) // ok: R's diagonal is a Cholesky factor's, positive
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

/// A factor waiting in a variable's bucket: one of the graph's linearisations, an orphan's cached
/// factor, or one an earlier elimination produced (by its index in the produced arena).
#[derive(Clone, Copy)]
enum Piece<'a> {
    Given(&'a Hessian),
    Produced(usize),
}

/// Eliminates `factors` and the orphans' cached factors in `order` (every key of every factor is
/// in it; `dims` gives each key's dimension) into new cliques (Alg. 2: a variable joins its
/// parent's clique when its separator is that clique's whole frame). An error names the first
/// variable whose information is not positive definite (it has no constraint).
pub(crate) fn eliminate(
    order: &[Key],
    dims: &KeyMap<usize>,
    factors: &[&Hessian],
    orphans: &[(CliqueId, &Hessian)],
) -> Result<NewTop, Error> {
    let pos: KeyMap<usize> = order.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    let first = |keys: &[Key]| keys.iter().map(|k| pos[k]).min();
    let mut buckets: Vec<Vec<Piece<'_>>> = vec![Vec::new(); order.len()];
    let mut consumed_at: Vec<Vec<CliqueId>> = vec![Vec::new(); order.len()];
    for f in factors {
        if let Some(p) = first(&f.keys) {
            buckets[p].push(Piece::Given(f));
        }
    }
    for (orphan, f) in orphans {
        if let Some(p) = first(&f.keys) {
            buckets[p].push(Piece::Given(f));
            consumed_at[p].push(*orphan);
        }
    }
    let dim_at: Vec<usize> = order.iter().map(|k| dims[k]).collect();
    let mut produced: Vec<Hessian> = Vec::with_capacity(order.len());
    let mut produced_by: Vec<Option<usize>> = vec![None; order.len()];
    let mut scratch = Scratch { local: vec![usize::MAX; order.len()], frame: Vec::new() };
    let mut conditionals = Vec::with_capacity(order.len());
    for (i, &key) in order.iter().enumerate() {
        let bucket = std::mem::take(&mut buckets[i]);
        let (c, made) = eliminate_one(i, key, &dim_at, order, &pos, &bucket, &produced, &mut scratch)?;
        if let Some(f) = made {
            if let Some(p) = first(&f.keys) {
                buckets[p].push(Piece::Produced(produced.len()));
            }
            produced_by[i] = Some(produced.len());
            produced.push(f);
        }
        conditionals.push(c);
    }
    let mut produced: Vec<Option<Hessian>> = produced.into_iter().map(Some).collect();
    let cached: Vec<Option<Hessian>> = produced_by.iter().map(|p| p.and_then(|p| produced[p].take())).collect();
    Ok(assemble(conditionals, cached, &pos, consumed_at))
}

/// Reused across eliminations: each position's offset in the frame being built, and the frame.
struct Scratch {
    local: Vec<usize>,
    frame: Vec<usize>,
}

/// Eliminates the variable at position `i` (`key`) from the sum of `bucket`: its conditional and
/// the Schur complement on the rest.
#[allow(clippy::too_many_arguments)]
fn eliminate_one(
    i: usize,
    key: Key,
    dim_at: &[usize],
    order: &[Key],
    pos: &KeyMap<usize>,
    bucket: &[Piece<'_>],
    produced: &[Hessian],
    scratch: &mut Scratch,
) -> Result<(Conditional, Option<Hessian>), Error> {
    let pieces: Vec<&Hessian> = bucket
        .iter()
        .map(|p| match p {
            Piece::Given(h) => *h,
            Piece::Produced(j) => &produced[*j],
        })
        .collect();
    let frame = &mut scratch.frame;
    frame.clear();
    for f in &pieces {
        frame.extend(f.keys.iter().map(|k| pos[k]));
    }
    frame.sort_unstable();
    frame.dedup();
    if frame.first() != Some(&i) {
        // no factor holds the variable at all
        return Err(Error::IndefiniteSystem { key });
    }
    let mut n = 0;
    for &p in frame.iter() {
        scratch.local[p] = n;
        n += dim_at[p];
    }
    let mut h = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    let mut c = 0.0;
    for f in &pieces {
        let local: Vec<usize> = f.keys.iter().map(|k| scratch.local[pos[k]]).collect();
        for (a, la) in local.iter().enumerate() {
            let (oa, da) = (f.offsets[a], f.dim_at(a));
            g.rows_mut(*la, da).add_assign(&f.g.rows(oa, da));
            for (b, lb) in local.iter().enumerate() {
                let (ob, db) = (f.offsets[b], f.dim_at(b));
                h.view_mut((*la, *lb), (da, db)).add_assign(&f.h.view((oa, ob), (da, db)));
            }
        }
        c += f.c;
    }
    let d = dim_at[i];
    let m = n - d;
    let mut hjj = DMatrix::zeros(d, d);
    hjj.copy_from(&h.view((0, 0), (d, d)));
    let chol = nalgebra::Cholesky::new(hjj).ok_or(Error::IndefiniteSystem { key })?;
    let l = chol.l();
    let mut t = DMatrix::zeros(d, m);
    t.copy_from(&h.view((0, d), (d, m)));
    l.solve_lower_triangular_mut(&mut t);
    let mut dv = DVector::zeros(d);
    dv.copy_from(&g.rows(0, d));
    l.solve_lower_triangular_mut(&mut dv);
    if !(t.iter().all(|v| v.is_finite()) && dv.iter().all(|v| v.is_finite())) {
        return Err(Error::IndefiniteSystem { key });
    }
    let sep_pos = &frame[1..];
    let sep: Vec<(Key, usize)> = sep_pos.iter().map(|&p| (order[p], dim_at[p])).collect();
    let made = (m > 0).then(|| {
        let mut hss = DMatrix::zeros(m, m);
        hss.copy_from(&h.view((d, d), (m, m)));
        hss.gemm_tr(-1.0, &t, &t, 1.0);
        let mut gs = DVector::zeros(m);
        gs.copy_from(&g.rows(d, m));
        gs.gemv_tr(-1.0, &t, &dv, 1.0);
        let dims: Vec<usize> = sep.iter().map(|(_, d)| *d).collect();
        Hessian {
            keys: sep.iter().map(|(k, _)| *k).collect(),
            offsets: offsets(&dims),
            h: hss,
            g: gs,
            c: c - 0.5 * dv.norm_squared(),
        }
    });
    Ok((Conditional { key, dim: d, sep, r: l.transpose(), t, d: dv }, made))
}

/// Groups the conditionals (in elimination order) into cliques, roots first.
/// `cached[i]` is the factor the conditional at position `i` passed up.
fn assemble(
    conditionals: Vec<Conditional>,
    mut cached: Vec<Option<Hessian>>,
    pos: &KeyMap<usize>,
    consumed_at: Vec<Vec<CliqueId>>,
) -> NewTop {
    // each clique as the list of its conditionals (last-eliminated first while building)
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut parent: Vec<Option<usize>> = Vec::new();
    let mut clique_of = vec![usize::MAX; conditionals.len()];
    let mut frame_len: Vec<usize> = Vec::new();
    for (i, c) in conditionals.iter().enumerate().rev() {
        let target = c.sep.first().map(|(k, _)| clique_of[pos[k]]);
        match target {
            Some(p) if frame_len[p] == c.sep.len() => {
                members[p].push(i);
                frame_len[p] += 1;
                clique_of[i] = p;
            }
            _ => {
                members.push(vec![i]);
                parent.push(target);
                frame_len.push(c.sep.len() + 1);
                clique_of[i] = members.len() - 1;
            }
        }
    }
    let mut cliques = Vec::with_capacity(members.len());
    let mut conditionals: Vec<Option<Conditional>> = conditionals.into_iter().map(Some).collect();
    for (m, p) in members.into_iter().zip(parent) {
        // frontals in elimination order; the separator is the last frontal's
        let parts: Vec<Conditional> = m.iter().rev().map(|&i| conditionals[i].take().expect("once")).collect(); // ok: each conditional is in one clique
        let last = parts.last().expect("a clique has a frontal"); // ok: created with one
        let separator: Vec<Key> = last.sep.iter().map(|(k, _)| *k).collect();
        let mut dims: Vec<usize> = parts.iter().map(|c| c.dim).collect();
        dims.extend(last.sep.iter().map(|(_, d)| *d));
        let (nf, n): (usize, usize) = (parts.iter().map(|c| c.dim).sum(), dims.iter().sum());
        let mut r = DMatrix::zeros(nf, n);
        let mut d = DVector::zeros(nf);
        let mut row = 0;
        for c in &parts {
            r.view_mut((row, row), (c.dim, c.dim)).copy_from(&c.r.upper_triangle());
            r.view_mut((row, row + c.dim), (c.dim, n - row - c.dim)).copy_from(&c.t);
            d.rows_mut(row, c.dim).copy_from(&c.d);
            row += c.dim;
        }
        let cached = cached[*m.first().expect("a clique has a frontal")].take(); // ok: created with one
        let frontals = parts.iter().map(|c| c.key).collect();
        cliques.push(Clique { frontals, separator, dims, r, d, cached, parent: p, children: Vec::new() });
    }
    let orphan_parents = consumed_at
        .into_iter()
        .enumerate()
        .flat_map(|(i, os)| {
            let c = clique_of[i];
            os.into_iter().map(move |o| (o, c))
        })
        .collect();
    NewTop { cliques, orphan_parents }
}

use std::ops::AddAssign;
