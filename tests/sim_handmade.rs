//! Hand-made scenarios with every time worked out by hand (docs/simulation.md): explicit trips
//! (`[[demand.trip]]`) and start nodes (`fleet.nodes`) on small grids.
//!
//! `grid:RxC` (src/network/generators.rs): node `(i, j)` is `i·C + j`, links of 200 m both ways between
//! neighbours at 10 m/s, so **20 s per link** and `tt(a, b) = 20 s ×` the Manhattan distance under free
//! flow; 1,800 veh/h per link. `grid:3x3`:
//!
//! ```text
//! 6 7 8
//! 3 4 5
//! 0 1 2
//! ```
//!
//! Times: `07:45:00` is 27,900 s; updates at `27,900 + k·Δ`.
//!
//! **Not reachable: waiting for `e_r`.** A request is revealed at `t_r = e_r` and a vehicle learns of
//! it at the first update at or after `t_r`, so it can never stand at the pickup before `e_r`: the
//! simulator's waiting branch is dead in practice (no test can reach it through a scenario). What is
//! reachable is checked instead: a pickup is never before the first update after the reveal.

#[path = "common/sim.rs"]
mod sim;

use ridematch::model::StopKind;
use ridematch::sim::events::EndReason;
use ridematch::sim::{tables, Event};
use sim::{dropoffs_s, invariants, load, pickups_s, run, scenario, trip_links, trips_toml, vehicle_links};

/// `(time, origin, destination, shared)` of one explicit trip.
type T = (&'static str, u32, u32, bool);

/// A scenario on `network` with the given top-level lines, explicit trips, one vehicle per start
/// node, and `[traffic]` lines (`mode = "off"` unless they say otherwise).
fn toml(network: &str, top: &str, trips: &[T], nodes: &[u32], capacity: u32, traffic: &str) -> String {
    let mut s = format!("version = 1\nnetwork = \"{network}\"\n{top}\n[demand]\nstart = \"07:45\"\nend = \"08:00\"\n");
    s += &trips_toml(trips);
    s += &format!("[fleet]\nsize = {}\ncapacity = {capacity}\nnodes = {nodes:?}\n", nodes.len());
    s += &format!("[traffic]\n{}\n", if traffic.is_empty() { "mode = \"off\"" } else { traffic });
    s
}

/// Runs the scenario; asserts every batch re-checks and every invariant of the log holds.
fn run_ok(text: &str) -> Vec<Event> {
    let sc = scenario(text);
    let (events, recheck) = run(&sc);
    assert!(recheck.failures.is_empty(), "{:?}", recheck.failures);
    let problems = invariants(&events, &load(&sc.network).network);
    assert!(problems.is_empty(), "{problems:#?}");
    events
}

fn end(events: &[Event]) -> (i64, EndReason) {
    match events.last() {
        Some(&Event::End { t_ms, reason, .. }) => (t_ms / 1000, reason),
        other => panic!("last event {other:?}"),
    }
}

fn expiries(events: &[Event]) -> Vec<(u32, i64)> {
    events
        .iter()
        .filter_map(|e| if let Event::Expire { t_ms, request } = *e { Some((request, t_ms / 1000)) } else { None })
        .collect()
}

/// Two requests pooled in the one vehicle of capacity 2, standing at node 0; Δ = 30 s, f = 5 min.
/// r0 at 27,910 from 0 to 8 (H = 4 links = 80 s), r1 at 27,920 from 1 to 8 (H = 60 s). Both are open at
/// the update 27,930: pick up r0 there at once (27,930), drive 0 → 1 (20 s) and pick up r1 (27,950),
/// drive 1 → 8 (60 s) and drop both (28,010). Any other order is longer (r1 first: 28,050).
const POOLING: &[T] = &[("07:45:10", 0, 8, true), ("07:45:20", 1, 8, true)];

#[test]
fn two_requests_pool_in_one_vehicle_at_the_hand_computed_times() {
    let events = run_ok(&toml("grid:3x3", "update_interval_s = 30", POOLING, &[0], 2, ""));
    assert_eq!(pickups_s(&events), [(0, 0, 27_930), (1, 0, 27_950)]);
    assert_eq!(dropoffs_s(&events), [(0, 0, 28_010), (1, 0, 28_010)]);
    // The first update after 28,010 ends the run.
    assert_eq!(end(&events), (28_020, EndReason::Finished));
    let t = tables(&events).unwrap();
    let r: Vec<_> = t.requests.iter().map(|r| (r.direct_s, r.latest_departure_s, r.latest_arrival_s)).collect();
    assert_eq!(r, [(80, 28_210, 28_290), (60, 28_220, 28_280)]);
    // Waits 20 s and 30 s; both ride a shortest path, so no detour.
    let ms = |x: Option<f64>| (x.unwrap() * 1000.0).round() as i64;
    assert_eq!(
        t.requests.iter().map(|r| (ms(r.wait_s), ms(r.detour_s))).collect::<Vec<_>>(),
        [(20_000, 0), (30_000, 0)]
    );
    assert_eq!(t.summary.requests_served, 2);
    assert!((t.summary.service_rate.unwrap() - 1.0).abs() < 1e-12);
    // 4 links of 200 m: 0.8 km.
    assert!((t.summary.vkt_km_per_vehicle - 0.8).abs() < 1e-9);
    assert_eq!(t.vehicles[0].assignments, 2);
    // No pickup before the first update at or after the reveal (waiting for e_r is unreachable).
    assert!(pickups_s(&events).iter().all(|&(r, _, t)| t >= [27_930, 27_930][r as usize]));
}

/// The same with `dwell_s = 15` after every stop: r0 picked up at 27,930, dwell to 27,945, node 1 at
/// 27,965 (r1), dwell to 27,980, node 8 at 28,040 (drop r0), dwell to 28,055 (drop r1: the dwell
/// follows each stop, also at the same node), dwell to 28,070; the run ends at the update 28,080.
#[test]
fn dwell_shifts_every_later_stop_by_the_dwell() {
    let events = run_ok(&toml("grid:3x3", "update_interval_s = 30\ndwell_s = 15", POOLING, &[0], 2, ""));
    assert_eq!(pickups_s(&events), [(0, 0, 27_930), (1, 0, 27_965)]);
    assert_eq!(dropoffs_s(&events), [(0, 0, 28_040), (1, 0, 28_055)]);
    assert_eq!(end(&events), (28_080, EndReason::Finished));
    // The vehicle leaves node 0 after the dwell (27,945) and node 1 after the next (27,980).
    let links = vehicle_links(&events, 0);
    assert_eq!((links[0].1, links[0].2), (27_945, 27_965));
    assert_eq!((links[1].1, links.last().unwrap().2), (27_980, 28_040));
}

/// One vehicle at node 0, f = 1 min. r0 at 27,910 from 8 to 5 needs the vehicle at node 8 by
/// q = 27,970, but it is 80 s away: at the update 27,930 it would arrive at 28,010. r1 at 27,910 from
/// 1 to 2 is served (pickup 27,950, drop-off 27,970). At 27,960 r0 is still open (27,960 ≤ q) and the
/// vehicle (on link 1 → 2, anchored at node 2 at 27,970) is 40 s from node 8: too late again. At 27,990
/// > q it expires, and with everything served or expired the run ends there.
#[test]
fn a_request_no_vehicle_reaches_in_f_expires_at_the_first_update_past_q() {
    let trips = [("07:45:10", 8, 5, true), ("07:45:10", 1, 2, true)];
    let events = run_ok(&toml("grid:3x3", "update_interval_s = 30\nflexibility_min = 1", &trips, &[0], 2, ""));
    assert_eq!(pickups_s(&events), [(1, 0, 27_950)]);
    assert_eq!(dropoffs_s(&events), [(1, 0, 27_970)]);
    assert_eq!(expiries(&events), [(0, 27_990)]);
    assert_eq!(end(&events), (27_990, EndReason::Finished));
    let s = tables(&events).unwrap().summary;
    assert_eq!((s.requests_total, s.requests_served, s.requests_expired), (2, 1, 1));
    assert!((s.service_rate.unwrap() - 0.5).abs() < 1e-12);
}

/// Trip ids follow request time, then file order; private trips (shared = false) are background
/// traffic, which `traffic = "off"` leaves out.
#[test]
fn explicit_trips_get_ids_in_time_then_file_order() {
    let trips = [("07:46", 3, 5, true), ("07:45:30", 2, 0, false), ("07:45:30", 6, 8, true), ("07:46", 0, 1, true)];
    let events = run_ok(&toml("grid:3x3", "", &trips, &[4], 4, ""));
    let Event::Start { shared_trips, private_trips, .. } = &events[0] else { panic!() };
    assert_eq!((*shared_trips, *private_trips), (3, 0));
    let reveals: Vec<_> = events
        .iter()
        .filter_map(|e| match *e {
            Event::Reveal { t_ms, request, origin, destination, .. } => {
                Some((request, t_ms / 1000, origin, destination))
            }
            _ => None,
        })
        .collect();
    // Id 0 is the private trip 2 → 0 (07:45:30, first in the file), id 1 the shared 6 → 8.
    assert_eq!(reveals, [(1, 27_930, 6, 8), (2, 27_960, 3, 5), (3, 27_960, 0, 1)]);
    assert!(events.iter().any(|e| matches!(e, Event::Place { vehicle: 0, node: 4 })));
}

/// `grid:1x3` (nodes 0 - 1 - 2): link 0 is 0 → 1 and link 2 is 1 → 2. With
/// `flow_capacity_factor = 0.05` each link takes 90 veh/h, one exit per 3600 / 90 = **40 s**, with one
/// lane (the lane capacity scales too); `storage_capacity_factor = 0.01` makes a vehicle 750 m long,
/// so each 200 m link stores **1** vehicle.
///
/// Background: private P1 and P3 from 1 to 2 at 27,900, P1 first in the file. Shared: r0 at 27,905
/// from 0 to 2 (the vehicle stands at node 0), and r1 at 27,925 from 0 to 1, which nothing can serve.
/// Δ = 5 s, f = 0.
///
/// - 27,900: P1 enters link 2; P3 finds it full and waits at node 1. The update's estimates: link 2
///   holds one vehicle, so a vehicle entering now leaves after `max(20, 40·1) = 40 s`; link 0: 20 s.
/// - 27,905: r0 revealed with H = 20 + 40 = 60 s, so q = 27,905 and l = 27,965. The update assigns it:
///   pickup at once, drop-off planned at 27,965. The vehicle enters link 0 (free-flow exit 27,925).
/// - 27,920: P1 leaves link 2 (free flow); P3 enters it; link 2's next exit is 27,920 + 40 = 27,960.
/// - 27,925: the vehicle heads link 0 but link 2 is full: **spillback**. r1 revealed and open, so a
///   batch is built: the vehicle's anchor is node 1 at 27,925 and link 2's estimate is
///   `27,960 + 40·1 − 27,925 = 75 s` (P1's exit left the 5 s window), so the plan drops r0 at 28,000,
///   35 s after l: the window is **widened** (`late_s = 35`). r1 cannot be picked up at 27,925.
/// - 27,930: r1 expires (27,930 > q = 27,925).
/// - 27,960: P3 leaves link 2 at its flow-capacity time; the vehicle leaves link 0 (blocked 35 s) and
///   enters link 2: free-flow exit 27,980, but the next exit is 27,960 + 40 = 28,000. r0 is dropped at
///   **28,000**, 35 s late; the run ends at that update.
fn queue_scenario(stuck_s: f64) -> String {
    let trips = [("07:45", 1, 2, false), ("07:45", 1, 2, false), ("07:45:05", 0, 2, true), ("07:45:25", 0, 1, true)];
    let traffic = format!(
        "mode = \"queue\"\nflow_capacity_factor = 0.05\nstorage_capacity_factor = 0.01\n[traffic.queue]\nstuck_s = {stuck_s}"
    );
    toml("grid:1x3", "update_interval_s = 5\nflexibility_min = 0", &trips, &[0], 2, &traffic)
}

#[test]
fn queue_exit_times_follow_flow_capacity_and_spillback() {
    let net = load("grid:1x3").network;
    assert_eq!((net.link_ends(0).0 .0, net.link_ends(0).1 .0), (0, 1));
    assert_eq!((net.link_ends(2).0 .0, net.link_ends(2).1 .0), (1, 2));
    let events = run_ok(&queue_scenario(3600.0));
    // Trip ids: P1 = 0, P3 = 1, r0 = 2, r1 = 3.
    assert_eq!(trip_links(&events, 0), [(2, 27_900, 27_920)]);
    assert_eq!(trip_links(&events, 1), [(2, 27_920, 27_960)]);
    assert_eq!(vehicle_links(&events, 0), [(0, 27_905, 27_960), (2, 27_960, 28_000)]);
    assert_eq!(pickups_s(&events), [(2, 0, 27_905)]);
    assert_eq!(dropoffs_s(&events), [(2, 0, 28_000)]);
    assert_eq!(expiries(&events), [(3, 27_930)]);
    let reveal = events.iter().find_map(|e| match *e {
        Event::Reveal { request: 2, direct_s, latest_departure, latest_arrival, .. } => {
            Some((direct_s, latest_departure, latest_arrival))
        }
        _ => None,
    });
    assert_eq!(reveal, Some((60, 27_905, 27_965)));
    // The late commitment: widened at the one batch after the delay became known, the run goes on.
    let widens: Vec<_> = events
        .iter()
        .filter_map(|e| match *e {
            Event::Widen { t_ms, request, kind, late_s } => Some((t_ms / 1000, request, kind, late_s)),
            _ => None,
        })
        .collect();
    assert_eq!(widens, [(27_925, 2, StopKind::Dropoff, 35)]);
    assert_eq!(end(&events), (28_000, EndReason::Finished));
    let s = tables(&events).unwrap().summary;
    assert_eq!((s.lateness.late_pickups, s.lateness.late_dropoffs, s.lateness.widenings), (0, 1, 1));
    assert!((s.lateness.max_late_min - 35.0 / 60.0).abs() < 1e-12);
    assert_eq!((s.requests_served, s.requests_expired, s.private_arrived, s.gridlock_moves), (1, 1, 2, 0));
    // Private trip times 20 s and 60 s.
    assert!((s.traffic_travel_time_min.unwrap() - 40.0 / 60.0).abs() < 1e-12);
}

/// The gridlock rule holds for a shared vehicle too, although the simulator reroutes it at every
/// update (Δ = 5 s): with `stuck_s = 10` the vehicle blocked at the head of link 0 from 27,925 moves on
/// at 27,935 (a gridlock move: link 2 then holds 2 vehicles). Behind P3 (FIFO) it leaves link 2 at the
/// next exit slot after P3's 27,960, at 28,000, so r0 is dropped when it was before. P3, waiting at
/// node 1 since 27,900, moves onto the full link 2 at 27,910 by the same rule (and still leaves it at
/// 27,960, P1's exit + 40 s): two gridlock moves.
#[test]
fn a_blocked_shared_vehicle_moves_on_after_stuck_s_despite_rerouting() {
    let events = run_ok(&queue_scenario(10.0));
    let links: Vec<_> = events
        .iter()
        .filter_map(|e| match *e {
            Event::Link { t_ms, entered_ms, link, vehicle: Some(0), forced, .. } => {
                Some((link, entered_ms / 1000, t_ms / 1000, forced))
            }
            _ => None,
        })
        .collect();
    assert_eq!(links, [(0, 27_905, 27_935, true), (2, 27_935, 28_000, false)]);
    assert_eq!(dropoffs_s(&events), [(2, 0, 28_000)]);
    let Some(&Event::End { gridlock_moves, .. }) = events.last() else { panic!() };
    assert_eq!(gridlock_moves, 2);
    assert_eq!(trip_links(&events, 1), [(2, 27_910, 27_960)]);
}

/// The time cap: r0 at 27,900 from 0 to 8 (80 s) with `end_cap_h = 0.01` (36 s after the last reveal,
/// cap 27,936). The vehicle picks r0 up at 27,900 and leaves links at 27,920, 27,940 and 27,960; the
/// update 27,960 is past the cap, so the run stops there with r0 on board, unfinished, and the fourth
/// link (entered at 27,960) logged as a partial traversal of 0 m.
#[test]
fn a_run_past_its_time_cap_stops_and_says_so() {
    let text = toml("grid:3x3", "update_interval_s = 30\nend_cap_h = 0.01", &[("07:45", 0, 8, true)], &[0], 2, "");
    let events = run_ok(&text);
    assert_eq!(end(&events), (27_960, EndReason::TimeCap));
    assert_eq!(pickups_s(&events), [(0, 0, 27_900)]);
    assert!(dropoffs_s(&events).is_empty());
    let links = vehicle_links(&events, 0);
    assert_eq!(
        links.iter().map(|l| (l.1, l.2)).collect::<Vec<_>>(),
        [(27_900, 27_920), (27_920, 27_940), (27_940, 27_960), (27_960, 27_960)]
    );
    let partial: Vec<_> = events
        .iter()
        .filter_map(|e| match *e {
            Event::Link { partial, metres, .. } => Some((partial, metres)),
            _ => None,
        })
        .collect();
    assert!(partial[..3].iter().all(|&(p, m)| !p && (m - 200.0).abs() < 1e-9));
    assert!(partial[3].0 && partial[3].1.abs() < 1e-9);
    let t = tables(&events).unwrap();
    assert_eq!(t.requests[0].status, "unfinished");
    assert_eq!((t.summary.requests_unfinished, t.summary.requests_served, t.summary.requests_expired), (1, 0, 0));
    assert!((t.summary.vkt_km_per_vehicle - 0.6).abs() < 1e-9);
}

/// Rebalancing (Alonso-Mora, on by default): r0 at 27,910 from 8 to 5 with f = 1 min cannot be reached
/// from node 0 (as in the expiry test), so at 27,930 the idle vehicle is sent to its origin, node 8
/// (80 s away). r0 expires at 27,990 and the run ends there, the vehicle having left three links
/// (27,950, 27,970, 27,990) and standing at the start of the fourth: a partial traversal.
#[test]
fn an_idle_vehicle_rebalances_to_an_ignored_origin() {
    let top = "update_interval_s = 30\nflexibility_min = 1\n[matcher]\nalgo = \"alonso-mora\"";
    let events = run_ok(&toml("grid:3x3", top, &[("07:45:10", 8, 5, true)], &[0], 2, ""));
    let moves: Vec<_> = events
        .iter()
        .filter_map(|e| {
            if let Event::Rebalance { t_ms, vehicle, node } = *e {
                Some((t_ms / 1000, vehicle, node))
            } else {
                None
            }
        })
        .collect();
    assert_eq!(moves, [(27_930, 0, 8)]);
    assert_eq!(expiries(&events), [(0, 27_990)]);
    assert_eq!(end(&events), (27_990, EndReason::Finished));
    let links = vehicle_links(&events, 0);
    assert_eq!(links.iter().map(|l| l.2).collect::<Vec<_>>(), [27_950, 27_970, 27_990, 27_990]);
    let net = load("grid:3x3").network;
    assert_eq!(net.link_ends(links[3].0 as usize).1 .0, 8, "the fourth link ends at node 8");
}

/// BPR on `grid:1x3`: `flow_capacity_factor = 1/150` leaves link 0 (0 → 1) 12 veh/h, and an entry counts
/// as 3600 / 300 = 12 veh/h over the trailing 5 minutes, so the `n`-th entry in the window takes
/// `20 · (1 + 0.15 · n⁴)` s: 23 s for the first, 68 s for the second. Two private trips 0 → 1 at
/// 27,900 arrive at 27,923 and 27,968; the mean private trip time is 45.5 s.
#[test]
fn bpr_times_grow_with_the_trailing_entry_flow() {
    let trips = [("07:45", 0, 1, false), ("07:45", 0, 1, false), ("07:46", 2, 1, true)];
    let traffic = "mode = \"bpr\"\nflow_capacity_factor = 0.006666666666666667";
    let events = run_ok(&toml("grid:1x3", "update_interval_s = 30", &trips, &[2], 1, traffic));
    assert_eq!(trip_links(&events, 0), [(0, 27_900, 27_923)]);
    assert_eq!(trip_links(&events, 1), [(0, 27_900, 27_968)]);
    let s = tables(&events).unwrap().summary;
    assert!((s.traffic_travel_time_min.unwrap() - 45.5 / 60.0).abs() < 1e-12);
}
