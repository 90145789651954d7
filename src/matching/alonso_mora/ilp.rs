//! Step 3 (BASELINES.md §1.5), the assignment ILP: at most one trip per vehicle, each request served
//! once or ignored at a penalty `c_ko`, must-serve requests never ignored. The greedy assignment
//! (largest trips first, cheapest first) is the start: the result is never worse than it, and is it when
//! the solver has no incumbent (no backend takes it as a MIP start: see `solvers::lp::solve_ilp`). Solved
//! with a relative MIP gap of 0 unless the time limit stops it.
//!
//! The ILP separates into independent parts (the connected components of vehicles and requests joined
//! by trips): each is solved alone, with one vehicle by enumeration, else by the `solvers` ILP backend.

use super::branch::{branch_and_bound, round_lp};
use super::fixing::{kept_edges, lagrangian_bound};
use crate::Error;
use ridematch_solvers::lp::{ilp_backend, solve_ilp, IlpOptions, IlpStatus, LinearModel, Sense, VarSpec};
use serde_json::json;
use std::time::{Duration, Instant};

/// One edge `(v, T)` of the RTV graph, in indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TripEdge {
    /// The vehicle.
    pub vehicle: usize,
    /// The requests of `T` (indices into the batch's requests).
    pub requests: Vec<usize>,
    /// `c_vT`.
    pub cost: i64,
    /// The status-quo edge `(v, A_v)` of a vehicle with assigned requests.
    pub status_quo: bool,
    /// Inserted without enumeration (greedy takes forced edges larger than `K_max` first).
    pub forced: bool,
}

/// The ILP's data.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TripProblem {
    /// Number of vehicles.
    pub vehicles: usize,
    /// Per request: whether it must stay served (`χ_r = 0`).
    pub must: Vec<bool>,
    /// The RTV edges.
    pub edges: Vec<TripEdge>,
    /// `K_max` (for the greedy's order).
    pub k_max: usize,
    /// The penalty per ignored request; `None`: lexicographic-safe per part.
    pub c_ko: Option<i64>,
}

/// The chosen trips and how they were found.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// Chosen edges, ascending.
    pub chosen: Vec<usize>,
    /// Requests served by the chosen edges.
    pub served: usize,
    /// Σ `c_vT` of the chosen edges.
    pub cost: i64,
    /// The greedy (or status-quo) start's served count and cost.
    pub start: (usize, i64),
    /// Independent parts, and how many were settled by enumeration, proven optimal by the ILP, stopped
    /// by the time limit, or left at the start.
    pub parts: usize,
    /// See `parts`.
    pub by_enumeration: usize,
    /// See `parts`.
    pub ilp_optimal: usize,
    /// See `parts`.
    pub ilp_time_limit: usize,
    /// See `parts`.
    pub at_start: usize,
    /// Whether the start needed the must-serve repair.
    pub must_repair: bool,
    /// Whether the selection is proven optimal for the trips generated.
    pub proven_optimal: bool,
    /// Σ over parts of `cost + c_ko · ignored`, with each part's penalty.
    pub objective: i64,
    /// The same for the start.
    pub start_objective: i64,
    /// What reduced-cost fixing did.
    pub fixing: FixingStats,
}

impl Selection {
    /// The record written into the solution's details.
    pub fn as_json(&self) -> serde_json::Value {
        json!({
            "served": self.served,
            "cost": self.cost,
            "objective": self.objective,
            "greedy": { "served": self.start.0, "cost": self.start.1, "objective": self.start_objective,
                        "must_serve_repair": self.must_repair },
            "parts": self.parts,
            "parts_by_enumeration": self.by_enumeration,
            "parts_ilp_optimal": self.ilp_optimal,
            "parts_ilp_time_limit": self.ilp_time_limit,
            "parts_at_start": self.at_start,
            "proven_optimal": self.proven_optimal,
            "backend": ilp_backend(),
            "mip_gap_requested": 0.0,
            "reduced_cost_fixing": {
                "parts": self.fixing.parts, "edges": self.fixing.edges, "lp_columns": self.fixing.lp_columns,
                "rounds": self.fixing.rounds, "kept": self.fixing.kept, "lp_failed": self.fixing.lp_failed,
                "nodes": self.fixing.nodes, "components": self.fixing.components,
                "search_stopped": self.fixing.search_stopped,
            },
        })
    }
}

/// The greedy assignment: forced edges larger than `K_max` first, then by size descending, cheapest
/// first (ties by vehicle, then requests), taking an edge when its vehicle and requests are free. When
/// it leaves a must-serve request out, the status-quo start instead: every status-quo edge, then the
/// greedy on what is left (always feasible). Returns the chosen edges and whether the repair ran.
pub fn greedy(p: &TripProblem) -> (Vec<usize>, bool) {
    let mut order: Vec<usize> = (0..p.edges.len()).collect();
    let key = |e: usize| {
        let t = &p.edges[e];
        let oversized = t.forced && t.requests.len() > p.k_max;
        (!oversized, std::cmp::Reverse(t.requests.len()), t.cost, t.vehicle, &t.requests)
    };
    order.sort_unstable_by(|&a, &b| key(a).cmp(&key(b)).then(a.cmp(&b)));
    let (chosen, served) = pack(p, Vec::new(), order.iter().copied());
    if p.must.iter().zip(&served).all(|(&m, &s)| !m || s) {
        return (chosen, false);
    }
    let status_quo: Vec<usize> = (0..p.edges.len()).filter(|&e| p.edges[e].status_quo).collect();
    (pack(p, status_quo, order.iter().copied()).0, true)
}

/// `chosen` (a selection), then each edge of `order` whose vehicle and requests are still free: the
/// selection, ascending, and which requests it serves.
pub(super) fn pack(
    p: &TripProblem,
    mut chosen: Vec<usize>,
    order: impl Iterator<Item = usize>,
) -> (Vec<usize>, Vec<bool>) {
    let mut v_used = vec![false; p.vehicles];
    let mut r_used = vec![false; p.must.len()];
    for &e in &chosen {
        v_used[p.edges[e].vehicle] = true;
        p.edges[e].requests.iter().for_each(|&r| r_used[r] = true);
    }
    for e in order {
        let t = &p.edges[e];
        if !v_used[t.vehicle] && t.requests.iter().all(|&r| !r_used[r]) {
            v_used[t.vehicle] = true;
            t.requests.iter().for_each(|&r| r_used[r] = true);
            chosen.push(e);
        }
    }
    chosen.sort_unstable();
    (chosen, r_used)
}

/// How a part of the ILP with more than one vehicle is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fixing {
    /// The ILP over every edge.
    Off,
    /// Reduced-cost fixing first (`fixing.rs`), then the ILP over the edges that can still matter.
    On,
    /// `On` for parts with at least [`FIXING_MIN_EDGES`] edges.
    Auto,
}

/// Parts at least this large use reduced-cost fixing under [`Fixing::Auto`].
pub const FIXING_MIN_EDGES: usize = 1000;

/// What reduced-cost fixing did, summed over the parts it ran on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FixingStats {
    /// Parts it ran on.
    pub parts: usize,
    /// Their edges.
    pub edges: usize,
    /// Columns of the last restricted LPs.
    pub lp_columns: usize,
    /// Rounds of column generation.
    pub rounds: usize,
    /// Edges left for the final ILP (0 for a part settled without it).
    pub kept: usize,
    /// Parts whose clarabel LP failed (solved over every edge instead).
    pub lp_failed: usize,
    /// Branch-and-bound nodes expanded.
    pub nodes: u64,
    /// Independent components of the kept edges.
    pub components: usize,
    /// Components where branch and bound hit its node limit or the deadline (the backend ILP took over).
    pub search_stopped: usize,
}

/// Solves the ILP within `time_limit_s` for the whole batch, part by part, with [`Fixing::Auto`].
///
/// # Errors
/// See [`solve_trips_with`].
pub fn solve_trips(p: &TripProblem, time_limit_s: Option<f64>) -> Result<Selection, Error> {
    solve_trips_with(p, time_limit_s, Fixing::Auto)
}

/// Solves the ILP within `time_limit_s` for the whole batch, part by part.
///
/// # Errors
/// A failure of the ILP backend, or a problem whose must-serve requests no start covers (the caller
/// broke the status-quo invariant).
pub fn solve_trips_with(p: &TripProblem, time_limit_s: Option<f64>, fixing: Fixing) -> Result<Selection, Error> {
    let started = Instant::now();
    let deadline = time_limit_s.map(|t| started + Duration::from_secs_f64(t.max(0.0)));
    let (start, must_repair) = greedy(p);
    if !covers_must(p, &start) {
        return Err(Error::invalid("--algo alonso-mora", "internal error: no start serves every must-serve request"));
    }
    let mut sel = Selection {
        chosen: Vec::new(),
        served: 0,
        cost: 0,
        start: totals(p, &start),
        parts: 0,
        by_enumeration: 0,
        ilp_optimal: 0,
        ilp_time_limit: 0,
        at_start: 0,
        must_repair,
        proven_optimal: true,
        objective: 0,
        start_objective: 0,
        fixing: FixingStats::default(),
    };
    for part in parts(p) {
        sel.parts += 1;
        let c_ko = p.c_ko.unwrap_or_else(|| safe_penalty(p, &part));
        let part_start: Vec<usize> = start.iter().copied().filter(|e| part.edges.binary_search(e).is_ok()).collect();
        let start_value = value(p, &part, &part_start, c_ko);
        let solved = if part.vehicles.len() <= 1 {
            Solved::Enumerated(enumerate_one(p, &part, c_ko))
        } else if expired(deadline) {
            Solved::AtStart
        } else {
            let on = match fixing {
                Fixing::Off => false,
                Fixing::On => true,
                Fixing::Auto => part.edges.len() >= FIXING_MIN_EDGES,
            };
            let incumbent = Incumbent { chosen: part_start.clone(), value: start_value };
            if on {
                by_fixing(p, &part, c_ko, incumbent, deadline, &mut sel.fixing)?
            } else {
                directly(p, &part, c_ko, start_value, deadline)?
            }
        };
        let (chosen, proven) = match solved {
            Solved::Enumerated(x) => {
                sel.by_enumeration += 1;
                (x, true)
            }
            Solved::Optimal(x) => {
                sel.ilp_optimal += 1;
                (x, true)
            }
            Solved::TimeLimit(x) => {
                sel.ilp_time_limit += 1;
                (x.unwrap_or_else(|| part_start.clone()), false)
            }
            Solved::AtStart => {
                sel.at_start += 1;
                (part_start.clone(), false)
            }
        };
        sel.proven_optimal &= proven;
        sel.objective += value(p, &part, &chosen, c_ko);
        sel.start_objective += start_value;
        sel.chosen.extend(chosen);
    }
    sel.chosen.sort_unstable();
    (sel.served, sel.cost) = totals(p, &sel.chosen);
    Ok(sel)
}

/// How a part was settled.
enum Solved {
    /// One vehicle: the best edge by enumeration.
    Enumerated(Vec<usize>),
    /// Proven optimal.
    Optimal(Vec<usize>),
    /// The time limit stopped the ILP: its best selection when no worse than the start.
    TimeLimit(Option<Vec<usize>>),
    /// No time left, or the backend gave nothing usable: the start.
    AtStart,
}

/// The best selection known for a part, and its value.
struct Incumbent {
    chosen: Vec<usize>,
    value: i64,
}

/// The ILP over every edge of the part, never worse than `incumbent`.
fn directly(p: &TripProblem, part: &Part, c_ko: i64, upper: i64, deadline: Option<Instant>) -> Result<Solved, Error> {
    let (found, status) = solve_part(p, part, c_ko, remaining(deadline))?;
    let found = found.filter(|x| value(p, part, x, c_ko) <= upper);
    Ok(match (found, status) {
        (Some(x), IlpStatus::Optimal) => Solved::Optimal(x),
        (found, IlpStatus::TimeLimit) => Solved::TimeLimit(found),
        _ => Solved::AtStart,
    })
}

/// Reduced-cost fixing (`fixing.rs`): the Lagrangian bound from the LP's duals; a better incumbent
/// from rounding the LP and from the ILP over the LP's columns; then, unless the bound proves it
/// optimal, the edges fixing keeps, split into independent components, each settled by enumeration,
/// branch and bound (`branch.rs`) or, past its node limit, the backend ILP.
fn by_fixing(
    p: &TripProblem,
    part: &Part,
    c_ko: i64,
    mut incumbent: Incumbent,
    deadline: Option<Instant>,
    stats: &mut FixingStats,
) -> Result<Solved, Error> {
    // Column generation may take half the time left, the ILPs the rest.
    let lp_deadline = deadline.map(|d| Instant::now() + d.saturating_duration_since(Instant::now()) / 2);
    let Some(bound) = lagrangian_bound(p, part, c_ko, &incumbent.chosen, lp_deadline) else {
        stats.lp_failed += 1;
        return directly(p, part, c_ko, incumbent.value, deadline);
    };
    stats.parts += 1;
    stats.edges += part.edges.len();
    stats.lp_columns += bound.columns.len();
    stats.rounds += bound.rounds;
    if let Some(x) = round_lp(p, part, &bound).filter(|x| value(p, part, x, c_ko) < incumbent.value) {
        incumbent = Incumbent { value: value(p, part, &x, c_ko), chosen: x };
    }
    if bound.proves(incumbent.value) {
        return Ok(Solved::Optimal(incumbent.chosen));
    }
    let columns =
        Part { vehicles: part.vehicles.clone(), requests: part.requests.clone(), edges: bound.columns.clone() };
    let (found, _) = solve_part(p, &columns, c_ko, remaining(deadline))?;
    if let Some(x) = found.filter(|x| value(p, part, x, c_ko) < incumbent.value) {
        incumbent = Incumbent { value: value(p, part, &x, c_ko), chosen: x };
    }
    if bound.proves(incumbent.value) {
        return Ok(Solved::Optimal(incumbent.chosen));
    }
    let kept = kept_edges(p, part, &bound, incumbent.value, &incumbent.chosen);
    stats.kept += kept.len();
    // What fixing keeps falls apart into independent components: each solved alone, by enumeration
    // with one vehicle, else by branch and bound, else (node limit) by the backend ILP.
    let mut chosen = Vec::new();
    let mut proven = true;
    for comp in components(p, &part.requests, &kept) {
        stats.components += 1;
        let start: Vec<usize> =
            incumbent.chosen.iter().copied().filter(|e| comp.edges.binary_search(e).is_ok()).collect();
        if comp.vehicles.len() <= 1 {
            chosen.extend(enumerate_one(p, &comp, c_ko));
            continue;
        }
        let upper = value(p, &comp, &start, c_ko);
        let searched = branch_and_bound(p, &comp, c_ko, &bound, &comp.edges, &start, upper, deadline);
        stats.nodes += searched.nodes;
        if searched.complete {
            chosen.extend(searched.chosen);
            continue;
        }
        stats.search_stopped += 1;
        let settled =
            if expired(deadline) { Solved::AtStart } else { directly(p, &comp, c_ko, searched.value, deadline)? };
        match settled {
            Solved::Optimal(x) => chosen.extend(x),
            Solved::TimeLimit(Some(x)) => {
                proven = false;
                chosen.extend(x);
            }
            _ => {
                proven = false;
                chosen.extend(searched.chosen);
            }
        }
    }
    chosen.sort_unstable();
    Ok(if proven { Solved::Optimal(chosen) } else { Solved::TimeLimit(Some(chosen)) })
}

/// Whether `deadline` has passed.
pub(super) fn expired(deadline: Option<Instant>) -> bool {
    deadline.is_some_and(|d| Instant::now() >= d)
}

/// Seconds until `deadline`.
fn remaining(deadline: Option<Instant>) -> Option<f64> {
    deadline.map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
}

/// One independent part: its vehicles, requests and edges (each ascending).
pub(super) struct Part {
    pub vehicles: Vec<usize>,
    pub requests: Vec<usize>,
    pub edges: Vec<usize>,
}

/// The connected components of vehicles and requests joined by edges; a request without any edge is
/// a part of its own (it can only be ignored).
pub(super) fn parts(p: &TripProblem) -> Vec<Part> {
    let all: Vec<usize> = (0..p.edges.len()).collect();
    let requests: Vec<usize> = (0..p.must.len()).collect();
    components(p, &requests, &all)
}

/// The connected components of `requests` and the vehicles of `edges`, joined by `edges` (every edge's
/// requests among `requests`), each part's lists ascending.
pub(super) fn components(p: &TripProblem, requests: &[usize], edges: &[usize]) -> Vec<Part> {
    let n = p.vehicles + p.must.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for &e in edges {
        let t = &p.edges[e];
        for &r in &t.requests {
            let (a, b) = (find(&mut parent, t.vehicle), find(&mut parent, p.vehicles + r));
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut out: Vec<Part> = Vec::new();
    let mut part_of = |parent: &mut [usize], x: usize, out: &mut Vec<Part>| {
        let root = find(parent, x);
        if index[root] == usize::MAX {
            index[root] = out.len();
            out.push(Part { vehicles: Vec::new(), requests: Vec::new(), edges: Vec::new() });
        }
        index[root]
    };
    let mut has_edge = vec![false; p.vehicles];
    edges.iter().for_each(|&e| has_edge[p.edges[e].vehicle] = true);
    for v in (0..p.vehicles).filter(|&v| has_edge[v]) {
        let k = part_of(&mut parent, v, &mut out);
        out[k].vehicles.push(v);
    }
    for &r in requests {
        let k = part_of(&mut parent, p.vehicles + r, &mut out);
        out[k].requests.push(r);
    }
    for &e in edges {
        let k = part_of(&mut parent, p.edges[e].vehicle, &mut out);
        out[k].edges.push(e);
    }
    out
}

/// `1 + Σ_v max(0, max_T c_vT)` over the part: serving one more request always outweighs any cost.
pub(super) fn safe_penalty(p: &TripProblem, part: &Part) -> i64 {
    let mut best = vec![0i64; p.vehicles];
    for &e in &part.edges {
        let t = &p.edges[e];
        best[t.vehicle] = best[t.vehicle].max(t.cost);
    }
    1 + part.vehicles.iter().map(|&v| best[v]).sum::<i64>()
}

/// `Σ c_vT + c_ko · ignored` of `chosen` within `part`.
pub(super) fn value(p: &TripProblem, part: &Part, chosen: &[usize], c_ko: i64) -> i64 {
    let (served, cost) = totals(p, chosen);
    cost + c_ko * (part.requests.len() - served) as i64
}

fn totals(p: &TripProblem, chosen: &[usize]) -> (usize, i64) {
    chosen.iter().fold((0, 0), |(s, c), &e| (s + p.edges[e].requests.len(), c + p.edges[e].cost))
}

fn covers_must(p: &TripProblem, chosen: &[usize]) -> bool {
    let mut served = vec![false; p.must.len()];
    for &e in chosen {
        p.edges[e].requests.iter().for_each(|&r| served[r] = true);
    }
    p.must.iter().zip(&served).all(|(&m, &s)| !m || s)
}

/// A part with at most one vehicle: the best single edge (or none) that serves every must-serve request.
fn enumerate_one(p: &TripProblem, part: &Part, c_ko: i64) -> Vec<usize> {
    let must: Vec<usize> = part.requests.iter().copied().filter(|&r| p.must[r]).collect();
    let feasible = |e: &usize| must.iter().all(|r| p.edges[*e].requests.contains(r));
    let none = must.is_empty().then(Vec::new);
    let best = part.edges.iter().filter(|e| feasible(e)).min_by_key(|&&e| (value(p, part, &[e], c_ko), e)).copied();
    match (best, none) {
        (Some(e), Some(n)) if value(p, part, &n, c_ko) <= value(p, part, &[e], c_ko) => n,
        (Some(e), _) => vec![e],
        (None, n) => n.unwrap_or_default(),
    }
}

/// The part's ILP over `part.edges` (`var`: binary, or non-negative for the LP relaxation): one
/// variable per edge, then one `χ_r` per request that may be ignored; the vehicle rows (`≤ 1`) in
/// `part.vehicles` order, then the request rows (`= 1`) in `part.requests` order.
pub(super) fn part_model(p: &TripProblem, part: &Part, c_ko: i64, var: VarSpec) -> LinearModel {
    let mut m = LinearModel::default();
    for &e in &part.edges {
        m.add_var(var, p.edges[e].cost as f64);
    }
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.must.len()];
    let mut per_vehicle: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.vehicles];
    for (j, &e) in part.edges.iter().enumerate() {
        per_vehicle[p.edges[e].vehicle].push((j, 1.0));
        for &r in &p.edges[e].requests {
            rows[r].push((j, 1.0));
        }
    }
    for &v in &part.vehicles {
        m.add_row(std::mem::take(&mut per_vehicle[v]), Sense::Le, 1.0);
    }
    for &r in &part.requests {
        let mut row = std::mem::take(&mut rows[r]);
        if !p.must[r] {
            let chi = m.add_var(var, c_ko as f64);
            row.push((chi, 1.0));
        }
        m.add_row(row, Sense::Eq, 1.0);
    }
    m
}

/// The part's ILP: the chosen edges (when the backend returned a solution that
/// rounds to a feasible selection) and the status.
fn solve_part(
    p: &TripProblem,
    part: &Part,
    c_ko: i64,
    time_limit_s: Option<f64>,
) -> Result<(Option<Vec<usize>>, IlpStatus), Error> {
    let m = part_model(p, part, c_ko, VarSpec::binary());
    let opts = IlpOptions { time_limit_seconds: time_limit_s, exact: true, mip_gap: None };
    let res =
        solve_ilp(&m, &opts).map_err(|e| Error::invalid("--algo alonso-mora", format!("the trip ILP failed: {e}")))?;
    if res.values.is_empty() {
        return Ok((None, res.status));
    }
    let chosen: Vec<usize> = part.edges.iter().zip(&res.values).filter(|(_, &x)| x > 0.5).map(|(&e, _)| e).collect();
    Ok((valid(p, part, &chosen).then_some(chosen), res.status))
}

/// Whether `chosen` is a selection: one edge per vehicle, disjoint requests, every must-serve request
/// of its part served.
fn valid(p: &TripProblem, part: &Part, chosen: &[usize]) -> bool {
    let mut v_used = vec![false; p.vehicles];
    let mut r_used = vec![false; p.must.len()];
    for &e in chosen {
        let t = &p.edges[e];
        if std::mem::replace(&mut v_used[t.vehicle], true) {
            return false;
        }
        for &r in &t.requests {
            if std::mem::replace(&mut r_used[r], true) {
                return false;
            }
        }
    }
    part.requests.iter().all(|&r| !p.must[r] || r_used[r])
}
