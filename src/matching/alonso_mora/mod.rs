//! The Alonso-Mora et al. (2017) baseline (docs/alonso-mora.md): the request–vehicle and
//! request–request graph (RV), the trip–vehicle graph grown by the sub-trip rule (RTV), an ILP that
//! picks one trip per vehicle with a penalty per ignored request, started from a greedy assignment,
//! and rebalancing of idle vehicles. This module orchestrates the steps; the types are in `types`,
//! the settings in `config`.
//!
//! A vehicle's fixed part is only its onboard passengers: requests assigned earlier but not picked up
//! return to the pool as must-serve requests (`must`), and may move to another vehicle.

mod config;
mod ilp;
mod rtv;
mod rv;
mod travel;
mod types;

pub use config::{AlonsoMoraConfig, DETERMINISTIC_MAX_COLUMNS, DETERMINISTIC_MAX_TRIPS, MAX_C_KO, MAX_NODES};
pub use ilp::{greedy, set_packing_of, solve_trips, solve_trips_with};
pub use ridematch_solvers::set_packing::{Fixing, FixingStats, Limits as IlpLimits, FIXING_MIN_COLUMNS};
pub use types::{
    AlonsoMoraDetails, Cut, CutReason, IlpDetails, PhaseTimes, Selection, StartDetails, Trip, TripEdge, TripGraph,
    TripProblem,
};

use super::rebalance::rebalance;
use super::{Budget, MatchOutcome, Matcher};
use crate::model::{Instance, Limit, RequestId, Stop, Termination};
use crate::routing::Holding;
use crate::Error;
use rayon::prelude::*;
use ridematch_solvers::set_packing::{Cut as IlpCut, CutReason as IlpCutReason};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use travel::Travel;

/// Steps 1 and 2 (§1.3–1.4): the RV graph, then every vehicle's trips, in parallel over vehicles.
///
/// # Errors
/// Only for a vehicle whose onboard passengers cannot all be dropped off in time, alone or on its
/// current plan (impossible in a valid instance).
pub fn trip_graph(inst: &Instance, cfg: &AlonsoMoraConfig) -> Result<TripGraph, Error> {
    trip_graph_until(inst, cfg, None)
}

/// [`trip_graph`] whose RTV enumeration also stops at `deadline` (a per-call [`Budget`]): each vehicle
/// cut by it is recorded with [`CutReason::Deadline`].
///
/// # Errors
/// As [`trip_graph`].
pub fn trip_graph_until(
    inst: &Instance,
    cfg: &AlonsoMoraConfig,
    deadline: Option<Instant>,
) -> Result<TripGraph, Error> {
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
            let limits =
                rtv::Limits { k_max: cfg.k_max(inst, v), budget, deadline, max_trips: cfg.max_trips_per_vehicle };
            rtv::build_rtv(&travel, v, ones, &rr, limits)
        })
        .collect();
    let mut trips = Vec::new();
    let mut cuts = Vec::new();
    for (t, c) in built {
        trips.extend(t);
        cuts.extend(c);
    }
    Ok(TripGraph {
        requests,
        must,
        rv_edges,
        rr_edges: rr.len(),
        trips,
        cuts,
        empty: travel.into_empty(),
        triangle_inequality: inst.oracle().triangle_inequality(),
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
        needs_trip: graph.empty.iter().enumerate().filter(|(_, (_, route))| route.is_none()).map(|(v, _)| v).collect(),
    }
}

impl Matcher for AlonsoMora {
    fn name(&self) -> &'static str {
        "alonso-mora"
    }

    /// The budget's wall-clock limit caps `rtv_time_budget_s` (every vehicle's enumeration also stops
    /// at the call's deadline) and `ilp_time_limit_s` (the ILP gets at most the time left).
    fn run(&self, inst: &Instance, budget: &Budget) -> Result<MatchOutcome, Error> {
        let cfg = &self.config;
        let deadline = budget.deadline(Instant::now());
        let graph = trip_graph_until(inst, cfg, deadline)?;
        let start = Instant::now();
        let problem = trip_problem(inst, cfg, &graph);
        let mut limits = cfg.ilp_limits();
        let left = deadline.map(|d| d.saturating_duration_since(start).as_secs_f64());
        let budget_binds = left.is_some_and(|l| limits.time_limit_s.is_none_or(|own| l < own));
        limits.time_limit_s = Budget { wall_clock_s: left }.cap(limits.time_limit_s);
        let sel = solve_trips_with(&problem, &limits)?;
        let ilp_time = start.elapsed();
        let mut plans: Vec<Option<Vec<Stop>>> = graph.empty.iter().map(|(_, p)| p.clone()).collect();
        let mut served = vec![false; graph.requests.len()];
        for &e in &sel.chosen {
            let t = &graph.trips[e];
            plans[t.vehicle.index()] = Some(t.plan.clone());
            for r in &problem.edges[e].requests {
                served[*r] = true;
            }
        }
        let plans: Vec<Vec<Stop>> = plans
            .into_iter()
            .enumerate()
            .map(|(v, p)| {
                p.ok_or_else(|| {
                    Error::internal(
                        "--algo alonso-mora",
                        format!("the trip ILP gave vehicle {v}, which has no empty trip, no trip"),
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        let ignored: Vec<RequestId> =
            graph.requests.iter().zip(&served).filter(|(_, &s)| !s).map(|(&r, _)| r).collect();
        let start = Instant::now();
        let moves = if cfg.rebalancing { rebalance(inst, &plans, &ignored)? } else { Vec::new() };
        let rebalancing_time = start.elapsed();
        let times = PhaseTimes {
            rv: graph.rv_time.as_secs_f64(),
            rtv: graph.rtv_time.as_secs_f64(),
            ilp: ilp_time.as_secs_f64(),
            rebalancing: rebalancing_time.as_secs_f64(),
        };
        let cost_s = times.rv + times.rtv;
        let solution_s = times.ilp + times.rebalancing;
        let termination = termination(&graph.cuts, &sel.details.cuts, budget_binds);
        let d = details(cfg, budget, &graph, sel.details, times, &termination);
        let value = serde_json::to_value(&d)
            .map_err(|e| Error::invalid("--algo alonso-mora", format!("internal error: details: {e}")))?;
        Ok(MatchOutcome {
            plans,
            holding: Holding::Reassignable,
            timing: crate::model::Timing { cost_s, solution_s, total_s: cost_s + solution_s },
            termination,
            details: BTreeMap::from([("alonso_mora".to_string(), value)]),
            rebalancing: moves,
        })
    }
}

/// How a run ended: cut by every limit that cut an RTV enumeration (`rtv`) or an ILP part (`ilp`),
/// else complete (a heuristic: the ILP's proof, `details.alonso_mora.ilp.proven_optimal`, is over the
/// trips generated). An ILP time-limit cut is the per-call budget's when `budget_binds` (the time left
/// of the budget was below `ilp_time_limit_s`).
pub fn termination(rtv: &[Cut], ilp: &[IlpCut], budget_binds: bool) -> Termination {
    let rtv = rtv.iter().map(|c| match c.reason {
        CutReason::TimeBudget => Limit::TimeBudget,
        CutReason::TripCap => Limit::TripCap,
        CutReason::Deadline => Limit::WallClockBudget,
    });
    let ilp = ilp.iter().map(|c| match c.reason {
        IlpCutReason::TimeLimit if budget_binds => Limit::WallClockBudget,
        IlpCutReason::TimeLimit => Limit::TimeLimit,
        IlpCutReason::NodeLimit => Limit::NodeLimit,
        IlpCutReason::ColumnCap => Limit::ColumnCap,
        IlpCutReason::BackendUnproven | IlpCutReason::BackendFailed => Limit::Backend,
    });
    Termination::cut(rtv.chain(ilp))
}

fn details(
    cfg: &AlonsoMoraConfig,
    budget: &Budget,
    graph: &TripGraph,
    ilp: IlpDetails,
    timing_s: PhaseTimes,
    termination: &Termination,
) -> AlonsoMoraDetails {
    let mut trips_by_size: BTreeMap<usize, usize> = BTreeMap::new();
    for t in &graph.trips {
        *trips_by_size.entry(t.requests.len()).or_default() += 1;
    }
    let wall_clock_cut = termination.is_wall_clock();
    AlonsoMoraDetails {
        config: *cfg,
        budget_wall_clock_s: budget.seconds(),
        requests: graph.requests.len(),
        must_serve: graph.must.iter().filter(|&&m| m).count(),
        rv_edges: graph.rv_edges,
        rr_edges: graph.rr_edges,
        trips: graph.trips.len(),
        trips_by_size,
        forced_edges: graph.trips.iter().filter(|t| t.forced).count(),
        without_empty_trip: graph.empty.iter().filter(|(_, route)| route.is_none()).count(),
        budget_cuts: graph.cuts.clone(),
        triangle_inequality: graph.triangle_inequality,
        rtv_complete: graph.triangle_inequality && graph.cuts.is_empty(),
        wall_clock_cut,
        ilp,
        timing_s,
    }
}
