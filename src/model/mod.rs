//! The ride-matching model (SPEC §1): ids, units, requests, vehicles, stops, batch instances and
//! solutions. An [`Instance`] is validated once when built and immutable afterwards.

mod ids;
mod instance;
mod request;
mod solution;
mod units;

pub use ids::{NodeId, RequestId, VehicleId};
pub use instance::{Instance, InstanceFile, INSTANCE_FORMAT, INSTANCE_VERSION};
pub use request::{Request, Stop, StopKind, Vehicle};
pub use solution::{Solution, SolutionStop, SolutionVehicle, Timing, SOLUTION_FORMAT, SOLUTION_VERSION};
pub use units::{round_to_i64, Metres, Seconds, MAX_ABS_TIME};
