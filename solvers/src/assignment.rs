//! Rectangular linear assignment with integer costs: **maximum cardinality first, then minimum total cost**.
//!
//! Only the allowed (row, column) pairs exist ([`SparseCosts`], a CSR structure). The solvers are successive
//! shortest augmenting paths (Jonker–Volgenant-style Hungarian method) with Dijkstra on reduced costs
//! `c_ij − u_i − v_j ≥ 0`, and they return the dual potentials `(u, v)` as an optimality certificate that
//! [`verify_certificate`] checks independently (it runs after every solve under `debug_assertions`).
//!
//! Why the result is lexicographically optimal without a big-M: view the problem as a min-cost flow from a
//! source `s` through every row to every column to a sink `t`. Successive shortest `s`–`t` paths (from *all*
//! free rows at once) give a minimum-cost flow of every value `k = 1, 2, …`, and they stop exactly at the
//! maximum flow, i.e. the maximum cardinality. Hence the last flow is the cheapest maximum-cardinality matching.
//! Augmenting from one row at a time (the classic Hungarian order) is *not* enough when some rows stay
//! unmatched: with edges `A–X` cost 10 and `B–X` cost 1, processing `A` first and skipping `B` keeps cost 10.
//! So the solver first tries the fast row-by-row order, which is exact when every non-isolated row gets
//! matched (optimal among matchings covering all rows), and falls back to the all-free-rows order otherwise.
//!
//! Certificate (derived from the flow potentials): `c_ij − u_i − v_j ≥ 0` on every edge, `= 0` on matched
//! edges, `max u(matched rows) ≤ min u(free rows)`, `max v(matched cols) ≤ min v(free cols)` (isolated rows
//! and columns excepted) and no augmenting path. For any matching `M'` of the same size `k`, writing
//! `u = U + α`, `v = V + β`, `cost(M') ≥ k(U+V) + Σ_{M'} α + Σ_{M'} β ≥ cost(M)`.

use crate::error::{Result, SolverError};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

const NONE: u32 = u32::MAX;
const INF: i64 = i64::MAX / 2;

/// Sparse cost structure of a rectangular assignment problem in compressed sparse rows (CSR).
///
/// Built once and validated; parallel entries for the same (row, column) keep the cheapest cost. Each row's
/// entries are sorted by column, so iteration order is deterministic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SparseCosts {
    n_rows: usize,
    n_cols: usize,
    row_start: Vec<usize>,
    col: Vec<u32>,
    cost: Vec<i64>,
}

/// The largest cost magnitude accepted for an instance with `n_rows + n_cols = n` (keeps every potential and
/// path length well inside `i64`).
pub fn cost_limit(n_rows: usize, n_cols: usize) -> i64 {
    (i64::MAX / 8) / (n_rows as i64 + n_cols as i64 + 2)
}

fn check_cost(value: i64, limit: i64) -> Result<()> {
    if value.unsigned_abs() > limit.unsigned_abs() {
        return Err(SolverError::CostOutOfRange { value, limit });
    }
    Ok(())
}

impl SparseCosts {
    /// Builds the structure from `(row, column, cost)` triples.
    ///
    /// Complexity: O(E log E) for E triples.
    ///
    /// # Errors
    /// [`SolverError::IndexOutOfRange`] for a row or column outside the sizes, [`SolverError::CostOutOfRange`]
    /// for a cost above [`cost_limit`], [`SolverError::Dimension`] when a size exceeds `u32::MAX - 1`.
    ///
    /// # Example
    /// ```
    /// use ridematch_solvers::assignment::{solve_sparse, SparseCosts};
    /// let c = SparseCosts::from_triples(2, 1, &[(0, 0, 10), (1, 0, 1)]).unwrap();
    /// let a = solve_sparse(&c);
    /// assert_eq!((a.cardinality, a.total_cost), (1, 1));
    /// assert_eq!(a.row_to_col, vec![None, Some(0)]);
    /// ```
    pub fn from_triples(n_rows: usize, n_cols: usize, triples: &[(usize, usize, i64)]) -> Result<Self> {
        if n_rows >= NONE as usize || n_cols >= NONE as usize {
            return Err(SolverError::Dimension(format!("{n_rows}x{n_cols} exceeds u32 indices")));
        }
        let limit = cost_limit(n_rows, n_cols);
        let mut sorted = Vec::with_capacity(triples.len());
        for &(r, c, w) in triples {
            if r >= n_rows {
                return Err(SolverError::IndexOutOfRange { what: "row", index: r, bound: n_rows });
            }
            if c >= n_cols {
                return Err(SolverError::IndexOutOfRange { what: "column", index: c, bound: n_cols });
            }
            check_cost(w, limit)?;
            sorted.push((r as u32, c as u32, w));
        }
        sorted.sort_unstable();
        sorted.dedup_by(|later, earlier| later.0 == earlier.0 && later.1 == earlier.1);
        let mut row_start = vec![0usize; n_rows + 1];
        for &(r, _, _) in &sorted {
            row_start[r as usize + 1] += 1;
        }
        for i in 0..n_rows {
            row_start[i + 1] += row_start[i];
        }
        Ok(Self {
            n_rows,
            n_cols,
            row_start,
            col: sorted.iter().map(|t| t.1).collect(),
            cost: sorted.iter().map(|t| t.2).collect(),
        })
    }

    /// Builds the complete structure of a dense row-major `n_rows × n_cols` matrix.
    ///
    /// Complexity: O(n_rows · n_cols).
    ///
    /// # Errors
    /// [`SolverError::Dimension`] when `costs.len() != n_rows * n_cols`; [`SolverError::CostOutOfRange`].
    pub fn from_dense(n_rows: usize, n_cols: usize, costs: &[i64]) -> Result<Self> {
        check_dense(n_rows, n_cols, costs)?;
        let row_start = (0..=n_rows).map(|i| i * n_cols).collect();
        let col = (0..n_rows).flat_map(|_| 0..n_cols as u32).collect();
        Ok(Self { n_rows, n_cols, row_start, col, cost: costs.to_vec() })
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Number of columns.
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// Number of allowed pairs (after merging parallel entries).
    pub fn n_entries(&self) -> usize {
        self.col.len()
    }

    /// The allowed `(column, cost)` pairs of row `i`, by increasing column. Panics if `i >= n_rows`.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, i64)> + '_ {
        let range = self.row_start[i]..self.row_start[i + 1];
        self.col[range.clone()].iter().zip(&self.cost[range]).map(|(&c, &w)| (c as usize, w))
    }

    /// The cost of pair `(i, j)` if it is allowed. Complexity O(log deg(i)).
    pub fn get(&self, i: usize, j: usize) -> Option<i64> {
        let range = self.row_start[i]..self.row_start[i + 1];
        let cols = &self.col[range.clone()];
        cols.binary_search(&(j as u32)).ok().map(|k| self.cost[range.start + k])
    }

    /// The transposed structure (columns become rows). Complexity O(E + n_rows + n_cols).
    pub fn transpose(&self) -> Self {
        let mut row_start = vec![0usize; self.n_cols + 1];
        for &c in &self.col {
            row_start[c as usize + 1] += 1;
        }
        for j in 0..self.n_cols {
            row_start[j + 1] += row_start[j];
        }
        let mut next = row_start.clone();
        let mut col = vec![0u32; self.col.len()];
        let mut cost = vec![0i64; self.col.len()];
        for i in 0..self.n_rows {
            for k in self.row_start[i]..self.row_start[i + 1] {
                let j = self.col[k] as usize;
                col[next[j]] = i as u32;
                cost[next[j]] = self.cost[k];
                next[j] += 1;
            }
        }
        Self { n_rows: self.n_cols, n_cols: self.n_rows, row_start, col, cost }
    }

    fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i]..self.row_start[i + 1]
    }
}

fn check_dense(n_rows: usize, n_cols: usize, costs: &[i64]) -> Result<()> {
    if n_rows.checked_mul(n_cols) != Some(costs.len()) {
        return Err(SolverError::Dimension(format!("{} costs for a {n_rows}x{n_cols} matrix", costs.len())));
    }
    if n_rows >= NONE as usize || n_cols >= NONE as usize {
        return Err(SolverError::Dimension(format!("{n_rows}x{n_cols} exceeds u32 indices")));
    }
    let limit = cost_limit(n_rows, n_cols);
    costs.iter().try_for_each(|&w| check_cost(w, limit))
}

/// A lexicographically optimal assignment with its certificate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Assignment {
    /// Column assigned to each row, if any.
    pub row_to_col: Vec<Option<usize>>,
    /// Row assigned to each column, if any.
    pub col_to_row: Vec<Option<usize>>,
    /// Number of matched pairs (the maximum possible).
    pub cardinality: usize,
    /// Total cost of the matched pairs (the minimum among maximum-cardinality matchings).
    pub total_cost: i64,
    /// Row potentials `u` of the certificate.
    pub row_potential: Vec<i64>,
    /// Column potentials `v` of the certificate.
    pub col_potential: Vec<i64>,
}

impl Assignment {
    /// The matched pairs `(row, column)` by increasing row.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        self.row_to_col.iter().enumerate().filter_map(|(i, c)| c.map(|j| (i, j))).collect()
    }

    fn from_raw(row_match: &[u32], n_cols: usize, total_cost: i64, u: Vec<i64>, v: Vec<i64>) -> Self {
        let mut col_to_row = vec![None; n_cols];
        let row_to_col: Vec<Option<usize>> = row_match
            .iter()
            .enumerate()
            .map(|(i, &j)| {
                (j != NONE).then(|| {
                    col_to_row[j as usize] = Some(i);
                    j as usize
                })
            })
            .collect();
        let cardinality = row_to_col.iter().flatten().count();
        Self { row_to_col, col_to_row, cardinality, total_cost, row_potential: u, col_potential: v }
    }

    fn transposed(self) -> Self {
        Self {
            row_to_col: self.col_to_row,
            col_to_row: self.row_to_col,
            cardinality: self.cardinality,
            total_cost: self.total_cost,
            row_potential: self.col_potential,
            col_potential: self.row_potential,
        }
    }
}

/// Solves the sparse rectangular assignment problem: maximum cardinality, then minimum total cost.
///
/// Complexity: when every non-isolated row of the smaller side can be matched (the usual case, e.g. a
/// perfect matching exists), one Dijkstra per row over the part of the graph it explores, O(n · (E + n) log n)
/// worst case and far less in practice. Otherwise the all-free-rows order runs, O(k · (E + n log n)) for
/// `k` matched pairs.
///
/// Never fails: the structure was validated when built. Under `debug_assertions` the certificate is verified
/// and a violation panics (it would be a bug in this module).
pub fn solve_sparse(costs: &SparseCosts) -> Assignment {
    let result = if costs.n_rows > costs.n_cols {
        let t = costs.transpose();
        solve_oriented(&t).transposed()
    } else {
        solve_oriented(costs)
    };
    debug_assert_eq!(verify_certificate(costs, &result), Ok(()));
    result
}

fn solve_oriented(costs: &SparseCosts) -> Assignment {
    row_by_row(costs).unwrap_or_else(|| all_free_rows(costs))
}

/// Dijkstra workspace shared by both orders.
struct Workspace {
    dist: Vec<i64>,
    pred: Vec<u32>,
    done: Vec<bool>,
    touched: Vec<u32>,
    finalized: Vec<u32>,
    heap: BinaryHeap<Reverse<(i64, bool, u32)>>,
}

impl Workspace {
    fn new(n_cols: usize) -> Self {
        Self {
            dist: vec![INF; n_cols],
            pred: vec![NONE; n_cols],
            done: vec![false; n_cols],
            touched: Vec::new(),
            finalized: Vec::new(),
            heap: BinaryHeap::new(),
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
            self.done[j as usize] = false;
            self.pred[j as usize] = NONE;
        }
        self.touched.clear();
        self.finalized.clear();
        self.heap.clear();
    }

    #[inline]
    fn relax(&mut self, costs: &SparseCosts, r: usize, dr: i64, ur: i64, v: &[i64], col_match: &[u32]) {
        for k in costs.range(r) {
            let j = costs.col[k] as usize;
            if self.done[j] {
                continue;
            }
            let nd = dr + costs.cost[k] - ur - v[j];
            if nd < self.dist[j] {
                if self.dist[j] == INF {
                    self.touched.push(j as u32);
                }
                self.dist[j] = nd;
                self.pred[j] = r as u32;
                // Among equal distances a free column pops first: it ends the search.
                self.heap.push(Reverse((nd, col_match[j] != NONE, j as u32)));
            }
        }
    }

    /// Pops until a free column is finalized; returns it and its distance.
    fn run(&mut self, costs: &SparseCosts, u: &[i64], v: &[i64], col_match: &[u32]) -> Option<(usize, i64)> {
        while let Some(Reverse((d, _, j))) = self.heap.pop() {
            let j = j as usize;
            if self.done[j] || d > self.dist[j] {
                continue;
            }
            self.done[j] = true;
            self.finalized.push(j as u32);
            let k = col_match[j];
            if k == NONE {
                return Some((j, d));
            }
            self.relax(costs, k as usize, d, u[k as usize], v, col_match);
        }
        None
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

/// Jonker–Volgenant column reduction for square instances: `v_j = min_i c_ij`, `u = 0`, and each column is
/// matched to its cheapest row when that row is still free (tight by construction).
///
/// Free columns then have unequal potentials, which only a perfect final matching makes harmless (every
/// column is matched, so the column threshold of the certificate is void); when a row cannot be matched
/// the caller starts over with the all-free-rows order anyway.
fn column_reduction(costs: &SparseCosts, v: &mut [i64], row_match: &mut [u32], col_match: &mut [u32]) {
    let m = costs.n_cols;
    let mut best_row = vec![NONE; m];
    v.fill(INF);
    for i in 0..costs.n_rows {
        for k in costs.range(i) {
            let j = costs.col[k] as usize;
            if costs.cost[k] < v[j] {
                v[j] = costs.cost[k];
                best_row[j] = i as u32;
            }
        }
    }
    for j in (0..m).rev() {
        let i = best_row[j];
        if i == NONE {
            v[j] = 0;
        } else if row_match[i as usize] == NONE {
            row_match[i as usize] = j as u32;
            col_match[j] = i;
        }
    }
}

/// Jonker–Volgenant augmenting row reduction (square instances, after [`column_reduction`]): a free row takes
/// its cheapest column `j1` at reduced cost `u1`, lowering `v_j1` by the gap to its second cheapest `u2` so
/// that the edge is tight and every reduced cost stays non-negative; the row it displaces is processed next.
/// Bounded to `2n` steps; what remains is left to the shortest-path phase.
fn augmenting_row_reduction(
    costs: &SparseCosts,
    u: &mut [i64],
    v: &mut [i64],
    row_match: &mut [u32],
    col_match: &mut [u32],
) {
    let n = costs.n_rows;
    let mut list: Vec<u32> = (0..n as u32).filter(|&i| row_match[i as usize] == NONE).collect();
    let mut budget = 2 * n;
    for _pass in 0..2 {
        let mut next = Vec::new();
        let mut idx = 0;
        while idx < list.len() {
            let i = list[idx] as usize;
            idx += 1;
            let (mut u1, mut j1, mut u2, mut j2) = (INF, NONE, INF, NONE);
            for k in costs.range(i) {
                let j = costs.col[k];
                let h = costs.cost[k] - v[j as usize];
                if h < u2 {
                    if h < u1 || (h == u1 && col_match[j as usize] == NONE && col_match[j1 as usize] != NONE) {
                        (u2, j2) = (u1, j1);
                        (u1, j1) = (h, j);
                    } else {
                        (u2, j2) = (h, j);
                    }
                }
            }
            if j1 == NONE {
                continue;
            }
            let strict = j2 != NONE && u1 < u2;
            if strict {
                v[j1 as usize] -= u2 - u1;
                u[i] = u2;
            } else if j2 != NONE && col_match[j1 as usize] != NONE {
                // A tie: take the second column, free or not, without touching potentials.
                j1 = j2;
                u[i] = u2;
            } else {
                u[i] = u1;
            }
            let k = col_match[j1 as usize];
            row_match[i] = j1;
            col_match[j1 as usize] = i as u32;
            if k != NONE {
                row_match[k as usize] = NONE;
                if strict && budget > 0 {
                    budget -= 1;
                    idx -= 1;
                    list[idx] = k;
                } else {
                    next.push(k);
                }
            }
        }
        list = next;
    }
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

/// Solves a dense (complete) rectangular assignment problem: `min(n_rows, n_cols)` pairs of minimum total
/// cost. `costs` is row-major.
///
/// Complexity: O(min² · max) with the shortest-augmenting-path Hungarian method on arrays (no heap), the
/// layout that suits complete matrices.
///
/// # Errors
/// [`SolverError::Dimension`] when `costs.len() != n_rows * n_cols`; [`SolverError::CostOutOfRange`] for a
/// cost above [`cost_limit`].
///
/// # Example
/// ```
/// use ridematch_solvers::assignment::solve_dense;
/// let a = solve_dense(2, 3, &[4, 1, 3, 2, 0, 5]).unwrap();
/// assert_eq!(a.total_cost, 3); // 0→1 (1) + 1→0 (2), or 0→2 (3) + 1→1 (0)
/// assert_eq!(a.cardinality, 2);
/// ```
pub fn solve_dense(n_rows: usize, n_cols: usize, costs: &[i64]) -> Result<Assignment> {
    check_dense(n_rows, n_cols, costs)?;
    let result = if n_rows > n_cols {
        let mut t = vec![0i64; costs.len()];
        for i in 0..n_rows {
            for j in 0..n_cols {
                t[j * n_rows + i] = costs[i * n_cols + j];
            }
        }
        dense_hungarian(n_cols, n_rows, &t).transposed()
    } else {
        dense_hungarian(n_rows, n_cols, costs)
    };
    #[cfg(debug_assertions)]
    {
        let sparse = SparseCosts::from_dense(n_rows, n_cols, costs)?;
        debug_assert_eq!(verify_certificate(&sparse, &result), Ok(()));
    }
    Ok(result)
}

/// Hungarian method with Dijkstra on dense arrays, rows ≤ columns (every row gets matched).
fn dense_hungarian(n: usize, m: usize, a: &[i64]) -> Assignment {
    // Index 0 of the column arrays is a virtual column holding the row being inserted.
    let mut u = vec![0i64; n];
    let mut v = vec![0i64; m + 1];
    let mut col_row = vec![NONE; m + 1];
    let mut way = vec![0usize; m + 1];
    let mut minv = vec![INF; m + 1];
    let mut used = vec![false; m + 1];
    let mut used_list: Vec<usize> = Vec::with_capacity(m + 1);
    for i in 0..n {
        col_row[0] = i as u32;
        let mut j0 = 0usize;
        minv.fill(INF);
        used.fill(false);
        used_list.clear();
        loop {
            used[j0] = true;
            used_list.push(j0);
            let i0 = col_row[j0] as usize;
            let row = &a[i0 * m..(i0 + 1) * m];
            let ui0 = u[i0];
            let mut delta = INF;
            let mut j1 = 0usize;
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let cur = row[j - 1] - ui0 - v[j];
                if cur < minv[j] {
                    minv[j] = cur;
                    way[j] = j0;
                }
                // Ties go to a free column: it ends the search (Crouse's rule, keeps tie-heavy inputs fast).
                if minv[j] < delta || (minv[j] == delta && col_row[j] == NONE && col_row[j1] != NONE) {
                    delta = minv[j];
                    j1 = j;
                }
            }
            for &j in &used_list {
                u[col_row[j] as usize] += delta;
                v[j] -= delta;
            }
            for j in 1..=m {
                if !used[j] {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if col_row[j0] == NONE {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            col_row[j0] = col_row[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut row_match = vec![NONE; n];
    for j in 1..=m {
        if col_row[j] != NONE {
            row_match[col_row[j] as usize] = (j - 1) as u32;
        }
    }
    let total_cost = row_match.iter().enumerate().map(|(i, &j)| a[i * m + j as usize]).sum();
    Assignment::from_raw(&row_match, m, total_cost, u, v[1..].to_vec())
}

/// Checks that `a` is a lexicographically optimal assignment for `costs` (maximum cardinality, then
/// minimum cost), using only its potentials and one breadth-first search — independently of how it was found.
///
/// Checks: consistent matching over allowed pairs and the stated cost and cardinality; reduced costs
/// `c_ij − u_i − v_j ≥ 0` on every pair and `= 0` on matched pairs; every matched row's `u` ≤ every free
/// non-isolated row's `u`, and the same for columns with `v`; no augmenting path (maximum cardinality).
///
/// Complexity: O(E + n_rows + n_cols).
///
/// # Errors
/// [`SolverError::CertificateViolated`] naming the first condition that fails; [`SolverError::Dimension`] if
/// the vectors do not have the sizes of `costs`.
pub fn verify_certificate(costs: &SparseCosts, a: &Assignment) -> Result<()> {
    let (n, m) = (costs.n_rows, costs.n_cols);
    if a.row_to_col.len() != n || a.col_to_row.len() != m || a.row_potential.len() != n || a.col_potential.len() != m {
        return Err(SolverError::Dimension("assignment vectors do not match the cost structure".into()));
    }
    let bad = |s: String| Err(SolverError::CertificateViolated(s));
    let (u, v) = (&a.row_potential, &a.col_potential);
    let mut cost = 0i64;
    let mut card = 0usize;
    for (i, &cj) in a.row_to_col.iter().enumerate() {
        if let Some(j) = cj {
            if j >= m || a.col_to_row[j] != Some(i) {
                return bad(format!("row {i} -> column {j} is not mirrored"));
            }
            let Some(c) = costs.get(i, j) else {
                return bad(format!("pair ({i}, {j}) is not allowed"));
            };
            if c - u[i] - v[j] != 0 {
                return bad(format!("matched pair ({i}, {j}) has reduced cost {}", c - u[i] - v[j]));
            }
            cost += c;
            card += 1;
        }
    }
    if a.col_to_row.iter().flatten().count() != card {
        return bad("column side has a different number of matched pairs".into());
    }
    if cost != a.total_cost || card != a.cardinality {
        return bad(format!("stated cost/cardinality {}/{} but pairs give {cost}/{card}", a.total_cost, a.cardinality));
    }
    let mut col_has_entry = vec![false; m];
    for (i, &ui) in u.iter().enumerate() {
        for (j, c) in costs.row(i) {
            col_has_entry[j] = true;
            if c - ui - v[j] < 0 {
                return bad(format!("pair ({i}, {j}) has negative reduced cost {}", c - ui - v[j]));
            }
        }
    }
    let row_matched = |i: usize| a.row_to_col[i].is_some();
    let max_mr = (0..n).filter(|&i| row_matched(i)).map(|i| u[i]).max();
    let min_fr = (0..n).filter(|&i| !row_matched(i) && costs.row(i).next().is_some()).map(|i| u[i]).min();
    if let (Some(x), Some(y)) = (max_mr, min_fr) {
        if x > y {
            return bad(format!("a matched row has potential {x} above a free row's {y}"));
        }
    }
    let max_mc = (0..m).filter(|&j| a.col_to_row[j].is_some()).map(|j| v[j]).max();
    let min_fc = (0..m).filter(|&j| a.col_to_row[j].is_none() && col_has_entry[j]).map(|j| v[j]).min();
    if let (Some(x), Some(y)) = (max_mc, min_fc) {
        if x > y {
            return bad(format!("a matched column has potential {x} above a free column's {y}"));
        }
    }
    // Maximum cardinality: no alternating path from a free row reaches a free column.
    let mut seen_row = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| !row_matched(i)).collect();
    for &i in &stack {
        seen_row[i] = true;
    }
    let mut seen_col = vec![false; m];
    while let Some(i) = stack.pop() {
        for (j, _) in costs.row(i) {
            if seen_col[j] {
                continue;
            }
            seen_col[j] = true;
            match a.col_to_row[j] {
                None => return bad(format!("augmenting path from a free row to free column {j}")),
                Some(k) if !seen_row[k] => {
                    seen_row[k] = true;
                    stack.push(k);
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}
