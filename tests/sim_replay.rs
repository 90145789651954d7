//! `ridematch analyze` replays a log before it computes anything from it (docs/simulation.md,
//! "Replaying a log"): on real logs (queue traffic with background vehicles; Alonso-Mora, which
//! reassigns), every single-line mutation (each line deleted, duplicated, swapped with the next; values
//! set out of range or shifted) is either refused, naming `events.jsonl`, the line and the rule, or
//! leaves every file `analyze` writes byte-identical to the run's.

#[path = "common/sim.rs"]
mod sim;

use ridematch::network::{LoadedNetwork, TravelTimes};
use ridematch::report::sim::write_run_into;
use ridematch::sim::replay::replay;
use ridematch::sim::Event;
use serde_json::{json, Value};
use sim::{ok, ridematch, s};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// 60 trips over 5 minutes on `downtown`, 40 % shared, 6 vehicles of 3 seats, queue traffic at 30 % of
/// the links' flow capacity with the private trips as background traffic; a time cap 2.4 minutes after
/// the last request, so that the run ends with riders on board and vehicles on links.
const QUEUE: &str = r#"version = 1
network = "downtown"
seed = 3
update_interval_s = 30
flexibility_min = 4
dwell_s = 5
end_cap_h = 0.04
[demand]
trips = 60
shared_share = 0.4
start = "07:45"
end = "07:50"
[fleet]
size = 6
capacity = 3
[traffic]
mode = "queue"
flow_capacity_factor = 0.3
"#;

/// Alonso-Mora, which releases and reassigns requests, on BPR traffic without background.
const REASSIGNING: &str = r#"version = 1
network = "downtown"
seed = 5
update_interval_s = 20
flexibility_min = 5
[demand]
trips = 50
shared_share = 1.0
start = "07:45"
end = "07:50"
[fleet]
size = 6
capacity = 4
[matcher]
algo = "alonso-mora"
[traffic]
mode = "bpr"
background = false
"#;

const FILES: [&str; 4] = ["summary.json", "updates.csv", "requests.csv", "vehicles.csv"];

struct Run {
    lines: Vec<String>,
    events: Vec<Event>,
    files: Vec<Vec<u8>>,
    network: LoadedNetwork,
    free_flow: TravelTimes,
}

fn simulate(dir: &Path, name: &str, text: &str) -> Run {
    let sc = dir.join(format!("{name}.toml"));
    std::fs::write(&sc, text).unwrap();
    let out = dir.join(name);
    ok(&["simulate", "--scenario", s(&sc), "--out", s(&out), "--events"]);
    let log = std::fs::read_to_string(out.join("events.jsonl")).unwrap();
    let lines: Vec<String> = log.lines().map(String::from).collect();
    let events: Vec<Event> = lines.iter().map(|l| serde_json::from_str(l).unwrap()).collect();
    let Some(Event::Start { scenario, .. }) = events.first() else { panic!("no start") };
    let network = scenario.load_network().unwrap();
    let free_flow = network.oracle().unwrap();
    let files = FILES.iter().map(|f| std::fs::read(out.join(f)).unwrap()).collect();
    Run { lines, events, files, network, free_flow }
}

/// What the replay made of a mutated log.
#[derive(Debug)]
enum Verdict {
    /// Refused at this line with this message.
    Refused(usize, String),
    /// Accepted, and every file is the run's.
    Same,
    /// Accepted with different files: the defect.
    Differs(String),
}

fn judge(run: &Run, dir: &Path, events: &[Event]) -> Verdict {
    let numbered: Vec<(usize, Event)> = events.iter().cloned().enumerate().map(|(i, e)| (i + 1, e)).collect();
    if let Err(e) = replay(&numbered, &run.network.network, &run.free_flow) {
        let msg = e.to_string();
        let line = msg
            .strip_prefix("line ")
            .and_then(|m| m.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("a refusal without its line: {msg}"));
        return Verdict::Refused(line, msg);
    }
    let out = tempfile::tempdir_in(dir).unwrap();
    if let Err(e) = write_run_into(out.path(), events, false) {
        return Verdict::Differs(format!("the replay accepted what the indicators refuse: {e}"));
    }
    for (f, run_bytes) in FILES.iter().zip(&run.files) {
        if std::fs::read(out.path().join(f)).unwrap() != *run_bytes {
            return Verdict::Differs(format!("{f} differs"));
        }
    }
    Verdict::Same
}

/// A mutated log as text lines: parsed (a line that does not parse is refused at its line, as
/// `analyze` refuses it), then judged.
fn judge_lines(run: &Run, dir: &Path, lines: &[String]) -> Verdict {
    let mut events = Vec::with_capacity(lines.len());
    for (i, l) in lines.iter().enumerate() {
        match serde_json::from_str::<Event>(l) {
            Ok(e) => events.push(e),
            Err(e) => return Verdict::Refused(i + 1, format!("line {}: {e}", i + 1)),
        }
    }
    judge(run, dir, &events)
}

/// Tallies verdicts; panics on the first accepted mutation whose files differ, or a refusal named
/// before the first changed line (the lines before it are the run's own, which the replay accepts).
#[derive(Default)]
struct Tally {
    refused: usize,
    same: usize,
    /// The first refusal of each mutation class: (class, lines, line, message), for the CLI check.
    samples: BTreeMap<String, (Vec<String>, usize, String)>,
}

impl Tally {
    fn record(&mut self, class: &str, what: &str, first_changed: usize, v: Verdict, lines: impl Fn() -> Vec<String>) {
        match v {
            Verdict::Refused(line, msg) => {
                assert!(
                    line >= first_changed,
                    "{what}: refused at line {line} before the change at {first_changed}: {msg}"
                );
                let rule = msg.split_once("): ").or_else(|| msg.split_once(": ")).map_or("", |p| p.1);
                assert!(rule.len() > 5, "{what}: no rule in '{msg}'");
                self.refused += 1;
                self.samples.entry(class.to_string()).or_insert_with(|| (lines(), line, msg));
            }
            Verdict::Same => self.same += 1,
            Verdict::Differs(why) => panic!("{what}: accepted, but {why}"),
        }
    }
}

/// Assignments that are not the last word on their request: a later assign moves it (Alonso-Mora), or
/// no pickup follows (the time cap came first). The replay cannot confirm such an assign's vehicle or
/// request (docs/simulation.md).
fn unconfirmed_assigns(events: &[Event]) -> BTreeSet<usize> {
    let mut last: BTreeMap<u32, usize> = BTreeMap::new();
    let mut confirmed = BTreeSet::new();
    for (i, e) in events.iter().enumerate() {
        match *e {
            Event::Assign { request, .. } => {
                last.insert(request, i);
            }
            Event::Pickup { request, .. } => {
                confirmed.extend(last.get(&request).copied());
            }
            _ => {}
        }
    }
    (0..events.len()).filter(|i| matches!(events[*i], Event::Assign { .. }) && !confirmed.contains(i)).collect()
}

/// Reveals of requests never picked up, under traffic: their origin and destination appear in no
/// other event (docs/simulation.md).
fn unserved_reveals(events: &[Event]) -> BTreeSet<usize> {
    let picked: BTreeSet<u32> = events
        .iter()
        .filter_map(|e| if let Event::Pickup { request, .. } = *e { Some(request) } else { None })
        .collect();
    (0..events.len())
        .filter(|&i| matches!(events[i], Event::Reveal { request, .. } if !picked.contains(&request)))
        .collect()
}

/// New values for one field: shifted by ±1, zero, −1, out of range; null for the optional ids.
fn new_values(key: &str, v: &Value) -> Vec<Value> {
    let mut out = Vec::new();
    if let Some(i) = v.as_i64() {
        out.extend([json!(i + 1), json!(i - 1), json!(0), json!(-1)]);
        if key.ends_with("_ms") {
            out.extend([json!(i64::MIN), json!(i + 1000)]);
        }
    } else if let Some(x) = v.as_f64() {
        out.extend([json!(0.0), json!(-1.0), json!(1e12), json!(x * 2.0 + 1.0)]);
    } else if let Some(b) = v.as_bool() {
        out.push(json!(!b));
    }
    if ["vehicle", "trip"].contains(&key) {
        out.push(Value::Null);
    }
    if key == "status" {
        out.extend(["idle", "ok", "cut", "solver_failure"].map(|s| json!(s)));
    }
    if key == "reason" {
        out.extend(["finished", "time_cap"].map(|s| json!(s)));
    }
    if key == "kind" {
        out.extend(["pickup", "dropoff"].map(|s| json!(s)));
    }
    out.retain(|n| n != v);
    out
}

/// Every value mutation of line `i`: its top-level fields, the end's counts and totals, and the
/// start's `fleet.size`, `update_interval_s` and `seed`.
fn value_mutations(line: &str) -> Vec<(String, String)> {
    let obj: Value = serde_json::from_str(line).unwrap();
    let mut out = Vec::new();
    let mut push = |path: &[&str], nv: Value| {
        let mut m = obj.clone();
        let mut at = &mut m;
        for p in &path[..path.len() - 1] {
            at = &mut at[*p];
        }
        at[path[path.len() - 1]] = nv.clone();
        out.push((format!("{} = {nv}", path.join(".")), serde_json::to_string(&m).unwrap()));
    };
    let map = obj.as_object().unwrap();
    for (k, v) in map {
        if k == "event" || k == "scenario" || k == "message" || k == "version" {
            continue;
        }
        if let Some(inner) = v.as_object() {
            for (ik, iv) in inner {
                for nv in new_values(ik, iv) {
                    push(&[k, ik], nv);
                }
            }
        } else {
            for nv in new_values(k, v) {
                push(&[k], nv);
            }
        }
    }
    // Flags the log leaves out when false.
    if map["event"] == "link" {
        for flag in ["forced", "partial"] {
            if !map.contains_key(flag) {
                push(&[flag], json!(true));
            }
        }
    }
    if map["event"] == "start" {
        let size = map["scenario"]["fleet"]["size"].as_i64().unwrap();
        push(&["scenario", "fleet", "size"], json!(size + 1));
        push(&["scenario", "fleet", "size"], json!(size - 1));
        push(&["scenario", "update_interval_s"], json!(0));
        push(&["scenario", "update_interval_s"], json!(31));
        push(&["scenario", "seed"], json!(99));
        push(&["scenario", "flexibility_min"], json!(3));
    }
    out
}

/// Up to `per_kind` lines of each event kind, spread over the log (first, last and between).
fn sample_lines(events: &[Event], per_kind: usize) -> Vec<usize> {
    let mut by_kind: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, e) in events.iter().enumerate() {
        by_kind.entry(ridematch::sim::replay::event_name(e)).or_default().push(i);
    }
    let mut out = BTreeSet::new();
    for lines in by_kind.values() {
        let n = lines.len();
        for k in 0..per_kind.min(n) {
            out.insert(lines[if per_kind > 1 { k * (n - 1) / (per_kind - 1) } else { 0 }]);
        }
    }
    out.into_iter().collect()
}

fn mutate_all(run: &Run, dir: &Path, name: &str) -> Tally {
    let mut tally = Tally::default();
    let n = run.events.len();
    // The run's own log is accepted and gives back its files.
    assert!(matches!(judge(run, dir, &run.events), Verdict::Same), "{name}: the unmutated log");
    let lines_with = |edit: &dyn Fn(&mut Vec<String>)| {
        let mut l = run.lines.clone();
        edit(&mut l);
        l
    };
    for i in 0..n {
        let mut ev = run.events.clone();
        ev.remove(i);
        let v = judge(run, dir, &ev);
        // Deleting the end makes the line before it the last.
        tally.record("delete", &format!("{name}: line {} deleted", i + 1), (i + 1).min(n - 1), v, || {
            lines_with(&|l| {
                l.remove(i);
            })
        });
        let mut ev = run.events.clone();
        ev.insert(i + 1, run.events[i].clone());
        let v = judge(run, dir, &ev);
        tally.record("duplicate", &format!("{name}: line {} duplicated", i + 1), i + 2, v, || {
            lines_with(&|l| l.insert(i + 1, l[i].clone()))
        });
        if i + 1 < n {
            let mut ev = run.events.clone();
            ev.swap(i, i + 1);
            let v = judge(run, dir, &ev);
            tally.record("swap", &format!("{name}: lines {} and {} swapped", i + 1, i + 2), i + 1, v, || {
                lines_with(&|l| l.swap(i, i + 1))
            });
        }
    }
    let traffic = run.network.network.node_count() > 0
        && !matches!(run.events[0], Event::Start { traffic: ridematch::sim::traffic::TrafficMode::Off, .. });
    let (unconfirmed, unserved) = (unconfirmed_assigns(&run.events), unserved_reveals(&run.events));
    for i in sample_lines(&run.events, 5) {
        for (what, line) in value_mutations(&run.lines[i]) {
            let key = what.split(" = ").next().unwrap();
            // The documented limits of the replay (docs/simulation.md): values no other event confirms,
            // whose range alone it checks (the negative ones are among the mutations and refused).
            let negative = what.ends_with("= -1") || what.ends_with("= -1.0");
            if (unconfirmed.contains(&i) && ["vehicle", "request"].contains(&key))
                || (traffic && unserved.contains(&i) && ["origin", "destination"].contains(&key))
                || (!negative && key.starts_with("wall."))
            {
                continue;
            }
            let mut lines = run.lines.clone();
            lines[i] = line;
            let v = judge_lines(run, dir, &lines);
            let what = format!("{what} in {}", lines[i]);
            let class = format!("{} {key}", ridematch::sim::replay::event_name(&run.events[i]));
            tally.record(&class, &format!("{name}: line {}: {what}", i + 1), i + 1, v, || lines.clone());
        }
    }
    tally
}

/// `analyze` refuses the first mutation of each class with exit 2, naming the file, the line and the
/// rule the replay named, and writes nothing.
fn check_cli(dir: &Path, name: &str, tally: &Tally) {
    for (k, (class, (lines, line, msg))) in tally.samples.iter().enumerate() {
        let run = dir.join(format!("{name}-cli-{k}"));
        std::fs::create_dir(&run).unwrap();
        std::fs::write(run.join("events.jsonl"), lines.join("\n") + "\n").unwrap();
        let out = run.join("out");
        let r = ridematch(&["analyze", s(&run), "--out", s(&out)]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{name} {class}: {err}");
        let rule = msg.split_once(": ").map_or(msg.as_str(), |p| p.1);
        for want in ["events.jsonl", &format!("line {line}"), rule] {
            assert!(err.contains(want), "{name} {class}: '{want}' not in {err}");
        }
        assert!(!out.exists(), "{name} {class}: analyze failed but wrote {}", out.display());
    }
}

#[test]
fn every_single_line_mutation_of_a_queue_log_is_refused_or_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let run = simulate(dir.path(), "queue", QUEUE);
    let kinds: BTreeSet<&str> = run.events.iter().map(ridematch::sim::replay::event_name).collect();
    for k in ["reveal", "assign", "pickup", "dropoff", "depart", "arrive", "link", "expire", "update"] {
        assert!(kinds.contains(k), "the queue run logs no {k}: {kinds:?}");
    }
    assert!(run.events.iter().any(|e| matches!(e, Event::Link { partial: true, .. })), "no partial traversal");
    assert!(matches!(run.events.last(), Some(Event::End { reason: ridematch::sim::events::EndReason::TimeCap, .. })));
    // One time unit: every timed event carries `t_ms`, none a `t` in seconds.
    for l in &run.lines {
        let v: Value = serde_json::from_str(l).unwrap();
        let timed = !["start", "place"].contains(&v["event"].as_str().unwrap());
        assert!(v.get("t").is_none() && (v.get("t_ms").is_some() == timed), "{l}");
    }
    let tally = mutate_all(&run, dir.path(), "queue");
    assert!(tally.refused > 3 * run.events.len(), "{} refused", tally.refused);
    check_cli(dir.path(), "queue", &tally);
}

#[test]
fn every_single_line_mutation_of_an_alonso_mora_log_is_refused_or_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let run = simulate(dir.path(), "am", REASSIGNING);
    let Some(Event::End { .. }) = run.events.last() else { panic!() };
    let summary: Value = serde_json::from_slice(&run.files[0]).unwrap();
    assert!(summary["reassignments"].as_u64().unwrap() > 0, "no reassignment: {summary}");
    let tally = mutate_all(&run, dir.path(), "am");
    assert!(tally.refused > 3 * run.events.len(), "{} refused", tally.refused);
    check_cli(dir.path(), "am", &tally);
}

/// The messages of the checks that need no replay name the file and line too: an empty log, a first
/// line that is not `start`, an unknown event.
#[test]
fn structural_refusals_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, want) in [
        ("empty", "", "line 1"),
        (
            "no-start",
            "{\"event\":\"place\",\"vehicle\":0,\"node\":0}\n",
            "line 1 (place): the first event must be 'start'",
        ),
        ("unknown", "\n{\"event\":\"teleport\"}\n", "line 2: unknown variant `teleport`"),
    ] {
        let d = dir.path().join(name);
        std::fs::create_dir(&d).unwrap();
        std::fs::write(d.join("events.jsonl"), text).unwrap();
        let r = ridematch(&["analyze", s(&d)]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("events.jsonl") && err.contains(want), "{name}: {err}");
    }
}

/// A run without shared requests has no service rate: `null` in summary.json, not 0.
#[test]
fn a_run_without_requests_has_a_null_service_rate() {
    let text = format!(
        "version = 1\nnetwork = \"grid:3x3\"\nseed = 1\n[demand]\nstart = \"07:45\"\nend = \"07:46\"\n{}\
         [fleet]\nsize = 1\ncapacity = 2\n[traffic]\nmode = \"bpr\"\n",
        sim::trips_toml(&[("07:45:10", 0, 8, false)])
    );
    let (events, _) = sim::run(&sim::scenario(&text));
    let net = sim::load("grid:3x3");
    assert_eq!(sim::invariants(&events, &net.network), Vec::<String>::new());
    let t = ridematch::sim::tables(&events).unwrap();
    assert_eq!((t.summary.requests_total, t.summary.private_arrived), (0, 1));
    assert_eq!(t.summary.service_rate, None);
    let json: Value = serde_json::to_value(&t.summary).unwrap();
    assert!(json["service_rate"].is_null(), "{json}");
}
