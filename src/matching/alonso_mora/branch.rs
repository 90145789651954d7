//! After reduced-cost fixing (`fixing.rs`): a primal selection rounded from the LP, and a depth-first
//! branch and bound over the edges fixing kept, bounded at every node by the Lagrangian bound of the
//! node's subproblem with the same multipliers `π`.
//!
//! A node fixes some requests (each covered by one chosen edge, or ignored) and the vehicles of the
//! chosen edges. What is left is the same ILP over the free requests, the free vehicles, and the edges
//! whose vehicle and requests are all free, so `L(π)` over that is a lower bound on any completion:
//!
//! ```text
//! bound = cost so far + Σ_{r free} (π_r + [r ∉ must] · min(0, c_ko − π_r)) + Σ_{v free} min(0, min_T rc_vT)
//! ```
//!
//! A node whose bound exceeds `best − 1` (costs are integers) is cut. The search branches on the free
//! request with the fewest options (its edges, and ignoring it unless it is must-serve), cheapest
//! reduced cost first; it is exact when it finishes, and stops at a node limit or a deadline otherwise.

use super::fixing::{reduced_cost, Bound};
use super::ilp::{expired, pack, Part, TripProblem};
use std::time::Instant;

/// Nodes the search may expand before it gives up (then the backend ILP takes over).
pub(super) const NODE_LIMIT: u64 = 5_000;

/// The LP solution rounded: the restricted LP's columns by decreasing value (ties by reduced cost,
/// then index), each taken when its vehicle and requests are still free. `None` when that leaves a
/// must-serve request of the part unserved.
pub(super) fn round_lp(p: &TripProblem, part: &Part, bound: &Bound) -> Option<Vec<usize>> {
    let mut order: Vec<(f64, f64, usize)> =
        bound.columns.iter().zip(&bound.x).map(|(&e, &x)| (-x, reduced_cost(p, e, &bound.pi), e)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    let (chosen, r_used) = pack(p, Vec::new(), order.into_iter().map(|(_, _, e)| e));
    part.requests.iter().all(|&r| !p.must[r] || r_used[r]).then_some(chosen)
}

/// The outcome of [`branch_and_bound`].
pub(super) struct Searched {
    /// The best selection found (the incumbent when nothing better was).
    pub chosen: Vec<usize>,
    /// Its value.
    pub value: i64,
    /// Whether the search finished: then `chosen` is optimal over `edges`.
    pub complete: bool,
    /// Nodes expanded.
    pub nodes: u64,
}

/// The best selection over `edges` (which contain `incumbent`, of value `upper`), by branch and bound
/// with `bound`'s multipliers.
#[allow(clippy::too_many_arguments)]
pub(super) fn branch_and_bound(
    p: &TripProblem,
    part: &Part,
    c_ko: i64,
    bound: &Bound,
    edges: &[usize],
    incumbent: &[usize],
    upper: i64,
    deadline: Option<Instant>,
) -> Searched {
    // Local indices: edge k is edges[k], request i is part.requests[i], vehicle j is part.vehicles[j].
    let local_request = |r: usize| part.requests.binary_search(&r).expect("an edge's requests are in its part");
    let local_vehicle = |v: usize| part.vehicles.binary_search(&v).expect("an edge's vehicle is in its part");
    let items: Vec<Item> = edges
        .iter()
        .map(|&e| {
            let t = &p.edges[e];
            Item {
                vehicle: local_vehicle(t.vehicle),
                requests: t.requests.iter().map(|&r| local_request(r)).collect(),
                cost: t.cost,
                rc: reduced_cost(p, e, &bound.pi),
            }
        })
        .collect();
    let mut by_request: Vec<Vec<usize>> = vec![Vec::new(); part.requests.len()];
    for (k, it) in items.iter().enumerate() {
        it.requests.iter().for_each(|&i| by_request[i].push(k));
    }
    for list in &mut by_request {
        list.sort_by(|&a, &b| items[a].rc.total_cmp(&items[b].rc).then(a.cmp(&b)));
    }
    let mut s = Node {
        c_ko,
        pi: part.requests.iter().map(|&r| bound.pi[r]).collect(),
        must: part.requests.iter().map(|&r| p.must[r]).collect(),
        items,
        by_request,
        r_free: vec![true; part.requests.len()],
        v_free: vec![true; part.vehicles.len()],
        v_min: vec![0.0; part.vehicles.len()],
        chosen: Vec::new(),
        best: upper,
        best_chosen: None,
        slack: bound.slack.min(0.25),
        nodes: 0,
        deadline,
        stopped: false,
    };
    s.dfs(0);
    let mut chosen: Vec<usize> = match &s.best_chosen {
        Some(ks) => ks.iter().map(|&k| edges[k]).collect(),
        None => incumbent.to_vec(),
    };
    chosen.sort_unstable();
    Searched { chosen, value: s.best, complete: !s.stopped, nodes: s.nodes }
}

/// An edge of the search, in local indices.
struct Item {
    vehicle: usize,
    requests: Vec<usize>,
    cost: i64,
    rc: f64,
}

struct Node {
    c_ko: i64,
    /// Per local request: `π_r` and whether it is must-serve.
    pi: Vec<f64>,
    must: Vec<bool>,
    items: Vec<Item>,
    /// Per local request, the items covering it, by reduced cost.
    by_request: Vec<Vec<usize>>,
    r_free: Vec<bool>,
    v_free: Vec<bool>,
    /// Scratch: each free vehicle's `min(0, min rc)` over its items still open.
    v_min: Vec<f64>,
    chosen: Vec<usize>,
    best: i64,
    /// The items of the best selection found, if better than the incumbent.
    best_chosen: Option<Vec<usize>>,
    /// The rounding slack of bounds (below 1/2, so that the integer step holds).
    slack: f64,
    nodes: u64,
    deadline: Option<Instant>,
    stopped: bool,
}

impl Node {
    fn open(&self, k: usize) -> bool {
        let it = &self.items[k];
        self.v_free[it.vehicle] && it.requests.iter().all(|&i| self.r_free[i])
    }

    /// `cost`: Σ c of the chosen items plus `c_ko` per ignored request so far.
    fn dfs(&mut self, cost: i64) {
        if self.stopped {
            return;
        }
        self.nodes += 1;
        if self.nodes > NODE_LIMIT || (self.nodes.is_multiple_of(256) && expired(self.deadline)) {
            self.stopped = true;
            return;
        }
        // The node's bound, and the free request with the fewest options.
        self.v_min.iter_mut().for_each(|m| *m = 0.0);
        for k in 0..self.items.len() {
            if self.open(k) {
                let it = &self.items[k];
                self.v_min[it.vehicle] = self.v_min[it.vehicle].min(it.rc);
            }
        }
        let mut bound = cost as f64;
        let mut branch: Option<(usize, usize)> = None;
        for i in (0..self.pi.len()).filter(|&i| self.r_free[i]) {
            bound += self.pi[i] + if self.must[i] { 0.0 } else { (self.c_ko as f64 - self.pi[i]).min(0.0) };
            let options = self.by_request[i].iter().filter(|&&k| self.open(k)).count() + usize::from(!self.must[i]);
            if options == 0 {
                return;
            }
            if branch.is_none_or(|(_, n)| options < n) {
                branch = Some((i, options));
            }
        }
        bound += (0..self.v_free.len()).filter(|&j| self.v_free[j]).map(|j| self.v_min[j]).sum::<f64>();
        if bound - self.slack > (self.best - 1) as f64 {
            return;
        }
        let Some((i, _)) = branch else {
            // Every request decided: a selection, kept when better than the best.
            if cost < self.best {
                self.best = cost;
                self.best_chosen = Some(self.chosen.clone());
            }
            return;
        };
        // Children by reduced cost: the items covering i, and ignoring i (reduced cost c_ko − π_i).
        let ignore_rc = self.c_ko as f64 - self.pi[i];
        let mut ignored_tried = self.must[i];
        let list = std::mem::take(&mut self.by_request[i]);
        for &k in &list {
            if !ignored_tried && ignore_rc < self.items[k].rc {
                ignored_tried = true;
                self.ignore(i, cost);
            }
            if self.open(k) {
                self.take(k, cost);
            }
        }
        if !ignored_tried {
            self.ignore(i, cost);
        }
        self.by_request[i] = list;
    }

    fn take(&mut self, k: usize, cost: i64) {
        let (vehicle, c) = (self.items[k].vehicle, self.items[k].cost);
        self.v_free[vehicle] = false;
        self.items[k].requests.iter().for_each(|&i| self.r_free[i] = false);
        self.chosen.push(k);
        self.dfs(cost.saturating_add(c));
        self.chosen.pop();
        self.v_free[vehicle] = true;
        for q in 0..self.items[k].requests.len() {
            let i = self.items[k].requests[q];
            self.r_free[i] = true;
        }
    }

    fn ignore(&mut self, i: usize, cost: i64) {
        self.r_free[i] = false;
        self.dfs(cost.saturating_add(self.c_ko));
        self.r_free[i] = true;
    }
}
