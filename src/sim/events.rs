//! The event log of a simulation run: everything that happened, in the order it happened. Every
//! indicator is computed from it ([`crate::sim::indicators`]), so a saved log (`events.jsonl`, one event
//! per line) gives back the same summary.
//!
//! Times are simulated milliseconds (`*_ms`) where movement sets them, whole seconds (`t`) where an
//! update does.

use crate::model::StopKind;
use crate::sim::scenario::Scenario;
use crate::sim::traffic::TrafficMode;
use crate::units::Seconds;
use serde::{Deserialize, Serialize};

/// Wall-clock seconds of a run, split by where they went. Observation only: no result depends on it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallTime {
    /// Moving vehicles (the traffic model).
    pub traffic_s: f64,
    /// The routing agent's estimates and the oracle rebuilt from them.
    pub oracle_s: f64,
    /// Building the batches and matching (the matcher's cost and solution times included).
    pub matching_s: f64,
    /// The whole run.
    pub total_s: f64,
}

/// What a run's request CSV held (`demand.requests_csv`): the file's rows and how many the import
/// dropped or reordered ([`crate::network::requests_csv`]), kept, and in the loading window.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CsvDemand {
    /// The file, as the scenario names it (resolved against the scenario's folder).
    pub file: String,
    /// Data rows in the file.
    pub rows: usize,
    /// Rows dropped: a point farther than `demand.snap_margin_m` from every node.
    pub outside: usize,
    /// Rows dropped: origin and destination on one node.
    pub same_node: usize,
    /// Kept rows that came earlier in time than the kept row before them (sorted).
    pub out_of_order: usize,
    /// Rows kept.
    pub kept: usize,
    /// Kept rows in the loading window: the run's shared requests.
    pub in_window: usize,
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every request served or expired, every shared vehicle empty, every private vehicle arrived.
    Finished,
    /// The cap on simulated time after the last reveal was reached first.
    TimeCap,
}

/// What happened to a matcher call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpdateStatus {
    /// No open request: the matcher was not called.
    #[default]
    Idle,
    /// The matcher ran to the end.
    Ok,
    /// The matcher ran but a limit cut it (its own status says which).
    Cut,
    /// The matcher could not run (a solver failure, or it refused the batch): every vehicle kept its
    /// plan.
    SolverFailure,
}

/// One thing that happened.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case", deny_unknown_fields)]
pub enum Event {
    /// The run starts: what it runs.
    Start {
        /// The scenario as read (with `--set` and `--algo` applied).
        scenario: Box<Scenario>,
        /// The seed.
        seed: u64,
        /// The toolkit's version.
        version: String,
        /// The ILP backend compiled in.
        backend: String,
        /// The matcher's name.
        algorithm: String,
        /// The fleet's size.
        fleet: usize,
        /// The traffic mode.
        traffic: TrafficMode,
        /// Trips drawn: shared requests.
        shared_trips: usize,
        /// Trips drawn: private background vehicles (0 when background traffic is off).
        private_trips: usize,
        /// What the request CSV held, with `demand.requests_csv`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        requests_csv: Option<CsvDemand>,
    },
    /// A shared vehicle is placed.
    Place {
        /// The vehicle.
        vehicle: u32,
        /// Its node.
        node: u32,
    },
    /// A shared request is revealed, its windows set and its direct time frozen.
    Reveal {
        /// Request time `t_r = e_r`, seconds.
        t: Seconds,
        /// The request.
        request: u32,
        /// Origin node.
        origin: u32,
        /// Destination node.
        destination: u32,
        /// Passengers.
        pax: u32,
        /// `H_r`, frozen at reveal.
        direct_s: Seconds,
        /// `q_r`.
        latest_departure: Seconds,
        /// `l_r`.
        latest_arrival: Seconds,
    },
    /// An open request expires (first update with `t_k > q_r`).
    Expire {
        /// The update time.
        t: Seconds,
        /// The request.
        request: u32,
    },
    /// A request is assigned to a vehicle (again, with a new vehicle, when a matcher reassigns).
    Assign {
        /// The update time.
        t: Seconds,
        /// The request.
        request: u32,
        /// The vehicle.
        vehicle: u32,
    },
    /// A committed window was widened before a batch because the plan can no longer meet it.
    Widen {
        /// The update time.
        t: Seconds,
        /// The request.
        request: u32,
        /// Which window.
        kind: StopKind,
        /// How far the plan now is beyond the window, seconds.
        late_s: Seconds,
    },
    /// An idle vehicle is sent to a rebalancing target.
    Rebalance {
        /// The update time.
        t: Seconds,
        /// The vehicle.
        vehicle: u32,
        /// The target node.
        node: u32,
    },
    /// A rider is picked up.
    Pickup {
        /// When.
        t_ms: i64,
        /// The request.
        request: u32,
        /// The vehicle.
        vehicle: u32,
        /// The shortest-path time origin → destination under the estimates in force now.
        direct_now_s: Seconds,
    },
    /// A rider is dropped off.
    Dropoff {
        /// When.
        t_ms: i64,
        /// The request.
        request: u32,
        /// The vehicle.
        vehicle: u32,
    },
    /// A private vehicle departs.
    Depart {
        /// When.
        t_ms: i64,
        /// The trip.
        trip: u32,
    },
    /// A private vehicle arrives.
    Arrive {
        /// When.
        t_ms: i64,
        /// The trip.
        trip: u32,
    },
    /// A vehicle left a link (or, at the end of a run, stood on it: `partial`).
    Link {
        /// Exit time (the run's end for a partial traversal).
        t_ms: i64,
        /// Entry time.
        entered_ms: i64,
        /// The link (network order).
        link: u32,
        /// The shared vehicle, if it was one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        vehicle: Option<u32>,
        /// The private trip, if it was one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        trip: Option<u32>,
        /// Metres driven on it (the link's length, or the share of it covered for a partial traversal).
        metres: f64,
        /// A gridlock move (it entered a full link).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        forced: bool,
        /// The vehicle still stood on the link when the run ended (`t_ms` is the end, not an exit).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        partial: bool,
    },
    /// The matcher could not run on this update's batch (the update's status is `solver_failure`).
    MatcherFailure {
        /// The update time.
        t: Seconds,
        /// What it said.
        message: String,
    },
    /// An update: the batch and the matcher's call.
    Update {
        /// `t_k`.
        t: Seconds,
        /// Open requests in the batch (the pool).
        open: usize,
        /// Requests revealed since the previous update.
        new: usize,
        /// Requests assigned at this update (reassignments included).
        assigned: usize,
        /// Requests expired at this update.
        expired: usize,
        /// The matcher's cost-calculation time, wall-clock seconds.
        cost_s: f64,
        /// The matcher's solution time, wall-clock seconds.
        solution_s: f64,
        /// What happened to the call.
        status: UpdateStatus,
    },
    /// The run ends.
    End {
        /// When (the last update).
        t_ms: i64,
        /// Why.
        reason: EndReason,
        /// Gridlock moves of the queue model.
        gridlock_moves: u64,
        /// Updates run.
        updates: usize,
        /// The wall-clock split.
        wall: WallTime,
    },
}
