//! General matching: brute force on every kind of graph up to 10 vertices (proptest, both objectives), and the
//! hand-made blossom cases of J. van Rantwijk's `mwmatching.py` test suite (also in networkx's
//! `test_matching.py`), named after the test they come from, each checked against brute force too.

mod common;

use proptest::prelude::*;
use ridematch_solvers::matching::{
    max_cardinality, max_weight_matching, verify_certificate, Matching, Objective, WeightedGraph,
};

/// Best (cardinality, weight) by enumerating every matching; `max_card` ranks cardinality first.
fn brute_force(n: usize, edges: &[(usize, usize, i64)], max_card: bool) -> (usize, i64) {
    fn rec(
        v: usize,
        n: usize,
        edges: &[(usize, usize, i64)],
        used: &mut Vec<bool>,
        cur: (usize, i64),
        best: &mut Vec<(usize, i64)>,
    ) {
        if v == n {
            best.push(cur);
            return;
        }
        if used[v] {
            return rec(v + 1, n, edges, used, cur, best);
        }
        rec(v + 1, n, edges, used, cur, best);
        for &(a, b, w) in edges {
            let other = if a == v {
                b
            } else if b == v {
                a
            } else {
                continue;
            };
            if !used[other] {
                used[v] = true;
                used[other] = true;
                rec(v + 1, n, edges, used, (cur.0 + 1, cur.1 + w), best);
                used[v] = false;
                used[other] = false;
            }
        }
    }
    let mut all = Vec::new();
    rec(0, n, edges, &mut vec![false; n], (0, 0), &mut all);
    if max_card {
        *all.iter().max_by_key(|&&(c, w)| (c, w)).unwrap()
    } else {
        all.iter().map(|&(_, w)| (0, w)).max().unwrap()
    }
}

fn solve_checked(n: usize, edges: &[(usize, usize, i64)], objective: Objective) -> Matching {
    let g = WeightedGraph::new(n, edges).unwrap();
    let m = max_weight_matching(&g, objective);
    assert_eq!(verify_certificate(&g, &m), Ok(()));
    m
}

fn graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, i64)>)> {
    (1usize..=10).prop_flat_map(|n| {
        let pairs: Vec<(usize, usize)> = (0..n).flat_map(|a| (a + 1..n).map(move |b| (a, b))).collect();
        let k = pairs.len();
        (Just(n), proptest::collection::vec((any::<bool>(), 0u8..4, -5i64..30), k)).prop_map(move |(n, flags)| {
            let edges = pairs
                .iter()
                .zip(flags)
                .filter(|(_, (keep, density, _))| *keep || *density == 0)
                .map(|(&(a, b), (_, _, w))| (a, b, w))
                .collect();
            (n, edges)
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2500))]

    #[test]
    fn max_weight_equals_brute_force((n, edges) in graph()) {
        let m = solve_checked(n, &edges, Objective::MaxWeight);
        prop_assert_eq!(m.weight, brute_force(n, &edges, false).1);
    }

    #[test]
    fn max_cardinality_then_weight_equals_brute_force((n, edges) in graph()) {
        let m = solve_checked(n, &edges, Objective::MaxCardinalityThenWeight);
        let best = brute_force(n, &edges, true);
        prop_assert_eq!((m.cardinality, m.weight), best);
        prop_assert_eq!(max_cardinality(&WeightedGraph::new(n, &edges).unwrap()), best.0);
    }

    /// Small weights make many ties and many blossoms with zero dual.
    #[test]
    fn ties_equal_brute_force((n, edges) in graph()) {
        let edges: Vec<_> = edges.into_iter().map(|(a, b, w)| (a, b, w.rem_euclid(3))).collect();
        let m = solve_checked(n, &edges, Objective::MaxWeight);
        prop_assert_eq!(m.weight, brute_force(n, &edges, false).1);
    }
}

/// Checks `pairs` (as listed in the source test, 1-based vertices kept) and the brute-force optimum.
fn case(edges: &[(usize, usize, i64)], objective: Objective, expected: &[(usize, usize)]) {
    let n = edges.iter().map(|e| e.0.max(e.1)).max().unwrap() + 1;
    let m = solve_checked(n, edges, objective);
    assert_eq!(m.pairs(), expected, "pairs");
    let bf = brute_force(n, edges, objective == Objective::MaxCardinalityThenWeight);
    assert_eq!(m.weight, bf.1, "weight against brute force");
}

use Objective::{MaxCardinalityThenWeight as MaxCard, MaxWeight};

#[test]
fn mwmatching_test14_maxcard() {
    case(&[(1, 2, 5), (2, 3, 11), (3, 4, 5)], MaxWeight, &[(2, 3)]);
    case(&[(1, 2, 5), (2, 3, 11), (3, 4, 5)], MaxCard, &[(1, 2), (3, 4)]);
}

#[test]
fn mwmatching_test16_negative() {
    let e = [(1, 2, 2), (1, 3, -2), (2, 3, 1), (2, 4, -1), (3, 4, -6)];
    case(&e, MaxWeight, &[(1, 2)]);
    case(&e, MaxCard, &[(1, 3), (2, 4)]);
}

/// Create an S-blossom and use it for augmentation.
#[test]
fn mwmatching_test20_sblossom() {
    case(&[(1, 2, 8), (1, 3, 9), (2, 3, 10), (3, 4, 7)], MaxWeight, &[(1, 2), (3, 4)]);
    case(&[(1, 2, 8), (1, 3, 9), (2, 3, 10), (3, 4, 7), (1, 6, 5), (4, 5, 6)], MaxWeight, &[(1, 6), (2, 3), (4, 5)]);
}

/// Create an S-blossom, relabel it as a T-blossom, use it for augmentation.
#[test]
fn mwmatching_test21_tblossom() {
    case(&[(1, 2, 9), (1, 3, 8), (2, 3, 10), (1, 4, 5), (4, 5, 4), (1, 6, 3)], MaxWeight, &[(1, 6), (2, 3), (4, 5)]);
    case(&[(1, 2, 9), (1, 3, 8), (2, 3, 10), (1, 4, 5), (4, 5, 3), (1, 6, 4)], MaxWeight, &[(1, 6), (2, 3), (4, 5)]);
    case(&[(1, 2, 9), (1, 3, 8), (2, 3, 10), (1, 4, 5), (4, 5, 3), (3, 6, 4)], MaxWeight, &[(1, 2), (3, 6), (4, 5)]);
}

/// Create a nested S-blossom, use it for augmentation.
#[test]
fn mwmatching_test22_s_nest() {
    let e = [(1, 2, 9), (1, 3, 9), (2, 3, 10), (2, 4, 8), (3, 5, 8), (4, 5, 10), (5, 6, 6)];
    case(&e, MaxWeight, &[(1, 3), (2, 4), (5, 6)]);
}

/// Create an S-blossom, relabel as S, include it in a nested S-blossom.
#[test]
fn mwmatching_test23_s_relabel_nest() {
    let e = [(1, 2, 10), (1, 7, 10), (2, 3, 12), (3, 4, 20), (3, 5, 20), (4, 5, 25), (5, 6, 10), (6, 7, 10), (7, 8, 8)];
    case(&e, MaxWeight, &[(1, 2), (3, 4), (5, 6), (7, 8)]);
}

/// Create a nested S-blossom, augment, expand recursively.
#[test]
fn mwmatching_test24_s_nest_expand() {
    let e = [
        (1, 2, 8),
        (1, 3, 8),
        (2, 3, 10),
        (2, 4, 12),
        (3, 5, 12),
        (4, 5, 14),
        (4, 6, 12),
        (5, 7, 12),
        (6, 7, 14),
        (7, 8, 12),
    ];
    case(&e, MaxWeight, &[(1, 2), (3, 5), (4, 6), (7, 8)]);
}

/// Create an S-blossom, relabel as T, expand.
#[test]
fn mwmatching_test25_s_t_expand() {
    let e = [(1, 2, 23), (1, 5, 22), (1, 6, 15), (2, 3, 25), (3, 4, 22), (4, 5, 25), (4, 8, 14), (5, 7, 13)];
    case(&e, MaxWeight, &[(1, 6), (2, 3), (4, 8), (5, 7)]);
}

/// Create a nested S-blossom, relabel as T, expand.
#[test]
fn mwmatching_test26_s_nest_t_expand() {
    let e = [(1, 2, 19), (1, 3, 20), (1, 8, 8), (2, 3, 25), (2, 4, 18), (3, 5, 18), (4, 5, 13), (4, 7, 7), (5, 6, 7)];
    case(&e, MaxWeight, &[(1, 8), (2, 3), (4, 7), (5, 6)]);
}

/// Create a blossom, relabel as T in more than one way, expand, augment.
#[test]
fn mwmatching_test30_tnasty_expand() {
    let e = [
        (1, 2, 45),
        (1, 5, 45),
        (2, 3, 50),
        (3, 4, 45),
        (4, 5, 50),
        (1, 6, 30),
        (3, 9, 35),
        (4, 8, 35),
        (5, 7, 26),
        (9, 10, 5),
    ];
    case(&e, MaxWeight, &[(1, 6), (2, 3), (4, 8), (5, 7), (9, 10)]);
}

/// Same, with the other expansion order.
#[test]
fn mwmatching_test31_tnasty2_expand() {
    let e = [
        (1, 2, 45),
        (1, 5, 45),
        (2, 3, 50),
        (3, 4, 45),
        (4, 5, 50),
        (1, 6, 30),
        (3, 9, 35),
        (4, 8, 26),
        (5, 7, 40),
        (9, 10, 5),
    ];
    case(&e, MaxWeight, &[(1, 6), (2, 3), (4, 8), (5, 7), (9, 10)]);
}

/// Create a blossom, relabel as T, expand such that a new least-slack S-to-free edge is produced, augment.
#[test]
fn mwmatching_test32_t_expand_leastslack() {
    let e = [
        (1, 2, 45),
        (1, 5, 45),
        (2, 3, 50),
        (3, 4, 45),
        (4, 5, 50),
        (1, 6, 30),
        (3, 9, 35),
        (4, 8, 28),
        (5, 7, 26),
        (9, 10, 5),
    ];
    case(&e, MaxWeight, &[(1, 6), (2, 3), (4, 8), (5, 7), (9, 10)]);
}

/// Create a nested blossom, relabel as T in more than one way, expand the outer blossom such that the inner
/// blossom ends up on an augmenting path.
#[test]
fn mwmatching_test33_nest_tnasty_expand() {
    let e = [
        (1, 2, 45),
        (1, 7, 45),
        (2, 3, 50),
        (3, 4, 45),
        (4, 5, 95),
        (4, 6, 94),
        (5, 6, 94),
        (6, 7, 50),
        (1, 8, 30),
        (3, 11, 35),
        (5, 9, 36),
        (7, 10, 26),
        (11, 12, 5),
    ];
    case(&e, MaxWeight, &[(1, 8), (2, 3), (4, 6), (5, 9), (7, 10), (11, 12)]);
}

/// Create a nested S-blossom, relabel as S, expand recursively.
#[test]
fn mwmatching_test34_nest_relabel_expand() {
    let e = [
        (1, 2, 40),
        (1, 3, 40),
        (2, 3, 60),
        (2, 4, 55),
        (3, 5, 55),
        (4, 5, 50),
        (1, 8, 15),
        (5, 7, 30),
        (7, 6, 10),
        (8, 10, 10),
        (4, 9, 30),
    ];
    case(&e, MaxWeight, &[(1, 2), (3, 5), (4, 9), (6, 7), (8, 10)]);
}

/// An odd cycle (triangle) with a pendant edge: the blossom must be entered through the pendant's vertex.
/// Hand-made: maximum weight uses the pendant edge and one triangle edge (5 + 1), maximum cardinality too.
#[test]
fn odd_cycle_with_pendant_edge() {
    let e = [(0, 1, 5), (1, 2, 5), (0, 2, 5), (2, 3, 1)];
    case(&e, MaxWeight, &[(0, 1), (2, 3)]);
    // A 5-cycle with a pendant at vertex 4: the pendant completes a perfect matching only in max-card mode.
    let e = [(0, 1, 10), (1, 2, 9), (2, 3, 10), (3, 4, 9), (4, 0, 8), (4, 5, -3)];
    case(&e, MaxWeight, &[(0, 1), (2, 3)]);
    case(&e, MaxCard, &[(0, 1), (2, 3), (4, 5)]);
}

#[test]
fn empty_and_bad_input() {
    let m = solve_checked(3, &[], MaxWeight);
    assert_eq!((m.cardinality, m.weight), (0, 0));
    let m = solve_checked(0, &[], MaxCard);
    assert_eq!(m.cardinality, 0);
    assert!(WeightedGraph::new(2, &[(0, 0, 1)]).is_err());
    assert!(WeightedGraph::new(2, &[(0, 2, 1)]).is_err());
    assert!(WeightedGraph::new(2, &[(0, 1, i64::MAX)]).is_err());
}

/// The checker rejects a wrong dual and a suboptimal matching.
#[test]
fn checker_rejects_wrong_certificates() {
    let g = WeightedGraph::new(4, &[(0, 1, 5), (1, 2, 11), (2, 3, 5)]).unwrap();
    let good = max_weight_matching(&g, MaxWeight);
    let mut dual = good.clone();
    dual.vertex_dual[1] -= 1;
    assert!(verify_certificate(&g, &dual).is_err());
    let mut other = good;
    other.mate = vec![Some(1), Some(0), Some(3), Some(2)];
    other.mate_edge = vec![Some(0), Some(0), Some(2), Some(2)];
    other.weight = 10;
    other.cardinality = 2;
    assert!(verify_certificate(&g, &other).is_err());
}

/// Vertex-disjoint copies of a hard case, 200 vertices: the certificate and the per-copy optimum hold at size.
#[test]
fn many_copies_of_a_nested_case() {
    let base = [
        (1, 2, 45),
        (1, 7, 45),
        (2, 3, 50),
        (3, 4, 45),
        (4, 5, 95),
        (4, 6, 94),
        (5, 6, 94),
        (6, 7, 50),
        (1, 8, 30),
        (3, 11, 35),
        (5, 9, 36),
        (7, 10, 26),
        (11, 12, 5),
    ];
    let copies = 16;
    let edges: Vec<_> =
        (0..copies).flat_map(|c| base.iter().map(move |&(a, b, w)| (a + 13 * c, b + 13 * c, w))).collect();
    let m = solve_checked(13 * copies, &edges, MaxWeight);
    let one = solve_checked(13, &base, MaxWeight);
    assert_eq!(m.weight, one.weight * copies as i64);
}

/// Both objectives on a graph too large for brute force: each certificate holds, the maximum-cardinality
/// run matches the independent unweighted algorithm and weighs no more than the maximum-weight one.
fn certified_both_ways(n: usize, edges: &[(usize, usize, i64)]) -> (Matching, Matching) {
    let g = WeightedGraph::new(n, edges).unwrap();
    let m = max_weight_matching(&g, MaxWeight);
    assert_eq!(verify_certificate(&g, &m), Ok(()));
    let c = max_weight_matching(&g, MaxCard);
    assert_eq!(verify_certificate(&g, &c), Ok(()));
    assert_eq!(c.cardinality, max_cardinality(&g));
    assert!(c.weight <= m.weight);
    (m, c)
}

/// Random graphs far beyond brute force (up to 400 vertices, sparse to dense, few or many distinct weights):
/// the dual certificate proves optimality, and in maximum-cardinality mode the cardinality matches the
/// independent unweighted algorithm.
fn medium_graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, i64)>)> {
    (2usize..=400, 1usize..=8, prop_oneof![Just(3i64), Just(20), Just(1000)], any::<u64>()).prop_map(
        |(n, degree, wmax, seed)| {
            let mut next = common::xorshift(seed);
            let edges = (0..n * degree / 2)
                .filter_map(|_| {
                    let (a, b) = ((next() % n as u64) as usize, (next() % n as u64) as usize);
                    (a != b).then(|| (a, b, (next() % wmax as u64) as i64 - 1))
                })
                .collect();
            (n, edges)
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn medium_random_graphs_have_valid_certificates((n, edges) in medium_graph()) {
        certified_both_ways(n, &edges);
    }
}

/// The peer benchmark's sizes (10,000 vertices, 50,000 edges) with heavily tied weights, where the order of
/// events at equal times decides how large the trees grow: certificates for both objectives, all weights
/// equal (a maximum matching) and weights in {1, 2, 3}.
#[test]
fn large_tied_graphs_have_valid_certificates() {
    let n = 10_000;
    for wmax in [1u64, 3] {
        let mut next = common::xorshift(42 + wmax);
        let edges: Vec<_> = (0..50_000)
            .filter_map(|_| {
                let (a, b) = ((next() % n as u64) as usize, (next() % n as u64) as usize);
                (a != b).then(|| (a, b, (next() % wmax) as i64 + 1))
            })
            .collect();
        let (m, c) = certified_both_ways(n, &edges);
        if wmax == 1 {
            assert_eq!((m.cardinality as i64, c.weight), (m.weight, m.weight));
        }
    }
}
