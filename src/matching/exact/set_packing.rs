//! Formulation A of the exact batch problem: set packing over every feasible request set per vehicle,
//! each priced by its optimal route (exhaustive search, [`best_route_within`]), packed by the generic
//! set-packing module's backend ILP ([`packing`] builds its problem) in two phases (most pool requests
//! served, then the least total of the functional) with a relative MIP gap of 0. A column carries one optimal route per functional asked for, so that one enumeration and one
//! first phase serve both objectives.

use super::{ilp_cut, status_quo, time_left, Cut, ExactConfig, ExactStatus, Limit, Objective, Solved, Stage};
use crate::matching::Phases;
use crate::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use crate::routing::{best_route_within, BudgetExhausted, SearchBudget};
use crate::Error;
use ridematch_solvers::lp::IlpStatus;
use ridematch_solvers::set_packing::{self as sp, Phase, SetPacking, Weights};
use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

/// The optimal route of a column for one functional.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnRoute {
    /// Its cost: route duration or drive time, seconds.
    pub cost: Seconds,
    /// Its stops.
    pub plan: Vec<Stop>,
}

/// A column: vehicle `vehicle` serves the set `set` (besides its onboard passengers and, unless assigned
/// requests are reassignable, its own commitments).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// The vehicle.
    pub vehicle: VehicleId,
    /// Requests picked up, sorted: pool requests, and with reassignment also assigned ones.
    pub set: Vec<RequestId>,
    /// How many of `set` are pool requests (the count the first phase maximises).
    pub served: usize,
    /// The optimal route for each functional priced, at [`Objective::index`] (`None`: not priced).
    pub routes: [Option<ColumnRoute>; 2],
}

impl Column {
    /// The optimal route for `objective`.
    ///
    /// # Panics
    /// When the enumeration did not price `objective`.
    pub fn route(&self, objective: Objective) -> &ColumnRoute {
        self.routes[objective.index()].as_ref().expect("the enumeration priced this objective")
    }

    /// The cost of [`Column::route`].
    pub fn cost(&self, objective: Objective) -> Seconds {
        self.route(objective).cost
    }
}

/// Work limits of an enumeration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColumnLimits {
    /// Stop after this many columns.
    pub max_columns: usize,
    /// Stop after this many exhaustive-search nodes in all (`None`: no limit).
    pub max_route_nodes: Option<u64>,
    /// Stop at this instant (`None`: no deadline).
    pub deadline: Option<Instant>,
}

impl ColumnLimits {
    /// At most `max_columns` columns, no other limit.
    pub fn columns(max_columns: usize) -> Self {
        ColumnLimits { max_columns, max_route_nodes: None, deadline: None }
    }
}

/// The columns found and, when a limit stopped the enumeration, which one (the columns are then
/// incomplete and prove nothing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Enumeration {
    /// The columns, vehicle by vehicle.
    pub columns: Vec<Column>,
    /// The limit that stopped the enumeration.
    pub cut: Option<Limit>,
    /// Exhaustive-search nodes expanded.
    pub route_nodes: u64,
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

/// Every feasible column of every vehicle, priced for drive time, assigned requests kept with their
/// vehicles.
///
/// # Errors
/// More than `max_columns` columns.
pub fn enumerate_columns(inst: &Instance, max_columns: usize) -> Result<Vec<Column>, Error> {
    let e = enumerate_columns_with(inst, false, &[Objective::Drive], &ColumnLimits::columns(max_columns));
    match e.cut {
        None => Ok(e.columns),
        Some(_) => Err(Error::invalid(
            "--algo exact",
            format!("more than {max_columns} columns: the instance is too large for exact search"),
        )),
    }
}

/// Every feasible column of every vehicle, each priced for every functional in `objectives`, within
/// `limits`. Candidates for a vehicle pass the lossless reachability filter
/// `anchor_time + tt(anchor, O_r) ≤ q_r`; sets grow by one larger id at a time and, with the triangle
/// inequality, a set is tried only if all its subsets one smaller are feasible (downward closure).
/// Without the inequality every set is tried. With `reassignable`, a vehicle's fixed part is only its
/// onboard passengers and every assigned request is a candidate for every vehicle.
///
/// Feasibility does not depend on the functional, so the functionals price the same sets.
pub fn enumerate_columns_with(
    inst: &Instance,
    reassignable: bool,
    objectives: &[Objective],
    limits: &ColumnLimits,
) -> Enumeration {
    assert!(!objectives.is_empty(), "at least one objective to price");
    let tt = inst.oracle();
    let closure = tt.triangle_inequality();
    let mut budget = SearchBudget { nodes: limits.max_route_nodes.unwrap_or(u64::MAX), deadline: limits.deadline };
    let start_nodes = budget.nodes;
    let mut columns = Vec::new();
    let open = open_requests(inst, reassignable);
    let in_pool = |r: RequestId| inst.holder(r).is_none();
    let done = |columns: Vec<Column>, cut: Option<Limit>, budget: &SearchBudget| Enumeration {
        columns,
        cut,
        route_nodes: start_nodes - budget.nodes,
    };
    let exhausted = |e: BudgetExhausted| match e {
        BudgetExhausted::Nodes => Limit::MaxRouteNodes,
        BudgetExhausted::Deadline => Limit::TimeLimit,
    };
    for veh in inst.vehicles() {
        let own: Vec<RequestId> = if reassignable { Vec::new() } else { veh.assigned.clone() };
        let cands: Vec<RequestId> = open
            .iter()
            .copied()
            .filter(|&r| {
                veh.anchor_time + tt.tt_or_inf(veh.anchor, inst.request(r).origin) <= inst.request(r).latest_departure
            })
            .collect();
        // Prices `set` for every objective: `Ok(None)` when infeasible.
        let price = |set: &[RequestId], budget: &mut SearchBudget| -> Result<Option<Column>, Limit> {
            let pickups: Vec<RequestId> = own.iter().chain(set).copied().collect();
            let mut routes = [None, None];
            for &o in objectives {
                match best_route_within(inst, veh.id, &pickups, o.route_cost(), budget).map_err(exhausted)? {
                    Some(b) => routes[o.index()] = Some(ColumnRoute { cost: b.cost, plan: b.plan }),
                    None => return Ok(None),
                }
            }
            let served = set.iter().filter(|&&r| in_pool(r)).count();
            Ok(Some(Column { vehicle: veh.id, set: set.to_vec(), served, routes }))
        };
        match price(&[], &mut budget) {
            Ok(Some(c)) => columns.push(c),
            // Only with reassignment (the onboard-only route of a network without the triangle
            // inequality): the vehicle must then take some request set.
            Ok(None) => assert!(reassignable, "a valid instance's vehicles can serve their own commitments"),
            Err(cut) => return done(columns, Some(cut), &budget),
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
                    match price(&requests, &mut budget) {
                        Err(cut) => return done(columns, Some(cut), &budget),
                        Ok(Some(c)) => {
                            if columns.len() == limits.max_columns {
                                return done(columns, Some(Limit::MaxColumns), &budget);
                            }
                            columns.push(c);
                            feasible.insert(set.clone());
                            next.push(set);
                        }
                        // Without downward closure a superset may still be feasible: keep growing.
                        Ok(None) if !closure => next.push(set),
                        Ok(None) => {}
                    }
                }
            }
            frontier = next;
        }
    }
    done(columns, None, &budget)
}

/// The set-packing problem over `columns`: groups are the vehicles; items are the `open` requests (in
/// that order; assigned ones, open only with reassignment, must be served) and then one must item per
/// vehicle that each of its columns covers, so that every vehicle takes exactly one column (possibly the
/// empty one). Costs are `objective`'s, or 0 without one (the first phase does not read them). The
/// items covered are then the pool requests served plus a constant.
pub fn packing(inst: &Instance, columns: &[Column], open: &[RequestId], objective: Option<Objective>) -> SetPacking {
    let item: BTreeMap<RequestId, usize> = open.iter().enumerate().map(|(i, &r)| (r, i)).collect();
    let mut must: Vec<bool> = open.iter().map(|&r| inst.holder(r).is_some()).collect();
    must.extend(inst.vehicles().iter().map(|_| true));
    let columns = columns
        .iter()
        .map(|c| {
            let mut items: Vec<usize> = c.set.iter().map(|r| item[r]).collect();
            items.sort_unstable();
            items.push(open.len() + c.vehicle.index());
            sp::Column { group: c.vehicle.index(), items, cost: objective.map_or(0, |o| c.cost(o)) }
        })
        .collect();
    SetPacking { groups: inst.vehicles().len(), must, columns }
}

/// One backend phase within the time left before `deadline`; a backend error or an infeasible or
/// unbounded ILP is a cut (the caller falls back).
fn solve_phase(
    deadline: Option<Instant>,
    stage: Stage,
    phases: &mut Phases,
    run: impl FnOnce(Option<f64>) -> ridematch_solvers::Result<Phase>,
) -> Result<Phase, Cut> {
    let left = time_left(deadline, stage)?;
    let backend = |msg: String| Cut { limit: Limit::BackendError, stage, message: Some(msg) };
    let r = phases.solution(|| run(left)).map_err(|e| backend(e.to_string()))?;
    match r.status {
        IlpStatus::Infeasible | IlpStatus::Unbounded => {
            Err(backend(format!("the ILP ended {} (a feasible packing exists)", status_name(r.status))))
        }
        IlpStatus::Optimal if r.chosen.is_none() => {
            Err(backend("the ILP's optimum does not round to a valid packing".to_string()))
        }
        _ => Ok(r),
    }
}

/// The name of an ILP status in messages.
fn status_name(s: IlpStatus) -> &'static str {
    match s {
        IlpStatus::Optimal => "optimal",
        IlpStatus::Feasible => "feasible",
        IlpStatus::TimeLimit => "at its time limit",
        IlpStatus::Infeasible => "infeasible",
        IlpStatus::Unbounded => "unbounded",
    }
}

/// The plans of the columns `chosen`, priced for `objective`.
fn plans(inst: &Instance, columns: &[Column], chosen: &[usize], objective: Objective) -> Vec<Vec<Stop>> {
    let mut plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
    for c in chosen.iter().map(|&k| &columns[k]) {
        plans[c.vehicle.index()] = c.route(objective).plan.clone();
    }
    plans
}

/// Formulation A for each of `objectives` (one enumeration and one first phase shared), within the
/// limits of `cfg`, through the generic set-packing module ([`packing`], its backend ILP in two phases
/// at MIP gap 0); also returns the columns enumerated and the search nodes spent.
pub(crate) fn solve(
    inst: &Instance,
    cfg: &ExactConfig,
    objectives: &[Objective],
    phases: &mut Phases,
) -> (Vec<Solved>, (usize, u64)) {
    let deadline = cfg.deadline(Instant::now());
    let reassignable = cfg.committed_reassignable;
    let limits = ColumnLimits { max_columns: cfg.max_columns, max_route_nodes: cfg.max_route_nodes, deadline };
    let e = phases.cost(|| enumerate_columns_with(inst, reassignable, objectives, &limits));
    let size = (e.columns.len(), e.route_nodes);
    let all_status_quo = |cut: Cut| objectives.iter().map(|_| status_quo(inst, cut.clone())).collect::<Vec<_>>();
    if let Some(limit) = e.cut {
        return (all_status_quo(Cut::new(limit, Stage::Enumeration)), size);
    }
    let columns = e.columns;
    let open = open_requests(inst, reassignable);
    let count = packing(inst, &columns, &open, None);
    let whole = sp::whole(&count);
    let r1 = solve_phase(deadline, Stage::ServedPhase, phases, |left| {
        sp::backend_phase(&count, &whole, Weights::Count, left)
    });
    let (first, status) = match r1 {
        Ok(Phase { chosen: Some(x), status }) => (x, status),
        Ok(Phase { chosen: None, status }) => {
            let cut = ilp_cut(status, Stage::ServedPhase).unwrap_or(Cut::new(Limit::TimeLimit, Stage::ServedPhase));
            return (all_status_quo(cut), size);
        }
        Err(cut) => return (all_status_quo(cut), size),
    };
    if status != IlpStatus::Optimal {
        let cut = ilp_cut(status, Stage::ServedPhase);
        let out = objectives
            .iter()
            .map(|&o| Solved {
                plans: plans(inst, &columns, &first, o),
                status: ExactStatus::Feasible,
                cut: cut.clone(),
                served_optimum: None,
            })
            .collect();
        return (out, size);
    }
    let n: usize = first.iter().map(|&k| columns[k].served).sum();
    let out = objectives
        .iter()
        .map(|&o| {
            let priced = packing(inst, &columns, &open, Some(o));
            let r2 = solve_phase(deadline, Stage::CostPhase, phases, |left| {
                sp::backend_second_phase(&priced, &whole, &first, left)
            });
            // The first phase's selection is feasible for the second: the incumbent if it finds none
            // at least as good.
            let (status, cut, chosen) = match r2 {
                Ok(Phase { chosen: Some(x), status: IlpStatus::Optimal }) => (ExactStatus::Optimal, None, x),
                Ok(Phase { chosen, status }) => (
                    ExactStatus::Feasible,
                    Some(ilp_cut(status, Stage::CostPhase).unwrap_or(Cut::new(Limit::TimeLimit, Stage::CostPhase))),
                    chosen.unwrap_or_else(|| first.clone()),
                ),
                Err(cut) => (ExactStatus::Feasible, Some(cut), first.clone()),
            };
            Solved { plans: plans(inst, &columns, &chosen, o), status, cut, served_optimum: Some(n) }
        })
        .collect();
    (out, size)
}
