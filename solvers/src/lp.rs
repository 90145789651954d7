//! LP/ILP models: one backend-neutral [`LinearModel`], solved as an ILP through good_lp (backend by cargo
//! feature: `microlp`, the default, pure Rust; `highs`, which wins when both are enabled) or as an LP through
//! clarabel (interior point). Model builders for the assignment problem and for set packing.
//!
//! *Outcome is not failure*: optimal, time limit, infeasible and unbounded are [`IlpStatus`] / [`LpStatus`]
//! values in the result; `Err` means the backend could not run or the model is malformed.
//! "Exact" ([`IlpOptions::exact`]) forces a relative MIP gap of 0.

use crate::assignment::SparseCosts;
use crate::error::{Result, SolverError};
use crate::tu::IntMatrix;
use good_lp::solvers::{SolutionStatus, WithMipGap, WithTimeLimit};
use good_lp::{constraint, variable, Expression, ProblemVariables, ResolutionError, Solution, SolverModel};

#[cfg(not(any(feature = "microlp", feature = "highs")))]
compile_error!("ridematch-solvers needs an ILP backend: enable feature `microlp` (default) or `highs`");

/// Sense of a linear constraint `a·x (sense) rhs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `a·x ≤ rhs`
    Le,
    /// `a·x = rhs`
    Eq,
    /// `a·x ≥ rhs`
    Ge,
}

/// A decision variable: bounds (`None` = infinite) and integrality.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarSpec {
    /// Lower bound, if any.
    pub lower: Option<f64>,
    /// Upper bound, if any.
    pub upper: Option<f64>,
    /// Integer variable (ignored by the LP solver).
    pub integer: bool,
}

impl VarSpec {
    /// A binary variable (`0 ≤ x ≤ 1`, integer).
    pub fn binary() -> Self {
        Self { lower: Some(0.0), upper: Some(1.0), integer: true }
    }

    /// A continuous variable with `x ≥ 0`.
    pub fn non_negative() -> Self {
        Self { lower: Some(0.0), upper: None, integer: false }
    }

    /// A continuous variable with `lower ≤ x ≤ upper` (a time, load or position in a MILP). Bounds with
    /// `lower > upper` make the model infeasible; non-finite bounds are rejected when it is solved.
    pub fn continuous(lower: f64, upper: f64) -> Self {
        Self { lower: Some(lower), upper: Some(upper), integer: false }
    }
}

/// A linear constraint over variable indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// `(variable index, coefficient)` pairs.
    pub coeffs: Vec<(usize, f64)>,
    /// The sense.
    pub sense: Sense,
    /// The right-hand side.
    pub rhs: f64,
}

/// `minimise c·x` subject to rows and variable bounds. Built incrementally, validated when solved.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinearModel {
    /// The variables.
    pub vars: Vec<VarSpec>,
    /// Objective coefficients, one per variable.
    pub objective: Vec<f64>,
    /// The constraints.
    pub rows: Vec<Row>,
}

impl LinearModel {
    /// Adds a variable with objective coefficient `cost`; returns its index.
    pub fn add_var(&mut self, spec: VarSpec, cost: f64) -> usize {
        self.vars.push(spec);
        self.objective.push(cost);
        self.vars.len() - 1
    }

    /// Adds the constraint `Σ coeffs (sense) rhs`.
    pub fn add_row(&mut self, coeffs: Vec<(usize, f64)>, sense: Sense, rhs: f64) {
        self.rows.push(Row { coeffs, sense, rhs });
    }

    /// Objective value `c·x` of a point.
    pub fn objective_value(&self, x: &[f64]) -> f64 {
        self.objective.iter().zip(x).map(|(c, v)| c * v).sum()
    }

    /// The largest violation of a constraint or bound at `x` (0 when feasible). Complexity O(nnz).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for r in &self.rows {
            let lhs: f64 = r.coeffs.iter().map(|&(j, a)| a * x[j]).sum();
            let v = match r.sense {
                Sense::Le => lhs - r.rhs,
                Sense::Ge => r.rhs - lhs,
                Sense::Eq => (lhs - r.rhs).abs(),
            };
            worst = worst.max(v);
        }
        for (s, &v) in self.vars.iter().zip(x) {
            worst = worst.max(s.lower.map_or(0.0, |l| l - v)).max(s.upper.map_or(0.0, |u| v - u));
        }
        worst
    }

    /// The constraint matrix of the first `n_rows` rows as integers (for the total-unimodularity tools);
    /// `None` when `n_rows` exceeds the row count or a coefficient is not an integer. Complexity
    /// O(n_rows · vars) memory (dense).
    pub fn integer_matrix(&self, n_rows: usize) -> Option<IntMatrix> {
        let cols = self.vars.len();
        let mut data = vec![0i64; n_rows * cols];
        for (i, r) in self.rows.get(..n_rows)?.iter().enumerate() {
            for &(j, a) in &r.coeffs {
                let whole = a.round();
                if (a - whole).abs() > 0.0 || j >= cols {
                    return None;
                }
                data[i * cols + j] += whole as i64;
            }
        }
        Some(IntMatrix { rows: n_rows, cols, data })
    }

    fn validate(&self) -> Result<()> {
        if self.objective.len() != self.vars.len() {
            return Err(SolverError::InvalidModel("objective length differs from variable count".into()));
        }
        let finite = |x: f64| x.is_finite();
        if !self.objective.iter().all(|&c| finite(c)) {
            return Err(SolverError::InvalidModel("non-finite objective coefficient".into()));
        }
        for (i, s) in self.vars.iter().enumerate() {
            if s.lower.is_some_and(|l| !finite(l)) || s.upper.is_some_and(|u| !finite(u)) {
                return Err(SolverError::InvalidModel(format!("variable {i} has a non-finite bound")));
            }
        }
        for (k, r) in self.rows.iter().enumerate() {
            if !finite(r.rhs) || r.coeffs.iter().any(|&(j, a)| j >= self.vars.len() || !finite(a)) {
                return Err(SolverError::InvalidModel(format!("row {k} has a bad index or coefficient")));
            }
        }
        Ok(())
    }
}

/// Outcome of an ILP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IlpStatus {
    /// Proven optimal (with [`IlpOptions::exact`], to a relative gap of 0).
    Optimal,
    /// Feasible, stopped at the requested (non-zero) MIP gap.
    Feasible,
    /// The time limit was reached; `values` holds the best solution found, if any.
    TimeLimit,
    /// No feasible solution exists.
    Infeasible,
    /// The objective is unbounded below.
    Unbounded,
}

/// Options of an ILP solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlpOptions {
    /// Wall-clock limit in seconds (`None`: no limit).
    pub time_limit_seconds: Option<f64>,
    /// Force a relative MIP gap of 0 (proven optimum). Default `true`.
    pub exact: bool,
    /// Relative MIP gap when not exact (`None`: the backend's default).
    pub mip_gap: Option<f32>,
}

impl Default for IlpOptions {
    fn default() -> Self {
        Self { time_limit_seconds: None, exact: true, mip_gap: None }
    }
}

/// Result of an ILP solve.
#[derive(Debug, Clone, PartialEq)]
pub struct IlpResult {
    /// Why the solver stopped.
    pub status: IlpStatus,
    /// Variable values (empty when no solution is available).
    pub values: Vec<f64>,
    /// `c·x` of `values` (`None` when no solution is available).
    pub objective: Option<f64>,
    /// Name of the backend that ran ([`ilp_backend`]).
    pub backend: &'static str,
}

/// Name of the ILP backend selected by cargo features: `"highs"` when that feature is on, else `"microlp"`.
pub fn ilp_backend() -> &'static str {
    if cfg!(feature = "highs") {
        "highs"
    } else {
        "microlp"
    }
}

/// Solves `model` as an ILP (integer variables respected) with the feature-selected backend.
///
/// Complexity: that of branch and bound in the backend (exponential worst case); building is O(nnz).
///
/// # Errors
/// [`SolverError::InvalidModel`] for non-finite data or bad indices; [`SolverError::Backend`] when the
/// backend fails to run. Infeasible, unbounded and time-limited runs are statuses, not errors.
pub fn solve_ilp(model: &LinearModel, options: &IlpOptions) -> Result<IlpResult> {
    model.validate()?;
    if model.vars.is_empty() {
        // Backends disagree on empty models (HiGHS reports "ModelEmpty"): decide here.
        let feasible = model.max_violation(&[]) <= 0.0;
        let status = if feasible { IlpStatus::Optimal } else { IlpStatus::Infeasible };
        let objective = feasible.then_some(0.0);
        return Ok(IlpResult { status, values: Vec::new(), objective, backend: ilp_backend() });
    }
    let mut pv = ProblemVariables::new();
    let vars: Vec<good_lp::Variable> = model
        .vars
        .iter()
        .map(|s| {
            let mut d = variable();
            if let Some(l) = s.lower {
                d = d.min(l);
            }
            if let Some(u) = s.upper {
                d = d.max(u);
            }
            if s.integer {
                d = d.integer();
            }
            pv.add(d)
        })
        .collect();
    let objective: Expression = vars.iter().zip(&model.objective).map(|(&v, &c)| c * v).sum();
    let constraints: Vec<good_lp::Constraint> = model
        .rows
        .iter()
        .map(|r| {
            let lhs: Expression = r.coeffs.iter().map(|&(j, a)| a * vars[j]).sum();
            match r.sense {
                Sense::Le => constraint::leq(lhs, r.rhs),
                Sense::Eq => constraint::eq(lhs, r.rhs),
                Sense::Ge => constraint::geq(lhs, r.rhs),
            }
        })
        .collect();
    let problem = pv.minimise(objective);
    // No MIP start: through good_lp 1.15, HiGHS given a feasible start returned worse solutions marked
    // optimal (tests/alonso_mora.rs, trip_ilp_is_optimal, saved seed), so callers keep their own start
    // as a fallback and a bound instead.
    #[cfg(feature = "highs")]
    let solver = good_lp::solvers::highs::highs(problem).set_verbose(false);
    #[cfg(not(feature = "highs"))]
    let solver = good_lp::solvers::microlp::microlp(problem);
    let solver = constraints.into_iter().fold(solver, |s, c| s.with(c));
    run_backend(solver, model, &vars, options)
}

#[cfg(feature = "highs")]
trait Quiet {
    fn set_verbose(self, verbose: bool) -> Self;
}

#[cfg(feature = "highs")]
impl Quiet for good_lp::solvers::highs::HighsProblem {
    fn set_verbose(mut self, verbose: bool) -> Self {
        good_lp::solvers::highs::HighsProblem::set_verbose(&mut self, verbose);
        self
    }
}

fn run_backend<M>(solver: M, model: &LinearModel, vars: &[good_lp::Variable], options: &IlpOptions) -> Result<IlpResult>
where
    M: SolverModel<Error = ResolutionError> + WithTimeLimit + WithMipGap,
{
    let mut solver = solver;
    if let Some(t) = options.time_limit_seconds {
        solver = solver.with_time_limit(t);
    }
    let gap = if options.exact { Some(0.0) } else { options.mip_gap };
    if let Some(g) = gap {
        solver = solver.with_mip_gap(g).map_err(|e| SolverError::Backend(e.to_string()))?;
    }
    let backend = ilp_backend();
    let empty = |status| IlpResult { status, values: Vec::new(), objective: None, backend };
    match solver.solve() {
        Ok(sol) => {
            let values: Vec<f64> = vars.iter().map(|&v| sol.value(v)).collect();
            let status = match sol.status() {
                SolutionStatus::Optimal => IlpStatus::Optimal,
                SolutionStatus::TimeLimit => IlpStatus::TimeLimit,
                SolutionStatus::GapLimit => IlpStatus::Feasible,
            };
            let objective = Some(model.objective_value(&values));
            Ok(IlpResult { status, values, objective, backend })
        }
        Err(ResolutionError::Infeasible) => Ok(empty(IlpStatus::Infeasible)),
        Err(ResolutionError::Unbounded) => Ok(empty(IlpStatus::Unbounded)),
        // HiGHS says "NoSolutionFound", microlp "Time limit reached before finding a feasible solution".
        Err(ResolutionError::Other("NoSolutionFound" | "Time limit reached before finding a feasible solution"))
            if options.time_limit_seconds.is_some() =>
        {
            Ok(empty(IlpStatus::TimeLimit))
        }
        Err(e) => Err(SolverError::Backend(e.to_string())),
    }
}

/// Outcome of a clarabel LP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LpStatus {
    /// Solved to clarabel's tolerances (or "almost solved", to its reduced tolerances).
    Optimal,
    /// Primal infeasible.
    Infeasible,
    /// Dual infeasible: the objective is unbounded below.
    Unbounded,
    /// The time limit was reached.
    TimeLimit,
    /// The iteration limit was reached, or the method made no progress / hit a numerical error.
    NotConverged,
}

/// Result of a clarabel LP solve.
#[derive(Debug, Clone, PartialEq)]
pub struct LpResult {
    /// Why the solver stopped.
    pub status: LpStatus,
    /// Primal solution (meaningful when `status` is `Optimal`).
    pub x: Vec<f64>,
    /// `c·x`.
    pub objective: f64,
    /// One multiplier `y_i` per row of the model, in row order, signed so that the reduced costs
    /// `c_j − Σ_i y_i a_ij` of a model with only non-negative variables are ≥ 0 at the optimum (`y_i ≤ 0`
    /// for a `≤` row and `≥ 0` for a `≥` row of a minimisation). Meaningful when `status` is `Optimal`.
    pub duals: Vec<f64>,
}

/// Solves the LP relaxation of `model` (integrality ignored) with clarabel's interior-point method.
///
/// An interior-point method returns a point in the relative interior of the optimal face: with ties it can
/// be fractional although an integral optimum exists (perturb costs before integrality checks).
///
/// Complexity: O(iterations · factorisation of the KKT system); about 20–40 iterations in practice.
///
/// # Errors
/// [`SolverError::InvalidModel`] for non-finite data or bad indices; [`SolverError::Backend`] when clarabel
/// rejects the problem data.
pub fn solve_lp_clarabel(model: &LinearModel, time_limit_seconds: Option<f64>) -> Result<LpResult> {
    solve_lp_clarabel_with(model, time_limit_seconds, None)
}

/// As [`solve_lp_clarabel`], with clarabel's gap and feasibility tolerances (absolute and relative) set
/// to `tolerance` instead of its defaults (1e-8), and those it accepts as "almost solved" to
/// `max(tolerance, 1e-8)` instead of 5e-5: an interior point then lies closer to the vertices of the
/// optimal face, at the price of a few more iterations; a degenerate LP that cannot reach `tolerance`
/// still ends optimal at the default accuracy.
///
/// # Errors
/// As [`solve_lp_clarabel`].
pub fn solve_lp_clarabel_with(
    model: &LinearModel,
    time_limit_seconds: Option<f64>,
    tolerance: Option<f64>,
) -> Result<LpResult> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    model.validate()?;
    let n = model.vars.len();
    // Rows: equalities first (zero cone), then inequalities written as a·x ≤ b (non-negative cone).
    let (mut ii, mut jj, mut vv, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut push_row = |coeffs: &mut dyn Iterator<Item = (usize, f64)>, rhs: f64, b: &mut Vec<f64>| {
        let r = b.len();
        for (j, a) in coeffs {
            ii.push(r);
            jj.push(j);
            vv.push(a);
        }
        b.push(rhs);
    };
    // Where each model row went (its position among clarabel's rows) and its sign there.
    let mut placed = vec![(0usize, 1.0f64); model.rows.len()];
    for (i, r) in model.rows.iter().enumerate().filter(|(_, r)| r.sense == Sense::Eq) {
        placed[i] = (b.len(), 1.0);
        push_row(&mut r.coeffs.iter().copied(), r.rhs, &mut b);
    }
    let n_eq = b.len();
    for (i, r) in model.rows.iter().enumerate().filter(|(_, r)| r.sense != Sense::Eq) {
        let sign = if r.sense == Sense::Le { 1.0 } else { -1.0 };
        placed[i] = (b.len(), sign);
        push_row(&mut r.coeffs.iter().map(|&(j, a)| (j, sign * a)), sign * r.rhs, &mut b);
    }
    for (j, s) in model.vars.iter().enumerate() {
        if let Some(l) = s.lower {
            push_row(&mut std::iter::once((j, -1.0)), -l, &mut b);
        }
        if let Some(u) = s.upper {
            push_row(&mut std::iter::once((j, 1.0)), u, &mut b);
        }
    }
    let m = b.len();
    let a = CscMatrix::new_from_triplets(m, n, ii, jj, vv);
    let p = CscMatrix::<f64>::zeros((n, n));
    let mut cones = Vec::new();
    if n_eq > 0 {
        cones.push(SupportedConeT::ZeroConeT(n_eq));
    }
    if m > n_eq {
        cones.push(SupportedConeT::NonnegativeConeT(m - n_eq));
    }
    let mut settings = DefaultSettingsBuilder::default();
    settings.verbose(false);
    if let Some(t) = time_limit_seconds {
        settings.time_limit(t);
    }
    if let Some(tol) = tolerance {
        settings.tol_gap_abs(tol).tol_gap_rel(tol).tol_feas(tol);
        // "Almost solved" still means clarabel's default accuracy.
        let almost = tol.max(1e-8);
        settings.reduced_tol_gap_abs(almost).reduced_tol_gap_rel(almost).reduced_tol_feas(almost);
        settings.max_iter(400);
    }
    let settings = settings.build().map_err(|e| SolverError::Backend(e.to_string()))?;
    let mut solver = DefaultSolver::new(&p, &model.objective, &a, &b, &cones, settings)
        .map_err(|e| SolverError::Backend(format!("{e:?}")))?;
    solver.solve();
    let status = match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => LpStatus::Optimal,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => LpStatus::Infeasible,
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => LpStatus::Unbounded,
        SolverStatus::MaxTime => LpStatus::TimeLimit,
        _ => LpStatus::NotConverged,
    };
    let x = solver.solution.x.clone();
    let objective = model.objective_value(&x);
    // clarabel's Lagrangian is c·x + z·(A x − b) over its rows `A x + s = b`: y = −sign · z.
    let duals = placed.iter().map(|&(k, sign)| -sign * solver.solution.z[k]).collect();
    Ok(LpResult { status, x, objective, duals })
}

/// Variables of an [`assignment_model`]: variable `k` is the `k`-th allowed pair in row order.
#[derive(Debug, Clone, PartialEq)]
pub struct AssignmentModel {
    /// The model: `x_ij ∈ [0, 1]` (binary), each row and each column at most once.
    pub model: LinearModel,
    /// The `(row, column)` of each variable.
    pub pairs: Vec<(usize, usize)>,
}

/// Builds problem (5) over the allowed pairs: `min Σ c_ij x_ij`, `Σ_j x_ij ≤ 1`, `Σ_i x_ij ≤ 1`,
/// `x ∈ {0, 1}`; with `cardinality = Some(k)` also `Σ x = k` (phase 2 of the lexicographic objective);
/// with `maximise_cardinality` the objective is `max Σ x` instead (phase 1).
///
/// Rows of the model: the `n_rows` row constraints, then the `n_cols` column constraints, then the
/// cardinality row if any. Complexity O(E + n_rows + n_cols).
pub fn assignment_model(
    costs: &SparseCosts,
    cardinality: Option<usize>,
    maximise_cardinality: bool,
) -> AssignmentModel {
    let mut model = LinearModel::default();
    let mut pairs = Vec::with_capacity(costs.n_entries());
    let mut by_col: Vec<Vec<(usize, f64)>> = vec![Vec::new(); costs.n_cols()];
    for i in 0..costs.n_rows() {
        let mut row = Vec::new();
        for (j, c) in costs.row(i) {
            let k = model.add_var(VarSpec::binary(), if maximise_cardinality { -1.0 } else { c as f64 });
            pairs.push((i, j));
            row.push((k, 1.0));
            by_col[j].push((k, 1.0));
        }
        model.add_row(row, Sense::Le, 1.0);
    }
    for col in by_col {
        model.add_row(col, Sense::Le, 1.0);
    }
    if let Some(k) = cardinality {
        model.add_row((0..pairs.len()).map(|v| (v, 1.0)).collect(), Sense::Eq, k as f64);
    }
    AssignmentModel { model, pairs }
}

/// Lexicographic assignment (maximum cardinality, then minimum cost) by two exact ILP phases — an
/// independent cross-check of [`crate::assignment::solve_sparse`]. Returns the phase-2 result and the
/// cardinality (`None` if phase 1 did not end optimal, e.g. on a time limit).
///
/// # Errors
/// As [`solve_ilp`].
pub fn lexicographic_assignment_ilp(costs: &SparseCosts, options: &IlpOptions) -> Result<(IlpResult, Option<usize>)> {
    let phase1 = solve_ilp(&assignment_model(costs, None, true).model, options)?;
    if phase1.status != IlpStatus::Optimal {
        return Ok((phase1, None));
    }
    let k = (-phase1.objective.unwrap_or(0.0)).round() as usize;
    let phase2 = solve_ilp(&assignment_model(costs, Some(k), false).model, options)?;
    Ok((phase2, Some(k)))
}

/// A column of a set-packing model: the elements it covers, its cost and optional group.
#[derive(Debug, Clone, PartialEq)]
pub struct PackingColumn {
    /// Elements covered (indices `< n_elements`).
    pub elements: Vec<usize>,
    /// Cost (minimised).
    pub cost: f64,
    /// Group of the column (e.g. the vehicle), if any.
    pub group: Option<usize>,
}

/// Builds a set-packing ILP: binary `y_c` per column, `min Σ cost_c y_c`, every element covered at most once;
/// every group at most one column, or exactly one when `exactly_one_per_group` (a vehicle takes exactly one
/// trip, possibly the empty one).
///
/// Rows: the `n_elements` element rows, then one row per group `0..=max group`. Complexity O(Σ|elements|).
///
/// # Errors
/// [`SolverError::IndexOutOfRange`] for an element `≥ n_elements`; [`SolverError::InvalidModel`] when
/// `exactly_one_per_group` and some group in `0..=max group` has no column (the model would be infeasible
/// by construction, which is a modelling error).
pub fn set_packing_model(
    n_elements: usize,
    columns: &[PackingColumn],
    exactly_one_per_group: bool,
) -> Result<LinearModel> {
    let mut model = LinearModel::default();
    let mut element_rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n_elements];
    let n_groups = columns.iter().filter_map(|c| c.group).max().map_or(0, |g| g + 1);
    let mut group_rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n_groups];
    for c in columns {
        let k = model.add_var(VarSpec::binary(), c.cost);
        for &e in &c.elements {
            if e >= n_elements {
                return Err(SolverError::IndexOutOfRange { what: "element", index: e, bound: n_elements });
            }
            element_rows[e].push((k, 1.0));
        }
        if let Some(g) = c.group {
            group_rows[g].push((k, 1.0));
        }
    }
    for row in element_rows {
        model.add_row(row, Sense::Le, 1.0);
    }
    for (g, row) in group_rows.into_iter().enumerate() {
        if exactly_one_per_group && row.is_empty() {
            return Err(SolverError::InvalidModel(format!("group {g} has no column")));
        }
        model.add_row(row, if exactly_one_per_group { Sense::Eq } else { Sense::Le }, 1.0);
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fig. 4 on two requests and two vehicles with links r0v0, r0v1, r1v1: the rows of problem (5) are
    /// the bipartite incidence matrix; a fractional coefficient has no integer matrix.
    #[test]
    fn integer_matrix_of_the_assignment_rows() {
        let costs = SparseCosts::from_triples(2, 2, &[(0, 0, 5), (0, 1, 3), (1, 1, 4)]).unwrap();
        let m = assignment_model(&costs, Some(2), false).model;
        let a = m.integer_matrix(4).unwrap();
        let want = IntMatrix::from_rows(&[vec![1, 1, 0], vec![0, 0, 1], vec![1, 0, 0], vec![0, 1, 1]]).unwrap();
        assert_eq!(a, want);
        assert_eq!(m.integer_matrix(5).unwrap().data[12..], [1, 1, 1]);
        assert!(m.integer_matrix(6).is_none());
        let mut half = LinearModel::default();
        let x = half.add_var(VarSpec::non_negative(), 1.0);
        half.add_row(vec![(x, 0.5)], Sense::Le, 1.0);
        assert!(half.integer_matrix(1).is_none());
    }

    /// A small LP with all three row senses: its duals have the documented signs and values, price
    /// every variable non-negatively, and close the duality gap (`Σ y_i b_i` equals the optimum).
    #[test]
    fn clarabel_duals_certify_the_optimum() {
        // min 2a + 3b + c/2  s.t.  a + b = 2,  a ≤ 1.5,  b + c ≥ 1;  a, b, c ≥ 0.  The unique optimum
        // a = 1.5, b = c = 0.5 (4.75) has duals 2.5, −0.5, 0.5.
        let mut m = LinearModel::default();
        let (a, b, c) = (
            m.add_var(VarSpec::non_negative(), 2.0),
            m.add_var(VarSpec::non_negative(), 3.0),
            m.add_var(VarSpec::non_negative(), 0.5),
        );
        m.add_row(vec![(a, 1.0), (b, 1.0)], Sense::Eq, 2.0);
        m.add_row(vec![(a, 1.0)], Sense::Le, 1.5);
        m.add_row(vec![(b, 1.0), (c, 1.0)], Sense::Ge, 1.0);
        let lp = solve_lp_clarabel(&m, None).unwrap();
        assert_eq!(lp.status, LpStatus::Optimal);
        assert!((lp.objective - 4.75).abs() < 1e-6, "{}", lp.objective);
        let y = &lp.duals;
        for (got, want) in y.iter().zip([2.5, -0.5, 0.5]) {
            assert!((got - want).abs() < 1e-6, "{y:?}");
        }
        let bound: f64 = m.rows.iter().zip(y).map(|(r, yi)| r.rhs * yi).sum();
        assert!((bound - 4.75).abs() < 1e-5, "dual bound {bound}");
        for j in 0..3 {
            let column = |r: &Row| r.coeffs.iter().filter(|t| t.0 == j).map(|t| t.1).sum::<f64>();
            let rc = m.objective[j] - m.rows.iter().zip(y).map(|(r, yi)| yi * column(r)).sum::<f64>();
            assert!(rc >= -1e-6, "variable {j}: reduced cost {rc}");
        }
    }
}
