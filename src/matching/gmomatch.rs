//! GMOMatch (Meshkani & Farooq, §3.2–3.4; docs/gmomatch.md): per update, main iterations of Step 1 (one-to-one
//! request–vehicle assignment) and Step 2 (maximum-weight matching on the vehicle graph to merge
//! riders), until no request is left or Step 1 finds no feasible link.

use super::rebalance::rebalance;
use super::settings::{Limit as CountLimit, Number, Switch};
use super::step1::{self, ExactRule, Fleet, LinkSpec, Reach};
use super::{Budget, MatchOutcome, Matcher, Phases, Settings, MAX_COUNT, MAX_EXHAUSTIVE_PASSENGERS};
use crate::model::{Instance, Limit, RequestId, Seconds, Termination, VehicleId};
use crate::routing::{merge_cost, merge_tour, Holding, PlanView, RouteCost, SearchStats};
use crate::Error;
use ridematch_solvers::matching::{max_weight_matching, Objective, WeightedGraph};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Link cost of Step 1 and Step 2 (default: total).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostMode {
    /// `c_rv` = the new plan's route duration; `c_vv'` = `v'`'s route duration after the merge.
    Total,
    /// The increase in route duration (Step 2: in the two vehicles' total).
    Marginal,
}

/// Edge weights of the Step-2 matching.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MergeWeight {
    /// [D] Maximum cardinality, then minimum total `c_vv'` (the paper negates costs; without forcing
    /// cardinality a minimum-cost matching would be empty).
    MaxCardinality,
    /// Weight `c_v + c_v' − c_vv'` (time saved), plain maximum weight, merges saving nothing dropped.
    Savings,
}

/// How Step 1 solves assignment problem (5): the assignment shared with Simonetto's baseline.
pub use super::step1::AssignSolver as Step1Solver;

/// How z0 (an empty seat) and z3' (free seats) count occupancy (shared with Simonetto's baseline).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Occupancy {
    /// [D] Paper semantics: onboard + scheduled passengers (seats) against the capacity: a party of
    /// `pax` is offered only to a vehicle with `pax` free seats (z0), and moved only into one (z3').
    Count,
    /// Time-varying: no count filter; PathCost enforces the capacity along the route's timeline, so a
    /// vehicle that will drop riders before it picks new ones up can take more.
    Timeline,
}

/// GMOMatch's settings (`ridematch solve --algo gmomatch --set key=value`), written into the
/// solution's details as they were used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GmoConfig {
    /// `cost = total|marginal` (default `total`).
    pub cost: CostMode,
    /// `merge_weight = max-cardinality|savings` (default `max-cardinality`).
    pub merge_weight: MergeWeight,
    /// `step1 = hungarian|lp` (default `hungarian`).
    pub step1: Step1Solver,
    /// `occupancy = count|timeline` (default `count`).
    pub occupancy: Occupancy,
    /// `exhaustive_max_passengers = 0..=4` (default 2, [`MAX_EXHAUSTIVE_PASSENGERS`]): PathCost is
    /// exhaustive up to this many scheduled passengers.
    pub exhaustive_max_passengers: usize,
    /// `max_candidates = 1..=10^7|unlimited` (default unlimited, [`MAX_COUNT`]): keep the K candidate
    /// vehicles with the smallest pickup ETA.
    pub max_candidates: Option<usize>,
    /// `step2 = on|off` (default on).
    pub step2: bool,
    /// `max_iterations = 1..=10^7|unlimited` (default unlimited): cap on main iterations.
    pub max_iterations: Option<usize>,
    /// `rebalancing = off|on` (default off): send idle vehicles toward the origins of the requests left
    /// unserved (as Simonetto's option; not part of the paper's method).
    #[serde(default)]
    pub rebalancing: bool,
}

impl Default for GmoConfig {
    fn default() -> Self {
        GmoConfig {
            cost: CostMode::Total,
            merge_weight: MergeWeight::MaxCardinality,
            step1: Step1Solver::Hungarian,
            occupancy: Occupancy::Count,
            exhaustive_max_passengers: 2,
            max_candidates: None,
            step2: true,
            max_iterations: None,
            rebalancing: false,
        }
    }
}

/// GMOMatch's options as `--set` gives them (each documented on [`GmoConfig`]'s field of that name);
/// an unknown key is refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GmoOptions {
    cost: Option<CostMode>,
    merge_weight: Option<MergeWeight>,
    step1: Option<Step1Solver>,
    occupancy: Option<Occupancy>,
    exhaustive_max_passengers: Option<Number<0, { MAX_EXHAUSTIVE_PASSENGERS as u64 }>>,
    max_candidates: Option<CountLimit<{ MAX_COUNT as u64 }>>,
    step2: Option<Switch>,
    max_iterations: Option<CountLimit<{ MAX_COUNT as u64 }>>,
    rebalancing: Option<Switch>,
}

impl GmoConfig {
    /// Reads the settings over the defaults; unknown keys and values are errors.
    ///
    /// # Errors
    /// As [`Settings::options`].
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        let o: GmoOptions = s.options()?;
        let d = GmoConfig::default();
        Ok(GmoConfig {
            cost: o.cost.unwrap_or(d.cost),
            merge_weight: o.merge_weight.unwrap_or(d.merge_weight),
            step1: o.step1.unwrap_or(d.step1),
            occupancy: o.occupancy.unwrap_or(d.occupancy),
            exhaustive_max_passengers: o.exhaustive_max_passengers.map_or(d.exhaustive_max_passengers, Number::get),
            max_candidates: o.max_candidates.map_or(d.max_candidates, |l| l.0),
            step2: o.step2.map_or(d.step2, Switch::on),
            max_iterations: o.max_iterations.map_or(d.max_iterations, |l| l.0),
            rebalancing: o.rebalancing.map_or(d.rebalancing, Switch::on),
        })
    }

    /// How Step 1 builds and prices its links under these settings.
    pub(crate) fn step1_spec(&self) -> LinkSpec {
        LinkSpec {
            seat_count: self.occupancy == Occupancy::Count,
            reach: Reach::FromNow,
            max_candidates: self.max_candidates,
            max_plan_stops: None,
            cost: RouteCost::Duration,
            incremental: self.cost == CostMode::Marginal,
            exact: ExactRule::Passengers(self.exhaustive_max_passengers),
        }
    }
}

/// The GMOMatch matcher.
#[derive(Clone, Copy, Debug, Default)]
pub struct GmoMatch {
    /// Its settings.
    pub config: GmoConfig,
}

impl GmoMatch {
    /// GMOMatch with `config`.
    pub fn new(config: GmoConfig) -> Self {
        GmoMatch { config }
    }
}

/// Why the main loop stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// `R = ∅`: every pool request is assigned.
    NoRequests,
    /// Step 1 found no feasible link (`L = ∅`).
    NoFeasibleLink,
    /// The `max_iterations` cap.
    MaxIterations,
}

/// A chosen link `[request, vehicle, cost]`: Step 1's `(r, v, c_rv)`, or Step 2's `(v, v', c_vv')`
/// (the riders of `v` move into `v'`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinkRecord(pub u32, pub u32, pub Seconds);

/// Step 1 of one main iteration.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Step1Record {
    /// Feasible links `|L|`.
    pub links: usize,
    /// The assignment: `[request, vehicle, c_rv]` per assigned link, in assignment order.
    pub assigned: Vec<LinkRecord>,
}

/// One Step-2 round (Step 2 repeats until the vehicle graph has no link or the matching is empty).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Step2Round {
    /// Links of the vehicle graph `G_v`.
    pub links: usize,
    /// The merges: `[from, to, c_vv']` per matched link, by increasing vehicle pair.
    pub merges: Vec<LinkRecord>,
}

/// One main iteration: Step 1, then the Step-2 rounds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// Step 1.
    pub step1: Step1Record,
    /// Step 2's rounds (empty with `step2 = off`).
    pub step2: Vec<Step2Round>,
}

/// What GMOMatch writes into `details["gmomatch"]`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GmoDetails {
    /// The settings used.
    pub config: GmoConfig,
    /// Why the main loop stopped.
    pub stop_reason: StopReason,
    /// Main iterations run (`iterations.len()`).
    pub main_iterations: usize,
    /// Every main iteration.
    pub iterations: Vec<IterationRecord>,
    /// Insertion positions PathCost checked (all iterations, Steps 1 and 2).
    pub positions_checked: u64,
    /// Step-1 assignments that `step1 = lp` left to the Hungarian solver (the LP point was not integral).
    pub step1_lp_fallbacks: usize,
}

impl Matcher for GmoMatch {
    fn name(&self) -> &'static str {
        "gmomatch"
    }

    /// No wall-clock limit of its own: `_budget` is ignored.
    fn run(&self, inst: &Instance, _budget: &Budget) -> Result<MatchOutcome, Error> {
        let cfg = self.config;
        let spec = cfg.step1_spec();
        let solver = cfg.step1;
        let mut st = Fleet::new(inst);
        let mut phases = Phases::default();
        let mut stats = SearchStats::default();
        let mut pool: Vec<RequestId> = inst.pool().to_vec();
        let mut iterations = Vec::new();
        let mut lp_fallbacks = 0usize;
        let stop = loop {
            if pool.is_empty() {
                break StopReason::NoRequests;
            }
            if cfg.max_iterations.is_some_and(|m| iterations.len() >= m) {
                break StopReason::MaxIterations;
            }
            // Fold-in: plans already hold last iteration's R_v; every R_v starts empty again, and z1'
            // "idle" means no passenger at all before this iteration.
            let idle: Vec<bool> = st.plans.iter().map(Vec::is_empty).collect();

            // ---- Step 1 ----
            let (feasible_sets, links) = phases.cost(|| step1::links(&st, &pool, spec, &mut stats));
            if links.is_empty() {
                break StopReason::NoFeasibleLink;
            }
            let (chosen, fallback) =
                phases.solution(|| step1::assign(pool.len(), inst.vehicles().len(), &links, solver))?;
            lp_fallbacks += usize::from(fallback);
            let Step1Output { mut members, assigned, record: step1_record } =
                apply_step1(&mut st, &pool, &links, &chosen, spec, &mut phases);

            // ---- Step 2 ----
            let mut rounds = Vec::new();
            if cfg.step2 {
                loop {
                    let merges =
                        step2_round(&mut st, &mut members, &idle, &feasible_sets, &pool, cfg, &mut phases, &mut stats);
                    let Some(round) = merges else { break };
                    rounds.push(round);
                }
            }
            iterations.push(IterationRecord {
                step1: Step1Record { links: links.len(), assigned: step1_record },
                step2: rounds,
            });
            pool = pool.iter().zip(&assigned).filter(|(_, &a)| !a).map(|(&r, _)| r).collect();
        };
        let record = GmoDetails {
            config: cfg,
            stop_reason: stop,
            main_iterations: iterations.len(),
            iterations,
            positions_checked: stats.positions,
            step1_lp_fallbacks: lp_fallbacks,
        };
        // Rebalancing (off by default): idle vehicles toward the requests still unserved.
        let moves = if cfg.rebalancing { phases.solution(|| rebalance(inst, &st.plans, &pool))? } else { Vec::new() };
        let mut details = BTreeMap::new();
        details.insert("gmomatch".into(), serde_json::to_value(record).expect("the details serialise"));
        // A heuristic: complete when it ran to its end, cut when the iteration cap stopped it.
        let termination = match stop {
            StopReason::MaxIterations => Termination::cut([Limit::IterationCap]),
            StopReason::NoRequests | StopReason::NoFeasibleLink => Termination::Complete,
        };
        Ok(MatchOutcome {
            plans: st.plans,
            holding: Holding::Own,
            timing: phases.timing(),
            termination,
            details,
            rebalancing: moves,
        })
    }
}

/// Step 1's assignment applied to the fleet: each chosen vehicle takes its request's plan.
pub(crate) struct Step1Output {
    /// `R_v` of every vehicle (by vehicle index).
    pub members: Vec<Vec<RequestId>>,
    /// Whether each pool request (by pool index) was assigned.
    pub assigned: Vec<bool>,
    /// `[request, vehicle, c_rv]` of each assigned link.
    pub record: Vec<LinkRecord>,
}

/// Gives every chosen link's vehicle its new plan (the same search that priced the link).
pub(crate) fn apply_step1(
    st: &mut Fleet<'_>,
    pool: &[RequestId],
    links: &[step1::Link],
    chosen: &[usize],
    spec: LinkSpec,
    phases: &mut Phases,
) -> Step1Output {
    let inst = st.inst;
    let mut members: Vec<Vec<RequestId>> = vec![Vec::new(); inst.vehicles().len()];
    let mut record = Vec::new();
    let mut assigned = vec![false; pool.len()];
    for &k in chosen {
        let link = &links[k];
        let r = pool[link.request];
        let v = link.vehicle;
        let seats = st.seats[v.index()] + i64::from(inst.request(r).pax);
        let priced = phases.cost(|| step1::plan_of(st, pool, link, spec));
        st.set_plan(v, priced.plan, priced.cost, seats);
        members[v.index()].push(r);
        assigned[link.request] = true;
        record.push(LinkRecord(r.0, v.0, link.cost));
    }
    Step1Output { members, assigned, record }
}

/// An undirected link of the vehicle graph, in the cheaper direction: `from` moves its riders into `to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct VehicleLink {
    /// `c_vv'` (as [`CostMode`] says).
    pub cost: Seconds,
    /// The vehicle whose riders move.
    pub from: VehicleId,
    /// The vehicle that takes them.
    pub to: VehicleId,
    /// `to`'s route duration after the merge.
    pub duration: Seconds,
}

/// The vehicle graph `G_v` under z1'–z3' and the feasible-set rule, `c_vv'` from Algorithm 2, reduced to
/// undirected links keyed by `(min id, max id)`, each keeping its cheaper direction.
pub(crate) fn vehicle_graph(
    st: &Fleet<'_>,
    members: &[Vec<RequestId>],
    idle: &[bool],
    feasible_sets: &[Vec<VehicleId>],
    pool: &[RequestId],
    cfg: GmoConfig,
    stats: &mut SearchStats,
) -> BTreeMap<(VehicleId, VehicleId), VehicleLink> {
    let inst = st.inst;
    let pool_index = |r: RequestId| pool.binary_search(&r).expect("members come from the pool");
    let nodes: Vec<VehicleId> =
        (0..members.len()).filter(|&v| !members[v].is_empty()).map(|v| VehicleId(v as u32)).collect();
    let mut views: BTreeMap<VehicleId, Option<PlanView<'_>>> = BTreeMap::new();
    let mut edges: BTreeMap<(VehicleId, VehicleId), VehicleLink> = BTreeMap::new();
    for &v in &nodes {
        if !idle[v.index()] {
            continue; // z1': only idle vehicles move their riders
        }
        let sets: Vec<&Vec<VehicleId>> = members[v.index()].iter().map(|&r| &feasible_sets[pool_index(r)]).collect();
        for &to in sets[0] {
            if to == v || members[to.index()].is_empty() {
                continue;
            }
            if st.seats[v.index()] > st.seats[to.index()] {
                continue; // z2': fewer occupants move to more
            }
            let moved: i64 = members[v.index()].iter().map(|&r| i64::from(inst.request(r).pax)).sum();
            if cfg.occupancy == Occupancy::Count && moved > st.free_seats(to) {
                continue; // z3': enough free seats
            }
            if !sets[1..].iter().all(|s| s.binary_search(&to).is_ok()) {
                continue; // v' must be a feasible vehicle of every r ∈ R_v
            }
            let view = views.entry(to).or_insert_with(|| PlanView::new(inst, to, &st.plans[to.index()]));
            let Some(view) = view.as_ref() else { continue };
            let Some(duration) = merge_cost(view, &st.plans[v.index()], RouteCost::Duration, stats) else {
                continue;
            };
            let cost = match cfg.cost {
                CostMode::Total => duration,
                CostMode::Marginal => duration - st.duration[v.index()] - st.duration[to.index()],
            };
            let key = (v.min(to), v.max(to));
            let better = edges.get(&key).is_none_or(|e| (cost, v, to) < (e.cost, e.from, e.to));
            if better {
                edges.insert(key, VehicleLink { cost, from: v, to, duration });
            }
        }
    }
    edges
}

/// One Step-2 round: the vehicle graph under z1'–z3' and the feasible-set rule, `c_vv'` from
/// Algorithm 2, the undirected reduction keeping the cheaper direction, the matching, and the merges.
/// `None` when the vehicle graph has no link.
#[allow(clippy::too_many_arguments)]
fn step2_round(
    st: &mut Fleet<'_>,
    members: &mut [Vec<RequestId>],
    idle: &[bool],
    feasible_sets: &[Vec<VehicleId>],
    pool: &[RequestId],
    cfg: GmoConfig,
    phases: &mut Phases,
    stats: &mut SearchStats,
) -> Option<Step2Round> {
    let inst = st.inst;
    let edges = phases.cost(|| vehicle_graph(st, members, idle, feasible_sets, pool, cfg, stats));
    if edges.is_empty() {
        return None;
    }
    let matched = phases.solution(|| match_vehicle_graph(st, &edges, cfg.merge_weight));
    if matched.is_empty() {
        return None;
    }
    let mut record = Vec::new();
    for VehicleLink { cost, from, to, .. } in matched {
        // The merged plan: the same deterministic search that priced the link.
        let priced = phases.cost(|| {
            let view = PlanView::new(inst, to, &st.plans[to.index()]).expect("a linked vehicle has a feasible plan");
            merge_tour(&view, &st.plans[from.index()], RouteCost::Duration, &mut SearchStats::default())
                .expect("a link's merge is feasible")
        });
        let moved = std::mem::take(&mut members[from.index()]);
        let seats = st.seats[to.index()] + st.seats[from.index()];
        members[to.index()].extend(moved);
        st.set_plan(to, priced.plan, priced.cost, seats);
        st.set_plan(from, Vec::new(), 0, 0);
        record.push(LinkRecord(from.0, to.0, cost));
    }
    Some(Step2Round { links: edges.len(), merges: record })
}

/// The Step-2 matching of the vehicle graph (Edmonds' blossom) under `merge_weight`: the chosen links, by
/// increasing key.
pub(crate) fn match_vehicle_graph(
    st: &Fleet<'_>,
    edges: &BTreeMap<(VehicleId, VehicleId), VehicleLink>,
    merge_weight: MergeWeight,
) -> Vec<VehicleLink> {
    let mut ids: Vec<VehicleId> = edges.keys().flat_map(|&(a, b)| [a, b]).collect();
    ids.sort_unstable();
    ids.dedup();
    let at = |v: VehicleId| ids.binary_search(&v).expect("endpoint");
    let list: Vec<&VehicleLink> = edges.values().collect();
    let (objective, weighted): (Objective, Vec<(usize, usize, i64, usize)>) = match merge_weight {
        MergeWeight::MaxCardinality => {
            let max = list.iter().map(|e| e.cost).max().unwrap_or(0);
            // Weight `max − c + 1 > 0`: among maximum-cardinality matchings (all the same size) the
            // heaviest is the one of least total cost.
            let w = |c: Seconds| max - c + 1;
            let edges = list.iter().enumerate().map(|(k, e)| (at(e.from), at(e.to), w(e.cost), k)).collect();
            (Objective::MaxCardinalityThenWeight, edges)
        }
        MergeWeight::Savings => {
            let edges = list
                .iter()
                .enumerate()
                .filter_map(|(k, e)| {
                    let saving = st.duration[e.from.index()] + st.duration[e.to.index()] - e.duration;
                    (saving > 0).then_some((at(e.from), at(e.to), saving, k))
                })
                .collect();
            (Objective::MaxWeight, edges)
        }
    };
    let graph_edges: Vec<(usize, usize, i64)> = weighted.iter().map(|e| (e.0, e.1, e.2)).collect();
    let graph = WeightedGraph::new(ids.len(), &graph_edges).expect("valid vehicle graph");
    let m = max_weight_matching(&graph, objective);
    let mut chosen: Vec<usize> = m.pairs().iter().map(|&(u, _)| weighted[m.mate_edge[u].expect("matched")].3).collect();
    chosen.sort_unstable();
    chosen.into_iter().map(|k| *list[k]).collect()
}
