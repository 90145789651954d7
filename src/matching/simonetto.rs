//! The Simonetto, Monteil & Gambella (2019) baseline (docs/simonetto.md): context mapping, the
//! cost of adding one request to each candidate vehicle, and one linear assignment per update, so that
//! each vehicle takes at most one new request and assigned requests are final.

use super::gmomatch::{LinkRecord, Occupancy};
use super::rebalance::rebalance;
use super::settings::{Limit, Number, Switch};
use super::step1::{self, AssignSolver, ExactRule, Fleet, LinkSpec, Reach};
use super::{
    Budget, MatchOutcome, Matcher, Phases, Settings, MAX_COUNT, MAX_EXACT_STOPS, MAX_EXHAUSTIVE_PASSENGERS, MAX_ROUNDS,
};
use crate::model::{Instance, RequestId};
use crate::routing::{Holding, RouteCost, SearchStats};
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The link cost of Simonetto's assignment (`cost = delay|drive|duration|total`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SimonettoCost {
    /// The increase in passenger delay (the stand-alone default).
    Delay,
    /// The increase in drive time.
    Drive,
    /// The increase in route duration.
    Duration,
    /// The new plan's total route duration (GMOMatch's Step-1 cost, used when reproducing the paper).
    Total,
}

impl SimonettoCost {
    /// The functional PathCost minimises.
    pub fn route_cost(self) -> RouteCost {
        match self {
            SimonettoCost::Delay => RouteCost::Delay,
            SimonettoCost::Drive => RouteCost::Drive,
            SimonettoCost::Duration | SimonettoCost::Total => RouteCost::Duration,
        }
    }

    /// Whether the link cost is the increase (all but `total`).
    pub fn incremental(self) -> bool {
        self != SimonettoCost::Total
    }
}

/// Simonetto's settings (`ridematch solve --algo simonetto --set key=value`), written into the
/// solution's details as they were used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimonettoConfig {
    /// `cost = delay|drive|duration|total` (default `delay`).
    pub cost: SimonettoCost,
    /// `context = anchor|now` (default `anchor`): reachability from the vehicle's anchor time (context
    /// mapping) or from the update time (GMOMatch's search space).
    pub context: Reach,
    /// `max_candidates = 1..=10^7|unlimited` (default unlimited): the K nearest candidates by pickup ETA.
    pub max_candidates: Option<usize>,
    /// `max_plan_stops = 1..=10^7|unlimited` (default unlimited): skip vehicles whose plan already has N
    /// stops.
    pub max_plan_stops: Option<usize>,
    /// `max_exact_stops = 0..=10` (default 8: exhaustive when the new plan has at most that many stops),
    /// or `exhaustive_max_passengers = 0..=4` (GMOMatch's PathCost rule); not both.
    pub exact: ExactRule,
    /// `occupancy = timeline|count` (default `timeline`): count semantics adds GMOMatch's z0 filter (a
    /// party of `pax` needs `pax` free seats).
    pub occupancy: Occupancy,
    /// `rounds = 1..=100` (default 1): assignment rounds per update (more is an extension, off when
    /// reproducing).
    pub rounds: usize,
    /// `rebalancing = off|on` (default off).
    pub rebalancing: bool,
}

impl Default for SimonettoConfig {
    fn default() -> Self {
        SimonettoConfig {
            cost: SimonettoCost::Delay,
            context: Reach::FromAnchor,
            max_candidates: None,
            max_plan_stops: None,
            exact: ExactRule::Stops(8),
            occupancy: Occupancy::Timeline,
            rounds: 1,
            rebalancing: false,
        }
    }
}

/// The paper's configuration (docs/simonetto.md): GMOMatch's Step-1 search space, cost (total route duration),
/// PathCost rule and z0, i.e. "Step 1 contains every stage of Simonetto's method".
pub fn paper_config() -> SimonettoConfig {
    SimonettoConfig {
        cost: SimonettoCost::Total,
        context: Reach::FromNow,
        exact: ExactRule::Passengers(2),
        occupancy: Occupancy::Count,
        ..SimonettoConfig::default()
    }
}

/// `preset`: the configuration the other keys change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Preset {
    /// [`SimonettoConfig::default`].
    Standalone,
    /// [`paper_config`].
    Paper,
}

/// Simonetto's options as `--set` gives them (each documented on [`SimonettoConfig`]'s field of that
/// name; `max_exact_stops` and `exhaustive_max_passengers` set `exact`); an unknown key is refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimonettoOptions {
    preset: Option<Preset>,
    cost: Option<SimonettoCost>,
    context: Option<Reach>,
    max_candidates: Option<Limit<{ MAX_COUNT as u64 }>>,
    max_plan_stops: Option<Limit<{ MAX_COUNT as u64 }>>,
    max_exact_stops: Option<Number<0, { MAX_EXACT_STOPS as u64 }>>,
    exhaustive_max_passengers: Option<Number<0, { MAX_EXHAUSTIVE_PASSENGERS as u64 }>>,
    occupancy: Option<Occupancy>,
    rounds: Option<Number<1, { MAX_ROUNDS as u64 }>>,
    rebalancing: Option<Switch>,
}

impl SimonettoConfig {
    /// Reads the settings: `preset = standalone|paper` first, then the other keys override it.
    ///
    /// # Errors
    /// As [`Settings::options`], or both `max_exact_stops` and `exhaustive_max_passengers`.
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        let o: SimonettoOptions = s.options()?;
        let mut c = match o.preset.unwrap_or(Preset::Standalone) {
            Preset::Paper => paper_config(),
            Preset::Standalone => SimonettoConfig::default(),
        };
        c.cost = o.cost.unwrap_or(c.cost);
        c.context = o.context.unwrap_or(c.context);
        c.max_candidates = o.max_candidates.map_or(c.max_candidates, |l| l.0);
        c.max_plan_stops = o.max_plan_stops.map_or(c.max_plan_stops, |l| l.0);
        c.exact = match (o.max_exact_stops, o.exhaustive_max_passengers) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "--set max_exact_stops",
                    "give either max_exact_stops or exhaustive_max_passengers, not both",
                ))
            }
            (Some(n), None) => ExactRule::Stops(n.get()),
            (None, Some(n)) => ExactRule::Passengers(n.get()),
            (None, None) => c.exact,
        };
        c.occupancy = o.occupancy.unwrap_or(c.occupancy);
        c.rounds = o.rounds.map_or(c.rounds, Number::get);
        c.rebalancing = o.rebalancing.map_or(c.rebalancing, Switch::on);
        Ok(c)
    }
}

/// The Simonetto matcher.
#[derive(Clone, Copy, Debug, Default)]
pub struct Simonetto {
    /// Its settings.
    pub config: SimonettoConfig,
}

impl Simonetto {
    /// Simonetto with `config`.
    pub fn new(config: SimonettoConfig) -> Self {
        Simonetto { config }
    }
}

/// One assignment round.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimonettoRound {
    /// Feasible links.
    pub links: usize,
    /// `[request, vehicle, cost]` per assigned link (at most one new request per vehicle).
    pub assigned: Vec<LinkRecord>,
}

/// What Simonetto writes into `details["simonetto"]`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimonettoDetails {
    /// The settings used.
    pub config: SimonettoConfig,
    /// Every assignment round run.
    pub rounds: Vec<SimonettoRound>,
    /// Insertion positions PathCost checked.
    pub positions_checked: u64,
}

impl Matcher for Simonetto {
    fn name(&self) -> &'static str {
        "simonetto"
    }

    /// No wall-clock limit of its own: `_budget` is ignored.
    fn run(&self, inst: &Instance, _budget: &Budget) -> Result<MatchOutcome, Error> {
        let cfg = self.config;
        let spec = LinkSpec {
            seat_count: cfg.occupancy == Occupancy::Count,
            reach: cfg.context,
            max_candidates: cfg.max_candidates,
            max_plan_stops: cfg.max_plan_stops,
            cost: cfg.cost.route_cost(),
            incremental: cfg.cost.incremental(),
            exact: cfg.exact,
        };
        let mut fleet = Fleet::new(inst);
        let mut phases = Phases::default();
        let mut stats = SearchStats::default();
        let mut pool: Vec<RequestId> = inst.pool().to_vec();
        let mut rounds = Vec::new();
        for _ in 0..cfg.rounds {
            if pool.is_empty() {
                break;
            }
            let (_, links) = phases.cost(|| step1::links(&fleet, &pool, spec, &mut stats));
            if links.is_empty() {
                break;
            }
            let (chosen, _) = phases
                .solution(|| step1::assign(pool.len(), inst.vehicles().len(), &links, AssignSolver::Hungarian))?;
            let mut assigned = vec![false; pool.len()];
            let mut record = Vec::new();
            for &k in &chosen {
                let l = &links[k];
                let r = pool[l.request];
                let seats = fleet.seats[l.vehicle.index()] + i64::from(inst.request(r).pax);
                let plan = phases.cost(|| step1::plan_of(&fleet, &pool, l, spec)).plan;
                let duration =
                    crate::routing::PlanView::new(inst, l.vehicle, &plan).map_or(0, |p| p.cost(RouteCost::Duration));
                fleet.set_plan(l.vehicle, plan, duration, seats);
                assigned[l.request] = true;
                record.push(LinkRecord(r.0, l.vehicle.0, l.cost));
            }
            rounds.push(SimonettoRound { links: links.len(), assigned: record });
            pool = pool.iter().zip(&assigned).filter(|(_, &a)| !a).map(|(&r, _)| r).collect();
        }
        let moves =
            if cfg.rebalancing { phases.solution(|| rebalance(inst, &fleet.plans, &pool))? } else { Vec::new() };
        let mut details = BTreeMap::new();
        let record = SimonettoDetails { config: cfg, rounds, positions_checked: stats.positions };
        details.insert("simonetto".into(), serde_json::to_value(record).expect("the details serialise"));
        Ok(MatchOutcome {
            plans: fleet.plans,
            holding: Holding::Own,
            timing: phases.timing(),
            // A heuristic without limits: it always runs to its end.
            termination: crate::model::Termination::Complete,
            details,
            rebalancing: moves,
        })
    }
}
