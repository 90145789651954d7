//! The one-to-one request–vehicle assignment shared by GMOMatch's Step 1 and Simonetto's baseline:
//! the search space (context mapping), link costs from PathCost, and the exact assignment.

use crate::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use crate::routing::{add_request, price_request, PlanView, Priced, RouteCost, SearchStats};
use crate::Error;
use ridematch_solvers::assignment::{solve_sparse, SparseCosts};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The working state of one update: every vehicle's current plan, its seats taken and its route
/// duration.
pub(crate) struct Fleet<'a> {
    pub inst: &'a Instance,
    pub plans: Vec<Vec<Stop>>,
    /// Seats taken by onboard and scheduled passengers (`|P_v ∪ R_v|` in seats).
    pub seats: Vec<i64>,
    pub duration: Vec<Seconds>,
}

impl<'a> Fleet<'a> {
    pub fn new(inst: &'a Instance) -> Self {
        let plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
        let seats = inst
            .vehicles()
            .iter()
            .map(|v| v.onboard.iter().chain(&v.assigned).map(|&r| i64::from(inst.request(r).pax)).sum())
            .collect();
        let duration = inst
            .vehicles()
            .iter()
            .map(|v| PlanView::new(inst, v.id, &v.plan).map_or(0, |p| p.cost(RouteCost::Duration)))
            .collect();
        Fleet { inst, plans, seats, duration }
    }

    pub fn free_seats(&self, v: VehicleId) -> i64 {
        i64::from(self.inst.vehicle(v).capacity) - self.seats[v.index()]
    }

    pub fn set_plan(&mut self, v: VehicleId, plan: Vec<Stop>, duration: Seconds, seats: i64) {
        self.plans[v.index()] = plan;
        self.duration[v.index()] = duration;
        self.seats[v.index()] = seats;
    }
}

/// When a vehicle is a candidate for a request (the search space, Eq. 3, or context mapping); written
/// `now` and `anchor`, as the `context` setting spells them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reach {
    /// `t + tt(anchor_v, O_r) ≤ q_r` (the paper's search space in its valid tight form).
    #[serde(rename = "now")]
    FromNow,
    /// `anchor_time_v + tt(anchor_v, O_r) ≤ q_r` (Simonetto's context mapping).
    #[serde(rename = "anchor")]
    FromAnchor,
}

/// Whether PathCost searches exhaustively or inserts (Algorithm 1); written `{"passengers": P}` or
/// `{"stops": N}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExactRule {
    /// Exhaustive when the plan holds at most this many scheduled passengers (the paper: 2).
    Passengers(usize),
    /// Exhaustive when the new plan has at most this many stops (Simonetto's default: 8).
    Stops(usize),
}

/// How links are built and priced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LinkSpec {
    /// z0 by seat count (`true`: a party of `pax` needs `pax` free seats) or no count filter (capacity
    /// along the timeline only).
    pub seat_count: bool,
    pub reach: Reach,
    pub max_candidates: Option<usize>,
    /// Skip vehicles whose plan already has this many stops.
    pub max_plan_stops: Option<usize>,
    pub cost: RouteCost,
    /// Link cost = new plan's cost − current plan's cost (otherwise the new plan's cost).
    pub incremental: bool,
    pub exact: ExactRule,
}

/// A link `l_rv` of the bipartite graph. Its plan is not kept: [`plan_of`] rebuilds it, identically,
/// for the few links the assignment chooses.
pub(crate) struct Link {
    /// Index into the pool slice.
    pub request: usize,
    pub vehicle: VehicleId,
    pub cost: Seconds,
    exhaustive: bool,
}

/// The new plan of a chosen link (the same deterministic search that priced it).
pub(crate) fn plan_of(fleet: &Fleet<'_>, pool: &[RequestId], link: &Link, spec: LinkSpec) -> Priced {
    let v = link.vehicle;
    let view = PlanView::new(fleet.inst, v, &fleet.plans[v.index()]).expect("a linked vehicle has a feasible plan");
    add_request(fleet.inst, v, &view, pool[link.request], spec.cost, link.exhaustive, &mut SearchStats::default())
        .expect("a link's plan is feasible")
}

/// The search space `V_r^f` of every pool request (sorted vehicle ids) and the priced links.
pub(crate) fn links(
    fleet: &Fleet<'_>,
    pool: &[RequestId],
    spec: LinkSpec,
    stats: &mut SearchStats,
) -> (Vec<Vec<VehicleId>>, Vec<Link>) {
    let inst = fleet.inst;
    let tt = inst.oracle();
    let available: Vec<VehicleId> = inst
        .vehicles()
        .iter()
        .map(|v| v.id)
        .filter(|&v| !spec.seat_count || fleet.free_seats(v) > 0)
        .filter(|&v| spec.max_plan_stops.is_none_or(|m| fleet.plans[v.index()].len() < m))
        .collect();
    let mut views: Vec<Option<Option<PlanView<'_>>>> = vec![None; inst.vehicles().len()];
    let mut current: Vec<Option<Seconds>> = vec![None; inst.vehicles().len()];
    let mut feasible_sets = Vec::with_capacity(pool.len());
    let mut links = Vec::new();
    for (k, &r) in pool.iter().enumerate() {
        let req = inst.request(r);
        let mut cands: Vec<(Seconds, VehicleId)> = available
            .iter()
            .filter_map(|&v| {
                if spec.seat_count && fleet.free_seats(v) < i64::from(req.pax) {
                    return None; // z0: the whole party needs a seat
                }
                let veh = inst.vehicle(v);
                let start = match spec.reach {
                    Reach::FromNow => inst.now(),
                    Reach::FromAnchor => veh.anchor_time,
                };
                let eta = start + tt.tt_or_inf(veh.anchor, req.origin);
                (eta <= req.latest_departure).then_some((eta, v))
            })
            .collect();
        if let Some(kmax) = spec.max_candidates {
            if cands.len() > kmax {
                cands.select_nth_unstable(kmax - 1);
                cands.truncate(kmax);
            }
        }
        let mut set: Vec<VehicleId> = cands.iter().map(|c| c.1).collect();
        set.sort_unstable();
        for &v in &set {
            let view = views[v.index()].get_or_insert_with(|| PlanView::new(inst, v, &fleet.plans[v.index()]));
            let Some(view) = view.as_ref() else { continue };
            let exhaustive = match spec.exact {
                ExactRule::Passengers(p) => {
                    view.stops.iter().filter(|s| s.stop.kind == crate::model::StopKind::Dropoff).count() <= p
                }
                ExactRule::Stops(n) => view.len() + 2 <= n,
            };
            let Some(value) = price_request(inst, v, view, r, spec.cost, exhaustive, stats) else { continue };
            let cost = if spec.incremental {
                value - *current[v.index()].get_or_insert_with(|| view.cost(spec.cost))
            } else {
                value
            };
            links.push(Link { request: k, vehicle: v, cost, exhaustive });
        }
        feasible_sets.push(set);
    }
    (feasible_sets, links)
}

/// How the assignment problem (5) is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AssignSolver {
    /// [D] Exact shortest augmenting path (Hungarian): maximum cardinality, then minimum cost.
    Hungarian,
    /// The LP relaxation with clarabel, in two phases, after a tiny deterministic cost perturbation that
    /// breaks ties (so the interior point lands on a vertex); integral by total unimodularity. Falls back
    /// to the exact solver, recorded in the details, if the LP answer is not integral.
    Lp,
}

/// The costs `c_rv` of assignment problem (5): one row per pool request, one column per vehicle, an entry
/// per feasible link.
pub(crate) fn assignment_costs(pool_len: usize, n_vehicles: usize, links: &[Link]) -> Result<SparseCosts, Error> {
    let triples: Vec<(usize, usize, i64)> = links.iter().map(|l| (l.request, l.vehicle.index(), l.cost)).collect();
    SparseCosts::from_triples(pool_len, n_vehicles, &triples).map_err(|e| Error::invalid("assignment", e.to_string()))
}

/// The chosen links (indices into `links`), and whether the LP path fell back to the exact solver.
pub(crate) fn assign(
    pool_len: usize,
    n_vehicles: usize,
    links: &[Link],
    solver: AssignSolver,
) -> Result<(Vec<usize>, bool), Error> {
    let costs = assignment_costs(pool_len, n_vehicles, links)?;
    let (pairs, fallback) = match solver {
        AssignSolver::Hungarian => (solve_sparse(&costs).pairs(), false),
        AssignSolver::Lp => match super::lp_assignment::solve(&costs)? {
            Some(p) => (p, false),
            None => (solve_sparse(&costs).pairs(), true),
        },
    };
    let index: BTreeMap<(usize, usize), usize> =
        links.iter().enumerate().map(|(k, l)| ((l.request, l.vehicle.index()), k)).collect();
    Ok((pairs.iter().map(|p| index[p]).collect(), fallback))
}
