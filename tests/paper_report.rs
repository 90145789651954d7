//! The reproduction report (`report::paper`) on records of real, tiny simulations: scaled-down copies
//! of the paper's scenario files (300 trips, fleets of 8–16, the paper's names so the report finds
//! them), and on hand-made records where a verdict or an interval must take a known value.

use ridematch::report::paper::{
    read_gap_reference, write_paper_report, PaperReport, PaperReportOptions, PAPER_RESULTS_CSV, TIMING_FILES,
};
use ridematch::sim::events::EndReason;
use ridematch::sim::{scenario_matcher, simulate, tables, Quiet, Scenario};
use ridematch::study::paper_claims::Verdict;
use ridematch::study::paper_stats::{aggregate, Indicator};
use ridematch::study::sweep::{run_id, RunRecord, RunSpec};
use std::path::Path;
use std::sync::OnceLock;

/// Runs the paper's scenario `file` scaled down to 300 trips and `fleet` vehicles.
fn run(file: &str, algorithm: &str, seed: u64, fleet: usize) -> RunRecord {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/paper").join(format!("{file}.toml"));
    let mut file = Scenario::load(&path).expect("the paper's scenario loads").into_file();
    file.demand.trips = Some(300.0);
    file.fleet.size = fleet;
    file.matcher.algo = algorithm.into();
    file.seed = seed;
    let scenario = file.validate().expect("a valid variant");
    let network = ridematch::network::NetSpec::parse(&scenario.network).and_then(|s| s.load()).expect("network");
    let matcher = scenario_matcher(&scenario).expect("matcher");
    let events = simulate(&scenario, &network, matcher.as_ref(), &mut Quiet).expect("simulates");
    let summary = tables(&events).expect("indicators").summary;
    let spec = RunSpec {
        id: run_id(&scenario.name, algorithm, "", seed),
        scenario_name: scenario.name.clone(),
        algorithm: algorithm.into(),
        label: String::new(),
        seed,
        scenario,
    };
    RunRecord { spec, summary }
}

/// Fig. 10 at 210 and 290 (two seeds, GMOMatch and Simonetto; Alonso-Mora once at 290), Table 3's
/// capacity pair at fleet 210 and demand endpoints (one seed, GMOMatch; Simonetto at cap 4).
fn records() -> &'static [RunRecord] {
    static R: OnceLock<Vec<RunRecord>> = OnceLock::new();
    R.get_or_init(|| {
        let mut jobs: Vec<(&str, &str, u64, usize)> = Vec::new();
        for (file, fleet) in [("fig10-fleet210", 8), ("fig10-fleet290", 12)] {
            for algo in ["gmomatch", "simonetto"] {
                for seed in [1, 2] {
                    jobs.push((file, algo, seed, fleet));
                }
            }
        }
        jobs.push(("fig10-fleet290", "alonso-mora", 1, 12));
        jobs.push(("table3-s2-fleet210-cap4", "gmomatch", 1, 8));
        jobs.push(("table3-s2-fleet210-cap4", "simonetto", 1, 8));
        jobs.push(("table3-s2-fleet210-cap10", "gmomatch", 1, 8));
        jobs.push(("table3-s1-demand10", "gmomatch", 1, 16));
        jobs.push(("table3-s1-demand25", "gmomatch", 1, 16));
        std::thread::scope(|s| {
            let handles: Vec<_> = jobs
                .chunks(jobs.len().div_ceil(2))
                .map(|chunk| {
                    s.spawn(move || chunk.iter().map(|&(f, a, seed, n)| run(f, a, seed, n)).collect::<Vec<_>>())
                })
                .collect();
            handles.into_iter().flat_map(|h| h.join().expect("a simulation thread")).collect()
        })
    })
}

fn report(dir: &Path) -> PaperReport {
    let gap = read_gap_reference(&Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/gap/aggregates.csv"))
        .expect("the shipped gap study reads");
    write_paper_report(records(), &PaperReportOptions { gap: Some(&gap), smoke_test: false }, dir)
        .expect("the report is written")
}

/// Rows of a Markdown table whose first cell starts with `scenario` and that name `variant`.
fn md_rows<'a>(md: &'a str, scenario: &str, variant: &str) -> Vec<&'a str> {
    md.lines()
        .filter(|l| {
            let cells: Vec<&str> = l.split(" | ").map(|c| c.trim_matches(|c| c == '|' || c == ' ')).collect();
            cells.len() > 6 && cells[0].trim_end_matches(" *") == scenario && cells[5] == variant
        })
        .collect()
}

#[test]
fn the_report_has_every_file_claim_and_row() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rep = report(dir.path());
    for f in [
        "README.md",
        "fig10.csv",
        "fig10.md",
        "table3.csv",
        "table3.md",
        "paper_results.csv",
        "claims.csv",
        "aggregates.csv",
        "timing.md",
        "timing.csv",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} written");
        assert!(rep.files.contains(&dir.path().join(f)), "{f} listed");
    }
    let copied = std::fs::read_to_string(dir.path().join("paper_results.csv")).expect("copy");
    assert_eq!(copied, PAPER_RESULTS_CSV);
    if rep.figure_note.is_none() {
        for stem in ["fig10a-service-rate", "fig10h-computation-time", "table3-s1-wait", "table3-s2-service-rate"] {
            for ext in ["svg", "png"] {
                assert!(dir.path().join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
            }
        }
        // Only paper points, no run of ours: Table 3's scenario 3 has no figure.
        assert!(!dir.path().join("table3-s3-service-rate.svg").exists());
    }

    // Every claim has a verdict and a line in the README; the ones whose runs are missing say so.
    let readme = std::fs::read_to_string(dir.path().join("README.md")).expect("README");
    assert!(readme.contains("Meshkani & Farooq, Table 3 and Fig. 10"));
    assert_eq!((rep.claims.len(), rep.timing_claims.len()), (17, 1));
    for c in &rep.claims {
        assert!(readme.contains(&c.statement), "{} in the README", c.id);
        assert!(readme.contains(&format!("**{}**", c.verdict)), "{}", c.id);
        if c.verdict == Verdict::NotRun {
            assert!(c.reason.starts_with("not run: "), "{}: {}", c.id, c.reason);
        }
    }
    let by_id = |id: &str| rep.claims.iter().find(|c| c.id == id).unwrap_or_else(|| panic!("claim {id}"));
    for id in ["fig10-service-270", "table3-flexibility-service", "table3-flexibility-wait"] {
        assert_eq!(by_id(id).verdict, Verdict::NotRun, "{id}");
    }
    assert!(by_id("fig10-service-270").reason.contains("fig10-fleet270"));
    for id in
        ["fig10-service-290", "fig10-service-210", "fig10-vkt-290", "table3-capacity-full-210", "table3-demand-service"]
    {
        assert_ne!(by_id(id).verdict, Verdict::NotRun, "{id}: {}", by_id(id).reason);
    }
    // Judged on 210 and 290, 270 noted as not run; in timing.md, not in claims.csv.
    let comp = &rep.timing_claims[0];
    assert_eq!(comp.id, "fig10-computation");
    assert_ne!(comp.verdict, Verdict::NotRun);
    assert!(comp.reason.contains("judged without (not run): fleet 270: no gmomatch run"), "{}", comp.reason);

    // One Markdown row per (scenario, algorithm); published points we did not run are rows too.
    let fig10 = std::fs::read_to_string(dir.path().join("fig10.md")).expect("fig10.md");
    for fleet in [210, 290] {
        for algo in ["gmomatch", "simonetto"] {
            assert_eq!(md_rows(&fig10, &format!("fig10-fleet{fleet}"), algo).len(), 1, "{fleet} {algo}");
        }
    }
    assert_eq!(md_rows(&fig10, "fig10-fleet290", "alonso-mora").len(), 1);
    let paper_only = md_rows(&fig10, "fig10-fleet270", "gmomatch");
    assert_eq!(paper_only.len(), 1);
    assert!(paper_only[0].contains("not run [6.91]"), "{}", paper_only[0]);
    assert!(md_rows(&fig10, "fig10-fleet290", "simonetto")[0].contains("[72.13]"));
    let body = |md: &str| md.lines().skip(2).count();
    assert_eq!(body(&fig10), 5 + 3, "5 groups of ours and the paper's VKT points at 230, 250, 270");
    let table3 = std::fs::read_to_string(dir.path().join("table3.md")).expect("table3.md");
    assert_eq!(body(&table3), 21 + 1, "every published row, and our Simonetto run at cap 4");
    assert_eq!(md_rows(&table3, "table3-s2-fleet210-cap4", "simonetto").len(), 1);
    assert_eq!(md_rows(&table3, "table3-s2-fleet210-cap10", "gmomatch").len(), 1);
    assert!(md_rows(&table3, "table3-s3-fleet230-f10", "gmomatch")[0].contains("not run [100.00]"));

    // CSV: no interval for one seed; Student t with 1 degree of freedom for two.
    let csv = std::fs::read_to_string(dir.path().join("table3.csv")).expect("table3.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let row = |text: &str, scenario: &str, algo: &str| -> Vec<String> {
        text.lines()
            .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
            .find(|c| c[0] == scenario && c[5] == algo)
            .unwrap_or_else(|| panic!("{scenario} {algo}"))
    };
    let cap4 = row(&csv, "table3-s2-fleet210-cap4", "gmomatch");
    assert!(cap4[col("service_rate_pct_ci95")].is_empty());
    assert_eq!(cap4[col("service_rate_pct_paper")], "79.440000");
    assert_eq!(cap4[col("setup_as_paper")], "false");
    let fig10_csv = std::fs::read_to_string(dir.path().join("fig10.csv")).expect("fig10.csv");
    let gm210 = row(&fig10_csv, "fig10-fleet210", "gmomatch");
    let runs: Vec<f64> = records()
        .iter()
        .filter(|r| r.spec.scenario_name == "fig10-fleet210" && r.spec.algorithm == "gmomatch")
        .map(|r| r.summary.wait_min)
        .collect();
    assert_eq!(runs.len(), 2);
    let expected = 12.7062 * (runs[0] - runs[1]).abs() / 2.0;
    let got: f64 = gm210[col("wait_min_ci95")].parse().expect("a half-width");
    assert!((got - expected).abs() < 1e-5, "{got} vs {expected}");
}

/// A copy of a real record with the scenario, algorithm, seed and indicators set by hand.
fn fake(base: &RunRecord, scenario: &str, algorithm: &str, seed: u64, sr: f64, vkt: f64) -> RunRecord {
    let mut r = base.clone();
    r.spec.scenario_name = scenario.into();
    r.spec.algorithm = algorithm.into();
    r.spec.seed = seed;
    r.spec.id = run_id(scenario, algorithm, "", seed);
    r.summary.service_rate = Some(sr);
    r.summary.vkt_km_per_vehicle = vkt;
    r
}

#[test]
fn intervals_and_verdicts_on_hand_made_numbers() {
    let base = &records()[0];
    // Service rates 20, 40, 90 %: mean 50, s² = 1300, half-width t(0.975, 2) · √(1300 / 3) = 89.568.
    let three: Vec<RunRecord> = [0.2, 0.4, 0.9]
        .iter()
        .zip(1..)
        .map(|(&sr, seed)| fake(base, "fig10-fleet250", "gmomatch", seed, sr, 7.0))
        .collect();
    let groups = aggregate(&three);
    assert_eq!(groups.len(), 1);
    let m = groups[0].get(Indicator::ServiceRatePct).expect("service rate");
    assert_eq!(m.n, 3);
    assert!((m.mean - 50.0).abs() < 1e-9);
    assert!((m.half_width.expect("n = 3") - 89.568).abs() < 1e-2);
    assert_eq!(groups[0].get(Indicator::VktKmPerVehicle).and_then(|m| m.half_width), Some(0.0));
    let single = aggregate(&three[..1]);
    assert_eq!(single[0].get(Indicator::ServiceRatePct).map(|m| (m.n, m.half_width)), Some((1, None)));

    // Fleet 290: +32 % holds; fleet 210: +5 % only in direction; VKT up instead of down: does not hold.
    let mut recs = vec![
        fake(base, "fig10-fleet290", "gmomatch", 1, 0.9539, 6.0),
        fake(base, "fig10-fleet290", "simonetto", 1, 0.7213, 5.0),
        fake(base, "fig10-fleet210", "gmomatch", 1, 0.63, 6.0),
        fake(base, "fig10-fleet210", "simonetto", 1, 0.60, 5.0),
    ];
    let mut capped = fake(base, "fig10-fleet230", "gmomatch", 1, 0.8, 6.0);
    capped.summary.end = EndReason::TimeCap;
    capped.summary.updates_cut = 2;
    recs.push(capped);
    let dir = tempfile::tempdir().expect("temp dir");
    let rep = write_paper_report(&recs, &PaperReportOptions::default(), dir.path()).expect("report");
    let verdict = |id: &str| rep.claims.iter().find(|c| c.id == id).map(|c| c.verdict).expect(id);
    assert_eq!(verdict("fig10-service-290"), Verdict::Holds);
    assert_eq!(verdict("fig10-service-210"), Verdict::DirectionOnly);
    assert_eq!(verdict("fig10-vkt-290"), Verdict::DoesNotHold);
    assert_eq!(verdict("fig10-service-270"), Verdict::NotRun);
    assert_eq!(rep.run_issues.len(), 1);
    let readme = std::fs::read_to_string(dir.path().join("README.md")).expect("README");
    assert!(readme.contains("`fig10-fleet230-gmomatch-s1`: end = time_cap"), "{readme}");
    assert!(readme.contains("2 of"));
    assert!(readme.contains("No gap reference was given"));
}

/// The files of a report folder by name.
fn folder(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("the folder")
        .map(|e| e.expect("an entry"))
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).expect("a file")))
        .collect()
}

#[test]
fn measured_times_change_only_the_timing_files() {
    // The same runs with other measured times (another machine, another load): only the timing files
    // may change; the claim on them moves with them.
    let slow: Vec<RunRecord> = records()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            let k = if r.spec.algorithm == "gmomatch" { 7.0 } else { 1.0 };
            r.summary.cost_time_s_per_update += k * 0.01;
            r.summary.solution_time_s_per_update *= 3.0;
            r.summary.wall_time.total_s += 100.0;
            r
        })
        .collect();
    let (d1, d2) = (tempfile::tempdir().expect("temp dir"), tempfile::tempdir().expect("temp dir"));
    let r1 = write_paper_report(records(), &PaperReportOptions::default(), d1.path()).expect("report");
    let r2 = write_paper_report(&slow, &PaperReportOptions::default(), d2.path()).expect("report");
    let (f1, f2) = (folder(d1.path()), folder(d2.path()));
    assert_eq!(f1.keys().collect::<Vec<_>>(), f2.keys().collect::<Vec<_>>());
    for (name, bytes) in &f1 {
        if TIMING_FILES.contains(&name.as_str()) {
            assert!(bytes != &f2[name], "{name} shows the times");
        } else {
            assert!(bytes == &f2[name], "{name} changed with the measured times");
        }
    }
    assert_eq!(r1.claims, r2.claims);
    assert_ne!(r1.timing_claims[0].ours, r2.timing_claims[0].ours);
    // The timing claim is judged in timing.md; the README's table says where it is.
    let timing = String::from_utf8_lossy(&f2["timing.md"]).into_owned();
    let claim = &r2.timing_claims[0];
    assert!(timing.contains(&claim.statement) && timing.contains(&format!("**{}**", claim.verdict)), "{timing}");
    assert!(timing.contains("![fig10h-computation-time.svg]"));
    let readme = String::from_utf8_lossy(&f2["README.md"]).into_owned();
    let row = readme.lines().find(|l| l.starts_with(&format!("| {}", claim.statement))).expect("the README's row");
    assert!(row.contains("| in `timing.md` |"), "{row}");
    assert!(!readme.contains("fig10h-computation-time.svg)"), "Fig. 10h is shown in timing.md");
    let (h, _) = f2["timing.csv"].split_at(f2["timing.csv"].iter().position(|&b| b == b'\n').expect("a header"));
    let h = String::from_utf8_lossy(h);
    assert!(h.contains("computation_time_s_per_update_mean") && h.contains("cost_time_s_per_update_paper"), "{h}");
}

#[test]
fn the_readme_lists_the_files_it_wrote() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rep = report(dir.path());
    let readme = std::fs::read_to_string(dir.path().join("README.md")).expect("README");
    let files = readme.split("## Files").nth(1).expect("a Files section");
    // Every file name in backquotes exists; the figures' count is the SVGs written.
    for name in files.split('`').skip(1).step_by(2).filter(|n| n.contains('.') && !n.starts_with('.')) {
        assert!(dir.path().join(name).is_file(), "{name} listed but not written");
    }
    assert!(!files.contains("*.png"), "{files}");
    let svgs = rep.files.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")).count();
    if rep.figure_note.is_none() {
        assert!(files.contains(&format!("- {svgs} figures, each as `.svg` and as a `.png` bitmap")), "{files}");
        let pngs = rep.files.iter().filter(|p| p.extension().is_some_and(|e| e == "png")).count();
        assert_eq!(pngs, svgs);
    }
}
