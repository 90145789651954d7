//! The simulator's targets on the paper's largest Fig. 10 scenario (`instances/paper/fig10-fleet290.toml`:
//! 5,487 trips, 290 vehicles, Δ = 30 s): GMOMatch and Simonetto with `queue` traffic, GMOMatch with
//! `traffic = "off"`, and the simulator alone (the status-quo matcher: traffic, oracle rebuilds,
//! bookkeeping). Alonso-Mora with its deterministic caps runs when `RIDEMATCH_BENCH_AM=1` (minutes).
//! Where the time goes is in each run's `wall_time` (traffic, oracle, matching): see
//! reports/benchmarks.md.

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::network::NetSpec;
use ridematch::sim::traffic::TrafficMode;
use ridematch::sim::{scenario_matcher, simulate, Quiet, Scenario};
use std::path::Path;

fn scenario(algo: &str, traffic: TrafficMode) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/paper/fig10-fleet290.toml");
    let mut s = Scenario::load(&path).unwrap();
    s.matcher.algo = algo.into();
    s.traffic.mode = traffic;
    s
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

criterion_group!(benches, bench_simulate);
criterion_main!(benches);
