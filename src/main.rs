//! The `ridematch` command line: parse, call the library, write files.
//!
//! Exit codes: 0 success; 1 `check` found violations; 2 bad input (a file, field or option, or a file
//! that cannot be read or written); 3 a solver failed to run; 4 an internal error (a bug caught by a
//! check, e.g. a matcher's infeasible plan).

use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};
use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::io::{load_instance, load_solution, write_atomic, write_dir, write_json};
use ridematch::matching::{self, Algorithm, Settings};
use ridematch::network::{NetSpec, TravelTimes};
use ridematch::routing::Holding;
use ridematch::short_number;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "ridematch", version, about = "Dynamic many-to-one ride matching: GMOMatch, baselines, exact optima")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate instances.
    #[command(subcommand)]
    Generate(Generate),
    /// Solve a batch instance and write the verified solution.
    Solve(SolveArgs),
    /// Re-verify a solution against its instance; exit 0 when it holds, 1 with the violations otherwise.
    Check {
        /// The instance file.
        #[arg(long)]
        instance: PathBuf,
        /// The solution file.
        #[arg(long)]
        solution: PathBuf,
        /// Verify under the reassignable rule (Alonso-Mora): assigned, not yet picked-up requests may
        /// move between vehicles, each served exactly once. Default: assigned requests stay with their
        /// vehicles.
        #[arg(long)]
        reassignable: bool,
    },
    /// Linear assignment on a file (maximum cardinality, then minimum cost).
    Assign {
        /// The file.
        file: PathBuf,
        /// The file format.
        #[arg(long, value_enum, default_value_t = AssignFormat::OrlibDense)]
        format: AssignFormat,
    },
    /// Maximum-weight matching in a general graph on an edge list (`n m`, then `u v w`, 0-based).
    Match {
        /// The file.
        file: PathBuf,
        /// Maximum cardinality first, then maximum weight.
        #[arg(long)]
        max_cardinality: bool,
    },
    /// The optimality-gap study: every heuristic against the proven batch optimum on generated instance
    /// families (LP bound beyond the exact range); tables, figures and summary.json in --out.
    Gap(GapArgs),
    /// LP relaxation / total-unimodularity study on generated Step-1 instances (paper Lemma 1; docs/tu-study.md): writes
    /// DIR/summary.json and DIR/report.md.
    Tu(TuArgs),
    /// Run a rolling-horizon simulation of a scenario file: summary.json, updates.csv, requests.csv,
    /// vehicles.csv (and events.jsonl with --events) in --out, or the summary on stdout.
    Simulate(SimulateArgs),
    /// Replay a simulation's saved events.jsonl (refusing a log that contradicts itself, naming the line
    /// and the rule), then recompute its summary and tables from it.
    Analyze {
        /// The run's folder (holding events.jsonl).
        dir: PathBuf,
        /// Write summary.json and the tables here (default: print the summary).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Reproduce a paper's experiments: `reproduce paper` runs Fig. 10 and Table 3 of Meshkani & Farooq
    /// (resumable), then writes tables, figures and a claim-by-claim report into --out.
    #[command(subcommand)]
    Reproduce(Reproduce),
    /// Run a grid of scenarios × algorithms × option sets × seeds in parallel, resumable, optionally one
    /// shard of it: DIR/runs/ID/ per run, DIR/results.csv, DIR/sweep.json.
    Sweep {
        /// The grid file (TOML).
        #[arg(long)]
        grid: PathBuf,
        /// Run only shard I of N (every N-th run, from the I-th): for job arrays.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Parallel runs.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// The sweep folder (finished runs in it are skipped).
        #[arg(long)]
        out: PathBuf,
    },
    /// Combine sweep folders (shards of one grid) into one.
    Merge {
        /// The sweep folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Reports over a sweep folder's finished runs.
    #[command(subcommand)]
    Report(Report),
    /// Describe a network: nodes, links, zones, reachability, demand.
    Network {
        /// NET: downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE.
        #[arg(long, default_value = "downtown")]
        network: String,
        /// Also write every link as CSV `from,to,length_m,free_flow_s` (0-based node indices, the
        /// network as the simulator sees it): for peer tools.
        #[arg(long, value_name = "FILE")]
        links_csv: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum Report {
    /// Fleet-size curves: per setting (scenarios named SETTING-fleetN), per algorithm, every indicator's
    /// mean and 95 % CI over seeds against fleet size; tables, figures and README.md in --out.
    Fleet {
        /// The sweep folder.
        dir: PathBuf,
        /// The report's folder (default: the sweep folder).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum Reproduce {
    /// Meshkani & Farooq: Fig. 10 (fleets 210-290) and every Table 3 row, GMOMatch against Simonetto,
    /// with Alonso-Mora and the GMOMatch options at fleets 210 and 290.
    Paper(PaperArgs),
}

#[derive(clap::Args)]
struct PaperArgs {
    /// A smoke test of the pipeline, not findings: one seed, fewer points, demand and fleet scaled by
    /// 1/4 (a few seconds); its report and verdicts are labelled as a smoke test's.
    #[arg(long)]
    quick: bool,
    /// Run on another network (trips and fleet scaled to the paper's load per node).
    #[arg(long, default_value = "downtown")]
    network: String,
    /// Seeds per point.
    #[arg(long, default_value_t = 5)]
    seeds: usize,
    /// Parallel runs.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Output folder (the finished runs are kept in it: an interrupted reproduction resumes).
    #[arg(long, default_value = "reports/paper")]
    out: PathBuf,
    /// The gap study's aggregates, for the batch optimality gap beside each dynamic service rate.
    #[arg(long, default_value = "reports/gap/aggregates.csv")]
    gap: PathBuf,
}

#[derive(clap::Args)]
struct SimulateArgs {
    /// The scenario file (TOML).
    #[arg(long)]
    scenario: PathBuf,
    /// The matcher (overrides matcher.algo).
    #[arg(long, value_parser = algo_parser())]
    algo: Option<Algorithm>,
    /// Sets a scenario key, KEY=VALUE (repeatable; dotted keys such as traffic.mode=off or
    /// demand.shared_share=0.2, checked like the file; a bare key that is no scenario key is a matcher
    /// option, matcher.options.KEY).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The seed (overrides seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder (default: print summary.json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the event log events.jsonl (into --out).
    #[arg(long, requires = "out")]
    events: bool,
    /// Write every update's batch and checked solution into this folder.
    #[arg(long, value_name = "DIR")]
    dump_batches: Option<PathBuf>,
}

#[derive(clap::Args)]
struct GapArgs {
    /// Output directory.
    #[arg(long, default_value = "reports/gap")]
    out: PathBuf,
    /// Instances per family.
    #[arg(long, default_value_t = 5)]
    instances: usize,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Work limit of the exact solver and the LP bound: columns per instance (1 to 10^7).
    #[arg(long, allow_negative_numbers = true, default_value_t = 200_000)]
    max_columns: i64,
    /// Work limit of the exact solver: exhaustive-search nodes per instance (1 to 10^12).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1_000_000_000)]
    max_route_nodes: i64,
    /// Penalty per unserved request in the weighted objective, seconds.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1800)]
    penalty: i64,
    /// A small study (sizes 2x4 and 3x6, one LP-bound family, one variation) for smoke tests.
    #[arg(long)]
    quick: bool,
}

/// `assign --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AssignFormat {
    /// n, then n×n costs, row-major.
    OrlibDense,
    /// n, then `i j c` triples, 1-based; absent pairs are forbidden.
    OrlibSparse,
}

/// `--algo`: the library's [`Algorithm`] list, each name with its description.
fn algo_parser() -> impl clap::builder::TypedValueParser<Value = Algorithm> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(Algorithm::ALL.map(|a| PossibleValue::new(a.name()).help(a.describe())))
        .try_map(|name| name.parse::<Algorithm>())
}

/// `generate batch --demand`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Demand {
    /// TNTP trips where present, gravity on downtown, else uniform.
    Auto,
    /// Origins and destinations uniform over the nodes.
    Uniform,
    /// The network's OD matrix (TNTP trips).
    Od,
    /// A gravity model.
    Gravity,
    /// First/last-mile trips to and from 4 stations.
    Hotspots,
}

#[derive(Subcommand)]
enum Generate {
    /// One batch (update time) with a pool of requests and a fleet.
    Batch(BatchArgs),
}

#[derive(Args)]
struct BatchArgs {
    /// Fleet size.
    #[arg(long, allow_negative_numbers = true)]
    vehicles: usize,
    /// Pool size (open requests).
    #[arg(long, allow_negative_numbers = true)]
    requests: usize,
    /// Seats per vehicle.
    #[arg(long, allow_negative_numbers = true, default_value_t = 4)]
    capacity: u32,
    /// Share of vehicles en route, carrying onboard and assigned passengers.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    enroute: f64,
    /// Flexibility f in minutes (q_r = e_r + f, l_r = e_r + H_r + f).
    #[arg(long, allow_negative_numbers = true, default_value_t = 5.0)]
    flexibility_min: f64,
    /// NET: downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE.
    #[arg(long, default_value = "downtown")]
    network: String,
    /// Demand model.
    #[arg(long, value_enum, default_value_t = Demand::Auto)]
    demand: Demand,
    /// RNG seed.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Output file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct TuArgs {
    /// Number of generated instances.
    #[arg(long, allow_negative_numbers = true, default_value_t = 200)]
    count: usize,
    /// RNG seed of the instance parameters and batches.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Output folder (created if missing).
    #[arg(long, default_value = "reports/tu")]
    out: PathBuf,
    /// NET: downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE.
    #[arg(long, default_value = "downtown")]
    network: String,
}

#[derive(Args)]
struct SolveArgs {
    /// The instance file.
    #[arg(long)]
    instance: PathBuf,
    /// The algorithm.
    #[arg(long, value_parser = algo_parser())]
    algo: Algorithm,
    /// Algorithm settings, `key=value` (repeatable), e.g. `--set cost=marginal`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Output file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            ExitCode::from(exit_code(&e))
        }
    }
}

/// 2, 3 or 4 by the kind of the library error in the chain ([`ridematch::ErrorKind::exit_code`]); 2 for
/// the command line's own checks of its options.
fn exit_code(e: &anyhow::Error) -> u8 {
    e.chain()
        .find_map(|c| c.downcast_ref::<ridematch::Error>())
        .map_or(ridematch::ErrorKind::BadInput, ridematch::Error::kind)
        .exit_code()
}

/// Most problems `check` prints; the rest are counted.
const MAX_PRINTED_PROBLEMS: usize = ridematch::MAX_SHOWN_PROBLEMS;

/// The error and its causes, joined by `: `, leaving out a cause whose text the message already holds
/// (the library's errors print their source themselves).
fn error_chain(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !msg.contains(&cause) {
            msg.push_str(": ");
            msg.push_str(&cause);
        }
    }
    msg
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Generate(Generate::Batch(a)) => generate(a),
        Command::Solve(a) => solve(a),
        Command::Check { instance, solution, reassignable } => {
            let inst = load_instance(&instance)?;
            let sol = load_solution(&solution)?;
            let holding = if reassignable { Holding::Reassignable } else { Holding::Own };
            let report = check_solution(&inst, &sol, holding);
            if report.ok() {
                say(&format!(
                    "ok: {} vehicles, {} of {} pool requests served, total route duration {} s",
                    inst.vehicles().len(),
                    report.served.len(),
                    inst.pool().len(),
                    report.total_route_duration_s
                ))?;
                Ok(ExitCode::SUCCESS)
            } else {
                let n = report.problems.len();
                eprintln!("{}: {n} violation(s)", solution.display());
                for p in report.problems.iter().take(MAX_PRINTED_PROBLEMS) {
                    eprintln!("  - {p}");
                }
                if n > MAX_PRINTED_PROBLEMS {
                    eprintln!("  ... and {} more (the first {MAX_PRINTED_PROBLEMS} shown)", n - MAX_PRINTED_PROBLEMS);
                }
                Ok(ExitCode::from(1))
            }
        }
        Command::Tu(a) => tu(a),
        Command::Assign { file, format } => assign(&file, format),
        Command::Match { file, max_cardinality } => match_file(&file, max_cardinality),
        Command::Gap(a) => gap(a),
        Command::Simulate(a) => simulate(a),
        Command::Reproduce(Reproduce::Paper(a)) => reproduce_paper(a),
        Command::Sweep { grid, shard, jobs, out } => sweep(&grid, shard.as_deref(), jobs, &out),
        Command::Report(Report::Fleet { dir, out }) => report_fleet(&dir, out.as_deref()),
        Command::Merge { dirs, out } => {
            let records = ridematch::report::sweep::merge(&dirs, &out)?;
            say(&format!("merged {} runs from {} folders into {}", records.len(), dirs.len(), out.display()))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Analyze { dir, out } => {
            let events = ridematch::report::sim::read_events(&dir.join(ridematch::report::sim::EVENTS_FILE))?;
            match out {
                Some(out) => {
                    ridematch::report::sim::write_run(&out, &events, false)?;
                    Ok(ExitCode::SUCCESS)
                }
                None => emit(None, &ridematch::sim::tables(&events)?.summary),
            }
        }
        Command::Network { network, links_csv } => {
            let loaded = NetSpec::parse(&network)?.load()?;
            let net = &loaded.network;
            // The whole network is checked (its oracle built) before anything is written. A TNTP
            // network's error names its net file already; any other names the network given.
            let progress = LateProgress::new("sources");
            let tt = loaded
                .oracle_with(ridematch::network::OracleKind::Auto, Some(&|d, n| progress.at(d, n)))
                .map_err(|e| match &loaded.net_file {
                    Some(_) => e,
                    None => ridematch::Error::invalid(format!("--network {network}"), e.to_string()),
                })?;
            let unreachable = tt.unreachable_pairs_with(Some(&|d, n| progress.at(d, n)));
            progress.finish();
            if let Some(path) = &links_csv {
                write_atomic(path, &ridematch::io::links_csv(net)?)?;
            }
            let zones = net.nodes().filter(|(_, n)| !n.through).count();
            let bounds = net.bounds();
            let json = serde_json::json!({
                "network": network,
                "nodes": net.node_count(),
                "links": net.link_count(),
                "zones": zones,
                "oracle": format!("{:?}", tt.kind()).to_lowercase(),
                "unreachable_pairs": unreachable,
                "od_cells": loaded.od.as_ref().map(|m| m.cells.len()),
                "od_total_trips": loaded.od.as_ref().map(|m| m.total()),
                "extent": bounds.map(|(a, b, c, d)| [c - a, d - b]),
                "free_flow_speed_kmh": ridematch::network::free_flow_speeds(net)
                    .map(|(links, median, aggregate)| serde_json::json!({
                        "links": links, "median": median, "aggregate": aggregate,
                    })),
            });
            say(&serde_json::to_string_pretty(&json)?)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn simulate(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    use ridematch::report::sim::{write_run, BatchDump};
    use ridematch::sim::{scenario_matcher, simulate, Observer, Scenario, ScenarioFile};
    let mut file = ScenarioFile::load(&a.scenario)?;
    if let Some(algo) = a.algo {
        file.matcher.algo = algo.name().into();
    }
    if let Some(seed) = a.seed {
        file.seed = seed;
    }
    let scenario = Scenario::from_file(&a.scenario, file, &a.set)?;
    let matcher = scenario_matcher(&scenario).map_err(|e| e.in_file(&a.scenario))?;
    let network = scenario.load_network().map_err(|e| e.in_file(&a.scenario))?;

    struct Watch {
        dump: Option<BatchDump>,
        bar: ridematch::report::progress::Progress,
        start: Option<i64>,
    }
    impl Observer for Watch {
        fn batch(
            &mut self,
            k: usize,
            inst: &ridematch::model::Instance,
            sol: &ridematch::model::Solution,
        ) -> Result<(), ridematch::Error> {
            self.dump.as_mut().map_or(Ok(()), |d| d.batch(k, inst, sol))
        }
        fn progress(&mut self, now_s: i64, last_reveal_s: i64) {
            let start = *self.start.get_or_insert(now_s);
            self.bar.set_length((last_reveal_s - start).max(1) as u64);
            self.bar.set_position((now_s - start).max(0) as u64);
        }
    }
    let bar =
        progress_bar(1, "{elapsed_precise} [{bar:40}] {pos}/{len} simulated s (to the last request)", "simulated s");
    let mut watch = Watch { dump: a.dump_batches.as_ref().map(|_| BatchDump::default()), bar, start: None };
    // Bad input found while the run starts (explicit nodes out of range, no OD demand) is the scenario's.
    let events = simulate(&scenario, &network, matcher.as_ref(), &mut watch).map_err(|e| match e.kind() {
        ridematch::ErrorKind::BadInput => e.in_file(&a.scenario),
        _ => e,
    })?;
    watch.bar.finish();
    if let (Some(dir), Some(dump)) = (&a.dump_batches, &watch.dump) {
        dump.write(dir)?;
    }
    match &a.out {
        Some(out) => {
            write_run(out, &events, a.events)?;
            Ok(ExitCode::SUCCESS)
        }
        None => emit(None, &ridematch::sim::tables(&events)?.summary),
    }
}

fn reproduce_paper(a: PaperArgs) -> anyhow::Result<ExitCode> {
    use ridematch::study::paper::{runs, PaperConfig};
    use ridematch::study::sweep::Shard;
    if !(1..=100).contains(&a.seeds) {
        return Err(ridematch::Error::invalid("--seeds", format!("{} is outside 1..=100", a.seeds)).into());
    }
    check_jobs(a.jobs)?;
    let network = if a.network == "downtown" {
        None
    } else {
        let loaded = NetSpec::parse(&a.network)
            .and_then(|n| n.load())
            .map_err(|e| ridematch::Error::invalid("--network", e.to_string()))?;
        Some((a.network.clone(), loaded.network.node_count(), loaded.od.is_some()))
    };
    let cfg = PaperConfig { seeds: a.seeds, quick: a.quick, network };
    let (grid, runs) = runs(&cfg)?;
    // Every input is read before the first run.
    let gap = if a.gap.is_file() { Some(ridematch::report::paper::read_gap_reference(&a.gap)?) } else { None };
    let bar = progress_bar(runs.len() as u64, "{elapsed_precise} [{bar:40}] {pos}/{len} runs (eta {eta})", "runs");
    let started = Instant::now();
    let outcome = ridematch::report::sweep::run_sweep(&grid.name, &runs, Shard::ALL, a.jobs, &a.out, &|_| bar.inc(1))?;
    bar.finish();
    let (report, files) = write_dir(&a.out, |staging| {
        let opts = ridematch::report::paper::PaperReportOptions { gap: gap.as_ref(), smoke_test: a.quick };
        ridematch::report::paper::write_paper_report(&outcome.records, &opts, staging)
    })?;
    let mut verdicts: Vec<String> =
        report.claims.iter().map(|c| format!("  {:<24} {}", c.verdict.as_str(), c.statement)).collect();
    verdicts.extend(
        report
            .timing_claims
            .iter()
            .map(|c| format!("  {:<24} {} (wall-clock: timing.md)", c.verdict.as_str(), c.statement)),
    );
    if a.quick {
        verdicts.insert(0, "smoke-test verdicts (one seed, scaled down): not findings".into());
    }
    say(&format!(
        "{} runs ({} now, {} already finished) in {:.0} s; the report ({} files) in {}\n{}",
        runs.len(),
        outcome.ran,
        outcome.skipped,
        started.elapsed().as_secs_f64(),
        files.len(),
        a.out.display(),
        verdicts.join("\n")
    ))?;
    Ok(ExitCode::SUCCESS)
}

fn sweep(
    grid_file: &std::path::Path,
    shard: Option<&str>,
    jobs: usize,
    out: &std::path::Path,
) -> anyhow::Result<ExitCode> {
    use ridematch::study::sweep::{Grid, Shard};
    check_jobs(jobs)?;
    let shard = shard.map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
    let text =
        std::fs::read_to_string(grid_file).map_err(|source| ridematch::Error::Io { path: grid_file.into(), source })?;
    let grid = Grid::parse(grid_file, &text)?;
    let base = grid_file.parent().unwrap_or(std::path::Path::new("."));
    let runs = grid.expand(|f| ridematch::sim::Scenario::load(&base.join(f))).map_err(|e| e.in_file(grid_file))?;
    let mine = shard.select(&runs).len();
    let bar = progress_bar(mine as u64, "{elapsed_precise} [{bar:40}] {pos}/{len} runs (eta {eta})", "runs");
    let outcome = ridematch::report::sweep::run_sweep(&grid.name, &runs, shard, jobs, out, &|_| bar.inc(1))?;
    bar.finish();
    say(&format!(
        "shard {}/{}: {} runs ({} run now, {} already finished); {} finished runs in {}",
        shard.index,
        shard.count,
        mine,
        outcome.ran,
        outcome.skipped,
        outcome.records.len(),
        out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

fn report_fleet(dir: &std::path::Path, out: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    use ridematch::report::fleet::{check_out, read_sweep, write_fleet_report};
    let started = Instant::now();
    let records = read_sweep(dir)?;
    let out = out.unwrap_or(dir);
    check_out(out)?;
    let (report, files) = write_dir(out, |staging| write_fleet_report(&records, staging))?;
    if let Some(n) = &report.figure_note {
        eprintln!("warning: figures not drawn: {n}");
    }
    let settings: Vec<String> = report
        .settings
        .iter()
        .map(|s| format!("  {}: {} curves, fleets {:?}", s.name, s.curves.len(), s.fleets))
        .collect();
    say(&format!(
        "{} runs in {} settings; {} files in {} ({:.1} s)\n{}",
        records.len(),
        report.settings.len(),
        files.len(),
        out.display(),
        started.elapsed().as_secs_f64(),
        settings.join("\n")
    ))?;
    Ok(ExitCode::SUCCESS)
}

fn gap(a: GapArgs) -> anyhow::Result<ExitCode> {
    use ridematch::study::gap::{default_families, run_with, GapConfig};
    if a.instances == 0 {
        anyhow::bail!("--instances: must be at least 1");
    }
    if !(1..=ridematch::matching::MAX_COLUMNS as i64).contains(&a.max_columns) {
        anyhow::bail!("--max-columns: must be from 1 to {}", ridematch::matching::MAX_COLUMNS);
    }
    let max_nodes = ridematch::matching::exact::MAX_ROUTE_NODES;
    if !(1..=max_nodes as i64).contains(&a.max_route_nodes) {
        anyhow::bail!("--max-route-nodes: must be from 1 to {max_nodes}");
    }
    if a.penalty < 0 {
        anyhow::bail!("--penalty: must not be negative");
    }
    let mut cfg = GapConfig {
        instances: a.instances,
        seed: a.seed,
        max_columns: a.max_columns as usize,
        max_route_nodes: a.max_route_nodes as u64,
        penalty_s: a.penalty,
        ..GapConfig::default()
    };
    if a.quick {
        let keep = ["size 2x4", "size 3x6", "size 30x90 (LP bound)", "hotspot demand"];
        cfg.families = default_families().into_iter().filter(|f| keep.contains(&f.name.as_str())).collect();
    }
    // A progress bar on a terminal, lines every few seconds otherwise (the study reports to a callback).
    let total = (cfg.families.len() * cfg.instances) as u64;
    let bar = progress_bar(total, "{bar:40} {pos}/{len} instances, {elapsed} {msg}", "instances");
    let study = run_with(&cfg, &mut |p| {
        bar.set_message(p.family);
        bar.set_position(p.done as u64);
    });
    bar.finish();
    let study = study?;
    let (note, files) = write_dir(&a.out, |dir| ridematch::report::gap::write(dir, &study).map(|(_, note)| note))?;
    if let Some(n) = &note {
        eprintln!("warning: figures not drawn: {n}");
    }
    let json = serde_json::json!({
        "out": a.out,
        "instances": study.records.len(),
        "families": cfg.families.len(),
        "algorithms": cfg.algorithms.len(),
        "files": files,
    });
    say(&serde_json::to_string_pretty(&json)?)?;
    Ok(ExitCode::SUCCESS)
}

/// The free-flow oracle of NET and an OD sampler for the demand model `demand` (see `--demand`).
fn network_and_demand(network: &str, demand: Demand) -> anyhow::Result<(Arc<TravelTimes>, OdSampler)> {
    let spec = NetSpec::parse(network)?;
    let loaded = spec.load()?;
    let oracle = Arc::new(loaded.oracle()?);
    let model = match (demand, &spec, loaded.od) {
        (Demand::Auto | Demand::Od, _, Some(od)) => DemandModel::Od(od),
        (Demand::Od, _, None) => anyhow::bail!("--demand od: network '{network}' has no OD matrix"),
        (Demand::Auto, NetSpec::Downtown, None) | (Demand::Gravity, _, _) => DemandModel::Gravity(Gravity::default()),
        (Demand::Auto, _, None) | (Demand::Uniform, _, _) => DemandModel::Uniform,
        (Demand::Hotspots, _, _) => DemandModel::Hotspots(ridematch::generate::DEFAULT_HOTSPOTS),
    };
    let sampler = OdSampler::new(&loaded.network, &oracle, &model)?;
    Ok((oracle, sampler))
}

/// Runs the TU study and writes DIR/summary.json (deterministic, plus a separate `timing` field) and
/// DIR/report.md, as a set ([`write_dir`]).
fn tu(a: TuArgs) -> anyhow::Result<ExitCode> {
    use ridematch::study::{tu, tu_report};
    if a.count == 0 {
        anyhow::bail!("--count: must be at least 1");
    }
    let start = Instant::now();
    let (oracle, sampler) = network_and_demand(&a.network, Demand::Auto)?;
    let cfg = tu::TuConfig { count: a.count, seed: a.seed, network: a.network.clone(), ..tu::TuConfig::default() };
    // A progress bar on a terminal, lines otherwise; the study reports through the callback, no I/O.
    let bar = progress_bar(a.count as u64, "tu {bar:40} {pos}/{len} instances, {elapsed} (eta {eta})", "instances");
    let summary = tu::tu_study(&cfg, &oracle, &sampler, &mut |done, _| bar.set_position(done as u64))?;
    bar.finish();
    let runtime_s = start.elapsed().as_secs_f64();
    let mut json = serde_json::to_value(&summary)?;
    // Every count also at the top level (`lemma1_holds`, `lp_equals_exact`, …), as docs/tu-study.md documents them.
    if let (Some(top), Some(counts)) = (json.as_object().cloned(), json["counts"].as_object().cloned()) {
        for (k, v) in counts {
            if !top.contains_key(&k) {
                json[k.as_str()] = v;
            }
        }
    }
    json["timing"] = serde_json::json!({ "total_s": runtime_s });
    let report = tu_report::markdown(&summary, Some(runtime_s));
    write_dir(&a.out, |dir| {
        write_json(&dir.join("summary.json"), &json)?;
        write_atomic(&dir.join("report.md"), report.as_bytes())
    })?;
    let c = &summary.counts;
    say(&format!(
        "{} instances in {runtime_s:.1} s: Lemma 1 {}, LP = exact {}, integral after tie-break {}, \
         certified after rounding {}, fractional without {}; trip LP fractional {} of {}; vehicle-graph LP \
         fractional {} of {} -> {}",
        c.instances,
        c.lemma1_holds,
        c.lp_equals_exact,
        c.integral_after_tiebreak,
        c.certified_after_rounding,
        c.fractional_without_tiebreak,
        c.trip_lp_fractional,
        c.trip_lp_checked,
        c.vehicle_lp_fractional,
        c.vehicle_graphs,
        a.out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

fn generate(a: BatchArgs) -> anyhow::Result<ExitCode> {
    if !(0.0..=1.0).contains(&a.enroute) {
        anyhow::bail!("--enroute: {} must be a fraction in [0, 1]", short_number(a.enroute));
    }
    let flexibility_s =
        ridematch::model::round_to_i64(a.flexibility_min * 60.0).filter(|&s| s >= 0).with_context(|| {
            format!("--flexibility-min: {} is not a non-negative number of minutes", short_number(a.flexibility_min))
        })?;
    let (oracle, sampler) = network_and_demand(&a.network, a.demand)?;
    let cfg = BatchConfig {
        vehicles: a.vehicles,
        requests: a.requests,
        capacity: a.capacity,
        enroute: a.enroute,
        flexibility_s,
        seed: a.seed,
        ..BatchConfig::default()
    };
    let inst = generate_batch(&a.network, &oracle, &sampler, &cfg)?;
    emit(a.out.as_deref(), inst.file())
}

fn solve(a: SolveArgs) -> anyhow::Result<ExitCode> {
    let settings = Settings::parse(&a.settings)?;
    let matcher = a.algo.matcher(&settings)?;
    let inst = load_instance(&a.instance)?;
    let sol = matching::solve(matcher.as_ref(), &inst)?;
    emit(a.out.as_deref(), &sol)
}

/// `{"cost", "assignment": [[row, col], ...], "cardinality", "solve_seconds"}`; the time covers the solve
/// alone, not the parsing.
fn assign(file: &std::path::Path, format: AssignFormat) -> anyhow::Result<ExitCode> {
    use ridematch_solvers::{assignment, io};
    let named = |e| solver_error(file, e);
    let (a, secs) = match format {
        AssignFormat::OrlibDense => {
            let d = io::read_orlib_dense(file).map_err(named)?;
            let t = Instant::now();
            let a = assignment::solve_dense(d.n, d.n, &d.costs).map_err(named)?;
            (a, t.elapsed().as_secs_f64())
        }
        AssignFormat::OrlibSparse => {
            let c = io::read_orlib_sparse(file).map_err(named)?;
            let t = Instant::now();
            let a = assignment::solve_sparse(&c);
            (a, t.elapsed().as_secs_f64())
        }
    };
    let json = serde_json::json!({
        "cost": a.total_cost,
        "cardinality": a.cardinality,
        "assignment": a.pairs(),
        "solve_seconds": secs,
    });
    say(&json.to_string())?;
    Ok(ExitCode::SUCCESS)
}

/// `{"weight", "pairs": [[u, v], ...], "cardinality", "solve_seconds"}`; the time covers the solve alone.
fn match_file(file: &std::path::Path, max_cardinality: bool) -> anyhow::Result<ExitCode> {
    use ridematch_solvers::{io, matching};
    let g = io::read_edge_list(file).map_err(|e| solver_error(file, e))?;
    let objective =
        if max_cardinality { matching::Objective::MaxCardinalityThenWeight } else { matching::Objective::MaxWeight };
    let t = Instant::now();
    let m = matching::max_weight_matching(&g, objective);
    let secs = t.elapsed().as_secs_f64();
    let json = serde_json::json!({
        "weight": m.weight,
        "cardinality": m.cardinality,
        "pairs": m.pairs(),
        "solve_seconds": secs,
    });
    say(&json.to_string())?;
    Ok(ExitCode::SUCCESS)
}

/// A solvers-crate error on `file` as a library error of the right kind: a backend that failed is a
/// solver failure, a violated certificate an internal error, everything else (parse errors, sizes,
/// costs out of range) bad input.
fn solver_error(file: &std::path::Path, e: ridematch_solvers::SolverError) -> ridematch::Error {
    use ridematch_solvers::SolverError as S;
    let at = file.display().to_string();
    match e {
        S::Parse { line, message } => ridematch::Error::Parse { path: file.into(), line, msg: message },
        S::Backend(_) => ridematch::Error::solver(at, e),
        S::CertificateViolated(_) => ridematch::Error::internal(at, e.to_string()),
        other => ridematch::Error::invalid(at, other.to_string()),
    }
}

/// A progress display of `len` steps of `unit` on standard error: a bar drawn with `template` on a
/// terminal, a line every few seconds with an estimate of the time left otherwise (a log, CI).
fn progress_bar(len: u64, template: &str, unit: &str) -> ridematch::report::progress::Progress {
    ridematch::report::progress::Progress::stderr(len, template, unit)
}

/// A progress bar on stderr that appears only once its work has run for [`LATE_PROGRESS_AFTER`]
/// (quick steps stay silent); fed from worker threads with `(done, total)`.
struct LateProgress {
    started: Instant,
    unit: &'static str,
    bar: std::sync::OnceLock<ridematch::report::progress::Progress>,
}

/// How long a step runs before [`LateProgress`] shows it.
const LATE_PROGRESS_AFTER: std::time::Duration = std::time::Duration::from_secs(2);

impl LateProgress {
    fn new(unit: &'static str) -> Self {
        LateProgress { started: Instant::now(), unit, bar: std::sync::OnceLock::new() }
    }

    fn at(&self, done: usize, total: usize) {
        if self.bar.get().is_none() && self.started.elapsed() < LATE_PROGRESS_AFTER {
            return;
        }
        let bar = self.bar.get_or_init(|| {
            let template = format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {} (eta {{eta}})", self.unit);
            progress_bar(total as u64, &template, self.unit)
        });
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    }

    fn finish(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish();
        }
    }
}

/// `--jobs` is 1 to 256 parallel runs.
fn check_jobs(jobs: usize) -> Result<(), ridematch::Error> {
    if (1..=256).contains(&jobs) {
        Ok(())
    } else {
        Err(ridematch::Error::invalid("--jobs", format!("{jobs} is outside 1..=256")))
    }
}

/// Writes `text` and a line end to standard output. A closed pipe (`ridematch ... | head`) ends the
/// output quietly instead of panicking; any other write error is reported.
fn say(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("standard output"),
        _ => Ok(()),
    }
}

fn emit<T: serde::Serialize>(out: Option<&std::path::Path>, value: &T) -> anyhow::Result<ExitCode> {
    match out {
        Some(path) => write_json(path, value)?,
        None => say(&serde_json::to_string_pretty(value)?)?,
    }
    Ok(ExitCode::SUCCESS)
}
