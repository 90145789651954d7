//! `ridematch tu` (docs/tu-study.md): the summary's keys and the facts Lemma 1 promises on every generated
//! Step-1 instance, determinism for a seed, and clear errors for bad arguments.

#[path = "common/nets.rs"]
#[allow(dead_code)]
mod nets;

use ridematch::network::downtown;
use ridematch::study::tu::{tu_instance, TuConfig};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn ridematch(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    out
}

/// Runs the study with `count` and `seed` into `dir` and returns summary.json without its timing.
fn study(dir: &Path, count: &str, seed: &str) -> Value {
    let out = ridematch(&["tu", "--count", count, "--seed", seed, "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "tu failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["timing"]["total_s"].as_f64().is_some(), "timing is recorded apart");
    summary.as_object_mut().unwrap().remove("timing");
    summary
}

#[test]
fn summary_holds_the_lemma_1_facts_and_is_deterministic() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let s = study(a.path(), "6", "7");
    let c = &s["counts"];
    for key in ["instances", "lp_equals_exact", "integral_after_tiebreak", "lemma1_holds", "trip_lp_fractional"] {
        assert!(c[key].as_u64().is_some(), "counts.{key} missing: {c}");
        assert_eq!(s[key], c[key], "{key} missing at the top level of summary.json");
    }
    assert_eq!(s["instances"], 6);
    assert_eq!(c["instances"], 6);
    assert_eq!(s["parameters"]["seed"], 7);
    assert_eq!(s["records"].as_array().unwrap().len(), 6);
    // Lemma 1 and total unimodularity: on every instance, not only on most.
    assert_eq!(c["lemma1_holds"], 6);
    assert_eq!(c["lp_equals_exact"], 6);
    // Instances 0 and 4 are generated small (2–4 vehicles and requests): at most 8 rows, and 12 columns
    // whenever no more than 12 links are feasible.
    let checked = c["tu_checked"].as_u64().unwrap();
    assert!(checked >= 1, "no small matrix checked: {c}");
    assert_eq!(c["tu_holds"].as_u64().unwrap(), checked);
    assert_eq!(c["vehicle_ilp_equals_blossom"], c["vehicle_graphs"]);
    // C3 and C5 of C3..C6.
    assert_eq!(c["odd_cycles_fractional"], 2);
    for key in ["lp", "ilp_backend"] {
        assert!(s["solvers"][key].as_str().is_some_and(|v| !v.is_empty()), "solvers.{key}");
    }
    let report = std::fs::read_to_string(a.path().join("report.md")).unwrap();
    assert!(report.contains("| Lemma-1 structure | 6 | 6 | 100.0 % |"), "{report}");
    assert!(report.contains("| C3 | 1 | 1.5000 | true |"), "{report}");

    assert_eq!(study(b.path(), "6", "7"), s, "same seed, same summary");
    let other = study(b.path(), "6", "8");
    assert_ne!(other["records"], s["records"], "another seed, other instances");
}

#[test]
fn bad_arguments_are_refused_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    for (args, needle) in [
        (vec!["tu", "--count", "0", "--out", out_dir], "--count"),
        (vec!["tu", "--count", "-3", "--out", out_dir], "--count"),
        (vec!["tu", "--count", "many", "--out", out_dir], "--count"),
        (vec!["tu", "--count", "2", "--network", "moon", "--out", out_dir], "moon"),
    ] {
        let out = ridematch(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    assert!(!dir.path().join("summary.json").exists(), "nothing written on error");
}

/// Instance 53 of `ridematch tu --count 100 --seed 3` (18 vehicles, 13 requests, 171 links): at clarabel's
/// default tolerance (1e-8) the tie-broken phase 2 ended 1.06e-4 off its vertex, so it counted as not
/// integral after the tie-break (99 of 100). At the tightened tolerance it lands on its vertex, and the
/// rounded point is certified optimal by integral duals.
#[test]
fn seed_3_instance_53_lands_on_its_vertex_and_is_certified() {
    let net = nets::net_for("downtown", &downtown());
    let cfg = TuConfig { count: 100, seed: 3, ..TuConfig::default() };
    let r = tu_instance(&cfg, &net.oracle, &net.gravity, 53).unwrap();
    assert_eq!((r.vehicles, r.requests, r.assignment.links), (18, 13, 171), "the instance of the report");
    let a = &r.assignment;
    assert!(a.tiebreak_max_deviation < 1e-6, "{a:?}");
    assert!(a.integral_after_tiebreak && a.certified_after_rounding && a.lp_equals_exact, "{a:?}");
    assert_eq!((a.exact_cardinality, a.exact_cost), (13, 4022));
}
