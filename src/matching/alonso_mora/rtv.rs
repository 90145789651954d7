//! Step 2 (docs/alonso-mora.md), one vehicle's part of the RTV graph: its feasible trips of size 1, 2, …
//! up to `K_max`, a trip of size `k` tried only when every sub-trip of size `k − 1` is feasible (the
//! sub-trip rule, lossless with the triangle inequality; without it, as on zone networks, heuristic,
//! which the details say), each `k`-set generated once from the sub-trip
//! that drops its largest request (canonical generation), plus the status-quo edge of a vehicle with
//! assigned requests.

use super::travel::Travel;
use super::types::{Cut, CutReason, Trip};
use crate::model::{RequestId, Stop, VehicleId};
use rustc_hash::FxHashMap;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

/// One level of a vehicle's trips: trip (sorted requests) → index into its trips. `rustc-hash`: the
/// keys are short lists of ids built here, where std's SipHash (which resists adversarial keys) cost
/// more than the lookups it served.
type Level = FxHashMap<Vec<RequestId>, usize>;

/// The caps of one vehicle's enumeration.
#[derive(Clone, Copy, Debug)]
pub(super) struct Limits {
    /// `K_max`.
    pub k_max: usize,
    /// The per-vehicle time budget.
    pub budget: Option<Duration>,
    /// The call's deadline (a per-call budget), shared by every vehicle.
    pub deadline: Option<Instant>,
    /// `max_trips_per_vehicle`.
    pub max_trips: Option<usize>,
}

impl Limits {
    /// Whether the enumeration started at `start` must stop for time, and why (the per-vehicle budget
    /// first); no clock read without a wall-clock limit.
    fn out_of_time(&self, start: Instant) -> Option<CutReason> {
        if self.budget.is_none() && self.deadline.is_none() {
            return None;
        }
        let now = Instant::now();
        if self.budget.is_some_and(|b| now.duration_since(start) >= b) {
            Some(CutReason::TimeBudget)
        } else if self.deadline.is_some_and(|d| now >= d) {
            Some(CutReason::Deadline)
        } else {
            None
        }
    }
}

/// Vehicle `v`'s trips, starting from its RV edges `singles` (sorted by cost), and where the budget or
/// the cap cut enumeration, if they did. Trips of each size are explored in increasing cost order, so
/// that a cut keeps the most promising ones.
pub(super) fn build_rtv(
    travel: &Travel<'_>,
    v: VehicleId,
    singles: Vec<Trip>,
    rr: &BTreeSet<(RequestId, RequestId)>,
    limits: Limits,
) -> (Vec<Trip>, Option<Cut>) {
    let start = Instant::now();
    let mut trips: Vec<Trip> = Vec::new();
    // levels[k - 1]: trip of size k → index into `trips`.
    let mut levels: Vec<Level> = Vec::new();
    let mut cut = None;
    let mut rv: Vec<RequestId> = singles.iter().map(|t| t.requests[0]).collect();
    rv.sort_unstable();
    if limits.k_max >= 1 && !singles.is_empty() {
        levels.push(Level::default());
        for t in singles {
            if limits.max_trips.is_some_and(|m| trips.len() >= m) {
                cut = Some(Cut { vehicle: v.index(), size: 1, reason: CutReason::TripCap });
                break;
            }
            levels[0].insert(t.requests.clone(), trips.len());
            trips.push(t);
        }
    }
    let mut size = 2;
    while cut.is_none() && size <= limits.k_max && levels.len() == size - 1 {
        let below = &levels[size - 2];
        let mut bases: Vec<&Vec<RequestId>> = below.keys().collect();
        bases.sort_by_key(|k| (trips[below[*k]].cost, *k));
        let mut found: Vec<Trip> = Vec::new();
        // Scratch buffers: the candidate set and one of its sub-trips (no allocation per candidate).
        let (mut set, mut sub): (Vec<RequestId>, Vec<RequestId>) = (Vec::new(), Vec::new());
        'bases: for base in bases {
            let last = *base.last().expect("trips are not empty");
            for &r in rv.iter().filter(|&&r| r > last) {
                if size == 2 && !rr.contains(&(last, r)) {
                    continue;
                }
                set.clear();
                set.extend_from_slice(base);
                set.push(r);
                let closed = (0..set.len() - 1).all(|skip| {
                    sub.clear();
                    sub.extend(set.iter().enumerate().filter(|&(i, _)| i != skip).map(|(_, &x)| x));
                    below.contains_key(sub.as_slice())
                });
                if !closed {
                    continue;
                }
                let sub_route = |s: &[RequestId]| below.get(s).map(|&i| trips[i].plan.as_slice());
                if let Some((cost, plan)) = travel.trip(v, &set, sub_route) {
                    let requests = set.clone();
                    found.push(Trip { vehicle: v, requests, cost, plan, forced: false, status_quo: false });
                }
                if let Some(reason) = limits.out_of_time(start) {
                    cut = Some(Cut { vehicle: v.index(), size, reason });
                    break 'bases;
                }
                if limits.max_trips.is_some_and(|m| trips.len() + found.len() >= m) {
                    cut = Some(Cut { vehicle: v.index(), size, reason: CutReason::TripCap });
                    break 'bases;
                }
            }
        }
        if found.is_empty() {
            break;
        }
        let mut level = Level::default();
        for t in found {
            level.insert(t.requests.clone(), trips.len());
            trips.push(t);
        }
        levels.push(level);
        size += 1;
    }
    add_status_quo(travel, v, &levels, &mut trips);
    (trips, cut)
}

/// The status-quo edge: a vehicle with assigned requests `A_v` keeps the trip `A_v` with its current
/// plan unless enumeration found it, so that the must-serve rows of the ILP are always satisfiable;
/// either way that trip is marked as the status quo (the greedy's must-serve repair starts from it).
fn add_status_quo(travel: &Travel<'_>, v: VehicleId, levels: &[Level], trips: &mut Vec<Trip>) {
    let veh = travel.inst.vehicle(v);
    if veh.assigned.is_empty() {
        return;
    }
    let mut a: Vec<RequestId> = veh.assigned.clone();
    a.sort_unstable();
    if let Some(&k) = levels.get(a.len() - 1).and_then(|l| l.get(&a)) {
        trips[k].status_quo = true;
        return;
    }
    let plan: Vec<Stop> = veh.plan.clone();
    let cost = travel.plan_cost(v, &plan).expect("a valid instance's current plans are feasible");
    trips.push(Trip { vehicle: v, requests: a, cost, plan, forced: true, status_quo: true });
}
