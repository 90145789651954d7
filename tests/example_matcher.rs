//! `examples/custom_matcher.rs` (the researcher's-own-matcher example) tested through the public API:
//! each of its greedy steps against a brute-force cheapest insertion priced by the schedule checker, its
//! solutions through `solve` and the independent checker, its budget cut, and its run through the gap
//! study's library API (labels, checked outcomes, the report's rows, duplicate labels refused).

#[allow(dead_code)]
#[path = "../examples/custom_matcher.rs"]
mod custom_matcher;

use custom_matcher::{tiny_study, GreedyInsertion};
use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::gmomatch::GmoMatch;
use ridematch::matching::{solve, solve_within, Budget};
use ridematch::model::{Instance, Limit, RequestId, Seconds, Stop, Termination, VehicleId};
use ridematch::network::{downtown, TravelTimes};
use ridematch::routing::{check_plan, Holding};
use ridematch::study::gap::{run_with_matchers, Contender, GapConfig};
use ridematch::ErrorKind;
use std::sync::Arc;

fn batch(vehicles: usize, requests: usize, seed: u64) -> Instance {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
    let cfg = BatchConfig { vehicles, requests, capacity: 3, enroute: 0.5, seed, ..BatchConfig::default() };
    generate_batch("downtown", &oracle, &sampler, &cfg).unwrap()
}

/// Route duration of `plan`, by the schedule checker; `None` when infeasible.
fn duration(inst: &Instance, v: VehicleId, plan: &[Stop]) -> Option<Seconds> {
    check_plan(inst, v, plan, Holding::Own).ok().map(|s| s.route_duration)
}

/// The least route-duration increase of inserting `r` into one of `plans`, trying every pickup
/// position `i` and drop-off position `j ≥ i` of every vehicle and pricing each with the checker.
fn brute_force_cheapest(inst: &Instance, plans: &[Vec<Stop>], r: RequestId) -> Option<Seconds> {
    let mut best: Option<Seconds> = None;
    for (k, v) in inst.vehicles().iter().enumerate() {
        let p = &plans[k];
        let before = duration(inst, v.id, p).expect("the plans held are feasible");
        for i in 0..=p.len() {
            for j in i..=p.len() {
                let mut cand: Vec<Stop> = p[..i].to_vec();
                cand.push(Stop::pickup(r));
                cand.extend_from_slice(&p[i..j]);
                cand.push(Stop::dropoff(r));
                cand.extend_from_slice(&p[j..]);
                if let Some(after) = duration(inst, v.id, &cand) {
                    best = Some(best.map_or(after - before, |b| b.min(after - before)));
                }
            }
        }
    }
    best
}

/// Every greedy step chooses a cheapest insertion over all vehicles (brute force agrees on its cost
/// and on whether there is one), and `solve` returns the plans of that replay, checked.
#[test]
fn each_step_is_the_cheapest_insertion() {
    let m = GreedyInsertion::default();
    let mut served_somewhere = 0;
    for seed in 1..=12 {
        let inst = batch(4, 10, seed);
        let mut plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
        for &r in inst.pool() {
            let choice = m.cheapest(&inst, &plans, r);
            assert_eq!(choice.as_ref().map(|c| c.increase), brute_force_cheapest(&inst, &plans, r), "seed {seed}");
            if let Some(c) = choice {
                let v = inst.vehicles()[c.vehicle].id;
                let before = duration(&inst, v, &plans[c.vehicle]).unwrap();
                assert_eq!(duration(&inst, v, &c.plan), Some(before + c.increase), "seed {seed}");
                plans[c.vehicle] = c.plan;
                served_somewhere += 1;
            }
        }
        let sol = solve(&m, &inst).unwrap();
        assert!(check_solution(&inst, &sol, Holding::Own).ok(), "seed {seed}");
        for sv in &sol.vehicles {
            let stops: Vec<Stop> = sv.stops.iter().map(|s| Stop { request: s.request, kind: s.kind }).collect();
            assert_eq!(stops, plans[sv.id.index()], "seed {seed}, vehicle {}", sv.id.0);
        }
        assert_eq!(sol.termination, Termination::Complete, "seed {seed}");
    }
    assert!(served_somewhere > 0, "the seeds exercise insertions");
}

/// A zero budget stops the greedy before its first request: nothing served, the cut said, still a
/// checked solution (every vehicle keeps its plan).
#[test]
fn a_zero_budget_is_a_cut_not_an_error() {
    let inst = batch(4, 10, 3);
    let (sol, moves) = solve_within(&GreedyInsertion::default(), &inst, &Budget::wall_clock(0.0)).unwrap();
    assert!(sol.verified && moves.is_empty());
    assert_eq!((sol.served_count, sol.termination.clone()), (0, Termination::cut([Limit::WallClockBudget])));
    assert!(sol.termination.is_wall_clock());
}

/// The simulator reads the termination: under a tiny per-call budget every update with pool requests
/// is logged `cut` (before the typed termination it fished for keys in the details and logged the
/// example's cuts `ok`); without a budget none is.
#[test]
fn a_simulation_under_a_tiny_budget_logs_cut_updates() {
    let cut = custom_matcher::tiny_simulation_with("wall_clock_limits = true\nbudget_s = 0.000001").unwrap();
    assert!(cut.updates_cut > 0, "{cut:?}");
    let free = custom_matcher::tiny_simulation().unwrap();
    assert_eq!(free.updates_cut, 0, "{free:?}");
    assert!(free.requests_served > 0, "{free:?}");
}

/// The tiny study of the example: the built-in GMOMatch then the contender, every outcome checked and
/// bounded by the proven optimum; the report lists the contender; `summary.json` names it.
#[test]
fn the_example_runs_through_the_gap_study() {
    let study = tiny_study(2).unwrap();
    assert_eq!(study.labels(), ["gmomatch", "greedy insertion"]);
    assert_eq!(study.contenders.len(), 1);
    assert_eq!(study.contenders[0].matcher, "greedy-insertion");
    assert_eq!(study.records.len(), 2);
    for r in &study.records {
        let names: Vec<&str> = r.outcomes.iter().map(|o| o.algorithm.as_str()).collect();
        assert_eq!(names, ["gmomatch", "greedy insertion"]);
        for o in &r.outcomes {
            assert!(o.verified);
            // The study reads each run's typed termination: both heuristics run to their end.
            assert_eq!((&o.termination, o.time_limited), (&Termination::Complete, false), "{o:?}");
            if r.reference.proven {
                assert!(o.served <= r.reference.served.unwrap(), "{o:?} above {:?}", r.reference);
                assert!(o.served_gap.unwrap() >= 0.0 && o.weighted_gap.unwrap() >= -1e-12, "{o:?}");
            }
        }
    }
    assert_eq!(study.aggregates.iter().map(|a| a.algorithm.as_str()).collect::<Vec<_>>(), study.labels());
    let dir = tempfile::tempdir().unwrap();
    ridematch::report::gap::write(dir.path(), &study).unwrap();
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| greedy insertion | library matcher `greedy-insertion` | route duration increase |"), "{md}");
    assert!(md.contains("| cut runs |"), "{md}");
    let csv = std::fs::read_to_string(dir.path().join("instances.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",time_limited,termination"), "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",false,complete")), "{csv}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["contenders"][0]["label"], "greedy insertion");
}

/// A contender may not take a label already used: the aggregates are keyed by label.
#[test]
fn a_label_used_twice_is_refused() {
    let gmo = GmoMatch::default();
    let cfg = GapConfig { instances: 1, ..GapConfig::default() };
    let dup = Contender { label: "gmomatch", optimises: "-", matcher: &gmo };
    let e = run_with_matchers(&cfg, &[dup], &mut |_| panic!("no instance runs")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::BadInput);
    assert!(e.to_string().contains("'gmomatch' names two algorithms"), "{e}");
    let twice = Contender { label: "mine", optimises: "-", matcher: &gmo };
    let cfg = GapConfig { algorithms: Vec::new(), ..cfg };
    assert!(run_with_matchers(&cfg, &[twice, twice], &mut |_| panic!("no instance runs")).is_err());
}

#[test]
fn the_example_runs_through_a_simulation() {
    let s = custom_matcher::tiny_simulation().unwrap();
    assert_eq!(s.algorithm, "greedy-insertion");
    assert_eq!(s.requests_served + s.requests_expired + s.requests_unfinished, s.requests_total);
    assert!(s.requests_total > 0 && s.requests_served > 0, "{s:?}");
    // Deterministic: the same scenario gives the same indicators (wall-clock fields aside).
    let again = custom_matcher::tiny_simulation().unwrap();
    assert_eq!((again.requests_served, again.vkt_km_per_vehicle), (s.requests_served, s.vkt_km_per_vehicle));
}
