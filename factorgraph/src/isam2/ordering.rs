//! The elimination order of the part of the tree an update re-eliminates: minimum degree on its
//! variable graph, with the variables the new factors touch last (GTSAM's constrained COLAMD:
//! the variables the next update most likely touches again stay near the root, so the next top
//! is small).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::Key;
use crate::key::KeyMap;

/// An elimination order of `keys` (each adjacent to the others of every clique in `cliques`):
/// exact minimum degree, ties to the smaller key, first among the keys not in `last`, then among
/// those. In a SLAM run the smaller key is the older pose, so the newest stay near the root and the
/// next update's top is small: faer's AMD with the same constraint re-eliminated 40 % more
/// variables over the M3500 harness and took 40 % longer.
pub(crate) fn constrained_min_degree(keys: &[Key], cliques: &[Vec<Key>], last: &KeyMap<()>) -> Vec<Key> {
    let n = keys.len();
    let index: KeyMap<usize> = keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    // unsorted adjacency lists, deduplicated with a stamp per vertex
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut stamp = vec![usize::MAX; n];
    let mut ids = Vec::new();
    for c in cliques {
        ids.clear();
        ids.extend(c.iter().filter_map(|k| index.get(k).copied()));
        for &a in &ids {
            for &b in &ids {
                if a != b {
                    adj[a].push(b);
                }
            }
        }
    }
    for (a, list) in adj.iter_mut().enumerate() {
        list.retain(|&b| {
            let fresh = stamp[b] != a;
            stamp[b] = a;
            fresh
        });
    }
    stamp.fill(usize::MAX);
    let group = |i: usize| usize::from(last.contains_key(&keys[i]));
    let mut heap: BinaryHeap<Reverse<(usize, usize, Key, usize)>> =
        (0..n).map(|i| Reverse((group(i), adj[i].len(), keys[i], i))).collect();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while let Some(Reverse((_, degree, _, v))) = heap.pop() {
        if done[v] || degree != adj[v].len() {
            continue; // eliminated, or a stale entry
        }
        done[v] = true;
        order.push(keys[v]);
        let nbrs = std::mem::take(&mut adj[v]);
        for &a in &nbrs {
            // drop v, then join a to the other neighbours it lacks (the fill)
            let list = &mut adj[a];
            if let Some(p) = list.iter().position(|&b| b == v) {
                list.swap_remove(p);
            }
            for &b in list.iter() {
                stamp[b] = a;
            }
            stamp[a] = a;
            for &b in &nbrs {
                if stamp[b] != a {
                    list.push(b);
                }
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
    fn a_chain_is_eliminated_from_an_end_and_the_constrained_last() {
        let keys: Vec<Key> = (0..5).map(X).collect();
        let chain: Vec<Vec<Key>> = (0..4).map(|i| vec![X(i), X(i + 1)]).collect();
        let order = constrained_min_degree(&keys, &chain, &KeyMap::default());
        assert_eq!(order, keys); // from an end (degree 1, the smaller key), along the chain
        let last: KeyMap<()> = [(X(0), ()), (X(2), ())].into_iter().collect();
        let order = constrained_min_degree(&keys, &chain, &last);
        assert_eq!(order, vec![X(4), X(3), X(1), X(0), X(2)]);
        // a star: the leaves first, then the hub
        let star: Vec<Vec<Key>> = (1..5).map(|i| vec![X(0), X(i)]).collect();
        assert_eq!(constrained_min_degree(&keys, &star, &KeyMap::default()), vec![X(1), X(2), X(3), X(0), X(4)]);
    }
}
