//! The LP-relaxation / total-unimodularity study (docs/tu-study.md; paper Lemma 1, Fig. 4, problem (5)).
//!
//! On generated batches, GMOMatch's Step-1 assignment problem (5) — built by the same code as Step 1 —
//! is checked for the Lemma-1 structure, brute-force total unimodularity (small matrices), LP = exact
//! optimum and integrality of the clarabel solution with and without the tie-breaking perturbation.
//! The contrast: the LP relaxations of the trip–vehicle set packing (Formulation A, docs/exact.md) and of the
//! degree-constrained matching on Step 2's vehicle graph, against their ILP optima.
//!
//! The lexicographic objective (most pairs, then least cost) maps to the LP as two phases, exactly as
//! Step 1 with `step1 = lp` solves it: phase 1 `max Σ x`; phase 2 `min Σ c x` with the row `Σ x = k`,
//! `k` phase 1's optimum. Phase 2 optimises over a face of the phase-1 polytope (`Σ x ≤ k` is valid
//! for it), so it is integral when that polytope is; the Hungarian solver's (cardinality, cost) is
//! compared with (phase 1, phase 2).

use crate::generate::{generate_batch, BatchConfig, OdSampler};
use crate::matching::exact::enumerate_columns;
use crate::matching::gmomatch::{apply_step1, match_vehicle_graph, vehicle_graph, GmoConfig, MergeWeight};
use crate::matching::lp_assignment::{lexicographic_lp, INTEGRALITY_TOL};
use crate::matching::step1::{self, AssignSolver, Fleet};
use crate::matching::Phases;
use crate::model::{Instance, RequestId, VehicleId};
use crate::network::TravelTimes;
use crate::routing::SearchStats;
use crate::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch_solvers::assignment::{solve_sparse, SparseCosts};
use ridematch_solvers::lp::{
    assignment_model, ilp_backend, set_packing_model, solve_ilp, solve_lp_clarabel, IlpOptions, IlpStatus, LinearModel,
    LpStatus, PackingColumn, Sense,
};
use ridematch_solvers::tu::{check_lemma1, integrality, total_unimodularity, RowKind, TuCheck, MAX_TU_DIM};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Relative tolerance for comparing LP and exact objectives (`|a − b| ≤ tol · max(1, |b|)`); clarabel's
/// own feasibility and gap tolerances are 1e-8.
pub const OBJECTIVE_TOL: f64 = 1e-6;

/// The clarabel version this crate is built against (its Cargo requirement; clarabel exposes no
/// version constant).
pub const LP_SOLVER: &str = "clarabel 0.11";

/// An inclusive range of sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Sizes {
    /// Smallest.
    pub min: usize,
    /// Largest.
    pub max: usize,
}

/// What the study runs on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuConfig {
    /// Number of generated instances.
    pub count: usize,
    /// Seed of the instance parameters and batch seeds.
    pub seed: u64,
    /// The network spec the oracle and sampler belong to (recorded, and written into the instances).
    pub network: String,
    /// Every `small_every`-th instance (ids 0, k, 2k, …) is small.
    pub small_every: usize,
    /// Fleet and pool sizes of small instances.
    pub small_vehicles: Sizes,
    /// Pool sizes of small instances.
    pub small_requests: Sizes,
    /// Fleet sizes of the others.
    pub vehicles: Sizes,
    /// Pool sizes of the others.
    pub requests: Sizes,
    /// Seat capacities, drawn uniformly.
    pub capacities: Vec<u32>,
    /// En-route shares, drawn uniformly.
    pub enroute: Vec<f64>,
    /// Flexibilities `f` in seconds (the paper's 5 and 10 min), drawn uniformly.
    pub flexibilities_s: Vec<i64>,
    /// Instances whose trip enumeration exceeds this many columns skip the trip contrast.
    pub max_trip_columns: usize,
}

impl Default for TuConfig {
    fn default() -> Self {
        TuConfig {
            count: 200,
            seed: 1,
            network: "downtown".into(),
            small_every: 4,
            small_vehicles: Sizes { min: 2, max: 4 },
            small_requests: Sizes { min: 2, max: 4 },
            vehicles: Sizes { min: 4, max: 24 },
            requests: Sizes { min: 4, max: 16 },
            capacities: vec![2, 3, 4],
            enroute: vec![0.0, 0.25, 0.5],
            flexibilities_s: vec![300, 600],
            max_trip_columns: 800,
        }
    }
}

impl TuConfig {
    fn validate(&self) -> Result<(), Error> {
        let mut p = Vec::new();
        if self.count == 0 {
            p.push(Error::invalid("--count", "must be at least 1"));
        }
        if self.small_every == 0 {
            p.push(Error::invalid("small_every", "must be at least 1"));
        }
        for (name, s) in [
            ("small_vehicles", self.small_vehicles),
            ("small_requests", self.small_requests),
            ("vehicles", self.vehicles),
            ("requests", self.requests),
        ] {
            if s.min == 0 || s.min > s.max {
                p.push(Error::invalid(name, format!("{}..={} is not a range of positive sizes", s.min, s.max)));
            }
        }
        if self.capacities.is_empty() || self.enroute.is_empty() || self.flexibilities_s.is_empty() {
            p.push(Error::invalid("capacities/enroute/flexibilities", "need at least one value each"));
        }
        Error::from_problems(p)
    }
}

/// Step 1's assignment problem (5) on one instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssignmentRecord {
    /// Rows of the constraint matrix (`|R| + |V|`).
    pub rows: usize,
    /// Columns (feasible links).
    pub links: usize,
    /// Lemma-1 violations of the matrix the LP solves (0: the structure holds).
    pub lemma1_violations: usize,
    /// Brute-force TU of that matrix, when it is small (`None`: not checked).
    pub totally_unimodular: Option<bool>,
    /// Brute-force TU of phase 2's matrix (with the row `Σ x = k`), when small.
    pub phase2_totally_unimodular: Option<bool>,
    /// The exact optimum (Hungarian): cardinality and total cost.
    pub exact_cardinality: usize,
    /// Its total cost `Σ c_rv` (s).
    pub exact_cost: i64,
    /// Phase 1's LP optimum `max Σ x`.
    pub lp_cardinality: f64,
    /// Phase 2's LP optimum `min Σ c x` at `Σ x = k` (no perturbation).
    pub lp_cost: f64,
    /// LP (cardinality, cost) equal the exact ones within the tolerances.
    pub lp_equals_exact: bool,
    /// Distance to the nearest integer of the worst phase-1 value (clarabel, no perturbation).
    pub phase1_max_deviation: f64,
    /// The same for phase 2 without the perturbation.
    pub phase2_max_deviation: f64,
    /// The same for phase 2 with the tie-breaking perturbation.
    pub tiebreak_max_deviation: f64,
    /// The perturbed phase 2 is integral and its assignment, at the true costs, is an exact optimum.
    pub integral_after_tiebreak: bool,
    /// Rounding the perturbed phase 2 to the nearest integers gives an exact optimum (also when the
    /// point misses the integrality tolerance by the solver's accuracy).
    pub tiebreak_rounds_to_exact: bool,
    /// The rounded perturbed phase 2 is certified by [`certify_assignment`]: 0/1, feasible, and
    /// lexicographically optimal by integral assignment duals of equal objective (independent of the
    /// Hungarian solver and of clarabel's accuracy).
    pub certified_after_rounding: bool,
}

/// An LP relaxation against its ILP optimum, both lexicographic: phase 1 maximises `Σ value · y`,
/// phase 2 minimises `Σ cost · y` at the ILP's phase-1 optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PackingRecord {
    /// Columns (trips, or vehicle-graph links).
    pub columns: usize,
    /// The ILP's phase-1 optimum (requests served, or matched pairs).
    pub ilp_value: f64,
    /// The LP's phase-1 optimum.
    pub lp_value: f64,
    /// The ILP's phase-2 optimum (total drive time, or total `c_vv'`).
    pub ilp_cost: f64,
    /// The LP's phase-2 optimum at the ILP's phase-1 value.
    pub lp_cost: f64,
    /// The LP's phase-1 bound is strictly better than the ILP's.
    pub gap_value: bool,
    /// Phase 1 ties and the LP's phase-2 bound is strictly better.
    pub gap_cost: bool,
    /// Some LP optimum of the lexicographic problem is strictly better than every integral solution:
    /// the relaxation is fractional (`gap_value || gap_cost`), whatever point the solver returns.
    pub fractional: bool,
    /// Distance to the nearest integer of the worst value of the LP point clarabel returned (phase 1
    /// when it has a gap, else phase 2); can be positive without a gap, at the centre of a face.
    pub point_max_deviation: f64,
}

/// The trip–vehicle set packing on one instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum TripContrast {
    /// LP and ILP compared.
    Compared(PackingRecord),
    /// Not compared: the reason (too many columns, or the backend failed or stopped short).
    Skipped(String),
}

/// The matching LP on the first Step-2 vehicle graph of one instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleGraphRecord {
    /// Vehicles with a link.
    pub nodes: usize,
    /// LP against ILP (`None`: the graph has no link).
    pub packing: Option<PackingRecord>,
    /// Blossom (Step 2's matcher) cardinality and total cost, as an independent check of the ILP.
    pub blossom: Option<(usize, i64)>,
}

/// One generated instance and what was measured on it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InstanceRecord {
    /// Its index in the study.
    pub id: usize,
    /// Small (for the brute-force TU check).
    pub small: bool,
    /// Generator parameters.
    pub vehicles: usize,
    /// Pool size.
    pub requests: usize,
    /// Seats per vehicle.
    pub capacity: u32,
    /// En-route share.
    pub enroute: f64,
    /// Flexibility `f` (s).
    pub flexibility_s: i64,
    /// The batch's seed.
    pub batch_seed: u64,
    /// Step 1's problem (5).
    pub assignment: AssignmentRecord,
    /// The trip–vehicle set packing.
    pub trips: TripContrast,
    /// The matching LP on the vehicle graph.
    pub vehicle_graph: VehicleGraphRecord,
}

/// A constructed cycle: the matching LP against the maximum matching.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleRecord {
    /// Vertices of the cycle `C_n` (unit costs).
    pub n: usize,
    /// The comparison.
    pub packing: PackingRecord,
}

/// Counts over the study.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Instances.
    pub instances: usize,
    /// Of which small.
    pub small_instances: usize,
    /// Lemma-1 structure holds.
    pub lemma1_holds: usize,
    /// Matrices small enough for the brute-force TU check (≤ [`MAX_TU_DIM`] rows and columns).
    pub tu_checked: usize,
    /// Of which TU.
    pub tu_holds: usize,
    /// Phase-2 matrices (with `Σ x = k`) checked.
    pub phase2_tu_checked: usize,
    /// Of which TU.
    pub phase2_tu_holds: usize,
    /// LP optimum = exact assignment optimum.
    pub lp_equals_exact: usize,
    /// Integral (and exact) after the tie-break.
    pub integral_after_tiebreak: usize,
    /// Rounding the perturbed phase 2 gives an exact optimum.
    pub tiebreak_rounds_to_exact: usize,
    /// The rounded perturbed phase 2 is certified optimal by integral duals ([`certify_assignment`]).
    pub certified_after_rounding: usize,
    /// Phase 2 fractional without the tie-break (interior point at the centre of a face).
    pub fractional_without_tiebreak: usize,
    /// Phase 1 fractional (it is never perturbed).
    pub phase1_fractional: usize,
    /// Trip LPs compared.
    pub trip_lp_checked: usize,
    /// Trip LP fractional: a strict integrality gap.
    pub trip_lp_fractional: usize,
    /// Of which in requests served.
    pub trip_lp_gap_served: usize,
    /// Of which in drive time.
    pub trip_lp_gap_drive: usize,
    /// Trip LP point fractional (gap or face centre).
    pub trip_lp_point_fractional: usize,
    /// Trip contrast skipped.
    pub trip_lp_skipped: usize,
    /// Vehicle graphs with at least one link.
    pub vehicle_graphs: usize,
    /// Matching LP fractional: a strict gap.
    pub vehicle_lp_fractional: usize,
    /// Of which in cardinality.
    pub vehicle_lp_gap_cardinality: usize,
    /// Matching ILP = blossom (cardinality and cost).
    pub vehicle_ilp_equals_blossom: usize,
    /// Constructed cycles with a fractional matching LP.
    pub odd_cycles_fractional: usize,
}

/// The study's result. Deterministic: timings stay out of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuSummary {
    /// Instances (also in `counts`; kept at the top for readers of the JSON).
    pub instances: usize,
    /// The configuration.
    pub parameters: TuConfig,
    /// What "small" means.
    pub small_definition: String,
    /// Solvers: LP, ILP backend, versions.
    pub solvers: BTreeMap<String, String>,
    /// Integrality tolerance.
    pub integrality_tol: f64,
    /// Objective tolerance (relative).
    pub objective_tol: f64,
    /// The counts.
    pub counts: Counts,
    /// Constructed cycles C3, C4, C5, C6.
    pub cycles: Vec<CycleRecord>,
    /// One record per instance.
    pub records: Vec<InstanceRecord>,
}

/// Runs the study on batches generated on the network behind `oracle` and `sampler`.
///
/// Complexity: per instance, a Step-1 link pricing, a few clarabel LPs, two exact ILPs over the trips
/// (exponential worst case, bounded by `max_trip_columns`) and, on small matrices, the brute-force TU
/// check (at most C(24, 12) determinants).
///
/// # Errors
/// An invalid config, or a solver that could not run.
pub fn tu_study(
    cfg: &TuConfig,
    oracle: &Arc<TravelTimes>,
    sampler: &OdSampler,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TuSummary, Error> {
    cfg.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut records = Vec::with_capacity(cfg.count);
    for id in 0..cfg.count {
        let drawn = draw(cfg, &mut rng, id);
        records.push(study_instance(cfg, oracle, sampler, drawn)?);
        progress(id + 1, cfg.count);
    }
    let cycles = [3, 4, 5, 6].into_iter().map(cycle_record).collect::<Result<Vec<_>, _>>()?;
    let counts = count(&records, &cycles);
    let mut solvers = BTreeMap::new();
    solvers.insert("lp".into(), LP_SOLVER.into());
    solvers.insert("ilp_backend".into(), ilp_backend().into());
    solvers.insert("assignment".into(), "ridematch-solvers shortest augmenting path (Hungarian)".into());
    solvers.insert("matching".into(), "ridematch-solvers Edmonds blossom".into());
    solvers.insert("ridematch_solvers".into(), ridematch_solvers::VERSION.into());
    solvers.insert("ridematch".into(), env!("CARGO_PKG_VERSION").into());
    Ok(TuSummary {
        instances: records.len(),
        parameters: cfg.clone(),
        small_definition: format!(
            "brute-force TU runs on every constraint matrix with at most {MAX_TU_DIM} rows and {MAX_TU_DIM} \
             columns (rows |R| + |V|, columns = feasible links); every {}-th instance is generated small \
             ({}..={} vehicles, {}..={} requests) so that most of these qualify",
            cfg.small_every,
            cfg.small_vehicles.min,
            cfg.small_vehicles.max,
            cfg.small_requests.min,
            cfg.small_requests.max
        ),
        solvers,
        integrality_tol: INTEGRALITY_TOL,
        objective_tol: OBJECTIVE_TOL,
        counts,
        cycles,
        records,
    })
}

/// The generator parameters of instance `id`, drawn from the study's stream.
#[derive(Clone)]
struct Drawn {
    id: usize,
    small: bool,
    batch: BatchConfig,
}

fn draw(cfg: &TuConfig, rng: &mut ChaCha8Rng, id: usize) -> Drawn {
    let small = id.is_multiple_of(cfg.small_every);
    let (vs, rs) = if small { (cfg.small_vehicles, cfg.small_requests) } else { (cfg.vehicles, cfg.requests) };
    let vehicles = rng.gen_range(vs.min..=vs.max);
    let requests = rng.gen_range(rs.min..=rs.max);
    let capacity = cfg.capacities[rng.gen_range(0..cfg.capacities.len())];
    let enroute = cfg.enroute[rng.gen_range(0..cfg.enroute.len())];
    let flexibility_s = cfg.flexibilities_s[rng.gen_range(0..cfg.flexibilities_s.len())];
    let seed: u64 = rng.gen();
    let batch = BatchConfig { vehicles, requests, capacity, enroute, flexibility_s, seed, ..BatchConfig::default() };
    Drawn { id, small, batch }
}

/// The record of instance `id` of the study `cfg` alone (the same as `tu_study`'s record `id`; only the
/// parameters of the instances before it are drawn).
///
/// # Errors
/// An invalid config or id, or a solver that could not run.
pub fn tu_instance(
    cfg: &TuConfig,
    oracle: &Arc<TravelTimes>,
    sampler: &OdSampler,
    id: usize,
) -> Result<InstanceRecord, Error> {
    cfg.validate()?;
    if id >= cfg.count {
        return Err(Error::invalid("id", format!("{id} is not below --count {}", cfg.count)));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let drawn = (0..=id).map(|i| draw(cfg, &mut rng, i)).last().expect("id 0 at least");
    study_instance(cfg, oracle, sampler, drawn)
}

fn study_instance(
    cfg: &TuConfig,
    oracle: &Arc<TravelTimes>,
    sampler: &OdSampler,
    d: Drawn,
) -> Result<InstanceRecord, Error> {
    let inst = generate_batch(&cfg.network, oracle, sampler, &d.batch)?;
    let (assignment, vehicle_graph) = step_study(&inst)?;
    let trips = trip_contrast(&inst, cfg.max_trip_columns)?;
    Ok(InstanceRecord {
        id: d.id,
        small: d.small,
        vehicles: d.batch.vehicles,
        requests: d.batch.requests,
        capacity: d.batch.capacity,
        enroute: d.batch.enroute,
        flexibility_s: d.batch.flexibility_s,
        batch_seed: d.batch.seed,
        assignment,
        trips,
        vehicle_graph,
    })
}

/// GMOMatch's first main iteration on `inst`: Step 1's problem (5), then the first vehicle graph after
/// the exact Step-1 assignment.
fn step_study(inst: &Instance) -> Result<(AssignmentRecord, VehicleGraphRecord), Error> {
    let gmo = GmoConfig::default();
    let spec = gmo.step1_spec();
    let mut fleet = Fleet::new(inst);
    let pool: Vec<RequestId> = inst.pool().to_vec();
    let mut stats = SearchStats::default();
    let idle: Vec<bool> = fleet.plans.iter().map(Vec::is_empty).collect();
    let (feasible_sets, links) = step1::links(&fleet, &pool, spec, &mut stats);
    let costs = step1::assignment_costs(pool.len(), inst.vehicles().len(), &links)?;
    let assignment = assignment_study(&costs)?;
    let (chosen, _) = step1::assign(pool.len(), inst.vehicles().len(), &links, AssignSolver::Hungarian)?;
    let out = apply_step1(&mut fleet, &pool, &links, &chosen, spec, &mut Phases::default());
    let edges = vehicle_graph(&fleet, &out.members, &idle, &feasible_sets, &pool, gmo, &mut stats);
    let mut ids: Vec<VehicleId> = edges.keys().flat_map(|&(a, b)| [a, b]).collect();
    ids.sort_unstable();
    ids.dedup();
    if edges.is_empty() {
        return Ok((assignment, VehicleGraphRecord { nodes: 0, packing: None, blossom: None }));
    }
    let at = |v: VehicleId| ids.binary_search(&v).expect("endpoint");
    let columns: Vec<PackingColumn> = edges
        .values()
        .map(|e| PackingColumn { elements: vec![at(e.from), at(e.to)], cost: e.cost as f64, group: None })
        .collect();
    let packing = lexicographic_packing(ids.len(), &columns, &vec![1.0; columns.len()], false)?;
    let matched = match_vehicle_graph(&fleet, &edges, MergeWeight::MaxCardinality);
    let blossom = (matched.len(), matched.iter().map(|e| e.cost).sum());
    Ok((assignment, VehicleGraphRecord { nodes: ids.len(), packing: Some(packing), blossom: Some(blossom) }))
}

/// Whether an integrality deviation (from [`integrality`]) marks a fractional point; a missing solution
/// (NaN) counts as fractional.
pub fn is_fractional(max_deviation: f64) -> bool {
    max_deviation.is_nan() || max_deviation > INTEGRALITY_TOL
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= OBJECTIVE_TOL * b.abs().max(1.0)
}

fn solver_err(e: ridematch_solvers::SolverError) -> Error {
    Error::solver("tu study", e)
}

/// Lemma 1, brute-force TU, LP vs exact and integrality on one problem (5).
///
/// # Errors
/// A solver that could not run.
pub fn assignment_study(costs: &SparseCosts) -> Result<AssignmentRecord, Error> {
    let (nr, nc) = (costs.n_rows(), costs.n_cols());
    let exact = solve_sparse(costs);
    // The matrix of the LP phase 2 solves: request rows, vehicle rows, then the cardinality row.
    let model = assignment_model(costs, Some(exact.cardinality), false).model;
    let matrix = model.integer_matrix(nr + nc).expect("problem (5) has 0/1 coefficients");
    let kinds: Vec<RowKind> =
        std::iter::repeat_n(RowKind::Request, nr).chain(std::iter::repeat_n(RowKind::Vehicle, nc)).collect();
    let lemma1_violations = check_lemma1(&matrix, &kinds).map_err(solver_err)?.len();
    let brute = |m: &ridematch_solvers::tu::IntMatrix| -> Result<Option<bool>, Error> {
        if m.rows > MAX_TU_DIM || m.cols > MAX_TU_DIM {
            return Ok(None);
        }
        Ok(Some(total_unimodularity(m).map_err(solver_err)? == TuCheck::TotallyUnimodular))
    };
    let totally_unimodular = brute(&matrix)?;
    let phase2_matrix = model.integer_matrix(nr + nc + 1).expect("problem (5) has 0/1 coefficients");
    let phase2_totally_unimodular = brute(&phase2_matrix)?;

    let plain = lexicographic_lp(costs, false)?;
    let tied = lexicographic_lp(costs, true)?;
    let true_cost = |x: &[f64]| -> f64 {
        plain.pairs.iter().zip(x).map(|(&(i, j), &v)| costs.get(i, j).expect("a link") as f64 * v).sum()
    };
    let deviation = |x: &[f64]| integrality(x, INTEGRALITY_TOL).max_deviation;
    let lp_cardinality = -plain.phase1.objective;
    let (lp_cost, phase2_max_deviation, phase2_ok) = match &plain.phase2 {
        Some(r) => (true_cost(&r.x), deviation(&r.x), r.status == LpStatus::Optimal),
        None => (f64::NAN, f64::NAN, false),
    };
    let lp_equals_exact = plain.phase1.status == LpStatus::Optimal
        && phase2_ok
        && close(lp_cardinality, exact.cardinality as f64)
        && close(lp_cost, exact.total_cost as f64);
    let (tiebreak_max_deviation, tiebreak_rounds_to_exact, certified_after_rounding) = match &tied.phase2 {
        Some(r) if r.status == LpStatus::Optimal => {
            let d = deviation(&r.x);
            let rounded: Vec<f64> = r.x.iter().map(|v| v.round()).collect();
            let pairs = rounded.iter().filter(|&&v| v > 0.5).count();
            let exact_again = pairs == exact.cardinality && close(true_cost(&rounded), exact.total_cost as f64);
            let certified = certify_assignment(costs, &tied.pairs, &rounded).is_ok();
            (d, exact_again, certified)
        }
        _ => (f64::NAN, false, false),
    };
    let integral_after_tiebreak = tiebreak_rounds_to_exact && !is_fractional(tiebreak_max_deviation);
    Ok(AssignmentRecord {
        rows: nr + nc,
        links: costs.n_entries(),
        lemma1_violations,
        totally_unimodular,
        phase2_totally_unimodular,
        exact_cardinality: exact.cardinality,
        exact_cost: exact.total_cost,
        lp_cardinality,
        lp_cost,
        lp_equals_exact,
        phase1_max_deviation: deviation(&plain.phase1.x),
        phase2_max_deviation,
        tiebreak_max_deviation,
        integral_after_tiebreak,
        tiebreak_rounds_to_exact,
        certified_after_rounding,
    })
}

/// Why a point is not a certified optimum of problem (5).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NotCertified {
    /// A value is not 0 or 1.
    #[error("variable {0} is not 0 or 1")]
    NotBinary(usize),
    /// A row or column is taken twice, or the point has the wrong length.
    #[error("{0}")]
    Infeasible(String),
    /// No dual of equal objective exists: the point is not optimal (a negative cycle in the residual
    /// graph, i.e. an augmenting path or an exchange that improves it).
    #[error("no dual of equal objective: the point is not lexicographically optimal")]
    NotOptimal,
}

/// A certified optimum: its cardinality, cost and the integral duals that prove it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Certificate {
    /// Pairs taken.
    pub cardinality: usize,
    /// Their total cost.
    pub cost: i64,
    /// The weight `M` of one pair: the point minimises `Σ (c − M) x` (`M` exceeds twice the largest
    /// possible assignment cost, so this is "most pairs, then least cost").
    pub pair_weight: i128,
    /// Row duals `u ≤ 0`.
    pub u: Vec<i128>,
    /// Column duals `v ≤ 0`.
    pub v: Vec<i128>,
}

/// Certifies that `x` (one value per pair of `pairs`, the variables of problem (5) on `costs`) is
/// integral, feasible and lexicographically optimal (most pairs, then least cost), in exact integer
/// arithmetic and without any assignment solver: the lexicographic objective is `min Σ (c_ij − M) x_ij`
/// for one large `M`, whose LP dual is `max Σ u_i + Σ v_j` over `u_i + v_j ≤ c_ij − M`, `u, v ≤ 0`. The
/// duals are built by Bellman–Ford on the difference constraints that complementary slackness with `x`
/// adds (tight links where `x = 1`, zero duals on free rows and columns); they exist exactly when `x` is
/// optimal (total unimodularity makes optimal duals integral), and are then checked feasible and of equal
/// objective. Complexity O((R + V) · E).
///
/// # Errors
/// Which of the three properties fails.
pub fn certify_assignment(
    costs: &SparseCosts,
    pairs: &[(usize, usize)],
    x: &[f64],
) -> Result<Certificate, NotCertified> {
    let (nr, nc) = (costs.n_rows(), costs.n_cols());
    if x.len() != pairs.len() {
        return Err(NotCertified::Infeasible(format!("{} values for {} pairs", x.len(), pairs.len())));
    }
    let mut chosen = Vec::new();
    for (k, &v) in x.iter().enumerate() {
        match ((v - v.round()).abs() > 0.0, v.round() as i64) {
            (false, 1) => chosen.push(pairs[k]),
            (false, 0) => {}
            _ => return Err(NotCertified::NotBinary(k)),
        }
    }
    let (mut row_of, mut col_of) = (vec![None; nr], vec![None; nc]);
    let mut cost = 0i64;
    for &(i, j) in &chosen {
        let c = costs.get(i, j).ok_or_else(|| NotCertified::Infeasible(format!("({i}, {j}) is not a link")))?;
        if row_of[i].replace(j).is_some() || col_of[j].replace(i).is_some() {
            return Err(NotCertified::Infeasible(format!("row {i} or column {j} taken twice")));
        }
        cost += c;
    }
    let links: Vec<(usize, usize, i128)> =
        (0..nr).flat_map(|i| costs.row(i).map(move |(j, c)| (i, j, i128::from(c)))).collect();
    let largest: i128 = (0..nr).map(|i| costs.row(i).map(|(_, c)| i128::from(c).abs()).max().unwrap_or(0)).sum();
    let m = 2 * largest + 1;
    // Nodes: 0 the reference (value 0), 1..=nr the row duals u_i, then the negated column duals t_j = −v_j.
    // An edge (a, b, w) is the constraint d_b ≤ d_a + w.
    let (row, col) = (|i: usize| 1 + i, |j: usize| 1 + nr + j);
    let mut edges: Vec<(usize, usize, i128)> = Vec::new();
    for &(i, j, c) in &links {
        edges.push((col(j), row(i), c - m)); // u_i − t_j ≤ c − M
        if row_of[i] == Some(j) {
            edges.push((row(i), col(j), m - c)); // tight: u_i − t_j ≥ c − M
        }
    }
    for (i, mate) in row_of.iter().enumerate() {
        edges.push((0, row(i), 0)); // u_i ≤ 0
        if mate.is_none() {
            edges.push((row(i), 0, 0)); // u_i ≥ 0 on a free row
        }
    }
    for (j, mate) in col_of.iter().enumerate() {
        edges.push((col(j), 0, 0)); // t_j ≥ 0
        if mate.is_none() {
            edges.push((0, col(j), 0)); // t_j ≤ 0 on a free column
        }
    }
    let n = 1 + nr + nc;
    let mut d: Vec<Option<i128>> = vec![None; n];
    d[0] = Some(0);
    let mut settled = false;
    for _ in 0..n {
        let mut changed = false;
        for &(a, b, w) in &edges {
            if let Some(da) = d[a] {
                if d[b].is_none_or(|db| da + w < db) {
                    d[b] = Some(da + w);
                    changed = true;
                }
            }
        }
        if !changed {
            settled = true;
            break;
        }
    }
    if !settled || d[0] != Some(0) {
        return Err(NotCertified::NotOptimal);
    }
    let value = |k: usize| d[k].expect("every node is reached from the reference");
    let u: Vec<i128> = (0..nr).map(|i| value(row(i))).collect();
    let v: Vec<i128> = (0..nc).map(|j| -value(col(j))).collect();
    // The certificate itself, checked directly: dual feasibility and equal objectives.
    let dual_feasible = u.iter().chain(&v).all(|&y| y <= 0) && links.iter().all(|&(i, j, c)| u[i] + v[j] <= c - m);
    let primal: i128 = chosen.iter().map(|&(i, j)| i128::from(costs.get(i, j).expect("a link")) - m).sum();
    let dual: i128 = u.iter().chain(&v).sum();
    if !dual_feasible || primal != dual {
        return Err(NotCertified::NotOptimal);
    }
    Ok(Certificate { cardinality: chosen.len(), cost, pair_weight: m, u, v })
}

/// Formulation A's set packing on `inst` (columns from the exact solver's enumeration; a vehicle takes
/// exactly one trip, possibly the empty one): LP relaxation against the ILP, served then drive time.
fn trip_contrast(inst: &Instance, max_columns: usize) -> Result<TripContrast, Error> {
    let Ok(columns) = enumerate_columns(inst, max_columns) else {
        return Ok(TripContrast::Skipped(format!("more than {max_columns} trip columns")));
    };
    let pool = inst.pool();
    let at = |r: &RequestId| pool.binary_search(r).expect("trips hold pool requests");
    let packing: Vec<PackingColumn> = columns
        .iter()
        .map(|c| PackingColumn {
            elements: c.set.iter().map(at).collect(),
            cost: c.cost(crate::matching::exact::Objective::Drive) as f64,
            group: Some(c.vehicle.index()),
        })
        .collect();
    let values: Vec<f64> = columns.iter().map(|c| c.set.len() as f64).collect();
    // A backend that fails or stops short is a status of this contrast, not the end of the study.
    match lexicographic_packing(pool.len(), &packing, &values, true) {
        Ok(record) => Ok(TripContrast::Compared(record)),
        Err(e @ Error::Solver { .. }) => Ok(TripContrast::Skipped(format!("solver: {e}"))),
        Err(e) => Err(e),
    }
}

/// The lexicographic set packing (phase 1 `max Σ value·y`, phase 2 `min Σ cost·y` at the ILP's phase-1
/// optimum), LP relaxation (clarabel) against the exact ILP.
///
/// # Errors
/// A modelling error, a backend that could not run, or an ILP that did not end optimal.
pub fn lexicographic_packing(
    n_elements: usize,
    columns: &[PackingColumn],
    values: &[f64],
    exactly_one_per_group: bool,
) -> Result<PackingRecord, Error> {
    let mut phase1 = set_packing_model(n_elements, columns, exactly_one_per_group).map_err(solver_err)?;
    phase1.objective = values.iter().map(|v| -v).collect();
    let ilp = |m: &LinearModel| -> Result<f64, Error> {
        let r = solve_ilp(m, &IlpOptions::default()).map_err(solver_err)?;
        match (r.status, r.objective) {
            (IlpStatus::Optimal, Some(z)) => Ok(z),
            (s, _) => Err(Error::solver("tu study", format!("the packing ILP ended {s:?}"))),
        }
    };
    let lp = |m: &LinearModel| -> Result<(f64, Vec<f64>), Error> {
        let r = solve_lp_clarabel(m, None).map_err(solver_err)?;
        if r.status != LpStatus::Optimal {
            return Err(Error::solver("tu study", format!("the packing LP ended {:?}", r.status)));
        }
        Ok((r.objective, r.x))
    };
    let ilp_value = -ilp(&phase1)?;
    let (z1, x1) = lp(&phase1)?;
    let lp_value = -z1;
    let mut phase2 = set_packing_model(n_elements, columns, exactly_one_per_group).map_err(solver_err)?;
    phase2.add_row(values.iter().copied().enumerate().collect(), Sense::Eq, ilp_value.round());
    let ilp_cost = ilp(&phase2)?;
    let (lp_cost, x2) = lp(&phase2)?;
    let gap_value = lp_value > ilp_value.round() + OBJECTIVE_TOL * ilp_value.abs().max(1.0);
    let gap_cost = !gap_value && lp_cost < ilp_cost - OBJECTIVE_TOL * ilp_cost.abs().max(1.0);
    let point = if gap_value { &x1 } else { &x2 };
    Ok(PackingRecord {
        columns: columns.len(),
        ilp_value,
        lp_value,
        ilp_cost,
        lp_cost,
        gap_value,
        gap_cost,
        fractional: gap_value || gap_cost,
        point_max_deviation: integrality(point, INTEGRALITY_TOL).max_deviation,
    })
}

/// The matching LP (degree constraints only) on the cycle `C_n` with unit costs.
fn cycle_record(n: usize) -> Result<CycleRecord, Error> {
    let columns: Vec<PackingColumn> =
        (0..n).map(|i| PackingColumn { elements: vec![i, (i + 1) % n], cost: 1.0, group: None }).collect();
    Ok(CycleRecord { n, packing: lexicographic_packing(n, &columns, &vec![1.0; n], false)? })
}

fn count(records: &[InstanceRecord], cycles: &[CycleRecord]) -> Counts {
    let mut c = Counts { instances: records.len(), ..Counts::default() };
    for r in records {
        let a = &r.assignment;
        c.small_instances += usize::from(r.small);
        c.lemma1_holds += usize::from(a.lemma1_violations == 0);
        c.tu_checked += usize::from(a.totally_unimodular.is_some());
        c.tu_holds += usize::from(a.totally_unimodular == Some(true));
        c.phase2_tu_checked += usize::from(a.phase2_totally_unimodular.is_some());
        c.phase2_tu_holds += usize::from(a.phase2_totally_unimodular == Some(true));
        c.lp_equals_exact += usize::from(a.lp_equals_exact);
        c.integral_after_tiebreak += usize::from(a.integral_after_tiebreak);
        c.tiebreak_rounds_to_exact += usize::from(a.tiebreak_rounds_to_exact);
        c.certified_after_rounding += usize::from(a.certified_after_rounding);
        c.fractional_without_tiebreak += usize::from(is_fractional(a.phase2_max_deviation));
        c.phase1_fractional += usize::from(is_fractional(a.phase1_max_deviation));
        match &r.trips {
            TripContrast::Compared(p) => {
                c.trip_lp_checked += 1;
                c.trip_lp_fractional += usize::from(p.fractional);
                c.trip_lp_gap_served += usize::from(p.gap_value);
                c.trip_lp_gap_drive += usize::from(p.gap_cost);
                c.trip_lp_point_fractional += usize::from(is_fractional(p.point_max_deviation));
            }
            TripContrast::Skipped(_) => c.trip_lp_skipped += 1,
        }
        if let (Some(p), Some((card, cost))) = (&r.vehicle_graph.packing, r.vehicle_graph.blossom) {
            c.vehicle_graphs += 1;
            c.vehicle_lp_fractional += usize::from(p.fractional);
            c.vehicle_lp_gap_cardinality += usize::from(p.gap_value);
            c.vehicle_ilp_equals_blossom +=
                usize::from(close(p.ilp_value, card as f64) && close(p.ilp_cost, cost as f64));
        }
    }
    c.odd_cycles_fractional = cycles.iter().filter(|k| k.packing.fractional).count();
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three vehicles, three requests; vehicle `i` can take requests `i` and `i+1 (mod 3)`, alone
    /// (drive 10) or together (drive `pair_drive`), or nothing: the pairs form an odd cycle.
    fn odd_cycle_of_pairs(pair_drive: f64) -> PackingRecord {
        let mut columns = Vec::new();
        for v in 0..3 {
            let (a, b) = (v, (v + 1) % 3);
            let trips = [(vec![], 0.0), (vec![a], 10.0), (vec![b], 10.0), (vec![a.min(b), a.max(b)], pair_drive)];
            for (set, drive) in trips {
                columns.push(PackingColumn { elements: set, cost: drive, group: Some(v) });
            }
        }
        let values: Vec<f64> = columns.iter().map(|c| c.elements.len() as f64).collect();
        lexicographic_packing(3, &columns, &values, true).unwrap()
    }

    /// With pairs at 12 the ILP serves all three only as one pair and one single (12 + 10 = 22); the LP
    /// takes every pair at ½ (served 3 · 2 · ½ = 3, drive 18), a strict gap in drive time.
    #[test]
    fn trip_packing_on_an_odd_cycle_of_pairs_is_fractional() {
        let r = odd_cycle_of_pairs(12.0);
        assert!((r.ilp_value - 3.0).abs() < 1e-9 && (r.lp_value - 3.0).abs() < 1e-6, "{r:?}");
        assert!((r.ilp_cost - 22.0).abs() < 1e-9, "{r:?}");
        assert!((r.lp_cost - 18.0).abs() < 1e-4, "{r:?}");
        assert!(r.gap_cost && !r.gap_value && r.fractional);
        assert!((r.point_max_deviation - 0.5).abs() < 1e-3, "{r:?}");
    }

    /// With pairs dearer than two singles (25 > 20) the LP cannot beat the ILP (three singles, 30).
    #[test]
    fn trip_packing_without_a_saving_pair_has_no_gap() {
        let r = odd_cycle_of_pairs(25.0);
        assert!((r.ilp_cost - 30.0).abs() < 1e-9 && (r.lp_cost - 30.0).abs() < 1e-4, "{r:?}");
        assert!(!r.fractional);
    }

    /// The matching LP on a triangle: ½ on each edge gives 3/2 > 1 = the maximum matching; on the even
    /// cycles C4 and C6 (bipartite, so TU) the bound is tight; C5 gives 5/2 > 2.
    #[test]
    fn matching_lp_is_fractional_exactly_on_odd_cycles() {
        for n in 3..=6 {
            let r = cycle_record(n).unwrap().packing;
            assert!((r.ilp_value - (n / 2) as f64).abs() < 1e-9, "C{n}: {r:?}");
            assert!((r.lp_value - n as f64 / 2.0).abs() < 1e-6, "C{n}: {r:?}");
            assert_eq!(r.fractional, n % 2 == 1, "C{n}: {r:?}");
            assert_eq!(r.gap_value, n % 2 == 1, "C{n}: {r:?}");
        }
    }

    /// Two requests, two vehicles, all four links at cost 5: every perfect assignment ties, so the
    /// interior point is the centre x = ½ of the face; the perturbation picks a vertex of cost 10.
    #[test]
    fn ties_make_the_plain_lp_fractional_and_the_tie_break_integral() {
        let costs = SparseCosts::from_triples(2, 2, &[(0, 0, 5), (0, 1, 5), (1, 0, 5), (1, 1, 5)]).unwrap();
        let r = assignment_study(&costs).unwrap();
        assert_eq!((r.exact_cardinality, r.exact_cost), (2, 10));
        assert_eq!(r.lemma1_violations, 0);
        assert_eq!(r.totally_unimodular, Some(true));
        assert!(r.lp_equals_exact, "{r:?}");
        assert!((r.phase2_max_deviation - 0.5).abs() < 1e-3, "{r:?}");
        assert!(r.integral_after_tiebreak && r.tiebreak_max_deviation <= INTEGRALITY_TOL, "{r:?}");
    }

    /// A path r0–v0–r1–v1 with costs 1, 1, 1: maximum cardinality 2 forces r0v0 + r1v1 (cost 2) although
    /// r1v0 alone is as cheap; the LP's two phases give the same (2, 2).
    #[test]
    fn the_lp_phases_follow_the_lexicographic_objective() {
        let costs = SparseCosts::from_triples(2, 2, &[(0, 0, 1), (1, 0, 1), (1, 1, 1)]).unwrap();
        let r = assignment_study(&costs).unwrap();
        assert_eq!((r.exact_cardinality, r.exact_cost), (2, 2));
        assert!((r.lp_cardinality - 2.0).abs() < 1e-6 && (r.lp_cost - 2.0).abs() < 1e-4, "{r:?}");
        assert!(r.lp_equals_exact && r.integral_after_tiebreak);
    }

    /// The certificate accepts the lexicographic optimum and refuses a fractional point, a point with a
    /// pair fewer, one at the same cardinality but dearer, and one that takes a row twice.
    #[test]
    fn the_certificate_tells_optima_from_the_rest() {
        // r0–v0 (1), r1–v0 (1), r1–v1 (1), r0–v1 (5): optimum r0v0 + r1v1 = (2, 2).
        let costs = SparseCosts::from_triples(2, 2, &[(0, 0, 1), (0, 1, 5), (1, 0, 1), (1, 1, 1)]).unwrap();
        let pairs = [(0, 0), (0, 1), (1, 0), (1, 1)];
        let c = certify_assignment(&costs, &pairs, &[1.0, 0.0, 0.0, 1.0]).unwrap();
        assert_eq!((c.cardinality, c.cost), (2, 2));
        let dual: i128 = c.u.iter().chain(&c.v).sum();
        assert_eq!(dual, 2 - 2 * c.pair_weight);
        assert_eq!(certify_assignment(&costs, &pairs, &[0.5, 0.0, 0.0, 1.0]), Err(NotCertified::NotBinary(0)));
        assert_eq!(certify_assignment(&costs, &pairs, &[0.0, 0.0, 1.0, 0.0]), Err(NotCertified::NotOptimal));
        assert_eq!(certify_assignment(&costs, &pairs, &[0.0, 1.0, 1.0, 0.0]), Err(NotCertified::NotOptimal));
        assert!(matches!(certify_assignment(&costs, &pairs, &[1.0, 1.0, 0.0, 0.0]), Err(NotCertified::Infeasible(_))));
        // No link at all: the empty point is optimal.
        let none = SparseCosts::from_triples(1, 1, &[]).unwrap();
        assert_eq!(certify_assignment(&none, &[], &[]).unwrap().cardinality, 0);
    }

    /// Negative costs (zone networks can price a detour below zero): still most pairs first.
    #[test]
    fn the_certificate_puts_pairs_before_cost_with_negative_costs() {
        // r0–v0 (−10) alone, or r0–v1 (3) + r1–v0 (4): two pairs win although dearer.
        let costs = SparseCosts::from_triples(2, 2, &[(0, 0, -10), (0, 1, 3), (1, 0, 4)]).unwrap();
        let pairs = [(0, 0), (0, 1), (1, 0)];
        assert_eq!(certify_assignment(&costs, &pairs, &[1.0, 0.0, 0.0]), Err(NotCertified::NotOptimal));
        assert_eq!(certify_assignment(&costs, &pairs, &[0.0, 1.0, 1.0]).unwrap().cost, 7);
    }

    #[test]
    fn a_zero_count_is_refused() {
        let cfg = TuConfig { count: 0, ..TuConfig::default() };
        assert!(cfg.validate().is_err());
    }
}
