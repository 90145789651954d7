//! Bad scenario files and `simulate` options (docs/cli.md, as `tests/bad_input.rs` for instances): each
//! exits 2 with the scenario file and the field in the message, never panics, and writes neither the
//! `--out` folder nor the `--dump-batches` folder.

#[path = "common/sim.rs"]
mod sim;

use sim::{ridematch, s};
use std::path::Path;

/// A valid scenario on `grid:3x3` with explicit trips and start nodes; each test breaks one thing.
const VALID: &str = r#"version = 1
network = "grid:3x3"
update_interval_s = 30
[demand]
start = "07:45"
end = "07:50"
[[demand.trip]]
time = "07:45:10"
origin = 0
destination = 8
[[demand.trip]]
time = "07:46"
origin = 2
destination = 6
[[demand.trip]]
time = "07:47"
origin = 3
destination = 5
[fleet]
size = 1
capacity = 2
nodes = [4]
[traffic]
mode = "off"
"#;

/// `VALID` with `from` replaced by `to` (which must occur).
fn with(from: &str, to: &str) -> String {
    assert!(VALID.contains(from), "{from}");
    VALID.replacen(from, to, 1)
}

/// Writes `text` as a scenario and runs `simulate` on it with `extra`; asserts exit 2, every fragment
/// and the scenario's path in the message, and no output folder; returns the message.
fn refused(text: &str, extra: &[&str], fragments: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("bad.toml");
    std::fs::write(&sc, text).unwrap();
    let msg = refused_at(&sc, extra, fragments);
    assert!(msg.contains(s(&sc)), "the message does not name {}:\n{msg}", sc.display());
    msg
}

/// Runs `simulate --scenario SCENARIO --out OUT --dump-batches DUMP` plus `extra` in a fresh folder;
/// asserts exit 2, every fragment in stderr, nothing on stdout, and neither folder created.
fn refused_at(scenario: &Path, extra: &[&str], fragments: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let (out, dump) = (dir.path().join("out"), dir.path().join("dump"));
    let mut args = vec!["simulate", "--scenario", s(scenario), "--out", s(&out), "--dump-batches", s(&dump)];
    args.extend(extra);
    let r = ridematch(&args);
    let msg = String::from_utf8_lossy(&r.stderr).into_owned();
    assert_eq!(r.status.code(), Some(2), "{args:?}: {msg}");
    assert!(r.stdout.is_empty(), "{args:?} wrote to stdout");
    for f in fragments {
        assert!(msg.contains(f), "message lacks {f:?}:\n{msg}");
    }
    assert!(!out.exists() && !dump.exists(), "{args:?} failed but wrote output");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{args:?} left files behind");
    msg
}

#[test]
fn the_valid_scenario_runs() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("ok.toml");
    std::fs::write(&sc, VALID).unwrap();
    let out = dir.path().join("out");
    let r = ridematch(&["simulate", "--scenario", s(&sc), "--out", s(&out)]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out.join("summary.json").exists());
}

#[test]
fn an_unknown_field_is_named_with_its_line() {
    refused(&with("capacity = 2", "capacity = 2\nseats = 3"), &[], &["line 22", "seats"]);
    refused(&with("origin = 3", "origin = 3\nparty = 2"), &[], &["line 18", "party"]);
}

#[test]
fn a_bad_value_is_named_by_its_field() {
    refused(&with("capacity = 2", "capacity = 0"), &[], &["fleet.capacity"]);
    refused(&with("update_interval_s = 30", "update_interval_s = 0"), &[], &["update_interval_s", "0"]);
    refused(&with("capacity = 2", "capacity = \"two\""), &[], &["fleet.capacity (line 21", "expected u32"]);
    refused(&with("mode = \"off\"", "mode = \"jam\""), &[], &["jam"]);
}

#[test]
fn a_wrong_version_is_refused() {
    refused(&with("version = 1", "version = 2"), &[], &["version", "reads version 1"]);
}

#[test]
fn a_missing_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.toml");
    refused_at(&missing, &[], &[s(&missing)]);
}

#[test]
fn bad_set_items_are_refused() {
    refused(VALID, &["--set", "cost"], &["--set", "cost"]);
    refused(VALID, &["--set", "bogus=1"], &["bogus"]);
    refused(VALID, &["--set", "cost=fastest-ever"], &["cost", "fastest-ever"]);
}

/// Issue 20: `--set` reaches every scenario key, checked like the file, and names `--set KEY`.
#[test]
fn set_items_of_scenario_keys_are_checked_like_the_file() {
    refused(VALID, &["--set", "fleet.capacity=two"], &["--set fleet.capacity", "expected u32"]);
    refused(VALID, &["--set", "traffic.modus=off"], &["--set traffic.modus", "unknown field `modus`"]);
    refused(VALID, &["--set", "traffic.queue.stuck=5"], &["--set traffic.queue.stuck", "unknown field"]);
    refused(VALID, &["--set", "update_interval_s=0"], &["--set update_interval_s", "0 is outside 1..=3600"]);
    refused(VALID, &["--set", "traffic.flow_capacity_factor=0"], &["--set traffic.flow_capacity_factor", "(0, 1000]"]);
    refused(VALID, &["--set", "demand.start=7:45"], &["--set demand.start", "HH:MM"]);
    refused(VALID, &["--set", "fleet.nodes=[]"], &["--set fleet.nodes", "empty list"]);
    refused(VALID, &["--set", "merge_weight=heavy"], &["--set merge_weight", "'heavy' is not one of"]);
    refused(
        VALID,
        &["--set", "matcher.options.max_candidates=0"],
        &["--set matcher.options.max_candidates", "from 1 to"],
    );
}

/// Issue 20, defect 8: an explicit empty start-node list with a fleet was accepted.
#[test]
fn an_empty_start_node_list_is_refused() {
    refused(&with("nodes = [4]", "nodes = []"), &[], &["fleet.nodes (line 22", "empty list"]);
}

#[test]
fn set_items_change_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("ok.toml");
    std::fs::write(&sc, VALID).unwrap();
    let out = dir.path().join("out");
    let sets = ["update_interval_s=60", "traffic.mode=bpr", "fleet.capacity=3", "merge_weight=savings"];
    let mut args = vec!["simulate", "--scenario", s(&sc), "--out", s(&out), "--events"];
    for set in &sets {
        args.extend(["--set", set]);
    }
    let r = ridematch(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let log = std::fs::read_to_string(out.join("events.jsonl")).unwrap();
    let start: serde_json::Value = serde_json::from_str(log.lines().next().unwrap()).unwrap();
    let scenario = &start["scenario"];
    assert_eq!(scenario["update_interval_s"], 60, "{scenario}");
    assert_eq!(scenario["traffic"]["mode"], "bpr", "{scenario}");
    assert_eq!(scenario["fleet"]["capacity"], 3, "{scenario}");
    assert_eq!(scenario["matcher"]["options"]["merge_weight"], "savings", "{scenario}");
}

#[test]
fn an_unknown_algorithm_is_refused() {
    refused(&with("[fleet]", "[matcher]\nalgo = \"magic\"\n[fleet]"), &[], &["matcher.algo", "magic"]);
    // On the command line clap refuses it before the file is read.
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("ok.toml");
    std::fs::write(&sc, VALID).unwrap();
    refused_at(&sc, &["--algo", "magic"], &["--algo", "magic"]);
}

#[test]
fn a_missing_network_is_named() {
    refused(&with("network = \"grid:3x3\"", "network = \"tntp:/no/such/city\""), &[], &["network", "/no/such/city"]);
    refused(&with("network = \"grid:3x3\"", "network = \"grid:0x3\""), &[], &["network"]);
    // `od = "network"` on a network without OD demand (drawn trips).
    let drawn = "version = 1\nnetwork = \"grid:3x3\"\n[demand]\nod = \"network\"\ntrips = 10\nshared_share = 0.5\n\
                 [fleet]\nsize = 1\ncapacity = 2\n";
    refused(drawn, &[], &["demand.od", "no OD demand"]);
}

#[test]
fn explicit_trips_are_checked_field_by_field() {
    refused(&with("time = \"07:47\"", "time = \"07:50\""), &[], &["demand.trip[2].time", "outside the loading window"]);
    refused(&with("time = \"07:46\"", "time = \"7:46\""), &[], &["demand.trip[1].time", "HH:MM"]);
    refused(&with("destination = 8", "destination = 0"), &[], &["demand.trip[0].destination", "origin"]);
    // Node indices are checked against the network when the run starts: grid:3x3 has nodes 0..9.
    refused(&with("origin = 3", "origin = 9"), &[], &["demand.trip[2].origin", "node 9", "0..9"]);
    refused(&with("destination = 6", "destination = 99"), &[], &["demand.trip[1].destination", "node 99"]);
    // A listed demand takes no drawn-demand fields; a drawn one needs them.
    refused(&with("[demand]", "[demand]\ntrips = 10"), &[], &["demand.trips", "absent"]);
    refused(&with("[demand]", "[demand]\nshared_share = 0.5"), &[], &["demand.shared_share", "absent"]);
    let no_trips = "version = 1\n[demand]\nshared_share = 0.5\n[fleet]\nsize = 1\ncapacity = 2\n";
    refused(no_trips, &[], &["demand.trips", "missing"]);
    // Drawn trips: a loading window of 1 minute is no whole number of 5-minute slices (the last slice
    // would draw request times up to 4 minutes past demand.end).
    let partial = no_trips.replace("[demand]", "[demand]\ntrips = 10\nstart = \"07:45\"\nend = \"07:46\"");
    refused(&partial, &[], &["demand.end", "whole number of slices"]);
    // Half-minute slices fit.
    sim::scenario(&partial.replace("[demand]", "[demand]\nslice_min = 0.5"));
}

#[test]
fn explicit_start_nodes_are_checked() {
    refused(&with("nodes = [4]", "nodes = [9]"), &[], &["fleet.nodes[0]", "node 9"]);
    refused(&with("nodes = [4]", "nodes = [4, 5]"), &[], &["fleet.nodes", "2 start nodes", "fleet.size = 1"]);
}

/// docs/simulation.md: in simulation a matcher's limits are deterministic caps unless the scenario sets
/// `matcher.wall_clock_limits = true`; a wall-clock option, or Alonso-Mora's published preset (which
/// has wall-clock budgets), is refused otherwise.
#[test]
fn wall_clock_limits_are_refused_unless_asked_for() {
    let am = ["--algo", "alonso-mora"];
    refused(
        VALID,
        &[&am[..], &["--set", "preset=published"]].concat(),
        &["matcher.options.preset", "wall_clock_limits"],
    );
    refused(
        VALID,
        &[&am[..], &["--set", "ilp_time_limit_s=5"]].concat(),
        &["matcher.options.ilp_time_limit_s", "wall_clock_limits"],
    );
    refused(VALID, &["--algo", "exact", "--set", "time_limit_s=5"], &["matcher.options.time_limit_s"]);
}

#[test]
fn events_without_an_output_folder_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, VALID).unwrap();
    let out = ridematch(&["simulate", "--scenario", s(&file), "--events"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--out"));
}
