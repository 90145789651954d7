//! Formulation B, the compact arc MILP of BASELINES.md §3.3 (`--algo exact --set formulation=arc`),
//! against Formulation A (`--algo exact`, §3.2) and the brute-force oracle of §3.4: the three-way
//! cross-check of §3.7 on seeded tiny instances of §3.7's generator, and §3.7's hand examples.
//!
//! The check can fail: with constraint (10) (MTZ order) removed from `src/matching/exact/arc.rs`, the
//! cross-check stops at its first instance with a subtour (the decoder reports a route that stops, or
//! the optimum drops below brute force); with the order half of (8) (precedence) removed, it fails
//! on the first instance where dropping before picking up saves drive time (verified by hand when this
//! file was written; see ARC_README_SNIPPET.md).

mod common;
#[path = "common/line.rs"]
mod line;
#[path = "common/tiny.rs"]
mod tiny;

use common::{build_case, grid_oracle, zone_oracle, CaseSpec};
use line::Line;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::matching::exact::arc::{solve_arc, ArcObjective, ArcOptions};
use ridematch::matching::exact::{Exact, ExactConfig, Formulation, Objective};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::model::{Instance, Seconds, Stop};
use tiny::{brute_force, example_g, served_drive, tiny};

fn arc_with(objective: Objective) -> Exact {
    Exact { config: ExactConfig { formulation: Formulation::Arc, objective, ..ExactConfig::default() } }
}

fn arc() -> Exact {
    arc_with(Objective::Drive)
}

/// Formulation A minimising drive time.
fn set_packing() -> Exact {
    Exact { config: ExactConfig { objective: Objective::Drive, ..ExactConfig::default() } }
}

/// Drive-time options of [`solve_arc`].
fn drive_options(objective: ArcObjective) -> ArcOptions {
    ArcOptions { objective, functional: Objective::Drive, ..ArcOptions::default() }
}

/// `(served, total drive)` by Formulation B through `solve` (so the checker has passed it), asserting
/// that optimality was proven.
fn arc_optimum(inst: &Instance) -> (usize, Seconds) {
    let sol = solve(&arc(), inst).unwrap();
    assert!(sol.verified);
    assert_eq!(sol.details["exact"]["proven_optimal"], serde_json::json!(true), "{:?}", sol.details);
    served_drive(inst, &sol)
}

/// Brute force = Formulation A = Formulation B (two phases) on `(served, total drive)` over 600 seeded
/// instances of §3.7's generator (1–2 vehicles with 0–1 onboard and 0–1 assigned passengers each,
/// capacity 1–3, 1–4 pool requests, pickup windows with waiting); on every third instance the
/// single-weighted big-M form of §3.3 as well.
#[test]
fn brute_force_equals_set_packing_equals_arc() {
    let mut served_total = 0;
    for seed in 0..600u64 {
        let inst = tiny(seed);
        let brute = brute_force(&inst);
        let a = served_drive(&inst, &solve(&set_packing(), &inst).unwrap());
        let b = arc_optimum(&inst);
        assert_eq!((brute, a), (b, b), "seed {seed}: (brute force, set packing) vs arc");
        if seed % 3 == 0 {
            let big_m = solve_arc(&inst, &drive_options(ArcObjective::BigM)).unwrap();
            assert_eq!((big_m.served, big_m.drive), b, "seed {seed}: big-M form");
            assert_eq!(big_m.served_optimum, Some(b.0), "seed {seed}");
        }
        served_total += b.0;
    }
    // The instances are not trivial: most serve some pool request.
    assert!(served_total > 300, "{served_total}");
}

/// Brute force = Formulation A = Formulation B.
fn three_way(inst: &Instance, what: &str) {
    let brute = brute_force(inst);
    let a = served_drive(inst, &solve(&set_packing(), inst).unwrap());
    let b = arc_optimum(inst);
    assert_eq!((brute, a), (b, b), "{what}: (brute force, set packing) vs arc");
}

/// Formulation A = Formulation B on (served, total route duration) with `objective=duration`, both
/// forms of B; the arc MILP's `E_k` must agree with the checker's durations (checked inside).
fn same_duration(inst: &Instance, what: &str) {
    let a = solve(&Exact::default(), inst).unwrap();
    let b = solve(&arc_with(Objective::Duration), inst).unwrap();
    assert_eq!(b.details["exact"]["status"], "optimal", "{what}");
    let key = |s: &ridematch::model::Solution| (s.served_count, s.total_route_duration_s);
    assert_eq!(key(&a), key(&b), "{what}: set packing vs arc, duration");
    let opts = ArcOptions { objective: ArcObjective::BigM, ..ArcOptions::default() };
    let m = solve_arc(inst, &opts).unwrap();
    assert_eq!((m.served, m.duration), key(&b), "{what}: big-M form, duration");
}

/// The three-way check on what §3.7's generator leaves out: §3.7 instances with a dwell of 0–2 per
/// stop, pool parties of 1–2 and anchor times 0–3 (redrawn when a current plan breaks), 150 of them;
/// and 60 two-vehicle instances of `common::build_case` on the 4 × 5 grid (20 s links, 1 onboard,
/// 1 assigned, 3 pool requests).
#[test]
fn three_way_with_dwell_parties_anchor_times_and_grid() {
    let mut done = 0;
    for seed in 0..10_000u64 {
        if done == 150 {
            break;
        }
        let base = tiny(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut file = base.file().clone();
        file.dwell_s = rng.gen_range(0..=2);
        for &r in base.pool() {
            file.requests[r.index()].pax = rng.gen_range(1..=2);
        }
        for v in &mut file.vehicles {
            v.anchor_time += rng.gen_range(0..=3);
        }
        if let Ok(inst) = Instance::new(file, base.oracle_arc()) {
            three_way(&inst, &format!("varied seed {seed}"));
            same_duration(&inst, &format!("varied seed {seed}"));
            done += 1;
        }
    }
    assert_eq!(done, 150);
    for seed in 0..60 {
        three_way(&build_case(seed, &CASE, &grid_oracle()).inst, &format!("grid seed {seed}"));
    }
}

const CASE: CaseSpec = CaseSpec { onboard: 1, assigned: 1, new: 2, tour: 1, slack: 60 };

/// The three-way check where the triangle inequality fails (the grid with a zone shortcut of
/// `common::zone_oracle`): B's window tightening, extra arc pruning and precedence times switch off,
/// which leaves microlp seconds per instance: 4 instances by default, 20 with `RIDEMATCH_SLOW_TESTS=1`.
#[test]
fn three_way_without_triangle_inequality() {
    let n = if std::env::var_os("RIDEMATCH_SLOW_TESTS").is_some() { 20 } else { 4 };
    for seed in 0..n {
        three_way(&build_case(seed, &CASE, &zone_oracle()).inst, &format!("zone seed {seed}"));
    }
}

/// §3.7 Example A (instance of §1.10): (3, 12). v1 serves {r1, r2} by 0→1→2→5→6, v2 serves r3 by
/// 10→9→4, v3 (at 30) stays idle; serving r4 instead of r3 costs 7.
#[test]
fn example_a() {
    let mut l = Line::new(0, 30, 0);
    let r1 = l.request(1, 5, 0, 3, 10);
    let r2 = l.request(2, 6, 0, 3, 10);
    let r3 = l.request(9, 4, 0, 3, 11);
    l.request(12, 17, 0, 3, 11);
    for at in [0, 10, 30] {
        l.vehicle(at, 0, 2);
    }
    let inst = l.build();
    assert_eq!(arc_optimum(&inst), (3, 12));
    let sol = solve_arc(&inst, &drive_options(ArcObjective::TwoPhase)).unwrap();
    assert_eq!(
        sol.plans,
        vec![
            vec![Stop::pickup(r1), Stop::pickup(r2), Stop::dropoff(r1), Stop::dropoff(r2)],
            vec![Stop::pickup(r3), Stop::dropoff(r3)],
            vec![],
        ]
    );
}

/// §3.7 Example G (lexicographic): (2, 8) by 0→1→2→−3→−4, although serving r1 alone costs 2.
#[test]
fn example_g_lexicographic() {
    let inst = example_g();
    assert_eq!(arc_optimum(&inst), (2, 8));
    for objective in [ArcObjective::TwoPhase, ArcObjective::BigM] {
        let sol = solve_arc(&inst, &drive_options(objective)).unwrap();
        assert_eq!((sol.served, sol.drive, sol.served_optimum), (2, 8, Some(2)), "{objective:?}");
    }
}

/// §3.7 Example B (§1.10, capacity): v at 0; r1: 1→3, r2: 2→4, windows [0, 3], latest drop-off 6.
/// Capacity 1: (1, 3), only one fits and r1 by 0→1→3 is cheaper. Capacity 2: (2, 4) by P1 P2 D1 D2.
#[test]
fn example_b_capacity() {
    for (cap, expected) in [(1, (1, 3)), (2, (2, 4))] {
        let mut l = Line::new(0, 5, 0);
        l.vehicle(0, 0, cap);
        l.request(1, 3, 0, 3, 6);
        l.request(2, 4, 0, 3, 6);
        assert_eq!(arc_optimum(&l.build()), expected, "capacity {cap}");
    }
}

/// §3.7 Example C (§1.10, onboard deadline): v at 0, capacity 2, p on board (to 10, latest drop-off
/// 12); r: 3→8, window [0, 5], latest drop-off 9. (1, 10) by P_r(3) D_r(8) D_p(10). With capacity 1 the
/// seat is p's until 10, too late for r: (0, 10). With p's deadline at 9 the commitments are
/// infeasible, an error (here at validation: the current plan D_p reaches 10 > 9).
#[test]
fn example_c_onboard() {
    let build = |cap: u32, p_deadline: Seconds| {
        let mut l = Line::new(0, 12, 0);
        let v = l.vehicle(0, 0, cap);
        let p = l.request(0, 10, -20, -10, p_deadline);
        l.onboard(v, p);
        l.plan(v, vec![Stop::dropoff(p)]);
        l.request(3, 8, 0, 5, 9);
        l.try_build()
    };
    assert_eq!(arc_optimum(&build(2, 12).unwrap()), (1, 10));
    assert_eq!(arc_optimum(&build(1, 12).unwrap()), (0, 10));
    assert!(build(2, 9).is_err());
}

/// §3.7 Example I′ (§1.10 Example I, `committed_reassignable = false`): r1: 3→6 committed to v1 (at 0),
/// r2: 1→−3 new, windows [0, 4], latest drop-offs 9 and 10, v2 at 6, capacity 2. (0, 6): r2 cannot be
/// served, v1 drives 0→3→6. (The reassignable variant exists for Formulation A only; B keeps assigned
/// requests with their vehicles.)
#[test]
fn example_i_prime_committed_stays() {
    let inst = tiny::example_i();
    assert_eq!(arc_optimum(&inst), (0, 6));
    assert_eq!(served_drive(&inst, &solve(&set_packing(), &inst).unwrap()), (0, 6));
}

/// The setting is parsed like every other: `formulation=arc` selects B, unknown values are errors.
#[test]
fn formulation_setting() {
    let set = |items: &[&str]| Settings::parse(items).unwrap();
    let mut l = Line::new(-5, 5, 0);
    l.vehicle(0, 0, 2);
    l.request(1, 2, 0, 10, 21);
    let inst = l.build();
    let sol = solve(by_name("exact", &set(&["formulation=arc"])).unwrap().as_ref(), &inst).unwrap();
    assert_eq!(sol.details["exact"]["config"]["formulation"], "arc");
    assert_eq!(served_drive(&inst, &sol), (1, 2));
    assert!(by_name("exact", &set(&["formulation=arcs"])).is_err());
    // A model over `max_arcs` is not solved: a status with every vehicle's current plan.
    let tiny_limit = by_name("exact", &set(&["formulation=arc", "max_arcs=3"])).unwrap();
    let cut = solve(tiny_limit.as_ref(), &inst).unwrap();
    assert!(cut.verified && cut.served_count == 0);
    assert_eq!(cut.details["exact"]["status"], "status-quo");
    assert_eq!(cut.details["exact"]["cut"]["limit"], "max-arcs");
}
