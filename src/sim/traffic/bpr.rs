//! The `bpr` model: a vehicle entering a link at `t` takes `t0 · (1 + b (x / c)^p)`, `x` the link's
//! entry flow over the trailing window in veh/h (this entry included), `c` its capacity.

use super::unqueued::{LinkBaseView, LinkRule, Unqueued};
use super::{secs_to_ms, BprParams, LinkId, Millis, MS};
use crate::network::RoadNetwork;
use std::collections::VecDeque;

/// BPR volume-delay times of the trailing entry flow.
#[derive(Clone, Debug)]
pub struct BprRule {
    /// The trailing window, ms.
    window: Millis,
    /// Entry times over the trailing window, per link.
    entries: Vec<VecDeque<Millis>>,
}

impl BprRule {
    /// The rule for `links` links with `params`, no entry yet.
    pub fn new(links: usize, params: BprParams) -> Self {
        BprRule { window: secs_to_ms(params.window_s), entries: vec![VecDeque::new(); links] }
    }

    /// BPR time in ms for `n` entries in the trailing window.
    fn time(&self, l: &LinkBaseView, n: usize) -> Millis {
        if !(l.capacity_vph.is_finite() && l.capacity_vph > 0.0) || self.window <= 0 {
            return l.t0;
        }
        let x = n as f64 * (3600.0 * MS as f64) / self.window as f64;
        let factor = 1.0 + l.bpr_b * (x / l.capacity_vph).powf(l.bpr_power);
        (l.t0 as f64 * factor).round() as Millis
    }
}

impl LinkRule for BprRule {
    fn enter(&mut self, link: LinkId, base: &LinkBaseView, now: Millis) -> Millis {
        let entries = &mut self.entries[link.index()];
        while entries.front().is_some_and(|&t| t <= now - self.window) {
            entries.pop_front();
        }
        entries.push_back(now);
        let n = entries.len();
        self.time(base, n)
    }

    fn probe(&self, link: LinkId, base: &LinkBaseView, now: Millis) -> Millis {
        let after = now - self.window;
        let n = self.entries[link.index()].iter().filter(|&&t| t > after).count();
        self.time(base, n + 1)
    }
}

/// The `bpr` model.
pub type BprModel = Unqueued<BprRule>;

impl BprModel {
    /// The BPR model on `net` with `params`, no agent, at time 0.
    pub fn bpr(net: &RoadNetwork, params: BprParams) -> Self {
        Unqueued::with_rule(net, BprRule::new(net.link_count(), params))
    }
}
