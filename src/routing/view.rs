//! A plan prepared for fast feasibility checks: forward service times, loads, latest service times and
//! suffix waits, so that checking one insertion position costs `O(1)` instead of a walk of the plan.

use crate::model::{Instance, NodeId, Seconds, Stop, StopKind, VehicleId};
use crate::network::UNREACHABLE;

/// Which cost functional of a plan to minimise (docs/model.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RouteCost {
    /// Route duration: from the anchor time to the end of the last stop, waiting included (the paper's
    /// "time duration of newtour").
    Duration,
    /// Drive time: the sum of the legs.
    Drive,
    /// Passenger delay: Σ over drop-offs of drop-off time − (`e_r` + `H_r`).
    Delay,
}

/// The data of one stop that the fast checks need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StopInfo {
    /// The stop.
    pub stop: Stop,
    /// Its node.
    pub node: NodeId,
    /// Earliest service (`e_r` at a pickup; no bound at a drop-off).
    pub earliest: Seconds,
    /// Latest service: `q_r` at a pickup, `l_r` at a drop-off.
    pub latest: Seconds,
    /// Load change: `+pax` at a pickup, `−pax` at a drop-off.
    pub delta: i64,
}

impl StopInfo {
    /// The stop's data from the instance.
    #[inline]
    pub fn new(inst: &Instance, stop: Stop) -> Self {
        let r = inst.request(stop.request);
        match stop.kind {
            StopKind::Pickup => StopInfo {
                stop,
                node: r.origin,
                earliest: r.earliest_departure,
                latest: r.latest_departure,
                delta: i64::from(r.pax),
            },
            StopKind::Dropoff => StopInfo {
                stop,
                node: r.destination,
                earliest: Seconds::MIN,
                latest: r.latest_arrival,
                delta: -i64::from(r.pax),
            },
        }
    }
}

/// A feasible plan of one vehicle with the arrays behind `O(1)` insertion checks.
///
/// For stop `k` (0-based, `L` stops): `svc[k]` its service time, `lb[k]` the load on arrival,
/// `ls[k]` the latest service time at `k` that keeps stops `k..L` feasible
/// (`ls[k] = min(latest_k, ls[k+1] − dwell − tt(k, k+1))`), and `sw[k]` the waiting at stops `k..L`.
/// A later service at `k` by `δ ≥ 0` shifts the end of the plan by `max(0, δ − sw[k+1])`, because
/// each wait absorbs part of a delay.
#[derive(Clone, Debug)]
pub struct PlanView<'a> {
    pub(crate) inst: &'a Instance,
    pub(crate) vehicle: VehicleId,
    pub(crate) anchor: NodeId,
    pub(crate) t0: Seconds,
    pub(crate) cap: i64,
    pub(crate) dwell: Seconds,
    pub(crate) stops: Vec<StopInfo>,
    pub(crate) svc: Vec<Seconds>,
    pub(crate) lb: Vec<i64>,
    pub(crate) ls: Vec<Seconds>,
    pub(crate) sw: Vec<Seconds>,
    /// Legs: `leg[k]` = time from the previous position (anchor for `k = 0`) to stop `k`.
    pub(crate) leg: Vec<Seconds>,
    pub(crate) end: Seconds,
    pub(crate) drive: Seconds,
    pub(crate) delay: Seconds,
}

impl<'a> PlanView<'a> {
    /// Prepares `plan` of vehicle `v`; `None` when the plan itself breaks a time window or the
    /// capacity. `O(L)`. Structure (precedence, completeness) is the caller's invariant: matchers only
    /// build plans from feasible ones, and tests compare with the schedule checker.
    pub fn new(inst: &'a Instance, v: VehicleId, plan: &[Stop]) -> Option<Self> {
        let veh = inst.vehicle(v);
        let tt = inst.oracle();
        let dwell = inst.dwell();
        let cap = i64::from(veh.capacity);
        let l = plan.len();
        let stops: Vec<StopInfo> = plan.iter().map(|&s| StopInfo::new(inst, s)).collect();
        let mut svc = Vec::with_capacity(l);
        let mut lb = Vec::with_capacity(l + 1);
        let mut leg = Vec::with_capacity(l);
        let mut wait = Vec::with_capacity(l);
        let mut load: i64 = veh.onboard.iter().map(|&r| i64::from(inst.request(r).pax)).sum();
        let (mut t, mut at) = (veh.anchor_time, veh.anchor);
        let (mut drive, mut delay) = (0, 0);
        for s in &stops {
            lb.push(load);
            let d = tt.tt_or_inf(at, s.node);
            if d >= UNREACHABLE {
                return None;
            }
            let arr = t + d;
            let st = arr.max(s.earliest);
            load += s.delta;
            if st > s.latest || load > cap {
                return None;
            }
            if s.stop.kind == StopKind::Dropoff {
                delay += st - (inst.request(s.stop.request).earliest_departure + inst.direct_time(s.stop.request));
            }
            drive += d;
            leg.push(d);
            wait.push(st - arr);
            svc.push(st);
            t = st + dwell;
            at = s.node;
        }
        lb.push(load);
        let end = if l == 0 { veh.anchor_time } else { t };
        let mut ls = vec![Seconds::MAX; l + 1];
        let mut sw = vec![0; l + 1];
        for k in (0..l).rev() {
            let next = if k + 1 < l { ls[k + 1] - dwell - leg[k + 1] } else { Seconds::MAX };
            ls[k] = stops[k].latest.min(next);
            sw[k] = sw[k + 1] + wait[k];
        }
        Some(PlanView {
            inst,
            vehicle: v,
            anchor: veh.anchor,
            t0: veh.anchor_time,
            cap,
            dwell,
            stops,
            svc,
            lb,
            ls,
            sw,
            leg,
            end,
            drive,
            delay,
        })
    }

    /// Number of stops `L`.
    pub fn len(&self) -> usize {
        self.stops.len()
    }

    /// Whether the plan has no stop.
    pub fn is_empty(&self) -> bool {
        self.stops.is_empty()
    }

    /// The plan's value under `cost`.
    pub fn cost(&self, cost: RouteCost) -> Seconds {
        match cost {
            RouteCost::Duration => self.end - self.t0,
            RouteCost::Drive => self.drive,
            RouteCost::Delay => self.delay,
        }
    }

    /// The plan's stops.
    pub fn plan(&self) -> Vec<Stop> {
        self.stops.iter().map(|s| s.stop).collect()
    }

    /// The vehicle.
    pub fn vehicle(&self) -> VehicleId {
        self.vehicle
    }

    /// Node and departure time just before stop `i` (the anchor for `i = 0`).
    #[inline]
    pub(crate) fn before(&self, i: usize) -> (NodeId, Seconds) {
        if i == 0 {
            (self.anchor, self.t0)
        } else {
            (self.stops[i - 1].node, self.svc[i - 1] + self.dwell)
        }
    }
}
