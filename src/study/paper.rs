//! The paper's experiments as one built-in sweep (`ridematch reproduce paper`): Fig. 10 (fleets
//! 210–290) and every Table 3 row for GMOMatch and Simonetto, plus Alonso-Mora and the GMOMatch options
//! (`cost=marginal`, `merge_weight=savings`, `step1=lp`) at fleets 210 and 290, each with `seeds`
//! seeds. The scenario files are those of `instances/paper/`, compiled in, so the command runs from
//! anywhere.
//!
//! `--quick` is a smoke test of the whole pipeline, not a reproduction: one seed, Fig. 10 at 210 and
//! 290 and the end points of each Table 3 sensitivity, with demand and fleet both scaled by
//! [`QUICK_SCALE`] (the same load per vehicle).
//!
//! On another network (`--network NET`) every scenario keeps its load per node: trips and fleet are
//! scaled by `nodes / 268` (the paper's Downtown Toronto has 268 nodes), the demand is the network's own
//! OD matrix when it has one (the gravity model otherwise), and the link capacities are the network's
//! own (`flow_capacity_factor = 1`: the factor 0.44 calibrates `downtown` only).

use crate::sim::scenario::OdModel;
use crate::sim::{Scenario, ScenarioFile};
use crate::study::sweep::{Grid, GridGroup, RunSpec};
use crate::Error;
use std::collections::BTreeMap;
use std::path::Path;

/// The paper's scenario files, by file name.
pub const SCENARIOS: &[(&str, &str)] = &[
    ("fig10-fleet210.toml", include_str!("../../instances/paper/fig10-fleet210.toml")),
    ("fig10-fleet230.toml", include_str!("../../instances/paper/fig10-fleet230.toml")),
    ("fig10-fleet250.toml", include_str!("../../instances/paper/fig10-fleet250.toml")),
    ("fig10-fleet270.toml", include_str!("../../instances/paper/fig10-fleet270.toml")),
    ("fig10-fleet290.toml", include_str!("../../instances/paper/fig10-fleet290.toml")),
    ("table3-s1-demand10.toml", include_str!("../../instances/paper/table3-s1-demand10.toml")),
    ("table3-s1-demand15.toml", include_str!("../../instances/paper/table3-s1-demand15.toml")),
    ("table3-s1-demand20.toml", include_str!("../../instances/paper/table3-s1-demand20.toml")),
    ("table3-s1-demand25.toml", include_str!("../../instances/paper/table3-s1-demand25.toml")),
    ("table3-s2-fleet210-cap4.toml", include_str!("../../instances/paper/table3-s2-fleet210-cap4.toml")),
    ("table3-s2-fleet210-cap6.toml", include_str!("../../instances/paper/table3-s2-fleet210-cap6.toml")),
    ("table3-s2-fleet210-cap10.toml", include_str!("../../instances/paper/table3-s2-fleet210-cap10.toml")),
    ("table3-s2-fleet230-cap4.toml", include_str!("../../instances/paper/table3-s2-fleet230-cap4.toml")),
    ("table3-s2-fleet230-cap6.toml", include_str!("../../instances/paper/table3-s2-fleet230-cap6.toml")),
    ("table3-s2-fleet230-cap10.toml", include_str!("../../instances/paper/table3-s2-fleet230-cap10.toml")),
    ("table3-s2-fleet250-cap4.toml", include_str!("../../instances/paper/table3-s2-fleet250-cap4.toml")),
    ("table3-s2-fleet250-cap6.toml", include_str!("../../instances/paper/table3-s2-fleet250-cap6.toml")),
    ("table3-s2-fleet250-cap10.toml", include_str!("../../instances/paper/table3-s2-fleet250-cap10.toml")),
    ("table3-s3-fleet170-f5.toml", include_str!("../../instances/paper/table3-s3-fleet170-f5.toml")),
    ("table3-s3-fleet170-f10.toml", include_str!("../../instances/paper/table3-s3-fleet170-f10.toml")),
    ("table3-s3-fleet190-f5.toml", include_str!("../../instances/paper/table3-s3-fleet190-f5.toml")),
    ("table3-s3-fleet190-f10.toml", include_str!("../../instances/paper/table3-s3-fleet190-f10.toml")),
    ("table3-s3-fleet210-f5.toml", include_str!("../../instances/paper/table3-s3-fleet210-f5.toml")),
    ("table3-s3-fleet210-f10.toml", include_str!("../../instances/paper/table3-s3-fleet210-f10.toml")),
    ("table3-s3-fleet230-f5.toml", include_str!("../../instances/paper/table3-s3-fleet230-f5.toml")),
    ("table3-s3-fleet230-f10.toml", include_str!("../../instances/paper/table3-s3-fleet230-f10.toml")),
];

/// The published results (Meshkani & Farooq, Table 3 and Fig. 10), as shipped in `instances/paper/`.
pub const PAPER_RESULTS_CSV: &str = include_str!("../../instances/paper/paper_results.csv");

/// The number of nodes of the paper's Downtown Toronto network (and of `downtown`).
pub const PAPER_NODES: usize = 268;

/// Demand and fleet scale of `--quick`.
pub const QUICK_SCALE: f64 = 0.25;

/// How to run the reproduction.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperConfig {
    /// Seeds per point (1, 2, …).
    pub seeds: usize,
    /// The smoke-test subset.
    pub quick: bool,
    /// Another network than `downtown` (a NET spec) and its node count and whether it has OD demand.
    pub network: Option<(String, usize, bool)>,
}

impl Default for PaperConfig {
    fn default() -> Self {
        PaperConfig { seeds: 5, quick: false, network: None }
    }
}

fn files(prefix: &str) -> Vec<String> {
    SCENARIOS.iter().map(|(f, _)| f.to_string()).filter(|f| f.starts_with(prefix)).collect()
}

fn option_set(label: &str, key: &str, value: &str) -> BTreeMap<String, toml::Value> {
    BTreeMap::from([
        ("label".to_string(), toml::Value::String(label.into())),
        (key.to_string(), toml::Value::String(value.into())),
    ])
}

/// The built-in grid.
pub fn grid(cfg: &PaperConfig) -> Grid {
    let pair = vec!["gmomatch".to_string(), "simonetto".to_string()];
    let ends = vec!["fig10-fleet210.toml".to_string(), "fig10-fleet290.toml".to_string()];
    let groups = if cfg.quick {
        vec![
            GridGroup { scenarios: ends, algorithms: pair.clone(), options: Vec::new(), seeds: None },
            GridGroup {
                scenarios: [
                    "table3-s1-demand10.toml",
                    "table3-s1-demand25.toml",
                    "table3-s2-fleet210-cap4.toml",
                    "table3-s2-fleet210-cap10.toml",
                    "table3-s3-fleet210-f5.toml",
                    "table3-s3-fleet210-f10.toml",
                ]
                .map(String::from)
                .to_vec(),
                algorithms: vec!["gmomatch".into()],
                options: Vec::new(),
                seeds: None,
            },
        ]
    } else {
        vec![
            GridGroup { scenarios: files("fig10-"), algorithms: pair.clone(), options: Vec::new(), seeds: None },
            GridGroup {
                scenarios: ends.clone(),
                algorithms: vec!["alonso-mora".into()],
                options: Vec::new(),
                seeds: None,
            },
            GridGroup {
                scenarios: ends,
                algorithms: vec!["gmomatch".into()],
                options: vec![
                    option_set("marginal", "cost", "marginal"),
                    option_set("savings", "merge_weight", "savings"),
                    option_set("lp", "step1", "lp"),
                ],
                seeds: None,
            },
            GridGroup { scenarios: files("table3-"), algorithms: pair, options: Vec::new(), seeds: None },
        ]
    };
    Grid {
        version: crate::study::sweep::GRID_VERSION,
        name: match (&cfg.network, cfg.quick) {
            (None, false) => "paper".into(),
            (None, true) => "paper-quick".into(),
            (Some((net, ..)), q) => format!("paper{}@{net}", if q { "-quick" } else { "" }),
        },
        seeds: (1..=cfg.seeds.max(1) as u64).take(if cfg.quick { 1 } else { usize::MAX }).collect(),
        groups,
    }
}

/// A built-in scenario by file name, adapted to the configuration (quick scale, another network).
///
/// # Errors
/// An unknown file name (a bug) or a scenario the adaptation makes invalid.
pub fn scenario(cfg: &PaperConfig, file: &str) -> Result<Scenario, Error> {
    let (_, text) = SCENARIOS
        .iter()
        .find(|(f, _)| *f == file)
        .ok_or_else(|| Error::internal("reproduce paper", format!("no built-in scenario '{file}'")))?;
    let mut s = ScenarioFile::parse(Path::new(file), text)?;
    let mut scale = 1.0;
    if let Some((net, nodes, has_od)) = &cfg.network {
        scale = *nodes as f64 / PAPER_NODES as f64;
        s.network = net.clone();
        s.traffic.flow_capacity_factor = 1.0;
        if *has_od {
            s.demand.od = OdModel::Network;
        }
    }
    if cfg.quick {
        scale *= QUICK_SCALE;
    }
    if cfg.quick || cfg.network.is_some() {
        s.demand.trips = s.demand.trips.map(|t| (t * scale).round());
        s.fleet.size = ((s.fleet.size as f64 * scale).round() as usize).max(1);
    }
    s.validate().map_err(|e| e.in_file(file))
}

/// The runs of the reproduction.
///
/// # Errors
/// As [`scenario`] and [`Grid::expand`].
pub fn runs(cfg: &PaperConfig) -> Result<(Grid, Vec<RunSpec>), Error> {
    let grid = grid(cfg);
    let runs = grid.expand(|f| scenario(cfg, f))?;
    Ok((grid, runs))
}
