//! `ridematch reproduce paper --quick`: the whole pipeline (built-in grid, sweep, report) on the smoke
//! subset. It checks the report's structure, that it is the same bytes run to run (the wall-clock
//! files aside), that its verdicts follow the stated rules from the runs' own numbers, and that it is
//! labelled as a smoke test; never the paper's numbers: we report those, we don't tune to them.

use ridematch::report::paper::TIMING_FILES;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

const VERDICTS: [&str; 4] = ["holds", "holds in direction only", "does not hold", "not run"];

/// `reproduce paper --quick` into `out`, progress lines at every step (standard error is a pipe here).
fn quick(out: &Path) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["reproduce", "paper", "--quick", "--jobs", "2", "--gap", "/nonexistent", "--out"])
        .arg(out)
        .env("RIDEMATCH_PROGRESS_SECONDS", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A CSV file as a header and rows of cells.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r.records().map(|rec| rec.unwrap().iter().map(String::from).collect()).collect();
    (header, rows)
}

/// `results.csv`, which holds no wall-clock column: the matcher's times per update and the run's wall
/// time are in `run_times.csv`, one row per run in the same order.
fn results_without_times(dir: &Path) -> Vec<Vec<String>> {
    let (header, rows) = read_csv(&dir.join("results.csv"));
    let timed = ["cost_time_s_per_update", "solution_time_s_per_update", "wall_s"];
    assert!(!header.iter().any(|h| timed.contains(&h.as_str())), "results.csv has a wall-clock column: {header:?}");
    let (times_header, times) = read_csv(&dir.join("run_times.csv"));
    assert_eq!(times_header, ["id", "cost_time_s_per_update", "solution_time_s_per_update", "wall_s"]);
    let ids: Vec<&String> = rows.iter().map(|r| &r[0]).collect();
    assert_eq!(ids, times.iter().map(|r| &r[0]).collect::<Vec<_>>(), "run_times.csv's runs are results.csv's");
    std::iter::once(&header).chain(&rows).cloned().collect()
}

/// The report's own files (the folder's top level, without the sweep's `results.csv` and `sweep.json`).
fn report_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(Result::unwrap)
        .filter(|e| e.path().is_file())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .filter(|(name, _)| !["results.csv", "run_times.csv", "sweep.json"].contains(&name.as_str()))
        .collect()
}

/// The change rule of the report (docs/reproduction.md) for one seed on each side: the direction is
/// resolved when `a ≠ b`; holds with the sign of `p` and `|a / b − 1 − p| ≤ max(|p| / 4, 0.02)`.
fn change_rule(a: f64, b: f64, p: f64) -> &'static str {
    let c = a / b - 1.0;
    if (a - b).abs() <= 0.0 || (a - b).signum() != p.signum() {
        "does not hold"
    } else if (c - p).abs() <= (0.25 * p.abs()).max(0.02) {
        "holds"
    } else {
        "holds in direction only"
    }
}

#[test]
fn quick_reproduction_is_deterministic_labelled_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let first = quick(&a);
    let stdout = String::from_utf8_lossy(&first.stdout).into_owned();
    assert!(stdout.contains("10 runs (10 now, 0 already finished)"), "{stdout}");
    assert!(stdout.contains("smoke-test verdicts (one seed, scaled down): not findings"), "{stdout}");
    // Not a terminal: progress lines on standard error, one per run here, none on standard output.
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert!(stderr.lines().any(|l| l.starts_with("progress: 10/10 runs (100 %), ")), "{stderr}");
    assert!(stderr.lines().any(|l| l.starts_with("progress: 5/10 runs (50 %), ") && l.ends_with(" left")), "{stderr}");
    assert!(!stdout.contains("progress:"), "{stdout}");
    quick(&b);

    for f in [
        "README.md",
        "fig10.csv",
        "fig10.md",
        "table3.csv",
        "table3.md",
        "claims.csv",
        "aggregates.csv",
        "paper_results.csv",
        "timing.md",
        "timing.csv",
        "results.csv",
        "sweep.json",
        "fig10a-service-rate.svg",
        "fig10a-service-rate.png",
        "fig10h-computation-time.svg",
        "table3-s2-service-rate.svg",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    // Two runs of the same grid: every file but the wall-clock ones is the same bytes.
    let (fa, fb) = (report_files(&a), report_files(&b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    let mut compared = 0;
    for (name, bytes) in &fa {
        if !TIMING_FILES.contains(&name.as_str()) {
            assert!(bytes == &fb[name], "{name} differs between two runs");
            compared += 1;
        }
    }
    assert!(compared >= 25, "{compared} files compared");
    assert_eq!(results_without_times(&a), results_without_times(&b));
    // No measured time outside the timing files.
    for name in ["README.md", "fig10.csv", "fig10.md", "table3.csv", "table3.md", "aggregates.csv", "claims.csv"] {
        let text = String::from_utf8_lossy(&fa[name]);
        assert!(!text.contains("time per update (s)") && !text.contains("_s_per_update"), "{name} has times");
    }
    let timing = String::from_utf8_lossy(&fa["timing.md"]);
    assert!(timing.contains("computation time per update (s)") && timing.contains("fig10h-computation-time.svg"));

    // Started again: every run is kept, the report is rewritten from them, the same bytes again.
    let again = quick(&a);
    let stdout = String::from_utf8_lossy(&again.stdout);
    assert!(stdout.contains("(0 now, 10 already finished)"), "{stdout}");
    assert!(report_files(&a).iter().all(|(n, bytes)| TIMING_FILES.contains(&n.as_str()) || bytes == &fb[n]));
}

#[test]
fn quick_verdicts_follow_the_rules_and_are_labelled_a_smoke_test() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    quick(&out);
    let (header, claims) = read_csv(&out.join("claims.csv"));
    let col = |h: &[String], name: &str| h.iter().position(|x| x == name).unwrap_or_else(|| panic!("no {name}"));
    let (cid, cv, ce) = (col(&header, "id"), col(&header, "verdict"), col(&header, "evidence"));
    assert!(claims.len() >= 15, "{} claims", claims.len());
    for c in &claims {
        assert!(VERDICTS.contains(&c[cv].as_str()), "{}: verdict '{}'", c[cid], c[cv]);
        assert_eq!(c[ce], "smoke test", "{}", c[cid]);
    }
    assert!(claims.iter().all(|c| c[cid] != "fig10-computation"), "the timing claim is in timing.md");

    // The README's count sentence is the table's count, and every verdict is labelled.
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.starts_with("# Smoke test of the reproduction"), "{}", &readme[..80]);
    assert!(readme.contains("**A smoke test, not findings.**"));
    let n = |v: &str| claims.iter().filter(|c| c[cv] == v).count();
    let sentence = format!(
        "{} claims on simulated quantities: {} hold, {} hold in direction only, {} do not hold, {} not run \
         (smoke-test verdicts: not findings).",
        claims.len(),
        n("holds"),
        n("holds in direction only"),
        n("does not hold"),
        n("not run")
    );
    assert!(readme.contains(&sentence), "{sentence}");
    let labelled = readme.lines().filter(|l| l.contains("** (smoke test) |")).count();
    assert_eq!(labelled, claims.len());
    assert!(readme.contains("| in `timing.md` |"), "the claims table says where the timing claim is");
    let timing = std::fs::read_to_string(out.join("timing.md")).unwrap();
    let line = timing.lines().find(|l| l.starts_with("| Fig. 10h:")).expect("the timing claim in timing.md");
    assert!(VERDICTS.iter().any(|v| line.contains(&format!("| **{v}** (smoke test) |"))), "{line}");

    // Verdicts recomputed from results.csv by the stated rule (one seed per point).
    let (h, rows) = read_csv(&out.join("results.csv"));
    let (sc, al, sr) = (col(&h, "scenario"), col(&h, "algorithm"), col(&h, "service_rate"));
    let service = |scenario: &str, algo: &str| -> f64 {
        let r = rows.iter().find(|r| r[sc] == scenario && r[al] == algo).expect(scenario);
        100.0 * r[sr].parse::<f64>().unwrap()
    };
    let verdict = |id: &str| claims.iter().find(|c| c[cid] == id).map(|c| c[cv].clone()).expect(id);
    let (g210, s210) = (service("fig10-fleet210", "gmomatch"), service("fig10-fleet210", "simonetto"));
    assert_eq!(verdict("fig10-service-210"), change_rule(g210, s210, 0.25));
    // Capacity 10 against 4 at fleet 210, with the paper's gain from its rows (100.00 against 79.44).
    let (cap10, cap4) =
        (service("table3-s2-fleet210-cap10", "gmomatch"), service("table3-s2-fleet210-cap4", "gmomatch"));
    let gain = change_rule(cap10, cap4, 100.0 / 79.44 - 1.0);
    let expected = match (cap10 >= 99.0, gain) {
        (true, "holds") => "holds",
        (_, "holds" | "holds in direction only") => "holds in direction only",
        _ => "does not hold",
    };
    assert_eq!(verdict("table3-capacity-full-210"), expected, "{cap10} vs {cap4}");
    // Every run of the smoke grid finished and obeys served + expired ≤ total.
    let (t, s, e) = (col(&h, "requests_total"), col(&h, "requests_served"), col(&h, "requests_expired"));
    assert_eq!(rows.len(), 10);
    for r in &rows {
        let n = |i: usize| r[i].parse::<usize>().unwrap();
        assert!(n(s) + n(e) <= n(t));
    }
}

#[test]
fn the_help_calls_quick_a_smoke_test_of_seconds() {
    let o = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(["reproduce", "paper", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(help.contains("smoke test") && help.contains("not findings") && help.contains("a few seconds"), "{help}");
    assert!(!help.contains("about a minute"), "{help}");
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
