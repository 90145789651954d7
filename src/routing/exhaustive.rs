//! Exhaustive single-vehicle routing: the best precedence-valid stop order for a vehicle's onboard
//! passengers (drop-offs) and a set of requests to pick up and drop off (docs/model.md).

use super::view::{RouteCost, StopInfo};
use crate::model::{Instance, NodeId, RequestId, Seconds, Stop, VehicleId};
use std::time::Instant;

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
/// inequality, since a drop-off can then never beat `e_r + H_r` — or, where `H_r` was frozen above
/// today's shortest ride, beat it by at most the difference, which the bound then subtracts); with the
/// triangle inequality, a route
/// whose pending stop can no longer be reached in time is cut (the look-ahead of docs/model.md). Children
/// are tried nearest first; ties keep the first order found, so the result is deterministic.
///
/// # Panics
/// More than [`MAX_EXHAUSTIVE_REQUESTS`] requests in all, or a request in `pickups` twice.
pub fn best_route(inst: &Instance, v: VehicleId, pickups: &[RequestId], cost: RouteCost) -> Option<BestRoute> {
    search_limited(inst, v, pickups.iter().copied(), cost, true, Seconds::MAX, UNLIMITED).0
}

/// A work limit shared by a series of [`best_route_within`] calls: search nodes left (deterministic)
/// and an optional wall-clock deadline (checked every 1,024 nodes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SearchBudget {
    /// Search nodes that may still be expanded.
    pub nodes: u64,
    /// Stop when this instant has passed.
    pub deadline: Option<Instant>,
}

/// Which part of a [`SearchBudget`] ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BudgetExhausted {
    /// No search nodes left.
    Nodes,
    /// The deadline passed.
    Deadline,
}

/// [`best_route`] within `budget`, which it draws down by the nodes it expands: `Err` when the budget
/// ran out before the search was complete (no answer, since a partial search proves nothing).
///
/// # Errors
/// The budget ran out.
pub fn best_route_within(
    inst: &Instance,
    v: VehicleId,
    pickups: &[RequestId],
    cost: RouteCost,
    budget: &mut SearchBudget,
) -> Result<Option<BestRoute>, BudgetExhausted> {
    let (found, expanded, cut) = search_limited(inst, v, pickups.iter().copied(), cost, true, Seconds::MAX, *budget);
    budget.nodes = budget.nodes.saturating_sub(expanded);
    match cut {
        Some(c) => Err(c),
        None => Ok(found),
    }
}

/// [`best_route`] among routes cheaper than `bound` (a known feasible cost, such as an insertion's):
/// `None` when no route costs less. The bound only prunes, so a route found is the optimum.
pub fn best_route_below(
    inst: &Instance,
    v: VehicleId,
    pickups: &[RequestId],
    cost: RouteCost,
    bound: Seconds,
) -> Option<BestRoute> {
    search_limited(inst, v, pickups.iter().copied(), cost, true, bound, UNLIMITED).0
}

/// [`best_route`]'s cost alone (no plan is built): the same search and value.
pub fn best_route_cost(
    inst: &Instance,
    v: VehicleId,
    pickups: impl Iterator<Item = RequestId>,
    cost: RouteCost,
) -> Option<Seconds> {
    search_limited(inst, v, pickups, cost, false, Seconds::MAX, UNLIMITED).0.map(|b| b.cost)
}

thread_local! {
    /// Reused buffers of the search: no allocation per call on the hot path.
    static SCRATCH: std::cell::RefCell<Buffers> = std::cell::RefCell::new(Buffers::default());
}

#[derive(Default)]
struct Buffers {
    items: Vec<Item>,
    best_plan: Vec<Stop>,
    prefix: Vec<Stop>,
    children: Vec<(Seconds, bool, u8)>,
}

/// No limit: every search that is not given a budget.
const UNLIMITED: SearchBudget = SearchBudget { nodes: u64::MAX, deadline: None };

/// The search within `budget`: what it found, the nodes it expanded, and whether the budget cut it.
fn search_limited(
    inst: &Instance,
    v: VehicleId,
    pickups: impl Iterator<Item = RequestId>,
    cost: RouteCost,
    want_plan: bool,
    bound: Seconds,
    budget: SearchBudget,
) -> (Option<BestRoute>, u64, Option<BudgetExhausted>) {
    let veh = inst.vehicle(v);
    let m = veh.onboard.len();
    // Item k: onboard for k < m (drop-off only), else to pick up and drop off. Each part sorted by id,
    // so that the result, ties included, does not depend on the order of `pickups`.
    let item = |r: RequestId| {
        let target = inst.request(r).earliest_departure + inst.direct_time(r);
        // The earliest possible drop-off (with the triangle inequality): after the pickup's `e_r` and the
        // shortest ride, or, on board, from the anchor. Below `e_r + H_r` only when `H_r` was frozen
        // under other link times; then the delay can be negative and the bound must allow for it.
        let earliest_drop = if inst.is_onboard(r) && inst.holder(r) == Some(v) {
            veh.anchor_time + inst.oracle().tt_or_inf(veh.anchor, inst.request(r).destination)
        } else {
            inst.request(r).earliest_departure + inst.ride_time(r)
        };
        Item {
            pick: StopInfo::new(inst, Stop::pickup(r)),
            drop: StopInfo::new(inst, Stop::dropoff(r)),
            direct: inst.ride_time(r),
            target,
            floor: (earliest_drop - target).min(0),
        }
    };
    let mut bufs = SCRATCH.with(|c| c.take());
    bufs.items.clear();
    bufs.items.extend(veh.onboard.iter().copied().chain(pickups).map(item));
    let n = bufs.items.len();
    assert!(n <= MAX_EXHAUSTIVE_REQUESTS, "best_route: {n} requests exceed {MAX_EXHAUSTIVE_REQUESTS}");
    bufs.items[..m].sort_unstable_by_key(|it| it.pick.stop.request);
    bufs.items[m..].sort_unstable_by_key(|it| it.pick.stop.request);
    debug_assert!(bufs.items.windows(2).all(|w| w[0].pick.stop.request != w[1].pick.stop.request) || n < 2);
    let onboard_mask: u64 = if m == 0 { 0 } else { (1u64 << m) - 1 };
    let all: u64 = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
    let depth = 2 * n - m;
    bufs.best_plan.clear();
    bufs.prefix.clear();
    bufs.children.clear();
    bufs.children.resize(n * (depth + 1), (0, false, 0));
    let negative_delays = bufs.items.iter().any(|it| it.floor < 0);
    let mut s = Search {
        inst,
        cost,
        metric: inst.oracle().triangle_inequality(),
        negative_delays,
        cap: i64::from(veh.capacity),
        dwell: inst.dwell(),
        t0: veh.anchor_time,
        all,
        best: bound,
        bufs,
        expanded: 0,
        budget,
        cut: None,
    };
    let load: i64 = veh.onboard.iter().map(|&r| i64::from(inst.request(r).pax)).sum();
    if load <= s.cap {
        s.dfs(veh.anchor, veh.anchor_time, load, onboard_mask, 0, 0, 0);
    }
    let found = (s.best < bound && s.cut.is_none()).then(|| BestRoute {
        cost: s.best,
        plan: if want_plan { s.bufs.best_plan.clone() } else { Vec::new() },
        expanded: s.expanded,
    });
    let (expanded, cut) = (s.expanded, s.cut);
    SCRATCH.with(|c| c.replace(s.bufs));
    (found, expanded, cut)
}

/// One request of the search: its two stops, its shortest ride (a lower bound from pickup to drop-off),
/// the delay reference `e_r + H_r`, and the least delay it can still add (0 unless `H_r` was frozen
/// above today's shortest ride).
#[derive(Clone, Copy)]
struct Item {
    pick: StopInfo,
    drop: StopInfo,
    direct: Seconds,
    target: Seconds,
    floor: Seconds,
}

struct Search<'a> {
    inst: &'a Instance,
    cost: RouteCost,
    metric: bool,
    /// Some request can still lower the delay (a frozen `H_r`): the delay bound adds their floors.
    negative_delays: bool,
    cap: i64,
    dwell: Seconds,
    t0: Seconds,
    all: u64,
    best: Seconds,
    /// `items`, the best plan, the current prefix, and the children of each depth (`n` slots per
    /// level: `(leg, is_pickup, item)`).
    bufs: Buffers,
    expanded: u64,
    /// The work limit, and which part of it stopped the search.
    budget: SearchBudget,
    cut: Option<BudgetExhausted>,
}

impl Search<'_> {
    /// `t`: departure time from `at`; `picked`: requests on board or picked up; `dropped`: done.
    #[allow(clippy::too_many_arguments)]
    fn dfs(&mut self, at: NodeId, t: Seconds, load: i64, picked: u64, dropped: u64, drive: Seconds, delay: Seconds) {
        if self.cut.is_some() {
            return;
        }
        self.expanded += 1;
        if self.expanded > self.budget.nodes {
            self.cut = Some(BudgetExhausted::Nodes);
            return;
        }
        if self.expanded.is_multiple_of(1024) && self.budget.deadline.is_some_and(|d| Instant::now() >= d) {
            self.cut = Some(BudgetExhausted::Deadline);
            return;
        }
        if dropped == self.all {
            let value = match self.cost {
                RouteCost::Duration => t - self.t0,
                RouteCost::Drive => drive,
                RouteCost::Delay => delay,
            };
            if value < self.best {
                self.best = value;
                self.bufs.best_plan.clone_from(&self.bufs.prefix);
            }
            return;
        }
        let partial = match self.cost {
            RouteCost::Duration => t - self.t0,
            RouteCost::Drive => drive,
            RouteCost::Delay if self.metric && self.negative_delays => {
                let pending = self.bufs.items.iter().enumerate().filter(|(k, _)| dropped & (1u64 << k) == 0);
                delay + pending.map(|(_, it)| it.floor).sum::<Seconds>()
            }
            RouteCost::Delay if self.metric => delay,
            RouteCost::Delay => Seconds::MIN,
        };
        if partial >= self.best {
            return;
        }
        let tt = self.inst.oracle();
        let n = self.bufs.items.len();
        let base = self.bufs.prefix.len() * n;
        let mut count = 0;
        for (k, it) in self.bufs.items.iter().enumerate() {
            let bit = 1u64 << k;
            if dropped & bit != 0 {
                continue;
            }
            if picked & bit == 0 {
                let p = &it.pick;
                let leg = tt.tt_or_inf(at, p.node);
                if self.metric {
                    // Look-ahead: neither the pickup nor, after it, the drop-off can still be on time.
                    let st = (t + leg).max(p.earliest);
                    if st > p.latest || st + self.dwell + it.direct > it.drop.latest {
                        return;
                    }
                }
                if load + p.delta <= self.cap {
                    self.bufs.children[base + count] = (leg, true, k as u8);
                    count += 1;
                }
            } else {
                let leg = tt.tt_or_inf(at, it.drop.node);
                if self.metric && t + leg > it.drop.latest {
                    return;
                }
                self.bufs.children[base + count] = (leg, false, k as u8);
                count += 1;
            }
        }
        self.bufs.children[base..base + count].sort_unstable();
        for c in 0..count {
            let (leg, is_pickup, k) = self.bufs.children[base + c];
            let k = k as usize;
            let bit = 1u64 << k;
            let it = self.bufs.items[k];
            let info = if is_pickup { it.pick } else { it.drop };
            let st = (t + leg).max(info.earliest);
            if st > info.latest {
                continue;
            }
            self.bufs.prefix.push(info.stop);
            if is_pickup {
                self.dfs(info.node, st + self.dwell, load + info.delta, picked | bit, dropped, drive + leg, delay);
            } else {
                let d = delay + st - it.target;
                self.dfs(info.node, st + self.dwell, load + info.delta, picked, dropped | bit, drive + leg, d);
            }
            self.bufs.prefix.pop();
        }
    }
}
