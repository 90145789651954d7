//! Sweeps: a grid of scenarios × algorithms × option sets × seeds, expanded into runs with stable ids,
//! split into shards, and the records of finished runs. The files (a run's folder, resuming, merging
//! shards) live in [`crate::report::sweep`]; this module does no I/O beyond reading scenario files.
//!
//! A grid file (TOML):
//!
//! ```toml
//! version = 1
//! name = "paper"
//! seeds = [1, 2, 3, 4, 5]
//!
//! [[group]]
//! scenarios = ["fig10-fleet210.toml", "fig10-fleet290.toml"]   # relative to the grid file
//! algorithms = ["gmomatch", "simonetto"]
//!
//! [[group]]
//! scenarios = ["fig10-fleet290.toml"]
//! algorithms = ["gmomatch"]
//! options = [{ label = "savings", merge_weight = "savings" }]
//! seeds = [1]                                                    # this group only
//! ```
//!
//! Each group contributes every scenario × algorithm × option set (`options` absent: one set, the
//! scenario's own options) × seed (the group's `seeds` if given, else the grid's). A run's id is `SCENARIO-ALGORITHM[-LABEL]-sSEED`, `SCENARIO` the
//! scenario's `name` (or its file stem); ids are unique within a grid. Runs are ordered by group, then
//! scenario, algorithm, option set and seed; shard `I/N` takes the runs whose position is `I` modulo `N`.

use crate::sim::{Scenario, Summary};
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The grid format's version this build reads.
pub const GRID_VERSION: u32 = 1;

/// Largest number of runs a grid may expand to.
pub const MAX_RUNS: usize = 100_000;

/// A grid file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// [`GRID_VERSION`].
    pub version: u32,
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// The seeds every run is repeated with (each overrides the scenario's `seed`).
    pub seeds: Vec<u64>,
    /// The groups.
    #[serde(rename = "group")]
    pub groups: Vec<GridGroup>,
}

/// One `[[group]]` of a grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridGroup {
    /// Scenario files, relative to the grid file.
    pub scenarios: Vec<String>,
    /// Algorithms, as `--algo` spells them.
    pub algorithms: Vec<String>,
    /// Option sets (each with a `label`, the other keys matcher options); absent: the scenario's own.
    #[serde(default)]
    pub options: Vec<BTreeMap<String, toml::Value>>,
    /// Seeds of this group's runs, instead of the grid's `seeds` (e.g. one seed for a costly matcher).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Vec<u64>>,
}

/// One run of a sweep: a scenario with its algorithm, options and seed applied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The run's id (a folder name).
    pub id: String,
    /// The scenario's name (its `name`, or the file stem).
    pub scenario_name: String,
    /// The algorithm.
    pub algorithm: String,
    /// The option set's label (empty for the scenario's own options).
    pub label: String,
    /// The seed.
    pub seed: u64,
    /// The scenario as run (algorithm, options and seed applied).
    pub scenario: Scenario,
}

/// A finished run: what ran and its summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// What ran.
    pub spec: RunSpec,
    /// Its indicators.
    pub summary: Summary,
}

/// A shard `I/N` of a sweep (`0 ≤ I < N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard's index.
    pub index: usize,
    /// The number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N`.
    ///
    /// # Errors
    /// Not two integers, `N = 0`, or `I ≥ N`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = |msg: &str| Error::invalid("--shard", format!("'{}': {msg}", crate::error::clip(s)));
        let (i, n) = s.split_once('/').ok_or_else(|| bad("expected I/N, e.g. 0/4"))?;
        let (index, count): (usize, usize) =
            (i.parse().map_err(|_| bad("I is not an integer"))?, n.parse().map_err(|_| bad("N is not an integer"))?);
        if count == 0 || index >= count {
            return Err(bad("expected 0 ≤ I < N"));
        }
        Ok(Shard { index, count })
    }

    /// The runs of this shard, in order.
    pub fn select<'a>(&self, runs: &'a [RunSpec]) -> Vec<&'a RunSpec> {
        runs.iter().enumerate().filter(|(i, _)| i % self.count == self.index).map(|(_, r)| r).collect()
    }
}

impl Grid {
    /// Parses and checks a grid file's text.
    ///
    /// # Errors
    /// TOML errors and unknown fields with the line; a wrong version; no seed or group; an empty list.
    pub fn parse(path: &Path, text: &str) -> Result<Self, Error> {
        let grid: Grid = crate::sim::toml_file::parse_toml(path, text)?;
        let bad = |field: String, msg: &str| Err(Error::invalid(field, msg.to_string()).in_file(path));
        if grid.version != GRID_VERSION {
            return bad("version".into(), &format!("this build reads version {GRID_VERSION}, found {}", grid.version));
        }
        let check_seeds = |field: String, seeds: &[u64]| -> Result<(), Error> {
            if seeds.is_empty() {
                return Err(Error::invalid(field, "no seed").in_file(path));
            }
            if seeds.iter().collect::<BTreeSet<_>>().len() != seeds.len() {
                return Err(Error::invalid(field, "a seed is given twice").in_file(path));
            }
            Ok(())
        };
        check_seeds("seeds".into(), &grid.seeds)?;
        if grid.groups.is_empty() {
            return bad("group".into(), "no [[group]]");
        }
        for (g, group) in grid.groups.iter().enumerate() {
            if group.scenarios.is_empty() {
                return bad(format!("group[{g}].scenarios"), "empty");
            }
            if group.algorithms.is_empty() {
                return bad(format!("group[{g}].algorithms"), "empty");
            }
            if let Some(seeds) = &group.seeds {
                check_seeds(format!("group[{g}].seeds"), seeds)?;
            }
            for (k, set) in group.options.iter().enumerate() {
                match set.get("label") {
                    Some(toml::Value::String(l)) if is_label(l) => {}
                    _ => {
                        return bad(
                            format!("group[{g}].options[{k}].label"),
                            "every option set needs a label of letters, digits, '_' or '.'",
                        )
                    }
                }
            }
        }
        Ok(grid)
    }

    /// Expands the grid into its runs, reading each scenario with `read(path relative to the grid)`.
    ///
    /// # Errors
    /// A scenario `read` refuses, an option set the scenario's matcher refuses, more than [`MAX_RUNS`]
    /// runs, or two runs with one id.
    pub fn expand(&self, mut read: impl FnMut(&str) -> Result<Scenario, Error>) -> Result<Vec<RunSpec>, Error> {
        let mut runs = Vec::new();
        let mut ids = BTreeSet::new();
        for (g, group) in self.groups.iter().enumerate() {
            for file in &group.scenarios {
                let base = read(file).map_err(|e| e.within(format!("group[{g}].scenarios")))?;
                let name = if base.name.is_empty() {
                    Path::new(file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
                } else {
                    base.name.clone()
                };
                let own = [BTreeMap::new()];
                let sets: &[BTreeMap<String, toml::Value>] =
                    if group.options.is_empty() { &own } else { &group.options };
                for algo in &group.algorithms {
                    for set in sets {
                        let label = match set.get("label") {
                            Some(toml::Value::String(l)) => l.clone(),
                            _ => String::new(),
                        };
                        // The algorithm and options are checked once; the seed changes nothing they check.
                        let mut configured = base.file().clone();
                        configured.matcher.algo = algo.clone();
                        for (k, v) in set.iter().filter(|(k, _)| k.as_str() != "label") {
                            configured.matcher.options.insert(k.clone(), v.clone());
                        }
                        let field = format!(
                            "group[{g}] ({file}, {algo}{})",
                            if label.is_empty() { String::new() } else { format!(", {label}") }
                        );
                        // Validation builds the matcher, which checks the options.
                        let configured = configured.validate().map_err(|e| e.within(field.clone()))?;
                        for &seed in group.seeds.as_ref().unwrap_or(&self.seeds) {
                            let scenario = configured.clone().with_seed(seed);
                            let id = run_id(&name, algo, &label, seed);
                            if !ids.insert(id.clone()) {
                                return Err(Error::invalid(field, format!("run '{id}' appears twice in the grid")));
                            }
                            if runs.len() == MAX_RUNS {
                                return Err(Error::invalid("grid", format!("more than {MAX_RUNS} runs")));
                            }
                            runs.push(RunSpec {
                                id,
                                scenario_name: name.clone(),
                                algorithm: algo.clone(),
                                label: label.clone(),
                                seed,
                                scenario,
                            });
                        }
                    }
                }
            }
        }
        Ok(runs)
    }
}

fn is_label(s: &str) -> bool {
    !s.is_empty() && s.len() <= 40 && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
}

/// `SCENARIO-ALGORITHM[-LABEL]-sSEED`.
pub fn run_id(scenario: &str, algorithm: &str, label: &str, seed: u64) -> String {
    if label.is_empty() {
        format!("{scenario}-{algorithm}-s{seed}")
    } else {
        format!("{scenario}-{algorithm}-{label}-s{seed}")
    }
}
