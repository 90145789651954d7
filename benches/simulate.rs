//! The simulator's targets on the paper's largest Fig. 10 scenario (`instances/paper/fig10-fleet290.toml`:
//! 5,487 trips, 290 vehicles, Δ = 30 s): GMOMatch and Simonetto with `queue` traffic, GMOMatch with
//! `traffic = "off"`, and the simulator alone (the status-quo matcher: traffic, oracle rebuilds,
//! bookkeeping). Alonso-Mora with its deterministic caps runs when `RIDEMATCH_BENCH_AM=1` (minutes).
//! Where the time goes is in each run's `wall_time` (traffic, oracle, matching): see
//! reports/benchmarks.md.
//!
//! The large-network target: `grid:141x141` (19,881 nodes, so the on-demand oracle) at the paper's
//! load (see [`grid141_scenario`]), GMOMatch with `queue` traffic: ≤ 60 s and ≤ 2 GB.
//!
//! The city targets (`instances/nyc/`, read from `../shared/data`; skipped with a message when absent):
//! the Manhattan evening peak hour with 1,000 vehicles, GMOMatch (target ≤ 60 s), and the whole day
//! (target ≤ 10 min; when `RIDEMATCH_BENCH_DAY=1`, minutes). Each sample loads the network and the
//! requests as `ridematch simulate` does.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use ridematch::network::NetSpec;
use ridematch::sim::scenario::{clock_seconds, clock_text, TripEntry};
use ridematch::sim::traffic::TrafficMode;
use ridematch::sim::{scenario_matcher, simulate, Quiet, Scenario};
use std::path::Path;

fn scenario(algo: &str, traffic: TrafficMode) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/paper/fig10-fleet290.toml");
    let mut s = Scenario::load(&path).unwrap().into_file();
    s.matcher.algo = algo.into();
    s.traffic.mode = traffic;
    s.validate().unwrap()
}

fn bench_simulate(c: &mut Criterion) {
    let network = NetSpec::parse("downtown").unwrap().load().unwrap();
    let mut g = c.benchmark_group("simulate_fig10_fleet290");
    g.sample_size(10);
    let mut cases = vec![
        ("gmomatch-queue", "gmomatch", TrafficMode::Queue),
        ("simonetto-queue", "simonetto", TrafficMode::Queue),
        ("gmomatch-off", "gmomatch", TrafficMode::Off),
        ("status-quo-queue", "status-quo", TrafficMode::Queue),
    ];
    if std::env::var("RIDEMATCH_BENCH_AM").is_ok_and(|v| v == "1") {
        cases.push(("alonso-mora-queue", "alonso-mora", TrafficMode::Queue));
    }
    for (name, algo, traffic) in cases {
        let s = scenario(algo, traffic);
        let matcher = scenario_matcher(&s).unwrap();
        g.bench_function(name, |b| b.iter(|| simulate(&s, &network, matcher.as_ref(), &mut Quiet).unwrap()));
    }
    g.finish();
}

fn bench_nyc(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate_nyc");
    g.sample_size(10);
    let mut cases = vec![("peak-fleet1000-gmomatch", "peak-cap4-fleet1000.toml")];
    if std::env::var("RIDEMATCH_BENCH_DAY").is_ok_and(|v| v == "1") {
        cases.push(("day-fleet1000-gmomatch", "day-cap4-fleet1000.toml"));
    }
    for (name, file) in cases {
        let s = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/nyc").join(file)).unwrap();
        if let Err(e) = s.load_network() {
            eprintln!("skipping {name}: {e}");
            continue;
        }
        let matcher = scenario_matcher(&s).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| simulate(&s, &s.load_network().unwrap(), matcher.as_ref(), &mut Quiet).unwrap())
        });
    }
    g.finish();
}

/// Side of the large grid: 141 × 141 = 19,881 nodes, just under the 20,000 of `grid:RxC`.
const BIG_GRID: u32 = 141;
/// Farthest a trip's destination lies from its origin, in blocks along each axis.
const TRIP_REACH_BLOCKS: i64 = 10;

/// The paper's load (`fig10-fleet290.toml`: 5,487 trips over 7:45–8:00, a quarter of them shared, 290
/// vehicles of capacity 4, Δ = 30 s, f = 5 min, queue traffic at capacity factor 0.44) on
/// `grid:141x141`: the same trip count, shares and fleet, with trips as short as downtown's. Origins
/// are uniform over the grid's nodes and each destination is drawn uniformly within
/// [`TRIP_REACH_BLOCKS`] blocks along each axis (up to 2 km east–west and north–south, 4 km in all;
/// downtown is 3.1 × 3.3 km), request times uniform over the window, exactly 1,372 shared trips; listed
/// as `[[demand.trip]]`, seed 1. The gravity model cannot be used there: it weighs every pair of
/// nodes, which a network beyond the all-pairs budget refuses.
fn grid141_scenario(algo: &str) -> Scenario {
    let mut s = scenario(algo, TrafficMode::Queue).into_file();
    s.network = format!("grid:{BIG_GRID}x{BIG_GRID}");
    let trips = s.demand.trips.take().expect("fig10 draws its trips").round() as usize;
    let shared = (s.demand.shared_share.take().expect("fig10 has a shared share") * trips as f64).round() as usize;
    let (start, end) = (clock_seconds(&s.demand.start).unwrap(), clock_seconds(&s.demand.end).unwrap());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let side = i64::from(BIG_GRID);
    let mut list: Vec<TripEntry> = (0..trips)
        .map(|k| {
            let (oi, oj) = (rng.gen_range(0..side), rng.gen_range(0..side));
            let (di, dj) = loop {
                let r = TRIP_REACH_BLOCKS;
                let (di, dj) = (oi + rng.gen_range(-r..=r), oj + rng.gen_range(-r..=r));
                if (di, dj) != (oi, oj) && (0..side).contains(&di) && (0..side).contains(&dj) {
                    break (di, dj);
                }
            };
            TripEntry {
                time: clock_text(rng.gen_range(start..end)),
                origin: (oi * side + oj) as u32,
                destination: (di * side + dj) as u32,
                shared: k < shared,
            }
        })
        .collect();
    list.sort_by(|a, b| a.time.cmp(&b.time));
    s.demand.trip_list = list;
    s.validate().unwrap()
}

fn bench_grid141(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate_grid141");
    g.sample_size(10);
    let s = grid141_scenario("gmomatch");
    let network = s.load_network().unwrap();
    let matcher = scenario_matcher(&s).unwrap();
    g.bench_function("gmomatch-queue", |b| b.iter(|| simulate(&s, &network, matcher.as_ref(), &mut Quiet).unwrap()));
    g.finish();
}

criterion_group!(benches, bench_simulate, bench_grid141, bench_nyc);
criterion_main!(benches);
