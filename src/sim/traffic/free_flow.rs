//! The `off` model: free flow, every link takes its free-flow time whatever the traffic.

use super::unqueued::{LinkBaseView, LinkRule, Unqueued};
use super::{LinkId, Millis};
use crate::network::RoadNetwork;

/// Free flow: a link takes `t0`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FreeFlowRule;

impl LinkRule for FreeFlowRule {
    fn enter(&mut self, link: LinkId, base: &LinkBaseView, now: Millis) -> Millis {
        self.probe(link, base, now)
    }

    fn probe(&self, _link: LinkId, base: &LinkBaseView, _now: Millis) -> Millis {
        base.t0
    }

    fn is_free_flow(&self) -> bool {
        true
    }
}

/// The `off` model.
pub type FreeFlowModel = Unqueued<FreeFlowRule>;

impl FreeFlowModel {
    /// The free-flow model on `net`, no agent, at time 0.
    pub fn free_flow(net: &RoadNetwork) -> Self {
        Unqueued::with_rule(net, FreeFlowRule)
    }
}
