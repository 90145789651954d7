//! The event log of a simulation run: everything that happened, in the order it happened. Every
//! indicator is computed from it ([`crate::sim::indicators`]), so a saved log (`events.jsonl`, one event
//! per line) gives back the same summary.
//!
//! Every event time is `t_ms`, simulated milliseconds after midnight (an update's events carry the
//! update's time `t_k`, a whole second, in milliseconds too). A saved log is checked by
//! [`crate::sim::replay`] before anything is computed from it.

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

/// What a run logged, counted by the simulator into its `end` event; the replay counts the log again
/// and refuses a log whose counts differ (a line lost, doubled or edited).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndCounts {
    /// `reveal` events: shared requests revealed.
    pub revealed: usize,
    /// `assign` events (reassignments included).
    pub assigned: usize,
    /// `expire` events.
    pub expired: usize,
    /// `pickup` events.
    pub picked_up: usize,
    /// `dropoff` events: requests served.
    pub served: usize,
    /// `depart` events: private trips that departed.
    pub departed: usize,
    /// `arrive` events: private trips that arrived.
    pub arrived: usize,
    /// `link` events (partial traversals included).
    pub links: usize,
    /// `widen` events.
    pub widenings: usize,
    /// `rebalance` events.
    pub rebalances: usize,
    /// `matcher_failure` events (= updates with status `solver_failure`).
    pub matcher_failures: usize,
    /// Updates with status `cut`.
    pub updates_cut: usize,
}

impl EndCounts {
    /// The counts of `events`.
    pub fn of(events: &[Event]) -> Self {
        let mut c = EndCounts::default();
        for e in events {
            match e {
                Event::Reveal { .. } => c.revealed += 1,
                Event::Assign { .. } => c.assigned += 1,
                Event::Expire { .. } => c.expired += 1,
                Event::Pickup { .. } => c.picked_up += 1,
                Event::Dropoff { .. } => c.served += 1,
                Event::Depart { .. } => c.departed += 1,
                Event::Arrive { .. } => c.arrived += 1,
                Event::Link { .. } => c.links += 1,
                Event::Widen { .. } => c.widenings += 1,
                Event::Rebalance { .. } => c.rebalances += 1,
                Event::MatcherFailure { .. } => c.matcher_failures += 1,
                Event::Update { status: UpdateStatus::Cut, .. } => c.updates_cut += 1,
                Event::Start { .. } | Event::Place { .. } | Event::Update { .. } | Event::End { .. } => {}
            }
        }
        c
    }
}

/// Sums of the values in a log that the indicators use and no other event confirms, summed in log
/// order (floats: the replay sums the same values in the same order and compares the bits).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndTotals {
    /// Σ of the updates' `cost_s`.
    pub cost_s: f64,
    /// Σ of the updates' `solution_s`.
    pub solution_s: f64,
    /// Σ of the link events' `metres`.
    pub metres: f64,
    /// Σ of the link events' `t_ms − entered_ms`.
    pub moving_ms: i64,
    /// Σ of the pickups' `direct_now_s`.
    pub direct_now_s: i64,
    /// Σ over arrived private trips of arrival − departure, milliseconds.
    pub private_ms: i64,
}

impl EndTotals {
    /// The totals of `events`.
    pub fn of(events: &[Event]) -> Self {
        let mut t = EndTotals::default();
        let mut departed = std::collections::BTreeMap::new();
        for e in events {
            match *e {
                Event::Update { cost_s, solution_s, .. } => {
                    t.cost_s += cost_s;
                    t.solution_s += solution_s;
                }
                Event::Link { t_ms, entered_ms, metres, .. } => {
                    t.metres += metres;
                    t.moving_ms = t.moving_ms.saturating_add(t_ms.saturating_sub(entered_ms));
                }
                Event::Pickup { direct_now_s, .. } => t.direct_now_s = t.direct_now_s.saturating_add(direct_now_s),
                Event::Depart { t_ms, trip } => {
                    departed.insert(trip, t_ms);
                }
                Event::Arrive { t_ms, trip } => {
                    let d = departed.get(&trip).copied().unwrap_or(t_ms);
                    t.private_ms = t.private_ms.saturating_add(t_ms.saturating_sub(d));
                }
                _ => {}
            }
        }
        t
    }

    /// Whether `self` and `other` are the same sums, bit for bit.
    pub fn same(&self, other: &Self) -> bool {
        let bits = |t: &Self| {
            (t.cost_s.to_bits(), t.solution_s.to_bits(), t.metres.to_bits(), t.moving_ms, t.direct_now_s, t.private_ms)
        };
        bits(self) == bits(other)
    }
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
        /// Request time `t_r = e_r`, milliseconds (a whole second).
        t_ms: i64,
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
        /// The update time `t_k`, milliseconds.
        t_ms: i64,
        /// The request.
        request: u32,
    },
    /// A request is assigned to a vehicle (again, with a new vehicle, when a matcher reassigns).
    Assign {
        /// The update time `t_k`, milliseconds.
        t_ms: i64,
        /// The request.
        request: u32,
        /// The vehicle.
        vehicle: u32,
    },
    /// A committed window was widened before a batch because the plan can no longer meet it.
    Widen {
        /// The update time `t_k`, milliseconds.
        t_ms: i64,
        /// The request.
        request: u32,
        /// Which window.
        kind: StopKind,
        /// How far the plan now is beyond the window, seconds.
        late_s: Seconds,
    },
    /// An idle vehicle is sent to a rebalancing target.
    Rebalance {
        /// The update time `t_k`, milliseconds.
        t_ms: i64,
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
        /// The update time `t_k`, milliseconds.
        t_ms: i64,
        /// What it said.
        message: String,
    },
    /// An update: the batch and the matcher's call.
    Update {
        /// `t_k`, milliseconds.
        t_ms: i64,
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
        /// How many events of each kind the run logged, for the replay to cross-check.
        counts: EndCounts,
        /// Sums over the log of the values no other event confirms, for the replay to cross-check.
        totals: EndTotals,
        /// The wall-clock split.
        wall: WallTime,
    },
}
