//! `generate batch` on `downtown` with its default gravity demand: 1,000 vehicles all en route (each one's
//! passengers placed by trying every insertion through the schedule checker) and the paper scale.

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::network::{downtown, TravelTimes};
use std::hint::black_box;
use std::sync::Arc;

fn bench_generate(c: &mut Criterion) {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Gravity(Gravity::default())).unwrap();
    let mut g = c.benchmark_group("generate_batch");
    g.sample_size(10);
    for (name, cfg) in [
        (
            "downtown-1000v-enroute1",
            BatchConfig { vehicles: 1000, requests: 100, enroute: 1.0, ..BatchConfig::default() },
        ),
        (
            "downtown-290v-enroute0.5",
            BatchConfig { vehicles: 290, requests: 46, enroute: 0.5, ..BatchConfig::default() },
        ),
    ] {
        g.bench_function(name, |b| b.iter(|| generate_batch("downtown", &oracle, &sampler, black_box(&cfg)).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench_generate);
criterion_main!(benches);
