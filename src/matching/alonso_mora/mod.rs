//! The Alonso-Mora et al. (2017) baseline (BASELINES.md §1, AM-RTV): the request–vehicle and
//! request–request graph (RV), the trip–vehicle graph grown by the sub-trip rule (RTV), an ILP that
//! picks one trip per vehicle with a penalty per ignored request, started from a greedy assignment,
//! and rebalancing of idle vehicles.
//!
//! A vehicle's fixed part is only its onboard passengers: requests assigned earlier but not picked up
//! return to the pool as must-serve requests (`must`), and may move to another vehicle.

mod branch;
mod fixing;
mod ilp;
mod rtv;
mod rv;
mod travel;

pub use ilp::{
    greedy, solve_trips, solve_trips_with, Fixing, FixingStats, Selection, TripEdge, TripProblem, FIXING_MIN_EDGES,
};

use super::rebalance::rebalance;
use super::{MatchOutcome, Matcher, Settings, MAX_COUNT, MAX_EXACT_STOPS, MAX_SECONDS};
use crate::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use crate::routing::{Holding, RouteCost};
use crate::Error;
use rayon::prelude::*;
use serde_json::json;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use travel::Travel;

/// Alonso-Mora's settings (`ridematch solve --algo alonso-mora --set key=value`; BASELINES.md §1.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlonsoMoraConfig {
    /// `cost = delay|drive|duration`: the incremental cost of a trip over the vehicle's onboard-only
    /// route (§1.5; delay is the published objective, drive gives the exact optimum's objective).
    pub cost: RouteCost,
    /// `rv_max_vehicles_per_request = 30|unlimited`: the cheapest RV edges kept per request.
    pub rv_max_vehicles_per_request: Option<usize>,
    /// `max_trip_size = capacity|N|unlimited` (`K_max`); `None` with `by_capacity` false is unlimited.
    pub max_trip_size: Option<usize>,
    /// Whether `K_max` is each vehicle's capacity (the default).
    pub trip_size_by_capacity: bool,
    /// `max_exact_stops = 8`: exhaustive routing when a trip's route has at most this many stops,
    /// insertion into a sub-trip's route beyond.
    pub max_exact_stops: usize,
    /// `rtv_time_budget_s = 0.2|unlimited`, per vehicle.
    pub rtv_time_budget_s: Option<f64>,
    /// `max_trips_per_vehicle = N|unlimited`.
    pub max_trips_per_vehicle: Option<usize>,
    /// `ilp_time_limit_s = 20|unlimited`, for the whole batch.
    pub ilp_time_limit_s: Option<f64>,
    /// `c_ko = auto|N`: the penalty per ignored request; `auto` (`None`) is the lexicographic-safe
    /// `1 + Σ_v max_T c_vT`, per independent part of the ILP.
    pub c_ko: Option<i64>,
    /// `rebalancing = on|off`.
    pub rebalancing: bool,
    /// `ilp_fixing = auto|on|off`: reduced-cost fixing before the ILP of a part (exact; `auto` for
    /// parts of at least [`FIXING_MIN_EDGES`] edges).
    pub ilp_fixing: Fixing,
}

impl Default for AlonsoMoraConfig {
    fn default() -> Self {
        AlonsoMoraConfig {
            cost: RouteCost::Delay,
            rv_max_vehicles_per_request: Some(30),
            max_trip_size: None,
            trip_size_by_capacity: true,
            max_exact_stops: 8,
            rtv_time_budget_s: Some(0.2),
            max_trips_per_vehicle: None,
            ilp_time_limit_s: Some(20.0),
            c_ko: None,
            rebalancing: true,
            ilp_fixing: Fixing::Auto,
        }
    }
}

/// The largest `c_ko` accepted. Larger penalties exceed the ILP backends' tolerances: at `c_ko ≈ 10^9`
/// microlp returned, on a 3-vehicle, 4-request problem, a selection one second worse than the optimum
/// as optimal, so the result could not be proven (found by `trip_ilp_is_optimal` at the old cap of 10^9;
/// its seed is saved in tests/alonso_mora.proptest-regressions).
pub const MAX_C_KO: i64 = 1_000_000;

/// The settings keys Alonso-Mora reads.
pub const SETTINGS: [&str; 11] = [
    "cost",
    "rv_max_vehicles_per_request",
    "max_trip_size",
    "max_exact_stops",
    "rtv_time_budget_s",
    "max_trips_per_vehicle",
    "ilp_time_limit_s",
    "c_ko",
    "rebalancing",
    "ilp_fixing",
    "preset",
];

impl AlonsoMoraConfig {
    /// The configuration under which AM's ILP is the exact optimum (BASELINES.md §3.5): incremental
    /// drive time, no caps, budgets or time limits, `K_max` unlimited, the lexicographic-safe penalty.
    pub fn exact_equivalent() -> Self {
        AlonsoMoraConfig {
            cost: RouteCost::Drive,
            rv_max_vehicles_per_request: None,
            max_trip_size: None,
            trip_size_by_capacity: false,
            max_exact_stops: 2 * crate::routing::MAX_EXHAUSTIVE_REQUESTS,
            rtv_time_budget_s: None,
            max_trips_per_vehicle: None,
            ilp_time_limit_s: None,
            c_ko: None,
            rebalancing: false,
            ilp_fixing: Fixing::Auto,
        }
    }

    /// Reads the settings: `preset = published|exact` first, then the other keys override it.
    ///
    /// # Errors
    /// An unknown key or a bad value.
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        s.reject_unknown(&SETTINGS)?;
        let mut c = match s.choice("preset", &["published", "exact"], "published")? {
            "exact" => Self::exact_equivalent(),
            _ => Self::default(),
        };
        if s.get("cost").is_some() {
            c.cost = match s.choice("cost", &["delay", "drive", "duration"], "delay")? {
                "drive" => RouteCost::Drive,
                "duration" => RouteCost::Duration,
                _ => RouteCost::Delay,
            };
        }
        c.rv_max_vehicles_per_request =
            s.limit("rv_max_vehicles_per_request", c.rv_max_vehicles_per_request, MAX_COUNT)?;
        if s.get("max_trip_size") == Some("capacity") {
            (c.trip_size_by_capacity, c.max_trip_size) = (true, None);
        } else if s.get("max_trip_size").is_some() {
            (c.trip_size_by_capacity, c.max_trip_size) = (false, s.limit("max_trip_size", None, MAX_COUNT)?);
        }
        c.max_exact_stops = s.number("max_exact_stops", c.max_exact_stops, 0..=MAX_EXACT_STOPS)?;
        c.rtv_time_budget_s = s.seconds("rtv_time_budget_s", c.rtv_time_budget_s, MAX_SECONDS)?;
        c.max_trips_per_vehicle = s.limit("max_trips_per_vehicle", c.max_trips_per_vehicle, MAX_COUNT)?;
        c.ilp_time_limit_s = s.seconds("ilp_time_limit_s", c.ilp_time_limit_s, MAX_SECONDS)?;
        match s.get("c_ko") {
            None => {}
            Some("auto") => c.c_ko = None,
            Some(_) => c.c_ko = Some(s.number::<i64>("c_ko", 1, 1..=MAX_C_KO)?),
        }
        c.rebalancing = s.choice("rebalancing", &["off", "on"], if c.rebalancing { "on" } else { "off" })? == "on";
        if s.get("ilp_fixing").is_some() {
            c.ilp_fixing = match s.choice("ilp_fixing", &["auto", "on", "off"], "auto")? {
                "on" => Fixing::On,
                "off" => Fixing::Off,
                _ => Fixing::Auto,
            };
        }
        Ok(c)
    }

    /// `K_max` for vehicle `v`.
    fn k_max(&self, inst: &Instance, v: VehicleId) -> usize {
        if self.trip_size_by_capacity {
            inst.vehicle(v).capacity as usize
        } else {
            self.max_trip_size.unwrap_or(usize::MAX)
        }
    }

    fn as_json(&self) -> serde_json::Value {
        json!({
            "cost": format!("{:?}", self.cost).to_lowercase(),
            "rv_max_vehicles_per_request": self.rv_max_vehicles_per_request,
            "max_trip_size": if self.trip_size_by_capacity { json!("capacity") } else { json!(self.max_trip_size) },
            "max_exact_stops": self.max_exact_stops,
            "rtv_time_budget_s": self.rtv_time_budget_s,
            "max_trips_per_vehicle": self.max_trips_per_vehicle,
            "ilp_time_limit_s": self.ilp_time_limit_s,
            "c_ko": self.c_ko.map_or(json!("auto"), |k| json!(k)),
            "rebalancing": self.rebalancing,
            "ilp_fixing": format!("{:?}", self.ilp_fixing).to_lowercase(),
        })
    }
}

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

/// Where enumeration of a vehicle's trips was cut short.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cut {
    /// The per-vehicle time budget ran out while building trips of this size.
    TimeBudget(usize),
    /// `max_trips_per_vehicle` was reached while building trips of this size.
    TripCap(usize),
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
    /// Per vehicle, where enumeration was cut, if it was.
    pub cuts: Vec<Option<Cut>>,
    /// Per vehicle, the cost and route of `σ*(v, ∅)` (onboard drop-offs only).
    pub empty: Vec<(Seconds, Vec<Stop>)>,
    /// Wall-clock time of the RV and RTV steps.
    pub rv_time: Duration,
    /// See `rv_time`.
    pub rtv_time: Duration,
}

/// Steps 1 and 2 (§1.3–1.4): the RV graph, then every vehicle's trips, in parallel over vehicles.
///
/// # Errors
/// Only for a vehicle whose onboard passengers cannot all be dropped off in time (impossible in a
/// valid instance).
pub fn trip_graph(inst: &Instance, cfg: &AlonsoMoraConfig) -> Result<TripGraph, Error> {
    let start = Instant::now();
    let requests = inst.unpicked();
    let must: Vec<bool> = requests.iter().map(|&r| inst.holder(r).is_some()).collect();
    let travel = Travel::new(inst, cfg.cost, cfg.max_exact_stops)?;
    let singles = rv::vehicle_edges(&travel, &requests, cfg.rv_max_vehicles_per_request);
    let rr = rv::shareable_pairs(inst, &requests);
    let rv_edges = singles.iter().map(Vec::len).sum();
    let rv_time = start.elapsed();
    let start = Instant::now();
    let budget = cfg.rtv_time_budget_s.map(Duration::from_secs_f64);
    let built: Vec<(Vec<Trip>, Option<Cut>)> = singles
        .into_par_iter()
        .enumerate()
        .map(|(k, ones)| {
            let v = inst.vehicles()[k].id;
            let limits = rtv::Limits { k_max: cfg.k_max(inst, v), budget, max_trips: cfg.max_trips_per_vehicle };
            rtv::build_rtv(&travel, v, ones, &rr, limits)
        })
        .collect();
    let mut trips = Vec::new();
    let mut cuts = Vec::new();
    for (t, c) in built {
        trips.extend(t);
        cuts.push(c);
    }
    Ok(TripGraph {
        requests,
        must,
        rv_edges,
        rr_edges: rr.len(),
        trips,
        cuts,
        empty: travel.into_empty(),
        rv_time,
        rtv_time: start.elapsed(),
    })
}

/// The Alonso-Mora matcher.
#[derive(Clone, Copy, Debug, Default)]
pub struct AlonsoMora {
    /// Its settings.
    pub config: AlonsoMoraConfig,
}

impl AlonsoMora {
    /// Alonso-Mora with `config`.
    pub fn new(config: AlonsoMoraConfig) -> Self {
        AlonsoMora { config }
    }
}

/// The ILP's data for a trip graph: requests by their index in `graph.requests`, `K_max` the fleet's
/// largest.
pub fn trip_problem(inst: &Instance, cfg: &AlonsoMoraConfig, graph: &TripGraph) -> TripProblem {
    let index: BTreeMap<RequestId, usize> = graph.requests.iter().enumerate().map(|(i, &r)| (r, i)).collect();
    TripProblem {
        vehicles: inst.vehicles().len(),
        must: graph.must.clone(),
        edges: graph
            .trips
            .iter()
            .map(|t| TripEdge {
                vehicle: t.vehicle.index(),
                requests: t.requests.iter().map(|r| index[r]).collect(),
                cost: t.cost,
                status_quo: t.status_quo,
                forced: t.forced,
            })
            .collect(),
        k_max: inst.vehicles().iter().map(|v| cfg.k_max(inst, v.id)).max().unwrap_or(0),
        c_ko: cfg.c_ko,
    }
}

impl Matcher for AlonsoMora {
    fn name(&self) -> &'static str {
        "alonso-mora"
    }

    fn run(&self, inst: &Instance) -> Result<MatchOutcome, Error> {
        let cfg = &self.config;
        let graph = trip_graph(inst, cfg)?;
        let start = Instant::now();
        let problem = trip_problem(inst, cfg, &graph);
        let sel = solve_trips_with(&problem, cfg.ilp_time_limit_s, cfg.ilp_fixing)?;
        let ilp_time = start.elapsed();
        let mut plans: Vec<Vec<Stop>> = graph.empty.iter().map(|(_, p)| p.clone()).collect();
        let mut served = vec![false; graph.requests.len()];
        for &e in &sel.chosen {
            let t = &graph.trips[e];
            plans[t.vehicle.index()] = t.plan.clone();
            for r in &problem.edges[e].requests {
                served[*r] = true;
            }
        }
        let ignored: Vec<RequestId> =
            graph.requests.iter().zip(&served).filter(|(_, &s)| !s).map(|(&r, _)| r).collect();
        let start = Instant::now();
        let moves = if cfg.rebalancing { rebalance(inst, &plans, &ignored)? } else { Vec::new() };
        let rebalancing_time = start.elapsed();
        let details = details(cfg, &graph, &sel, [graph.rv_time, graph.rtv_time, ilp_time, rebalancing_time]);
        let cost_s = (graph.rv_time + graph.rtv_time).as_secs_f64();
        let solution_s = (ilp_time + rebalancing_time).as_secs_f64();
        Ok(MatchOutcome {
            plans,
            holding: Holding::Reassignable,
            timing: crate::model::Timing { cost_s, solution_s, total_s: cost_s + solution_s },
            details,
            rebalancing: moves,
        })
    }
}

fn details(
    cfg: &AlonsoMoraConfig,
    graph: &TripGraph,
    sel: &Selection,
    [rv, rtv, ilp, rebalancing]: [Duration; 4],
) -> BTreeMap<String, serde_json::Value> {
    let mut by_size: BTreeMap<usize, usize> = BTreeMap::new();
    for t in &graph.trips {
        *by_size.entry(t.requests.len()).or_default() += 1;
    }
    let cuts: Vec<serde_json::Value> = graph
        .cuts
        .iter()
        .enumerate()
        .filter_map(|(v, c)| {
            c.map(|c| match c {
                Cut::TimeBudget(k) => json!({ "vehicle": v, "size": k, "reason": "time budget" }),
                Cut::TripCap(k) => json!({ "vehicle": v, "size": k, "reason": "max_trips_per_vehicle" }),
            })
        })
        .collect();
    let mut d = BTreeMap::new();
    d.insert(
        "alonso_mora".into(),
        json!({
            "config": cfg.as_json(),
            "requests": graph.requests.len(),
            "must_serve": graph.must.iter().filter(|&&m| m).count(),
            "rv_edges": graph.rv_edges,
            "rr_edges": graph.rr_edges,
            "trips": graph.trips.len(),
            "trips_by_size": by_size,
            "forced_edges": graph.trips.iter().filter(|t| t.forced).count(),
            "budget_cuts": cuts,
            "ilp": sel.as_json(),
            "timing_s": {
                "rv": rv.as_secs_f64(),
                "rtv": rtv.as_secs_f64(),
                "ilp": ilp.as_secs_f64(),
                "rebalancing": rebalancing.as_secs_f64(),
            },
        }),
    );
    d
}
