//! `examples/custom_traffic.rs` (a traffic model of one's own) run through `simulate_with`: every link
//! takes exactly `factor` times its free-flow time, the run finishes, the same inputs give the same
//! log, and at factor 1 without background traffic it reproduces the built-in `off` model's run.

#[allow(dead_code)]
#[path = "../examples/custom_traffic.rs"]
mod custom_traffic;

use custom_traffic::{run, ConstantSpeed, SCENARIO};
use ridematch::matching::gmomatch::GmoMatch;
use ridematch::sim::events::EndReason;
use ridematch::sim::{scenario_demand, simulate, simulate_with, tables, Event, Quiet, Scenario};
use std::path::Path;

/// The log without its wall-clock fields.
fn timeless(events: &[Event]) -> Vec<Event> {
    events
        .iter()
        .cloned()
        .map(|mut e| {
            match &mut e {
                Event::Update { cost_s, solution_s, .. } => (*cost_s, *solution_s) = (0.0, 0.0),
                Event::End { wall, totals, .. } => {
                    *wall = Default::default();
                    // The sums of the matcher's wall-clock times.
                    (totals.cost_s, totals.solution_s) = (0.0, 0.0);
                }
                _ => {}
            }
            e
        })
        .collect()
}

#[test]
fn every_link_takes_factor_times_free_flow_and_the_run_finishes() {
    let events = run(1.5).unwrap();
    let net = ridematch::network::downtown();
    let mut complete = 0;
    for e in &events {
        if let Event::Link { t_ms, entered_ms, link, partial: false, forced, .. } = *e {
            let free_ms = net.link(link as usize).free_flow_s * 1000;
            assert_eq!(2 * (t_ms - entered_ms), 3 * free_ms, "link {link} entered at {entered_ms} ms");
            assert!(!forced);
            complete += 1;
        }
    }
    assert!(complete > 100, "{complete} traversals");
    let Some(&Event::End { reason, gridlock_moves, .. }) = events.last() else { panic!("no end") };
    assert_eq!((reason, gridlock_moves), (EndReason::Finished, 0));
    let s = tables(&events).unwrap().summary;
    assert!(s.requests_served > 0 && s.private_arrived == s.private_trips && s.private_trips > 0, "{s:?}");
}

#[test]
fn the_same_inputs_give_the_same_log() {
    assert_eq!(timeless(&run(1.5).unwrap()), timeless(&run(1.5).unwrap()));
}

#[test]
fn at_factor_one_it_drives_as_free_flow() {
    let text = format!("{SCENARIO}[traffic]\nmode = \"off\"\n");
    let scenario = Scenario::parse(Path::new("off.toml"), &text).unwrap();
    let network = scenario.load_network().unwrap();
    let built_in = simulate(&scenario, &network, &GmoMatch::default(), &mut Quiet).unwrap();
    let demand = scenario_demand(&scenario, &network, &network.oracle().unwrap()).unwrap();
    let mut traffic = ConstantSpeed::new(&network.network, 1.0);
    let own = simulate_with(&scenario, &network, &demand, &mut traffic, &GmoMatch::default(), &mut Quiet).unwrap();
    assert_eq!(timeless(&own), timeless(&built_in));
}

#[test]
fn trips_that_do_not_fit_the_network_are_refused() {
    let scenario = Scenario::parse(Path::new("custom_traffic.toml"), SCENARIO).unwrap();
    let network = scenario.load_network().unwrap();
    let mut demand = scenario_demand(&scenario, &network, &network.oracle().unwrap()).unwrap();
    demand.trips[3].origin = ridematch::ids::NodeId(9_999);
    let mut traffic = ConstantSpeed::new(&network.network, 1.0);
    let e = simulate_with(&scenario, &network, &demand, &mut traffic, &GmoMatch::default(), &mut Quiet).unwrap_err();
    assert_eq!(e.kind(), ridematch::ErrorKind::BadInput);
    assert!(e.to_string().contains("trips[3]") && e.to_string().contains("node 9999"), "{e}");
}
