//! The paper's indicators (its Table 2), computed from the event log alone: a saved log gives back the
//! same summary. Per-request and per-vehicle tables come from the same pass.

use crate::sim::events::{CsvDemand, EndReason, Event, UpdateStatus, WallTime};
use crate::sim::scenario::Scenario;
use crate::sim::traffic::TrafficMode;
use crate::units::Seconds;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The summary format's name.
pub const SUMMARY_FORMAT: &str = "ridematch-simulation-summary";

/// The summary format's version.
pub const SUMMARY_VERSION: u32 = 1;

/// Lateness of committed requests against their original windows (congestion made plans late).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lateness {
    /// Riders picked up after `q_r`.
    pub late_pickups: usize,
    /// Riders dropped off after `l_r`.
    pub late_dropoffs: usize,
    /// Mean minutes late over the late pickups and drop-offs (0 when none).
    pub mean_late_min: f64,
    /// Largest minutes late.
    pub max_late_min: f64,
    /// Window widenings before batches (one request may be widened at several updates).
    pub widenings: usize,
}

/// `summary.json`: every indicator of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Always [`SUMMARY_FORMAT`].
    pub format: String,
    /// Always [`SUMMARY_VERSION`].
    pub version: u32,
    /// The toolkit's version that ran it.
    pub ridematch_version: String,
    /// The ILP backend compiled in.
    pub backend: String,
    /// The matcher.
    pub algorithm: String,
    /// The seed.
    pub seed: u64,
    /// The traffic mode.
    pub traffic: TrafficMode,
    /// Why the run ended.
    pub end: EndReason,
    /// Simulated seconds from the first update to the last.
    pub simulated_s: Seconds,
    /// Updates run.
    pub updates: usize,
    /// Served shared requests / all shared requests (`null` when the run had no shared request: the
    /// rate is undefined).
    pub service_rate: Option<f64>,
    /// Kilometres driven by the shared fleet / fleet size.
    pub vkt_km_per_vehicle: f64,
    /// Mean over served riders of drop-off − pickup − direct time at the pickup, minutes.
    pub detour_min: f64,
    /// Mean over served riders of pickup − request time, minutes.
    pub wait_min: f64,
    /// Mean trip time of the private vehicles, minutes (`null` with `traffic = "off"` or no private trip).
    pub traffic_travel_time_min: Option<f64>,
    /// Σ distance / Σ moving time over every vehicle, private and shared, km/h.
    pub traffic_speed_kmh: Option<f64>,
    /// Requests assigned to shared vehicles (each counted once) / fleet size.
    pub assignments_per_vehicle: f64,
    /// Mean cost-calculation time over updates with an open request, seconds.
    pub cost_time_s_per_update: f64,
    /// Mean solution time over updates with an open request, seconds.
    pub solution_time_s_per_update: f64,
    /// Shared requests.
    pub requests_total: usize,
    /// Served shared requests.
    pub requests_served: usize,
    /// Expired shared requests.
    pub requests_expired: usize,
    /// Shared requests neither served nor expired (only when the run hit its time cap).
    pub requests_unfinished: usize,
    /// Reassignments (a request assigned again to another vehicle).
    pub reassignments: usize,
    /// Private vehicles, and how many arrived.
    pub private_trips: usize,
    /// Private vehicles that arrived.
    pub private_arrived: usize,
    /// Lateness of committed requests.
    pub lateness: Lateness,
    /// Gridlock moves (queue model).
    pub gridlock_moves: u64,
    /// Updates whose matcher call a limit cut.
    pub updates_cut: usize,
    /// Updates whose matcher could not run (the status quo was kept).
    pub updates_solver_failure: usize,
    /// The wall-clock split.
    pub wall_time: WallTime,
    /// What the request CSV held (with `demand.requests_csv`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requests_csv: Option<CsvDemand>,
    /// The scenario as run.
    pub scenario: Scenario,
}

/// One row of `requests.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RequestRow {
    /// The request.
    pub request: u32,
    /// Origin node.
    pub origin: u32,
    /// Destination node.
    pub destination: u32,
    /// Request time, seconds.
    pub request_time_s: Seconds,
    /// Frozen direct time, seconds.
    pub direct_s: Seconds,
    /// `q_r`.
    pub latest_departure_s: Seconds,
    /// `l_r`.
    pub latest_arrival_s: Seconds,
    /// `served`, `expired` or `unfinished`.
    pub status: &'static str,
    /// The vehicle that served it (or last held it).
    pub vehicle: Option<u32>,
    /// Pickup time, seconds (rounded once).
    pub pickup_s: Option<Seconds>,
    /// Drop-off time, seconds.
    pub dropoff_s: Option<Seconds>,
    /// Wait, seconds.
    pub wait_s: Option<f64>,
    /// Detour, seconds.
    pub detour_s: Option<f64>,
}

/// One row of `vehicles.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct VehicleRow {
    /// The vehicle.
    pub vehicle: u32,
    /// Kilometres driven.
    pub km: f64,
    /// Metres driven (summed exactly: every complete traversal is a whole number of metres).
    #[serde(skip)]
    metres: f64,
    /// Requests assigned to it (each once).
    pub assignments: usize,
    /// Riders served (dropped off).
    pub served: usize,
    /// Σ riders on board × hours.
    pub occupancy_hours: f64,
    /// Σ riders on board × milliseconds (an integer, so that the order of the drop-offs cannot change it).
    #[serde(skip)]
    occupancy_ms: i64,
}

/// One row of `updates.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct UpdateRow {
    /// `t_k`, seconds.
    pub t: Seconds,
    /// Open requests in the batch.
    pub open: usize,
    /// Revealed since the previous update.
    pub new: usize,
    /// Assigned at this update.
    pub assigned: usize,
    /// Expired at this update.
    pub expired: usize,
    /// Cost-calculation time, seconds.
    pub cost_s: f64,
    /// Solution time, seconds.
    pub solution_s: f64,
    /// `idle`, `ok`, `cut` or `solver_failure`.
    pub status: UpdateStatus,
}

/// Everything computed from a log.
#[derive(Clone, Debug, PartialEq)]
pub struct Tables {
    /// `summary.json`.
    pub summary: Summary,
    /// `requests.csv`, in request order.
    pub requests: Vec<RequestRow>,
    /// `vehicles.csv`, in vehicle order.
    pub vehicles: Vec<VehicleRow>,
    /// `updates.csv`, in time order.
    pub updates: Vec<UpdateRow>,
}

#[derive(Default)]
struct RequestTrace {
    row: RequestRow,
    pickup_ms: Option<i64>,
    direct_now_s: Seconds,
    picked_by: Option<u32>,
    pax: u32,
}

fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        0.0
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

fn rounded_s(ms: i64) -> Seconds {
    (ms + 500).div_euclid(1000)
}

/// Computes the summary and the tables from a run's events.
///
/// # Errors
/// A log without a `start` or `end` event, or one that breaks the invariants (a rider picked up or
/// dropped twice, dropped by another vehicle than the one that picked it up, an event for an unknown
/// request or vehicle). A saved log is checked in full by [`crate::sim::replay::replay`] first; this
/// function only refuses what it cannot compute from.
///
/// Every float is computed so that events which may come in either order (equal times) give the
/// same bits: sums of whole metres and of integer milliseconds, means over request or trip order.
pub fn tables(events: &[Event]) -> Result<Tables, Error> {
    let bad = |msg: String| Error::invalid("event log", msg);
    let Some(Event::Start {
        scenario,
        seed,
        version,
        backend,
        algorithm,
        fleet,
        traffic,
        private_trips,
        requests_csv,
        ..
    }) = events.first()
    else {
        return Err(bad("the first event is not 'start'".into()));
    };
    let Some(&Event::End { t_ms: end_ms, reason, gridlock_moves, updates, wall, .. }) = events.last() else {
        return Err(bad("the last event is not 'end'".into()));
    };
    let fleet = *fleet;
    let mut requests: BTreeMap<u32, RequestTrace> = BTreeMap::new();
    let mut vehicles: Vec<VehicleRow> =
        (0..fleet as u32).map(|v| VehicleRow { vehicle: v, ..VehicleRow::default() }).collect();
    let mut assigned_to: BTreeMap<u32, u32> = BTreeMap::new();
    let mut reassignments = 0;
    let (mut private_departed, mut private_ms) = (BTreeMap::new(), BTreeMap::new());
    let (mut metres_all, mut moving_ms_all) = (0.0, 0i64);
    let mut update_rows = Vec::new();
    let (mut first_update, mut widenings) = (None, 0);
    for ev in events {
        match ev {
            Event::Start { .. }
            | Event::End { .. }
            | Event::Place { .. }
            | Event::Rebalance { .. }
            | Event::MatcherFailure { .. } => {}
            &Event::Reveal { t_ms, request, origin, destination, pax, direct_s, latest_departure, latest_arrival } => {
                let row = RequestRow {
                    request,
                    origin,
                    destination,
                    request_time_s: t_ms.div_euclid(1000),
                    direct_s,
                    latest_departure_s: latest_departure,
                    latest_arrival_s: latest_arrival,
                    status: "unfinished",
                    ..RequestRow::default()
                };
                if requests.insert(request, RequestTrace { row, pax, ..RequestTrace::default() }).is_some() {
                    return Err(bad(format!("request {request} revealed twice")));
                }
            }
            &Event::Expire { request, .. } => {
                let r = requests.get_mut(&request).ok_or_else(|| bad(format!("unknown request {request}")))?;
                r.row.status = "expired";
            }
            &Event::Assign { request, vehicle, .. } => {
                let v = vehicles.get_mut(vehicle as usize).ok_or_else(|| bad(format!("unknown vehicle {vehicle}")))?;
                match assigned_to.insert(request, vehicle) {
                    None => v.assignments += 1,
                    Some(old) if old != vehicle => reassignments += 1,
                    Some(_) => {}
                }
                let r = requests.get_mut(&request).ok_or_else(|| bad(format!("unknown request {request}")))?;
                r.row.vehicle = Some(vehicle);
            }
            Event::Widen { .. } => widenings += 1,
            &Event::Pickup { t_ms, request, vehicle, direct_now_s } => {
                let r = requests.get_mut(&request).ok_or_else(|| bad(format!("unknown request {request}")))?;
                if r.pickup_ms.is_some() {
                    return Err(bad(format!("request {request} picked up twice")));
                }
                (r.pickup_ms, r.direct_now_s, r.picked_by) = (Some(t_ms), direct_now_s, Some(vehicle));
            }
            &Event::Dropoff { t_ms, request, vehicle } => {
                let r = requests.get_mut(&request).ok_or_else(|| bad(format!("unknown request {request}")))?;
                let Some(pickup) = r.pickup_ms else {
                    return Err(bad(format!("request {request} dropped off before its pickup")));
                };
                if r.picked_by != Some(vehicle) || r.row.status == "served" {
                    return Err(bad(format!("request {request} dropped off twice or by another vehicle")));
                }
                r.row.status = "served";
                r.row.pickup_s = Some(rounded_s(pickup));
                r.row.dropoff_s = Some(rounded_s(t_ms));
                r.row.wait_s = Some((pickup - r.row.request_time_s * 1000) as f64 / 1000.0);
                r.row.detour_s = Some((t_ms - pickup) as f64 / 1000.0 - r.direct_now_s as f64);
                let row =
                    vehicles.get_mut(vehicle as usize).ok_or_else(|| bad(format!("unknown vehicle {vehicle}")))?;
                row.served += 1;
                row.occupancy_ms += i64::from(r.pax) * (t_ms - pickup);
            }
            &Event::Depart { t_ms, trip } => {
                private_departed.insert(trip, t_ms);
            }
            &Event::Arrive { t_ms, trip } => {
                let d =
                    private_departed.remove(&trip).ok_or_else(|| bad(format!("private trip {trip} arrives unseen")))?;
                private_ms.insert(trip, t_ms - d);
            }
            &Event::Link { t_ms, entered_ms, vehicle, metres, .. } => {
                metres_all += metres;
                moving_ms_all += t_ms - entered_ms;
                if let Some(v) = vehicle {
                    let row = vehicles.get_mut(v as usize).ok_or_else(|| bad(format!("unknown vehicle {v}")))?;
                    row.metres += metres;
                }
            }
            Event::Update { t_ms, open, new, assigned, expired, cost_s, solution_s, status } => {
                let t = t_ms.div_euclid(1000);
                first_update.get_or_insert(t);
                update_rows.push(UpdateRow {
                    t,
                    open: *open,
                    new: *new,
                    assigned: *assigned,
                    expired: *expired,
                    cost_s: *cost_s,
                    solution_s: *solution_s,
                    status: *status,
                });
            }
        }
    }
    for v in &mut vehicles {
        v.km = v.metres / 1000.0;
        v.occupancy_hours = v.occupancy_ms as f64 / 3.6e6;
    }
    let private_times: Vec<f64> = private_ms.values().map(|&ms| ms as f64 / 60_000.0).collect();
    let rows: Vec<RequestRow> = requests.values().map(|r| r.row.clone()).collect();
    let served: Vec<&RequestRow> = rows.iter().filter(|r| r.status == "served").collect();
    let expired = rows.iter().filter(|r| r.status == "expired").count();
    let lates: Vec<f64> = rows
        .iter()
        .flat_map(|r| {
            let p = r.pickup_s.map(|p| p - r.latest_departure_s).filter(|&x| x > 0);
            let d = r.dropoff_s.map(|d| d - r.latest_arrival_s).filter(|&x| x > 0);
            [p, d].into_iter().flatten().map(|s| s as f64 / 60.0)
        })
        .collect();
    let lateness = Lateness {
        late_pickups: rows.iter().filter(|r| r.pickup_s.is_some_and(|p| p > r.latest_departure_s)).count(),
        late_dropoffs: rows.iter().filter(|r| r.dropoff_s.is_some_and(|d| d > r.latest_arrival_s)).count(),
        mean_late_min: mean(&lates),
        max_late_min: lates.iter().copied().fold(0.0, f64::max),
        widenings,
    };
    let busy: Vec<&UpdateRow> = update_rows.iter().filter(|u| u.open > 0).collect();
    let total = rows.len();
    let summary = Summary {
        format: SUMMARY_FORMAT.into(),
        version: SUMMARY_VERSION,
        ridematch_version: version.clone(),
        backend: backend.clone(),
        algorithm: algorithm.clone(),
        seed: *seed,
        traffic: *traffic,
        end: reason,
        simulated_s: rounded_s(end_ms) - first_update.unwrap_or(rounded_s(end_ms)),
        updates,
        service_rate: (total > 0).then(|| served.len() as f64 / total as f64),
        vkt_km_per_vehicle: vehicles.iter().map(|v| v.km).sum::<f64>() / fleet.max(1) as f64,
        detour_min: mean(&served.iter().filter_map(|r| r.detour_s).map(|s| s / 60.0).collect::<Vec<_>>()),
        wait_min: mean(&served.iter().filter_map(|r| r.wait_s).map(|s| s / 60.0).collect::<Vec<_>>()),
        traffic_travel_time_min: (*traffic != TrafficMode::Off && !private_times.is_empty())
            .then(|| mean(&private_times)),
        traffic_speed_kmh: (moving_ms_all > 0).then(|| metres_all / moving_ms_all as f64 * 3600.0),
        assignments_per_vehicle: assigned_to.len() as f64 / fleet.max(1) as f64,
        cost_time_s_per_update: mean(&busy.iter().map(|u| u.cost_s).collect::<Vec<_>>()),
        solution_time_s_per_update: mean(&busy.iter().map(|u| u.solution_s).collect::<Vec<_>>()),
        requests_total: total,
        requests_served: served.len(),
        requests_expired: expired,
        requests_unfinished: total - served.len() - expired,
        reassignments,
        private_trips: *private_trips,
        private_arrived: private_times.len(),
        lateness,
        gridlock_moves,
        updates_cut: update_rows.iter().filter(|u| u.status == UpdateStatus::Cut).count(),
        updates_solver_failure: update_rows.iter().filter(|u| u.status == UpdateStatus::SolverFailure).count(),
        wall_time: wall,
        requests_csv: requests_csv.clone(),
        scenario: (**scenario).clone(),
    };
    Ok(Tables { summary, requests: rows, vehicles, updates: update_rows })
}

/// Checks a summary read back from a file (a sweep's run folder, for `report fleet`, `merge` and a
/// resumed sweep): its format and version, every indicator in its range, and the counts consistent.
/// Every problem is listed, each under its field's name (`wait_min`, `lateness.max_late_min`, ...).
///
/// The ranges: `service_rate` a share in [0, 1] (or `null`) equal to `requests_served / requests_total`;
/// `detour_min` finite; every other time, distance, speed and per-vehicle figure finite and ≥ 0;
/// `requests_served + requests_expired + requests_unfinished = requests_total`, with no unfinished
/// request in a run that ended `finished`; at most `private_trips` arrived; at most `updates` cut or
/// failed; with `requests_csv`, no more rows in the window than kept, nor kept than read.
///
/// # Errors
/// [`Error::Invalid`] naming the field and its value, or [`Error::Many`] with every problem.
pub fn check_summary(s: &Summary) -> Result<(), Error> {
    let short = crate::short_number;
    let mut problems = Vec::new();
    let mut bad = |field: &str, msg: String| problems.push(Error::invalid(field, msg));
    if s.format != SUMMARY_FORMAT {
        bad("format", format!("expected '{SUMMARY_FORMAT}', found '{}'", crate::error::clip(&s.format)));
    }
    if s.version != SUMMARY_VERSION {
        bad("version", format!("this build reads version {SUMMARY_VERSION}, found {}", s.version));
    }
    if s.simulated_s < 0 {
        bad("simulated_s", format!("{} is negative", s.simulated_s));
    }
    // `service_rate` through JSON: the check holds whether the field is a number or an optional one.
    let rate = serde_json::to_value(s.service_rate).ok().and_then(|v| v.as_f64());
    let total = s.requests_total;
    match rate {
        Some(r) if !(0.0..=1.0).contains(&r) => bad("service_rate", format!("{} is outside [0, 1]", short(r))),
        Some(r) if total > 0 && (r - s.requests_served as f64 / total as f64).abs() > 1e-9 => bad(
            "service_rate",
            format!("{} is not requests_served / requests_total = {} / {total}", short(r), s.requests_served),
        ),
        Some(r) if total == 0 && r != 0.0 => bad("service_rate", format!("{} with no request", short(r))),
        _ => {}
    }
    if !s.detour_min.is_finite() {
        bad("detour_min", format!("{} is not a finite number", short(s.detour_min)));
    }
    let l = &s.lateness;
    let w = &s.wall_time;
    let non_negative = [
        ("vkt_km_per_vehicle", Some(s.vkt_km_per_vehicle)),
        ("wait_min", Some(s.wait_min)),
        ("traffic_travel_time_min", s.traffic_travel_time_min),
        ("traffic_speed_kmh", s.traffic_speed_kmh),
        ("assignments_per_vehicle", Some(s.assignments_per_vehicle)),
        ("cost_time_s_per_update", Some(s.cost_time_s_per_update)),
        ("solution_time_s_per_update", Some(s.solution_time_s_per_update)),
        ("lateness.mean_late_min", Some(l.mean_late_min)),
        ("lateness.max_late_min", Some(l.max_late_min)),
        ("wall_time.traffic_s", Some(w.traffic_s)),
        ("wall_time.oracle_s", Some(w.oracle_s)),
        ("wall_time.matching_s", Some(w.matching_s)),
        ("wall_time.total_s", Some(w.total_s)),
    ];
    for (field, v) in non_negative {
        match v {
            Some(v) if !v.is_finite() => bad(field, format!("{} is not a finite number", short(v))),
            Some(v) if v < 0.0 => bad(field, format!("{} is negative", short(v))),
            _ => {}
        }
    }
    if l.mean_late_min > l.max_late_min {
        let msg = format!("{} is above lateness.max_late_min = {}", short(l.mean_late_min), short(l.max_late_min));
        bad("lateness.mean_late_min", msg);
    }
    let (served, expired, unfinished) = (s.requests_served, s.requests_expired, s.requests_unfinished);
    if served.checked_add(expired).and_then(|n| n.checked_add(unfinished)) != Some(total) {
        bad(
            "requests_total",
            format!(
                "{total} is not requests_served + requests_expired + requests_unfinished = {served} + {expired} + \
                 {unfinished}"
            ),
        );
    }
    if s.end == EndReason::Finished && unfinished > 0 {
        bad("requests_unfinished", format!("{unfinished} in a run that ended 'finished'"));
    }
    if s.private_arrived > s.private_trips {
        bad("private_arrived", format!("{} is above private_trips = {}", s.private_arrived, s.private_trips));
    }
    if s.updates_cut.checked_add(s.updates_solver_failure).is_none_or(|n| n > s.updates) {
        bad(
            "updates_cut",
            format!("{} cut and {} failed updates of {} updates", s.updates_cut, s.updates_solver_failure, s.updates),
        );
    }
    if let Some(c) = &s.requests_csv {
        if c.in_window > c.kept || c.kept > c.rows {
            bad(
                "requests_csv",
                format!(
                    "{} rows, {} kept, {} in the loading window: more kept than read, or in the window than kept",
                    c.rows, c.kept, c.in_window
                ),
            );
        }
    }
    Error::from_problems(problems)
}
