//! The ride-matching model (docs/model.md): ids, units, requests, vehicles, stops, batch instances and
//! solutions. An [`Instance`] is validated once when built and immutable afterwards.

mod instance;
mod request;
mod solution;

pub use crate::ids::{NodeId, RequestId, VehicleId};
pub use crate::units::{round_to_i64, Metres, Seconds, MAX_ABS_TIME};
pub use instance::{
    Instance, InstanceFile, INSTANCE_FORMAT, INSTANCE_VERSION, INSTANCE_VERSION_FREE_FLOW, MAX_LINK_TIME_S,
};
pub use request::{Request, Stop, StopKind, Vehicle};
pub use solution::{
    Limit, Solution, SolutionStop, SolutionVehicle, Termination, Timing, SOLUTION_FORMAT, SOLUTION_VERSION,
};
