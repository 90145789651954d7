//! Requests, vehicles and stops as the paper defines them (docs/model.md).

use crate::ids::{NodeId, RequestId, VehicleId};
use crate::units::Seconds;
use serde::{Deserialize, Serialize};

/// A ride request `r`: `pax` riders from `O_r` to `D_r`.
///
/// Time windows follow the paper: earliest departure `e_r` (= the request time `t_r`), latest departure
/// `q_r` and latest arrival `l_r`. The direct time `H_r = tt(O_r, D_r)` and the flexibility
/// `f_r = l_r − e_r − H_r` depend on the network (or on `direct_s`, when frozen); a validated
/// [`Instance`](super::Instance) holds them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// Dense id: equal to the request's position in the instance.
    pub id: RequestId,
    /// Origin node `O_r`.
    pub origin: NodeId,
    /// Destination node `D_r`.
    pub destination: NodeId,
    /// When the request was revealed, `t_r`.
    pub request_time: Seconds,
    /// Earliest departure `e_r` (the paper sets it to `t_r`); a vehicle may wait at the pickup until then.
    pub earliest_departure: Seconds,
    /// Latest departure `q_r` (constraint z1).
    pub latest_departure: Seconds,
    /// Latest arrival `l_r` (constraint z2).
    pub latest_arrival: Seconds,
    /// Party size (default 1).
    #[serde(default = "one")]
    pub pax: u32,
    /// The direct time `H_r` frozen when the request was revealed (the simulator sets it, so that later
    /// congestion never moves the request's windows' meaning or its passenger delay). `None` (the
    /// default, and absent from the file): `H_r` is the instance's `tt(O_r, D_r)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direct_s: Option<Seconds>,
}

fn one() -> u32 {
    1
}

/// Whether a stop picks a request up or drops it off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StopKind {
    /// At the request's origin.
    Pickup,
    /// At the request's destination.
    Dropoff,
}

/// One stop of a plan. Its node follows from the request and the kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// The request served at this stop.
    pub request: RequestId,
    /// Pickup or drop-off.
    pub kind: StopKind,
}

impl Stop {
    /// The pickup stop of `r`.
    pub fn pickup(r: RequestId) -> Self {
        Stop { request: r, kind: StopKind::Pickup }
    }
    /// The drop-off stop of `r`.
    pub fn dropoff(r: RequestId) -> Self {
        Stop { request: r, kind: StopKind::Dropoff }
    }
}

/// A shared vehicle `v` and its state at the update time.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Dense id: equal to the vehicle's position in the instance.
    pub id: VehicleId,
    /// Seats, `cap_v` (at least 1).
    pub capacity: u32,
    /// The first node where the plan can change: an idle vehicle's node, or the end node of the link a
    /// moving vehicle is on.
    pub anchor: NodeId,
    /// When the vehicle is at `anchor` (at or after the instance's `now`).
    pub anchor_time: Seconds,
    /// Requests picked up and not yet dropped off; always stay with this vehicle.
    #[serde(default)]
    pub onboard: Vec<RequestId>,
    /// Requests assigned earlier and not yet picked up.
    #[serde(default)]
    pub assigned: Vec<RequestId>,
    /// The current plan: the drop-off of every onboard request and the pickup and drop-off of every
    /// assigned request, in order.
    #[serde(default)]
    pub plan: Vec<Stop>,
}
