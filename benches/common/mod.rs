//! The batches the matcher benchmarks share (included with `#[path]`).

use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::model::Instance;
use ridematch::network::{downtown, grid, RoadNetwork, TravelTimes};
use std::sync::Arc;

/// A generated batch on `net`, named `spec`.
pub fn batch(spec: &str, net: RoadNetwork, model: DemandModel, cfg: BatchConfig) -> Instance {
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &model).unwrap();
    generate_batch(spec, &oracle, &sampler, &cfg).unwrap()
}

/// Paper scale: `downtown`, 290 vehicles (half en route), 46 requests, f = 5 min.
pub fn paper(capacity: u32) -> Instance {
    batch(
        "downtown",
        downtown(),
        DemandModel::Gravity(Gravity::default()),
        BatchConfig { vehicles: 290, requests: 46, capacity, enroute: 0.5, seed: 11, ..BatchConfig::default() },
    )
}

/// City scale: `grid:60x60`, 3000 vehicles (half en route), 300 requests, f = 5 min.
pub fn city(capacity: u32) -> Instance {
    batch(
        "grid:60x60",
        grid(60, 60),
        DemandModel::Uniform,
        BatchConfig { vehicles: 3000, requests: 300, capacity, enroute: 0.5, seed: 11, ..BatchConfig::default() },
    )
}
