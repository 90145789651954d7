//! The validated batch: building an [`Instance`] from its file form, or from a live state (the
//! simulator's, [`build_live_batch`]). Validation runs every existing
//! plan through the one schedule checker ([`crate::routing::schedule`]), so it lives here, above both
//! the model and the routing kernel: the layers are `ids`/`units` → `network` → `model` → `routing` →
//! `batch` → `check`, `matching`, `generate`, `study`, and no layer imports one above it.

mod live;

pub use live::{build_live_batch, IdMap, Lateness, LiveBatch, LiveRequest, LiveVehicle};

use crate::model::{
    Instance, InstanceFile, RequestId, Seconds, VehicleId, INSTANCE_FORMAT, INSTANCE_VERSION,
    INSTANCE_VERSION_FREE_FLOW,
};
use crate::network::TravelTimes;
use crate::routing::schedule;
use crate::units::MAX_ABS_TIME;
use crate::Error;
use std::sync::Arc;

impl Instance {
    /// Validates `file` against the network of `oracle`.
    ///
    /// # Errors
    /// [`Error::Many`] (or a single [`Error::Invalid`]) listing every problem found.
    pub fn new(file: InstanceFile, oracle: Arc<TravelTimes>) -> Result<Self, Error> {
        let inst = Self::new_unplanned(file, oracle)?;
        // The existing plans, through the one schedule checker.
        let mut problems = Vec::new();
        for v in inst.vehicles() {
            if let Err(violations) = schedule::check_plan(&inst, v.id, &v.plan, schedule::Holding::Own) {
                for violation in violations {
                    problems.push(Error::invalid(format!("vehicles[{}].plan", v.id.0), violation.to_string()));
                }
            }
            // A stored plan holds only the vehicle's own requests: `check_plan` lets a plan pick up a pool
            // request (as a matcher's plan does), which the pool would then offer again.
            for (k, s) in v.plan.iter().enumerate() {
                if s.request.index() < inst.requests().len() && inst.holder(s.request) != Some(v.id) {
                    problems.push(Error::invalid(
                        format!("vehicles[{}].plan[{k}]", v.id.0),
                        format!(
                            "{} is neither onboard nor assigned to {} (add it to `assigned` or drop the stop)",
                            s.request, v.id
                        ),
                    ));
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
            bad("format".into(), format!("expected '{INSTANCE_FORMAT}', found '{}'", crate::error::clip(&file.format)));
        }
        if !(INSTANCE_VERSION_FREE_FLOW..=INSTANCE_VERSION).contains(&file.version) {
            bad(
                "version".into(),
                format!(
                    "this build reads versions {INSTANCE_VERSION_FREE_FLOW} to {INSTANCE_VERSION}, found {}",
                    file.version
                ),
            );
        } else if file.version < INSTANCE_VERSION && file.link_times_s.is_some() {
            bad(
                "link_times_s".into(),
                format!("link times need version {INSTANCE_VERSION}, but the file says version {}", file.version),
            );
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
        let mut ride = vec![0; file.requests.len()];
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
                    Some(tt) => {
                        ride[i] = tt;
                        let h = match r.direct_s {
                            None => tt,
                            Some(h) if (0..=MAX_ABS_TIME).contains(&h) => h,
                            Some(h) => {
                                bad(format!("{who}.direct_s"), format!("{h} is not between 0 and {MAX_ABS_TIME} s"));
                                tt
                            }
                        };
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
        Ok(Instance::from_validated_parts(file, oracle, direct, ride, holder, onboard, pool))
    }
}
