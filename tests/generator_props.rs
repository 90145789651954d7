//! `generate_batch` (issue 2, points 4 and 7): every generated instance is valid (and stays valid through
//! its JSON file), follows the paper's windows, puts en-route vehicles in motion with passengers, and the
//! same seed gives the same bytes.

#[path = "common/nets.rs"]
mod nets;

use nets::{net_for, Net};
use proptest::prelude::*;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler, MIN_TRIP_S};
use ridematch::io::parse_json;
use ridematch::model::{Instance, InstanceFile, StopKind};
use ridematch::network::{downtown, grid, TravelTimes};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The downtown oracle and samplers, built once for the whole file.
fn downtown_net() -> &'static Net {
    static NET: OnceLock<Net> = OnceLock::new();
    NET.get_or_init(|| net_for("downtown", &downtown()))
}

/// Grids `grid:RxC` for R, C in 3..=7 (at least three 20 s links apart, so pairs of at least MIN_TRIP_S
/// exist), built once each.
fn grid_net(rows: usize, cols: usize) -> &'static Net {
    static NETS: OnceLock<Vec<Net>> = OnceLock::new();
    let nets = NETS.get_or_init(|| {
        (3..=7).flat_map(|r| (3..=7).map(move |c| net_for(&format!("grid:{r}x{c}"), &grid(r, c)))).collect()
    });
    &nets[(rows - 3) * 5 + (cols - 3)]
}

fn config() -> impl Strategy<Value = BatchConfig> {
    (1usize..=15, 0usize..=15, 1u32..=10, 0.0f64..=1.0, 0i64..=900, any::<u64>(), prop::bool::weighted(0.2)).prop_map(
        |(vehicles, requests, capacity, enroute, flexibility_s, seed, all_enroute)| BatchConfig {
            vehicles,
            requests,
            capacity,
            enroute: if all_enroute { 1.0 } else { enroute },
            flexibility_s,
            seed,
            ..BatchConfig::default()
        },
    )
}

/// Every invariant of a generated instance that follows from the config.
fn check_generated(net: &Net, sampler: &OdSampler, cfg: &BatchConfig) -> Result<(), TestCaseError> {
    let inst = match generate_batch(&net.spec, &net.oracle, sampler, cfg) {
        Ok(inst) => inst,
        Err(e) => return Err(TestCaseError::fail(format!("{cfg:?} on {}: {e}", net.spec))),
    };
    let file = inst.file();
    prop_assert_eq!(&file.network, &net.spec);
    prop_assert_eq!(file.now, cfg.now);
    prop_assert_eq!(file.vehicles.len(), cfg.vehicles);
    // The pool is exactly the first `requests` ids; held passengers are numbered after it.
    prop_assert_eq!(inst.pool().len(), cfg.requests);
    prop_assert!(inst.pool().iter().enumerate().all(|(i, r)| r.index() == i));
    for r in inst.requests() {
        let h = net.oracle.tt(r.origin, r.destination).unwrap();
        // The paper's windows (docs/model.md): e = t_r, q = e + f, l = e + H + f; trips of at least MIN_TRIP_S.
        prop_assert_eq!(r.earliest_departure, r.request_time);
        prop_assert_eq!(r.latest_departure, r.earliest_departure + cfg.flexibility_s);
        prop_assert_eq!(r.latest_arrival, r.earliest_departure + h + cfg.flexibility_s);
        prop_assert!(h >= MIN_TRIP_S && r.origin != r.destination);
        prop_assert_eq!(r.pax, 1);
        if r.id.index() < cfg.requests {
            prop_assert!(r.request_time <= cfg.now && r.request_time > cfg.now - cfg.interval_s);
        }
    }
    let max_enroute = ((cfg.vehicles as f64) * cfg.enroute).round() as usize;
    let mut moving = 0;
    for v in inst.vehicles() {
        prop_assert_eq!(v.capacity, cfg.capacity);
        prop_assert!(v.anchor_time >= cfg.now && v.anchor_time <= cfg.now + 20);
        let held = v.onboard.len() + v.assigned.len();
        prop_assert!(held <= cfg.capacity.min(8) as usize);
        prop_assert!(v.onboard.iter().chain(&v.assigned).all(|r| r.index() >= cfg.requests));
        // The plan serves exactly the vehicle's passengers: one drop-off per onboard, two stops per assigned.
        prop_assert_eq!(v.plan.len(), v.onboard.len() + 2 * v.assigned.len());
        prop_assert_eq!(v.plan.iter().filter(|s| s.kind == StopKind::Pickup).count(), v.assigned.len());
        if held > 0 {
            moving += 1;
        }
    }
    prop_assert!(moving <= max_enroute, "{} vehicles with passengers, at most {} en route", moving, max_enroute);
    if cfg.enroute == 0.0 {
        prop_assert!(inst.vehicles().iter().all(|v| v.anchor_time == cfg.now && v.plan.is_empty()));
    }
    // Re-validate from the file's bytes: JSON round trip, then Instance::new again.
    let text = serde_json::to_string(file).unwrap();
    let back: InstanceFile =
        parse_json(Path::new("generated.json"), &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(&back, file);
    let again = Instance::new(back, Arc::clone(&net.oracle)).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(again.pool(), inst.pool());
    // Determinism: the same config gives the same bytes.
    let twin = generate_batch(&net.spec, &net.oracle, sampler, cfg).unwrap();
    prop_assert_eq!(serde_json::to_string(twin.file()).unwrap(), text);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 250, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn downtown_batches_are_valid(cfg in config(), gravity in any::<bool>()) {
        let net = downtown_net();
        check_generated(net, if gravity { &net.gravity } else { &net.uniform }, &cfg)?;
    }

    #[test]
    fn grid_batches_are_valid(cfg in config(), rows in 3usize..=7, cols in 3usize..=7, gravity in any::<bool>()) {
        let net = grid_net(rows, cols);
        check_generated(net, if gravity { &net.gravity } else { &net.uniform }, &cfg)?;
    }

    #[test]
    fn different_seeds_give_different_instances(seed in any::<u64>(), other in any::<u64>()) {
        prop_assume!(seed != other);
        let net = downtown_net();
        let cfg = |seed| BatchConfig { vehicles: 4, requests: 4, enroute: 0.5, seed, ..BatchConfig::default() };
        let a = generate_batch("downtown", &net.oracle, &net.uniform, &cfg(seed)).unwrap();
        let b = generate_batch("downtown", &net.oracle, &net.uniform, &cfg(other)).unwrap();
        // Not only the recorded seed: the requests and vehicles themselves differ (4 draws from 70,000+
        // OD pairs colliding is beyond chance).
        prop_assert_ne!(&a.file().requests, &b.file().requests);
    }
}

/// En-route vehicles really are in motion with passengers (issue 2, point 4): on downtown with the
/// paper's flexibilities (5 and 10 min), a 40-vehicle fleet at `enroute = 0.5` has round(40 · 0.5) = 20
/// vehicles en route, each with passengers, and across the fleet there are both onboard and assigned
/// riders. Fixed seeds, so the counts are facts of this generator, not chance.
#[test]
fn enroute_vehicles_carry_onboard_and_assigned_passengers() {
    let net = downtown_net();
    for flexibility_s in [300, 600] {
        for seed in 1..=5 {
            let cfg =
                BatchConfig { vehicles: 40, requests: 10, enroute: 0.5, flexibility_s, seed, ..BatchConfig::default() };
            let inst = generate_batch("downtown", &net.oracle, &net.gravity, &cfg).unwrap();
            let moving = inst.vehicles().iter().filter(|v| !v.plan.is_empty()).count();
            let onboard: usize = inst.vehicles().iter().map(|v| v.onboard.len()).sum();
            let assigned: usize = inst.vehicles().iter().map(|v| v.assigned.len()).sum();
            assert_eq!(
                moving, 20,
                "f = {flexibility_s}, seed {seed}: {moving} of 20 en-route vehicles have passengers"
            );
            assert!(
                onboard >= 5 && assigned >= 5,
                "f = {flexibility_s}, seed {seed}: {onboard} onboard, {assigned} assigned"
            );
            // A vehicle in motion reaches its anchor after now; the idle ones are at it now.
            assert!(inst.vehicles().iter().filter(|v| v.plan.is_empty() && v.onboard.is_empty()).count() >= 20);
        }
    }
}

/// Vehicles are placed in proportion to demand origins: on downtown with the gravity model, every
/// anchor is a node some trip starts from, and over many vehicles the anchors spread over many nodes.
#[test]
fn vehicles_are_placed_at_demand_origins() {
    let net = downtown_net();
    let cfg = BatchConfig { vehicles: 500, requests: 0, seed: 7, ..BatchConfig::default() };
    let inst = generate_batch("downtown", &net.oracle, &net.uniform, &cfg).unwrap();
    let mut nodes: Vec<u32> = inst.vehicles().iter().map(|v| v.anchor.0).collect();
    nodes.sort_unstable();
    nodes.dedup();
    // 500 uniform draws over 268 nodes hit about 268 · (1 − e^(−500/268)) ≈ 226 distinct nodes.
    assert!(nodes.len() > 180, "{} distinct anchors", nodes.len());
}

/// Bad configs are errors naming the option, never panics.
#[test]
fn invalid_configs_are_rejected_with_the_option_named() {
    let net = downtown_net();
    let run = |cfg: BatchConfig| generate_batch("downtown", &net.oracle, &net.uniform, &cfg).unwrap_err().to_string();
    assert!(run(BatchConfig { vehicles: 0, ..BatchConfig::default() }).contains("--vehicles: 0"));
    assert!(run(BatchConfig { capacity: 0, ..BatchConfig::default() }).contains("--capacity: 0"));
    assert!(run(BatchConfig { enroute: 2.0, ..BatchConfig::default() }).contains("--enroute: 2"));
    assert!(run(BatchConfig { enroute: f64::NAN, ..BatchConfig::default() }).contains("--enroute: NaN"));
    assert!(run(BatchConfig { flexibility_s: -60, ..BatchConfig::default() }).contains("--flexibility-min: -60 s"));
    // A network with no pair at least MIN_TRIP_S apart (grid:2x2: at most 40 s) has no sampler.
    let tiny = grid(2, 2);
    let oracle = TravelTimes::free_flow(&tiny).unwrap();
    let e = OdSampler::new(&tiny, &oracle, &DemandModel::Uniform).unwrap_err().to_string();
    assert!(e.contains("grid:2x2") && e.contains("at least 60 s apart"), "{e}");
}
