//! The rolling-horizon loop (docs/simulation.md): requests revealed over time, a batch and a matcher call
//! every Δ seconds, vehicles moving between updates. It reads like the timeline:
//!
//! 1. at each request time a shared request is revealed (its direct time frozen under the estimates in
//!    force) and each private vehicle departs;
//! 2. at each update `t_k = start + k·Δ`: open requests with `t_k > q_r` expire; the routing agent's
//!    estimates rebuild the oracle; the batch is built from the open and held requests and every
//!    vehicle's anchor (late commitments widened); the matcher's plans, checked, replace the old ones;
//!    idle vehicles rebalance where the matcher asks; every vehicle's path is recomputed;
//! 3. between updates vehicles drive link by link, serve their stops (waiting for `e_r`, dwelling).
//!
//! The run ends at the first update when every request is served or expired, every shared vehicle is
//! empty and every private vehicle has arrived, or at the time cap. Everything is logged as
//! [`Event`]s; the indicators come from the log.
//!
//! [`simulate`] runs a scenario as its file says; [`simulate_with`] takes the trips and the traffic
//! model from the caller (any [`TrafficModel`]).

use crate::batch::{build_live_batch, LiveRequest, LiveVehicle};
use crate::generate::{DemandModel, Gravity, OdSampler};
use crate::matching::{Budget, Matcher, Settings, StatusQuo};
use crate::model::{Instance, NodeId, Solution, Stop, StopKind};
use crate::network::{LoadedNetwork, RoadNetwork, TravelTimes};
use crate::sim::demand::{draw_trips, DemandSpec, Trip};
use crate::sim::events::{CsvDemand, EndCounts, EndReason, EndTotals, Event, UpdateStatus, WallTime};
use crate::sim::fleet::{Activity, FleetVehicle};
use crate::sim::ids::{LinkId, RequestKey, VehicleKey};
use crate::sim::scenario::{clock_text, OdModel, Placement, Scenario};
use crate::sim::traffic::{AgentId, Arrival, Millis, Position, TrafficMode, TrafficModel, Traversal, MS};
use crate::units::Seconds;
use crate::Error;
use rand::distributions::{Distribution, WeightedIndex};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};
use std::sync::Arc;
use std::time::Instant;

/// Watches a run: sees every batch with its checked solution, and the progress. The simulator itself
/// does no I/O; an observer may (the command line dumps batches and draws a progress bar).
pub trait Observer {
    /// Called after every matcher call with the update's index, batch (its file carries the link times
    /// in force under traffic) and checked solution.
    ///
    /// # Errors
    /// Any error stops the run with it.
    fn batch(&mut self, _update: usize, _instance: &Instance, _solution: &Solution) -> Result<(), Error> {
        Ok(())
    }

    /// Called after every update with the simulated time and the last reveal's time.
    fn progress(&mut self, _now_s: Seconds, _last_reveal_s: Seconds) {}
}

/// An observer that watches nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl Observer for Quiet {}

/// The matcher a scenario names, configured by its options. Unless the scenario asks for wall-clock
/// limits, Alonso-Mora runs with `preset=deterministic` (work limits only) and no wall-clock option is
/// accepted (nor Alonso-Mora's `preset=published`, which has wall-clock budgets), so that a run is
/// reproducible.
///
/// # Errors
/// An unknown algorithm or option, or a wall-clock option or preset without
/// `matcher.wall_clock_limits = true`.
pub fn scenario_matcher(scenario: &Scenario) -> Result<Box<dyn Matcher>, Error> {
    let mut items = scenario.option_items();
    if !scenario.matcher.wall_clock_limits {
        if let Some(k) =
            scenario.matcher.options.keys().find(|k| k.ends_with("time_limit_s") || k.ends_with("budget_s"))
        {
            return Err(Error::invalid(
                format!("matcher.options.{}", crate::error::clip(k)),
                "a wall-clock limit makes a run irreproducible: set matcher.wall_clock_limits = true to use it",
            ));
        }
        if scenario.algorithm() == crate::matching::Algorithm::AlonsoMora {
            match scenario.matcher.options.get("preset") {
                None => items.insert(0, "preset=deterministic".into()),
                // The published preset brings wall-clock budgets of its own.
                Some(p) if p.as_str() == Some("published") => {
                    return Err(Error::invalid(
                        "matcher.options.preset",
                        "'published' has wall-clock budgets, which make a run irreproducible: use \
                         'deterministic' or 'exact', or set matcher.wall_clock_limits = true",
                    ))
                }
                Some(_) => {}
            }
        }
    }
    let settings = Settings::parse(&items).map_err(|e| Error::invalid("matcher.options", e.to_string()))?;
    // A setting the matcher refuses is named as the scenario's option (`matcher.options.KEY`).
    scenario.algorithm().matcher(&settings).map_err(|e| match e {
        Error::Invalid { field, msg } => match field.strip_prefix("--set ") {
            Some(key) => Error::invalid(format!("matcher.options.{key}"), msg),
            None => Error::invalid("matcher.algo", format!("{field}: {msg}")),
        },
        e => Error::invalid("matcher.algo", e.to_string()),
    })
}

/// The demand a scenario describes on `network`, as OD slices (for a scenario that draws its trips,
/// not one that lists them).
///
/// # Errors
/// `od = "network"` on a network without OD demand; no OD pair qualifies; `demand.trips` or
/// `demand.shared_share` missing.
pub fn demand_spec(scenario: &Scenario, network: &LoadedNetwork, free_flow: &TravelTimes) -> Result<DemandSpec, Error> {
    let d = &scenario.demand;
    let model =
        match d.od {
            OdModel::Gravity => DemandModel::Gravity(Gravity { scale_s: d.gravity_scale_s }),
            OdModel::Uniform => DemandModel::Uniform,
            OdModel::Network => DemandModel::Od(network.od.clone().ok_or_else(|| {
                Error::invalid("demand.od", format!("network '{}' has no OD demand", scenario.network))
            })?),
        };
    let sampler = OdSampler::new(&network.network, free_flow, &model).map_err(|e| e.within("demand.od"))?;
    let (start, end) = scenario.loading_window();
    let slices = ((end - start) as f64 / scenario.slice_s() as f64).ceil() as usize;
    let weights = if d.slice_weights.is_empty() { vec![1.0; slices] } else { d.slice_weights.clone() };
    let spec = DemandSpec {
        cells: sampler.cells(),
        start,
        slice_s: scenario.slice_s(),
        slices: weights,
        trips: d.trips.ok_or_else(|| Error::invalid("demand.trips", "missing"))?,
        shared_share: d.shared_share.ok_or_else(|| Error::invalid("demand.shared_share", "missing"))?,
        pax: d.pax,
    };
    spec.validate()?;
    Ok(spec)
}

/// The shared trips of a scenario's `demand.requests_csv`: the requests of `network.requests` whose
/// time lies in the loading window, in time order (ids from 0), with what the import dropped.
///
/// # Errors
/// The network was loaded without the requests ([`Scenario::load_network`] reads them), or no request
/// falls in the window.
fn csv_trips(scenario: &Scenario, network: &LoadedNetwork, file: &str) -> Result<(Vec<Trip>, CsvDemand), Error> {
    let import = network.requests.as_deref().ok_or_else(|| {
        Error::invalid("demand.requests_csv", "the network was loaded without its requests (Scenario::load_network)")
    })?;
    let (start, end) = scenario.loading_window();
    let trips: Vec<Trip> = import
        .requests
        .iter()
        .filter(|r| (start..end).contains(&r.time_s))
        .enumerate()
        .map(|(i, r)| Trip {
            id: i as u32,
            origin: r.origin,
            destination: r.destination,
            time: r.time_s,
            shared: true,
            pax: r.pax,
        })
        .collect();
    if trips.is_empty() {
        let span = match (import.requests.first(), import.requests.last()) {
            (Some(a), Some(b)) => {
                format!("its kept requests run from {} to {}", clock_text(a.time_s), clock_text(b.time_s))
            }
            _ => "it keeps no request".into(),
        };
        return Err(Error::invalid(
            "demand.requests_csv",
            format!(
                "no request of {file} falls in the loading window [{}, {}): {span}",
                scenario.demand.start, scenario.demand.end
            ),
        ));
    }
    let counts = CsvDemand {
        file: file.to_string(),
        rows: import.rows,
        outside: import.outside,
        same_node: import.same_node,
        out_of_order: import.out_of_order,
        kept: import.requests.len(),
        in_window: trips.len(),
    };
    Ok((trips, counts))
}

/// Σ weight per origin node.
fn origin_weights(weighted: impl Iterator<Item = (NodeId, f64)>) -> BTreeMap<NodeId, f64> {
    let mut by_origin: BTreeMap<NodeId, f64> = BTreeMap::new();
    for (o, w) in weighted {
        *by_origin.entry(o).or_default() += w;
    }
    by_origin
}

/// The trips of a run, with what the fleet placement and the log need to know of them.
#[derive(Clone, Debug, Default)]
pub struct Demand {
    /// Every trip, shared and private; trip `i` has id `i`.
    pub trips: Vec<Trip>,
    /// The weight of each origin node for `fleet.placement = "demand"` (the OD cells' weights for drawn
    /// trips, one per shared trip otherwise).
    pub origin_weights: BTreeMap<NodeId, f64>,
    /// What the import of `demand.requests_csv` counted, for the log.
    pub csv: Option<CsvDemand>,
}

impl Demand {
    /// The given trips (ids `0, 1, …` in order), the fleet placed by their shared origins.
    pub fn from_trips(trips: Vec<Trip>) -> Self {
        let origin_weights = origin_weights(trips.iter().filter(|t| t.shared).map(|t| (t.origin, 1.0)));
        Demand { trips, origin_weights, csv: None }
    }

    /// Checks the trips against `net`: ids in order, nodes of the network, finite weights `≥ 0`.
    fn check(&self, net: &RoadNetwork) -> Result<(), Error> {
        for (i, t) in self.trips.iter().enumerate() {
            let field = || format!("trips[{i}]");
            if t.id as usize != i {
                return Err(Error::invalid(field(), format!("id {} where {i} was expected (ids run 0, 1, …)", t.id)));
            }
            if let Some(n) = [t.origin, t.destination].into_iter().find(|&n| !net.contains(n)) {
                return Err(Error::invalid(field(), format!("{n} is not a node of network '{}'", net.name())));
            }
        }
        let bad = |(&n, &w): (&NodeId, &f64)| !(net.contains(n) && w.is_finite() && w >= 0.0);
        if let Some((n, w)) = self.origin_weights.iter().find(|&e| bad(e)) {
            return Err(Error::invalid(
                "origin_weights",
                format!("{n} with weight {w}: each must be a node of the network with a finite weight >= 0"),
            ));
        }
        Ok(())
    }
}

/// The trips `scenario` describes on `network`: read from `demand.requests_csv`, listed in
/// `[[demand.trip]]`, or drawn from its OD model with its seed. `free_flow` is the network's free-flow
/// oracle.
///
/// # Errors
/// A demand that cannot be drawn or read on the network (see [`demand_spec`]).
pub fn scenario_demand(scenario: &Scenario, network: &LoadedNetwork, free_flow: &TravelTimes) -> Result<Demand, Error> {
    if let Some(file) = &scenario.demand.requests_csv {
        let (trips, counts) = csv_trips(scenario, network, file)?;
        Ok(Demand { csv: Some(counts), ..Demand::from_trips(trips) })
    } else if scenario.demand.trip_list.is_empty() {
        let spec = demand_spec(scenario, network, free_flow)?;
        let mut demand_rng = ChaCha8Rng::seed_from_u64(scenario.seed);
        demand_rng.set_stream(1);
        let weights = origin_weights(spec.cells.iter().map(|&(o, _, w)| (o, w)));
        Ok(Demand { trips: draw_trips(&spec, &mut demand_rng)?, origin_weights: weights, csv: None })
    } else {
        Ok(Demand::from_trips(scenario.explicit_trips()))
    }
}

/// The traffic model a scenario names (`traffic.mode` and its parameters) on `net`, capacities scaled
/// by the scenario's factors.
pub fn scenario_traffic(net: &RoadNetwork, scenario: &Scenario) -> Box<dyn TrafficModel> {
    let t = &scenario.traffic;
    let mut scaled = net.clone();
    scaled.scale_capacities(t.flow_capacity_factor);
    let mut queue = t.queue;
    // Flow scaling keeps the lanes (so the storage) unchanged; storage scales on its own.
    queue.lane_capacity_vph *= t.flow_capacity_factor;
    queue.vehicle_length_m /= t.storage_capacity_factor;
    crate::sim::traffic::model(&scaled, t.mode, queue, t.bpr)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Timer {
    /// A shared request is revealed.
    Reveal(RequestKey),
    /// A private vehicle departs (its trip id).
    Private(u32),
    /// A vehicle's wait or dwell ends (valid while its generation is the one given).
    Ready(VehicleKey, u64),
}

/// Who a traffic agent is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Who {
    Vehicle(VehicleKey),
    /// A private vehicle, by its trip id.
    Private(u32),
}

/// A shared request's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Status {
    Open,
    Assigned,
    Onboard,
    Served,
    Expired,
}

#[derive(Clone, Debug)]
struct SimRequest {
    trip: Trip,
    pax: u32,
    direct_s: Seconds,
    latest_departure: Seconds,
    latest_arrival: Seconds,
    status: Status,
}

/// The simulator's state.
struct Sim<'a> {
    scenario: &'a Scenario,
    net: &'a RoadNetwork,
    traffic: &'a mut dyn TrafficModel,
    oracle: Arc<TravelTimes>,
    trips: Vec<Trip>,
    requests: BTreeMap<RequestKey, SimRequest>,
    fleet: Vec<FleetVehicle>,
    /// Who each traffic agent is, by agent id.
    who: Vec<Who>,
    timers: BinaryHeap<Reverse<(Millis, u64, Timer)>>,
    seq: u64,
    events: Vec<Event>,
    /// `link` events marked `forced` so far: the run's gridlock moves.
    forced_links: u64,
    revealed_since_update: usize,
    private_pending: usize,
    wall: WallTime,
}

/// Runs `scenario` on `network` with `matcher` and returns the event log: the scenario's trips
/// ([`scenario_demand`]) under its traffic model ([`scenario_traffic`]), by [`simulate_with`].
///
/// # Errors
/// A scenario whose demand cannot be drawn on the network; an observer's error; an internal error (a
/// matcher returning infeasible plans, an inconsistent state). Solver failures and limits are statuses
/// of the update, never errors.
pub fn simulate(
    scenario: &Scenario,
    network: &LoadedNetwork,
    matcher: &dyn Matcher,
    observer: &mut dyn Observer,
) -> Result<Vec<Event>, Error> {
    let started = Instant::now();
    let free_flow = Arc::new(network.oracle()?);
    scenario.check_network(&network.network, &free_flow)?;
    let demand = scenario_demand(scenario, network, &free_flow)?;
    let mut traffic = scenario_traffic(&network.network, scenario);
    run(scenario, &network.network, free_flow, &demand, traffic.as_mut(), matcher, observer, started)
}

/// Runs `scenario` on `network` with the given trips and traffic model (fresh: no agent yet, at time
/// 0), and returns the event log. The scenario gives everything else: the fleet, the updates (from the
/// start of `demand`'s loading window), the windows, the end. Of `demand` only that window is read, and
/// of `traffic` only two things: the log's `start` event names its `mode`, and private trips drive only
/// when `background` is on and the mode is not `off`.
///
/// # Errors
/// As [`simulate`]; also trips that do not fit the network, and the traffic model's errors.
pub fn simulate_with(
    scenario: &Scenario,
    network: &LoadedNetwork,
    demand: &Demand,
    traffic: &mut dyn TrafficModel,
    matcher: &dyn Matcher,
    observer: &mut dyn Observer,
) -> Result<Vec<Event>, Error> {
    let started = Instant::now();
    let free_flow = Arc::new(network.oracle()?);
    scenario.check_network(&network.network, &free_flow)?;
    run(scenario, &network.network, free_flow, demand, traffic, matcher, observer, started)
}

#[allow(clippy::too_many_arguments)]
fn run(
    scenario: &Scenario,
    net: &RoadNetwork,
    free_flow: Arc<TravelTimes>,
    demand: &Demand,
    traffic: &mut dyn TrafficModel,
    matcher: &dyn Matcher,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Vec<Event>, Error> {
    demand.check(net)?;
    let trips = demand.trips.clone();
    let background = scenario.traffic.background && scenario.traffic.mode != TrafficMode::Off;
    let shared_trips = trips.iter().filter(|t| t.shared).count();
    let private_trips = if background { trips.len() - shared_trips } else { 0 };
    let mut sim = Sim {
        scenario,
        net,
        traffic,
        oracle: free_flow,
        trips,
        requests: BTreeMap::new(),
        fleet: Vec::new(),
        who: Vec::new(),
        timers: BinaryHeap::new(),
        seq: 0,
        events: Vec::new(),
        forced_links: 0,
        revealed_since_update: 0,
        private_pending: private_trips,
        wall: WallTime::default(),
    };
    sim.events.push(Event::Start {
        scenario: Box::new(scenario.clone()),
        seed: scenario.seed,
        version: env!("CARGO_PKG_VERSION").into(),
        backend: ridematch_solvers::lp::ilp_backend().into(),
        algorithm: matcher.name().into(),
        fleet: scenario.fleet.size,
        traffic: scenario.traffic.mode,
        shared_trips,
        private_trips,
        requests_csv: demand.csv.clone(),
    });
    sim.place_fleet(&demand.origin_weights)?;
    for i in 0..sim.trips.len() {
        let t = sim.trips[i];
        if t.shared {
            sim.timer(t.time * MS, Timer::Reveal(RequestKey(t.id)));
        } else if background {
            sim.timer(t.time * MS, Timer::Private(t.id));
        }
    }
    let (start, _) = scenario.loading_window();
    let last_reveal = sim.trips.iter().filter(|t| t.shared).map(|t| t.time).max().unwrap_or(start);
    let cap = last_reveal + (scenario.end_cap_h * 3600.0).round() as Seconds;
    let delta = scenario.update_interval_s;
    let mut k = 0usize;
    let reason = loop {
        let t_k = start + k as Seconds * delta;
        sim.run_until(t_k * MS)?;
        sim.update(k, t_k, matcher, observer)?;
        observer.progress(t_k, last_reveal);
        k += 1;
        if t_k >= last_reveal && sim.finished() {
            break EndReason::Finished;
        }
        if t_k >= cap {
            break EndReason::TimeCap;
        }
    };
    let end_ms = sim.traffic.now();
    sim.log_traversals()?;
    sim.log_partial_traversals(end_ms);
    sim.wall.total_s = started.elapsed().as_secs_f64();
    // Counted from the marks, so that the count and the log agree.
    let gridlock_moves = sim.forced_links;
    let (counts, totals) = (EndCounts::of(&sim.events), EndTotals::of(&sim.events));
    sim.events.push(Event::End { t_ms: end_ms, reason, gridlock_moves, updates: k, counts, totals, wall: sim.wall });
    Ok(sim.events)
}

impl Sim<'_> {
    fn timer(&mut self, at: Millis, timer: Timer) {
        self.seq += 1;
        self.timers.push(Reverse((at, self.seq, timer)));
    }

    /// Places the fleet: at `fleet.nodes` when given, else drawn (seeded) in proportion to
    /// `origin_weights` (`placement = "demand"`; uniform over the through nodes when no trip is shared)
    /// or uniformly over the through nodes.
    fn place_fleet(&mut self, origin_weights: &BTreeMap<NodeId, f64>) -> Result<(), Error> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.scenario.seed);
        rng.set_stream(2);
        let uniform = || self.net.nodes().filter(|(_, n)| n.through).map(|(i, _)| (i, 1.0)).unzip();
        let (nodes, weights): (Vec<NodeId>, Vec<f64>) = match self.scenario.fleet.placement {
            Placement::Demand if !origin_weights.is_empty() => origin_weights.iter().map(|(&n, &w)| (n, w)).unzip(),
            Placement::Demand | Placement::Uniform => uniform(),
        };
        let starts: Vec<NodeId> = if self.scenario.fleet.nodes.is_empty() {
            let pick = WeightedIndex::new(&weights)
                .map_err(|e| Error::invalid("fleet.placement", format!("no node to place the fleet on ({e})")))?;
            (0..self.scenario.fleet.size).map(|_| nodes[pick.sample(&mut rng)]).collect()
        } else {
            self.scenario.fleet.nodes.iter().map(|&n| NodeId(n)).collect()
        };
        for (v, node) in starts.into_iter().enumerate() {
            let v = VehicleKey(v as u32);
            let agent = self.add_agent(node, Who::Vehicle(v))?;
            self.fleet.push(FleetVehicle::new(agent, self.scenario.fleet.capacity, node));
            self.events.push(Event::Place { vehicle: v.0, node: node.0 });
        }
        Ok(())
    }

    /// A new traffic agent at `node`, who it is recorded.
    fn add_agent(&mut self, node: NodeId, who: Who) -> Result<AgentId, Error> {
        let agent = self.traffic.add_agent(node)?;
        if agent.index() != self.who.len() {
            return Err(Error::internal(
                "traffic",
                format!("the model numbered a new agent {} where {} was due", agent.0, self.who.len()),
            ));
        }
        self.who.push(who);
        Ok(agent)
    }

    /// Moves everything up to `until`: traffic events, arrivals, timers, in time order.
    fn run_until(&mut self, until: Millis) -> Result<(), Error> {
        loop {
            let next_timer = self.timers.peek().map(|Reverse((t, _, _))| *t).filter(|&t| t <= until);
            let stop = next_timer.unwrap_or(until);
            let moved = Instant::now();
            let arrival = self.traffic.advance(stop)?;
            self.wall.traffic_s += moved.elapsed().as_secs_f64();
            if let Some(a) = arrival {
                self.on_arrival(a)?;
                continue;
            }
            self.log_traversals()?;
            match next_timer {
                Some(_) => {
                    let Some(Reverse((t, _, timer))) = self.timers.pop() else { unreachable!("peeked") };
                    self.on_timer(t, timer)?;
                }
                None => return Ok(()),
            }
        }
    }

    fn log_traversals(&mut self) -> Result<(), Error> {
        for tr in self.traffic.drain_traversals() {
            if tr.link.index() >= self.net.link_count() || tr.agent.index() >= self.who.len() {
                return Err(Error::internal(
                    "traffic",
                    format!("a traversal of an unknown {} or {}", tr.link, tr.agent),
                ));
            }
            let metres = self.net.link(tr.link.index()).length_m as f64;
            self.log_link(tr, metres, false);
        }
        Ok(())
    }

    /// Vehicles on a link when the run ends: the share of the link covered, by free-flow progress.
    fn log_partial_traversals(&mut self, end_ms: Millis) {
        for i in 0..self.who.len() {
            let agent = AgentId(i as u32);
            if let Position::OnLink { link, entered, earliest_exit, forced } = self.traffic.position(agent) {
                let share = if earliest_exit > entered {
                    ((end_ms - entered) as f64 / (earliest_exit - entered) as f64).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let metres = self.net.link(link.index()).length_m as f64 * share;
                self.log_link(Traversal { agent, link, entered, exited: end_ms, forced }, metres, true);
            }
        }
    }

    /// A traversal as a `link` event: `metres` driven on it, `partial` when the run ended on it.
    fn log_link(&mut self, tr: Traversal, metres: f64, partial: bool) {
        let (vehicle, trip) = match self.who[tr.agent.index()] {
            Who::Vehicle(v) => (Some(v.0), None),
            Who::Private(p) => (None, Some(p)),
        };
        self.forced_links += u64::from(tr.forced);
        self.events.push(Event::Link {
            t_ms: tr.exited,
            entered_ms: tr.entered,
            link: tr.link.0,
            vehicle,
            trip,
            metres,
            forced: tr.forced,
            partial,
        });
    }

    fn on_timer(&mut self, t: Millis, timer: Timer) -> Result<(), Error> {
        match timer {
            Timer::Reveal(id) => {
                let trip = self.trips[id.index()];
                let direct_s = self.oracle.tt(trip.origin, trip.destination).ok_or_else(|| {
                    Error::internal("simulation", format!("trip {}: destination unreachable from origin", id.0))
                })?;
                let f = (self.scenario.flexibility_min * 60.0).round() as Seconds;
                let r = SimRequest {
                    trip,
                    pax: trip.pax,
                    direct_s,
                    latest_departure: trip.time + f,
                    latest_arrival: trip.time + direct_s + f,
                    status: Status::Open,
                };
                self.events.push(Event::Reveal {
                    t_ms: trip.time * MS,
                    request: id.0,
                    origin: trip.origin.0,
                    destination: trip.destination.0,
                    pax: r.pax,
                    direct_s,
                    latest_departure: r.latest_departure,
                    latest_arrival: r.latest_arrival,
                });
                self.requests.insert(id, r);
                self.revealed_since_update += 1;
            }
            Timer::Private(id) => {
                let trip = self.trips[id as usize];
                let path = self.path(trip.origin, trip.destination)?;
                let agent = self.add_agent(trip.origin, Who::Private(id))?;
                self.traffic.depart(agent, t, path)?;
                self.events.push(Event::Depart { t_ms: t, trip: id });
            }
            Timer::Ready(v, generation) => {
                if self.fleet[v.index()].generation == generation {
                    self.fleet[v.index()].activity = Activity::Idle;
                    self.proceed(v, t)?;
                }
            }
        }
        Ok(())
    }

    fn on_arrival(&mut self, a: Arrival) -> Result<(), Error> {
        match self.who[a.agent.index()] {
            Who::Private(trip) => {
                self.log_traversals()?;
                self.events.push(Event::Arrive { t_ms: a.time, trip });
                self.private_pending -= 1;
            }
            Who::Vehicle(v) => {
                self.log_traversals()?;
                let veh = &mut self.fleet[v.index()];
                veh.node = a.node;
                veh.activity = Activity::Idle;
                self.proceed(v, a.time)?;
            }
        }
        Ok(())
    }

    fn stop_node(&self, (key, kind): (RequestKey, StopKind)) -> NodeId {
        let t = &self.requests[&key].trip;
        match kind {
            StopKind::Pickup => t.origin,
            StopKind::Dropoff => t.destination,
        }
    }

    fn path(&self, from: NodeId, to: NodeId) -> Result<Vec<LinkId>, Error> {
        let path = self
            .oracle
            .path(from, to)
            .ok_or_else(|| Error::internal("simulation", format!("no path from {from} to {to}")))?;
        Ok(path.into_iter().map(LinkId::of).collect())
    }

    /// An idle vehicle at its node at `now`: serves the stops there, then waits, dwells or drives on.
    fn proceed(&mut self, v: VehicleKey, now: Millis) -> Result<(), Error> {
        let dwell = self.scenario.dwell_s * MS;
        loop {
            let veh = &self.fleet[v.index()];
            debug_assert_eq!(veh.activity, Activity::Idle);
            let Some(&stop) = veh.plan.first() else { return Ok(()) };
            let node = self.stop_node(stop);
            if node != veh.node {
                let path = self.path(veh.node, node)?;
                let veh = &mut self.fleet[v.index()];
                veh.activity = Activity::Driving { target: node };
                self.traffic.depart(veh.agent, now, path)?;
                return Ok(());
            }
            let (key, kind) = stop;
            let r = &self.requests[&key];
            let (earliest, origin, destination, direct_s) =
                (r.trip.time * MS, r.trip.origin, r.trip.destination, r.direct_s);
            if kind == StopKind::Pickup && now < earliest {
                return self.ready_at(v, earliest, |until| Activity::Waiting { until });
            }
            let load: u32 = veh.onboard.iter().map(|k| self.requests[k].pax).sum::<u32>() + r.pax;
            let r = self.requests.get_mut(&key).expect("a planned request is known");
            let veh = &mut self.fleet[v.index()];
            veh.plan.remove(0);
            match kind {
                StopKind::Pickup => {
                    debug_assert_eq!(r.status, Status::Assigned);
                    debug_assert!(load <= veh.capacity, "occupancy within capacity");
                    r.status = Status::Onboard;
                    veh.assigned.retain(|&k| k != key);
                    veh.onboard.push(key);
                    let direct_now_s = self.oracle.tt(origin, destination).unwrap_or(direct_s);
                    self.events.push(Event::Pickup { t_ms: now, request: key.0, vehicle: v.0, direct_now_s });
                }
                StopKind::Dropoff => {
                    debug_assert_eq!(r.status, Status::Onboard);
                    r.status = Status::Served;
                    veh.onboard.retain(|&k| k != key);
                    self.events.push(Event::Dropoff { t_ms: now, request: key.0, vehicle: v.0 });
                }
            }
            if dwell > 0 {
                return self.ready_at(v, now + dwell, |until| Activity::Dwelling { until });
            }
        }
    }

    fn ready_at(&mut self, v: VehicleKey, at: Millis, activity: impl Fn(Millis) -> Activity) -> Result<(), Error> {
        let veh = &mut self.fleet[v.index()];
        veh.generation += 1;
        veh.activity = activity(at);
        let generation = veh.generation;
        self.timer(at, Timer::Ready(v, generation));
        Ok(())
    }

    fn finished(&self) -> bool {
        self.private_pending == 0
            && self.timers.iter().all(|Reverse((_, _, t))| matches!(t, Timer::Ready(..)))
            && self.requests.values().all(|r| matches!(r.status, Status::Served | Status::Expired))
            && self.fleet.iter().all(FleetVehicle::is_empty)
    }

    /// The update at `t_k`.
    fn update(
        &mut self,
        k: usize,
        t_k: Seconds,
        matcher: &dyn Matcher,
        observer: &mut dyn Observer,
    ) -> Result<(), Error> {
        let new = std::mem::take(&mut self.revealed_since_update);
        let mut expired = 0;
        for (&key, r) in self.requests.iter_mut() {
            if r.status == Status::Open && t_k > r.latest_departure {
                r.status = Status::Expired;
                expired += 1;
                self.events.push(Event::Expire { t_ms: t_k * MS, request: key.0 });
            }
        }
        let rebuilt = Instant::now();
        let link_times = self.rebuild_oracle()?;
        self.wall.oracle_s += rebuilt.elapsed().as_secs_f64();

        let matching = Instant::now();
        let open = self.requests.values().filter(|r| r.status == Status::Open).count();
        let (assigned, cost_s, solution_s, status) = if open == 0 {
            (0, 0.0, 0.0, UpdateStatus::Idle)
        } else {
            self.match_batch(k, t_k, matcher, observer, &link_times)?
        };
        self.wall.matching_s += matching.elapsed().as_secs_f64();
        self.events.push(Event::Update { t_ms: t_k * MS, open, new, assigned, expired, cost_s, solution_s, status });
        self.replan_paths(t_k * MS)
    }

    /// The routing agent's estimates, and the oracle rebuilt from them (under `traffic = "off"` the
    /// free-flow oracle is kept: the estimates are the free-flow times).
    fn rebuild_oracle(&mut self) -> Result<Vec<Seconds>, Error> {
        let window = match self.scenario.traffic.estimate_window_s {
            0 => self.scenario.update_interval_s,
            w => w,
        };
        let times = self.traffic.estimates(window * MS)?;
        if times.len() != self.net.link_count() {
            return Err(Error::internal(
                "traffic",
                format!("{} link-time estimates for {} links", times.len(), self.net.link_count()),
            ));
        }
        if !self.traffic.is_free_flow() {
            // The same representation as the free-flow oracle; on demand, the rows the new times
            // cannot change are kept.
            self.oracle = Arc::new(self.oracle.rebuild(self.net, &times)?);
        }
        Ok(times)
    }

    fn live_state(&self, now_ms: Millis) -> (Vec<LiveRequest>, Vec<LiveVehicle>) {
        let requests = self
            .requests
            .iter()
            .filter(|(_, r)| matches!(r.status, Status::Open | Status::Assigned | Status::Onboard))
            .map(|(&key, r)| LiveRequest {
                key: key.0,
                origin: r.trip.origin,
                destination: r.trip.destination,
                request_time: r.trip.time,
                earliest_departure: r.trip.time,
                latest_departure: r.latest_departure,
                latest_arrival: r.latest_arrival,
                pax: r.pax,
                direct_s: r.direct_s,
            })
            .collect();
        let vehicles = self
            .fleet
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (anchor, anchor_time) =
                    v.anchor(self.traffic.position(v.agent), |l| self.net.link_ends(l.index()).1, now_ms);
                LiveVehicle {
                    key: i as u32,
                    capacity: v.capacity,
                    anchor,
                    anchor_time,
                    onboard: v.onboard.iter().map(|k| k.0).collect(),
                    assigned: v.assigned.iter().map(|k| k.0).collect(),
                    plan: v.plan.iter().map(|&(k, kind)| (k.0, kind)).collect(),
                }
            })
            .collect();
        (requests, vehicles)
    }

    fn match_batch(
        &mut self,
        k: usize,
        t_k: Seconds,
        matcher: &dyn Matcher,
        observer: &mut dyn Observer,
        link_times: &[Seconds],
    ) -> Result<(usize, f64, f64, UpdateStatus), Error> {
        let (requests, vehicles) = self.live_state(t_k * MS);
        let live = build_live_batch(
            &self.scenario.network,
            t_k,
            self.scenario.dwell_s,
            &requests,
            &vehicles,
            Arc::clone(&self.oracle),
            // The estimates the oracle was built from, so that a dumped batch re-checks with them.
            (!self.traffic.is_free_flow()).then_some(link_times),
        )
        .map_err(|e| Error::internal(format!("simulation update at {t_k} s"), e.to_string()))?;
        for l in &live.lateness {
            self.events.push(Event::Widen { t_ms: t_k * MS, request: l.request, kind: l.kind, late_s: l.late_s });
        }
        let budget = match self.scenario.matcher.budget_s {
            Some(s) if self.scenario.matcher.wall_clock_limits => Budget::wall_clock(s),
            _ => Budget::unlimited(),
        };
        let (solution, rebalancing, status) = match crate::matching::solve_within(matcher, &live.instance, &budget) {
            Ok((sol, moves)) => {
                let status = if limit_cut(&sol) { UpdateStatus::Cut } else { UpdateStatus::Ok };
                (sol, moves, status)
            }
            // A matcher that cannot run on a valid batch (a solver failure, or a batch it refuses, e.g.
            // Alonso-Mora's drop-off-only routes on a network without the triangle inequality) leaves
            // every plan as it was; the update is counted. Internal errors (infeasible plans) stop the run.
            Err(e) if matches!(e.kind(), crate::error::ErrorKind::Solver | crate::error::ErrorKind::BadInput) => {
                self.events
                    .push(Event::MatcherFailure { t_ms: t_k * MS, message: crate::error::clip_middle(&e.to_string()) });
                let sol = crate::matching::solve(&StatusQuo, &live.instance)
                    .map_err(|e| e.within(format!("simulation update at {t_k} s: the status quo")))?;
                (sol, Vec::new(), UpdateStatus::SolverFailure)
            }
            Err(e) => return Err(e.within(format!("simulation update at {t_k} s"))),
        };
        observer.batch(k, &live.instance, &solution)?;
        // The plans, back in the simulator's keys.
        let mut plans: Vec<Vec<(RequestKey, StopKind)>> = vec![Vec::new(); self.fleet.len()];
        for sv in &solution.vehicles {
            let stops: Vec<_> = sv.stops.iter().map(|s| Stop { request: s.request, kind: s.kind }).collect();
            plans[live.ids.vehicle_key(sv.id) as usize] =
                live.ids.plan_keys(&stops).into_iter().map(|(k, kind)| (RequestKey(k), kind)).collect();
        }
        let mut assigned = 0;
        for (v, plan) in plans.into_iter().enumerate() {
            let veh = &mut self.fleet[v];
            let mut held = Vec::new();
            for &(key, kind) in &plan {
                if kind != StopKind::Pickup {
                    continue;
                }
                held.push(key);
                let r = self.requests.get_mut(&key).expect("a planned request is known");
                if r.status == Status::Open || !veh.assigned.contains(&key) {
                    r.status = Status::Assigned;
                    assigned += 1;
                    self.events.push(Event::Assign { t_ms: t_k * MS, request: key.0, vehicle: v as u32 });
                }
            }
            veh.assigned = held;
            if veh.plan != plan {
                veh.plan = plan;
                if let Activity::Waiting { .. } = veh.activity {
                    // The stop it waited for may have changed: decide again now.
                    veh.generation += 1;
                    veh.activity = Activity::Idle;
                }
            }
        }
        for (vid, node) in rebalancing {
            let v = VehicleKey(live.ids.vehicle_key(vid));
            let veh = &self.fleet[v.index()];
            if veh.plan.is_empty() && veh.is_empty() && veh.activity == Activity::Idle && veh.node != node {
                self.events.push(Event::Rebalance { t_ms: t_k * MS, vehicle: v.0, node: node.0 });
                let path = self.path(veh.node, node)?;
                let veh = &mut self.fleet[v.index()];
                veh.activity = Activity::Driving { target: node };
                self.traffic.depart(veh.agent, t_k * MS, path)?;
            }
        }
        Ok((assigned, solution.timing.cost_s, solution.timing.solution_s, status))
    }

    /// Every vehicle's remaining path recomputed from its anchor under the new estimates; idle vehicles
    /// with a plan set off.
    fn replan_paths(&mut self, now: Millis) -> Result<(), Error> {
        for v in 0..self.fleet.len() {
            let veh = &self.fleet[v];
            match veh.activity {
                Activity::Idle => self.proceed(VehicleKey(v as u32), now)?,
                Activity::Driving { target } => {
                    let next = veh.plan.first().map(|&s| self.stop_node(s));
                    // A rebalancing drive gives way to a plan; a drive to a stop follows the plan's first stop.
                    let goal = next.unwrap_or(target);
                    let position = self.traffic.position(veh.agent);
                    let from = match position {
                        Position::OnLink { link, .. } => self.net.link_ends(link.index()).1,
                        Position::Departing { node, .. } | Position::AtNode(node) => node,
                    };
                    let rest = self.path(from, goal)?;
                    let veh = &mut self.fleet[v];
                    veh.activity = Activity::Driving { target: goal };
                    self.traffic.reroute(veh.agent, rest)?;
                }
                Activity::Waiting { .. } | Activity::Dwelling { .. } => {}
            }
        }
        Ok(())
    }
}

/// Whether a limit cut the matcher's call: the solution's typed termination (details are for
/// diagnostics only).
fn limit_cut(sol: &Solution) -> bool {
    sol.termination.is_cut()
}
