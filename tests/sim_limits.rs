//! Limits in simulation are statuses: an update whose matcher call a work limit cut is counted
//! (`updates_cut`, `status = cut` in updates.csv) and the run goes on with the matcher's fallback.

use ridematch::network::NetSpec;
use ridematch::sim::{scenario_matcher, simulate, tables, Quiet, Scenario};
use std::path::Path;

const SMALL: &str = r#"
version = 1
name = "limits"
[demand]
trips = 160
shared_share = 0.4
start = "07:45"
end = "07:55"
[fleet]
size = 6
capacity = 4
[matcher]
algo = "ALGO"
options = { OPTIONS }
"#;

fn run(algo: &str, options: &str) -> ridematch::sim::Summary {
    let text = SMALL.replace("ALGO", algo).replace("OPTIONS", options);
    let scenario = Scenario::parse(Path::new("limits.toml"), &text).unwrap();
    let network = NetSpec::parse(&scenario.network).unwrap().load().unwrap();
    let matcher = scenario_matcher(&scenario).unwrap();
    let events = simulate(&scenario, &network, matcher.as_ref(), &mut Quiet).unwrap();
    tables(&events).unwrap().summary
}

#[test]
fn cut_updates_are_counted_and_the_run_finishes() {
    for (algo, tight, loose) in [("exact", "max_columns = 1", ""), ("alonso-mora", "max_trips_per_vehicle = 1", "")] {
        let cut = run(algo, tight);
        assert!(cut.updates_cut > 0, "{algo} {tight}: {} cut updates", cut.updates_cut);
        assert_eq!(cut.requests_served + cut.requests_expired + cut.requests_unfinished, cut.requests_total);
        let free = run(algo, loose);
        assert_eq!(free.updates_cut, 0, "{algo} without a tight limit");
    }
}

/// A matcher that refuses every batch, as Alonso-Mora does when a vehicle's drop-off-only route misses a
/// widened window on a network without the triangle inequality.
struct Refuses;

impl ridematch::matching::Matcher for Refuses {
    fn name(&self) -> &'static str {
        "refuses"
    }

    fn run(
        &self,
        _inst: &ridematch::model::Instance,
        _budget: &ridematch::matching::Budget,
    ) -> Result<ridematch::matching::MatchOutcome, ridematch::Error> {
        Err(ridematch::Error::invalid("vehicles[0]", "refused"))
    }
}

#[test]
fn a_matcher_that_cannot_run_is_a_counted_status_and_the_run_finishes() {
    let text = SMALL.replace("ALGO", "status-quo").replace("OPTIONS", "");
    let scenario = Scenario::parse(Path::new("limits.toml"), &text).unwrap();
    let network = NetSpec::parse(&scenario.network).unwrap().load().unwrap();
    let events = simulate(&scenario, &network, &Refuses, &mut Quiet).unwrap();
    let s = tables(&events).unwrap().summary;
    let failures = events.iter().filter(|e| matches!(e, ridematch::sim::Event::MatcherFailure { .. })).count();
    assert!(s.updates_solver_failure > 0 && s.updates_solver_failure == failures, "{s:?}");
    assert_eq!(s.requests_served, 0);
    assert_eq!(s.requests_expired, s.requests_total);
}

/// Issue 20, defect 5: the documented maximum of `demand.trips` is one that runs (a million); the
/// former 5e6 did not finish.
#[test]
fn the_trip_limit_is_a_million() {
    let text = SMALL.replace("ALGO", "gmomatch").replace("OPTIONS", "");
    for (trips, ok) in [(1e6, true), (1_000_001.0, false), (5e6, false)] {
        let mut s = Scenario::parse(Path::new("limits.toml"), &text).unwrap().into_file();
        s.demand.trips = Some(trips);
        match s.validate() {
            Ok(_) => assert!(ok, "{trips} trips accepted"),
            Err(e) => assert!(!ok && e.to_string().contains("demand.trips"), "{trips}: {e}"),
        }
    }
}
