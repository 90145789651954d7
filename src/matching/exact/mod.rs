//! The exact batch optimum: the lexicographic objective (most pool requests served, then the least
//! total of the chosen route functional) solved to a relative MIP gap of 0, in one of two independent
//! formulations:
//!
//! - [`set_packing`] (default, Formulation A): every feasible request set per vehicle, each priced by
//!   its optimal route (exhaustive search), packed by an ILP in two phases;
//! - [`arc`] (`formulation=arc`, Formulation B): the compact three-index arc MILP, a cross-check that
//!   shares no code with A except the travel-time oracle.
//!
//! The functional (`objective`) is route duration (default: from the anchor time to the departure
//! from the last stop, waiting and dwell included) or drive time (the sum of the legs). Assigned
//! requests stay with their vehicle by default; with `committed_reassignable=true` (set packing only)
//! they may move to any vehicle but must stay served.
//!
//! Limits are statuses, never errors: when `time_limit_s` (the whole solve, enumeration included; a
//! per-call [`Budget`](super::Budget) caps it),
//! `max_columns`, `max_route_nodes` or `max_arcs` cuts the solve, the details say what was cut and
//! where, and the plans are the best incumbent found, or else every vehicle's current plan (the
//! status quo, always feasible).

pub mod arc;
pub mod set_packing;

use super::settings::{Number, Secs};
use super::{Budget, MatchOutcome, Matcher, Phases, Settings, MAX_COLUMNS};
use crate::model::{self, Instance, Stop, Termination};
use crate::routing::{check_plan, Holding, RouteCost};
use crate::Error;
use ridematch_solvers::lp::{ilp_backend, IlpStatus};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

pub use set_packing::{enumerate_columns, enumerate_columns_with, open_requests, Column, ColumnLimits, Enumeration};

/// The largest `max_route_nodes`: search nodes of the exhaustive pricing, summed over every column
/// (about 10^8 nodes a second, so 10^12 is hours of work).
pub const MAX_ROUTE_NODES: u64 = 1_000_000_000_000;

/// Which exact formulation the matcher solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Formulation {
    /// `formulation=set-packing` (default): Formulation A.
    SetPacking,
    /// `formulation=arc`: Formulation B, the compact three-index arc MILP.
    Arc,
}

/// The route functional whose total the second phase minimises (the first maximises pool requests
/// served).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// `objective=duration` (default): route duration, from the anchor time to the departure from the
    /// last stop, waiting and dwell included.
    Duration,
    /// `objective=drive`: drive time, the sum of the legs.
    Drive,
}

impl Objective {
    /// Both functionals, in a fixed order.
    pub const ALL: [Objective; 2] = [Objective::Duration, Objective::Drive];

    /// The routing cost of the same name.
    pub fn route_cost(self) -> RouteCost {
        match self {
            Objective::Duration => RouteCost::Duration,
            Objective::Drive => RouteCost::Drive,
        }
    }

    /// Its position in [`Objective::ALL`].
    pub fn index(self) -> usize {
        match self {
            Objective::Duration => 0,
            Objective::Drive => 1,
        }
    }

    /// Its description in the details.
    pub fn describe(self) -> &'static str {
        match self {
            Objective::Duration => "lexicographic: most pool requests served, then least total route duration",
            Objective::Drive => "lexicographic: most pool requests served, then least total drive time",
        }
    }
}

/// Settings of the exact solver (`--set key=value`; ranges checked when parsed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactConfig {
    /// `formulation = set-packing|arc` (default `set-packing`).
    pub formulation: Formulation,
    /// `objective = duration|drive` (default `duration`).
    pub objective: Objective,
    /// `time_limit_s = T|unlimited` (default unlimited, at most [`MAX_SECONDS`]): a wall-clock limit on
    /// the whole solve, column enumeration and routing included. Interactive use only: a result it cut
    /// depends on the machine.
    pub time_limit_s: Option<f64>,
    /// `max_columns = N` (1 to [`MAX_COLUMNS`], default 200,000): stop the enumeration after N columns.
    pub max_columns: usize,
    /// `max_route_nodes = N|unlimited` (1 to [`MAX_ROUTE_NODES`], default unlimited): stop the
    /// enumeration after N exhaustive-search nodes in all (a deterministic work limit).
    pub max_route_nodes: Option<u64>,
    /// `max_arcs = N` (1 to [`MAX_COLUMNS`], default 200,000): with `formulation=arc`, do not solve
    /// models with more arc variables.
    pub max_arcs: usize,
    /// `committed_reassignable = false|true` (default `false`; set packing only).
    pub committed_reassignable: bool,
}

impl Default for ExactConfig {
    fn default() -> Self {
        ExactConfig {
            formulation: Formulation::SetPacking,
            objective: Objective::Duration,
            time_limit_s: None,
            max_columns: 200_000,
            max_route_nodes: None,
            max_arcs: 200_000,
            committed_reassignable: false,
        }
    }
}

impl ExactConfig {
    /// Reads the settings documented on each field.
    ///
    /// # Errors
    /// As [`Settings::options`], or `committed_reassignable=true` with the arc formulation.
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        let o: ExactOptions = s.options()?;
        let d = ExactConfig::default();
        let formulation = o.formulation.unwrap_or(d.formulation);
        let committed_reassignable = o.committed_reassignable.unwrap_or(d.committed_reassignable);
        if committed_reassignable && formulation == Formulation::Arc {
            return Err(Error::invalid(
                "--set committed_reassignable",
                "only the set-packing formulation has the reassignable variant",
            ));
        }
        Ok(ExactConfig {
            formulation,
            objective: o.objective.unwrap_or(d.objective),
            time_limit_s: o.time_limit_s.map_or(d.time_limit_s, |t| t.0),
            max_columns: o.max_columns.map_or(d.max_columns, Number::get),
            max_route_nodes: o.max_route_nodes.map_or(d.max_route_nodes, |n| n.0),
            max_arcs: o.max_arcs.map_or(d.max_arcs, Number::get),
            committed_reassignable,
        })
    }

    /// The deadline of a solve started at `start`.
    pub(crate) fn deadline(&self, start: Instant) -> Option<Instant> {
        self.time_limit_s.map(|t| start + Duration::from_secs_f64(t))
    }
}

/// `max_route_nodes = 1..=MAX_ROUTE_NODES|unlimited` (`unlimited`: `None`).
struct RouteNodes(Option<u64>);

impl<'de> Deserialize<'de> for RouteNodes {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = String::deserialize(d)?;
        if v == "unlimited" {
            return Ok(RouteNodes(None));
        }
        Number::<1, MAX_ROUTE_NODES>::deserialize(serde::de::IntoDeserializer::<D::Error>::into_deserializer(v))
            .map(|n| RouteNodes(Some(n.0)))
    }
}

/// The exact solver's options as `--set` gives them (each documented on [`ExactConfig`]'s field of
/// that name); an unknown key is refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExactOptions {
    formulation: Option<Formulation>,
    objective: Option<Objective>,
    time_limit_s: Option<Secs>,
    max_columns: Option<Number<1, { MAX_COLUMNS as u64 }>>,
    max_route_nodes: Option<RouteNodes>,
    max_arcs: Option<Number<1, { MAX_COLUMNS as u64 }>>,
    committed_reassignable: Option<bool>,
}

/// How an exact solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExactStatus {
    /// The lexicographic optimum, proven (MIP gap 0).
    Optimal,
    /// A limit stopped the solve after an incumbent was found: feasible, not proven optimal.
    Feasible,
    /// No incumbent (a limit stopped the solve first, or the ILP backend failed): every vehicle keeps
    /// its current plan.
    StatusQuo,
}

/// What stopped a solve early.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Limit {
    /// `time_limit_s`.
    TimeLimit,
    /// `max_columns`.
    MaxColumns,
    /// `max_route_nodes`.
    MaxRouteNodes,
    /// `max_arcs`.
    MaxArcs,
    /// The ILP backend returned an error (its message is in [`Cut::message`]).
    BackendError,
}

/// The stage a limit cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    /// Column enumeration (set packing) or model building (arc).
    Enumeration,
    /// The first ILP phase: most pool requests served.
    ServedPhase,
    /// The second ILP phase: least total of the functional at the served optimum.
    CostPhase,
}

/// A limit that cut a solve, and where.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cut {
    /// Which limit.
    pub limit: Limit,
    /// Where it struck.
    pub stage: Stage,
    /// The backend's message, for [`Limit::BackendError`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

impl Cut {
    /// `limit` at `stage`, without a message.
    pub fn new(limit: Limit, stage: Stage) -> Self {
        Cut { limit, stage, message: None }
    }
}

/// The exact solver's details, written into the solution under `exact`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactDetails {
    /// Its settings.
    pub config: ExactConfig,
    /// The per-call [`Budget`]'s wall-clock limit, when there was one (it caps `time_limit_s`; a cut
    /// it caused is a `time-limit` cut).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget_wall_clock_s: Option<f64>,
    /// How it ended.
    pub status: ExactStatus,
    /// `status == optimal`.
    pub proven_optimal: bool,
    /// What cut the solve, if anything.
    pub cut: Option<Cut>,
    /// The proven maximum of pool requests served, when the first phase was proven.
    pub served_optimum: Option<usize>,
    /// The total of the functional over the plans returned.
    pub objective_value_s: i64,
    /// The objective in words.
    pub objective: String,
    /// Set packing: columns enumerated.
    pub columns: Option<usize>,
    /// Set packing: exhaustive-search nodes expanded while pricing them.
    pub route_nodes: Option<u64>,
    /// Arc MILP: binary variables.
    pub binaries: Option<usize>,
    /// Arc MILP: constraints (before the second phase's row).
    pub rows: Option<usize>,
    /// The ILP backend.
    pub backend: String,
    /// The relative MIP gap asked of the backend (always 0).
    pub mip_gap_requested: f64,
}

/// What an exact formulation returns to the matcher.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Solved {
    pub plans: Vec<Vec<Stop>>,
    pub status: ExactStatus,
    pub cut: Option<Cut>,
    pub served_optimum: Option<usize>,
}

/// The status of an ILP that ended with `status`, and the limit it hit (time only: microlp and HiGHS
/// are given no other limit).
pub(crate) fn ilp_cut(status: IlpStatus, stage: Stage) -> Option<Cut> {
    match status {
        IlpStatus::Optimal => None,
        _ => Some(Cut::new(Limit::TimeLimit, stage)),
    }
}

/// The time left before `deadline`: `Err` (a cut at `stage`) when none is.
pub(crate) fn time_left(deadline: Option<Instant>, stage: Stage) -> Result<Option<f64>, Cut> {
    match deadline {
        None => Ok(None),
        Some(d) => {
            let left = d.saturating_duration_since(Instant::now()).as_secs_f64();
            if left > 0.0 {
                Ok(Some(left))
            } else {
                Err(Cut::new(Limit::TimeLimit, stage))
            }
        }
    }
}

/// Every vehicle's current plan: the fallback when no incumbent was found.
pub(crate) fn status_quo(inst: &Instance, cut: Cut) -> Solved {
    let plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
    Solved { plans, status: ExactStatus::StatusQuo, cut: Some(cut), served_optimum: None }
}

/// The total of `objective` over `plans`, each recomputed by the schedule checker (an infeasible plan
/// counts 0 here; [`super::solve`] rejects it).
pub fn total(inst: &Instance, plans: &[Vec<Stop>], holding: Holding, objective: Objective) -> i64 {
    inst.vehicles()
        .iter()
        .zip(plans)
        .map(|(v, p)| {
            check_plan(inst, v.id, p, holding).map_or(0, |s| match objective {
                Objective::Duration => s.route_duration,
                Objective::Drive => s.drive_time,
            })
        })
        .sum()
}

/// How a solve that ended with `status` and `cut` terminated: proven optimal, or cut by the limit. A
/// `time-limit` cut is the per-call budget's when the budget was the smaller of it and `own_time_limit_s`.
fn termination(status: ExactStatus, cut: Option<&Cut>, budget: &Budget, own_time_limit_s: Option<f64>) -> Termination {
    if status == ExactStatus::Optimal {
        return Termination::ProvenOptimal;
    }
    let limit = match cut.map(|c| c.limit) {
        Some(Limit::TimeLimit) => match (budget.seconds(), own_time_limit_s) {
            (Some(b), Some(o)) if b < o => model::Limit::WallClockBudget,
            (Some(_), None) => model::Limit::WallClockBudget,
            _ => model::Limit::TimeLimit,
        },
        Some(Limit::MaxColumns | Limit::MaxArcs) => model::Limit::ColumnCap,
        Some(Limit::MaxRouteNodes) => model::Limit::RouteNodeCap,
        // Not proven without a recorded limit: the backend gave no proof.
        Some(Limit::BackendError) | None => model::Limit::Backend,
    };
    Termination::cut([limit])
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

    /// The budget's wall-clock limit caps `time_limit_s` (the smaller wins, for the whole solve).
    fn run(&self, inst: &Instance, budget: &Budget) -> Result<MatchOutcome, Error> {
        let mut phases = Phases::default();
        let cfg = &ExactConfig { time_limit_s: budget.cap(self.config.time_limit_s), ..self.config };
        let (solved, columns, route_nodes, binaries, rows) = match cfg.formulation {
            Formulation::SetPacking => {
                let (mut all, e) = set_packing::solve(inst, cfg, &[cfg.objective], &mut phases);
                (all.remove(0), Some(e.0), Some(e.1), None, None)
            }
            Formulation::Arc => {
                let (s, size) = arc::run(inst, cfg, &mut phases)?;
                (s, None, None, size.map(|z| z.0), size.map(|z| z.1))
            }
        };
        let holding = if cfg.committed_reassignable { Holding::Reassignable } else { Holding::Own };
        let objective_value = total(inst, &solved.plans, holding, cfg.objective);
        let termination = termination(solved.status, solved.cut.as_ref(), budget, self.config.time_limit_s);
        let details = ExactDetails {
            config: self.config,
            budget_wall_clock_s: budget.seconds(),
            status: solved.status,
            proven_optimal: solved.status == ExactStatus::Optimal,
            cut: solved.cut,
            served_optimum: solved.served_optimum,
            objective_value_s: objective_value,
            objective: cfg.objective.describe().into(),
            columns,
            route_nodes,
            binaries,
            rows,
            backend: ilp_backend().into(),
            mip_gap_requested: 0.0,
        };
        let value =
            serde_json::to_value(&details).map_err(|e| Error::internal("--algo exact", format!("details: {e}")))?;
        let mut out = BTreeMap::new();
        out.insert("exact".to_string(), value);
        Ok(MatchOutcome {
            plans: solved.plans,
            holding,
            timing: phases.timing(),
            termination,
            details: out,
            rebalancing: Vec::new(),
        })
    }
}
