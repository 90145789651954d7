//! The TNTP city scenarios of `instances/cities/`: every file follows the `SETTING-fleetN` convention
//! of `ridematch report fleet` with the setting the docs state, the grid expands to its 90 runs, and,
//! with the shared data beside the clone, each network loads with the OD matrix the demand was taken
//! from, and a Berlin run drives at a plausible speed. Without the data the last two skip outside CI
//! and fail in CI.

use ridematch::network::NetSpec;
use ridematch::sim::scenario::OdModel;
use ridematch::sim::Scenario;
use ridematch::study::fleet_curves::setting_stem;
use ridematch::study::sweep::Grid;
use std::path::{Path, PathBuf};

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("instances/cities")
}

/// Every scenario file, sorted.
fn scenarios() -> Vec<(PathBuf, Scenario)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("tntp.toml"))
        .collect();
    files.sort();
    files.into_iter().map(|p| (p.clone(), Scenario::load(&p).unwrap())).collect()
}

#[test]
fn scenario_files_follow_the_fleet_convention() {
    let all = scenarios();
    assert_eq!(all.len(), 10);
    for (path, sc) in &all {
        let stem = path.file_stem().unwrap().to_string_lossy();
        assert_eq!(sc.name, stem, "{}", path.display());
        let setting = setting_stem(&sc.name);
        assert!(["anaheim", "berlin"].contains(&setting.as_str()), "{}", sc.name);
        assert_eq!(sc.name, format!("{setting}-fleet{}", sc.fleet.size));
        assert_eq!((sc.fleet.capacity, sc.update_interval_s, sc.flexibility_min), (4, 30, 5.0), "{}", sc.name);
        assert_eq!((sc.demand.od, sc.demand.shared_share), (OdModel::Network, Some(0.25)), "{}", sc.name);
        assert!(sc.network.starts_with("tntp:") && sc.network.contains("shared/data/tntp/"), "{}", sc.network);
    }
    for setting in ["anaheim", "berlin"] {
        let fleets: Vec<usize> =
            all.iter().filter(|(_, s)| setting_stem(&s.name) == setting).map(|(_, s)| s.fleet.size).collect();
        assert_eq!(fleets.len(), 5, "{setting}: five fleet sizes");
    }
}

#[test]
fn the_grid_expands_to_every_run() {
    let path = folder().join("tntp.toml");
    let grid = Grid::parse(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
    let runs = grid.expand(|f| Scenario::load(&folder().join(f))).unwrap();
    assert_eq!(runs.len(), 90);
    let am = runs.iter().filter(|r| r.algorithm == "alonso-mora").count();
    assert_eq!(am, 30);
    assert!(runs.iter().filter(|r| r.algorithm == "alonso-mora").all(|r| r.label == "trips200"));
}

/// The scenarios' data, or `None` (with a note) outside CI when `../shared` is missing.
fn with_data(test: &str) -> Option<Vec<(PathBuf, Scenario)>> {
    let all = scenarios();
    let missing: Vec<String> = all
        .iter()
        .filter_map(|(_, s)| {
            let dir = s.network.trim_start_matches("tntp:").split('?').next().unwrap().to_string();
            (!Path::new(&dir).is_dir()).then_some(dir)
        })
        .collect();
    if missing.is_empty() {
        return Some(all);
    }
    assert!(std::env::var_os("CI").is_none(), "CI is set but the TNTP data {} is missing", missing[0]);
    eprintln!("skipping {test}: no TNTP data at {}", missing[0]);
    None
}

#[test]
fn each_city_loads_with_the_od_matrix_its_demand_is_taken_from() {
    let Some(all) = with_data("each_city_loads_with_the_od_matrix_its_demand_is_taken_from") else { return };
    let mut seen = std::collections::BTreeSet::new();
    for (_, sc) in all {
        if !seen.insert(sc.network.clone()) {
            continue;
        }
        let loaded = NetSpec::parse(&sc.network).unwrap().load().unwrap();
        let od = loaded.od.as_ref().expect("an OD matrix");
        let total = od.total();
        // The file's total read as one hour, over the 15-minute window.
        assert_eq!((sc.demand.start.as_str(), sc.demand.end.as_str()), ("07:45", "08:00"));
        assert_eq!(sc.demand.trips, Some((total / 4.0).round()), "{}", sc.network);
    }
    assert_eq!(seen.len(), 2);
}

#[test]
fn berlin_drives_at_a_plausible_speed() {
    let Some(all) = with_data("berlin_drives_at_a_plausible_speed") else { return };
    let (_, sc) = all.into_iter().find(|(_, s)| s.name == "berlin-fleet30").expect("berlin-fleet30");
    let net = sc.load_network().unwrap();
    let matcher = ridematch::sim::scenario_matcher(&sc).unwrap();
    let events = ridematch::sim::simulate(&sc, &net, matcher.as_ref(), &mut ridematch::sim::Quiet).unwrap();
    let s = ridematch::sim::tables(&events).unwrap().summary;
    // Calibrated to 21.5-23.5 km/h over seeds 1-3 (the file's comment); one seed, a wider band.
    let speed = s.traffic_speed_kmh.unwrap();
    assert!((15.0..=30.0).contains(&speed), "{speed} km/h");
    assert!(s.service_rate.unwrap() > 0.5, "{:?}", s.service_rate);
}
