//! Formulation B of the exact batch problem: the compact three-index arc MILP, an independent
//! cross-check of the set-packing Formulation A in [`super::set_packing`].
//!
//! It shares no code path with Formulation A except the travel-time oracle: no trip enumeration, no
//! exhaustive routing. One binary `x^k_ij` per arc a vehicle may drive, one `z^k_r` per (vehicle, pool
//! request) pair, continuous service times `B`, loads `Q` and positions `U` per (vehicle, node), and an
//! end time `E_k` per vehicle, linked by tight Cordeau-style big-M constraints (1)–(10). The route
//! duration of vehicle `k` is `E_k − T0_k`, with `E_k ≥ T0_k` and `E_k ≥ B_i + η` for the last stop `i`
//! (the arc `(i, e_k)` is used); minimising it pushes the last service time to its earliest, which is the
//! schedule checker's. The lexicographic objective (most pool requests served, then least total drive
//! time or route duration) is solved in two exact phases (relative MIP gap 0), or in one with a safe
//! weight `M`. The routes are decoded from `x` and each is re-checked by the one schedule checker,
//! [`check_plan`], whose drive time and route duration must equal the MILP's.
//!
//! Assigned (committed) requests stay with their vehicle (`committed_reassignable = false`), as in
//! Formulation A. Practical only for tiny instances (≤ 3 vehicles, ≤ 6 requests), which is its purpose.

use super::{time_left, Cut, ExactConfig, ExactStatus, Limit, Objective, Solved, Stage};
use crate::matching::Phases;
use crate::model::{Instance, NodeId, RequestId, Seconds, Stop, StopKind, VehicleId};
use crate::routing::{check_plan, Holding};
use crate::Error;
use ridematch_solvers::lp::{solve_ilp, IlpOptions, IlpResult, IlpStatus, LinearModel, Sense, VarSpec};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How the lexicographic objective is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArcObjective {
    /// Two phases: phase 1 `max Σ z`, phase 2 `min` the functional subject to `Σ z = N*`.
    TwoPhase,
    /// One weighted solve `min functional − M Σ z`, with `M` one more than a bound on the functional's
    /// total (drive: `Σ_k (|N_k| + 1) · max_{Arcs_k} t_ij`; duration: `Σ_k (max_i b_i + η − T0_k)`), so
    /// that one more served request always wins.
    BigM,
}

/// Options of [`solve_arc`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcOptions {
    /// Wall-clock limit of the whole solve (`None`: none).
    pub time_limit_s: Option<f64>,
    /// Two phases or the safe big-M.
    pub objective: ArcObjective,
    /// The functional of the second criterion.
    pub functional: Objective,
    /// Do not solve models with more arc variables than this (a cut, not a guess).
    pub max_arcs: usize,
}

impl Default for ArcOptions {
    fn default() -> Self {
        ArcOptions {
            time_limit_s: None,
            objective: ArcObjective::TwoPhase,
            functional: Objective::Duration,
            max_arcs: 200_000,
        }
    }
}

/// What [`solve_arc`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcSolution {
    /// `Optimal` when the lexicographic optimum is proven; else a limit cut the solve (`cut`).
    pub status: ExactStatus,
    /// What cut the solve.
    pub cut: Option<Cut>,
    /// The proven maximum number of pool requests served, when phase 1 (or the big-M solve) ended optimal.
    pub served_optimum: Option<usize>,
    /// Pool requests served by `plans`.
    pub served: usize,
    /// Total drive time of `plans` (checked equal to the MILP's `Σ t x`).
    pub drive: Seconds,
    /// Total route duration of `plans` (checked equal to the MILP's `Σ (E_k − T0_k)`).
    pub duration: Seconds,
    /// One plan per vehicle, decoded from `x` and passed by [`check_plan`] (the current plans when
    /// `status` is `StatusQuo`).
    pub plans: Vec<Vec<Stop>>,
    /// Binary variables (`x` and `z`; 0 when the model was not built).
    pub binaries: usize,
    /// Constraints, before the phase-2 row.
    pub rows: usize,
}

/// Builds Formulation B for `inst` and solves it; the routes are decoded and re-checked. A limit is a
/// status: the best incumbent, or every vehicle's current plan when there is none.
///
/// Complexity: `O(|K| · N²)` variables and constraints for `N` request nodes per vehicle; solving is
/// branch and bound (exponential worst case).
///
/// # Errors
/// A vehicle that cannot serve its own commitments (impossible in a validated instance), or an internal
/// inconsistency (a decoded route that is not a path, or that the schedule checker rejects).
pub fn solve_arc(inst: &Instance, options: &ArcOptions) -> Result<ArcSolution, Error> {
    solve_timed(inst, options, &mut Phases::default())
}

/// The `--algo exact --set formulation=arc` matcher body: the solution and the model's size.
pub(crate) fn run(
    inst: &Instance,
    config: &ExactConfig,
    phases: &mut Phases,
) -> Result<(Solved, Option<(usize, usize)>), Error> {
    let options = ArcOptions {
        time_limit_s: config.time_limit_s,
        objective: ArcObjective::TwoPhase,
        functional: config.objective,
        max_arcs: config.max_arcs,
    };
    let sol = solve_timed(inst, &options, phases)?;
    let size = (sol.binaries > 0).then_some((sol.binaries, sol.rows));
    let solved = Solved { plans: sol.plans, status: sol.status, cut: sol.cut, served_optimum: sol.served_optimum };
    Ok((solved, size))
}

/// A check of the arc MILP's answer failed: a bug (exit code 4), not bad input.
fn arc_error(msg: impl Into<String>) -> Error {
    Error::internal("--algo exact --set formulation=arc", msg)
}

/// A request node of `N_k`: a stop, where it is, its window `[a_i, b_i]` (seconds after `now`) and load
/// change `q_i`.
#[derive(Clone, Copy, Debug)]
struct ArcNode {
    stop: Stop,
    loc: NodeId,
    a: i64,
    b: i64,
    q: i64,
}

/// Vehicle `k`'s part of the model. Node indices: `0` is `s_k`, `1..=n` are `N_k` (`nodes[i − 1]`),
/// `n + 1` is `e_k`.
struct Block {
    vehicle: VehicleId,
    nodes: Vec<ArcNode>,
    /// `x[i][j]`: the variable of arc `(i, j)` and its time `t_ij`, when the arc is in `Arcs_k`.
    x: Vec<Vec<Option<(usize, Seconds)>>>,
    /// `(pool position, z^k_r)` of every pool request `k` may serve.
    z: Vec<(usize, usize)>,
}

impl Block {
    fn end(&self) -> usize {
        self.nodes.len() + 1
    }

    /// The `x` variables of arcs leaving `i` (`out = true`) or entering it.
    fn incident(&self, i: usize, out: bool) -> Vec<(usize, f64)> {
        (0..=self.end())
            .filter_map(|j| if out { self.x[i][j] } else { self.x[j][i] })
            .map(|(var, _)| (var, 1.0))
            .collect()
    }
}

/// The model without its objective, and what the objectives and the decoder need.
struct Built {
    model: LinearModel,
    blocks: Vec<Block>,
    /// Every `z` variable.
    served: Vec<usize>,
    /// `t_ij` of every `x` variable.
    drive: Vec<(usize, f64)>,
    /// Every `E_k` and its vehicle's `T0_k` (relative to `now`).
    ends: Vec<(usize, i64)>,
    /// The safe weight `M` for drive time and for route duration.
    big_m_drive: f64,
    big_m_duration: f64,
}

/// One ILP solve within the time left before `deadline`.
fn solve_phase(
    m: &LinearModel,
    deadline: Option<Instant>,
    stage: Stage,
    phases: &mut Phases,
) -> Result<Result<IlpResult, Cut>, Error> {
    let left = match time_left(deadline, stage) {
        Ok(left) => left,
        Err(cut) => return Ok(Err(cut)),
    };
    let opts = IlpOptions { time_limit_seconds: left, exact: true, mip_gap: None };
    match phases.solution(|| solve_ilp(m, &opts)) {
        Ok(r) if r.status == IlpStatus::Infeasible => {
            Err(arc_error("infeasible: some vehicle cannot serve its onboard and assigned requests"))
        }
        Ok(r) if r.status == IlpStatus::Unbounded => Err(arc_error("internal error: the arc MILP is unbounded")),
        Ok(r) => Ok(Ok(r)),
        Err(e) => Ok(Err(Cut { limit: Limit::BackendError, stage, message: Some(e.to_string()) })),
    }
}

fn solve_timed(inst: &Instance, options: &ArcOptions, phases: &mut Phases) -> Result<ArcSolution, Error> {
    let deadline = options.time_limit_s.map(|t| Instant::now() + Duration::from_secs_f64(t));
    let status_quo = |cut: Cut, binaries: usize, rows: usize| ArcSolution {
        status: ExactStatus::StatusQuo,
        cut: Some(cut),
        served_optimum: None,
        served: 0,
        drive: inst.vehicles().iter().map(|v| plan_costs(inst, v.id, &v.plan).map_or(0, |c| c.0)).sum(),
        duration: inst.vehicles().iter().map(|v| plan_costs(inst, v.id, &v.plan).map_or(0, |c| c.1)).sum(),
        plans: inst.vehicles().iter().map(|v| v.plan.clone()).collect(),
        binaries,
        rows,
    };
    let Some(built) = phases.cost(|| build(inst, options.max_arcs))? else {
        return Ok(status_quo(Cut::new(Limit::MaxArcs, Stage::Enumeration), 0, 0));
    };
    let rows = built.model.rows.len();
    let binaries = built.model.vars.iter().filter(|s| s.integer).count();
    let n_vars = built.model.vars.len();
    let with_objective = |terms: &mut dyn Iterator<Item = (usize, f64)>| {
        let mut m = built.model.clone();
        m.objective = vec![0.0; n_vars];
        for (var, c) in terms {
            m.objective[var] += c;
        }
        m
    };
    let functional: Vec<(usize, f64)> = match options.functional {
        Objective::Drive => built.drive.clone(),
        Objective::Duration => built.ends.iter().map(|&(v, _)| (v, 1.0)).collect(),
    };
    let served_row: Vec<(usize, f64)> = built.served.iter().map(|&v| (v, 1.0)).collect();
    let complete = |r: &IlpResult| r.values.len() == n_vars;
    let (status, cut, values, served_optimum) = match options.objective {
        ArcObjective::TwoPhase => {
            let m1 = with_objective(&mut served_row.iter().map(|&(v, _)| (v, -1.0)));
            let r1 = match solve_phase(&m1, deadline, Stage::ServedPhase, phases)? {
                Ok(r) if complete(&r) => r,
                Ok(_) => return Ok(status_quo(Cut::new(Limit::TimeLimit, Stage::ServedPhase), binaries, rows)),
                Err(cut) => return Ok(status_quo(cut, binaries, rows)),
            };
            if r1.status == IlpStatus::Optimal {
                let n_star = (-r1.objective.unwrap_or(0.0)).round().max(0.0) as usize;
                let mut m2 = with_objective(&mut functional.iter().copied());
                m2.add_row(served_row, Sense::Eq, n_star as f64);
                // Phase 1's point is feasible for phase 2: it is the incumbent if phase 2 finds none.
                match solve_phase(&m2, deadline, Stage::CostPhase, phases)? {
                    Ok(r) if r.status == IlpStatus::Optimal => (ExactStatus::Optimal, None, r.values, Some(n_star)),
                    Ok(r) => {
                        let values = if complete(&r) { r.values } else { r1.values };
                        (
                            ExactStatus::Feasible,
                            Some(Cut::new(Limit::TimeLimit, Stage::CostPhase)),
                            values,
                            Some(n_star),
                        )
                    }
                    Err(cut) => (ExactStatus::Feasible, Some(cut), r1.values, Some(n_star)),
                }
            } else {
                (ExactStatus::Feasible, Some(Cut::new(Limit::TimeLimit, Stage::ServedPhase)), r1.values, None)
            }
        }
        ArcObjective::BigM => {
            let big_m = match options.functional {
                Objective::Drive => built.big_m_drive,
                Objective::Duration => built.big_m_duration,
            };
            let mut terms = functional.iter().copied().chain(built.served.iter().map(|&v| (v, -big_m)));
            match solve_phase(&with_objective(&mut terms), deadline, Stage::ServedPhase, phases)? {
                Ok(r) if complete(&r) => {
                    let n = built.served.iter().map(|&v| r.values[v]).sum::<f64>().round().max(0.0) as usize;
                    if r.status == IlpStatus::Optimal {
                        (ExactStatus::Optimal, None, r.values, Some(n))
                    } else {
                        (ExactStatus::Feasible, Some(Cut::new(Limit::TimeLimit, Stage::ServedPhase)), r.values, None)
                    }
                }
                Ok(_) => return Ok(status_quo(Cut::new(Limit::TimeLimit, Stage::ServedPhase), binaries, rows)),
                Err(cut) => return Ok(status_quo(cut, binaries, rows)),
            }
        }
    };
    let (plans, arc_drive) = decode(&built.blocks, &values)?;
    let (mut drive, mut duration) = (0, 0);
    for (block, plan) in built.blocks.iter().zip(&plans) {
        let (d, u) = plan_costs(inst, block.vehicle, plan).map_err(|v| {
            arc_error(format!("internal error: {} decodes to an infeasible route ({v})", block.vehicle))
        })?;
        drive += d;
        duration += u;
    }
    if drive != arc_drive {
        return Err(arc_error(format!("internal error: the arcs drive {arc_drive} s, the checker {drive} s")));
    }
    if options.functional == Objective::Duration && status == ExactStatus::Optimal {
        // Only at the optimum is each E_k pushed down to its route's end.
        let milp: f64 = built.ends.iter().map(|&(v, t0)| values[v] - t0 as f64).sum();
        if (milp - duration as f64).abs() > 1e-3 {
            return Err(arc_error(format!(
                "internal error: the MILP's durations sum to {milp} s, the checker's {duration} s"
            )));
        }
    }
    let served =
        plans.iter().flatten().filter(|s| s.kind == StopKind::Pickup && inst.holder(s.request).is_none()).count();
    let z_served = built.served.iter().filter(|&&v| values[v] > 0.5).count();
    if served != z_served {
        return Err(arc_error(format!("internal error: z serves {z_served} requests, the routes {served}")));
    }
    Ok(ArcSolution { status, cut, served_optimum, served, drive, duration, plans, binaries, rows })
}

/// `(drive time, route duration)` of `plan` by the schedule checker, or its first violation.
fn plan_costs(inst: &Instance, v: VehicleId, plan: &[Stop]) -> Result<(Seconds, Seconds), String> {
    check_plan(inst, v, plan, Holding::Own)
        .map(|s| (s.drive_time, s.route_duration))
        .map_err(|v| v.first().map(ToString::to_string).unwrap_or_default())
}

/// Follows `x` from `s_k` to `e_k` for each vehicle: the plans and their total `Σ t_ij x_ij`.
fn decode(blocks: &[Block], values: &[f64]) -> Result<(Vec<Vec<Stop>>, Seconds), Error> {
    let mut plans = Vec::with_capacity(blocks.len());
    let mut drive = 0;
    for block in blocks {
        let (mut at, mut plan) = (0, Vec::new());
        loop {
            let next = (1..=block.end()).find_map(|j| match block.x[at][j] {
                Some((var, t)) if values[var] > 0.5 => Some((j, t)),
                _ => None,
            });
            let Some((j, t)) = next else {
                return Err(arc_error(format!("internal error: the route of {} stops at node {at}", block.vehicle)));
            };
            drive += t;
            if j == block.end() {
                break;
            }
            if plan.len() == block.nodes.len() {
                return Err(arc_error(format!("internal error: the route of {} loops", block.vehicle)));
            }
            plan.push(block.nodes[j - 1].stop);
            at = j;
        }
        plans.push(plan);
    }
    Ok((plans, drive))
}

/// Formulation B without its objective (`None` when it has more than `max_arcs` arcs). Times are
/// shifted by `now` to keep the coefficients small.
fn build(inst: &Instance, max_arcs: usize) -> Result<Option<Built>, Error> {
    let tt = inst.oracle();
    let now = inst.now();
    let eta = inst.dwell();
    let tri = tt.triangle_inequality();
    let mut model = LinearModel::default();
    let pool_pos: BTreeMap<RequestId, usize> = inst.pool().iter().enumerate().map(|(i, &r)| (r, i)).collect();
    let mut by_request: Vec<Vec<(usize, f64)>> = vec![Vec::new(); inst.pool().len()];
    let (mut blocks, mut served, mut drive) = (Vec::new(), Vec::new(), Vec::new());
    let mut n_arcs = 0usize;
    let (mut big_m_drive, mut big_m_duration) = (1.0, 1.0);
    let mut ends = Vec::new();
    for veh in inst.vehicles() {
        let t0 = veh.anchor_time - now;
        let cap = i64::from(veh.capacity);
        let pax = |r: RequestId| i64::from(inst.request(r).pax);
        // Windows [a_i, b_i] of §3.3 ("Node data"), tightened per vehicle as is standard for dial-a-ride
        // (Cordeau 2006): no stop before T0_k; with the triangle inequality also no pickup before
        // T0_k + tt(s_k, o), no drop-off before its pickup's a + η + tt(o, d), and no pickup after
        // L − η − tt(o, d). Without the inequality a stop can be reached faster via a zone than by the
        // shortest through-path, so only the first rule is valid.
        let reach = |n: NodeId| if tri { tt.tt(veh.anchor, n) } else { Some(0) };
        let pair = |r: RequestId| -> Option<(ArcNode, ArcNode)> {
            let q = inst.request(r);
            let (e, l, big_l) = (q.earliest_departure - now, q.latest_departure - now, q.latest_arrival - now);
            let direct = if tri { inst.ride_time(r) } else { 0 };
            let a = (t0 + reach(q.origin)?).max(e);
            let b = l.min(big_l - eta - direct);
            let p = ArcNode { stop: Stop::pickup(r), loc: q.origin, a, b, q: pax(r) };
            let d = ArcNode { stop: Stop::dropoff(r), loc: q.destination, a: a + eta + direct, b: big_l, q: -pax(r) };
            Some((p, d))
        };
        let onboard_drop = |r: RequestId| -> Option<ArcNode> {
            let q = inst.request(r);
            let a = t0 + reach(q.destination)?;
            Some(ArcNode { stop: Stop::dropoff(r), loc: q.destination, a, b: q.latest_arrival - now, q: -pax(r) })
        };
        let infeasible_own = |r: RequestId| {
            arc_error(format!(
                "{} cannot serve its own {r} (reach, window or capacity): infeasible commitments (§3.1)",
                veh.id
            ))
        };
        // N_k: own onboard drop-offs D_o, own committed P_a and D_a, then the pool requests' P_r and D_r.
        let mut nodes: Vec<ArcNode> = Vec::new();
        for &o in &veh.onboard {
            nodes.push(onboard_drop(o).ok_or_else(|| infeasible_own(o))?);
        }
        for &a in &veh.assigned {
            let (p, d) = pair(a).ok_or_else(|| infeasible_own(a))?;
            nodes.extend([p, d]);
        }
        let n_own = nodes.len();
        if let Some(bad) = nodes.iter().find(|n| n.a > n.b || n.q > cap) {
            return Err(infeasible_own(bad.stop.request));
        }
        // A pool request the vehicle cannot reach in its window, or whose party exceeds the capacity,
        // gets no nodes for it (its variable bounds would be empty): z^k_r = 0 implicitly.
        let mut z = Vec::new();
        for &r in inst.pool() {
            let Some((p, d)) = pair(r) else { continue };
            if p.a <= p.b && d.a <= d.b && p.q <= cap {
                nodes.extend([p, d]);
                let var = model.add_var(VarSpec::binary(), 0.0);
                z.push((pool_pos[&r], var));
                by_request[pool_pos[&r]].push((var, 1.0));
                served.push(var);
            }
        }
        let n = nodes.len();
        let end = n + 1;
        let node = |i: usize| &nodes[i - 1];
        // The partner of each pickup node (its drop-off follows it in `nodes`).
        let is_pickup = |i: usize| node(i).stop.kind == StopKind::Pickup;

        // Arcs_k (§3.3 "Arcs") with the optional pruning of §3.3 and the standard dial-a-ride
        // eliminations (Cordeau 2006), each implied by the constraints below, so the optimum is unchanged:
        // - no arc between nodes with no path, no (D_x, P_x), no (s_k, D_x) and no (P_x, e_k) when P_x ∈ N_k
        //   (precedence (8));
        // - no (i, j) with a_i + η + t_ij > b_j, no (s_k, j) with T0_k + t_sj > b_j (windows, (6)–(7));
        // - with the triangle inequality, no (P_x, j) after which D_x cannot be reached in time, and no
        //   (i, D_x) that cannot follow P_x in time.
        let has_pickup = |i: usize| i > veh.onboard.len() && !is_pickup(i);
        let leg = |from: &ArcNode, to: &ArcNode| tt.tt(from.loc, to.loc);
        let arrive = |from: &ArcNode, t: Seconds, to: &ArcNode| (from.a + eta + t).max(to.a);
        let feasible_arc = |i: usize, j: usize, t: Seconds| -> bool {
            let (ni, nj) = (node(i), node(j));
            if (has_pickup(i) && j + 1 == i) || ni.a + eta + t > nj.b {
                return false;
            }
            if tri && is_pickup(i) && j != i + 1 {
                let dx = node(i + 1);
                let late = leg(nj, dx).is_none_or(|u| arrive(ni, t, nj) + eta + u > dx.b);
                if late {
                    return false;
                }
            }
            if tri && has_pickup(j) && i + 1 != j {
                let px = node(j - 1);
                let late = leg(px, ni).is_none_or(|u| arrive(px, u, ni) + eta + t > nj.b);
                if late {
                    return false;
                }
            }
            true
        };
        let mut x: Vec<Vec<Option<(usize, Seconds)>>> = vec![vec![None; end + 1]; end + 1];
        let mut add_arc = |model: &mut LinearModel, i: usize, j: usize, t: Seconds| {
            let var = model.add_var(VarSpec::binary(), 0.0);
            drive.push((var, t as f64));
            x[i][j] = Some((var, t));
        };
        let mut max_t: Seconds = 0;
        add_arc(&mut model, 0, end, 0);
        for j in 1..=n {
            if let Some(t) = tt.tt(veh.anchor, node(j).loc) {
                if !has_pickup(j) && t0 + t <= node(j).b {
                    add_arc(&mut model, 0, j, t);
                    max_t = max_t.max(t);
                }
            }
            if !is_pickup(j) {
                add_arc(&mut model, j, end, 0);
            }
        }
        for i in 1..=n {
            for j in (1..=n).filter(|&j| j != i) {
                if let Some(t) = leg(node(i), node(j)).filter(|&t| feasible_arc(i, j, t)) {
                    add_arc(&mut model, i, j, t);
                    max_t = max_t.max(t);
                }
            }
        }
        n_arcs += x.iter().flatten().flatten().count();
        if n_arcs > max_arcs {
            return Ok(None);
        }
        big_m_drive += ((n + 1) as f64) * max_t as f64;

        // Variables B^k_i ∈ [a_i, b_i], Q^k_i ∈ [max(0, q_i), min(C_k, C_k + q_i)], U^k_i ∈ [1, |N_k|].
        let b_var: Vec<usize> =
            nodes.iter().map(|nd| model.add_var(VarSpec::continuous(nd.a as f64, nd.b as f64), 0.0)).collect();
        let q_var: Vec<usize> = nodes
            .iter()
            .map(|nd| model.add_var(VarSpec::continuous(nd.q.max(0) as f64, cap.min(cap + nd.q) as f64), 0.0))
            .collect();
        let u_var: Vec<usize> = nodes.iter().map(|_| model.add_var(VarSpec::continuous(1.0, n as f64), 0.0)).collect();
        let (bv, qv, uv) = (|i: usize| b_var[i - 1], |i: usize| q_var[i - 1], |i: usize| u_var[i - 1]);
        // E_k ∈ [T0_k, max(T0_k, max_i b_i + η)]: the end of the route (departure from its last stop).
        let e_max = nodes.iter().map(|nd| nd.b + eta).max().unwrap_or(t0).max(t0);
        let e_var = model.add_var(VarSpec::continuous(t0 as f64, e_max as f64), 0.0);
        ends.push((e_var, t0));
        big_m_duration += (e_max - t0) as f64;
        let block = Block { vehicle: veh.id, nodes: nodes.clone(), x, z };
        // E_k ≥ B_i + η − M_i (1 − x_{i e_k}), M_i = max(0, b_i + η − T0_k): the end follows the last stop.
        for i in 1..=n {
            if let Some((x_ie, _)) = block.x[i][end] {
                let m = (node(i).b + eta - t0).max(0) as f64;
                model.add_row(vec![(e_var, 1.0), (bv(i), -1.0), (x_ie, -m)], Sense::Ge, eta as f64 - m);
            }
        }
        // The visit indicator w_i of node i: 1 for own nodes, z^k_r for pool request r.
        let served_by = |i: usize| -> Option<usize> { (i > n_own).then(|| block.z[(i - n_own - 1) / 2].1) };
        let len = n as f64;
        let l0: i64 = veh.onboard.iter().map(|&o| pax(o)).sum();

        for i in 1..=n {
            let out = block.incident(i, true);
            match served_by(i) {
                // (2) Σ_j x_{P_r j} = z^k_r and Σ_j x_{D_r j} = z^k_r: visit both nodes iff k serves r.
                Some(z) => {
                    let mut row = out.clone();
                    row.push((z, -1.0));
                    model.add_row(row, Sense::Eq, 0.0);
                }
                // (3) Σ_j x_ij = 1 for k's own committed and onboard nodes.
                None => model.add_row(out.clone(), Sense::Eq, 1.0),
            }
            // (4) flow conservation: in = out.
            let mut row = block.incident(i, false);
            row.extend(out.iter().map(|&(v, c)| (v, -c)));
            model.add_row(row, Sense::Eq, 0.0);
        }
        // (5) one path s_k → e_k.
        model.add_row(block.incident(0, true), Sense::Eq, 1.0);
        model.add_row(block.incident(end, false), Sense::Eq, 1.0);

        for j in 1..=n {
            let nj = node(j);
            if let Some((x_sj, t)) = block.x[0][j] {
                // (6) B_j ≥ T0_k + t_sj − M_sj (1 − x_sj), M_sj = max(0, T0_k + t_sj − a_j).
                let m = (t0 + t - nj.a).max(0) as f64;
                model.add_row(vec![(bv(j), 1.0), (x_sj, -m)], Sense::Ge, (t0 + t) as f64 - m);
                // (9), start: Q_j ≥ L0_k + q_j − (C_k + |q_j| + L0_k)(1 − x_sj).
                let m = (cap + nj.q.abs() + l0) as f64;
                model.add_row(vec![(qv(j), 1.0), (x_sj, -m)], Sense::Ge, (l0 + nj.q) as f64 - m);
            }
        }
        for i in 1..=n {
            for j in 1..=n {
                let Some((x_ij, t)) = block.x[i][j] else { continue };
                let (ni, nj) = (node(i), node(j));
                // (7) B_j ≥ B_i + η + t_ij − M_ij (1 − x_ij), M_ij = max(0, b_i + η + t_ij − a_j).
                let m = (ni.b + eta + t - nj.a).max(0) as f64;
                model.add_row(vec![(bv(j), 1.0), (bv(i), -1.0), (x_ij, -m)], Sense::Ge, (eta + t) as f64 - m);
                // (9) Q_j ≥ Q_i + q_j − (2 C_k + 2)(1 − x_ij).
                let m = (2 * cap + 2) as f64;
                model.add_row(vec![(qv(j), 1.0), (qv(i), -1.0), (x_ij, -m)], Sense::Ge, nj.q as f64 - m);
                // (10) MTZ order: U_j ≥ U_i + 1 − |N_k| (1 − x_ij), subtours out even with zero times.
                model.add_row(vec![(uv(j), 1.0), (uv(i), -1.0), (x_ij, -len)], Sense::Ge, 1.0 - len);
                // x_ij + x_ji ≤ 1: 2-cycles, implied by (10), stated for a tighter LP relaxation.
                if let Some((x_ji, _)) = block.x[j][i].filter(|_| i < j) {
                    model.add_row(vec![(x_ij, 1.0), (x_ji, 1.0)], Sense::Le, 1.0);
                }
            }
        }
        // (8) precedence for every pickup node P_x (its drop-off D_x is the next node), with
        // w = z^k_x for a pool request and w = 1 for a committed one.
        for p in (1..=n).filter(|&i| is_pickup(i)) {
            let d = p + 1;
            let r = node(p).stop.request;
            // The time part needs the triangle inequality (a zone may make P → z → D faster than
            // tt(o, d)); without it, only B_D ≥ B_P + η, which (7) implies along the path, is kept.
            let direct = if tri { inst.ride_time(r) } else { 0 };
            let m = (node(p).b + eta + direct - node(d).a).max(0) as f64;
            let (time_rhs, order_rhs) = ((eta + direct) as f64, 1.0);
            match served_by(p) {
                Some(w) => {
                    // time: B_D ≥ B_P + η + tt(o, d) − M_x (1 − w); order: U_D ≥ U_P + 1 − |N_k| (1 − w).
                    model.add_row(vec![(bv(d), 1.0), (bv(p), -1.0), (w, -m)], Sense::Ge, time_rhs - m);
                    model.add_row(vec![(uv(d), 1.0), (uv(p), -1.0), (w, -len)], Sense::Ge, order_rhs - len);
                }
                None => {
                    model.add_row(vec![(bv(d), 1.0), (bv(p), -1.0)], Sense::Ge, time_rhs);
                    model.add_row(vec![(uv(d), 1.0), (uv(p), -1.0)], Sense::Ge, order_rhs);
                }
            }
        }
        blocks.push(block);
    }
    // (1) Σ_k z^k_r ≤ 1: each pool request on at most one vehicle.
    for row in by_request.into_iter().filter(|r| r.len() > 1) {
        model.add_row(row, Sense::Le, 1.0);
    }
    Ok(Some(Built { model, blocks, served, drive, ends, big_m_drive, big_m_duration }))
}
