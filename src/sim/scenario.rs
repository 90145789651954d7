//! Scenario files: everything a simulation run needs, as a versioned TOML document.
//!
//! Every field is documented in `docs/scenarios.md`; unknown fields are refused with the file, the line
//! and the field. [`ScenarioFile`] is the document as written; [`ScenarioFile::validate`] checks every
//! value and makes the [`Scenario`] a run takes, so a run never starts on a scenario it cannot finish,
//! whether it came from a file, from `--set` items ([`ScenarioFile::set`]) or from code.

use crate::ids::NodeId;
use crate::matching::Algorithm;
use crate::network::TravelTimes;
use crate::sim::demand::Trip;
use crate::sim::traffic::{BprParams, QueueParams, TrafficMode};
use crate::units::Seconds;
use crate::{short_number, Error};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The scenario format's version this build reads.
pub const SCENARIO_VERSION: u32 = 1;

/// Largest fleet a scenario may ask for.
pub const MAX_FLEET: usize = 100_000;

/// Largest expected trip count a scenario may ask for: a million, which `downtown` runs in 4 minutes
/// and 760 MB (gridlocked, to the time cap; docs/scenarios.md); 5 million did not finish in reasonable
/// time.
pub const MAX_TRIPS: f64 = 1_000_000.0;

/// A scenario file as written: the TOML document's fields, not yet checked. What the event log's `start`
/// event and a run's summary hold (through [`Scenario`], which serializes as its file form).
///
/// [`ScenarioFile::validate`] checks it and makes the [`Scenario`] a run takes; [`ScenarioFile::set`]
/// changes one key as `--set KEY=VALUE` does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// The format's version, [`SCENARIO_VERSION`].
    pub version: u32,
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// The NET spec: `downtown`, `grid:RxC`, `tntp:DIR[?time=..&length=..]` or `osmnx:FILE`. A relative
    /// `DIR` or `FILE` is taken relative to the scenario file's folder.
    #[serde(default = "default_network")]
    pub network: String,
    /// The seed of demand, fleet placement and every random choice.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The update interval Δ, seconds.
    #[serde(default = "default_update")]
    pub update_interval_s: Seconds,
    /// The flexibility `f`, minutes: `q_r = e_r + f`, `l_r = e_r + H_r + f`.
    #[serde(default = "default_flexibility")]
    pub flexibility_min: f64,
    /// Dwell at every stop, seconds.
    #[serde(default)]
    pub dwell_s: Seconds,
    /// Simulated hours after the last reveal at which a run that has not finished is stopped.
    #[serde(default = "default_end_cap")]
    pub end_cap_h: f64,
    /// Where the requests come from.
    pub demand: DemandSection,
    /// The shared fleet.
    pub fleet: FleetSection,
    /// The matcher called at every update.
    #[serde(default)]
    pub matcher: MatcherSection,
    /// The link model and background traffic.
    #[serde(default)]
    pub traffic: TrafficSection,
}

/// The OD model of a scenario's demand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OdModel {
    /// The network's own OD matrix (TNTP trips).
    Network,
    /// The gravity model of `ridematch generate` (origins spread, destinations on a business district).
    Gravity,
    /// Origins and destinations uniform over the through nodes.
    Uniform,
}

/// `[demand]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemandSection {
    /// The OD model.
    #[serde(default = "default_od")]
    pub od: OdModel,
    /// The gravity model's decay scale, seconds (only with `od = "gravity"`).
    #[serde(default = "default_gravity_scale")]
    pub gravity_scale_s: f64,
    /// Expected number of trips (shared and private) over the loading window. Required unless
    /// `[[demand.trip]]` lists the trips, and then refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trips: Option<f64>,
    /// Share of the trips that ride share, in `[0, 1]`. Required unless `[[demand.trip]]` lists the
    /// trips, and then refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shared_share: Option<f64>,
    /// Start of the loading window, `HH:MM` or `HH:MM:SS`.
    #[serde(default = "default_start")]
    pub start: String,
    /// End of the loading window, `HH:MM` or `HH:MM:SS`; when the trips are drawn, a whole number of
    /// slices after `start`.
    #[serde(default = "default_end")]
    pub end: String,
    /// Slice length, minutes (the paper's 5).
    #[serde(default = "default_slice")]
    pub slice_min: f64,
    /// Relative weight of each slice (empty: equal weights).
    #[serde(default)]
    pub slice_weights: Vec<f64>,
    /// Passengers per shared request (drawn or listed trips; a request CSV gives its own).
    #[serde(default = "default_pax")]
    pub pax: u32,
    /// Explicit trips (`[[demand.trip]]`), for hand-made scenarios. When the list is not empty the run
    /// uses exactly these trips and draws none: `trips`, `shared_share` and `slice_weights` must then
    /// be absent, and `od`, `gravity_scale_s` and `slice_min` are ignored. Trip ids follow request
    /// time, then the order in the file.
    #[serde(default, rename = "trip", skip_serializing_if = "Vec::is_empty")]
    pub trip_list: Vec<TripEntry>,
    /// A request CSV (`request_id,o_lat,o_lon,d_lat,d_lon,departure_time,passengers`, see
    /// [`crate::network::requests_csv`]) whose requests in the loading window are the shared demand,
    /// each with its own passenger count; it needs an `osmnx:` network (the coordinates are snapped to
    /// its nodes). A relative path is taken relative to the scenario file's folder. With it, `trips`,
    /// `shared_share`, `slice_weights`, `pax` and `[[demand.trip]]` must be absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requests_csv: Option<String>,
    /// Largest distance from a request's coordinates to its nearest node, metres (only with
    /// `requests_csv`); requests farther away are dropped and counted.
    #[serde(default = "default_snap_margin", skip_serializing_if = "is_default_snap_margin")]
    pub snap_margin_m: f64,
}

/// One explicit trip of `[[demand.trip]]`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TripEntry {
    /// Request (departure) time, `HH:MM` or `HH:MM:SS`, within the loading window
    /// (`demand.start` ≤ time < `demand.end`).
    pub time: String,
    /// Origin node (0-based index in the network).
    pub origin: u32,
    /// Destination node, another than the origin and reachable from it.
    pub destination: u32,
    /// Whether the trip rides share; otherwise it drives as private background traffic.
    #[serde(default = "default_true")]
    pub shared: bool,
}

/// Where the fleet starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// At nodes drawn in proportion to the shared demand's origins.
    Demand,
    /// At nodes drawn uniformly among the through nodes.
    Uniform,
}

/// `[fleet]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetSection {
    /// Number of shared vehicles.
    pub size: usize,
    /// Seats per vehicle.
    pub capacity: u32,
    /// Initial positions.
    #[serde(default = "default_placement")]
    pub placement: Placement,
    /// Explicit start nodes, one per vehicle (0-based node indices); when given, `placement` is
    /// ignored. Empty is absent; a file that writes `nodes = []` is refused.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "non_empty_nodes")]
    pub nodes: Vec<u32>,
}

/// `[matcher]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatcherSection {
    /// The algorithm, as `--algo` spells it.
    #[serde(default = "default_algo")]
    pub algo: String,
    /// Its options, as `--set KEY=VALUE` takes them.
    #[serde(default)]
    pub options: BTreeMap<String, toml::Value>,
    /// Whether the matcher's wall-clock limits apply (otherwise only its deterministic caps do, and the
    /// run is reproducible).
    #[serde(default)]
    pub wall_clock_limits: bool,
    /// A wall-clock budget per matcher call, seconds (only with `wall_clock_limits = true`): it caps the
    /// matcher's own wall-clock limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget_s: Option<f64>,
}

impl Default for MatcherSection {
    fn default() -> Self {
        MatcherSection { algo: default_algo(), options: BTreeMap::new(), wall_clock_limits: false, budget_s: None }
    }
}

/// `[traffic]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrafficSection {
    /// The link model.
    #[serde(default)]
    pub mode: TrafficMode,
    /// Whether the private share of the demand drives as background traffic (ignored with `off`).
    #[serde(default = "default_true")]
    pub background: bool,
    /// Scales every link's flow capacity (MATSim's `flowCapacityFactor`).
    #[serde(default = "default_one")]
    pub flow_capacity_factor: f64,
    /// Scales every link's storage capacity (MATSim's `storageCapacityFactor`).
    #[serde(default = "default_one")]
    pub storage_capacity_factor: f64,
    /// The routing agent's averaging window, seconds (0: the update interval Δ).
    #[serde(default)]
    pub estimate_window_s: Seconds,
    /// `queue` parameters.
    #[serde(default)]
    pub queue: QueueParams,
    /// `bpr` parameters.
    #[serde(default)]
    pub bpr: BprParams,
}

impl Default for TrafficSection {
    fn default() -> Self {
        TrafficSection {
            mode: TrafficMode::default(),
            background: true,
            flow_capacity_factor: 1.0,
            storage_capacity_factor: 1.0,
            estimate_window_s: 0,
            queue: QueueParams::default(),
            bpr: BprParams::default(),
        }
    }
}

/// `fleet.nodes` as written: a list that is there must not be empty (an empty list is no start node for
/// any vehicle, not "no list").
fn non_empty_nodes<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<u32>, D::Error> {
    let nodes = Vec::<u32>::deserialize(d)?;
    if nodes.is_empty() {
        return Err(serde::de::Error::custom(
            "an empty list: give one start node per vehicle, or leave fleet.nodes out to use fleet.placement",
        ));
    }
    Ok(nodes)
}

fn default_network() -> String {
    "downtown".into()
}
fn default_seed() -> u64 {
    1
}
fn default_update() -> Seconds {
    30
}
fn default_flexibility() -> f64 {
    5.0
}
fn default_end_cap() -> f64 {
    4.0
}
fn default_od() -> OdModel {
    OdModel::Gravity
}
fn default_gravity_scale() -> f64 {
    600.0
}
fn default_start() -> String {
    "07:45".into()
}
fn default_end() -> String {
    "08:00".into()
}
fn default_slice() -> f64 {
    5.0
}
fn default_pax() -> u32 {
    1
}
fn default_snap_margin() -> f64 {
    crate::network::requests_csv::DEFAULT_SNAP_MARGIN_M
}
fn is_default_snap_margin(m: &f64) -> bool {
    m.to_bits() == default_snap_margin().to_bits()
}
fn default_placement() -> Placement {
    Placement::Demand
}
fn default_algo() -> String {
    "gmomatch".into()
}
fn default_true() -> bool {
    true
}
fn default_one() -> f64 {
    1.0
}

/// `path` with `.` dropped and each `dir/..` pair removed, without reading the file system
/// (`instances/nyc/../../data` → `../data`); a leading `..` stays.
fn lexical_clean(path: &Path) -> std::path::PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            Component::ParentDir if matches!(out.last(), Some(Component::RootDir | Component::Prefix(_))) => {}
            other => out.push(other),
        }
    }
    if out.is_empty() {
        return std::path::PathBuf::from(".");
    }
    out.iter().collect()
}

/// `HH:MM:SS` of seconds after midnight, the inverse of [`clock_seconds`].
pub fn clock_text(t: Seconds) -> String {
    format!("{:02}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
}

/// Seconds after midnight of `HH:MM` or `HH:MM:SS`.
pub fn clock_seconds(s: &str) -> Option<Seconds> {
    let parts: Vec<&str> = s.split(':').collect();
    if !(2..=3).contains(&parts.len()) || parts.iter().any(|p| p.len() != 2 || !p.bytes().all(|b| b.is_ascii_digit())) {
        return None;
    }
    let n: Vec<i64> = parts.iter().map(|p| p.parse().unwrap_or(0)).collect();
    let (h, m, sec) = (n[0], n[1], n.get(2).copied().unwrap_or(0));
    (h < 48 && m < 60 && sec < 60).then_some(h * 3600 + m * 60 + sec)
}

impl ScenarioFile {
    /// Reads a scenario file, unchecked (TOML syntax, field names and types only).
    ///
    /// # Errors
    /// The file cannot be read; a TOML error, an unknown field or a value of the wrong type (with line
    /// and column), naming the file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
        Self::parse(path, &text)
    }

    /// Parses `text`, the contents of `path`, unchecked.
    ///
    /// # Errors
    /// As [`ScenarioFile::load`].
    pub fn parse(path: &Path, text: &str) -> Result<Self, Error> {
        crate::sim::toml_file::parse_toml(path, text)
    }

    /// Takes the relative file paths of `network` (`tntp:`, `osmnx:`) and `demand.requests_csv` as
    /// relative to `folder` (the scenario file's), so that a scenario reads the same files from any
    /// working folder. Absolute paths and an empty `folder` leave them as they are.
    pub fn resolve_paths(&mut self, folder: &Path) {
        let join = |p: &str| {
            if folder.as_os_str().is_empty() || Path::new(p).is_absolute() {
                p.to_string()
            } else {
                lexical_clean(&folder.join(p)).to_string_lossy().into_owned()
            }
        };
        for prefix in ["tntp:", "osmnx:"] {
            if let Some(rest) = self.network.strip_prefix(prefix) {
                self.network = format!("{prefix}{}", join(rest));
            }
        }
        if let Some(csv) = &self.demand.requests_csv {
            self.demand.requests_csv = Some(join(csv));
        }
    }

    /// Checks every value and makes the [`Scenario`] a run takes.
    ///
    /// # Errors
    /// A version this build does not read, a value outside its documented range, an unknown algorithm,
    /// or matcher options its matcher refuses; the first bad field is named.
    pub fn validate(self) -> Result<Scenario, Error> {
        self.check()?;
        let net =
            crate::network::NetSpec::parse(&self.network).map_err(|e| Error::invalid("network", e.to_string()))?;
        let algorithm = self.matcher.algo.parse::<Algorithm>().map_err(|_| {
            Error::invalid(
                "matcher.algo",
                format!("unknown algorithm '{}' ({})", crate::error::clip(&self.matcher.algo), Algorithm::names()),
            )
        })?;
        let settings = self.settings()?;
        let window = self.loading_window()?;
        let slice_s = self.slice_s();
        let scenario = Scenario { file: self, net, algorithm, settings, window, slice_s };
        // The matcher is built once to check its options (and the reproducibility rules of the simulator).
        crate::sim::run::scenario_matcher(&scenario)?;
        Ok(scenario)
    }

    /// Checks the values that need no parsing beyond the file's.
    fn check(&self) -> Result<(), Error> {
        let bad = |field: &str, msg: String| Err(Error::invalid(field, msg));
        if self.version != SCENARIO_VERSION {
            return bad("version", format!("this build reads version {SCENARIO_VERSION}, found {}", self.version));
        }
        crate::network::NetSpec::parse(&self.network).map_err(|e| Error::invalid("network", e.to_string()))?;
        if !(1..=3600).contains(&self.update_interval_s) {
            return bad("update_interval_s", format!("{} is outside 1..=3600", self.update_interval_s));
        }
        if !(self.flexibility_min.is_finite() && (0.0..=240.0).contains(&self.flexibility_min)) {
            return bad("flexibility_min", format!("{} is outside 0..=240", short_number(self.flexibility_min)));
        }
        if !(0..=3600).contains(&self.dwell_s) {
            return bad("dwell_s", format!("{} is outside 0..=3600", self.dwell_s));
        }
        if !(self.end_cap_h.is_finite() && self.end_cap_h > 0.0 && self.end_cap_h <= 48.0) {
            return bad("end_cap_h", format!("{} is outside (0, 48]", short_number(self.end_cap_h)));
        }
        let d = &self.demand;
        if let Some(csv) = &d.requests_csv {
            if csv.is_empty() {
                return bad("demand.requests_csv", "an empty path".into());
            }
            if !self.network.starts_with("osmnx:") {
                return bad(
                    "demand.requests_csv",
                    format!(
                        "needs an osmnx: network to snap the coordinates to (network is '{}')",
                        crate::error::clip_middle(&self.network)
                    ),
                );
            }
            for (field, given) in [
                ("demand.trips", d.trips.is_some()),
                ("demand.shared_share", d.shared_share.is_some()),
                ("demand.slice_weights", !d.slice_weights.is_empty()),
                ("demand.trip", !d.trip_list.is_empty()),
                ("demand.pax", d.pax != default_pax()),
            ] {
                if given {
                    return bad(field, "must be absent when demand.requests_csv gives the requests".into());
                }
            }
            if !(d.snap_margin_m.is_finite() && d.snap_margin_m > 0.0 && d.snap_margin_m <= 100_000.0) {
                return bad(
                    "demand.snap_margin_m",
                    format!("{} is outside (0, 100000]", short_number(d.snap_margin_m)),
                );
            }
        } else if d.trip_list.is_empty() {
            let trips = d.trips.ok_or_else(|| Error::invalid("demand.trips", "missing (or list [[demand.trip]])"))?;
            if !(trips.is_finite() && (0.0..=MAX_TRIPS).contains(&trips)) {
                return bad("demand.trips", format!("{} is outside 0..={MAX_TRIPS}", short_number(trips)));
            }
            let share = d
                .shared_share
                .ok_or_else(|| Error::invalid("demand.shared_share", "missing (or list [[demand.trip]])"))?;
            if !(share.is_finite() && (0.0..=1.0).contains(&share)) {
                return bad("demand.shared_share", format!("{} is outside [0, 1]", short_number(share)));
            }
        } else {
            for (field, given) in [
                ("demand.trips", d.trips.is_some()),
                ("demand.shared_share", d.shared_share.is_some()),
                ("demand.slice_weights", !d.slice_weights.is_empty()),
            ] {
                if given {
                    return bad(field, "must be absent when [[demand.trip]] lists the trips".into());
                }
            }
        }
        if !(d.gravity_scale_s.is_finite() && d.gravity_scale_s > 0.0 && d.gravity_scale_s <= 1e6) {
            return bad("demand.gravity_scale_s", format!("{} is outside (0, 1e6]", short_number(d.gravity_scale_s)));
        }
        let (start, end) = self.loading_window()?;
        if end <= start {
            return bad("demand.end", format!("'{}' is not after demand.start '{}'", d.end, d.start));
        }
        if !(d.slice_min.is_finite() && d.slice_min >= 1.0 / 60.0 && d.slice_min <= 1440.0) {
            return bad("demand.slice_min", format!("{} is outside [1 s, 1440 min]", short_number(d.slice_min)));
        }
        // A partial last slice would draw request times past demand.end (its times span a whole slice).
        if d.trip_list.is_empty() && d.requests_csv.is_none() && (end - start) % self.slice_s() != 0 {
            return bad(
                "demand.end",
                format!(
                    "the loading window {}-{} is not a whole number of slices of demand.slice_min = {} min",
                    d.start, d.end, d.slice_min
                ),
            );
        }
        let slices = self.slice_count(start, end);
        if !d.slice_weights.is_empty() && d.slice_weights.len() != slices {
            return bad(
                "demand.slice_weights",
                format!("{} weights for {slices} slices of {} min", d.slice_weights.len(), d.slice_min),
            );
        }
        if let Some(w) = d.slice_weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return bad(
                "demand.slice_weights",
                format!("weight {} is not a finite non-negative number", short_number(*w)),
            );
        }
        if !(1..=self.fleet.capacity.max(1)).contains(&d.pax) || d.pax > 100 {
            return bad("demand.pax", format!("{} is outside 1..=fleet.capacity ({})", d.pax, self.fleet.capacity));
        }
        if !(1..=MAX_FLEET).contains(&self.fleet.size) {
            return bad("fleet.size", format!("{} is outside 1..={MAX_FLEET}", self.fleet.size));
        }
        if !(1..=100).contains(&self.fleet.capacity) {
            return bad("fleet.capacity", format!("{} is outside 1..=100", self.fleet.capacity));
        }
        if !self.fleet.nodes.is_empty() && self.fleet.nodes.len() != self.fleet.size {
            return bad(
                "fleet.nodes",
                format!("{} start nodes for fleet.size = {}", self.fleet.nodes.len(), self.fleet.size),
            );
        }
        for (i, t) in d.trip_list.iter().enumerate() {
            let time = clock_seconds(&t.time).ok_or_else(|| {
                Error::invalid(
                    format!("demand.trip[{i}].time"),
                    format!("'{}' is not a time HH:MM or HH:MM:SS", crate::error::clip(&t.time)),
                )
            })?;
            if !(start..end).contains(&time) {
                return bad(
                    &format!("demand.trip[{i}].time"),
                    format!("'{}' is outside the loading window [{}, {})", t.time, d.start, d.end),
                );
            }
            if t.origin == t.destination {
                return bad(&format!("demand.trip[{i}].destination"), format!("{} is the origin", t.destination));
            }
        }
        let t = &self.traffic;
        for (field, v) in [
            ("traffic.flow_capacity_factor", t.flow_capacity_factor),
            ("traffic.storage_capacity_factor", t.storage_capacity_factor),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
                return bad(field, format!("{} is outside (0, 1000]", short_number(v)));
            }
        }
        if !(0..=3600).contains(&t.estimate_window_s) {
            return bad("traffic.estimate_window_s", format!("{} is outside 0..=3600", t.estimate_window_s));
        }
        let q = &t.queue;
        for (field, v, hi) in [
            ("traffic.queue.vehicle_length_m", q.vehicle_length_m, 100.0),
            ("traffic.queue.lane_capacity_vph", q.lane_capacity_vph, 100_000.0),
            ("traffic.queue.stuck_s", q.stuck_s, 86_400.0),
            ("traffic.bpr.window_s", t.bpr.window_s, 86_400.0),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= hi) {
                return bad(field, format!("{} is outside (0, {hi}]", short_number(v)));
            }
        }
        if let Some(b) = self.matcher.budget_s {
            if !self.matcher.wall_clock_limits {
                return bad("matcher.budget_s", "a wall-clock budget needs matcher.wall_clock_limits = true".into());
            }
            if !(b.is_finite() && b > 0.0 && b <= crate::matching::MAX_SECONDS) {
                return bad(
                    "matcher.budget_s",
                    format!("{} is outside (0, {}]", short_number(b), crate::matching::MAX_SECONDS),
                );
            }
        }
        Ok(())
    }

    /// The loading window `(start, end)` in seconds after midnight.
    fn loading_window(&self) -> Result<(Seconds, Seconds), Error> {
        let parse = |field: &str, s: &str| {
            clock_seconds(s).ok_or_else(|| {
                Error::invalid(field, format!("'{}' is not a time HH:MM or HH:MM:SS", crate::error::clip(s)))
            })
        };
        Ok((parse("demand.start", &self.demand.start)?, parse("demand.end", &self.demand.end)?))
    }

    /// The slice length in whole seconds.
    fn slice_s(&self) -> Seconds {
        ((self.demand.slice_min * 60.0).round() as Seconds).max(1)
    }

    fn slice_count(&self, start: Seconds, end: Seconds) -> usize {
        ((end - start) as f64 / self.slice_s() as f64).ceil() as usize
    }

    /// The matcher's options as `KEY=VALUE` items (strings unquoted).
    pub fn option_items(&self) -> Vec<String> {
        self.matcher
            .options
            .iter()
            .map(|(k, v)| match v {
                toml::Value::String(s) => format!("{k}={s}"),
                other => format!("{k}={other}"),
            })
            .collect()
    }

    /// The matcher's options parsed as settings.
    fn settings(&self) -> Result<crate::matching::Settings, Error> {
        if let Some((k, _)) =
            self.matcher.options.iter().find(|(_, v)| matches!(v, toml::Value::Table(_) | toml::Value::Array(_)))
        {
            return Err(Error::invalid(
                format!("matcher.options.{}", crate::error::clip(k)),
                "expected a string, number or boolean",
            ));
        }
        crate::matching::Settings::parse(&self.option_items())
            .map_err(|e| Error::invalid("matcher.options", e.to_string()))
    }

    /// Applies `--set KEY=VALUE` items in order, each as [`ScenarioFile::set`].
    ///
    /// # Errors
    /// An item without `=`, or one [`ScenarioFile::set`] refuses.
    pub fn apply_sets<S: AsRef<str>>(&mut self, items: &[S]) -> Result<(), Error> {
        for item in items {
            let item = item.as_ref();
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| Error::invalid("--set", format!("'{}' is not KEY=VALUE", crate::error::clip(item))))?;
            self.set(k.trim(), v.trim())?;
        }
        Ok(())
    }

    /// Sets the value at the dotted `key` of the scenario document to `value`, as the file would have it
    /// (`traffic.mode`, `demand.shared_share`, `update_interval_s`, `matcher.options.merge_weight`).
    /// `value` is read as a TOML value (`0.2`, `true`, `"text"`, `[1, 2]`); a value that is no TOML
    /// value, or has not the field's type, counts as a string (`off`, `07:45`). A bare key that is no
    /// top-level key of the scenario is a matcher option (`merge_weight` is
    /// `matcher.options.merge_weight`). Matcher options are kept as strings, as `--set` gives them.
    /// Ranges are checked by [`ScenarioFile::validate`], as for the file.
    ///
    /// # Errors
    /// An empty key part, a key the format does not have, a value of the wrong type, or a key below a
    /// value; the message names `--set KEY` and the problem.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), Error> {
        let bad = |msg: String| Error::invalid(format!("--set {}", crate::error::clip(key)), msg);
        let mut path: Vec<&str> = key.split('.').map(str::trim).collect();
        if path.iter().any(|p| p.is_empty()) {
            return Err(bad("an empty key (write KEY or SECTION.KEY)".into()));
        }
        let toml::Value::Table(doc) = toml::Value::try_from(&*self)
            .map_err(|e| Error::internal("--set", format!("the scenario as TOML: {e}")))?
        else {
            return Err(Error::internal("--set", "the scenario is not a TOML table"));
        };
        if path.len() == 1 && !doc.contains_key(path[0]) {
            path = vec!["matcher", "options", path[0]];
        }
        let option = path.len() > 2 && path[0] == "matcher" && path[1] == "options";
        let parsed = toml_scalar(value);
        let raw = toml::Value::String(value.to_string());
        let candidates = match parsed {
            Some(v @ toml::Value::String(_)) => vec![v],
            _ if option => vec![raw],
            Some(v) => vec![v, raw],
            None => vec![raw],
        };
        let mut first = None;
        for candidate in candidates {
            let mut doc = toml::Value::Table(doc.clone());
            let mut at = &mut doc;
            for (i, part) in path[..path.len() - 1].iter().enumerate() {
                let toml::Value::Table(t) = at else {
                    return Err(bad(format!("{} is a value, not a section", path[..i].join("."))));
                };
                at = t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            }
            let toml::Value::Table(t) = at else {
                return Err(bad(format!("{} is a value, not a section", path[..path.len() - 1].join("."))));
            };
            t.insert(path[path.len() - 1].to_string(), candidate);
            match serde_path_to_error::deserialize::<_, ScenarioFile>(doc) {
                Ok(file) => {
                    *self = file;
                    return Ok(());
                }
                Err(e) => {
                    let at = e.path().to_string();
                    let msg = e.into_inner().message().to_string();
                    let msg = if at == "." || at == key { msg } else { format!("{at}: {msg}") };
                    first.get_or_insert(crate::error::clip_middle(&msg));
                }
            }
        }
        Err(bad(first.unwrap_or_default()))
    }
}

/// `text` as a TOML value (`v = text` parsed), unless it is none or a date or time (those stay text).
fn toml_scalar(text: &str) -> Option<toml::Value> {
    let table: toml::Table = toml::from_str(&format!("v = {text}")).ok()?;
    match table.into_iter().collect::<Vec<_>>().as_slice() {
        [(_, toml::Value::Datetime(_))] => None,
        [(_, v)] => Some(v.clone()),
        _ => None,
    }
}

/// A checked scenario: what a run takes. Only [`ScenarioFile::validate`] (or [`Scenario::load`],
/// [`Scenario::parse`], [`Scenario::from_file`]) makes one, so a run never starts on a scenario it
/// cannot finish (a scenario built in code with `update_interval_s = 0` is refused there).
///
/// It reads as its file form (through `Deref`: `scenario.fleet.size`), with the parsed values beside
/// it ([`Scenario::net_spec`], [`Scenario::algorithm`], the times in seconds); it cannot be changed,
/// only turned back into its file form ([`Scenario::file`]), changed and checked again. It serializes as
/// its file form and deserializes through [`ScenarioFile::validate`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "ScenarioFile", into = "ScenarioFile")]
pub struct Scenario {
    file: ScenarioFile,
    net: crate::network::NetSpec,
    algorithm: Algorithm,
    settings: crate::matching::Settings,
    window: (Seconds, Seconds),
    slice_s: Seconds,
}

impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        self.file == other.file
    }
}

impl std::ops::Deref for Scenario {
    type Target = ScenarioFile;

    fn deref(&self) -> &ScenarioFile {
        &self.file
    }
}

impl From<Scenario> for ScenarioFile {
    fn from(s: Scenario) -> Self {
        s.file
    }
}

impl TryFrom<ScenarioFile> for Scenario {
    type Error = Error;

    fn try_from(file: ScenarioFile) -> Result<Self, Error> {
        file.validate()
    }
}

impl Scenario {
    /// Reads and validates a scenario file.
    ///
    /// # Errors
    /// The file cannot be read; a TOML error, an unknown field or a value of the wrong type (with line
    /// and column); any value [`ScenarioFile::validate`] refuses. Every message names the file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        Self::from_file(path, ScenarioFile::load(path)?, &[] as &[&str])
    }

    /// Parses and validates `text`, the contents of `path`.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn parse(path: &Path, text: &str) -> Result<Self, Error> {
        Self::from_file(path, ScenarioFile::parse(path, text)?, &[] as &[&str])
    }

    /// `file`, read from `path`, with the `--set KEY=VALUE` items `sets` applied
    /// ([`ScenarioFile::apply_sets`]), its relative paths taken from `path`'s folder
    /// ([`ScenarioFile::resolve_paths`]) and validated.
    ///
    /// # Errors
    /// An item [`ScenarioFile::set`] refuses; a value [`ScenarioFile::validate`] refuses, named as
    /// `--set KEY` when an item set it; every message names the file.
    pub fn from_file<S: AsRef<str>>(path: &Path, mut file: ScenarioFile, sets: &[S]) -> Result<Self, Error> {
        file.apply_sets(sets).map_err(|e| e.in_file(path))?;
        if let Some(folder) = path.parent() {
            file.resolve_paths(folder);
        }
        file.validate()
            .map_err(|e| match e {
                Error::Invalid { field, msg } => match set_key_of(&field, sets) {
                    Some(key) if key == field => Error::invalid(format!("--set {key}"), msg),
                    Some(key) => Error::invalid(format!("--set {key}"), format!("{field}: {msg}")),
                    None => Error::invalid(field, msg),
                },
                e => e,
            })
            .map_err(|e| e.in_file(path))
    }

    /// The file form (what the event log and the summary hold).
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// The file form, owned (to change it and validate again).
    pub fn into_file(self) -> ScenarioFile {
        self.file
    }

    /// The same scenario with another seed (which changes nothing the validation checks).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.file.seed = seed;
        self
    }

    /// The parsed `network`.
    pub fn net_spec(&self) -> &crate::network::NetSpec {
        &self.net
    }

    /// The matcher's algorithm (`matcher.algo`).
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// The matcher's options as settings (`matcher.options`).
    pub fn settings(&self) -> &crate::matching::Settings {
        &self.settings
    }

    /// The loading window `(start, end)` in seconds after midnight.
    pub fn loading_window(&self) -> (Seconds, Seconds) {
        self.window
    }

    /// The slice length in whole seconds.
    pub fn slice_s(&self) -> Seconds {
        self.slice_s
    }

    /// The flexibility `f` in whole seconds.
    pub fn flexibility_s(&self) -> Seconds {
        (self.file.flexibility_min * 60.0).round() as Seconds
    }

    /// The end cap (simulated time after the last reveal) in whole seconds.
    pub fn end_cap_s(&self) -> Seconds {
        (self.file.end_cap_h * 3600.0).round() as Seconds
    }

    /// Loads the scenario's network and, with `demand.requests_csv`, its requests (snapped to the
    /// network's nodes within `demand.snap_margin_m`).
    ///
    /// # Errors
    /// The network's or the CSV's files missing or malformed (named with the field: `network`,
    /// `demand.requests_csv`).
    pub fn load_network(&self) -> Result<crate::network::LoadedNetwork, Error> {
        let mut loaded = self.net.load().map_err(|e| Error::invalid("network", e.to_string()))?;
        if let Some(csv) = &self.demand.requests_csv {
            loaded
                .read_requests(Path::new(csv), self.demand.snap_margin_m)
                .map_err(|e| Error::invalid("demand.requests_csv", e.to_string()))?;
        }
        Ok(loaded)
    }

    /// Checks what depends on the network: explicit trips' and start nodes' indices, and that each
    /// explicit trip's destination is reachable from its origin under `free_flow`.
    ///
    /// # Errors
    /// A node index out of range or an unreachable destination, naming the field
    /// (`demand.trip[2].origin`, `fleet.nodes[0]`).
    pub fn check_network(&self, net: &crate::network::RoadNetwork, free_flow: &TravelTimes) -> Result<(), Error> {
        let n = net.node_count();
        let out_of_range =
            |field: String, node: u32| Error::invalid(field, format!("node {node} is not in the network (0..{n})"));
        for (i, t) in self.demand.trip_list.iter().enumerate() {
            for (name, node) in [("origin", t.origin), ("destination", t.destination)] {
                if node as usize >= n {
                    return Err(out_of_range(format!("demand.trip[{i}].{name}"), node));
                }
            }
            if free_flow.tt(NodeId(t.origin), NodeId(t.destination)).is_none() {
                return Err(Error::invalid(
                    format!("demand.trip[{i}].destination"),
                    format!("node {} is not reachable from node {}", t.destination, t.origin),
                ));
            }
        }
        if let Some((i, &node)) = self.fleet.nodes.iter().enumerate().find(|(_, &v)| v as usize >= n) {
            return Err(out_of_range(format!("fleet.nodes[{i}]"), node));
        }
        Ok(())
    }

    /// The explicit trips of `[[demand.trip]]` in id order: by request time, then file order.
    pub fn explicit_trips(&self) -> Vec<Trip> {
        let mut trips: Vec<Trip> = self
            .demand
            .trip_list
            .iter()
            .map(|t| Trip {
                id: 0,
                origin: NodeId(t.origin),
                destination: NodeId(t.destination),
                // Checked by the validation.
                time: clock_seconds(&t.time).unwrap_or_default(),
                shared: t.shared,
                pax: self.demand.pax,
            })
            .collect();
        // Stable: equal times keep the file's order.
        trips.sort_by_key(|t| t.time);
        for (i, t) in trips.iter_mut().enumerate() {
            t.id = i as u32;
        }
        trips
    }
}

/// The key of the `--set` item among `sets` that set `field` (the field itself, or a section or list
/// above it), if any; the last such item wins, as it was applied last.
fn set_key_of<'a, S: AsRef<str>>(field: &str, sets: &'a [S]) -> Option<&'a str> {
    sets.iter().rev().filter_map(|s| s.as_ref().split_once('=').map(|(k, _)| k.trim())).find(|k| {
        let full = if k.contains('.') { (*k).to_string() } else { format!("matcher.options.{k}") };
        let under = |k: &str| {
            field == k || field.strip_prefix(k).is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
        };
        under(k) || under(&full)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "version = 1\n[demand]\ntrips = 100\nshared_share = 0.25\n[fleet]\nsize = 5\ncapacity = 4\n";

    #[test]
    fn minimal_file_takes_the_documented_defaults() {
        let s = Scenario::parse(Path::new("s.toml"), MINIMAL).unwrap();
        assert_eq!(s.network, "downtown");
        assert_eq!(s.update_interval_s, 30);
        assert_eq!(s.loading_window(), (27_900, 28_800));
        assert_eq!(s.traffic.mode, TrafficMode::Queue);
        assert_eq!(s.matcher.algo, "gmomatch");
    }

    #[test]
    fn unknown_field_is_named_with_its_line() {
        let text = MINIMAL.replace("capacity = 4", "capacity = 4\nseats = 3");
        let e = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(e.contains("s.toml") && e.contains("line 8") && e.contains("seats"), "{e}");
    }

    #[test]
    fn bad_values_name_their_field() {
        for (from, to, field) in [
            ("size = 5", "size = 0", "fleet.size"),
            ("shared_share = 0.25", "shared_share = 1.5", "demand.shared_share"),
            ("version = 1", "version = 2", "version"),
            ("trips = 100", "trips = 100\nstart = \"7:45\"", "demand.start"),
        ] {
            let e = Scenario::parse(Path::new("s.toml"), &MINIMAL.replace(from, to)).unwrap_err().to_string();
            assert!(e.contains(field) && e.contains("s.toml"), "{field}: {e}");
        }
    }

    #[test]
    fn relative_paths_are_cleaned_lexically() {
        assert_eq!(lexical_clean(Path::new("instances/nyc/../../../shared/x.json")), Path::new("../shared/x.json"));
        assert_eq!(lexical_clean(Path::new("./a/./b/../c")), Path::new("a/c"));
        assert_eq!(lexical_clean(Path::new("/a/../../b")), Path::new("/b"));
        assert_eq!(lexical_clean(Path::new("a/..")), Path::new("."));
    }

    #[test]
    fn clock_times_parse_strictly() {
        assert_eq!(clock_seconds("07:45"), Some(27_900));
        assert_eq!(clock_seconds("07:45:30"), Some(27_930));
        assert_eq!(clock_seconds("7:45"), None);
        assert_eq!(clock_seconds("07:60"), None);
        assert_eq!(clock_seconds(&clock_text(75_610)), Some(75_610));
    }

    fn file() -> ScenarioFile {
        ScenarioFile::parse(Path::new("s.toml"), MINIMAL).unwrap()
    }

    /// `MINIMAL` with `sets` applied through `Scenario::from_file`; the error message.
    fn set_error(sets: &[&str]) -> String {
        Scenario::from_file(Path::new("s.toml"), file(), sets).unwrap_err().to_string()
    }

    #[test]
    fn a_scenario_built_in_code_is_validated() {
        // Issue 20: a scenario built in code with update_interval_s = 0 looped forever.
        let mut f = file();
        f.update_interval_s = 0;
        let e = f.validate().unwrap_err().to_string();
        assert!(e.contains("update_interval_s") && e.contains("outside 1..=3600"), "{e}");
        let mut f = file();
        f.matcher.options.insert("bogus".into(), toml::Value::String("1".into()));
        let e = f.validate().unwrap_err().to_string();
        assert!(e.contains("bogus") && e.contains("unknown setting"), "{e}");
    }

    #[test]
    fn an_explicit_empty_start_node_list_is_refused() {
        // Issue 20, defect 8: `fleet.nodes = []` with a fleet of 5 was taken for "no list".
        let text = MINIMAL.replace("capacity = 4", "capacity = 4\nnodes = []");
        let e = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(
            e.contains("s.toml") && e.contains("fleet.nodes") && e.contains("line 8") && e.contains("empty"),
            "{e}"
        );
        let e = set_error(&["fleet.nodes=[]"]);
        assert!(e.contains("--set fleet.nodes") && e.contains("empty"), "{e}");
        // Absent is still absent.
        assert!(Scenario::parse(Path::new("s.toml"), MINIMAL).unwrap().fleet.nodes.is_empty());
    }

    #[test]
    fn set_changes_any_key_as_the_file_would() {
        let sets = [
            "traffic.mode=off",
            "demand.shared_share=0.2",
            "update_interval_s=240",
            "demand.start=07:50",
            "demand.end = \"08:00\"",
            "name=2024",
            "fleet.nodes=[0, 1, 2, 3, 4]",
            "merge_weight=savings",
            "matcher.options.max_candidates=5",
        ];
        let s = Scenario::from_file(Path::new("s.toml"), file(), &sets).unwrap();
        assert_eq!(s.traffic.mode, TrafficMode::Off);
        assert_eq!(s.demand.shared_share.map(|x| (x - 0.2).abs() < 1e-12), Some(true));
        assert_eq!(s.update_interval_s, 240);
        assert_eq!(s.loading_window(), (28_200, 28_800));
        assert_eq!(s.name, "2024");
        assert_eq!(s.fleet.nodes, vec![0, 1, 2, 3, 4]);
        // Matcher options stay strings, as `--set` always gave them.
        assert_eq!(s.matcher.options.get("merge_weight"), Some(&toml::Value::String("savings".into())));
        assert_eq!(s.matcher.options.get("max_candidates"), Some(&toml::Value::String("5".into())));
        assert_eq!(s.settings().get("merge_weight"), Some("savings"));
    }

    #[test]
    fn bad_set_items_name_the_key_and_the_problem() {
        for (sets, fragments) in [
            (&["fleet.sise=3"][..], &["--set fleet.sise", "unknown field `sise`"][..]),
            (&["traffic.modus=off"], &["--set traffic.modus", "unknown field"]),
            (&["fleet.size=many"], &["--set fleet.size", "expected usize"]),
            (&["seed=-1"], &["--set seed", "invalid"]),
            (&["traffic.mode=jam"], &["--set traffic.mode", "jam"]),
            (&["update_interval_s=0"], &["--set update_interval_s", "0 is outside 1..=3600"]),
            (&["demand.shared_share=1.5"], &["--set demand.shared_share", "1.5 is outside [0, 1]"]),
            (&["fleet.size.x=1"], &["--set fleet.size.x", "fleet.size is a value"]),
            (&["fleet..size=1"], &["--set fleet..size", "empty key"]),
            (&["seed"], &["--set", "'seed' is not KEY=VALUE"]),
            (&["merge_weight=heaviest"], &["--set merge_weight", "'heaviest' is not one of"]),
            (&["matcher.algo=magic"], &["--set matcher.algo", "unknown algorithm 'magic'"]),
        ] {
            let e = set_error(sets);
            assert!(e.contains("s.toml"), "{sets:?}: {e}");
            for f in fragments {
                assert!(e.contains(f), "{sets:?}: {e} lacks {f}");
            }
        }
    }

    #[test]
    fn the_file_form_serializes_as_before_and_reads_back() {
        let s = Scenario::parse(Path::new("s.toml"), MINIMAL).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, serde_json::to_string(s.file()).unwrap());
        assert!(!json.contains("nodes") && json.contains("\"update_interval_s\":30"), "{json}");
        let back: Scenario = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        let bad = json.replace("\"update_interval_s\":30", "\"update_interval_s\":0");
        assert!(serde_json::from_str::<Scenario>(&bad).unwrap_err().to_string().contains("update_interval_s"));
    }
}
