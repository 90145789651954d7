//! Solutions as written by `ridematch solve` and read by `ridematch check` (SPEC §8).

use super::request::StopKind;
use crate::ids::{NodeId, RequestId, VehicleId};
use crate::units::Seconds;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` tag of a solution file.
pub const SOLUTION_FORMAT: &str = "ridematch-solution";
/// The solution file version this build reads and writes.
pub const SOLUTION_VERSION: u32 = 1;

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
    /// Algorithm-specific detail (iterations, merges, statuses); not checked.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub details: BTreeMap<String, serde_json::Value>,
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
