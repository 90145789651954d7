//! Exhaustive single-vehicle routing: the best precedence-valid stop order for a vehicle's onboard
//! passengers (drop-offs) and a set of requests to pick up and drop off (BASELINES.md §0.4).

use super::view::{RouteCost, StopInfo};
use crate::model::{Instance, NodeId, RequestId, Seconds, Stop, VehicleId};

/// Most requests (onboard plus to pick up) [`best_route`] accepts: bit sets are `u64`.
pub const MAX_EXHAUSTIVE_REQUESTS: usize = 32;

/// The best route and how hard it was to find.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BestRoute {
    /// Its cost.
    pub cost: Seconds,
    /// Its stops.
    pub plan: Vec<Stop>,
    /// Search nodes expanded.
    pub expanded: u64,
}

/// The minimum-`cost` feasible route of vehicle `v` that drops off every onboard passenger and picks up
/// and drops off every request in `pickups` (assigned, scheduled and new alike); `None` when no order is
/// feasible.
///
/// Depth-first search over every precedence-valid order, `(2p + m)! / 2^p` for `p` pickups and `m`
/// onboard, with pruning that never loses the optimum: a partial route already as costly as the best
/// complete one is cut (every cost is non-decreasing along a route; delay only with the triangle
/// inequality, since a drop-off can then never beat `e_r + H_r`); with the triangle inequality, a route
/// whose pending stop can no longer be reached in time is cut (BASELINES.md §0.4 look-ahead). Children
/// are tried nearest first; ties keep the first order found, so the result is deterministic.
///
/// # Panics
/// More than [`MAX_EXHAUSTIVE_REQUESTS`] requests in all, or a request in `pickups` twice.
pub fn best_route(inst: &Instance, v: VehicleId, pickups: &[RequestId], cost: RouteCost) -> Option<BestRoute> {
    let veh = inst.vehicle(v);
    let m = veh.onboard.len();
    let n = m + pickups.len();
    assert!(n <= MAX_EXHAUSTIVE_REQUESTS, "best_route: {n} requests exceed {MAX_EXHAUSTIVE_REQUESTS}");
    // Request k: onboard for k < m, else to pick up. Pickup info (unused for onboard) and drop-off info.
    // Sorted, so that the result (ties included) does not depend on the order of `pickups`.
    let mut sorted = pickups.to_vec();
    sorted.sort_unstable();
    let mut onboard = veh.onboard.clone();
    onboard.sort_unstable();
    let reqs: Vec<RequestId> = onboard.iter().chain(&sorted).copied().collect();
    debug_assert!({
        let mut s = reqs.clone();
        s.sort_unstable();
        s.windows(2).all(|w| w[0] != w[1])
    });
    let pick: Vec<StopInfo> = reqs.iter().map(|&r| StopInfo::new(inst, Stop::pickup(r))).collect();
    let drop: Vec<StopInfo> = reqs.iter().map(|&r| StopInfo::new(inst, Stop::dropoff(r))).collect();
    let direct: Vec<Seconds> = reqs.iter().map(|&r| inst.direct_time(r)).collect();
    let target: Vec<Seconds> = reqs.iter().map(|&r| inst.request(r).earliest_departure + inst.direct_time(r)).collect();
    let onboard_mask: u64 = if m == 0 { 0 } else { (1u64 << m) - 1 };
    let all: u64 = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
    let mut s = Search {
        inst,
        cost,
        metric: inst.oracle().triangle_inequality(),
        cap: i64::from(veh.capacity),
        dwell: inst.dwell(),
        t0: veh.anchor_time,
        pick,
        drop,
        direct,
        target,
        all,
        best: Seconds::MAX,
        best_plan: Vec::new(),
        prefix: Vec::with_capacity(2 * n),
        expanded: 0,
    };
    let load: i64 = veh.onboard.iter().map(|&r| i64::from(inst.request(r).pax)).sum();
    if load <= s.cap {
        s.dfs(veh.anchor, veh.anchor_time, load, onboard_mask, 0, 0, 0);
    }
    (s.best < Seconds::MAX).then_some(BestRoute { cost: s.best, plan: s.best_plan, expanded: s.expanded })
}

struct Search<'a> {
    inst: &'a Instance,
    cost: RouteCost,
    metric: bool,
    cap: i64,
    dwell: Seconds,
    t0: Seconds,
    pick: Vec<StopInfo>,
    drop: Vec<StopInfo>,
    direct: Vec<Seconds>,
    target: Vec<Seconds>,
    all: u64,
    best: Seconds,
    best_plan: Vec<Stop>,
    prefix: Vec<Stop>,
    expanded: u64,
}

impl Search<'_> {
    /// `t`: departure time from `at`; `picked`: requests on board or picked up; `dropped`: done.
    #[allow(clippy::too_many_arguments)]
    fn dfs(&mut self, at: NodeId, t: Seconds, load: i64, picked: u64, dropped: u64, drive: Seconds, delay: Seconds) {
        self.expanded += 1;
        if dropped == self.all {
            let value = match self.cost {
                RouteCost::Duration => t - self.t0,
                RouteCost::Drive => drive,
                RouteCost::Delay => delay,
            };
            if value < self.best {
                self.best = value;
                self.best_plan.clone_from(&self.prefix);
            }
            return;
        }
        let partial = match self.cost {
            RouteCost::Duration => t - self.t0,
            RouteCost::Drive => drive,
            RouteCost::Delay if self.metric => delay,
            RouteCost::Delay => Seconds::MIN,
        };
        if partial >= self.best {
            return;
        }
        let tt = self.inst.oracle();
        let n = self.pick.len();
        // Children: (distance, is_pickup, request index).
        let mut children: [(Seconds, bool, u8); 2 * MAX_EXHAUSTIVE_REQUESTS] =
            [(0, false, 0); 2 * MAX_EXHAUSTIVE_REQUESTS];
        let mut count = 0;
        for k in 0..n {
            let bit = 1u64 << k;
            if dropped & bit != 0 {
                continue;
            }
            if picked & bit == 0 {
                let p = &self.pick[k];
                let arr = t + tt.tt_or_inf(at, p.node);
                if self.metric {
                    // Look-ahead: neither the pickup nor, after it, the drop-off can still be on time.
                    let st = arr.max(p.earliest);
                    if st > p.latest || st + self.dwell + self.direct[k] > self.drop[k].latest {
                        return;
                    }
                }
                if load + p.delta <= self.cap {
                    children[count] = (arr - t, true, k as u8);
                    count += 1;
                }
            } else {
                let d = &self.drop[k];
                let arr = t + tt.tt_or_inf(at, d.node);
                if self.metric && arr > d.latest {
                    return;
                }
                children[count] = (arr - t, false, k as u8);
                count += 1;
            }
        }
        let children = &mut children[..count];
        children.sort_unstable();
        for &(leg, is_pickup, k) in children.iter() {
            let k = k as usize;
            let bit = 1u64 << k;
            let info = if is_pickup { self.pick[k] } else { self.drop[k] };
            let st = (t + leg).max(info.earliest);
            if st > info.latest {
                continue;
            }
            self.prefix.push(info.stop);
            if is_pickup {
                self.dfs(info.node, st + self.dwell, load + info.delta, picked | bit, dropped, drive + leg, delay);
            } else {
                let d = delay + st - self.target[k];
                self.dfs(info.node, st + self.dwell, load + info.delta, picked, dropped | bit, drive + leg, d);
            }
            self.prefix.pop();
        }
    }
}
