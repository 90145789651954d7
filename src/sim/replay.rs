//! The replay of a saved event log: the log's events run through a state machine of the run (requests,
//! vehicles, private trips, updates) that refuses the first event the run could not have logged. A log
//! the replay accepts is one the indicators ([`crate::sim::indicators`]) compute the run's own files
//! from; `ridematch analyze` replays every log before it computes anything. The rules are listed in
//! docs/simulation.md ("Replaying a log").
//!
//! No I/O: the caller parses the lines, reads the scenario of the `start` event
//! ([`start_scenario`]) and loads its network for [`replay`].

use crate::model::{NodeId, StopKind};
use crate::network::{RoadNetwork, TravelTimes};
use crate::sim::demand::Trip;
use crate::sim::events::{EndCounts, EndReason, EndTotals, Event, UpdateStatus, WallTime};
use crate::sim::scenario::Scenario;
use crate::sim::traffic::TrafficMode;
use crate::Error;
use std::collections::BTreeMap;

const MS: i64 = 1000;

/// The event's name as the log spells it (`"event": ...`).
pub fn event_name(e: &Event) -> &'static str {
    match e {
        Event::Start { .. } => "start",
        Event::Place { .. } => "place",
        Event::Reveal { .. } => "reveal",
        Event::Expire { .. } => "expire",
        Event::Assign { .. } => "assign",
        Event::Widen { .. } => "widen",
        Event::Rebalance { .. } => "rebalance",
        Event::Pickup { .. } => "pickup",
        Event::Dropoff { .. } => "dropoff",
        Event::Depart { .. } => "depart",
        Event::Arrive { .. } => "arrive",
        Event::Link { .. } => "link",
        Event::MatcherFailure { .. } => "matcher_failure",
        Event::Update { .. } => "update",
        Event::End { .. } => "end",
    }
}

fn refusal(line: usize, e: Option<&Event>, rule: impl Into<String>) -> Error {
    let field = match e {
        Some(e) => format!("line {line} ({})", event_name(e)),
        None => format!("line {line}"),
    };
    Error::invalid(field, rule)
}

/// The scenario of a log's `start` event, validated: what the caller loads the network from.
///
/// # Errors
/// An empty log, a first event that is not `start`, or a scenario [`Scenario::validate`] refuses
/// (named `line N (start)`).
pub fn start_scenario(events: &[(usize, Event)]) -> Result<&Scenario, Error> {
    match events.first() {
        None => Err(refusal(1, None, "the log holds no event: the first must be 'start'")),
        // Deserialising the start event validated its scenario (`Scenario` is read through
        // `ScenarioFile::validate`), so a scenario the simulator would refuse never gets here.
        Some((_, Event::Start { scenario, .. })) => Ok(scenario),
        Some((line, e)) => Err(refusal(*line, Some(e), "the first event must be 'start'")),
    }
}

/// Replays `events` (each with its 1-based line number) on `net`, the network of the start event's
/// scenario, with `free_flow` its free-flow oracle. `Ok` means the log is consistent with itself, its
/// scenario and its network; the indicators computed from it are the run's.
///
/// Complexity: O(E log R) for E events and R requests.
///
/// # Errors
/// The first event that breaks a rule, as `line N (event): rule`.
pub fn replay(events: &[(usize, Event)], net: &RoadNetwork, free_flow: &TravelTimes) -> Result<(), Error> {
    let scenario = start_scenario(events)?;
    let (first_line, first) = &events[0];
    let mut r = Replay::new(scenario, net, free_flow).map_err(|m| refusal(*first_line, Some(first), m))?;
    for (i, (line, e)) in events.iter().enumerate() {
        r.step(e, i == 0).map_err(|m| refusal(*line, Some(e), m))?;
    }
    match events.last() {
        Some((_, Event::End { .. })) => Ok(()),
        Some((line, e)) => Err(refusal(*line, Some(e), "the last event must be 'end'")),
        None => unreachable!("start_scenario refused an empty log"),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Open,
    Assigned(u32),
    Onboard(u32),
    Served,
    Expired,
}

#[derive(Clone, Copy, Debug)]
struct Request {
    t_ms: i64,
    origin: u32,
    destination: u32,
    pax: u32,
    q_s: i64,
    state: State,
    /// The update index of its last assignment.
    assigned_at: Option<usize>,
}

#[derive(Clone, Copy, Debug)]
struct Vehicle {
    node: u32,
    /// When it may next act: its last link's exit, or its last stop plus the dwell time.
    free_ms: i64,
    load: u32,
}

#[derive(Clone, Copy, Debug)]
struct PrivateTrip {
    /// The end of its last link (its origin before the first, when the scenario lists it).
    node: Option<u32>,
    departed_ms: i64,
    free_ms: i64,
    links: usize,
    arrived: bool,
    /// Its place among the private trips in departure order (the traffic model's agent order).
    order: usize,
}

/// What happened since the previous update, checked against the next `update`.
#[derive(Clone, Copy, Debug, Default)]
struct SinceUpdate {
    new: usize,
    assigned: usize,
    assigned_from_open: usize,
    expired: usize,
    widened: usize,
    rebalanced: usize,
    failure: bool,
}

struct Replay<'a> {
    scenario: &'a Scenario,
    net: &'a RoadNetwork,
    free_flow: &'a TravelTimes,
    start_s: i64,
    window: (i64, i64),
    delta_s: i64,
    flex_s: i64,
    dwell_ms: i64,
    reassigning: bool,
    listed: Option<Vec<Trip>>,
    fleet: usize,
    shared_trips: usize,
    private_trips: usize,
    vehicles: Vec<Vehicle>,
    requests: BTreeMap<u32, Request>,
    trips: BTreeMap<u32, PrivateTrip>,
    last_trip_id: Option<u32>,
    last_ms: i64,
    updates: usize,
    last_update_ms: Option<i64>,
    previous_update_ms: Option<i64>,
    last_reveal_s: Option<i64>,
    since: SinceUpdate,
    counts: EndCounts,
    max_matcher_s: f64,
    totals: EndTotals,
    /// Forced (gridlock) link events, partial ones included.
    forced: u64,
    partials: usize,
    last_partial: Option<(u8, usize)>,
    partial_ms: Option<i64>,
    ended: bool,
}

type Rule = Result<(), String>;

fn fail<T>(msg: impl Into<String>) -> Result<T, String> {
    Err(msg.into())
}

impl<'a> Replay<'a> {
    fn new(scenario: &'a Scenario, net: &'a RoadNetwork, free_flow: &'a TravelTimes) -> Result<Self, String> {
        let window = scenario.loading_window();
        let listed = if scenario.demand.trip_list.is_empty() || scenario.demand.requests_csv.is_some() {
            None
        } else {
            Some(scenario.explicit_trips())
        };
        scenario.check_network(net, free_flow).map_err(|e| format!("scenario: {e}"))?;
        let m = &scenario.matcher;
        // The matchers whose plans may move an assigned request (Holding::Reassignable).
        let reassigning = m.algo == "alonso-mora"
            || m.options
                .get("committed_reassignable")
                .is_some_and(|v| v.as_bool() == Some(true) || v.as_str() == Some("true"));
        Ok(Replay {
            scenario,
            net,
            free_flow,
            start_s: window.0,
            window,
            delta_s: scenario.update_interval_s,
            flex_s: (scenario.flexibility_min * 60.0).round() as i64,
            dwell_ms: scenario.dwell_s * MS,
            reassigning,
            listed,
            fleet: 0,
            shared_trips: 0,
            private_trips: 0,
            vehicles: Vec::new(),
            requests: BTreeMap::new(),
            trips: BTreeMap::new(),
            last_trip_id: None,
            last_ms: window.0 * MS,
            updates: 0,
            last_update_ms: None,
            previous_update_ms: None,
            last_reveal_s: None,
            since: SinceUpdate::default(),
            counts: EndCounts::default(),
            max_matcher_s: 0.0,
            totals: EndTotals::default(),
            forced: 0,
            partials: 0,
            last_partial: None,
            partial_ms: None,
            ended: false,
        })
    }

    /// The time `t_k` of the next update, milliseconds.
    fn next_update_ms(&self) -> i64 {
        (self.start_s + self.updates as i64 * self.delta_s) * MS
    }

    /// A movement or update time: not before the run's start nor the previous event.
    fn time(&mut self, t_ms: i64) -> Rule {
        if t_ms < self.start_s * MS {
            return fail(format!("t_ms {t_ms} is before the run's start {} ms (demand.start)", self.start_s * MS));
        }
        if t_ms < self.last_ms {
            return fail(format!(
                "t_ms {t_ms} is before the previous event's {} ms: times never decrease",
                self.last_ms
            ));
        }
        self.last_ms = t_ms;
        Ok(())
    }

    /// An event of an update (expire, assign, widen, rebalance, matcher_failure): at the next update's time.
    fn at_update(&mut self, t_ms: i64) -> Rule {
        self.time(t_ms)?;
        let t_k = self.next_update_ms();
        if t_ms != t_k {
            return fail(format!("t_ms {t_ms} is not the time of the update it belongs to, t_k = {t_k} ms"));
        }
        Ok(())
    }

    /// A reveal or departure: a whole second in the loading window, after the previous update.
    fn trip_time(&mut self, t_ms: i64) -> Rule {
        self.time(t_ms)?;
        let (start, end) = self.window;
        if t_ms % MS != 0 || !(start * MS..end * MS).contains(&t_ms) {
            return fail(format!(
                "t_ms {t_ms} is not a whole second in the loading window [{} ms, {} ms)",
                start * MS,
                end * MS
            ));
        }
        if let Some(u) = self.last_update_ms.filter(|&u| t_ms <= u) {
            return fail(format!("t_ms {t_ms} is not after the previous update at {u} ms, which would have seen it"));
        }
        Ok(())
    }

    /// Ids of shared requests and private trips come from one sequence, revealed and departed in order.
    fn trip_id(&mut self, id: u32) -> Rule {
        if let Some(last) = self.last_trip_id.filter(|&l| id <= l) {
            return fail(format!("trip id {id} does not follow {last}: trips are revealed and depart in id order"));
        }
        self.last_trip_id = Some(id);
        Ok(())
    }

    fn node(&self, what: &str, node: u32) -> Rule {
        let n = self.net.node_count();
        if node as usize >= n {
            return fail(format!("{what} {node} is not a node of the network (0..{n})"));
        }
        Ok(())
    }

    fn vehicle(&mut self, v: u32) -> Result<&mut Vehicle, String> {
        let fleet = self.fleet;
        self.vehicles.get_mut(v as usize).ok_or_else(|| format!("vehicle {v} is not in the fleet (0..{fleet})"))
    }

    fn request(&mut self, r: u32) -> Result<&mut Request, String> {
        self.requests.get_mut(&r).ok_or_else(|| format!("request {r} was not revealed before"))
    }

    fn placed(&self) -> Rule {
        if self.vehicles.len() < self.fleet {
            return fail(format!("vehicle {} is not placed: the fleet is placed first", self.vehicles.len()));
        }
        Ok(())
    }

    fn no_partial_yet(&self) -> Rule {
        if self.partials > 0 {
            return fail("after the partial traversals only the end may come");
        }
        Ok(())
    }

    fn step(&mut self, e: &Event, first: bool) -> Rule {
        if self.ended {
            return fail("an event after the end: the end is the last event");
        }
        if !first && matches!(e, Event::Start { .. }) {
            return fail("a second 'start'");
        }
        if !matches!(e, Event::Link { partial: true, .. } | Event::End { .. } | Event::Start { .. }) {
            self.no_partial_yet()?;
        }
        if !matches!(e, Event::Start { .. } | Event::Place { .. }) {
            self.placed()?;
        }
        match e {
            Event::Start { .. } => self.start(e),
            &Event::Place { vehicle, node } => self.place(vehicle, node),
            &Event::Reveal { t_ms, request, origin, destination, pax, direct_s, latest_departure, latest_arrival } => {
                self.reveal(t_ms, request, (origin, destination, pax), direct_s, (latest_departure, latest_arrival))
            }
            &Event::Expire { t_ms, request } => self.expire(t_ms, request),
            &Event::Assign { t_ms, request, vehicle } => self.assign(t_ms, request, vehicle),
            &Event::Widen { t_ms, request, kind, late_s } => self.widen(t_ms, request, kind, late_s),
            &Event::Rebalance { t_ms, vehicle, node } => self.rebalance(t_ms, vehicle, node),
            &Event::Pickup { t_ms, request, vehicle, direct_now_s } => {
                self.pickup(t_ms, request, vehicle, direct_now_s)
            }
            &Event::Dropoff { t_ms, request, vehicle } => self.dropoff(t_ms, request, vehicle),
            &Event::Depart { t_ms, trip } => self.depart(t_ms, trip),
            &Event::Arrive { t_ms, trip } => self.arrive(t_ms, trip),
            &Event::Link { t_ms, entered_ms, link, vehicle, trip, metres, forced, partial } => {
                self.link(t_ms, entered_ms, link, (vehicle, trip), metres, forced, partial)
            }
            Event::MatcherFailure { t_ms, message } => {
                self.at_update(*t_ms)?;
                if self.since.failure {
                    return fail("a second matcher failure at one update");
                }
                if message.trim().is_empty() {
                    return fail("an empty message");
                }
                self.since.failure = true;
                self.counts.matcher_failures += 1;
                Ok(())
            }
            &Event::Update { t_ms, open, new, assigned, expired, cost_s, solution_s, status } => {
                self.update(t_ms, [open, new, assigned, expired], cost_s, solution_s, status)
            }
            &Event::End { t_ms, reason, gridlock_moves, updates, counts, totals, wall } => {
                self.ended = true;
                self.end(t_ms, reason, gridlock_moves, updates, counts, totals, wall)
            }
        }
    }

    fn start(&mut self, e: &Event) -> Rule {
        let Event::Start {
            scenario,
            seed,
            version,
            backend,
            algorithm,
            fleet,
            traffic,
            shared_trips,
            private_trips,
            requests_csv,
        } = e
        else {
            unreachable!("called on the start event")
        };
        if *seed != scenario.seed {
            return fail(format!("seed {seed} is not the scenario's seed {}", scenario.seed));
        }
        if *fleet != scenario.fleet.size {
            return fail(format!("fleet {fleet} is not the scenario's fleet.size {}", scenario.fleet.size));
        }
        if *traffic != scenario.traffic.mode {
            return fail(format!("traffic {traffic:?} is not the scenario's traffic.mode {:?}", scenario.traffic.mode));
        }
        if *algorithm != scenario.matcher.algo {
            return fail(format!(
                "algorithm '{algorithm}' is not the scenario's matcher.algo '{}'",
                scenario.matcher.algo
            ));
        }
        if version != env!("CARGO_PKG_VERSION") {
            return fail(format!(
                "written by ridematch {version}; this build ({}) replays its own logs only",
                env!("CARGO_PKG_VERSION")
            ));
        }
        if backend.trim().is_empty() {
            return fail("an empty backend");
        }
        let background = scenario.traffic.background && scenario.traffic.mode != TrafficMode::Off;
        if !background && *private_trips != 0 {
            return fail(format!("{private_trips} private trips without background traffic"));
        }
        match (requests_csv, &scenario.demand.requests_csv) {
            (None, None) => {}
            (Some(c), Some(_)) => {
                if c.in_window != *shared_trips || c.in_window > c.kept || c.kept > c.rows {
                    return fail(format!(
                        "requests_csv counts rows {} >= kept {} >= in_window {} = shared_trips {shared_trips} do not hold",
                        c.rows, c.kept, c.in_window
                    ));
                }
            }
            _ => return fail("requests_csv is given if and only if the scenario's demand.requests_csv is"),
        }
        if let Some(listed) = &self.listed {
            let shared = listed.iter().filter(|t| t.shared).count();
            let private = if background { listed.len() - shared } else { 0 };
            if (*shared_trips, *private_trips) != (shared, private) {
                return fail(format!(
                    "shared_trips {shared_trips} and private_trips {private_trips} are not the {shared} and {private} \
                     the scenario lists"
                ));
            }
        }
        (self.fleet, self.shared_trips, self.private_trips) = (*fleet, *shared_trips, *private_trips);
        Ok(())
    }

    fn place(&mut self, vehicle: u32, node: u32) -> Rule {
        if vehicle as usize != self.vehicles.len() || self.vehicles.len() >= self.fleet {
            return fail(format!(
                "vehicle {vehicle} placed where vehicle {} of a fleet of {} is due",
                self.vehicles.len(),
                self.fleet
            ));
        }
        self.node("node", node)?;
        if let Some(&n) = self.scenario.fleet.nodes.get(vehicle as usize) {
            if n != node {
                return fail(format!("vehicle {vehicle} placed at node {node}, not at fleet.nodes[{vehicle}] = {n}"));
            }
        }
        self.vehicles.push(Vehicle { node, free_ms: self.start_s * MS, load: 0 });
        Ok(())
    }

    fn reveal(&mut self, t_ms: i64, id: u32, (o, d, pax): (u32, u32, u32), direct_s: i64, (q, l): (i64, i64)) -> Rule {
        self.trip_time(t_ms)?;
        self.trip_id(id)?;
        self.node("origin", o)?;
        self.node("destination", d)?;
        if o == d {
            return fail(format!("origin and destination are both node {o}"));
        }
        let capacity = self.scenario.fleet.capacity;
        if !(1..=capacity).contains(&pax) {
            return fail(format!("pax {pax} is outside 1..=fleet.capacity ({capacity})"));
        }
        if self.scenario.demand.requests_csv.is_none() && pax != self.scenario.demand.pax {
            return fail(format!("pax {pax} is not the scenario's demand.pax {}", self.scenario.demand.pax));
        }
        let t_s = t_ms / MS;
        if let Some(listed) = &self.listed {
            match listed.get(id as usize) {
                Some(t) if t.shared && t.time == t_s && (t.origin.0, t.destination.0) == (o, d) => {}
                _ => {
                    return fail(format!("request {id} at {t_s} s from {o} to {d} is not trip {id} the scenario lists"))
                }
            }
        }
        self.direct(direct_s, o, d, "direct_s")?;
        if q != t_s + self.flex_s || l != t_s + direct_s + self.flex_s {
            return fail(format!(
                "latest_departure {q} and latest_arrival {l} are not t + f = {} and t + direct_s + f = {} \
                 (f = flexibility_min = {} s)",
                t_s + self.flex_s,
                t_s + direct_s + self.flex_s,
                self.flex_s
            ));
        }
        if self.requests.len() >= self.shared_trips {
            return fail(format!("more reveals than the start's shared_trips {}", self.shared_trips));
        }
        let r = Request { t_ms, origin: o, destination: d, pax, q_s: q, state: State::Open, assigned_at: None };
        self.requests.insert(id, r);
        self.last_reveal_s = Some(t_s);
        self.since.new += 1;
        self.counts.revealed += 1;
        Ok(())
    }

    /// A direct time: non-negative, not below the free-flow time, and the free-flow time itself under
    /// `traffic = "off"` (where the estimates are the free-flow times).
    fn direct(&self, direct_s: i64, o: u32, d: u32, name: &str) -> Rule {
        let Some(ff) = self.free_flow.tt(NodeId(o), NodeId(d)) else {
            return fail(format!("node {d} is not reachable from node {o}"));
        };
        let off = self.scenario.traffic.mode == TrafficMode::Off;
        if direct_s < ff || (off && direct_s != ff) {
            let rule = if off { "equal to" } else { "at least" };
            return fail(format!("{name} {direct_s} is not {rule} the free-flow time {ff} s from {o} to {d}"));
        }
        Ok(())
    }

    fn expire(&mut self, t_ms: i64, id: u32) -> Rule {
        self.at_update(t_ms)?;
        let r = self.request(id)?;
        if r.state != State::Open {
            return fail(format!("request {id} expires while {:?}: only an open request expires", r.state));
        }
        if t_ms <= r.q_s * MS {
            return fail(format!("request {id} expires at {t_ms} ms, not after its latest departure {} s", r.q_s));
        }
        r.state = State::Expired;
        self.since.expired += 1;
        self.counts.expired += 1;
        Ok(())
    }

    fn assign(&mut self, t_ms: i64, id: u32, vehicle: u32) -> Rule {
        self.at_update(t_ms)?;
        self.vehicle(vehicle)?;
        let (update, reassigning) = (self.updates, self.reassigning);
        let r = self.request(id)?;
        if r.assigned_at == Some(update) {
            return fail(format!("request {id} assigned twice at one update"));
        }
        let from_open = match r.state {
            State::Open => true,
            State::Assigned(_) if reassigning => false,
            s => {
                let why = if reassigning { "" } else { " (this matcher does not reassign)" };
                return fail(format!("request {id} assigned while {s:?}{why}"));
            }
        };
        (r.state, r.assigned_at) = (State::Assigned(vehicle), Some(update));
        self.since.assigned += 1;
        self.since.assigned_from_open += usize::from(from_open);
        self.counts.assigned += 1;
        Ok(())
    }

    fn widen(&mut self, t_ms: i64, id: u32, kind: StopKind, late_s: i64) -> Rule {
        self.at_update(t_ms)?;
        let r = self.request(id)?;
        match (kind, r.state) {
            (StopKind::Pickup, State::Assigned(_)) | (StopKind::Dropoff, State::Assigned(_) | State::Onboard(_)) => {}
            (k, s) => return fail(format!("request {id}'s {k:?} window widened while {s:?}")),
        }
        if late_s <= 0 {
            return fail(format!("late_s {late_s} is not positive"));
        }
        self.since.widened += 1;
        self.counts.widenings += 1;
        Ok(())
    }

    fn rebalance(&mut self, t_ms: i64, vehicle: u32, node: u32) -> Rule {
        self.at_update(t_ms)?;
        self.node("node", node)?;
        let v = *self.vehicle(vehicle)?;
        if v.load > 0 || v.free_ms > t_ms || v.node == node {
            return fail(format!(
                "vehicle {vehicle} rebalanced to node {node} while not idle and empty elsewhere \
                 (at node {}, carrying {}, busy until {} ms)",
                v.node, v.load, v.free_ms
            ));
        }
        self.since.rebalanced += 1;
        self.counts.rebalances += 1;
        Ok(())
    }

    /// A stop of `vehicle` at `node` at `t_ms`, for a pickup with the request's time `waited_for`: a
    /// vehicle serves a stop as soon as it is free (its last link's exit, its previous stop plus the
    /// dwell time), when the request it waited for is due, or at an update that gave it the stop.
    fn stop(&mut self, t_ms: i64, vehicle: u32, node: u32, waited_for: Option<i64>, what: &str) -> Rule {
        self.time(t_ms)?;
        let (dwell, start_ms, delta_ms) = (self.dwell_ms, self.start_s * MS, self.delta_s * MS);
        let v = self.vehicle(vehicle)?;
        let at_update = (t_ms - start_ms) % delta_ms == 0;
        if t_ms != v.free_ms && waited_for != Some(t_ms) && !at_update {
            return fail(format!(
                "vehicle {vehicle} {what} at {t_ms} ms: neither when it became free ({} ms), nor at the request's \
                 time, nor at an update",
                v.free_ms
            ));
        }
        if v.node != node {
            return fail(format!("vehicle {vehicle} {what} at node {node} while it is at node {}", v.node));
        }
        if t_ms < v.free_ms {
            return fail(format!(
                "vehicle {vehicle} {what} at {t_ms} ms, before it is free at {} ms (its last link or stop and dwell_s)",
                v.free_ms
            ));
        }
        v.free_ms = t_ms + dwell;
        Ok(())
    }

    fn pickup(&mut self, t_ms: i64, id: u32, vehicle: u32, direct_now_s: i64) -> Rule {
        let r = *self.request(id)?;
        if r.state != State::Assigned(vehicle) {
            return fail(format!("request {id} picked up by vehicle {vehicle} while {:?}", r.state));
        }
        if t_ms < r.t_ms {
            return fail(format!("request {id} picked up at {t_ms} ms, before its request time {} ms", r.t_ms));
        }
        self.direct(direct_now_s, r.origin, r.destination, "direct_now_s")?;
        self.stop(t_ms, vehicle, r.origin, Some(r.t_ms), "picks up")?;
        let capacity = self.scenario.fleet.capacity;
        let v = self.vehicle(vehicle)?;
        v.load += r.pax;
        if v.load > capacity {
            return fail(format!("vehicle {vehicle} carries {} > fleet.capacity {capacity}", v.load));
        }
        self.requests.get_mut(&id).expect("known").state = State::Onboard(vehicle);
        self.counts.picked_up += 1;
        self.totals.direct_now_s = self.totals.direct_now_s.saturating_add(direct_now_s);
        Ok(())
    }

    fn dropoff(&mut self, t_ms: i64, id: u32, vehicle: u32) -> Rule {
        let r = *self.request(id)?;
        if r.state != State::Onboard(vehicle) {
            return fail(format!("request {id} dropped off by vehicle {vehicle} while {:?}", r.state));
        }
        self.stop(t_ms, vehicle, r.destination, None, "drops off")?;
        self.vehicle(vehicle)?.load -= r.pax;
        self.requests.get_mut(&id).expect("known").state = State::Served;
        self.counts.served += 1;
        Ok(())
    }

    fn listed_private(&self, id: u32) -> Option<Trip> {
        self.listed.as_ref().and_then(|l| l.get(id as usize).copied())
    }

    fn depart(&mut self, t_ms: i64, id: u32) -> Rule {
        self.trip_time(t_ms)?;
        self.trip_id(id)?;
        if self.trips.len() >= self.private_trips {
            return fail(format!("more departures than the start's private_trips {}", self.private_trips));
        }
        let mut node = None;
        if self.listed.is_some() {
            match self.listed_private(id) {
                Some(t) if !t.shared && t.time * MS == t_ms => node = Some(t.origin.0),
                _ => return fail(format!("private trip {id} at {t_ms} ms is not trip {id} the scenario lists")),
            }
        }
        let order = self.trips.len();
        self.trips.insert(id, PrivateTrip { node, departed_ms: t_ms, free_ms: t_ms, links: 0, arrived: false, order });
        self.counts.departed += 1;
        Ok(())
    }

    fn arrive(&mut self, t_ms: i64, id: u32) -> Rule {
        self.time(t_ms)?;
        let destination = self.listed_private(id).map(|t| t.destination.0);
        let Some(p) = self.trips.get_mut(&id) else { return fail(format!("private trip {id} has not departed")) };
        if p.arrived {
            return fail(format!("private trip {id} arrives twice"));
        }
        if p.links == 0 || p.free_ms != t_ms {
            return fail(format!(
                "private trip {id} arrives at {t_ms} ms, not as its last link ends ({} ms)",
                p.free_ms
            ));
        }
        if let (Some(d), Some(n)) = (destination, p.node) {
            if d != n {
                return fail(format!("private trip {id} arrives at node {n}, not at its destination {d}"));
            }
        }
        p.arrived = true;
        self.totals.private_ms = self.totals.private_ms.saturating_add(t_ms - p.departed_ms);
        self.counts.arrived += 1;
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn link(
        &mut self,
        t_ms: i64,
        entered_ms: i64,
        link: u32,
        who: (Option<u32>, Option<u32>),
        metres: f64,
        forced: bool,
        partial: bool,
    ) -> Rule {
        self.time(t_ms)?;
        if entered_ms > t_ms || entered_ms < self.start_s * MS {
            return fail(format!(
                "entered_ms {entered_ms} is not within [the run's start {} ms, t_ms {t_ms}]",
                self.start_s * MS
            ));
        }
        let links = self.net.link_count();
        if link as usize >= links {
            return fail(format!("link {link} is not a link of the network (0..{links})"));
        }
        let (from, to) = self.net.link_ends(link as usize);
        let l = self.net.link(link as usize);
        let (length, free_ms) = (l.length_m as f64, l.free_flow_s * MS);
        if !metres.is_finite() {
            return fail(format!("metres {metres} is not finite"));
        }
        let mode = self.scenario.traffic.mode;
        if forced && mode != TrafficMode::Queue {
            return fail("a forced (gridlock) move outside the queue model");
        }
        if partial {
            // The share of the link covered by free-flow progress: at most (t - entered) / free flow, and
            // exactly that under free flow, where the earliest exit is entered + free flow.
            let bound = if free_ms > 0 {
                length * ((t_ms - entered_ms) as f64 / free_ms as f64).clamp(0.0, 1.0)
            } else {
                length
            };
            let exact = mode == TrafficMode::Off || free_ms == 0;
            if exact && metres.to_bits() != bound.to_bits() {
                return fail(format!("metres {metres} of a partial traversal is not the free-flow share {bound}"));
            }
            let positive = t_ms > entered_ms && length > 0.0;
            if metres < 0.0 || metres > bound * (1.0 + 1e-12) || (positive && metres <= 0.0) {
                return fail(format!(
                    "metres {metres} of a partial traversal is outside (0, {bound}] (the free-flow share of {length} m)"
                ));
            }
        } else {
            if metres.to_bits() != length.to_bits() {
                return fail(format!("metres {metres} is not link {link}'s length {length} m"));
            }
            if t_ms - entered_ms < free_ms {
                return fail(format!(
                    "link {link} traversed in {} ms, faster than its free-flow time {free_ms} ms",
                    t_ms - entered_ms
                ));
            }
        }
        let key = match who {
            (Some(v), None) => {
                let veh = self.vehicle(v)?;
                if veh.node != from.0 {
                    return fail(format!(
                        "vehicle {v} enters link {link} from node {} while at node {}",
                        from.0, veh.node
                    ));
                }
                if entered_ms < veh.free_ms {
                    return fail(format!(
                        "vehicle {v} enters link {link} at {entered_ms} ms, before it is free at {} ms",
                        veh.free_ms
                    ));
                }
                (veh.node, veh.free_ms) = (to.0, t_ms);
                (0, v as usize)
            }
            (None, Some(p)) => {
                let Some(trip) = self.trips.get_mut(&p) else {
                    return fail(format!("private trip {p} drives before it departs"));
                };
                if trip.arrived {
                    return fail(format!("private trip {p} drives after it arrived"));
                }
                if let Some(n) = trip.node.filter(|&n| n != from.0) {
                    return fail(format!("private trip {p} enters link {link} from node {} while at node {n}", from.0));
                }
                if entered_ms < trip.free_ms {
                    return fail(format!(
                        "private trip {p} enters link {link} at {entered_ms} ms, before {} ms (its departure or last link)",
                        trip.free_ms
                    ));
                }
                (trip.node, trip.free_ms, trip.links) = (Some(to.0), t_ms, trip.links + 1);
                (1, trip.order)
            }
            _ => return fail("a link event names exactly one of vehicle and trip"),
        };
        if partial {
            if self.last_partial.is_some_and(|k| k >= key) {
                return fail(
                    "partial traversals come once per vehicle or trip, vehicles first, in id then departure order",
                );
            }
            if self.partial_ms.is_some_and(|t| t != t_ms) {
                return fail("partial traversals all end at the run's end");
            }
            (self.last_partial, self.partial_ms) = (Some(key), Some(t_ms));
            self.partials += 1;
        }
        if forced {
            self.forced += 1;
        }
        self.counts.links += 1;
        self.totals.metres += metres;
        self.totals.moving_ms = self.totals.moving_ms.saturating_add(t_ms - entered_ms);
        Ok(())
    }

    fn update(
        &mut self,
        t_ms: i64,
        [open, new, assigned, expired]: [usize; 4],
        cost_s: f64,
        solution_s: f64,
        status: UpdateStatus,
    ) -> Rule {
        self.time(t_ms)?;
        let t_k = self.next_update_ms();
        if t_ms != t_k {
            return fail(format!("update {} at {t_ms} ms, not at t_k = start + k·Δ = {t_k} ms", self.updates));
        }
        if let Some((id, r)) = self.requests.iter().find(|(_, r)| r.state == State::Open && t_ms > r.q_s * MS) {
            return fail(format!("request {id} is still open after its latest departure {} s: it expires here", r.q_s));
        }
        let s = self.since;
        let open_now = self.requests.values().filter(|r| r.state == State::Open).count() + s.assigned_from_open;
        for (name, logged, replayed) in [
            ("open", open, open_now),
            ("new", new, s.new),
            ("assigned", assigned, s.assigned),
            ("expired", expired, s.expired),
        ] {
            if logged != replayed {
                return fail(format!("{name} = {logged}, but the log replays {replayed} since the previous update"));
            }
        }
        for (name, v) in [("cost_s", cost_s), ("solution_s", solution_s)] {
            if !(v.is_finite() && v >= 0.0) {
                return fail(format!("{name} {v} is not a finite non-negative number of seconds"));
            }
            self.max_matcher_s = self.max_matcher_s.max(v);
        }
        let idle = open == 0;
        if idle != (status == UpdateStatus::Idle) {
            return fail(format!(
                "status {status:?} with {open} open requests: an update is idle exactly when none is open"
            ));
        }
        if idle && (cost_s != 0.0 || solution_s != 0.0 || s.widened > 0 || s.rebalanced > 0 || s.failure) {
            return fail("an idle update (no open request) has no matcher time, widening, rebalancing or failure");
        }
        if s.failure != (status == UpdateStatus::SolverFailure) {
            return fail(format!(
                "status {status:?}, but {} matcher failure logged at this update",
                if s.failure { "a" } else { "no" }
            ));
        }
        self.counts.updates_cut += usize::from(status == UpdateStatus::Cut);
        self.totals.cost_s += cost_s;
        self.totals.solution_s += solution_s;
        self.updates += 1;
        (self.previous_update_ms, self.last_update_ms) = (self.last_update_ms, Some(t_ms));
        self.since = SinceUpdate::default();
        Ok(())
    }

    fn finished(&self) -> bool {
        self.requests.len() == self.shared_trips
            && self.requests.values().all(|r| matches!(r.state, State::Served | State::Expired))
            && self.vehicles.iter().all(|v| v.load == 0)
            && self.trips.len() == self.private_trips
            && self.trips.values().all(|p| p.arrived)
    }

    #[allow(clippy::too_many_arguments)]
    fn end(
        &mut self,
        t_ms: i64,
        reason: EndReason,
        gridlock_moves: u64,
        updates: usize,
        counts: EndCounts,
        totals: EndTotals,
        wall: WallTime,
    ) -> Rule {
        let Some(last_update) = self.last_update_ms else { return fail("the run ends before its first update") };
        if t_ms != last_update {
            return fail(format!("t_ms {t_ms} is not the last update's time {last_update} ms"));
        }
        if self.partial_ms.is_some_and(|p| p != t_ms) {
            return fail("the partial traversals do not end at the run's end");
        }
        if updates != self.updates {
            return fail(format!("updates = {updates}, but the log holds {}", self.updates));
        }
        if self.requests.len() != self.shared_trips {
            return fail(format!(
                "{} requests revealed, not the start's shared_trips {}",
                self.requests.len(),
                self.shared_trips
            ));
        }
        if counts != self.counts {
            return fail(format!("counts {counts:?} are not what the log replays: {:?}", self.counts));
        }
        if self.since.new + self.since.assigned + self.since.expired + self.since.widened + self.since.rebalanced > 0
            || self.since.failure
        {
            return fail("update events after the last update");
        }
        let queue = self.scenario.traffic.mode == TrafficMode::Queue;
        // The simulator counts the gridlock moves from the traversals it marks forced (a head pushed off
        // its link, or a departure pushed onto a full link, marks the traversal it starts or ends), so
        // the count is the number of forced link events, partial ones included.
        if (!queue && gridlock_moves > 0) || gridlock_moves != self.forced {
            return fail(format!(
                "gridlock_moves {gridlock_moves} is not the {} forced link events (and must be 0 outside the \
                 queue model)",
                self.forced
            ));
        }
        let parts = [("traffic_s", wall.traffic_s), ("oracle_s", wall.oracle_s), ("matching_s", wall.matching_s)];
        for (name, v) in parts.iter().copied().chain([("total_s", wall.total_s)]) {
            if !(v.is_finite() && v >= 0.0) {
                return fail(format!("wall.{name} {v} is not a finite non-negative number of seconds"));
            }
        }
        // The matcher's own times are measured inside the matching span of each update.
        let matcher_s = self.totals.cost_s + self.totals.solution_s;
        if wall.matching_s * (1.0 + 1e-9) + 1e-12 < matcher_s {
            return fail(format!(
                "wall.matching_s {} is less than the updates' matcher times ({matcher_s} s), which it includes",
                wall.matching_s
            ));
        }
        let split: f64 = parts.iter().map(|p| p.1).sum();
        if split > wall.total_s * (1.0 + 1e-9) || self.max_matcher_s > wall.total_s {
            return fail(format!(
                "wall.total_s {} is less than its parts ({split} s) or an update's matcher time ({} s)",
                wall.total_s, self.max_matcher_s
            ));
        }
        // The simulator summed the same values in the same order: the bits agree.
        if !totals.same(&self.totals) {
            return fail(format!("totals {totals:?} are not what the log replays: {:?}", self.totals));
        }
        // A trip that never departed has its time in the loading window, after the last update.
        if self.trips.len() < self.private_trips && last_update >= self.window.1 * MS {
            return fail(format!(
                "{} of the start's {} private trips departed, but the run went on past the loading window",
                self.trips.len(),
                self.private_trips
            ));
        }
        let finished = self.finished();
        let last_reveal = self.last_reveal_s.unwrap_or(self.start_s);
        let cap = last_reveal + (self.scenario.end_cap_h * 3600.0).round() as i64;
        match reason {
            EndReason::Finished => {
                if !finished {
                    return fail(
                        "a finished run with a request neither served nor expired, a rider on board or a private \
                         trip that has not arrived",
                    );
                }
                if last_update < last_reveal * MS {
                    return fail("a finished run ends before its last reveal");
                }
            }
            EndReason::TimeCap => {
                if finished {
                    return fail("a run that hit its time cap with everything done would have finished");
                }
                let before = self.previous_update_ms.is_none_or(|p| p < cap * MS);
                if last_update < cap * MS || !before {
                    return fail(format!(
                        "a time cap end at {last_update} ms, not at the first update at or after the cap {} ms \
                         (last reveal + end_cap_h)",
                        cap * MS
                    ));
                }
            }
        }
        Ok(())
    }
}
