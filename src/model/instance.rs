//! Batch instances: the file form ([`InstanceFile`]) and the validated form ([`Instance`]).

use super::ids::{RequestId, VehicleId};
use super::request::{Request, StopKind, Vehicle};
use super::units::{Seconds, MAX_ABS_TIME};
use crate::network::TravelTimes;
use crate::routing::schedule;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The `format` tag of an instance file.
pub const INSTANCE_FORMAT: &str = "ridematch-instance";
/// The instance file version this build reads and writes.
pub const INSTANCE_VERSION: u32 = 1;

/// A batch problem as stored in a file: the update time, the network it lives on, every request any
/// vehicle holds or the pool offers, and the vehicles with their states.
///
/// The pool (the open requests `R`) is every request that no vehicle holds as onboard or assigned.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceFile {
    /// Always [`INSTANCE_FORMAT`].
    pub format: String,
    /// Always [`INSTANCE_VERSION`].
    pub version: u32,
    /// The NET spec of the road network (`downtown`, `grid:RxC`, `tntp:DIR`).
    pub network: String,
    /// The update time `t`, in seconds.
    pub now: Seconds,
    /// Dwell time at every stop, in seconds (default 0).
    #[serde(default)]
    pub dwell_s: Seconds,
    /// Requests; `requests[i].id` must be `i`.
    pub requests: Vec<Request>,
    /// Vehicles; `vehicles[i].id` must be `i`.
    pub vehicles: Vec<Vehicle>,
    /// Provenance (generator, seed, parameters); not interpreted.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub meta: BTreeMap<String, serde_json::Value>,
}

impl InstanceFile {
    /// A file of the current format and version, with no dwell and no provenance.
    pub fn new(network: impl Into<String>, now: Seconds, requests: Vec<Request>, vehicles: Vec<Vehicle>) -> Self {
        InstanceFile {
            format: INSTANCE_FORMAT.into(),
            version: INSTANCE_VERSION,
            network: network.into(),
            now,
            dwell_s: 0,
            requests,
            vehicles,
            meta: BTreeMap::new(),
        }
    }
}

/// A validated batch instance with its travel-time oracle.
///
/// Built by [`Instance::new`], which rejects (naming the id and the value): a wrong format or version;
/// ids that are not dense; unknown nodes; `q_r < e_r`; `l_r < e_r + H_r`; a destination unreachable
/// from its origin; `pax = 0`; capacity 0; an onboard load over capacity; a request held by two vehicles
/// or twice; an anchor time before `now`; an existing plan that is infeasible or does not serve exactly
/// the vehicle's onboard and assigned requests; times beyond ±[`MAX_ABS_TIME`]; a negative dwell.
#[derive(Clone, Debug)]
pub struct Instance {
    file: InstanceFile,
    oracle: Arc<TravelTimes>,
    direct: Vec<Seconds>,
    holder: Vec<Option<VehicleId>>,
    onboard: Vec<bool>,
    pool: Vec<RequestId>,
}

impl Instance {
    /// Validates `file` against the network of `oracle`.
    ///
    /// # Errors
    /// [`Error::Many`] (or a single [`Error::Invalid`]) listing every problem found.
    pub fn new(file: InstanceFile, oracle: Arc<TravelTimes>) -> Result<Self, Error> {
        let inst = Self::new_unplanned(file, oracle)?;
        // The existing plans, through the one schedule checker.
        let mut problems = Vec::new();
        for v in &inst.file.vehicles {
            if let Err(violations) = schedule::check_plan(&inst, v.id, &v.plan, schedule::Holding::Own) {
                for violation in violations {
                    problems.push(Error::invalid(format!("vehicles[{}].plan", v.id.0), violation.to_string()));
                }
            }
        }
        Error::from_problems(problems)?;
        Ok(inst)
    }

    /// Everything [`Instance::new`] checks except the vehicles' plans: for trying plans against the
    /// instance with `check_plan`, which never reads a vehicle's stored plan (the generator does this).
    pub(crate) fn new_unplanned(file: InstanceFile, oracle: Arc<TravelTimes>) -> Result<Self, Error> {
        let mut problems = Vec::new();
        let mut bad = |field: String, msg: String| problems.push(Error::invalid(field, msg));
        if file.format != INSTANCE_FORMAT {
            bad("format".into(), format!("expected '{INSTANCE_FORMAT}', found '{}'", file.format));
        }
        if file.version != INSTANCE_VERSION {
            bad("version".into(), format!("this build reads version {INSTANCE_VERSION}, found {}", file.version));
        }
        let time_ok = |t: Seconds| (-MAX_ABS_TIME..=MAX_ABS_TIME).contains(&t);
        if !time_ok(file.now) {
            bad("now".into(), format!("{} is beyond ±{MAX_ABS_TIME} s", file.now));
        }
        if !(0..=86_400).contains(&file.dwell_s) {
            bad("dwell_s".into(), format!("{} s must be between 0 and 86400", file.dwell_s));
        }
        let n_nodes = oracle.node_count();
        let mut direct = vec![0; file.requests.len()];
        for (i, r) in file.requests.iter().enumerate() {
            let who = format!("requests[{i}] ({})", r.id);
            if r.id.index() != i {
                bad(who.clone(), format!("id {} must equal its position {i} (ids are dense)", r.id.0));
            }
            for (name, t) in [
                ("request_time", r.request_time),
                ("earliest_departure", r.earliest_departure),
                ("latest_departure", r.latest_departure),
                ("latest_arrival", r.latest_arrival),
            ] {
                if !time_ok(t) {
                    bad(format!("{who}.{name}"), format!("{t} is beyond ±{MAX_ABS_TIME} s"));
                }
            }
            if r.pax == 0 {
                bad(format!("{who}.pax"), "must be at least 1".into());
            }
            let mut nodes_ok = true;
            for (name, n) in [("origin", r.origin), ("destination", r.destination)] {
                if n.index() >= n_nodes {
                    bad(format!("{who}.{name}"), format!("unknown node {} (the network has {n_nodes} nodes)", n.0));
                    nodes_ok = false;
                }
            }
            if r.latest_departure < r.earliest_departure {
                bad(
                    format!("{who}.latest_departure"),
                    format!("q_r = {} is before e_r = {}", r.latest_departure, r.earliest_departure),
                );
            }
            if nodes_ok {
                match oracle.tt(r.origin, r.destination) {
                    None => bad(
                        format!("{who}.destination"),
                        format!("cannot be served: node {} is unreachable from origin {}", r.destination.0, r.origin.0),
                    ),
                    Some(h) => {
                        direct[i] = h;
                        if r.latest_arrival < r.earliest_departure.saturating_add(h) {
                            bad(
                                format!("{who}.latest_arrival"),
                                format!(
                                    "l_r = {} is before e_r + H_r = {} + {h} = {}",
                                    r.latest_arrival,
                                    r.earliest_departure,
                                    r.earliest_departure.saturating_add(h)
                                ),
                            );
                        }
                    }
                }
            }
        }
        let mut holder: Vec<Option<VehicleId>> = vec![None; file.requests.len()];
        let mut onboard = vec![false; file.requests.len()];
        for (i, v) in file.vehicles.iter().enumerate() {
            let who = format!("vehicles[{i}] ({})", v.id);
            if v.id.index() != i {
                bad(who.clone(), format!("id {} must equal its position {i} (ids are dense)", v.id.0));
            }
            if v.capacity == 0 {
                bad(format!("{who}.capacity"), "must be at least 1".into());
            }
            if v.anchor.index() >= n_nodes {
                bad(format!("{who}.anchor"), format!("unknown node {} (the network has {n_nodes} nodes)", v.anchor.0));
            }
            if !time_ok(v.anchor_time) {
                bad(format!("{who}.anchor_time"), format!("{} is beyond ±{MAX_ABS_TIME} s", v.anchor_time));
            } else if v.anchor_time < file.now {
                bad(format!("{who}.anchor_time"), format!("{} is before now = {}", v.anchor_time, file.now));
            }
            let mut load: u64 = 0;
            for (list, is_onboard) in [(&v.onboard, true), (&v.assigned, false)] {
                let name = if is_onboard { "onboard" } else { "assigned" };
                for r in list {
                    match holder.get_mut(r.index()) {
                        None => bad(format!("{who}.{name}"), format!("unknown {r}")),
                        Some(Some(other)) => bad(format!("{who}.{name}"), format!("{r} is already held by {other}")),
                        Some(h) => {
                            *h = Some(v.id);
                            onboard[r.index()] = is_onboard;
                            if is_onboard {
                                load += u64::from(file.requests[r.index()].pax);
                            }
                        }
                    }
                }
            }
            if load > u64::from(v.capacity) {
                bad(format!("{who}.onboard"), format!("{load} passengers on board exceed capacity {}", v.capacity));
            }
        }
        Error::from_problems(problems)?;

        let pool = (0..file.requests.len() as u32).map(RequestId).filter(|r| holder[r.index()].is_none()).collect();
        Ok(Instance { file, oracle, direct, holder, onboard, pool })
    }

    /// The file form (for writing back).
    pub fn file(&self) -> &InstanceFile {
        &self.file
    }

    /// The update time `t`.
    pub fn now(&self) -> Seconds {
        self.file.now
    }

    /// Dwell time per stop.
    pub fn dwell(&self) -> Seconds {
        self.file.dwell_s
    }

    /// The NET spec of the network.
    pub fn network_spec(&self) -> &str {
        &self.file.network
    }

    /// The travel-time oracle.
    pub fn oracle(&self) -> &TravelTimes {
        &self.oracle
    }

    /// A shared handle on the oracle.
    pub fn oracle_arc(&self) -> Arc<TravelTimes> {
        Arc::clone(&self.oracle)
    }

    /// Every request.
    pub fn requests(&self) -> &[Request] {
        &self.file.requests
    }

    /// Request `r`.
    #[inline]
    pub fn request(&self, r: RequestId) -> &Request {
        &self.file.requests[r.index()]
    }

    /// Every vehicle.
    pub fn vehicles(&self) -> &[Vehicle] {
        &self.file.vehicles
    }

    /// Vehicle `v`.
    #[inline]
    pub fn vehicle(&self, v: VehicleId) -> &Vehicle {
        &self.file.vehicles[v.index()]
    }

    /// Direct time `H_r = tt(O_r, D_r)`.
    #[inline]
    pub fn direct_time(&self, r: RequestId) -> Seconds {
        self.direct[r.index()]
    }

    /// Flexibility `f_r = l_r − e_r − H_r` (non-negative in a valid instance).
    pub fn flexibility(&self, r: RequestId) -> Seconds {
        let q = self.request(r);
        q.latest_arrival - q.earliest_departure - self.direct[r.index()]
    }

    /// The vehicle holding `r` as onboard or assigned, if any.
    #[inline]
    pub fn holder(&self, r: RequestId) -> Option<VehicleId> {
        self.holder[r.index()]
    }

    /// Whether `r` is on board its holder.
    #[inline]
    pub fn is_onboard(&self, r: RequestId) -> bool {
        self.onboard[r.index()]
    }

    /// The pool `R` of open requests: those no vehicle holds, in id order.
    pub fn pool(&self) -> &[RequestId] {
        &self.pool
    }

    /// The pool and every assigned, not yet picked-up request, in id order: the requests a matcher
    /// may (re)assign when assigned requests are reassignable (Alonso-Mora's must-serve rule).
    pub fn unpicked(&self) -> Vec<RequestId> {
        let mut open = self.pool.clone();
        self.file.vehicles.iter().for_each(|v| open.extend(&v.assigned));
        open.sort_unstable();
        open
    }

    /// The node of a stop: the origin for a pickup, the destination for a drop-off.
    #[inline]
    pub fn stop_node(&self, stop: super::request::Stop) -> super::ids::NodeId {
        let r = self.request(stop.request);
        match stop.kind {
            StopKind::Pickup => r.origin,
            StopKind::Dropoff => r.destination,
        }
    }
}
