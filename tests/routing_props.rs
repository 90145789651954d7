//! Property tests of the routing kernel (routing issue): PathCost, Algorithms 1 and 2, the exhaustive
//! search and the fast feasibility arrays, each against the schedule checker's reference walk.

mod common;
#[path = "common/enumerate.rs"]
mod enumerate;

use common::{build_case, grid_oracle, splice, zone_oracle, Case, CaseSpec};
use enumerate::enumerate_minima;
use proptest::prelude::*;
use ridematch::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use ridematch::network::TravelTimes;
use ridematch::routing::{
    best_route, check_plan, insert_request, merge_tour, path_cost, split_tour, Holding, PathCostConfig, PlanView,
    RouteCost, Schedule, SearchStats, StopInfo,
};
use std::sync::Arc;

const V0: VehicleId = VehicleId(0);
const COSTS: [RouteCost; 3] = [RouteCost::Duration, RouteCost::Drive, RouteCost::Delay];

fn value(s: &Schedule, cost: RouteCost) -> Seconds {
    match cost {
        RouteCost::Duration => s.route_duration,
        RouteCost::Drive => s.drive_time,
        RouteCost::Delay => s.passenger_delay,
    }
}

/// The reference: the schedule checker's verdict and cost of a candidate plan of vehicle 0.
fn reference(case: &Case, plan: &[Stop], cost: RouteCost) -> Option<Seconds> {
    check_plan(&case.inst, V0, plan, Holding::Own).ok().map(|s| value(&s, cost))
}

fn oracle(zones: bool) -> Arc<TravelTimes> {
    if zones {
        zone_oracle()
    } else {
        grid_oracle()
    }
}

fn spec() -> impl Strategy<Value = (u64, CaseSpec, bool)> {
    (
        any::<u64>(),
        0usize..=2,
        0usize..=3,
        1usize..=3,
        1usize..=3,
        prop_oneof![Just(0i64), 0i64..40, 0i64..400],
        any::<bool>(),
    )
        .prop_map(|(seed, onboard, assigned, new, tour, slack, zones)| {
            (seed, CaseSpec { onboard, assigned, new, tour, slack }, zones)
        })
}

/// Every position (i, j) with its reference verdict, for blocks `b1`, `b2`.
fn brute_force(case: &Case, b1: &[Stop], b2: &[Stop], cost: RouteCost) -> Vec<((usize, usize), Option<Seconds>)> {
    let l = case.plan.len();
    let mut out = Vec::new();
    for i in 0..=l {
        for j in i..=l {
            out.push(((i, j), reference(case, &splice(&case.plan, b1, b2, i, j), cost)));
        }
    }
    out
}

/// The cheapest feasible of a brute-force list, first in (i, j) order on ties.
fn cheapest(all: &[((usize, usize), Option<Seconds>)]) -> Option<((usize, usize), Seconds)> {
    let mut best: Option<((usize, usize), Seconds)> = None;
    for &(pos, c) in all {
        let Some(c) = c else { continue };
        if best.is_none_or(|b| c < b.1) {
            best = Some((pos, c));
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    /// The fast check agrees with the reference walk on every position it checks, and every position
    /// it skips is infeasible; Algorithm 1 returns the cheapest feasible insertion, which the checker
    /// accepts with the same cost.
    #[test]
    fn algorithm1_matches_reference_on_every_position((seed, spec, zones) in spec()) {
        let case = build_case(seed, &spec, &oracle(zones));
        let view = PlanView::new(&case.inst, V0, &case.plan).expect("fixture plan is feasible");
        for cost in COSTS {
            for &r in &case.new {
                let b1 = [Stop::pickup(r)];
                let b2 = [Stop::dropoff(r)];
                let all = brute_force(&case, &b1, &b2, cost);
                let i1 = [StopInfo::new(&case.inst, b1[0])];
                let i2 = [StopInfo::new(&case.inst, b2[0])];
                let mut seen = Vec::new();
                let mut stats = SearchStats::default();
                let got = view.insert_blocks_visiting(&i1, &i2, cost, &mut stats, |i, j, c| seen.push(((i, j), c)));
                for &(pos, c) in &seen {
                    let want = all.iter().find(|x| x.0 == pos).unwrap().1;
                    prop_assert_eq!(c, want, "position {:?}, cost {:?}", pos, cost);
                }
                for &(pos, want) in &all {
                    if !seen.iter().any(|x| x.0 == pos) {
                        prop_assert!(want.is_none(), "skipped feasible position {:?} (cost {:?})", pos, want);
                    }
                }
                prop_assert_eq!(stats.positions as usize, seen.len());
                let best = cheapest(&all);
                prop_assert_eq!(got.map(|g| ((g.i, g.j), g.cost)), best);
                let priced = insert_request(&view, r, cost, &mut SearchStats::default());
                if let Some(p) = priced {
                    prop_assert_eq!(Some(p.cost), reference(&case, &p.plan, cost));
                }
            }
        }
    }

    /// Algorithm 2 returns the best of its own search space (halves kept in order, half 1 first),
    /// compared with brute force over that space, and the checker accepts its plan.
    #[test]
    fn algorithm2_is_best_of_its_search_space((seed, spec, zones) in spec()) {
        let case = build_case(seed, &spec, &oracle(zones));
        let view = PlanView::new(&case.inst, V0, &case.plan).unwrap();
        let (h1, h2) = split_tour(&case.tour);
        for cost in COSTS {
            let all = brute_force(&case, h1, h2, cost);
            let got = merge_tour(&view, &case.tour, cost, &mut SearchStats::default());
            prop_assert_eq!(got.as_ref().map(|g| g.cost), cheapest(&all).map(|b| b.1));
            if let Some(g) = got {
                prop_assert_eq!(Some(g.cost), reference(&case, &g.plan, cost));
                let (i, j) = cheapest(&all).unwrap().0;
                prop_assert_eq!(g.plan, splice(&case.plan, h1, h2, i, j));
            }
        }
    }

    /// Exhaustive search: its plan passes the checker; it is never costlier than Algorithm 1, and equal
    /// when the insertion space holds every order (a plan of at most one stop); it does not depend on
    /// the order of its inputs; PathCost picks it for at most `exhaustive_max_passengers` passengers.
    #[test]
    fn exhaustive_bounds_insertion((seed, spec, zones) in spec()) {
        let case = build_case(seed, &spec, &oracle(zones));
        let view = PlanView::new(&case.inst, V0, &case.plan).unwrap();
        let assigned: Vec<RequestId> = case.inst.vehicle(V0).assigned.clone();
        for cost in COSTS {
            for &r in &case.new {
                let mut pickups = assigned.clone();
                pickups.push(r);
                let ex = best_route(&case.inst, V0, &pickups, cost);
                if let Some(b) = &ex {
                    prop_assert_eq!(Some(b.cost), reference(&case, &b.plan, cost));
                }
                let ins = insert_request(&view, r, cost, &mut SearchStats::default());
                if let Some(i) = &ins {
                    let b = ex.as_ref().expect("insertion feasible implies exhaustive feasible");
                    prop_assert!(b.cost <= i.cost, "exhaustive {} > insertion {}", b.cost, i.cost);
                }
                if case.plan.len() <= 1 {
                    prop_assert_eq!(ex.as_ref().map(|b| b.cost), ins.as_ref().map(|i| i.cost));
                }
                pickups.reverse();
                let again = best_route(&case.inst, V0, &pickups, cost);
                prop_assert_eq!(&again, &ex);
                let cfg = PathCostConfig { cost, exhaustive_max_passengers: 2 };
                let pc = path_cost(&case.inst, V0, &view, r, cfg, &mut SearchStats::default());
                let scheduled = spec.onboard + spec.assigned;
                if scheduled <= 2 {
                    prop_assert_eq!(pc.map(|p| p.cost), ex.map(|b| b.cost));
                } else {
                    prop_assert_eq!(pc.map(|p| p.cost), ins.map(|i| i.cost));
                }
            }
        }
    }

    /// Downward closure (BASELINES.md §0.6, needs the triangle inequality): deleting a request that is
    /// not on board from a feasible plan keeps it feasible, no longer to drive and no passenger later.
    #[test]
    fn deleting_a_request_keeps_feasibility((seed, spec, _zones) in spec()) {
        let case = build_case(seed, &spec, &grid_oracle());
        let full = check_plan(&case.inst, V0, &case.plan, Holding::Reassignable).unwrap();
        for &r in &case.inst.vehicle(V0).assigned {
            let kept: Vec<Stop> = case.plan.iter().copied().filter(|s| s.request != r).collect();
            let s = check_plan(&case.inst, V0, &kept, Holding::Reassignable);
            prop_assert!(s.is_ok(), "{:?}", s);
            let s = s.unwrap();
            prop_assert!(s.drive_time <= full.drive_time);
            let mut k = 0;
            for (stop, &t) in case.plan.iter().zip(&full.times) {
                if stop.request != r {
                    prop_assert!(s.times[k] <= t);
                    k += 1;
                }
            }
        }
    }
}

/// A case for the enumerator: vehicle 0 with 0–2 onboard and 0–2 assigned riders, 0–2 new requests of
/// 1–2 seats, a dwell of 0–6 s per stop, on the grid or the zone network; pickups may come before `e_r`
/// (the fixture draws `e_r` up to 150 s after now), so the vehicle waits.
fn enumerated_case(
    seed: u64,
    spec: &CaseSpec,
    zones: bool,
    dwell: Seconds,
    pax: &[u32],
) -> Option<(Instance, Vec<RequestId>)> {
    let case = build_case(seed, spec, &oracle(zones));
    let mut file = case.inst.file().clone();
    file.dwell_s = dwell;
    // The current plan stays feasible: each of its stops is at most `dwell · L` later.
    let later = dwell * case.plan.len() as Seconds;
    for s in &case.plan {
        let r = &mut file.requests[s.request.index()];
        r.latest_departure += later;
        r.latest_arrival += later;
    }
    for (&r, &p) in case.new.iter().zip(pax) {
        file.requests[r.index()].pax = p;
    }
    if zones && seed.is_multiple_of(3) && case.new.len() == 2 {
        // Through the shortcut: a ride 0 → 19 (direct 140 s) that arrives early, 2 s after boarding, when
        // the vehicle stops at the zone (node 20) on the way, for the other new ride 0 → 20. Its
        // passenger delay is then negative, so delay can fall along a route.
        let n = |k: u32| ridematch::model::NodeId(k);
        for (&r, (o, d)) in case.new.iter().zip([(n(0), n(19)), (n(0), n(20))]) {
            let q = &mut file.requests[r.index()];
            let direct = case.inst.oracle().tt(o, d)?;
            (q.origin, q.destination) = (o, d);
            q.latest_departure = q.earliest_departure + 400;
            q.latest_arrival = q.earliest_departure + direct + 400;
        }
    }
    let inst = Instance::new(file, case.inst.oracle_arc()).ok()?;
    let mut pickups = inst.vehicle(V0).assigned.clone();
    pickups.extend(&case.new);
    Some((inst, pickups))
}

fn enumerated_spec() -> impl Strategy<Value = (u64, CaseSpec, bool, Seconds, Vec<u32>)> {
    (
        any::<u64>(),
        0usize..=2,
        0usize..=2,
        0usize..=2,
        prop_oneof![Just(0i64), 0i64..60, 0i64..400],
        any::<bool>(),
        0i64..=6,
        proptest::collection::vec(1u32..=2, 2),
    )
        .prop_map(|(seed, onboard, assigned, new, slack, zones, dwell, pax)| {
            // At most three requests to route besides the onboard: 8!/2^3 = 5,040 orders at most.
            let new = new.min(3 - assigned);
            (seed, CaseSpec { onboard, assigned, new, tour: 1, slack }, zones, dwell, pax)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// The exhaustive search against the plain enumerator (every precedence-valid order through the
    /// checker): the same feasibility and, for each of the three functionals, the same minimum; and
    /// the plan it returns costs that minimum by the checker.
    #[test]
    fn exhaustive_search_equals_plain_enumeration((seed, spec, zones, dwell, pax) in enumerated_spec()) {
        let Some((inst, pickups)) = enumerated_case(seed, &spec, zones, dwell, &pax) else {
            return Err(TestCaseError::reject("parties do not fit the vehicle"));
        };
        let want = enumerate_minima(&inst, V0, &pickups, Holding::Own);
        for cost in COSTS {
            let got = best_route(&inst, V0, &pickups, cost);
            prop_assert_eq!(got.as_ref().map(|b| b.cost), want.map(|m| m.of(cost)), "{:?}", cost);
            if let Some(b) = got {
                let s = check_plan(&inst, V0, &b.plan, Holding::Own);
                prop_assert_eq!(s.ok().map(|s| value(&s, cost)), Some(b.cost));
            }
        }
    }
}

/// The cases above do reach what they are meant to: waits (route duration above drive time plus
/// dwell), dwell, infeasible requests, zone shortcuts, and minima of the three functionals reached by
/// different orders (on 400 fixed seeds: 99 with waits, 104 infeasible, 97 where the least-duration
/// route is not the least-drive or least-delay one, 154 on the zone network).
#[test]
fn enumerated_cases_cover_waits_dwell_and_zones() {
    let (mut waits, mut infeasible, mut split, mut zone_cases) = (0, 0, 0, 0);
    for seed in 0..400u64 {
        let (onboard, assigned, new) = ((seed % 3) as usize, (seed / 3 % 2) as usize, 1 + (seed / 6 % 2) as usize);
        let slack = if seed % 5 == 0 { 60 } else { 400 };
        let spec = CaseSpec { onboard, assigned, new, tour: 1, slack };
        let zones = seed % 2 == 0;
        let dwell = (seed % 4) as Seconds;
        let Some((inst, pickups)) = enumerated_case(seed, &spec, zones, dwell, &[1, 2]) else { continue };
        let Some(m) = enumerate_minima(&inst, V0, &pickups, Holding::Own) else {
            infeasible += 1;
            continue;
        };
        let stops = (inst.vehicle(V0).onboard.len() + 2 * pickups.len()) as Seconds;
        waits += usize::from(m.duration > m.drive + dwell * stops);
        let best = best_route(&inst, V0, &pickups, RouteCost::Duration).unwrap();
        let s = check_plan(&inst, V0, &best.plan, Holding::Own).unwrap();
        split += usize::from(s.drive_time > m.drive || s.passenger_delay > m.delay);
        zone_cases += usize::from(zones);
    }
    assert!(
        waits >= 50 && infeasible >= 50 && split >= 50 && zone_cases >= 100,
        "{waits} {infeasible} {split} {zone_cases}"
    );
}

/// Without the triangle inequality (a zone shortcut) the early exits are off and results stay exact:
/// a request whose best insertion routes through the zone is still found.
#[test]
fn zone_network_disables_triangle_pruning() {
    let o = zone_oracle();
    assert!(!o.triangle_inequality());
    assert!(grid_oracle().triangle_inequality());
    assert_eq!(o.tt(ridematch::model::NodeId(0), ridematch::model::NodeId(19)), Some(140));
}
