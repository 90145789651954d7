//! All-pairs travel-time tables: build time on `downtown`, a 60 × 60 grid, Berlin-Mitte-Center and
//! Manhattan's 4,197-node OSMnx graph (read from `../shared/data`, skipped with a message when absent).

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::network::{downtown, grid, osmnx, tntp, TravelTimes};
use std::hint::black_box;
use std::path::Path;

fn bench_all_pairs(c: &mut Criterion) {
    let mut g = c.benchmark_group("all_pairs");
    g.sample_size(20);
    let net = downtown();
    g.bench_function("downtown", |b| b.iter(|| TravelTimes::free_flow(black_box(&net)).unwrap()));
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/tntp/Berlin-Mitte-Center");
    match tntp::load_dir(&dir) {
        Ok(t) => {
            g.bench_function("berlin-mitte-center", |b| {
                b.iter(|| TravelTimes::free_flow(black_box(&t.network)).unwrap())
            });
        }
        Err(e) => eprintln!("skipping berlin-mitte-center: {e}"),
    }
    g.sample_size(10);
    let manhattan =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/nyc-manhattan-hive/manhattan_network.json");
    match osmnx::load(&manhattan) {
        Ok(imp) => {
            g.bench_function("manhattan", |b| b.iter(|| TravelTimes::free_flow(black_box(&imp.network)).unwrap()));
        }
        Err(e) => eprintln!("skipping manhattan: {e}"),
    }
    let big = grid(60, 60);
    g.bench_function("grid60x60", |b| b.iter(|| TravelTimes::free_flow(black_box(&big)).unwrap()));
    g.finish();
}

criterion_group!(benches, bench_all_pairs);
criterion_main!(benches);
