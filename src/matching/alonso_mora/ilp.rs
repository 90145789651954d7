//! Step 3, the assignment ILP: at most one trip per vehicle, each request served
//! once or ignored at a penalty `c_ko`, must-serve requests never ignored. A penalised set packing
//! (vehicles are groups, requests items, trips columns), solved by `ridematch_solvers::set_packing`:
//! part by part, by enumeration, reduced-cost fixing with branch and bound, or the backend ILP.
//!
//! With `c_ko = auto` the objective is lexicographic (most served, then least cost): the backend ILP
//! runs in two phases, and the own search uses a penalty that is safe for negative costs (the range of
//! each vehicle's trip costs). The greedy assignment (largest trips first, cheapest first) is the start:
//! the result is never worse than it.

use super::types::{IlpDetails, Selection, StartDetails, TripProblem};
use crate::Error;
use ridematch_solvers::lp::ilp_backend;
use ridematch_solvers::set_packing::{self, Column, Limits, Objective, SetPacking};

/// The greedy assignment: forced edges larger than `K_max` first, then by size descending, cheapest
/// first (ties by vehicle, then requests), taking an edge when its vehicle and requests are free. When
/// it leaves a must-serve request (or a vehicle without an empty trip) out, the status-quo start instead: every status-quo edge, then the
/// greedy on what is left (always feasible). Returns the chosen edges and whether the repair ran.
pub fn greedy(p: &TripProblem) -> (Vec<usize>, bool) {
    let mut order: Vec<usize> = (0..p.edges.len()).collect();
    let key = |e: usize| {
        let t = &p.edges[e];
        let oversized = t.forced && t.requests.len() > p.k_max;
        (!oversized, std::cmp::Reverse(t.requests.len()), t.cost, t.vehicle, &t.requests)
    };
    order.sort_unstable_by(|&a, &b| key(a).cmp(&key(b)).then(a.cmp(&b)));
    let packing = set_packing_of(p);
    let (chosen, served) = set_packing::pack(&packing, Vec::new(), order.iter().copied());
    if packing.must.iter().zip(&served).all(|(&m, &s)| !m || s) {
        return (chosen, false);
    }
    let status_quo: Vec<usize> = (0..p.edges.len()).filter(|&e| p.edges[e].status_quo).collect();
    (set_packing::pack(&packing, status_quo, order.iter().copied()).0, true)
}

/// The set-packing problem of the trip ILP: vehicles as groups, requests as items, trips as columns.
/// A vehicle that must take a trip ([`TripProblem::needs_trip`]) gets one more must item, after the
/// requests, in every one of its trips: "exactly one trip" over the trips it has.
pub fn set_packing_of(p: &TripProblem) -> SetPacking {
    let mut must = p.must.clone();
    let mut row = vec![None; p.vehicles];
    for &v in &p.needs_trip {
        if let Some(r) = row.get_mut(v) {
            *r = Some(must.len());
            must.push(true);
        }
    }
    let columns = p
        .edges
        .iter()
        .map(|t| {
            let mut items = t.requests.clone();
            items.extend(row.get(t.vehicle).copied().flatten());
            Column { group: t.vehicle, items, cost: t.cost }
        })
        .collect();
    SetPacking { groups: p.vehicles, must, columns }
}

/// The requests among `covered` items: the vehicles' rows of [`set_packing_of`] are always covered.
fn requests_covered(p: &TripProblem, packing: &SetPacking, covered: usize) -> usize {
    covered.saturating_sub(packing.items() - p.must.len())
}

/// Solves the ILP without limits but the default node limit, with automatic fixing.
///
/// # Errors
/// See [`solve_trips_with`].
pub fn solve_trips(p: &TripProblem) -> Result<Selection, Error> {
    solve_trips_with(p, &Limits::default())
}

/// Solves the ILP under `limits`, part by part, from the greedy start.
///
/// # Errors
/// A failure of the ILP backend, or a problem whose must-serve requests no start covers (the caller
/// broke the status-quo invariant).
pub fn solve_trips_with(p: &TripProblem, limits: &Limits) -> Result<Selection, Error> {
    let (start, must_repair) = greedy(p);
    let packing = set_packing_of(p);
    let objective = p.c_ko.map_or(Objective::Lexicographic, Objective::Penalty);
    let out = set_packing::solve(&packing, objective, &start, limits).map_err(|e| {
        Error::internal("--algo alonso-mora", format!("the trip ILP's problem or start is malformed: {e}"))
    })?;
    let (start_served, start_cost) = set_packing::totals(&packing, &start);
    Ok(Selection {
        chosen: out.chosen,
        details: IlpDetails {
            served: requests_covered(p, &packing, out.covered),
            cost: out.cost,
            objective: out.objective,
            lexicographic: p.c_ko.is_none(),
            greedy: StartDetails {
                served: requests_covered(p, &packing, start_served),
                cost: start_cost,
                objective: out.start_objective,
                must_serve_repair: must_repair,
            },
            parts: out.parts,
            parts_by_enumeration: out.by_enumeration,
            parts_proven: out.proven_parts,
            cuts: out.cuts,
            proven_optimal: out.proven_optimal,
            backend: ilp_backend().to_string(),
            mip_gap_requested: 0.0,
            reduced_cost_fixing: out.fixing,
        },
    })
}
