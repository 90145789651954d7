//! Batches from a live state: the simulator's requests and vehicles, under its own keys, turned into a
//! validated [`Instance`] with dense ids, and the matcher's answer mapped back.
//!
//! The simulator owns every request's lifecycle (unrevealed, open, assigned, onboard, served,
//! expired) and gives the builder only the requests that belong in the batch: the open ones and those
//! a vehicle holds. Direct times are frozen at reveal (`direct_s`). **Late commitments** are a status:
//! when congestion makes a vehicle's current plan miss a committed window, that window is widened to
//! the plan's time for it before the instance is built, and the lateness is returned, so that the
//! status quo is always feasible and no matcher may make those requests later still. The onboard
//! riders' drop-offs alone (the plan with its pickups released, as Alonso-Mora may do) are timed too:
//! without the triangle inequality (TNTP zones) they can come later than in the whole plan, and their
//! windows are widened to that time as well.

use crate::ids::{NodeId, RequestId, VehicleId};
use crate::model::{Instance, InstanceFile, Request, Stop, StopKind, Vehicle, MAX_ABS_TIME};
use crate::network::TravelTimes;
use crate::routing::{check_plan, Holding};
use crate::units::Seconds;
use crate::Error;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A request in the simulator's terms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LiveRequest {
    /// The simulator's key (any distinct numbers).
    pub key: u32,
    /// Origin node.
    pub origin: NodeId,
    /// Destination node.
    pub destination: NodeId,
    /// Reveal time `t_r`.
    pub request_time: Seconds,
    /// Earliest departure `e_r`.
    pub earliest_departure: Seconds,
    /// Latest departure `q_r`.
    pub latest_departure: Seconds,
    /// Latest arrival `l_r`.
    pub latest_arrival: Seconds,
    /// Party size.
    pub pax: u32,
    /// `H_r`, frozen at reveal.
    pub direct_s: Seconds,
}

/// A vehicle in the simulator's terms: its anchor, and its passengers and plan by request key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LiveVehicle {
    /// The simulator's key.
    pub key: u32,
    /// Seats.
    pub capacity: u32,
    /// The first node where its plan can change.
    pub anchor: NodeId,
    /// When it is there (at or after the batch's `now`).
    pub anchor_time: Seconds,
    /// Requests on board.
    pub onboard: Vec<u32>,
    /// Requests assigned, not yet picked up.
    pub assigned: Vec<u32>,
    /// Its remaining stops: `(request key, kind)`.
    pub plan: Vec<(u32, StopKind)>,
}

/// One window widened because the current plan can no longer meet it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lateness {
    /// The request's key.
    pub request: u32,
    /// Pickup (`q_r` widened) or drop-off (`l_r` widened).
    pub kind: StopKind,
    /// By how much the plan misses the original window, seconds.
    pub late_s: Seconds,
}

/// Dense ids ↔ the simulator's keys.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdMap {
    requests: Vec<u32>,
    vehicles: Vec<u32>,
}

impl IdMap {
    /// The key of request `r`.
    pub fn request_key(&self, r: RequestId) -> u32 {
        self.requests[r.index()]
    }

    /// The key of vehicle `v`.
    pub fn vehicle_key(&self, v: VehicleId) -> u32 {
        self.vehicles[v.index()]
    }

    /// The dense id of the request with `key`, if it is in the batch. `O(log n)`.
    pub fn request_id(&self, key: u32) -> Option<RequestId> {
        self.requests.binary_search(&key).ok().map(|i| RequestId(i as u32))
    }

    /// A plan in the simulator's keys.
    pub fn plan_keys(&self, plan: &[Stop]) -> Vec<(u32, StopKind)> {
        plan.iter().map(|s| (self.request_key(s.request), s.kind)).collect()
    }
}

/// The drop-offs of `v`'s onboard riders in its plan's order: what is left of the plan when every
/// assigned request is released.
fn onboard_only(v: &Vehicle) -> Vec<Stop> {
    v.plan.iter().copied().filter(|s| s.kind == StopKind::Dropoff && v.onboard.contains(&s.request)).collect()
}

/// A batch built from a live state.
#[derive(Clone, Debug)]
pub struct LiveBatch {
    /// The validated instance.
    pub instance: Instance,
    /// Its ids in the simulator's keys.
    pub ids: IdMap,
    /// The windows widened for late commitments.
    pub lateness: Vec<Lateness>,
}

/// Builds the batch at `now` of `requests` (the open ones and every one a vehicle holds) and `vehicles`,
/// on the network `network` (its NET spec, for the file) with `oracle`'s travel times, built from
/// `link_times_s` when given (they go into the file, so that the batch re-reads with the same times).
/// Requests get dense ids in key order, vehicles in the order given.
///
/// # Errors
/// Keys given twice, a vehicle holding an unknown key, or any other problem [`Instance::new`] finds
/// besides a committed window the current plan misses (those are widened): the simulator's state is
/// inconsistent.
pub fn build_live_batch(
    network: &str,
    now: Seconds,
    dwell_s: Seconds,
    requests: &[LiveRequest],
    vehicles: &[LiveVehicle],
    oracle: Arc<TravelTimes>,
    link_times_s: Option<&[Seconds]>,
) -> Result<LiveBatch, Error> {
    let mut order: Vec<&LiveRequest> = requests.iter().collect();
    order.sort_by_key(|r| r.key);
    if let Some(w) = order.windows(2).find(|w| w[0].key == w[1].key) {
        return Err(Error::invalid("live batch", format!("request key {} given twice", w[0].key)));
    }
    let ids =
        IdMap { requests: order.iter().map(|r| r.key).collect(), vehicles: vehicles.iter().map(|v| v.key).collect() };
    let id_of = |key: u32, who: &str| {
        ids.request_id(key).ok_or_else(|| Error::invalid(who.to_string(), format!("unknown request key {key}")))
    };
    let reqs: Vec<Request> = order
        .iter()
        .enumerate()
        .map(|(i, r)| Request {
            id: RequestId(i as u32),
            origin: r.origin,
            destination: r.destination,
            request_time: r.request_time,
            earliest_departure: r.earliest_departure,
            latest_departure: r.latest_departure,
            latest_arrival: r.latest_arrival,
            pax: r.pax,
            direct_s: Some(r.direct_s),
        })
        .collect();
    let mut vehs = Vec::with_capacity(vehicles.len());
    for (i, v) in vehicles.iter().enumerate() {
        let who = format!("live vehicle {}", v.key);
        let keys = |list: &[u32]| list.iter().map(|&k| id_of(k, &who)).collect::<Result<Vec<_>, _>>();
        let plan = v
            .plan
            .iter()
            .map(|&(k, kind)| Ok(Stop { request: id_of(k, &who)?, kind }))
            .collect::<Result<Vec<_>, Error>>()?;
        vehs.push(Vehicle {
            id: VehicleId(i as u32),
            capacity: v.capacity,
            anchor: v.anchor,
            anchor_time: v.anchor_time,
            onboard: keys(&v.onboard)?,
            assigned: keys(&v.assigned)?,
            plan,
        });
    }
    let mut file = InstanceFile::new(network, now, reqs, vehs);
    file.dwell_s = dwell_s;
    let mut file = file.with_link_times(link_times_s.map(<[Seconds]>::to_vec));
    // With the triangle inequality, dropping a plan's pickups never makes its drop-offs later, so the
    // onboard riders alone need no check.
    let check_alone = !oracle.triangle_inequality();
    if let Ok(instance) = Instance::new(file.clone(), Arc::clone(&oracle)) {
        let alone_on_time = |v: &Vehicle| check_plan(&instance, v.id, &onboard_only(v), Holding::Reassignable).is_ok();
        if !check_alone || instance.vehicles().iter().all(alone_on_time) {
            return Ok(LiveBatch { instance, ids, lateness: Vec::new() });
        }
    }
    // Some plan misses a window (or the state is inconsistent): time every plan with the held
    // requests' windows open, then widen each missed window to the plan's time for it.
    let original: Vec<(Seconds, Seconds)> =
        file.requests.iter().map(|r| (r.latest_departure, r.latest_arrival)).collect();
    let held: Vec<RequestId> =
        file.vehicles.iter().flat_map(|v| v.onboard.iter().chain(&v.assigned).copied()).collect();
    let mut open = file.clone();
    for r in &held {
        let q = &mut open.requests[r.index()];
        (q.latest_departure, q.latest_arrival) = (MAX_ABS_TIME, MAX_ABS_TIME);
    }
    let relaxed = Instance::new(open, Arc::clone(&oracle))?;
    let mut late: BTreeMap<(RequestId, StopKind), Seconds> = BTreeMap::new();
    for v in relaxed.vehicles() {
        let schedule = check_plan(&relaxed, v.id, &v.plan, Holding::Own).map_err(|violations| {
            Error::invalid(
                format!("live vehicle {}", ids.vehicle_key(v.id)),
                format!("{} violation(s) in its plan", violations.len()),
            )
        })?;
        // The plan, and the plan with its pickups dropped: a matcher that may release assigned
        // requests (Alonso-Mora) must be able to keep the onboard riders alone, and without the
        // triangle inequality (zones) that route can be later than the whole plan.
        let alone = if check_alone { onboard_only(v) } else { Vec::new() };
        let alone_times = if alone.is_empty() {
            Vec::new()
        } else {
            check_plan(&relaxed, v.id, &alone, Holding::Reassignable).map(|s| s.times).unwrap_or_default()
        };
        for (stop, &t) in v.plan.iter().zip(&schedule.times).chain(alone.iter().zip(&alone_times)) {
            let (q, l) = original[stop.request.index()];
            let limit = if stop.kind == StopKind::Pickup { q } else { l };
            if t > limit {
                let at = late.entry((stop.request, stop.kind)).or_insert(t);
                *at = (*at).max(t);
            }
        }
    }
    let mut lateness = Vec::with_capacity(late.len());
    for (&(r, kind), &t) in &late {
        let q = &mut file.requests[r.index()];
        let limit = if kind == StopKind::Pickup { &mut q.latest_departure } else { &mut q.latest_arrival };
        lateness.push(Lateness { request: ids.request_key(r), kind, late_s: t - *limit });
        *limit = t;
    }
    let instance = Instance::new(file, oracle)?;
    Ok(LiveBatch { instance, ids, lateness })
}
