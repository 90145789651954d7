//! The independent solution checker behind `ridematch check` and every `solve`.

use crate::model::{
    Instance, RequestId, Solution, SolutionStop, SolutionVehicle, Stop, Timing, VehicleId, SOLUTION_FORMAT,
    SOLUTION_VERSION,
};
use crate::routing::schedule::{check_plan, Holding, Violation};
use std::collections::BTreeMap;
use std::fmt;

/// One thing wrong with a solution.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Problem {
    /// A plan breaks a constraint.
    Plan(Violation),
    /// Anything else: duplicates, totals, reported times, the header.
    Solution(String),
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Plan(v) => v.fmt(f),
            Problem::Solution(s) => f.write_str(s),
        }
    }
}

/// The checker's findings: the recomputed totals and every problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckReport {
    /// Pool requests served according to the plans.
    pub served: Vec<RequestId>,
    /// Σ route durations recomputed from the plans.
    pub total_route_duration_s: i64,
    /// Every problem; empty when the solution holds.
    pub problems: Vec<Problem>,
}

impl CheckReport {
    /// Whether every check passed.
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Re-verifies `sol` against `inst` from scratch under the holding rule `holding`: every plan is
/// feasible (through the one schedule checker), reported nodes and times are those the schedule gives,
/// no request is served twice, every onboard and assigned passenger is served, and the reported `served`,
/// `unserved`, `served_count` and `total_route_duration_s` equal the recomputed ones.
///
/// The rule is the verifier's, never the file's: the solution's own `assigned_reassignable` flag is only
/// compared with it, and a mismatch is a problem. Every index the solution holds (vehicle and request
/// ids) is checked against `inst` before use, so a solution of another instance gives problems, not a
/// panic.
pub fn check_solution(inst: &Instance, sol: &Solution, holding: Holding) -> CheckReport {
    let mut problems = Vec::new();
    let mut say = |s: String| problems.push(Problem::Solution(s));
    if sol.format != SOLUTION_FORMAT {
        say(format!("format: expected '{SOLUTION_FORMAT}', found '{}'", crate::error::clip(&sol.format)));
    }
    if sol.version != SOLUTION_VERSION {
        say(format!("version: this build reads version {SOLUTION_VERSION}, found {}", sol.version));
    }
    let reassignable = holding == Holding::Reassignable;
    if sol.assigned_reassignable != reassignable {
        say(format!(
            "assigned_reassignable: the solution says {} but it is checked under the {} rule{}",
            sol.assigned_reassignable,
            holding_name(holding),
            if reassignable { "" } else { " (check with --reassignable to verify a reassigning matcher)" }
        ));
    }
    let n_veh = inst.vehicles().len();
    let mut plan_of: Vec<Option<&SolutionVehicle>> = vec![None; n_veh];
    for (i, sv) in sol.vehicles.iter().enumerate() {
        match plan_of.get_mut(sv.id.index()) {
            None => say(format!("vehicles[{i}]: unknown {}", sv.id)),
            Some(Some(_)) => say(format!("vehicles[{i}]: {} is listed twice", sv.id)),
            Some(slot) => *slot = Some(sv),
        }
    }
    let mut served_by: BTreeMap<RequestId, VehicleId> = BTreeMap::new();
    let mut total = 0i64;
    let mut plan_problems = Vec::new();
    for v in inst.vehicles() {
        let listed = plan_of[v.id.index()].map_or(&[][..], |sv| &sv.stops[..]);
        let stops: Vec<Stop> = listed.iter().map(|s| Stop { request: s.request, kind: s.kind }).collect();
        match check_plan(inst, v.id, &stops, holding) {
            Err(violations) => plan_problems.extend(violations.into_iter().map(Problem::Plan)),
            Ok(schedule) => {
                total += schedule.route_duration;
                for (k, (s, &t)) in listed.iter().zip(&schedule.times).enumerate() {
                    let node = inst.stop_node(Stop { request: s.request, kind: s.kind });
                    if s.node != node {
                        say(format!(
                            "{}, stop {k}: reported node {} but {} is at node {}",
                            v.id, s.node.0, s.request, node.0
                        ));
                    }
                    if s.time != t {
                        say(format!("{}, stop {k}: reported time {} but the schedule gives {t}", v.id, s.time));
                    }
                }
            }
        }
        for s in listed {
            // An unknown request is a plan violation already (reported by `check_plan`).
            if s.request.index() >= inst.requests().len() {
                continue;
            }
            if s.kind == crate::model::StopKind::Dropoff
                && !(inst.is_onboard(s.request) && inst.holder(s.request) == Some(v.id))
            {
                continue;
            }
            if let Some(other) = served_by.insert(s.request, v.id) {
                if other != v.id {
                    say(format!("{} is served twice: by {other} and by {}", s.request, v.id));
                }
            }
        }
    }
    if holding == Holding::Reassignable {
        for v in inst.vehicles() {
            for &r in &v.assigned {
                if !served_by.contains_key(&r) {
                    say(format!("{r}, assigned to {}, is served by no vehicle", v.id));
                }
            }
        }
    }
    let served: Vec<RequestId> = inst.pool().iter().copied().filter(|r| served_by.contains_key(r)).collect();
    let unserved: Vec<RequestId> = inst.pool().iter().copied().filter(|r| !served_by.contains_key(r)).collect();
    if sol.served != served {
        say(format!("served: reported {:?} but the plans serve {:?}", ids(&sol.served), ids(&served)));
    }
    if sol.unserved != unserved {
        say(format!("unserved: reported {:?} but the plans leave {:?}", ids(&sol.unserved), ids(&unserved)));
    }
    if sol.served_count != served.len() {
        say(format!("served_count: reported {} but the plans serve {}", sol.served_count, served.len()));
    }
    if plan_problems.is_empty() && sol.total_route_duration_s != total {
        say(format!("total_route_duration_s: reported {} but the plans give {total}", sol.total_route_duration_s));
    }
    problems.extend(plan_problems);
    CheckReport { served, total_route_duration_s: total, problems }
}

/// The name of a holding rule in messages.
pub fn holding_name(holding: Holding) -> &'static str {
    match holding {
        Holding::Own => "own (assigned requests stay with their vehicles)",
        Holding::Reassignable => "reassignable (assigned, not yet picked-up requests may move)",
    }
}

fn ids(v: &[RequestId]) -> Vec<u32> {
    v.iter().map(|r| r.0).collect()
}

/// Builds the solution for `plans` (one per vehicle, in vehicle order), with stop times from the
/// schedule checker, and sets `verified` by running [`check_solution`] on it under `holding` (the rule the
/// matcher reported, which is the caller's knowledge). Its `termination` is
/// [`Termination::Complete`](crate::model::Termination::Complete) (plans given by hand);
/// [`crate::matching::solve_within`] sets the matcher's.
///
/// # Errors
/// The violations when some plan is infeasible: a matcher's bug, never an outcome.
pub fn solution_from_plans(
    inst: &Instance,
    algorithm: &str,
    plans: &[Vec<Stop>],
    holding: Holding,
    timing: Timing,
) -> Result<Solution, Vec<Violation>> {
    assert_eq!(plans.len(), inst.vehicles().len(), "one plan per vehicle");
    let mut vehicles = Vec::new();
    let mut total = 0;
    let mut violations = Vec::new();
    let mut picked = vec![false; inst.requests().len()];
    for (v, plan) in inst.vehicles().iter().zip(plans) {
        match check_plan(inst, v.id, plan, holding) {
            Err(e) => violations.extend(e),
            Ok(s) => {
                total += s.route_duration;
                if !plan.is_empty() {
                    let stops = plan
                        .iter()
                        .zip(&s.times)
                        .map(|(&st, &time)| {
                            if st.kind == crate::model::StopKind::Pickup {
                                picked[st.request.index()] = true;
                            }
                            SolutionStop { request: st.request, kind: st.kind, node: inst.stop_node(st), time }
                        })
                        .collect();
                    vehicles.push(SolutionVehicle { id: v.id, stops });
                }
            }
        }
    }
    if !violations.is_empty() {
        return Err(violations);
    }
    let (served, unserved): (Vec<RequestId>, Vec<RequestId>) = inst.pool().iter().partition(|r| picked[r.index()]);
    let mut sol = Solution {
        format: SOLUTION_FORMAT.into(),
        version: crate::model::SOLUTION_VERSION,
        algorithm: algorithm.into(),
        assigned_reassignable: holding == Holding::Reassignable,
        served_count: served.len(),
        served,
        unserved,
        total_route_duration_s: total,
        vehicles,
        timing,
        verified: false,
        termination: crate::model::Termination::Complete,
        details: BTreeMap::new(),
    };
    sol.verified = check_solution(inst, &sol, holding).ok();
    Ok(sol)
}
