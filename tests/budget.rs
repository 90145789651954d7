//! The per-call [`Budget`] of `Matcher::run`: a wall-clock limit too small for the search cuts the exact
//! solver and Alonso-Mora into a status that says so (never an error) with plans the independent checker
//! accepts; a generous one changes nothing; `solve_within` returns the rebalancing moves typed and refuses
//! moves that break the matcher contract.

use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::alonso_mora::{AlonsoMora, AlonsoMoraConfig, AlonsoMoraDetails, CutReason};
use ridematch::matching::exact::{Exact, ExactConfig, ExactDetails, ExactStatus, Limit};
use ridematch::matching::{solve, solve_within, Budget, MatchOutcome, Matcher, StatusQuo};
use ridematch::model::{self, Instance, NodeId, Solution, Termination, VehicleId};
use ridematch::network::{downtown, TravelTimes};
use ridematch::routing::Holding;
use ridematch::ErrorKind;
use std::sync::Arc;

/// A seeded downtown batch, half the fleet en route.
fn batch(vehicles: usize, requests: usize, seed: u64) -> Instance {
    batch_with(BatchConfig { vehicles, requests, capacity: 4, enroute: 0.5, seed, ..BatchConfig::default() })
}

fn batch_with(cfg: BatchConfig) -> Instance {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
    generate_batch("downtown", &oracle, &sampler, &cfg).unwrap()
}

/// Re-checks `sol` from scratch, as `ridematch check` would.
fn assert_checked(inst: &Instance, sol: &Solution, holding: Holding) {
    assert!(sol.verified);
    let report = check_solution(inst, sol, holding);
    assert!(report.ok(), "{:?}", report.problems);
}

fn exact_details(sol: &Solution) -> ExactDetails {
    serde_json::from_value(sol.details["exact"].clone()).unwrap()
}

fn am_details(sol: &Solution) -> AlonsoMoraDetails {
    serde_json::from_value(sol.details["alonso_mora"].clone()).unwrap()
}

#[test]
fn budget_caps_the_smaller_limit_wins() {
    assert_eq!(Budget::default(), Budget::unlimited());
    assert_eq!(Budget::unlimited().cap(None), None);
    assert_eq!(Budget::unlimited().cap(Some(3.0)), Some(3.0));
    assert_eq!(Budget::wall_clock(1.0).cap(Some(3.0)), Some(1.0));
    assert_eq!(Budget::wall_clock(5.0).cap(Some(3.0)), Some(3.0));
    assert_eq!(Budget::wall_clock(5.0).cap(None), Some(5.0));
    // Out-of-range values are clamped, never a panic when the deadline is computed.
    assert_eq!(Budget::wall_clock(-1.0).seconds(), Some(0.0));
    assert_eq!(Budget::wall_clock(f64::NAN).seconds(), Some(0.0));
    assert_eq!(Budget::wall_clock(f64::INFINITY).seconds(), Some(ridematch::matching::MAX_SECONDS));
    let now = std::time::Instant::now();
    assert_eq!(Budget::wall_clock(0.0).deadline(now), Some(now));
    assert_eq!(Budget::unlimited().deadline(now), None);
}

/// A zero budget leaves the exact solver no time at all: a time-limit cut (the status quo or an
/// incumbent), not an error, and plans the checker accepts; the budget is recorded, the settings are not
/// rewritten.
#[test]
fn exact_cut_by_a_tiny_budget_says_so() {
    let inst = batch(6, 12, 3);
    let (sol, moves) = solve_within(&Exact::default(), &inst, &Budget::wall_clock(0.0)).unwrap();
    assert_checked(&inst, &sol, Holding::Own);
    assert!(moves.is_empty());
    let d = exact_details(&sol);
    assert_ne!(d.status, ExactStatus::Optimal, "{d:?}");
    assert!(!d.proven_optimal);
    assert_eq!(d.cut.as_ref().map(|c| c.limit), Some(Limit::TimeLimit), "{d:?}");
    assert_eq!(d.budget_wall_clock_s, Some(0.0));
    assert_eq!(d.config.time_limit_s, None);
    // The typed termination names the budget (not the solver's own limit) and says it is wall clock.
    assert_eq!(sol.termination, Termination::cut([model::Limit::WallClockBudget]));
    assert!(sol.termination.is_wall_clock());
    // The solver's own, smaller limit is a `time-limit` cut.
    let own = Exact { config: ExactConfig { time_limit_s: Some(1e-9), ..ExactConfig::default() } };
    let (sol, _) = solve_within(&own, &inst, &Budget::wall_clock(3600.0)).unwrap();
    assert_eq!(sol.termination, Termination::cut([model::Limit::TimeLimit]));
    // Same instance without a budget: proven optimal, nothing recorded about a budget.
    assert_eq!(solve(&Exact::default(), &inst).unwrap().termination, Termination::ProvenOptimal);
    let full = exact_details(&solve(&Exact::default(), &inst).unwrap());
    assert_eq!(full.status, ExactStatus::Optimal);
    assert!(full.cut.is_none() && full.budget_wall_clock_s.is_none());
    assert!(!solve(&Exact::default(), &inst).unwrap().details["exact"]
        .as_object()
        .unwrap()
        .contains_key("budget_wall_clock_s"));
}

/// A zero budget on deterministic Alonso-Mora (no wall-clock limit of its own) cuts the RTV enumeration
/// at the call's deadline and the ILP: `wall_clock_cut` says so, the plans are checked, and a
/// generous budget gives exactly the unbudgeted result.
#[test]
fn alonso_mora_cut_by_a_tiny_budget_says_so() {
    let inst = batch(10, 30, 5);
    let am = AlonsoMora::new(AlonsoMoraConfig::deterministic());
    let (sol, _) = solve_within(&am, &inst, &Budget::wall_clock(0.0)).unwrap();
    assert_checked(&inst, &sol, Holding::Reassignable);
    let d = am_details(&sol);
    assert!(d.wall_clock_cut, "{d:?}");
    assert!(d.budget_cuts.iter().any(|c| c.reason == CutReason::Deadline), "{:?}", d.budget_cuts);
    assert!(!d.budget_cuts.iter().any(|c| c.reason == CutReason::TimeBudget), "no own RTV budget is set");
    assert!(!d.rtv_complete);
    assert_eq!(d.budget_wall_clock_s, Some(0.0));
    assert!(sol.termination.limits().contains(&model::Limit::WallClockBudget), "{:?}", sol.termination);
    assert!(sol.termination.is_wall_clock());
    let free = solve(&am, &inst).unwrap();
    let free_d = am_details(&free);
    assert!(!free_d.wall_clock_cut && free_d.budget_wall_clock_s.is_none());
    assert!(!free.termination.is_wall_clock(), "{:?}", free.termination);
    let (roomy, _) = solve_within(&am, &inst, &Budget::wall_clock(3600.0)).unwrap();
    assert!(!am_details(&roomy).wall_clock_cut);
    assert_eq!(roomy.vehicles, free.vehicles);
}

/// Rebalancing moves come back typed from `solve_within`, the same as `solve` writes into the details.
/// An idle fleet and one minute of flexibility leave requests out of every vehicle's reach and vehicles
/// with nothing to do.
#[test]
fn solve_within_returns_the_rebalancing_moves() {
    let cfg = AlonsoMoraConfig { rebalancing: true, ..AlonsoMoraConfig::deterministic() };
    let am = AlonsoMora::new(cfg);
    let with_moves = (1..20)
        .map(|seed| {
            let cfg = BatchConfig {
                vehicles: 8,
                requests: 8,
                enroute: 0.0,
                flexibility_s: 60,
                seed,
                ..BatchConfig::default()
            };
            batch_with(cfg)
        })
        .find_map(|inst| {
            let (sol, moves) = solve_within(&am, &inst, &Budget::unlimited()).unwrap();
            (!moves.is_empty()).then_some((inst, sol, moves))
        })
        .expect("some seed leaves requests unserved and vehicles idle");
    let (inst, sol, moves) = with_moves;
    let written: Vec<[u32; 2]> = serde_json::from_value(sol.details["rebalancing"].clone()).unwrap();
    assert_eq!(written, moves.iter().map(|(v, n)| [v.0, n.0]).collect::<Vec<_>>());
    assert_eq!(solve(&am, &inst).unwrap().details["rebalancing"], sol.details["rebalancing"]);
    for (v, _) in &moves {
        assert!(inst.vehicle(*v).onboard.is_empty());
    }
}

/// The status quo plus fixed rebalancing moves, to test the contract checks; with the flag set, without
/// its last plan.
struct Moves(Vec<(VehicleId, NodeId)>, bool);

impl Matcher for Moves {
    fn name(&self) -> &'static str {
        "moves"
    }

    fn run(&self, inst: &Instance, budget: &Budget) -> Result<MatchOutcome, ridematch::Error> {
        let mut out = MatchOutcome { rebalancing: self.0.clone(), ..StatusQuo.run(inst, budget)? };
        if self.1 {
            out.plans.pop();
        }
        Ok(out)
    }
}

/// A move of a vehicle that is not in the instance, twice, of a busy vehicle, or to a node outside the
/// network, or a plan too few, is the matcher's bug: an internal error naming it, not a solution (nor
/// a panic).
#[test]
fn bad_rebalancing_moves_are_internal_errors() {
    let inst = batch(6, 12, 3);
    let idle = inst.vehicles().iter().find(|v| v.onboard.is_empty() && v.plan.is_empty()).expect("an idle vehicle").id;
    let busy = inst.vehicles().iter().find(|v| !v.plan.is_empty()).expect("a vehicle en route").id;
    let nodes = inst.oracle().node_count() as u32;
    let (_, ok) = solve_within(&Moves(vec![(idle, NodeId(0))], false), &inst, &Budget::unlimited()).unwrap();
    assert_eq!(ok, vec![(idle, NodeId(0))]);
    for (moves, says) in [
        (vec![(VehicleId(99), NodeId(0))], "which the instance does not have"),
        (vec![(idle, NodeId(0)), (idle, NodeId(1))], "two rebalancing moves"),
        (vec![(busy, NodeId(0))], "which is not idle"),
        (vec![(idle, NodeId(nodes))], "not in the network"),
    ] {
        let e = solve_within(&Moves(moves, false), &inst, &Budget::unlimited()).expect_err(says);
        assert_eq!(e.kind(), ErrorKind::Internal);
        assert!(e.to_string().contains(says) && e.to_string().contains("--algo moves"), "{e}");
    }
    let e = solve_within(&Moves(Vec::new(), true), &inst, &Budget::unlimited()).expect_err("a plan short");
    assert_eq!(e.kind(), ErrorKind::Internal);
    assert!(e.to_string().contains("returned 5 plan(s) for 6 vehicle(s)"), "{e}");
}
