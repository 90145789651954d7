//! Simulation fixtures shared by `tests/sim_*.rs`: scenarios from TOML text, runs whose every batch is
//! re-checked, the event log's invariants (docs/simulation.md), and the command line. Included with
//! `#[path]`.
#![allow(dead_code)]

use ridematch::check::check_solution;
use ridematch::model::{Instance, InstanceFile, Solution};
use ridematch::network::{LoadedNetwork, NetSpec, RoadNetwork, TravelTimes};
use ridematch::routing::Holding;
use ridematch::sim::events::EndReason;
use ridematch::sim::replay::replay;
use ridematch::sim::traffic::TrafficMode;
use ridematch::sim::{scenario_matcher, simulate, tables, Event, Observer, Scenario};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

/// The scenario in `text` (as if read from `test.toml`); panics with the message if it is refused.
pub fn scenario(text: &str) -> Scenario {
    Scenario::parse(Path::new("test.toml"), text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// `[[demand.trip]]` tables for `(time, origin, destination, shared)` trips.
pub fn trips_toml(trips: &[(&str, u32, u32, bool)]) -> String {
    trips
        .iter()
        .map(|(time, o, d, shared)| {
            format!("[[demand.trip]]\ntime = \"{time}\"\norigin = {o}\ndestination = {d}\nshared = {shared}\n")
        })
        .collect()
}

/// The network of a NET spec.
pub fn load(spec: &str) -> LoadedNetwork {
    NetSpec::parse(spec).unwrap().load().unwrap()
}

/// An observer that re-checks every batch as `--dump-batches` writes it: the instance rebuilt from
/// its file form (JSON round trip) with the batch's oracle, and the solution read back from JSON, run
/// through the independent checker.
#[derive(Debug)]
pub struct Recheck {
    /// How assigned requests may move (`Reassignable` for Alonso-Mora).
    pub holding: Holding,
    /// Batches seen.
    pub batches: usize,
    /// What failed, by update.
    pub failures: Vec<String>,
}

impl Recheck {
    /// A checker for batches solved by `algo`.
    pub fn for_algo(algo: &str) -> Self {
        let holding = if algo == "alonso-mora" { Holding::Reassignable } else { Holding::Own };
        Recheck { holding, batches: 0, failures: Vec::new() }
    }
}

impl Observer for Recheck {
    fn batch(&mut self, update: usize, instance: &Instance, solution: &Solution) -> Result<(), ridematch::Error> {
        self.batches += 1;
        let file: InstanceFile = serde_json::from_str(&serde_json::to_string(instance.file()).unwrap()).unwrap();
        let solution: Solution = serde_json::from_str(&serde_json::to_string(solution).unwrap()).unwrap();
        match Instance::new(file, instance.oracle_arc()) {
            Err(e) => self.failures.push(format!("update {update}: the batch does not rebuild: {e}")),
            Ok(rebuilt) => {
                let report = check_solution(&rebuilt, &solution, self.holding);
                if !report.ok() {
                    self.failures.push(format!("update {update}: {:?}", report.problems));
                }
            }
        }
        Ok(())
    }
}

/// Runs `scenario` with its own matcher, re-checking every batch; panics if the run fails.
pub fn run(scenario: &Scenario) -> (Vec<Event>, Recheck) {
    let network = scenario.load_network().unwrap_or_else(|e| panic!("{e}"));
    let matcher = scenario_matcher(scenario).unwrap();
    let mut recheck = Recheck::for_algo(&scenario.matcher.algo);
    let events = simulate(scenario, &network, matcher.as_ref(), &mut recheck).unwrap_or_else(|e| panic!("{e}"));
    (events, recheck)
}

/// `(request, vehicle, time ms)` of every event of one kind.
pub fn stops(events: &[Event], pickups: bool) -> Vec<(u32, u32, i64)> {
    events
        .iter()
        .filter_map(|e| match *e {
            Event::Pickup { t_ms, request, vehicle, .. } if pickups => Some((request, vehicle, t_ms)),
            Event::Dropoff { t_ms, request, vehicle } if !pickups => Some((request, vehicle, t_ms)),
            _ => None,
        })
        .collect()
}

/// `(request, vehicle, time s)` of every pickup, times in whole seconds.
pub fn pickups_s(events: &[Event]) -> Vec<(u32, u32, i64)> {
    stops(events, true).into_iter().map(|(r, v, t)| (r, v, t / 1000)).collect()
}

/// `(request, vehicle, time s)` of every drop-off, times in whole seconds.
pub fn dropoffs_s(events: &[Event]) -> Vec<(u32, u32, i64)> {
    stops(events, false).into_iter().map(|(r, v, t)| (r, v, t / 1000)).collect()
}

/// `(link, entered s, exited s)` of every traversal by shared vehicle `v`, in log order.
pub fn vehicle_links(events: &[Event], v: u32) -> Vec<(u32, i64, i64)> {
    links_of(events, |vehicle, _| vehicle == Some(v))
}

/// `(link, entered s, exited s)` of every traversal by private trip `trip`, in log order.
pub fn trip_links(events: &[Event], trip: u32) -> Vec<(u32, i64, i64)> {
    links_of(events, |_, t| t == Some(trip))
}

fn links_of(events: &[Event], keep: impl Fn(Option<u32>, Option<u32>) -> bool) -> Vec<(u32, i64, i64)> {
    events
        .iter()
        .filter_map(|e| match *e {
            Event::Link { t_ms, entered_ms, link, vehicle, trip, .. } if keep(vehicle, trip) => {
                Some((link, entered_ms / 1000, t_ms / 1000))
            }
            _ => None,
        })
        .collect()
}

#[derive(Clone, Copy, Debug)]
struct Revealed {
    t: i64,
    origin: u32,
    destination: u32,
    pax: u32,
    q: i64,
    l: i64,
}

#[derive(Clone, Copy, Debug, Default)]
struct Trace {
    assigned: bool,
    expired: bool,
    pickup: Option<(u32, i64)>,
    dropoff: Option<i64>,
}

/// Every invariant of docs/simulation.md that the log alone shows, as a list of problems (empty: all
/// hold): requests conserved (served + expired = total when the run finished), nobody picked up or
/// dropped off twice, a rider dropped by the vehicle that picked them up, occupancy within capacity at
/// every moment, request times within the loading window, each vehicle at a stop's node when it serves it, consecutive links of one vehicle or
/// trip adjacent (`link_ends`), no complete traversal faster than free flow; with `traffic = "off"`
/// also no widened window and every stop within its window; and the replay of `ridematch analyze`
/// accepts the log.
pub fn invariants(events: &[Event], net: &RoadNetwork) -> Vec<String> {
    let mut bad = Vec::new();
    let Some(Event::Start { scenario, fleet, traffic, .. }) = events.first() else {
        return vec!["the first event is not 'start'".into()];
    };
    let Some(&Event::End { t_ms: end_ms, reason, .. }) = events.last() else {
        return vec!["the last event is not 'end'".into()];
    };
    let capacity = scenario.fleet.capacity;
    let (start, end) = scenario.loading_window();
    let mut revealed: BTreeMap<u32, Revealed> = BTreeMap::new();
    let mut trace: BTreeMap<u32, Trace> = BTreeMap::new();
    // Each vehicle's node (where it stands or the end of its last link) and load.
    let mut at: Vec<Option<u32>> = vec![None; *fleet];
    let mut load = vec![0u32; *fleet];
    let mut last_exit = vec![i64::MIN; *fleet];
    // Each private trip's last link end and exit.
    let mut trip_at: BTreeMap<u32, (u32, i64)> = BTreeMap::new();
    let widens = events.iter().filter(|e| matches!(e, Event::Widen { .. })).count();
    for ev in events {
        match *ev {
            Event::Place { vehicle, node } => at[vehicle as usize] = Some(node),
            Event::Reveal { t_ms, request, origin, destination, pax, latest_departure, latest_arrival, .. } => {
                let t = t_ms / 1000;
                if !(start..end).contains(&t) {
                    bad.push(format!("request {request} revealed at {t}, outside the loading window [{start}, {end})"));
                }
                let r = Revealed { t, origin, destination, pax, q: latest_departure, l: latest_arrival };
                revealed.insert(request, r);
                trace.insert(request, Trace::default());
            }
            Event::Expire { request, .. } => match trace.get_mut(&request) {
                Some(tr) if !tr.assigned && !tr.expired => tr.expired = true,
                _ => bad.push(format!("request {request} expires while unknown, assigned or expired")),
            },
            Event::Assign { request, vehicle, .. } => match trace.get_mut(&request) {
                Some(tr) if !tr.expired && tr.pickup.is_none() && (vehicle as usize) < *fleet => tr.assigned = true,
                _ => bad.push(format!("request {request} assigned while unknown, expired or on board")),
            },
            Event::Pickup { t_ms, request, vehicle, .. } => {
                let (Some(r), Some(tr)) = (revealed.get(&request), trace.get_mut(&request)) else {
                    bad.push(format!("request {request} picked up unrevealed"));
                    continue;
                };
                if !tr.assigned || tr.pickup.is_some() {
                    bad.push(format!("request {request} picked up unassigned or twice"));
                }
                tr.pickup = Some((vehicle, t_ms));
                let v = vehicle as usize;
                if at[v] != Some(r.origin) || t_ms < last_exit[v] || t_ms < r.t * 1000 {
                    bad.push(format!(
                        "request {request}: vehicle {vehicle} picks up at node {:?}, not {}",
                        at[v], r.origin
                    ));
                }
                load[v] += r.pax;
                if load[v] > capacity {
                    bad.push(format!("vehicle {vehicle} carries {} > capacity {capacity} at {t_ms} ms", load[v]));
                }
            }
            Event::Dropoff { t_ms, request, vehicle } => {
                let (Some(r), Some(tr)) = (revealed.get(&request), trace.get_mut(&request)) else {
                    bad.push(format!("request {request} dropped off unrevealed"));
                    continue;
                };
                match tr.pickup {
                    Some((p, t)) if p == vehicle && t <= t_ms && tr.dropoff.is_none() => {}
                    _ => bad.push(format!("request {request} dropped by {vehicle}: not picked up by it, or twice")),
                }
                tr.dropoff = Some(t_ms);
                let v = vehicle as usize;
                if at[v] != Some(r.destination) {
                    bad.push(format!(
                        "request {request}: vehicle {vehicle} drops off at {:?}, not {}",
                        at[v], r.destination
                    ));
                }
                load[v] = load[v].saturating_sub(r.pax);
            }
            Event::Link { t_ms, entered_ms, link, vehicle, trip, partial, .. } => {
                if link as usize >= net.link_count() {
                    bad.push(format!("unknown link {link}"));
                    continue;
                }
                let (from, to) = net.link_ends(link as usize);
                let (from, to) = (from.0, to.0);
                let free_flow_ms = net.link(link as usize).free_flow_s * 1000;
                if partial {
                    if t_ms != end_ms {
                        bad.push(format!("link {link}: a partial traversal before the end"));
                    }
                } else if t_ms - entered_ms < free_flow_ms {
                    bad.push(format!(
                        "link {link} traversed in {} ms < free flow {free_flow_ms} ms",
                        t_ms - entered_ms
                    ));
                }
                match (vehicle, trip) {
                    (Some(v), None) => {
                        let v = v as usize;
                        if at[v] != Some(from) || entered_ms < last_exit[v] {
                            bad.push(format!("vehicle {v} enters link {link} from {from} while at {:?}", at[v]));
                        }
                        (at[v], last_exit[v]) = (Some(to), t_ms);
                    }
                    (None, Some(p)) => {
                        if let Some(&(node, exit)) = trip_at.get(&p) {
                            if node != from || entered_ms < exit {
                                bad.push(format!("private trip {p} enters link {link} from {from} while at {node}"));
                            }
                        }
                        trip_at.insert(p, (to, t_ms));
                    }
                    _ => bad.push(format!("link {link}: traversal by neither one vehicle nor one trip")),
                }
            }
            _ => {}
        }
    }
    let total = trace.len();
    let served = trace.values().filter(|t| t.dropoff.is_some()).count();
    let expired = trace.values().filter(|t| t.expired).count();
    if reason == EndReason::Finished {
        if served + expired != total {
            bad.push(format!("finished with served {served} + expired {expired} != total {total}"));
        }
        if let Some((v, l)) = load.iter().enumerate().find(|(_, &l)| l > 0) {
            bad.push(format!("finished with vehicle {v} carrying {l}"));
        }
    }
    if *traffic == TrafficMode::Off {
        if widens > 0 {
            bad.push(format!("{widens} windows widened under free flow"));
        }
        for (request, tr) in &trace {
            let r = &revealed[request];
            if tr.pickup.is_some_and(|(_, t)| t > r.q * 1000) || tr.dropoff.is_some_and(|t| t > r.l * 1000) {
                bad.push(format!("request {request} served outside its window under free flow"));
            }
        }
    }
    // The replay that `analyze` runs accepts every log the simulator writes.
    let numbered: Vec<(usize, Event)> = events.iter().cloned().enumerate().map(|(i, e)| (i + 1, e)).collect();
    match TravelTimes::free_flow(net) {
        Err(e) => bad.push(format!("free-flow oracle: {e}")),
        Ok(ff) => {
            if let Err(e) = replay(&numbered, net, &ff) {
                bad.push(format!("replay: {e}"));
            }
        }
    }
    match tables(events) {
        Err(e) => bad.push(format!("tables: {e}")),
        Ok(t) => {
            let s = &t.summary;
            if (s.requests_total, s.requests_served, s.requests_expired) != (total, served, expired) {
                bad.push(format!(
                    "summary counts {:?} != log counts {:?}",
                    (s.requests_total, s.requests_served, s.requests_expired),
                    (total, served, expired)
                ));
            }
        }
    }
    bad
}

/// Runs the binary.
pub fn ridematch(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    out
}

/// Runs the binary, expecting success.
pub fn ok(args: &[&str]) -> Output {
    let out = ridematch(args);
    assert!(out.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// A path as `&str`.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
