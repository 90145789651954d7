//! The shared fleet: each vehicle's riders, plan and what it is doing, and its anchor for a batch
//! (docs/simulation.md, "Vehicles"). Movement itself belongs to the traffic model; this module decides where to go.

use crate::ids::NodeId;
use crate::model::StopKind;
use crate::sim::ids::{LinkId, RequestKey};
use crate::sim::traffic::{AgentId, Millis, Position, MS};
use crate::units::Seconds;

/// What a vehicle is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// Standing at its node with nothing to do.
    Idle,
    /// Driving to `target` (its next stop's node, or a rebalancing target when the plan is empty).
    Driving {
        /// The node it drives to.
        target: NodeId,
    },
    /// At a pickup's node before the request's earliest departure, until the given time.
    Waiting {
        /// When it may serve the stop.
        until: Millis,
    },
    /// Dwelling after a stop, until the given time.
    Dwelling {
        /// When the dwell ends.
        until: Millis,
    },
}

/// One shared vehicle.
#[derive(Clone, Debug)]
pub struct FleetVehicle {
    /// Its agent in the traffic model.
    pub agent: AgentId,
    /// Seats.
    pub capacity: u32,
    /// The node it last stood at or is heading through (its position when not on a link).
    pub node: NodeId,
    /// Riders on board, in pickup order.
    pub onboard: Vec<RequestKey>,
    /// Requests assigned and not yet picked up.
    pub assigned: Vec<RequestKey>,
    /// The remaining plan `(request, stop kind)`.
    pub plan: Vec<(RequestKey, StopKind)>,
    /// What it is doing.
    pub activity: Activity,
    /// Bumped whenever a pending timer of the vehicle becomes stale.
    pub generation: u64,
}

/// Whole seconds at or after `ms`.
pub fn ceil_s(ms: Millis) -> Seconds {
    (ms + MS - 1).div_euclid(MS)
}

impl FleetVehicle {
    /// A vehicle standing idle at `node`.
    pub fn new(agent: AgentId, capacity: u32, node: NodeId) -> Self {
        FleetVehicle {
            agent,
            capacity,
            node,
            onboard: Vec::new(),
            assigned: Vec::new(),
            plan: Vec::new(),
            activity: Activity::Idle,
            generation: 0,
        }
    }

    /// Whether it carries or holds no request.
    pub fn is_empty(&self) -> bool {
        self.onboard.is_empty() && self.assigned.is_empty()
    }

    /// The anchor at `now_ms` given its traffic position: the node where its plan continues and when it
    /// is there (docs/simulation.md, "Vehicles"). On a link: the link's end, when it is expected to
    /// leave the link; at a node: there, now, or at the end of its dwell.
    pub fn anchor(&self, position: Position, link_end: impl Fn(LinkId) -> NodeId, now_ms: Millis) -> (NodeId, Seconds) {
        let now_s = ceil_s(now_ms);
        match (self.activity, position) {
            (Activity::Dwelling { until }, _) => (self.node, ceil_s(until).max(now_s)),
            (_, Position::OnLink { link, earliest_exit, .. }) => (link_end(link), ceil_s(earliest_exit).max(now_s)),
            (_, Position::Departing { node, .. }) | (_, Position::AtNode(node)) => (node, now_s),
        }
    }
}
