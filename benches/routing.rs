//! Routing kernel benchmarks: Algorithm 1 insertion, Algorithm 2 tour merge and exhaustive search, on a
//! 30 × 30 grid with loose windows (so no early exit cuts the search: the worst case per position).
//! Fixed seed. Ids: `insert/stops=N`, `merge/moved=K`, `exhaustive/requests=K`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::model::{Instance, InstanceFile, NodeId, Request, RequestId, Stop, Vehicle, VehicleId};
use ridematch::network::{grid, TravelTimes};
use ridematch::routing::{best_route, insert_request, merge_tour, PlanView, RouteCost, SearchStats};
use std::hint::black_box;
use std::sync::Arc;

const FLEX: i64 = 4 * 3600;

/// One vehicle at the grid centre, `n` pool requests with loose windows.
fn fixture(n: usize, seed: u64) -> Instance {
    let net = grid(30, 30);
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let requests = (0..n as u32)
        .map(|i| {
            let o = NodeId(rng.gen_range(0..900));
            let mut d = NodeId(rng.gen_range(0..900));
            while d == o {
                d = NodeId(rng.gen_range(0..900));
            }
            let h = oracle.tt(o, d).unwrap();
            Request {
                id: RequestId(i),
                origin: o,
                destination: d,
                request_time: 0,
                earliest_departure: 0,
                latest_departure: FLEX,
                latest_arrival: h + FLEX,
                pax: 1,
                direct_s: None,
            }
        })
        .collect();
    let vehicles = (0..2)
        .map(|v| Vehicle {
            id: VehicleId(v),
            capacity: 100,
            anchor: NodeId(15 * 30 + 15),
            anchor_time: 0,
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        })
        .collect();
    let file = InstanceFile::new("grid:30x30", 0, requests, vehicles);
    Instance::new(file, oracle).unwrap()
}

/// A plan of vehicle `v` serving `requests`, built by cheapest insertion.
fn plan_of(inst: &Instance, v: VehicleId, requests: impl Iterator<Item = u32>) -> Vec<Stop> {
    let mut plan = Vec::new();
    for r in requests {
        let view = PlanView::new(inst, v, &plan).unwrap();
        plan = insert_request(&view, RequestId(r), RouteCost::Duration, &mut SearchStats::default()).unwrap().plan;
    }
    plan
}

fn bench_insert(c: &mut Criterion) {
    let mut g = c.benchmark_group("insert");
    for stops in [2usize, 6, 10, 20] {
        let inst = fixture(stops / 2 + 1, 7);
        let plan = plan_of(&inst, VehicleId(0), 0..(stops / 2) as u32);
        assert_eq!(plan.len(), stops);
        let view = PlanView::new(&inst, VehicleId(0), &plan).unwrap();
        let new = RequestId((stops / 2) as u32);
        let mut stats = SearchStats::default();
        insert_request(&view, new, RouteCost::Duration, &mut stats).unwrap();
        // Positions checked per insertion, to turn time into positions per second.
        g.throughput(Throughput::Elements(stats.positions));
        g.bench_with_input(BenchmarkId::new("stops", stops), &stops, |b, _| {
            b.iter(|| insert_request(black_box(&view), black_box(new), RouteCost::Duration, &mut stats))
        });
    }
    g.finish();
}

fn bench_merge(c: &mut Criterion) {
    let mut g = c.benchmark_group("merge");
    for moved in 1usize..=5 {
        let inst = fixture(5 + moved, 11);
        let plan = plan_of(&inst, VehicleId(0), 0..5);
        let tour = plan_of(&inst, VehicleId(1), 5..(5 + moved) as u32);
        let view = PlanView::new(&inst, VehicleId(0), &plan).unwrap();
        let mut stats = SearchStats::default();
        merge_tour(&view, &tour, RouteCost::Duration, &mut stats).unwrap();
        g.throughput(Throughput::Elements(stats.positions));
        g.bench_with_input(BenchmarkId::new("moved", moved), &moved, |b, _| {
            b.iter(|| merge_tour(black_box(&view), black_box(&tour), RouteCost::Duration, &mut stats))
        });
    }
    g.finish();
}

fn bench_exhaustive(c: &mut Criterion) {
    let mut g = c.benchmark_group("exhaustive");
    for k in 1usize..=4 {
        let inst = fixture(k, 13);
        let pickups: Vec<RequestId> = (0..k as u32).map(RequestId).collect();
        g.bench_with_input(BenchmarkId::new("requests", k), &k, |b, _| {
            b.iter(|| best_route(black_box(&inst), VehicleId(0), black_box(&pickups), RouteCost::Duration))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_insert, bench_merge, bench_exhaustive);
criterion_main!(benches);
