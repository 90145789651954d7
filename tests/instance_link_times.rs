//! Instances that carry the link times in force (`link_times_s`, instance version 2): a batch dumped
//! from a congested simulation loads with the oracle it was built with, and `check` and `solve` verify
//! it under those times, not under free flow.

use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::io::{load_instance, oracle_with_link_times, read_json, write_json};
use ridematch::model::{InstanceFile, NodeId, INSTANCE_VERSION, INSTANCE_VERSION_FREE_FLOW, MAX_LINK_TIME_S};
use ridematch::network::{grid, TravelTimes};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

const NET: &str = "grid:6x6";

/// Every link of grid:6x6 at twice its free-flow time.
fn doubled_times() -> Vec<i64> {
    grid(6, 6).free_flow_times().iter().map(|t| 2 * t).collect()
}

/// A batch generated under the doubled times (so its windows and existing plans are those of the
/// congested network), as a file carrying those times.
fn congested_file() -> InstanceFile {
    let net = grid(6, 6);
    let slow = Arc::new(TravelTimes::build(&net, &doubled_times()).unwrap());
    let sampler = OdSampler::new(&net, &slow, &DemandModel::Uniform).unwrap();
    let cfg =
        BatchConfig { vehicles: 6, requests: 8, enroute: 0.7, flexibility_s: 900, seed: 5, ..BatchConfig::default() };
    let inst = generate_batch(NET, &slow, &sampler, &cfg).unwrap();
    assert!(inst.vehicles().iter().any(|v| !v.plan.is_empty()), "some vehicle is en route");
    inst.file().clone().with_link_times(Some(doubled_times()))
}

fn ridematch(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"), "{args:?} panicked");
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `ridematch solve --algo ALGO` of `instance` into `out`.
fn solve(instance: &Path, algo: &str, out: &Path) {
    let o = ridematch(&["solve", "--instance", s(instance), "--algo", algo, "--out", s(out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `ridematch check`'s exit code and standard error.
fn check(instance: &Path, solution: &Path) -> (i32, String) {
    let o = ridematch(&["check", "--instance", s(instance), "--solution", s(solution)]);
    (o.status.code().unwrap(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn write(dir: &Path, name: &str, file: &InstanceFile) -> PathBuf {
    let path = dir.join(name);
    write_json(&path, file).unwrap();
    path
}

#[test]
fn the_loaded_oracle_is_the_one_of_the_files_link_times() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "congested.json", &congested_file());
    let loaded = load_instance(&path).unwrap();
    let slow = TravelTimes::build(&grid(6, 6), &doubled_times()).unwrap();
    let free = TravelTimes::free_flow(&grid(6, 6)).unwrap();
    let nodes = || (0..36).map(NodeId);
    for a in nodes() {
        for b in nodes() {
            assert_eq!(loaded.oracle().tt(a, b), slow.tt(a, b), "tt({a:?}, {b:?})");
            assert_eq!(slow.tt(a, b), free.tt(a, b).map(|t| 2 * t));
        }
    }
    // The public helper builds the same tables, and the free-flow ones without times.
    let helper = oracle_with_link_times(NET, Some(&doubled_times())).unwrap();
    let plain = oracle_with_link_times(NET, None).unwrap();
    assert!(nodes().all(|a| nodes().all(|b| helper.tt(a, b) == slow.tt(a, b) && plain.tt(a, b) == free.tt(a, b))));
}

#[test]
fn a_solution_is_verified_under_the_times_it_was_solved_with() {
    let dir = tempfile::tempdir().unwrap();
    let congested = congested_file();
    let slow = write(dir.path(), "congested.json", &congested);
    let free = write(dir.path(), "free.json", &congested.with_link_times(None));
    for (instance, other, name) in [(&slow, &free, "slow"), (&free, &slow, "free")] {
        let sol = dir.path().join(format!("{name}-solution.json"));
        solve(instance, "gmomatch", &sol);
        let solution: Value = read_json(&sol).unwrap();
        assert!(solution["vehicles"].as_array().is_some_and(|v| !v.is_empty()), "{name}: no stops to time");
        let (code, stderr) = check(instance, &sol);
        assert_eq!(code, 0, "{name}: {stderr}");
        // The same plans timed under the other link times: the stated stop times no longer hold.
        let (code, stderr) = check(other, &sol);
        assert_eq!(code, 1, "{name} solution checked against the other times: {stderr}");
        assert!(stderr.contains("reported time"), "{stderr}");
    }
}

#[test]
fn link_times_round_trip_and_set_the_version() {
    let dir = tempfile::tempdir().unwrap();
    let file = congested_file();
    assert_eq!(file.version, INSTANCE_VERSION);
    let path = write(dir.path(), "congested.json", &file);
    let raw: Value = read_json(&path).unwrap();
    assert_eq!(raw["version"], 2);
    assert_eq!(raw["link_times_s"], serde_json::json!(doubled_times()));
    assert_eq!(load_instance(&path).unwrap().file(), &file);
    // Without link times the file is version 1 and has no such field.
    let free = file.with_link_times(None);
    assert_eq!(free.version, INSTANCE_VERSION_FREE_FLOW);
    let raw: Value = read_json(&write(dir.path(), "free.json", &free)).unwrap();
    assert_eq!((raw["version"].as_u64(), raw.get("link_times_s")), (Some(1), None));
}

/// The bad-input fixture base (grid:3x3), a version-1 file from before link times.
fn v1_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad/valid.json");
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn version_1_files_load_and_version_2_files_without_times_too() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v1.json");
    std::fs::write(&path, v1_text()).unwrap();
    let inst = load_instance(&path).unwrap();
    assert_eq!((inst.file().version, inst.file().link_times_s.as_ref()), (1, None));
    std::fs::write(&path, v1_text().replace("\"version\": 1", "\"version\": 2")).unwrap();
    assert!(load_instance(&path).is_ok());
}

/// `text` with link times `times` (JSON) added after the network.
fn with_times(text: &str, version: u32, times: &str) -> String {
    text.replace("\"version\": 1", &format!("\"version\": {version}"))
        .replace("\"network\": \"grid:3x3\",", &format!("\"network\": \"grid:3x3\",\n  \"link_times_s\": {times},"))
}

#[test]
fn bad_link_times_are_refused_naming_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    // grid:3x3 has 24 links (12 streets, both ways).
    let ok = format!("[{}]", vec!["20"; 24].join(", "));
    let cases = [
        (2, format!("[{}]", vec!["20"; 23].join(", ")), "link_times_s: 23 times for 24 links of network 'grid:3x3'"),
        (2, ok.replacen("20", "-1", 1), "link_times_s[0]: -1 s is negative (0 to 86400 s)"),
        (2, ok.replacen("20", "86401", 1), "link_times_s[0]: 86401 s is over a day (0 to 86400 s)"),
        (2, ok.replacen("20", "20.5", 1), "link_times_s[0]: invalid type: floating point `20.5`, expected i64"),
        (2, ok.replacen("20", "\"20\"", 1), "link_times_s[0]: invalid type: string \"20\""),
        (1, ok.clone(), "link_times_s: link times need version 2, but the file says version 1"),
        (3, ok.clone(), "version: this build reads versions 1 to 2, found 3"),
    ];
    for (k, (version, times, expected)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{k}.json"));
        std::fs::write(&path, with_times(&v1_text(), *version, times)).unwrap();
        let msg = load_instance(&path).expect_err(expected).to_string();
        assert!(msg.starts_with(s(&path)) && msg.contains(expected), "{msg}");
    }
    let path = dir.path().join("good.json");
    std::fs::write(&path, with_times(&v1_text(), 2, &ok)).unwrap();
    assert!(load_instance(&path).is_ok(), "the base of the cases is valid");
    for bound in [0, MAX_LINK_TIME_S] {
        assert!(oracle_with_link_times("grid:3x3", Some(&[bound; 24])).is_ok(), "{bound} s on every link");
    }
}

#[test]
fn a_path_too_long_under_the_times_names_the_field_and_the_tntp_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("Long_net.tntp");
    // 1 -> 2 -> 3 is two links of 3·10^9 m, 1 -> 4 -> 3 two of 10 m, 1 min each. At free flow 4 is
    // settled before 2 (same time, shorter), so 3 is reached by the short route first and the long one,
    // which overflows, is never taken; with a day on 1 -> 4, the first path to 3 is the long one.
    std::fs::write(
        &net,
        "<NUMBER OF ZONES> 0\n<NUMBER OF NODES> 4\n<FIRST THRU NODE> 1\n<NUMBER OF LINKS> 4\n<END OF METADATA>\n\
         1 2 100 3000000000 1 0 4 0 0 1 ;\n2 3 100 3000000000 1 0 4 0 0 1 ;\n\
         1 4 100 10 1 0 4 0 0 1 ;\n4 3 100 10 1 0 4 0 0 1 ;\n",
    )
    .unwrap();
    let spec = format!("tntp:{}", dir.path().display());
    let free = InstanceFile::new(spec.clone(), 0, vec![], vec![]);
    let path = write(dir.path(), "free.json", &free);
    assert!(load_instance(&path).is_ok(), "free flow fits the tables");
    let path = write(dir.path(), "congested.json", &free.with_link_times(Some(vec![60, 60, MAX_LINK_TIME_S, 60])));
    let msg = load_instance(&path).expect_err("the detour overflows").to_string();
    let expected = format!(
        "{}: link_times_s: under these times, {}: the shortest path from TNTP node 1 to TNTP node 3 exceeds",
        path.display(),
        net.display()
    );
    assert!(msg.starts_with(&expected), "{msg}");
}
