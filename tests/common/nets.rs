//! A network with its oracle and both demand samplers, built once per test binary by the callers.

use ridematch::generate::{DemandModel, Gravity, OdSampler};
use ridematch::network::{RoadNetwork, TravelTimes};
use std::sync::Arc;

/// A network's NET spec, oracle and uniform and gravity samplers.
pub struct Net {
    pub spec: String,
    pub oracle: Arc<TravelTimes>,
    pub uniform: OdSampler,
    pub gravity: OdSampler,
}

/// Builds [`Net`] for `net`, named `spec`.
pub fn net_for(spec: &str, net: &RoadNetwork) -> Net {
    let oracle = Arc::new(TravelTimes::free_flow(net).unwrap());
    let uniform = OdSampler::new(net, &oracle, &DemandModel::Uniform).unwrap();
    let gravity = OdSampler::new(net, &oracle, &DemandModel::Gravity(Gravity::default())).unwrap();
    Net { spec: spec.into(), oracle, uniform, gravity }
}
