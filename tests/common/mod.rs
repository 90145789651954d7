//! Shared test fixtures: random vehicles with feasible plans on small networks.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::model::{
    Instance, InstanceFile, NodeId, Request, RequestId, Seconds, Stop, StopKind, Vehicle, VehicleId,
};
use ridematch::network::{grid, Link, LinkClass, Node, RoadNetwork, TravelTimes};
use std::sync::{Arc, OnceLock};

/// A 4 × 5 grid (20 s per link): exact shortest paths, so the triangle inequality holds.
pub fn grid_oracle() -> Arc<TravelTimes> {
    static O: OnceLock<Arc<TravelTimes>> = OnceLock::new();
    O.get_or_init(|| Arc::new(TravelTimes::free_flow(&grid(4, 5)).unwrap())).clone()
}

/// A 4 × 5 grid plus a zone node 20 (non-through) joined to the two opposite corners 0 and 19 by
/// 1-second connectors: a vehicle stopping at the zone takes a shortcut that no path may pass through,
/// so the triangle inequality fails (`tt(0, 19) = 140 > tt(0, 20) + tt(20, 19) = 2`).
pub fn zone_oracle() -> Arc<TravelTimes> {
    static O: OnceLock<Arc<TravelTimes>> = OnceLock::new();
    O.get_or_init(|| {
        let net = with_zone(grid(4, 5));
        let o = TravelTimes::free_flow(&net).unwrap();
        assert!(!o.triangle_inequality());
        Arc::new(o)
    })
    .clone()
}

/// `net` with a zone node (the last node) joined both ways to its first and last nodes by 1-second,
/// 1-metre connectors: paths may start or end at the zone but never pass through it.
pub fn with_zone(mut net: RoadNetwork) -> RoadNetwork {
    let corners = [NodeId(0), NodeId(net.node_count() as u32 - 1)];
    let z = net.add_node(Node { x: 0.0, y: 0.0, through: false });
    let c = Link {
        length_m: 1,
        free_flow_s: 1,
        capacity_vph: 1000.0,
        bpr_b: 0.0,
        bpr_power: 4.0,
        class: LinkClass::Connector,
    };
    for n in corners {
        net.add_link(z, n, c.clone());
        net.add_link(n, z, c.clone());
    }
    net
}

/// A random vehicle (id 0) with onboard and assigned passengers on a feasible plan, plus `new` pool
/// requests and an idle vehicle 1 whose plan (a "tour") serves `tour` more pool requests.
pub struct Case {
    pub inst: Instance,
    pub plan: Vec<Stop>,
    /// Pool requests not in any plan.
    pub new: Vec<RequestId>,
    /// Vehicle 1's plan: its requests, each picked up and dropped off.
    pub tour: Vec<Stop>,
}

#[derive(Clone, Debug)]
pub struct CaseSpec {
    pub onboard: usize,
    pub assigned: usize,
    pub new: usize,
    pub tour: usize,
    /// Slack added to the windows, seconds: small values make tight windows.
    pub slack: Seconds,
}

fn random_order(rng: &mut ChaCha8Rng, onboard: &[RequestId], pick: &[RequestId]) -> Vec<Stop> {
    // Random interleaving respecting precedence: repeatedly pick an available stop.
    let mut avail: Vec<Stop> =
        onboard.iter().map(|&r| Stop::dropoff(r)).chain(pick.iter().map(|&r| Stop::pickup(r))).collect();
    let mut out = Vec::new();
    while !avail.is_empty() {
        let k = rng.gen_range(0..avail.len());
        let s = avail.swap_remove(k);
        if s.kind == StopKind::Pickup {
            avail.push(Stop::dropoff(s.request));
        }
        out.push(s);
    }
    out
}

pub fn build_case(seed: u64, spec: &CaseSpec, oracle: &Arc<TravelTimes>) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n_nodes = oracle.node_count() as u32;
    let now: Seconds = 1000;
    let node = |rng: &mut ChaCha8Rng| NodeId(rng.gen_range(0..n_nodes));
    let tt = |a: NodeId, b: NodeId| oracle.tt(a, b).unwrap();
    let mut requests: Vec<Request> = Vec::new();
    let mk = |rng: &mut ChaCha8Rng, requests: &mut Vec<Request>| {
        let o = node(rng);
        let mut d = node(rng);
        while d == o {
            d = node(rng);
        }
        let e = now + rng.gen_range(-100..=150);
        let id = RequestId(requests.len() as u32);
        requests.push(Request {
            id,
            origin: o,
            destination: d,
            request_time: e,
            earliest_departure: e,
            latest_departure: e + rng.gen_range(0..=spec.slack.max(1) * 4),
            latest_arrival: e + tt(o, d) + rng.gen_range(0..=spec.slack.max(1) * 4),
            pax: 1,
            direct_s: None,
        });
        id
    };
    let onboard: Vec<RequestId> = (0..spec.onboard).map(|_| mk(&mut rng, &mut requests)).collect();
    let assigned: Vec<RequestId> = (0..spec.assigned).map(|_| mk(&mut rng, &mut requests)).collect();
    let new: Vec<RequestId> = (0..spec.new).map(|_| mk(&mut rng, &mut requests)).collect();
    let tour_reqs: Vec<RequestId> = (0..spec.tour).map(|_| mk(&mut rng, &mut requests)).collect();
    // Vehicle 0: a random order, then windows widened just enough (plus random slack) to make it feasible.
    let anchor = node(&mut rng);
    let anchor_time = now + rng.gen_range(0..=10);
    let plan = random_order(&mut rng, &onboard, &assigned);
    let (mut t, mut at, mut load, mut max_load) = (anchor_time, anchor, onboard.len() as i64, onboard.len() as i64);
    for s in &plan {
        let r = &mut requests[s.request.index()];
        match s.kind {
            StopKind::Pickup => {
                t = (t + tt(at, r.origin)).max(r.earliest_departure);
                r.latest_departure = r.latest_departure.max(t + rng.gen_range(0..=spec.slack));
                load += 1;
                max_load = max_load.max(load);
                at = r.origin;
            }
            StopKind::Dropoff => {
                t += tt(at, r.destination);
                r.latest_arrival = r.latest_arrival.max(t + rng.gen_range(0..=spec.slack));
                load -= 1;
                at = r.destination;
            }
        }
    }
    for &r in &onboard {
        // Onboard passengers were picked up in the past.
        let q = &mut requests[r.index()];
        q.earliest_departure = q.earliest_departure.min(now - 200);
        q.request_time = q.earliest_departure;
        q.latest_departure = q.latest_departure.max(q.earliest_departure);
        q.latest_arrival = q.latest_arrival.max(q.earliest_departure + tt(q.origin, q.destination));
    }
    let capacity = (max_load.max(1) as u32) + rng.gen_range(0..=2);
    // Vehicle 1: idle, its tour in a random precedence-valid order with windows widened to fit.
    let anchor1 = node(&mut rng);
    let tour = random_order(&mut rng, &[], &tour_reqs);
    let (mut t1, mut at1) = (now, anchor1);
    for s in &tour {
        let r = &mut requests[s.request.index()];
        match s.kind {
            StopKind::Pickup => {
                t1 = (t1 + tt(at1, r.origin)).max(r.earliest_departure);
                r.latest_departure = r.latest_departure.max(t1);
                at1 = r.origin;
            }
            StopKind::Dropoff => {
                t1 += tt(at1, r.destination);
                r.latest_arrival = r.latest_arrival.max(t1);
                at1 = r.destination;
            }
        }
    }
    let vehicles = vec![
        Vehicle {
            id: VehicleId(0),
            capacity,
            anchor,
            anchor_time,
            onboard: onboard.clone(),
            assigned: assigned.clone(),
            plan: plan.clone(),
        },
        Vehicle {
            id: VehicleId(1),
            capacity: (spec.tour as u32).max(1),
            anchor: anchor1,
            anchor_time: now,
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        },
    ];
    let file = InstanceFile::new("test", now, requests, vehicles);
    let inst = Instance::new(file, Arc::clone(oracle)).expect("fixture instance is valid");
    Case { inst, plan, new, tour }
}

/// Every plan with `block1` before original stop `i` and `block2` before `j ≥ i`.
pub fn splice(plan: &[Stop], b1: &[Stop], b2: &[Stop], i: usize, j: usize) -> Vec<Stop> {
    let mut out = plan[..i].to_vec();
    out.extend_from_slice(b1);
    out.extend_from_slice(&plan[i..j]);
    out.extend_from_slice(b2);
    out.extend_from_slice(&plan[j..]);
    out
}
