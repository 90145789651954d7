//! Property tests of GMOMatch (docs/gmomatch.md, issue 5) on generated batches with en-route vehicles, over
//! every option combination of `GmoConfig`: the plans pass the independent checker, no request is
//! served twice, Step 2 never loses a Step-1 assignment, the loop's bookkeeping and stopping rules
//! hold, every recorded merge obeys z1'–z3' and the feasible-set rule, runs are deterministic, and the
//! LP relaxation of Step 1 agrees with the exact assignment.

#[path = "common/gmo.rs"]
mod gmo;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::gmomatch::{CostMode, GmoConfig, GmoMatch, MergeWeight, Occupancy, Step1Solver};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::model::{Instance, RequestId, Seconds, Solution, VehicleId};
use ridematch::network::{downtown, grid, TravelTimes};
use ridematch::routing::{path_cost, PathCostConfig, PlanView, RouteCost, SearchStats};
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, OnceLock};

struct Net {
    spec: String,
    oracle: Arc<TravelTimes>,
    sampler: OdSampler,
}

/// `downtown` and the grids 3×3 … 5×6 (20 s links), built once.
fn nets() -> &'static [Net] {
    static NETS: OnceLock<Vec<Net>> = OnceLock::new();
    NETS.get_or_init(|| {
        let mut out = Vec::new();
        let mut add = |spec: String, net: ridematch::network::RoadNetwork| {
            let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
            let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
            out.push(Net { spec, oracle, sampler });
        };
        add("downtown".into(), downtown());
        for (r, c) in [(3, 3), (3, 4), (4, 4), (4, 5), (5, 6)] {
            add(format!("grid:{r}x{c}"), grid(r, c));
        }
        out
    })
}

fn batch(max_vehicles: usize, max_requests: usize) -> impl Strategy<Value = (usize, BatchConfig)> {
    (
        0..nets().len(),
        1..=max_vehicles,
        0..=max_requests,
        1u32..=10,
        prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0],
        60i64..=600,
        any::<u64>(),
    )
        .prop_map(|(net, vehicles, requests, capacity, enroute, flexibility_s, seed)| {
            (net, BatchConfig { vehicles, requests, capacity, enroute, flexibility_s, seed, ..BatchConfig::default() })
        })
}

fn gmo_config(step1: Step1Solver) -> impl Strategy<Value = GmoConfig> {
    (any::<bool>(), any::<bool>(), any::<bool>(), 0usize..=3, prop_oneof![Just(None), (1usize..=5).prop_map(Some)])
        .prop_map(move |(marginal, savings, timeline, exhaustive_max_passengers, max_candidates)| GmoConfig {
            cost: if marginal { CostMode::Marginal } else { CostMode::Total },
            merge_weight: if savings { MergeWeight::Savings } else { MergeWeight::MaxCardinality },
            step1,
            occupancy: if timeline { Occupancy::Timeline } else { Occupancy::Count },
            exhaustive_max_passengers,
            max_candidates,
            step2: true,
            max_iterations: None,
            rebalancing: false,
        })
}

fn instance(net: usize, cfg: &BatchConfig) -> Instance {
    let n = &nets()[net];
    generate_batch(&n.spec, &n.oracle, &n.sampler, cfg).expect("generated batch")
}

fn run(inst: &Instance, cfg: GmoConfig) -> Result<Solution, TestCaseError> {
    let sol = solve(&GmoMatch::new(cfg), inst).map_err(|e| TestCaseError::fail(format!("solve failed: {e}")))?;
    prop_assert!(sol.verified, "solve's checker verdict");
    let report = check_solution(inst, &sol, ridematch::routing::Holding::Own);
    prop_assert!(report.ok(), "checker: {:?}", report.problems);
    Ok(sol)
}

/// The solution as JSON without its wall-clock `timing`.
fn json_without_timing(sol: &Solution) -> String {
    let mut v = serde_json::to_value(sol).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string(&v).unwrap()
}

fn seats_of(inst: &Instance, rs: &[RequestId]) -> i64 {
    rs.iter().map(|&r| i64::from(inst.request(r).pax)).sum()
}

/// `V_r^f` as docs/gmomatch.md defines it, for a main iteration whose vehicles hold `seats` (count occupancy:
/// z0 needs a free seat; timeline: every vehicle), nearest `K` by (ETA, id) when capped.
fn feasible_set(inst: &Instance, cfg: &GmoConfig, seats: &[i64], r: RequestId) -> BTreeSet<VehicleId> {
    let req = inst.request(r);
    let mut cands: Vec<(Seconds, VehicleId)> = inst
        .vehicles()
        .iter()
        .filter(|v| cfg.occupancy == Occupancy::Timeline || seats[v.id.index()] < i64::from(v.capacity))
        .filter_map(|v| {
            let eta = inst.now() + inst.oracle().tt_or_inf(v.anchor, req.origin);
            (eta <= req.latest_departure).then_some((eta, v.id))
        })
        .collect();
    cands.sort_unstable();
    if let Some(k) = cfg.max_candidates {
        cands.truncate(k);
    }
    cands.into_iter().map(|c| c.1).collect()
}

/// Replays the details record against the instance and checks, per main iteration: Step 1 assigns at
/// least one request, each to a vehicle of its `V_r^f`, no request twice (in this or any iteration),
/// at most one per vehicle; every Step-2 merge moves a non-empty `R_v` of an idle vehicle (z1') into
/// a vehicle holding requests, with `|P_v ∪ R_v| ≤ |P_v' ∪ R_v'|` (z2'), enough free seats under count
/// occupancy (z3'), `v' ∈ V_r^f` for every moved `r`, and no vehicle in two merges of a round. At the
/// end: the served requests are exactly those Step 1 assigned, and the stop reason fits.
fn replay(inst: &Instance, cfg: &GmoConfig, sol: &Solution) -> Result<(), TestCaseError> {
    let rec = gmo::record(sol);
    let iterations = rec["iterations"].as_array().unwrap();
    prop_assert_eq!(rec["main_iterations"].as_u64().unwrap() as usize, iterations.len());
    prop_assert!(iterations.len() <= inst.pool().len(), "at most |R| main iterations");
    let n = inst.vehicles().len();
    // Seats of P_v (onboard, assigned, folded from earlier iterations).
    let mut seats: Vec<i64> =
        inst.vehicles().iter().map(|v| seats_of(inst, &v.onboard) + seats_of(inst, &v.assigned)).collect();
    let mut has_plan: Vec<bool> = inst.vehicles().iter().map(|v| !v.plan.is_empty()).collect();
    let mut assigned: BTreeSet<RequestId> = BTreeSet::new();
    for (k, _) in iterations.iter().enumerate() {
        let idle: Vec<bool> = has_plan.iter().map(|&h| !h).collect();
        let mut members: Vec<Vec<RequestId>> = vec![Vec::new(); n];
        let s1 = gmo::step1(sol, k);
        prop_assert!(!s1.is_empty(), "main iteration {} assigns nothing", k);
        let mut sets: BTreeMap<RequestId, BTreeSet<VehicleId>> = BTreeMap::new();
        for &(r, v, _) in &s1 {
            let (r, v) = (RequestId(r), VehicleId(v));
            prop_assert!(assigned.insert(r), "{} assigned twice", r);
            prop_assert!(members[v.index()].is_empty(), "{} gets two requests in one Step 1", v);
            let set = feasible_set(inst, cfg, &seats, r);
            prop_assert!(set.contains(&v), "{} assigned to {} outside V_r^f", r, v);
            sets.insert(r, set);
            members[v.index()].push(r);
        }
        let mut cur: Vec<i64> = (0..n).map(|v| seats[v] + seats_of(inst, &members[v])).collect();
        for round in gmo::step2(sol, k) {
            prop_assert!(!round.merges.is_empty(), "a recorded round merges");
            prop_assert!(round.merges.len() <= round.links);
            let mut touched = BTreeSet::new();
            for &(from, to, _) in &round.merges {
                let (f, t) = (from as usize, to as usize);
                prop_assert!(touched.insert(f) && touched.insert(t), "vehicle in two merges of a round");
                prop_assert!(idle[f], "z1': v{} is not idle", f);
                prop_assert!(!members[f].is_empty() && !members[t].is_empty());
                prop_assert!(cur[f] <= cur[t], "z2': {} > {}", cur[f], cur[t]);
                let moved = seats_of(inst, &members[f]);
                if cfg.occupancy == Occupancy::Count {
                    let free = i64::from(inst.vehicle(VehicleId(to)).capacity) - cur[t];
                    prop_assert!(moved <= free, "z3': {} riders, {} free seats", moved, free);
                }
                for r in &members[f] {
                    prop_assert!(sets[r].contains(&VehicleId(to)), "v{} ∉ V^f of {}", to, r);
                }
            }
            for &(from, to, _) in &round.merges {
                let (f, t) = (from as usize, to as usize);
                let moved = std::mem::take(&mut members[f]);
                members[t].extend(moved);
                cur[t] += cur[f];
                cur[f] = 0;
            }
        }
        for v in 0..n {
            seats[v] += seats_of(inst, &members[v]);
            has_plan[v] |= !members[v].is_empty();
        }
    }
    let served: BTreeSet<RequestId> = sol.served.iter().copied().collect();
    prop_assert_eq!(&served, &assigned, "served = assigned in Step 1");
    let stop = rec["stop_reason"].as_str().unwrap();
    prop_assert_eq!(
        stop == "no-requests",
        sol.unserved.is_empty(),
        "stop {} with {} unserved",
        stop,
        sol.unserved.len()
    );
    if cfg.max_iterations.is_none() {
        prop_assert!(stop != "max-iterations");
    }
    Ok(())
}

/// No pool request is picked up by two vehicles or twice by one.
fn served_once(sol: &Solution) -> Result<(), TestCaseError> {
    let mut seen = BTreeSet::new();
    for v in &sol.vehicles {
        for s in v.stops.iter().filter(|s| s.kind == ridematch::model::StopKind::Pickup) {
            prop_assert!(seen.insert(s.request), "{} picked up twice", s.request);
        }
    }
    Ok(())
}

fn check_case(inst: &Instance, cfg: GmoConfig) -> Result<(), TestCaseError> {
    let sol = run(inst, cfg)?;
    served_once(&sol)?;
    replay(inst, &cfg, &sol)?;
    // Deterministic: a fresh matcher on the same input gives the same bytes (timing aside).
    let again = run(inst, cfg)?;
    prop_assert_eq!(json_without_timing(&sol), json_without_timing(&again));
    // Step 2 never lowers what Step 1 served: one main iteration with and without Step 2 has the same
    // Step 1 and serves the same requests; the full run serves at least as many (a superset).
    let one = GmoConfig { max_iterations: Some(1), ..cfg };
    let off = run(inst, GmoConfig { step2: false, ..one })?;
    let on = run(inst, one)?;
    replay(inst, &one, &on)?;
    replay(inst, &GmoConfig { step2: false, ..one }, &off)?;
    prop_assert!(gmo::step2(&off, 0).is_empty(), "step2 = off records no round");
    prop_assert_eq!(gmo::step1(&off, 0), gmo::step1(&on, 0));
    prop_assert_eq!(&on.served, &off.served);
    let full: BTreeSet<RequestId> = sol.served.iter().copied().collect();
    prop_assert!(off.served.iter().all(|r| full.contains(r)), "the full run keeps iteration 1's riders");
    prop_assert!(sol.served_count >= off.served_count);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Hungarian Step 1, every other option at random.
    #[test]
    fn gmomatch_invariants((net, bc) in batch(12, 14), cfg in gmo_config(Step1Solver::Hungarian)) {
        let inst = instance(net, &bc);
        check_case(&inst, cfg)?;
    }
}

/// The CLI route (`by_name` + `Settings`) builds the same matcher as the struct.
#[test]
fn settings_build_the_same_matcher() {
    let inst = instance(0, &BatchConfig { vehicles: 8, requests: 10, enroute: 0.5, seed: 7, ..BatchConfig::default() });
    let settings = Settings::parse(&[
        "cost=marginal",
        "merge_weight=savings",
        "occupancy=timeline",
        "exhaustive_max_passengers=1",
        "max_candidates=3",
    ])
    .unwrap();
    let a = solve(by_name("gmomatch", &settings).unwrap().as_ref(), &inst).unwrap();
    let cfg = GmoConfig {
        cost: CostMode::Marginal,
        merge_weight: MergeWeight::Savings,
        occupancy: Occupancy::Timeline,
        exhaustive_max_passengers: 1,
        max_candidates: Some(3),
        ..GmoConfig::default()
    };
    let b = solve(&GmoMatch::new(cfg), &inst).unwrap();
    assert_eq!(json_without_timing(&a), json_without_timing(&b));
}

/// Step 1 of main iteration 1 by brute force over every assignment of the Step-1 links (PathCost on
/// the instance's plans, `V_r^f` from `feasible_set`): the best (cardinality, −cost) and how many
/// assignments attain it.
fn brute_force_step1(inst: &Instance, cfg: &GmoConfig) -> (usize, i64, usize) {
    let seats: Vec<i64> =
        inst.vehicles().iter().map(|v| seats_of(inst, &v.onboard) + seats_of(inst, &v.assigned)).collect();
    let pc = PathCostConfig { cost: RouteCost::Duration, exhaustive_max_passengers: cfg.exhaustive_max_passengers };
    let mut stats = SearchStats::default();
    let links: Vec<Vec<(usize, i64)>> = inst
        .pool()
        .iter()
        .map(|&r| {
            feasible_set(inst, cfg, &seats, r)
                .into_iter()
                .filter_map(|v| {
                    let view = PlanView::new(inst, v, &inst.vehicle(v).plan)?;
                    let priced = path_cost(inst, v, &view, r, pc, &mut stats)?;
                    let base = if cfg.cost == CostMode::Marginal { view.cost(RouteCost::Duration) } else { 0 };
                    Some((v.index(), priced.cost - base))
                })
                .collect()
        })
        .collect();
    fn go(
        k: usize,
        links: &[Vec<(usize, i64)>],
        used: &mut Vec<bool>,
        card: usize,
        cost: i64,
        best: &mut (usize, i64, usize),
    ) {
        if k == links.len() {
            let (bc, bcost, _) = *best;
            if card > bc || (card == bc && cost < bcost) {
                *best = (card, cost, 1);
            } else if card == bc && cost == bcost {
                best.2 += 1;
            }
            return;
        }
        go(k + 1, links, used, card, cost, best);
        for &(v, c) in &links[k] {
            if !used[v] {
                used[v] = true;
                go(k + 1, links, used, card + 1, cost + c, best);
                used[v] = false;
            }
        }
    }
    let mut best = (0, 0, 0);
    go(0, &links, &mut vec![false; inst.vehicles().len()], 0, 0, &mut best);
    best
}

/// Everything of a solution but the timing and the details (which name the Step-1 solver).
fn plans_json(sol: &Solution) -> String {
    let mut v = serde_json::to_value(sol).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("timing");
    o.remove("details");
    serde_json::to_string(&v).unwrap()
}

#[derive(Debug, Default)]
struct LpSurvey {
    cases: usize,
    unique_step1: usize,
    identical: usize,
    same_step1_records: usize,
    served_differs: usize,
    total_differs: usize,
    lp_fallbacks: usize,
    /// Main iteration 1 alone (`max_iterations = 1`): LP fallbacks when its Step-1 optimum is unique / tied.
    fallback_unique: usize,
    fallback_tied: usize,
}

/// `step1 = lp` against the exact assignment (fewer cases: clarabel is slower). Facts asserted:
/// iteration 1's Step 1 of both solvers attains the brute-force optimum (maximum cardinality, then
/// minimum cost); where that optimum is unique both pick the same pairs; whenever both runs make the
/// same Step-1 choices in every main iteration, the solutions are identical. Served counts and total
/// durations of the two runs are surveyed (printed with `--nocapture`), not asserted: when Step 1 has
/// ties the LP's perturbation may pick another optimum, and later steps then diverge.
#[test]
fn lp_step1_agrees_with_hungarian() {
    let survey = RefCell::new(LpSurvey::default());
    let mut runner = TestRunner::new(Config { cases: 200, ..Config::default() });
    let strategy = (batch(6, 6), gmo_config(Step1Solver::Hungarian));
    let result = runner.run(&strategy, |((net, bc), cfg)| {
        let inst = instance(net, &bc);
        let hung = run(&inst, cfg)?;
        let lp_cfg = GmoConfig { step1: Step1Solver::Lp, ..cfg };
        let lp = run(&inst, lp_cfg)?;
        replay(&inst, &lp_cfg, &lp)?;
        let (card, cost, count) = brute_force_step1(&inst, &cfg);
        let mut s = survey.borrow_mut();
        s.cases += 1;
        s.lp_fallbacks += gmo::record(&lp)["step1_lp_fallbacks"].as_u64().unwrap() as usize;
        for sol in [&hung, &lp] {
            let got = gmo::step1(sol, 0);
            prop_assert_eq!(got.len(), card, "Step-1 cardinality");
            prop_assert_eq!(got.iter().map(|t| t.2).sum::<i64>(), cost, "Step-1 cost");
        }
        let first = run(&inst, GmoConfig { max_iterations: Some(1), ..lp_cfg })?;
        let fell_back = gmo::record(&first)["step1_lp_fallbacks"].as_u64().unwrap() > 0;
        if count == 1 {
            s.fallback_unique += usize::from(fell_back);
        } else {
            s.fallback_tied += usize::from(fell_back);
        }
        if count == 1 {
            s.unique_step1 += 1;
            prop_assert_eq!(gmo::step1(&hung, 0), gmo::step1(&lp, 0), "unique optimum, same pairs");
        }
        let its = |sol: &Solution| gmo::record(sol)["main_iterations"].as_u64().unwrap() as usize;
        let same_choices =
            its(&hung) == its(&lp) && (0..its(&hung)).all(|k| gmo::step1(&hung, k) == gmo::step1(&lp, k));
        if same_choices {
            s.same_step1_records += 1;
            prop_assert_eq!(plans_json(&hung), plans_json(&lp), "same Step-1 choices, same solution");
        }
        if plans_json(&hung) == plans_json(&lp) {
            s.identical += 1;
        }
        s.served_differs += usize::from(hung.served_count != lp.served_count);
        s.total_differs += usize::from(hung.total_route_duration_s != lp.total_route_duration_s);
        Ok(())
    });
    let s = survey.into_inner();
    eprintln!("step1 = lp vs hungarian: {s:?}");
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(s.unique_step1 > 0, "the survey met instances with a unique Step-1 optimum");
}

/// The generated cases are not vacuous: over a fixed (deterministic) sample of the strategy, some runs
/// merge in Step 2, merge into en-route vehicles, run several main iterations, and stop for each
/// reason.
#[test]
fn strategy_covers_the_interesting_cases() {
    let mut runner = TestRunner::new_with_rng(
        Config { cases: 300, ..Config::default() },
        proptest::test_runner::TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let strategy = (batch(12, 14), gmo_config(Step1Solver::Hungarian));
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for _ in 0..300 {
        let ((net, bc), cfg) = strategy.new_tree(&mut runner).unwrap().current();
        let inst = instance(net, &bc);
        let sol = solve(&GmoMatch::new(cfg), &inst).unwrap();
        let rec = gmo::record(&sol);
        let its = rec["main_iterations"].as_u64().unwrap() as usize;
        let merges: Vec<(u32, u32, i64)> = (0..its).flat_map(|k| gmo::step2(&sol, k)).flat_map(|r| r.merges).collect();
        let into_enroute = merges.iter().any(|m| !inst.vehicle(VehicleId(m.1)).plan.is_empty());
        for (key, hit) in [
            ("merges", !merges.is_empty()),
            ("merge into en-route", into_enroute),
            ("several iterations", its >= 2),
            ("no-requests", rec["stop_reason"] == "no-requests"),
            ("no-feasible-link", rec["stop_reason"] == "no-feasible-link"),
        ] {
            *counts.entry(key).or_default() += usize::from(hit);
        }
    }
    eprintln!("coverage over 300 cases: {counts:?}");
    assert!(counts.values().all(|&c| c > 0), "{counts:?}");
}
