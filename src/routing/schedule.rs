//! Schedule feasibility (docs/model.md): the one checker that every matcher, the simulator and
//! `ridematch check` trust.
//!
//! Walking the plan from the vehicle's anchor, the arrival at each stop is the previous departure plus
//! `tt`; the vehicle may wait at a pickup until `e_r`; the pickup must be at or before `q_r` (z1), the
//! drop-off at or before `l_r` (z2), after its pickup; the load never exceeds `cap_v` (z0); every onboard
//! and assigned passenger is served. Each stop is served as early as possible, which is optimal, so a
//! plan is its stop order. Dwell time is added after every stop.

use crate::model::{Instance, NodeId, RequestId, Seconds, Stop, StopKind, VehicleId};
use std::fmt;

/// Which requests a plan may serve besides the pool's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holding {
    /// Assigned requests stay with their vehicle (GMOMatch, Simonetto, the exact default): a plan must
    /// serve its vehicle's assigned requests and may not serve another vehicle's.
    Own,
    /// Assigned, not yet picked-up requests may move between vehicles (Alonso-Mora): a plan may serve
    /// any vehicle's assigned requests and need not serve its own; the solution check then demands that
    /// each is served by exactly one vehicle.
    Reassignable,
}

/// The schedule of a feasible plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Service time of each stop: arrival, or `e_r` after waiting at a pickup.
    pub times: Vec<Seconds>,
    /// Departure from the last stop (the anchor time for an empty plan).
    pub end_time: Seconds,
    /// Route duration: `end_time` − anchor time, waiting included.
    pub route_duration: Seconds,
    /// Drive time: the sum of the legs.
    pub drive_time: Seconds,
    /// Passenger delay: Σ over the plan's drop-offs of drop-off time − (`e_r` + `H_r`).
    pub passenger_delay: Seconds,
}

/// The constraint a violation breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Constraint {
    /// z0: the load exceeds the capacity (by passengers).
    Capacity,
    /// z1: picked up after the latest departure `q_r` (by seconds).
    LatestDeparture,
    /// z2: dropped off after the latest arrival `l_r` (by seconds).
    LatestArrival,
    /// A drop-off before (or without) its pickup.
    Precedence,
    /// The plan picks up or drops off the same request twice.
    DuplicateStop,
    /// A request picked up, or on board, is never dropped off.
    MissingDropoff,
    /// One of the vehicle's assigned requests is not served.
    MissingAssigned,
    /// A pickup of a request already on board.
    PickupOfOnboard,
    /// The request belongs to another vehicle.
    WrongVehicle,
    /// The stop names a request the instance does not have.
    UnknownRequest,
    /// No path leads to the stop's node from the previous one.
    Unreachable,
}

impl Constraint {
    /// Short label used in messages and reports.
    pub fn label(self) -> &'static str {
        match self {
            Constraint::Capacity => "z0 capacity",
            Constraint::LatestDeparture => "z1 latest departure",
            Constraint::LatestArrival => "z2 latest arrival",
            Constraint::Precedence => "precedence",
            Constraint::DuplicateStop => "duplicate stop",
            Constraint::MissingDropoff => "missing drop-off",
            Constraint::MissingAssigned => "missing assigned request",
            Constraint::PickupOfOnboard => "pickup of an onboard request",
            Constraint::WrongVehicle => "request of another vehicle",
            Constraint::UnknownRequest => "unknown request",
            Constraint::Unreachable => "unreachable stop",
        }
    }
}

/// One broken constraint: which vehicle, stop and request, and by how much.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation {
    /// The vehicle whose plan breaks it.
    pub vehicle: VehicleId,
    /// Position of the stop in the plan, where one stop is at fault.
    pub stop: Option<usize>,
    /// The request concerned.
    pub request: Option<RequestId>,
    /// The constraint.
    pub constraint: Constraint,
    /// How much it is broken by: seconds for z1/z2, passengers for z0, else 0.
    pub by: i64,
    /// Human detail: the times, limits or nodes involved.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.vehicle)?;
        if let Some(s) = self.stop {
            write!(f, ", stop {s}")?;
        }
        if let Some(r) = self.request {
            write!(f, ", {r}")?;
        }
        write!(f, ": {}", self.constraint.label())?;
        if self.by != 0 {
            let unit = if self.constraint == Constraint::Capacity { "passenger(s)" } else { "s" };
            write!(f, " broken by {} {unit}", self.by)?;
        }
        if !self.detail.is_empty() {
            write!(f, " ({})", self.detail)?;
        }
        Ok(())
    }
}

/// Checks the plan `stops` for vehicle `v` and returns its schedule, or every violation.
///
/// `O(L + |onboard| + |assigned|)` for `L` stops, with one `O(L)` scratch allocation. This is the
/// reference walk: fast paths elsewhere must agree with it.
pub fn check_plan(inst: &Instance, v: VehicleId, stops: &[Stop], holding: Holding) -> Result<Schedule, Vec<Violation>> {
    let veh = inst.vehicle(v);
    let mut violations = Vec::new();
    let mut violate = |stop: Option<usize>, request: Option<RequestId>, constraint, by, detail: String| {
        violations.push(Violation { vehicle: v, stop, request, constraint, by, detail });
    };
    // Per-request flags for the requests this plan touches: PICKED (a valid pickup), DROPPED (a drop-off
    // stop, valid or not), ABOARD (picked up here and not yet dropped off). Kept apart so that a
    // drop-off before the pickup is a precedence fault and the later pickup a missing drop-off, not a
    // "second pickup".
    const PICKED: u8 = 1;
    const DROPPED: u8 = 2;
    const ABOARD: u8 = 4;
    let mut state: Vec<(RequestId, u8)> = Vec::with_capacity(stops.len());
    let find = |state: &Vec<(RequestId, u8)>, r: RequestId| state.iter().position(|&(q, _)| q == r);

    let mut t = veh.anchor_time;
    let mut at: NodeId = veh.anchor;
    let mut timed = true;
    let mut load: i64 = veh.onboard.iter().map(|&r| i64::from(inst.request(r).pax)).sum();
    let cap = i64::from(veh.capacity);
    if load > cap {
        violate(None, None, Constraint::Capacity, load - cap, format!("{load} on board, capacity {cap}"));
    }
    let (mut drive, mut delay) = (0, 0);
    let mut times = Vec::with_capacity(stops.len());
    for (k, &stop) in stops.iter().enumerate() {
        let r = stop.request;
        if r.index() >= inst.requests().len() {
            violate(Some(k), Some(r), Constraint::UnknownRequest, 0, String::new());
            times.push(t);
            continue;
        }
        let req = inst.request(r);
        let node = inst.stop_node(stop);
        if timed {
            match inst.oracle().tt(at, node) {
                Some(leg) => {
                    drive += leg;
                    t += leg;
                }
                None => {
                    violate(
                        Some(k),
                        Some(r),
                        Constraint::Unreachable,
                        0,
                        format!("no path from node {} to node {}", at.0, node.0),
                    );
                    timed = false;
                }
            }
        }
        at = node;
        let own_onboard = inst.is_onboard(r) && inst.holder(r) == Some(v);
        match inst.holder(r) {
            Some(h) if h != v && (inst.is_onboard(r) || holding == Holding::Own) => {
                violate(Some(k), Some(r), Constraint::WrongVehicle, 0, format!("held by {h}"));
            }
            _ => {}
        }
        let pos = find(&state, r);
        match stop.kind {
            StopKind::Pickup => {
                if own_onboard {
                    violate(Some(k), Some(r), Constraint::PickupOfOnboard, 0, String::new());
                } else if pos.is_some_and(|p| state[p].1 & PICKED != 0) {
                    violate(Some(k), Some(r), Constraint::DuplicateStop, 0, "second pickup".into());
                } else {
                    match pos {
                        Some(p) => state[p].1 |= PICKED | ABOARD,
                        None => state.push((r, PICKED | ABOARD)),
                    }
                    t = t.max(req.earliest_departure);
                    if timed && t > req.latest_departure {
                        violate(
                            Some(k),
                            Some(r),
                            Constraint::LatestDeparture,
                            t - req.latest_departure,
                            format!("picked up at {t}, q_r = {}", req.latest_departure),
                        );
                    }
                    load += i64::from(req.pax);
                    if load > cap {
                        violate(
                            Some(k),
                            Some(r),
                            Constraint::Capacity,
                            load - cap,
                            format!("load {load}, capacity {cap}"),
                        );
                    }
                }
            }
            StopKind::Dropoff => {
                let ok = match pos {
                    Some(p) if state[p].1 & DROPPED != 0 => {
                        violate(Some(k), Some(r), Constraint::DuplicateStop, 0, "second drop-off".into());
                        false
                    }
                    Some(p) if state[p].1 & ABOARD != 0 => {
                        state[p].1 = (state[p].1 | DROPPED) & !ABOARD;
                        true
                    }
                    None if own_onboard => {
                        state.push((r, DROPPED));
                        true
                    }
                    // (An entry without DROPPED is ABOARD, so only a request new to this plan is left.)
                    _ => {
                        state.push((r, DROPPED));
                        violate(
                            Some(k),
                            Some(r),
                            Constraint::Precedence,
                            0,
                            "drop-off without an earlier pickup".into(),
                        );
                        false
                    }
                };
                if ok {
                    if timed && t > req.latest_arrival {
                        violate(
                            Some(k),
                            Some(r),
                            Constraint::LatestArrival,
                            t - req.latest_arrival,
                            format!("dropped off at {t}, l_r = {}", req.latest_arrival),
                        );
                    }
                    load -= i64::from(req.pax);
                    delay += t - (req.earliest_departure + inst.direct_time(r));
                }
            }
        }
        times.push(t);
        t += inst.dwell();
    }
    for &(r, s) in &state {
        if s & ABOARD != 0 {
            violate(None, Some(r), Constraint::MissingDropoff, 0, "picked up but never dropped off".into());
        }
    }
    for &r in &veh.onboard {
        if find(&state, r).is_none() {
            violate(None, Some(r), Constraint::MissingDropoff, 0, "on board but never dropped off".into());
        }
    }
    if holding == Holding::Own {
        for &r in &veh.assigned {
            if find(&state, r).is_none() {
                violate(None, Some(r), Constraint::MissingAssigned, 0, "assigned but not served".into());
            }
        }
    }
    if !violations.is_empty() {
        return Err(violations);
    }
    let end_time = if stops.is_empty() { veh.anchor_time } else { t };
    Ok(Schedule {
        times,
        end_time,
        route_duration: end_time - veh.anchor_time,
        drive_time: drive,
        passenger_delay: delay,
    })
}
