//! PathCost (paper Eq. 4 and Eq. 6): the cost of a vehicle's plan after adding a request (Step 1) or
//! another vehicle's request set (Step 2, Algorithm 2).

use super::exhaustive::{best_route, best_route_cost};
use super::insertion::{Insertion, SearchStats};
use super::view::{PlanView, RouteCost, StopInfo};
use crate::model::{Instance, RequestId, Seconds, Stop, StopKind, VehicleId};

/// A priced plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Priced {
    /// The plan's cost.
    pub cost: Seconds,
    /// The plan.
    pub plan: Vec<Stop>,
}

/// How PathCost searches (docs/gmomatch.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathCostConfig {
    /// The cost functional (the paper: route duration).
    pub cost: RouteCost,
    /// Exhaustive search when the vehicle has at most this many scheduled passengers (the paper: 2,
    /// i.e. at most four stops before adding `r`); Algorithm 1 otherwise.
    pub exhaustive_max_passengers: usize,
}

impl Default for PathCostConfig {
    fn default() -> Self {
        PathCostConfig { cost: RouteCost::Duration, exhaustive_max_passengers: 2 }
    }
}

/// Algorithm 1: the cheapest feasible insertion of request `r` into `view`'s plan, keeping the plan's
/// order: pickup before original stop `i`, drop-off before original stop `j ≥ i`.
pub fn insert_request(view: &PlanView<'_>, r: RequestId, cost: RouteCost, stats: &mut SearchStats) -> Option<Priced> {
    let p = [StopInfo::new(view.inst, Stop::pickup(r))];
    let d = [StopInfo::new(view.inst, Stop::dropoff(r))];
    let ins = view.insert_blocks(&p, &d, cost, stats)?;
    Some(Priced { cost: ins.cost, plan: view.materialise(ins, &p, &d) })
}

/// The two halves of a tour as Algorithm 2 divides it (paper Fig. 7): the first `⌊len/2⌋` stops and the
/// rest. `(+p2, +p1, −p1, −p2)` gives `(+p2, +p1)` and `(−p1, −p2)`.
pub fn split_tour(tour: &[Stop]) -> (&[Stop], &[Stop]) {
    tour.split_at(tour.len() / 2)
}

/// Algorithm 2: move `tour` (the whole plan of an idle vehicle: its request set `R_v`, each request's
/// pickup and drop-off) into `view`'s plan. The tour is divided at its middle ([`split_tour`]); half 1
/// goes in before original stop `i`, half 2 before original stop `j ≥ i`, each keeping its order, and
/// the cheapest feasible result is kept.
pub fn merge_tour(view: &PlanView<'_>, tour: &[Stop], cost: RouteCost, stats: &mut SearchStats) -> Option<Priced> {
    merge_search(view, tour, cost, stats, true)
}

/// [`merge_tour`]'s cost alone, without building the plan.
pub fn merge_cost(view: &PlanView<'_>, tour: &[Stop], cost: RouteCost, stats: &mut SearchStats) -> Option<Seconds> {
    merge_search(view, tour, cost, stats, false).map(|p| p.cost)
}

fn merge_search(
    view: &PlanView<'_>,
    tour: &[Stop],
    cost: RouteCost,
    stats: &mut SearchStats,
    with_plan: bool,
) -> Option<Priced> {
    debug_assert!(
        tour.len().is_multiple_of(2) && tour.iter().filter(|s| s.kind == StopKind::Pickup).count() * 2 == tour.len()
    );
    let (h1, h2) = split_tour(tour);
    let b1: Vec<StopInfo> = h1.iter().map(|&s| StopInfo::new(view.inst, s)).collect();
    let b2: Vec<StopInfo> = h2.iter().map(|&s| StopInfo::new(view.inst, s)).collect();
    let ins: Insertion = view.insert_blocks(&b1, &b2, cost, stats)?;
    let plan = if with_plan { view.materialise(ins, &b1, &b2) } else { Vec::new() };
    Some(Priced { cost: ins.cost, plan })
}

/// Size of Algorithm 2's search space as the paper counts it (Fig. 8): `(s + 1)` spots for half 1 times
/// `(s + 1)` spots for half 2 in a plan of `s` stops. Of these, the `(s + 1)(s + 2) / 2` with half 2 not
/// before half 1 are evaluated ([`ordered_positions`]).
pub fn paper_combinations(plan_stops: usize) -> usize {
    (plan_stops + 1) * (plan_stops + 1)
}

/// Number of `(i, j)` positions with `0 ≤ i ≤ j ≤ s`: those Algorithms 1 and 2 evaluate.
pub fn ordered_positions(plan_stops: usize) -> usize {
    (plan_stops + 1) * (plan_stops + 2) / 2
}

/// PathCost (Eq. 4): the best feasible plan of vehicle `v` that adds request `r` to `plan`.
///
/// Exhaustive over every stop order ([`best_route`]) when `plan` holds at most
/// `exhaustive_max_passengers` scheduled passengers; Algorithm 1 ([`insert_request`]) otherwise, on the
/// prepared `view` of `plan`. `None` when no feasible plan exists in that search space.
pub fn path_cost(
    inst: &Instance,
    v: VehicleId,
    view: &PlanView<'_>,
    r: RequestId,
    cfg: PathCostConfig,
    stats: &mut SearchStats,
) -> Option<Priced> {
    let scheduled = view.stops.iter().filter(|s| s.stop.kind == StopKind::Dropoff).count();
    add_request(inst, v, view, r, cfg.cost, scheduled <= cfg.exhaustive_max_passengers, stats)
}

/// The best plan of `v` adding `r` to `view`'s plan: by exhaustive search over every order of the
/// plan's requests and `r` when `exhaustive`, else by Algorithm 1. (A plan of at most one stop goes
/// through Algorithm 1 either way: its insertion space is every order, the cost is the same.)
pub fn add_request(
    inst: &Instance,
    v: VehicleId,
    view: &PlanView<'_>,
    r: RequestId,
    cost: RouteCost,
    exhaustive: bool,
    stats: &mut SearchStats,
) -> Option<Priced> {
    search_request(inst, v, view, r, cost, exhaustive, stats, true)
}

/// [`add_request`]'s cost alone, without building the plan (for pricing many links of which few are
/// kept). Same search, same value.
pub fn price_request(
    inst: &Instance,
    v: VehicleId,
    view: &PlanView<'_>,
    r: RequestId,
    cost: RouteCost,
    exhaustive: bool,
    stats: &mut SearchStats,
) -> Option<Seconds> {
    search_request(inst, v, view, r, cost, exhaustive, stats, false).map(|p| p.cost)
}

#[allow(clippy::too_many_arguments)]
fn search_request(
    inst: &Instance,
    v: VehicleId,
    view: &PlanView<'_>,
    r: RequestId,
    cost: RouteCost,
    exhaustive: bool,
    stats: &mut SearchStats,
    with_plan: bool,
) -> Option<Priced> {
    // A plan of at most one stop: the insertion space already holds every order (a single drop-off
    // can only go before, between or after the new pickup and drop-off), so Algorithm 1 is exact.
    if exhaustive && view.len() > 1 {
        stats.positions += ordered_positions(view.len()) as u64;
        let pickups = view.stops.iter().filter(|s| s.stop.kind == StopKind::Pickup).map(|s| s.stop.request).chain([r]);
        if with_plan {
            let pickups: Vec<RequestId> = pickups.collect();
            best_route(inst, v, &pickups, cost).map(|b| Priced { cost: b.cost, plan: b.plan })
        } else {
            best_route_cost(inst, v, pickups, cost).map(|cost| Priced { cost, plan: Vec::new() })
        }
    } else {
        let p = [StopInfo::new(view.inst, Stop::pickup(r))];
        let d = [StopInfo::new(view.inst, Stop::dropoff(r))];
        let ins = view.insert_blocks(&p, &d, cost, stats)?;
        let plan = if with_plan { view.materialise(ins, &p, &d) } else { Vec::new() };
        Some(Priced { cost: ins.cost, plan })
    }
}
