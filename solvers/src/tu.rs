//! Total-unimodularity tools (paper Lemma 1, Fig. 4): the bipartite-incidence structure check, a brute-force
//! TU check in exact integer arithmetic for small matrices, and an integrality check of LP solutions.

use crate::assignment::SparseCosts;
use crate::error::{Result, SolverError};

/// A dense integer matrix, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IntMatrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Row-major entries (`rows · cols`).
    pub data: Vec<i64>,
}

impl IntMatrix {
    /// Builds a matrix from rows of equal length.
    ///
    /// # Errors
    /// [`SolverError::Dimension`] when the rows have different lengths.
    pub fn from_rows(rows: &[Vec<i64>]) -> Result<Self> {
        let cols = rows.first().map_or(0, Vec::len);
        if rows.iter().any(|r| r.len() != cols) {
            return Err(SolverError::Dimension("rows of different lengths".into()));
        }
        Ok(Self { rows: rows.len(), cols, data: rows.concat() })
    }

    /// Entry `(i, j)`. Panics when out of range.
    pub fn get(&self, i: usize, j: usize) -> i64 {
        self.data[i * self.cols + j]
    }
}

/// What a row of an assignment constraint matrix stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// A "request" row (one side of the bipartite graph).
    Request,
    /// A "vehicle" row (the other side).
    Vehicle,
    /// Any other row (ignored by the structure check).
    Other,
}

/// The constraint matrix of assignment problem (5) over the allowed pairs of `costs`: one row per
/// request (a row of `costs`), then one per vehicle (a column of `costs`); one column per allowed pair,
/// in [`SparseCosts::row`] order. Complexity O((n_rows + n_cols) · E) memory (dense; for small studies).
pub fn assignment_matrix(costs: &SparseCosts) -> (IntMatrix, Vec<RowKind>) {
    let (nr, nc) = (costs.n_rows(), costs.n_cols());
    let e = costs.n_entries();
    let mut data = vec![0i64; (nr + nc) * e];
    let mut k = 0;
    for i in 0..nr {
        for (j, _) in costs.row(i) {
            data[i * e + k] = 1;
            data[(nr + j) * e + k] = 1;
            k += 1;
        }
    }
    let kinds = std::iter::repeat_n(RowKind::Request, nr).chain(std::iter::repeat_n(RowKind::Vehicle, nc)).collect();
    (IntMatrix { rows: nr + nc, cols: e, data }, kinds)
}

/// A column that breaks the Lemma-1 structure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lemma1Violation {
    /// The column.
    pub column: usize,
    /// What is wrong with it.
    pub reason: String,
}

/// Checks the Lemma-1 structure: every entry in request and vehicle rows is 0 or 1, and each column has at
/// most one 1 among the request rows and at most one 1 among the vehicle rows (a bipartite incidence
/// matrix, hence totally unimodular). Returns every violating column (empty: the structure holds).
///
/// Complexity: O(rows · cols).
///
/// # Errors
/// [`SolverError::Dimension`] when `kinds.len() != m.rows`.
pub fn check_lemma1(m: &IntMatrix, kinds: &[RowKind]) -> Result<Vec<Lemma1Violation>> {
    if kinds.len() != m.rows {
        return Err(SolverError::Dimension(format!("{} row kinds for {} rows", kinds.len(), m.rows)));
    }
    let mut out = Vec::new();
    for j in 0..m.cols {
        let (mut req, mut veh) = (0, 0);
        for (i, kind) in kinds.iter().enumerate() {
            let a = m.get(i, j);
            if *kind == RowKind::Other || a == 0 {
                continue;
            }
            if a != 1 {
                out.push(Lemma1Violation { column: j, reason: format!("entry {a} in row {i} is not 0/1") });
                continue;
            }
            match kind {
                RowKind::Request => req += 1,
                _ => veh += 1,
            }
        }
        if req > 1 || veh > 1 {
            out.push(Lemma1Violation { column: j, reason: format!("{req} request ones and {veh} vehicle ones") });
        }
    }
    Ok(out)
}

/// Largest dimension accepted by [`total_unimodularity`] (all square submatrices: about 4^N of them).
pub const MAX_TU_DIM: usize = 12;

/// Result of the brute-force total-unimodularity check.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TuCheck {
    /// Every square submatrix has determinant −1, 0 or 1.
    TotallyUnimodular,
    /// A square submatrix with another determinant.
    Counterexample {
        /// Its rows.
        rows: Vec<usize>,
        /// Its columns.
        cols: Vec<usize>,
        /// Its determinant.
        det: i128,
    },
}

/// Determinant of a square integer matrix by fraction-free Bareiss elimination, exactly in `i128`.
///
/// Complexity O(k³). Intermediate values are minors of the input, so no overflow for entries in {−1, 0, 1}
/// and `k ≤ 30` (Hadamard's bound).
pub fn determinant(k: usize, a: &[i64]) -> i128 {
    let mut m: Vec<i128> = a.iter().map(|&x| x as i128).collect();
    let mut sign = 1i128;
    let mut prev = 1i128;
    for p in 0..k {
        if m[p * k + p] == 0 {
            let Some(r) = (p + 1..k).find(|&r| m[r * k + p] != 0) else {
                return 0;
            };
            for c in 0..k {
                m.swap(p * k + c, r * k + c);
            }
            sign = -sign;
        }
        for i in p + 1..k {
            for j in p + 1..k {
                m[i * k + j] = (m[i * k + j] * m[p * k + p] - m[i * k + p] * m[p * k + j]) / prev;
            }
            m[i * k + p] = 0;
        }
        prev = m[p * k + p];
    }
    if k == 0 {
        1
    } else {
        sign * m[(k - 1) * k + (k - 1)]
    }
}

/// Brute-force total-unimodularity check: the determinant of every square submatrix, by increasing size,
/// in exact integer arithmetic; returns the first counterexample found.
///
/// Complexity: Σ_k C(rows, k)·C(cols, k)·k³ — for small matrices only.
///
/// # Errors
/// [`SolverError::Dimension`] when a dimension exceeds [`MAX_TU_DIM`].
pub fn total_unimodularity(m: &IntMatrix) -> Result<TuCheck> {
    if m.rows > MAX_TU_DIM || m.cols > MAX_TU_DIM {
        return Err(SolverError::Dimension(format!(
            "{}x{} exceeds the brute-force limit {MAX_TU_DIM}",
            m.rows, m.cols
        )));
    }
    let mut buf = Vec::new();
    for k in 1..=m.rows.min(m.cols) {
        let mut rows: Vec<usize> = (0..k).collect();
        loop {
            let mut cols: Vec<usize> = (0..k).collect();
            loop {
                buf.clear();
                buf.extend(rows.iter().flat_map(|&i| cols.iter().map(move |&j| (i, j))).map(|(i, j)| m.get(i, j)));
                let det = determinant(k, &buf);
                if det.abs() > 1 {
                    return Ok(TuCheck::Counterexample { rows, cols, det });
                }
                if !next_combination(&mut cols, m.cols) {
                    break;
                }
            }
            if !next_combination(&mut rows, m.rows) {
                break;
            }
        }
    }
    Ok(TuCheck::TotallyUnimodular)
}

/// Advances `c` (sorted, distinct, `< n`) to the next combination in lexicographic order.
fn next_combination(c: &mut [usize], n: usize) -> bool {
    let k = c.len();
    let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
        return false;
    };
    c[i] += 1;
    for j in i + 1..k {
        c[j] = c[j - 1] + 1;
    }
    true
}

/// Integrality of an LP solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrality {
    /// Every value is within the tolerance of an integer.
    pub integral: bool,
    /// The largest distance to the nearest integer.
    pub max_deviation: f64,
    /// Index of the value with that distance (`None` for an empty vector).
    pub worst: Option<usize>,
}

/// Checks that every value of `x` is within `tolerance` of an integer. Complexity O(len).
pub fn integrality(x: &[f64], tolerance: f64) -> Integrality {
    let mut worst = None;
    let mut max_deviation = 0.0f64;
    for (i, &v) in x.iter().enumerate() {
        let d = (v - v.round()).abs();
        if worst.is_none() || d > max_deviation {
            max_deviation = d;
            worst = Some(i);
        }
    }
    Integrality { integral: max_deviation <= tolerance, max_deviation, worst }
}
