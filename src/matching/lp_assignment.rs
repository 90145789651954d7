//! Step 1 by the LP relaxation (SPEC §5): problem (5) solved with clarabel in two phases (maximum
//! cardinality, then minimum cost at that cardinality), after a tiny deterministic perturbation of the
//! costs that makes the optimum unique, so that the interior-point method returns a vertex, which total
//! unimodularity (Lemma 1) makes integral.

use crate::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch_solvers::assignment::SparseCosts;
use ridematch_solvers::lp::{assignment_model, solve_lp_clarabel, LpStatus};

/// Seed of the perturbation: fixed, so every run breaks ties the same way.
const PERTURBATION_SEED: u64 = 0x5eed_1a55_16e0;

/// Tolerance for reading an LP value as 0 or 1.
pub const INTEGRALITY_TOL: f64 = 1e-4;

/// The pairs of an optimal assignment from the LP relaxation; `None` when the LP did not solve to
/// optimality or its answer is not integral within [`INTEGRALITY_TOL`].
///
/// The perturbation adds to each pair's cost a pseudo-random amount in `[0, 1/(2k))` (fixed seed), `k`
/// the optimal cardinality: over the `k` pairs of any assignment together less than 1/2, so an
/// integer-cost optimum stays optimal, and with distinct sums for distinct assignments (almost surely;
/// a plain ramp `i·ε` would tie `{1, 4}` with `{2, 3}`), so the optimum is unique and, the face
/// `Σ x = k` of a totally unimodular polytope being integral, a vertex. Costs are shifted by the least
/// cost first (harmless at fixed cardinality), so the perturbation stands out against the solver's
/// relative tolerance.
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
    let kk = k.max(1) as f64;
    let least = phase2.model.objective.iter().copied().fold(f64::INFINITY, f64::min);
    let mut rng = ChaCha8Rng::seed_from_u64(PERTURBATION_SEED);
    for c in phase2.model.objective.iter_mut() {
        *c += rng.gen_range(0.0..1.0) / (2.0 * kk) - least;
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
