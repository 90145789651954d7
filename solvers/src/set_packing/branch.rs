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
    let n = part.columns.len();
    let mut columns = Columns {
        group: part.columns.iter().map(|&k| index(local_group(p.columns[k].group))).collect(),
        cost: part.columns.iter().map(|&k| p.columns[k].cost).collect(),
        rc: part.columns.iter().map(|&k| reduced_cost(p, k, &bound.pi)).collect(),
        start: Vec::with_capacity(n + 1),
        item_of: Vec::new(),
        entry_of: Vec::new(),
        item_start: vec![0; part.items.len() + 1],
        by_item: Vec::new(),
        by_group: vec![Vec::new(); part.groups.len()],
        position: vec![0; n],
    };
    // Incidences (column j, item a), numbered column by column.
    for (j, &k) in part.columns.iter().enumerate() {
        columns.start.push(index(columns.item_of.len()));
        for &i in &p.columns[k].items {
            columns.item_of.push(index(local_item(i)));
            columns.entry_of.push(index(j));
        }
    }
    columns.start.push(index(columns.item_of.len()));
    // Each item's region of `by_item` (and of the live lists): its entries, by reduced cost.
    let mut by_item: Vec<Vec<usize>> = vec![Vec::new(); part.items.len()];
    for (k, &a) in columns.item_of.iter().enumerate() {
        by_item[a as usize].push(columns.entry_of[k] as usize);
    }
    let (rc, group) = (&columns.rc, &columns.group);
    let by_rc = |a: &usize, b: &usize| rc[*a].total_cmp(&rc[*b]).then(a.cmp(b));
    for (a, list) in by_item.iter_mut().enumerate() {
        list.sort_by(by_rc);
        columns.item_start[a + 1] = columns.item_start[a] + index(list.len());
    }
    (0..n).for_each(|j| columns.by_group[group[j] as usize].push(j));
    columns.by_group.iter_mut().for_each(|list| list.sort_by(by_rc));
    for list in &columns.by_group {
        list.iter().enumerate().for_each(|(q, &j)| columns.position[j] = q);
    }
    columns.by_item = by_item.concat();
    // The live lists start as every item's incidences, in incidence order.
    let mut live = vec![0; columns.item_of.len()];
    let mut slot = vec![0; columns.item_of.len()];
    let mut live_len = vec![0u32; part.items.len()];
    for (k, &a) in columns.item_of.iter().enumerate() {
        let a = a as usize;
        let q = columns.item_start[a] + live_len[a];
        live[q as usize] = index(k);
        slot[k] = q;
        live_len[a] += 1;
    }
    let mut s = Node {
        penalty,
        pi: part.items.iter().map(|&i| bound.pi[i]).collect(),
        must: part.items.iter().map(|&i| p.must[i]).collect(),
        is_open: vec![true; n],
        columns: &columns,
        live,
        live_len,
        slot,
        first_open: vec![0; part.groups.len()],
        trail: Vec::new(),
        i_free: vec![true; part.items.len()],
        g_free: vec![true; part.groups.len()],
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

/// An index of the search's flat arrays as `u32` (halving their memory, which the search walks at
/// random).
fn index(x: usize) -> u32 {
    u32::try_from(x).expect("a branch-and-bound component has fewer than 2^32 column–item incidences")
}

/// The columns of the search (entries, in local indices), fixed for its duration. An *incidence* is
/// a pair (entry, item it covers); entry `j`'s are `start[j]..start[j + 1]`.
struct Columns {
    group: Vec<u32>,
    cost: Vec<i64>,
    rc: Vec<f64>,
    start: Vec<u32>,
    /// Per incidence, its item and its entry.
    item_of: Vec<u32>,
    entry_of: Vec<u32>,
    /// Item `a`'s region of `by_item` and of the live lists: `item_start[a]..item_start[a + 1]`.
    item_start: Vec<u32>,
    /// Per item (in its region), the entries covering it, by reduced cost (ties by index).
    by_item: Vec<usize>,
    /// Per group, its entries by reduced cost (ties by index).
    by_group: Vec<Vec<usize>>,
    /// Per entry, its position in its group's list.
    position: Vec<usize>,
}

impl Columns {
    fn incidences(&self, j: usize) -> std::ops::Range<usize> {
        self.start[j] as usize..self.start[j + 1] as usize
    }

    fn by_item(&self, a: usize) -> &[usize] {
        &self.by_item[self.item_start[a] as usize..self.item_start[a + 1] as usize]
    }
}

/// The search state. An entry is *open* when its group and all its items are free. Instead of
/// scanning every entry at every node, the open entries are kept as in Knuth's dancing links: each
/// item's live list holds the incidences of its open entries (in any order; the item's options are
/// the list's length), and each group the position of its cheapest open entry in its list by reduced
/// cost. Deciding an item or taking a group closes the open entries it touches, recorded on a trail,
/// and backtracking reopens them in reverse order, which restores every list exactly. A node costs
/// `O(items + groups)` plus the entries its decision closes, where a scan of every entry cost
/// `O(Σ_c |items_c|²)`. The search (its nodes, their order and bounds) is the one the scan gives: the
/// options and minima are the same numbers, and the bound is summed in the same order.
struct Node<'c> {
    penalty: i64,
    /// Per local item: `π_i` and whether it is must.
    pi: Vec<f64>,
    must: Vec<bool>,
    columns: &'c Columns,
    /// Per entry, whether it is open.
    is_open: Vec<bool>,
    /// The live lists: item `a`'s are `live[item_start[a]..item_start[a] + live_len[a]]`.
    live: Vec<u32>,
    live_len: Vec<u32>,
    /// Per incidence, its place in `live` (kept while its entry is closed, for the reopening).
    slot: Vec<u32>,
    /// Per group, the position of its first open entry in `by_group` (the list's length if none).
    first_open: Vec<usize>,
    /// The entries closed, in order.
    trail: Vec<usize>,
    i_free: Vec<bool>,
    g_free: Vec<bool>,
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

impl Node<'_> {
    /// `min(0, min rc)` over group `b`'s open entries.
    fn group_min(&self, b: usize) -> f64 {
        let cols = self.columns;
        cols.by_group[b].get(self.first_open[b]).map_or(0.0, |&j| cols.rc[j].min(0.0))
    }

    /// Closes open entry `j`: out of its items' live lists (the last of each list takes its place),
    /// and past it in its group's list.
    fn close(&mut self, j: usize) {
        let cols = self.columns;
        self.is_open[j] = false;
        self.trail.push(j);
        for k in cols.incidences(j) {
            let a = cols.item_of[k] as usize;
            self.live_len[a] -= 1;
            let (q, last) = (self.slot[k], cols.item_start[a] + self.live_len[a]);
            let moved = self.live[last as usize];
            self.live[q as usize] = moved;
            self.slot[moved as usize] = q;
        }
        let b = cols.group[j] as usize;
        if self.first_open[b] == cols.position[j] {
            let list = &cols.by_group[b];
            let mut q = cols.position[j] + 1;
            while q < list.len() && !self.is_open[list[q]] {
                q += 1;
            }
            self.first_open[b] = q;
        }
    }

    /// Reopens the entries closed since the trail had `mark` of them, last closed first: each
    /// incidence goes back to its place and the entry that took it back to the end.
    fn reopen_to(&mut self, mark: usize) {
        let cols = self.columns;
        while self.trail.len() > mark {
            let j = self.trail.pop().expect("the trail is longer than the mark");
            self.is_open[j] = true;
            for k in cols.incidences(j).rev() {
                let a = cols.item_of[k] as usize;
                let (q, last) = (self.slot[k], cols.item_start[a] + self.live_len[a]);
                let moved = self.live[q as usize];
                self.live[last as usize] = moved;
                self.slot[moved as usize] = last;
                self.live[q as usize] = index(k);
                self.slot[k] = q;
                self.live_len[a] += 1;
            }
            let b = cols.group[j] as usize;
            self.first_open[b] = self.first_open[b].min(cols.position[j]);
        }
    }

    /// Decides item `a`: closes every open entry covering it.
    fn decide_item(&mut self, a: usize) {
        self.i_free[a] = false;
        let start = self.columns.item_start[a] as usize;
        while self.live_len[a] > 0 {
            let k = self.live[start + self.live_len[a] as usize - 1] as usize;
            self.close(self.columns.entry_of[k] as usize);
        }
    }

    /// Takes group `b`: closes its open entries.
    fn take_group(&mut self, b: usize) {
        let cols = self.columns;
        self.g_free[b] = false;
        for q in self.first_open[b]..cols.by_group[b].len() {
            let j = cols.by_group[b][q];
            if self.is_open[j] {
                self.close(j);
            }
        }
    }

    /// Under `debug_assertions`: the open entries, options and minima equal a scan of every entry.
    fn scanned_state_agrees(&self) -> bool {
        let cols = self.columns;
        let open = |j: usize| {
            self.g_free[cols.group[j] as usize] && cols.incidences(j).all(|k| self.i_free[cols.item_of[k] as usize])
        };
        let entries = (0..cols.rc.len()).all(|j| open(j) == self.is_open[j]);
        let lists = (0..self.pi.len()).all(|a| {
            let start = cols.item_start[a] as usize;
            let list = &self.live[start..start + self.live_len[a] as usize];
            let places = list.iter().enumerate().all(|(q, &k)| self.slot[k as usize] as usize == start + q);
            places && cols.by_item(a).iter().filter(|&&j| open(j)).count() == list.len()
        });
        let minima = (0..self.g_free.len()).filter(|&b| self.g_free[b]).all(|b| {
            let scanned = cols.by_group[b].iter().filter(|&&j| open(j)).fold(0.0f64, |m, &j| m.min(cols.rc[j]));
            scanned.partial_cmp(&self.group_min(b)) == Some(std::cmp::Ordering::Equal)
        });
        entries && lists && minima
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
        debug_assert!(self.scanned_state_agrees());
        // The node's bound, and the free item with the fewest options.
        let mut bound = cost as f64;
        let mut branch: Option<(usize, usize)> = None;
        for a in (0..self.pi.len()).filter(|&a| self.i_free[a]) {
            bound += self.pi[a] + if self.must[a] { 0.0 } else { (self.penalty as f64 - self.pi[a]).min(0.0) };
            let options = self.live_len[a] as usize + usize::from(!self.must[a]);
            if options == 0 {
                return;
            }
            if branch.is_none_or(|(_, n)| options < n) {
                branch = Some((a, options));
            }
        }
        bound += (0..self.g_free.len()).filter(|&b| self.g_free[b]).map(|b| self.group_min(b)).sum::<f64>();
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
        let cols = self.columns;
        let uncover_rc = self.penalty as f64 - self.pi[a];
        let mut uncover_tried = self.must[a];
        for &j in cols.by_item(a) {
            if !uncover_tried && uncover_rc < cols.rc[j] {
                uncover_tried = true;
                self.uncover(a, cost);
            }
            if self.is_open[j] {
                self.take(j, cost);
            }
        }
        if !uncover_tried {
            self.uncover(a, cost);
        }
    }

    fn take(&mut self, j: usize, cost: i64) {
        let cols = self.columns;
        let (group, mark) = (cols.group[j] as usize, self.trail.len());
        self.take_group(group);
        cols.incidences(j).for_each(|k| self.decide_item(cols.item_of[k] as usize));
        self.chosen.push(j);
        self.dfs(cost.saturating_add(cols.cost[j]));
        self.chosen.pop();
        self.reopen_to(mark);
        cols.incidences(j).for_each(|k| self.i_free[cols.item_of[k] as usize] = true);
        self.g_free[group] = true;
    }

    fn uncover(&mut self, a: usize, cost: i64) {
        let mark = self.trail.len();
        self.decide_item(a);
        self.dfs(cost.saturating_add(self.penalty));
        self.reopen_to(mark);
        self.i_free[a] = true;
    }
}
