//! The paper's Fig. 7 (Algorithm 2 split and insertion) and Fig. 8 (25 vs 9 combinations) as explicit
//! cases, on a line of 12 nodes (grid 1 × 12, 20 s per link) with loose windows so that every position
//! of the search space is feasible.

use ridematch::model::{Instance, InstanceFile, NodeId, Request, RequestId, Stop, Vehicle, VehicleId};
use ridematch::network::{grid, TravelTimes};
use ridematch::routing::{
    check_plan, merge_tour, ordered_positions, paper_combinations, split_tour, Holding, PlanView, RouteCost,
    SearchStats, StopInfo,
};
use std::sync::Arc;

fn req(id: u32, o: u32, d: u32) -> Request {
    Request {
        id: RequestId(id),
        origin: NodeId(o),
        destination: NodeId(d),
        request_time: 0,
        earliest_departure: 0,
        latest_departure: 10_000,
        latest_arrival: 20_000,
        pax: 1,
        direct_s: None,
    }
}

fn vehicle(id: u32, anchor: u32, cap: u32, assigned: &[u32], plan: Vec<Stop>) -> Vehicle {
    Vehicle {
        id: VehicleId(id),
        capacity: cap,
        anchor: NodeId(anchor),
        anchor_time: 0,
        onboard: vec![],
        assigned: assigned.iter().map(|&r| RequestId(r)).collect(),
        plan,
    }
}

fn instance(requests: Vec<Request>, vehicles: Vec<Vehicle>) -> Instance {
    let oracle = Arc::new(TravelTimes::free_flow(&grid(1, 12)).unwrap());
    let file = InstanceFile::new("grid:1x12", 0, requests, vehicles);
    Instance::new(file, oracle).unwrap()
}

fn p(r: u32) -> Stop {
    Stop::pickup(RequestId(r))
}
fn d(r: u32) -> Stop {
    Stop::dropoff(RequestId(r))
}

/// Visits Algorithm 2's search space and returns every position checked with its cost.
fn search(inst: &Instance, into: VehicleId, tour: &[Stop]) -> Vec<((usize, usize), Option<i64>)> {
    let view = PlanView::new(inst, into, &inst.vehicle(into).plan).unwrap();
    let (h1, h2) = split_tour(tour);
    let b1: Vec<StopInfo> = h1.iter().map(|&s| StopInfo::new(inst, s)).collect();
    let b2: Vec<StopInfo> = h2.iter().map(|&s| StopInfo::new(inst, s)).collect();
    let mut seen = Vec::new();
    view.insert_blocks_visiting(&b1, &b2, RouteCost::Duration, &mut SearchStats::default(), |i, j, c| {
        seen.push(((i, j), c))
    });
    seen
}

/// Fig. 7: v1 (idle, `R_1 = {r1, r2}`, tour `+p2 +p1 | −p1 −p2`) moves into v2 (plan
/// `+p4 +p5 −p4 +p3 −p5 −p3`); newtour1 and newtour2 of the figure are in the search space.
#[test]
fn fig7_split_and_newtours() {
    // Requests 1..=5 are the figure's p1..p5 (id 0 unused: an idle filler request of nobody).
    let requests = vec![req(0, 0, 1), req(1, 2, 5), req(2, 1, 6), req(3, 8, 10), req(4, 3, 7), req(5, 4, 9)];
    let tour1 = vec![p(2), p(1), d(1), d(2)];
    let plan2 = vec![p(4), p(5), d(4), p(3), d(5), d(3)];
    let inst =
        instance(requests, vec![vehicle(0, 1, 6, &[1, 2], tour1.clone()), vehicle(1, 0, 6, &[3, 4, 5], plan2.clone())]);
    let (h1, h2) = split_tour(&tour1);
    assert_eq!(h1, &[p(2), p(1)]);
    assert_eq!(h2, &[d(1), d(2)]);
    let newtour1 = vec![p(2), p(1), p(4), p(5), d(1), d(2), d(4), p(3), d(5), d(3)];
    let newtour2 = vec![p(4), p(5), p(2), p(1), d(4), p(3), d(5), d(3), d(1), d(2)];
    let view = PlanView::new(&inst, VehicleId(1), &plan2).unwrap();
    let b1: Vec<StopInfo> = h1.iter().map(|&s| StopInfo::new(&inst, s)).collect();
    let b2: Vec<StopInfo> = h2.iter().map(|&s| StopInfo::new(&inst, s)).collect();
    let at = |i, j| view.materialise(ridematch::routing::Insertion { i, j, cost: 0 }, &b1, &b2);
    assert_eq!(at(0, 2), newtour1);
    assert_eq!(at(2, 6), newtour2);
    let seen = search(&inst, VehicleId(1), &tour1);
    assert_eq!(seen.len(), ordered_positions(6));
    assert_eq!(seen.len(), 28);
    assert_eq!(paper_combinations(6), 49);
    for pos in [(0, 2), (2, 6)] {
        let c = seen.iter().find(|x| x.0 == pos).unwrap().1;
        let plan = at(pos.0, pos.1);
        let s = check_plan(&inst, VehicleId(1), &plan, Holding::Reassignable).unwrap();
        assert_eq!(c, Some(s.route_duration), "position {pos:?}");
    }
    let best = merge_tour(&view, &tour1, RouteCost::Duration, &mut SearchStats::default()).unwrap();
    let min = seen.iter().filter_map(|x| x.1).min().unwrap();
    assert_eq!(best.cost, min);
}

/// Fig. 8: `R_1 = {r1}` and `R_2 = {r2, r3}`. Moving v1 into v2 places `+r1` in 5 spots and `−r1` in 5
/// spots: 25 combinations by the paper's count, of which the 15 with `−r1` not before `+r1` are
/// evaluated. Moving v2 into v1 places `{+r3, +r2}` and `{−r2, −r3}` in 3 spots each: 9 combinations,
/// 6 evaluated.
#[test]
fn fig8_combinations() {
    let requests = vec![req(0, 2, 6), req(1, 3, 9), req(2, 4, 8)];
    let tour1 = vec![p(0), d(0)];
    let tour2 = vec![p(2), p(1), d(1), d(2)];
    let inst =
        instance(requests, vec![vehicle(0, 1, 4, &[0], tour1.clone()), vehicle(1, 5, 4, &[1, 2], tour2.clone())]);
    assert_eq!(paper_combinations(tour2.len()), 25);
    assert_eq!(paper_combinations(tour1.len()), 9);
    let a = search(&inst, VehicleId(1), &tour1);
    let a_prime = search(&inst, VehicleId(0), &tour2);
    assert_eq!(a.len(), 15);
    assert_eq!(a_prime.len(), 6);
    assert!(a.iter().chain(&a_prime).all(|x| x.1.is_some()), "loose windows: all feasible");
    assert_eq!(split_tour(&tour2), (&[p(2), p(1)][..], &[d(1), d(2)][..]));
}
