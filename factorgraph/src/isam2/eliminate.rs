//! Multifrontal elimination of the top of the tree: the cliques found symbolically (each
//! variable's separator from its factors and its children's separators; a variable joins its
//! parent's clique when its separator is that clique's whole frame, Alg. 2), then each clique,
//! children first, assembled once from its factors and its children's passed-up factors, its
//! frontal block factored by one dense Cholesky and the rest reduced by one Schur complement.
//!
//! With `H = [H_FF H_FS; H_SF H_SS]` and `g` the clique's summed information, `L Lᵀ = H_FF`:
//! the conditional is `R_F = Lᵀ`, `R_S = L⁻¹ H_FS`, `d = L⁻¹ g_F`, and the separator's factor is
//! `(H_SS − R_Sᵀ R_S, g_S − R_Sᵀ d, c − ½‖d‖²)`.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::{
    matmul,
    triangular::{self, BlockStructure},
};
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, Par};
use nalgebra::{DMatrix, DVector};

use super::hessian::{Hessian, offsets};
use super::tree::{Clique, CliqueId, NewTop};
use crate::key::KeyMap;
use crate::{Error, Key};

/// Eliminates `factors` and the orphans' cached factors in `order` (every key of every factor is
/// in it; `dims` gives each key's dimension) into new cliques, parents before children. An error
/// names the first variable whose information is not positive definite (it has no constraint).
pub(crate) fn eliminate(
    order: &[Key],
    dims: &KeyMap<usize>,
    factors: &[&Hessian],
    orphans: &[(CliqueId, &Hessian)],
) -> Result<NewTop, Error> {
    let n = order.len();
    let pos: KeyMap<usize> = order.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    let dim_at: Vec<usize> = order.iter().map(|k| dims[k]).collect();
    let first = |keys: &[Key]| keys.iter().map(|k| pos[k]).min();
    // each factor waits at its first variable
    let mut at: Vec<Vec<&Hessian>> = vec![Vec::new(); n];
    let mut orphans_at: Vec<Vec<CliqueId>> = vec![Vec::new(); n];
    for f in factors {
        if let Some(p) = first(&f.keys) {
            at[p].push(f);
        }
    }
    for (orphan, f) in orphans {
        if let Some(p) = first(&f.keys) {
            at[p].push(f);
            orphans_at[p].push(*orphan);
        }
    }
    let seps = symbolic(n, &at, &pos, order)?;
    let (members, parent) = cliques(&seps);
    // numeric, children first (cliques were made parents first)
    let mut pending: Vec<Vec<Hessian>> = vec![Vec::new(); members.len()];
    let mut made: Vec<Option<Clique>> = vec![None; members.len()];
    let mut clique_of = vec![0; n];
    for (c, m) in members.iter().enumerate() {
        for &j in m {
            clique_of[j] = c;
        }
    }
    let mut local = vec![usize::MAX; n];
    for c in (0..members.len()).rev() {
        let frontals = &members[c];
        let last = *frontals.last().expect("a clique has a frontal"); // ok: made with one
        let separator = &seps[last];
        let children = std::mem::take(&mut pending[c]);
        let mut pieces: Vec<&Hessian> = frontals.iter().flat_map(|&j| at[j].iter().copied()).collect();
        pieces.extend(children.iter());
        let (clique, passed) = factor_clique(frontals, separator, &pieces, &dim_at, order, &pos, &mut local)?;
        if let (Some(p), Some(f)) = (parent[c], passed.clone()) {
            pending[p].push(f);
        }
        made[c] = Some(Clique { cached: passed, parent: parent[c], ..clique });
    }
    let orphan_parents = orphans_at
        .into_iter()
        .enumerate()
        .flat_map(|(j, os)| {
            let c = clique_of[j];
            os.into_iter().map(move |o| (o, c))
        })
        .collect();
    let cliques = made.into_iter().map(|c| c.expect("every clique is factored")).collect(); // ok: the loop made each
    Ok(NewTop { cliques, orphan_parents })
}

/// Each variable's separator (positions, ascending): the other variables of its factors and of
/// its elimination-tree children's separators. An error names a variable no factor holds.
fn symbolic(n: usize, at: &[Vec<&Hessian>], pos: &KeyMap<usize>, order: &[Key]) -> Result<Vec<Vec<usize>>, Error> {
    let mut seps: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut frame = Vec::new();
    for j in 0..n {
        frame.clear();
        for f in &at[j] {
            frame.extend(f.keys.iter().map(|k| pos[k]));
        }
        for &c in &children[j] {
            frame.extend(seps[c].iter().copied());
        }
        frame.sort_unstable();
        frame.dedup();
        if frame.first() != Some(&j) {
            return Err(Error::IndefiniteSystem { key: order[j] });
        }
        seps[j] = frame[1..].to_vec();
        if let Some(&p) = seps[j].first() {
            children[p].push(j);
        }
    }
    Ok(seps)
}

/// The cliques (their frontals' positions, ascending) and each one's parent clique, parents
/// first: a variable joins its parent's clique when its separator is that clique's whole frame.
fn cliques(seps: &[Vec<usize>]) -> (Vec<Vec<usize>>, Vec<Option<usize>>) {
    let n = seps.len();
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut parent: Vec<Option<usize>> = Vec::new();
    let mut frame_len: Vec<usize> = Vec::new();
    let mut clique_of = vec![usize::MAX; n];
    for j in (0..n).rev() {
        let target = seps[j].first().map(|&p| clique_of[p]);
        match target {
            Some(c) if frame_len[c] == seps[j].len() => {
                members[c].push(j);
                frame_len[c] += 1;
                clique_of[j] = c;
            }
            _ => {
                members.push(vec![j]);
                parent.push(target);
                frame_len.push(seps[j].len() + 1);
                clique_of[j] = members.len() - 1;
            }
        }
    }
    for m in &mut members {
        m.reverse();
    }
    (members, parent)
}

/// One clique's conditional and the factor it passes up (`None` at a root).
fn factor_clique(
    frontals: &[usize],
    separator: &[usize],
    pieces: &[&Hessian],
    dim_at: &[usize],
    order: &[Key],
    pos: &KeyMap<usize>,
    local: &mut [usize],
) -> Result<(Clique, Option<Hessian>), Error> {
    let mut dims = Vec::with_capacity(frontals.len() + separator.len());
    let mut size = 0;
    for &p in frontals.iter().chain(separator) {
        local[p] = size;
        size += dim_at[p];
        dims.push(dim_at[p]);
    }
    let nf: usize = frontals.iter().map(|&p| dim_at[p]).sum();
    let ns = size - nf;
    let mut h = DMatrix::zeros(size, size);
    let mut g = DVector::zeros(size);
    let mut c = 0.0;
    // each piece added by runs of keys contiguous in both it and the frame (a child's passed-up
    // factor is mostly one run)
    let mut runs: Vec<(usize, usize, usize)> = Vec::new();
    for f in pieces {
        runs.clear();
        for (a, k) in f.keys.iter().enumerate() {
            let (src, dst, len) = (f.offsets[a], local[pos[k]], f.dim_at(a));
            match runs.last_mut() {
                Some(r) if r.0 + r.2 == src && r.1 + r.2 == dst => r.2 += len,
                _ => runs.push((src, dst, len)),
            }
        }
        for &(sa, da, la) in &runs {
            g.rows_mut(da, la).add_assign(&f.g.rows(sa, la));
            for &(sb, db, lb) in &runs {
                h.view_mut((da, db), (la, lb)).add_assign(&f.h.view((sa, sb), (la, lb)));
            }
        }
        c += f.c;
    }
    // the frontal block's Cholesky, R_S = L⁻¹ H_FS, d = L⁻¹ g_F and the Schur complement, in place
    // in `h` and `g` with faer's dense kernels
    {
        let mut hm = MatMut::from_column_major_slice_mut(h.as_mut_slice(), size, size);
        let (mut ff, mut fs, _, mut ss) = hm.rb_mut().split_at_mut(nf, nf);
        let req = cholesky_in_place_scratch::<f64>(nf, Par::Seq, Default::default());
        let mut mem = MemBuffer::new(req);
        if let Err(LltError::NonPositivePivot { index }) = cholesky_in_place(
            ff.rb_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        ) {
            return Err(Error::IndefiniteSystem { key: frontal_at(index, frontals, dim_at, order) });
        }
        solve_lower_triangular_in_place(ff.rb(), fs.rb_mut(), Par::Seq);
        let mut gm = MatMut::from_column_major_slice_mut(g.as_mut_slice(), size, 1);
        let (mut gf, mut gs) = gm.rb_mut().split_at_row_mut(nf);
        solve_lower_triangular_in_place(ff.rb(), gf.rb_mut(), Par::Seq);
        // the Schur complement's lower triangle (half the flops), mirrored below
        triangular::matmul(
            ss.rb_mut(),
            BlockStructure::TriangularLower,
            Accum::Add,
            fs.rb().transpose(),
            BlockStructure::Rectangular,
            fs.rb(),
            BlockStructure::Rectangular,
            -1.0,
            Par::Seq,
        );
        matmul(gs.rb_mut(), Accum::Add, fs.rb().transpose(), gf.rb(), -1.0, Par::Seq);
    }
    if !(h.iter().all(|v| v.is_finite()) && g.iter().all(|v| v.is_finite())) {
        return Err(Error::IndefiniteSystem { key: frontal_at(0, frontals, dim_at, order) });
    }
    let mut r = DMatrix::zeros(nf, size);
    for col in 0..nf {
        for row in 0..=col {
            r[(row, col)] = h[(col, row)]; // Lᵀ from the lower triangle
        }
    }
    r.view_mut((0, nf), (nf, ns)).copy_from(&h.view((0, nf), (nf, ns)));
    let d = g.rows(0, nf).clone_owned();
    let passed = (ns > 0).then(|| {
        let mut hss = DMatrix::zeros(ns, ns);
        hss.copy_from(&h.view((nf, nf), (ns, ns)));
        hss.fill_upper_triangle_with_lower_triangle();
        let mut gs = DVector::zeros(ns);
        gs.copy_from(&g.rows(nf, ns));
        let sep_dims: Vec<usize> = separator.iter().map(|&p| dim_at[p]).collect();
        Hessian {
            keys: separator.iter().map(|&p| order[p]).collect(),
            offsets: offsets(&sep_dims),
            h: hss,
            g: gs,
            c: c - 0.5 * d.norm_squared(),
        }
    });
    let clique = Clique {
        frontals: frontals.iter().map(|&p| order[p]).collect(),
        separator: separator.iter().map(|&p| order[p]).collect(),
        dims,
        r,
        d,
        cached: None,
        parent: None,
        children: Vec::new(),
    };
    Ok((clique, passed))
}

/// The frontal holding scalar `index` of the frontal block (where the Cholesky found no positive
/// pivot: the variable the factors leave unconstrained).
fn frontal_at(index: usize, frontals: &[usize], dim_at: &[usize], order: &[Key]) -> Key {
    let mut end = 0;
    for &p in frontals {
        end += dim_at[p];
        if index < end {
            return order[p];
        }
    }
    order[*frontals.last().expect("a clique has a frontal")] // ok: made with one
}

use std::ops::AddAssign;
