//! The travel function `travel(v, T)` of BASELINES.md §1.4: the best route of vehicle `v` for its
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
    empty: Vec<Route>,
}

impl<'a> Travel<'a> {
    /// Prepares `σ*(v, ∅)` for every vehicle: exhaustive when small enough, else the onboard order of
    /// the current plan (feasible whenever dropping stops cannot make a plan later), else exhaustive.
    pub fn new(inst: &'a Instance, cost: RouteCost, max_exact_stops: usize) -> Result<Self, Error> {
        let empty: Result<Vec<Route>, Error> = inst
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
                found.ok_or_else(|| {
                    Error::invalid(
                        format!("vehicles[{}]", veh.id.index()),
                        "its onboard passengers cannot all be dropped off in time",
                    )
                })
            })
            .collect();
        Ok(Travel { inst, cost, max_exact_stops, empty: empty? })
    }

    /// `σ*(v, ∅)`: its absolute cost and its stops.
    pub fn empty(&self, v: VehicleId) -> &Route {
        &self.empty[v.index()]
    }

    /// Every vehicle's `σ*(v, ∅)`, in vehicle order.
    pub fn into_empty(self) -> Vec<Route> {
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
        let base = self.empty(v).0;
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
        let base = self.empty(v).0;
        let mut best: Option<Route> = None;
        let mut stats = SearchStats::default();
        let mut rest = Vec::with_capacity(trip.len());
        for (k, &x) in trip.iter().enumerate() {
            rest.clear();
            rest.extend(trip.iter().enumerate().filter(|&(i, _)| i != k).map(|(_, &r)| r));
            let plan = if rest.is_empty() { Some(self.empty(v).1.as_slice()) } else { sub(&rest) };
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
        PlanView::new(self.inst, v, plan).map(|p| p.cost(self.cost) - self.empty(v).0)
    }
}
