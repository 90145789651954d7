//! Seeded, deterministic instance generators.

mod batch;
mod demand;

pub use batch::{generate_batch, BatchConfig};
pub use demand::{hotspot_nodes, DemandModel, Gravity, OdSampler, DEFAULT_HOTSPOTS, MIN_TRIP_S};
