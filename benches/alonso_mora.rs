//! Alonso-Mora per update (docs/alonso-mora.md) at paper scale (`downtown`, 290 vehicles, 46 requests)
//! and city scale (`grid:60x60`, 3000 vehicles, 300 requests), capacity 4 and 10, default settings
//! (RV cap 30, 0.2 s RTV budget per vehicle, 20 s ILP limit), with the trips enumerated, the budget
//! cuts and the time of each phase printed once per case; and the paper-scale capacity-4 case again
//! with a 0.2 ms RTV budget per vehicle (the anytime setting that fits 200 ms per update; the whole
//! trade-off is `benches/alonso_mora_budgets.py`). The ILP backend is the build's (`--features highs`
//! for HiGHS).

#[path = "common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::matching::alonso_mora::{AlonsoMora, AlonsoMoraConfig};
use ridematch::matching::{Budget, Matcher};
use ridematch::model::Instance;
use std::hint::black_box;

fn report(name: &str, am: &AlonsoMora, inst: &Instance) {
    let out = am.run(inst, &Budget::unlimited()).unwrap();
    let d = &out.details["alonso_mora"];
    eprintln!(
        "{name} [{}]: requests {} (must {}), trips {} {}, budget cuts {}, rv {:.3} s, rtv {:.3} s, ilp {:.3} s \
         (proven {}, ilp cuts {}), served {}",
        d["ilp"]["backend"],
        d["requests"],
        d["must_serve"],
        d["trips"],
        d["trips_by_size"],
        d["budget_cuts"].as_array().map_or(0, Vec::len),
        d["timing_s"]["rv"].as_f64().unwrap_or(0.0),
        d["timing_s"]["rtv"].as_f64().unwrap_or(0.0),
        d["timing_s"]["ilp"].as_f64().unwrap_or(0.0),
        d["ilp"]["proven_optimal"],
        d["ilp"]["cuts"].as_array().map_or(0, Vec::len),
        d["ilp"]["served"],
    );
}

fn cases(c: &mut Criterion) {
    let mut g = c.benchmark_group("alonso_mora");
    g.sample_size(10);
    let anytime = AlonsoMoraConfig { rtv_time_budget_s: Some(0.0002), ..AlonsoMoraConfig::default() };
    for (name, config, inst) in [
        ("paper/capacity=4", AlonsoMoraConfig::default(), common::paper(4)),
        ("paper/capacity=4/rtv_time_budget_s=0.0002", anytime, common::paper(4)),
        ("paper/capacity=10", AlonsoMoraConfig::default(), common::paper(10)),
        ("city/capacity=4", AlonsoMoraConfig::default(), common::city(4)),
        ("city/capacity=10", AlonsoMoraConfig::default(), common::city(10)),
    ] {
        let am = AlonsoMora::new(config);
        report(name, &am, &inst);
        g.bench_function(name, |b| b.iter(|| am.run(black_box(&inst), &Budget::unlimited()).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, cases);
criterion_main!(benches);
