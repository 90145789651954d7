//! Step 1 (docs/alonso-mora.md), the RV graph: request–vehicle edges `e(r, v)` (the vehicle can serve
//! `r` with its onboard passengers), capped per request, and request–request edges `e(r1, r2)` (a
//! virtual empty vehicle at one origin can serve both).

use super::travel::Travel;
use super::types::Trip;
use crate::model::{Instance, RequestId, Seconds, Stop};
use crate::routing::StopInfo;
use rayon::prelude::*;
use std::collections::BTreeSet;

/// The RV edges of every vehicle, as size-1 trips sorted by `(cost, request)`. A request keeps its
/// `cap` cheapest vehicles (ties by vehicle id) and always the vehicle it is assigned to.
pub(super) fn vehicle_edges(travel: &Travel<'_>, requests: &[RequestId], cap: Option<usize>) -> Vec<Vec<Trip>> {
    let inst = travel.inst;
    let tt = inst.oracle();
    let per_request: Vec<Vec<Trip>> = requests
        .par_iter()
        .map(|&r| {
            let req = inst.request(r);
            let mut edges: Vec<Trip> = inst
                .vehicles()
                .iter()
                .filter(|v| v.anchor_time + tt.tt_or_inf(v.anchor, req.origin) <= req.latest_departure)
                .filter_map(|v| {
                    let (cost, plan) = travel.trip(v.id, &[r], |_| None)?;
                    Some(Trip { vehicle: v.id, requests: vec![r], cost, plan, forced: false, status_quo: false })
                })
                .collect();
            edges.sort_by_key(|t| (t.cost, t.vehicle));
            if let Some(k) = cap {
                let holder = inst.holder(r);
                let mut kept = 0;
                edges.retain(|t| {
                    kept += 1;
                    kept <= k || Some(t.vehicle) == holder
                });
            }
            edges
        })
        .collect();
    let mut by_vehicle: Vec<Vec<Trip>> = vec![Vec::new(); inst.vehicles().len()];
    for t in per_request.into_iter().flatten() {
        by_vehicle[t.vehicle.index()].push(t);
    }
    for edges in &mut by_vehicle {
        edges.sort_by_key(|t| (t.cost, t.requests[0]));
    }
    by_vehicle
}

/// The RR edges `{a, b}` (`a < b`): pairs that a virtual empty vehicle with the fleet's largest
/// capacity, placed at one origin at `max(now, e)`, can serve together in some order. A necessary
/// condition for any real vehicle to serve both, so it loses no feasible trip.
pub(super) fn shareable_pairs(inst: &Instance, requests: &[RequestId]) -> BTreeSet<(RequestId, RequestId)> {
    let cap = inst.vehicles().iter().map(|v| i64::from(v.capacity)).max().unwrap_or(0);
    let pairs: Vec<Vec<(RequestId, RequestId)>> = requests
        .par_iter()
        .enumerate()
        .map(|(i, &a)| {
            requests[i + 1..]
                .iter()
                .filter(|&&b| reachable(inst, a, b) || reachable(inst, b, a))
                .filter(|&&b| virtual_feasible(inst, a, b, cap) || virtual_feasible(inst, b, a, cap))
                .map(|&b| (a, b))
                .collect()
        })
        .collect();
    pairs.into_iter().flatten().collect()
}

/// The cheap pre-filter: `max(now, e_a) + tt(O_a, O_b) ≤ q_b`.
fn reachable(inst: &Instance, a: RequestId, b: RequestId) -> bool {
    let (ra, rb) = (inst.request(a), inst.request(b));
    start_time(inst, a) + inst.oracle().tt_or_inf(ra.origin, rb.origin) <= rb.latest_departure
}

fn start_time(inst: &Instance, a: RequestId) -> Seconds {
    inst.now().max(inst.request(a).earliest_departure)
}

/// Whether the virtual vehicle at `O_a` at `max(now, e_a)` serves `a` first and then `b`, in one of
/// the three orders that start with `a`'s pickup.
fn virtual_feasible(inst: &Instance, a: RequestId, b: RequestId, cap: i64) -> bool {
    let [pa, da, pb, db] =
        [Stop::pickup(a), Stop::dropoff(a), Stop::pickup(b), Stop::dropoff(b)].map(|s| StopInfo::new(inst, s));
    [[pa, pb, da, db], [pa, pb, db, da], [pa, da, pb, db]]
        .iter()
        .any(|order| walk(inst, start_time(inst, a), cap, order))
}

/// The earliest-service walk of `stops` from the first stop's node at time `t`: windows and load.
fn walk(inst: &Instance, t: Seconds, cap: i64, stops: &[StopInfo]) -> bool {
    let tt = inst.oracle();
    let (mut t, mut at, mut load) = (t, stops[0].node, 0);
    for s in stops {
        let service = (t + tt.tt_or_inf(at, s.node)).max(s.earliest);
        load += s.delta;
        if service > s.latest || load > cap {
            return false;
        }
        t = service + inst.dwell();
        at = s.node;
    }
    true
}
