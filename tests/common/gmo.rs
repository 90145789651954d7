//! Hand-built GMOMatch instances on a hub-and-spoke network, and readers of the solution's
//! `details["gmomatch"]` record. Included by `tests/gmomatch_*.rs` with `#[path]`.
//!
//! The network: one through node, the *hub*; every request has an origin and a destination node, each
//! a zone (a non-through node) joined to the hub by a two-way *spoke* of a chosen time; every vehicle
//! has an anchor zone with one-way *reach* links to the origins (and onboard destinations) it may
//! serve first. Because zones are never passed through, a vehicle reaches exactly the origins it has a
//! reach link to, and `tt(x, y) = spoke(x) + spoke(y)` between any two stop nodes. So the search space
//! `V_r^f` (Eq. 3) is exactly the set of vehicles given a reach link to `O_r` (windows are loose unless
//! a test tightens them), and the route duration of an idle vehicle's plan is
//! `reach(first stop) + spoke(first) + spoke(last) + 2 · Σ spoke(every other stop)`: a closed form for
//! the expected costs the tests state.
#![allow(dead_code)]

use ridematch::model::{
    Instance, InstanceFile, NodeId, Request, RequestId, Seconds, Solution, Stop, StopKind, Vehicle, VehicleId,
};
use ridematch::network::{Link, LinkClass, Node, RoadNetwork, TravelTimes};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Latest departure and arrival of a request whose windows are "loose": far beyond any route here.
pub const LOOSE: Seconds = 100_000;

fn link(t: Seconds) -> Link {
    Link {
        length_m: t * 10,
        free_flow_s: t,
        capacity_vph: f64::INFINITY,
        bpr_b: 0.0,
        bpr_power: 4.0,
        class: LinkClass::Local,
    }
}

/// Builder of a hub-and-spoke instance at `now = 0`. Every request is revealed at 0 (`e_r = 0`).
pub struct Hub {
    net: RoadNetwork,
    hub: NodeId,
    requests: Vec<Request>,
    vehicles: Vec<Vehicle>,
    /// Onboard requests whose latest arrival is set to their scheduled drop-off time (tight).
    tight_onboard: BTreeSet<RequestId>,
}

impl Default for Hub {
    fn default() -> Self {
        Self::new()
    }
}

impl Hub {
    /// An empty builder: just the hub.
    pub fn new() -> Self {
        let mut net = RoadNetwork::new("hub");
        let hub = net.add_node(Node { x: 0.0, y: 0.0, through: true });
        Hub { net, hub, requests: Vec::new(), vehicles: Vec::new(), tight_onboard: BTreeSet::new() }
    }

    /// A builder whose request 0 and vehicle 0 are a placeholder, so that the figures' `r1, v1, …` get
    /// ids 1, 2, …: vehicle 0 (capacity 1) carries request 0 on board and reaches no origin, so it is
    /// full (z0), in no search space, and never in a vehicle graph.
    pub fn with_placeholder() -> Self {
        let mut h = Self::new();
        let r0 = h.request(10, 10);
        let v0 = h.vehicle(1);
        h.onboard(v0, r0, 10, false);
        h
    }

    fn zone(&mut self, spoke: Seconds) -> NodeId {
        let n = self.net.add_node(Node { x: 0.0, y: 0.0, through: false });
        self.net.add_link(n, self.hub, link(spoke));
        self.net.add_link(self.hub, n, link(spoke));
        n
    }

    /// A pool request with origin spoke `s_o` and destination spoke `s_d` (so `H_r = s_o + s_d`), loose
    /// windows.
    pub fn request(&mut self, s_o: Seconds, s_d: Seconds) -> RequestId {
        let (o, d) = (self.zone(s_o), self.zone(s_d));
        let id = RequestId(self.requests.len() as u32);
        self.requests.push(Request {
            id,
            origin: o,
            destination: d,
            request_time: 0,
            earliest_departure: 0,
            latest_departure: LOOSE,
            latest_arrival: LOOSE,
            pax: 1,
            direct_s: None,
        });
        id
    }

    /// Sets the party size `pax_r`.
    pub fn pax(&mut self, r: RequestId, pax: u32) {
        self.requests[r.index()].pax = pax;
    }

    /// Sets `q_r` and `l_r`.
    pub fn windows(&mut self, r: RequestId, q: Seconds, l: Seconds) {
        let req = &mut self.requests[r.index()];
        req.latest_departure = q;
        req.latest_arrival = l;
    }

    /// An idle vehicle of capacity `cap` at a fresh anchor zone.
    pub fn vehicle(&mut self, cap: u32) -> VehicleId {
        let anchor = self.net.add_node(Node { x: 0.0, y: 0.0, through: false });
        let id = VehicleId(self.vehicles.len() as u32);
        self.vehicles.push(Vehicle {
            id,
            capacity: cap,
            anchor,
            anchor_time: 0,
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        });
        id
    }

    /// A reach link of `tau` seconds from `v`'s anchor to `O_r`: puts `v` in `V_r^f`.
    pub fn reach(&mut self, v: VehicleId, r: RequestId, tau: Seconds) {
        let (a, o) = (self.vehicles[v.index()].anchor, self.requests[r.index()].origin);
        self.net.add_link(a, o, link(tau));
    }

    /// Puts `r` on board `v`, dropped off after `v`'s current plan; `tau` is the reach link from the
    /// anchor to `D_r` (used when this is the first drop-off). With `tight`, `l_r` becomes the
    /// drop-off time of the plan as built, so no stop can be inserted before it. The rider was picked
    /// up at `e_r = q_r = −1000`, before `now`.
    pub fn onboard(&mut self, v: VehicleId, r: RequestId, tau: Seconds, tight: bool) {
        let req = &mut self.requests[r.index()];
        (req.request_time, req.earliest_departure, req.latest_departure) = (-1000, -1000, -1000);
        let (a, d) = (self.vehicles[v.index()].anchor, self.requests[r.index()].destination);
        self.net.add_link(a, d, link(tau));
        let veh = &mut self.vehicles[v.index()];
        veh.onboard.push(r);
        veh.plan.push(Stop::dropoff(r));
        if tight {
            self.tight_onboard.insert(r);
        }
    }

    /// The node of a stop.
    fn node(&self, s: Stop) -> NodeId {
        let r = &self.requests[s.request.index()];
        if s.kind == StopKind::Pickup {
            r.origin
        } else {
            r.destination
        }
    }

    /// The validated instance.
    ///
    /// # Panics
    /// When the instance is invalid (a bug in the test).
    pub fn build(mut self) -> Instance {
        let oracle = Arc::new(TravelTimes::free_flow(&self.net).expect("hub network"));
        // Tight onboard windows: walk each plan.
        for v in 0..self.vehicles.len() {
            let (mut t, mut at) = (self.vehicles[v].anchor_time, self.vehicles[v].anchor);
            for k in 0..self.vehicles[v].plan.len() {
                let s = self.vehicles[v].plan[k];
                let n = self.node(s);
                t += oracle.tt(at, n).expect("plan stops are reachable");
                at = n;
                if self.tight_onboard.contains(&s.request) {
                    self.requests[s.request.index()].latest_arrival = t;
                }
            }
        }
        let file = InstanceFile::new("test:hub", 0, self.requests, self.vehicles);
        Instance::new(file, oracle).expect("hand-built instance is valid")
    }
}

/// The `details["gmomatch"]` record of a solution.
pub fn record(sol: &Solution) -> &Value {
    sol.details.get("gmomatch").expect("gmomatch details")
}

/// `(request, vehicle, cost)` triples of main iteration `k`'s Step 1, sorted (empty when there is no
/// iteration `k`).
pub fn step1(sol: &Solution, k: usize) -> Vec<(u32, u32, i64)> {
    let mut out: Vec<(u32, u32, i64)> = record(sol)["iterations"][k]["step1"]["assigned"]
        .as_array()
        .map_or(&[][..], Vec::as_slice)
        .iter()
        .map(|t| (t[0].as_u64().unwrap() as u32, t[1].as_u64().unwrap() as u32, t[2].as_i64().unwrap()))
        .collect();
    out.sort_unstable();
    out
}

/// One Step-2 round: the number of (undirected) vehicle-graph links and the merges
/// `(from, to, cost)`, sorted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Round {
    pub links: usize,
    pub merges: Vec<(u32, u32, i64)>,
}

/// The Step-2 rounds of main iteration `k` (empty when there is no iteration `k`).
pub fn step2(sol: &Solution, k: usize) -> Vec<Round> {
    record(sol)["iterations"][k]["step2"]
        .as_array()
        .map_or(&[][..], Vec::as_slice)
        .iter()
        .map(|round| {
            let mut merges: Vec<(u32, u32, i64)> = round["merges"]
                .as_array()
                .expect("merges")
                .iter()
                .map(|t| (t[0].as_u64().unwrap() as u32, t[1].as_u64().unwrap() as u32, t[2].as_i64().unwrap()))
                .collect();
            merges.sort_unstable();
            Round { links: round["links"].as_u64().expect("links") as usize, merges }
        })
        .collect()
}

/// Pool requests picked up by each vehicle in the final plans (vehicles without a pickup left out).
pub fn pickups(sol: &Solution) -> BTreeMap<u32, BTreeSet<u32>> {
    let mut out: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    for v in &sol.vehicles {
        for s in &v.stops {
            if s.kind == StopKind::Pickup {
                out.entry(v.id.0).or_default().insert(s.request.0);
            }
        }
    }
    out
}

/// Route duration of vehicle `v` in the solution (0 for an empty plan): the last stop's time minus
/// the anchor time (dwell is 0 here).
pub fn duration(inst: &Instance, sol: &Solution, v: u32) -> Seconds {
    sol.vehicles
        .iter()
        .find(|sv| sv.id.0 == v)
        .and_then(|sv| sv.stops.last())
        .map_or(0, |s| s.time - inst.vehicle(VehicleId(v)).anchor_time)
}
