//! The rolling-horizon simulation (paper §3.1, §4): requests revealed over time, a fleet matched every
//! `Δ` seconds, vehicles and private traffic moving on a congested network.
//!
//! Built in steps; what exists so far:
//! - [`demand`]: OD slices to a seeded stream of trips (Poisson per cell and slice, a shared share).
//! - [`traffic`]: vehicles moving link by link under the `queue`, `bpr` or `off` link model, with the
//!   routing agent's link-time estimates, behind the [`TrafficModel`] trait (bring your own:
//!   [`simulate_with`], docs/simulation.md).
//! - [`ids`]: the simulator's keys (links, agents, vehicles, requests).

pub mod demand;
pub mod events;
pub mod fleet;
pub mod ids;
pub mod indicators;
pub mod replay;
pub mod run;
pub mod scenario;
pub mod toml_file;
pub mod traffic;

pub use demand::Trip;
pub use events::Event;
pub use ids::{AgentId, LinkId, RequestKey, VehicleKey};
pub use indicators::{tables, Summary, Tables};
pub use run::{scenario_demand, scenario_matcher, scenario_traffic, simulate, simulate_with, Demand, Observer, Quiet};
pub use scenario::{Scenario, ScenarioFile};
pub use traffic::{Arrival, Millis, Position, TrafficModel, Traversal, MS};
