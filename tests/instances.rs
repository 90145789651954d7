//! The committed instances in `instances/`: each is reproduced byte for byte by the command in
//! `instances/README.md` and loads; on it, and on small generated batches, invariants that tell the
//! algorithms apart hold (rather than golden totals, which any change of tie-breaking would move).

use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::matching::gmomatch::{GmoConfig, GmoDetails, GmoMatch};
use ridematch::matching::simonetto::{paper_config, Simonetto, SimonettoDetails};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::model::{Instance, Solution, StopKind};
use ridematch::network::{downtown, TravelTimes};
use ridematch::routing::Holding;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

fn downtown_gravity() -> (Arc<TravelTimes>, OdSampler) {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Gravity(Gravity::default())).unwrap();
    (oracle, sampler)
}

/// Solved, verified by `solve` and again by the checker on its own.
fn verified(inst: &Instance, sol: Solution) -> Solution {
    assert!(sol.verified, "{}", sol.algorithm);
    assert!(check_solution(inst, &sol, Holding::Own).ok(), "{}: the checker refuses it", sol.algorithm);
    sol
}

/// The stops of every vehicle, as (vehicle, request, kind).
fn plans(sol: &Solution) -> Vec<(u32, u32, StopKind)> {
    sol.vehicles.iter().flat_map(|v| v.stops.iter().map(move |s| (v.id.0, s.request.0, s.kind))).collect()
}

/// Pool requests picked up per vehicle.
fn new_per_vehicle(inst: &Instance, sol: &Solution) -> BTreeMap<u32, usize> {
    let mut out = BTreeMap::new();
    for v in &sol.vehicles {
        let n = v.stops.iter().filter(|s| s.kind == StopKind::Pickup && inst.pool().contains(&s.request)).count();
        out.insert(v.id.0, n);
    }
    out
}

/// The invariants on one batch: GMOMatch's first Step 1 alone (`step2=off max_iterations=1`) is
/// Simonetto's paper preset, plan for plan and assignment for assignment; Simonetto gives each vehicle
/// at most one new request; full GMOMatch serves at least what its Step 1 alone serves.
fn invariants(inst: &Instance, what: &str) -> (Solution, Solution) {
    let full = verified(inst, solve(&GmoMatch::default(), inst).unwrap());
    let step1_only = GmoConfig { step2: false, max_iterations: Some(1), ..GmoConfig::default() };
    let one = verified(inst, solve(&GmoMatch::new(step1_only), inst).unwrap());
    let smg = verified(inst, solve(&Simonetto::new(paper_config()), inst).unwrap());
    assert_eq!(plans(&one), plans(&smg), "{what}: GMOMatch's Step 1 alone is Simonetto (paper)");
    assert_eq!(one.served, smg.served, "{what}");
    let g: GmoDetails = serde_json::from_value(one.details["gmomatch"].clone()).unwrap();
    let s: SimonettoDetails = serde_json::from_value(smg.details["simonetto"].clone()).unwrap();
    if let (Some(it), Some(round)) = (g.iterations.first(), s.rounds.first()) {
        assert_eq!(it.step1.assigned, round.assigned, "{what}: the same Step-1 assignment");
        assert_eq!(it.step1.links, round.links, "{what}: the same links");
    }
    assert!(new_per_vehicle(inst, &smg).values().all(|&n| n <= 1), "{what}: one new request per vehicle");
    assert!(full.served_count >= one.served_count, "{what}: Step 2 and later iterations only add");
    (full, smg)
}

#[test]
fn paper_scale_instance_is_reproducible_and_tells_the_algorithms_apart() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/downtown-paper-scale-seed1.json");
    let inst = ridematch::io::load_instance(&path).unwrap();
    let (oracle, sampler) = downtown_gravity();
    let cfg = BatchConfig { vehicles: 290, requests: 46, enroute: 0.5, seed: 1, ..BatchConfig::default() };
    let again = generate_batch("downtown", &oracle, &sampler, &cfg).unwrap();
    let mut text = serde_json::to_string_pretty(again.file()).unwrap();
    text.push('\n');
    assert_eq!(text, std::fs::read_to_string(&path).unwrap(), "the same command gives the same bytes");
    let (full, smg) = invariants(&inst, "paper scale");
    // Here the algorithms differ: GMOMatch puts several new requests into one vehicle, Simonetto never.
    assert!(new_per_vehicle(&inst, &full).values().any(|&n| n >= 2), "GMOMatch shares no vehicle");
    assert_ne!(plans(&full), plans(&smg));
}

/// Small batches (3 vehicles, 5 requests, seats 2–3): the same invariants, and the exact optimum serves
/// at least as many as GMOMatch.
#[test]
fn small_batches_sit_between_step1_and_the_exact_optimum() {
    let (oracle, sampler) = downtown_gravity();
    let exact = by_name("exact", &Settings::default()).unwrap();
    let mut strictly_between = 0;
    for seed in 0..12u64 {
        let cfg = BatchConfig {
            vehicles: 3,
            requests: 5,
            capacity: 2 + (seed % 2) as u32,
            enroute: 0.5 * (seed % 2) as f64,
            flexibility_s: 600,
            seed,
            ..BatchConfig::default()
        };
        let inst = generate_batch("downtown", &oracle, &sampler, &cfg).unwrap();
        let (full, smg) = invariants(&inst, &format!("seed {seed}"));
        let opt = verified(&inst, solve(exact.as_ref(), &inst).unwrap());
        assert!(
            opt.served_count >= full.served_count,
            "seed {seed}: exact {} < GMOMatch {}",
            opt.served_count,
            full.served_count
        );
        strictly_between += usize::from(full.served_count > smg.served_count);
    }
    // Measured: GMOMatch serves more than Step 1 alone on all 12.
    assert!(strictly_between >= 10, "Step 2 served more than Step 1 alone on only {strictly_between} of 12");
}
