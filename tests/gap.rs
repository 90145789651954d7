//! `ridematch gap` end to end (issue 8): the quick study writes its tables, figures and summary; every
//! heuristic solution is verified; the proven optimum bounds every heuristic that keeps assigned
//! requests with their vehicles; the LP bound bounds them too; the same seed gives the same records.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn gap(out: &Path, extra: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["gap", "--quick", "--instances", "1", "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !stderr.contains("panicked"), "gap failed: {stderr}");
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The records without wall-clock times (which differ between runs) and without results that a time
/// limit stopped.
fn untimed(summary: &Value) -> Value {
    let mut recs = summary["records"].clone();
    for r in recs.as_array_mut().unwrap() {
        r["reference"]["time_s"] = Value::Null;
        if r["reference_reassignable"].is_object() {
            r["reference_reassignable"]["time_s"] = Value::Null;
        }
        let outcomes = r["outcomes"].as_array_mut().unwrap();
        outcomes.retain(|o| o["time_limited"] == false);
        for o in outcomes {
            o["time_s"] = Value::Null;
        }
    }
    recs
}

#[test]
fn quick_study() {
    let dir = tempfile::tempdir().unwrap();
    let summary = gap(dir.path(), &[]);
    for f in ["summary.json", "instances.csv", "aggregates.csv", "report.md"] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    if summary["figures_skipped"].is_null() {
        for stem in ["served_gap_by_size", "time_by_size", "weighted_gap_ecdf"] {
            for ext in ["svg", "png"] {
                let p = dir.path().join(format!("{stem}.{ext}"));
                assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing", p.display());
            }
        }
    } else {
        assert!(std::env::var_os("CI").is_none(), "figures skipped in CI: {}", summary["figures_skipped"]);
        eprintln!("skipping the figure checks: {}", summary["figures_skipped"]);
    }
    let records = summary["records"].as_array().unwrap();
    assert_eq!(records.len(), 4);
    let mut bounded = 0;
    for r in records {
        for o in r["outcomes"].as_array().unwrap() {
            assert_eq!(o["verified"], Value::Bool(true), "{o}");
            // Alonso-Mora may reassign requests: its reference is the reassignable one, when there is one.
            let am = o["algorithm"].as_str().unwrap().starts_with("alonso-mora");
            let reference = if am && !r["reference_reassignable"].is_null() {
                &r["reference_reassignable"]
            } else {
                &r["reference"]
            };
            if let Some(s) = reference["served"]
                .as_u64()
                .filter(|_| reference["proven"] == true || reference["kind"].as_str().unwrap().ends_with("lp bound"))
            {
                assert!(o["served"].as_u64().unwrap() <= s, "{o} above the reference {reference}");
                bounded += 1;
                if reference["proven"] == true && o["served"].as_u64() == Some(s) {
                    assert!(
                        o["drive_s"].as_i64() >= reference["drive_s"].as_i64(),
                        "{o} below the optimum {reference}"
                    );
                }
            }
        }
    }
    assert!(bounded >= 15, "only {bounded} outcomes had a reference");
    // The CSV files parse with the csv crate, one row per instance and algorithm.
    let mut rows = csv::Reader::from_path(dir.path().join("instances.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    assert!(header.iter().any(|h| h == "duration_gap") && header.iter().any(|h| h == "ref_cut"), "{header:?}");
    let n = rows.records().filter(|r| r.is_ok()).count();
    assert_eq!(n, records.iter().map(|r| r["outcomes"].as_array().unwrap().len()).sum::<usize>());
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| gmomatch cost=marginal |") && md.contains("route duration increase"), "{md}");
    assert!(md.contains("| size 2x4 | gmomatch |") && md.contains("lp bound"));

    let again = tempfile::tempdir().unwrap();
    assert_eq!(untimed(&gap(again.path(), &[])), untimed(&summary), "same seed, same records");
}

#[test]
fn bad_arguments() {
    for args in [&["--instances", "0"][..], &["--max-columns", "0"], &["--max-route-nodes", "-1"], &["--penalty", "-5"]]
    {
        let o = Command::new(env!("CARGO_BIN_EXE_ridematch")).arg("gap").args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !stderr.contains("panicked") && stderr.contains(args[0]), "{args:?}: {stderr}");
    }
}

/// Two in-process runs of a small study give identical records, wall-clock times aside (every exact
/// reference runs under work limits only); progress is reported once per instance and once at the end;
/// a work limit small enough to cut is marked on the reference.
#[test]
fn small_study_is_deterministic_and_marks_cuts() {
    use ridematch::study::gap::{default_families, run_with, GapConfig};
    let families: Vec<_> =
        default_families().into_iter().filter(|f| ["size 2x4", "size 4x8"].contains(&f.name.as_str())).collect();
    let cfg = GapConfig { instances: 2, families, ..GapConfig::default() };
    let mut calls = Vec::new();
    let strip = |mut study: ridematch::study::gap::GapStudy| {
        for r in &mut study.records {
            r.reference.time_s = 0.0;
            if let Some(x) = &mut r.reference_reassignable {
                x.time_s = 0.0;
            }
            r.outcomes.retain(|o| !o.time_limited);
            r.outcomes.iter_mut().for_each(|o| o.time_s = 0.0);
        }
        study.records
    };
    let a = strip(run_with(&cfg, &mut |p| calls.push((p.done, p.total))).unwrap());
    assert_eq!(calls, (0..=4).map(|d| (d, 4)).collect::<Vec<_>>());
    let b = strip(run_with(&cfg, &mut |_| {}).unwrap());
    assert_eq!(a, b, "same seed, same records");
    for r in &a {
        assert!(r.reference.proven && r.reference.cut.is_none(), "{r:?}");
        assert!(r.reference.duration_s.is_some() && r.reference.drive_s.is_some());
        for o in &r.outcomes {
            if r.reference.served == Some(o.served) && !o.algorithm.starts_with("alonso-mora") {
                assert!(o.duration_gap.unwrap() >= -1e-12 && o.drive_gap.unwrap() >= -1e-12, "{o:?}");
            }
        }
    }
    let cut = GapConfig { max_route_nodes: 50, ..cfg };
    let c = strip(run_with(&cut, &mut |_| {}).unwrap());
    assert!(c.iter().all(|r| r.reference.cut.is_some() && !r.reference.proven), "{c:?}");
}
