//! [`solve`]: the whole problem part by part, each by enumeration (one group), reduced-cost fixing
//! with branch and bound, or the backend ILP, under deterministic work limits (nodes of the own search,
//! a cap on the columns sent to the backend) and an optional wall-clock limit. Never worse than the
//! start it is given; every limit that cuts a part is recorded.

use super::bound::{kept_columns, lagrangian_bound};
use super::branch::{branch_and_bound, round_lp};
use super::{backend_ilp, components, is_selection, parts, penalty, totals, value, Objective, Part, SetPacking};
use crate::error::{Result, SolverError};
use crate::lp::IlpStatus;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Whether a part with more than one group goes through reduced-cost fixing before its ILP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fixing {
    /// The backend ILP over every column.
    Off,
    /// Reduced-cost fixing first, then branch and bound (and the backend) over the columns kept.
    On,
    /// `On` for parts of at least [`FIXING_MIN_COLUMNS`] columns or above the backend's column cap.
    Auto,
}

/// Parts at least this large use reduced-cost fixing under [`Fixing::Auto`].
pub const FIXING_MIN_COLUMNS: usize = 1000;

/// The limits of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Wall-clock limit in seconds for the whole solve (`None`: none; then the solve is deterministic).
    pub time_limit_s: Option<f64>,
    /// Nodes that branch and bound may expand per component (deterministic).
    pub node_limit: u64,
    /// Parts or components with more columns are never sent to the backend ILP (deterministic; the
    /// backend has no work limit of its own): they keep the best selection found by the own search.
    pub max_backend_columns: Option<usize>,
    /// Reduced-cost fixing.
    pub fixing: Fixing,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { time_limit_s: None, node_limit: 5_000, max_backend_columns: None, fixing: Fixing::Auto }
    }
}

/// Why a part was not proven optimal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CutReason {
    /// The wall-clock limit stopped the backend or left no time for the part.
    TimeLimit,
    /// Branch and bound reached its node limit on a component above the backend's column cap.
    NodeLimit,
    /// The part is above the backend's column cap and fixing is off (or its LP failed).
    ColumnCap,
    /// The backend returned no proof (no valid selection at least as good as the incumbent).
    BackendUnproven,
    /// The backend failed to run (a numerical failure, for example): the part keeps its incumbent.
    BackendFailed,
}

/// One cut: where and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cut {
    /// The part (in [`super::parts`] order).
    pub part: usize,
    /// The component of the part's kept columns, when the cut happened after fixing.
    pub component: Option<usize>,
    /// Columns of the part or component.
    pub columns: usize,
    /// Why.
    pub reason: CutReason,
}

/// What reduced-cost fixing did, summed over the parts it ran on.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FixingStats {
    /// Parts it ran on.
    pub parts: usize,
    /// Their columns.
    pub columns: usize,
    /// Columns of the last restricted LPs.
    pub lp_columns: usize,
    /// Rounds of column generation.
    pub rounds: usize,
    /// Columns left after fixing (0 for a part settled by the bound alone).
    pub kept: usize,
    /// Parts whose LP failed (then solved over every column).
    pub lp_failed: usize,
    /// Branch-and-bound nodes expanded.
    pub nodes: u64,
    /// Independent components of the kept columns.
    pub components: usize,
    /// Components where branch and bound stopped at its node limit or the deadline.
    pub search_stopped: usize,
}

/// The outcome of [`solve`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// The chosen columns, ascending.
    pub chosen: Vec<usize>,
    /// Items covered.
    pub covered: usize,
    /// Σ cost of the chosen columns.
    pub cost: i64,
    /// Σ over parts of `cost + P · uncovered`, with each part's penalty `P`.
    pub objective: i64,
    /// The same for the start.
    pub start_objective: i64,
    /// Independent parts.
    pub parts: usize,
    /// Parts settled by enumeration (one group).
    pub by_enumeration: usize,
    /// Parts proven optimal otherwise (bound, branch and bound, backend).
    pub proven_parts: usize,
    /// Whether every part is proven optimal.
    pub proven_optimal: bool,
    /// Every cut, in part order.
    pub cuts: Vec<Cut>,
    /// What reduced-cost fixing did.
    pub fixing: FixingStats,
}

/// Solves `p` under `objective`, part by part, starting from `start` (a selection covering every must
/// item): the result is never worse than the start, and is proven optimal when no limit cut.
///
/// # Errors
/// A malformed problem, or a start that is not a selection covering every must item. Limits and
/// backend failures are not errors: they are [`Cut`]s, and the part keeps its best selection.
pub fn solve(p: &SetPacking, objective: Objective, start: &[usize], limits: &Limits) -> Result<Outcome> {
    p.validate()?;
    if let Objective::Penalty(c) = objective {
        if c < 1 {
            return Err(SolverError::InvalidModel(format!("penalty {c} is below 1")));
        }
    }
    let all: Vec<usize> = (0..p.items()).collect();
    if !is_selection(p, &all, start) {
        return Err(SolverError::InvalidModel("the start is not a selection covering every must item".into()));
    }
    let deadline = limits.time_limit_s.map(|t| Instant::now() + Duration::from_secs_f64(t.max(0.0)));
    let mut run = Run { p, objective, limits, deadline, cuts: Vec::new(), fixing: FixingStats::default() };
    let mut out = Outcome {
        chosen: Vec::new(),
        covered: 0,
        cost: 0,
        objective: 0,
        start_objective: 0,
        parts: 0,
        by_enumeration: 0,
        proven_parts: 0,
        proven_optimal: true,
        cuts: Vec::new(),
        fixing: FixingStats::default(),
    };
    for (index, part) in parts(p).into_iter().enumerate() {
        out.parts += 1;
        let pen = penalty(p, &part, objective);
        let part_start: Vec<usize> = start.iter().copied().filter(|k| part.columns.binary_search(k).is_ok()).collect();
        let start_value = value(p, &part, &part_start, pen);
        let incumbent = Incumbent { value: start_value, chosen: part_start };
        let chosen = if part.groups.len() <= 1 {
            out.by_enumeration += 1;
            enumerate_one(p, &part, pen)
        } else {
            let cuts_before = run.cuts.len();
            let chosen = run.part(index, &part, pen, incumbent)?;
            if run.cuts.len() == cuts_before {
                out.proven_parts += 1;
            }
            chosen
        };
        out.objective += value(p, &part, &chosen, pen);
        out.start_objective += start_value;
        out.chosen.extend(chosen);
    }
    out.chosen.sort_unstable();
    (out.covered, out.cost) = totals(p, &out.chosen);
    out.proven_optimal = run.cuts.is_empty();
    out.cuts = run.cuts;
    out.fixing = run.fixing;
    Ok(out)
}

/// The best selection known for a part, and its value.
#[derive(Clone)]
struct Incumbent {
    chosen: Vec<usize>,
    value: i64,
}

struct Run<'a> {
    p: &'a SetPacking,
    objective: Objective,
    limits: &'a Limits,
    deadline: Option<Instant>,
    cuts: Vec<Cut>,
    fixing: FixingStats,
}

impl Run<'_> {
    fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn remaining(&self) -> Option<f64> {
        self.deadline.map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
    }

    fn over_cap(&self, columns: usize) -> bool {
        self.limits.max_backend_columns.is_some_and(|c| columns > c)
    }

    fn cut(&mut self, part: usize, component: Option<usize>, columns: usize, reason: CutReason) {
        self.cuts.push(Cut { part, component, columns, reason });
    }

    /// A part with more than one group.
    fn part(&mut self, index: usize, part: &Part, pen: i64, incumbent: Incumbent) -> Result<Vec<usize>> {
        if self.expired() {
            self.cut(index, None, part.columns.len(), CutReason::TimeLimit);
            return Ok(incumbent.chosen);
        }
        let too_big = self.over_cap(part.columns.len());
        let on = match self.limits.fixing {
            Fixing::Off => false,
            Fixing::On => true,
            Fixing::Auto => part.columns.len() >= FIXING_MIN_COLUMNS || too_big,
        };
        if on {
            self.by_fixing(index, part, pen, incumbent)
        } else {
            Ok(self.directly(index, None, part, pen, incumbent)?.chosen)
        }
    }

    /// The backend ILP over every column of `part` (a part, or a component of one), never worse than
    /// `incumbent`; a cut when over the column cap, out of time, or unproven.
    fn directly(
        &mut self,
        index: usize,
        component: Option<usize>,
        part: &Part,
        pen: i64,
        incumbent: Incumbent,
    ) -> Result<Incumbent> {
        let n = part.columns.len();
        if self.over_cap(n) {
            self.cut(index, component, n, CutReason::ColumnCap);
            return Ok(incumbent);
        }
        if self.expired() {
            self.cut(index, component, n, CutReason::TimeLimit);
            return Ok(incumbent);
        }
        let Ok(res) = backend_ilp(self.p, part, self.backend_objective(pen), self.remaining()) else {
            self.cut(index, component, n, CutReason::BackendFailed);
            return Ok(incumbent);
        };
        let found = res.chosen.map(|x| Incumbent { value: value(self.p, part, &x, pen), chosen: x });
        let found = found.filter(|x| x.value <= incumbent.value);
        match (found, res.status) {
            (Some(x), IlpStatus::Optimal) => Ok(x),
            (found, IlpStatus::TimeLimit) => {
                self.cut(index, component, n, CutReason::TimeLimit);
                Ok(found.unwrap_or(incumbent))
            }
            (found, _) => {
                self.cut(index, component, n, CutReason::BackendUnproven);
                Ok(found.unwrap_or(incumbent))
            }
        }
    }

    /// The backend's objective: the caller's penalty, or the two-phase lexicographic solve.
    fn backend_objective(&self, pen: i64) -> Objective {
        match self.objective {
            Objective::Lexicographic => Objective::Lexicographic,
            Objective::Penalty(_) => Objective::Penalty(pen),
        }
    }

    /// Reduced-cost fixing: the Lagrangian bound from the LP's duals; a better incumbent from rounding
    /// the LP and from the ILP over the LP's columns; then, unless the bound proves it optimal, the
    /// columns fixing keeps, split into independent components, each settled by enumeration, branch
    /// and bound or, past its node limit, the backend ILP (when under the column cap).
    fn by_fixing(&mut self, index: usize, part: &Part, pen: i64, mut incumbent: Incumbent) -> Result<Vec<usize>> {
        let p = self.p;
        // Column generation may take half the time left, the ILPs the rest.
        let lp_deadline = self.deadline.map(|d| Instant::now() + d.saturating_duration_since(Instant::now()) / 2);
        let Some(bound) = lagrangian_bound(p, part, pen, &incumbent.chosen, lp_deadline) else {
            self.fixing.lp_failed += 1;
            return Ok(self.directly(index, None, part, pen, incumbent)?.chosen);
        };
        self.fixing.parts += 1;
        self.fixing.columns += part.columns.len();
        self.fixing.lp_columns += bound.columns.len();
        self.fixing.rounds += bound.rounds;
        let improve = |x: Vec<usize>, incumbent: &mut Incumbent| {
            let v = value(p, part, &x, pen);
            if v < incumbent.value {
                *incumbent = Incumbent { value: v, chosen: x };
            }
        };
        if let Some(x) = round_lp(p, part, &bound) {
            improve(x, &mut incumbent);
        }
        if bound.proves(incumbent.value) {
            return Ok(incumbent.chosen);
        }
        let columns = Part { groups: part.groups.clone(), items: part.items.clone(), columns: bound.columns.clone() };
        if !self.over_cap(columns.columns.len()) && !self.expired() {
            // A heuristic step: a backend failure here only loses its candidate.
            if let Ok(Some(x)) =
                backend_ilp(p, &columns, self.backend_objective(pen), self.remaining()).map(|r| r.chosen)
            {
                improve(x, &mut incumbent);
            }
        }
        if bound.proves(incumbent.value) {
            return Ok(incumbent.chosen);
        }
        let kept = kept_columns(p, part, &bound, incumbent.value, &incumbent.chosen);
        self.fixing.kept += kept.len();
        let mut chosen = Vec::new();
        for (c, comp) in components(p, &part.items, &kept).into_iter().enumerate() {
            self.fixing.components += 1;
            let start: Vec<usize> =
                incumbent.chosen.iter().copied().filter(|k| comp.columns.binary_search(k).is_ok()).collect();
            if comp.groups.len() <= 1 {
                chosen.extend(enumerate_one(p, &comp, pen));
                continue;
            }
            let upper = value(p, &comp, &start, pen);
            let searched =
                branch_and_bound(p, &comp, pen, &bound, &start, upper, self.limits.node_limit, self.deadline);
            self.fixing.nodes += searched.nodes;
            if searched.complete {
                chosen.extend(searched.chosen);
                continue;
            }
            self.fixing.search_stopped += 1;
            let best = Incumbent { value: searched.value, chosen: searched.chosen };
            if self.over_cap(comp.columns.len()) {
                self.cut(index, Some(c), comp.columns.len(), CutReason::NodeLimit);
                chosen.extend(best.chosen);
                continue;
            }
            chosen.extend(self.directly(index, Some(c), &comp, pen, best)?.chosen);
        }
        chosen.sort_unstable();
        Ok(chosen)
    }
}

/// A part with at most one group: the best single column (or none) that covers every must item.
fn enumerate_one(p: &SetPacking, part: &Part, pen: i64) -> Vec<usize> {
    let must: Vec<usize> = part.items.iter().copied().filter(|&i| p.must[i]).collect();
    let feasible = |k: &usize| must.iter().all(|i| p.columns[*k].items.contains(i));
    let none = must.is_empty().then(Vec::new);
    let best = part.columns.iter().filter(|k| feasible(k)).min_by_key(|&&k| (value(p, part, &[k], pen), k)).copied();
    match (best, none) {
        (Some(k), Some(n)) if value(p, part, &n, pen) <= value(p, part, &[k], pen) => n,
        (Some(k), _) => vec![k],
        (None, n) => n.unwrap_or_default(),
    }
}
