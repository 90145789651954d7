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

mod dense;
mod jv;
mod sparse;

use dense::{dense_hungarian, dense_jv};
use sparse::solve_oriented;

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

/// Solves a dense (complete) rectangular assignment problem: `min(n_rows, n_cols)` pairs of minimum total
/// cost. `costs` is row-major.
///
/// Complexity: O(min² · max). Square matrices use Jonker–Volgenant (column reduction, augmenting row
/// reduction, then shortest augmenting paths on arrays); rectangular ones the shortest-augmenting-path
/// Hungarian method on arrays. No heap: the layout that suits complete matrices.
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
    let result = if n_rows == n_cols {
        dense_jv(n_rows, costs)
    } else if n_rows > n_cols {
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
