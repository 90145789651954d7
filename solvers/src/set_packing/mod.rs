//! Penalised set packing: groups, items and columns, nothing of rides.
//!
//! A [`SetPacking`] has `groups` (for example vehicles), items (for example requests) and columns
//! `(group, items, cost)` (for example a vehicle's trips). A *selection* takes at most one column per
//! group, covers every item at most once, and covers every *must* item exactly once; every item it
//! leaves uncovered costs a penalty. Two objectives ([`Objective`]):
//!
//! - [`Objective::Lexicographic`]: most items covered, then least total cost among those;
//! - [`Objective::Penalty`]`(c)`: least `Σ cost + c · uncovered`.
//!
//! The problem splits into independent [`Part`]s (connected components of groups and items joined by
//! columns). Tools, each usable alone: [`parts`] and [`components`] (petgraph's `UnionFind`),
//! [`safe_penalty`] (a penalty under which the penalised optimum is the lexicographic one, negative
//! costs included), [`model`] (the ILP or LP of a part), [`backend_ilp`] (the part's ILP through
//! [`crate::lp::solve_ilp`], in two phases for the lexicographic objective, each also usable alone:
//! [`backend_phase`], [`backend_second_phase`]), [`lp_relaxation`], the
//! Lagrangian bound and reduced-cost fixing ([`lagrangian_bound`], [`lagrangian_value`],
//! [`kept_columns`]), the LP rounding and branch and bound ([`round_lp`], [`branch_and_bound`]), and
//! [`solve`], which puts them together under deterministic work limits and optional wall-clock limits.
//!
//! Costs are integers, so that "better" is a whole step: every bound is tested against `best − 1`.

mod bound;
mod branch;
mod solve;

pub use bound::{kept_columns, lagrangian_bound, lagrangian_value, reduced_cost, Bound};
pub use branch::{branch_and_bound, round_lp, Searched};
pub use solve::{solve, Cut, CutReason, Fixing, FixingStats, Limits, Outcome, FIXING_MIN_COLUMNS};

use crate::error::{Result, SolverError};
use crate::lp::{solve_ilp, solve_lp_clarabel, IlpOptions, IlpStatus, LinearModel, LpResult, Sense, VarSpec};
use petgraph::unionfind::UnionFind;

/// One column: a group, the items it covers (ascending, distinct) and its cost.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// The group (`< SetPacking::groups`).
    pub group: usize,
    /// The items covered (each `< SetPacking::must.len()`).
    pub items: Vec<usize>,
    /// The cost (may be negative).
    pub cost: i64,
}

/// A penalised set-packing problem.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SetPacking {
    /// Number of groups.
    pub groups: usize,
    /// Per item: whether it must be covered (exactly once) rather than at most once.
    pub must: Vec<bool>,
    /// The columns.
    pub columns: Vec<Column>,
}

impl SetPacking {
    /// Number of items.
    pub fn items(&self) -> usize {
        self.must.len()
    }

    /// Checks every index: groups, items, and that no column lists an item twice.
    ///
    /// # Errors
    /// [`SolverError::IndexOutOfRange`] or [`SolverError::InvalidModel`] naming the column.
    pub fn validate(&self) -> Result<()> {
        for (k, c) in self.columns.iter().enumerate() {
            if c.group >= self.groups {
                return Err(SolverError::IndexOutOfRange { what: "group", index: c.group, bound: self.groups });
            }
            if let Some(&i) = c.items.iter().find(|&&i| i >= self.items()) {
                return Err(SolverError::IndexOutOfRange { what: "item", index: i, bound: self.items() });
            }
            if c.items.windows(2).any(|w| w[0] >= w[1]) {
                return Err(SolverError::InvalidModel(format!("column {k}: items not ascending and distinct")));
            }
        }
        Ok(())
    }
}

/// What is minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// Most items covered, then least cost.
    Lexicographic,
    /// `Σ cost + penalty · uncovered` (penalty at least 1).
    Penalty(i64),
}

/// One independent part: its groups, items and columns (each ascending).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Part {
    /// Groups with a column in the part.
    pub groups: Vec<usize>,
    /// Items of the part.
    pub items: Vec<usize>,
    /// Columns of the part (indices into `SetPacking::columns`).
    pub columns: Vec<usize>,
}

/// The independent parts of the whole problem; an item without a column is a part of its own.
pub fn parts(p: &SetPacking) -> Vec<Part> {
    let all: Vec<usize> = (0..p.columns.len()).collect();
    let items: Vec<usize> = (0..p.items()).collect();
    components(p, &items, &all)
}

/// The connected components of `items` and the groups of `columns`, joined by `columns` (every
/// column's items among `items`). Parts are numbered by first appearance: groups ascending, then items.
pub fn components(p: &SetPacking, items: &[usize], columns: &[usize]) -> Vec<Part> {
    let n = p.groups + p.items();
    let mut uf: UnionFind<usize> = UnionFind::new(n);
    for &c in columns {
        let col = &p.columns[c];
        for &i in &col.items {
            uf.union(col.group, p.groups + i);
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut out: Vec<Part> = Vec::new();
    let mut part_of = |x: usize, out: &mut Vec<Part>| {
        let root = uf.find_mut(x);
        if index[root] == usize::MAX {
            index[root] = out.len();
            out.push(Part::default());
        }
        index[root]
    };
    let mut has_column = vec![false; p.groups];
    columns.iter().for_each(|&c| has_column[p.columns[c].group] = true);
    for g in (0..p.groups).filter(|&g| has_column[g]) {
        let k = part_of(g, &mut out);
        out[k].groups.push(g);
    }
    for &i in items {
        let k = part_of(p.groups + i, &mut out);
        out[k].items.push(i);
    }
    for &c in columns {
        let k = part_of(p.columns[c].group, &mut out);
        out[k].columns.push(c);
    }
    out
}

/// A penalty under which the penalised optimum of `part` is its lexicographic optimum:
/// `1 + Σ_g (max(0, max_c cost) − min(0, min_c cost))` over the part's groups. Any two selections
/// differ in cost by at most that sum minus one (each group contributes one column or none), so covering
/// one more item always outweighs any cost difference, negative costs included. Saturates at `i64::MAX`.
pub fn safe_penalty(p: &SetPacking, part: &Part) -> i64 {
    let mut hi = vec![0i64; p.groups];
    let mut lo = vec![0i64; p.groups];
    for &c in &part.columns {
        let col = &p.columns[c];
        hi[col.group] = hi[col.group].max(col.cost);
        lo[col.group] = lo[col.group].min(col.cost);
    }
    part.groups.iter().fold(1i64, |s, &g| s.saturating_add(hi[g].saturating_sub(lo[g])))
}

/// The penalty per uncovered item that `objective` means for `part`.
pub fn penalty(p: &SetPacking, part: &Part, objective: Objective) -> i64 {
    match objective {
        Objective::Lexicographic => safe_penalty(p, part),
        Objective::Penalty(c) => c,
    }
}

/// The whole problem as one part (not split into independent parts): every group with a column, every
/// item, every column.
pub fn whole(p: &SetPacking) -> Part {
    let mut has_column = vec![false; p.groups];
    p.columns.iter().for_each(|c| has_column[c.group] = true);
    Part {
        groups: (0..p.groups).filter(|&g| has_column[g]).collect(),
        items: (0..p.items()).collect(),
        columns: (0..p.columns.len()).collect(),
    }
}

/// Items covered and total cost of `chosen`.
pub fn totals(p: &SetPacking, chosen: &[usize]) -> (usize, i64) {
    chosen.iter().fold((0, 0), |(s, c), &k| (s + p.columns[k].items.len(), c + p.columns[k].cost))
}

/// `Σ cost + penalty · uncovered` of `chosen` within `part`.
pub fn value(p: &SetPacking, part: &Part, chosen: &[usize], penalty: i64) -> i64 {
    let (covered, cost) = totals(p, chosen);
    let uncovered = part.items.len().saturating_sub(covered) as i64;
    cost.saturating_add(penalty.saturating_mul(uncovered))
}

/// `chosen` (a selection), then each column of `order` whose group and items are still free: the
/// selection, ascending, and which items it covers.
pub fn pack(p: &SetPacking, mut chosen: Vec<usize>, order: impl Iterator<Item = usize>) -> (Vec<usize>, Vec<bool>) {
    let mut g_used = vec![false; p.groups];
    let mut i_used = vec![false; p.items()];
    for &k in &chosen {
        g_used[p.columns[k].group] = true;
        p.columns[k].items.iter().for_each(|&i| i_used[i] = true);
    }
    for k in order {
        let c = &p.columns[k];
        if !g_used[c.group] && c.items.iter().all(|&i| !i_used[i]) {
            g_used[c.group] = true;
            c.items.iter().for_each(|&i| i_used[i] = true);
            chosen.push(k);
        }
    }
    chosen.sort_unstable();
    (chosen, i_used)
}

/// Whether `chosen` is a selection: one column per group at most, disjoint items, every must item of
/// `items` covered.
pub fn is_selection(p: &SetPacking, items: &[usize], chosen: &[usize]) -> bool {
    let mut g_used = vec![false; p.groups];
    let mut i_used = vec![false; p.items()];
    for &k in chosen {
        let Some(c) = p.columns.get(k) else { return false };
        if std::mem::replace(&mut g_used[c.group], true) {
            return false;
        }
        for &i in &c.items {
            if std::mem::replace(&mut i_used[i], true) {
                return false;
            }
        }
    }
    items.iter().all(|&i| !p.must[i] || i_used[i])
}

/// The weights of a part's model: cost per column and penalty per uncovered item.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weights {
    /// `Σ cost + penalty · uncovered`.
    Penalised(i64),
    /// `Σ uncovered` only (the first phase of the lexicographic objective).
    Count,
    /// `Σ cost`, with at most `uncovered` items left uncovered (the second phase).
    CostWithin(usize),
}

/// The model of `part` over `part.columns` (`var`: binary, or non-negative for the LP relaxation).
/// Variables: one per column in `part.columns` order, then one `χ_i` per item of the part that is not
/// must. Rows: the group rows (`≤ 1`) in `part.groups` order, then the item rows
/// (`Σ columns + χ_i = 1`) in `part.items` order, then for [`Weights::CostWithin`] the row `Σ χ ≤ k`.
pub fn model(p: &SetPacking, part: &Part, weights: Weights, var: VarSpec) -> LinearModel {
    let (column_weight, item_weight) = match weights {
        Weights::Penalised(c) => (true, c as f64),
        Weights::Count => (false, 1.0),
        Weights::CostWithin(_) => (true, 0.0),
    };
    let mut m = LinearModel::default();
    for &k in &part.columns {
        m.add_var(var, if column_weight { p.columns[k].cost as f64 } else { 0.0 });
    }
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.items()];
    let mut per_group: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.groups];
    for (j, &k) in part.columns.iter().enumerate() {
        per_group[p.columns[k].group].push((j, 1.0));
        for &i in &p.columns[k].items {
            rows[i].push((j, 1.0));
        }
    }
    for &g in &part.groups {
        m.add_row(std::mem::take(&mut per_group[g]), Sense::Le, 1.0);
    }
    let mut chis = Vec::new();
    for &i in &part.items {
        let mut row = std::mem::take(&mut rows[i]);
        if !p.must[i] {
            let chi = m.add_var(var, item_weight);
            chis.push((chi, 1.0));
            row.push((chi, 1.0));
        }
        m.add_row(row, Sense::Eq, 1.0);
    }
    if let Weights::CostWithin(k) = weights {
        m.add_row(chis, Sense::Le, k as f64);
    }
    m
}

/// The outcome of [`backend_ilp`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BackendResult {
    /// A selection, when the backend returned one that rounds to a valid selection.
    pub chosen: Option<Vec<usize>>,
    /// `Optimal` when proven (both phases for the lexicographic objective), else the limiting status.
    pub status: IlpStatus,
}

/// One backend ILP of a part, as the backend ended it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Phase {
    /// A selection, when the backend returned one that rounds to a valid selection (for
    /// [`backend_second_phase`]: one that also keeps the first phase's count and costs no more).
    pub chosen: Option<Vec<usize>>,
    /// The backend's status.
    pub status: IlpStatus,
}

/// The ILP of `part` with `weights` through [`solve_ilp`] (MIP gap 0, `time_limit_s`): one phase of
/// [`backend_ilp`] (`Weights::Count` is the lexicographic objective's first phase).
///
/// # Errors
/// A failure of the backend (not a limit: that is a status).
pub fn backend_phase(p: &SetPacking, part: &Part, weights: Weights, time_limit_s: Option<f64>) -> Result<Phase> {
    let m = model(p, part, weights, VarSpec::binary());
    let res = solve_ilp(&m, &IlpOptions { time_limit_seconds: time_limit_s, exact: true, mip_gap: None })?;
    if res.values.is_empty() {
        return Ok(Phase { chosen: None, status: res.status });
    }
    let chosen: Vec<usize> = part.columns.iter().zip(&res.values).filter(|(_, &x)| x > 0.5).map(|(&k, _)| k).collect();
    Ok(Phase { chosen: is_selection(p, &part.items, &chosen).then_some(chosen), status: res.status })
}

/// The lexicographic objective's second phase after `first` (a selection of `part` covering the most
/// items): the least cost with no more items uncovered than `first` leaves. Its selection is kept only
/// when it covers as many items as `first` and costs no more; the caller falls back to `first` otherwise.
/// `p` may differ from the problem `first` was found on in its costs only (the first phase does not
/// read them), so one first phase serves several cost functions.
///
/// # Errors
/// A failure of the backend (not a limit: that is a status).
pub fn backend_second_phase(p: &SetPacking, part: &Part, first: &[usize], time_limit_s: Option<f64>) -> Result<Phase> {
    let uncovered = part.items.len() - totals(p, first).0;
    let second = backend_phase(p, part, Weights::CostWithin(uncovered), time_limit_s)?;
    let keeps = |x: &Vec<usize>| totals(p, x).0 == totals(p, first).0 && totals(p, x).1 <= totals(p, first).1;
    Ok(Phase { chosen: second.chosen.filter(keeps), status: second.status })
}

/// The ILP of `part` through [`solve_ilp`] (MIP gap 0, `time_limit_s` for all phases together). The
/// lexicographic objective is solved in two phases ([`backend_phase`] with `Weights::Count`, then
/// [`backend_second_phase`]), first the fewest items uncovered, then the least cost with no more
/// uncovered, so that no coefficient is larger than the costs themselves (a single model with
/// [`safe_penalty`] has coefficients that grow with the number of groups, and at about `10^9` a
/// backend's tolerances no longer separate one unit of cost).
///
/// # Errors
/// A failure of the backend (not a limit: that is a status).
pub fn backend_ilp(
    p: &SetPacking,
    part: &Part,
    objective: Objective,
    time_limit_s: Option<f64>,
) -> Result<BackendResult> {
    let started = std::time::Instant::now();
    let left = || time_limit_s.map(|t| (t - started.elapsed().as_secs_f64()).max(0.0));
    match objective {
        Objective::Penalty(c) => {
            let Phase { chosen, status } = backend_phase(p, part, Weights::Penalised(c), time_limit_s)?;
            Ok(BackendResult { chosen, status })
        }
        Objective::Lexicographic => {
            let Phase { chosen, status } = backend_phase(p, part, Weights::Count, time_limit_s)?;
            let first = match chosen {
                Some(x) if status == IlpStatus::Optimal => x,
                other => return Ok(BackendResult { chosen: other, status }),
            };
            let second = backend_second_phase(p, part, &first, left())?;
            let status = if second.chosen.is_some() { second.status } else { IlpStatus::TimeLimit };
            Ok(BackendResult { chosen: Some(second.chosen.unwrap_or(first)), status })
        }
    }
}

/// The LP relaxation of the whole problem (every part at once) by clarabel: for
/// [`Objective::Penalty`] one LP; for [`Objective::Lexicographic`] two, the fewest items uncovered
/// (fractionally), then the least cost with at most that many (plus `1e-7` relative slack). Returns the
/// last LP's result and the part (all groups, items and columns) whose [`model`] layout it follows.
///
/// # Errors
/// A model clarabel cannot take (non-finite data).
pub fn lp_relaxation(p: &SetPacking, objective: Objective, time_limit_s: Option<f64>) -> Result<(LpResult, Part)> {
    let whole = whole(p);
    let lp = match objective {
        Objective::Penalty(c) => {
            solve_lp_clarabel(&model(p, &whole, Weights::Penalised(c), VarSpec::non_negative()), time_limit_s)?
        }
        Objective::Lexicographic => {
            let first = solve_lp_clarabel(&model(p, &whole, Weights::Count, VarSpec::non_negative()), time_limit_s)?;
            if first.status != crate::lp::LpStatus::Optimal {
                return Ok((first, whole));
            }
            let mut m = model(p, &whole, Weights::CostWithin(0), VarSpec::non_negative());
            let last = m.rows.len() - 1;
            m.rows[last].rhs = first.objective + 1e-7 * (1.0 + first.objective.abs());
            solve_lp_clarabel(&m, time_limit_s)?
        }
    };
    Ok((lp, whole))
}
