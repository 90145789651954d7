//! The shared types of Alonso-Mora: trips and the trip graph (RV, RTV), the trip ILP's data and its
//! outcome, and the typed details written into a solution.

use super::config::AlonsoMoraConfig;
use crate::model::{RequestId, Seconds, Stop, VehicleId};
use ridematch_solvers::set_packing::{Cut as IlpCut, FixingStats};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Duration;

/// A trip of one vehicle: the requests it serves (sorted), their route and the incremental cost.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Trip {
    /// The vehicle.
    pub vehicle: VehicleId,
    /// Requests picked up, sorted by id.
    pub requests: Vec<RequestId>,
    /// `c_vT = cost(σ*(v, T)) − cost(σ*(v, ∅))`.
    pub cost: Seconds,
    /// The route: onboard drop-offs and the pickups and drop-offs of `requests`.
    pub plan: Vec<Stop>,
    /// The status-quo edge inserted without enumeration (its sub-trips need not exist).
    pub forced: bool,
    /// The status-quo trip `A_v` of a vehicle with assigned requests (enumerated or forced).
    pub status_quo: bool,
}

/// Why enumeration of a vehicle's trips was cut short.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CutReason {
    /// The per-vehicle wall-clock budget `rtv_time_budget_s` ran out.
    TimeBudget,
    /// `max_trips_per_vehicle` was reached (deterministic).
    TripCap,
    /// The per-call [`Budget`](crate::matching::Budget)'s wall-clock limit ran out.
    Deadline,
}

/// Where enumeration of a vehicle's trips was cut short.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cut {
    /// The vehicle (index).
    pub vehicle: usize,
    /// The trip size being built when the cut came.
    pub size: usize,
    /// Why.
    pub reason: CutReason,
}

/// The RV and RTV graphs of one batch: every trip edge, vehicle by vehicle.
#[derive(Clone, Debug)]
pub struct TripGraph {
    /// The requests of the batch: the pool and every assigned request not yet picked up, sorted.
    pub requests: Vec<RequestId>,
    /// Which of them must stay served (assigned earlier).
    pub must: Vec<bool>,
    /// Request–vehicle edges kept (after the per-request cap).
    pub rv_edges: usize,
    /// Request–request edges `{a, b}` (the virtual-vehicle test).
    pub rr_edges: usize,
    /// Every trip edge, grouped by vehicle in vehicle order.
    pub trips: Vec<Trip>,
    /// Every vehicle whose enumeration was cut, in vehicle order.
    pub cuts: Vec<Cut>,
    /// Per vehicle, the base cost of its trip costs and its empty trip `σ*(v, ∅)` (onboard drop-offs
    /// only). Without the triangle inequality a vehicle may have no empty trip (its onboard riders
    /// alone cannot be dropped off in time, while its current plan through a pickup's zone can): then
    /// the route is `None`, the base is its current plan's cost, and the ILP gives it one of its trips.
    pub empty: Vec<(Seconds, Option<Vec<Stop>>)>,
    /// Whether the network has the triangle inequality (then the RR filter and the sub-trip rule lose
    /// no feasible trip; without it they are heuristic).
    pub triangle_inequality: bool,
    /// Wall-clock time of the RV and RTV steps.
    pub rv_time: Duration,
    /// See `rv_time`.
    pub rtv_time: Duration,
}

/// One edge `(v, T)` of the RTV graph, in indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TripEdge {
    /// The vehicle.
    pub vehicle: usize,
    /// The requests of `T` (indices into the batch's requests, ascending).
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
    /// The penalty per ignored request; `None`: lexicographic (most served, then least cost).
    pub c_ko: Option<i64>,
    /// Vehicles (indices, ascending) without an empty trip: each must take exactly one of its trips.
    pub needs_trip: Vec<usize>,
}

/// The chosen trips and how they were found.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// Chosen edges, ascending.
    pub chosen: Vec<usize>,
    /// What the ILP did (written into the details).
    pub details: IlpDetails,
}

/// The greedy (or status-quo) start.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StartDetails {
    /// Requests it serves.
    pub served: usize,
    /// Its Σ `c_vT`.
    pub cost: i64,
    /// Its objective (see [`IlpDetails::objective`]).
    pub objective: i64,
    /// Whether the greedy left a must-serve request out and the status-quo start replaced it.
    pub must_serve_repair: bool,
}

/// `details.alonso_mora.ilp`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IlpDetails {
    /// Requests served.
    pub served: usize,
    /// Σ `c_vT` of the chosen trips.
    pub cost: i64,
    /// Σ over independent parts of `cost + c_ko · ignored`, with `c_ko` the setting or, when
    /// lexicographic, each part's safe penalty.
    pub objective: i64,
    /// Whether the objective is lexicographic (`c_ko = auto`).
    pub lexicographic: bool,
    /// The start.
    pub greedy: StartDetails,
    /// Independent parts of the ILP.
    pub parts: usize,
    /// Parts with one vehicle, settled by enumeration.
    pub parts_by_enumeration: usize,
    /// Other parts proven optimal.
    pub parts_proven: usize,
    /// Every limit that cut a part: the part, the component after fixing, its columns, the reason
    /// (`time-limit`, `node-limit`, `column-cap`, `backend-unproven`).
    pub cuts: Vec<IlpCut>,
    /// Whether the selection is proven optimal over the trips generated.
    pub proven_optimal: bool,
    /// The ILP backend.
    pub backend: String,
    /// The relative MIP gap asked of the backend.
    pub mip_gap_requested: f64,
    /// What reduced-cost fixing did.
    pub reduced_cost_fixing: FixingStats,
}

/// `details.alonso_mora.timing_s`: wall-clock seconds per phase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// RV graph.
    pub rv: f64,
    /// RTV graph.
    pub rtv: f64,
    /// Trip ILP.
    pub ilp: f64,
    /// Rebalancing.
    pub rebalancing: f64,
}

/// `details.alonso_mora`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlonsoMoraDetails {
    /// The settings used.
    pub config: AlonsoMoraConfig,
    /// The per-call [`Budget`](crate::matching::Budget)'s wall-clock limit, when there was one (it caps
    /// the RTV budget and the ILP time limit; a cut it caused counts in `wall_clock_cut`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget_wall_clock_s: Option<f64>,
    /// Requests of the batch (pool and assigned, not picked up).
    pub requests: usize,
    /// Of them, must-serve.
    pub must_serve: usize,
    /// RV edges kept.
    pub rv_edges: usize,
    /// RR edges.
    pub rr_edges: usize,
    /// Trip edges.
    pub trips: usize,
    /// Trip edges by size.
    pub trips_by_size: BTreeMap<usize, usize>,
    /// Status-quo edges inserted without enumeration.
    pub forced_edges: usize,
    /// Vehicles without an empty trip (their onboard riders alone cannot be dropped off in time, which
    /// only a network without the triangle inequality allows): the ILP gave each one of its trips.
    #[serde(default)]
    pub without_empty_trip: usize,
    /// Vehicles whose enumeration was cut (`time-budget`, `trip-cap` or `deadline`).
    pub budget_cuts: Vec<Cut>,
    /// Whether the network has the triangle inequality. Without it the RR filter and the sub-trip
    /// rule may drop feasible trips: RTV is then heuristic.
    pub triangle_inequality: bool,
    /// Whether RTV generated every feasible trip the settings allow: the triangle inequality holds
    /// and no budget or cap cut (the RV cap, `K_max` and `max_exact_stops` still apply as set).
    pub rtv_complete: bool,
    /// Whether a wall-clock limit (RTV budget, ILP time limit or the per-call budget) cut anything:
    /// then the result may differ between runs.
    pub wall_clock_cut: bool,
    /// The ILP.
    pub ilp: IlpDetails,
    /// Wall-clock seconds per phase.
    pub timing_s: PhaseTimes,
}
