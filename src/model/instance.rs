//! Batch instances: the file form ([`InstanceFile`]) and the validated form ([`Instance`]).

use super::request::{Request, StopKind, Vehicle};
use crate::ids::{NodeId, RequestId, VehicleId};
use crate::network::{TravelTimes, MAX_ALL_PAIRS_NODES};
use crate::units::Seconds;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The `format` tag of an instance file.
pub const INSTANCE_FORMAT: &str = "ridematch-instance";
/// The newest instance file version, which this build writes for a file with link times
/// (`link_times_s`, added in version 2). This build reads versions
/// [`INSTANCE_VERSION_FREE_FLOW`]`..=INSTANCE_VERSION`.
pub const INSTANCE_VERSION: u32 = 2;
/// The version of a file without link times, whose oracle is the free-flow one: version 1, which this
/// build still writes for such a file (so builds that know only version 1 keep reading it) and reads.
/// A version-1 file with `link_times_s` is refused.
pub const INSTANCE_VERSION_FREE_FLOW: u32 = 1;
/// Largest time an instance file may give a link (`link_times_s`): a day. With at most
/// [`MAX_ALL_PAIRS_NODES`] nodes a shortest path has fewer links than that, so no path time under
/// such link times can overflow the oracle's tables (checked below, at compile time).
pub const MAX_LINK_TIME_S: Seconds = 86_400;
const _: () = assert!(MAX_LINK_TIME_S * (MAX_ALL_PAIRS_NODES as Seconds) < u32::MAX as Seconds);

/// A batch problem as stored in a file: the update time, the network it lives on, every request any
/// vehicle holds or the pool offers, and the vehicles with their states.
///
/// The pool (the open requests `R`) is every request that no vehicle holds as onboard or assigned.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceFile {
    /// Always [`INSTANCE_FORMAT`].
    pub format: String,
    /// [`INSTANCE_VERSION_FREE_FLOW`] (1) or [`INSTANCE_VERSION`] (2); `link_times_s` needs 2.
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
    /// The link times in force when the batch was built, one whole-second time per link in
    /// [`crate::network::RoadNetwork::links`] order, each in `0..=`[`MAX_LINK_TIME_S`] (0 because a
    /// TNTP connector is free at free flow; times below free flow are accepted). The oracle is built from
    /// them ([`crate::io::oracle_with_link_times`]); absent, it is the free-flow oracle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_times_s: Option<Vec<Seconds>>,
    /// Provenance (generator, seed, parameters); not interpreted.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub meta: BTreeMap<String, serde_json::Value>,
}

impl InstanceFile {
    /// A free-flow file ([`INSTANCE_VERSION_FREE_FLOW`], no link times), with no dwell and no provenance.
    pub fn new(network: impl Into<String>, now: Seconds, requests: Vec<Request>, vehicles: Vec<Vehicle>) -> Self {
        InstanceFile {
            format: INSTANCE_FORMAT.into(),
            version: INSTANCE_VERSION_FREE_FLOW,
            network: network.into(),
            now,
            dwell_s: 0,
            requests,
            vehicles,
            link_times_s: None,
            meta: BTreeMap::new(),
        }
    }

    /// The same file with `link_times_s` set (or removed, for `None`) and the version that holds it:
    /// [`INSTANCE_VERSION`] with link times, [`INSTANCE_VERSION_FREE_FLOW`] without.
    ///
    /// The oracle an [`Instance`] is built with must come from these times (as
    /// [`crate::io::load_instance`] builds it); [`Instance::new`] cannot tell.
    ///
    /// ```
    /// use ridematch::model::{InstanceFile, INSTANCE_VERSION, INSTANCE_VERSION_FREE_FLOW};
    /// let file = InstanceFile::new("grid:1x2", 0, vec![], vec![]).with_link_times(Some(vec![7, 7]));
    /// assert_eq!((file.version, file.link_times_s.as_deref()), (INSTANCE_VERSION, Some(&[7, 7][..])));
    /// assert_eq!(file.with_link_times(None).version, INSTANCE_VERSION_FREE_FLOW);
    /// ```
    pub fn with_link_times(self, link_times_s: Option<Vec<Seconds>>) -> Self {
        let version = if link_times_s.is_some() { INSTANCE_VERSION } else { INSTANCE_VERSION_FREE_FLOW };
        InstanceFile { version, link_times_s, ..self }
    }
}

/// A validated batch instance with its travel-time oracle.
///
/// Built by [`Instance::new`] (the validation lives in [`crate::batch`], above the schedule checker it
/// uses, so that this module depends only on ids, units and the network), which rejects (naming the id and the value): a wrong format or version, or link times in a
/// version-1 file;
/// ids that are not dense; unknown nodes; `q_r < e_r`; `l_r < e_r + H_r`; a destination unreachable
/// from its origin; `pax = 0`; capacity 0; an onboard load over capacity; a request held by two vehicles
/// or twice; an anchor time before `now`; an existing plan that is infeasible or does not serve exactly
/// the vehicle's onboard and assigned requests; times beyond ±[`crate::units::MAX_ABS_TIME`]; a negative
/// dwell. The oracle must be the one of the file's `link_times_s` when it has them (the values are
/// checked against the network where the oracle is built: [`crate::io::oracle_with_link_times`]).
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
