//! Direct times frozen at reveal (`Request::direct_s`): a request whose `H_r` was measured under other
//! link times stays valid, its delay keeps its reference, and the exhaustive search stays exact when
//! delays can be negative (a frozen `H_r` above today's shortest ride), against a plain enumeration of
//! every stop order through the schedule checker.

mod common;

use common::{build_case, grid_oracle, CaseSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ridematch::model::{Instance, RequestId, Seconds, Stop, VehicleId};
use ridematch::routing::{best_route, check_plan, Holding, RouteCost};

/// Every precedence-valid order of vehicle 0's onboard drop-offs and the pickups and drop-offs of
/// `pick`, each through the checker; the least passenger delay.
fn least_delay(inst: &Instance, pick: &[RequestId]) -> Option<Seconds> {
    fn go(inst: &Instance, avail: &mut Vec<Stop>, prefix: &mut Vec<Stop>, best: &mut Option<Seconds>) {
        if avail.is_empty() {
            if let Ok(s) = check_plan(inst, VehicleId(0), prefix, Holding::Own) {
                *best = Some(best.map_or(s.passenger_delay, |b| b.min(s.passenger_delay)));
            }
            return;
        }
        for k in 0..avail.len() {
            let stop = avail.remove(k);
            let added = stop.kind == ridematch::model::StopKind::Pickup;
            if added {
                avail.push(Stop::dropoff(stop.request));
            }
            prefix.push(stop);
            go(inst, avail, prefix, best);
            prefix.pop();
            if added {
                avail.pop();
            }
            avail.insert(k, stop);
        }
    }
    let v = inst.vehicle(VehicleId(0));
    let mut avail: Vec<Stop> =
        v.onboard.iter().map(|&r| Stop::dropoff(r)).chain(pick.iter().map(|&r| Stop::pickup(r))).collect();
    let mut best = None;
    go(inst, &mut avail, &mut Vec::new(), &mut best);
    best
}

/// The case's instance with every request's `H_r` frozen at today's time plus `offset(r)` (negative:
/// traffic got worse since the reveal; positive: it got better), windows kept valid for the frozen time.
fn frozen(inst: &Instance, rng: &mut ChaCha8Rng) -> Instance {
    let mut file = inst.file().clone();
    for r in &mut file.requests {
        let tt = inst.oracle().tt(r.origin, r.destination).unwrap();
        let h = (tt + rng.gen_range(-30..=150)).max(0);
        r.direct_s = Some(h);
        r.latest_arrival = r.latest_arrival.max(r.earliest_departure + h);
    }
    Instance::new(file, inst.oracle_arc()).expect("frozen windows stay valid")
}

#[test]
fn exhaustive_delay_is_exact_with_frozen_direct_times() {
    let oracle = grid_oracle();
    let mut negative = 0;
    for seed in 0..400u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let spec = CaseSpec {
            onboard: rng.gen_range(0..=1),
            assigned: rng.gen_range(0..=1),
            new: rng.gen_range(1..=2),
            tour: 0,
            slack: rng.gen_range(20..=200),
        };
        let case = build_case(seed, &spec, &oracle);
        let inst = frozen(&case.inst, &mut rng);
        let v = inst.vehicle(VehicleId(0));
        let pick: Vec<RequestId> = v.assigned.iter().copied().chain(case.new.iter().copied()).collect();
        let expected = least_delay(&inst, &pick);
        let got = best_route(&inst, VehicleId(0), &pick, RouteCost::Delay).map(|b| b.cost);
        assert_eq!(got, expected, "seed {seed}");
        negative += usize::from(expected.is_some_and(|d| d < 0));
    }
    eprintln!("{negative} cases with a negative least delay");
    assert!(negative > 20, "only {negative} cases with a negative least delay: the test would not see the bound");
}

#[test]
fn a_request_frozen_below_todays_ride_stays_valid() {
    // Congestion since the reveal: today's ride is longer than the frozen H_r, so l_r < e_r + tt(O, D);
    // the request is valid (its windows were right when set) though maybe no longer servable.
    let oracle = grid_oracle();
    let case = build_case(3, &CaseSpec { onboard: 0, assigned: 0, new: 1, tour: 0, slack: 10 }, &oracle);
    let mut file = case.inst.file().clone();
    let r = &mut file.requests[case.new[0].index()];
    let tt = oracle.tt(r.origin, r.destination).unwrap();
    assert!(tt >= 40);
    r.direct_s = Some(tt - 40);
    r.latest_arrival = r.earliest_departure + tt - 40 + 20;
    let inst = Instance::new(file.clone(), oracle.clone()).expect("valid with the frozen H_r");
    assert_eq!(inst.direct_time(case.new[0]), tt - 40);
    assert_eq!(inst.ride_time(case.new[0]), tt);
    assert_eq!(inst.flexibility(case.new[0]), 20);
    file.requests[case.new[0].index()].direct_s = None;
    let e = Instance::new(file.clone(), oracle.clone()).unwrap_err().to_string();
    assert!(e.contains("latest_arrival"), "without the frozen time it is refused: {e}");
    file.requests[case.new[0].index()].direct_s = Some(-1);
    let e = Instance::new(file, oracle).unwrap_err().to_string();
    assert!(e.contains("direct_s"), "{e}");
}
