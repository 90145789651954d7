//! `ridematch generate batch`: one update time with a pool of requests and a fleet, some of it en route.

use super::demand::OdSampler;
use crate::model::{
    Instance, InstanceFile, NodeId, Request, RequestId, Seconds, Stop, Vehicle, VehicleId, INSTANCE_FORMAT,
    INSTANCE_VERSION_FREE_FLOW,
};
use crate::network::TravelTimes;
use crate::Error;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Parameters of a generated batch.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchConfig {
    /// Fleet size.
    pub vehicles: usize,
    /// Pool size: open requests to match.
    pub requests: usize,
    /// Seats per vehicle.
    pub capacity: u32,
    /// Share of vehicles already carrying onboard and assigned passengers, in `[0, 1]`.
    pub enroute: f64,
    /// Flexibility `f` in seconds: `q_r = e_r + f`, `l_r = e_r + H_r + f` (paper: 5 or 10 min).
    pub flexibility_s: Seconds,
    /// The update time `t` (default 7:45, the start of the paper's demand period).
    pub now: Seconds,
    /// Pool requests were revealed within this many seconds before `now` (the update interval Δ).
    pub interval_s: Seconds,
    /// Seed of the ChaCha RNG.
    pub seed: u64,
}

impl Default for BatchConfig {
    fn default() -> Self {
        BatchConfig {
            vehicles: 10,
            requests: 20,
            capacity: 4,
            enroute: 0.0,
            flexibility_s: 300,
            now: 7 * 3600 + 45 * 60,
            interval_s: 30,
            seed: 1,
        }
    }
}

impl BatchConfig {
    fn validate(&self) -> Result<(), Error> {
        let mut p = Vec::new();
        if self.vehicles == 0 || self.vehicles > 1_000_000 {
            p.push(Error::invalid("--vehicles", format!("{} must be between 1 and 1000000", self.vehicles)));
        }
        if self.requests > 1_000_000 {
            p.push(Error::invalid("--requests", format!("{} must be at most 1000000", self.requests)));
        }
        if self.capacity == 0 || self.capacity > 1000 {
            p.push(Error::invalid("--capacity", format!("{} must be between 1 and 1000", self.capacity)));
        }
        if !(0.0..=1.0).contains(&self.enroute) {
            p.push(Error::invalid(
                "--enroute",
                format!("{} must be a fraction in [0, 1]", crate::short_number(self.enroute)),
            ));
        }
        if !(0..=86_400).contains(&self.flexibility_s) {
            p.push(Error::invalid("--flexibility-min", format!("{} s must be between 0 and 24 h", self.flexibility_s)));
        }
        if !(1..=86_400).contains(&self.interval_s) {
            p.push(Error::invalid("interval", format!("{} s must be between 1 s and 24 h", self.interval_s)));
        }
        if !(0..=10 * 365 * 86_400).contains(&self.now) {
            p.push(Error::invalid("now", format!("{} s must be between 0 and ten years", self.now)));
        }
        Error::from_problems(p)
    }
}

/// Generates a validated batch instance on the network behind `oracle`.
///
/// Pool requests (ids `0..requests`) are drawn from `sampler`, revealed uniformly within the last
/// `interval_s` seconds, with the paper's windows. Vehicles are placed in proportion to demand origins.
/// A share `enroute` of them (chosen at random) carries 1 to `capacity` passengers, some on board and
/// some assigned, on a plan that the schedule checker accepts: onboard passengers were picked up at
/// their origins earlier in a consistent history, assigned ones requested recently; a passenger for
/// whom no feasible insertion exists is not generated. The same config and seed give the same instance.
///
/// # Errors
/// Invalid parameters.
pub fn generate_batch(
    network_spec: &str,
    oracle: &Arc<TravelTimes>,
    sampler: &OdSampler,
    cfg: &BatchConfig,
) -> Result<Instance, Error> {
    cfg.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    // Only for the sampler's own pairs `(o, d)`, which it draws among reachable ones.
    let tt = |a: NodeId, b: NodeId| oracle.tt(a, b).expect("sampler pairs are reachable");
    let f = cfg.flexibility_s;

    let mut requests: Vec<Request> = (0..cfg.requests)
        .map(|i| {
            let (o, d) = sampler.pair(&mut rng);
            let t_r = cfg.now - rng.gen_range(0..cfg.interval_s);
            window(RequestId(i as u32), o, d, t_r, tt(o, d), f)
        })
        .collect();

    let mut vehicles: Vec<Vehicle> = (0..cfg.vehicles)
        .map(|i| Vehicle {
            id: VehicleId(i as u32),
            capacity: cfg.capacity,
            anchor: sampler.origin(&mut rng),
            anchor_time: cfg.now,
            onboard: vec![],
            assigned: vec![],
            plan: vec![],
        })
        .collect();

    let n_enroute = ((cfg.vehicles as f64) * cfg.enroute).round() as usize;
    let mut order: Vec<usize> = (0..cfg.vehicles).collect();
    order.shuffle(&mut rng);
    order.truncate(n_enroute);
    order.sort_unstable();
    for &vi in &order {
        let v = &mut vehicles[vi];
        v.anchor_time = cfg.now + rng.gen_range(0..=20);
        let total = rng.gen_range(1..=cfg.capacity.min(8));
        let n_on = rng.gen_range(0..=total);
        let mut ctx =
            Planner { network_spec, oracle, now: cfg.now, vehicle: v.clone(), passengers: vec![], plan: vec![] };
        for k in 0..total {
            let onboard = k < n_on;
            for _ in 0..20 {
                let (o, d) = sampler.pair(&mut rng);
                let r = if onboard {
                    // Picked up at o at time p, then drove (at least) to the anchor. On a network that is
                    // not strongly connected (Anaheim) the anchor may be unreachable from o: draw again.
                    let Some(to_anchor) = oracle.tt(o, ctx.vehicle.anchor) else { continue };
                    let p = ctx.vehicle.anchor_time - to_anchor - rng.gen_range(0..=60);
                    let e = p - rng.gen_range(0..=f / 2);
                    window(RequestId(0), o, d, e, tt(o, d), f)
                } else {
                    let e = cfg.now - rng.gen_range(0..=f / 2);
                    window(RequestId(0), o, d, e, tt(o, d), f)
                };
                if ctx.try_add(r, onboard) {
                    break;
                }
            }
        }
        // Renumber the vehicle's passengers after the pool and store its plan.
        let base = requests.len() as u32;
        let (onboard_ids, assigned_ids): (Vec<_>, Vec<_>) =
            (0..ctx.passengers.len()).partition(|&k| ctx.passengers[k].1);
        let global = |k: usize| RequestId(base + k as u32);
        v.onboard = onboard_ids.into_iter().map(global).collect();
        v.assigned = assigned_ids.into_iter().map(global).collect();
        v.plan = ctx.plan.iter().map(|s| Stop { request: global(s.request.index()), kind: s.kind }).collect();
        for (k, (mut r, _)) in ctx.passengers.into_iter().enumerate() {
            r.id = global(k);
            requests.push(r);
        }
    }

    let mut meta = BTreeMap::new();
    meta.insert("generator".into(), serde_json::json!("ridematch generate batch"));
    meta.insert(
        "config".into(),
        serde_json::json!({
            "vehicles": cfg.vehicles, "requests": cfg.requests, "capacity": cfg.capacity,
            "enroute": cfg.enroute, "flexibility_s": cfg.flexibility_s, "interval_s": cfg.interval_s,
            "seed": cfg.seed,
        }),
    );
    meta.insert("ridematch_version".into(), serde_json::json!(env!("CARGO_PKG_VERSION")));
    let file = InstanceFile {
        format: INSTANCE_FORMAT.into(),
        version: INSTANCE_VERSION_FREE_FLOW,
        network: network_spec.into(),
        now: cfg.now,
        dwell_s: 0,
        requests,
        vehicles,
        link_times_s: None,
        meta,
    };
    Instance::new(file, Arc::clone(oracle))
}

/// The paper's windows: `e = t_r`, `q = e + f`, `l = e + H + f`.
fn window(id: RequestId, o: NodeId, d: NodeId, t_r: Seconds, h: Seconds, f: Seconds) -> Request {
    Request {
        id,
        origin: o,
        destination: d,
        request_time: t_r,
        earliest_departure: t_r,
        latest_departure: t_r + f,
        latest_arrival: t_r + h + f,
        pax: 1,
        direct_s: None,
    }
}

/// Builds one en-route vehicle's plan passenger by passenger, each candidate plan checked by the one
/// schedule checker (against a one-vehicle instance holding the passengers, built once per passenger
/// tried: building and validating one per candidate insertion cost 90% of the generator's time).
struct Planner<'a> {
    network_spec: &'a str,
    oracle: &'a Arc<TravelTimes>,
    now: Seconds,
    vehicle: Vehicle,
    /// Passengers with local ids `0..`, and whether each is on board.
    passengers: Vec<(Request, bool)>,
    plan: Vec<Stop>,
}

impl Planner<'_> {
    /// Adds `r` (on board or assigned) at its cheapest feasible insertion; `false` if there is none.
    fn try_add(&mut self, mut r: Request, onboard: bool) -> bool {
        let id = RequestId(self.passengers.len() as u32);
        r.id = id;
        self.passengers.push((r, onboard));
        let mut best: Option<(Seconds, Vec<Stop>)> = None;
        if let Some(inst) = self.instance() {
            for cand in self.insertions(id, onboard) {
                if let Some(d) = duration(&inst, &cand) {
                    if best.as_ref().is_none_or(|b| d < b.0) {
                        best = Some((d, cand));
                    }
                }
            }
        }
        match best {
            Some((_, plan)) => {
                self.plan = plan;
                true
            }
            None => {
                self.passengers.pop();
                false
            }
        }
    }

    /// Every plan that inserts passenger `id` into the current plan (its drop-off only when on board), in
    /// the order tried.
    fn insertions(&self, id: RequestId, onboard: bool) -> Vec<Vec<Stop>> {
        let l = self.plan.len();
        let with = |stops: &[(usize, Stop)]| {
            let mut cand = self.plan.clone();
            for &(at, stop) in stops {
                cand.insert(at, stop);
            }
            cand
        };
        if onboard {
            (0..=l).map(|j| with(&[(j, Stop::dropoff(id))])).collect()
        } else {
            (0..=l)
                .flat_map(|i| (i..=l).map(move |j| (i, j)))
                .map(|(i, j)| with(&[(j, Stop::dropoff(id)), (i, Stop::pickup(id))]))
                .collect()
        }
    }

    /// The one-vehicle instance holding the passengers, its plans not checked (`None` if it is invalid
    /// otherwise, so that no plan is).
    fn instance(&self) -> Option<Instance> {
        let mut v = self.vehicle.clone();
        v.id = VehicleId(0);
        v.onboard = self.passengers.iter().filter(|p| p.1).map(|p| p.0.id).collect();
        v.assigned = self.passengers.iter().filter(|p| !p.1).map(|p| p.0.id).collect();
        v.plan = vec![];
        let file = InstanceFile::new(
            self.network_spec,
            self.now,
            self.passengers.iter().map(|p| p.0.clone()).collect(),
            vec![v],
        );
        Instance::new_unplanned(file, Arc::clone(self.oracle)).ok()
    }
}

/// Route duration of `plan` for the vehicle of `inst` if the schedule checker accepts it (exactly when
/// the instance holding that plan is valid).
fn duration(inst: &Instance, plan: &[Stop]) -> Option<Seconds> {
    crate::routing::check_plan(inst, VehicleId(0), plan, crate::routing::Holding::Own).ok().map(|s| s.route_duration)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{DemandModel, Gravity};
    use crate::network::downtown;

    /// The route duration of `plan` the way the generator first computed it: a one-vehicle instance
    /// holding that plan, validated, then the plan checked.
    fn duration_of_instance_with(p: &Planner, plan: &[Stop]) -> Option<Seconds> {
        let mut file = p.instance()?.file().clone();
        file.vehicles[0].plan = plan.to_vec();
        let inst = Instance::new(file, Arc::clone(p.oracle)).ok()?;
        duration(&inst, &inst.vehicle(VehicleId(0)).plan)
    }

    /// One instance per passenger tried, every insertion checked against it, gives the same durations
    /// (feasible or not) as one validated instance per insertion: the generator's output rests on it.
    #[test]
    fn one_instance_per_passenger_matches_one_instance_per_plan() {
        let net = downtown();
        let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
        let sampler = OdSampler::new(&net, &oracle, &DemandModel::Gravity(Gravity::default())).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let now = BatchConfig::default().now;
        let (mut feasible, mut infeasible) = (0, 0);
        for _ in 0..150 {
            let vehicle = Vehicle {
                id: VehicleId(0),
                capacity: 4,
                anchor: sampler.origin(&mut rng),
                anchor_time: now + rng.gen_range(0..=20),
                onboard: vec![],
                assigned: vec![],
                plan: vec![],
            };
            let mut p =
                Planner { network_spec: "downtown", oracle: &oracle, now, vehicle, passengers: vec![], plan: vec![] };
            for k in 0..4 {
                let onboard = k < 2;
                let (o, d) = sampler.pair(&mut rng);
                let tt = |a, b| oracle.tt(a, b).unwrap();
                let e = if onboard {
                    p.vehicle.anchor_time - tt(o, p.vehicle.anchor) - rng.gen_range(0..=200)
                } else {
                    now - rng.gen_range(0..=150)
                };
                let id = RequestId(p.passengers.len() as u32);
                p.passengers.push((window(id, o, d, e, tt(o, d), 300), onboard));
                let inst = p.instance().expect("the passengers' fields are valid");
                for cand in p.insertions(id, onboard) {
                    let got = duration(&inst, &cand);
                    assert_eq!(got, duration_of_instance_with(&p, &cand), "plan {cand:?}");
                    if got.is_some() {
                        feasible += 1;
                    } else {
                        infeasible += 1;
                    }
                }
                let (r, _) = p.passengers.pop().unwrap();
                p.try_add(r, onboard);
            }
        }
        assert!(feasible > 100 && infeasible > 100, "{feasible} feasible, {infeasible} infeasible plans");
    }
}
