//! Batch matchers: one module per algorithm behind the common [`Matcher`] trait, so that every
//! comparison runs on identical input. A matcher takes a validated batch and returns one plan per
//! vehicle; [`solve`] (or [`solve_within`], under a per-call [`Budget`]) then builds the solution and runs
//! the independent checker on it.

mod algorithm;
pub mod alonso_mora;
pub mod exact;
pub mod gmomatch;
pub(crate) mod lp_assignment;
pub mod rebalance;
mod settings;
pub mod simonetto;
pub(crate) mod step1;

pub use algorithm::Algorithm;
pub use step1::{ExactRule, Reach};

pub use settings::{
    Limit, Number, OptionError, Secs, Settings, Switch, MAX_COLUMNS, MAX_COUNT, MAX_EXACT_STOPS,
    MAX_EXHAUSTIVE_PASSENGERS, MAX_ROUNDS, MAX_SECONDS,
};

use crate::check::solution_from_plans;
use crate::model::{Instance, NodeId, Solution, Stop, Termination, Timing, VehicleId};
use crate::routing::Holding;
use crate::Error;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// What a matcher returns for one batch.
#[derive(Clone, Debug, PartialEq)]
pub struct MatchOutcome {
    /// One plan per vehicle, in vehicle order.
    pub plans: Vec<Vec<Stop>>,
    /// Whether assigned requests moved between vehicles.
    pub holding: Holding,
    /// Cost calculation and solution times.
    pub timing: Timing,
    /// How the run ended: [`Termination::Complete`] (a heuristic ran to its end),
    /// [`Termination::ProvenOptimal`], or [`Termination::Cut`] naming every limit that cut it. Written
    /// into the solution (`termination`); the simulator counts cut updates by it and the studies mark
    /// cut runs by it.
    pub termination: Termination,
    /// Algorithm-specific detail (iterations, merges, statuses), written into the solution for
    /// diagnostics only: no caller reads a run's termination from it.
    pub details: BTreeMap<String, serde_json::Value>,
    /// Rebalancing moves `(idle vehicle, target node)` for the simulator; empty when off.
    pub rebalancing: Vec<(VehicleId, NodeId)>,
}

/// A per-call limit on a matcher's run, given by its caller (the CLI, a study, the simulator), on top of
/// the limits the matcher was configured with.
///
/// A wall-clock limit caps the matcher's own wall-clock limits: of the two, the smaller wins (for
/// Alonso-Mora, the RTV enumeration of every vehicle stops at the call's deadline as well as at its own
/// per-vehicle budget, and the ILP gets at most the time left; for the exact solver, `time_limit_s`
/// becomes the smaller of the two). Steps that have no limit of their own (Alonso-Mora's RV graph and
/// rebalancing, for example) are not interrupted, so a call may overrun its budget by their time.
/// Without a wall-clock limit a matcher uses only its configured limits. Matchers without any
/// wall-clock limit (GMOMatch, Simonetto, the status quo) ignore the budget.
///
/// ```
/// use ridematch::matching::Budget;
///
/// assert_eq!(Budget::unlimited(), Budget::default());
/// assert_eq!(Budget::unlimited().cap(Some(20.0)), Some(20.0));
/// assert_eq!(Budget::wall_clock(0.5).cap(Some(20.0)), Some(0.5));
/// assert_eq!(Budget::wall_clock(0.5).cap(None), Some(0.5));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Budget {
    /// Wall-clock seconds for the whole call, from its start (`None`: no limit). Read through
    /// [`Budget::seconds`], which clamps it to `[0, MAX_SECONDS]` (NaN counts as 0).
    pub wall_clock_s: Option<f64>,
}

impl Budget {
    /// No per-call limit: the matcher's configured limits alone apply. What deterministic runs pass.
    pub const fn unlimited() -> Self {
        Budget { wall_clock_s: None }
    }

    /// At most `seconds` of wall-clock time for the call.
    pub const fn wall_clock(seconds: f64) -> Self {
        Budget { wall_clock_s: Some(seconds) }
    }

    /// The wall-clock limit in seconds, clamped to `[0, MAX_SECONDS]` (NaN counts as 0).
    pub fn seconds(&self) -> Option<f64> {
        self.wall_clock_s.map(|s| if s.is_nan() { 0.0 } else { s.clamp(0.0, MAX_SECONDS) })
    }

    /// A matcher's own wall-clock limit `own` (seconds, `None` for none) capped by the budget: the
    /// smaller of the two.
    pub fn cap(&self, own: Option<f64>) -> Option<f64> {
        match (self.seconds(), own) {
            (Some(b), Some(o)) => Some(b.min(o)),
            (b, o) => b.or(o),
        }
    }

    /// The deadline of a call started at `start`, if the budget has a wall-clock limit.
    pub fn deadline(&self, start: Instant) -> Option<Instant> {
        self.seconds().map(|s| start + Duration::from_secs_f64(s))
    }
}

/// A batch ride-matching algorithm: batch in, plans out. Implementations never read files or print.
///
/// The contract, which [`solve_within`] enforces for every matcher, built in or not:
///
/// - `plans` has one plan per vehicle, in vehicle order, each feasible by the schedule checker
///   ([`crate::routing::check_plan`]) under `holding`; every request in at most one plan; under
///   [`Holding::Own`] each vehicle keeps its onboard and assigned requests, under
///   [`Holding::Reassignable`] assigned requests may move but must stay served;
/// - `rebalancing` moves name idle vehicles (no onboard passenger, an empty returned plan), each at
///   most once, and nodes of the network;
/// - limits are outcomes: a run cut by a limit returns its best feasible plans (at worst the status
///   quo) and says what cut it in `termination` ([`Termination::Cut`], with every
///   [`Limit`](crate::model::Limit) that cut it); `Err` only when the call cannot run.
///
/// Deterministic runs (the studies, reproducible simulations) pass [`Budget::unlimited()`] and
/// configure deterministic work caps instead of wall-clock limits (Alonso-Mora: `preset=deterministic`;
/// exact: `max_columns`, `max_route_nodes`). Whether a wall-clock limit cut a run is
/// [`Termination::is_wall_clock`]; the details add what each matcher wants to say about it (the cut
/// vehicles and ILP parts of Alonso-Mora, the stage the exact solver was cut at).
pub trait Matcher {
    /// The algorithm's name as the CLI spells it.
    fn name(&self) -> &'static str;

    /// Matches the pool of `inst` to its vehicles within `budget`.
    ///
    /// # Errors
    /// Only when the call cannot run (a solver backend failed); "nothing could be served" and "a
    /// limit cut the search" are outcomes.
    fn run(&self, inst: &Instance, budget: &Budget) -> Result<MatchOutcome, Error>;
}

/// Runs `matcher` on `inst` without a per-call budget ([`Budget::unlimited()`]) and returns the
/// solution, verified by the independent checker; rebalancing moves, if any, are in its details
/// (`details.rebalancing`, `[vehicle, node]` pairs).
///
/// # Errors
/// As [`solve_within`].
pub fn solve(matcher: &dyn Matcher, inst: &Instance) -> Result<Solution, Error> {
    solve_within(matcher, inst, &Budget::unlimited()).map(|(sol, _)| sol)
}

/// Runs `matcher` on `inst` within `budget` and returns the solution, verified by the independent
/// checker, and the rebalancing moves `(idle vehicle, target node)` in the matcher's order (also in
/// the solution's details, as [`solve`] writes them).
///
/// # Errors
/// The matcher's error, or an [`Error::Internal`] when the matcher broke its contract: not one plan
/// per vehicle, infeasible plans (reported with the checker's violations rather than written out), a
/// rebalancing move that names no vehicle, a vehicle twice, a busy vehicle, or a node outside the
/// network, or a cut without a limit.
pub fn solve_within(
    matcher: &dyn Matcher,
    inst: &Instance,
    budget: &Budget,
) -> Result<(Solution, Vec<(VehicleId, NodeId)>), Error> {
    let start = Instant::now();
    let out = matcher.run(inst, budget)?;
    let mut timing = out.timing;
    timing.total_s = start.elapsed().as_secs_f64();
    let broken = |what: String| Error::internal(format!("--algo {}", matcher.name()), what);
    if out.plans.len() != inst.vehicles().len() {
        let (n, v) = (out.plans.len(), inst.vehicles().len());
        return Err(broken(format!("the matcher returned {n} plan(s) for {v} vehicle(s)")));
    }
    let mut sol = solution_from_plans(inst, matcher.name(), &out.plans, out.holding, timing).map_err(|v| {
        broken(format!(
            "the matcher returned infeasible plans ({} violation(s), first: {})",
            v.len(),
            v.first().map(ToString::to_string).unwrap_or_default()
        ))
    })?;
    check_rebalancing(inst, &out.plans, &out.rebalancing).map_err(broken)?;
    if matches!(&out.termination, Termination::Cut { limits } if limits.is_empty()) {
        return Err(broken("the matcher reported a cut without a limit".into()));
    }
    sol.termination = out.termination;
    sol.details = out.details;
    if !out.rebalancing.is_empty() {
        let moves: Vec<[u32; 2]> = out.rebalancing.iter().map(|(v, n)| [v.0, n.0]).collect();
        sol.details.insert("rebalancing".into(), serde_json::json!(moves));
    }
    Ok((sol, out.rebalancing))
}

/// Why `moves` break the rebalancing contract of [`Matcher`], if they do (`plans` already checked).
fn check_rebalancing(inst: &Instance, plans: &[Vec<Stop>], moves: &[(VehicleId, NodeId)]) -> Result<(), String> {
    let mut seen = vec![false; inst.vehicles().len()];
    for &(v, n) in moves {
        let Some(first) = seen.get_mut(v.index()) else {
            return Err(format!("rebalancing move of vehicle {}, which the instance does not have", v.0));
        };
        if std::mem::replace(first, true) {
            return Err(format!("two rebalancing moves of vehicle {}", v.0));
        }
        if !inst.vehicle(v).onboard.is_empty() || !plans[v.index()].is_empty() {
            return Err(format!("rebalancing move of vehicle {}, which is not idle", v.0));
        }
        if n.index() >= inst.oracle().node_count() {
            return Err(format!("rebalancing move of vehicle {} to node {}, not in the network", v.0, n.0));
        }
    }
    Ok(())
}

/// The matcher named `algo` (an [`Algorithm`]'s name), configured by `settings` (`--set key=value`).
///
/// # Errors
/// An unknown algorithm or setting.
pub fn by_name(algo: &str, settings: &Settings) -> Result<Box<dyn Matcher>, Error> {
    algo.parse::<Algorithm>()?.matcher(settings)
}

/// The reference "do nothing" matcher: every vehicle keeps its plan and no pool request is served.
#[derive(Clone, Copy, Debug, Default)]
pub struct StatusQuo;

impl Matcher for StatusQuo {
    fn name(&self) -> &'static str {
        "status-quo"
    }

    fn run(&self, inst: &Instance, _budget: &Budget) -> Result<MatchOutcome, Error> {
        Ok(MatchOutcome {
            plans: inst.vehicles().iter().map(|v| v.plan.clone()).collect(),
            holding: Holding::Own,
            timing: Timing::default(),
            termination: Termination::Complete,
            details: BTreeMap::new(),
            rebalancing: Vec::new(),
        })
    }
}

/// Accumulates wall-clock time into the paper's two phases (Fig. 10h). Observation only: no result
/// depends on it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Phases {
    pub cost: Duration,
    pub solution: Duration,
}

impl Phases {
    /// Runs `f`, adding its time to the cost-calculation phase.
    pub fn cost<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let s = Instant::now();
        let out = f();
        self.cost += s.elapsed();
        out
    }

    /// Runs `f`, adding its time to the solution phase.
    pub fn solution<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let s = Instant::now();
        let out = f();
        self.solution += s.elapsed();
        out
    }

    /// As a [`Timing`] (the total is filled in by [`solve`]).
    pub fn timing(&self) -> Timing {
        let (c, s) = (self.cost.as_secs_f64(), self.solution.as_secs_f64());
        Timing { cost_s: c, solution_s: s, total_s: c + s }
    }
}
