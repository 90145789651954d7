//! The *line metric* of BASELINES.md §0.1 as a road network: a node for every integer position
//! `lo..=hi` and a 1-second link each way between neighbours, so that `tt(a, b) = |a − b|` seconds
//! (an exact shortest-path metric: the triangle inequality holds). Positions may be negative: node
//! `k` is position `lo + k`. Included by `tests/simonetto.rs` with `#[path]`.
#![allow(dead_code)]

use ridematch::model::{Instance, InstanceFile, NodeId, Request, RequestId, Seconds, Stop, Vehicle, VehicleId};
use ridematch::network::{Link, LinkClass, Node, RoadNetwork, TravelTimes};
use std::sync::Arc;

/// The line network `lo..=hi` with its oracle.
pub fn line_oracle(lo: i64, hi: i64) -> Arc<TravelTimes> {
    assert!(lo <= hi);
    let mut net = RoadNetwork::new(format!("line:{lo}..{hi}"));
    for p in lo..=hi {
        net.add_node(Node { x: p as f64, y: 0.0, through: true });
    }
    let link = Link {
        length_m: 10,
        free_flow_s: 1,
        capacity_vph: 1800.0,
        bpr_b: 0.0,
        bpr_power: 4.0,
        class: LinkClass::Local,
    };
    for k in 0..(hi - lo) as u32 {
        net.add_link(NodeId(k), NodeId(k + 1), link.clone());
        net.add_link(NodeId(k + 1), NodeId(k), link.clone());
    }
    let oracle = TravelTimes::free_flow(&net).expect("line network");
    assert!(oracle.triangle_inequality());
    Arc::new(oracle)
}

/// Builder of an instance on the line `lo..=hi`, positions in the spec's abstract units (seconds).
pub struct Line {
    lo: i64,
    hi: i64,
    now: Seconds,
    requests: Vec<Request>,
    vehicles: Vec<Vehicle>,
}

impl Line {
    /// An empty instance at update time `now`.
    pub fn new(lo: i64, hi: i64, now: Seconds) -> Self {
        Line { lo, hi, now, requests: Vec::new(), vehicles: Vec::new() }
    }

    /// The node at position `p`.
    pub fn node(&self, p: i64) -> NodeId {
        assert!((self.lo..=self.hi).contains(&p), "position {p} is off the line {}..{}", self.lo, self.hi);
        NodeId((p - self.lo) as u32)
    }

    /// The position of node `n`.
    pub fn pos(&self, n: NodeId) -> i64 {
        self.lo + i64::from(n.0)
    }

    /// A request `o → d` with earliest pickup `e`, latest pickup `q` and latest drop-off `l`, revealed
    /// at `e` (AM mapping of BASELINES.md §0.2: `t_request = earliest_pickup`).
    pub fn request(&mut self, o: i64, d: i64, e: Seconds, q: Seconds, l: Seconds) -> RequestId {
        let id = RequestId(self.requests.len() as u32);
        let (origin, destination) = (self.node(o), self.node(d));
        self.requests.push(Request {
            id,
            origin,
            destination,
            request_time: e,
            earliest_departure: e,
            latest_departure: q,
            latest_arrival: l,
            pax: 1,
            direct_s: None,
        });
        id
    }

    /// An empty vehicle of capacity `cap` at position `at`, reached at `t_anchor`.
    pub fn vehicle(&mut self, at: i64, t_anchor: Seconds, cap: u32) -> VehicleId {
        let id = VehicleId(self.vehicles.len() as u32);
        let anchor = self.node(at);
        self.vehicles.push(Vehicle {
            id,
            capacity: cap,
            anchor,
            anchor_time: t_anchor,
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        });
        id
    }

    /// Puts `r` on board `v` (picked up in the past).
    pub fn onboard(&mut self, v: VehicleId, r: RequestId) {
        self.vehicles[v.index()].onboard.push(r);
    }

    /// Commits `r` to `v` (assigned in an earlier batch, not yet picked up).
    pub fn assign(&mut self, v: VehicleId, r: RequestId) {
        self.vehicles[v.index()].assigned.push(r);
    }

    /// Sets `v`'s current plan.
    pub fn plan(&mut self, v: VehicleId, plan: Vec<Stop>) {
        self.vehicles[v.index()].plan = plan;
    }

    /// The validated instance.
    ///
    /// # Panics
    /// When the instance is invalid (a bug in the test).
    pub fn build(&self) -> Instance {
        self.try_build().expect("hand-built line instance is valid")
    }

    /// The instance, or why it is invalid (for generators that redraw).
    #[allow(dead_code)]
    pub fn try_build(&self) -> Result<Instance, ridematch::Error> {
        let file = InstanceFile::new(
            format!("test:line:{}..{}", self.lo, self.hi),
            self.now,
            self.requests.clone(),
            self.vehicles.clone(),
        );
        Instance::new(file, line_oracle(self.lo, self.hi))
    }
}
