//! The exact batch optimum (SPEC §4, BASELINES.md §3.2, Formulation A): set packing over every feasible
//! request set per vehicle, each with its optimal route by exhaustive search, solved as an ILP in two
//! phases (most pool requests served, then least total drive time) with a relative MIP gap of 0.
//! Assigned requests stay with their vehicle by default; with `committed_reassignable=true` they may
//! move to any vehicle but must stay served (AM's must-serve rule, BASELINES.md §3.1 variant). With
//! `--set formulation=arc` the matcher solves the compact arc MILP of §3.3 instead
//! ([`super::exact_arc`], Formulation B), an independent cross-check.

use super::{MatchOutcome, Matcher, Phases, Settings, MAX_COLUMNS, MAX_SECONDS};
use crate::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use crate::routing::{best_route, Holding, RouteCost};
use crate::Error;
use ridematch_solvers::lp::{ilp_backend, solve_ilp, IlpOptions, IlpStatus, LinearModel, Sense, VarSpec};
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};

/// Which exact formulation of BASELINES.md §3 the matcher solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// `formulation=set-packing` (default): Formulation A, §3.2.
    SetPacking,
    /// `formulation=arc`: Formulation B, the compact three-index arc MILP of §3.3.
    Arc,
}

/// Settings of the exact solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactConfig {
    /// `time_limit_s = T|unlimited` for each ILP phase.
    pub time_limit_s: Option<f64>,
    /// `max_columns = N`: refuse instances whose enumeration exceeds N columns (an error, not a guess).
    pub max_columns: usize,
    /// `formulation = set-packing|arc`.
    pub formulation: Formulation,
    /// `max_arcs = N`: with `formulation=arc`, refuse models with more than N arc variables.
    pub max_arcs: usize,
    /// `committed_reassignable = false|true` (set packing only).
    pub committed_reassignable: bool,
}

impl Default for ExactConfig {
    fn default() -> Self {
        ExactConfig {
            time_limit_s: None,
            max_columns: 200_000,
            formulation: Formulation::SetPacking,
            max_arcs: 200_000,
            committed_reassignable: false,
        }
    }
}

impl ExactConfig {
    /// Reads `time_limit_s`, `max_columns`, `formulation`, `max_arcs` and `committed_reassignable`.
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        s.reject_unknown(&["time_limit_s", "max_columns", "formulation", "max_arcs", "committed_reassignable"])?;
        let d = ExactConfig::default();
        let time_limit_s = s.seconds("time_limit_s", d.time_limit_s, MAX_SECONDS)?;
        let formulation = match s.choice("formulation", &["set-packing", "arc"], "set-packing")? {
            "arc" => Formulation::Arc,
            _ => Formulation::SetPacking,
        };
        let committed_reassignable = s.choice("committed_reassignable", &["false", "true"], "false")? == "true";
        if committed_reassignable && formulation == Formulation::Arc {
            return Err(Error::invalid(
                "--set committed_reassignable",
                "only the set-packing formulation has the reassignable variant",
            ));
        }
        Ok(ExactConfig {
            time_limit_s,
            max_columns: s.number("max_columns", d.max_columns, 1..=MAX_COLUMNS)?,
            formulation,
            max_arcs: s.number("max_arcs", d.max_arcs, 1..=MAX_COLUMNS)?,
            committed_reassignable,
        })
    }
}

/// A column: vehicle `k` serves the set `set` (besides its onboard passengers and, unless assigned
/// requests are reassignable, its own commitments) by `plan`, driving `drive`.
#[derive(Clone, Debug)]
pub struct Column {
    /// The vehicle.
    pub vehicle: VehicleId,
    /// Requests picked up, sorted: pool requests, and with reassignment also assigned ones.
    pub set: Vec<RequestId>,
    /// How many of `set` are pool requests (the count the objective maximises).
    pub served: usize,
    /// Optimal drive time of the route serving the vehicle's onboard, assigned and `set`.
    pub drive: Seconds,
    /// That route.
    pub plan: Vec<Stop>,
}

/// Every feasible column of every vehicle. Candidates for `k` pass the lossless reachability filter
/// `anchor_time + tt(anchor, O_r) ≤ q_r`; sets grow by one larger id at a time and, with the triangle
/// inequality, a set is tried only if all its subsets one smaller are feasible (downward closure,
/// BASELINES.md §0.6). Without the inequality every set is tried.
///
/// # Errors
/// More than `max_columns` columns.
pub fn enumerate_columns(inst: &Instance, max_columns: usize) -> Result<Vec<Column>, Error> {
    enumerate_columns_with(inst, max_columns, false)
}

/// The requests a column may pick up, in id order: the pool, and with `reassignable` also every
/// assigned request.
pub fn open_requests(inst: &Instance, reassignable: bool) -> Vec<RequestId> {
    if reassignable {
        inst.unpicked()
    } else {
        inst.pool().to_vec()
    }
}

/// [`enumerate_columns`]; with `reassignable`, a vehicle's fixed part is only its onboard passengers and
/// every assigned request is a candidate for every vehicle.
///
/// # Errors
/// More than `max_columns` columns.
pub fn enumerate_columns_with(inst: &Instance, max_columns: usize, reassignable: bool) -> Result<Vec<Column>, Error> {
    let tt = inst.oracle();
    let closure = tt.triangle_inequality();
    let mut columns = Vec::new();
    let open = open_requests(inst, reassignable);
    let in_pool = |r: RequestId| inst.holder(r).is_none();
    for veh in inst.vehicles() {
        let own: Vec<RequestId> = if reassignable { Vec::new() } else { veh.assigned.clone() };
        let cands: Vec<RequestId> = open
            .iter()
            .copied()
            .filter(|&r| {
                veh.anchor_time + tt.tt_or_inf(veh.anchor, inst.request(r).origin) <= inst.request(r).latest_departure
            })
            .collect();
        let route = |set: &[RequestId]| {
            let pickups: Vec<RequestId> = own.iter().chain(set).copied().collect();
            best_route(inst, veh.id, &pickups, RouteCost::Drive)
        };
        match route(&[]) {
            Some(empty) => columns.push(Column {
                vehicle: veh.id,
                set: Vec::new(),
                served: 0,
                drive: empty.cost,
                plan: empty.plan,
            }),
            // Only with reassignment (the onboard-only route of a network without the triangle
            // inequality): the vehicle must then take some request set.
            None => assert!(reassignable, "a valid instance's vehicles can serve their own commitments"),
        }
        let mut feasible: BTreeSet<Vec<usize>> = BTreeSet::new();
        feasible.insert(Vec::new());
        let mut frontier: Vec<Vec<usize>> = vec![Vec::new()];
        while !frontier.is_empty() {
            let mut next = Vec::new();
            for base in &frontier {
                let start = base.last().map_or(0, |&x| x + 1);
                for add in start..cands.len() {
                    let mut set = base.clone();
                    set.push(add);
                    let subsets_ok = !closure
                        || (0..set.len()).all(|skip| {
                            let sub: Vec<usize> =
                                set.iter().enumerate().filter(|&(i, _)| i != skip).map(|(_, &x)| x).collect();
                            feasible.contains(&sub)
                        });
                    if !subsets_ok {
                        continue;
                    }
                    let requests: Vec<RequestId> = set.iter().map(|&i| cands[i]).collect();
                    if let Some(b) = route(&requests) {
                        let served = requests.iter().filter(|&&r| in_pool(r)).count();
                        columns.push(Column { vehicle: veh.id, set: requests, served, drive: b.cost, plan: b.plan });
                        if columns.len() > max_columns {
                            return Err(Error::invalid(
                                "--algo exact",
                                format!("more than {max_columns} columns: the instance is too large for exact search"),
                            ));
                        }
                        feasible.insert(set.clone());
                        next.push(set);
                    } else if !closure {
                        // Without downward closure a superset may still be feasible: keep growing.
                        next.push(set);
                    }
                }
            }
            frontier = next;
        }
    }
    Ok(columns)
}

/// The exact matcher.
#[derive(Clone, Copy, Debug, Default)]
pub struct Exact {
    /// Its settings.
    pub config: ExactConfig,
}

impl Matcher for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn run(&self, inst: &Instance) -> Result<MatchOutcome, Error> {
        if self.config.formulation == Formulation::Arc {
            return super::exact_arc::run(inst, &self.config);
        }
        let mut phases = Phases::default();
        let reassignable = self.config.committed_reassignable;
        let columns = phases.cost(|| enumerate_columns_with(inst, self.config.max_columns, reassignable))?;
        // Rows: every pool request (at most once) and, with reassignment, every assigned request
        // (exactly once).
        let open = open_requests(inst, reassignable);
        let row_of: BTreeMap<RequestId, usize> = open.iter().enumerate().map(|(i, &r)| (r, i)).collect();
        let opts = IlpOptions { time_limit_seconds: self.config.time_limit_s, exact: true, mip_gap: None };
        let ilp_err = |e: ridematch_solvers::SolverError| Error::invalid("--algo exact", e.to_string());
        let model = |phase2: Option<usize>| {
            let mut m = LinearModel::default();
            for c in &columns {
                let cost = match phase2 {
                    None => -(c.served as f64),
                    Some(_) => c.drive as f64,
                };
                m.add_var(VarSpec::binary(), cost);
            }
            let mut per_vehicle: Vec<Vec<(usize, f64)>> = vec![Vec::new(); inst.vehicles().len()];
            let mut per_request: Vec<Vec<(usize, f64)>> = vec![Vec::new(); open.len()];
            for (j, c) in columns.iter().enumerate() {
                per_vehicle[c.vehicle.index()].push((j, 1.0));
                for r in &c.set {
                    per_request[row_of[r]].push((j, 1.0));
                }
            }
            for row in per_vehicle {
                m.add_row(row, Sense::Eq, 1.0);
            }
            for (&r, row) in open.iter().zip(per_request) {
                if inst.holder(r).is_some() {
                    m.add_row(row, Sense::Eq, 1.0);
                } else if !row.is_empty() {
                    m.add_row(row, Sense::Le, 1.0);
                }
            }
            if let Some(n) = phase2 {
                let served: Vec<(usize, f64)> = columns.iter().enumerate().map(|(j, c)| (j, c.served as f64)).collect();
                m.add_row(served, Sense::Eq, n as f64);
            }
            m
        };
        let r1 = phases.solution(|| solve_ilp(&model(None), &opts)).map_err(ilp_err)?;
        let (status, values, served_bound) = if r1.status == IlpStatus::Optimal {
            let n = (-r1.objective.unwrap_or(0.0)).round() as usize;
            let r2 = phases.solution(|| solve_ilp(&model(Some(n)), &opts)).map_err(ilp_err)?;
            if r2.values.is_empty() {
                (r2.status, r1.values, n)
            } else {
                (r2.status, r2.values, n)
            }
        } else {
            (r1.status, r1.values, usize::MAX)
        };
        if values.is_empty() {
            return Err(Error::invalid("--algo exact", format!("the ILP ended {status:?} without a solution")));
        }
        let mut plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
        for (c, &x) in columns.iter().zip(&values) {
            if x > 0.5 {
                plans[c.vehicle.index()] = c.plan.clone();
            }
        }
        let mut details = BTreeMap::new();
        details.insert(
            "exact".into(),
            json!({
                "columns": columns.len(),
                "status": format!("{status:?}"),
                "proven_optimal": status == IlpStatus::Optimal,
                "served_optimum": (served_bound != usize::MAX).then_some(served_bound),
                "objective": "lexicographic: most pool requests served, then least total drive time",
                "backend": ilp_backend(),
                "mip_gap_requested": 0.0,
                "committed_reassignable": reassignable,
            }),
        );
        let holding = if reassignable { Holding::Reassignable } else { Holding::Own };
        Ok(MatchOutcome { plans, holding, timing: phases.timing(), details, rebalancing: Vec::new() })
    }
}
