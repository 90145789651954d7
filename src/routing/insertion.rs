//! Two-block insertion: the engine of Algorithm 1 (insert one request: blocks `[+r]` and `[−r]`) and
//! Algorithm 2 (move a tour: its two halves). Block 1 goes in before original stop `i`, block 2 before
//! original stop `j ≥ i` (after block 1 when `j = i`); the plan's own order and each block's order are
//! kept. Every feasible `(i, j)` is evaluated in `O(|blocks|)` with the [`PlanView`] arrays, and the
//! cheapest is kept (ties: the smallest `i`, then `j`).
//!
//! Early exits, each with its proof:
//! - a stop between the blocks misses its window or overflows the seats ⇒ every larger `j` keeps it
//!   between the blocks, where it can only be served later with more load: stop the `j` loop (exact);
//! - with the triangle inequality, block 1's first stop misses its latest time at `i` ⇒ it misses it at
//!   every later `i` (arrival there never gets earlier): stop the `i` loop; likewise block 2's first stop
//!   at `j` stops the `j` loop.

use super::view::{PlanView, RouteCost, StopInfo};
use crate::model::{Seconds, Stop};

/// The cheapest feasible insertion found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Insertion {
    /// Block 1 goes before original stop `i`.
    pub i: usize,
    /// Block 2 goes before original stop `j` (`j ≥ i`).
    pub j: usize,
    /// The new plan's cost.
    pub cost: Seconds,
}

/// Counters of one search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// `(i, j)` positions whose feasibility was checked.
    pub positions: u64,
}

/// A block ready for insertion into one plan: its inner legs, and its travel times to and from every
/// plan position, looked up once (`O(L)`) so that each of the `O(L²)` positions costs no table lookup.
struct Prepared<'b> {
    info: &'b [StopInfo],
    /// `inner[m]` = time from stop `m − 1` to stop `m` of the block (`inner[0] = 0`).
    inner: &'b [Seconds],
    /// Σ `inner`.
    inner_drive: Seconds,
    /// Net load change of the block.
    net: i64,
    /// `to[k]` = time from the position before plan stop `k` (the anchor for `k = 0`) to the block's
    /// first stop, `k ∈ 0..=L`.
    to: &'b [Seconds],
    /// `from[k]` = time from the block's last stop to plan stop `k`, `k ∈ 0..L`; `from[L] = 0`.
    from: &'b [Seconds],
}

thread_local! {
    /// Reused buffer for the [`Prepared`] arrays: no allocation per insertion on the hot path.
    static SCRATCH: std::cell::RefCell<Vec<Seconds>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl PlanView<'_> {
    /// Fills `buf` with block `info`'s arrays (`inner`, `to`, `from`, in that order).
    fn fill(&self, info: &[StopInfo], buf: &mut Vec<Seconds>) {
        assert!(!info.is_empty(), "insert_blocks: blocks must not be empty");
        let tt = self.inst.oracle();
        let (first, last) = (info[0].node, info[info.len() - 1].node);
        buf.push(0);
        buf.extend(info.windows(2).map(|w| tt.tt_or_inf(w[0].node, w[1].node)));
        buf.push(tt.tt_or_inf(self.anchor, first));
        buf.extend(self.stops.iter().map(|s| tt.tt_or_inf(s.node, first)));
        buf.extend(self.stops.iter().map(|s| tt.tt_or_inf(last, s.node)));
        buf.push(0);
    }

    fn prepared<'b>(&self, info: &'b [StopInfo], arrays: &'b [Seconds]) -> Prepared<'b> {
        let l = self.len();
        let (inner, rest) = arrays.split_at(info.len());
        let (to, from) = rest.split_at(l + 1);
        Prepared {
            info,
            inner,
            inner_drive: inner.iter().sum(),
            net: info.iter().map(|s| s.delta).sum(),
            to,
            from: &from[..l + 1],
        }
    }

    /// Walks block `b` entered by a leg of `first_leg` after departing at `t`, with `load` on board.
    /// Returns the departure from its last stop; `None` on a broken window or seat limit.
    #[inline]
    fn walk(&self, b: &Prepared<'_>, mut t: Seconds, first_leg: Seconds, mut load: i64) -> Option<Seconds> {
        for (m, s) in b.info.iter().enumerate() {
            let d = if m == 0 { first_leg } else { b.inner[m] };
            let st = (t + d).max(s.earliest);
            load += s.delta;
            if st > s.latest || load > self.cap {
                return None;
            }
            t = st + self.dwell;
        }
        Some(t)
    }

    /// The plan's end when original stop `k` is reached by a leg `d` after departing at `t`; `None`
    /// when the rest of the plan becomes infeasible (`O(1)` with `ls` and `sw`).
    #[inline]
    fn rejoin(&self, k: usize, t: Seconds, d: Seconds) -> Option<Seconds> {
        if k == self.len() {
            return Some(t);
        }
        let arr = t + d;
        if arr > self.ls[k] {
            return None;
        }
        let st = arr.max(self.stops[k].earliest);
        let shift = st - self.svc[k];
        if shift >= 0 {
            return Some(self.end + (shift - self.sw[k + 1]).max(0));
        }
        // Only without the triangle inequality can a detour make a stop earlier: walk the rest.
        let mut t = st + self.dwell;
        for m in k + 1..self.len() {
            t = (t + self.leg[m]).max(self.stops[m].earliest) + self.dwell;
        }
        Some(t)
    }

    /// Cheapest feasible insertion of `block1` before stop `i` and `block2` before stop `j ≥ i`, under
    /// `cost`. `O(L)` table lookups, then `O(L² · (|block1| + |block2|))` for the positions, fewer with
    /// the early exits; for [`RouteCost::Delay`] each feasible candidate is also walked once (`O(L)`).
    ///
    /// # Panics
    /// An empty block.
    pub fn insert_blocks(
        &self,
        block1: &[StopInfo],
        block2: &[StopInfo],
        cost: RouteCost,
        stats: &mut SearchStats,
    ) -> Option<Insertion> {
        self.insert_blocks_visiting(block1, block2, cost, stats, |_, _, _| {})
    }

    /// [`Self::insert_blocks`], reporting each checked position `(i, j)` to `visit` with its cost when
    /// feasible. A position never reported was skipped by one of the proven early exits. For tests.
    pub fn insert_blocks_visiting(
        &self,
        block1: &[StopInfo],
        block2: &[StopInfo],
        cost: RouteCost,
        stats: &mut SearchStats,
        mut visit: impl FnMut(usize, usize, Option<Seconds>),
    ) -> Option<Insertion> {
        SCRATCH.with(|cell| {
            let mut buf = cell.take();
            buf.clear();
            self.fill(block1, &mut buf);
            let split = buf.len();
            self.fill(block2, &mut buf);
            let (a1, a2) = buf.split_at(split);
            let (b1, b2) = (self.prepared(block1, a1), self.prepared(block2, a2));
            let best = self.search(&b1, &b2, cost, stats, &mut visit);
            cell.replace(buf);
            best
        })
    }

    fn search(
        &self,
        b1: &Prepared<'_>,
        b2: &Prepared<'_>,
        cost: RouteCost,
        stats: &mut SearchStats,
        visit: &mut impl FnMut(usize, usize, Option<Seconds>),
    ) -> Option<Insertion> {
        let (block1, block2) = (b1.info, b2.info);
        let l = self.len();
        let metric = self.inst.oracle().triangle_inequality();
        let b1_last = block1[block1.len() - 1].node;
        let leg12 = self.inst.oracle().tt_or_inf(b1_last, block2[0].node);
        let leg = |k: usize| if k < l { self.leg[k] } else { 0 };
        let misses = |s: &StopInfo, t: Seconds, d: Seconds| (t + d).max(s.earliest) > s.latest;
        let mut best: Option<Insertion> = None;
        // Records position (i, j): `None` when infeasible, else the new plan's end and drive time.
        let mut consider = |i: usize, j: usize, outcome: Option<(Seconds, Seconds)>| {
            stats.positions += 1;
            let Some((end, drive)) = outcome else {
                visit(i, j, None);
                return;
            };
            let value = match cost {
                RouteCost::Duration => end - self.t0,
                RouteCost::Drive => drive,
                RouteCost::Delay => self.delay_of(i, j, block1, block2),
            };
            visit(i, j, Some(value));
            if best.is_none_or(|b| value < b.cost) {
                best = Some(Insertion { i, j, cost: value });
            }
        };
        for i in 0..=l {
            let t = self.before(i).1;
            let Some(t1) = self.walk(b1, t, b1.to[i], self.lb[i]) else {
                if metric && misses(&block1[0], t, b1.to[i]) {
                    break;
                }
                consider(i, i, None);
                continue;
            };
            let drive1 = self.drive - leg(i) + b1.to[i] + b1.inner_drive;
            // j = i: block 2 right after block 1.
            match self.walk(b2, t1, leg12, self.lb[i] + b1.net) {
                Some(t2) => {
                    let outcome = self.rejoin(i, t2, b2.from[i]);
                    consider(i, i, outcome.map(|end| (end, drive1 + leg12 + b2.inner_drive + b2.from[i])));
                }
                None => {
                    consider(i, i, None);
                    if metric && misses(&block2[0], t1, leg12) {
                        continue;
                    }
                }
            }
            // j > i: stops i..j-1 lie between the blocks and are served later because of the detour
            // through block 1; their legs are the plan's own except the one from block 1 to stop i.
            let mut t_m = t1;
            for j in i + 1..=l {
                let k = j - 1;
                let s = &self.stops[k];
                let d = if k == i { b1.from[i] } else { self.leg[k] };
                let st = (t_m + d).max(s.earliest);
                if st > s.latest || self.lb[k + 1] + b1.net > self.cap {
                    break;
                }
                t_m = st + self.dwell;
                let Some(t2) = self.walk(b2, t_m, b2.to[j], self.lb[j] + b1.net) else {
                    consider(i, j, None);
                    if metric && misses(&block2[0], t_m, b2.to[j]) {
                        break;
                    }
                    continue;
                };
                let drive = drive1 + b1.from[i] - leg(j) + b2.to[j] + b2.inner_drive + b2.from[j];
                consider(i, j, self.rejoin(j, t2, b2.from[j]).map(|end| (end, drive)));
            }
        }
        best
    }

    /// The plan with `block1` before stop `i` and `block2` before stop `j`.
    pub fn materialise(&self, ins: Insertion, block1: &[StopInfo], block2: &[StopInfo]) -> Vec<Stop> {
        let mut plan = Vec::with_capacity(self.len() + block1.len() + block2.len());
        plan.extend(self.stops[..ins.i].iter().map(|s| s.stop));
        plan.extend(block1.iter().map(|s| s.stop));
        plan.extend(self.stops[ins.i..ins.j].iter().map(|s| s.stop));
        plan.extend(block2.iter().map(|s| s.stop));
        plan.extend(self.stops[ins.j..].iter().map(|s| s.stop));
        plan
    }

    /// Passenger delay of the candidate `(i, j)`: one walk of the new plan.
    fn delay_of(&self, i: usize, j: usize, block1: &[StopInfo], block2: &[StopInfo]) -> Seconds {
        let inst = self.inst;
        let tt = inst.oracle();
        let seq = self.stops[..i].iter().chain(block1).chain(&self.stops[i..j]).chain(block2).chain(&self.stops[j..]);
        let (mut at, mut t, mut delay) = (self.anchor, self.t0, 0);
        for s in seq {
            let st = (t + tt.tt_or_inf(at, s.node)).max(s.earliest);
            if s.delta < 0 {
                let r = s.stop.request;
                delay += st - (inst.request(r).earliest_departure + inst.direct_time(r));
            }
            t = st + self.dwell;
            at = s.node;
        }
        delay
    }
}
