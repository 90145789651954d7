//! A sweep's folder: one sub-folder per finished run (`runs/ID/`: `run.json`, `summary.json`, the
//! CSV tables), `results.csv` (one row per run) and `sweep.json` (what the folder holds). Each run's
//! folder is staged and moved into place when complete, so a killed sweep leaves only finished runs;
//! started again on the same folder it skips them and redoes the rest. [`merge`] combines shards.

use crate::io::{csv_bytes, write_atomic, write_dir};
use crate::network::LoadedNetwork;
use crate::report::sim::{pretty, write, write_run_into};
use crate::sim::events::EndReason;
use crate::sim::indicators::check_summary;
use crate::sim::{scenario_matcher, simulate, Quiet, Summary};
use crate::study::sweep::{RunRecord, RunSpec, Shard};
use crate::Error;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The folder of finished runs.
pub const RUNS_DIR: &str = "runs";

/// The sweep folder's manifest format.
pub const SWEEP_FORMAT: &str = "ridematch-sweep";

/// Its version.
pub const SWEEP_VERSION: u32 = 1;

/// `sweep.json`: which grid and toolkit made the folder, and which runs it holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`SWEEP_FORMAT`].
    pub format: String,
    /// [`SWEEP_VERSION`].
    pub version: u32,
    /// The toolkit's version.
    pub ridematch_version: String,
    /// The ILP backend compiled in.
    pub backend: String,
    /// The grid's name.
    pub grid: String,
    /// Every run of the grid (all shards), in grid order.
    pub grid_runs: Vec<String>,
    /// The shards that ran into this folder (`I/N`), or `merged`.
    pub shards: Vec<String>,
    /// The runs finished in this folder.
    pub finished: Vec<String>,
}

/// One row of `results.csv`.
#[derive(Clone, Debug, Serialize)]
struct ResultRow<'a> {
    id: &'a str,
    scenario: &'a str,
    algorithm: &'a str,
    label: &'a str,
    seed: u64,
    end: EndReason,
    service_rate: Option<f64>,
    vkt_km_per_vehicle: f64,
    detour_min: f64,
    wait_min: f64,
    traffic_travel_time_min: Option<f64>,
    traffic_speed_kmh: Option<f64>,
    assignments_per_vehicle: f64,
    requests_total: usize,
    requests_served: usize,
    requests_expired: usize,
    updates_cut: usize,
    updates_solver_failure: usize,
}

/// One row of `run_times.csv`: what a run measured in wall-clock seconds, kept apart from
/// `results.csv` so that the same runs give a byte-identical `results.csv`.
#[derive(Clone, Debug, Serialize)]
struct RunTimeRow<'a> {
    id: &'a str,
    cost_time_s_per_update: f64,
    solution_time_s_per_update: f64,
    wall_s: f64,
}

/// The file of the runs' wall-clock times in a sweep folder.
pub const RUN_TIMES_FILE: &str = "run_times.csv";

fn run_time_rows(records: &[RunRecord]) -> Result<Vec<u8>, Error> {
    let rows: Vec<RunTimeRow<'_>> = records
        .iter()
        .map(|r| RunTimeRow {
            id: &r.spec.id,
            cost_time_s_per_update: r.summary.cost_time_s_per_update,
            solution_time_s_per_update: r.summary.solution_time_s_per_update,
            wall_s: r.summary.wall_time.total_s,
        })
        .collect();
    csv_bytes(RUN_TIMES_FILE, &rows)
}

fn result_rows(records: &[RunRecord]) -> Result<Vec<u8>, Error> {
    let rows: Vec<ResultRow<'_>> = records
        .iter()
        .map(|r| {
            let s = &r.summary;
            ResultRow {
                id: &r.spec.id,
                scenario: &r.spec.scenario_name,
                algorithm: &r.spec.algorithm,
                label: &r.spec.label,
                seed: r.spec.seed,
                end: s.end,
                service_rate: s.service_rate,
                vkt_km_per_vehicle: s.vkt_km_per_vehicle,
                detour_min: s.detour_min,
                wait_min: s.wait_min,
                traffic_travel_time_min: s.traffic_travel_time_min,
                traffic_speed_kmh: s.traffic_speed_kmh,
                assignments_per_vehicle: s.assignments_per_vehicle,
                requests_total: s.requests_total,
                requests_served: s.requests_served,
                requests_expired: s.requests_expired,
                updates_cut: s.updates_cut,
                updates_solver_failure: s.updates_solver_failure,
            }
        })
        .collect();
    csv_bytes("results.csv", &rows)
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io { path: path.into(), source }
}

/// The finished run in `dir`, if its `run.json` and `summary.json` are there.
///
/// # Errors
/// A file that exists but cannot be read or parsed, or a summary whose values are out of range or
/// inconsistent ([`check_summary`]), naming the file and the field.
fn read_record(dir: &Path) -> Result<Option<RunRecord>, Error> {
    let (run, summary_path) = (dir.join("run.json"), dir.join("summary.json"));
    if !run.is_file() || !summary_path.is_file() {
        return Ok(None);
    }
    let spec: RunSpec = crate::io::read_json(&run)?;
    let summary: Summary = crate::io::read_json(&summary_path)?;
    check_summary(&summary).map_err(|e| e.in_file(&summary_path))?;
    Ok(Some(RunRecord { spec, summary }))
}

/// Every finished run in the sweep folder `dir`, in id order.
///
/// # Errors
/// A run folder that cannot be read.
pub fn load_records(dir: &Path) -> Result<Vec<RunRecord>, Error> {
    let runs = dir.join(RUNS_DIR);
    if !runs.is_dir() {
        return Ok(Vec::new());
    }
    let mut names: Vec<PathBuf> = std::fs::read_dir(&runs)
        .map_err(io_err(&runs))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_dir() && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
        .collect();
    names.sort();
    let mut out = Vec::with_capacity(names.len());
    for p in names {
        out.extend(read_record(&p)?);
    }
    Ok(out)
}

/// What makes a run's loaded network: its `network`, `demand.requests_csv` and the snap margin's bits.
type NetworkKey = (String, Option<String>, u64);

fn network_key(spec: &RunSpec) -> NetworkKey {
    let s = &spec.scenario;
    (s.network.clone(), s.demand.requests_csv.clone(), s.demand.snap_margin_m.to_bits())
}

/// Loads the network (and request CSV) of every run in `runs` once, before any run starts: a missing
/// or malformed network file is refused up front, naming the runs that need it, and the runs then share
/// the loaded networks.
///
/// # Errors
/// Every network that cannot be loaded, each named with the first run that needs it (and how many more).
fn load_networks(runs: &[&RunSpec]) -> Result<BTreeMap<NetworkKey, LoadedNetwork>, Error> {
    let mut users: BTreeMap<NetworkKey, (&crate::sim::Scenario, Vec<&str>)> = BTreeMap::new();
    for spec in runs {
        users.entry(network_key(spec)).or_insert_with(|| (&spec.scenario, Vec::new())).1.push(&spec.id);
    }
    let mut loaded = BTreeMap::new();
    let mut problems = Vec::new();
    for (key, (scenario, ids)) in users {
        match scenario.load_network() {
            Ok(net) => {
                loaded.insert(key, net);
            }
            Err(e) => {
                let more = if ids.len() > 1 { format!(" and {} more runs", ids.len() - 1) } else { String::new() };
                problems.push(e.within(format!("run {}{more}", ids.first().copied().unwrap_or_default())));
            }
        }
    }
    Error::from_problems(problems)?;
    Ok(loaded)
}

/// Runs `spec` on `network` and writes its folder `runs/ID` under `out` as one set.
fn run_one(spec: &RunSpec, network: &LoadedNetwork, out: &Path) -> Result<RunRecord, Error> {
    let matcher = scenario_matcher(&spec.scenario)?;
    let events = simulate(&spec.scenario, network, matcher.as_ref(), &mut Quiet)?;
    let dir = out.join(RUNS_DIR).join(&spec.id);
    let (tables, _) = write_dir(&dir, |staging| {
        write(staging, "run.json", &pretty(spec)?)?;
        write_run_into(staging, &events, false)
    })?;
    Ok(RunRecord { spec: spec.clone(), summary: tables.summary })
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// Every finished run in the folder (earlier ones included), in id order.
    pub records: Vec<RunRecord>,
    /// Runs of this shard that were already finished and skipped.
    pub skipped: usize,
    /// Runs of this shard run now.
    pub ran: usize,
}

/// Runs this shard of `runs` into `out` with `jobs` parallel runs, skipping runs already finished there
/// (a finished run whose recorded spec differs from the grid's is refused: the folder belongs to another
/// grid or build). `done` is called after each run. Then writes `results.csv` and `sweep.json`.
///
/// # Errors
/// A folder made by another grid or version (a folder that a whole-grid sweep made may be extended by
/// the same grid with runs added, swept whole); a run that fails (the others still finish and are kept;
/// the error lists every failed run).
pub fn run_sweep(
    grid_name: &str,
    runs: &[RunSpec],
    shard: Shard,
    jobs: usize,
    out: &Path,
    done: &(dyn Fn(&RunSpec) + Sync),
) -> Result<SweepOutcome, Error> {
    let grid_runs: Vec<String> = runs.iter().map(|r| r.id.clone()).collect();
    let manifest_path = out.join("sweep.json");
    let mut shards = vec![format!("{}/{}", shard.index, shard.count)];
    if manifest_path.is_file() {
        let old: Manifest = crate::io::read_json(&manifest_path)?;
        // A grid that only grew (runs added to it) may extend a folder that a whole-grid sweep made:
        // the runs it holds are still checked one by one below.
        let grown = shard.count == 1
            && old.grid == grid_name
            && old.shards == ["0/1"]
            && old.grid_runs.iter().all(|id| grid_runs.contains(id));
        check_compatible(&manifest_path, &old, grid_name, if grown { &old.grid_runs } else { &grid_runs })?;
        shards.extend(old.shards);
        shards.sort();
        shards.dedup();
    }
    let mine = shard.select(runs);
    let mut todo = Vec::new();
    let mut skipped = 0;
    for spec in mine {
        let dir = out.join(RUNS_DIR).join(&spec.id);
        match read_record(&dir)? {
            Some(rec) if rec.spec == *spec && rec.summary.ridematch_version == env!("CARGO_PKG_VERSION") => {
                skipped += 1;
                done(spec);
            }
            Some(_) => {
                return Err(Error::invalid(
                    dir.display().to_string(),
                    "a finished run of another scenario, option set or build: use a fresh --out",
                ))
            }
            None => todo.push(spec),
        }
    }
    // Every input is checked before the first write.
    let networks = load_networks(&todo)?;
    std::fs::create_dir_all(out.join(RUNS_DIR)).map_err(io_err(out))?;
    remove_stale_staging(&out.join(RUNS_DIR))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| Error::internal("sweep", e.to_string()))?;
    let results: Vec<(String, Result<RunRecord, Error>)> = pool.install(|| {
        todo.par_iter()
            .map(|spec| {
                let r = match networks.get(&network_key(spec)) {
                    Some(network) => run_one(spec, network, out),
                    None => Err(Error::internal("sweep", format!("no network loaded for run {}", spec.id))),
                };
                done(spec);
                (spec.id.clone(), r)
            })
            .collect()
    });
    let ran = results.iter().filter(|(_, r)| r.is_ok()).count();
    let failed: Vec<Error> =
        results.into_iter().filter_map(|(id, r)| r.err().map(|e| e.within(format!("run {id}")))).collect();
    let records = load_records(out)?;
    write_index(out, grid_name, grid_runs, shards, &records)?;
    Error::from_problems(failed)?;
    Ok(SweepOutcome { records, skipped, ran })
}

fn check_compatible(path: &Path, m: &Manifest, grid: &str, grid_runs: &[String]) -> Result<(), Error> {
    let bad = |field: &str, msg: String| Err(Error::invalid(field, msg).in_file(path));
    if m.format != SWEEP_FORMAT || m.version != SWEEP_VERSION {
        return bad("format", format!("expected {SWEEP_FORMAT} version {SWEEP_VERSION}"));
    }
    if m.ridematch_version != env!("CARGO_PKG_VERSION") || m.backend != ridematch_solvers::lp::ilp_backend() {
        return bad(
            "ridematch_version",
            format!(
                "made by ridematch {} ({}), this is {} ({}): use a fresh folder",
                m.ridematch_version,
                m.backend,
                env!("CARGO_PKG_VERSION"),
                ridematch_solvers::lp::ilp_backend()
            ),
        );
    }
    if m.grid != grid || m.grid_runs != grid_runs {
        return bad("grid", format!("made by grid '{}' with other runs: use a fresh folder", m.grid));
    }
    Ok(())
}

fn remove_stale_staging(runs: &Path) -> Result<(), Error> {
    for e in std::fs::read_dir(runs).map_err(io_err(runs))?.filter_map(Result::ok) {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name.contains(".staging-") {
            std::fs::remove_dir_all(e.path()).map_err(io_err(&e.path()))?;
        }
    }
    Ok(())
}

fn write_index(
    out: &Path,
    grid: &str,
    grid_runs: Vec<String>,
    shards: Vec<String>,
    records: &[RunRecord],
) -> Result<(), Error> {
    let manifest = Manifest {
        format: SWEEP_FORMAT.into(),
        version: SWEEP_VERSION,
        ridematch_version: env!("CARGO_PKG_VERSION").into(),
        backend: ridematch_solvers::lp::ilp_backend().into(),
        grid: grid.into(),
        grid_runs,
        shards,
        finished: records.iter().map(|r| r.spec.id.clone()).collect(),
    };
    write_atomic(&out.join("results.csv"), &result_rows(records)?)?;
    write_atomic(&out.join(RUN_TIMES_FILE), &run_time_rows(records)?)?;
    write_atomic(&out.join("sweep.json"), &pretty(&manifest)?)
}

/// Combines the sweep folders `dirs` (shards of one grid) into `out`: every finished run copied, then
/// `results.csv` and `sweep.json`. Everything is checked before anything is written, and `out` is
/// written as one set.
///
/// # Errors
/// No folder given; a folder without `sweep.json`; folders of different grids, versions or backends; a
/// damaged shard ([`check_shard`]: one error per shard, naming it and its runs); one run finished in two
/// folders with different specs; a run file that cannot be read or is out of range.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<RunRecord>, Error> {
    let mut first: Option<Manifest> = None;
    let mut damaged = Vec::new();
    let mut records: BTreeMap<String, (PathBuf, RunRecord)> = BTreeMap::new();
    for dir in dirs {
        let path = dir.join("sweep.json");
        let m: Manifest = crate::io::read_json(&path)?;
        match &first {
            None => {
                check_compatible(&path, &m, &m.grid, &m.grid_runs)?;
                first = Some(m.clone());
            }
            Some(f) => check_compatible(&path, &m, &f.grid, &f.grid_runs)?,
        }
        if let Err(e) = check_shard(dir, &m) {
            damaged.push(e);
            continue;
        }
        for rec in load_records(dir)? {
            let run_dir = dir.join(RUNS_DIR).join(&rec.spec.id);
            if let Some((other, old)) = records.get(&rec.spec.id) {
                if old.spec != rec.spec {
                    return Err(Error::invalid(
                        run_dir.display().to_string(),
                        format!("run '{}' differs from the one in {}", rec.spec.id, other.display()),
                    ));
                }
                continue;
            }
            records.insert(rec.spec.id.clone(), (run_dir, rec));
        }
    }
    let Some(m) = first else { return Err(Error::invalid("merge", "no folder given")) };
    Error::from_problems(damaged)?;
    let list: Vec<RunRecord> = records.values().map(|(_, r)| r.clone()).collect();
    write_dir(out, |staging| {
        for (id, (src, _)) in &records {
            let dst = staging.join(RUNS_DIR).join(id);
            std::fs::create_dir_all(&dst).map_err(io_err(&dst))?;
            for e in std::fs::read_dir(src).map_err(io_err(src))?.filter_map(Result::ok) {
                let to = dst.join(e.file_name());
                std::fs::copy(e.path(), &to).map_err(io_err(&to))?;
            }
        }
        write_index(staging, &m.grid, m.grid_runs.clone(), vec!["merged".into()], &list)
    })?;
    Ok(list)
}

/// Most run ids a message lists; the rest are counted.
const MAX_LISTED_RUNS: usize = 10;

/// `a, b, c` (at most [`MAX_LISTED_RUNS`], then `and N more`).
fn id_list(ids: &[&str]) -> String {
    let mut text = ids.iter().take(MAX_LISTED_RUNS).copied().collect::<Vec<_>>().join(", ");
    if ids.len() > MAX_LISTED_RUNS {
        text.push_str(&format!(" and {} more", ids.len() - MAX_LISTED_RUNS));
    }
    text
}

/// Checks that the sweep folder `dir` (manifest `m`) holds every run its shards ran, each finished, of
/// its grid and of this build: the runs of each shard `I/N` in `m.shards` (every N-th of `m.grid_runs`
/// from the I-th) and every run `m.finished` lists must have a folder `runs/ID/` with `run.json` and
/// `summary.json`, recording run `ID` made by this toolkit version and ILP backend; a run folder of a
/// run not in the grid is refused too.
///
/// # Errors
/// One [`Error::Invalid`] naming the folder and its shards, with each kind of damage and its runs
/// (`runs missing: …; unfinished (no run.json or summary.json): …; of another build: …`); a shard name
/// that is not `I/N` or `merged`; a run file that cannot be read.
pub fn check_shard(dir: &Path, m: &Manifest) -> Result<(), Error> {
    let shard_err = |msg: String| Error::invalid(format!("{} (shards {})", dir.display(), m.shards.join(", ")), msg);
    let mut expected: std::collections::BTreeSet<&str> = m.finished.iter().map(String::as_str).collect();
    for name in &m.shards {
        if name == "merged" {
            continue;
        }
        let shard = Shard::parse(name).map_err(|_| {
            Error::invalid("shards", format!("'{}' is not I/N or merged", crate::error::clip(name)))
                .in_file(dir.join("sweep.json"))
        })?;
        let ids: Vec<&str> = m.grid_runs.iter().map(String::as_str).collect();
        expected.extend(ids.iter().enumerate().filter(|(i, _)| i % shard.count == shard.index).map(|(_, id)| *id));
    }
    let runs = dir.join(RUNS_DIR);
    let (mut missing, mut unfinished, mut foreign, mut other_build) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &id in &expected {
        let run = runs.join(id);
        if !run.is_dir() {
            missing.push(id);
        } else if !run.join("run.json").is_file() || !run.join("summary.json").is_file() {
            unfinished.push(id);
        }
    }
    let present: Vec<String> = if runs.is_dir() {
        std::fs::read_dir(&runs)
            .map_err(io_err(&runs))?
            .filter_map(Result::ok)
            .filter(|e| e.path().is_dir())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect()
    } else {
        Vec::new()
    };
    let in_grid: std::collections::BTreeSet<&str> = m.grid_runs.iter().map(String::as_str).collect();
    let mut present: Vec<&str> = present.iter().map(String::as_str).collect();
    present.sort_unstable();
    for &name in &present {
        if !in_grid.contains(name) {
            foreign.push(name);
            continue;
        }
        let Some(rec) = read_record(&runs.join(name))? else { continue };
        if rec.spec.id != name || !in_grid.contains(rec.spec.id.as_str()) {
            foreign.push(name);
        } else if rec.summary.ridematch_version != env!("CARGO_PKG_VERSION")
            || rec.summary.backend != ridematch_solvers::lp::ilp_backend()
        {
            other_build.push(name);
        }
    }
    let mut parts = Vec::new();
    if !missing.is_empty() {
        parts.push(format!("{} of its {} runs missing: {}", missing.len(), expected.len(), id_list(&missing)));
    }
    if !unfinished.is_empty() {
        parts.push(format!("unfinished (no run.json or summary.json): {}", id_list(&unfinished)));
    }
    if !foreign.is_empty() {
        parts.push(format!("not runs of grid '{}': {}", crate::error::clip(&m.grid), id_list(&foreign)));
    }
    if !other_build.is_empty() {
        parts.push(format!(
            "made by another build than ridematch {} ({}): {}",
            env!("CARGO_PKG_VERSION"),
            ridematch_solvers::lp::ilp_backend(),
            id_list(&other_build)
        ));
    }
    if parts.is_empty() {
        return Ok(());
    }
    let hint = if missing.is_empty() && unfinished.is_empty() {
        ""
    } else {
        " (sweeping the shard again into this folder runs what is missing)"
    };
    Err(shard_err(format!("a damaged shard: {}{hint}", parts.join("; "))))
}
