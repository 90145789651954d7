//! Seeded, deterministic instance generators.

mod batch;
mod demand;

pub use batch::{generate_batch, BatchConfig};
pub use demand::{DemandModel, Gravity, OdSampler, MIN_TRIP_S};
