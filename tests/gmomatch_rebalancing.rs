//! GMOMatch's `rebalancing` option (issue 20): idle vehicles sent toward the origins of the requests
//! left unserved, as Simonetto's option does, so that the paper's claim (GMOMatch needs no
//! rebalancing, Simonetto does) can be tested with both. Off by default.

#[path = "common/sim.rs"]
mod sim;

use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::gmomatch::{GmoConfig, GmoMatch};
use ridematch::matching::{by_name, solve_within, Budget, Settings};
use ridematch::network::{downtown, TravelTimes};
use ridematch::sim::Event;
use sim::{invariants, load, run, scenario, trips_toml};
use std::sync::Arc;

/// `grid:3x3` (20 s per link), one vehicle of capacity 2 at node 0, Δ = 30 s, f = 1 min; one shared
/// trip at 07:45:10 from node 8 to node 5. At the update 27,930 the vehicle is 80 s from node 8, too
/// late for the pickup (due by 27,970), so GMOMatch leaves the request unserved; with
/// `rebalancing = on` the idle vehicle is sent to its origin.
fn text(rebalancing: Option<&str>) -> String {
    let options = rebalancing.map_or_else(String::new, |r| format!("options = {{ rebalancing = \"{r}\" }}\n"));
    format!(
        "version = 1\nnetwork = \"grid:3x3\"\nupdate_interval_s = 30\nflexibility_min = 1\n[matcher]\nalgo = \
         \"gmomatch\"\n{options}[demand]\nstart = \"07:45\"\nend = \"08:00\"\n{}[fleet]\nsize = 1\ncapacity = \
         2\nnodes = [0]\n[traffic]\nmode = \"off\"\n",
        trips_toml(&[("07:45:10", 8, 5, true)])
    )
}

/// The rebalancing moves of a run whose every batch re-checks and whose log keeps its invariants.
fn moves(rebalancing: Option<&str>) -> Vec<(i64, u32, u32)> {
    let sc = scenario(&text(rebalancing));
    let (events, recheck) = run(&sc);
    assert!(recheck.batches > 0 && recheck.failures.is_empty(), "{:?}", recheck.failures);
    let problems = invariants(&events, &load(&sc.network).network);
    assert!(problems.is_empty(), "{problems:#?}");
    events
        .iter()
        .filter_map(|e| {
            if let Event::Rebalance { t_ms, vehicle, node } = *e {
                Some((t_ms / 1000, vehicle, node))
            } else {
                None
            }
        })
        .collect()
}

#[test]
fn rebalancing_on_sends_the_idle_vehicle_and_off_does_not() {
    assert_eq!(moves(Some("on")), [(27_930, 0, 8)]);
    assert!(moves(Some("off")).is_empty());
    assert!(moves(None).is_empty(), "off by default");
}

/// On generated batches: with the option, the moves are Simonetto's rule (the same function on the
/// same plans: every move names an idle vehicle and the origin of an unserved request, at most
/// `min(idle, unserved)` of them), the plans are unchanged, and `details.rebalancing` lists them.
#[test]
fn rebalancing_moves_idle_vehicles_toward_unserved_origins() {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
    let mut moved = 0;
    for seed in 1..=10 {
        let cfg = BatchConfig {
            vehicles: 12,
            requests: 12,
            capacity: 2,
            enroute: 0.3,
            flexibility_s: 60,
            seed,
            ..BatchConfig::default()
        };
        let inst = generate_batch("downtown", &oracle, &sampler, &cfg).unwrap();
        let on = GmoMatch::new(GmoConfig { rebalancing: true, ..GmoConfig::default() });
        let (with, m) = solve_within(&on, &inst, &Budget::unlimited()).unwrap();
        let (without, none) = solve_within(&GmoMatch::default(), &inst, &Budget::unlimited()).unwrap();
        assert!(with.verified && without.verified && none.is_empty(), "seed {seed}");
        assert_eq!(with.vehicles, without.vehicles, "seed {seed}: rebalancing changes no plan");
        let idle: Vec<_> = inst
            .vehicles()
            .iter()
            .filter(|v| v.onboard.is_empty() && !with.vehicles.iter().any(|s| s.id == v.id))
            .map(|v| v.id)
            .collect();
        let origins: Vec<_> = with.unserved.iter().map(|&r| inst.request(r).origin).collect();
        assert_eq!(m.len(), idle.len().min(with.unserved.len()), "seed {seed}");
        for (v, n) in &m {
            assert!(idle.contains(v) && origins.contains(n), "seed {seed}: {v:?} -> {n:?}");
        }
        let written: Vec<[u32; 2]> =
            with.details.get("rebalancing").map_or_else(Vec::new, |d| serde_json::from_value(d.clone()).unwrap());
        assert_eq!(written, m.iter().map(|(v, n)| [v.0, n.0]).collect::<Vec<_>>(), "seed {seed}");
        moved += m.len();
    }
    assert!(moved > 0, "the seeds leave idle vehicles and unserved requests");
    // The setting parses as documented; a bad value names itself.
    let s = Settings::parse(&["rebalancing=on"]).unwrap();
    assert!(by_name("gmomatch", &s).is_ok());
    let e = by_name("gmomatch", &Settings::parse(&["rebalancing=yes"]).unwrap()).err().unwrap().to_string();
    assert!(e.contains("rebalancing"), "{e}");
}
