//! The simulator's keys: links, traffic agents, shared vehicles and shared requests, each its own
//! `Copy` type so that one cannot stand for another. Nodes are [`crate::ids::NodeId`]. The event log
//! writes them as plain numbers.

use crate::ids::dense_id;

dense_id!(
    /// A link of the road network, by its position in the network's link order.
    LinkId,
    "link"
);
dense_id!(
    /// A vehicle known to the traffic model (shared or private), numbered from 0 in the order added.
    AgentId,
    "agent"
);
dense_id!(
    /// A shared vehicle of the simulated fleet, numbered from 0 in placement order.
    VehicleKey,
    "vehicle"
);
dense_id!(
    /// A shared request of the simulation: the id of its trip.
    RequestKey,
    "request"
);

impl LinkId {
    /// The link at `index` of the network's link order.
    #[inline]
    pub fn of(index: usize) -> Self {
        LinkId(index as u32)
    }
}
