//! The Alonso-Mora baseline (`--algo alonso-mora`, BASELINES.md §1): the hand examples of §1.10 on a
//! line metric, the lossless RTV against brute force, the ILP against brute force on abstract trip
//! problems, AM configured as §3.5 against the exact optimum, and the §1.10 invariants on generated
//! batches.

mod common;
#[path = "common/line.rs"]
mod line;
#[path = "common/nets.rs"]
mod nets;
#[path = "common/tiny.rs"]
mod tiny;

use line::Line;
use nets::{net_for, Net};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::generate::{generate_batch, BatchConfig};
use ridematch::matching::alonso_mora::{
    greedy, solve_trips, solve_trips_with, trip_graph, trip_problem, AlonsoMora, AlonsoMoraConfig, AlonsoMoraDetails,
    Fixing, IlpLimits, Selection, TripEdge, TripProblem, MAX_C_KO,
};
use ridematch::matching::exact::{Exact, ExactConfig, Objective};
use ridematch::matching::{solve, Budget, Matcher, Settings};
use ridematch::model::{Instance, Limit, RequestId, Seconds, Solution, Stop, Termination, VehicleId};
use ridematch::network::downtown;
use ridematch::routing::{best_route, check_plan, Holding, PlanView, RouteCost};
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

fn r(k: u32) -> RequestId {
    RequestId(k)
}

fn v(k: u32) -> VehicleId {
    VehicleId(k)
}

/// Lossless enumeration with the published delay cost (no caps, budgets or size limit).
fn lossless() -> AlonsoMoraConfig {
    AlonsoMoraConfig { cost: RouteCost::Delay, rebalancing: true, ..AlonsoMoraConfig::exact_equivalent() }
}

/// `(vehicle, requests) → cost` of every trip of the graph.
fn trips(inst: &Instance, cfg: &AlonsoMoraConfig) -> BTreeMap<(u32, Vec<u32>), Seconds> {
    let g = trip_graph(inst, cfg).unwrap();
    g.trips.iter().map(|t| ((t.vehicle.0, t.requests.iter().map(|r| r.0).collect()), t.cost)).collect()
}

fn plan_of(sol: &Solution, veh: VehicleId) -> Vec<Stop> {
    sol.vehicles
        .iter()
        .find(|s| s.id == veh)
        .map(|s| s.stops.iter().map(|x| Stop { request: x.request, kind: x.kind }).collect())
        .unwrap_or_default()
}

/// BASELINES.md §1.10 Example A: Ω = 3, Δ = 6, capacity 2; v1 at 0, v2 at 10, v3 at 30.
fn example_a() -> (Line, Instance) {
    let mut l = Line::new(0, 40, 0);
    l.request(1, 5, 0, 3, 10);
    l.request(2, 6, 0, 3, 10);
    l.request(9, 4, 0, 3, 11);
    l.request(12, 17, 0, 3, 11);
    for at in [0, 10, 30] {
        l.vehicle(at, 0, 2);
    }
    let inst = l.build();
    (l, inst)
}

#[test]
fn example_a_rv_rtv_ilp_and_rebalancing() {
    let (l, inst) = example_a();
    let cfg = AlonsoMoraConfig { c_ko: Some(1000), ..AlonsoMoraConfig::default() };
    let g = trip_graph(&inst, &cfg).unwrap();
    assert_eq!(g.rr_edges, 1, "only {{r1, r2}} is shareable");
    let expected: BTreeMap<(u32, Vec<u32>), Seconds> =
        [((0, vec![0]), 1), ((0, vec![1]), 2), ((0, vec![0, 1]), 3), ((1, vec![2]), 1), ((1, vec![3]), 2)]
            .into_iter()
            .collect();
    assert_eq!(trips(&inst, &cfg), expected);
    let pair = g.trips.iter().find(|t| t.requests.len() == 2).unwrap();
    assert_eq!(pair.plan, vec![Stop::pickup(r(0)), Stop::pickup(r(1)), Stop::dropoff(r(0)), Stop::dropoff(r(1))]);

    let sol = solve(&AlonsoMora::new(cfg), &inst).unwrap();
    assert!(sol.verified);
    let ilp = &sol.details["alonso_mora"]["ilp"];
    assert_eq!(ilp["objective"], json!(1004));
    assert_eq!(ilp["greedy"]["objective"], json!(1004), "the greedy finds the same selection");
    assert_eq!(ilp["proven_optimal"], json!(true));
    assert_eq!(sol.unserved, vec![r(3)]);
    assert_eq!(plan_of(&sol, v(1)), vec![Stop::pickup(r(2)), Stop::dropoff(r(2))]);
    // Rebalancing: the idle v3 goes to r4's origin, node 12 (18 s away).
    assert_eq!(sol.details["rebalancing"], json!([[2, l.node(12).0]]));
}

/// Example B: two requests, capacity 1 then 2.
#[test]
fn example_b_capacity() {
    for (cap, pair) in [(1, None), (2, Some(3))] {
        let mut l = Line::new(0, 10, 0);
        l.request(1, 3, 0, 3, 6);
        l.request(2, 4, 0, 3, 6);
        l.vehicle(0, 0, cap);
        let t = trips(&l.build(), &lossless());
        assert_eq!(t.get(&(0, vec![0, 1])).copied(), pair, "capacity {cap}");
    }
    let mut l = Line::new(0, 10, 0);
    l.request(1, 3, 0, 3, 6);
    l.request(2, 4, 0, 3, 6);
    l.vehicle(0, 0, 2);
    let cfg = AlonsoMoraConfig { cost: RouteCost::Drive, ..lossless() };
    assert_eq!(trips(&l.build(), &cfg)[&(0, vec![0, 1])], 4, "drive 4 via P1 P2 D1 D2");
}

/// Example C: an onboard passenger and the seat it takes decide whether the new request fits. (With
/// the passenger's deadline at 9 the passenger alone is late, which the instance validation rejects.)
#[test]
fn example_c_onboard_deadline() {
    let build = |deadline: Seconds, cap: u32| {
        let mut l = Line::new(0, 12, 0);
        let p = l.request(0, 10, 0, 0, deadline);
        l.request(3, 8, 0, 5, 9);
        let veh = l.vehicle(0, 0, cap);
        l.onboard(veh, p);
        l.plan(veh, vec![Stop::dropoff(p)]);
        l.try_build()
    };
    assert!(build(9, 2).is_err());
    for (cap, expected) in [(2, Some(3)), (1, None)] {
        let g = trip_graph(&build(12, cap).unwrap(), &lossless()).unwrap();
        let t = g.trips.iter().find(|t| t.requests == vec![r(1)]);
        assert_eq!(t.map(|t| t.cost), expected, "capacity {cap}");
        if let Some(t) = t {
            assert_eq!(t.plan, vec![Stop::pickup(r(1)), Stop::dropoff(r(1)), Stop::dropoff(r(0))]);
        }
    }
}

fn edge(vehicle: usize, requests: &[usize], cost: i64) -> TripEdge {
    TripEdge { vehicle, requests: requests.to_vec(), cost, status_quo: false, forced: false }
}

/// Example E: the greedy serves 2 at objective 102, the ILP 3 at objective 9.
#[test]
fn example_e_greedy_below_ilp() {
    let edges = vec![
        edge(0, &[0], 1),
        edge(0, &[1], 1),
        edge(0, &[2], 1),
        edge(0, &[0, 1], 2),
        edge(0, &[1, 2], 5),
        edge(1, &[0], 4),
    ];
    let p = TripProblem { vehicles: 2, must: vec![false; 3], edges, k_max: 2, c_ko: Some(100), needs_trip: Vec::new() };
    assert_eq!(greedy(&p), (vec![3], false));
    let sel = solve_trips(&p).unwrap();
    assert_eq!((sel.chosen.clone(), sel.details.objective, sel.details.greedy.objective), (vec![4, 5], 9, 102));
    assert!(sel.details.proven_optimal);
    assert_eq!(sel.details.parts_proven, 1, "a part with two vehicles goes through the ILP");
}

/// Example F: a must-serve request wins over a cheaper free one.
#[test]
fn example_f_must_serve() {
    let sq = TripEdge { status_quo: true, ..edge(0, &[1], 3) };
    let free = TripProblem {
        vehicles: 1,
        must: vec![false, false],
        edges: vec![edge(0, &[0], 1), sq],
        k_max: 1,
        c_ko: Some(100),
        needs_trip: Vec::new(),
    };
    assert_eq!(solve_trips(&free).unwrap().details.objective, 101);
    let must = TripProblem { must: vec![false, true], ..free.clone() };
    let sel = solve_trips(&must).unwrap();
    assert_eq!((sel.chosen, sel.details.objective), (vec![1], 103));
    // The greedy alone would take the cheaper edge: the status-quo repair keeps r3 served.
    assert_eq!(greedy(&must), (vec![1], true));
}

/// Example I: a committed request moves to another vehicle so that both are served.
#[test]
fn example_i_reassignment() {
    let inst = tiny::example_i();
    let (r1, r2, v1, v2) = (r(0), r(1), v(0), v(1));
    let t = trips(&inst, &lossless());
    assert_eq!(t.get(&(0, vec![0])), Some(&3));
    assert_eq!(t.get(&(0, vec![1])), Some(&1));
    assert_eq!(t.get(&(1, vec![0])), Some(&3));
    assert!(!t.contains_key(&(0, vec![0, 1])), "no RR edge: v1 cannot carry both");
    let sol = solve(&AlonsoMora::default(), &inst).unwrap();
    assert!(sol.verified && sol.assigned_reassignable);
    assert_eq!(plan_of(&sol, v1), vec![Stop::pickup(r2), Stop::dropoff(r2)]);
    assert_eq!(plan_of(&sol, v2), vec![Stop::pickup(r1), Stop::dropoff(r1)]);
    assert_eq!(sol.details["alonso_mora"]["ilp"]["cost"], json!(4));
}

/// Example H: rebalancing two idle vehicles to two unserved origins, then only one idle vehicle.
#[test]
fn example_h_rebalancing() {
    for vehicles in [vec![30, 0], vec![30]] {
        let mut l = Line::new(0, 40, 0);
        // Unreachable in time by anyone: pickups within 1 s at 12 and 20.
        l.request(12, 14, 0, 1, 10);
        l.request(20, 22, 0, 1, 10);
        for &at in &vehicles {
            l.vehicle(at, 0, 2);
        }
        let sol = solve(&AlonsoMora::default(), &l.build()).unwrap();
        let expected = if vehicles.len() == 2 {
            json!([[0, l.node(20).0], [1, l.node(12).0]])
        } else {
            json!([[0, l.node(20).0]])
        };
        assert_eq!(sol.details["rebalancing"], expected);
        let off = AlonsoMoraConfig { rebalancing: false, ..AlonsoMoraConfig::default() };
        assert!(!solve(&AlonsoMora::new(off), &l.build()).unwrap().details.contains_key("rebalancing"));
    }
}

/// Every non-empty request set each vehicle can serve (with its onboard passengers), with its
/// incremental cost, by exhaustive search over all subsets.
fn brute_force_trips(inst: &Instance, cost: RouteCost) -> BTreeMap<(u32, Vec<u32>), Seconds> {
    let mut all: Vec<RequestId> = inst.pool().to_vec();
    inst.vehicles().iter().for_each(|v| all.extend(&v.assigned));
    all.sort_unstable();
    let mut out = BTreeMap::new();
    for veh in inst.vehicles() {
        let base = best_route(inst, veh.id, &[], cost).unwrap().cost;
        for mask in 1u32..(1 << all.len()) {
            let set: Vec<RequestId> = (0..all.len()).filter(|k| mask >> k & 1 == 1).map(|k| all[k]).collect();
            if let Some(b) = best_route(inst, veh.id, &set, cost) {
                out.insert((veh.id.0, set.iter().map(|r| r.0).collect()), b.cost - base);
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Lossless RTV: with no caps, budgets or size limit, the trip edges are exactly the feasible
    /// (vehicle, request set) pairs, costs included, for each cost functional.
    #[test]
    fn rtv_is_lossless(seed in any::<u64>(), k in 0usize..3) {
        let inst = tiny::tiny(seed);
        let cost = [RouteCost::Delay, RouteCost::Drive, RouteCost::Duration][k];
        let cfg = AlonsoMoraConfig { cost, ..lossless() };
        prop_assert_eq!(trips(&inst, &cfg), brute_force_trips(&inst, cost));
    }

    /// BASELINES.md §3.5: configured as the exact problem (incremental drive, no caps, lexicographic
    /// penalty), AM's optimum equals Formulation A's with reassignable commitments on (served, total
    /// drive), en-route vehicles with onboard and assigned passengers included.
    #[test]
    fn exact_configuration_equals_exact(seed in any::<u64>()) {
        let inst = tiny::tiny(seed);
        let am = solve(&AlonsoMora::new(AlonsoMoraConfig::exact_equivalent()), &inst).unwrap();
        let cfg = ExactConfig { committed_reassignable: true, objective: Objective::Drive, ..ExactConfig::default() };
        let ex = solve(&Exact { config: cfg }, &inst).unwrap();
        prop_assert!(am.verified && ex.verified);
        prop_assert_eq!(&am.details["alonso_mora"]["ilp"]["proven_optimal"], &json!(true));
        prop_assert_eq!(tiny::served_drive(&inst, &am), tiny::served_drive(&inst, &ex));
    }
}

/// A random abstract trip problem: 1–3 vehicles, 1–4 requests, up to 9 edges, some must-serve
/// requests each covered by a status-quo edge.
fn random_problem(seed: u64) -> TripProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (nv, nr) = (rng.gen_range(1..=3), rng.gen_range(1..=4));
    let mut edges = Vec::new();
    let mut must = vec![false; nr];
    let mut taken = vec![false; nr];
    for veh in 0..nv {
        if rng.gen_bool(0.3) {
            let free: Vec<usize> = (0..nr).filter(|&q| !taken[q]).collect();
            if let Some(&q) = free.first() {
                taken[q] = true;
                must[q] = true;
                edges.push(TripEdge { status_quo: true, ..edge(veh, &[q], rng.gen_range(0..20)) });
            }
        }
    }
    for _ in 0..rng.gen_range(0..=7) {
        let mut set: Vec<usize> = (0..nr).filter(|_| rng.gen_bool(0.4)).collect();
        if set.is_empty() {
            set.push(rng.gen_range(0..nr));
        }
        edges.push(edge(rng.gen_range(0..nv), &set, rng.gen_range(0..20)));
    }
    // Penalties: lexicographic-safe, small (ignoring can pay), or the largest accepted (rounding).
    let c_ko = match rng.gen_range(0..4) {
        0 | 1 => None,
        2 => Some(rng.gen_range(1..40)),
        _ => Some(MAX_C_KO - rng.gen_range(0..3)),
    };
    TripProblem { vehicles: nv, must, edges, k_max: 4, c_ko, needs_trip: Vec::new() }
}

/// The optimum by trying every subset of edges: `Σ c + c_ko · ignored`, `c_ko` the problem's or the
/// lexicographic-safe one (then compared lexicographically).
fn brute_force_selection(p: &TripProblem) -> (usize, i64) {
    let mut best: Option<(usize, i64)> = None;
    for mask in 0u32..(1 << p.edges.len()) {
        let chosen: Vec<usize> = (0..p.edges.len()).filter(|e| mask >> e & 1 == 1).collect();
        let vs: BTreeSet<usize> = chosen.iter().map(|&e| p.edges[e].vehicle).collect();
        let rs: Vec<usize> = chosen.iter().flat_map(|&e| p.edges[e].requests.clone()).collect();
        let rset: BTreeSet<usize> = rs.iter().copied().collect();
        if vs.len() < chosen.len()
            || rset.len() < rs.len()
            || (0..p.must.len()).any(|q| p.must[q] && !rset.contains(&q))
        {
            continue;
        }
        let cost: i64 = chosen.iter().map(|&e| p.edges[e].cost).sum();
        let key = (rset.len(), cost);
        let better = |a: (usize, i64), b: (usize, i64)| match p.c_ko {
            Some(k) => a.1 + k * ((p.must.len() - a.0) as i64) < b.1 + k * ((p.must.len() - b.0) as i64),
            None => a.0 > b.0 || (a.0 == b.0 && a.1 < b.1),
        };
        if best.is_none_or(|b| better(key, b)) {
            best = Some(key);
        }
    }
    best.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    /// The ILP (by parts, enumeration or the backend) is optimal, proven, and never worse than the
    /// greedy start.
    #[test]
    fn trip_ilp_is_optimal(seed in any::<u64>(), fixing in prop_oneof![Just(Fixing::Off), Just(Fixing::On)]) {
        let p = random_problem(seed);
        let sel = solve_trips_with(&p, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
        prop_assert!(sel.details.proven_optimal);
        prop_assert!(sel.details.objective <= sel.details.greedy.objective);
        let best = brute_force_selection(&p);
        match p.c_ko {
            None => prop_assert_eq!((sel.details.served, sel.details.cost), best),
            Some(k) => {
                let value = |(s, c): (usize, i64)| c + k * (p.must.len() - s) as i64;
                prop_assert_eq!(value((sel.details.served, sel.details.cost)), value(best));
            }
        }
    }
}

fn downtown_net() -> &'static Net {
    static NET: OnceLock<Net> = OnceLock::new();
    NET.get_or_init(|| net_for("downtown", &downtown()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    /// BASELINES.md §1.10 invariants on generated downtown batches with en-route vehicles: plans pass
    /// the checker (each request at most once, every must-serve request served), stored trip costs
    /// equal recomputed ones, the sub-trip closure holds for every non-forced trip, and the ILP is never
    /// worse than the greedy.
    #[test]
    fn invariants_on_generated_batches(
        seed in any::<u64>(), vehicles in 1usize..12, requests in 0usize..16, capacity in 1u32..5, enroute in 0.0f64..1.0,
        gravity: bool,
    ) {
        let net = downtown_net();
        let cfg = BatchConfig { vehicles, requests, capacity, enroute, seed, ..BatchConfig::default() };
        let sampler = if gravity { &net.gravity } else { &net.uniform };
        let inst = generate_batch(&net.spec, &net.oracle, sampler, &cfg).unwrap();
        let am = AlonsoMoraConfig { rtv_time_budget_s: None, ..AlonsoMoraConfig::default() };
        let g = trip_graph(&inst, &am).unwrap();
        let keys: BTreeSet<(VehicleId, Vec<RequestId>)> = g.trips.iter().map(|t| (t.vehicle, t.requests.clone())).collect();
        for t in &g.trips {
            let view = PlanView::new(&inst, t.vehicle, &t.plan);
            prop_assert!(check_plan(&inst, t.vehicle, &t.plan, Holding::Reassignable).is_ok());
            prop_assert_eq!(view.unwrap().cost(RouteCost::Delay) - g.empty[t.vehicle.index()].0, t.cost);
            if !t.forced && t.requests.len() >= 2 {
                for skip in 0..t.requests.len() {
                    let mut sub = t.requests.clone();
                    sub.remove(skip);
                    prop_assert!(keys.contains(&(t.vehicle, sub)));
                }
            }
        }
        let sol = solve(&AlonsoMora::new(am), &inst).unwrap();
        prop_assert!(sol.verified);
        let ilp = &sol.details["alonso_mora"]["ilp"];
        prop_assert!(ilp["objective"].as_i64() <= ilp["greedy"]["objective"].as_i64());
        let must: Vec<RequestId> = inst.vehicles().iter().flat_map(|v| v.assigned.clone()).collect();
        let picked: BTreeSet<RequestId> =
            sol.vehicles.iter().flat_map(|s| s.stops.iter().map(|x| x.request)).collect();
        prop_assert!(must.iter().all(|q| picked.contains(q)));
    }
}

/// Same input, same output: the matcher is deterministic when no budget cuts.
#[test]
fn deterministic() {
    let net = downtown_net();
    let cfg = BatchConfig { vehicles: 20, requests: 30, capacity: 4, enroute: 0.5, seed: 7, ..BatchConfig::default() };
    let inst = generate_batch(&net.spec, &net.oracle, &net.gravity, &cfg).unwrap();
    let am = AlonsoMora::new(AlonsoMoraConfig { rtv_time_budget_s: None, ..AlonsoMoraConfig::default() });
    let (a, b) = (am.run(&inst, &Budget::unlimited()).unwrap(), am.run(&inst, &Budget::unlimited()).unwrap());
    assert_eq!(a.plans, b.plans);
    assert_eq!(a.rebalancing, b.rebalancing);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10))]

    /// Reduced-cost fixing is exact on the trip ILPs of generated downtown batches (hundreds to
    /// thousands of edges, half the fleet en route): the same proven optimum as the ILP over every edge,
    /// its LP converging every time.
    #[test]
    fn fixing_keeps_the_optimum(seed in any::<u64>(), vehicles in 8usize..20, requests in 10usize..30, capacity in 2u32..5) {
        let (off, on) = fixing_off_and_on(seed, vehicles, requests, capacity);
        prop_assert!(off.details.proven_optimal && on.details.proven_optimal);
        prop_assert_eq!((on.details.objective, on.details.served, on.details.cost), (off.details.objective, off.details.served, off.details.cost));
        prop_assert_eq!(on.details.reduced_cost_fixing.lp_failed, 0);
    }
}

/// A generated downtown batch's trip ILP solved over every edge and with reduced-cost fixing.
fn fixing_off_and_on(seed: u64, vehicles: usize, requests: usize, capacity: u32) -> (Selection, Selection) {
    let net = downtown_net();
    let cfg = BatchConfig { vehicles, requests, capacity, enroute: 0.5, seed, ..BatchConfig::default() };
    let inst = generate_batch(&net.spec, &net.oracle, &net.gravity, &cfg).unwrap();
    let am = AlonsoMoraConfig { rtv_time_budget_s: None, ..AlonsoMoraConfig::default() };
    let p = trip_problem(&inst, &am, &trip_graph(&inst, &am).unwrap());
    let with = |fixing| solve_trips_with(&p, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
    (with(Fixing::Off), with(Fixing::On))
}

/// Fixing does prune: on 10 fixed batches (the property above cannot ask it of every batch, since an
/// LP gap worth whole penalties keeps every edge), it leaves under a third of the edges in all.
#[test]
fn fixing_prunes() {
    let (mut kept, mut edges) = (0, 0);
    for seed in 1..=10 {
        let (_, on) = fixing_off_and_on(seed, 8 + seed as usize, 10 + 2 * seed as usize, 2 + (seed % 3) as u32);
        kept += on.details.reduced_cost_fixing.kept;
        edges += on.details.reduced_cost_fixing.columns;
    }
    assert!(edges > 0 && 3 * kept < edges, "kept {kept} of {edges} edges");
}

/// An edge of an abstract trip problem.
fn plain(vehicle: usize, requests: &[usize], cost: i64) -> TripEdge {
    TripEdge { vehicle, requests: requests.to_vec(), cost, status_quo: false, forced: false }
}

/// `c_ko = auto` with negative trip costs (a zone shortcut can make a trip cheaper than the onboard
/// route): serving the third request costs 60 more than the cheapest pair, so the old penalty
/// `1 + Σ_v max(0, max_T c_vT) = 11` would ignore it; the lexicographic solve serves all three, with
/// one vehicle (enumeration) and with two (ILP, fixing off and on).
#[test]
fn lexicographic_with_negative_costs_serves_the_most() {
    let two = TripProblem {
        vehicles: 2,
        must: vec![false; 3],
        edges: vec![plain(0, &[0], -50), plain(0, &[0, 1], 10), plain(1, &[1], 0), plain(1, &[2], 0)],
        k_max: 2,
        c_ko: None,
        needs_trip: Vec::new(),
    };
    let one = TripProblem {
        vehicles: 1,
        must: vec![false; 2],
        edges: vec![plain(0, &[0], -50), plain(0, &[0, 1], 10)],
        k_max: 2,
        c_ko: None,
        needs_trip: Vec::new(),
    };
    for fixing in [Fixing::Off, Fixing::On] {
        let sel = solve_trips_with(&two, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
        assert_eq!((sel.details.served, sel.details.cost), (3, 10), "{fixing:?}");
        assert!(sel.details.proven_optimal && sel.details.lexicographic);
    }
    let sel = solve_trips(&one).unwrap();
    assert_eq!((sel.details.served, sel.details.cost), (2, 10));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// The lexicographic ILP against brute force when costs may be negative.
    #[test]
    fn lexicographic_ilp_with_negative_costs(seed in any::<u64>(), shift in 0i64..40, fixing in prop_oneof![Just(Fixing::Off), Just(Fixing::On)]) {
        let mut p = random_problem(seed);
        p.c_ko = None;
        p.edges.iter_mut().for_each(|e| e.cost -= shift);
        let sel = solve_trips_with(&p, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
        prop_assert!(sel.details.proven_optimal);
        prop_assert_eq!((sel.details.served, sel.details.cost), brute_force_selection(&p));
    }
}

/// A fleet whose old automatic penalty `1 + Σ_v max_T c_vT` is about 10^9 (120 vehicles, trip costs
/// about 10^7 that differ by a few seconds, one part): with size-1 trips the ILP is the assignment problem, whose lexicographic
/// optimum (most served, then least cost) the `solvers` assignment gives independently.
#[test]
fn lexicographic_at_fleet_scale_equals_the_assignment() {
    use ridematch_solvers::assignment::{solve_sparse, SparseCosts};
    for seed in 0..3 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (nv, nr) = (120, 150);
        let mut triples = Vec::new();
        for veh in 0..nv {
            let mut rs: Vec<usize> = (0..6).map(|_| rng.gen_range(0..nr)).collect();
            rs.sort_unstable();
            rs.dedup();
            for q in rs {
                // Costs near 10^7 that differ by a few seconds: the optimum is decided by small differences.
                triples.push((veh, q, 10_000_000 + rng.gen_range(0..20i64)));
            }
        }
        let edges: Vec<TripEdge> = triples.iter().map(|&(veh, q, c)| plain(veh, &[q], c)).collect();
        let old_c_ko: i64 =
            1 + (0..nv).map(|veh| triples.iter().filter(|t| t.0 == veh).map(|t| t.2).max().unwrap_or(0)).sum::<i64>();
        assert!(old_c_ko > 100_000_000, "old c_ko {old_c_ko}");
        let p =
            TripProblem { vehicles: nv, must: vec![false; nr], edges, k_max: 1, c_ko: None, needs_trip: Vec::new() };
        let want = solve_sparse(&SparseCosts::from_triples(nv, nr, &triples).unwrap());
        for fixing in [Fixing::Off, Fixing::On] {
            let sel = solve_trips_with(&p, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
            assert!(sel.details.proven_optimal, "seed {seed} {fixing:?}");
            assert_eq!(
                (sel.details.served, sel.details.cost),
                (want.cardinality, want.total_cost),
                "seed {seed} {fixing:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    /// Penalty magnitudes of a large fleet: each vehicle also has an expensive trip (3·10^8, as if
    /// Σ_v max_T c_vT summed over a thousand vehicles), so the old automatic `c_ko` is about 10^9,
    /// where microlp's tolerances no longer separate one second of cost. The lexicographic solve
    /// keeps every coefficient at the costs' own size and agrees with brute force.
    #[test]
    fn lexicographic_ilp_with_huge_costs(seed in any::<u64>(), huge in 100_000_000i64..500_000_000, fixing in prop_oneof![Just(Fixing::Off), Just(Fixing::On)]) {
        let mut p = random_problem(seed);
        p.c_ko = None;
        let all: Vec<usize> = (0..p.must.len()).collect();
        for veh in 0..p.vehicles {
            p.edges.push(plain(veh, &all, huge));
        }
        let sel = solve_trips_with(&p, &IlpLimits { fixing, ..IlpLimits::default() }).unwrap();
        prop_assert!(sel.details.proven_optimal);
        prop_assert_eq!((sel.details.served, sel.details.cost), brute_force_selection(&p));
    }
}

/// The typed details of a solution, read back.
fn am_details(sol: &Solution) -> AlonsoMoraDetails {
    serde_json::from_value(sol.details["alonso_mora"].clone()).expect("details deserialize")
}

fn settings(items: &[&str]) -> AlonsoMoraConfig {
    AlonsoMoraConfig::from_settings(&Settings::parse(items).unwrap()).unwrap()
}

/// A downtown batch of `vehicles` × `requests`, capacity 4, half en route.
fn downtown_batch(seed: u64, vehicles: usize, requests: usize) -> Instance {
    let net = downtown_net();
    let cfg = BatchConfig { vehicles, requests, capacity: 4, enroute: 0.5, seed, ..BatchConfig::default() };
    generate_batch(&net.spec, &net.oracle, &net.gravity, &cfg).unwrap()
}

/// On a network without the triangle inequality (a zone shortcut) the details say that the RR filter
/// and the sub-trip rule may have dropped trips (`triangle_inequality` and `rtv_complete` false); on
/// downtown, with no cut, that RTV is complete. The config is written as typed settings.
#[test]
fn details_say_when_rtv_is_heuristic() {
    let spec = common::CaseSpec { onboard: 1, assigned: 1, new: 3, tour: 1, slack: 120 };
    for seed in 0..5 {
        let inst = common::build_case(seed, &spec, &common::zone_oracle()).inst;
        let sol = solve(&AlonsoMora::new(lossless()), &inst).unwrap();
        assert!(sol.verified);
        let d = am_details(&sol);
        assert!(!d.triangle_inequality && !d.rtv_complete, "zone seed {seed}");
        assert_eq!(d.config, lossless());
    }
    let inst = downtown_batch(3, 6, 8);
    let d = am_details(&solve(&AlonsoMora::new(lossless()), &inst).unwrap());
    assert!(d.triangle_inequality && d.rtv_complete && d.budget_cuts.is_empty() && !d.wall_clock_cut);
    assert_eq!(d.ilp.backend, ridematch_solvers::lp::ilp_backend());
}

/// `preset=deterministic` has no wall-clock limit: two runs give the same details (timings aside) and
/// plans, and nothing is marked as cut by a wall clock.
#[test]
fn deterministic_preset_is_reproducible() {
    let cfg = settings(&["preset=deterministic"]);
    assert_eq!((cfg.rtv_time_budget_s, cfg.ilp_time_limit_s), (None, None));
    assert!(cfg.max_trips_per_vehicle.is_some() && cfg.ilp_max_columns.is_some());
    let inst = downtown_batch(5, 25, 40);
    let run = || {
        let sol = solve(&AlonsoMora::new(cfg), &inst).unwrap();
        let mut d = sol.details["alonso_mora"].clone();
        d.as_object_mut().unwrap().remove("timing_s");
        (sol.vehicles.clone(), d, am_details(&sol).wall_clock_cut)
    };
    let (a, b) = (run(), run());
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert!(!a.2);
}

/// The deterministic ILP limits cut visibly: with at most 1 trip sent to the backend and 1 node of
/// branch and bound, every part of two or more vehicles is cut (`column-cap` or `node-limit`, with
/// its part and size), the result is not claimed optimal, stays valid and is no worse than the greedy.
#[test]
fn ilp_work_limits_are_recorded() {
    let inst = downtown_batch(2, 12, 20);
    for fixing in ["off", "on"] {
        let cfg = settings(&[
            "ilp_max_columns=1",
            "ilp_node_limit=1",
            "rtv_time_budget_s=unlimited",
            &format!("ilp_fixing={fixing}"),
        ]);
        let sol = solve(&AlonsoMora::new(cfg), &inst).unwrap();
        assert!(sol.verified);
        let d = am_details(&sol);
        let multi = d.ilp.parts - d.ilp.parts_by_enumeration;
        assert!(multi > 0, "the batch has a part with two vehicles");
        assert!(!d.ilp.proven_optimal && !d.ilp.cuts.is_empty() && !d.wall_clock_cut, "{fixing}");
        // The typed termination: cut by the deterministic ILP limits only, so reproducible.
        assert!(sol.termination.is_cut() && !sol.termination.is_wall_clock(), "{:?}", sol.termination);
        assert!(
            sol.termination.limits().iter().all(|l| matches!(l, Limit::ColumnCap | Limit::NodeLimit)),
            "{:?}",
            sol.termination
        );
        for c in &d.ilp.cuts {
            assert!(c.columns > 1 && c.part < d.ilp.parts, "{c:?}");
            let reason = serde_json::to_value(c.reason).unwrap();
            assert!(reason == json!("column-cap") || reason == json!("node-limit"), "{reason}");
        }
        assert!(d.ilp.objective <= d.ilp.greedy.objective);
        let full = am_details(&solve(&AlonsoMora::new(settings(&["rtv_time_budget_s=unlimited"])), &inst).unwrap());
        assert!(full.ilp.proven_optimal && full.ilp.cuts.is_empty() && full.ilp.objective <= d.ilp.objective);
    }
    let full = solve(&AlonsoMora::new(settings(&["rtv_time_budget_s=unlimited"])), &inst).unwrap();
    assert_eq!(full.termination, Termination::Complete);
}

/// `preset=exact` takes the limits set with it: an RTV budget and an ILP time limit bound the run; a
/// budget that cuts is recorded as a wall-clock cut and the answer stays valid.
#[test]
fn exact_preset_honours_user_limits() {
    let cfg =
        settings(&["preset=exact", "ilp_time_limit_s=30", "rtv_time_budget_s=0.0001", "max_trips_per_vehicle=50"]);
    assert_eq!(
        (cfg.ilp_time_limit_s, cfg.rtv_time_budget_s, cfg.max_trips_per_vehicle),
        (Some(30.0), Some(0.0001), Some(50))
    );
    assert_eq!(cfg.cost, RouteCost::Drive);
    assert!(cfg.rv_max_vehicles_per_request.is_none() && !cfg.trip_size_by_capacity);
    let inst = downtown_batch(4, 20, 40);
    let sol = solve(&AlonsoMora::new(cfg), &inst).unwrap();
    assert!(sol.verified);
    let d = am_details(&sol);
    assert!(!d.budget_cuts.is_empty() && !d.rtv_complete);
    assert!(d.budget_cuts.iter().all(|c| c.vehicle < 20 && c.size >= 1));
    assert_eq!(
        d.wall_clock_cut,
        d.budget_cuts.iter().any(|c| c.reason == ridematch::matching::alonso_mora::CutReason::TimeBudget)
    );
    assert_eq!(sol.termination.limits().contains(&Limit::TimeBudget), d.wall_clock_cut, "{:?}", sol.termination);
    assert_eq!(
        sol.termination.limits().contains(&Limit::TripCap),
        d.budget_cuts.iter().any(|c| c.reason == ridematch::matching::alonso_mora::CutReason::TripCap)
    );
}

/// A batch on the zone network (`common::zone_oracle`: node 0 → zone 20 → node 19 takes 2 s, but no
/// path may pass through the zone, so 0 → 19 takes 140 s) where vehicle 0 (at 0, t = 100) carries
/// rider 0 to 19 (due at 150) and holds request 1 (zone 20 → 19): its plan, through the zone, drops
/// rider 0 at 102; rider 0 alone would arrive at 240. Vehicle 1 waits at the zone and could take
/// request 1 more cheaply.
fn no_empty_trip_batch() -> Instance {
    let file: ridematch::model::InstanceFile = serde_json::from_value(json!({
        "format": "ridematch-instance", "version": 1, "network": "grid:4x5+zone", "now": 100,
        "requests": [
            {"id": 0, "origin": 5, "destination": 19, "request_time": 0, "earliest_departure": 0,
             "latest_departure": 50, "latest_arrival": 150},
            {"id": 1, "origin": 20, "destination": 19, "request_time": 100, "earliest_departure": 100,
             "latest_departure": 130, "latest_arrival": 200}
        ],
        "vehicles": [
            {"id": 0, "capacity": 4, "anchor": 0, "anchor_time": 100, "onboard": [0], "assigned": [1],
             "plan": [{"request": 1, "kind": "pickup"}, {"request": 0, "kind": "dropoff"},
                      {"request": 1, "kind": "dropoff"}]},
            {"id": 1, "capacity": 4, "anchor": 20, "anchor_time": 100}
        ]
    }))
    .unwrap();
    Instance::new(file, common::zone_oracle()).unwrap()
}

/// Issue 20, defect 6: a vehicle whose onboard riders cannot be dropped off without a pickup (zone
/// networks lack the triangle inequality) has no empty trip. Alonso-Mora used to refuse the whole
/// batch ("its onboard passengers cannot all be dropped off in time", 15 of 81 failed updates on an
/// Anaheim run); now the ILP gives that vehicle one of its trips, here its status quo, although
/// vehicle 1 could take request 1 more cheaply.
#[test]
fn a_vehicle_without_an_empty_trip_keeps_a_trip() {
    let inst = no_empty_trip_batch();
    let v0 = inst.vehicle(v(0));
    assert!(check_plan(&inst, v0.id, &v0.plan, Holding::Own).is_ok(), "the status quo is feasible");
    assert!(check_plan(&inst, v0.id, &[Stop::dropoff(r(0))], Holding::Reassignable).is_err(), "rider 0 alone is late");
    for preset in ["published", "exact", "deterministic"] {
        let cfg = settings(&[&format!("preset={preset}")]);
        let g = trip_graph(&inst, &cfg).unwrap();
        assert!(g.empty[0].1.is_none() && g.empty[1].1.is_some(), "{preset}");
        assert_eq!(trip_problem(&inst, &cfg, &g).needs_trip, [0], "{preset}");
        let sol = solve(&AlonsoMora::new(cfg), &inst).unwrap();
        assert!(sol.verified, "{preset}");
        assert_eq!(plan_of(&sol, v(0)), v0.plan, "{preset}");
        assert!(plan_of(&sol, v(1)).is_empty(), "{preset}");
        let d = am_details(&sol);
        assert_eq!((d.without_empty_trip, d.ilp.served, d.must_serve), (1, 1, 1), "{preset}");
    }
}

/// The ILP's "exactly one trip" for a vehicle without an empty trip, on an abstract problem: the
/// must-serve request 0 is cheaper on vehicle 1, but vehicle 0 must take a trip and has only that one.
/// Every solver path (enumeration, backend, fixing) and both objectives agree; the served count does
/// not count the vehicles' rows.
#[test]
fn needs_trip_forces_one_trip_per_such_vehicle() {
    let sq = TripEdge { status_quo: true, ..edge(0, &[0], 5) };
    let free = TripProblem {
        vehicles: 2,
        must: vec![true],
        edges: vec![sq, edge(1, &[0], 0)],
        k_max: 1,
        c_ko: None,
        needs_trip: Vec::new(),
    };
    let forced = TripProblem { needs_trip: vec![0], ..free.clone() };
    for c_ko in [None, Some(100)] {
        for fixing in [Fixing::Off, Fixing::On] {
            let limits = IlpLimits { fixing, ..IlpLimits::default() };
            let a = solve_trips_with(&TripProblem { c_ko, ..free.clone() }, &limits).unwrap();
            assert_eq!((a.chosen, a.details.served, a.details.cost), (vec![1], 1, 0), "{c_ko:?} {fixing:?}");
            let b = solve_trips_with(&TripProblem { c_ko, ..forced.clone() }, &limits).unwrap();
            assert_eq!((b.chosen, b.details.served, b.details.cost), (vec![0], 1, 5), "{c_ko:?} {fixing:?}");
            assert_eq!(b.details.greedy.served, 1);
        }
    }
    assert_eq!(greedy(&free), (vec![1], false));
    assert_eq!(greedy(&forced), (vec![0], true));
}
