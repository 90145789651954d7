//! Solutions as written by `ridematch solve` and read by `ridematch check` (docs/formats.md).

use super::request::StopKind;
use crate::ids::{NodeId, RequestId, VehicleId};
use crate::units::Seconds;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` tag of a solution file.
pub const SOLUTION_FORMAT: &str = "ridematch-solution";
/// The solution file version this build reads and writes (2: the top-level `termination`, which
/// version 1 lacked).
pub const SOLUTION_VERSION: u32 = 2;

/// A batch solution: every vehicle's remaining stops with their times, and the totals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solution {
    /// Always [`SOLUTION_FORMAT`].
    pub format: String,
    /// Always [`SOLUTION_VERSION`].
    pub version: u32,
    /// The algorithm that produced it, e.g. `gmomatch`.
    pub algorithm: String,
    /// Whether assigned, not yet picked-up requests may have moved between vehicles (Alonso-Mora).
    #[serde(default)]
    pub assigned_reassignable: bool,
    /// Pool requests served, in id order.
    pub served: Vec<RequestId>,
    /// Pool requests not served, in id order.
    pub unserved: Vec<RequestId>,
    /// `served.len()`.
    pub served_count: usize,
    /// Σ over vehicles of the route duration (anchor time to the end of the last stop), in seconds.
    pub total_route_duration_s: Seconds,
    /// Every vehicle with a non-empty plan (a vehicle left out has an empty plan).
    pub vehicles: Vec<SolutionVehicle>,
    /// Wall-clock times of the solve.
    #[serde(default)]
    pub timing: Timing,
    /// The independent checker's verdict when the solution was written.
    #[serde(default)]
    pub verified: bool,
    /// How the matcher's run ended: complete, proven optimal, or cut by which limits.
    pub termination: Termination,
    /// Algorithm-specific detail (iterations, merges, statuses), for diagnostics only; not checked.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub details: BTreeMap<String, serde_json::Value>,
}

/// How a matcher's run on a batch ended, in the solution file as
/// `{"status": "complete"}`, `{"status": "proven-optimal"}` or
/// `{"status": "cut", "limits": ["node-limit", ...]}`.
///
/// ```
/// use ridematch::model::{Limit, Termination};
///
/// let t = Termination::cut([Limit::TimeLimit, Limit::NodeLimit, Limit::TimeLimit]);
/// assert_eq!(t, Termination::Cut { limits: vec![Limit::TimeLimit, Limit::NodeLimit] });
/// assert!(t.is_cut() && t.is_wall_clock());
/// assert_eq!(Termination::cut([]), Termination::Complete);
/// assert_eq!(serde_json::to_string(&t).unwrap(), r#"{"status":"cut","limits":["time-limit","node-limit"]}"#);
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Termination {
    /// The algorithm ran to its end (a heuristic: no optimality claim, no limit reached).
    Complete,
    /// The selection is proven optimal for the matcher's problem (the exact solver's MIP gap 0).
    ProvenOptimal,
    /// A limit stopped part of the run: the result is the best found, feasible. `limits` is not empty,
    /// each limit once, in a fixed order.
    Cut {
        /// Which limits cut.
        limits: Vec<Limit>,
    },
}

/// A limit that can cut a matcher's run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Limit {
    /// The caller's per-call wall-clock budget (`ridematch::matching::Budget`). Wall clock.
    WallClockBudget,
    /// A matcher's own wall-clock time limit (the exact solver's `time_limit_s`, Alonso-Mora's
    /// `ilp_time_limit_s`). Wall clock.
    TimeLimit,
    /// A per-vehicle wall-clock budget (Alonso-Mora's `rtv_time_budget_s`). Wall clock.
    TimeBudget,
    /// A cap on branch-and-bound nodes (Alonso-Mora's `ilp_node_limit`).
    NodeLimit,
    /// A cap on the columns given to the ILP backend (Alonso-Mora's `ilp_max_columns`) or enumerated
    /// (the exact solver's `max_columns`, `max_arcs`).
    ColumnCap,
    /// A cap on the trips per vehicle (Alonso-Mora's `max_trips_per_vehicle`).
    TripCap,
    /// A cap on route-search nodes (the exact solver's `max_route_nodes`).
    RouteNodeCap,
    /// A cap on main iterations (GMOMatch's `max_iterations`) reached with requests left.
    IterationCap,
    /// The ILP backend stopped without a proof or failed: the best selection found is kept.
    Backend,
}

impl Limit {
    /// Whether the limit is wall-clock time: a run it cut may not be reproducible.
    pub fn is_wall_clock(self) -> bool {
        matches!(self, Limit::WallClockBudget | Limit::TimeLimit | Limit::TimeBudget)
    }
}

impl Termination {
    /// A cut by `limits` (sorted, each once); [`Termination::Complete`] when there is none.
    pub fn cut(limits: impl IntoIterator<Item = Limit>) -> Self {
        let set: std::collections::BTreeSet<Limit> = limits.into_iter().collect();
        if set.is_empty() {
            Termination::Complete
        } else {
            Termination::Cut { limits: set.into_iter().collect() }
        }
    }

    /// Whether a limit cut the run.
    pub fn is_cut(&self) -> bool {
        matches!(self, Termination::Cut { .. })
    }

    /// Whether a wall-clock limit cut the run (then it may not be reproducible).
    pub fn is_wall_clock(&self) -> bool {
        self.limits().iter().any(|l| l.is_wall_clock())
    }

    /// The limits that cut the run (empty unless [`Termination::Cut`]).
    pub fn limits(&self) -> &[Limit] {
        match self {
            Termination::Cut { limits } => limits,
            Termination::Complete | Termination::ProvenOptimal => &[],
        }
    }
}

/// One vehicle's plan in a solution.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolutionVehicle {
    /// The vehicle.
    pub id: VehicleId,
    /// Every remaining stop, in order.
    pub stops: Vec<SolutionStop>,
}

/// One stop with its node and service time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolutionStop {
    /// The request.
    pub request: RequestId,
    /// Pickup or drop-off.
    pub kind: StopKind,
    /// Where: the request's origin or destination.
    pub node: NodeId,
    /// Service time in seconds.
    pub time: Seconds,
}

/// Wall-clock seconds, split as the paper's Fig. 10h.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Cost calculation: building the graphs and PathCost.
    pub cost_s: f64,
    /// Solution: the assignment and matching solves.
    pub solution_s: f64,
    /// Everything.
    pub total_s: f64,
}
