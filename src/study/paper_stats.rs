//! The reproduction of Meshkani & Farooq's Fig. 10 and Table 3 from sweep records, without I/O: which
//! paper point a scenario stands for (from its name), the published values (`paper_results.csv`'s
//! text, parsed), and per (scenario, algorithm, label) the mean and 95 % confidence interval over seeds
//! of every indicator. The claims and their verdicts are [`crate::study::paper_claims`]; the files
//! [`crate::report::paper`].

use crate::sim::events::EndReason;
use crate::sim::scenario::MatcherSection;
use crate::sim::Summary;
use crate::study::stats::MeanCi;
use crate::study::sweep::RunRecord;
use crate::Error;
use serde::Serialize;
use std::collections::BTreeMap;

/// An indicator of [`Summary`] as the report shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum Indicator {
    /// Service rate, percent.
    ServiceRatePct,
    /// Kilometres per shared vehicle.
    VktKmPerVehicle,
    /// Mean detour, minutes.
    DetourMin,
    /// Mean wait, minutes.
    WaitMin,
    /// Mean private trip time, minutes.
    TrafficTravelTimeMin,
    /// Mean traffic speed, km/h.
    TrafficSpeedKmh,
    /// Assignments per shared vehicle.
    AssignmentsPerVehicle,
    /// Cost-calculation time per update, seconds.
    CostTimeS,
    /// Solution time per update, seconds.
    SolutionTimeS,
    /// Cost-calculation plus solution time per update, seconds.
    ComputationTimeS,
}

impl Indicator {
    /// Every indicator, in the report's column order.
    pub const ALL: [Indicator; 10] = [
        Indicator::ServiceRatePct,
        Indicator::VktKmPerVehicle,
        Indicator::DetourMin,
        Indicator::WaitMin,
        Indicator::TrafficTravelTimeMin,
        Indicator::TrafficSpeedKmh,
        Indicator::AssignmentsPerVehicle,
        Indicator::CostTimeS,
        Indicator::SolutionTimeS,
        Indicator::ComputationTimeS,
    ];

    /// The indicators of the simulation itself: the same bytes for the same runs, on any machine.
    pub const SIMULATED: [Indicator; 7] = [
        Indicator::ServiceRatePct,
        Indicator::VktKmPerVehicle,
        Indicator::DetourMin,
        Indicator::WaitMin,
        Indicator::TrafficTravelTimeMin,
        Indicator::TrafficSpeedKmh,
        Indicator::AssignmentsPerVehicle,
    ];

    /// The matcher's measured (wall-clock) times: they differ from run to run and machine to machine.
    pub const WALL_CLOCK: [Indicator; 3] =
        [Indicator::CostTimeS, Indicator::SolutionTimeS, Indicator::ComputationTimeS];

    /// Whether the indicator is a measured time ([`Indicator::WALL_CLOCK`]).
    pub fn is_wall_clock(self) -> bool {
        Indicator::WALL_CLOCK.contains(&self)
    }

    /// The CSV column stem, e.g. `service_rate_pct`.
    pub fn key(self) -> &'static str {
        match self {
            Indicator::ServiceRatePct => "service_rate_pct",
            Indicator::VktKmPerVehicle => "vkt_km_per_vehicle",
            Indicator::DetourMin => "detour_min",
            Indicator::WaitMin => "wait_min",
            Indicator::TrafficTravelTimeMin => "traffic_travel_time_min",
            Indicator::TrafficSpeedKmh => "traffic_speed_kmh",
            Indicator::AssignmentsPerVehicle => "assignments_per_vehicle",
            Indicator::CostTimeS => "cost_time_s_per_update",
            Indicator::SolutionTimeS => "solution_time_s_per_update",
            Indicator::ComputationTimeS => "computation_time_s_per_update",
        }
    }

    /// A label with the unit, e.g. `service rate (%)`.
    pub fn label(self) -> &'static str {
        match self {
            Indicator::ServiceRatePct => "service rate (%)",
            Indicator::VktKmPerVehicle => "VKT (km per vehicle)",
            Indicator::DetourMin => "detour (min)",
            Indicator::WaitMin => "wait (min)",
            Indicator::TrafficTravelTimeMin => "traffic travel time (min)",
            Indicator::TrafficSpeedKmh => "traffic speed (km/h)",
            Indicator::AssignmentsPerVehicle => "assignments per vehicle",
            Indicator::CostTimeS => "cost time per update (s)",
            Indicator::SolutionTimeS => "solution time per update (s)",
            Indicator::ComputationTimeS => "computation time per update (s)",
        }
    }

    /// Decimals shown in the Markdown tables.
    pub fn digits(self) -> usize {
        match self {
            Indicator::ServiceRatePct | Indicator::TrafficSpeedKmh => 1,
            Indicator::CostTimeS | Indicator::SolutionTimeS | Indicator::ComputationTimeS => 4,
            _ => 2,
        }
    }

    /// The indicator's value in a run (`None`: the run has none, e.g. traffic indicators with traffic off).
    pub fn of(self, s: &Summary) -> Option<f64> {
        match self {
            Indicator::ServiceRatePct => s.service_rate.map(|r| 100.0 * r),
            Indicator::VktKmPerVehicle => Some(s.vkt_km_per_vehicle),
            Indicator::DetourMin => Some(s.detour_min),
            Indicator::WaitMin => Some(s.wait_min),
            Indicator::TrafficTravelTimeMin => s.traffic_travel_time_min,
            Indicator::TrafficSpeedKmh => s.traffic_speed_kmh,
            Indicator::AssignmentsPerVehicle => Some(s.assignments_per_vehicle),
            Indicator::CostTimeS => Some(s.cost_time_s_per_update),
            Indicator::SolutionTimeS => Some(s.solution_time_s_per_update),
            Indicator::ComputationTimeS => Some(s.cost_time_s_per_update + s.solution_time_s_per_update),
        }
    }
}

/// The point of the paper a scenario stands for, read from its name: `fig10-fleetF`,
/// `table3-s1-demandD`, `table3-s2-fleetF-capC`, `table3-s3-fleetF-fM` (the names of
/// `instances/paper/`). A scaled-down copy with the same name stands for the same point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum PaperPoint {
    /// Fig. 10 at fleet `fleet` (demand 25 %, capacity 4, f = 5 min, Δ = 30 s).
    Fig10 {
        /// Fleet size.
        fleet: u32,
    },
    /// Table 3, scenario 1 (demand), fleet 150, capacity 6.
    Demand {
        /// Shared demand, percent of all trips.
        demand_pct: u32,
    },
    /// Table 3, scenario 2 (capacity), demand 25 %.
    Capacity {
        /// Fleet size.
        fleet: u32,
        /// Vehicle capacity.
        cap: u32,
    },
    /// Table 3, scenario 3 (flexibility), demand 25 %, capacity 6.
    Flexibility {
        /// Fleet size.
        fleet: u32,
        /// Flexibility, minutes.
        f_min: u32,
    },
}

impl PaperPoint {
    /// The point a scenario name stands for, or `None` for another name.
    ///
    /// ```
    /// use ridematch::study::paper_stats::PaperPoint;
    /// assert_eq!(PaperPoint::parse("table3-s2-fleet230-cap10"), Some(PaperPoint::Capacity { fleet: 230, cap: 10 }));
    /// assert_eq!(PaperPoint::parse("fig10-fleet290"), Some(PaperPoint::Fig10 { fleet: 290 }));
    /// assert_eq!(PaperPoint::parse("fig10-fleet290-x"), None);
    /// ```
    pub fn parse(name: &str) -> Option<Self> {
        let num = |s: &str, prefix: &str| s.strip_prefix(prefix).and_then(|n| n.parse::<u32>().ok());
        let parts: Vec<&str> = name.split('-').collect();
        match parts.as_slice() {
            ["fig10", f] => Some(PaperPoint::Fig10 { fleet: num(f, "fleet")? }),
            ["table3", "s1", d] => Some(PaperPoint::Demand { demand_pct: num(d, "demand")? }),
            ["table3", "s2", f, c] => Some(PaperPoint::Capacity { fleet: num(f, "fleet")?, cap: num(c, "cap")? }),
            ["table3", "s3", f, m] => Some(PaperPoint::Flexibility { fleet: num(f, "fleet")?, f_min: num(m, "f")? }),
            _ => None,
        }
    }

    /// The scenario name of this point (the inverse of [`PaperPoint::parse`]).
    pub fn name(&self) -> String {
        match *self {
            PaperPoint::Fig10 { fleet } => format!("fig10-fleet{fleet}"),
            PaperPoint::Demand { demand_pct } => format!("table3-s1-demand{demand_pct}"),
            PaperPoint::Capacity { fleet, cap } => format!("table3-s2-fleet{fleet}-cap{cap}"),
            PaperPoint::Flexibility { fleet, f_min } => format!("table3-s3-fleet{fleet}-f{f_min}"),
        }
    }
}

/// One row of `paper_results.csv`: a published result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperRow {
    /// `table3` or `fig10`.
    pub source: String,
    /// Table 3's scenario (`1`, `2`, `3`) or `fleet` for Fig. 10.
    pub scenario: String,
    /// The algorithm (`gmomatch`, `simonetto`).
    pub algorithm: String,
    /// Fleet size.
    pub fleet: u32,
    /// Shared demand, percent.
    pub demand_pct: u32,
    /// Flexibility, minutes.
    pub f_min: u32,
    /// Update interval, seconds.
    pub delta_s: u32,
    /// Vehicle capacity.
    pub cap: u32,
    /// The published values, by indicator (only those the paper gives). The cost and solution times
    /// are Table 3's columns as printed: the paper does not say per what they are (its Fig. 10h gives
    /// times per call), so they are shown, never judged.
    pub values: BTreeMap<Indicator, f64>,
}

impl PaperRow {
    /// The paper point of the row.
    pub fn point(&self) -> Option<PaperPoint> {
        match (self.source.as_str(), self.scenario.as_str()) {
            ("fig10", _) => Some(PaperPoint::Fig10 { fleet: self.fleet }),
            ("table3", "1") => Some(PaperPoint::Demand { demand_pct: self.demand_pct }),
            ("table3", "2") => Some(PaperPoint::Capacity { fleet: self.fleet, cap: self.cap }),
            ("table3", "3") => Some(PaperPoint::Flexibility { fleet: self.fleet, f_min: self.f_min }),
            _ => None,
        }
    }

    /// The published value of `ind`, if the paper gives one.
    pub fn value(&self, ind: Indicator) -> Option<f64> {
        self.values.get(&ind).copied()
    }
}

/// The indicator columns of `paper_results.csv`, in order after `cap`: every indicator but the
/// assignments and the computation time, which Table 3 does not give.
fn paper_columns() -> Vec<Indicator> {
    Indicator::ALL
        .into_iter()
        .filter(|&i| !matches!(i, Indicator::AssignmentsPerVehicle | Indicator::ComputationTimeS))
        .collect()
}

/// Parses `paper_results.csv`'s text (`#` lines are comments; the header is the first comment line
/// starting `# source,`): `source,scenario,algorithm,fleet,demand_pct,f_min,delta_s,cap` and the eight
/// indicators, empty where the paper gives none. `file` names the text in errors.
///
/// # Errors
/// A row with another number of fields, or a field that is not a number, with its line.
pub fn parse_paper_results(file: &str, text: &str) -> Result<Vec<PaperRow>, Error> {
    let columns = paper_columns();
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |msg: String| Error::Parse { path: file.into(), line: i + 1, msg };
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 8 + columns.len() {
            return Err(bad(format!("{} fields, expected {}", f.len(), 8 + columns.len())));
        }
        let int =
            |k: usize| f[k].parse::<u32>().map_err(|_| bad(format!("field {}: '{}' is not an integer", k + 1, f[k])));
        let mut values = BTreeMap::new();
        for (k, ind) in columns.iter().enumerate() {
            let cell = f[8 + k];
            if !cell.is_empty() {
                let v = cell.parse::<f64>().ok().filter(|v| v.is_finite());
                values.insert(*ind, v.ok_or_else(|| bad(format!("field {}: '{cell}' is not a number", 9 + k)))?);
            }
        }
        rows.push(PaperRow {
            source: f[0].to_string(),
            scenario: f[1].to_string(),
            algorithm: f[2].to_string(),
            fleet: int(3)?,
            demand_pct: int(4)?,
            f_min: int(5)?,
            delta_s: int(6)?,
            cap: int(7)?,
            values,
        });
    }
    Ok(rows)
}

/// The published row of `algorithm` at `point`, if any.
pub fn paper_row<'a>(rows: &'a [PaperRow], point: PaperPoint, algorithm: &str) -> Option<&'a PaperRow> {
    rows.iter().find(|r| r.point() == Some(point) && r.algorithm == algorithm)
}

/// The setting a group ran with (from its first record's scenario; the seeds are the only difference).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setup {
    /// Fleet size.
    pub fleet: usize,
    /// Vehicle capacity.
    pub capacity: u32,
    /// Flexibility, minutes.
    pub flexibility_min: f64,
    /// Update interval, seconds.
    pub update_interval_s: i64,
    /// Expected trips in the loading window, private and shared.
    pub trips: f64,
    /// The shared share of the trips.
    pub shared_share: f64,
    /// The matcher options, `key=value`, sorted.
    pub options: Vec<String>,
}

impl Setup {
    /// Whether the setting is the one the paper point describes (fleet, capacity, flexibility, demand
    /// share and the paper's 5,487 trips); `false` for a scaled-down copy.
    pub fn matches(&self, point: PaperPoint) -> bool {
        let (fleet, cap, f, demand) = match point {
            PaperPoint::Fig10 { fleet } => (fleet, 4, 5, 25),
            PaperPoint::Demand { demand_pct } => (150, 6, 5, demand_pct),
            PaperPoint::Capacity { fleet, cap } => (fleet, cap, 5, 25),
            PaperPoint::Flexibility { fleet, f_min } => (fleet, 6, f_min, 25),
        };
        self.fleet == fleet as usize
            && self.capacity == cap
            && (self.flexibility_min - f64::from(f)).abs() < 1e-9
            && (100.0 * self.shared_share - f64::from(demand)).abs() < 1e-6
            && (self.trips - PAPER_TRIPS).abs() < 0.5
    }

    /// A short description, e.g. `fleet 210, cap 4, f 5 min, 25 % of 5487 trips, Δ 30 s`.
    pub fn describe(&self) -> String {
        format!(
            "fleet {}, cap {}, f {} min, {} % of {} trips, Δ {} s",
            self.fleet,
            self.capacity,
            self.flexibility_min,
            100.0 * self.shared_share,
            self.trips,
            self.update_interval_s
        )
    }
}

/// The paper's demand: 5,487 trips over 7:45–8:00.
pub const PAPER_TRIPS: f64 = 5487.0;

/// The runs of one (scenario, algorithm, label) over its seeds, summarised.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    /// The scenario's name.
    pub scenario_name: String,
    /// The algorithm.
    pub algorithm: String,
    /// The option set's label (empty: the scenario's own options).
    pub label: String,
    /// The paper point the name stands for.
    pub point: Option<PaperPoint>,
    /// The seeds, sorted.
    pub seeds: Vec<u64>,
    /// The setting.
    pub setup: Setup,
    /// Per indicator (in [`Indicator::ALL`] order) the mean and 95 % interval over seeds (`None`: no
    /// run has the indicator).
    pub stats: Vec<Option<MeanCi>>,
}

impl Group {
    /// The mean and interval of `ind`.
    pub fn get(&self, ind: Indicator) -> Option<&MeanCi> {
        self.stats[Indicator::ALL.iter().position(|&i| i == ind).expect("every indicator is listed")].as_ref()
    }

    /// `algorithm` or `algorithm (label)`.
    pub fn variant(&self) -> String {
        if self.label.is_empty() {
            self.algorithm.clone()
        } else {
            format!("{} ({})", self.algorithm, self.label)
        }
    }

    /// The name the gap study gives this algorithm and options: the algorithm, then each option as
    /// ` key=value` (e.g. `gmomatch cost=marginal`).
    pub fn gap_name(&self) -> String {
        std::iter::once(self.algorithm.clone()).chain(self.setup.options.iter().cloned()).collect::<Vec<_>>().join(" ")
    }

    /// Whether this is the paper's own algorithm setting (no option set label).
    pub fn is_plain(&self, algorithm: &str) -> bool {
        self.algorithm == algorithm && self.label.is_empty()
    }
}

/// Groups `records` by (scenario name, algorithm, label), sorted by that key, and summarises each
/// indicator over the seeds: mean and 95 % half-width (Student t, `n − 1` degrees of freedom; none
/// for one seed). O(records · log records).
pub fn aggregate(records: &[RunRecord]) -> Vec<Group> {
    let mut by: BTreeMap<(&str, &str, &str), Vec<&RunRecord>> = BTreeMap::new();
    for r in records {
        by.entry((&r.spec.scenario_name, &r.spec.algorithm, &r.spec.label)).or_default().push(r);
    }
    by.into_iter()
        .map(|((scenario, algorithm, label), mut runs)| {
            runs.sort_by_key(|r| r.spec.seed);
            let sc = &runs[0].spec.scenario;
            let setup = Setup {
                fleet: sc.fleet.size,
                capacity: sc.fleet.capacity,
                flexibility_min: sc.flexibility_min,
                update_interval_s: sc.update_interval_s,
                trips: sc.demand.trips.unwrap_or(sc.demand.trip_list.len() as f64),
                shared_share: sc.demand.shared_share.unwrap_or_else(|| {
                    sc.demand.trip_list.iter().filter(|t| t.shared).count() as f64
                        / sc.demand.trip_list.len().max(1) as f64
                }),
                options: option_list(&sc.matcher),
            };
            let stats = stats_over(&runs, &Indicator::ALL);
            Group {
                scenario_name: scenario.to_string(),
                algorithm: algorithm.to_string(),
                label: label.to_string(),
                point: PaperPoint::parse(scenario),
                seeds: runs.iter().map(|r| r.spec.seed).collect(),
                setup,
                stats,
            }
        })
        .collect()
}

/// A matcher option's value as `--set` writes it (strings without quotes).
fn option_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A matcher's options as `key=value`, sorted by key.
pub fn option_list(m: &MatcherSection) -> Vec<String> {
    m.options.iter().map(|(k, v)| format!("{k}={}", option_text(v))).collect()
}

/// Per indicator of `inds` (in order) the mean and 95 % interval over `runs` (`None`: no run has it).
pub fn stats_over(runs: &[&RunRecord], inds: &[Indicator]) -> Vec<Option<MeanCi>> {
    inds.iter().map(|ind| MeanCi::of(&runs.iter().filter_map(|r| ind.of(&r.summary)).collect::<Vec<_>>())).collect()
}

/// The algorithms' order in tables and figures: the paper's two, Alonso-Mora, then the rest by name.
pub fn algo_rank(a: &str) -> (usize, &str) {
    match a {
        "gmomatch" => (0, a),
        "simonetto" => (1, a),
        "alonso-mora" => (2, a),
        _ => (3, a),
    }
}

/// A run the report lists: it hit the time cap, had updates cut by a limit, or a solver failure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunIssue {
    /// The run's id.
    pub id: String,
    /// What happened, e.g. `end = time_cap (4 requests unfinished)`.
    pub what: Vec<String>,
}

/// The runs with `end = time_cap`, updates cut by limits, or solver failures, in id order.
pub fn run_issues(records: &[RunRecord]) -> Vec<RunIssue> {
    let mut out: Vec<RunIssue> = records
        .iter()
        .filter_map(|r| {
            let s = &r.summary;
            let mut what = Vec::new();
            if s.end == EndReason::TimeCap {
                what.push(format!("end = time_cap ({} requests unfinished)", s.requests_unfinished));
            }
            if s.updates_cut > 0 {
                what.push(format!("{} of {} updates cut by a limit", s.updates_cut, s.updates));
            }
            if s.updates_solver_failure > 0 {
                what.push(format!("{} updates with a solver failure (status quo kept)", s.updates_solver_failure));
            }
            (!what.is_empty()).then(|| RunIssue { id: r.spec.id.clone(), what })
        })
        .collect();
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for p in [
            PaperPoint::Fig10 { fleet: 210 },
            PaperPoint::Demand { demand_pct: 15 },
            PaperPoint::Capacity { fleet: 250, cap: 6 },
            PaperPoint::Flexibility { fleet: 170, f_min: 10 },
        ] {
            assert_eq!(PaperPoint::parse(&p.name()), Some(p));
        }
        assert_eq!(PaperPoint::parse("table3-s1-demandX"), None);
        assert_eq!(PaperPoint::parse("my-scenario"), None);
    }

    #[test]
    fn parses_the_published_rows() {
        let text =
            "# c\n# source,...\ntable3,2,gmomatch,210,25,5,60,10,100.00,6.66,11.47,4.22,10.79,23.52,1224,0.328\n\
                    fig10,fleet,simonetto,290,25,5,30,4,72.13,,,,,,,\n";
        let rows = parse_paper_results("p.csv", text).expect("parses");
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].point(), Some(PaperPoint::Capacity { fleet: 210, cap: 10 }));
        assert_eq!(rows[0].value(Indicator::SolutionTimeS), Some(0.328));
        assert_eq!(rows[1].point(), Some(PaperPoint::Fig10 { fleet: 290 }));
        assert_eq!(
            (rows[1].value(Indicator::ServiceRatePct), rows[1].value(Indicator::VktKmPerVehicle)),
            (Some(72.13), None)
        );
        let err = parse_paper_results("p.csv", "table3,1,gmomatch,150\n").unwrap_err();
        assert!(err.to_string().contains("p.csv:1"), "{err}");
    }
}
