//! Simulations whose demand is a request CSV on an OSMnx network (`demand.requests_csv`): the ten-node
//! fixture with five hand-written requests, the scenario checks, and ten minutes of the real Manhattan
//! peak hour (`instances/nyc/`), each run through the simulator's invariants with every batch re-checked.

#[path = "common/data.rs"]
mod data;
#[path = "common/sim.rs"]
mod sim;

use ridematch::sim::events::CsvDemand;
use ridematch::sim::{scenario_matcher, simulate, tables, Event, Scenario, ScenarioFile};
use sim::{invariants, ridematch, run, s, Recheck};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/osmnx").join(name)
}

fn csv_scenario() -> Scenario {
    Scenario::load(&fixture("scenario.toml")).unwrap()
}

/// The fixture scenario's text with `from` replaced by `to`, parsed as if it were in the fixture
/// folder; the error message.
fn refused(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(fixture("scenario.toml")).unwrap();
    assert!(text.contains(from), "no '{from}' in the fixture");
    let path = fixture("edited.toml");
    let scenario = Scenario::parse(&path, &text.replacen(from, to, 1));
    let err = match scenario {
        Err(e) => e,
        Ok(sc) => sc
            .load_network()
            .and_then(|net| {
                let m = scenario_matcher(&sc)?;
                simulate(&sc, &net, m.as_ref(), &mut ridematch::sim::Quiet).map(|_| ())
            })
            .expect_err(&format!("accepted: {to}"))
            .in_file(&path),
    };
    err.to_string()
}

#[test]
fn the_csv_requests_in_the_window_are_the_demand() {
    for algo in ["gmomatch", "simonetto", "alonso-mora", "exact", "status-quo"] {
        let mut file = csv_scenario().into_file();
        file.matcher.algo = algo.into();
        let sc = file.validate().unwrap();
        let (events, recheck) = run(&sc);
        let net = sc.load_network().unwrap();
        assert_eq!(invariants(&events, &net.network), Vec::<String>::new(), "{algo}");
        assert!(recheck.failures.is_empty(), "{algo}: {:?}", recheck.failures);
        let reveals: Vec<(i64, u32)> = events
            .iter()
            .filter_map(|e| match e {
                &Event::Reveal { t_ms, pax, .. } => Some((t_ms / 1000, pax)),
                _ => None,
            })
            .collect();
        // Rows 7, 4 and 3 in time order (4 came after 3 in the file), row 3 with two passengers.
        assert_eq!(reveals, vec![(75_610, 1), (75_640, 1), (75_660, 2)], "{algo}");
        let summary = tables(&events).unwrap().summary;
        let counts = summary.requests_csv.clone().unwrap();
        let want =
            CsvDemand { rows: 5, outside: 1, same_node: 1, out_of_order: 1, kept: 3, in_window: 3, ..counts.clone() };
        assert_eq!(counts, want, "{algo}");
        assert!(counts.file.ends_with("requests5.csv"), "{}", counts.file);
        assert_eq!(summary.requests_total, 3, "{algo}");
        if algo != "status-quo" {
            assert_eq!(summary.requests_served, 3, "{algo}: two idle vehicles serve three short trips");
        }
    }
}

#[test]
fn the_window_selects_requests_and_an_empty_window_is_refused() {
    let mut file = csv_scenario().into_file();
    file.demand.end = "21:00:30".into();
    let sc = file.validate().unwrap();
    let (events, _) = run(&sc);
    assert_eq!(tables(&events).unwrap().summary.requests_total, 1);
    let msg = refused("start = \"21:00\"\nend = \"21:05\"", "start = \"22:00\"\nend = \"23:00\"");
    assert!(
        msg.contains("edited.toml")
            && msg.contains("demand.requests_csv")
            && msg.contains("no request of")
            && msg.contains("from 21:00:10 to 21:01:00"),
        "{msg}"
    );
}

#[test]
fn paths_are_relative_to_the_scenario_file() {
    let sc = csv_scenario();
    let folder = fixture("");
    let folder = folder.to_str().unwrap();
    assert!(sc.network.starts_with("osmnx:") && sc.network.contains(folder), "{}", sc.network);
    assert!(sc.demand.requests_csv.as_deref().unwrap().starts_with(folder));
    // The command line from another working folder reads the same files.
    let out = tempfile::tempdir().unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .current_dir(out.path())
        .args(["simulate", "--scenario", s(&fixture("scenario.toml")), "--out", "run"])
        .status()
        .unwrap();
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("run/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["requests_csv"]["in_window"], 3);
    assert_eq!(summary["requests_total"], 3);
}

#[test]
fn bad_csv_scenarios_name_the_field() {
    for (from, to, want) in [
        ("network = \"osmnx:grid10.json\"", "network = \"downtown\"", "demand.requests_csv: needs an osmnx: network"),
        ("start = \"21:00\"", "start = \"21:00\"\ntrips = 10", "demand.trips: must be absent"),
        ("start = \"21:00\"", "start = \"21:00\"\nshared_share = 0.5", "demand.shared_share: must be absent"),
        ("start = \"21:00\"", "start = \"21:00\"\npax = 2", "demand.pax: must be absent"),
        ("start = \"21:00\"", "start = \"21:00\"\nsnap_margin_m = 0", "demand.snap_margin_m: 0 is outside"),
        ("\"requests5.csv\"", "\"no-such.csv\"", "no-such.csv"),
        ("\"osmnx:grid10.json\"", "\"osmnx:no-such.json\"", "no-such.json"),
    ] {
        let msg = refused(from, to);
        assert!(msg.contains("edited.toml") && msg.contains(want), "{to}: got {msg}");
    }
    // On the command line: exit 2 and nothing written.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(fixture("scenario.toml")).unwrap();
    std::fs::write(&bad, text.replace("\"requests5.csv\"", "\"missing.csv\"")).unwrap();
    std::fs::copy(fixture("grid10.json"), dir.path().join("grid10.json")).unwrap();
    let out = ridematch(&["simulate", "--scenario", s(&bad), "--out", s(&dir.path().join("out"))]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml") && err.contains("demand.requests_csv") && err.contains("missing.csv"), "{err}");
    assert!(!dir.path().join("out").exists());
}

/// The NYC scenario file, its data read from `$RIDEMATCH_NYC_DATA` when set; `None` (with a note)
/// outside CI when the data are missing.
fn nyc_scenario(test: &str) -> Option<ScenarioFile> {
    let dir = data::nyc_dir(test)?;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/nyc/peak-cap4-fleet1000.toml");
    let mut sc = Scenario::load(&file).unwrap().into_file();
    if std::env::var_os("RIDEMATCH_NYC_DATA").is_some() {
        sc.network = format!("osmnx:{}", dir.join("manhattan_network.json").display());
        sc.demand.requests_csv = Some(dir.join("nyc_20k.csv").display().to_string());
    }
    Some(sc)
}

#[test]
fn nyc_peak_ten_minutes_keep_the_invariants() {
    let Some(mut file) = nyc_scenario("nyc_peak_ten_minutes_keep_the_invariants") else { return };
    file.demand.end = "21:10".into();
    file.fleet.size = 300;
    let sc = file.validate().unwrap();
    let net = sc.load_network().unwrap();
    let matcher = scenario_matcher(&sc).unwrap();
    let mut recheck = Recheck::for_algo(&sc.matcher.algo);
    let events = simulate(&sc, &net, matcher.as_ref(), &mut recheck).unwrap();
    assert_eq!(invariants(&events, &net.network), Vec::<String>::new());
    assert!(recheck.failures.is_empty(), "{:?}", &recheck.failures[..recheck.failures.len().min(3)]);
    let summary = tables(&events).unwrap().summary;
    let counts = summary.requests_csv.unwrap();
    // nyc_20k.csv with a 500 m margin (tests/osmnx.rs measures the import itself).
    assert_eq!((counts.rows, counts.kept), (19_979, 18_021));
    assert!(counts.in_window > 300, "{counts:?}");
    assert_eq!(summary.requests_total, counts.in_window);
    assert!(summary.service_rate.unwrap() > 0.5, "{:?}", summary.service_rate);
}
