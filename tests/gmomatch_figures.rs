//! The paper's worked examples of GMOMatch (Meshkani & Farooq, §3.2–3.4: Figs. 3, 5 and 6) as small
//! hand-built instances, checked through the public API: `solve` with the GMOMatch matcher and the
//! solution's `details["gmomatch"]` record (per main iteration: `step1.assigned` = `[r, v, c_rv]`,
//! `step2` = one `{links, merges: [[from, to, c_vv']]}` per round).
//!
//! Every instance lives on the hub-and-spoke network of `common/gmo.rs`: `V_r^f` is exactly the set
//! of vehicles given a reach link to `O_r`, and an idle vehicle's route duration is
//! `reach(first) + spoke(first) + spoke(last) + 2 · Σ spoke(other stops)`. Expected costs below are
//! worked out with that formula (windows are loose unless stated, and `e_r = now = 0`, so no waiting).
//! Request and vehicle ids equal the figures' numbers; id 0 is a placeholder (see `Hub::with_placeholder`).

#[path = "common/gmo.rs"]
mod gmo;

use gmo::{duration, pickups, record, step1, step2, Hub, Round};
use ridematch::check::check_solution;
use ridematch::matching::gmomatch::{GmoConfig, GmoDetails, GmoMatch, MergeWeight, StopReason};
use ridematch::matching::solve;
use ridematch::model::{Instance, RequestId, Solution, VehicleId};
use std::collections::{BTreeMap, BTreeSet};

fn run(inst: &Instance, cfg: GmoConfig) -> Solution {
    let sol = solve(&GmoMatch::new(cfg), inst).expect("GMOMatch runs");
    assert!(sol.verified, "the checker accepts the plans");
    assert!(check_solution(inst, &sol, ridematch::routing::Holding::Own).ok());
    sol
}

fn set(v: &[u32]) -> BTreeSet<u32> {
    v.iter().copied().collect()
}

fn round(links: usize, merges: &[(u32, u32, i64)]) -> Round {
    Round { links, merges: merges.to_vec() }
}

fn dump(sol: &Solution) -> String {
    serde_json::to_string_pretty(record(sol)).unwrap()
}

/// Fig. 3 (paper §3.2, text under Fig. 3): 8 requests and 4 vehicles (capacity 4). Main iteration 1:
/// Step 1 assigns four requests to the four vehicles; Step 2 round 1 matches v3 with v2 (requests 3 and
/// 7 combined in v2), round 2 matches v1 with v2 (request 2 joins 7 and 3 in v2). Main iteration 2:
/// Step 1 assigns the four remaining requests to the same four vehicles; Step 2 matches v3 with v1
/// (requests 1 and 6 combined in v1).
///
/// The figure gives no geometry, so the instance chooses it:
/// - `V_r^f` (reach links, all 30 s except v2→O7 10 s): r1 {v1}, r2 {v1, v2}, r3 {v2, v3}, r4 {v4},
///   r5 {v2}, r6 {v1, v3}, r7 {v2}, r8 {v4};
/// - spokes: r2 20 s each, r3, r4, r7 10 s each, the "second-iteration" requests r1, r5, r6, r8 250 s
///   each (long trips, so iteration 1's Step 1 prefers the short ones).
///
/// Why it unfolds as in the figure:
/// - iteration 1, Step 1: every vehicle's cheapest link is to a different request (v1: r2 30+40=70
///   < r1, r6 30+500; v2: r7 10+20=30 < r3 50, r2 70, r5 530; v3: r3 50 < r6 530; v4: r4 50 < r8 530),
///   so that assignment is the unique optimum;
/// - round 1: links 1→2 (v2 ∈ V_2^f) and 3→2 (v2 ∈ V_3^f), nothing else (r7 and r4 reach only their own
///   vehicle). Three nodes admit one merge; c(3→2) = 10 + 10 + 10 + 2·(10+10) = 70 (v2 picks r7 first)
///   < c(1→2) = 10 + 10 + 20 + 2·(10+20) = 100;
/// - round 2: 1→2 (z2': 1 ≤ 2, z3': 1 ≤ 2 free), c = 10 + 10 + 20 + 2·(10+10+10+20) = 140; round 3:
///   V_7^f ∩ V_3^f ∩ V_2^f = {v2} and V_4^f = {v4}: no link;
/// - iteration 2 (fold-in: v1 and v3 were emptied by the merges, so they are idle again; v2 and v4 now
///   hold passengers): Step 1 is forced by cardinality (r1→v1, r5→v2, r8→v4, so r6→v3). r5 into v2
///   (3 scheduled passengers: Algorithm 1), picked up first, dropped off last:
///   30 + 250 + 250 + 2·(10+10+10+10+20+20) = 690; r8 into v4
///   (exhaustive): O8 first, r4 in the middle, D8 last: 30 + 250 + 250 + 2·(10+10) = 570;
/// - iteration 2, Step 2: only idle vehicles move (z1'), v1's V_1^f = {v1} offers nothing, v3's
///   V_6^f = {v1, v3} gives 3→1: c = 30 + 250 + 250 + 2·(250+250) = 1530. Then R = ∅.
fn fig3_instance() -> Instance {
    let mut h = Hub::with_placeholder();
    let spokes = [(250, 250), (20, 20), (10, 10), (10, 10), (250, 250), (250, 250), (10, 10), (250, 250)];
    let r: Vec<RequestId> = spokes.iter().map(|&(o, d)| h.request(o, d)).collect();
    let v: Vec<VehicleId> = (0..4).map(|_| h.vehicle(4)).collect();
    let reach: [(usize, &[usize]); 8] =
        [(1, &[1]), (2, &[1, 2]), (3, &[2, 3]), (4, &[4]), (5, &[2]), (6, &[1, 3]), (7, &[2]), (8, &[4])];
    for (rk, vs) in reach {
        for &vk in vs {
            let tau = if (rk, vk) == (7, 2) { 10 } else { 30 };
            h.reach(v[vk - 1], r[rk - 1], tau);
        }
    }
    h.build()
}

/// The details deserialise into the typed record and serialise back to the same JSON; the settings
/// are written as the `--set` values spell them (no Rust debug names such as `Stops(8)`).
#[test]
fn fig3_details_are_the_typed_record() {
    let inst = fig3_instance();
    let cfg = GmoConfig { merge_weight: MergeWeight::Savings, max_iterations: Some(5), ..GmoConfig::default() };
    let sol = run(&inst, cfg);
    let rec = record(&sol);
    let d: GmoDetails = serde_json::from_value(rec.clone()).expect("details deserialise");
    assert_eq!(serde_json::to_value(&d).unwrap(), *rec);
    assert_eq!(d.config, cfg);
    assert_eq!(d.stop_reason, StopReason::NoRequests);
    assert_eq!(d.main_iterations, d.iterations.len());
    assert!(d.positions_checked > 0 && d.step1_lp_fallbacks == 0);
    let assigned: usize = d.iterations.iter().map(|i| i.step1.assigned.len()).sum();
    assert_eq!(assigned, sol.served_count, "every served request was assigned once by Step 1");
    let c = &rec["config"];
    let spelled = [("cost", "total"), ("merge_weight", "savings"), ("step1", "hungarian"), ("occupancy", "count")];
    for (key, want) in spelled {
        assert_eq!(c[key], want, "{c}");
    }
    assert_eq!((c["max_iterations"].as_u64(), c["max_candidates"].is_null()), (Some(5), true), "{c}");
    // Settings parsed from `--set` give the same config.
    let s = ridematch::matching::Settings::parse(&["merge_weight=savings", "max_iterations=5"]).unwrap();
    assert_eq!(GmoConfig::from_settings(&s).unwrap(), cfg);
}

#[test]
fn fig3_two_main_iterations() {
    let inst = fig3_instance();
    let sol = run(&inst, GmoConfig::default());
    let rec = record(&sol);
    let d = dump(&sol);
    assert_eq!(rec["main_iterations"], 2, "{d}");
    assert_eq!(rec["stop_reason"], "no-requests", "{d}");
    // Iteration 1.
    assert_eq!(step1(&sol, 0), vec![(2, 1, 70), (3, 3, 50), (4, 4, 50), (7, 2, 30)], "{d}");
    assert_eq!(step2(&sol, 0), vec![round(2, &[(3, 2, 70)]), round(1, &[(1, 2, 140)])], "{d}");
    // Iteration 2.
    assert_eq!(step1(&sol, 1), vec![(1, 1, 530), (5, 2, 690), (6, 3, 530), (8, 4, 570)], "{d}");
    assert_eq!(step2(&sol, 1), vec![round(1, &[(3, 1, 1530)])], "{d}");
    // Final plans: v1 {1, 6}, v2 {2, 3, 5, 7}, v3 empty, v4 {4, 8}; all eight served.
    let expect: BTreeMap<u32, BTreeSet<u32>> =
        [(1, set(&[1, 6])), (2, set(&[2, 3, 5, 7])), (4, set(&[4, 8]))].into_iter().collect();
    assert_eq!(pickups(&sol), expect);
    assert_eq!(sol.served_count, 8);
    assert!(sol.unserved.is_empty());
    // Each final plan's duration is the cost of the last merge or assignment into it.
    assert_eq!([1, 2, 3, 4].map(|v| duration(&inst, &sol, v)), [1530, 690, 0, 570]);
    // Plus the placeholder's 10 s drop-off.
    assert_eq!(sol.total_route_duration_s, 1530 + 690 + 570 + 10);
}

/// Fig. 5 (paper §3.4, text under Fig. 5): 4 requests, 7 vehicles; Step 1 assigns r1→v5, r2→v1,
/// r3→v6, r4→v4, so the vehicle graph's nodes are V^t = {v1, v4, v5, v6}. A node may only link to the
/// feasible vehicles of its requests: `V_2^f = {v1, v3, v4, v6}` so v1 links to v4 and v6 only;
/// `V_3^f = {v1, v3, v5, v6}` so v6 links to v1 and v5; `V_1^f = {v2, v3, v5, v7}` so v5 links to no
/// one. The paper leaves `V_4^f` open; here `V_4^f = {v2, v4, v7}` (v4 links to no one), and
/// `extra_v4` adds v5 to it.
///
/// Reach links are 10 s for the Step-1 pairs above and 50 s otherwise; spokes r1 10, r2 20, r3 30,
/// r4 40 s (each end). Every request can be served (cardinality 4), so Step 1 minimises Σ reach: the
/// four 10 s links, uniquely. Costs (all vehicles idle, capacity 4, loose windows):
/// c(1→4) = 10 + 40 + 40 + 2·(20+20) = 170 (v4 keeps O4 first, D4 last); c(6→5) = 10 + 10 + 30 +
/// 2·(10+30) = 130; c(1→6) = 10 + 30 + 30 + 2·(20+20) = 150 < c(6→1) = 10 + 20 + 30 + 2·(30+20) = 160;
/// c(4→5) = 10 + 10 + 40 + 2·(10+40) = 160.
fn fig5_instance(v4_in_v2f: bool, extra_v4: bool) -> Instance {
    let mut h = Hub::with_placeholder();
    let r: Vec<RequestId> = [10, 20, 30, 40].iter().map(|&s| h.request(s, s)).collect();
    let v: Vec<VehicleId> = (0..7).map(|_| h.vehicle(4)).collect();
    let mut feasible: Vec<(usize, Vec<usize>)> =
        vec![(1, vec![2, 3, 5, 7]), (2, vec![1, 3, 4, 6]), (3, vec![1, 3, 5, 6]), (4, vec![2, 4, 7])];
    if !v4_in_v2f {
        feasible[1].1.retain(|&x| x != 4);
    }
    if extra_v4 {
        feasible[3].1.push(5);
    }
    let step1 = [(1, 5), (2, 1), (3, 6), (4, 4)];
    for (rk, vs) in feasible {
        for vk in vs {
            let tau = if step1.contains(&(rk, vk)) { 10 } else { 50 };
            h.reach(v[vk - 1], r[rk - 1], tau);
        }
    }
    h.build()
}

#[test]
fn fig5_links_from_feasible_sets() {
    let inst = fig5_instance(true, false);
    let sol = run(&inst, GmoConfig::default());
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), vec![(1, 5, 30), (2, 1, 50), (3, 6, 70), (4, 4, 90)], "{d}");
    // Links {v1,v4}, {v1,v6}, {v5,v6}: three. The only matching of two is {v1,v4} + {v5,v6}. Then
    // V_4^f ∩ V_2^f = {v4} and V_1^f ∩ V_3^f = {v3, v5} (v3 holds nothing): no link, Step 2 ends.
    assert_eq!(step2(&sol, 0), vec![round(3, &[(1, 4, 170), (6, 5, 130)])], "{d}");
    assert_eq!(record(&sol)["stop_reason"], "no-requests");
    let expect: BTreeMap<u32, BTreeSet<u32>> = [(4, set(&[2, 4])), (5, set(&[1, 3]))].into_iter().collect();
    assert_eq!(pickups(&sol), expect);
}

/// Fig. 5 with v4 taken out of `V_2^f`: the link v1→v4 disappears, two links remain ({v1,v6} at 150
/// and {v5,v6} at 130), a single merge is possible and the cheaper one, 6→5, is made. v1 then has no
/// partner (v6 is empty) and stays alone.
#[test]
fn fig5_removing_a_feasible_vehicle_removes_the_link() {
    let inst = fig5_instance(false, false);
    let sol = run(&inst, GmoConfig::default());
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), vec![(1, 5, 30), (2, 1, 50), (3, 6, 70), (4, 4, 90)], "{d}");
    assert_eq!(step2(&sol, 0), vec![round(2, &[(6, 5, 130)])], "{d}");
    let expect: BTreeMap<u32, BTreeSet<u32>> =
        [(1, set(&[2])), (4, set(&[4])), (5, set(&[1, 3]))].into_iter().collect();
    assert_eq!(pickups(&sol), expect);
}

/// Fig. 5 with v5 added to `V_4^f`: one more link, v4→v5 (160). The best matching of two is still
/// {1→4, 6→5} (170 + 130 = 300 < {1→6, 4→5} = 150 + 160 = 310).
#[test]
fn fig5_adding_a_feasible_vehicle_adds_the_link() {
    let inst = fig5_instance(true, true);
    let sol = run(&inst, GmoConfig::default());
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), vec![(1, 5, 30), (2, 1, 50), (3, 6, 70), (4, 4, 90)], "{d}");
    assert_eq!(step2(&sol, 0), vec![round(4, &[(1, 4, 170), (6, 5, 130)])], "{d}");
}

/// Fig. 6 (paper §3.4, text under Fig. 6): capacity 6; v1, v2, v4 idle, v3 and v5 en route with four
/// occupants each. Step 1 gives every vehicle one request — here r4→v1, r3→v2, r1→v3, r2→v4, r5→v5
/// (the paper names only `R_1 = {r4, r3}` after the first round, i.e. v1 held r4 and v2 held r3), so
/// `|P_3^t| = |P_5^t| = 5` and each en-route vehicle has one free seat.
///
/// Geometry (reach links in s): `V_1^f` = {v3 10, v5 50}, `V_5^f` = {v5 10}, `V_2^f` = {v1 30, v4 60,
/// v5 200}, `V_3^f` = {v1 30, v2 100, v3 200, v4 200, v5 200}, `V_4^f` = {v1 10, v3 200, v4 50,
/// v5 200}. Spokes 20 s except D4 10, D1 and D5 100; onboard drop-offs 20 s (v3) and 25 s (v5). The
/// onboard passengers' latest arrivals, and r1's and r5's windows (`q1 = 170, l1 = 290`,
/// `q5 = 205, l5 = 325`), are exactly their times at the end of the current plans, so an en-route
/// vehicle can only take new riders after its last stop.
///
/// Step 1 is forced by cardinality except r2/r4 on {v1, v4}: r4→v1 + r2→v4 = 40 + 100 < r2→v1 + r4→v4
/// = 70 + 80. Step-1 costs: r4@v1 10+20+10 = 40, r3@v2 100+40 = 140, r1@v3 130+40+120 = 290,
/// r2@v4 60+40 = 100, r5@v5 160+45+120 = 325.
fn fig6_instance(cap: u32) -> Instance {
    let mut h = Hub::with_placeholder();
    let spokes = [(20, 100), (20, 20), (20, 20), (20, 10), (20, 100)];
    let r: Vec<RequestId> = spokes.iter().map(|&(o, d)| h.request(o, d)).collect();
    let v: Vec<VehicleId> = (0..5).map(|_| h.vehicle(cap)).collect();
    for (k, s) in [(2, 20), (4, 25)] {
        for j in 0..4 {
            let p = h.request(20, s);
            h.onboard(v[k], p, if j == 0 { 10 } else { 1000 }, true);
        }
    }
    h.windows(r[0], 170, 290);
    h.windows(r[4], 205, 325);
    let reach: [(usize, &[(usize, i64)]); 5] = [
        (1, &[(3, 10), (5, 50)]),
        (2, &[(1, 30), (4, 60), (5, 200)]),
        (3, &[(1, 30), (2, 100), (3, 200), (4, 200), (5, 200)]),
        (4, &[(1, 10), (3, 200), (4, 50), (5, 200)]),
        (5, &[(5, 10)]),
    ];
    for (rk, vs) in reach {
        for &(vk, tau) in vs {
            h.reach(v[vk - 1], r[rk - 1], tau);
        }
    }
    h.build()
}

const FIG6_STEP1: [(u32, u32, i64); 5] = [(1, 3, 290), (2, 4, 100), (3, 2, 140), (4, 1, 40), (5, 5, 325)];

/// The text's sequence, reproduced with `merge_weight = savings` (see `fig6_default_weights` for why
/// not with the default).
///
/// Round 1 (Fig. 6b, z1'): links leave idle vehicles only. v1 → {v3, v4, v5}, v2 → {v1, v3, v4, v5},
/// v4 → {v1, v5}: eight pairs. The pair {v3, v5} (v5 ∈ `V_1^f`) is not a link: both are en route.
/// Savings `c_v + c_v' − c_vv'`: 2→1 140 + 40 − 110 = 70 (c = 10 + 20 + 20 + 2·(10+20), D3 last);
/// 2→4 140 + 100 − 180 = 60; {1,4} (4→1 at 110 is the cheaper direction) 100 + 40 − 110 = 30; every
/// merge into v3 or v5 goes after its last stop and saves nothing (< 0, dropped). These three form a
/// triangle, so one merge: v2 is matched with v1, as the paper assumes.
///
/// Round 2 (Figs. 6c–6e): `|P_1^t| = 2`, `|P_4^t| = 1`, `|P_3^t| = |P_5^t| = 5`. z2' keeps 4→1, 1→3,
/// 1→5, 4→5 and removes 1→4 (2 > 1); z3' removes 1→3 and 1→5 (`|R_1| = 2` > one free seat — the text
/// names v5; v3 has one free seat too, and the text's closing "v4 can be matched to v1 and v5" is
/// exactly what is left). Two links: {v1, v4} and {v4, v5}. 4→1 saves 100 + 110 − 190 = 20
/// (c = 10 + 20 + 20 + 2·(10+20+20+20)); 4→5 saves nothing. Round 3: `R_1 = {r4, r3, r2}` fits
/// nowhere (v5: 3 > 1 free seat).
#[test]
fn fig6_z_pruning_capacity_6() {
    let inst = fig6_instance(6);
    let cfg = GmoConfig { merge_weight: MergeWeight::Savings, ..GmoConfig::default() };
    let sol = run(&inst, cfg);
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), FIG6_STEP1.to_vec(), "{d}");
    assert_eq!(step2(&sol, 0), vec![round(8, &[(2, 1, 110)]), round(2, &[(4, 1, 190)])], "{d}");
    assert_eq!(record(&sol)["stop_reason"], "no-requests");
    assert_eq!(pickups(&sol)[&1], set(&[2, 3, 4]));
    assert_eq!(pickups(&sol)[&3], set(&[1]));
    assert_eq!(pickups(&sol)[&5], set(&[5]));
    assert_eq!([1, 3, 5].map(|v| duration(&inst, &sol, v)), [190, 290, 325]);
}

/// Fig. 6 with capacity 7: the en-route vehicles keep two free seats after Step 1, so z3' no longer
/// removes 1→3 and 1→5 in round 2: four links instead of two. (They save nothing, so the merges are
/// unchanged.) Round 3: `|R_1| = 3` > 2 free seats of v5, and v3 ∉ `V_2^f`.
#[test]
fn fig6_z3_prunes_only_for_lack_of_seats() {
    let inst = fig6_instance(7);
    let cfg = GmoConfig { merge_weight: MergeWeight::Savings, ..GmoConfig::default() };
    let sol = run(&inst, cfg);
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), FIG6_STEP1.to_vec(), "{d}");
    assert_eq!(step2(&sol, 0), vec![round(8, &[(2, 1, 110)]), round(4, &[(4, 1, 190)])], "{d}");
}

/// Fig. 6 with the default weights (docs/gmomatch.md: maximum cardinality, then least total `c_vv'`). The
/// paper's first round matches v2 with v1 alone, but with five nodes and a matching of two available
/// (e.g. {v2,v1} + {v4,v5}: v4→v5 passes z1'–z3' in round 1 just as in round 2), a maximum-cardinality
/// matching makes two merges, so the text's round 2 cannot occur. Every two-edge matching pairs one
/// idle–idle edge with one merge into an en-route vehicle; the cheapest is 4→1 (110) + 2→3 (v3 takes
/// r3 after its last stop: 290 + 120 + 40 = 450), total 560 (next: {1,2} + {4,5} = 110 + 485 and
/// {1,4} + {2,5} = 110 + 485). Round 2: `R_1 = {r4, r2}` fits neither en-route vehicle (z3'): done.
#[test]
fn fig6_default_weights() {
    let inst = fig6_instance(6);
    let sol = run(&inst, GmoConfig::default());
    let d = dump(&sol);
    assert_eq!(step1(&sol, 0), FIG6_STEP1.to_vec(), "{d}");
    assert_eq!(step2(&sol, 0), vec![round(8, &[(2, 3, 450), (4, 1, 110)])], "{d}");
    assert_eq!(pickups(&sol)[&1], set(&[2, 4]));
    assert_eq!(pickups(&sol)[&3], set(&[1, 3]));
}

/// The stops of vehicle `v` in a solution, as (request, is pickup).
fn stops_of(sol: &Solution, v: u32) -> Vec<(u32, bool)> {
    let plan = sol.vehicles.iter().find(|x| x.id == VehicleId(v)).expect("vehicle");
    plan.stops.iter().map(|s| (s.request.0, s.kind == ridematch::model::StopKind::Pickup)).collect()
}

/// Every matcher setting of this test: GMOMatch and Simonetto (paper preset), each in both occupancy
/// modes.
fn seat_runs(inst: &Instance) -> Vec<(String, Solution)> {
    use ridematch::matching::gmomatch::Occupancy;
    use ridematch::matching::simonetto::{paper_config, Simonetto};
    let mut out = Vec::new();
    for occupancy in [Occupancy::Count, Occupancy::Timeline] {
        let g = run(inst, GmoConfig { occupancy, ..GmoConfig::default() });
        out.push((format!("gmomatch {occupancy:?}"), g));
        let s = solve(
            &Simonetto::new(ridematch::matching::simonetto::SimonettoConfig { occupancy, ..paper_config() }),
            inst,
        )
        .unwrap();
        assert!(s.verified);
        out.push((format!("simonetto {occupancy:?}"), s));
    }
    out
}

/// z0 with parties: vehicle 1 (2 seats) carries one rider, so one seat is free; request 1, a party of
/// 2, is 10 s from it and 400 s from the empty vehicle 2. Under seat counting it must not be offered to
/// vehicle 1 at all (before the fix z0 asked for one free seat, whatever `pax`, and vehicle 1 took the
/// party); along the timeline vehicle 1 may take it only after its rider got off.
#[test]
fn a_party_of_two_is_not_offered_to_one_free_seat() {
    let mut h = Hub::with_placeholder();
    let rider = h.request(30, 30);
    let party = h.request(20, 20);
    h.pax(party, 2);
    let v1 = h.vehicle(2);
    let v2 = h.vehicle(2);
    h.onboard(v1, rider, 30, false);
    h.reach(v1, party, 10);
    h.reach(v2, party, 400);
    let inst = h.build();
    for (what, sol) in seat_runs(&inst) {
        let on_v1 = stops_of(&sol, v1.0);
        if what.ends_with("Count") {
            assert!(on_v1.iter().all(|s| s.0 != party.0), "{what}: {on_v1:?}");
            assert!(stops_of(&sol, v2.0).contains(&(party.0, true)), "{what}: vehicle 2 takes the party");
        } else if let Some(p) = on_v1.iter().position(|&s| s == (party.0, true)) {
            let d = on_v1.iter().position(|&s| s == (rider.0, false)).unwrap();
            assert!(d < p, "{what}: the party boards only after the rider left: {on_v1:?}");
        }
    }
}

/// z3' with parties: Step 1 gives vehicle 1 (3 seats) a party of 2 (one seat left) and vehicle 2 (2
/// seats) another party of 2; vehicle 1 is in the second party's search space, so the vehicle graph
/// may link 2 → 1. Under seat counting the merge is refused (2 riders, 1 free seat); along the
/// timeline it may happen only with the first party dropped off before the second boards.
#[test]
fn a_party_of_two_is_not_merged_into_one_free_seat() {
    let mut h = Hub::with_placeholder();
    let a = h.request(20, 20);
    let b = h.request(20, 20);
    h.pax(a, 2);
    h.pax(b, 2);
    let v1 = h.vehicle(3);
    let v2 = h.vehicle(2);
    h.reach(v1, a, 10);
    h.reach(v1, b, 300);
    h.reach(v2, b, 10);
    let inst = h.build();
    for (what, sol) in seat_runs(&inst) {
        let on_v1 = stops_of(&sol, v1.0);
        assert_eq!(sol.served_count, 2, "{what}");
        if what.ends_with("Count") {
            assert!(on_v1.iter().all(|s| s.0 != b.0), "{what}: {on_v1:?}");
        } else if let Some(p) = on_v1.iter().position(|&s| s == (b.0, true)) {
            let d = on_v1.iter().position(|&s| s == (a.0, false)).unwrap();
            assert!(d < p, "{what}: {on_v1:?}");
        }
        if what.starts_with("gmomatch") {
            let merged = step2(&sol, 0).iter().any(|r| r.merges.iter().any(|m| m.1 == v1.0 && m.0 == v2.0));
            assert_eq!(merged, on_v1.iter().any(|s| s.0 == b.0), "{what}");
        }
    }
}
