//! `generate batch` on every real TNTP network in `../shared/data/tntp` (foundation issue, "Done when"):
//! OD demand from the trips file, a valid instance with en-route vehicles, and a GMOMatch solution that
//! the independent checker accepts.

use ridematch::check::check_solution;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::{gmomatch::GmoMatch, solve};
use ridematch::network::{NetSpec, TravelTimes};
use std::path::Path;
use std::sync::Arc;

const NETWORKS: [&str; 6] = [
    "Anaheim",
    "Berlin-Friedrichshain",
    "Berlin-Mitte-Center",
    "Berlin-Prenzlauerberg-Center",
    "Berlin-Tiergarten",
    "SiouxFalls",
];

#[test]
fn generate_and_solve_on_every_tntp_network() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/tntp");
    if !root.exists() {
        assert!(std::env::var_os("CI").is_none(), "CI: {} is missing", root.display());
        eprintln!("skipping: {} not found (outside CI)", root.display());
        return;
    }
    for name in NETWORKS {
        let spec = format!("tntp:{}", root.join(name).display());
        let loaded = NetSpec::parse(&spec).unwrap().load().unwrap();
        let od = loaded.od.clone().expect("every shared TNTP network has a trips file");
        let oracle = Arc::new(TravelTimes::free_flow(&loaded.network).unwrap());
        let sampler = OdSampler::new(&loaded.network, &oracle, &DemandModel::Od(od)).unwrap();
        let cfg = BatchConfig {
            vehicles: 30,
            requests: 20,
            enroute: 0.5,
            flexibility_s: 1800,
            seed: 7,
            ..BatchConfig::default()
        };
        let inst = generate_batch(&spec, &oracle, &sampler, &cfg).unwrap();
        assert_eq!(inst.pool().len(), 20, "{name}");
        // Requests start and end at zones (the trips file is zone to zone; zones are nodes 1..=zones).
        let zones = ridematch::network::tntp::load_dir(&root.join(name)).unwrap().zones;
        for r in inst.pool() {
            let q = inst.request(*r);
            assert!(q.origin.index() < zones && q.destination.index() < zones, "{name}");
        }
        assert!(inst.vehicles().iter().any(|v| !v.plan.is_empty()), "{name}: some vehicle is en route");
        let sol = solve(&GmoMatch::default(), &inst).unwrap();
        assert!(sol.verified, "{name}");
        assert!(check_solution(&inst, &sol, ridematch::routing::Holding::Own).ok(), "{name}");
        assert!(sol.served_count > 0, "{name}: something is served");
    }
}
