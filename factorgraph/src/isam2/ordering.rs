//! The elimination order of the part of the tree an update re-eliminates: minimum degree on its
//! variable graph, with the variables the new factors touch last (GTSAM's constrained COLAMD:
//! the variables the next update most likely touches again stay near the root, so the next top
//! is small).

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};

use crate::Key;
use crate::key::KeyMap;

/// An elimination order of `keys` (each adjacent to the others of every clique in `cliques`):
/// exact minimum degree (ties by key), first among the keys not in `last`, then among those.
pub(crate) fn constrained_min_degree(keys: &[Key], cliques: &[Vec<Key>], last: &KeyMap<()>) -> Vec<Key> {
    let index: KeyMap<usize> = keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    let mut adj: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); keys.len()];
    for c in cliques {
        let ids: Vec<usize> = c.iter().filter_map(|k| index.get(k).copied()).collect();
        for &a in &ids {
            for &b in &ids {
                if a != b {
                    adj[a].insert(b);
                }
            }
        }
    }
    let group = |i: usize| usize::from(last.contains_key(&keys[i]));
    let mut heap: BinaryHeap<Reverse<(usize, usize, Key, usize)>> =
        (0..keys.len()).map(|i| Reverse((group(i), adj[i].len(), keys[i], i))).collect();
    let mut done = vec![false; keys.len()];
    let mut order = Vec::with_capacity(keys.len());
    while let Some(Reverse((_, degree, _, v))) = heap.pop() {
        if done[v] || degree != adj[v].len() {
            continue; // eliminated, or a stale entry
        }
        done[v] = true;
        order.push(keys[v]);
        let nbrs: Vec<usize> = std::mem::take(&mut adj[v]).into_iter().collect();
        for &a in &nbrs {
            adj[a].remove(&v);
        }
        // the neighbours become a clique (the fill)
        for (i, &a) in nbrs.iter().enumerate() {
            for &b in &nbrs[i + 1..] {
                adj[a].insert(b);
                adj[b].insert(a);
            }
        }
        for &a in &nbrs {
            heap.push(Reverse((group(a), adj[a].len(), keys[a], a)));
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::X;

    #[test]
    fn a_chain_is_eliminated_from_its_ends_and_the_constrained_last() {
        let keys: Vec<Key> = (0..5).map(X).collect();
        let chain: Vec<Vec<Key>> = (0..4).map(|i| vec![X(i), X(i + 1)]).collect();
        let order = constrained_min_degree(&keys, &chain, &KeyMap::default());
        assert_eq!(order.len(), 5);
        assert_eq!(order[0], X(0)); // an end (degree 1), ties by key
        let last: KeyMap<()> = [(X(0), ())].into_iter().collect();
        let order = constrained_min_degree(&keys, &chain, &last);
        assert_eq!(*order.last().unwrap(), X(0));
        assert_eq!(order[0], X(4));
    }
}
