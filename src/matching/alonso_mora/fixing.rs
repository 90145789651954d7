//! Reduced-cost fixing for one part of the trip ILP: an exact reduction that lets a large ILP be solved
//! over the few edges that can still matter.
//!
//! Relaxing the request rows `Σ_{T∋r} ε_{vT} + χ_r = 1` with multipliers `π` leaves one choice per
//! vehicle and one per request, so for **any** `π`
//!
//! ```text
//! L(π) = Σ_r π_r + Σ_v min(0, min_T rc_vT) + Σ_{r ∉ must} min(0, c_ko − π_r),   rc_vT = c_vT − Σ_{r∈T} π_r
//! ```
//!
//! is a lower bound on the part's optimum, and a selection containing edge `(v, T)` costs at least
//! `L(π) + pen_vT` with the penalty `pen_vT = rc_vT − min(0, min_T' rc_vT') ≥ 0`. With costs in integers
//! and an incumbent of value `UB`, an edge with `L(π) + pen_vT > UB − 1` is in no better selection: the
//! ILP over the other edges and the incumbent's has the part's optimum.
//!
//! `π` is the LP relaxation's dual, found by column generation: clarabel solves the LP over a small set
//! of edges (the start's, and each vehicle's most promising under multipliers warmed by a few
//! subgradient steps), every edge of the part is priced against its duals, and each vehicle's most
//! negative edges join, until none prices out. The bound needs no convergence: it holds for whatever
//! `π` the last round gave.

use super::ilp::{expired, part_model, Part, TripProblem};
use ridematch_solvers::lp::{solve_lp_clarabel, LpStatus, VarSpec};
use std::time::Instant;

/// Edges joining per vehicle and round of column generation.
const JOIN_PER_VEHICLE: usize = 3;
/// Edges per vehicle in the first restricted LP, by reduced cost under the subgradient's multipliers.
const INITIAL_PER_VEHICLE: usize = 5;
/// Subgradient steps that warm the multipliers before the first LP.
const SUBGRADIENT_STEPS: usize = 60;
/// Rounds of column generation at most.
const MAX_ROUNDS: usize = 60;

/// The Lagrangian bound of a part and the LP columns that produced it.
#[derive(Clone, Debug)]
pub(super) struct Bound {
    /// The edges of the last restricted LP, ascending (a subset of the part's).
    pub columns: Vec<usize>,
    /// Their values in that LP's solution.
    pub x: Vec<f64>,
    /// `π_r`, per request of the batch (0 outside the part).
    pub pi: Vec<f64>,
    /// `L(π)`.
    pub lower: f64,
    /// A bound on the rounding error of `lower` and of any penalty: `1e-9 · (Σ_r |π_r| + |L(π)| + 1)`.
    pub slack: f64,
    /// Rounds of column generation run.
    pub rounds: usize,
}

impl Bound {
    /// Whether `L(π)`, less its rounding slack, proves that no selection is worth `upper − 1` or less
    /// (never when the slack reaches 1/2: the integer step could not be trusted).
    pub fn proves(&self, upper: i64) -> bool {
        self.slack < 0.5 && self.lower - self.slack > (upper - 1) as f64
    }
}

/// The Lagrangian bound of `part`, starting the restricted LP from `start` (a feasible selection of
/// the part) and each vehicle's [`INITIAL_PER_VEHICLE`] edges of lowest reduced cost under the
/// subgradient's multipliers, until no edge prices out, [`MAX_ROUNDS`], or `deadline`; when a
/// restricted LP does not solve (time, convergence, non-finite duals), the previous round's bound, and
/// `None` when that was the first.
pub(super) fn lagrangian_bound(
    p: &TripProblem,
    part: &Part,
    c_ko: i64,
    start: &[usize],
    deadline: Option<Instant>,
) -> Option<Bound> {
    let mut in_lp = vec![false; p.edges.len()];
    start.iter().for_each(|&e| in_lp[e] = true);
    let upper = super::ilp::value(p, part, start, c_ko);
    let pi0 = subgradient(p, part, c_ko, upper);
    let mut per_vehicle: Vec<Vec<(f64, usize)>> = vec![Vec::new(); p.vehicles];
    for &e in &part.edges {
        per_vehicle[p.edges[e].vehicle].push((reduced_cost(p, e, &pi0), e));
    }
    for list in &mut per_vehicle {
        let k = INITIAL_PER_VEHICLE.min(list.len());
        if k == 0 {
            continue;
        }
        list.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        list[..k].iter().for_each(|&(_, e)| in_lp[e] = true);
    }
    let scale = 1.0 + part.edges.iter().map(|&e| p.edges[e].cost.abs()).max().unwrap_or(0).max(c_ko) as f64;
    let tolerance = 1e-7 * scale;
    let mut rounds = 0;
    let mut last: Option<Bound> = None;
    loop {
        rounds += 1;
        let columns: Vec<usize> = part.edges.iter().copied().filter(|&e| in_lp[e]).collect();
        let lp_part = Part { vehicles: part.vehicles.clone(), requests: part.requests.clone(), edges: columns };
        let model = part_model(p, &lp_part, c_ko, VarSpec::non_negative());
        let remaining = deadline.map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64());
        let lp = solve_lp_clarabel(&model, remaining).ok().filter(|lp| lp.status == LpStatus::Optimal);
        let Some(lp) = lp else {
            // Out of time or not converged: the previous round's multipliers still give a bound.
            return last;
        };
        let nv = part.vehicles.len();
        let mut pi = vec![0.0; p.must.len()];
        let mut mu = vec![0.0; p.vehicles];
        for (i, &v) in part.vehicles.iter().enumerate() {
            mu[v] = lp.duals[i];
        }
        for (i, &r) in part.requests.iter().enumerate() {
            pi[r] = lp.duals[nv + i];
        }
        if !lp.duals.iter().all(|y| y.is_finite()) {
            return last;
        }
        // Pricing: each vehicle's most negative LP reduced costs c − Σπ − μ_v among edges not yet in.
        let mut joining: Vec<Vec<(f64, usize)>> = vec![Vec::new(); p.vehicles];
        for &e in &part.edges {
            if in_lp[e] {
                continue;
            }
            let t = &p.edges[e];
            let rc = reduced_cost(p, e, &pi) - mu[t.vehicle];
            if rc < -tolerance {
                joining[t.vehicle].push((rc, e));
            }
        }
        let mut joined = 0;
        for list in &mut joining {
            list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, e) in list.iter().take(JOIN_PER_VEHICLE) {
                in_lp[e] = true;
                joined += 1;
            }
        }
        let lower = lagrangian_value(p, part, c_ko, &pi);
        if !lower.is_finite() {
            return last;
        }
        let slack = 1e-9 * (part.requests.iter().map(|&r| pi[r].abs()).sum::<f64>() + lower.abs() + 1.0);
        let x = lp.x[..lp_part.edges.len()].to_vec();
        let bound = Bound { columns: lp_part.edges, x, pi, lower, slack, rounds };
        let out_of_time = expired(deadline);
        if joined == 0 || rounds >= MAX_ROUNDS || out_of_time {
            return Some(bound);
        }
        last = Some(bound);
    }
}

/// Multipliers from [`SUBGRADIENT_STEPS`] subgradient steps on `L(π)` (Polyak steps towards
/// `upper`, halved when the bound stalls), starting from each request's cheapest edge per request
/// served; only the first LP's columns depend on them.
fn subgradient(p: &TripProblem, part: &Part, c_ko: i64, upper: i64) -> Vec<f64> {
    let mut pi = vec![f64::INFINITY; p.must.len()];
    for &e in &part.edges {
        let t = &p.edges[e];
        let share = t.cost as f64 / t.requests.len() as f64;
        t.requests.iter().for_each(|&r| pi[r] = pi[r].min(share));
    }
    for &r in &part.requests {
        if !pi[r].is_finite() {
            pi[r] = 0.0;
        }
    }
    let mut best_pi = pi.clone();
    let mut best = f64::NEG_INFINITY;
    let mut step = 1.0;
    let mut stall = 0;
    let mut arg: Vec<Option<(f64, usize)>> = vec![None; p.vehicles];
    let mut g = vec![0.0f64; p.must.len()];
    for _ in 0..SUBGRADIENT_STEPS {
        arg.iter_mut().for_each(|a| *a = None);
        for &e in &part.edges {
            let v = p.edges[e].vehicle;
            let rc = reduced_cost(p, e, &pi);
            if rc < 0.0 && arg[v].is_none_or(|(b, _)| rc < b) {
                arg[v] = Some((rc, e));
            }
        }
        let mut value = 0.0;
        for &r in &part.requests {
            let ignore = !p.must[r] && (c_ko as f64) < pi[r];
            value += pi[r] + if ignore { c_ko as f64 - pi[r] } else { 0.0 };
            g[r] = if ignore { 0.0 } else { 1.0 };
        }
        for &v in &part.vehicles {
            if let Some((rc, e)) = arg[v] {
                value += rc;
                p.edges[e].requests.iter().for_each(|&r| g[r] -= 1.0);
            }
        }
        if value > best {
            (best, stall) = (value, 0);
            best_pi.clone_from(&pi);
        } else {
            stall += 1;
            if stall >= 5 {
                (step, stall) = (step / 2.0, 0);
            }
        }
        let norm: f64 = part.requests.iter().map(|&r| g[r] * g[r]).sum();
        if norm == 0.0 {
            break;
        }
        let t = step * ((upper as f64) - value).max(1.0) / norm;
        part.requests.iter().for_each(|&r| pi[r] += t * g[r]);
    }
    best_pi
}

/// `rc_vT = c_vT − Σ_{r∈T} π_r`.
pub(super) fn reduced_cost(p: &TripProblem, e: usize, pi: &[f64]) -> f64 {
    let t = &p.edges[e];
    t.cost as f64 - t.requests.iter().map(|&r| pi[r]).sum::<f64>()
}

/// Each vehicle's `min(0, min_T rc_vT)`.
fn vehicle_minima(p: &TripProblem, part: &Part, pi: &[f64]) -> Vec<f64> {
    let mut best = vec![0.0f64; p.vehicles];
    for &e in &part.edges {
        let v = p.edges[e].vehicle;
        best[v] = best[v].min(reduced_cost(p, e, pi));
    }
    best
}

/// `L(π)` over the part.
pub(super) fn lagrangian_value(p: &TripProblem, part: &Part, c_ko: i64, pi: &[f64]) -> f64 {
    let best = vehicle_minima(p, part, pi);
    let requests: f64 =
        part.requests.iter().map(|&r| pi[r] + if p.must[r] { 0.0 } else { (c_ko as f64 - pi[r]).min(0.0) }).sum();
    requests + part.vehicles.iter().map(|&v| best[v]).sum::<f64>()
}

/// The edges of the part that may be in a selection of value at most `upper − 1` (the others cost at
/// least `L(π) + pen > upper − 1`), plus `incumbent`'s; ascending.
pub(super) fn kept_edges(p: &TripProblem, part: &Part, bound: &Bound, upper: i64, incumbent: &[usize]) -> Vec<usize> {
    let best = vehicle_minima(p, part, &bound.pi);
    // A larger slack only keeps more edges.
    let room = (upper - 1) as f64 - bound.lower + bound.slack + 1e-9 * upper.unsigned_abs() as f64;
    let mut kept: Vec<usize> = part
        .edges
        .iter()
        .copied()
        .filter(|&e| reduced_cost(p, e, &bound.pi) - best[p.edges[e].vehicle] <= room)
        .chain(incumbent.iter().copied())
        .collect();
    kept.sort_unstable();
    kept.dedup();
    kept
}

#[cfg(test)]
mod tests {
    use super::super::ilp::{parts, safe_penalty, value, TripEdge};
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random problem: up to 3 vehicles, 5 requests and 10 edges, some must-serve requests each
    /// covered by a status-quo edge.
    fn problem(rng: &mut ChaCha8Rng) -> TripProblem {
        let (nv, nr) = (rng.gen_range(1..=3), rng.gen_range(1..=5));
        let mut must = vec![false; nr];
        let mut edges = Vec::new();
        for v in 0..nv {
            if rng.gen_bool(0.3) && !must[v % nr] {
                must[v % nr] = true;
                edges.push(TripEdge {
                    vehicle: v,
                    requests: vec![v % nr],
                    cost: rng.gen_range(0..30),
                    status_quo: true,
                    forced: false,
                });
            }
        }
        for _ in 0..rng.gen_range(1..=10 - edges.len()) {
            let mut requests: Vec<usize> = (0..nr).filter(|_| rng.gen_bool(0.35)).collect();
            if requests.is_empty() {
                requests.push(rng.gen_range(0..nr));
            }
            edges.push(TripEdge {
                vehicle: rng.gen_range(0..nv),
                requests,
                cost: rng.gen_range(0..30),
                status_quo: false,
                forced: false,
            });
        }
        let c_ko = rng.gen_bool(0.5).then(|| rng.gen_range(1..60));
        TripProblem { vehicles: nv, must, edges, k_max: 5, c_ko }
    }

    /// Every feasible selection of the part (one edge per vehicle, disjoint, must-serve served).
    fn selections(p: &TripProblem, part: &Part) -> Vec<Vec<usize>> {
        let n = part.edges.len();
        (0u32..1 << n)
            .map(|mask| (0..n).filter(|&i| mask >> i & 1 == 1).map(|i| part.edges[i]).collect::<Vec<_>>())
            .filter(|s| {
                let mut vs: Vec<usize> = s.iter().map(|&e| p.edges[e].vehicle).collect();
                let mut rs: Vec<usize> = s.iter().flat_map(|&e| p.edges[e].requests.clone()).collect();
                let (nv, nr) = (vs.len(), rs.len());
                vs.sort_unstable();
                vs.dedup();
                rs.sort_unstable();
                rs.dedup();
                vs.len() == nv && rs.len() == nr && part.requests.iter().all(|r| !p.must[*r] || rs.contains(r))
            })
            .collect()
    }

    /// For any multipliers (random ones and column generation's), `L(π)` is at most every
    /// selection's value, and fixing at a bound `upper` keeps every edge of every selection worth at
    /// most `upper − 1`.
    #[test]
    fn the_bound_holds_and_fixing_keeps_every_better_selection() {
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        let mut pruned = 0;
        for _ in 0..3000 {
            let p = problem(&mut rng);
            for part in parts(&p).into_iter().filter(|part| !part.edges.is_empty()) {
                let c_ko = p.c_ko.unwrap_or_else(|| safe_penalty(&p, &part));
                let all = selections(&p, &part);
                let Some(best) = all.iter().map(|s| value(&p, &part, s, c_ko)).min() else { continue };
                let start = all.iter().find(|s| value(&p, &part, s, c_ko) == best).unwrap().clone();
                let lp = lagrangian_bound(&p, &part, c_ko, &start, None).expect("clarabel solves these LPs");
                let random: Vec<f64> = (0..p.must.len()).map(|_| rng.gen_range(-40.0..80.0)).collect();
                for pi in [lp.pi.clone(), random] {
                    let bound = Bound { pi, lower: 0.0, ..lp.clone() };
                    let bound = Bound { lower: lagrangian_value(&p, &part, c_ko, &bound.pi), ..bound };
                    assert!(bound.lower <= best as f64 + 1e-6, "L(π) = {} above the optimum {best}", bound.lower);
                    let upper = best + rng.gen_range(0..15);
                    let kept = kept_edges(&p, &part, &bound, upper, &start);
                    pruned += part.edges.len() - kept.len();
                    for s in all.iter().filter(|s| value(&p, &part, s, c_ko) < upper) {
                        assert!(s.iter().all(|e| kept.contains(e)), "a selection worth < {upper} lost an edge");
                    }
                }
            }
        }
        assert!(pruned > 1000, "fixing pruned only {pruned} edges: the test would not see a wrong rule");
    }
}
