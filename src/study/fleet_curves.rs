//! Fleet-size curves over any sweep, without I/O. The runs are grouped into **settings**: runs whose
//! scenarios are equal once `name`, `seed`, the fleet's size (and explicit start nodes, one per vehicle)
//! and the matcher are set aside stand for one city setting. Within a setting there is one **curve**
//! per algorithm and option set (label and options), and on it one **point** per fleet size: the mean
//! and 95 % confidence interval over its runs (the seeds) of each of [`INDICATORS`], and how many of its
//! runs had updates cut by a limit, solver failures, or ended at the time cap.
//!
//! A setting is named after its scenarios' names with the `fleetN` token removed (the convention is
//! `SETTING-fleetN`, e.g. `anaheim-fleet200` → `anaheim`; [`setting_stem`]); when its scenarios give
//! different stems, the stem is empty or not a plain file name, or two settings would share it, it is
//! `setting-K` (`K` its position, from 1). The files are written by [`crate::report::fleet`].

use crate::sim::events::{CsvDemand, EndReason};
use crate::sim::scenario::MatcherSection;
use crate::sim::{Scenario, ScenarioFile};
use crate::study::paper_stats::{algo_rank, option_list, stats_over, Indicator};
use crate::study::stats::MeanCi;
use crate::study::sweep::RunRecord;
use serde::Serialize;
use std::collections::BTreeMap;

/// The indicators of the curves, in the tables' column order.
pub const INDICATORS: [Indicator; 6] = [
    Indicator::ServiceRatePct,
    Indicator::WaitMin,
    Indicator::DetourMin,
    Indicator::VktKmPerVehicle,
    Indicator::TrafficSpeedKmh,
    Indicator::ComputationTimeS,
];

/// One fleet size on a curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FleetPoint {
    /// The fleet size.
    pub fleet: usize,
    /// The runs' ids, by seed.
    pub runs: Vec<String>,
    /// Their seeds, sorted.
    pub seeds: Vec<u64>,
    /// Per indicator of [`INDICATORS`] the mean and 95 % interval over the runs (`None`: no run has it).
    pub stats: Vec<Option<MeanCi>>,
    /// Runs with at least one update cut by a limit.
    pub runs_cut: usize,
    /// Runs with at least one update whose matcher could not run (the status quo kept).
    pub runs_failed: usize,
    /// Runs that ended at the time cap.
    pub runs_time_cap: usize,
}

impl FleetPoint {
    /// The mean and interval of `ind` (`None`: not one of [`INDICATORS`], or no run has it).
    pub fn get(&self, ind: Indicator) -> Option<&MeanCi> {
        INDICATORS.iter().position(|&i| i == ind).and_then(|k| self.stats[k].as_ref())
    }
}

/// The points of one algorithm and option set in a setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// The algorithm.
    pub algorithm: String,
    /// The option set's label (empty: the scenario's own options).
    pub label: String,
    /// The matcher options, `key=value`, sorted.
    pub options: Vec<String>,
    /// The points, by fleet size.
    pub points: Vec<FleetPoint>,
}

impl Curve {
    /// `algorithm`, `algorithm (label)`, or without a label `algorithm key=value …` when it has options.
    pub fn name(&self) -> String {
        match (self.label.is_empty(), self.options.is_empty()) {
            (false, _) => format!("{} ({})", self.algorithm, self.label),
            (true, true) => self.algorithm.clone(),
            (true, false) => format!("{} {}", self.algorithm, self.options.join(" ")),
        }
    }

    /// The key curves are told apart and ordered by.
    pub fn key(&self) -> CurveKey {
        (algo_rank(&self.algorithm).0, self.algorithm.clone(), self.label.clone(), self.options.clone())
    }
}

/// What curves are told apart and ordered by: the algorithm's rank ([`algo_rank`]) and name, the
/// option set's label, the options.
pub type CurveKey = (usize, String, String, Vec<String>);

/// One city setting: its scenario (less name, seed, fleet size and matcher) and its curves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setting {
    /// The setting's name (see the module docs).
    pub name: String,
    /// The scenario names of its runs, by fleet size then name, each once.
    pub scenario_names: Vec<String>,
    /// The scenario the runs share: `name` empty, `seed` 0, `fleet.size` 0, no start nodes, the default
    /// matcher (a file form: a fleet of 0 is not a scenario to run).
    pub scenario: ScenarioFile,
    /// Its fleet sizes, sorted.
    pub fleets: Vec<usize>,
    /// What its request CSV held (`demand.requests_csv`; the same for every run of the setting).
    pub requests_csv: Option<CsvDemand>,
    /// The curves, in algorithm order (GMOMatch, Simonetto, Alonso-Mora, then by name), then label.
    pub curves: Vec<Curve>,
}

/// `scenario` with what varies within a setting set aside.
fn setting_key(scenario: &Scenario) -> ScenarioFile {
    let mut s = scenario.file().clone();
    s.name.clear();
    s.seed = 0;
    s.fleet.size = 0;
    s.fleet.nodes.clear();
    s.matcher = MatcherSection::default();
    s
}

/// A scenario name with its `fleetN` token (`N` digits, between `-` or at either end) removed:
/// `anaheim-fleet200` → `anaheim`, `table3-s2-fleet210-cap4` → `table3-s2-cap4`, `tiny` → `tiny`.
///
/// ```
/// use ridematch::study::fleet_curves::setting_stem;
/// assert_eq!(setting_stem("berlin-fleet40"), "berlin");
/// assert_eq!(setting_stem("fleet5-small"), "small");
/// assert_eq!(setting_stem("fleetwood-fleet"), "fleetwood-fleet");
/// ```
pub fn setting_stem(name: &str) -> String {
    let is_fleet =
        |t: &str| t.strip_prefix("fleet").is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    name.split('-').filter(|t| !is_fleet(t)).collect::<Vec<_>>().join("-")
}

/// Whether `s` may name files: letters, digits, `_`, `-`, `.`, not starting with `.`, at most 80 long.
fn plain_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 80
        && !s.starts_with('.')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// The settings of `records` (a sweep's finished runs, in id order), in the order of their first run.
/// O(records · settings + records · log records).
pub fn fleet_curves(records: &[RunRecord]) -> Vec<Setting> {
    let mut groups: Vec<(ScenarioFile, Vec<&RunRecord>)> = Vec::new();
    for r in records {
        let key = setting_key(&r.spec.scenario);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, runs)) => runs.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    let stems: Vec<Option<String>> = groups
        .iter()
        .map(|(_, runs)| {
            let mut s: Vec<String> = runs.iter().map(|r| setting_stem(&r.spec.scenario_name)).collect();
            s.sort();
            s.dedup();
            (s.len() == 1 && plain_name(&s[0])).then(|| s.remove(0))
        })
        .collect();
    groups
        .into_iter()
        .enumerate()
        .map(|(k, (scenario, runs))| {
            let unique = stems[k].as_ref().filter(|s| stems.iter().filter(|o| o.as_ref() == Some(s)).count() == 1);
            let name = unique.cloned().unwrap_or_else(|| format!("setting-{}", k + 1));
            let mut named: Vec<(usize, &str)> =
                runs.iter().map(|r| (r.spec.scenario.fleet.size, r.spec.scenario_name.as_str())).collect();
            named.sort_unstable();
            let mut scenario_names: Vec<String> = named.into_iter().map(|(_, n)| n.to_string()).collect();
            scenario_names.dedup();
            let mut fleets: Vec<usize> = runs.iter().map(|r| r.spec.scenario.fleet.size).collect();
            fleets.sort_unstable();
            fleets.dedup();
            let requests_csv = runs.iter().find_map(|r| r.summary.requests_csv.clone());
            Setting { name, scenario_names, scenario, fleets, requests_csv, curves: curves(&runs) }
        })
        .collect()
}

/// The curves of one setting's runs.
fn curves(runs: &[&RunRecord]) -> Vec<Curve> {
    let mut by: BTreeMap<CurveKey, BTreeMap<usize, Vec<&RunRecord>>> = BTreeMap::new();
    for r in runs {
        let m = &r.spec.scenario.matcher;
        let key = (algo_rank(&m.algo).0, m.algo.clone(), r.spec.label.clone(), option_list(m));
        by.entry(key).or_default().entry(r.spec.scenario.fleet.size).or_default().push(r);
    }
    by.into_iter()
        .map(|((_, algorithm, label, options), points)| Curve {
            algorithm,
            label,
            options,
            points: points.into_iter().map(|(fleet, runs)| point(fleet, runs)).collect(),
        })
        .collect()
}

fn point(fleet: usize, mut runs: Vec<&RunRecord>) -> FleetPoint {
    runs.sort_by(|a, b| (a.spec.seed, &a.spec.id).cmp(&(b.spec.seed, &b.spec.id)));
    let count = |f: &dyn Fn(&RunRecord) -> bool| runs.iter().filter(|r| f(r)).count();
    FleetPoint {
        fleet,
        runs: runs.iter().map(|r| r.spec.id.clone()).collect(),
        seeds: runs.iter().map(|r| r.spec.seed).collect(),
        stats: stats_over(&runs, &INDICATORS),
        runs_cut: count(&|r| r.summary.updates_cut > 0),
        runs_failed: count(&|r| r.summary.updates_solver_failure > 0),
        runs_time_cap: count(&|r| r.summary.end == EndReason::TimeCap),
    }
}

/// The setting as `(what, value)` rows: network, demand (source, trips, shared share, window; for a
/// request CSV what `csv` says it held), capacity, Δ, f, dwell, traffic (mode, background, capacity
/// factors) and the end cap.
pub fn describe(s: &ScenarioFile, csv: Option<&CsvDemand>) -> Vec<(String, String)> {
    let d = &s.demand;
    let demand = if let Some(file) = &d.requests_csv {
        let counts = csv.map_or_else(String::new, |c| {
            format!(
                ": {} requests in the window, of {} kept ({} rows; dropped: {} farther than {} m from the network, \
                 {} on one node)",
                c.in_window, c.kept, c.rows, c.outside, d.snap_margin_m, c.same_node
            )
        });
        format!("the requests of `{file}` over {}–{}{counts}", d.start, d.end)
    } else if d.trip_list.is_empty() {
        format!(
            "{} OD, {} trips expected over {}–{}, {} % shared",
            format!("{:?}", d.od).to_lowercase(),
            d.trips.map_or_else(|| "–".to_string(), |t| t.to_string()),
            d.start,
            d.end,
            d.shared_share.map_or_else(|| "–".to_string(), |x| (100.0 * x).to_string())
        )
    } else {
        format!(
            "{} explicit trips ({} shared) over {}–{}",
            d.trip_list.len(),
            d.trip_list.iter().filter(|t| t.shared).count(),
            d.start,
            d.end
        )
    };
    let t = &s.traffic;
    let mut traffic = format!(
        "{}, flow capacity factor {}, storage capacity factor {}",
        format!("{:?}", t.mode).to_lowercase(),
        t.flow_capacity_factor,
        t.storage_capacity_factor
    );
    if !t.background {
        traffic.push_str(", no background traffic");
    }
    vec![
        ("network".into(), format!("`{}`", s.network)),
        ("demand".into(), demand),
        (
            "passengers per request".into(),
            if d.requests_csv.is_some() { "the CSV's".into() } else { d.pax.to_string() },
        ),
        ("capacity".into(), s.fleet.capacity.to_string()),
        ("fleet placement".into(), format!("{:?}", s.fleet.placement).to_lowercase()),
        ("Δ (update interval)".into(), format!("{} s", s.update_interval_s)),
        ("f (flexibility)".into(), format!("{} min", s.flexibility_min)),
        ("dwell".into(), format!("{} s", s.dwell_s)),
        ("traffic".into(), traffic),
        ("end cap".into(), format!("{} h after the last request", s.end_cap_h)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::sweep::{run_id, RunSpec};

    const BASE: &str = "version = 1\nnetwork = \"grid:2x2\"\n[demand]\nstart = \"07:45\"\nend = \"07:50\"\n\
                        [[demand.trip]]\ntime = \"07:46\"\norigin = 0\ndestination = 3\n[fleet]\nsize = 1\ncapacity = 4\n\
                        [matcher]\nalgo = \"status-quo\"\n";

    /// A real run's summary, to vary.
    fn base() -> (Scenario, crate::sim::Summary) {
        let sc: Scenario = crate::sim::toml_file::parse_toml(std::path::Path::new("t.toml"), BASE).expect("scenario");
        let net = crate::network::NetSpec::parse(&sc.network).and_then(|n| n.load()).expect("network");
        let m = crate::sim::scenario_matcher(&sc).expect("matcher");
        let events = crate::sim::simulate(&sc, &net, m.as_ref(), &mut crate::sim::Quiet).expect("runs");
        (sc, crate::sim::tables(&events).expect("tables").summary)
    }

    fn record(
        b: &(Scenario, crate::sim::Summary),
        name: &str,
        fleet: usize,
        algo: &str,
        seed: u64,
        cap: u32,
        service: f64,
    ) -> RunRecord {
        let mut file = b.0.file().clone();
        (file.name, file.seed, file.fleet.size, file.fleet.capacity) = (name.into(), seed, fleet, cap);
        file.matcher.algo = algo.into();
        let scenario = file.validate().expect("a valid variant");
        let mut summary = b.1.clone();
        summary.service_rate = Some(service);
        summary.updates_cut = usize::from(seed == 2);
        let id = run_id(name, algo, "", seed);
        let spec =
            RunSpec { id, scenario_name: name.into(), algorithm: algo.into(), label: String::new(), seed, scenario };
        RunRecord { spec, summary }
    }

    #[test]
    fn stems() {
        assert_eq!(setting_stem("anaheim-fleet200"), "anaheim");
        assert_eq!(setting_stem("table3-s2-fleet210-cap4"), "table3-s2-cap4");
        assert_eq!(setting_stem("fleet7"), "");
        assert_eq!(setting_stem("a-fleetx"), "a-fleetx");
        assert!(!plain_name("") && !plain_name(".x") && !plain_name("a b") && plain_name("a-b_c.1"));
    }

    #[test]
    fn groups_settings_curves_and_points() {
        let b = base();
        let records = vec![
            record(&b, "city-fleet2", 2, "simonetto", 1, 4, 0.5),
            record(&b, "city-fleet2", 2, "gmomatch", 1, 4, 0.6),
            record(&b, "city-fleet2", 2, "gmomatch", 2, 4, 0.8),
            record(&b, "city-fleet5", 5, "gmomatch", 1, 4, 1.0),
            // Another capacity: another setting; its stem is taken, so both fall back to an index.
            record(&b, "city-fleet2-x", 2, "gmomatch", 1, 6, 0.9),
            record(&b, "other", 3, "gmomatch", 1, 6, 0.9),
        ];
        let s = fleet_curves(&records);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].name.as_str(), s[0].fleets.clone()), ("city", vec![2, 5]));
        assert_eq!(s[0].scenario_names, ["city-fleet2", "city-fleet5"]);
        assert_eq!((s[1].name.as_str(), s[1].fleets.clone()), ("setting-2", vec![2, 3]));
        let names: Vec<String> = s[0].curves.iter().map(Curve::name).collect();
        assert_eq!(names, ["gmomatch", "simonetto"]);
        let p = &s[0].curves[0].points[0];
        assert_eq!((p.fleet, p.seeds.clone(), p.runs_cut, p.runs_failed, p.runs_time_cap), (2, vec![1, 2], 1, 0, 0));
        let m = p.get(Indicator::ServiceRatePct).expect("service rate");
        // 60 % and 80 %: mean 70, s = 14.142, half-width t(0.975, 1) · s / √2 = 12.7062 · 10.
        assert!((m.mean - 70.0).abs() < 1e-9 && (m.hw() - 127.062).abs() < 1e-3, "{m:?}");
        assert_eq!(s[0].curves[0].points[1].get(Indicator::ServiceRatePct).map(|m| m.half_width), Some(None));
        // Two settings with the same stem are both numbered.
        let mut again = records[..4].to_vec();
        again.push(record(&b, "city-fleet9", 9, "gmomatch", 1, 6, 1.0));
        let names: Vec<String> = fleet_curves(&again).into_iter().map(|s| s.name).collect();
        assert_eq!(names, ["setting-1", "setting-2"]);
    }
}
