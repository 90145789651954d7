//! The Simonetto, Monteil & Gambella (2019) baseline (BASELINES.md §2, SMG-LAP): context mapping, the
//! cost of adding one request to each candidate vehicle, and one linear assignment per update, so that
//! each vehicle takes at most one new request and assigned requests are final.

use super::rebalance::rebalance;
use super::step1::{self, AssignSolver, ExactRule, Fleet, LinkSpec, Reach};
use super::{
    MatchOutcome, Matcher, Phases, Settings, MAX_COUNT, MAX_EXACT_STOPS, MAX_EXHAUSTIVE_PASSENGERS, MAX_ROUNDS,
};
use crate::model::{Instance, RequestId};
use crate::routing::{Holding, RouteCost, SearchStats};
use crate::Error;
use serde_json::json;
use std::collections::BTreeMap;

/// Simonetto's settings (`ridematch solve --algo simonetto --set key=value`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimonettoConfig {
    /// `cost = delay|drive|duration|total`: incremental passenger delay (the stand-alone default),
    /// incremental drive time, incremental route duration, or the new plan's total route duration
    /// (GMOMatch's Step-1 cost, used when reproducing the paper).
    pub cost: RouteCost,
    /// Whether the link cost is the increase (`delay`, `drive`, `duration`) or the total (`total`).
    pub incremental: bool,
    /// `context = anchor|now`: reachability from the vehicle's anchor time (BASELINES.md §2.3) or from
    /// the update time (GMOMatch's search space).
    pub reach: Reach,
    /// `max_candidates = K|unlimited`: the K nearest candidates by pickup ETA.
    pub max_candidates: Option<usize>,
    /// `max_plan_stops = N|unlimited`: skip vehicles whose plan already has N stops.
    pub max_plan_stops: Option<usize>,
    /// `max_exact_stops = 8` (exhaustive when the new plan has at most that many stops), or, with
    /// `exhaustive_max_passengers = P`, GMOMatch's PathCost rule.
    pub exact: ExactRule,
    /// `occupancy = timeline|count`: count semantics adds GMOMatch's z0 filter (an empty seat).
    pub seat_count: bool,
    /// `rounds = 1`: assignment rounds per update (more is an extension, off when reproducing).
    pub rounds: usize,
    /// `rebalancing = off|on`.
    pub rebalancing: bool,
}

impl Default for SimonettoConfig {
    fn default() -> Self {
        SimonettoConfig {
            cost: RouteCost::Delay,
            incremental: true,
            reach: Reach::FromAnchor,
            max_candidates: None,
            max_plan_stops: None,
            exact: ExactRule::Stops(8),
            seat_count: false,
            rounds: 1,
            rebalancing: false,
        }
    }
}

/// The paper's configuration (SPEC §3): GMOMatch's Step-1 search space, cost (total route duration),
/// PathCost rule and z0, i.e. "Step 1 contains every stage of Simonetto's method".
pub fn paper_config() -> SimonettoConfig {
    SimonettoConfig {
        cost: RouteCost::Duration,
        incremental: false,
        reach: Reach::FromNow,
        exact: ExactRule::Passengers(2),
        seat_count: true,
        ..SimonettoConfig::default()
    }
}

/// The settings keys Simonetto reads.
pub const SETTINGS: [&str; 10] = [
    "preset",
    "cost",
    "context",
    "max_candidates",
    "max_plan_stops",
    "max_exact_stops",
    "exhaustive_max_passengers",
    "occupancy",
    "rounds",
    "rebalancing",
];

impl SimonettoConfig {
    /// Reads the settings: `preset = standalone|paper` first, then the other keys override it.
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        s.reject_unknown(&SETTINGS)?;
        let mut c = match s.choice("preset", &["standalone", "paper"], "standalone")? {
            "paper" => paper_config(),
            _ => SimonettoConfig::default(),
        };
        if let Some(cost) = s.get("cost") {
            (c.cost, c.incremental) = match s.choice("cost", &["delay", "drive", "duration", "total"], cost)? {
                "delay" => (RouteCost::Delay, true),
                "drive" => (RouteCost::Drive, true),
                "duration" => (RouteCost::Duration, true),
                _ => (RouteCost::Duration, false),
            };
        }
        if s.get("context").is_some() {
            c.reach = match s.choice("context", &["anchor", "now"], "anchor")? {
                "now" => Reach::FromNow,
                _ => Reach::FromAnchor,
            };
        }
        c.max_candidates = s.limit("max_candidates", c.max_candidates, MAX_COUNT)?;
        c.max_plan_stops = s.limit("max_plan_stops", c.max_plan_stops, MAX_COUNT)?;
        match (s.get("max_exact_stops"), s.get("exhaustive_max_passengers")) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "--set max_exact_stops",
                    "give either max_exact_stops or exhaustive_max_passengers, not both",
                ))
            }
            (Some(_), None) => c.exact = ExactRule::Stops(s.number("max_exact_stops", 8, 0..=MAX_EXACT_STOPS)?),
            (None, Some(_)) => {
                c.exact =
                    ExactRule::Passengers(s.number("exhaustive_max_passengers", 2, 0..=MAX_EXHAUSTIVE_PASSENGERS)?)
            }
            (None, None) => {}
        }
        if s.get("occupancy").is_some() {
            c.seat_count = s.choice("occupancy", &["timeline", "count"], "timeline")? == "count";
        }
        c.rounds = s.number("rounds", c.rounds, 1..=MAX_ROUNDS)?;
        if c.rounds == 0 {
            return Err(Error::invalid("--set rounds", "must be at least 1"));
        }
        c.rebalancing = s.choice("rebalancing", &["off", "on"], if c.rebalancing { "on" } else { "off" })? == "on";
        Ok(c)
    }

    fn as_json(&self) -> serde_json::Value {
        json!({
            "cost": format!("{:?}", self.cost).to_lowercase(),
            "incremental": self.incremental,
            "context": match self.reach { Reach::FromNow => "now", Reach::FromAnchor => "anchor" },
            "max_candidates": self.max_candidates,
            "max_plan_stops": self.max_plan_stops,
            "exact": format!("{:?}", self.exact),
            "occupancy": if self.seat_count { "count" } else { "timeline" },
            "rounds": self.rounds,
            "rebalancing": self.rebalancing,
        })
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

impl Matcher for Simonetto {
    fn name(&self) -> &'static str {
        "simonetto"
    }

    fn run(&self, inst: &Instance) -> Result<MatchOutcome, Error> {
        let cfg = self.config;
        let spec = LinkSpec {
            seat_count: cfg.seat_count,
            reach: cfg.reach,
            max_candidates: cfg.max_candidates,
            max_plan_stops: cfg.max_plan_stops,
            cost: cfg.cost,
            incremental: cfg.incremental,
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
                record.push(json!([r.0, l.vehicle.0, l.cost]));
            }
            rounds.push(json!({ "links": links.len(), "assigned": record }));
            pool = pool.iter().zip(&assigned).filter(|(_, &a)| !a).map(|(&r, _)| r).collect();
        }
        let moves =
            if cfg.rebalancing { phases.solution(|| rebalance(inst, &fleet.plans, &pool))? } else { Vec::new() };
        let mut details = BTreeMap::new();
        details.insert(
            "simonetto".into(),
            json!({ "config": cfg.as_json(), "rounds": rounds, "positions_checked": stats.positions }),
        );
        Ok(MatchOutcome {
            plans: fleet.plans,
            holding: Holding::Own,
            timing: phases.timing(),
            details,
            rebalancing: moves,
        })
    }
}
