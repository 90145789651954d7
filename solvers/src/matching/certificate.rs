//! Independent checks of a result: the dual certificate, and the size of a maximum-cardinality matching.

use super::{Matching, Objective, WeightedGraph, NIL};
use crate::error::{Result, SolverError};

/// Checks the dual certificate of `m` for `graph`, independently of how `m` was found.
///
/// Checks: a consistent matching over existing edges with the stated weight and cardinality; blossom duals
/// `z_B ≥ 0` on odd sets forming a laminar family; every edge's slack `y_u + y_v − 2w + 2Σ_{B∋u,v} z_B ≥ 0`,
/// `= 0` on matched edges; every blossom with `z_B > 0` full (`(|B| − 1)/2` matched edges inside).
/// For [`Objective::MaxWeight`]: `y ≥ 0` and `y = 0` on unmatched vertices — then `m` has maximum weight.
/// For [`Objective::MaxCardinalityThenWeight`]: unmatched vertices share the smallest `y` — then `m` has
/// maximum weight among matchings of its cardinality; that the cardinality is maximum is checked separately
/// (see [`max_cardinality`]).
///
/// Complexity: O(m · d + Σ|B|) where `d` is the blossom nesting depth.
///
/// # Errors
/// [`SolverError::CertificateViolated`] naming the first failed condition; [`SolverError::Dimension`] when
/// vector sizes do not match the graph.
pub fn verify_certificate(graph: &WeightedGraph, m: &Matching) -> Result<()> {
    let n = graph.n;
    if m.mate.len() != n || m.mate_edge.len() != n || m.vertex_dual.len() != n {
        return Err(SolverError::Dimension("matching vectors do not match the graph".into()));
    }
    let bad = |s: String| Err(SolverError::CertificateViolated(s));
    let mut weight = 0i64;
    let mut card = 0usize;
    for v in 0..n {
        match (m.mate[v], m.mate_edge[v]) {
            (None, None) => {}
            (Some(u), Some(k)) => {
                let Some(&(a, b, w)) = graph.edges.get(k) else {
                    return bad(format!("vertex {v} matched by unknown edge {k}"));
                };
                let (a, b) = (a as usize, b as usize);
                if !((a == v && b == u) || (a == u && b == v)) || m.mate[u] != Some(v) || m.mate_edge[u] != Some(k) {
                    return bad(format!("vertex {v}: mate {u} and edge {k} are inconsistent"));
                }
                if v < u {
                    weight += w;
                    card += 1;
                }
            }
            _ => return bad(format!("vertex {v}: mate and mate edge disagree")),
        }
    }
    if weight != m.weight || card != m.cardinality {
        return bad(format!("stated weight/cardinality {}/{} but edges give {weight}/{card}", m.weight, m.cardinality));
    }
    // Blossom chains per vertex, from the innermost blossom out (laminarity check included).
    let mut order: Vec<usize> = (0..m.blossoms.len()).collect();
    order.sort_by_key(|&i| m.blossoms[i].vertices.len());
    let mut chain: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &bi in &order {
        let b = &m.blossoms[bi];
        if b.dual < 0 || b.vertices.len().is_multiple_of(2) || b.vertices.len() < 3 {
            return bad(format!("blossom {bi} has dual {} and {} vertices", b.dual, b.vertices.len()));
        }
        if b.vertices.iter().any(|&v| v >= n) || b.vertices.windows(2).any(|w| w[0] >= w[1]) {
            return bad(format!("blossom {bi} has vertices out of range or unsorted"));
        }
        // Laminar: every blossom already holding one of these vertices lies inside this one.
        let mut outers: Vec<usize> = b.vertices.iter().filter_map(|&v| chain[v].last().copied()).collect();
        outers.sort_unstable();
        outers.dedup();
        for last in outers {
            if !m.blossoms[last].vertices.iter().all(|x| b.vertices.binary_search(x).is_ok()) {
                return bad(format!("blossoms {last} and {bi} cross"));
            }
        }
        for &v in &b.vertices {
            chain[v].push(bi);
        }
    }
    let blossom_sum = |u: usize, v: usize| -> i64 {
        // Blossoms containing both: the common outer part of the two chains.
        let (cu, cv) = (&chain[u], &chain[v]);
        let mut s = 0;
        let (mut i, mut j) = (cu.len(), cv.len());
        while i > 0 && j > 0 && cu[i - 1] == cv[j - 1] {
            s += m.blossoms[cu[i - 1]].dual;
            i -= 1;
            j -= 1;
        }
        s
    };
    let y = &m.vertex_dual;
    for (k, &(a, b, w)) in graph.edges.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        let slack = y[a] + y[b] - 2 * w + 2 * blossom_sum(a, b);
        if slack < 0 {
            return bad(format!("edge {k} ({a}, {b}) has negative slack {slack}"));
        }
        if m.mate_edge[a] == Some(k) && slack != 0 {
            return bad(format!("matched edge {k} ({a}, {b}) has slack {slack}"));
        }
    }
    for (bi, b) in m.blossoms.iter().enumerate() {
        if b.dual > 0 {
            let inside =
                b.vertices.iter().filter(|&&v| m.mate[v].is_some_and(|u| b.vertices.binary_search(&u).is_ok())).count();
            if inside + 1 != b.vertices.len() {
                return bad(format!("blossom {bi} with positive dual is not full"));
            }
        }
    }
    let min_y = y.iter().copied().min().unwrap_or(0);
    for (v, &yv) in y.iter().enumerate() {
        if m.mate[v].is_none() {
            let required = match m.objective {
                Objective::MaxWeight => 0,
                Objective::MaxCardinalityThenWeight => min_y,
            };
            if yv != required {
                return bad(format!("unmatched vertex {v} has dual {yv} instead of {required}"));
            }
        }
    }
    if m.objective == Objective::MaxWeight && min_y < 0 {
        return bad(format!("a vertex dual is negative ({min_y})"));
    }
    Ok(())
}

/// Size of a maximum-cardinality matching, by Edmonds' unweighted blossom algorithm (BFS with blossom
/// contraction) — independent of [`max_weight_matching`], used to check its cardinality.
///
/// Complexity: O(n · (n + m)) time (with the base relabelling on each contraction O(n)), O(n + m) memory.
pub fn max_cardinality(graph: &WeightedGraph) -> usize {
    let n = graph.n;
    let mut adj = vec![Vec::new(); n];
    for &(a, b, _) in &graph.edges {
        adj[a as usize].push(b as usize);
        adj[b as usize].push(a as usize);
    }
    let mut mate = vec![NIL; n];
    let mut count = 0;
    let (mut parent, mut base, mut used, mut blossom) = (vec![NIL; n], vec![0; n], vec![false; n], vec![false; n]);
    let lca = |mate: &[usize], base: &[usize], parent: &[usize], mut a: usize, mut b: usize| -> usize {
        let mut seen = vec![false; n];
        loop {
            a = base[a];
            seen[a] = true;
            if mate[a] == NIL {
                break;
            }
            a = parent[mate[a]];
        }
        loop {
            b = base[b];
            if seen[b] {
                return b;
            }
            b = parent[mate[b]];
        }
    };
    for root in 0..n {
        if mate[root] != NIL {
            continue;
        }
        parent.fill(NIL);
        used.fill(false);
        for (i, b) in base.iter_mut().enumerate() {
            *b = i;
        }
        used[root] = true;
        let mut queue = std::collections::VecDeque::from([root]);
        let mut found = NIL;
        'bfs: while let Some(v) = queue.pop_front() {
            for &to in &adj[v] {
                if base[v] == base[to] || mate[v] == to {
                    continue;
                }
                if to == root || (mate[to] != NIL && parent[mate[to]] != NIL) {
                    let cur = lca(&mate, &base, &parent, v, to);
                    blossom.fill(false);
                    for (mut x, child) in [(v, to), (to, v)] {
                        let mut c = child;
                        while base[x] != cur {
                            blossom[base[x]] = true;
                            blossom[base[mate[x]]] = true;
                            parent[x] = c;
                            c = mate[x];
                            x = parent[mate[x]];
                        }
                    }
                    for i in 0..n {
                        if blossom[base[i]] {
                            base[i] = cur;
                            if !used[i] {
                                used[i] = true;
                                queue.push_back(i);
                            }
                        }
                    }
                } else if parent[to] == NIL {
                    parent[to] = v;
                    if mate[to] == NIL {
                        found = to;
                        break 'bfs;
                    }
                    used[mate[to]] = true;
                    queue.push_back(mate[to]);
                }
            }
        }
        let mut v = found;
        while v != NIL {
            let pv = parent[v];
            let ppv = mate[pv];
            mate[v] = pv;
            mate[pv] = v;
            v = ppv;
        }
        if found != NIL {
            count += 1;
        }
    }
    count
}
