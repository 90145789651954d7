//! The Lagrangian bound of a part and reduced-cost fixing: an exact reduction that lets a large ILP be
//! solved over the few columns that can still matter.
//!
//! Relaxing the item rows `Σ_{c∋i} x_c + χ_i = 1` with multipliers `π` leaves one choice per group and
//! one per item, so for **any** `π`
//!
//! ```text
//! L(π) = Σ_i π_i + Σ_g min(0, min_c rc_c) + Σ_{i ∉ must} min(0, P − π_i),   rc_c = cost_c − Σ_{i∈c} π_i
//! ```
//!
//! (`P` the penalty per uncovered item) is a lower bound on the part's optimum, and a selection
//! containing column `c` of group `g` costs at least `L(π) + pen_c` with `pen_c = rc_c − min(0, min_{c'∈g}
//! rc_c') ≥ 0`. With integer costs and an incumbent of value `UB`, a column with `L(π) + pen_c > UB − 1`
//! is in no better selection: the ILP over the other columns and the incumbent's has the part's optimum.
//!
//! `π` is the LP relaxation's dual, found by column generation: clarabel solves the LP over a small set
//! of columns (the start's, and each group's most promising under multipliers warmed by a few
//! subgradient steps), every column of the part is priced against its duals, and each group's most
//! negative columns join, until none prices out. The bound needs no convergence: it holds for whatever
//! `π` the last round gave.

use super::{model, value, Part, SetPacking, Weights};
use crate::lp::{solve_lp_clarabel, LpStatus, VarSpec};
use std::time::Instant;

/// Columns joining per group and round of column generation.
const JOIN_PER_GROUP: usize = 3;
/// Columns per group in the first restricted LP, by reduced cost under the subgradient's multipliers.
const INITIAL_PER_GROUP: usize = 5;
/// Subgradient steps that warm the multipliers before the first LP.
const SUBGRADIENT_STEPS: usize = 60;
/// Rounds of column generation at most.
const MAX_ROUNDS: usize = 60;

/// The Lagrangian bound of a part and the LP columns that produced it.
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    /// The columns of the last restricted LP, ascending (a subset of the part's).
    pub columns: Vec<usize>,
    /// Their values in that LP's solution.
    pub x: Vec<f64>,
    /// `π_i`, per item of the problem (0 outside the part).
    pub pi: Vec<f64>,
    /// `L(π)`.
    pub lower: f64,
    /// A bound on the rounding error of `lower` and of any penalty: `1e-9 · (Σ_i |π_i| + |L(π)| + 1)`.
    pub slack: f64,
    /// Rounds of column generation run.
    pub rounds: usize,
}

impl Bound {
    /// The bound for multipliers `pi` (any), with no LP columns: `L(π)` and its slack.
    pub fn from_multipliers(p: &SetPacking, part: &Part, penalty: i64, pi: Vec<f64>) -> Bound {
        let lower = lagrangian_value(p, part, penalty, &pi);
        let slack = slack(part, &pi, lower);
        Bound { columns: Vec::new(), x: Vec::new(), pi, lower, slack, rounds: 0 }
    }

    /// Whether `L(π)`, less its rounding slack, proves that no selection is worth `upper − 1` or less
    /// (never when the slack reaches 1/2: the integer step could not be trusted).
    pub fn proves(&self, upper: i64) -> bool {
        self.slack < 0.5 && self.lower - self.slack > (upper - 1) as f64
    }
}

fn slack(part: &Part, pi: &[f64], lower: f64) -> f64 {
    1e-9 * (part.items.iter().map(|&i| pi[i].abs()).sum::<f64>() + lower.abs() + 1.0)
}

/// The Lagrangian bound of `part` under `penalty`, starting the restricted LP from `start` (a
/// selection of the part) and each group's [`INITIAL_PER_GROUP`] columns of lowest reduced cost under
/// the subgradient's multipliers, until no column prices out, [`MAX_ROUNDS`], or `deadline`; when a
/// restricted LP does not solve (time, convergence, non-finite duals), the previous round's bound, and
/// `None` when that was the first. Deterministic without a deadline.
pub fn lagrangian_bound(
    p: &SetPacking,
    part: &Part,
    penalty: i64,
    start: &[usize],
    deadline: Option<Instant>,
) -> Option<Bound> {
    let mut in_lp = vec![false; p.columns.len()];
    start.iter().for_each(|&k| in_lp[k] = true);
    let upper = value(p, part, start, penalty);
    let pi0 = subgradient(p, part, penalty, upper);
    let mut per_group: Vec<Vec<(f64, usize)>> = vec![Vec::new(); p.groups];
    for &k in &part.columns {
        per_group[p.columns[k].group].push((reduced_cost(p, k, &pi0), k));
    }
    for list in &mut per_group {
        let n = INITIAL_PER_GROUP.min(list.len());
        if n == 0 {
            continue;
        }
        list.select_nth_unstable_by(n - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        list[..n].iter().for_each(|&(_, k)| in_lp[k] = true);
    }
    let scale = 1.0 + part.columns.iter().map(|&k| p.columns[k].cost.abs()).max().unwrap_or(0).max(penalty) as f64;
    let tolerance = 1e-7 * scale;
    let mut rounds = 0;
    let mut last: Option<Bound> = None;
    loop {
        rounds += 1;
        let columns: Vec<usize> = part.columns.iter().copied().filter(|&k| in_lp[k]).collect();
        let lp_part = Part { groups: part.groups.clone(), items: part.items.clone(), columns };
        let m = model(p, &lp_part, Weights::Penalised(penalty), VarSpec::non_negative());
        let remaining = deadline.map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64());
        let lp = solve_lp_clarabel(&m, remaining).ok().filter(|lp| lp.status == LpStatus::Optimal);
        let Some(lp) = lp else {
            // Out of time or not converged: the previous round's multipliers still give a bound.
            return last;
        };
        if !lp.duals.iter().all(|y| y.is_finite()) {
            return last;
        }
        let ng = part.groups.len();
        let mut pi = vec![0.0; p.items()];
        let mut mu = vec![0.0; p.groups];
        for (j, &g) in part.groups.iter().enumerate() {
            mu[g] = lp.duals[j];
        }
        for (j, &i) in part.items.iter().enumerate() {
            pi[i] = lp.duals[ng + j];
        }
        // Pricing: each group's most negative LP reduced costs cost − Σπ − μ_g among columns not yet in.
        let mut joining: Vec<Vec<(f64, usize)>> = vec![Vec::new(); p.groups];
        for &k in &part.columns {
            if in_lp[k] {
                continue;
            }
            let rc = reduced_cost(p, k, &pi) - mu[p.columns[k].group];
            if rc < -tolerance {
                joining[p.columns[k].group].push((rc, k));
            }
        }
        let mut joined = 0;
        for list in &mut joining {
            list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, k) in list.iter().take(JOIN_PER_GROUP) {
                in_lp[k] = true;
                joined += 1;
            }
        }
        let lower = lagrangian_value(p, part, penalty, &pi);
        if !lower.is_finite() {
            return last;
        }
        let slack = slack(part, &pi, lower);
        let x = lp.x[..lp_part.columns.len()].to_vec();
        let bound = Bound { columns: lp_part.columns, x, pi, lower, slack, rounds };
        let out_of_time = deadline.is_some_and(|d| Instant::now() >= d);
        if joined == 0 || rounds >= MAX_ROUNDS || out_of_time {
            return Some(bound);
        }
        last = Some(bound);
    }
}

/// Multipliers from [`SUBGRADIENT_STEPS`] subgradient steps on `L(π)` (Polyak steps towards `upper`,
/// halved when the bound stalls), starting from each item's cheapest column per item covered; only the
/// first LP's columns depend on them.
fn subgradient(p: &SetPacking, part: &Part, penalty: i64, upper: i64) -> Vec<f64> {
    let mut pi = vec![f64::INFINITY; p.items()];
    for &k in &part.columns {
        let c = &p.columns[k];
        let share = c.cost as f64 / c.items.len().max(1) as f64;
        c.items.iter().for_each(|&i| pi[i] = pi[i].min(share));
    }
    for &i in &part.items {
        if !pi[i].is_finite() {
            pi[i] = 0.0;
        }
    }
    let mut best_pi = pi.clone();
    let mut best = f64::NEG_INFINITY;
    let mut step = 1.0;
    let mut stall = 0;
    let mut arg: Vec<Option<(f64, usize)>> = vec![None; p.groups];
    let mut grad = vec![0.0f64; p.items()];
    for _ in 0..SUBGRADIENT_STEPS {
        arg.iter_mut().for_each(|a| *a = None);
        for &k in &part.columns {
            let g = p.columns[k].group;
            let rc = reduced_cost(p, k, &pi);
            if rc < 0.0 && arg[g].is_none_or(|(b, _)| rc < b) {
                arg[g] = Some((rc, k));
            }
        }
        let mut val = 0.0;
        for &i in &part.items {
            let uncover = !p.must[i] && (penalty as f64) < pi[i];
            val += pi[i] + if uncover { penalty as f64 - pi[i] } else { 0.0 };
            grad[i] = if uncover { 0.0 } else { 1.0 };
        }
        for &g in &part.groups {
            if let Some((rc, k)) = arg[g] {
                val += rc;
                p.columns[k].items.iter().for_each(|&i| grad[i] -= 1.0);
            }
        }
        if val > best {
            (best, stall) = (val, 0);
            best_pi.clone_from(&pi);
        } else {
            stall += 1;
            if stall >= 5 {
                (step, stall) = (step / 2.0, 0);
            }
        }
        let norm: f64 = part.items.iter().map(|&i| grad[i] * grad[i]).sum();
        if norm < 0.5 {
            break;
        }
        let t = step * ((upper as f64) - val).max(1.0) / norm;
        part.items.iter().for_each(|&i| pi[i] += t * grad[i]);
    }
    best_pi
}

/// `rc_c = cost_c − Σ_{i∈c} π_i`.
pub fn reduced_cost(p: &SetPacking, k: usize, pi: &[f64]) -> f64 {
    let c = &p.columns[k];
    c.cost as f64 - c.items.iter().map(|&i| pi[i]).sum::<f64>()
}

/// Each group's `min(0, min_c rc_c)` over the part's columns.
fn group_minima(p: &SetPacking, part: &Part, pi: &[f64]) -> Vec<f64> {
    let mut best = vec![0.0f64; p.groups];
    for &k in &part.columns {
        let g = p.columns[k].group;
        best[g] = best[g].min(reduced_cost(p, k, pi));
    }
    best
}

/// `L(π)` over the part, for any multipliers `pi` (one per item of the problem).
pub fn lagrangian_value(p: &SetPacking, part: &Part, penalty: i64, pi: &[f64]) -> f64 {
    let best = group_minima(p, part, pi);
    let items: f64 =
        part.items.iter().map(|&i| pi[i] + if p.must[i] { 0.0 } else { (penalty as f64 - pi[i]).min(0.0) }).sum();
    items + part.groups.iter().map(|&g| best[g]).sum::<f64>()
}

/// The columns of the part that may be in a selection of value at most `upper − 1` (the others cost
/// at least `L(π) + pen > upper − 1`), plus `incumbent`'s; ascending.
pub fn kept_columns(p: &SetPacking, part: &Part, bound: &Bound, upper: i64, incumbent: &[usize]) -> Vec<usize> {
    let best = group_minima(p, part, &bound.pi);
    // A larger slack only keeps more columns.
    let room = (upper - 1) as f64 - bound.lower + bound.slack + 1e-9 * upper.unsigned_abs() as f64;
    let mut kept: Vec<usize> = part
        .columns
        .iter()
        .copied()
        .filter(|&k| reduced_cost(p, k, &bound.pi) - best[p.columns[k].group] <= room)
        .chain(incumbent.iter().copied())
        .collect();
    kept.sort_unstable();
    kept.dedup();
    kept
}
