//! The committed instances in `instances/`: each is reproduced byte for byte by the command in
//! `instances/README.md`, loads, and gives the documented results.

use ridematch::generate::{generate_batch, BatchConfig, DemandModel, Gravity, OdSampler};
use ridematch::matching::simonetto::{paper_config, Simonetto};
use ridematch::matching::{gmomatch::GmoMatch, solve};
use ridematch::network::{downtown, TravelTimes};
use std::path::Path;
use std::sync::Arc;

#[test]
fn paper_scale_instance_is_reproducible_and_solves_as_documented() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/downtown-paper-scale-seed1.json");
    let inst = ridematch::io::load_instance(&path).unwrap();
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Gravity(Gravity::default())).unwrap();
    let cfg = BatchConfig { vehicles: 290, requests: 46, enroute: 0.5, seed: 1, ..BatchConfig::default() };
    let again = generate_batch("downtown", &oracle, &sampler, &cfg).unwrap();
    let mut text = serde_json::to_string_pretty(again.file()).unwrap();
    text.push('\n');
    assert_eq!(text, std::fs::read_to_string(&path).unwrap(), "the same command gives the same bytes");
    let g = solve(&GmoMatch::default(), &inst).unwrap();
    assert!(g.verified);
    assert_eq!((g.served_count, g.total_route_duration_s), (46, 52_570));
    let s = solve(&Simonetto::new(paper_config()), &inst).unwrap();
    assert!(s.verified);
    assert_eq!((s.served_count, s.total_route_duration_s), (46, 54_754));
}
