//! Step 1 by the LP relaxation (paper Lemma 1; docs/tu-study.md): problem (5) solved with clarabel in two phases (maximum
//! cardinality, then minimum cost at that cardinality), after a tiny deterministic perturbation of the
//! costs that makes the optimum unique, so that the interior-point method returns a vertex, which total
//! unimodularity (Lemma 1) makes integral.

use crate::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch_solvers::assignment::SparseCosts;
use ridematch_solvers::lp::{assignment_model, solve_lp_clarabel_with, LpResult, LpStatus};

/// Seed of the perturbation: fixed, so every run breaks ties the same way.
const PERTURBATION_SEED: u64 = 0x5eed_1a55_16e0;

/// Tolerance for reading an LP value as 0 or 1.
pub const INTEGRALITY_TOL: f64 = 1e-4;

/// clarabel's gap and feasibility tolerance for both phases (its default is 1e-8). An interior point
/// at a duality gap `g` keeps a weight of about `g / δ` on a vertex whose (perturbed) cost is `δ` above
/// the optimum; the tie-break's `δ` can be as small as 1e-4 on a few hundred links, so the default left
/// a point 1.06e-4 off its vertex (instance 53 of `ridematch tu --count 100 --seed 3`).
pub const LP_TOLERANCE: f64 = 1e-11;

/// Problem (5) solved as two LP relaxations: phase 1 `max Σ x` (the cardinality), phase 2 `min Σ c x`
/// subject to `Σ x = k` at phase 1's optimum `k`, with or without the tie-breaking perturbation.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LexicographicLp {
    /// Phase 1's solution (its objective is `−Σ x`).
    pub phase1: LpResult,
    /// The cardinality `k`: phase 1's optimum, rounded (integral by total unimodularity).
    pub cardinality: usize,
    /// Phase 2's solution; `None` when phase 1 did not solve to optimality.
    pub phase2: Option<LpResult>,
    /// The `(row, column)` pair of each LP variable.
    pub pairs: Vec<(usize, usize)>,
}

/// Solves problem (5) by its two LP phases; `tie_break` perturbs phase 2's costs as [`solve`] describes.
/// The objectives in the result are those of the models solved (perturbed when `tie_break`).
///
/// # Errors
/// When clarabel cannot run on the model.
pub(crate) fn lexicographic_lp(costs: &SparseCosts, tie_break: bool) -> Result<LexicographicLp, Error> {
    let lp_err = |e: ridematch_solvers::SolverError| Error::solver("step1 = lp", e);
    let phase1_model = assignment_model(costs, None, true);
    let phase1 = solve_lp_clarabel_with(&phase1_model.model, None, Some(LP_TOLERANCE)).map_err(lp_err)?;
    let cardinality = (-phase1.objective).round().max(0.0) as usize;
    if phase1.status != LpStatus::Optimal {
        return Ok(LexicographicLp { phase1, cardinality, phase2: None, pairs: phase1_model.pairs });
    }
    let mut phase2 = assignment_model(costs, Some(cardinality), false);
    if tie_break {
        let kk = cardinality.max(1) as f64;
        let least = phase2.model.objective.iter().copied().fold(f64::INFINITY, f64::min);
        let mut rng = ChaCha8Rng::seed_from_u64(PERTURBATION_SEED);
        for c in phase2.model.objective.iter_mut() {
            *c += rng.gen_range(0.0..1.0) / (2.0 * kk) - least;
        }
    }
    let r2 = solve_lp_clarabel_with(&phase2.model, None, Some(LP_TOLERANCE)).map_err(lp_err)?;
    Ok(LexicographicLp { phase1, cardinality, phase2: Some(r2), pairs: phase2.pairs })
}

/// The pairs of an optimal assignment from the LP relaxation; `None` when the LP did not solve to
/// optimality or its answer is not integral within [`INTEGRALITY_TOL`].
///
/// The perturbation adds to each pair's cost a pseudo-random amount in `[0, 1/(2k))` (fixed seed), `k`
/// the optimal cardinality: over the `k` pairs of any assignment together less than 1/2, so an
/// integer-cost optimum stays optimal, and with distinct sums for distinct assignments (almost surely;
/// a plain ramp `i·ε` would tie `{1, 4}` with `{2, 3}`), so the optimum is unique and, the face
/// `Σ x = k` of a totally unimodular polytope being integral, a vertex. Costs are shifted by the least
/// cost first (harmless at fixed cardinality), so the perturbation stands out against the solver's
/// relative tolerance. clarabel failing to run on the model is `None` too, never an error.
///
/// # Errors
/// None today; the `Result` is kept for backends that can fail on their input.
pub fn solve(costs: &SparseCosts) -> Result<Option<Vec<(usize, usize)>>, Error> {
    // clarabel failing to run is a status like an LP that is not optimal: Step 1 falls back to the exact
    // solver and counts it.
    let Ok(lp) = lexicographic_lp(costs, true) else { return Ok(None) };
    let Some(r2) = lp.phase2.filter(|r| r.status == LpStatus::Optimal) else {
        return Ok(None);
    };
    if r2.x.iter().any(|&x| (x - x.round()).abs() > INTEGRALITY_TOL) {
        return Ok(None);
    }
    Ok(Some(lp.pairs.iter().zip(&r2.x).filter(|(_, &x)| x > 0.5).map(|(&p, _)| p).collect()))
}
