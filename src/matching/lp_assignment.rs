//! Step 1 by the LP relaxation (SPEC §5): problem (5) solved with clarabel in two phases (maximum
//! cardinality, then minimum cost at that cardinality), after a tiny deterministic perturbation of the
//! costs that makes the optimum unique, so that the interior-point method returns a vertex, which total
//! unimodularity (Lemma 1) makes integral.

use crate::Error;
use ridematch_solvers::assignment::SparseCosts;
use ridematch_solvers::lp::{assignment_model, solve_lp_clarabel, LpStatus};

/// Tolerance for reading an LP value as 0 or 1.
pub const INTEGRALITY_TOL: f64 = 1e-4;

/// The pairs of an optimal assignment from the LP relaxation; `None` when the LP did not solve to
/// optimality or its answer is not integral within [`INTEGRALITY_TOL`].
///
/// The perturbation adds `(k + 1) / (2 (E + 1)²)` to the cost of the `k`-th pair: together less than
/// 1/2, so an integer-cost optimum stays optimal, and distinct for every pair, so ties are broken the
/// same way every run.
///
/// # Errors
/// When clarabel cannot run on the model.
pub fn solve(costs: &SparseCosts) -> Result<Option<Vec<(usize, usize)>>, Error> {
    let lp_err = |e: ridematch_solvers::SolverError| Error::invalid("step1 = lp", e.to_string());
    let phase1 = assignment_model(costs, None, true);
    let r1 = solve_lp_clarabel(&phase1.model, None).map_err(lp_err)?;
    if r1.status != LpStatus::Optimal {
        return Ok(None);
    }
    let k = (-r1.objective).round() as usize;
    let mut phase2 = assignment_model(costs, Some(k), false);
    let e = phase2.pairs.len() as f64;
    for (idx, c) in phase2.model.objective.iter_mut().enumerate() {
        *c += (idx as f64 + 1.0) / (2.0 * (e + 1.0) * (e + 1.0));
    }
    let r2 = solve_lp_clarabel(&phase2.model, None).map_err(lp_err)?;
    if r2.status != LpStatus::Optimal {
        return Ok(None);
    }
    if r2.x.iter().any(|&x| (x - x.round()).abs() > INTEGRALITY_TOL) {
        return Ok(None);
    }
    Ok(Some(phase2.pairs.iter().zip(&r2.x).filter(|(_, &x)| x > 0.5).map(|(&p, _)| p).collect()))
}
