//! The optimality-gap study: generated instance families, every heuristic against the proven batch
//! optimum (Formulation A) of each functional (route duration and drive time), and beyond the exact
//! range against the LP-relaxation bound of the set-packing model. Deterministic: the exact solver runs
//! under work limits only (columns and exhaustive-search nodes), never a wall-clock limit, and every
//! reference a limit cut says so. Free of I/O: [`run_with`] returns the records and their aggregates
//! and reports progress to a callback; rendering is `report::gap`. [`run_with_matchers`] adds matchers
//! supplied through the library (a researcher's own [`Matcher`]) to the built-in algorithms: each runs
//! on the same instances against the same references, and its plans go through the same independent
//! checker.

use super::stats::Summary;
use crate::generate::{generate_batch, BatchConfig, DemandModel, OdSampler, DEFAULT_HOTSPOTS};
use crate::matching::exact::{
    enumerate_columns_with, open_requests, set_packing, ColumnLimits, Cut, ExactConfig, ExactStatus, Objective,
};
use crate::matching::{by_name, solve, Matcher, Phases, Settings};
use crate::model::{Instance, Seconds, Solution, Stop, Termination};
use crate::network::{downtown, TravelTimes};
use crate::routing::{check_plan, Holding};
use crate::Error;
use ridematch_solvers::lp::{ilp_backend, LpStatus};
use ridematch_solvers::set_packing as sp;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// Where requests come from in a family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Demand {
    /// Origins and destinations uniform over the network.
    Uniform,
    /// First/last-mile trips to and from hotspots (clustered).
    Hotspots,
}

/// One instance family: a generator setting, instantiated once per seed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Family {
    /// Its name in tables and figures, e.g. `size 6x12`.
    pub name: String,
    /// The factor this family varies (`size`, `capacity`, `flexibility`, `demand`, `fleet`).
    pub factor: String,
    /// Fleet size.
    pub vehicles: usize,
    /// Pool size.
    pub requests: usize,
    /// Seats per vehicle.
    pub capacity: u32,
    /// Flexibility `f` in seconds.
    pub flexibility_s: Seconds,
    /// Demand model.
    pub demand: Demand,
    /// Share of vehicles en route (with onboard and assigned passengers).
    pub enroute: f64,
    /// Whether the exact optimum is attempted (else only the LP bound).
    pub exact: bool,
    /// Whether the committed-reassignable optimum is attempted too (else its LP bound): off where it
    /// is known not to finish in reasonable time, since the study has no wall-clock limit.
    pub exact_reassignable: bool,
}

/// One algorithm of the study: its label, `ridematch solve` arguments, and the functional it optimises.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Algorithm {
    /// Its label in tables and figures.
    pub label: String,
    /// `--algo`.
    pub algo: String,
    /// `--set` items.
    pub set: Vec<String>,
    /// The functional its own objective minimises, in words.
    pub optimises: String,
}

/// A matcher supplied through the library API (not by `--algo` name), compared next to the built-in
/// algorithms of a [`GapConfig`] by [`run_with_matchers`]. The study calls it with
/// [`Budget::unlimited()`](crate::matching::Budget::unlimited), as every deterministic run does.
#[derive(Clone, Copy)]
pub struct Contender<'a> {
    /// Its label in tables and figures: unique among the study's algorithms.
    pub label: &'a str,
    /// The functional its own objective minimises, in words (the report's "optimises" column).
    pub optimises: &'a str,
    /// The matcher.
    pub matcher: &'a dyn Matcher,
}

/// What a finished study records of a [`Contender`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ContenderInfo {
    /// Its label.
    pub label: String,
    /// [`Matcher::name`].
    pub matcher: String,
    /// The functional it minimises, in words.
    pub optimises: String,
}

/// The algorithms compared.
pub fn default_algorithms() -> Vec<Algorithm> {
    let a = |label: &str, algo: &str, set: &[&str], optimises: &str| Algorithm {
        label: label.to_string(),
        algo: algo.to_string(),
        set: set.iter().map(|s| s.to_string()).collect(),
        optimises: optimises.to_string(),
    };
    vec![
        a("gmomatch", "gmomatch", &[], "route duration (cost=total)"),
        a("gmomatch cost=marginal", "gmomatch", &["cost=marginal"], "route duration increase (cost=marginal)"),
        a("gmomatch merge_weight=savings", "gmomatch", &["merge_weight=savings"], "route duration (cost=total)"),
        a("simonetto preset=paper", "simonetto", &["preset=paper"], "route duration (paper preset)"),
        a("simonetto", "simonetto", &[], "passenger delay"),
        // Work limits instead of wall-clock ones (2,000 trips per vehicle, 50,000 branch-and-bound nodes,
        // at most 300 trips per backend ILP), so that the study is deterministic; the records say when a
        // limit cut.
        a("alonso-mora", "alonso-mora", &["preset=deterministic", "rebalancing=off"], "passenger delay (default cost)"),
    ]
}

/// The default families: a size sweep at capacity 4, f = 5 min, uniform demand and half the fleet
/// en route (exact up to 20 × 60, the committed-reassignable optimum up to 10 × 30, LP bound beyond:
/// 30 × 90 already takes microlp over a minute), and one-factor variations at 6 × 12.
pub fn default_families() -> Vec<Family> {
    let base = |name: String, factor: &str, vehicles, requests| Family {
        name,
        factor: factor.into(),
        vehicles,
        requests,
        capacity: 4,
        flexibility_s: 300,
        demand: Demand::Uniform,
        enroute: 0.5,
        exact: true,
        exact_reassignable: true,
    };
    let mut out: Vec<Family> = [(2, 4), (3, 6), (4, 8), (6, 12), (8, 20), (10, 30)]
        .into_iter()
        .map(|(v, r)| base(format!("size {v}x{r}"), "size", v, r))
        .collect();
    // The committed-reassignable optimum at 20 × 60 takes microlp from 21 s to minutes per instance:
    // its LP bound instead.
    out.push(Family { exact_reassignable: false, ..base("size 20x60".into(), "size", 20, 60) });
    for (v, r) in [(30, 90), (40, 120)] {
        out.push(Family {
            exact: false,
            exact_reassignable: false,
            ..base(format!("size {v}x{r} (LP bound)"), "size", v, r)
        });
    }
    for cap in [2, 6, 10] {
        out.push(Family { capacity: cap, ..base(format!("capacity {cap}"), "capacity", 6, 12) });
    }
    for f in [120, 600] {
        out.push(Family { flexibility_s: f, ..base(format!("flexibility {} min", f / 60), "flexibility", 6, 12) });
    }
    out.push(Family { demand: Demand::Hotspots, ..base("hotspot demand".into(), "demand", 6, 12) });
    out.push(Family { enroute: 0.0, ..base("idle fleet".into(), "fleet", 6, 12) });
    out
}

/// Settings of a study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapConfig {
    /// Instances per family.
    pub instances: usize,
    /// Base seed: instance `k` of family `j` uses seed `seed + 1000·j + k`.
    pub seed: u64,
    /// Work limit of the exact solver and the LP bound: columns per instance.
    pub max_columns: usize,
    /// Work limit of the exact solver and the LP bound: exhaustive-search nodes per instance.
    pub max_route_nodes: u64,
    /// Penalty per unserved request in the weighted objective `duration + penalty · unserved`, seconds.
    pub penalty_s: Seconds,
    /// The families.
    pub families: Vec<Family>,
    /// The algorithms: label, `--algo`, `--set` items.
    pub algorithms: Vec<Algorithm>,
}

impl Default for GapConfig {
    fn default() -> Self {
        GapConfig {
            instances: 5,
            seed: 1,
            max_columns: 200_000,
            max_route_nodes: 1_000_000_000,
            penalty_s: 1800,
            families: default_families(),
            algorithms: default_algorithms(),
        }
    }
}

/// The reference of one instance: the proven optimum of each functional, or an LP bound on served
/// requests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// `exact`, `lp bound`, or why there is none.
    pub kind: String,
    /// Pool requests served by the optimum (or the LP bound, rounded down).
    pub served: Option<usize>,
    /// Least total route duration at `served` (proven).
    pub duration_s: Option<Seconds>,
    /// Least total drive time at `served` (proven).
    pub drive_s: Option<Seconds>,
    /// Whether `served` is the proven optimum (MIP gap 0).
    pub proven: bool,
    /// What a work limit cut (the exact solve, or the LP bound's enumeration), if anything.
    pub cut: Option<Cut>,
    /// Columns enumerated.
    pub columns: usize,
    /// Wall-clock seconds (the only field that differs between runs).
    pub time_s: f64,
}

/// One algorithm on one instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// The algorithm's label.
    pub algorithm: String,
    /// Pool requests served.
    pub served: usize,
    /// Total drive time of the plans.
    pub drive_s: Seconds,
    /// Total route duration (waiting and dwell included).
    pub duration_s: Seconds,
    /// The independent checker's verdict.
    pub verified: bool,
    /// Matcher time (cost calculation and solution), seconds.
    pub time_s: f64,
    /// `(served* − served) / served*` (against the LP bound where there is no optimum).
    pub served_gap: Option<f64>,
    /// `(duration − duration*) / duration*` when served equals the optimum's.
    pub duration_gap: Option<f64>,
    /// `(drive − drive*) / drive*` when served equals the optimum's.
    pub drive_gap: Option<f64>,
    /// Relative gap of `duration + penalty · unserved`.
    pub weighted_gap: Option<f64>,
    /// Served and route duration equal to the proven optimum's.
    pub optimal: Option<bool>,
    /// How the algorithm's run ended (the solution's `termination`): complete, proven optimal, or cut
    /// by which limits.
    pub termination: Termination,
    /// A wall-clock limit cut the run (`termination`): its result may vary between runs.
    pub time_limited: bool,
}

/// One instance of the study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    /// Its family's name.
    pub family: String,
    /// Its seed.
    pub seed: u64,
    /// Pool size.
    pub requests: usize,
    /// The reference: assigned requests stay with their vehicles.
    pub reference: Reference,
    /// The reference of algorithms that may move assigned requests (Alonso-Mora): the
    /// committed-reassignable optimum or its LP bound; `None` when no request is assigned.
    pub reference_reassignable: Option<Reference>,
    /// Each algorithm's result.
    pub outcomes: Vec<Outcome>,
}

/// The aggregates of one algorithm over one family.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Aggregate {
    /// Family name.
    pub family: String,
    /// Algorithm label.
    pub algorithm: String,
    /// Instances with a reference.
    pub instances: usize,
    /// Served gap statistics.
    pub served_gap: Summary,
    /// Duration gap statistics (instances with equal served only).
    pub duration_gap: Summary,
    /// Drive gap statistics (instances with equal served only).
    pub drive_gap: Summary,
    /// Weighted objective gap statistics.
    pub weighted_gap: Summary,
    /// Share of instances solved optimally (proven optimum only).
    pub share_optimal: Option<f64>,
    /// Time statistics, seconds.
    pub time_s: Summary,
}

/// A finished study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapStudy {
    /// Its settings.
    pub config: GapConfig,
    /// The network.
    pub network: String,
    /// The ILP backend of the exact solver.
    pub backend: String,
    /// Every instance.
    pub records: Vec<Record>,
    /// Per family and algorithm.
    pub aggregates: Vec<Aggregate>,
    /// The matchers supplied through the library, after the config's algorithms (empty for the CLI).
    pub contenders: Vec<ContenderInfo>,
}

impl GapStudy {
    /// Every algorithm's label, in the order of the records' outcomes: the config's algorithms, then
    /// the contenders.
    pub fn labels(&self) -> Vec<&str> {
        let builtin = self.config.algorithms.iter().map(|a| a.label.as_str());
        builtin.chain(self.contenders.iter().map(|c| c.label.as_str())).collect()
    }
}

/// Progress of a running study: instances done out of the total, and the family being run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress<'a> {
    /// Instances finished.
    pub done: usize,
    /// Instances in all.
    pub total: usize,
    /// The family of the next instance (the last one when `done == total`).
    pub family: &'a str,
}

/// [`run_with`] without progress reports.
///
/// # Errors
/// As [`run_with`].
pub fn run(cfg: &GapConfig) -> Result<GapStudy, Error> {
    run_with(cfg, &mut |_| {})
}

/// [`run_with_matchers`] with the config's algorithms only: runs the study on the embedded `downtown`
/// network, calling `progress` before each instance and once at the end.
///
/// # Errors
/// As [`run_with_matchers`].
pub fn run_with(cfg: &GapConfig, progress: &mut dyn FnMut(Progress<'_>)) -> Result<GapStudy, Error> {
    run_with_matchers(cfg, &[], progress)
}

/// Runs the study with the config's algorithms and then `contenders` on every instance, calling
/// `progress` before each instance and once at the end.
///
/// ```no_run
/// use ridematch::matching::gmomatch::GmoMatch;
/// use ridematch::study::gap::{run_with_matchers, Contender, GapConfig};
///
/// let mine = GmoMatch::default(); // a researcher's own Matcher goes here
/// let cfg = GapConfig { algorithms: Vec::new(), ..GapConfig::default() };
/// let contender = Contender { label: "mine", optimises: "route duration", matcher: &mine };
/// let study = run_with_matchers(&cfg, &[contender], &mut |_| {}).unwrap();
/// assert_eq!(study.labels(), ["mine"]);
/// ```
///
/// # Errors
/// A label used twice (bad input, before any instance runs); a generator or matcher failure (a bug or
/// an unusable configuration), naming the family and seed; a matcher whose plans the independent
/// checker rejects is such a failure (an internal error naming it).
pub fn run_with_matchers(
    cfg: &GapConfig,
    contenders: &[Contender<'_>],
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<GapStudy, Error> {
    let builtin = cfg
        .algorithms
        .iter()
        .map(|a| Ok((a.label.as_str(), by_name(&a.algo, &Settings::parse(&a.set)?)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let matchers: Vec<(&str, &dyn Matcher)> = builtin
        .iter()
        .map(|(label, m)| (*label, m.as_ref()))
        .chain(contenders.iter().map(|c| (c.label, c.matcher)))
        .collect();
    for (k, (label, _)) in matchers.iter().enumerate() {
        if matchers[..k].iter().any(|(l, _)| l == label) {
            return Err(Error::invalid("gap study", format!("the label '{label}' names two algorithms")));
        }
    }
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net)?);
    let uniform = OdSampler::new(&net, &oracle, &DemandModel::Uniform)?;
    let hotspots = OdSampler::new(&net, &oracle, &DemandModel::Hotspots(DEFAULT_HOTSPOTS))?;
    let total = cfg.families.len() * cfg.instances;
    let mut records = Vec::new();
    for (j, fam) in cfg.families.iter().enumerate() {
        for k in 0..cfg.instances {
            progress(Progress { done: records.len(), total, family: &fam.name });
            let seed = cfg.seed + 1000 * j as u64 + k as u64;
            let where_ = |e: Error| e.within(format!("gap study, family '{}', seed {seed}", fam.name));
            let batch = BatchConfig {
                vehicles: fam.vehicles,
                requests: fam.requests,
                capacity: fam.capacity,
                enroute: fam.enroute,
                flexibility_s: fam.flexibility_s,
                seed,
                ..BatchConfig::default()
            };
            let sampler = match fam.demand {
                Demand::Uniform => &uniform,
                Demand::Hotspots => &hotspots,
            };
            let inst = generate_batch("downtown", &oracle, sampler, &batch).map_err(where_)?;
            let reference = reference_for(&inst, fam.exact, false, cfg).map_err(where_)?;
            let committed = inst.vehicles().iter().any(|v| !v.assigned.is_empty());
            let reference_reassignable = if committed {
                Some(reference_for(&inst, fam.exact_reassignable, true, cfg).map_err(where_)?)
            } else {
                None
            };
            let mut outcomes = Vec::new();
            for &(label, m) in &matchers {
                let sol = solve(m, &inst).map_err(where_)?;
                let r = match &reference_reassignable {
                    Some(r) if sol.assigned_reassignable => r,
                    _ => &reference,
                };
                outcomes.push(outcome(label, &inst, &sol, r, cfg.penalty_s));
            }
            records.push(Record {
                family: fam.name.clone(),
                seed,
                requests: fam.requests,
                reference,
                reference_reassignable,
                outcomes,
            });
        }
    }
    let last = cfg.families.last().map_or("", |f| f.name.as_str());
    progress(Progress { done: records.len(), total, family: last });
    let labels: Vec<&str> = matchers.iter().map(|(l, _)| *l).collect();
    let aggregates = aggregate(cfg, &labels, &records);
    let contenders = contenders
        .iter()
        .map(|c| ContenderInfo {
            label: c.label.into(),
            matcher: c.matcher.name().into(),
            optimises: c.optimises.into(),
        })
        .collect();
    Ok(GapStudy {
        config: cfg.clone(),
        network: "downtown".into(),
        backend: ilp_backend().into(),
        records,
        aggregates,
        contenders,
    })
}

/// Total drive time of a solution's plans, recomputed by the schedule checker.
pub fn drive_time(inst: &Instance, sol: &Solution) -> Seconds {
    let holding = if sol.assigned_reassignable { Holding::Reassignable } else { Holding::Own };
    sol.vehicles
        .iter()
        .map(|v| {
            let plan: Vec<Stop> = v.stops.iter().map(|s| Stop { request: s.request, kind: s.kind }).collect();
            check_plan(inst, v.id, &plan, holding).map_or(0, |s| s.drive_time)
        })
        .sum()
}

/// The proven optimum of both functionals (with `exact`; one enumeration, one first phase and a second
/// phase per functional), else the LP bound on served requests; with `reassignable`, of the
/// committed-reassignable variant. The LP bound is the relaxation of the exact solver's set-packing
/// problem ([`set_packing::packing`]). Work limits only: the result does not depend on the machine.
fn reference_for(inst: &Instance, exact: bool, reassignable: bool, cfg: &GapConfig) -> Result<Reference, Error> {
    let start = Instant::now();
    let mut cut = None;
    if exact {
        let config = ExactConfig {
            time_limit_s: None,
            max_columns: cfg.max_columns,
            max_route_nodes: Some(cfg.max_route_nodes),
            committed_reassignable: reassignable,
            ..ExactConfig::default()
        };
        let (solved, (columns, _)) = set_packing::solve(inst, &config, &Objective::ALL, &mut Phases::default());
        let holding = if reassignable { Holding::Reassignable } else { Holding::Own };
        let value = |o: Objective| {
            let s = &solved[o.index()];
            (s.status == ExactStatus::Optimal).then(|| crate::matching::exact::total(inst, &s.plans, holding, o))
        };
        if let Some(n) = solved[0].served_optimum {
            return Ok(Reference {
                kind: "exact".into(),
                served: Some(n),
                duration_s: value(Objective::Duration),
                drive_s: value(Objective::Drive),
                proven: true,
                cut: solved.iter().find_map(|s| s.cut.clone()),
                columns,
                time_s: start.elapsed().as_secs_f64(),
            });
        }
        cut = solved[0].cut.clone();
    }
    let note = if exact { "exact cut by a work limit, " } else { "" };
    let none = |kind: String, columns, cut| Reference {
        kind,
        served: None,
        duration_s: None,
        drive_s: None,
        proven: false,
        cut,
        columns,
        time_s: start.elapsed().as_secs_f64(),
    };
    let limits =
        ColumnLimits { max_columns: cfg.max_columns, max_route_nodes: Some(cfg.max_route_nodes), deadline: None };
    let e = enumerate_columns_with(inst, reassignable, &[Objective::Drive], &limits);
    if let Some(limit) = e.cut {
        let c = Cut::new(limit, crate::matching::exact::Stage::Enumeration);
        return Ok(none(format!("none: {note}LP bound's enumeration cut"), e.columns.len(), Some(c)));
    }
    let columns = e.columns;
    let open = open_requests(inst, reassignable);
    // The exact solver's problem with zero costs: the LP minimises the pool requests left unserved.
    let problem = set_packing::packing(inst, &columns, &open, None);
    let pool = problem.must.iter().filter(|&&m| !m).count();
    // A backend that cannot run or stops short leaves this instance without a reference (a status
    // in its record), never the study without its report.
    let lp = match sp::lp_relaxation(&problem, sp::Objective::Penalty(1), None) {
        Ok((lp, _)) => lp,
        Err(e) => return Ok(none(format!("none: {note}LP failed: {e}"), columns.len(), cut)),
    };
    if lp.status != LpStatus::Optimal {
        let status = match lp.status {
            LpStatus::Optimal => "optimal",
            LpStatus::Infeasible => "infeasible",
            LpStatus::Unbounded => "unbounded",
            LpStatus::TimeLimit => "time limit",
            LpStatus::NotConverged => "not converged",
        };
        return Ok(none(format!("none: {note}LP {status}"), columns.len(), cut));
    }
    Ok(Reference {
        kind: format!("{note}lp bound"),
        // The LP maximum, less a tolerance, rounded down: an upper bound on the served optimum.
        served: Some((pool as f64 - lp.objective + 1e-6).floor().max(0.0) as usize),
        duration_s: None,
        drive_s: None,
        proven: false,
        cut,
        columns: columns.len(),
        time_s: start.elapsed().as_secs_f64(),
    })
}

fn outcome(label: &str, inst: &Instance, sol: &Solution, r: &Reference, penalty: Seconds) -> Outcome {
    let served = sol.served_count;
    let drive = drive_time(inst, sol);
    let duration = sol.total_route_duration_s;
    let rel = |a: f64, b: f64| if b > 0.0 { (a - b) / b } else { 0.0 };
    let usable = r.proven || r.kind.ends_with("lp bound");
    let served_gap =
        r.served.filter(|_| usable).map(|s| if s > 0 { (s as f64 - served as f64) / s as f64 } else { 0.0 });
    let at_optimum = r.proven && r.served == Some(served);
    let gap_of = |best: Option<Seconds>, mine: Seconds| best.filter(|_| at_optimum).map(|b| rel(mine as f64, b as f64));
    let unserved = |n: usize| (inst.pool().len() - n.min(inst.pool().len())) as i64;
    let weighted = |n: usize, d: Seconds| (d + penalty * unserved(n)) as f64;
    let (weighted_gap, optimal) = match (r.served, r.duration_s) {
        (Some(s), Some(d)) if r.proven => {
            (Some(rel(weighted(served, duration), weighted(s, d))), Some(served == s && duration == d))
        }
        _ => (None, None),
    };
    Outcome {
        algorithm: label.into(),
        served,
        drive_s: drive,
        duration_s: duration,
        verified: sol.verified,
        time_s: sol.timing.cost_s + sol.timing.solution_s,
        served_gap,
        duration_gap: gap_of(r.duration_s, duration),
        drive_gap: gap_of(r.drive_s, drive),
        weighted_gap,
        optimal,
        termination: sol.termination.clone(),
        time_limited: sol.termination.is_wall_clock(),
    }
}

fn aggregate(cfg: &GapConfig, labels: &[&str], records: &[Record]) -> Vec<Aggregate> {
    let mut out = Vec::new();
    for fam in &cfg.families {
        for &label in labels {
            let rows: Vec<&Outcome> = records
                .iter()
                .filter(|r| r.family == fam.name)
                .flat_map(|r| r.outcomes.iter().filter(|o| o.algorithm == label))
                .collect();
            let take = |f: fn(&Outcome) -> Option<f64>| Summary::of(rows.iter().filter_map(|o| f(o)));
            let optimal: Vec<bool> = rows.iter().filter_map(|o| o.optimal).collect();
            out.push(Aggregate {
                family: fam.name.clone(),
                algorithm: label.to_string(),
                instances: rows.iter().filter(|o| o.served_gap.is_some()).count(),
                served_gap: take(|o| o.served_gap),
                duration_gap: take(|o| o.duration_gap),
                drive_gap: take(|o| o.drive_gap),
                weighted_gap: take(|o| o.weighted_gap),
                share_optimal: (!optimal.is_empty())
                    .then(|| optimal.iter().filter(|&&b| b).count() as f64 / optimal.len() as f64),
                time_s: take(|o| Some(o.time_s)),
            });
        }
    }
    out
}
