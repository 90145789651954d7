//! Batch matchers: one module per algorithm behind the common [`Matcher`] trait, so that every
//! comparison runs on identical input. A matcher takes a validated batch and returns one plan per
//! vehicle; [`solve`] then builds the solution and runs the independent checker on it.

pub mod alonso_mora;
pub mod exact;
pub mod gmomatch;
pub(crate) mod lp_assignment;
pub mod rebalance;
mod settings;
pub mod simonetto;
pub(crate) mod step1;

pub use step1::{ExactRule, Reach};

pub use settings::{
    Settings, MAX_COLUMNS, MAX_COUNT, MAX_EXACT_STOPS, MAX_EXHAUSTIVE_PASSENGERS, MAX_ROUNDS, MAX_SECONDS,
};

use crate::check::solution_from_plans;
use crate::model::{Instance, NodeId, Solution, Stop, Timing, VehicleId};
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
    /// Algorithm-specific detail (iterations, merges, statuses), written into the solution.
    pub details: BTreeMap<String, serde_json::Value>,
    /// Rebalancing moves `(idle vehicle, target node)` for the simulator; empty when off.
    pub rebalancing: Vec<(VehicleId, NodeId)>,
}

/// A batch ride-matching algorithm: batch in, plans out. Implementations never read files or print.
pub trait Matcher {
    /// The algorithm's name as the CLI spells it.
    fn name(&self) -> &'static str;

    /// Matches the pool of `inst` to its vehicles.
    ///
    /// # Errors
    /// Only when the call cannot run (a solver backend failed); "nothing could be served" is an
    /// outcome.
    fn run(&self, inst: &Instance) -> Result<MatchOutcome, Error>;
}

/// Runs `matcher` on `inst` and returns the solution, verified by the independent checker.
///
/// # Errors
/// The matcher's error, or an [`Error::Internal`] when the matcher returned an infeasible plan (a bug,
/// reported with the checker's violations rather than written out).
pub fn solve(matcher: &dyn Matcher, inst: &Instance) -> Result<Solution, Error> {
    let start = Instant::now();
    let out = matcher.run(inst)?;
    let mut timing = out.timing;
    timing.total_s = start.elapsed().as_secs_f64();
    let mut sol = solution_from_plans(inst, matcher.name(), &out.plans, out.holding, timing).map_err(|v| {
        Error::internal(
            format!("--algo {}", matcher.name()),
            format!(
                "the matcher returned infeasible plans ({} violation(s), first: {})",
                v.len(),
                v.first().map(ToString::to_string).unwrap_or_default()
            ),
        )
    })?;
    sol.details = out.details;
    if !out.rebalancing.is_empty() {
        let moves: Vec<[u32; 2]> = out.rebalancing.iter().map(|(v, n)| [v.0, n.0]).collect();
        sol.details.insert("rebalancing".into(), serde_json::json!(moves));
    }
    Ok(sol)
}

/// The matcher named `algo`, configured by `settings` (`--set key=value`).
///
/// # Errors
/// An unknown algorithm or setting.
pub fn by_name(algo: &str, settings: &Settings) -> Result<Box<dyn Matcher>, Error> {
    match algo {
        "gmomatch" => Ok(Box::new(gmomatch::GmoMatch::new(gmomatch::GmoConfig::from_settings(settings)?))),
        "exact" => Ok(Box::new(exact::Exact { config: exact::ExactConfig::from_settings(settings)? })),
        "simonetto" => Ok(Box::new(simonetto::Simonetto::new(simonetto::SimonettoConfig::from_settings(settings)?))),
        "alonso-mora" => {
            Ok(Box::new(alonso_mora::AlonsoMora::new(alonso_mora::AlonsoMoraConfig::from_settings(settings)?)))
        }
        "status-quo" => {
            settings.reject_unknown(&[])?;
            Ok(Box::new(StatusQuo))
        }
        other => Err(Error::invalid(
            "--algo",
            format!("unknown algorithm '{other}' (gmomatch, simonetto, alonso-mora, exact, status-quo)"),
        )),
    }
}

/// The reference "do nothing" matcher: every vehicle keeps its plan and no pool request is served.
#[derive(Clone, Copy, Debug, Default)]
pub struct StatusQuo;

impl Matcher for StatusQuo {
    fn name(&self) -> &'static str {
        "status-quo"
    }

    fn run(&self, inst: &Instance) -> Result<MatchOutcome, Error> {
        Ok(MatchOutcome {
            plans: inst.vehicles().iter().map(|v| v.plan.clone()).collect(),
            holding: Holding::Own,
            timing: Timing::default(),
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
