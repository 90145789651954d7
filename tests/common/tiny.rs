//! The random tiny instances of BASELINES.md §3.7 and the brute-force oracle of §3.4, shared by the
//! exact-solver tests (`tests/exact.rs`, `tests/exact_arc.rs`). Included with `#[path]` next to
//! `common/line.rs`, which the including crate declares as `mod line`.
#![allow(dead_code)]

use crate::line::Line;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::model::{Instance, RequestId, Seconds, Solution, Stop};
use ridematch::routing::{best_route, check_plan, Holding, RouteCost};

/// `(served, total drive)` of a solution, the drive recomputed by the checker.
pub fn served_drive(inst: &Instance, sol: &Solution) -> (usize, Seconds) {
    let holding = if sol.assigned_reassignable { Holding::Reassignable } else { Holding::Own };
    let drive = inst
        .vehicles()
        .iter()
        .map(|v| {
            let plan: Vec<Stop> = sol
                .vehicles
                .iter()
                .find(|s| s.id == v.id)
                .map(|s| s.stops.iter().map(|x| Stop { request: x.request, kind: x.kind }).collect())
                .unwrap_or_default();
            check_plan(inst, v.id, &plan, holding).unwrap().drive_time
        })
        .sum();
    (sol.served_count, drive)
}

/// BASELINES.md §3.4: every map of pool requests to vehicles or none; the lexicographic optimum of
/// (most served, least total drive), each vehicle routed by exhaustive search.
pub fn brute_force(inst: &Instance) -> (usize, Seconds) {
    let pool = inst.pool();
    let k = inst.vehicles().len();
    let mut best = (0usize, Seconds::MAX);
    let total = (k + 1).pow(pool.len() as u32);
    for code in 0..total {
        let mut sets: Vec<Vec<RequestId>> = inst.vehicles().iter().map(|v| v.assigned.clone()).collect();
        let mut c = code;
        let mut served = 0;
        for &r in pool {
            let who = c % (k + 1);
            c /= k + 1;
            if who < k {
                sets[who].push(r);
                served += 1;
            }
        }
        let mut drive = 0;
        let mut ok = true;
        for (v, set) in inst.vehicles().iter().zip(&sets) {
            match best_route(inst, v.id, set, RouteCost::Drive) {
                Some(b) => drive += b.cost,
                None => {
                    ok = false;
                    break;
                }
            }
        }
        if ok && (served > best.0 || (served == best.0 && drive < best.1)) {
            best = (served, drive);
        }
    }
    best
}

/// The random tiny-instance generator of BASELINES.md §3.7 (line metric, nodes 0..12): 1–2 vehicles
/// (capacity 1–3, 0–1 onboard and 0–1 assigned each, redrawn until they can serve their commitments) and
/// 1–4 pool requests.
pub fn tiny(seed: u64) -> Instance {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let mut l = Line::new(0, 12, 0);
        let n_veh = rng.gen_range(1..=2);
        let window = |rng: &mut ChaCha8Rng| {
            let o = rng.gen_range(0..=12i64);
            let mut d = rng.gen_range(0..=12i64);
            while d == o {
                d = rng.gen_range(0..=12);
            }
            let e = if rng.gen_bool(2.0 / 3.0) { 0 } else { rng.gen_range(0..=5) };
            let q = e + rng.gen_range(1..=8);
            let big_l = q + (o - d).abs() + rng.gen_range(0..=8);
            (o, d, e, q, big_l)
        };
        for _ in 0..n_veh {
            let v = l.vehicle(rng.gen_range(0..=12), 0, rng.gen_range(1..=3));
            let mut plan = Vec::new();
            if rng.gen_bool(0.5) {
                let (o, d, _, _, big_l) = window(&mut rng);
                let r = l.request(o, d, -20, -10, big_l);
                l.onboard(v, r);
                plan.push(Stop::dropoff(r));
            }
            if rng.gen_bool(0.5) {
                let (o, d, e, q, big_l) = window(&mut rng);
                let r = l.request(o, d, e, q, big_l);
                l.assign(v, r);
                plan.push(Stop::pickup(r));
                plan.push(Stop::dropoff(r));
            }
            l.plan(v, plan);
        }
        for _ in 0..rng.gen_range(1..=4) {
            let (o, d, e, q, big_l) = window(&mut rng);
            l.request(o, d, e, q, big_l);
        }
        // Redraw when a vehicle's commitments (in the order written) are infeasible.
        if let Ok(inst) = l.try_build() {
            return inst;
        }
    }
}

/// BASELINES.md §3.7 Example G (lexicographic): one vehicle at 0, capacity 2; r1: 1→2 and r2: −3→−4,
/// windows [0, 10], latest arrival 21. Expected (2, 8) via 0→1→2→−3→−4.
pub fn example_g() -> Instance {
    let mut l = Line::new(-5, 5, 0);
    l.vehicle(0, 0, 2);
    l.request(1, 2, 0, 10, 21);
    l.request(-3, -4, 0, 10, 21);
    l.build()
}

/// BASELINES.md §1.10 Example I (§3.7 Example I′): r1: 3→6 (request 0) committed to v1 at 0, r2: 1→−3
/// (request 1) new, windows [0, 4], latest drop-offs 9 and 10, v2 at 6, capacity 2.
pub fn example_i() -> Instance {
    let mut l = Line::new(-5, 10, 0);
    let r1 = l.request(3, 6, 0, 4, 9);
    l.request(1, -3, 0, 4, 10);
    let v1 = l.vehicle(0, 0, 2);
    l.vehicle(6, 0, 2);
    l.assign(v1, r1);
    l.plan(v1, vec![Stop::pickup(r1), Stop::dropoff(r1)]);
    l.build()
}

/// BASELINES.md §3.4 for the committed-reassignable variant (§3.1): every map of pool and assigned
/// requests to vehicles (assigned ones never to none), each vehicle routed for its onboard passengers
/// and its set; the lexicographic optimum of (most pool requests served, least total drive).
pub fn brute_force_reassignable(inst: &Instance) -> (usize, Seconds) {
    let mut open: Vec<RequestId> = inst.pool().to_vec();
    inst.vehicles().iter().for_each(|v| open.extend(&v.assigned));
    let k = inst.vehicles().len();
    let mut best = (0usize, Seconds::MAX);
    for code in 0..(k + 1).pow(open.len() as u32) {
        let mut sets: Vec<Vec<RequestId>> = vec![Vec::new(); k];
        let (mut c, mut served, mut ok) = (code, 0, true);
        for &r in &open {
            let who = c % (k + 1);
            c /= k + 1;
            if who < k {
                sets[who].push(r);
                served += usize::from(inst.holder(r).is_none());
            } else if inst.holder(r).is_some() {
                ok = false;
            }
        }
        let mut drive = 0;
        for (v, set) in inst.vehicles().iter().zip(&sets) {
            match best_route(inst, v.id, set, RouteCost::Drive) {
                Some(b) if ok => drive += b.cost,
                _ => ok = false,
            }
        }
        if ok && (served > best.0 || (served == best.0 && drive < best.1)) {
            best = (served, drive);
        }
    }
    best
}
