//! The gridlock count and the `forced` marks of the log agree: every move the gridlock rule makes, of a
//! head onto a full next link or of a departing vehicle from its node onto a full first link, marks one
//! `link` event, and the summary's `gridlock_moves` is the number of marked events. (A departure pushed
//! onto a full link used to be counted without being marked.)

#[path = "common/sim.rs"]
mod sim;

use ridematch::sim::{tables, Event};
use sim::{invariants, load, run, scenario, trips_toml};

/// A `forced` link event: `(vehicle, trip, link, entered s)`.
type Mark = (Option<u32>, Option<u32>, u32, i64);

/// The `forced` link events in log order, and the log's gridlock count.
fn forced(events: &[Event]) -> (Vec<Mark>, u64) {
    let marks = events
        .iter()
        .filter_map(|e| match *e {
            Event::Link { entered_ms, link, vehicle, trip, forced: true, .. } => {
                Some((vehicle, trip, link, entered_ms / 1000))
            }
            _ => None,
        })
        .collect();
    let Some(&Event::End { gridlock_moves, .. }) = events.last() else { panic!("no end event") };
    (marks, gridlock_moves)
}

/// `grid:1x3` as in `sim_handmade.rs`'s spillback case with `stuck_s = 10`: the shared vehicle, held at
/// the head of link 0 (0 → 1) from 27,925, is moved on at 27,935; private trip 1 (P3), waiting at
/// node 1 since 27,900 for the full link 2 (1 → 2), is pushed onto it at 27,910. Two moves, two marks.
#[test]
fn a_departure_pushed_onto_a_full_link_is_marked_forced() {
    let trips = [("07:45", 1, 2, false), ("07:45", 1, 2, false), ("07:45:05", 0, 2, true), ("07:45:25", 0, 1, true)];
    let mut text = "version = 1\nnetwork = \"grid:1x3\"\nupdate_interval_s = 5\nflexibility_min = 0\n".to_string();
    text += "[demand]\nstart = \"07:45\"\nend = \"08:00\"\n";
    text += &trips_toml(&trips);
    text += "[fleet]\nsize = 1\ncapacity = 2\nnodes = [0]\n";
    text += "[traffic]\nmode = \"queue\"\nflow_capacity_factor = 0.05\nstorage_capacity_factor = 0.01\n";
    text += "[traffic.queue]\nstuck_s = 10\n";
    let (events, _) = run(&scenario(&text));
    let (marks, count) = forced(&events);
    assert_eq!(marks, [(Some(0), None, 0, 27_905), (None, Some(1), 2, 27_910)]);
    assert_eq!(count, 2);
}

/// A congested `downtown` run (600 expected trips over 5 minutes, flow capacities × 0.1, storage × 0.2,
/// `stuck_s = 10`) with gridlock moves of both kinds (before the fix two of its moves were shared
/// vehicles pushed from a stop's node onto a full link, counted and not marked): the marks and the
/// count agree.
#[test]
fn the_gridlock_count_is_the_number_of_forced_link_events_on_a_congested_run() {
    let text = "version = 1\nnetwork = \"downtown\"\nseed = 3\nupdate_interval_s = 30\nflexibility_min = 5\n\
                [demand]\nod = \"gravity\"\ntrips = 600\nshared_share = 0.25\nstart = \"07:45\"\nend = \"07:50\"\n\
                [fleet]\nsize = 60\ncapacity = 4\n[matcher]\nalgo = \"gmomatch\"\n\
                [traffic]\nmode = \"queue\"\nflow_capacity_factor = 0.1\nstorage_capacity_factor = 0.2\n\
                [traffic.queue]\nstuck_s = 10\n";
    let sc = scenario(text);
    let (events, recheck) = run(&sc);
    assert!(recheck.failures.is_empty(), "{:?}", recheck.failures);
    let problems = invariants(&events, &load(&sc.network).network);
    assert!(problems.is_empty(), "{problems:#?}");
    let (marks, count) = forced(&events);
    assert!(count > 10, "congested enough for gridlock: {count} moves");
    assert_eq!(marks.len() as u64, count);
    assert_eq!(tables(&events).unwrap().summary.gridlock_moves, count);
}
