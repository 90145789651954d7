//! `ridematch report fleet`: a tiny sweep (2 fleet sizes × 2 algorithms × 2 seeds on `downtown`) gives
//! a report with one setting and two curves whose 95 % intervals match a hand computation from the runs'
//! summaries, with every figure; the same sweep gives the same bytes twice; bad input is refused with
//! exit 2 and nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scenario(fleet: usize) -> String {
    format!(
        "version = 1\nname = \"tiny-fleet{fleet}\"\nupdate_interval_s = 30\n[demand]\ntrips = 100\nshared_share = 0.3\n\
         start = \"07:45\"\nend = \"07:50\"\n[fleet]\nsize = {fleet}\ncapacity = 4\n"
    )
}

const GRID: &str = r#"
version = 1
name = "tiny-fleet"
seeds = [1, 2]
[[group]]
scenarios = ["tiny-fleet3.toml", "tiny-fleet8.toml"]
algorithms = ["gmomatch", "simonetto"]
"#;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ridematch"))
}

fn report(dir: &Path, out: Option<&Path>) -> Output {
    let mut c = bin();
    c.args(["report", "fleet"]).arg(dir);
    if let Some(o) = out {
        c.arg("--out").arg(o);
    }
    c.output().unwrap()
}

/// A finished tiny sweep in `dir/sweep`.
fn sweep(dir: &Path) -> PathBuf {
    for f in [3, 8] {
        std::fs::write(dir.join(format!("tiny-fleet{f}.toml")), scenario(f)).unwrap();
    }
    let grid = dir.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let out = dir.join("sweep");
    let o = bin().args(["sweep", "--jobs", "2", "--grid"]).arg(&grid).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

fn summary_value(sweep: &Path, id: &str, field: &str) -> f64 {
    let text = std::fs::read_to_string(sweep.join("runs").join(id).join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v[field].as_f64().unwrap_or_else(|| panic!("{id}: {field}"))
}

#[test]
fn report_of_a_tiny_sweep_is_complete_correct_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep(dir.path());
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    for out in [&one, &two] {
        let o = report(&sweep, Some(out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).contains("8 runs in 1 settings"));
    }
    let a = files(&one);
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    let mut expected = vec!["README.md", "fleet-tiny.csv", "fleet-tiny.md"];
    let figs: Vec<String> = ["service-rate", "wait", "detour", "computation-time"]
        .iter()
        .flat_map(|f| ["svg", "png"].map(|x| format!("fleet-tiny-{f}.{x}")))
        .collect();
    expected.extend(figs.iter().map(String::as_str));
    expected.sort();
    assert_eq!(names, expected);
    assert!(a.iter().all(|(n, b)| b.len() > 100 || n.ends_with(".md")), "no empty file");
    assert_eq!(a, files(&two), "the same records give the same bytes");

    // The table: one row per algorithm and fleet, the CI by hand at gmomatch, fleet 3.
    let mut rd = csv::Reader::from_path(one.join("fleet-tiny.csv")).unwrap();
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap_or_else(|| panic!("no column {n}"));
    let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
    let keys: Vec<(String, String)> =
        rows.iter().map(|r| (r[col("algorithm")].into(), r[col("fleet")].into())).collect();
    let want: Vec<(String, String)> = [("gmomatch", "3"), ("gmomatch", "8"), ("simonetto", "3"), ("simonetto", "8")]
        .iter()
        .map(|(a, f)| (a.to_string(), f.to_string()))
        .collect();
    assert_eq!(keys, want);
    let row = &rows[0];
    assert_eq!((&row[col("runs")], &row[col("seeds")]), ("2", "1 2"));
    for (field, key, scale) in [("service_rate", "service_rate_pct", 100.0), ("wait_min", "wait_min", 1.0)] {
        let x1 = scale * summary_value(&sweep, "tiny-fleet3-gmomatch-s1", field);
        let x2 = scale * summary_value(&sweep, "tiny-fleet3-gmomatch-s2", field);
        // Two values: s = |x1 − x2| / √2, half-width t(0.975, 1) · s / √2 = 12.7062 · |x1 − x2| / 2.
        let (mean, hw) = ((x1 + x2) / 2.0, 12.7062 * (x1 - x2).abs() / 2.0);
        let got = |c: &str| row[col(c)].parse::<f64>().unwrap();
        assert!((got(&format!("{key}_mean")) - mean).abs() < 2e-6, "{key} mean");
        assert!((got(&format!("{key}_ci95")) - hw).abs() < 2e-6, "{key} ci95: {} vs {hw}", got(&format!("{key}_ci95")));
    }
    let readme = std::fs::read_to_string(one.join("README.md")).unwrap();
    for s in ["## tiny", "`tiny-fleet3`", "`downtown`", "gravity OD", "fleet-tiny-detour.svg", "| simonetto | 8 | 2 |"]
    {
        assert!(readme.contains(s), "README lacks {s}");
    }

    // The default --out is the sweep folder, beside its runs; run again over it, the same bytes.
    for _ in 0..2 {
        assert!(report(&sweep, None).status.success());
    }
    let in_sweep: Vec<(String, Vec<u8>)> =
        files(&sweep).into_iter().filter(|(n, _)| n.starts_with("fleet-") || n == "README.md").collect();
    assert_eq!(in_sweep, a);
}

#[test]
fn bad_input_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let check = |target: &Path, out: &Path, needle: &str| {
        let o = report(target, Some(out));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(&target.display().to_string()) && err.contains(needle), "{err}");
        assert!(!out.exists(), "nothing written");
    };
    let out = dir.path().join("out");
    check(&dir.path().join("missing"), &out, "no such folder");
    let plain = dir.path().join("plain");
    std::fs::create_dir(&plain).unwrap();
    std::fs::write(plain.join("notes.txt"), "x").unwrap();
    check(&plain, &out, "not a sweep folder");
    // A sweep folder without a finished run.
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("runs")).unwrap();
    let manifest = r#"{"format":"ridematch-sweep","version":1,"ridematch_version":"0","backend":"x","grid":"g",
        "grid_runs":[],"shards":["0/1"],"finished":[]}"#;
    std::fs::write(empty.join("sweep.json"), manifest).unwrap();
    check(&empty, &out, "no finished run");
    // Another report's README in the way.
    let sweep = sweep(dir.path());
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("README.md"), "# Reproduction\n").unwrap();
    let o = report(&sweep, Some(&other));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another report's README"));
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
}

/// A copy of the folder `from` (files and sub-folders) at `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

#[test]
fn a_summary_out_of_range_is_refused_naming_the_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep(dir.path());
    let id = "tiny-fleet8-simonetto-s2";
    let text = std::fs::read_to_string(sweep.join("runs").join(id).join("summary.json")).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let set = |field: &str, v: serde_json::Value| {
        let mut m = value.clone();
        m[field] = v;
        serde_json::to_string_pretty(&m).unwrap()
    };
    let mut no_wait = value.clone();
    no_wait.as_object_mut().unwrap().remove("wait_min");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("negative-wait", set("wait_min", serde_json::json!(-1.0)), vec!["wait_min", "-1 is negative"]),
        (
            "huge-time",
            set("solution_time_s_per_update", serde_json::json!(-1e308)),
            vec!["solution_time_s_per_update", "-1e308 is negative"],
        ),
        ("rate", set("service_rate", serde_json::json!(1.5)), vec!["service_rate", "1.5 is outside [0, 1]"]),
        (
            "counts",
            set("requests_expired", serde_json::json!(value["requests_expired"].as_u64().unwrap() + 1)),
            vec!["requests_total", "requests_served + requests_expired + requests_unfinished"],
        ),
        ("truncated", text[..text.len() / 2].to_string(), vec!["EOF"]),
        ("missing-field", serde_json::to_string_pretty(&no_wait).unwrap(), vec!["missing field `wait_min`"]),
    ];
    for (name, summary, needles) in cases {
        let bad = dir.path().join(format!("bad-{name}"));
        copy_dir(&sweep, &bad);
        let file = bad.join("runs").join(id).join("summary.json");
        std::fs::write(&file, &summary).unwrap();
        let out = dir.path().join(format!("out-{name}"));
        let o = report(&bad, Some(&out));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&file.display().to_string()), "{name}: the file named: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: '{n}' in {err}");
        }
        assert!(!err.contains("00000000"), "{name}: no 309-digit number: {err}");
        assert!(!out.exists(), "{name}: nothing written");
    }
}
