//! The simulator's keys: links, traffic agents, shared vehicles and shared requests, each its own
//! `Copy` type so that one cannot stand for another. Nodes are [`crate::ids::NodeId`]. The event log
//! writes them as plain numbers.

use std::fmt;

macro_rules! sim_key {
    ($(#[$doc:meta])* $name:ident, $label:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub u32);

        impl $name {
            /// The key as an index (its position in the simulator's or the network's list).
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($label, " {}"), self.0)
            }
        }
    };
}

sim_key!(
    /// A link of the road network, by its position in the network's link order.
    LinkId,
    "link"
);
sim_key!(
    /// A vehicle known to the traffic model (shared or private), numbered from 0 in the order added.
    AgentId,
    "agent"
);
sim_key!(
    /// A shared vehicle of the simulated fleet, numbered from 0 in placement order.
    VehicleKey,
    "vehicle"
);
sim_key!(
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
