//! Batch instances: the file form ([`InstanceFile`]) and the validated form ([`Instance`]).

use super::request::{Request, StopKind, Vehicle};
use crate::ids::{NodeId, RequestId, VehicleId};
use crate::network::TravelTimes;
use crate::units::Seconds;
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
    /// The link travel times in force, seconds per link in the network's order, when they are not the
    /// free-flow times (a simulator's batch under traffic); the reader builds the oracle from them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_times_s: Option<Vec<Seconds>>,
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
            link_times_s: None,
            meta: BTreeMap::new(),
        }
    }
}

/// A validated batch instance with its travel-time oracle.
///
/// Built by [`Instance::new`] (the validation lives in [`crate::batch`], above the schedule checker it
/// uses, so that this module depends only on ids, units and the network), which rejects (naming the id and the value): a wrong format or version;
/// ids that are not dense; unknown nodes; `q_r < e_r`; `l_r < e_r + H_r`; a destination unreachable
/// from its origin; `pax = 0`; capacity 0; an onboard load over capacity; a request held by two vehicles
/// or twice; an anchor time before `now`; an existing plan that is infeasible or does not serve exactly
/// the vehicle's onboard and assigned requests; times beyond ±[`crate::units::MAX_ABS_TIME`]; a negative
/// dwell.
#[derive(Clone, Debug)]
pub struct Instance {
    file: InstanceFile,
    oracle: Arc<TravelTimes>,
    direct: Vec<Seconds>,
    ride: Vec<Seconds>,
    holder: Vec<Option<VehicleId>>,
    onboard: Vec<bool>,
    pool: Vec<RequestId>,
}

impl Instance {
    /// The instance from parts checked by [`Instance::new`] (in [`crate::batch`]): the only way to
    /// build one, so that every `Instance` has been validated.
    pub(crate) fn from_validated_parts(
        file: InstanceFile,
        oracle: Arc<TravelTimes>,
        direct: Vec<Seconds>,
        ride: Vec<Seconds>,
        holder: Vec<Option<VehicleId>>,
        onboard: Vec<bool>,
        pool: Vec<RequestId>,
    ) -> Self {
        Instance { file, oracle, direct, ride, holder, onboard, pool }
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

    /// Direct time `H_r`: frozen at reveal when the request carries `direct_s`, else `tt(O_r, D_r)`.
    /// The reference of passenger delay and of the window `l_r = e_r + H_r + f`.
    #[inline]
    pub fn direct_time(&self, r: RequestId) -> Seconds {
        self.direct[r.index()]
    }

    /// The shortest ride `tt(O_r, D_r)` under this instance's oracle: a lower bound on the time from
    /// pickup to drop-off, for pruning. Equal to [`Instance::direct_time`] unless `H_r` is frozen.
    #[inline]
    pub fn ride_time(&self, r: RequestId) -> Seconds {
        self.ride[r.index()]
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
    pub fn stop_node(&self, stop: super::request::Stop) -> NodeId {
        let r = self.request(stop.request);
        match stop.kind {
            StopKind::Pickup => r.origin,
            StopKind::Dropoff => r.destination,
        }
    }
}
