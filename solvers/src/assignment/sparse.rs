//! Successive shortest augmenting paths on the sparse structure (Dijkstra with a radix heap), in the fast
//! row-by-row order when it is exact and in the all-free-rows order otherwise.

use super::jv::{augmenting_row_reduction, column_reduction, reduction_transfer};
use super::{Assignment, SparseCosts, INF, NONE};
use crate::radix::RadixHeap;

pub(super) fn solve_oriented(costs: &SparseCosts) -> Assignment {
    row_by_row(costs).unwrap_or_else(|| all_free_rows(costs))
}

/// Dijkstra workspace shared by both orders. No "finalised" flags: reduced costs are non-negative, so a
/// finalised column's distance is never improved again, and every heap entry carries a distinct distance
/// of its column (pushed only on strict improvement), so only stale entries (`d > dist`) are skipped.
struct Workspace {
    dist: Vec<i64>,
    pred: Vec<u32>,
    touched: Vec<u32>,
    finalized: Vec<u32>,
    /// Keyed by `2·distance + [column matched]`: among equal distances a free column pops first.
    heap: RadixHeap<u32>,
    /// A free column reached at the current minimum distance: it ends the search at once.
    sink: Option<(usize, i64)>,
}

impl Workspace {
    fn new(n_cols: usize) -> Self {
        Self {
            dist: vec![INF; n_cols],
            pred: vec![NONE; n_cols],
            touched: Vec::new(),
            finalized: Vec::new(),
            heap: RadixHeap::new(),
            sink: None,
        }
    }

    /// After a shortest-path search of length `big_d`: every finalised column `j` (distance `d_j`) and
    /// the row matched to it move their potentials by `d_j − big_d`, which keeps every reduced cost
    /// non-negative and makes the path just found tight.
    fn update_potentials(&self, big_d: i64, u: &mut [i64], v: &mut [i64], col_match: &[u32]) {
        for &j in &self.finalized {
            let j = j as usize;
            let dj = self.dist[j];
            v[j] += dj - big_d;
            let k = col_match[j];
            if k != NONE {
                u[k as usize] += big_d - dj;
            }
        }
    }

    fn reset(&mut self) {
        for &j in &self.touched {
            self.dist[j as usize] = INF;
            self.pred[j as usize] = NONE;
        }
        self.touched.clear();
        self.finalized.clear();
        self.heap.clear();
        self.sink = None;
    }

    #[inline]
    fn relax(&mut self, costs: &SparseCosts, r: usize, dr: i64, ur: i64, v: &[i64], col_match: &[u32]) {
        // Equal-length views: one index check per column serves all four arrays.
        let m = self.dist.len();
        let (dist, pred, v, col_match) = (&mut self.dist[..m], &mut self.pred[..m], &v[..m], &col_match[..m]);
        let range = costs.range(r);
        for (&j, &c) in costs.col[range.clone()].iter().zip(&costs.cost[range]) {
            let j = j as usize;
            let nd = dr + c - ur - v[j];
            if nd < dist[j] {
                if dist[j] == INF {
                    self.touched.push(j as u32);
                }
                dist[j] = nd;
                pred[j] = r as u32;
                let matched = col_match[j] != NONE;
                if !matched && nd == dr {
                    // Nothing is closer than the row being relaxed: a shortest path ends here (and its key
                    // would lie below the last one popped).
                    self.sink.get_or_insert((j, nd));
                } else {
                    self.heap.push(2 * nd as u64 + u64::from(matched), j as u32);
                }
            }
        }
    }

    /// Pops until a free column is finalized; returns it and its distance.
    fn run(&mut self, costs: &SparseCosts, u: &[i64], v: &[i64], col_match: &[u32]) -> Option<(usize, i64)> {
        loop {
            if let Some((j, d)) = self.sink.take() {
                self.finalized.push(j as u32);
                return Some((j, d));
            }
            let (key, j) = self.heap.pop()?;
            let (d, j) = ((key / 2) as i64, j as usize);
            if d > self.dist[j] {
                continue;
            }
            self.finalized.push(j as u32);
            let k = col_match[j];
            if k == NONE {
                return Some((j, d));
            }
            self.relax(costs, k as usize, d, u[k as usize], v, col_match);
        }
    }
}

fn augment(pred: &[u32], row_match: &mut [u32], col_match: &mut [u32], sink: usize) {
    let mut j = sink;
    loop {
        let r = pred[j] as usize;
        let previous = row_match[r];
        row_match[r] = j as u32;
        col_match[j] = r as u32;
        if previous == NONE {
            break;
        }
        j = previous as usize;
    }
}

fn total(costs: &SparseCosts, row_match: &[u32]) -> i64 {
    row_match
        .iter()
        .enumerate()
        .filter(|(_, &j)| j != NONE)
        .map(|(i, &j)| costs.get(i, j as usize).expect("matched pair is an entry"))
        .sum()
}

/// Row-by-row augmentation; `None` as soon as a non-isolated row cannot be augmented.
fn row_by_row(costs: &SparseCosts) -> Option<Assignment> {
    let (n, m) = (costs.n_rows, costs.n_cols);
    let mut u = vec![0i64; n];
    let mut v = vec![0i64; m];
    let mut row_match = vec![NONE; n];
    let mut col_match = vec![NONE; m];
    let mut ws = Workspace::new(m);
    // The JV initialisation leaves free columns at unequal potentials, harmless only when the final matching
    // is perfect: square, and no isolated row or column (otherwise some column stays free).
    let no_isolated_col = || {
        let mut seen = vec![false; m];
        costs.col.iter().for_each(|&j| seen[j as usize] = true);
        seen.iter().all(|&x| x)
    };
    if n == m && (0..n).all(|i| !costs.range(i).is_empty()) && no_isolated_col() {
        column_reduction(costs, &mut v, &mut row_match, &mut col_match);
        reduction_transfer(costs, &mut u, &mut v, &row_match);
        augmenting_row_reduction(costs, &mut u, &mut v, &mut row_match, &mut col_match);
    }
    for i in 0..n {
        let range = costs.range(i);
        if range.is_empty() || row_match[i] != NONE {
            continue;
        }
        // The new row's potential makes its cheapest reduced edge tight.
        u[i] = range.clone().map(|k| costs.cost[k] - v[costs.col[k] as usize]).min().unwrap_or(0);
        ws.relax(costs, i, 0, u[i], &v, &col_match);
        let (sink, big_d) = ws.run(costs, &u, &v, &col_match)?;
        u[i] += big_d;
        ws.update_potentials(big_d, &mut u, &mut v, &col_match);
        augment(&ws.pred, &mut row_match, &mut col_match, sink);
        ws.reset();
    }
    let cost = total(costs, &row_match);
    Some(Assignment::from_raw(&row_match, m, cost, u, v))
}

/// Successive shortest paths from all free rows at once (the exact min-cost-flow order).
fn all_free_rows(costs: &SparseCosts) -> Assignment {
    let (n, m) = (costs.n_rows, costs.n_cols);
    let c_min = costs.cost.iter().copied().min().unwrap_or(0);
    let mut free_u = 0i64;
    let mut u = vec![0i64; n];
    let mut v = vec![c_min; m];
    let mut row_match = vec![NONE; n];
    let mut col_match = vec![NONE; m];
    let mut ws = Workspace::new(m);
    let mut free_rows: Vec<usize> = (0..n).filter(|&i| !costs.range(i).is_empty()).collect();
    loop {
        for &r in &free_rows {
            ws.relax(costs, r, 0, free_u, &v, &col_match);
        }
        let Some((sink, big_d)) = ws.run(costs, &u, &v, &col_match) else {
            break;
        };
        free_u += big_d;
        ws.update_potentials(big_d, &mut u, &mut v, &col_match);
        // Free rows were the sources at distance 0: all of them move to the new common potential.
        for &r in &free_rows {
            u[r] = free_u;
        }
        augment(&ws.pred, &mut row_match, &mut col_match, sink);
        ws.reset();
        free_rows.retain(|&r| row_match[r] == NONE);
    }
    for (i, ui) in u.iter_mut().enumerate() {
        if row_match[i] == NONE {
            *ui = free_u;
        }
    }
    let cost = total(costs, &row_match);
    Assignment::from_raw(&row_match, m, cost, u, v)
}
