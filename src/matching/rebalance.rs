//! Rebalancing (docs/alonso-mora.md, "Rebalancing"): send idle vehicles toward the origins of requests left unserved,
//! by a minimum-travel-time assignment of `min(|V_idle|, |R_ko|)` pairs. A move is advice for the
//! simulator: it commits the vehicle to nothing.

use crate::model::{Instance, NodeId, RequestId, Stop, VehicleId};
use crate::Error;
use ridematch_solvers::assignment::{solve_sparse, SparseCosts};

/// Idle vehicles (no onboard passenger and an empty plan) matched to unserved requests' origins,
/// maximum cardinality then minimum total `tt(anchor, origin)`. Returns `(vehicle, target node)` in
/// vehicle order.
///
/// # Errors
/// Only if the assignment cannot be built (costs out of range).
pub fn rebalance(
    inst: &Instance,
    plans: &[Vec<Stop>],
    unserved: &[RequestId],
) -> Result<Vec<(VehicleId, NodeId)>, Error> {
    let idle: Vec<VehicleId> = inst
        .vehicles()
        .iter()
        .filter(|v| v.onboard.is_empty() && plans[v.id.index()].is_empty())
        .map(|v| v.id)
        .collect();
    if idle.is_empty() || unserved.is_empty() {
        return Ok(Vec::new());
    }
    let tt = inst.oracle();
    let mut triples = Vec::new();
    for (a, &v) in idle.iter().enumerate() {
        for (b, &r) in unserved.iter().enumerate() {
            if let Some(t) = tt.tt(inst.vehicle(v).anchor, inst.request(r).origin) {
                triples.push((a, b, t));
            }
        }
    }
    let costs = SparseCosts::from_triples(idle.len(), unserved.len(), &triples)
        .map_err(|e| Error::invalid("rebalancing", e.to_string()))?;
    let mut moves: Vec<(VehicleId, NodeId)> =
        solve_sparse(&costs).pairs().into_iter().map(|(a, b)| (idle[a], inst.request(unserved[b]).origin)).collect();
    moves.sort_unstable();
    Ok(moves)
}
