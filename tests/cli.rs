//! The command line (docs/cli.md, issue 2 "Done when"): generate → solve → check, `check` on hand-broken
//! solutions, byte-identical generation for a seed, and `network`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridematch(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    out
}

fn ok(args: &[&str]) -> String {
    let out = ridematch(args);
    assert!(out.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// `check` fails with exit 1 (a violation, not an error) and returns its stderr.
fn check_fails(instance: &Path, solution: &Path) -> String {
    let out = ridematch(&["check", "--instance", s(instance), "--solution", s(solution)]);
    assert_eq!(out.status.code(), Some(1), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stderr).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cli").join(name)
}

fn read(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn write(p: &Path, v: &Value) {
    std::fs::write(p, serde_json::to_string_pretty(v).unwrap()).unwrap();
}

/// generate batch → solve (status quo) → check, in `dir`; returns (instance, solution) paths.
fn pipeline(dir: &Path, net: &str, seed: &str) -> (PathBuf, PathBuf) {
    let (inst, sol) = (dir.join("instance.json"), dir.join("solution.json"));
    let gen = ["generate", "batch", "--vehicles", "8", "--requests", "6", "--enroute", "0.5"];
    let mut args = gen.to_vec();
    args.extend(["--flexibility-min", "10", "--network", net, "--seed", seed, "--out", s(&inst)]);
    assert_eq!(ok(&args), "", "with --out nothing goes to stdout");
    ok(&["solve", "--instance", s(&inst), "--algo", "status-quo", "--out", s(&sol)]);
    let report = ok(&["check", "--instance", s(&inst), "--solution", s(&sol)]);
    let solution = read(&sol);
    let total = solution["total_route_duration_s"].as_i64().unwrap();
    // The status quo serves no pool request; its total is the en-route vehicles' remaining routes.
    assert_eq!(report.trim(), format!("ok: 8 vehicles, 0 of 6 pool requests served, total route duration {total} s"));
    assert_eq!(solution["verified"], true);
    assert_eq!(solution["served_count"], 0);
    assert_eq!(solution["unserved"], serde_json::json!([0, 1, 2, 3, 4, 5]));
    let instance = read(&inst);
    assert_eq!(instance["network"], net);
    (inst, sol)
}

#[test]
fn generate_solve_check_on_downtown() {
    let dir = tempfile::tempdir().unwrap();
    let (inst, sol) = pipeline(dir.path(), "downtown", "3");
    // round(8 · 0.5) = 4 vehicles are en route with passengers, so the status quo has stops.
    let instance = read(&inst);
    let moving = instance["vehicles"].as_array().unwrap().iter().filter(|v| !v["plan"].as_array().unwrap().is_empty());
    assert_eq!(moving.count(), 4);
    assert_eq!(read(&sol)["vehicles"].as_array().unwrap().len(), 4);
}

#[test]
fn generate_solve_check_on_a_grid() {
    let dir = tempfile::tempdir().unwrap();
    pipeline(dir.path(), "grid:6x7", "5");
}

#[test]
fn check_rejects_hand_edited_solutions() {
    let dir = tempfile::tempdir().unwrap();
    let (inst, sol) = pipeline(dir.path(), "downtown", "3");
    let good = read(&sol);
    let broken = dir.path().join("broken.json");
    // The first vehicle with stops and its last stop.
    let vehicles = good["vehicles"].as_array().unwrap();
    let (vi, v) = vehicles.iter().enumerate().find(|(_, v)| !v["stops"].as_array().unwrap().is_empty()).unwrap();
    let vid = v["id"].as_u64().unwrap();
    let last = v["stops"].as_array().unwrap().len() - 1;
    let t = v["stops"][last]["time"].as_i64().unwrap();

    // A stop time changed by 7 s.
    let mut b = good.clone();
    b["vehicles"][vi]["stops"][last]["time"] = Value::from(t + 7);
    write(&broken, &b);
    let stderr = check_fails(&inst, &broken);
    assert!(
        stderr.contains(&format!("vehicle {vid}, stop {last}: reported time {} but the schedule gives {t}", t + 7)),
        "{stderr}"
    );
    assert!(stderr.contains("1 violation(s)"), "{stderr}");

    // The last stop dropped: every plan ends with a drop-off, so that rider is never dropped off.
    let mut b = good.clone();
    let r = b["vehicles"][vi]["stops"][last]["request"].as_u64().unwrap();
    assert_eq!(b["vehicles"][vi]["stops"][last]["kind"], "dropoff");
    b["vehicles"][vi]["stops"].as_array_mut().unwrap().pop();
    write(&broken, &b);
    let stderr = check_fails(&inst, &broken);
    assert!(stderr.contains(&format!("vehicle {vid}, request {r}: missing drop-off")), "{stderr}");

    // served_count changed.
    let mut b = good.clone();
    b["served_count"] = Value::from(1);
    write(&broken, &b);
    let stderr = check_fails(&inst, &broken);
    assert!(stderr.contains("served_count: reported 1 but the plans serve 0"), "{stderr}");

    // The total changed.
    let mut b = good.clone();
    let total = b["total_route_duration_s"].as_i64().unwrap();
    b["total_route_duration_s"] = Value::from(total - 1);
    write(&broken, &b);
    let stderr = check_fails(&inst, &broken);
    assert!(stderr.contains(&format!("total_route_duration_s: reported {} but the plans give {total}", total - 1)));
}

/// The hand-made pair in tests/fixtures/cli: on grid:3x3 (20 s per link), vehicle 0 at node 0 at 1000
/// picks up r0 at once (e = 990) and drops it at node 8, 4 links away, at 1080; vehicle 1 at node 4 at
/// 1005 drops its onboard r2 at node 8, 2 links away, at 1045. Total 80 + 40 = 120 s.
#[test]
fn check_on_the_hand_made_fixtures() {
    let inst = fixture("instance.json");
    let report = ok(&["check", "--instance", s(&inst), "--solution", s(&fixture("solution.json"))]);
    assert_eq!(report.trim(), "ok: 2 vehicles, 1 of 2 pool requests served, total route duration 120 s");
    for (file, line) in [
        ("broken_time.json", "  - vehicle 0, stop 1: reported time 1079 but the schedule gives 1080"),
        ("broken_dropped_stop.json", "  - vehicle 1, request 2: missing drop-off (on board but never dropped off)"),
        ("broken_served_count.json", "  - served_count: reported 2 but the plans serve 1"),
    ] {
        let path = fixture(file);
        let stderr = check_fails(&inst, &path);
        assert_eq!(stderr, format!("{}: 1 violation(s)\n{line}\n", path.display()), "{file}");
    }
}

#[test]
fn generation_is_byte_identical_for_a_seed() {
    let dir = tempfile::tempdir().unwrap();
    for net in ["downtown", "grid:5x8"] {
        let args = |seed: &'static str| {
            vec![
                "generate",
                "batch",
                "--vehicles",
                "6",
                "--requests",
                "9",
                "--capacity",
                "3",
                "--enroute",
                "0.5",
                "--network",
                net,
                "--seed",
                seed,
            ]
        };
        let gen = |seed: &'static str, out: &Path| {
            let mut a = args(seed);
            a.extend(["--out", s(out)]);
            ok(&a);
            std::fs::read(out).unwrap()
        };
        let a = gen("42", &dir.path().join("a.json"));
        let b = gen("42", &dir.path().join("b.json"));
        let c = gen("43", &dir.path().join("c.json"));
        assert_eq!(a, b, "{net}: same seed, different bytes");
        assert_ne!(a, c, "{net}: different seeds, same bytes");
        // Without --out the same document goes to stdout.
        let stdout = ok(&args("42"));
        assert_eq!(stdout.as_bytes(), &a[..], "{net}: stdout differs from the file");
        let v: Value = serde_json::from_slice(&a).unwrap();
        assert_eq!(v["requests"].as_array().unwrap().iter().filter(|r| r["id"].as_u64().unwrap() < 9).count(), 9);
        assert!(v["vehicles"].as_array().unwrap().iter().all(|v| v["capacity"] == 3));
    }
}

#[test]
fn network_describes_downtown_and_grids() {
    let v: Value = serde_json::from_str(&ok(&["network", "--network", "downtown"])).unwrap();
    // Issue 2: downtown stands in for the paper's Downtown Toronto, 268 nodes and 839 directed links,
    // about 3.14 × 3.31 km, strongly connected.
    assert_eq!((v["nodes"].as_u64(), v["links"].as_u64()), (Some(268), Some(839)));
    assert_eq!(v["unreachable_pairs"], 0);
    let extent: Vec<f64> = v["extent"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((extent[0] - 3140.0).abs() < 1.0 && (extent[1] - 3310.0).abs() < 1.0, "{extent:?}");
    // The default network is downtown.
    let d: Value = serde_json::from_str(&ok(&["network"])).unwrap();
    assert_eq!(d["nodes"], 268);
    // grid:3x4: 12 nodes; 3·3 + 4·2 = 17 streets, two-way: 34 links.
    let g: Value = serde_json::from_str(&ok(&["network", "--network", "grid:3x4"])).unwrap();
    assert_eq!((g["nodes"].as_u64(), g["links"].as_u64(), g["zones"].as_u64()), (Some(12), Some(34), Some(0)));
}

/// `ridematch ARGS` exits with `code`; returns its stderr.
fn exits(code: i32, args: &[&str]) -> String {
    let out = ridematch(args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    stderr
}

fn generate(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut all = vec!["generate", "batch"];
    all.extend_from_slice(args);
    all.extend(["--out", s(&out)]);
    ok(&all);
    out
}

/// Requests assigned to a vehicle and not yet picked up, by vehicle.
fn assigned(instance: &Value) -> Vec<(u64, u64)> {
    let mut out = Vec::new();
    for v in instance["vehicles"].as_array().unwrap() {
        for r in v["assigned"].as_array().unwrap() {
            out.push((r.as_u64().unwrap(), v["id"].as_u64().unwrap()));
        }
    }
    out
}

/// The assigned requests a solution picks up with another vehicle than their holder: `(request, holder,
/// vehicle)`.
fn moved(instance: &Value, solution: &Value) -> Vec<(u64, u64, u64)> {
    let held = assigned(instance);
    let mut out = Vec::new();
    for v in solution["vehicles"].as_array().unwrap() {
        let id = v["id"].as_u64().unwrap();
        for stop in v["stops"].as_array().unwrap() {
            let r = stop["request"].as_u64().unwrap();
            if stop["kind"] == "pickup" {
                if let Some(&(_, h)) = held.iter().find(|&&(q, _)| q == r).filter(|&&(_, h)| h != id) {
                    out.push((r, h, id));
                }
            }
        }
    }
    out
}

/// Defect: `check` indexed the instance with a request id taken from the solution before its bounds
/// check, and panicked (exit 101) on a solution of a larger instance.
#[test]
fn check_against_another_instance_lists_problems() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let i = generate(d, "i.json", &["--vehicles", "3", "--requests", "6", "--seed", "1"]);
    let j = generate(d, "j.json", &["--vehicles", "5", "--requests", "12", "--seed", "1"]);
    let sj = d.join("sj.json");
    ok(&["solve", "--instance", s(&j), "--algo", "gmomatch", "--out", s(&sj)]);
    let stderr = check_fails(&i, &sj);
    assert!(stderr.contains("vehicles[3]: unknown vehicle 3"), "{stderr}");
    assert!(stderr.contains("unknown request"), "{stderr}");
}

/// Every matcher on an en-route batch with assigned, not yet picked-up requests: each written solution
/// passes `ridematch check` under the rule the matcher works by (Alonso-Mora with `--reassignable`, the
/// others without), and fails under the other rule, whose mismatch with the file's flag is listed.
#[test]
fn every_matcher_solution_passes_check() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = ["--vehicles", "4", "--requests", "6", "--enroute", "1", "--flexibility-min", "10", "--seed", "1"];
    let inst = generate(d, "instance.json", &args);
    let instance = read(&inst);
    assert!(!assigned(&instance).is_empty(), "the batch has assigned, not yet picked-up requests");
    // Every algorithm of the library's list (the same as `--algo`'s, as the test below checks).
    for algo in ridematch::matching::Algorithm::ALL.map(|a| a.name()) {
        let sol = d.join(format!("{algo}.json"));
        ok(&["solve", "--instance", s(&inst), "--algo", algo, "--out", s(&sol)]);
        let solution = read(&sol);
        assert_eq!(solution["verified"], true, "{algo}");
        let reassigns = algo == "alonso-mora";
        assert_eq!(solution["assigned_reassignable"], reassigns, "{algo}");
        let check = |extra: Option<&str>| {
            let mut a = vec!["check", "--instance", s(&inst), "--solution", s(&sol)];
            a.extend(extra);
            a.iter().map(|x| x.to_string()).collect::<Vec<_>>()
        };
        let (right, wrong) = if reassigns { (Some("--reassignable"), None) } else { (None, Some("--reassignable")) };
        let report = ok(&check(right).iter().map(String::as_str).collect::<Vec<_>>());
        assert!(report.starts_with("ok: 4 vehicles"), "{algo}: {report}");
        let stderr = exits(1, &check(wrong).iter().map(String::as_str).collect::<Vec<_>>());
        assert!(stderr.contains("assigned_reassignable: the solution says"), "{algo}: {stderr}");
        if reassigns {
            assert!(!moved(&instance, &solution).is_empty(), "Alonso-Mora moves an assigned request on this batch");
        }
    }
}

/// Defect: the checker took its holding rule from the file. An Alonso-Mora solution that moved an
/// assigned request fails `check` without `--reassignable`, even with its flag set to false: the move
/// itself is a request-of-another-vehicle violation.
#[test]
fn a_moved_assigned_request_fails_without_reassignable() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = ["--vehicles", "4", "--requests", "6", "--enroute", "1", "--flexibility-min", "10", "--seed", "1"];
    let inst = generate(d, "instance.json", &args);
    let sol = d.join("am.json");
    ok(&["solve", "--instance", s(&inst), "--algo", "alonso-mora", "--out", s(&sol)]);
    let (instance, solution) = (read(&inst), read(&sol));
    let moves = moved(&instance, &solution);
    let &(r, holder, _) = moves.first().expect("Alonso-Mora moves an assigned request on this batch");
    let stderr = check_fails(&inst, &sol);
    assert!(
        stderr.contains(&format!("request {r}: request of another vehicle (held by vehicle {holder})")),
        "{stderr}"
    );
    // The flag set to the default rule does not make the move legal.
    let mut flipped = solution.clone();
    flipped["assigned_reassignable"] = Value::from(false);
    let f = d.join("flipped.json");
    write(&f, &flipped);
    let stderr = check_fails(&inst, &f);
    assert!(stderr.contains(&format!("request {r}: request of another vehicle")), "{stderr}");
    assert!(!stderr.contains("assigned_reassignable"), "{stderr}");
    // And a non-reassigning solution claiming the flag is refused under the default rule.
    let simonetto = d.join("simonetto.json");
    ok(&["solve", "--instance", s(&inst), "--algo", "simonetto", "--out", s(&simonetto)]);
    let mut claimed = read(&simonetto);
    claimed["assigned_reassignable"] = Value::from(true);
    write(&simonetto, &claimed);
    let stderr = check_fails(&inst, &simonetto);
    assert!(stderr.contains("assigned_reassignable: the solution says true"), "{stderr}");
}

/// `check` prints at most 20 problems and counts the rest.
#[test]
fn check_caps_the_problem_list() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let small = generate(d, "small.json", &["--vehicles", "2", "--requests", "2", "--seed", "1"]);
    let big = generate(d, "big.json", &["--vehicles", "30", "--requests", "60", "--seed", "1"]);
    let sol = d.join("big-sol.json");
    ok(&["solve", "--instance", s(&big), "--algo", "gmomatch", "--out", s(&sol)]);
    let stderr = check_fails(&small, &sol);
    let first = stderr.lines().next().unwrap();
    let n: usize = first.rsplit(": ").next().unwrap().trim_end_matches(" violation(s)").parse().unwrap();
    assert!(n > 20, "{stderr}");
    assert_eq!(stderr.lines().filter(|l| l.starts_with("  - ")).count(), 20, "{stderr}");
    assert!(stderr.contains(&format!("... and {} more (the first 20 shown)", n - 20)), "{stderr}");
}

/// Exit codes: 0 ok, 1 violations, 2 bad input (including a file that is not a solution, whose
/// `format` used to be a violation with exit 1).
#[test]
fn exit_codes_are_distinct() {
    let inst = fixture("instance.json");
    exits(0, &["check", "--instance", s(&inst), "--solution", s(&fixture("solution.json"))]);
    exits(1, &["check", "--instance", s(&inst), "--solution", s(&fixture("broken_time.json"))]);
    let dir = tempfile::tempdir().unwrap();
    let mut v = read(&fixture("solution.json"));
    v["format"] = Value::from("ridematch-instance");
    let wrong = dir.path().join("wrong-format.json");
    write(&wrong, &v);
    let stderr = exits(2, &["check", "--instance", s(&inst), "--solution", s(&wrong)]);
    assert!(stderr.contains(&format!("{}: format: expected 'ridematch-solution'", wrong.display())), "{stderr}");
    let mut v = read(&fixture("solution.json"));
    v["version"] = Value::from(99);
    write(&wrong, &v);
    let stderr = exits(2, &["check", "--instance", s(&inst), "--solution", s(&wrong)]);
    assert!(stderr.contains("version: this build reads version 2, found 99"), "{stderr}");
    // A version-1 file (no `termination`) is refused by its version, with the reason.
    let mut v = read(&fixture("solution.json"));
    v["version"] = Value::from(1);
    v.as_object_mut().unwrap().remove("termination");
    write(&wrong, &v);
    let stderr = exits(2, &["check", "--instance", s(&inst), "--solution", s(&wrong)]);
    assert!(
        stderr.contains("version: this build reads version 2, found 1 (version 1 has no `termination`"),
        "{stderr}"
    );
}

/// Defect: a study's files were written one by one, so `tu --out DIR` with DIR/report.md a folder
/// failed after writing DIR/summary.json. Now nothing is moved unless every target can take its file.
#[test]
fn tu_leaves_nothing_when_a_target_is_in_the_way() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tu");
    std::fs::create_dir_all(out.join("report.md")).unwrap();
    let stderr = exits(2, &["tu", "--count", "2", "--seed", "3", "--out", s(&out)]);
    assert!(stderr.contains("report.md") && stderr.contains("in the way"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("report.md")], "only the folder in the way is left");
    let siblings: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(siblings, vec![std::ffi::OsString::from("tu")], "no staging folder is left: {siblings:?}");
    // Into a fresh folder the same run writes both files.
    let fresh = dir.path().join("fresh");
    ok(&["tu", "--count", "2", "--seed", "3", "--out", s(&fresh)]);
    assert!(fresh.join("summary.json").is_file() && fresh.join("report.md").is_file());
    let siblings = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(siblings, 2, "tu and fresh, no staging folder");
}

/// A closed standard output (`ridematch ... | head`) ends the output quietly: no panic.
#[test]
fn a_closed_pipe_is_not_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["generate", "batch", "--vehicles", "50", "--requests", "50", "--seed", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before anything is written
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

/// En-route vehicles on a network that is not strongly connected: the generator draws an onboard
/// passenger's origin again when the vehicle's anchor cannot be reached from it (before, it panicked
/// with "sampler pairs are reachable" on Anaheim), and the instance solves and checks.
#[test]
fn enroute_vehicles_on_anaheim() {
    let dir = tempfile::tempdir().unwrap();
    let net = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/tntp/Anaheim");
    if !net.is_dir() {
        assert!(std::env::var_os("CI").is_none(), "CI: test data {} is missing", net.display());
        eprintln!("skipping: {} not found (outside CI)", net.display());
        return;
    }
    let net = s(&net);
    for (seed, demand, requests) in [("129", "uniform", "0"), ("119", "hotspots", "27")] {
        let inst = dir.path().join(format!("anaheim-{seed}.json"));
        let spec = format!("tntp:{net}");
        ok(&[
            "generate",
            "batch",
            "--vehicles",
            "12",
            "--requests",
            requests,
            "--network",
            &spec,
            "--seed",
            seed,
            "--capacity",
            "6",
            "--enroute",
            "1",
            "--demand",
            demand,
            "--out",
            s(&inst),
        ]);
        let sol = dir.path().join(format!("sol-{seed}.json"));
        ok(&["solve", "--instance", s(&inst), "--algo", "gmomatch", "--out", s(&sol)]);
        ok(&["check", "--instance", s(&inst), "--solution", s(&sol)]);
    }
}

#[test]
fn network_writes_its_links_as_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("links.csv");
    let small = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/osmnx/small.json");
    let spec = format!("osmnx:{}", small.display());
    let v: Value = serde_json::from_str(&ok(&["network", "--network", &spec, "--links-csv", s(&out)])).unwrap();
    assert_eq!(v["links"], 4);
    // The import as tests/osmnx.rs pins it: the largest component, the fastest parallel, times ≥ 1 s.
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "from,to,length_m,free_flow_s\n0,1,120,5\n1,0,111,1\n1,2,84,8\n2,0,140,1\n"
    );
    // grid:3x4: one row per directed link, 20 s each, in 0-based node indices.
    ok(&["network", "--network", "grid:3x4", "--links-csv", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<u64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 34);
    assert!(rows.iter().all(|r| r[0] < 12 && r[1] < 12 && r[0] != r[1] && r[3] == 20), "{text}");
    // A folder that does not exist: bad input, nothing written.
    let bad = dir.path().join("no/such/links.csv");
    let stderr = exits(2, &["network", "--network", "grid:3x4", "--links-csv", s(&bad)]);
    assert!(stderr.contains("links.csv"), "{stderr}");
}

/// Issue 20: `--algo` lists exactly the library's `Algorithm`s (so `every_matcher_solution_passes_check`
/// runs every one the CLI offers).
#[test]
fn the_algo_list_is_the_library_enum() {
    use ridematch::matching::Algorithm;
    let r = ridematch(&["solve", "--instance", "x.json", "--algo", "nope"]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains(&format!("[possible values: {}]", Algorithm::names())), "{err}");
    let help = ok(&["simulate", "--help"]);
    for a in Algorithm::ALL {
        assert!(help.contains(&format!("- {}:", a.name())), "{help}");
    }
}
