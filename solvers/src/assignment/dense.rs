//! Dense (complete) assignment on row-major arrays: Jonker–Volgenant (LAPJV) for square matrices, the
//! Hungarian method with Dijkstra on arrays for rectangular ones.

use super::jv::{augmenting_row_reduction, column_reduction, reduction_transfer, Dense};
use super::{Assignment, INF, NONE};

/// Jonker and Volgenant's algorithm for a complete square matrix: column reduction and augmenting row
/// reduction, then one shortest augmenting path per remaining free row. The path search keeps the columns
/// in one array split into *ready* (distance final, below the current minimum), *scan* (at the current
/// minimum, rows still to relax) and *todo*; no heap. Only the column potentials `v` are kept; a row's
/// potential is its matched reduced cost, `u_i = c_iσ(i) − v_σ(i)`, the smallest of its row.
pub(super) fn dense_jv(n: usize, a: &[i64]) -> Assignment {
    let costs = Dense { n, a };
    let mut u = vec![0i64; n];
    let mut v = vec![0i64; n];
    let mut row_match = vec![NONE; n];
    let mut col_match = vec![NONE; n];
    column_reduction(&costs, &mut v, &mut row_match, &mut col_match);
    reduction_transfer(&costs, &mut u, &mut v, &row_match);
    augmenting_row_reduction(&costs, &mut u, &mut v, &mut row_match, &mut col_match);
    let mut d = vec![0i64; n];
    let mut pred = vec![0u32; n];
    let mut cols: Vec<u32> = (0..n as u32).collect();
    for f in 0..n {
        if row_match[f] == NONE {
            let sink = shortest_path(a, n, f, &mut v, &col_match, &mut d, &mut pred, &mut cols);
            let mut j = sink;
            loop {
                let i = pred[j];
                col_match[j] = i;
                let previous = std::mem::replace(&mut row_match[i as usize], j as u32);
                if i as usize == f {
                    break;
                }
                j = previous as usize;
            }
        }
    }
    let mut total_cost = 0;
    for (i, &j) in row_match.iter().enumerate() {
        let c = a[i * n + j as usize];
        u[i] = c - v[j as usize];
        total_cost += c;
    }
    Assignment::from_raw(&row_match, n, total_cost, u, v)
}

/// One LAPJV shortest-path search from free row `f`; moves the potentials of the ready columns and returns
/// the free column ending the path (`pred` gives the rows along it).
#[allow(clippy::too_many_arguments)]
fn shortest_path(
    a: &[i64],
    n: usize,
    f: usize,
    v: &mut [i64],
    col_match: &[u32],
    d: &mut [i64],
    pred: &mut [u32],
    cols: &mut [u32],
) -> usize {
    let row = &a[f * n..(f + 1) * n];
    for ((dj, (&c, &vj)), p) in d.iter_mut().zip(row.iter().zip(v.iter())).zip(pred.iter_mut()) {
        *dj = c - vj;
        *p = f as u32;
    }
    // cols[..ready] final, cols[ready..low] scanned at `min`, cols[low..up] to scan at `min`, cols[up..] todo.
    let (mut low, mut up, mut ready) = (0usize, 0usize, 0usize);
    let mut min = 0i64;
    let sink = 'search: loop {
        if low == up {
            ready = low;
            min = INF;
            // `up` moves inside the loop; the loop runs over the todo part as it was.
            let todo = up;
            for k in todo..n {
                let j = cols[k];
                let h = d[j as usize];
                if h <= min {
                    if h < min {
                        up = low;
                        min = h;
                    }
                    cols[k] = cols[up];
                    cols[up] = j;
                    up += 1;
                }
            }
            if let Some(&j) = cols[low..up].iter().find(|&&j| col_match[j as usize] == NONE) {
                break 'search j as usize;
            }
        }
        let j1 = cols[low] as usize;
        low += 1;
        let i = col_match[j1] as usize;
        let row = &a[i * n..(i + 1) * n];
        let u1 = row[j1] - v[j1] - min;
        let todo = up;
        for k in todo..n {
            let j = cols[k] as usize;
            let h = row[j] - v[j] - u1;
            if h < d[j] {
                d[j] = h;
                pred[j] = i as u32;
                if h == min {
                    if col_match[j] == NONE {
                        break 'search j;
                    }
                    cols[k] = cols[up];
                    cols[up] = j as u32;
                    up += 1;
                }
            }
        }
    };
    for &j in &cols[..ready] {
        v[j as usize] += d[j as usize] - min;
    }
    sink
}

/// Hungarian method with Dijkstra on dense arrays, rows ≤ columns (every row gets matched).
pub(super) fn dense_hungarian(n: usize, m: usize, a: &[i64]) -> Assignment {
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
