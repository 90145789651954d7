//! LP/ILP and TU tools. The same tests run with every backend: `cargo test -p ridematch-solvers` (microlp)
//! and `cargo test -p ridematch-solvers --features highs`.

mod common;

use proptest::prelude::*;
use ridematch_solvers::assignment::{solve_sparse, SparseCosts};
use ridematch_solvers::lp::{
    assignment_model, ilp_backend, lexicographic_assignment_ilp, set_packing_model, solve_ilp, solve_lp_clarabel,
    IlpOptions, IlpStatus, LinearModel, LpStatus, PackingColumn, Sense, VarSpec,
};
use ridematch_solvers::tu::{
    assignment_matrix, check_lemma1, determinant, integrality, total_unimodularity, IntMatrix, RowKind, TuCheck,
};

const TOL: f64 = 1e-6;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn sparse_instance() -> impl Strategy<Value = (usize, usize, Vec<(usize, usize, i64)>)> {
    (1usize..=4, 1usize..=4)
        .prop_flat_map(|(r, c)| (Just(r), Just(c), proptest::collection::vec((0..r, 0..c, 0i64..30), 0..=(r * c))))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    /// Two exact ILP phases agree with the combinatorial assignment solver (max cardinality, then min cost).
    #[test]
    fn ilp_assignment_equals_combinatorial((r, c, t) in sparse_instance()) {
        let costs = SparseCosts::from_triples(r, c, &t).unwrap();
        let a = solve_sparse(&costs);
        let (res, k) = lexicographic_assignment_ilp(&costs, &IlpOptions::default()).unwrap();
        prop_assert_eq!(res.status, IlpStatus::Optimal);
        prop_assert_eq!(k, Some(a.cardinality));
        prop_assert!(close(res.objective.unwrap(), a.total_cost as f64, TOL));
    }

    /// Lemma 1: the LP relaxation with the cardinality row, solved by clarabel, has the combinatorial
    /// optimum, and — after a tiny deterministic perturbation that breaks ties — an integral solution.
    #[test]
    fn lp_relaxation_is_integral_after_perturbation((r, c, t) in sparse_instance()) {
        let costs = SparseCosts::from_triples(r, c, &t).unwrap();
        let a = solve_sparse(&costs);
        let mut m = assignment_model(&costs, Some(a.cardinality), false);
        for s in &mut m.model.vars { s.integer = false; }
        let lp = solve_lp_clarabel(&m.model, None).unwrap();
        prop_assert_eq!(lp.status, LpStatus::Optimal);
        prop_assert!(close(lp.objective, a.total_cost as f64, 1e-5));
        // Distinct pseudo-random perturbations in [0, 1e-3): two assignments tie again only if two subset
        // sums of 53-bit random numbers coincide (a periodic ramp left ties, and clarabel then returns
        // the centre of the optimal face).
        let base = m.model.objective.clone();
        let mut next = common::xorshift(0x9e37_79b9_7f4a_7c15);
        for cost in m.model.objective.iter_mut() { *cost += 1e-3 * (next() >> 11) as f64 / (1u64 << 53) as f64; }
        let lp = solve_lp_clarabel(&m.model, None).unwrap();
        prop_assert_eq!(lp.status, LpStatus::Optimal);
        // Integral up to the interior-point method's accuracy (a near-tie left by the perturbation slows
        // its convergence to about 1e-4; the centre of a tied face would sit at 1/2), and the rounded
        // point is an optimal assignment: the perturbation sums to less than 1, so it breaks only ties.
        prop_assert!(integrality(&lp.x, 1e-2).integral, "fractional: {:?}", lp.x);
        let rounded: f64 = base.iter().zip(&lp.x).map(|(&c, &x)| c * x.round()).sum();
        prop_assert!(close(rounded, a.total_cost as f64, 1e-9), "rounded cost {rounded} vs {}", a.total_cost);
    }

    /// Lemma 1 as a property: every assignment constraint matrix has the structure and is TU.
    #[test]
    fn assignment_matrices_are_tu((r, c, t) in sparse_instance()) {
        let costs = SparseCosts::from_triples(r, c, &t).unwrap();
        let (m, kinds) = assignment_matrix(&costs);
        prop_assert!(check_lemma1(&m, &kinds).unwrap().is_empty());
        if m.cols <= 8 {
            prop_assert_eq!(total_unimodularity(&m).unwrap(), TuCheck::TotallyUnimodular);
        }
    }

    /// Bareiss determinant against Laplace expansion on small integer matrices.
    #[test]
    fn bareiss_equals_laplace(k in 1usize..=5, entries in proptest::collection::vec(-3i64..=3, 25)) {
        fn laplace(k: usize, a: &[i64]) -> i128 {
            if k == 1 { return a[0] as i128; }
            (0..k).map(|c| {
                let minor: Vec<i64> = (1..k).flat_map(|i| (0..k).filter(move |&j| j != c).map(move |j| (i, j))).map(|(i, j)| a[i * k + j]).collect();
                let s = if c % 2 == 0 { 1 } else { -1 };
                s * a[c] as i128 * laplace(k - 1, &minor)
            }).sum()
        }
        let a = &entries[..k * k];
        prop_assert_eq!(determinant(k, a), laplace(k, a));
    }
}

/// The odd cycle of Step 2 (a triangle's edge–vertex incidence matrix) is not TU: det = 2.
#[test]
fn odd_cycle_is_not_tu() {
    let m = IntMatrix::from_rows(&[vec![1, 1, 0], vec![0, 1, 1], vec![1, 0, 1]]).unwrap();
    match total_unimodularity(&m).unwrap() {
        TuCheck::Counterexample { det, .. } => assert_eq!(det.abs(), 2),
        TuCheck::TotallyUnimodular => panic!("a triangle is not TU"),
    }
    // A trip column covering two requests breaks the Lemma-1 structure.
    let m = IntMatrix::from_rows(&[vec![1, 0], vec![1, 1], vec![1, 1]]).unwrap();
    let v = check_lemma1(&m, &[RowKind::Request, RowKind::Request, RowKind::Vehicle]).unwrap();
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].column, 0);
    assert!(total_unimodularity(&IntMatrix { rows: 13, cols: 1, data: vec![0; 13] }).is_err());
}

/// The LP relaxation of the triangle matching problem is fractional (x = 1/2 each, value 1.5 > 1).
#[test]
fn triangle_matching_lp_is_fractional() {
    let mut m = LinearModel::default();
    let x: Vec<usize> =
        (0..3).map(|_| m.add_var(VarSpec { lower: Some(0.0), upper: Some(1.0), integer: true }, -1.0)).collect();
    for (a, b) in [(0, 1), (1, 2), (0, 2)] {
        m.add_row(vec![(x[a], 1.0), (x[b], 1.0)], Sense::Le, 1.0);
    }
    let lp = solve_lp_clarabel(&m, None).unwrap();
    assert_eq!(lp.status, LpStatus::Optimal);
    assert!(close(lp.objective, -1.5, 1e-6));
    assert!(!integrality(&lp.x, 1e-4).integral);
    let ilp = solve_ilp(&m, &IlpOptions::default()).unwrap();
    assert_eq!(ilp.status, IlpStatus::Optimal);
    assert!(close(ilp.objective.unwrap(), -1.0, TOL));
}

#[test]
fn statuses_are_data() {
    // Infeasible: x ≥ 2 and x ≤ 1.
    let mut m = LinearModel::default();
    let x = m.add_var(VarSpec::non_negative(), 1.0);
    m.add_row(vec![(x, 1.0)], Sense::Ge, 2.0);
    m.add_row(vec![(x, 1.0)], Sense::Le, 1.0);
    assert_eq!(solve_ilp(&m, &IlpOptions::default()).unwrap().status, IlpStatus::Infeasible);
    assert_eq!(solve_lp_clarabel(&m, None).unwrap().status, LpStatus::Infeasible);
    // Unbounded: min −x, x ≥ 0.
    let mut m = LinearModel::default();
    m.add_var(VarSpec::non_negative(), -1.0);
    let status = solve_ilp(&m, &IlpOptions::default()).unwrap().status;
    assert!(matches!(status, IlpStatus::Unbounded | IlpStatus::Infeasible), "{status:?}");
    assert_eq!(solve_lp_clarabel(&m, None).unwrap().status, LpStatus::Unbounded);
    // Malformed data is an error, not a status.
    let mut m = LinearModel::default();
    m.add_var(VarSpec::non_negative(), f64::NAN);
    assert!(solve_ilp(&m, &IlpOptions::default()).is_err());
    assert!(solve_lp_clarabel(&m, None).is_err());
}

/// A general LP with equalities, inequalities and bounds: min x + 2y, x + y = 3, x − y ≤ 1, 0 ≤ x ≤ 1.5.
/// Optimum x = 1.5, y = 1.5, value 4.5 (vertex of x + y = 3 and x ≤ 1.5).
#[test]
fn general_lp_by_clarabel_and_backend() {
    let mut m = LinearModel::default();
    let x = m.add_var(VarSpec { lower: Some(0.0), upper: Some(1.5), integer: false }, 1.0);
    let y = m.add_var(VarSpec::non_negative(), 2.0);
    m.add_row(vec![(x, 1.0), (y, 1.0)], Sense::Eq, 3.0);
    m.add_row(vec![(x, 1.0), (y, -1.0)], Sense::Le, 1.0);
    let lp = solve_lp_clarabel(&m, Some(10.0)).unwrap();
    assert_eq!(lp.status, LpStatus::Optimal);
    assert!(close(lp.objective, 4.5, 1e-6) && close(lp.x[0], 1.5, 1e-5));
    assert!(m.max_violation(&lp.x) < 1e-6);
    let ilp = solve_ilp(&m, &IlpOptions::default()).unwrap();
    assert!(close(ilp.objective.unwrap(), 4.5, TOL), "{} {:?}", ilp_backend(), ilp);
}

/// A mixed-integer model with a bounded continuous variable (as the arc MILP's times): binary `x`,
/// `t ∈ [0.5, u]`, `t ≥ 2.5 x`, minimise `−x + 0.2 t`. With `u = 4`: `x = 1`, `t = 2.5` (not an integer), value
/// −0.5. With `u = 2`, `x = 1` is infeasible: `x = 0`, `t = 0.5`, value 0.1.
#[test]
fn bounded_continuous_in_an_ilp() {
    for (u, x_opt, t_opt, value) in [(4.0, 1.0, 2.5, -0.5), (2.0, 0.0, 0.5, 0.1)] {
        let mut m = LinearModel::default();
        let x = m.add_var(VarSpec::binary(), -1.0);
        let t = m.add_var(VarSpec::continuous(0.5, u), 0.2);
        m.add_row(vec![(t, 1.0), (x, -2.5)], Sense::Ge, 0.0);
        let r = solve_ilp(&m, &IlpOptions::default()).unwrap();
        assert_eq!(r.status, IlpStatus::Optimal);
        assert!(close(r.objective.unwrap(), value, TOL), "u = {u}: {r:?}");
        assert!(close(r.values[x], x_opt, TOL) && close(r.values[t], t_opt, TOL), "u = {u}: {r:?}");
    }
}

/// Set packing with groups: two vehicles (groups), three requests; exactly one column per vehicle (the empty
/// trip allowed). Hand-computed unique optimum: vehicle 0 takes {0, 1} (−8), vehicle 1 takes {2} (−3): −11;
/// the runner-up {0} + {1, 2} costs −10.
#[test]
fn set_packing_with_groups() {
    let col = |elements: Vec<usize>, cost: f64, group| PackingColumn { elements, cost, group: Some(group) };
    let columns = vec![
        col(vec![], 0.0, 0),
        col(vec![0], -5.0, 0),
        col(vec![0, 1], -8.0, 0),
        col(vec![], 0.0, 1),
        col(vec![1], -4.0, 1),
        col(vec![2], -3.0, 1),
        col(vec![1, 2], -5.0, 1),
    ];
    let m = set_packing_model(3, &columns, true).unwrap();
    let r = solve_ilp(&m, &IlpOptions { time_limit_seconds: Some(30.0), ..IlpOptions::default() }).unwrap();
    assert_eq!(r.status, IlpStatus::Optimal);
    assert!(close(r.objective.unwrap(), -11.0, TOL));
    let chosen: Vec<usize> = r.values.iter().enumerate().filter(|(_, &v)| v > 0.5).map(|(k, _)| k).collect();
    assert_eq!(chosen, vec![2, 5]);
    assert!(m.max_violation(&r.values) < 1e-6);
    // Without "exactly one", the empty columns are not needed; the optimum is the same.
    let m = set_packing_model(3, &columns, false).unwrap();
    assert!(close(solve_ilp(&m, &IlpOptions::default()).unwrap().objective.unwrap(), -11.0, TOL));
    // Bad input.
    assert!(set_packing_model(2, &columns, true).is_err());
    assert!(set_packing_model(3, &[col(vec![0], 1.0, 1)], true).is_err());
}

#[test]
fn integrality_tolerance() {
    let r = integrality(&[1.0, 2.0000001, -0.0], 1e-6);
    assert!(r.integral);
    let r = integrality(&[1.0, 0.5], 1e-6);
    assert!(!r.integral && r.worst == Some(1) && close(r.max_deviation, 0.5, 1e-12));
}
