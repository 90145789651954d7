//! The exact solver (`--algo exact`, Formulation A) against brute-force oracles on tiny instances, the
//! hand examples, as an upper bound on every heuristic, and its limits as statuses with a fallback.

#[path = "common/line.rs"]
mod line;
#[path = "common/tiny.rs"]
mod tiny;

use proptest::prelude::*;
use ridematch::io::load_instance;
use ridematch::matching::exact::{Exact, ExactConfig, ExactDetails, ExactStatus, Limit, Objective, Stage};
use ridematch::matching::gmomatch::GmoMatch;
use ridematch::matching::simonetto::{paper_config, Simonetto};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::model::{Instance, RequestId, Seconds, Solution, Stop};
use ridematch::routing::{check_plan, Holding};
use std::path::Path;
use std::time::Instant;
use tiny::{brute_force, brute_force_reassignable, example_g, example_i, served_drive, tiny};

fn exact(objective: Objective) -> Exact {
    Exact { config: ExactConfig { objective, ..ExactConfig::default() } }
}

fn details(sol: &Solution) -> ExactDetails {
    serde_json::from_value(sol.details["exact"].clone()).expect("typed exact details")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Exact with `objective=drive` equals brute force on (served, total drive), proves optimality, and
    /// bounds GMOMatch and Simonetto from above on served requests.
    #[test]
    fn exact_equals_brute_force(seed in any::<u64>()) {
        let inst = tiny(seed);
        let sol = solve(&exact(Objective::Drive), &inst).unwrap();
        prop_assert!(sol.verified);
        prop_assert_eq!(details(&sol).status, ExactStatus::Optimal);
        prop_assert_eq!(served_drive(&inst, &sol), brute_force(&inst));
        for heuristic in [solve(&GmoMatch::default(), &inst).unwrap(), solve(&Simonetto::new(paper_config()), &inst).unwrap()] {
            prop_assert!(heuristic.served_count <= sol.served_count);
        }
    }
}

/// Every precedence-valid order of `stops` (pickups before their drop-offs), built one stop at a
/// time with no pruning: the independent order enumerator.
fn orders(pending: &mut Vec<Stop>, prefix: &mut Vec<Stop>, out: &mut dyn FnMut(&[Stop])) {
    if pending.is_empty() {
        out(prefix);
        return;
    }
    for i in 0..pending.len() {
        let s = pending[i];
        let blocked = s.kind == ridematch::model::StopKind::Dropoff && pending.contains(&Stop::pickup(s.request));
        if blocked {
            continue;
        }
        pending.remove(i);
        prefix.push(s);
        orders(pending, prefix, out);
        prefix.pop();
        pending.insert(i, s);
    }
}

/// The least route duration of vehicle `v` serving its onboard passengers, its assigned requests and
/// `set`, over every stop order through the schedule checker (no `best_route`).
fn least_duration(inst: &Instance, v: usize, set: &[RequestId]) -> Option<Seconds> {
    let veh = &inst.vehicles()[v];
    let mut stops: Vec<Stop> = veh.onboard.iter().map(|&r| Stop::dropoff(r)).collect();
    for &r in veh.assigned.iter().chain(set) {
        stops.extend([Stop::pickup(r), Stop::dropoff(r)]);
    }
    let mut best = None::<Seconds>;
    orders(&mut stops, &mut Vec::new(), &mut |plan| {
        if let Ok(s) = check_plan(inst, veh.id, plan, Holding::Own) {
            best = Some(best.map_or(s.route_duration, |b| b.min(s.route_duration)));
        }
    });
    best
}

/// (most pool requests served, least total route duration) over every map of pool requests to a
/// vehicle or none.
fn brute_force_duration(inst: &Instance) -> (usize, Seconds) {
    let (pool, k) = (inst.pool(), inst.vehicles().len());
    let mut best = (0usize, Seconds::MAX);
    // Each (vehicle, set) recurs across maps: enumerate its orders once.
    let mut memo: std::collections::HashMap<(usize, Vec<RequestId>), Option<Seconds>> = Default::default();
    for code in 0..(k + 1).pow(pool.len() as u32) {
        let mut sets = vec![Vec::new(); k];
        let (mut c, mut served) = (code, 0);
        for &r in pool {
            if c % (k + 1) < k {
                sets[c % (k + 1)].push(r);
                served += 1;
            }
            c /= k + 1;
        }
        let total: Option<Seconds> = (0..k)
            .map(|v| *memo.entry((v, sets[v].clone())).or_insert_with(|| least_duration(inst, v, &sets[v])))
            .sum();
        if let Some(d) = total {
            if served > best.0 || (served == best.0 && d < best.1) {
                best = (served, d);
            }
        }
    }
    best
}

/// The tiny generator's instance with dwell `1 + seed % 2` and, on every other seed, the vehicles
/// starting later (so that pickups wait); `None` when the commitments no longer fit.
fn tiny_with_dwell(seed: u64) -> Option<Instance> {
    let base = tiny(seed);
    let mut file = base.file().clone();
    file.dwell_s = 1 + (seed % 2) as Seconds;
    Instance::new(file, base.oracle_arc()).ok()
}

/// Default `objective=duration` equals the independent brute force of route duration on 300 tiny
/// batches with dwell and waiting. With drive time as the functional (the old default) the exact
/// route duration is above the least possible on some of them, which this test then reports.
#[test]
fn duration_objective_equals_independent_brute_force() {
    let (mut cases, mut differ_from_drive) = (0, 0);
    for seed in 0..2000u64 {
        let Some(inst) = tiny_with_dwell(seed) else { continue };
        let sol = solve(&Exact::default(), &inst).unwrap();
        assert!(sol.verified, "seed {seed}");
        assert_eq!(details(&sol).status, ExactStatus::Optimal, "seed {seed}");
        let want = brute_force_duration(&inst);
        assert_eq!((sol.served_count, sol.total_route_duration_s), want, "seed {seed}: exact vs brute force");
        let drive = solve(&exact(Objective::Drive), &inst).unwrap();
        differ_from_drive += usize::from(drive.total_route_duration_s != want.1);
        cases += 1;
        if cases == 300 {
            break;
        }
    }
    assert_eq!(cases, 300);
    // The functionals differ on this set: the test tells them apart.
    assert!(differ_from_drive > 0, "drive-time optima had the least duration on all {cases}");
    eprintln!("{differ_from_drive} of {cases}: the drive-time optimum's duration is above the least");
}

/// Example G (lexicographic): one vehicle at 0, capacity 2; r1: 1→2 and r2: −3→−4, windows [0, 10],
/// latest arrival 21. Expected (2, 8) via 0→1→2→−3→−4: serving only r1 would cost 2, but one more
/// served request always wins.
#[test]
fn example_g_lexicographic() {
    let inst = example_g();
    let sol = solve(&exact(Objective::Drive), &inst).unwrap();
    assert_eq!(served_drive(&inst, &sol), (2, 8));
}

fn reassignable() -> Exact {
    Exact {
        config: ExactConfig { committed_reassignable: true, objective: Objective::Drive, ..ExactConfig::default() },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// The committed-reassignable variant equals its brute force (assigned requests may move, never
    /// be dropped).
    #[test]
    fn reassignable_equals_brute_force(seed in any::<u64>()) {
        let inst = tiny(seed);
        let sol = solve(&reassignable(), &inst).unwrap();
        prop_assert!(sol.verified && sol.assigned_reassignable);
        prop_assert_eq!(served_drive(&inst, &sol), brute_force_reassignable(&inst));
    }
}

/// Example I′: r1 committed to v1; with the flag false r2 cannot be served (0, 6); with it true v1
/// takes r2 and v2 takes r1.
#[test]
fn example_i_prime_both_flags() {
    let inst = example_i();
    assert_eq!(served_drive(&inst, &solve(&exact(Objective::Drive), &inst).unwrap()), (0, 6));
    // Served counts pool requests only: r2 (r1 was already assigned).
    assert_eq!(served_drive(&inst, &solve(&reassignable(), &inst).unwrap()), (1, 11));
}

/// 3 vehicles, all en route, 7 pool and 6 assigned requests, capacity 4, flexibility 20 min, dwell 5
/// (`ridematch generate batch --vehicles 3 --requests 7 --capacity 4 --enroute 1 --flexibility-min 20
/// --seed 6`, `dwell_s` set to 5). With reassignable commitments its enumeration alone takes minutes.
fn hard() -> Instance {
    load_instance(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/exact/limit_3x7_f20_seed6.json")).unwrap()
}

fn with(items: &[&str]) -> Box<dyn ridematch::matching::Matcher> {
    by_name("exact", &Settings::parse(items).unwrap()).unwrap()
}

/// `time_limit_s` bounds the whole solve, enumeration included, and a limit without an incumbent is a
/// status with every vehicle's current plan as the fallback (it was an error after 18 s at
/// `time_limit_s=5`, and ran for minutes unlimited).
#[test]
fn time_limit_is_a_status_with_fallback() {
    let inst = hard();
    let start = Instant::now();
    let sol = solve(with(&["committed_reassignable=true", "time_limit_s=2"]).as_ref(), &inst).unwrap();
    let took = start.elapsed().as_secs_f64();
    assert!(took < 4.0, "took {took:.1} s for a 2 s limit");
    assert!(sol.verified);
    let d = details(&sol);
    assert_eq!(d.status, ExactStatus::StatusQuo);
    assert!(!d.proven_optimal);
    let cut = d.cut.expect("a cut");
    assert_eq!((cut.limit, cut.stage), (Limit::TimeLimit, Stage::Enumeration));
    for (v, s) in inst.vehicles().iter().zip(&sol.vehicles) {
        let plan: Vec<Stop> = s.stops.iter().map(|x| Stop { request: x.request, kind: x.kind }).collect();
        assert_eq!(plan, v.plan, "{}: the fallback keeps the current plan", v.id);
    }
}

/// `max_columns` and `max_route_nodes` are statuses too, and deterministic: the same cut twice.
#[test]
fn work_limits_are_statuses() {
    let inst = hard();
    let sol = solve(with(&["max_columns=5"]).as_ref(), &inst).unwrap();
    let d = details(&sol);
    assert!(sol.verified && d.status == ExactStatus::StatusQuo, "{d:?}");
    assert_eq!(d.cut.map(|c| (c.limit, c.stage)), Some((Limit::MaxColumns, Stage::Enumeration)));
    assert_eq!(d.columns, Some(5));
    let nodes = || {
        let sol = solve(with(&["committed_reassignable=true", "max_route_nodes=200000"]).as_ref(), &inst).unwrap();
        assert!(sol.verified);
        details(&sol)
    };
    let (a, b) = (nodes(), nodes());
    assert_eq!(a.cut.map(|c| c.limit), Some(Limit::MaxRouteNodes));
    assert_eq!((a.columns, a.route_nodes), (b.columns, b.route_nodes), "deterministic");
}

/// Settings are typed and range-checked; the details deserialize into the typed struct.
#[test]
fn settings_and_details_are_typed() {
    for bad in ["objective=delay", "max_columns=0", "max_route_nodes=0", "time_limit_s=-1", "formulation=x"] {
        let e = by_name("exact", &Settings::parse(&[bad]).unwrap()).err().expect(bad).to_string();
        assert!(e.contains(bad.split('=').next().unwrap()), "{bad}: {e}");
    }
    let inst = example_g();
    let sol = solve(with(&["objective=drive"]).as_ref(), &inst).unwrap();
    let d = details(&sol);
    assert_eq!(
        (d.config.objective, d.status, d.served_optimum, d.objective_value_s),
        (Objective::Drive, ExactStatus::Optimal, Some(2), 8)
    );
    assert!(!sol.details["exact"].to_string().contains("Optimal"), "no Debug names in the output");
}
