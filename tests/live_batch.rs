//! Batches from a live state (`batch::build_live_batch`): keys map to dense ids and back, and a
//! committed plan made late by congestion has its windows widened, the lateness recorded, and the
//! batch stays valid (worked by hand on a line of four nodes, 20 s a link).

mod common;

use ridematch::batch::{build_live_batch, Lateness, LiveRequest, LiveVehicle};
use ridematch::model::{NodeId, RequestId, StopKind, VehicleId};
use ridematch::network::{grid, TravelTimes};
use ridematch::routing::{check_plan, Holding};
use std::sync::Arc;

fn request(key: u32, o: u32, d: u32, e: i64, q: i64, l: i64, h: i64) -> LiveRequest {
    LiveRequest {
        key,
        origin: NodeId(o),
        destination: NodeId(d),
        request_time: e,
        earliest_departure: e,
        latest_departure: q,
        latest_arrival: l,
        pax: 1,
        direct_s: h,
    }
}

fn vehicle(key: u32, anchor: u32, t: i64, assigned: Vec<u32>, plan: Vec<(u32, StopKind)>) -> LiveVehicle {
    LiveVehicle { key, capacity: 4, anchor: NodeId(anchor), anchor_time: t, onboard: Vec::new(), assigned, plan }
}

#[test]
fn keys_become_dense_ids_and_map_back() {
    let oracle = Arc::new(TravelTimes::free_flow(&grid(1, 4)).unwrap());
    let reqs = [
        request(10, 0, 3, 100, 400, 500, 60),
        request(3, 1, 2, 100, 400, 500, 20),
        request(7, 2, 0, 100, 400, 500, 40),
    ];
    let plan = vec![(7, StopKind::Pickup), (7, StopKind::Dropoff)];
    let vehs = [vehicle(5, 1, 100, vec![7], plan.clone()), vehicle(2, 3, 100, vec![], vec![])];
    let b = build_live_batch("grid:1x4", 100, 0, &reqs, &vehs, oracle, None).unwrap();
    assert!(b.lateness.is_empty());
    // Requests in key order: 3 → 0, 7 → 1, 10 → 2; vehicles in the order given.
    assert_eq!(
        [b.ids.request_key(RequestId(0)), b.ids.request_key(RequestId(1)), b.ids.request_key(RequestId(2))],
        [3, 7, 10]
    );
    assert_eq!((b.ids.request_id(10), b.ids.request_id(4)), (Some(RequestId(2)), None));
    assert_eq!((b.ids.vehicle_key(VehicleId(0)), b.ids.vehicle_key(VehicleId(1))), (5, 2));
    assert_eq!(b.instance.pool(), &[RequestId(0), RequestId(2)]);
    assert_eq!(b.ids.plan_keys(&b.instance.vehicle(VehicleId(0)).plan), plan);
    assert_eq!(b.instance.direct_time(RequestId(2)), 60, "H_r is the frozen one");
}

#[test]
fn a_plan_made_late_by_congestion_widens_its_windows() {
    // Vehicle at node 0 at t = 100 holds request 7 (node 1 → node 3, H = 40, q = 125, l = 170). Free flow:
    // pickup at 120, drop-off at 160, on time. With every link at 40 s: pickup at 140 (15 s late) and
    // drop-off at 220 (50 s late).
    let net = grid(1, 4);
    let free = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let slow: Vec<i64> = net.free_flow_times().iter().map(|t| 2 * t).collect();
    let slow = Arc::new(TravelTimes::build(&net, &slow).unwrap());
    let reqs = [request(7, 1, 3, 100, 125, 170, 40)];
    let vehs = [vehicle(0, 0, 100, vec![7], vec![(7, StopKind::Pickup), (7, StopKind::Dropoff)])];
    assert!(build_live_batch("grid:1x4", 100, 0, &reqs, &vehs, free, None).unwrap().lateness.is_empty());
    let b = build_live_batch("grid:1x4", 100, 0, &reqs, &vehs, slow, None).unwrap();
    assert_eq!(
        b.lateness,
        [
            Lateness { request: 7, kind: StopKind::Pickup, late_s: 15 },
            Lateness { request: 7, kind: StopKind::Dropoff, late_s: 50 }
        ]
    );
    let r = b.instance.request(RequestId(0));
    assert_eq!((r.latest_departure, r.latest_arrival), (140, 220));
    let v = b.instance.vehicle(VehicleId(0));
    let s = check_plan(&b.instance, v.id, &v.plan, Holding::Own).expect("the status quo is feasible");
    assert_eq!(s.times, [140, 220]);
}

#[test]
fn an_inconsistent_state_is_an_error_naming_it() {
    let oracle = Arc::new(TravelTimes::free_flow(&grid(1, 4)).unwrap());
    let twice = [request(1, 0, 3, 100, 400, 500, 60), request(1, 1, 2, 100, 400, 500, 20)];
    let e = build_live_batch("grid:1x4", 100, 0, &twice, &[], oracle.clone(), None).unwrap_err().to_string();
    assert!(e.contains("request key 1 given twice"), "{e}");
    let reqs = [request(1, 0, 3, 100, 400, 500, 60)];
    let vehs = [vehicle(9, 0, 100, vec![2], vec![(2, StopKind::Pickup), (2, StopKind::Dropoff)])];
    let e = build_live_batch("grid:1x4", 100, 0, &reqs, &vehs, oracle, None).unwrap_err().to_string();
    assert!(e.contains("live vehicle 9") && e.contains("unknown request key 2"), "{e}");
}

#[test]
fn onboard_riders_alone_get_the_time_their_own_route_needs() {
    // Zones break the triangle inequality: node 0 → zone 20 → node 19 takes 2 s, but a path from 0
    // to 19 may not pass through the zone and takes 140 s. The vehicle at 0 (t = 100) carries rider 1
    // to 19 (l = 150) and holds request 2 (zone 20 → 19): its plan drops rider 1 at 102, on time; with
    // request 2 released (as Alonso-Mora may do) rider 1 alone arrives at 240, so l becomes 240.
    let oracle = common::zone_oracle();
    let reqs = [request(1, 5, 19, 0, 50, 150, 100), request(2, 20, 19, 100, 130, 200, 1)];
    let plan = vec![(2, StopKind::Pickup), (1, StopKind::Dropoff), (2, StopKind::Dropoff)];
    let mut v = vehicle(0, 0, 100, vec![2], plan);
    v.onboard = vec![1];
    let b = build_live_batch("grid:4x5", 100, 0, &reqs, &[v], oracle, None).unwrap();
    assert_eq!(b.lateness, [Lateness { request: 1, kind: StopKind::Dropoff, late_s: 90 }]);
    assert_eq!(b.instance.request(RequestId(0)).latest_arrival, 240);
    let v = b.instance.vehicle(VehicleId(0));
    check_plan(&b.instance, v.id, &v.plan, Holding::Own).expect("the status quo is feasible");
    let alone = [v.plan[1]];
    let s = check_plan(&b.instance, v.id, &alone, Holding::Reassignable).expect("rider 1 alone is feasible");
    assert_eq!(s.times, [240]);
}
