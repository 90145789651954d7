//! `set_packing` against brute force on small random problems: the solve (lexicographic and
//! penalised, negative costs, must items, every fixing mode, node and column limits), the safe
//! penalty, the Lagrangian bound for any multipliers, reduced-cost fixing keeping every better
//! selection, the LP relaxation's lower bound, and the backend ILP's phases (one first phase shared by
//! several cost functions).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch_solvers::lp::{IlpStatus, LpStatus};
use ridematch_solvers::set_packing::{
    backend_ilp, backend_phase, backend_second_phase, branch_and_bound, kept_columns, lagrangian_bound,
    lagrangian_value, lp_relaxation, pack, parts, safe_penalty, solve, value, Bound, Column, Fixing, Limits, Objective,
    Part, SetPacking, Weights,
};

/// A random problem: up to 3 groups, 5 items and 10 columns, costs in `lo..hi`; some must items, each
/// covered by a column of its own (so that a selection covering them exists).
fn problem(rng: &mut ChaCha8Rng, lo: i64, hi: i64) -> SetPacking {
    let shape = Shape { groups: 1..=3, items: 1..=5, columns: 1..=10, must: 0.3, item: 0.35 };
    random_problem(rng, &shape, lo, hi)
}

/// The sizes of [`random_problem`]: ranges of groups, items and columns, the chance that a group has a
/// must item of its own and that a column covers an item.
struct Shape {
    groups: std::ops::RangeInclusive<usize>,
    items: std::ops::RangeInclusive<usize>,
    columns: std::ops::RangeInclusive<usize>,
    must: f64,
    item: f64,
}

fn random_problem(rng: &mut ChaCha8Rng, shape: &Shape, lo: i64, hi: i64) -> SetPacking {
    let (ng, ni) = (rng.gen_range(shape.groups.clone()), rng.gen_range(shape.items.clone()));
    let mut must = vec![false; ni];
    let mut columns = Vec::new();
    for g in 0..ng {
        if rng.gen_bool(shape.must) && !must[g % ni] {
            must[g % ni] = true;
            columns.push(Column { group: g, items: vec![g % ni], cost: rng.gen_range(lo..hi) });
        }
    }
    for _ in 0..rng.gen_range(*shape.columns.start()..=shape.columns.end() - columns.len()) {
        let mut items: Vec<usize> = (0..ni).filter(|_| rng.gen_bool(shape.item)).collect();
        if items.is_empty() {
            items.push(rng.gen_range(0..ni));
        }
        columns.push(Column { group: rng.gen_range(0..ng), items, cost: rng.gen_range(lo..hi) });
    }
    SetPacking { groups: ng, must, columns }
}

/// Every selection of `part` (at most one column per group, disjoint, must items covered).
fn selections(p: &SetPacking, part: &Part) -> Vec<Vec<usize>> {
    let n = part.columns.len();
    (0u32..1 << n)
        .map(|mask| (0..n).filter(|&i| mask >> i & 1 == 1).map(|i| part.columns[i]).collect::<Vec<_>>())
        .filter(|s| {
            let mut gs: Vec<usize> = s.iter().map(|&k| p.columns[k].group).collect();
            let mut is: Vec<usize> = s.iter().flat_map(|&k| p.columns[k].items.clone()).collect();
            let (ng, ni) = (gs.len(), is.len());
            gs.sort_unstable();
            gs.dedup();
            is.sort_unstable();
            is.dedup();
            gs.len() == ng && is.len() == ni && part.items.iter().all(|i| !p.must[*i] || is.contains(i))
        })
        .collect()
}

/// The whole problem as one part.
fn whole(p: &SetPacking) -> Part {
    let mut groups: Vec<usize> = p.columns.iter().map(|c| c.group).collect();
    groups.sort_unstable();
    groups.dedup();
    Part { groups, items: (0..p.items()).collect(), columns: (0..p.columns.len()).collect() }
}

/// The brute-force optimum: `(covered, cost)` lexicographically, or the least penalised value.
fn brute(p: &SetPacking, objective: Objective) -> (usize, i64, i64) {
    let part = whole(p);
    let key = |s: &Vec<usize>| {
        let covered: usize = s.iter().map(|&k| p.columns[k].items.len()).sum();
        let cost: i64 = s.iter().map(|&k| p.columns[k].cost).sum();
        (covered, cost)
    };
    let all = selections(p, &part);
    match objective {
        Objective::Lexicographic => {
            let (c, k) = all.iter().map(key).max_by_key(|&(c, k)| (c, -k)).unwrap();
            (c, k, 0)
        }
        Objective::Penalty(pen) => {
            let v = all.iter().map(|s| value(p, &part, s, pen)).min().unwrap();
            (0, 0, v)
        }
    }
}

/// A start covering every must item: the must items' own columns, then the rest greedily.
fn start(p: &SetPacking) -> Vec<usize> {
    let own: Vec<usize> = (0..p.columns.len())
        .filter(|&k| p.columns[k].items.len() == 1 && p.must[p.columns[k].items[0]])
        .fold(Vec::new(), |mut acc: Vec<usize>, k| {
            let (g, i) = (p.columns[k].group, p.columns[k].items[0]);
            if !acc.iter().any(|&a| p.columns[a].group == g || p.columns[a].items[0] == i) {
                acc.push(k);
            }
            acc
        });
    pack(p, own, 0..p.columns.len()).0
}

/// The solve equals brute force for both objectives, with negative costs, under every fixing mode
/// and with tight deterministic limits (then never worse than the start, and proven only when no cut).
#[test]
fn solve_equals_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for round in 0..2000 {
        let (lo, hi) = if round % 2 == 0 { (0, 30) } else { (-30, 30) };
        let p = problem(&mut rng, lo, hi);
        let s = start(&p);
        if !ridematch_solvers::set_packing::is_selection(&p, &(0..p.items()).collect::<Vec<_>>(), &s) {
            continue;
        }
        let objective =
            if rng.gen_bool(0.5) { Objective::Lexicographic } else { Objective::Penalty(rng.gen_range(1..60)) };
        let fixing = [Fixing::Off, Fixing::On, Fixing::Auto][round % 3];
        let out = solve(&p, objective, &s, &Limits { fixing, ..Limits::default() }).unwrap();
        assert!(out.proven_optimal && out.cuts.is_empty(), "round {round}");
        let want = brute(&p, objective);
        match objective {
            Objective::Lexicographic => assert_eq!((out.covered, out.cost), (want.0, want.1), "round {round}"),
            Objective::Penalty(_) => assert_eq!(out.objective, want.2, "round {round}"),
        }
        let tight = Limits { node_limit: 1, max_backend_columns: Some(1), fixing, ..Limits::default() };
        let cut = solve(&p, objective, &s, &tight).unwrap();
        assert!(cut.objective <= cut.start_objective, "round {round}");
        assert_eq!(cut.proven_optimal, cut.cuts.is_empty());
        if cut.proven_optimal {
            assert_eq!(cut.objective, out.objective, "round {round}: proven but not optimal");
        }
        checked += 1;
    }
    assert!(checked > 1500, "only {checked} problems had a start");
}

/// The safe penalty makes the penalised optimum the lexicographic one, negative costs included.
#[test]
fn safe_penalty_is_lexicographic() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..1000 {
        let p = problem(&mut rng, -40, 40);
        for part in parts(&p).into_iter().filter(|x| !x.columns.is_empty()) {
            let pen = safe_penalty(&p, &part);
            let all = selections(&p, &part);
            let Some(best) = all.iter().min_by_key(|s| value(&p, &part, s, pen)) else { continue };
            let covered = |s: &Vec<usize>| s.iter().map(|&k| p.columns[k].items.len()).sum::<usize>();
            let most = all.iter().map(covered).max().unwrap();
            assert_eq!(covered(best), most);
        }
    }
}

/// For any multipliers (random ones and column generation's), `L(π)` is at most every selection's
/// value, and fixing at a bound `upper` keeps every column of every selection worth at most
/// `upper − 1`.
#[test]
fn the_bound_holds_and_fixing_keeps_every_better_selection() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut pruned = 0;
    for _ in 0..3000 {
        let p = problem(&mut rng, -10, 30);
        let c = rng.gen_bool(0.5).then(|| rng.gen_range(1..60));
        for part in parts(&p).into_iter().filter(|x| !x.columns.is_empty()) {
            let pen = c.unwrap_or_else(|| safe_penalty(&p, &part));
            let all = selections(&p, &part);
            let Some(best) = all.iter().map(|s| value(&p, &part, s, pen)).min() else { continue };
            let opt = all.iter().find(|s| value(&p, &part, s, pen) == best).unwrap().clone();
            let lp = lagrangian_bound(&p, &part, pen, &opt, None).expect("clarabel solves these LPs");
            let random: Vec<f64> = (0..p.items()).map(|_| rng.gen_range(-40.0..80.0)).collect();
            for pi in [lp.pi.clone(), random] {
                let bound = Bound::from_multipliers(&p, &part, pen, pi);
                assert!((bound.lower - lagrangian_value(&p, &part, pen, &bound.pi)).abs() < 1e-9);
                assert!(bound.lower <= best as f64 + 1e-6, "L(π) = {} above the optimum {best}", bound.lower);
                let upper = best + rng.gen_range(0..15);
                let kept = kept_columns(&p, &part, &bound, upper, &opt);
                pruned += part.columns.len() - kept.len();
                for s in all.iter().filter(|s| value(&p, &part, s, pen) < upper) {
                    assert!(s.iter().all(|k| kept.contains(k)), "a selection worth < {upper} lost a column");
                }
            }
        }
    }
    assert!(pruned > 1000, "fixing pruned only {pruned} columns: the test would not see a wrong rule");
}

/// The LP relaxation bounds the optimum from below (penalised), and the lexicographic one leaves no
/// more items uncovered than the best selection.
#[test]
fn lp_relaxation_bounds_the_optimum() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..500 {
        let p = problem(&mut rng, -20, 30);
        let pen = rng.gen_range(1..60);
        let (lp, _) = lp_relaxation(&p, Objective::Penalty(pen), None).unwrap();
        if lp.status != LpStatus::Optimal {
            continue;
        }
        assert!(lp.objective <= brute(&p, Objective::Penalty(pen)).2 as f64 + 1e-6);
        let (lex, part) = lp_relaxation(&p, Objective::Lexicographic, None).unwrap();
        if lex.status == LpStatus::Optimal {
            let want = brute(&p, Objective::Lexicographic);
            let chis = p.must.iter().filter(|m| !**m).count();
            assert_eq!(lex.x.len(), part.columns.len() + chis);
            let uncovered: f64 = lex.x[part.columns.len()..].iter().sum();
            assert!(uncovered <= (p.items() - want.0) as f64 + 1e-5, "LP leaves {uncovered} uncovered");
        }
    }
}

/// Bad input is an error naming the column, not a panic.
#[test]
fn malformed_problems_are_refused() {
    let bad = SetPacking { groups: 1, must: vec![false], columns: vec![Column { group: 1, items: vec![0], cost: 0 }] };
    assert!(solve(&bad, Objective::Lexicographic, &[], &Limits::default()).is_err());
    let twice =
        SetPacking { groups: 1, must: vec![false], columns: vec![Column { group: 0, items: vec![0, 0], cost: 0 }] };
    assert!(solve(&twice, Objective::Lexicographic, &[], &Limits::default()).is_err());
    let must = SetPacking { groups: 1, must: vec![true], columns: vec![Column { group: 0, items: vec![0], cost: 0 }] };
    assert!(solve(&must, Objective::Lexicographic, &[], &Limits::default()).is_err(), "the start misses a must item");
    assert!(solve(&must, Objective::Penalty(0), &[0], &Limits::default()).is_err());
}

/// The backend ILP's phases one by one: a first phase on zero costs, then a second phase per cost
/// function (the problem's costs and their negation), each the brute-force lexicographic optimum of its
/// costs and proven, as [`backend_ilp`] is.
#[test]
fn backend_phases_share_one_first_phase() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..300 {
        let p = problem(&mut rng, -30, 30);
        let part = whole(&p);
        let mut zero = p.clone();
        zero.columns.iter_mut().for_each(|c| c.cost = 0);
        let first = backend_phase(&zero, &part, Weights::Count, None).unwrap();
        assert_eq!(first.status, IlpStatus::Optimal);
        let first = first.chosen.expect("a valid selection");
        let mut negated = p.clone();
        negated.columns.iter_mut().for_each(|c| c.cost = -c.cost);
        for q in [&p, &negated] {
            let (covered, cost, _) = brute(q, Objective::Lexicographic);
            let second = backend_second_phase(q, &part, &first, None).unwrap();
            assert_eq!(second.status, IlpStatus::Optimal, "{q:?}");
            let chosen = second.chosen.expect("kept: as many items, no more cost");
            let got = (chosen.iter().map(|&k| q.columns[k].items.len()).sum::<usize>(), value(q, &part, &chosen, 0));
            assert_eq!(got, (covered, cost), "{q:?}");
            let both = backend_ilp(q, &part, Objective::Lexicographic, None).unwrap();
            assert_eq!(both.status, IlpStatus::Optimal);
            assert_eq!(value(q, &part, &both.chosen.unwrap(), 0), cost, "{q:?}");
        }
    }
}

/// A bigger random problem for branch and bound: up to 5 groups, 9 items and 30 columns (costs
/// `-10..40`), every must item with a column of its own.
fn bigger_problem(rng: &mut ChaCha8Rng) -> SetPacking {
    let shape = Shape { groups: 2..=5, items: 3..=9, columns: 8..=30, must: 0.4, item: 0.3 };
    random_problem(rng, &shape, -10, 40)
}

/// The least penalised value over every selection, group by group (one column or none each).
fn brute_by_groups(p: &SetPacking, pen: i64) -> i64 {
    fn go(p: &SetPacking, pen: i64, g: usize, used: &mut Vec<bool>, cost: i64) -> Option<i64> {
        if g == p.groups {
            let must_ok = (0..p.items()).all(|i| !p.must[i] || used[i]);
            let uncovered = used.iter().filter(|u| !**u).count() as i64;
            return must_ok.then_some(cost + pen * uncovered);
        }
        let mut best = go(p, pen, g + 1, used, cost);
        for c in p.columns.iter().filter(|c| c.group == g) {
            if c.items.iter().any(|&i| used[i]) {
                continue;
            }
            c.items.iter().for_each(|&i| used[i] = true);
            best = best.into_iter().chain(go(p, pen, g + 1, used, cost + c.cost)).min();
            c.items.iter().for_each(|&i| used[i] = false);
        }
        best
    }
    go(p, pen, 0, &mut vec![false; p.items()], 0).expect("the start is a selection")
}

/// Branch and bound over bigger problems, with the Lagrangian multipliers of column generation and
/// random ones: unlimited, it finds the brute-force optimum; at node limits 1, 7 and 60 it expands
/// exactly the nodes, and returns exactly the values, of the first implementation, which scanned every
/// column at every node (the totals pinned below were measured with it, at commit 2eed8f9). Under
/// `debug_assertions` every node also checks its live lists against such a scan.
#[test]
fn branch_and_bound_is_the_scanning_search() {
    let mut rng = ChaCha8Rng::seed_from_u64(2027);
    let (mut nodes, mut values, mut complete, mut searched) = (0u64, 0i64, 0usize, 0usize);
    for _ in 0..400 {
        let p = bigger_problem(&mut rng);
        let s = start(&p);
        let part = whole(&p);
        if !ridematch_solvers::set_packing::is_selection(&p, &part.items, &s) {
            continue;
        }
        let pen = rng.gen_range(1..60);
        let upper = value(&p, &part, &s, pen);
        let Some(lp) = lagrangian_bound(&p, &part, pen, &s, None) else { continue };
        let random: Vec<f64> = (0..p.items()).map(|_| f64::from(rng.gen_range(-20i32..60))).collect();
        for pi in [lp.pi.clone(), random] {
            let bound = Bound::from_multipliers(&p, &part, pen, pi);
            let full = branch_and_bound(&p, &part, pen, &bound, &s, upper, 1_000_000, None);
            assert!(full.complete);
            assert_eq!(full.value, brute_by_groups(&p, pen));
            assert_eq!(value(&p, &part, &full.chosen, pen), full.value);
            for limit in [1, 7, 60] {
                let cut = branch_and_bound(&p, &part, pen, &bound, &s, upper, limit, None);
                assert!(cut.value >= full.value && cut.value <= upper);
                nodes += cut.nodes;
                values += cut.value;
                complete += usize::from(cut.complete);
            }
            nodes += full.nodes;
            searched += 1;
        }
    }
    assert!(searched > 600, "only {searched} searches");
    assert_eq!((nodes, values, complete), (55_654, 140_904, 752), "the search differs from the scanning one");
}
