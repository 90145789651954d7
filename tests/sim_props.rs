//! docs/simulation.md's invariants as properties: small random scenarios on `grid:4x4` and `downtown`
//! (at most 60 expected trips over 5 minutes, congested at random through the capacity factors), run
//! with every matcher under every traffic mode. Each run must keep every invariant the log shows
//! (`common/sim.rs`, [`invariants`]) and every batch must re-check with the independent checker
//! (Alonso-Mora's with assigned requests reassignable). Few cases: each one is a whole simulation.

#[path = "common/sim.rs"]
mod sim;

use proptest::prelude::*;
use sim::{invariants, load, run, scenario};

/// A random scenario's parameters (the traffic mode and matcher are set by each test).
#[derive(Clone, Debug)]
struct Params {
    downtown: bool,
    seed: u64,
    trips: u32,
    share: f64,
    fleet: usize,
    capacity: u32,
    delta: i64,
    flexibility_min: f64,
    dwell_s: i64,
    flow_factor: f64,
    storage_factor: f64,
    stuck_s: f64,
}

fn params(max_trips: u32, max_fleet: usize) -> impl Strategy<Value = Params> {
    (
        any::<bool>(),
        0..1000u64,
        1..=max_trips,
        0.2..=1.0f64,
        1..=max_fleet,
        1..=4u32,
        prop::sample::select(vec![10i64, 30, 60]),
        1.0..6.0f64,
        prop::sample::select(vec![0i64, 0, 10, 30]),
        prop::sample::select(vec![0.01, 0.05, 0.3, 1.0]),
        prop::sample::select(vec![0.02, 0.2, 1.0]),
        prop::sample::select(vec![10.0, 60.0]),
    )
        .prop_map(
            |(downtown, seed, trips, share, fleet, capacity, delta, flexibility_min, dwell_s, flow, storage, stuck)| {
                Params {
                    downtown,
                    seed,
                    trips,
                    share,
                    fleet,
                    capacity,
                    delta,
                    flexibility_min,
                    dwell_s,
                    flow_factor: flow,
                    storage_factor: storage,
                    stuck_s: stuck,
                }
            },
        )
}

fn toml(p: &Params, algo: &str, mode: &str) -> String {
    let (network, od) = if p.downtown { ("downtown", "gravity") } else { ("grid:4x4", "uniform") };
    format!(
        "version = 1\nnetwork = \"{network}\"\nseed = {}\nupdate_interval_s = {}\nflexibility_min = {}\n\
         dwell_s = {}\nend_cap_h = 1\n[demand]\nod = \"{od}\"\ntrips = {}\nshared_share = {}\n\
         start = \"07:45\"\nend = \"07:50\"\n[fleet]\nsize = {}\ncapacity = {}\n[matcher]\nalgo = \"{algo}\"\n\
         [traffic]\nmode = \"{mode}\"\nflow_capacity_factor = {}\nstorage_capacity_factor = {}\n\
         [traffic.queue]\nstuck_s = {}\n",
        p.seed,
        p.delta,
        p.flexibility_min,
        p.dwell_s,
        p.trips,
        p.share,
        p.fleet,
        p.capacity,
        p.flow_factor,
        p.storage_factor,
        p.stuck_s
    )
}

/// Runs `p` with `algo` under every traffic mode; the problems found, by mode.
fn check_all_modes(p: &Params, algo: &str) -> Result<(), TestCaseError> {
    for mode in ["queue", "bpr", "off"] {
        let text = toml(p, algo, mode);
        let sc = scenario(&text);
        let (events, recheck) = run(&sc);
        prop_assert!(recheck.failures.is_empty(), "{mode}: batches fail the checker: {:?}\n{text}", recheck.failures);
        let problems = invariants(&events, &load(&sc.network).network);
        prop_assert!(problems.is_empty(), "{mode}: {problems:#?}\n{text}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn gmomatch_keeps_the_invariants(p in params(60, 6)) {
        check_all_modes(&p, "gmomatch")?;
    }

    #[test]
    fn simonetto_keeps_the_invariants(p in params(60, 6)) {
        check_all_modes(&p, "simonetto")?;
    }

    #[test]
    fn alonso_mora_keeps_the_invariants(p in params(60, 6)) {
        check_all_modes(&p, "alonso-mora")?;
    }

    #[test]
    fn status_quo_keeps_the_invariants(p in params(60, 6)) {
        check_all_modes(&p, "status-quo")?;
    }

    #[test]
    fn exact_keeps_the_invariants_on_tiny_scenarios(p in params(10, 2)) {
        check_all_modes(&p, "exact")?;
    }
}
