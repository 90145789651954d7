//! The command line (SPEC §8, issue 2 "Done when"): generate → solve → check, `check` on hand-broken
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
