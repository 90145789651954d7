//! `ridematch sweep` and `ridematch merge` through the command line: a grid run as 3 shards and merged
//! gives the same results as one run; a sweep killed midway and started again gives the same results as
//! an uninterrupted one; a folder of another grid is refused; `reproduce paper --quick` writes a run per
//! point.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SCENARIO: &str = r#"
version = 1
name = "tiny"
update_interval_s = 30
[demand]
trips = 120
shared_share = 0.3
start = "07:45"
end = "07:50"
[fleet]
size = 8
capacity = 4
"#;

const GRID: &str = r#"
version = 1
name = "tiny-grid"
seeds = [1, 2, 3]
[[group]]
scenarios = ["tiny.toml"]
algorithms = ["gmomatch", "simonetto"]
"#;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ridematch"))
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tiny.toml"), SCENARIO).unwrap();
    let grid = dir.path().join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    (dir, grid)
}

fn sweep(grid: &Path, out: &Path, extra: &[&str]) {
    let o = bin().args(["sweep", "--grid"]).arg(grid).arg("--out").arg(out).args(extra).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `results.csv` without its wall-clock columns.
fn results(dir: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(dir.join("results.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !["cost_time_s_per_update", "solution_time_s_per_update", "wall_s"].contains(h))
        .map(|(i, _)| i)
        .collect();
    r.records().map(|rec| keep.iter().map(|&i| rec.as_ref().unwrap()[i].to_string()).collect()).collect()
}

#[test]
fn three_shards_merged_equal_one_run() {
    let (dir, grid) = setup();
    let one = dir.path().join("one");
    sweep(&grid, &one, &["--jobs", "2"]);
    let mut shards = Vec::new();
    for i in 0..3 {
        let s = dir.path().join(format!("s{i}"));
        sweep(&grid, &s, &["--shard", &format!("{i}/3")]);
        shards.push(s);
    }
    let merged = dir.path().join("merged");
    let o = bin().arg("merge").args(&shards).arg("--out").arg(&merged).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (results(&one), results(&merged));
    assert_eq!(a.len(), 6);
    assert_eq!(a, b);
    // Each shard holds every third run.
    assert_eq!(results(&shards[0]).len(), 2);
}

#[test]
fn a_killed_sweep_resumes_to_the_same_results() {
    let (dir, grid) = setup();
    let whole = dir.path().join("whole");
    sweep(&grid, &whole, &[]);
    let part = dir.path().join("part");
    let mut child = bin()
        .args(["sweep", "--grid"])
        .arg(&grid)
        .arg("--out")
        .arg(&part)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once the first run is finished (or let it end if it is faster than the poll).
    let started = Instant::now();
    let runs = part.join("runs");
    let finished = |p: &Path| {
        std::fs::read_dir(p).map_or(0, |d| {
            d.filter_map(Result::ok).filter(|e| !e.file_name().to_string_lossy().starts_with('.')).count()
        })
    };
    while finished(&runs) < 1 && started.elapsed() < Duration::from_secs(120) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    let before = finished(&runs);
    sweep(&grid, &part, &[]);
    assert!(before >= 1, "the first run finished before the kill");
    assert_eq!(results(&whole), results(&part));
}

#[test]
fn a_folder_of_another_grid_is_refused() {
    let (dir, grid) = setup();
    let out = dir.path().join("out");
    sweep(&grid, &out, &["--shard", "0/3"]);
    let other = dir.path().join("other.toml");
    std::fs::write(&other, GRID.replace("seeds = [1, 2, 3]", "seeds = [4]")).unwrap();
    let o = bin().args(["sweep", "--grid"]).arg(&other).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sweep.json"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bad_grids_name_the_file_and_field() {
    let (dir, _) = setup();
    for (text, field) in [
        (GRID.replace("seeds = [1, 2, 3]", "seeds = []"), "seeds"),
        (GRID.replace("tiny.toml", "missing.toml"), "missing.toml"),
        (GRID.replace("\"simonetto\"", "\"nope\""), "nope"),
        (GRID.replace("name = ", "nme = "), "nme"),
        (format!("{GRID}seeds = [2, 2]\n"), "group[0].seeds: a seed is given twice"),
    ] {
        let g = dir.path().join("bad.toml");
        std::fs::write(&g, text).unwrap();
        let out = dir.path().join("bad-out");
        let o = bin().args(["sweep", "--grid"]).arg(&g).arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("bad.toml") && err.contains(field), "{field}: {err}");
        assert!(!out.exists(), "nothing written for a bad grid");
    }
    let o = bin().args(["sweep", "--grid", "x.toml", "--out", "y", "--shard", "3/3"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_group_may_run_its_own_seeds() {
    let (dir, _) = setup();
    let grid = dir.path().join("seeded.toml");
    std::fs::write(
        &grid,
        format!("{GRID}[[group]]\nscenarios = [\"tiny.toml\"]\nalgorithms = [\"status-quo\"]\nseeds = [7]\n"),
    )
    .unwrap();
    let out = dir.path().join("seeded-out");
    sweep(&grid, &out, &[]);
    let ids: Vec<String> = results(&out).into_iter().map(|r| r[0].clone()).collect();
    assert_eq!(ids.len(), 7, "{ids:?}");
    assert!(
        ids.contains(&"tiny-status-quo-s7".to_string()) && !ids.iter().any(|i| i == "tiny-status-quo-s1"),
        "{ids:?}"
    );
}

#[test]
fn a_grown_grid_extends_its_folder_and_runs_only_the_new_runs() {
    let (dir, grid) = setup();
    let out = dir.path().join("grown-out");
    sweep(&grid, &out, &[]);
    let before = results(&out);
    std::fs::write(
        &grid,
        format!("{GRID}[[group]]\nscenarios = [\"tiny.toml\"]\nalgorithms = [\"status-quo\"]\nseeds = [1]\n"),
    )
    .unwrap();
    let o = bin().args(["sweep", "--grid"]).arg(&grid).arg("--out").arg(&out).output().unwrap();
    let said = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{said}");
    assert!(said.contains("1 run now, 6 already finished"), "{said}");
    let after = results(&out);
    assert_eq!(after.len(), 7);
    assert!(before.iter().all(|r| after.contains(r)));
    // A shard of the grown grid may not mix with the whole-grid folder.
    let o =
        bin().args(["sweep", "--grid"]).arg(&grid).arg("--out").arg(&out).args(["--shard", "0/2"]).output().unwrap();
    assert!(o.status.success(), "same runs, same grid: {}", String::from_utf8_lossy(&o.stderr));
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

/// A change made to a copy of a shard's folder.
type Damage<'a> = Box<dyn Fn(&Path) + 'a>;

#[test]
fn merge_refuses_a_damaged_shard_naming_it_and_its_runs() {
    let (dir, grid) = setup();
    let shards: Vec<PathBuf> = (0..3)
        .map(|i| {
            let s = dir.path().join(format!("s{i}"));
            sweep(&grid, &s, &["--shard", &format!("{i}/3")]);
            s
        })
        .collect();
    let ids = |s: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(s.join("runs"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let victim = ids(&shards[1])[0].clone();
    // Each damage on a copy of shard 1; the other shards as they are.
    let damages: Vec<(&str, Damage, &str)> = vec![
        (
            "deleted",
            Box::new(|s: &Path| std::fs::remove_dir_all(s.join("runs").join(&victim)).unwrap()),
            "1 of its 2 runs missing",
        ),
        (
            "unfinished",
            Box::new(|s: &Path| std::fs::remove_file(s.join("runs").join(&victim).join("summary.json")).unwrap()),
            "unfinished",
        ),
        (
            "other-build",
            Box::new(|s: &Path| {
                let f = s.join("runs").join(&victim).join("summary.json");
                let text = std::fs::read_to_string(&f).unwrap();
                let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
                v["ridematch_version"] = serde_json::json!("0.0.1-old");
                std::fs::write(&f, serde_json::to_string_pretty(&v).unwrap()).unwrap();
            }),
            "made by another build",
        ),
        (
            "other-grid",
            Box::new(|s: &Path| {
                let from = s.join("runs").join(&victim);
                copy_dir(&from, &s.join("runs").join("elsewhere-gmomatch-s9"));
            }),
            "not runs of grid 'tiny-grid'",
        ),
    ];
    for (name, damage, needle) in damages {
        let bad = dir.path().join(format!("s1-{name}"));
        copy_dir(&shards[1], &bad);
        damage(&bad);
        let out = dir.path().join(format!("merged-{name}"));
        let o = bin().arg("merge").arg(&shards[0]).arg(&bad).arg(&shards[2]).arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&bad.display().to_string()) && err.contains("1/3"), "{name}: the shard named: {err}");
        let run = if name == "other-grid" { "elsewhere-gmomatch-s9" } else { victim.as_str() };
        assert!(err.contains(run) && err.contains(needle), "{name}: {err}");
        assert!(!out.exists(), "{name}: nothing written");
    }
    // Undamaged, the same shards merge.
    let out = dir.path().join("merged");
    let o = bin().arg("merge").args(&shards).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_grid_naming_a_missing_network_is_refused_before_any_run() {
    let (dir, _) = setup();
    std::fs::write(
        dir.path().join("lost.toml"),
        SCENARIO.replace("name = \"tiny\"", "name = \"lost\"\nnetwork = \"tntp:no-such-folder\""),
    )
    .unwrap();
    let grid = dir.path().join("two.toml");
    std::fs::write(&grid, GRID.replace("[\"tiny.toml\"]", "[\"tiny.toml\", \"lost.toml\"]")).unwrap();
    let out = dir.path().join("two-out");
    let o = bin().args(["sweep", "--grid"]).arg(&grid).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no-such-folder") && err.contains("lost-gmomatch-s1"), "{err}");
    assert!(!out.exists(), "nothing written, no run: {:?}", std::fs::read_dir(&out).map(|d| d.count()));
}
