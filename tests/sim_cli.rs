//! The simulator through the command line (docs/simulation.md): a run with a single matching update
//! agrees with `ridematch solve` on its dumped batch; dumped batches re-check with `ridematch check`
//! (under traffic too: they carry the link times they were built with); runs are byte-for-byte
//! reproducible with the wall-clock fields masked, Alonso-Mora included, and a different seed differs;
//! `ridematch analyze` gives back a run's files from its log and names the line of a corrupt one.

#[path = "common/sim.rs"]
mod sim;

use serde_json::Value;
use sim::{ok, ridematch, s, trips_toml};
use std::path::{Path, PathBuf};

/// 120 trips over 5 minutes on `downtown`, 30 % shared, 8 vehicles of 4 seats, queue traffic at 30 %
/// of the links' flow capacity (so that estimates move and windows get widened).
const SMALL: &str = r#"version = 1
network = "downtown"
seed = 3
update_interval_s = 30
flexibility_min = 4
[demand]
trips = 120
shared_share = 0.3
start = "07:45"
end = "07:50"
[fleet]
size = 8
capacity = 4
[traffic]
mode = "queue"
flow_capacity_factor = 0.3
"#;

fn write_scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&read(p)).unwrap()
}

/// `simulate --scenario SCENARIO --out OUT --events` plus `extra`.
fn simulate(scenario: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["simulate", "--scenario", s(scenario), "--out", s(out), "--events"];
    args.extend(extra);
    ok(&args);
}

/// Replaces the value of every `"key":` in `line` (a number, or an object for `wall`) by `#`.
fn mask_json_line(line: &str, keys: &[&str]) -> String {
    let mut out = line.to_string();
    for key in keys {
        let pat = format!("\"{key}\":");
        let mut from = 0;
        while let Some(i) = out[from..].find(&pat) {
            let start = from + i + pat.len();
            let end = if out[start..].starts_with('{') {
                start + out[start..].find('}').unwrap() + 1
            } else {
                start + out[start..].find([',', '}']).unwrap()
            };
            out.replace_range(start..end, "#");
            from = start + 1;
        }
    }
    out
}

/// `events.jsonl` with the wall-clock fields masked: the matcher's `cost_s` and `solution_s` per
/// update and the end's `wall` split.
fn masked_events(dir: &Path) -> String {
    read(&dir.join("events.jsonl"))
        .lines()
        .map(|l| mask_json_line(l, &["cost_s", "solution_s", "wall"]) + "\n")
        .collect()
}

/// `updates.csv` with its two timing columns (`cost_s`, `solution_s`) masked.
fn masked_updates(dir: &Path) -> String {
    let text = read(&dir.join("updates.csv"));
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timing: Vec<usize> =
        header.iter().enumerate().filter(|(_, h)| ["cost_s", "solution_s"].contains(h)).map(|(i, _)| i).collect();
    assert_eq!(timing.len(), 2, "{header:?}");
    text.lines()
        .map(|l| {
            let cells: Vec<&str> =
                l.split(',').enumerate().map(|(i, c)| if timing.contains(&i) { "#" } else { c }).collect();
            cells.join(",") + "\n"
        })
        .collect()
}

/// `summary.json` without its wall-clock fields.
fn masked_summary(dir: &Path) -> Value {
    let mut v = json(&dir.join("summary.json"));
    for k in ["wall_time", "cost_time_s_per_update", "solution_time_s_per_update"] {
        v.as_object_mut().unwrap().remove(k).unwrap_or_else(|| panic!("summary.json has no {k}"));
    }
    v
}

/// Two runs of one scenario and seed agree byte for byte outside the wall-clock fields.
fn assert_same_run(a: &Path, b: &Path) {
    for f in ["requests.csv", "vehicles.csv"] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f}");
    }
    assert_eq!(masked_events(a), masked_events(b), "events.jsonl");
    assert_eq!(masked_updates(a), masked_updates(b), "updates.csv");
    assert_eq!(masked_summary(a), masked_summary(b), "summary.json");
}

#[test]
fn same_scenario_and_seed_give_the_same_bytes_and_another_seed_differs() {
    let dir = tempfile::tempdir().unwrap();
    let sc = write_scenario(dir.path(), "small.toml", SMALL);
    for algo in ["gmomatch", "alonso-mora"] {
        let (a, b, c) = (
            dir.path().join(format!("{algo}-a")),
            dir.path().join(format!("{algo}-b")),
            dir.path().join(format!("{algo}-c")),
        );
        simulate(&sc, &a, &["--algo", algo]);
        simulate(&sc, &b, &["--algo", algo]);
        assert_same_run(&a, &b);
        simulate(&sc, &c, &["--algo", algo, "--seed", "4"]);
        assert_ne!(read(&a.join("requests.csv")), read(&c.join("requests.csv")), "{algo}: seed 4 = seed 3");
        assert_ne!(masked_events(&a), masked_events(&c));
        // The run must have matched something for the comparison to mean anything.
        let served = json(&a.join("summary.json"))["requests_served"].as_u64().unwrap();
        assert!(served > 5, "{algo}: {served} served");
    }
}

#[test]
fn analyze_gives_back_every_file_of_the_run_and_names_a_corrupt_line() {
    let dir = tempfile::tempdir().unwrap();
    let sc = write_scenario(dir.path(), "small.toml", SMALL);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    simulate(&sc, &a, &[]);
    ok(&["analyze", s(&a), "--out", s(&b)]);
    for f in ["summary.json", "updates.csv", "requests.csv", "vehicles.csv"] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f} differs after analyze");
    }
    assert!(!b.join("events.jsonl").exists());
    // Without --out the summary goes to stdout, the same document.
    let printed: Value = serde_json::from_slice(&ok(&["analyze", s(&a)]).stdout).unwrap();
    assert_eq!(printed, json(&a.join("summary.json")));

    // A line that is not an event: exit 2, the file and the line named, nothing written.
    let lines: Vec<String> = read(&a.join("events.jsonl")).lines().map(String::from).collect();
    let corrupt = |name: &str, edit: &dyn Fn(&mut Vec<String>)| -> (PathBuf, String) {
        let c = dir.path().join(name);
        std::fs::create_dir(&c).unwrap();
        let mut l = lines.clone();
        edit(&mut l);
        std::fs::write(c.join("events.jsonl"), l.join("\n") + "\n").unwrap();
        let out = dir.path().join(format!("{name}-out"));
        let r = ridematch(&["analyze", s(&c), "--out", s(&out)]);
        assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
        assert!(!out.exists(), "analyze failed but wrote {}", out.display());
        (c, String::from_utf8_lossy(&r.stderr).into_owned())
    };
    let (c, err) = corrupt("cut", &|l| l[4] = l[4][..l[4].len() / 2].to_string());
    let at = format!("{}: line 5", c.join("events.jsonl").display());
    assert!(err.contains(&at), "{err}");
    let (_, err) = corrupt("unknown", &|l| l[2] = r#"{"event":"teleport","vehicle":0}"#.into());
    assert!(err.contains("events.jsonl: line 3") && err.contains("teleport"), "{err}");
    // A log that parses but breaks a replay rule: a pickup given twice (tests/sim_replay.rs tries
    // every single-line mutation).
    let p = lines.iter().position(|x| x.starts_with(r#"{"event":"pickup""#)).unwrap();
    let (_, err) = corrupt("twice", &|l| {
        let dup = l[p].clone();
        l.insert(p + 1, dup);
    });
    assert!(err.contains(&format!("events.jsonl: line {} (pickup)", p + 2)) && err.contains("Onboard"), "{err}");
}

/// Every batch of a congested run, as dumped, passes `ridematch check` (docs/simulation.md): the dump
/// carries the link-time estimates its oracle was built from.
#[test]
fn dumped_batches_recheck_with_the_cli_under_traffic() {
    let dir = tempfile::tempdir().unwrap();
    let sc = write_scenario(dir.path(), "small.toml", SMALL);
    for algo in ["gmomatch", "alonso-mora"] {
        let (out, dump) = (dir.path().join(format!("{algo}-out")), dir.path().join(format!("{algo}-dump")));
        simulate(&sc, &out, &["--algo", algo, "--dump-batches", s(&dump)]);
        let mut instances: Vec<PathBuf> = std::fs::read_dir(&dump)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.to_str().unwrap().ends_with(".instance.json"))
            .collect();
        instances.sort();
        assert!(instances.len() >= 5, "{algo}: {} batches", instances.len());
        let with_times = instances.iter().filter(|p| json(p)["link_times_s"].is_array()).count();
        assert_eq!(with_times, instances.len(), "{algo}: every batch under traffic carries its link times");
        for inst in &instances {
            let sol = PathBuf::from(inst.to_str().unwrap().replace(".instance.json", ".solution.json"));
            let mut args = vec!["check", "--instance", s(inst), "--solution", s(&sol)];
            if algo == "alonso-mora" {
                args.push("--reassignable");
            }
            ok(&args);
        }
    }
}

/// Ten requests all at 07:45:00 on `grid:5x5`, four vehicles placed at random, free flow, f = 1 min and
/// Δ = 2 min: the first update sees every request, and whatever it leaves open expires at the next
/// (27,900 + 120 > q = 27,960), so it is the only update with a batch.
fn single_update() -> String {
    let od = [(0, 24), (6, 18), (12, 2), (7, 20), (1, 23), (11, 14), (16, 4), (5, 9), (22, 10), (13, 3)];
    let trips: Vec<_> = od.iter().map(|&(o, d)| ("07:45", o, d, true)).collect();
    format!(
        "version = 1\nnetwork = \"grid:5x5\"\nseed = 5\nupdate_interval_s = 120\nflexibility_min = 1\n\
         [demand]\nstart = \"07:45\"\nend = \"07:46\"\n{}[fleet]\nsize = 4\ncapacity = 3\nplacement = \"uniform\"\n\
         [traffic]\nmode = \"off\"\n",
        trips_toml(&trips)
    )
}

#[test]
fn a_single_update_run_assigns_what_solve_finds_on_its_batch() {
    let dir = tempfile::tempdir().unwrap();
    let sc = write_scenario(dir.path(), "single.toml", &single_update());
    let (out, dump) = (dir.path().join("out"), dir.path().join("dump"));
    simulate(&sc, &out, &["--dump-batches", s(&dump)]);
    let mut names: Vec<String> =
        std::fs::read_dir(&dump).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["update-000000.instance.json", "update-000000.solution.json"]);
    let instance = dump.join("update-000000.instance.json");
    assert!(json(&instance).get("link_times_s").is_none(), "free flow needs no link times");
    let solved = dir.path().join("solved.json");
    ok(&["solve", "--instance", s(&instance), "--algo", "gmomatch", "--out", s(&solved)]);
    let (dumped, solved) = (json(&dump.join("update-000000.solution.json")), json(&solved));
    for k in ["served", "unserved", "served_count", "total_route_duration_s", "vehicles"] {
        assert_eq!(dumped[k], solved[k], "{k}");
    }
    let served = solved["served"].as_array().unwrap().len();
    assert!((2..10).contains(&served), "{served} served: the batch should be neither trivial nor full");

    // The simulator then drives exactly those plans: every trip is shared and all are in the batch, so
    // request ids are trip ids; free flow makes every stop happen at its planned time.
    let mut planned: Vec<(String, u64, u64, i64)> = Vec::new();
    for v in solved["vehicles"].as_array().unwrap() {
        for stop in v["stops"].as_array().unwrap() {
            let kind = stop["kind"].as_str().unwrap().to_string();
            planned.push((
                kind,
                stop["request"].as_u64().unwrap(),
                v["id"].as_u64().unwrap(),
                stop["time"].as_i64().unwrap(),
            ));
        }
    }
    let mut done: Vec<(String, u64, u64, i64)> = Vec::new();
    for line in read(&out.join("events.jsonl")).lines() {
        let e: Value = serde_json::from_str(line).unwrap();
        let kind = e["event"].as_str().unwrap();
        if kind == "pickup" || kind == "dropoff" {
            let t = e["t_ms"].as_i64().unwrap();
            assert_eq!(t % 1000, 0);
            done.push((kind.into(), e["request"].as_u64().unwrap(), e["vehicle"].as_u64().unwrap(), t / 1000));
        }
    }
    planned.sort();
    done.sort();
    assert_eq!(planned, done);
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["requests_served"].as_u64().unwrap() as usize, served);
    assert_eq!(summary["requests_expired"].as_u64().unwrap() as usize, 10 - served);
}
