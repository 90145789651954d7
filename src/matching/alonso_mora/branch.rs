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
use super::ilp::{Part, TripProblem};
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
    let mut v_used = vec![false; p.vehicles];
    let mut r_used = vec![false; p.must.len()];
    let mut chosen = Vec::new();
    for (_, _, e) in order {
        let t = &p.edges[e];
        if !v_used[t.vehicle] && t.requests.iter().all(|&r| !r_used[r]) {
            v_used[t.vehicle] = true;
            t.requests.iter().for_each(|&r| r_used[r] = true);
            chosen.push(e);
        }
    }
    chosen.sort_unstable();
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

/// The best selection over `edges` (which contain `incumbent`, of value `upper`), by branch and bound.
#[allow(clippy::too_many_arguments)]
pub(super) fn branch_and_bound(
    p: &TripProblem,
    part: &Part,
    c_ko: i64,
    pi: &[f64],
    edges: &[usize],
    incumbent: &[usize],
    upper: i64,
    deadline: Option<Instant>,
) -> Searched {
    let mut by_request: Vec<Vec<usize>> = vec![Vec::new(); p.must.len()];
    for &e in edges {
        p.edges[e].requests.iter().for_each(|&r| by_request[r].push(e));
    }
    let mut rc = vec![0.0; p.edges.len()];
    for &e in edges {
        rc[e] = reduced_cost(p, e, pi);
    }
    for list in &mut by_request {
        list.sort_by(|&a, &b| rc[a].total_cmp(&rc[b]).then(a.cmp(&b)));
    }
    let scale = 1e-9 * (upper.unsigned_abs() as f64 + 1.0) + 1e-6;
    let mut s = Node {
        p,
        c_ko,
        pi,
        edges,
        by_request,
        rc,
        requests: &part.requests,
        vehicles: &part.vehicles,
        r_free: vec![true; p.must.len()],
        v_free: vec![true; p.vehicles],
        chosen: Vec::new(),
        best: upper,
        best_chosen: incumbent.to_vec(),
        slack: scale,
        nodes: 0,
        deadline,
        stopped: false,
        v_min: vec![0.0; p.vehicles],
    };
    s.dfs(0);
    let mut chosen = s.best_chosen;
    chosen.sort_unstable();
    Searched { chosen, value: s.best, complete: !s.stopped, nodes: s.nodes }
}

struct Node<'a> {
    p: &'a TripProblem,
    c_ko: i64,
    pi: &'a [f64],
    edges: &'a [usize],
    /// Per request, the edges covering it, by reduced cost.
    by_request: Vec<Vec<usize>>,
    /// Reduced cost per edge of the problem (0 outside `edges`).
    rc: Vec<f64>,
    requests: &'a [usize],
    vehicles: &'a [usize],
    r_free: Vec<bool>,
    v_free: Vec<bool>,
    chosen: Vec<usize>,
    best: i64,
    best_chosen: Vec<usize>,
    slack: f64,
    nodes: u64,
    deadline: Option<Instant>,
    stopped: bool,
    /// Scratch: each free vehicle's `min(0, min rc)` over its edges still open.
    v_min: Vec<f64>,
}

impl Node<'_> {
    fn open(&self, e: usize) -> bool {
        let t = &self.p.edges[e];
        self.v_free[t.vehicle] && t.requests.iter().all(|&r| self.r_free[r])
    }

    /// `cost`: Σ c of the chosen edges plus `c_ko` per ignored request so far.
    fn dfs(&mut self, cost: i64) {
        if self.stopped {
            return;
        }
        self.nodes += 1;
        if self.nodes >= NODE_LIMIT
            || (self.nodes.is_multiple_of(256) && self.deadline.is_some_and(|d| Instant::now() >= d))
        {
            self.stopped = true;
            return;
        }
        // The node's bound, and the free request with the fewest options.
        for &v in self.vehicles {
            self.v_min[v] = 0.0;
        }
        for &e in self.edges {
            if self.open(e) {
                let v = self.p.edges[e].vehicle;
                self.v_min[v] = self.v_min[v].min(self.rc[e]);
            }
        }
        let mut bound = cost as f64;
        let mut branch: Option<(usize, usize)> = None;
        for &r in self.requests.iter().filter(|&&r| self.r_free[r]) {
            bound += self.pi[r] + if self.p.must[r] { 0.0 } else { (self.c_ko as f64 - self.pi[r]).min(0.0) };
            let options = self.by_request[r].iter().filter(|&&e| self.open(e)).count() + usize::from(!self.p.must[r]);
            if options == 0 {
                return;
            }
            if branch.is_none_or(|(_, k)| options < k) {
                branch = Some((r, options));
            }
        }
        bound += self.vehicles.iter().filter(|&&v| self.v_free[v]).map(|&v| self.v_min[v]).sum::<f64>();
        if bound > (self.best - 1) as f64 + self.slack {
            return;
        }
        let Some((r, _)) = branch else {
            // Every request decided: a selection better than the best.
            self.best = cost;
            self.best_chosen.clone_from(&self.chosen);
            return;
        };
        // Children by reduced cost: the edges covering r, and ignoring r (reduced cost c_ko − π_r).
        let ignore_rc = self.c_ko as f64 - self.pi[r];
        let mut ignored_tried = self.p.must[r];
        let list = std::mem::take(&mut self.by_request[r]);
        for &e in &list {
            if !ignored_tried && ignore_rc < self.rc[e] {
                ignored_tried = true;
                self.ignore(r, cost);
            }
            if !self.open(e) {
                continue;
            }
            self.take(e, cost);
        }
        if !ignored_tried {
            self.ignore(r, cost);
        }
        self.by_request[r] = list;
    }

    fn take(&mut self, e: usize, cost: i64) {
        let t = &self.p.edges[e];
        self.v_free[t.vehicle] = false;
        t.requests.iter().for_each(|&q| self.r_free[q] = false);
        self.chosen.push(e);
        self.dfs(cost + t.cost);
        self.chosen.pop();
        self.v_free[t.vehicle] = true;
        t.requests.iter().for_each(|&q| self.r_free[q] = true);
    }

    fn ignore(&mut self, r: usize, cost: i64) {
        self.r_free[r] = false;
        self.dfs(cost + self.c_ko);
        self.r_free[r] = true;
    }
}
