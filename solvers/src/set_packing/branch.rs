//! After reduced-cost fixing: a primal selection rounded from the LP, and a depth-first branch and
//! bound over the columns fixing kept, bounded at every node by the Lagrangian bound of the node's
//! subproblem with the same multipliers `π`.
//!
//! A node fixes some items (each covered by one chosen column, or left uncovered) and the groups of the
//! chosen columns. What is left is the same problem over the free items, the free groups, and the
//! columns whose group and items are all free, so `L(π)` over that is a lower bound on any completion:
//!
//! ```text
//! bound = cost so far + Σ_{i free} (π_i + [i ∉ must] · min(0, P − π_i)) + Σ_{g free} min(0, min_c rc_c)
//! ```
//!
//! A node whose bound exceeds `best − 1` (costs are integers) is cut. The search branches on the free
//! item with the fewest options (its columns, and leaving it uncovered unless it is must), cheapest
//! reduced cost first; it is exact when it finishes, and stops at a node limit (deterministic) or a
//! deadline otherwise.

use super::bound::{reduced_cost, Bound};
use super::{pack, Part, SetPacking};
use std::time::Instant;

/// The LP solution rounded: the restricted LP's columns by decreasing value (ties by reduced cost,
/// then index), each taken when its group and items are still free. `None` when that leaves a must
/// item of the part uncovered.
pub fn round_lp(p: &SetPacking, part: &Part, bound: &Bound) -> Option<Vec<usize>> {
    let mut order: Vec<(f64, f64, usize)> =
        bound.columns.iter().zip(&bound.x).map(|(&k, &x)| (-x, reduced_cost(p, k, &bound.pi), k)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    let (chosen, used) = pack(p, Vec::new(), order.into_iter().map(|(_, _, k)| k));
    part.items.iter().all(|&i| !p.must[i] || used[i]).then_some(chosen)
}

/// The outcome of [`branch_and_bound`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Searched {
    /// The best selection found (the incumbent when nothing better was).
    pub chosen: Vec<usize>,
    /// Its value.
    pub value: i64,
    /// Whether the search finished: then `chosen` is optimal over the columns searched.
    pub complete: bool,
    /// Nodes expanded.
    pub nodes: u64,
}

/// The best selection of `part` over its columns (which contain `incumbent`, of value `upper`), by
/// branch and bound with `bound`'s multipliers, under `penalty`, expanding at most `node_limit` nodes
/// and stopping at `deadline`.
#[allow(clippy::too_many_arguments)]
pub fn branch_and_bound(
    p: &SetPacking,
    part: &Part,
    penalty: i64,
    bound: &Bound,
    incumbent: &[usize],
    upper: i64,
    node_limit: u64,
    deadline: Option<Instant>,
) -> Searched {
    // Local indices: column j is part.columns[j], item a is part.items[a], group b is part.groups[b].
    let local_item = |i: usize| part.items.binary_search(&i).expect("a column's items are in its part");
    let local_group = |g: usize| part.groups.binary_search(&g).expect("a column's group is in its part");
    let items: Vec<Entry> = part
        .columns
        .iter()
        .map(|&k| {
            let c = &p.columns[k];
            Entry {
                group: local_group(c.group),
                items: c.items.iter().map(|&i| local_item(i)).collect(),
                cost: c.cost,
                rc: reduced_cost(p, k, &bound.pi),
            }
        })
        .collect();
    let mut by_item: Vec<Vec<usize>> = vec![Vec::new(); part.items.len()];
    for (j, it) in items.iter().enumerate() {
        it.items.iter().for_each(|&a| by_item[a].push(j));
    }
    for list in &mut by_item {
        list.sort_by(|&a, &b| items[a].rc.total_cmp(&items[b].rc).then(a.cmp(&b)));
    }
    let mut s = Node {
        penalty,
        pi: part.items.iter().map(|&i| bound.pi[i]).collect(),
        must: part.items.iter().map(|&i| p.must[i]).collect(),
        entries: items,
        by_item,
        i_free: vec![true; part.items.len()],
        g_free: vec![true; part.groups.len()],
        g_min: vec![0.0; part.groups.len()],
        chosen: Vec::new(),
        best: upper,
        best_chosen: None,
        slack: bound.slack.min(0.25),
        nodes: 0,
        node_limit,
        deadline,
        stopped: false,
    };
    s.dfs(0);
    let mut chosen: Vec<usize> = match &s.best_chosen {
        Some(js) => js.iter().map(|&j| part.columns[j]).collect(),
        None => incumbent.to_vec(),
    };
    chosen.sort_unstable();
    Searched { chosen, value: s.best, complete: !s.stopped, nodes: s.nodes }
}

/// A column of the search, in local indices.
struct Entry {
    group: usize,
    items: Vec<usize>,
    cost: i64,
    rc: f64,
}

struct Node {
    penalty: i64,
    /// Per local item: `π_i` and whether it is must.
    pi: Vec<f64>,
    must: Vec<bool>,
    entries: Vec<Entry>,
    /// Per local item, the entries covering it, by reduced cost.
    by_item: Vec<Vec<usize>>,
    i_free: Vec<bool>,
    g_free: Vec<bool>,
    /// Scratch: each free group's `min(0, min rc)` over its entries still open.
    g_min: Vec<f64>,
    chosen: Vec<usize>,
    best: i64,
    /// The entries of the best selection found, if better than the incumbent.
    best_chosen: Option<Vec<usize>>,
    /// The rounding slack of bounds (below 1/2, so that the integer step holds).
    slack: f64,
    nodes: u64,
    node_limit: u64,
    deadline: Option<Instant>,
    stopped: bool,
}

impl Node {
    fn open(&self, j: usize) -> bool {
        let e = &self.entries[j];
        self.g_free[e.group] && e.items.iter().all(|&a| self.i_free[a])
    }

    /// `cost`: Σ cost of the chosen entries plus the penalty per item left uncovered so far.
    fn dfs(&mut self, cost: i64) {
        if self.stopped {
            return;
        }
        self.nodes += 1;
        let late = self.nodes.is_multiple_of(256) && self.deadline.is_some_and(|d| Instant::now() >= d);
        if self.nodes > self.node_limit || late {
            self.stopped = true;
            return;
        }
        // The node's bound, and the free item with the fewest options.
        self.g_min.iter_mut().for_each(|m| *m = 0.0);
        for j in 0..self.entries.len() {
            if self.open(j) {
                let e = &self.entries[j];
                self.g_min[e.group] = self.g_min[e.group].min(e.rc);
            }
        }
        let mut bound = cost as f64;
        let mut branch: Option<(usize, usize)> = None;
        for a in (0..self.pi.len()).filter(|&a| self.i_free[a]) {
            bound += self.pi[a] + if self.must[a] { 0.0 } else { (self.penalty as f64 - self.pi[a]).min(0.0) };
            let options = self.by_item[a].iter().filter(|&&j| self.open(j)).count() + usize::from(!self.must[a]);
            if options == 0 {
                return;
            }
            if branch.is_none_or(|(_, n)| options < n) {
                branch = Some((a, options));
            }
        }
        bound += (0..self.g_free.len()).filter(|&b| self.g_free[b]).map(|b| self.g_min[b]).sum::<f64>();
        if bound - self.slack > (self.best - 1) as f64 {
            return;
        }
        let Some((a, _)) = branch else {
            // Every item decided: a selection, kept when better than the best.
            if cost < self.best {
                self.best = cost;
                self.best_chosen = Some(self.chosen.clone());
            }
            return;
        };
        // Children by reduced cost: the entries covering a, and leaving a uncovered (P − π_a).
        let uncover_rc = self.penalty as f64 - self.pi[a];
        let mut uncover_tried = self.must[a];
        let list = std::mem::take(&mut self.by_item[a]);
        for &j in &list {
            if !uncover_tried && uncover_rc < self.entries[j].rc {
                uncover_tried = true;
                self.uncover(a, cost);
            }
            if self.open(j) {
                self.take(j, cost);
            }
        }
        if !uncover_tried {
            self.uncover(a, cost);
        }
        self.by_item[a] = list;
    }

    fn take(&mut self, j: usize, cost: i64) {
        let (group, c) = (self.entries[j].group, self.entries[j].cost);
        self.g_free[group] = false;
        self.entries[j].items.iter().for_each(|&a| self.i_free[a] = false);
        self.chosen.push(j);
        self.dfs(cost.saturating_add(c));
        self.chosen.pop();
        self.g_free[group] = true;
        for q in 0..self.entries[j].items.len() {
            let a = self.entries[j].items[q];
            self.i_free[a] = true;
        }
    }

    fn uncover(&mut self, a: usize, cost: i64) {
        self.i_free[a] = false;
        self.dfs(cost.saturating_add(self.penalty));
        self.i_free[a] = true;
    }
}
