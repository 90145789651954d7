//! Assignment: brute force on small rectangular sparse instances (proptest), `pathfinding::kuhn_munkres` on
//! square dense ones, hand-made cases, and the certificate checker rejecting wrong certificates.

mod common;

use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;
use proptest::prelude::*;
use ridematch_solvers::assignment::{solve_dense, solve_sparse, verify_certificate, Assignment, SparseCosts};

/// Lexicographic optimum (max cardinality, then min cost) by enumerating every matching.
fn brute_force(n_rows: usize, n_cols: usize, triples: &[(usize, usize, i64)]) -> (usize, i64) {
    let c = SparseCosts::from_triples(n_rows, n_cols, triples).unwrap();
    fn rec(c: &SparseCosts, i: usize, used: &mut Vec<bool>, card: usize, cost: i64, best: &mut (usize, i64)) {
        if i == c.n_rows() {
            if card > best.0 || (card == best.0 && cost < best.1) {
                *best = (card, cost);
            }
            return;
        }
        rec(c, i + 1, used, card, cost, best);
        let row: Vec<(usize, i64)> = c.row(i).collect();
        for (j, w) in row {
            if !used[j] {
                used[j] = true;
                rec(c, i + 1, used, card + 1, cost + w, best);
                used[j] = false;
            }
        }
    }
    let mut best = (0, 0);
    rec(&c, 0, &mut vec![false; n_cols], 0, 0, &mut best);
    best
}

fn sparse_instance() -> impl Strategy<Value = (usize, usize, Vec<(usize, usize, i64)>)> {
    (1usize..=6, 1usize..=6).prop_flat_map(|(r, c)| {
        let entries = proptest::collection::vec((0..r, 0..c, -20i64..40), 0..=(r * c + 2));
        (Just(r), Just(c), entries)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Brute force on every kind of small rectangular sparse instance, including deficient ones where the
    /// row-by-row order alone would be wrong.
    #[test]
    fn sparse_matches_brute_force((r, c, triples) in sparse_instance()) {
        let costs = SparseCosts::from_triples(r, c, &triples).unwrap();
        let a = solve_sparse(&costs);
        prop_assert_eq!(verify_certificate(&costs, &a), Ok(()));
        prop_assert_eq!((a.cardinality, a.total_cost), brute_force(r, c, &triples));
    }

    /// `pathfinding::kuhn_munkres_min` on square dense matrices, through both entry points.
    #[test]
    fn dense_matches_kuhn_munkres(n in 1usize..=12, seed in proptest::collection::vec(-1000i64..1000, 144)) {
        let costs: Vec<i64> = seed[..n * n].to_vec();
        let a = solve_dense(n, n, &costs).unwrap();
        let (expected, _) = kuhn_munkres_min(&Matrix::from_vec(n, n, costs.clone()).unwrap());
        prop_assert_eq!(a.total_cost, expected);
        prop_assert_eq!(a.cardinality, n);
        let sparse = SparseCosts::from_dense(n, n, &costs).unwrap();
        prop_assert_eq!(verify_certificate(&sparse, &a), Ok(()));
        let b = solve_sparse(&sparse);
        prop_assert_eq!(b.total_cost, expected);
    }

    /// Larger square matrices with few distinct costs (many ties, long Jonker–Volgenant searches).
    #[test]
    fn dense_ties_match_kuhn_munkres(n in 1usize..=60, range in 1i64..8, seed in any::<u64>()) {
        let mut next = common::xorshift(seed);
        let costs: Vec<i64> = (0..n * n).map(|_| (next() % range as u64) as i64).collect();
        let a = solve_dense(n, n, &costs).unwrap();
        let (expected, _) = kuhn_munkres_min(&Matrix::from_vec(n, n, costs.clone()).unwrap());
        prop_assert_eq!(a.total_cost, expected);
        let sparse = SparseCosts::from_dense(n, n, &costs).unwrap();
        prop_assert_eq!(verify_certificate(&sparse, &a), Ok(()));
    }

    /// Larger sparse instances, square and rectangular, with narrow or wide cost ranges: the certificate
    /// proves the result lexicographically optimal.
    #[test]
    fn sparse_larger_certificates(r in 1usize..=150, c in 1usize..=150, deg in 1usize..=8, wide in any::<bool>(),
                                  seed in any::<u64>()) {
        let mut next = common::xorshift(seed);
        let range = if wide { 1u64 << 40 } else { 10 };
        let triples: Vec<_> = (0..r * deg)
            .map(|_| ((next() % r as u64) as usize, (next() % c as u64) as usize, (next() % range) as i64 - 3))
            .collect();
        let sparse = SparseCosts::from_triples(r, c, &triples).unwrap();
        let a = solve_sparse(&sparse);
        prop_assert_eq!(verify_certificate(&sparse, &a), Ok(()));
    }

    /// Rectangular dense (both orientations) against the sparse solver and brute force.
    #[test]
    fn dense_rectangular((r, c) in (1usize..=6, 1usize..=6), seed in proptest::collection::vec(0i64..50, 36)) {
        let costs: Vec<i64> = seed[..r * c].to_vec();
        let a = solve_dense(r, c, &costs).unwrap();
        let triples: Vec<_> = (0..r).flat_map(|i| (0..c).map(move |j| (i, j))).map(|(i, j)| (i, j, costs[i * c + j])).collect();
        prop_assert_eq!((a.cardinality, a.total_cost), brute_force(r, c, &triples));
        let sparse = SparseCosts::from_dense(r, c, &costs).unwrap();
        prop_assert_eq!(verify_certificate(&sparse, &a), Ok(()));
    }
}

/// The case that defeats plain row-by-row augmentation: `A–X` 10, `B–X` 1 (module docs).
#[test]
fn row_order_does_not_decide_which_row_is_matched() {
    let c = SparseCosts::from_triples(2, 1, &[(0, 0, 10), (1, 0, 1)]).unwrap();
    let a = solve_sparse(&c);
    assert_eq!((a.cardinality, a.total_cost), (1, 1));
    // Same with a second, well-connected column that forces cardinality 2.
    let c = SparseCosts::from_triples(3, 2, &[(0, 0, 10), (1, 0, 1), (2, 0, 0), (2, 1, 100)]).unwrap();
    let a = solve_sparse(&c);
    assert_eq!((a.cardinality, a.total_cost), (2, 101));
}

/// Maximum cardinality beats cost: the cheap pair (0,0) would block two expensive pairs.
#[test]
fn cardinality_first() {
    let c = SparseCosts::from_triples(2, 2, &[(0, 0, 0), (0, 1, 100), (1, 0, 100)]).unwrap();
    let a = solve_sparse(&c);
    assert_eq!((a.cardinality, a.total_cost), (2, 200));
    assert_eq!(a.pairs(), vec![(0, 1), (1, 0)]);
}

#[test]
fn empty_and_isolated() {
    let c = SparseCosts::from_triples(3, 4, &[]).unwrap();
    let a = solve_sparse(&c);
    assert_eq!((a.cardinality, a.total_cost), (0, 0));
    assert_eq!(verify_certificate(&c, &a), Ok(()));
    let a = solve_dense(0, 0, &[]).unwrap();
    assert_eq!(a.cardinality, 0);
}

#[test]
fn bad_input_is_an_error() {
    assert!(SparseCosts::from_triples(2, 2, &[(2, 0, 1)]).is_err());
    assert!(SparseCosts::from_triples(2, 2, &[(0, 5, 1)]).is_err());
    assert!(SparseCosts::from_triples(2, 2, &[(0, 0, i64::MAX)]).is_err());
    assert!(solve_dense(2, 2, &[1, 2, 3]).is_err());
}

/// Parallel entries keep the cheapest.
#[test]
fn parallel_entries() {
    let c = SparseCosts::from_triples(1, 1, &[(0, 0, 5), (0, 0, 3), (0, 0, 9)]).unwrap();
    assert_eq!(c.n_entries(), 1);
    assert_eq!(solve_sparse(&c).total_cost, 3);
}

/// The checker is independent: it rejects a suboptimal matching, a non-maximum one and wrong duals.
#[test]
fn checker_rejects_wrong_certificates() {
    let c = SparseCosts::from_triples(2, 2, &[(0, 0, 1), (0, 1, 2), (1, 0, 2), (1, 1, 5)]).unwrap();
    let good = solve_sparse(&c);
    assert_eq!(good.total_cost, 4);
    assert_eq!(verify_certificate(&c, &good), Ok(()));
    let mut worse: Assignment = good.clone();
    worse.row_to_col = vec![Some(0), Some(1)];
    worse.col_to_row = vec![Some(0), Some(1)];
    worse.total_cost = 6;
    assert!(verify_certificate(&c, &worse).is_err());
    let mut smaller = good.clone();
    smaller.row_to_col = vec![Some(0), None];
    smaller.col_to_row = vec![Some(0), None];
    smaller.cardinality = 1;
    smaller.total_cost = 1;
    smaller.row_potential = vec![1, 1];
    smaller.col_potential = vec![0, 0];
    assert!(verify_certificate(&c, &smaller).is_err());
    let mut duals = good;
    duals.col_potential[0] += 1;
    assert!(verify_certificate(&c, &duals).is_err());
}
