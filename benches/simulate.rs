//! The simulator's targets on the paper's largest Fig. 10 scenario (`instances/paper/fig10-fleet290.toml`:
//! 5,487 trips, 290 vehicles, Δ = 30 s): GMOMatch and Simonetto with `queue` traffic, GMOMatch with
//! `traffic = "off"`, and the simulator alone (the status-quo matcher: traffic, oracle rebuilds,
//! bookkeeping). Alonso-Mora with its deterministic caps runs when `RIDEMATCH_BENCH_AM=1` (minutes).
//! Where the time goes is in each run's `wall_time` (traffic, oracle, matching): see
//! reports/benchmarks.md.
//!
//! The city targets (`instances/nyc/`, read from `../shared/data`; skipped with a message when absent):
//! the Manhattan evening peak hour with 1,000 vehicles, GMOMatch (target ≤ 60 s), and the whole day
//! (target ≤ 10 min; when `RIDEMATCH_BENCH_DAY=1`, minutes). Each sample loads the network and the
//! requests as `ridematch simulate` does.

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::network::NetSpec;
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

criterion_group!(benches, bench_simulate, bench_nyc);
criterion_main!(benches);
