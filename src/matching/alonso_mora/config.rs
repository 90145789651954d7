//! Alonso-Mora's settings: a typed struct read from `--set key=value` with documented ranges, and
//! written into the details as it is (serde).

use crate::matching::settings::{Limit, Number, Secs, Switch};
use crate::matching::{Settings, MAX_COUNT, MAX_EXACT_STOPS};
use crate::model::{Instance, VehicleId};
use crate::routing::RouteCost;
use crate::Error;
use ridematch_solvers::set_packing::{Fixing, Limits};
use serde::{Deserialize, Serialize};

/// The largest `c_ko` accepted. Larger penalties exceed the ILP backends' tolerances: at `c_ko ≈ 10^9`
/// microlp returned, on a 3-vehicle, 4-request problem, a selection one second worse than the optimum
/// as optimal (its seed is saved in tests/alonso_mora.proptest-regressions). `c_ko = auto` needs no
/// large coefficient at all: it is solved lexicographically.
pub const MAX_C_KO: i64 = 1_000_000;

/// The largest `ilp_node_limit`.
pub const MAX_NODES: u64 = 1_000_000_000;

/// The trip cap of `preset=deterministic`.
pub const DETERMINISTIC_MAX_TRIPS: usize = 2000;
/// The backend column cap of `preset=deterministic` (at 1000 the ILP over the LP's columns took
/// microlp 48 s on a 30 × 90 batch; at 300 the batch's ILP takes about 2 s at 5000 nodes).
pub const DETERMINISTIC_MAX_COLUMNS: usize = 300;
/// The branch-and-bound node limit of `preset=deterministic` (on 30 × 90 and 40 × 120 batches 1–4 s
/// per batch, 8–17 s when every node scanned every trip, and more served than at 5000 nodes: 85 against
/// 81, 108 against 101).
pub const DETERMINISTIC_NODE_LIMIT: u64 = 50_000;

/// Alonso-Mora's settings (`ridematch solve --algo alonso-mora --set key=value`).
/// `null` in the details means `unlimited` for a limit and `auto` for `c_ko`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlonsoMoraConfig {
    /// `cost = delay|drive|duration` (default delay): the incremental cost of a trip over the
    /// vehicle's onboard-only route (delay is the published objective, drive the exact optimum's).
    #[serde(with = "route_cost")]
    pub cost: RouteCost,
    /// `rv_max_vehicles_per_request = 1..10^7|unlimited` (30): the cheapest RV edges kept per request.
    pub rv_max_vehicles_per_request: Option<usize>,
    /// `max_trip_size = capacity|1..10^7|unlimited` (`K_max`, default capacity); `None` with
    /// `trip_size_by_capacity` false is unlimited.
    pub max_trip_size: Option<usize>,
    /// Whether `K_max` is each vehicle's capacity (the default).
    pub trip_size_by_capacity: bool,
    /// `max_exact_stops = 0..10` (8): exhaustive routing when a trip's route has at most this many
    /// stops, insertion into a sub-trip's route beyond.
    pub max_exact_stops: usize,
    /// `rtv_time_budget_s = (0, 86400]|unlimited` (0.2), per vehicle, wall clock.
    pub rtv_time_budget_s: Option<f64>,
    /// `max_trips_per_vehicle = 1..10^7|unlimited` (unlimited): deterministic.
    pub max_trips_per_vehicle: Option<usize>,
    /// `ilp_time_limit_s = (0, 86400]|unlimited` (20), for the whole batch, wall clock.
    pub ilp_time_limit_s: Option<f64>,
    /// `ilp_node_limit = 1..10^9` (5000): branch-and-bound nodes per component after fixing
    /// (deterministic).
    pub ilp_node_limit: u64,
    /// `ilp_max_columns = 1..10^7|unlimited` (unlimited): parts or components with more trips are not
    /// sent to the backend ILP (deterministic; they keep the best selection of the own search).
    pub ilp_max_columns: Option<usize>,
    /// `c_ko = auto|1..10^6` (auto): the penalty per ignored request; `auto` (`None`) is the
    /// lexicographic objective, most served, then least cost.
    pub c_ko: Option<i64>,
    /// `rebalancing = on|off` (on).
    pub rebalancing: bool,
    /// `ilp_fixing = auto|on|off` (auto): reduced-cost fixing before the ILP of a part (exact; `auto`
    /// for parts of at least 1000 trips or above `ilp_max_columns`).
    pub ilp_fixing: Fixing,
}

impl Default for AlonsoMoraConfig {
    fn default() -> Self {
        AlonsoMoraConfig {
            cost: RouteCost::Delay,
            rv_max_vehicles_per_request: Some(30),
            max_trip_size: None,
            trip_size_by_capacity: true,
            max_exact_stops: 8,
            rtv_time_budget_s: Some(0.2),
            max_trips_per_vehicle: None,
            ilp_time_limit_s: Some(20.0),
            ilp_node_limit: Limits::default().node_limit,
            ilp_max_columns: None,
            c_ko: None,
            rebalancing: true,
            ilp_fixing: Fixing::Auto,
        }
    }
}

impl AlonsoMoraConfig {
    /// The configuration under which AM's ILP is the exact optimum: incremental
    /// drive time, no caps, budgets or time limits, `K_max` unlimited, the lexicographic objective.
    pub fn exact_equivalent() -> Self {
        AlonsoMoraConfig {
            cost: RouteCost::Drive,
            rv_max_vehicles_per_request: None,
            max_trip_size: None,
            trip_size_by_capacity: false,
            max_exact_stops: 2 * crate::routing::MAX_EXHAUSTIVE_REQUESTS,
            rtv_time_budget_s: None,
            max_trips_per_vehicle: None,
            ilp_time_limit_s: None,
            ilp_node_limit: Limits::default().node_limit,
            ilp_max_columns: None,
            c_ko: None,
            rebalancing: false,
            ilp_fixing: Fixing::Auto,
        }
    }

    /// The published settings with every wall-clock limit off and deterministic caps instead: at most
    /// [`DETERMINISTIC_MAX_TRIPS`] trips per vehicle, [`DETERMINISTIC_MAX_COLUMNS`] trips per ILP sent
    /// to the backend, [`DETERMINISTIC_NODE_LIMIT`] nodes. Same input, same output.
    pub fn deterministic() -> Self {
        AlonsoMoraConfig {
            rtv_time_budget_s: None,
            ilp_time_limit_s: None,
            max_trips_per_vehicle: Some(DETERMINISTIC_MAX_TRIPS),
            ilp_max_columns: Some(DETERMINISTIC_MAX_COLUMNS),
            ilp_node_limit: DETERMINISTIC_NODE_LIMIT,
            ..Self::default()
        }
    }

    /// Reads the settings: `preset = published|exact|deterministic` first, then the other keys
    /// override it (so `preset=exact ilp_time_limit_s=30` is the exact configuration bounded by 30 s).
    ///
    /// # Errors
    /// As [`Settings::options`].
    pub fn from_settings(s: &Settings) -> Result<Self, Error> {
        let o: AlonsoMoraOptions = s.options()?;
        let mut c = match o.preset.unwrap_or(Preset::Published) {
            Preset::Exact => Self::exact_equivalent(),
            Preset::Deterministic => Self::deterministic(),
            Preset::Published => Self::default(),
        };
        if let Some(AmCost(cost)) = o.cost {
            c.cost = cost;
        }
        c.rv_max_vehicles_per_request = o.rv_max_vehicles_per_request.map_or(c.rv_max_vehicles_per_request, |l| l.0);
        match o.max_trip_size {
            Some(TripSize::Capacity) => (c.trip_size_by_capacity, c.max_trip_size) = (true, None),
            Some(TripSize::Limit(l)) => (c.trip_size_by_capacity, c.max_trip_size) = (false, l),
            None => {}
        }
        c.max_exact_stops = o.max_exact_stops.map_or(c.max_exact_stops, Number::get);
        c.rtv_time_budget_s = o.rtv_time_budget_s.map_or(c.rtv_time_budget_s, |t| t.0);
        c.max_trips_per_vehicle = o.max_trips_per_vehicle.map_or(c.max_trips_per_vehicle, |l| l.0);
        c.ilp_time_limit_s = o.ilp_time_limit_s.map_or(c.ilp_time_limit_s, |t| t.0);
        c.ilp_node_limit = o.ilp_node_limit.map_or(c.ilp_node_limit, |n| n.0);
        c.ilp_max_columns = o.ilp_max_columns.map_or(c.ilp_max_columns, |l| l.0);
        if let Some(CKo(k)) = o.c_ko {
            c.c_ko = k;
        }
        c.rebalancing = o.rebalancing.map_or(c.rebalancing, Switch::on);
        c.ilp_fixing = o.ilp_fixing.unwrap_or(c.ilp_fixing);
        Ok(c)
    }

    /// `K_max` for vehicle `v`.
    pub(super) fn k_max(&self, inst: &Instance, v: VehicleId) -> usize {
        if self.trip_size_by_capacity {
            inst.vehicle(v).capacity as usize
        } else {
            self.max_trip_size.unwrap_or(usize::MAX)
        }
    }

    /// The trip ILP's limits.
    pub fn ilp_limits(&self) -> Limits {
        Limits {
            time_limit_s: self.ilp_time_limit_s,
            node_limit: self.ilp_node_limit,
            max_backend_columns: self.ilp_max_columns,
            fixing: self.ilp_fixing,
        }
    }
}

/// `preset`: the configuration the other keys change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Preset {
    /// [`AlonsoMoraConfig::default`], the published settings.
    Published,
    /// [`AlonsoMoraConfig::exact_equivalent`].
    Exact,
    /// [`AlonsoMoraConfig::deterministic`].
    Deterministic,
}

/// `cost`, by the names of [`route_cost`].
#[derive(Deserialize)]
struct AmCost(#[serde(with = "route_cost")] RouteCost);

/// `max_trip_size = capacity|1..=10^7|unlimited`.
enum TripSize {
    Capacity,
    Limit(Option<usize>),
}

impl<'de> Deserialize<'de> for TripSize {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = String::deserialize(d)?;
        if v == "capacity" {
            return Ok(TripSize::Capacity);
        }
        Limit::<{ MAX_COUNT as u64 }>::deserialize(serde::de::IntoDeserializer::<D::Error>::into_deserializer(v))
            .map(|l| TripSize::Limit(l.0))
    }
}

/// `c_ko = auto|1..=MAX_C_KO` (`auto`: `None`).
struct CKo(Option<i64>);

impl<'de> Deserialize<'de> for CKo {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = String::deserialize(d)?;
        if v == "auto" {
            return Ok(CKo(None));
        }
        Number::<1, { MAX_C_KO as u64 }>::deserialize(serde::de::IntoDeserializer::<D::Error>::into_deserializer(v))
            .map(|n| CKo(Some(n.0 as i64)))
    }
}

/// Alonso-Mora's options as `--set` gives them (each documented on [`AlonsoMoraConfig`]'s field of
/// that name); an unknown key is refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AlonsoMoraOptions {
    preset: Option<Preset>,
    cost: Option<AmCost>,
    rv_max_vehicles_per_request: Option<Limit<{ MAX_COUNT as u64 }>>,
    max_trip_size: Option<TripSize>,
    max_exact_stops: Option<Number<0, { MAX_EXACT_STOPS as u64 }>>,
    rtv_time_budget_s: Option<Secs>,
    max_trips_per_vehicle: Option<Limit<{ MAX_COUNT as u64 }>>,
    ilp_time_limit_s: Option<Secs>,
    ilp_node_limit: Option<Number<1, MAX_NODES>>,
    ilp_max_columns: Option<Limit<{ MAX_COUNT as u64 }>>,
    c_ko: Option<CKo>,
    rebalancing: Option<Switch>,
    ilp_fixing: Option<Fixing>,
}

/// `RouteCost` as `"delay"`, `"drive"` or `"duration"`.
mod route_cost {
    use crate::routing::RouteCost;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &RouteCost, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match c {
            RouteCost::Delay => "delay",
            RouteCost::Drive => "drive",
            RouteCost::Duration => "duration",
        })
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<RouteCost, D::Error> {
        match String::deserialize(d)?.as_str() {
            "delay" => Ok(RouteCost::Delay),
            "drive" => Ok(RouteCost::Drive),
            "duration" => Ok(RouteCost::Duration),
            other => Err(serde::de::Error::custom(format!("'{other}' is not delay, drive or duration"))),
        }
    }
}
