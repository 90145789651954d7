//! Jonker–Volgenant initialisation (column reduction, augmenting row reduction) for square instances,
//! shared by the sparse and the dense solvers.

use super::{SparseCosts, INF, NONE};

/// Row access to a cost structure: the `(column, cost)` entries of each row.
pub(super) trait CostRows {
    fn n_rows(&self) -> usize;
    fn n_cols(&self) -> usize;
    fn row(&self, i: usize) -> impl Iterator<Item = (u32, i64)> + '_;
}

impl CostRows for SparseCosts {
    fn n_rows(&self) -> usize {
        self.n_rows
    }
    fn n_cols(&self) -> usize {
        self.n_cols
    }
    fn row(&self, i: usize) -> impl Iterator<Item = (u32, i64)> + '_ {
        let range = self.range(i);
        self.col[range.clone()].iter().copied().zip(self.cost[range].iter().copied())
    }
}

/// A complete square matrix, row-major.
pub(super) struct Dense<'a> {
    pub n: usize,
    pub a: &'a [i64],
}

impl CostRows for Dense<'_> {
    fn n_rows(&self) -> usize {
        self.n
    }
    fn n_cols(&self) -> usize {
        self.n
    }
    fn row(&self, i: usize) -> impl Iterator<Item = (u32, i64)> + '_ {
        self.a[i * self.n..(i + 1) * self.n].iter().enumerate().map(|(j, &c)| (j as u32, c))
    }
}

/// Jonker–Volgenant column reduction for square instances: `v_j = min_i c_ij`, `u = 0`, and each column is
/// matched to its cheapest row when that row is still free (tight by construction).
///
/// Free columns then have unequal potentials, which only a perfect final matching makes harmless (every
/// column is matched, so the column threshold of the certificate is void); when a row cannot be matched
/// the caller starts over with the all-free-rows order anyway.
pub(super) fn column_reduction(costs: &impl CostRows, v: &mut [i64], row_match: &mut [u32], col_match: &mut [u32]) {
    let m = costs.n_cols();
    let mut best_row = vec![NONE; m];
    v.fill(INF);
    for i in 0..costs.n_rows() {
        for (j, c) in costs.row(i) {
            let j = j as usize;
            if c < v[j] {
                v[j] = c;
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

/// Jonker–Volgenant reduction transfer (after [`column_reduction`]): a row matched there has its matched
/// edge tight at reduced cost 0; lowering that column's `v` by the row's second-smallest reduced cost keeps
/// the edge the row's cheapest (now tied) and every reduced cost non-negative, and makes the column cheaper
/// for [`augmenting_row_reduction`] to take over from other rows. The row's potential `u_i` becomes that
/// reduced cost, so the matched edge stays tight.
pub(super) fn reduction_transfer(costs: &impl CostRows, u: &mut [i64], v: &mut [i64], row_match: &[u32]) {
    for (i, &j1) in row_match.iter().enumerate() {
        if j1 == NONE {
            continue;
        }
        let second = costs.row(i).filter(|&(j, _)| j != j1).map(|(j, c)| c - v[j as usize]).min();
        if let Some(mu) = second {
            v[j1 as usize] -= mu;
            u[i] = mu;
        }
    }
}

/// Jonker–Volgenant augmenting row reduction (square instances, after [`column_reduction`]): a free row takes
/// its cheapest column `j1` at reduced cost `u1`, lowering `v_j1` by the gap to its second cheapest `u2` so
/// that the edge is tight and every reduced cost stays non-negative; the row it displaces is processed next.
/// Bounded to `2n` steps; what remains is left to the shortest-path phase.
pub(super) fn augmenting_row_reduction(
    costs: &impl CostRows,
    u: &mut [i64],
    v: &mut [i64],
    row_match: &mut [u32],
    col_match: &mut [u32],
) {
    let n = costs.n_rows();
    let mut list: Vec<u32> = (0..n as u32).filter(|&i| row_match[i as usize] == NONE).collect();
    let mut budget = 2 * n;
    for _pass in 0..2 {
        let mut next = Vec::new();
        let mut idx = 0;
        while idx < list.len() {
            let i = list[idx] as usize;
            idx += 1;
            let (mut u1, mut j1, mut u2, mut j2) = (INF, NONE, INF, NONE);
            for (j, c) in costs.row(i) {
                let h = c - v[j as usize];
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
