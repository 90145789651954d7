//! GMOMatch and Simonetto per update, side by side on equal input (one thread), with the paper's
//! cost-calculation / solution split printed once per case.
//!
//! - `paper/*`: `downtown`, 290 vehicles (half en route), 46 requests, capacity 4, f = 5 min.
//! - `city/*`: `grid:60x60`, 3000 vehicles (half en route), 300 requests, capacity 10, f = 5 min, with
//!   `max_candidates` 30 and unlimited.

#[path = "common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use ridematch::matching::gmomatch::{GmoConfig, GmoMatch};
use ridematch::matching::simonetto::{paper_config, Simonetto};
use ridematch::matching::{Budget, Matcher};
use ridematch::model::Instance;
use std::hint::black_box;

fn report(name: &str, m: &dyn Matcher, inst: &Instance) {
    let out = m.run(inst, &Budget::unlimited()).unwrap();
    let served = out.plans.iter().flatten().filter(|s| s.kind == ridematch::model::StopKind::Pickup).count();
    eprintln!(
        "{name}: cost {:.2} ms, solution {:.2} ms, pickups in plans {served}",
        out.timing.cost_s * 1e3,
        out.timing.solution_s * 1e3
    );
}

fn cases(c: &mut Criterion) {
    let paper = common::paper(4);
    let city = common::city(10);
    let gmo = GmoMatch::new(GmoConfig::default());
    let gmo30 = GmoMatch::new(GmoConfig { max_candidates: Some(30), ..GmoConfig::default() });
    let smg = Simonetto::new(paper_config());
    let smg30 =
        Simonetto::new(ridematch::matching::simonetto::SimonettoConfig { max_candidates: Some(30), ..paper_config() });
    let mut g = c.benchmark_group("paper");
    for (name, m) in [("gmomatch", &gmo as &dyn Matcher), ("simonetto", &smg)] {
        report(&format!("paper/{name}"), m, &paper);
        g.bench_function(name, |b| b.iter(|| m.run(black_box(&paper), &Budget::unlimited()).unwrap()));
    }
    g.finish();
    let mut g = c.benchmark_group("city");
    g.sample_size(10);
    for (name, m) in [
        ("gmomatch/k=30", &gmo30 as &dyn Matcher),
        ("simonetto/k=30", &smg30),
        ("gmomatch/k=unlimited", &gmo),
        ("simonetto/k=unlimited", &smg),
    ] {
        report(&format!("city/{name}"), m, &city);
        g.bench_function(name, |b| b.iter(|| m.run(black_box(&city), &Budget::unlimited()).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, cases);
criterion_main!(benches);
