//! A researcher's own matcher in one file: nearest-vehicle greedy insertion, written against the
//! `Matcher` trait, then compared with GMOMatch and the proven batch optimum by the optimality-gap study
//! through the library API. Every plan it returns goes through the independent checker.
//!
//! ```text
//! cargo run --release --example custom_matcher
//! ```
//!
//! The guide is `docs/custom-matcher.md`; `tests/example_matcher.rs` tests this file's matcher.

use ridematch::matching::{Budget, MatchOutcome, Matcher};
use ridematch::model::{Instance, Limit, RequestId, Seconds, Stop, Termination, Timing};
use ridematch::routing::{insert_request, Holding, PlanView, RouteCost, SearchStats};
use ridematch::study::gap::{default_algorithms, default_families, run_with_matchers, Contender, GapConfig, GapStudy};
use ridematch::Error;
use std::collections::BTreeMap;
use std::time::Instant;

/// Nearest-vehicle greedy insertion: each pool request in id order goes into the vehicle whose cheapest
/// feasible insertion (Algorithm 1, keeping the plan's order) adds the least to its route cost; a
/// request no vehicle can take stays unserved. Assigned requests stay with their vehicles
/// ([`Holding::Own`]); no rebalancing. `O(|R| · |V| · L²)` for plans of up to `L` stops.
#[derive(Clone, Copy, Debug)]
pub struct GreedyInsertion {
    /// The route functional whose increase decides (route duration, as GMOMatch's default).
    pub cost: RouteCost,
}

impl Default for GreedyInsertion {
    fn default() -> Self {
        GreedyInsertion { cost: RouteCost::Duration }
    }
}

/// The cheapest insertion of one request: which vehicle (index), its cost increase, the new plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Choice {
    /// The vehicle's index in `inst.vehicles()`.
    pub vehicle: usize,
    /// Route cost after the insertion minus before.
    pub increase: Seconds,
    /// The vehicle's plan with the request inserted.
    pub plan: Vec<Stop>,
}

impl GreedyInsertion {
    /// The cheapest feasible insertion of `r` into any of `plans` (one per vehicle, each feasible), ties
    /// to the lowest vehicle index; `None` when no vehicle can take it.
    pub fn cheapest(&self, inst: &Instance, plans: &[Vec<Stop>], r: RequestId) -> Option<Choice> {
        let mut stats = SearchStats::default();
        let mut best: Option<Choice> = None;
        for (k, v) in inst.vehicles().iter().enumerate() {
            // A plan this matcher holds is feasible, so the view exists; skip the vehicle otherwise.
            let Some(view) = PlanView::new(inst, v.id, &plans[k]) else { continue };
            let Some(priced) = insert_request(&view, r, self.cost, &mut stats) else { continue };
            let increase = priced.cost - view.cost(self.cost);
            if best.as_ref().is_none_or(|b| increase < b.increase) {
                best = Some(Choice { vehicle: k, increase, plan: priced.plan });
            }
        }
        best
    }
}

impl Matcher for GreedyInsertion {
    fn name(&self) -> &'static str {
        "greedy-insertion"
    }

    /// Honours the budget's wall-clock limit: past the deadline the remaining requests stay unserved,
    /// and the termination says so ([`Termination::Cut`] by [`Limit::WallClockBudget`]); otherwise the
    /// heuristic ran to its end ([`Termination::Complete`]).
    fn run(&self, inst: &Instance, budget: &Budget) -> Result<MatchOutcome, Error> {
        let start = Instant::now();
        let deadline = budget.deadline(start);
        // Start from every vehicle's current plan: onboard and assigned passengers stay served.
        let mut plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
        let (mut inserted, mut cut_by_budget) = (0, false);
        for &r in inst.pool() {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                cut_by_budget = true;
                break;
            }
            if let Some(c) = self.cheapest(inst, &plans, r) {
                plans[c.vehicle] = c.plan;
                inserted += 1;
            }
        }
        let cost_s = start.elapsed().as_secs_f64();
        // Details are free-form diagnostics; how the run ended is the typed termination.
        let details = serde_json::json!({ "inserted": inserted });
        let termination =
            if cut_by_budget { Termination::cut([Limit::WallClockBudget]) } else { Termination::Complete };
        Ok(MatchOutcome {
            plans,
            holding: Holding::Own,
            // All of it is cost calculation; `solve` fills in the total.
            timing: Timing { cost_s, solution_s: 0.0, total_s: cost_s },
            termination,
            details: BTreeMap::from([("greedy_insertion".to_string(), details)]),
            rebalancing: Vec::new(),
        })
    }
}

/// The gap study on one tiny family (3 vehicles, 6 requests, half en route) with `instances` seeds:
/// GMOMatch from the built-ins, then [`GreedyInsertion`] through the library API.
///
/// # Errors
/// As `run_with_matchers`: a generator or matcher failure, or plans the checker rejects.
pub fn tiny_study(instances: usize) -> Result<GapStudy, Error> {
    let cfg = GapConfig {
        instances,
        // Any `Family` will do; this one is the default size sweep's 3 × 6.
        families: default_families().into_iter().filter(|f| f.name == "size 3x6").collect(),
        algorithms: default_algorithms().into_iter().filter(|a| a.label == "gmomatch").collect(),
        ..GapConfig::default()
    };
    let mine = GreedyInsertion::default();
    let contender = Contender { label: "greedy insertion", optimises: "route duration increase", matcher: &mine };
    run_with_matchers(&cfg, &[contender], &mut |_| {})
}

fn main() -> Result<(), Error> {
    let study = tiny_study(5)?;
    let pct = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |g| format!("{:.1}%", 100.0 * g));
    println!(
        "{:<18} {:>3} {:>11} {:>13} {:>13} {:>8}",
        "algorithm", "n", "served gap", "duration gap", "weighted gap", "optimal"
    );
    for a in &study.aggregates {
        println!(
            "{:<18} {:>3} {:>11} {:>13} {:>13} {:>8}",
            a.algorithm,
            a.instances,
            pct(a.served_gap.mean),
            pct(a.duration_gap.mean),
            pct(a.weighted_gap.mean),
            pct(a.share_optimal),
        );
    }

    // ---- The same matcher in a rolling-horizon simulation -------------------------------------------
    let summary = tiny_simulation()?;
    println!(
        "simulation ({}): {} of {} requests served ({}), {:.2} km per vehicle, wait {:.2} min, detour {:.2} min",
        summary.algorithm,
        summary.requests_served,
        summary.requests_total,
        // No service rate without requests.
        summary.service_rate.map_or("no request".into(), |r| format!("{:.1}%", 100.0 * r)),
        summary.vkt_km_per_vehicle,
        summary.wait_min,
        summary.detour_min
    );
    Ok(())
}

/// [`GreedyInsertion`] through a small simulation: 120 trips over 10 minutes on `downtown`, a quarter
/// shared, 10 vehicles of capacity 4, queue traffic. Every plan it returns is checked before it is
/// applied; the summary comes from the event log.
///
/// # Errors
/// A bad scenario, or plans the checker rejects (an internal error).
pub fn tiny_simulation() -> Result<ridematch::sim::Summary, Error> {
    tiny_simulation_with("")
}

/// [`tiny_simulation`] with `matcher` lines added to the scenario's `[matcher]` table (e.g.
/// `wall_clock_limits = true` and `budget_s = 0.001`).
///
/// # Errors
/// As [`tiny_simulation`].
pub fn tiny_simulation_with(matcher: &str) -> Result<ridematch::sim::Summary, Error> {
    let text = format!(
        r#"
        version = 1
        name = "example"
        [demand]
        trips = 120
        shared_share = 0.25
        start = "07:45"
        end = "07:55"
        [fleet]
        size = 10
        capacity = 4
        [matcher]
        {matcher}
    "#
    );
    let scenario = ridematch::sim::Scenario::parse(std::path::Path::new("(example)"), &text)?;
    let network = scenario.load_network()?;
    let events =
        ridematch::sim::simulate(&scenario, &network, &GreedyInsertion::default(), &mut ridematch::sim::Quiet)?;
    Ok(ridematch::sim::tables(&events)?.summary)
}
