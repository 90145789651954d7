//! The schedule checker against a deliberately simple reference evaluator (issue 2, point 7), and the
//! solution checker against hand-broken solutions.
//!
//! The reference below is written from docs/model.md ("Schedule feasibility") alone. It walks the plan from
//! the anchor: arrival = previous departure + `tt`; a pickup waits until `e_r`; pickup ≤ `q_r` (z1);
//! drop-off ≤ `l_r` (z2); a drop-off needs an earlier pickup (or the rider on board); load ≤ `cap_v`
//! (z0); every onboard rider and every picked-up rider is dropped off; every assigned rider is served
//! (with `Holding::Own`); nothing of another vehicle is touched; dwell is added after each stop.
//! It shares no code with `ridematch::routing::schedule`: it reads the raw [`InstanceFile`] and only
//! asks the oracle for `tt`.
//!
//! Conventions for a faulty stop (the only places where SPEC leaves a choice), which both sides follow:
//! the vehicle still drives to a faulty stop's node, but a faulty stop neither waits, nor changes the
//! load, nor is held to a time window; a stop of an unknown request is skipped (no node, no dwell);
//! after a leg without a path, times are unknown, so no window is checked. `MissingAssigned` is reported
//! only for an assigned request the plan never mentions (a pickup without its drop-off is a
//! `MissingDropoff`, a drop-off without its pickup a `Precedence` fault).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::check::{check_solution, solution_from_plans, Problem};
use ridematch::model::{
    Instance, InstanceFile, NodeId, Request, RequestId, Solution, Stop, StopKind, Vehicle, VehicleId, INSTANCE_FORMAT,
    INSTANCE_VERSION,
};
use ridematch::network::{grid, Link, LinkClass, Node, RoadNetwork, TravelTimes};
use ridematch::routing::{check_plan, Constraint, Holding};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

// ---------------------------------------------------------------------------------------------------
// The reference evaluator.

/// A violation as the reference sees it: stop position, request, constraint, amount.
type RefViolation = (Option<usize>, Option<u32>, Constraint, i64);

#[derive(Debug, PartialEq, Eq)]
struct RefSchedule {
    times: Vec<i64>,
    end_time: i64,
    route_duration: i64,
    drive_time: i64,
    passenger_delay: i64,
}

/// Evaluates `plan` for vehicle `v` of `file`, from first principles.
fn reference(
    file: &InstanceFile,
    tt: &dyn Fn(NodeId, NodeId) -> Option<i64>,
    v: usize,
    plan: &[Stop],
    reassignable: bool,
) -> Result<RefSchedule, Vec<RefViolation>> {
    let n = file.requests.len();
    // holder[r] = (vehicle, onboard?)
    let mut holder: Vec<Option<(usize, bool)>> = vec![None; n];
    for (u, veh) in file.vehicles.iter().enumerate() {
        for r in &veh.onboard {
            holder[r.index()] = Some((u, true));
        }
        for r in &veh.assigned {
            holder[r.index()] = Some((u, false));
        }
    }
    let veh = &file.vehicles[v];
    let cap = i64::from(veh.capacity);
    let mut bad: Vec<RefViolation> = Vec::new();
    let mut aboard = vec![false; n];
    let mut load = 0i64;
    for r in &veh.onboard {
        aboard[r.index()] = true;
        load += i64::from(file.requests[r.index()].pax);
    }
    if load > cap {
        bad.push((None, None, Constraint::Capacity, load - cap));
    }
    let mut picked = vec![false; n];
    let mut dropped = vec![false; n];
    let mut mentioned = vec![false; n];
    let (mut t, mut here, mut timed) = (veh.anchor_time, veh.anchor, true);
    let (mut drive, mut delay) = (0i64, 0i64);
    let mut times = Vec::new();
    for (k, s) in plan.iter().enumerate() {
        let r = s.request.index();
        if r >= n {
            bad.push((Some(k), Some(s.request.0), Constraint::UnknownRequest, 0));
            times.push(t);
            continue;
        }
        mentioned[r] = true;
        let req = &file.requests[r];
        let node = if s.kind == StopKind::Pickup { req.origin } else { req.destination };
        if timed {
            if let Some(leg) = tt(here, node) {
                t += leg;
                drive += leg;
            } else {
                bad.push((Some(k), Some(s.request.0), Constraint::Unreachable, 0));
                timed = false;
            }
        }
        here = node;
        if let Some((u, on)) = holder[r] {
            if u != v && (on || !reassignable) {
                bad.push((Some(k), Some(s.request.0), Constraint::WrongVehicle, 0));
            }
        }
        let my_onboard = holder[r] == Some((v, true));
        match s.kind {
            StopKind::Pickup if my_onboard => bad.push((Some(k), Some(s.request.0), Constraint::PickupOfOnboard, 0)),
            StopKind::Pickup if picked[r] => bad.push((Some(k), Some(s.request.0), Constraint::DuplicateStop, 0)),
            StopKind::Pickup => {
                picked[r] = true;
                aboard[r] = true;
                if t < req.earliest_departure {
                    t = req.earliest_departure;
                }
                if timed && t > req.latest_departure {
                    bad.push((Some(k), Some(s.request.0), Constraint::LatestDeparture, t - req.latest_departure));
                }
                load += i64::from(req.pax);
                if load > cap {
                    bad.push((Some(k), Some(s.request.0), Constraint::Capacity, load - cap));
                }
            }
            StopKind::Dropoff if dropped[r] => bad.push((Some(k), Some(s.request.0), Constraint::DuplicateStop, 0)),
            StopKind::Dropoff => {
                dropped[r] = true;
                if aboard[r] {
                    aboard[r] = false;
                    if timed && t > req.latest_arrival {
                        bad.push((Some(k), Some(s.request.0), Constraint::LatestArrival, t - req.latest_arrival));
                    }
                    load -= i64::from(req.pax);
                    let h = tt(req.origin, req.destination).expect("valid requests are reachable");
                    delay += t - (req.earliest_departure + h);
                } else {
                    bad.push((Some(k), Some(s.request.0), Constraint::Precedence, 0));
                }
            }
        }
        times.push(t);
        t += file.dwell_s;
    }
    for (r, _) in aboard.iter().enumerate().filter(|(_, &on)| on) {
        bad.push((None, Some(r as u32), Constraint::MissingDropoff, 0));
    }
    if !reassignable {
        for r in &veh.assigned {
            if !mentioned[r.index()] {
                bad.push((None, Some(r.0), Constraint::MissingAssigned, 0));
            }
        }
    }
    if !bad.is_empty() {
        bad.sort();
        return Err(bad);
    }
    let end_time = if plan.is_empty() { veh.anchor_time } else { t };
    Ok(RefSchedule {
        times,
        end_time,
        route_duration: end_time - veh.anchor_time,
        drive_time: drive,
        passenger_delay: delay,
    })
}

// ---------------------------------------------------------------------------------------------------
// Random worlds: a small network, requests, vehicles with feasible existing plans.

struct World {
    file: InstanceFile,
    oracle: Arc<TravelTimes>,
    inst: Instance,
}

const LINK: Link =
    Link { length_m: 200, free_flow_s: 20, capacity_vph: 1800.0, bpr_b: 0.15, bpr_power: 4.0, class: LinkClass::Local };

/// A `rows × cols` lattice whose streets are two-way, one-way either way or missing at random, so some
/// pairs have no path (the `Unreachable` case).
fn lattice(rows: usize, cols: usize, rng: &mut ChaCha8Rng) -> RoadNetwork {
    let mut net = RoadNetwork::new(format!("lattice:{rows}x{cols}"));
    for i in 0..rows {
        for j in 0..cols {
            net.add_node(Node { x: j as f64 * 200.0, y: i as f64 * 200.0, through: true });
        }
    }
    let id = |i: usize, j: usize| NodeId((i * cols + j) as u32);
    for i in 0..rows {
        for j in 0..cols {
            for (a, b) in [(i, j + 1), (i + 1, j)] {
                if a < rows && b < cols {
                    let dir = rng.gen_range(0..10);
                    if dir < 8 {
                        net.add_link(id(i, j), id(a, b), LINK.clone());
                    }
                    if dir < 6 || dir == 9 {
                        net.add_link(id(a, b), id(i, j), LINK.clone());
                    }
                }
            }
        }
    }
    net
}

fn world(seed: u64) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (rows, cols) = (rng.gen_range(1..=4), rng.gen_range(2..=5));
    let net = if rng.gen_bool(0.5) { grid(rows, cols) } else { lattice(rows, cols, &mut rng) };
    let link_times: Vec<i64> = if rng.gen_bool(0.3) {
        net.free_flow_times()
    } else {
        (0..net.link_count()).map(|_| rng.gen_range(1..=60)).collect()
    };
    let oracle = Arc::new(TravelTimes::build(&net, &link_times).expect("small network"));
    let n_nodes = net.node_count() as u32;
    let pairs: Vec<(NodeId, NodeId)> = (0..n_nodes)
        .flat_map(|a| (0..n_nodes).map(move |b| (NodeId(a), NodeId(b))))
        .filter(|&(a, b)| oracle.tt(a, b).is_some())
        .collect();
    let now = 1000;
    let n_req = rng.gen_range(1..=8);
    let mut requests: Vec<Request> = (0..n_req)
        .map(|i| {
            let (o, d) = *pairs.choose(&mut rng).expect("o = d is always reachable");
            let h = oracle.tt(o, d).expect("reachable");
            let e = now + rng.gen_range(-200..=200);
            Request {
                id: RequestId(i),
                origin: o,
                destination: d,
                request_time: e - rng.gen_range(0..=30),
                earliest_departure: e,
                latest_departure: e + rng.gen_range(0..=300),
                latest_arrival: e + h + rng.gen_range(0..=400),
                pax: if rng.gen_bool(0.7) { 1 } else { rng.gen_range(2..=3) },
                direct_s: None,
            }
        })
        .collect();
    let n_veh = rng.gen_range(1..=3);
    let mut vehicles: Vec<Vehicle> = (0..n_veh)
        .map(|i| Vehicle {
            id: VehicleId(i),
            capacity: rng.gen_range(1..=4),
            anchor: NodeId(rng.gen_range(0..n_nodes)),
            anchor_time: now + rng.gen_range(0..=30),
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        })
        .collect();
    // Holdings.
    for r in &requests {
        if rng.gen_bool(0.45) {
            let v = &mut vehicles[rng.gen_range(0..n_veh as usize)];
            let load: u32 = v.onboard.iter().map(|q| requests[q.index()].pax).sum();
            if rng.gen_bool(0.5) && load + r.pax <= v.capacity {
                v.onboard.push(r.id);
            } else if r.pax <= v.capacity {
                v.assigned.push(r.id);
            }
        }
    }
    let dwell = if rng.gen_bool(0.6) { 0 } else { rng.gen_range(1..=15) };
    let mut file = InstanceFile {
        format: INSTANCE_FORMAT.into(),
        version: INSTANCE_VERSION,
        network: net.name().into(),
        now,
        dwell_s: dwell,
        requests: vec![],
        vehicles: vec![],
        link_times_s: None,
        meta: BTreeMap::new(),
    };
    // Existing plans: a random valid interleaving, or the sequential order if that overloads; windows
    // are stretched until the plan is on time; a vehicle whose plan has a leg without a path is idled.
    for vi in 0..vehicles.len() {
        let v = &vehicles[vi];
        let mut avail: Vec<Stop> = v.onboard.iter().map(|&r| Stop::dropoff(r)).collect();
        avail.extend(v.assigned.iter().map(|&r| Stop::pickup(r)));
        let mut plan = Vec::new();
        while !avail.is_empty() {
            let s = avail.swap_remove(rng.gen_range(0..avail.len()));
            if s.kind == StopKind::Pickup {
                avail.push(Stop::dropoff(s.request));
            }
            plan.push(s);
        }
        let sequential: Vec<Stop> = v
            .onboard
            .iter()
            .map(|&r| Stop::dropoff(r))
            .chain(v.assigned.iter().flat_map(|&r| [Stop::pickup(r), Stop::dropoff(r)]))
            .collect();
        vehicles[vi].plan = plan;
        file.requests.clone_from(&requests);
        file.vehicles.clone_from(&vehicles);
        let tt = |a, b| oracle.tt(a, b);
        let mut result = reference(&file, &tt, vi, &vehicles[vi].plan, false);
        if result.as_ref().is_err_and(|e| e.iter().any(|x| x.2 == Constraint::Capacity)) {
            vehicles[vi].plan = sequential;
            file.vehicles.clone_from(&vehicles);
            result = reference(&file, &tt, vi, &vehicles[vi].plan, false);
        }
        if let Err(violations) = result {
            if violations.iter().any(|x| x.2 == Constraint::Unreachable) {
                let v = &mut vehicles[vi];
                (v.onboard, v.assigned, v.plan) = (vec![], vec![], vec![]);
            } else {
                for (_, r, c, by) in violations {
                    let r = &mut requests[r.expect("a window violation names its request") as usize];
                    match c {
                        Constraint::LatestDeparture => r.latest_departure += by,
                        Constraint::LatestArrival => r.latest_arrival += by,
                        other => panic!("unexpected {other:?} in a constructed plan"),
                    }
                }
            }
        }
    }
    file.requests = requests;
    file.vehicles = vehicles;
    let tt = |a, b| oracle.tt(a, b);
    for v in 0..file.vehicles.len() {
        assert!(reference(&file, &tt, v, &file.vehicles[v].plan, false).is_ok(), "constructed plans are feasible");
    }
    let inst = match Instance::new(file.clone(), Arc::clone(&oracle)) {
        Ok(inst) => inst,
        Err(e) => panic!("an instance whose plans the reference accepts was rejected: {e}\n{file:#?}"),
    };
    World { file, oracle, inst }
}

// ---------------------------------------------------------------------------------------------------
// Candidate plans: the existing plan edited by a list of operations.

#[derive(Clone, Debug)]
enum Op {
    /// Insert the pickup and drop-off of request `r` (any request: pool, own or another vehicle's).
    InsertPair {
        r: u32,
        i: u32,
        j: u32,
    },
    /// Insert one stop.
    InsertStop {
        r: u32,
        pickup: bool,
        at: u32,
    },
    /// Insert a stop of a request the instance does not have.
    InsertUnknown {
        at: u32,
    },
    Remove {
        at: u32,
    },
    Duplicate {
        at: u32,
        to: u32,
    },
    Swap {
        a: u32,
        b: u32,
    },
    FlipKind {
        at: u32,
    },
    Shuffle {
        seed: u64,
    },
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (any::<u32>(), any::<u32>(), any::<u32>()).prop_map(|(r, i, j)| Op::InsertPair { r, i, j }),
        1 => (any::<u32>(), any::<bool>(), any::<u32>()).prop_map(|(r, pickup, at)| Op::InsertStop { r, pickup, at }),
        1 => any::<u32>().prop_map(|at| Op::InsertUnknown { at }),
        2 => any::<u32>().prop_map(|at| Op::Remove { at }),
        1 => (any::<u32>(), any::<u32>()).prop_map(|(at, to)| Op::Duplicate { at, to }),
        2 => (any::<u32>(), any::<u32>()).prop_map(|(a, b)| Op::Swap { a, b }),
        1 => any::<u32>().prop_map(|at| Op::FlipKind { at }),
        1 => any::<u64>().prop_map(|seed| Op::Shuffle { seed }),
    ]
}

fn apply(plan: &mut Vec<Stop>, op: &Op, n_req: u32) {
    let pos = |x: u32, len: usize| x as usize % (len + 1);
    match *op {
        Op::InsertPair { r, i, j } => {
            let r = RequestId(r % n_req);
            let i = pos(i, plan.len());
            plan.insert(i, Stop::pickup(r));
            let j = i + 1 + (j as usize % (plan.len() - i));
            plan.insert(j, Stop::dropoff(r));
        }
        Op::InsertStop { r, pickup, at } => {
            let r = RequestId(r % n_req);
            let at = pos(at, plan.len());
            plan.insert(at, if pickup { Stop::pickup(r) } else { Stop::dropoff(r) });
        }
        Op::InsertUnknown { at } => {
            let at = pos(at, plan.len());
            plan.insert(at, Stop::pickup(RequestId(n_req + at as u32 % 3)));
        }
        Op::Remove { at } if !plan.is_empty() => {
            plan.remove(at as usize % plan.len());
        }
        Op::Duplicate { at, to } if !plan.is_empty() => {
            let s = plan[at as usize % plan.len()];
            let to = pos(to, plan.len());
            plan.insert(to, s);
        }
        Op::Swap { a, b } if !plan.is_empty() => {
            let len = plan.len();
            plan.swap(a as usize % len, b as usize % len);
        }
        Op::FlipKind { at } if !plan.is_empty() => {
            let len = plan.len();
            let s = &mut plan[at as usize % len];
            s.kind = if s.kind == StopKind::Pickup { StopKind::Dropoff } else { StopKind::Pickup };
        }
        Op::Shuffle { seed } => plan.shuffle(&mut ChaCha8Rng::seed_from_u64(seed)),
        _ => {}
    }
}

static FEASIBLE: AtomicUsize = AtomicUsize::new(0);
static INFEASIBLE: AtomicUsize = AtomicUsize::new(0);
static NONEMPTY_FEASIBLE: AtomicUsize = AtomicUsize::new(0);
static KINDS_SEEN: AtomicUsize = AtomicUsize::new(0);

fn kind_bit(c: Constraint) -> usize {
    1 << (c as usize)
}

/// The checker and the reference agree on the verdict, every violation (stop, request, constraint,
/// amount) and, for feasible plans, the stop times, end time, route duration, drive time and delay.
fn agree(w: &World, v: usize, plan: &[Stop], holding: Holding) -> Result<(), TestCaseError> {
    let tt = |a, b| w.oracle.tt(a, b);
    let want = reference(&w.file, &tt, v, plan, holding == Holding::Reassignable);
    let got = check_plan(&w.inst, VehicleId(v as u32), plan, holding);
    match (want, got) {
        (Ok(want), Ok(got)) => {
            FEASIBLE.fetch_add(1, Ordering::Relaxed);
            if !plan.is_empty() {
                NONEMPTY_FEASIBLE.fetch_add(1, Ordering::Relaxed);
            }
            prop_assert_eq!(&got.times, &want.times, "stop times of {:?}", plan);
            prop_assert_eq!(got.end_time, want.end_time);
            prop_assert_eq!(got.route_duration, want.route_duration);
            prop_assert_eq!(got.drive_time, want.drive_time);
            prop_assert_eq!(got.passenger_delay, want.passenger_delay);
        }
        (Err(want), Err(got)) => {
            INFEASIBLE.fetch_add(1, Ordering::Relaxed);
            prop_assert!(got.iter().all(|x| x.vehicle == VehicleId(v as u32)));
            let mut got: Vec<RefViolation> =
                got.iter().map(|x| (x.stop, x.request.map(|r| r.0), x.constraint, x.by)).collect();
            got.sort();
            for x in &want {
                KINDS_SEEN.fetch_or(kind_bit(x.2), Ordering::Relaxed);
            }
            prop_assert_eq!(got, want, "violations of {:?} (holding {:?})", plan, holding);
        }
        (want, got) => {
            return Err(TestCaseError::fail(format!(
                "verdicts differ for {plan:?} ({holding:?}):\n reference {want:?}\n checker {got:?}"
            )))
        }
    }
    Ok(())
}

/// Proptest cases: `default`, or `PROPTEST_CASES` from the environment for longer hunts.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

#[test]
fn check_plan_agrees_with_the_reference_evaluator() {
    let start = Instant::now();
    let cases = cases(4000);
    let mut runner = TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    let strategy = (any::<u64>(), any::<u32>(), proptest::collection::vec(op(), 0..6), any::<bool>());
    runner
        .run(&strategy, |(seed, v, ops, reassignable)| {
            let w = world(seed);
            let v = v as usize % w.file.vehicles.len();
            let mut plan = w.file.vehicles[v].plan.clone();
            let holding = if reassignable { Holding::Reassignable } else { Holding::Own };
            // The existing plan itself is feasible under both holdings.
            agree(&w, v, &plan, holding)?;
            for op in &ops {
                apply(&mut plan, op, w.file.requests.len() as u32);
                agree(&w, v, &plan, holding)?;
            }
            Ok(())
        })
        .unwrap();
    // The generator is not vacuous: both verdicts are common, and every kind of fault occurs.
    let (ok, bad) = (FEASIBLE.load(Ordering::Relaxed), INFEASIBLE.load(Ordering::Relaxed));
    let cases = cases as usize;
    assert!(ok > cases / 2 && bad > cases / 2, "feasible {ok}, infeasible {bad}");
    assert!(NONEMPTY_FEASIBLE.load(Ordering::Relaxed) > cases / 4);
    let seen = KINDS_SEEN.load(Ordering::Relaxed);
    for c in [
        Constraint::Capacity,
        Constraint::LatestDeparture,
        Constraint::LatestArrival,
        Constraint::Precedence,
        Constraint::DuplicateStop,
        Constraint::MissingDropoff,
        Constraint::MissingAssigned,
        Constraint::PickupOfOnboard,
        Constraint::WrongVehicle,
        Constraint::UnknownRequest,
        Constraint::Unreachable,
    ] {
        assert!(seen & kind_bit(c) != 0, "no case exercised {c:?}");
    }
    eprintln!("check_plan: {ok} feasible and {bad} infeasible plans in {:?}", start.elapsed());
}

// ---------------------------------------------------------------------------------------------------
// Hand-computed cases on grid:1x4 (a line 0 - 1 - 2 - 3, 20 s per link; GRID_SPEED_MPS, GRID_SPACING_M).

fn line_instance(dwell: i64, capacity: u32) -> Instance {
    let oracle = Arc::new(TravelTimes::free_flow(&grid(1, 4)).unwrap());
    let req = |id, o, d, e, q, l, pax| Request {
        id: RequestId(id),
        origin: NodeId(o),
        destination: NodeId(d),
        request_time: e,
        earliest_departure: e,
        latest_departure: q,
        latest_arrival: l,
        pax,
        direct_s: None,
    };
    let file = InstanceFile {
        format: INSTANCE_FORMAT.into(),
        version: INSTANCE_VERSION,
        network: "grid:1x4".into(),
        now: 100,
        dwell_s: dwell,
        requests: vec![
            // r0: 1 -> 3, H = 40; e = 150 forces a wait at the pickup.
            req(0, 1, 3, 150, 160, 200, 1),
            // r1: 0 -> 2, H = 40, two riders.
            req(1, 0, 2, 90, 130, 190, 2),
            // r2: on board vehicle 0, to node 2, H = 40.
            req(2, 0, 2, 0, 60, 200, 1),
        ],
        vehicles: vec![Vehicle {
            id: VehicleId(0),
            capacity,
            anchor: NodeId(0),
            anchor_time: 100,
            onboard: vec![RequestId(2)],
            assigned: vec![],
            plan: vec![Stop::dropoff(RequestId(2))],
        }],
        link_times_s: None,
        meta: BTreeMap::new(),
    };
    Instance::new(file, oracle).unwrap()
}

fn line_plan() -> [Stop; 5] {
    let (p, d) = (Stop::pickup, Stop::dropoff);
    [p(RequestId(1)), p(RequestId(0)), d(RequestId(2)), d(RequestId(1)), d(RequestId(0))]
}

#[test]
fn hand_computed_schedule_with_waiting() {
    // P1 at node 0 at 100; P0 at node 1: arrives 120, waits to e = 150; D2 and D1 at node 2 at 170;
    // D0 at node 3 at 190 (l = 200). Drive 0 + 20 + 20 + 0 + 20 = 60 s. Delay: D2 170 - (0 + 40) = 130,
    // D1 170 - (90 + 40) = 40, D0 190 - (150 + 40) = 0.
    let s = check_plan(&line_instance(0, 4), VehicleId(0), &line_plan(), Holding::Own).unwrap();
    assert_eq!(s.times, vec![100, 150, 170, 170, 190]);
    assert_eq!((s.end_time, s.route_duration, s.drive_time, s.passenger_delay), (190, 90, 60, 170));
}

#[test]
fn hand_computed_dwell_makes_the_last_drop_off_late() {
    // Dwell 5 s: 100 (leave 105), 150 (leave 155), 175, 180, 205 > l = 200: z2 broken by 5 s.
    let e = check_plan(&line_instance(5, 4), VehicleId(0), &line_plan(), Holding::Own).unwrap_err();
    assert_eq!(e.len(), 1);
    assert_eq!(
        (e[0].stop, e[0].request, e[0].constraint, e[0].by),
        (Some(4), Some(RequestId(0)), Constraint::LatestArrival, 5)
    );
    assert!(e[0].to_string().contains("z2 latest arrival broken by 5 s"), "{}", e[0]);
}

#[test]
fn hand_computed_capacity_violation() {
    // Capacity 3: r2 (1) + r1 (2) + r0 (1) = 4 on board after the second pickup.
    let e = check_plan(&line_instance(0, 3), VehicleId(0), &line_plan(), Holding::Own).unwrap_err();
    assert_eq!(e.len(), 1);
    assert_eq!((e[0].stop, e[0].constraint, e[0].by), (Some(1), Constraint::Capacity, 1));
}

/// Regression: a drop-off before the pickup of the same request was reported as a precedence fault
/// *and* a "second pickup" (DuplicateStop), and the rider left on board was not reported. Found by
/// `check_plan_agrees_with_the_reference_evaluator` with the plan `[D1, P1, D1]`.
#[test]
fn regression_dropoff_before_pickup_is_not_a_second_pickup() {
    let inst = line_instance(0, 4);
    let (p, d, r1) = (Stop::pickup, Stop::dropoff, RequestId(1));
    let kinds = |plan: &[Stop]| {
        let e = check_plan(&inst, VehicleId(0), plan, Holding::Own).unwrap_err();
        let mut k: Vec<_> = e.iter().map(|x| (x.stop, x.constraint)).collect();
        k.sort();
        k
    };
    // D2 and D1 at node 2 at 140, then P1 back at node 0 at 180 > q = 130, so z1 is broken too.
    let (miss, prec, late) =
        ((None, Constraint::MissingDropoff), (Some(1), Constraint::Precedence), (Some(2), Constraint::LatestDeparture));
    assert_eq!(kinds(&[d(RequestId(2)), d(r1), p(r1)]), vec![miss, prec, late]);
    assert_eq!(
        kinds(&[d(RequestId(2)), d(r1), p(r1), d(r1)]),
        vec![miss, prec, late, (Some(3), Constraint::DuplicateStop)]
    );
}

// ---------------------------------------------------------------------------------------------------
// The solution checker (ridematch::check) on hand-broken solutions.

/// [`line_instance`] with a second, idle vehicle at node 3, and the solution where vehicle 0 serves
/// r1 (`[P1, D2, D1]`: times 100, 140, 140; route 40 s) and vehicle 1 serves r0 (from node 3 to node 1
/// in 40 s, waits to 150, drops off at node 3 at 190; route 90 s). Total 130 s, both pool requests served.
fn two_vehicle_case() -> (Instance, Solution) {
    let mut file = line_instance(0, 4).file().clone();
    file.vehicles.push(Vehicle {
        id: VehicleId(1),
        capacity: 2,
        anchor: NodeId(3),
        anchor_time: 100,
        onboard: vec![],
        assigned: vec![],
        plan: vec![],
    });
    let inst = Instance::new(file, Arc::new(TravelTimes::free_flow(&grid(1, 4)).unwrap())).unwrap();
    let (p, d) = (Stop::pickup, Stop::dropoff);
    let plans = vec![vec![p(RequestId(1)), d(RequestId(2)), d(RequestId(1))], vec![p(RequestId(0)), d(RequestId(0))]];
    let sol = solution_from_plans(&inst, "hand", &plans, Holding::Own, Default::default()).unwrap();
    (inst, sol)
}

fn messages(inst: &Instance, sol: &Solution) -> Vec<String> {
    check_solution(inst, sol, Holding::Own).problems.iter().map(Problem::to_string).collect()
}

#[test]
fn untampered_solution_holds_with_hand_computed_totals() {
    let (inst, sol) = two_vehicle_case();
    assert!(sol.verified);
    assert_eq!(sol.served, vec![RequestId(0), RequestId(1)]);
    assert!(sol.unserved.is_empty());
    assert_eq!((sol.served_count, sol.total_route_duration_s), (2, 130));
    let times: Vec<Vec<i64>> = sol.vehicles.iter().map(|v| v.stops.iter().map(|s| s.time).collect()).collect();
    assert_eq!(times, vec![vec![100, 140, 140], vec![150, 190]]);
    let report = check_solution(&inst, &sol, Holding::Own);
    assert!(report.ok(), "{:?}", report.problems);
    assert_eq!(report.total_route_duration_s, 130);
}

#[test]
fn tampered_time_is_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.vehicles[0].stops[1].time = 141;
    assert_eq!(messages(&inst, &sol), vec!["vehicle 0, stop 1: reported time 141 but the schedule gives 140"]);
}

#[test]
fn tampered_node_is_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.vehicles[1].stops[0].node = NodeId(2);
    assert_eq!(messages(&inst, &sol), vec!["vehicle 1, stop 0: reported node 2 but request 0 is at node 1"]);
}

#[test]
fn tampered_served_lists_and_count_are_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.served = vec![RequestId(1)];
    sol.unserved = vec![RequestId(0)];
    sol.served_count = 3;
    assert_eq!(
        messages(&inst, &sol),
        vec![
            "served: reported [1] but the plans serve [0, 1]",
            "unserved: reported [0] but the plans leave []",
            "served_count: reported 3 but the plans serve 2",
        ]
    );
}

#[test]
fn wrong_total_duration_is_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.total_route_duration_s = 131;
    assert_eq!(messages(&inst, &sol), vec!["total_route_duration_s: reported 131 but the plans give 130"]);
}

#[test]
fn missing_onboard_dropoff_is_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.vehicles[0].stops.remove(1); // D2, the onboard rider's drop-off
    let report = check_solution(&inst, &sol, Holding::Own);
    assert_eq!(report.problems.len(), 1, "{:?}", report.problems);
    match &report.problems[0] {
        Problem::Plan(v) => {
            assert_eq!(
                (v.vehicle, v.request, v.constraint),
                (VehicleId(0), Some(RequestId(2)), Constraint::MissingDropoff)
            );
        }
        other => panic!("expected a plan violation, got {other}"),
    }
    assert_eq!(
        report.problems[0].to_string(),
        "vehicle 0, request 2: missing drop-off (on board but never dropped off)"
    );
    // Leaving the vehicle out altogether (an empty plan) is the same fault.
    let (inst, mut sol) = two_vehicle_case();
    sol.vehicles.remove(0);
    let report = check_solution(&inst, &sol, Holding::Own);
    assert!(report.problems.iter().any(|p| matches!(p, Problem::Plan(v) if v.constraint == Constraint::MissingDropoff
        && v.request == Some(RequestId(2)))));
}

#[test]
fn request_served_by_two_vehicles_is_rejected() {
    let (inst, _) = two_vehicle_case();
    let (p, d) = (Stop::pickup, Stop::dropoff);
    // Vehicle 0 also serves r0: [P1, P0, D2, D1, D0] is feasible on its own (see hand_computed_schedule).
    let plans = vec![
        vec![p(RequestId(1)), p(RequestId(0)), d(RequestId(2)), d(RequestId(1)), d(RequestId(0))],
        vec![p(RequestId(0)), d(RequestId(0))],
    ];
    let sol = solution_from_plans(&inst, "hand", &plans, Holding::Own, Default::default()).unwrap();
    assert!(!sol.verified, "solution_from_plans must not verify a double service");
    assert_eq!(messages(&inst, &sol), vec!["request 0 is served twice: by vehicle 0 and by vehicle 1"]);
}

#[test]
fn header_and_vehicle_list_faults_are_rejected() {
    let (inst, mut sol) = two_vehicle_case();
    sol.format = "other".into();
    sol.version = 7;
    let dup = sol.vehicles[1].clone();
    sol.vehicles.push(dup);
    let mut ghost = sol.vehicles[1].clone();
    ghost.id = VehicleId(9);
    sol.vehicles.push(ghost);
    assert_eq!(
        messages(&inst, &sol),
        vec![
            "format: expected 'ridematch-solution', found 'other'",
            "version: this build reads version 2, found 7",
            "vehicles[2]: vehicle 1 is listed twice",
            "vehicles[3]: unknown vehicle 9",
        ]
    );
}

#[test]
fn solution_from_plans_rejects_an_infeasible_plan() {
    let (inst, _) = two_vehicle_case();
    // Vehicle 1 cannot serve r1 in time: node 3 to node 0 takes 60 s, so the pickup is at 160 > q = 130
    // (by 30 s) and the drop-off at node 2 at 200 > l = 190 (by 10 s).
    let plans = vec![vec![Stop::dropoff(RequestId(2))], vec![Stop::pickup(RequestId(1)), Stop::dropoff(RequestId(1))]];
    let e = solution_from_plans(&inst, "hand", &plans, Holding::Own, Default::default()).unwrap_err();
    let got: Vec<_> = e.iter().map(|x| (x.vehicle, x.stop, x.constraint, x.by)).collect();
    assert_eq!(
        got,
        vec![
            (VehicleId(1), Some(0), Constraint::LatestDeparture, 30),
            (VehicleId(1), Some(1), Constraint::LatestArrival, 10)
        ]
    );
}

/// On random worlds: the status-quo solution verifies, its total equals the sum of the reference route
/// durations, and changing any one stop time by any non-zero amount is caught.
#[test]
fn random_status_quo_solutions_verify_and_any_time_change_is_caught() {
    let mut runner = TestRunner::new(Config { cases: cases(1500), failure_persistence: None, ..Config::default() });
    let strategy = (any::<u64>(), any::<u32>(), (-100i64..100).prop_filter("non-zero", |d| *d != 0));
    runner
        .run(&strategy, |(seed, pick, delta)| {
            let w = world(seed);
            let plans: Vec<Vec<Stop>> = w.file.vehicles.iter().map(|v| v.plan.clone()).collect();
            let sol = solution_from_plans(&w.inst, "status-quo", &plans, Holding::Own, Default::default()).unwrap();
            prop_assert!(sol.verified);
            prop_assert_eq!(sol.served_count, 0);
            prop_assert_eq!(&sol.unserved, &w.inst.pool().to_vec());
            let tt = |a, b| w.oracle.tt(a, b);
            let total: i64 =
                (0..plans.len()).map(|v| reference(&w.file, &tt, v, &plans[v], false).unwrap().route_duration).sum();
            prop_assert_eq!(sol.total_route_duration_s, total);
            let n_stops: usize = sol.vehicles.iter().map(|v| v.stops.len()).sum();
            if n_stops > 0 {
                let mut k = pick as usize % n_stops;
                let mut bad = sol.clone();
                for v in &mut bad.vehicles {
                    if k < v.stops.len() {
                        v.stops[k].time += delta;
                        break;
                    }
                    k -= v.stops.len();
                }
                let report = check_solution(&w.inst, &bad, Holding::Own);
                prop_assert_eq!(report.problems.len(), 1);
                prop_assert!(report.problems[0].to_string().contains("reported time"));
            }
            Ok(())
        })
        .unwrap();
}
