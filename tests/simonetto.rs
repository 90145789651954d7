//! Simonetto, Monteil & Gambella's baseline (issue 6; BASELINES.md §2, SMG-LAP), through the public API:
//! `matching::by_name("simonetto", settings)` and `matching::solve`, whose solution carries the checker's
//! verdict and the record `details["simonetto"]["rounds"][k] = {links, assigned: [[request, vehicle,
//! cost]]}` (`links` = number of quotes, i.e. priced candidate pairs, of round `k`).
//!
//! - Hand examples of BASELINES.md §2.11 (Examples A, D, I′) and §1.10 (Example A's and H's
//!   rebalancing), on the line metric `tt(a, b) = |a − b|` of §0.1 (`common/line.rs`). Every expected
//!   value is quoted from the spec and re-derived in the comment next to it.
//! - Property tests on generated batches (grids and downtown, en-route vehicles, capacity 1..6): the
//!   invariants of §2.11, quotes recomputed independently, the LAP against brute force over all
//!   matchings, determinism, equality with GMOMatch (Step 2 off, one main iteration), rebalancing
//!   against brute force.

#[path = "common/line.rs"]
mod line;

use line::Line;
#[path = "common/nets.rs"]
mod nets;

use nets::{net_for, Net};
use proptest::prelude::*;
use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::model::{Instance, NodeId, RequestId, Seconds, Solution, Stop, Timing, VehicleId};
use ridematch::network::{downtown, grid, TravelTimes};
use ridematch::routing::{best_route, insert_request, PlanView, RouteCost, SearchStats};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------------

/// Runs `algo` with `settings` through `by_name` and `solve`; asserts the checker's verdict.
fn run(algo: &str, settings: &[String], inst: &Instance) -> Solution {
    let s = Settings::parse(settings).expect("valid settings");
    let m = by_name(algo, &s).expect("known algorithm and settings");
    let sol = solve(m.as_ref(), inst).expect("the matcher runs");
    assert!(sol.verified, "{algo} {settings:?}: the checker rejects the plans");
    let report = check_solution(inst, &sol, ridematch::routing::Holding::Own);
    assert!(report.ok(), "{algo} {settings:?}: {:?}", report.problems);
    sol
}

fn smg(settings: &[&str], inst: &Instance) -> Solution {
    run("simonetto", &settings.iter().map(ToString::to_string).collect::<Vec<_>>(), inst)
}

fn record(sol: &Solution) -> &Value {
    sol.details.get("simonetto").expect("details[\"simonetto\"]")
}

fn rounds(sol: &Solution) -> &Vec<Value> {
    record(sol)["rounds"].as_array().expect("rounds")
}

/// `(request, vehicle, cost)` of round `k`, sorted.
fn assigned(sol: &Solution, k: usize) -> Vec<(u32, u32, i64)> {
    let mut out: Vec<(u32, u32, i64)> = rounds(sol)[k]["assigned"]
        .as_array()
        .expect("assigned")
        .iter()
        .map(|t| (t[0].as_u64().unwrap() as u32, t[1].as_u64().unwrap() as u32, t[2].as_i64().unwrap()))
        .collect();
    out.sort_unstable();
    out
}

fn links(sol: &Solution, k: usize) -> u64 {
    rounds(sol)[k]["links"].as_u64().expect("links")
}

/// Vehicle `v`'s plan in the solution as `(stop, position on the line, service time)`.
fn plan(sol: &Solution, ln: &Line, v: VehicleId) -> Vec<(Stop, i64, Seconds)> {
    sol.vehicles.iter().find(|sv| sv.id == v).map_or_else(Vec::new, |sv| {
        sv.stops.iter().map(|s| (Stop { request: s.request, kind: s.kind }, ln.pos(s.node), s.time)).collect()
    })
}

/// The plan of every vehicle in the solution (empty when not listed), in vehicle order.
fn plans(inst: &Instance, sol: &Solution) -> Vec<Vec<Stop>> {
    let mut out = vec![Vec::new(); inst.vehicles().len()];
    for sv in &sol.vehicles {
        out[sv.id.index()] = sv.stops.iter().map(|s| Stop { request: s.request, kind: s.kind }).collect();
    }
    out
}

/// The rebalancing moves `(vehicle, target node)` (absent from the details when there are none).
fn moves(sol: &Solution) -> Vec<(VehicleId, NodeId)> {
    sol.details.get("rebalancing").map_or_else(Vec::new, |m| {
        m.as_array()
            .unwrap()
            .iter()
            .map(|p| (VehicleId(p[0].as_u64().unwrap() as u32), NodeId(p[1].as_u64().unwrap() as u32)))
            .collect()
    })
}

fn p(r: RequestId) -> Stop {
    Stop::pickup(r)
}
fn d(r: RequestId) -> Stop {
    Stop::dropoff(r)
}

/// `c_ko` of BASELINES.md §2.11 Example A.
const C_KO: i64 = 1000;

/// The line used by every hand example: positions −5..=35 cover Examples A, D, H and I.
const LO: i64 = -5;
const HI: i64 = 35;

// ---------------------------------------------------------------------------------------------------
// Hand examples (BASELINES.md §2.11)
// ---------------------------------------------------------------------------------------------------

/// Example A's requests (§1.10 table): Ω = 3, Δ = 6, all revealed at 0, pickup window `[0, 3]`,
/// `latest_dropoff = direct + 6`. Returns r1..r4.
fn example_a_requests(ln: &mut Line) -> [RequestId; 4] {
    [
        ln.request(1, 5, 0, 3, 10),   // r1: direct 4, t_star 4
        ln.request(2, 6, 0, 3, 10),   // r2: direct 4, t_star 4
        ln.request(9, 4, 0, 3, 11),   // r3: direct 5, t_star 5
        ln.request(12, 17, 0, 3, 11), // r4: direct 5, t_star 5
    ]
}

/// Example A, batch at t = 0: vehicles of capacity 2, empty, `t_anchor = 0`, at 0, 10 and 30.
fn example_a_t0() -> (Line, Instance, [RequestId; 4], [VehicleId; 3]) {
    let mut ln = Line::new(LO, HI, 0);
    let r = example_a_requests(&mut ln);
    let v = [ln.vehicle(0, 0, 2), ln.vehicle(10, 0, 2), ln.vehicle(30, 0, 2)];
    let inst = ln.build();
    (ln, inst, r, v)
}

/// Quote of `(v, r)` recomputed by exact routing (`best_route` over the committed requests and `r`),
/// incremental under `cost` (BASELINES.md §2.4, exact mode).
fn exact_quote(inst: &Instance, v: VehicleId, r: RequestId, cost: RouteCost) -> Option<Seconds> {
    let veh = inst.vehicle(v);
    let base = PlanView::new(inst, v, &veh.plan).expect("feasible plan").cost(cost);
    let mut pick = veh.assigned.clone();
    pick.push(r);
    best_route(inst, v, &pick, cost).map(|b| b.cost - base)
}

/// §2.11 Example A, batch at t = 0 (cost = incremental delay, the spec's default, set explicitly):
/// the quotes equal AM's RV edges (v1,r1)=1, (v1,r2)=2, (v2,r3)=1, (v2,r4)=2 and nothing else; the
/// LAP takes v1←r1, v2←r3 (objective 1 + 1 + 2·c_ko = 2002), r2 and r4 unmatched: unlike AM, r1 and
/// r2 are not grouped in one batch.
#[test]
fn example_a_batch_t0() {
    let (ln, inst, [r1, r2, r3, r4], [v1, v2, v3]) = example_a_t0();
    // The quote table (§1.10 "RV edges (incremental delay)"): e.g. (v1, r2) = pick at 2 (t2), drop at 6
    // (t6), delay 6 − 4 = 2; (v2, r4) = 10→12 (t2), →17 (t7), delay 7 − 5 = 2.
    let q = |v, r| exact_quote(&inst, v, r, RouteCost::Delay);
    assert_eq!((q(v1, r1), q(v1, r2), q(v2, r3), q(v2, r4)), (Some(1), Some(2), Some(1), Some(2)));
    let sol = smg(&["cost=delay"], &inst);
    assert_eq!(rounds(&sol).len(), 1);
    // Context mapping keeps exactly those four pairs: v1→9 and v1→12, v2→1 and v2→2 arrive after 3,
    // v3 (at 30) reaches nothing by 3.
    assert_eq!(links(&sol, 0), 4);
    assert_eq!(assigned(&sol, 0), vec![(r1.0, v1.0, 1), (r3.0, v2.0, 1)]);
    let total: i64 = assigned(&sol, 0).iter().map(|a| a.2).sum();
    assert_eq!(total + C_KO * sol.unserved.len() as i64, 2002, "§2.11: objective 2002");
    assert_eq!(sol.served, vec![r1, r3]);
    assert_eq!(sol.unserved, vec![r2, r4]);
    // Plans: v1 P1@1(t1) D1@5(t5); v2 P3@9(t1) D3@4(t6); v3 keeps its empty plan.
    assert_eq!(plan(&sol, &ln, v1), vec![(p(r1), 1, 1), (d(r1), 5, 5)]);
    assert_eq!(plan(&sol, &ln, v2), vec![(p(r3), 9, 1), (d(r3), 4, 6)]);
    assert_eq!(plan(&sol, &ln, v3), vec![]);
    // The default configuration is the same cost (§2.8: incremental total delay).
    assert_eq!(record(&smg(&[], &inst))["rounds"], record(&sol)["rounds"]);
    // No rebalancing unless asked (§2.7: default off).
    assert!(moves(&sol).is_empty());
}

/// §1.10 Example A "rebalancing: V_idle = {v3}, R_ko = {r4}: v3 → node 12, cost 18". Under SMG the
/// unmatched set after the t = 0 batch is {r2, r4} (above); v3 → 2 would cost 28 > 18, so the move
/// is still v3 → 12.
#[test]
fn example_a_batch_t0_rebalancing() {
    let (ln, inst, [r1, _, r3, _], [v1, v2, v3]) = example_a_t0();
    let sol = smg(&["cost=delay", "rebalancing=on"], &inst);
    assert_eq!(assigned(&sol, 0), vec![(r1.0, v1.0, 1), (r3.0, v2.0, 1)]);
    assert_eq!(moves(&sol), vec![(v3, ln.node(12))]);
}

/// §2.11 Example A, batch at t = 1: v1 at node 1 with r1 on board (picked at t1), v2 at 9 with r3 on
/// board, v3 at 30; r2 and r4 carried over. Quote (v1, r2) = 2 with plan P2@2(t2) D1@5(t5) D2@6(t6)
/// (delay (5−4) + (6−4) = 3 against D1's 1); insertion and exact agree; (v2, r4) is filtered out by
/// context mapping (9→12 arrives at t4 > 3). LAP: v1←r2; r4 unserved.
#[test]
fn example_a_batch_t1() {
    let mut ln = Line::new(LO, HI, 1);
    let [r1, r2, r3, r4] = example_a_requests(&mut ln);
    let v1 = ln.vehicle(1, 1, 2);
    let v2 = ln.vehicle(9, 1, 2);
    let v3 = ln.vehicle(30, 1, 2);
    ln.onboard(v1, r1);
    ln.plan(v1, vec![d(r1)]);
    ln.onboard(v2, r3);
    ln.plan(v2, vec![d(r3)]);
    let inst = ln.build();
    assert_eq!(inst.pool(), &[r2, r4]);
    // Exact (default, 3 stops ≤ 8) and insertion (max_exact_stops = 0) give the same quote and plan.
    for exact in ["max_exact_stops=8", "max_exact_stops=0"] {
        let sol = smg(&["cost=delay", exact], &inst);
        assert_eq!(links(&sol, 0), 1, "{exact}: only (v1, r2) survives context mapping");
        assert_eq!(assigned(&sol, 0), vec![(r2.0, v1.0, 2)], "{exact}");
        assert_eq!(plan(&sol, &ln, v1), vec![(p(r2), 2, 2), (d(r1), 5, 5), (d(r2), 6, 6)], "{exact}");
        // Unmatched vehicles keep their plans: v2 drops r3 at 4 (9→4 from t1: t6); v3 stays empty.
        assert_eq!(plan(&sol, &ln, v2), vec![(d(r3), 4, 6)], "{exact}");
        assert_eq!(plan(&sol, &ln, v3), vec![], "{exact}");
        assert_eq!(sol.served, vec![r2]);
        assert_eq!(sol.unserved, vec![r4]);
    }
    // The same under `context = now`: every anchor time is now = 1 here.
    let sol = smg(&["cost=delay", "context=now"], &inst);
    assert_eq!(assigned(&sol, 0), vec![(r2.0, v1.0, 2)]);
}

/// §2.11 Example D instance: v at 0, capacity 3, on board a (dest 10, t_star 10, deadline 25) and c
/// (dest −2, t_star 2, deadline 25), plan D_c(t2) D_a(t14); new b: 5→7, pickup window [0, 5],
/// latest drop-off 8, t_star 2. Onboard passengers were picked up at 0 at time 0, so t_star =
/// 0 + direct.
fn example_d() -> (Line, Instance, [RequestId; 3], VehicleId) {
    let mut ln = Line::new(LO, HI, 0);
    let a = ln.request(0, 10, 0, 0, 25);
    let c = ln.request(0, -2, 0, 0, 25);
    let b = ln.request(5, 7, 0, 5, 8);
    let v = ln.vehicle(0, 0, 3);
    ln.onboard(v, a);
    ln.onboard(v, c);
    ln.plan(v, vec![d(c), d(a)]);
    let inst = ln.build();
    (ln, inst, [a, c, b], v)
}

/// §2.11 Example D, exact routing (4 stops ≤ max_exact_stops = 8): the only feasible order is
/// P_b(t5) D_b(t7) D_a(t10) D_c(t22), delay 5 + 0 + 20 = 25 against the current 4: quote +21; under
/// drive 22 against 14: quote +8.
#[test]
fn example_d_exact_routing_finds_the_quote() {
    let (ln, inst, [a, c, b], v) = example_d();
    let current = PlanView::new(&inst, v, &inst.vehicle(v).plan).unwrap();
    assert_eq!((current.cost(RouteCost::Delay), current.cost(RouteCost::Drive)), (4, 14));
    for (cost, quote) in [("delay", 21), ("drive", 8)] {
        let sol = smg(&[&format!("cost={cost}"), "max_exact_stops=8"], &inst);
        assert_eq!(assigned(&sol, 0), vec![(b.0, v.0, quote)], "cost = {cost}");
        assert_eq!(plan(&sol, &ln, v), vec![(p(b), 5, 5), (d(b), 7, 7), (d(a), 10, 10), (d(c), -2, 22)]);
        assert_eq!(sol.served, vec![b]);
    }
}

/// §2.11 Example D, insertion mode (max_exact_stops = 3 < 4 stops): keeping D_c before D_a, picking b
/// first delays a to t28 > 25, and any pickup after D_c reaches 5 at t9 > 5: no edge, b unserved, the
/// plan unchanged.
#[test]
fn example_d_insertion_has_no_edge() {
    let (ln, inst, [a, c, b], v) = example_d();
    let view = PlanView::new(&inst, v, &inst.vehicle(v).plan).unwrap();
    assert_eq!(insert_request(&view, b, RouteCost::Delay, &mut SearchStats::default()), None);
    let sol = smg(&["cost=delay", "max_exact_stops=3"], &inst);
    assert!(rounds(&sol).is_empty(), "no quote, so no assignment round: {:?}", record(&sol));
    assert_eq!(sol.served, vec![]);
    assert_eq!(sol.unserved, vec![b]);
    assert_eq!(plan(&sol, &ln, v), vec![(d(c), -2, 2), (d(a), 10, 14)]);
}

/// §2.11 Example I′ (instance of §1.10 Example I): Ω = 4, Δ = 6; r1: 3→6 (latest drop-off 9) committed
/// to v1 (plan P1@3 D1@6), r2: 1→−3 (latest drop-off 10) new; v1 at 0, v2 at 6, capacity 2. v1 cannot
/// add r2, every order misses a window: P2 D2 first reaches 3 at t11 (latest pickup 4); P2 P1 D1 D2
/// drops r2 at t15 (latest 10); P2 P1 D2 D1 drops r1 at t18 (latest 9); P1 first reaches 1 at t5
/// (latest 4). v2 fails context mapping (6→1 at t5 > 4). So: no quote, r2 unserved, r1 stays on v1
/// (no reassignment).
#[test]
fn example_i_prime_no_reassignment() {
    let mut ln = Line::new(LO, HI, 0);
    let r1 = ln.request(3, 6, 0, 4, 9);
    let r2 = ln.request(1, -3, 0, 4, 10);
    let v1 = ln.vehicle(0, 0, 2);
    let v2 = ln.vehicle(6, 0, 2);
    ln.assign(v1, r1);
    ln.plan(v1, vec![p(r1), d(r1)]);
    let inst = ln.build();
    assert_eq!(inst.pool(), &[r2]);
    assert_eq!(exact_quote(&inst, v1, r2, RouteCost::Delay), None);
    let sol = smg(&["cost=delay"], &inst);
    assert!(rounds(&sol).is_empty(), "no quote: {:?}", record(&sol));
    assert_eq!(sol.unserved, vec![r2]);
    assert!(!sol.assigned_reassignable);
    assert_eq!(plan(&sol, &ln, v1), vec![(p(r1), 3, 3), (d(r1), 6, 6)]);
    assert_eq!(plan(&sol, &ln, v2), vec![]);
}

/// §1.10 Example H (rebalancing 2×2), used by §2.7: idle v3 at 30 and v4 at 0, unserved requests with
/// origins 12 and 20 (pickup window [0, 0]: nobody reaches them, so both stay unserved). Optimum
/// v3 → 20, v4 → 12, total 10 + 12 = 22 (the alternative 18 + 20 = 38). With v4 busy (a passenger on
/// board), only v3 is idle: v3 → 20 (cost 10 < 18).
#[test]
fn example_h_rebalancing() {
    for v4_busy in [false, true] {
        let mut ln = Line::new(LO, HI, 0);
        let ra = ln.request(12, 14, 0, 0, 10);
        let rb = ln.request(20, 22, 0, 0, 10);
        let v3 = ln.vehicle(30, 0, 2);
        let v4 = ln.vehicle(0, 0, 2);
        if v4_busy {
            let onboard = ln.request(0, 5, 0, 0, 100);
            ln.onboard(v4, onboard);
            ln.plan(v4, vec![d(onboard)]);
        }
        let inst = ln.build();
        let sol = smg(&["rebalancing=on"], &inst);
        assert_eq!(sol.unserved, vec![ra, rb]);
        let expected = if v4_busy { vec![(v3, ln.node(20))] } else { vec![(v3, ln.node(20)), (v4, ln.node(12))] };
        assert_eq!(moves(&sol), expected, "v4 busy: {v4_busy}");
        // Off by default.
        assert!(moves(&smg(&[], &inst)).is_empty());
    }
}

// ---------------------------------------------------------------------------------------------------
// Generated batches
// ---------------------------------------------------------------------------------------------------

/// Network `k`: 0..=3 small grids (3×3, 3×4, 4×4, 5×5; 20 s links), 4 downtown. Built once.
fn network(k: usize) -> &'static Net {
    static NETS: OnceLock<Vec<Net>> = OnceLock::new();
    &NETS.get_or_init(|| {
        let mut v: Vec<Net> = [(3, 3), (3, 4), (4, 4), (5, 5)]
            .iter()
            .map(|&(r, c)| net_for(&format!("grid:{r}x{c}"), &grid(r, c)))
            .collect();
        v.push(net_for("downtown", &downtown()));
        v
    })[k]
}

/// A generated batch: network, demand model and generator config.
#[derive(Clone, Debug)]
struct Batch {
    net: usize,
    gravity: bool,
    cfg: BatchConfig,
}

impl Batch {
    fn instance(&self) -> Instance {
        let n = network(self.net);
        let sampler = if self.gravity { &n.gravity } else { &n.uniform };
        generate_batch(&n.spec, &n.oracle, sampler, &self.cfg).expect("generated batch")
    }
}

fn batch(
    vehicles: std::ops::RangeInclusive<usize>,
    requests: std::ops::RangeInclusive<usize>,
    flexibility: std::ops::RangeInclusive<Seconds>,
    enroute: std::ops::RangeInclusive<f64>,
) -> impl Strategy<Value = Batch> {
    (0usize..=4, any::<bool>(), vehicles, requests, 1u32..=6, enroute, flexibility, any::<u64>()).prop_map(
        |(net, gravity, vehicles, requests, capacity, enroute, flexibility_s, seed)| Batch {
            net,
            gravity,
            cfg: BatchConfig { vehicles, requests, capacity, enroute, flexibility_s, seed, ..BatchConfig::default() },
        },
    )
}

/// A Simonetto configuration under test, as `--set` items and as the rules a reimplementation needs.
#[derive(Clone, Debug)]
struct Smg {
    /// `cost = delay|drive|duration|total`.
    cost: &'static str,
    /// `max_exact_stops`: 0 forces insertion everywhere.
    max_exact: usize,
    /// `context = anchor|now`.
    context_now: bool,
    /// `occupancy = count` (a free seat by count) or `timeline`.
    seat_count: bool,
}

impl Smg {
    fn settings(&self, extra: &[&str]) -> Vec<String> {
        let mut s = vec![
            format!("cost={}", self.cost),
            format!("max_exact_stops={}", self.max_exact),
            format!("context={}", if self.context_now { "now" } else { "anchor" }),
            format!("occupancy={}", if self.seat_count { "count" } else { "timeline" }),
        ];
        s.extend(extra.iter().map(ToString::to_string));
        s
    }

    fn route_cost(&self) -> RouteCost {
        match self.cost {
            "delay" => RouteCost::Delay,
            "drive" => RouteCost::Drive,
            _ => RouteCost::Duration,
        }
    }

    fn incremental(&self) -> bool {
        self.cost != "total"
    }

    /// Every quote `(pool index, vehicle) → c_vr` of the first round, recomputed from BASELINES.md
    /// §2.3–§2.4 with the public routing API: context mapping by reachability within the pickup window
    /// (from the anchor time, or from now), the seat-count filter, then exact routing (`best_route`) when
    /// the new plan has at most `max_exact` stops, else insertion (`insert_request`) into the current plan.
    fn quotes(&self, inst: &Instance) -> BTreeMap<(usize, VehicleId), Seconds> {
        let tt = inst.oracle();
        let cost = self.route_cost();
        let mut out = BTreeMap::new();
        for (k, &r) in inst.pool().iter().enumerate() {
            let req = inst.request(r);
            for veh in inst.vehicles() {
                let start = if self.context_now { inst.now() } else { veh.anchor_time };
                if start + tt.tt_or_inf(veh.anchor, req.origin) > req.latest_departure {
                    continue;
                }
                let seats: u32 = veh.onboard.iter().chain(&veh.assigned).map(|&q| inst.request(q).pax).sum();
                if self.seat_count && seats >= veh.capacity {
                    continue;
                }
                let view = PlanView::new(inst, veh.id, &veh.plan).expect("validated plans are feasible");
                let new = if veh.plan.len() + 2 <= self.max_exact {
                    let mut pick = veh.assigned.clone();
                    pick.push(r);
                    best_route(inst, veh.id, &pick, cost).map(|b| b.cost)
                } else {
                    insert_request(&view, r, cost, &mut SearchStats::default()).map(|p| p.cost)
                };
                if let Some(c) = new {
                    out.insert((k, veh.id), if self.incremental() { c - view.cost(cost) } else { c });
                }
            }
        }
        out
    }
}

fn smg_config() -> impl Strategy<Value = Smg> {
    (prop::sample::select(vec!["delay", "drive", "duration", "total"]), prop::sample::select(vec![0usize, 4, 6, 8]))
        .prop_flat_map(|(cost, max_exact)| {
            (any::<bool>(), any::<bool>()).prop_map(move |(context_now, seat_count)| Smg {
                cost,
                max_exact,
                context_now,
                seat_count,
            })
        })
}

/// The solution without its wall-clock times, as JSON.
fn without_timing(sol: &Solution) -> String {
    let mut s = sol.clone();
    s.timing = Timing::default();
    serde_json::to_string(&s).unwrap()
}

/// Invariants 1–4 and 7 of BASELINES.md §2.11 and determinism, for `rounds` rounds.
fn check_invariants(inst: &Instance, cfg: &Smg, n_rounds: usize) -> Result<Solution, TestCaseError> {
    let settings = cfg.settings(&[&format!("rounds={n_rounds}")]);
    let sol = run("simonetto", &settings, inst); // checker: `verified` and `check_solution`
    let new_plans = plans(inst, &sol);
    let pool: BTreeSet<RequestId> = inst.pool().iter().copied().collect();
    let mut gained: BTreeMap<VehicleId, BTreeSet<RequestId>> = BTreeMap::new();
    for v in inst.vehicles() {
        let plan = &new_plans[v.id.index()];
        let held: BTreeSet<RequestId> = v.onboard.iter().chain(&v.assigned).copied().collect();
        let served: BTreeSet<RequestId> = plan.iter().map(|s| s.request).collect();
        // Invariant 2: requests assigned earlier (and onboard ones) keep their vehicle.
        prop_assert!(held.is_subset(&served), "{}: lost {:?}", v.id, held.difference(&served).collect::<Vec<_>>());
        let new: BTreeSet<RequestId> = served.difference(&held).copied().collect();
        prop_assert!(new.is_subset(&pool));
        // Invariant 1: at most one new request per vehicle per round.
        prop_assert!(new.len() <= n_rounds, "{} gained {:?} in {} round(s)", v.id, new, n_rounds);
        // Invariant 3: vehicles that gained nothing keep their plans, stop for stop.
        if new.is_empty() {
            prop_assert_eq!(plan, &v.plan, "{} was not matched but its plan changed", v.id);
        }
        gained.insert(v.id, new);
    }
    // The record agrees with the plans, and each round is a matching (invariant 7).
    let mut recorded: BTreeMap<VehicleId, BTreeSet<RequestId>> = BTreeMap::new();
    prop_assert!(rounds(&sol).len() <= n_rounds);
    for k in 0..rounds(&sol).len() {
        let a = assigned(&sol, k);
        prop_assert!(!a.is_empty(), "a round is recorded only when it assigns");
        let vs: BTreeSet<u32> = a.iter().map(|x| x.1).collect();
        let rs: BTreeSet<u32> = a.iter().map(|x| x.0).collect();
        prop_assert_eq!(vs.len(), a.len(), "round {}: a vehicle twice", k);
        prop_assert_eq!(rs.len(), a.len(), "round {}: a request twice", k);
        prop_assert!(links(&sol, k) >= a.len() as u64);
        for &(r, v, c) in &a {
            prop_assert!(recorded.entry(VehicleId(v)).or_default().insert(RequestId(r)), "R{} assigned twice", r);
            // Invariant 5: insertion-mode incremental quotes are never negative (§0.6 (c)).
            if cfg.max_exact == 0 && cfg.incremental() {
                prop_assert!(c >= 0, "insertion quote {} < 0 for (v{}, r{})", c, v, r);
            }
        }
    }
    let none = BTreeSet::new();
    for (v, new) in &gained {
        prop_assert_eq!(new, recorded.get(v).unwrap_or(&none), "{}", v);
    }
    let served: BTreeSet<RequestId> = sol.served.iter().copied().collect();
    let all_new: BTreeSet<RequestId> = gained.values().flatten().copied().collect();
    prop_assert_eq!(served, all_new);
    // Determinism: the same input gives the same solution, timing aside.
    let again = run("simonetto", &settings, inst);
    prop_assert_eq!(without_timing(&sol), without_timing(&again));
    Ok(sol)
}

/// The LAP optimum by brute force over every matching of the quoted pairs: maximum cardinality, then
/// minimum total cost (BASELINES.md §2.5 with the lexicographic-safe `c_ko`).
fn brute_force_lap(n_req: usize, quotes: &BTreeMap<(usize, VehicleId), Seconds>) -> (usize, Seconds) {
    fn go(
        k: usize,
        n_req: usize,
        used: &mut BTreeSet<VehicleId>,
        quotes: &BTreeMap<(usize, VehicleId), Seconds>,
        acc: (usize, Seconds),
        best: &mut (usize, Seconds),
    ) {
        if k == n_req {
            if acc.0 > best.0 || (acc.0 == best.0 && acc.1 < best.1) {
                *best = acc;
            }
            return;
        }
        go(k + 1, n_req, used, quotes, acc, best);
        for (&(_, v), &c) in quotes.range((k, VehicleId(0))..=(k, VehicleId(u32::MAX))) {
            if used.insert(v) {
                go(k + 1, n_req, used, quotes, (acc.0 + 1, acc.1 + c), best);
                used.remove(&v);
            }
        }
    }
    let mut best = (0, 0);
    go(0, n_req, &mut BTreeSet::new(), quotes, (0, 0), &mut best);
    best
}

/// Minimum total `tt(anchor, origin)` over assignments of exactly `min(|idle|, |targets|)` distinct
/// pairs, by brute force (`None` when no such assignment exists).
fn brute_force_rebalance(idle: &[NodeId], targets: &[NodeId], tt: &TravelTimes) -> Option<Seconds> {
    fn go(i: usize, idle: &[NodeId], targets: &[NodeId], used: u32, left: usize, tt: &TravelTimes) -> Option<i64> {
        if left == 0 {
            return Some(0);
        }
        if idle.len() - i < left {
            return None;
        }
        let mut best = go(i + 1, idle, targets, used, left, tt);
        for (j, &t) in targets.iter().enumerate() {
            if used & (1 << j) == 0 {
                if let Some(c) = tt.tt(idle[i], t) {
                    if let Some(rest) = go(i + 1, idle, targets, used | (1 << j), left - 1, tt) {
                        best = Some(best.map_or(c + rest, |b: i64| b.min(c + rest)));
                    }
                }
            }
        }
        best
    }
    go(0, idle, targets, 0, idle.len().min(targets.len()), tt)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 800, failure_persistence: None, ..ProptestConfig::default() })]

    /// §2.11 invariants on larger batches (up to 10 vehicles, 12 requests), one round.
    #[test]
    fn invariants_one_round(b in batch(1..=10, 0..=12, 60..=600, 0.0..=1.0), cfg in smg_config()) {
        check_invariants(&b.instance(), &cfg, 1)?;
    }

    /// The `rounds` extension (§2.6): each round is still a matching, a vehicle gains at most one
    /// request per round.
    #[test]
    fn invariants_three_rounds(b in batch(1..=6, 0..=10, 60..=600, 0.0..=1.0), cfg in smg_config()) {
        check_invariants(&b.instance(), &cfg, 3)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    /// Quotes and LAP against independent recomputation and brute force (≤ 4 requests, ≤ 4 vehicles):
    /// the number of quotes equals the round's `links`, each assigned pair's cost equals the recomputed
    /// quote, insertion-mode quotes are ≥ 0, and the served count and total cost equal the brute-force
    /// optimum over all matchings of the quoted pairs.
    #[test]
    fn assignment_is_optimal(b in batch(1..=4, 1..=4, 60..=600, 0.0..=1.0), cfg in smg_config()) {
        let inst = b.instance();
        let sol = check_invariants(&inst, &cfg, 1)?;
        let quotes = cfg.quotes(&inst);
        if cfg.max_exact == 0 && cfg.incremental() {
            prop_assert!(quotes.values().all(|&c| c >= 0), "insertion quotes {:?}", quotes);
        }
        // Invariant 6: exact quote ≤ insertion quote, and insertion feasible ⇒ exact feasible.
        let exact = Smg { max_exact: usize::MAX, ..cfg.clone() }.quotes(&inst);
        let insertion = Smg { max_exact: 0, ..cfg.clone() }.quotes(&inst);
        for (pair, c) in &insertion {
            prop_assert!(exact.get(pair).is_some_and(|e| e <= c), "{:?}: exact {:?} vs insertion {}", pair, exact.get(pair), c);
        }
        let (count, total) = brute_force_lap(inst.pool().len(), &quotes);
        if quotes.is_empty() {
            prop_assert!(rounds(&sol).is_empty());
            prop_assert_eq!(sol.served_count, 0);
        } else {
            prop_assert_eq!(links(&sol, 0), quotes.len() as u64);
            let a = assigned(&sol, 0);
            for &(r, v, c) in &a {
                let k = inst.pool().iter().position(|x| x.0 == r).unwrap();
                prop_assert_eq!(quotes.get(&(k, VehicleId(v))), Some(&c), "quote of (v{}, r{})", v, r);
            }
            prop_assert_eq!(sol.served_count, count, "served vs brute force; quotes {:?}", quotes);
            prop_assert_eq!(a.iter().map(|x| x.2).sum::<i64>(), total, "total cost vs brute force; quotes {:?}", quotes);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    /// GMOMatch issue, test "With Step 2 off and one main iteration, GMOMatch equals Simonetto configured
    /// with the same cost": `simonetto preset=paper` (total route duration) against `gmomatch step2=off
    /// max_iterations=1`, and `simonetto preset=paper cost=duration` (incremental duration) against
    /// `gmomatch cost=marginal`: the same plans, served set, total and Step-1 record.
    #[test]
    fn equals_gmomatch_without_step2(b in batch(1..=10, 0..=12, 60..=600, 0.3..=1.0), marginal in any::<bool>()) {
        let inst = b.instance();
        let mut s_set = vec!["preset=paper".to_string()];
        let mut g_set = vec!["step2=off".to_string(), "max_iterations=1".to_string()];
        if marginal {
            s_set.push("cost=duration".into());
            g_set.push("cost=marginal".into());
        }
        let s = run("simonetto", &s_set, &inst);
        let g = run("gmomatch", &g_set, &inst);
        prop_assert_eq!(&s.vehicles, &g.vehicles);
        prop_assert_eq!(&s.served, &g.served);
        prop_assert_eq!(s.total_route_duration_s, g.total_route_duration_s);
        let g_rec = &g.details["gmomatch"];
        prop_assert!(g_rec["main_iterations"].as_u64().unwrap() <= 1);
        if rounds(&s).is_empty() {
            prop_assert_eq!(g_rec["main_iterations"].as_u64(), Some(0), "{}", g_rec);
        } else {
            prop_assert_eq!(&rounds(&s)[0]["assigned"], &g_rec["iterations"][0]["step1"]["assigned"]);
            prop_assert_eq!(&rounds(&s)[0]["links"], &g_rec["iterations"][0]["step1"]["links"]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 800, failure_persistence: None, ..ProptestConfig::default() })]

    /// Rebalancing on (§2.7 = §1.6): every move goes from an idle vehicle (no onboard passenger, empty
    /// plan after the commit) to the origin of an unserved request, each vehicle and each request at
    /// most once, `min(|V_idle|, |R_ko|)` moves when every pair is reachable, at minimum total travel
    /// time (brute force). Tight windows and few vehicles leave requests unserved.
    #[test]
    fn rebalancing_is_an_optimal_assignment(b in batch(1..=6, 0..=7, 0..=120, 0.0..=0.5), cfg in smg_config()) {
        let inst = b.instance();
        let sol = run("simonetto", &cfg.settings(&["rebalancing=on"]), &inst);
        // Rebalancing does not change the matching.
        let off = run("simonetto", &cfg.settings(&[]), &inst);
        prop_assert_eq!(&sol.vehicles, &off.vehicles);
        let mv = moves(&sol);
        let new_plans = plans(&inst, &sol);
        let idle: Vec<VehicleId> = inst
            .vehicles()
            .iter()
            .filter(|v| v.onboard.is_empty() && new_plans[v.id.index()].is_empty())
            .map(|v| v.id)
            .collect();
        let mut origins: BTreeMap<NodeId, usize> = BTreeMap::new();
        for r in &sol.unserved {
            *origins.entry(inst.request(*r).origin).or_default() += 1;
        }
        let vs: BTreeSet<VehicleId> = mv.iter().map(|m| m.0).collect();
        prop_assert_eq!(vs.len(), mv.len(), "a vehicle moves twice: {:?}", mv);
        let mut left = origins.clone();
        for &(v, n) in &mv {
            prop_assert!(idle.contains(&v), "{} is not idle", v);
            let slot = left.get_mut(&n);
            prop_assert!(slot.as_ref().is_some_and(|c| **c > 0), "{} → node {}: no unserved origin left there", v, n.0);
            *slot.unwrap() -= 1;
        }
        let tt = inst.oracle();
        let anchors: Vec<NodeId> = idle.iter().map(|&v| inst.vehicle(v).anchor).collect();
        let targets: Vec<NodeId> = sol.unserved.iter().map(|&r| inst.request(r).origin).collect();
        let reachable = anchors.iter().all(|&a| targets.iter().all(|&t| tt.tt(a, t).is_some()));
        if reachable {
            prop_assert_eq!(mv.len(), idle.len().min(targets.len()));
            let total: Seconds = mv.iter().map(|&(v, n)| tt.tt(inst.vehicle(v).anchor, n).unwrap()).sum();
            prop_assert_eq!(Some(total), brute_force_rebalance(&anchors, &targets, tt), "moves {:?}", mv);
        }
    }
}

/// The generated batches of the property tests do exercise what they claim: several quotes per request
/// and en-route vehicles matched (batches like those of `assignment_is_optimal`), unserved requests
/// with idle vehicles, so rebalancing moves (batches like those of `rebalancing_is_an_optimal_assignment`).
#[test]
fn generated_batches_cover_the_interesting_cases() {
    let mut with_moves = 0;
    let mut contested = 0;
    let mut enroute_matched = 0;
    for seed in 0..40u64 {
        let batch = |flexibility_s: Seconds, enroute: f64| Batch {
            net: (seed % 5) as usize,
            gravity: seed % 2 == 0,
            cfg: BatchConfig {
                vehicles: 4,
                requests: 4,
                capacity: 3,
                enroute,
                flexibility_s,
                seed,
                ..BatchConfig::default()
            },
        };
        let inst = batch(60 + 10 * seed as i64, 0.5).instance();
        let sol = smg(&[], &inst);
        let cfg = Smg { cost: "delay", max_exact: 8, context_now: false, seat_count: false };
        contested += usize::from(cfg.quotes(&inst).len() > inst.pool().len());
        enroute_matched += usize::from(
            rounds(&sol)
                .first()
                .is_some_and(|_| assigned(&sol, 0).iter().any(|a| !inst.vehicle(VehicleId(a.1)).plan.is_empty())),
        );
        let inst = batch(3 * seed as i64, 0.25).instance();
        with_moves += usize::from(!moves(&smg(&["rebalancing=on"], &inst)).is_empty());
    }
    assert!(with_moves >= 5, "{with_moves} batches with rebalancing moves");
    assert!(contested >= 5, "{contested} batches with more quotes than requests");
    assert!(enroute_matched >= 5, "{enroute_matched} batches matching an en-route vehicle");
}

/// Simonetto's details deserialise into the typed record and back; the settings are written as the
/// `--set` values spell them (`exact` as `{"stops": 8}` or `{"passengers": 2}`, not `"Stops(8)"`).
#[test]
fn details_are_the_typed_record() {
    use ridematch::matching::gmomatch::Occupancy;
    use ridematch::matching::simonetto::{paper_config, SimonettoConfig, SimonettoCost, SimonettoDetails};
    use ridematch::matching::{ExactRule, Reach};
    let net = network(4);
    let inst = generate_batch(
        &net.spec,
        &net.oracle,
        &net.gravity,
        &BatchConfig { vehicles: 6, requests: 10, seed: 5, ..BatchConfig::default() },
    )
    .unwrap();
    for (settings, want) in [
        (vec![], SimonettoConfig::default()),
        (vec!["preset=paper"], paper_config()),
        (
            vec!["cost=drive", "context=now", "exhaustive_max_passengers=3", "occupancy=count", "rounds=2"],
            SimonettoConfig {
                cost: SimonettoCost::Drive,
                context: Reach::FromNow,
                exact: ExactRule::Passengers(3),
                occupancy: Occupancy::Count,
                rounds: 2,
                ..SimonettoConfig::default()
            },
        ),
    ] {
        let sol = smg(&settings, &inst);
        let rec = record(&sol);
        let d: SimonettoDetails = serde_json::from_value(rec.clone()).expect("details deserialise");
        assert_eq!(serde_json::to_value(&d).unwrap(), *rec);
        assert_eq!(d.config, want, "{settings:?}");
        assert!(!d.rounds.is_empty() && d.rounds.len() <= want.rounds);
        let assigned: usize = d.rounds.iter().map(|r| r.assigned.len()).sum();
        assert_eq!(assigned, sol.served_count);
        let text = serde_json::to_string(&rec["config"]).unwrap();
        assert!(!text.contains('(') && !text.contains("From"), "{text}");
    }
    let paper = serde_json::to_value(paper_config()).unwrap();
    assert_eq!(paper["exact"], serde_json::json!({ "passengers": 2 }));
    assert_eq!((paper["cost"].as_str(), paper["context"].as_str()), (Some("total"), Some("now")));
    let standalone = serde_json::to_value(SimonettoConfig::default()).unwrap();
    assert_eq!(standalone["exact"], serde_json::json!({ "stops": 8 }));
    assert_eq!(standalone["occupancy"], "timeline");
}
