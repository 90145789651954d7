//! `ridematch reproduce paper --quick`: the whole pipeline (built-in grid, sweep, report) on the smoke
//! subset. It checks the report's structure and that every claim gets a verdict, never the paper's
//! numbers: we report those, we don't tune to them.

use std::process::Command;

#[test]
fn quick_reproduction_writes_a_complete_report_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let run = || {
        let o = Command::new(env!("CARGO_BIN_EXE_ridematch"))
            .args(["reproduce", "paper", "--quick", "--jobs", "2", "--gap", "/nonexistent", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let first = run();
    assert!(first.contains("10 runs (10 now, 0 already finished)"), "{first}");
    for f in [
        "README.md",
        "fig10.csv",
        "fig10.md",
        "table3.csv",
        "table3.md",
        "claims.csv",
        "paper_results.csv",
        "results.csv",
        "sweep.json",
        "fig10a-service-rate.svg",
        "fig10a-service-rate.png",
        "fig10h-computation-time.svg",
        "table3-s2-service-rate.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let claims = csv::Reader::from_path(out.join("claims.csv")).unwrap().into_records().count();
    assert!(claims >= 15, "{claims} claims");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    let verdicts = ["holds", "holds in direction only", "does not hold", "not run"];
    let mut rdr = csv::Reader::from_path(out.join("claims.csv")).unwrap();
    let header = rdr.headers().unwrap().clone();
    let v = header.iter().position(|h| h == "verdict").expect("a verdict column");
    for rec in rdr.records() {
        let rec = rec.unwrap();
        assert!(verdicts.contains(&&rec[v]), "verdict '{}'", &rec[v]);
    }
    assert!(readme.contains("does not hold") || readme.contains("holds"), "verdicts in the report");
    // Every run of the smoke grid finished and obeys served + expired + unfinished = total.
    let mut results = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let h = results.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    let (t, s, e) = (col("requests_total"), col("requests_served"), col("requests_expired"));
    let rows: Vec<_> = results.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 10);
    for r in &rows {
        let n = |i: usize| r[i].parse::<usize>().unwrap();
        assert!(n(s) + n(e) <= n(t));
    }
    // Started again: every run is kept, the report is rewritten from them.
    let second = run();
    assert!(second.contains("(0 now, 10 already finished)"), "{second}");
}

#[test]
fn a_corrupt_gap_file_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let gap = dir.path().join("aggregates.csv");
    std::fs::write(&gap, "family,algorithm\nsize 2x4,gmomatch\n").unwrap();
    let out = dir.path().join("paper");
    let started = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["reproduce", "paper", "--quick", "--jobs", "2", "--gap"])
        .arg(&gap)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&gap.display().to_string()) && err.contains("no column 'instances'"), "{err}");
    assert!(!out.exists(), "no run before the check: {:?}", started.elapsed());
}
