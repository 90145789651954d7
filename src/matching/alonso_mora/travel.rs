//! The travel function `travel(v, T)` (docs/alonso-mora.md): the best route of vehicle `v` for its
//! onboard passengers and the trip `T`, exact (exhaustive) up to `max_exact_stops` stops, and beyond
//! that the cheapest insertion of one request into the stored route of a sub-trip. Costs are
//! incremental over `σ*(v, ∅)`, the onboard-only route.

use crate::model::{Instance, RequestId, Seconds, Stop, StopKind, VehicleId};
use crate::routing::{
    best_route, best_route_below, insert_request, PlanView, RouteCost, SearchStats, MAX_EXHAUSTIVE_REQUESTS,
};
use crate::Error;
use rayon::prelude::*;

/// A priced route: incremental cost and stops.
pub(super) type Route = (Seconds, Vec<Stop>);

/// Everything `travel` needs, with each vehicle's `σ*(v, ∅)` computed once.
pub(super) struct Travel<'a> {
    pub inst: &'a Instance,
    pub cost: RouteCost,
    max_exact_stops: usize,
    empty: Vec<Empty>,
}

/// A vehicle's base: the cost every trip cost is measured from, and `σ*(v, ∅)` when it has one.
pub(super) type Empty = (Seconds, Option<Vec<Stop>>);

impl<'a> Travel<'a> {
    /// Prepares `σ*(v, ∅)` for every vehicle: exhaustive when small enough, else the onboard order of
    /// the current plan (feasible whenever dropping stops cannot make a plan later), else exhaustive.
    ///
    /// Without the triangle inequality (zone networks) a vehicle's onboard riders may have no route of
    /// their own in time while its current plan, through a pickup's zone, is feasible: such a vehicle
    /// has no empty trip, and its costs are measured from its current plan (its status-quo trip costs
    /// 0); the ILP then gives it exactly one of its trips.
    ///
    /// # Errors
    /// A vehicle with neither a route for its onboard riders nor a feasible current plan (impossible in
    /// a valid instance).
    pub fn new(inst: &'a Instance, cost: RouteCost, max_exact_stops: usize) -> Result<Self, Error> {
        let empty: Result<Vec<Empty>, Error> = inst
            .vehicles()
            .par_iter()
            .map(|veh| {
                let m = veh.onboard.len();
                let exhaustive = || best_route(inst, veh.id, &[], cost).map(|b| (b.cost, b.plan));
                let kept: Vec<Stop> = veh
                    .plan
                    .iter()
                    .copied()
                    .filter(|s| s.kind == StopKind::Dropoff && inst.is_onboard(s.request))
                    .collect();
                let found = if m <= max_exact_stops.min(MAX_EXHAUSTIVE_REQUESTS) {
                    exhaustive()
                } else {
                    PlanView::new(inst, veh.id, &kept).map(|p| (p.cost(cost), kept)).or_else(|| {
                        if m <= MAX_EXHAUSTIVE_REQUESTS {
                            exhaustive()
                        } else {
                            None
                        }
                    })
                };
                if let Some((c, plan)) = found {
                    return Ok((c, Some(plan)));
                }
                // No route of the onboard riders alone: the current plan is the base (with no
                // assigned request, it is such a route itself).
                match PlanView::new(inst, veh.id, &veh.plan) {
                    Some(p) => Ok((p.cost(cost), veh.assigned.is_empty().then(|| veh.plan.clone()))),
                    None => Err(Error::invalid(
                        format!("vehicles[{}]", veh.id.index()),
                        "its onboard passengers cannot all be dropped off in time",
                    )),
                }
            })
            .collect();
        Ok(Travel { inst, cost, max_exact_stops, empty: empty? })
    }

    /// The base cost of `v`: `cost(σ*(v, ∅))`, or its current plan's when it has no empty trip.
    pub fn base(&self, v: VehicleId) -> Seconds {
        self.empty[v.index()].0
    }

    /// `σ*(v, ∅)`'s stops, when `v` has an empty trip.
    pub fn empty_route(&self, v: VehicleId) -> Option<&[Stop]> {
        self.empty[v.index()].1.as_deref()
    }

    /// Every vehicle's base cost and `σ*(v, ∅)`, in vehicle order.
    pub fn into_empty(self) -> Vec<Empty> {
        self.empty
    }

    /// Whether a trip of `size` requests for `v` is routed exactly.
    pub fn is_exact(&self, v: VehicleId, size: usize) -> bool {
        let m = self.inst.vehicle(v).onboard.len();
        2 * size + m <= self.max_exact_stops && size + m <= MAX_EXHAUSTIVE_REQUESTS
    }

    /// `travel(v, T)`: the cheapest insertion of some `x ∈ T` into the route of `T \ {x}` given by `sub`
    /// (`None` for a sub-trip without a route); when [`Self::is_exact`], the exhaustive optimum, with
    /// that insertion's cost as the bound that prunes the search (the optimum either way).
    pub fn trip<'s>(
        &self,
        v: VehicleId,
        trip: &[RequestId],
        sub: impl Fn(&[RequestId]) -> Option<&'s [Stop]>,
    ) -> Option<Route> {
        let base = self.base(v);
        let inserted = self.insertion(v, trip, sub);
        if !self.is_exact(v, trip.len()) {
            return inserted;
        }
        let bound = inserted.as_ref().map_or(Seconds::MAX, |r| r.0 + base);
        match best_route_below(self.inst, v, trip, self.cost, bound) {
            Some(b) => Some((b.cost - base, b.plan)),
            None => inserted,
        }
    }

    fn insertion<'s>(
        &self,
        v: VehicleId,
        trip: &[RequestId],
        sub: impl Fn(&[RequestId]) -> Option<&'s [Stop]>,
    ) -> Option<Route> {
        let base = self.base(v);
        let mut best: Option<Route> = None;
        let mut stats = SearchStats::default();
        let mut rest = Vec::with_capacity(trip.len());
        for (k, &x) in trip.iter().enumerate() {
            rest.clear();
            rest.extend(trip.iter().enumerate().filter(|&(i, _)| i != k).map(|(_, &r)| r));
            let plan = if rest.is_empty() { self.empty_route(v) } else { sub(&rest) };
            let Some(view) = plan.and_then(|p| PlanView::new(self.inst, v, p)) else { continue };
            if let Some(p) = insert_request(&view, x, self.cost, &mut stats) {
                if best.as_ref().is_none_or(|b| p.cost - base < b.0) {
                    best = Some((p.cost - base, p.plan));
                }
            }
        }
        best
    }

    /// The incremental cost of `plan`, a feasible plan of `v` (the status-quo route).
    pub fn plan_cost(&self, v: VehicleId, plan: &[Stop]) -> Option<Seconds> {
        PlanView::new(self.inst, v, plan).map(|p| p.cost(self.cost) - self.base(v))
    }
}
