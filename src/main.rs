//! The `ridematch` command line: parse, call the library, write files.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::io::{load_instance, load_solution, write_atomic, write_json};
use ridematch::matching::{self, Settings};
use ridematch::network::{NetSpec, TravelTimes};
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
    },
    /// Linear assignment on a file (maximum cardinality, then minimum cost).
    Assign {
        /// The file.
        file: PathBuf,
        /// orlib-dense (n, then n×n costs) or orlib-sparse (n, then `i j c` triples, 1-based).
        #[arg(long, default_value = "orlib-dense")]
        format: String,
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
    /// LP relaxation / total-unimodularity study on generated Step-1 instances (SPEC §5): writes
    /// DIR/summary.json and DIR/report.md.
    Tu(TuArgs),
    /// Describe a network: nodes, links, zones, reachability, demand.
    Network {
        /// NET: downtown, grid:ROWSxCOLS or tntp:DIR.
        #[arg(long, default_value = "downtown")]
        network: String,
    },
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
    /// NET: downtown, grid:ROWSxCOLS or tntp:DIR.
    #[arg(long, default_value = "downtown")]
    network: String,
    /// Demand: auto (TNTP trips where present, gravity on downtown, else uniform), uniform, od, gravity,
    /// hotspots (first/last-mile trips to and from 4 stations).
    #[arg(long, default_value = "auto")]
    demand: String,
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
    /// NET: downtown, grid:ROWSxCOLS or tntp:DIR.
    #[arg(long, default_value = "downtown")]
    network: String,
}

#[derive(Args)]
struct SolveArgs {
    /// The instance file.
    #[arg(long)]
    instance: PathBuf,
    /// The algorithm: gmomatch, simonetto, alonso-mora, exact, or status-quo (every vehicle keeps its plan;
    /// serves no pool request).
    #[arg(long)]
    algo: String,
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
            ExitCode::from(2)
        }
    }
}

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
        Command::Check { instance, solution } => {
            let inst = load_instance(&instance)?;
            let sol = load_solution(&solution)?;
            let report = check_solution(&inst, &sol);
            if report.ok() {
                println!(
                    "ok: {} vehicles, {} of {} pool requests served, total route duration {} s",
                    inst.vehicles().len(),
                    report.served.len(),
                    inst.pool().len(),
                    report.total_route_duration_s
                );
                Ok(ExitCode::SUCCESS)
            } else {
                eprintln!("{}: {} violation(s)", solution.display(), report.problems.len());
                for p in &report.problems {
                    eprintln!("  - {p}");
                }
                Ok(ExitCode::from(1))
            }
        }
        Command::Tu(a) => tu(a),
        Command::Assign { file, format } => assign(&file, &format),
        Command::Match { file, max_cardinality } => match_file(&file, max_cardinality),
        Command::Gap(a) => gap(a),
        Command::Network { network } => {
            let loaded = NetSpec::parse(&network)?.load()?;
            let net = &loaded.network;
            let tt = TravelTimes::free_flow(net)?;
            let zones = net.nodes().filter(|(_, n)| !n.through).count();
            let bounds = net.bounds();
            let json = serde_json::json!({
                "network": network,
                "nodes": net.node_count(),
                "links": net.link_count(),
                "zones": zones,
                "unreachable_pairs": tt.unreachable_pairs(),
                "od_cells": loaded.od.as_ref().map(|m| m.cells.len()),
                "od_total_trips": loaded.od.as_ref().map(|m| m.total()),
                "extent": bounds.map(|(a, b, c, d)| [c - a, d - b]),
            });
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn gap(a: GapArgs) -> anyhow::Result<ExitCode> {
    use ridematch::study::gap::{default_families, run_with, GapConfig};
    use std::io::IsTerminal;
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
    // A progress bar on a terminal, nothing otherwise (the study itself only reports to a callback).
    let bar = if std::io::stderr().is_terminal() {
        let total = (cfg.families.len() * cfg.instances) as u64;
        let bar = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} instances, {elapsed} {msg}") {
            bar.set_style(style);
        }
        Some(bar)
    } else {
        None
    };
    let study = run_with(&cfg, &mut |p| {
        if let Some(b) = &bar {
            b.set_position(p.done as u64);
            b.set_message(p.family.to_string());
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let study = study?;
    let (files, note) = ridematch::report::gap::write(&a.out, &study)?;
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
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(ExitCode::SUCCESS)
}

/// The free-flow oracle of NET and an OD sampler for the demand model `demand` (see `--demand`).
fn network_and_demand(network: &str, demand: &str) -> anyhow::Result<(Arc<TravelTimes>, OdSampler)> {
    let spec = NetSpec::parse(network)?;
    let loaded = spec.load()?;
    let oracle = Arc::new(TravelTimes::free_flow(&loaded.network)?);
    let model = match (demand, &spec, loaded.od) {
        ("auto", _, Some(od)) | ("od", _, Some(od)) => DemandModel::Od(od),
        ("od", _, None) => anyhow::bail!("--demand od: network '{network}' has no OD matrix"),
        ("auto", NetSpec::Downtown, None) | ("gravity", _, _) => DemandModel::Gravity(Gravity::default()),
        ("auto", _, None) | ("uniform", _, _) => DemandModel::Uniform,
        ("hotspots", _, _) => DemandModel::Hotspots(ridematch::generate::DEFAULT_HOTSPOTS),
        (other, _, _) => anyhow::bail!("--demand: unknown model '{other}' (auto, uniform, od, gravity, hotspots)"),
    };
    let sampler = OdSampler::new(&loaded.network, &oracle, &model)?;
    Ok((oracle, sampler))
}

/// Runs the TU study and writes DIR/summary.json (deterministic, plus a separate `timing` field) and
/// DIR/report.md, each atomically.
fn tu(a: TuArgs) -> anyhow::Result<ExitCode> {
    use ridematch::study::{tu, tu_report};
    if a.count == 0 {
        anyhow::bail!("--count: must be at least 1");
    }
    let start = Instant::now();
    let (oracle, sampler) = network_and_demand(&a.network, "auto")?;
    let cfg = tu::TuConfig { count: a.count, seed: a.seed, network: a.network.clone(), ..tu::TuConfig::default() };
    let summary = tu::tu_study(&cfg, &oracle, &sampler)?;
    let runtime_s = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out).with_context(|| format!("--out: cannot create {}", a.out.display()))?;
    let mut json = serde_json::to_value(&summary)?;
    // Every count also at the top level (`lemma1_holds`, `lp_equals_exact`, …), as SPEC §5's readers expect.
    if let (Some(top), Some(counts)) = (json.as_object().cloned(), json["counts"].as_object().cloned()) {
        for (k, v) in counts {
            if !top.contains_key(&k) {
                json[k.as_str()] = v;
            }
        }
    }
    json["timing"] = serde_json::json!({ "total_s": runtime_s });
    write_json(&a.out.join("summary.json"), &json)?;
    write_atomic(&a.out.join("report.md"), tu_report::markdown(&summary, Some(runtime_s)).as_bytes())?;
    let c = &summary.counts;
    println!(
        "{} instances in {runtime_s:.1} s: Lemma 1 {}, LP = exact {}, integral after tie-break {}, \
         fractional without {}; trip LP fractional {} of {}; vehicle-graph LP fractional {} of {} -> {}",
        c.instances,
        c.lemma1_holds,
        c.lp_equals_exact,
        c.integral_after_tiebreak,
        c.fractional_without_tiebreak,
        c.trip_lp_fractional,
        c.trip_lp_checked,
        c.vehicle_lp_fractional,
        c.vehicle_graphs,
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn generate(a: BatchArgs) -> anyhow::Result<ExitCode> {
    let (oracle, sampler) = network_and_demand(&a.network, &a.demand)?;
    let flexibility_s = ridematch::model::round_to_i64(a.flexibility_min * 60.0)
        .filter(|&s| s >= 0)
        .with_context(|| format!("--flexibility-min: {} is not a non-negative number of minutes", a.flexibility_min))?;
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
    let matcher = matching::by_name(&a.algo, &settings)?;
    let inst = load_instance(&a.instance)?;
    let sol = matching::solve(matcher.as_ref(), &inst)?;
    emit(a.out.as_deref(), &sol)
}

/// `{"cost", "assignment": [[row, col], ...], "cardinality", "solve_seconds"}`; the time covers the solve
/// alone, not the parsing.
fn assign(file: &std::path::Path, format: &str) -> anyhow::Result<ExitCode> {
    use ridematch_solvers::{assignment, io};
    let named = |e: ridematch_solvers::SolverError| anyhow::anyhow!("{}: {e}", file.display());
    let (a, secs) = match format {
        "orlib-dense" => {
            let d = io::read_orlib_dense(file).map_err(named)?;
            let t = Instant::now();
            let a = assignment::solve_dense(d.n, d.n, &d.costs).map_err(named)?;
            (a, t.elapsed().as_secs_f64())
        }
        "orlib-sparse" => {
            let c = io::read_orlib_sparse(file).map_err(named)?;
            let t = Instant::now();
            let a = assignment::solve_sparse(&c);
            (a, t.elapsed().as_secs_f64())
        }
        other => anyhow::bail!("--format: unknown format '{other}' (orlib-dense, orlib-sparse)"),
    };
    let json = serde_json::json!({
        "cost": a.total_cost,
        "cardinality": a.cardinality,
        "assignment": a.pairs(),
        "solve_seconds": secs,
    });
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}

/// `{"weight", "pairs": [[u, v], ...], "cardinality", "solve_seconds"}`; the time covers the solve alone.
fn match_file(file: &std::path::Path, max_cardinality: bool) -> anyhow::Result<ExitCode> {
    use ridematch_solvers::{io, matching};
    let g = io::read_edge_list(file).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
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
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}

fn emit<T: serde::Serialize>(out: Option<&std::path::Path>, value: &T) -> anyhow::Result<ExitCode> {
    match out {
        Some(path) => write_json(path, value)?,
        None => println!("{}", serde_json::to_string_pretty(value)?),
    }
    Ok(ExitCode::SUCCESS)
}
