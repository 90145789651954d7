//! Instance and solution JSON (issue 2, points 6 and 7): serialize → parse gives back an equal value, for
//! arbitrary files (shape only) and for real generated instances and checked solutions written to disk.

use proptest::prelude::*;
use ridematch::check::solution_from_plans;
use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::io::{load_instance, load_solution, parse_json, read_json, write_json};
use ridematch::model::{
    InstanceFile, Limit, NodeId, Request, RequestId, Solution, SolutionStop, SolutionVehicle, Stop, StopKind,
    Termination, Timing, Vehicle, VehicleId, INSTANCE_FORMAT, INSTANCE_VERSION_FREE_FLOW, SOLUTION_FORMAT,
    SOLUTION_VERSION,
};
use ridematch::network::{grid, TravelTimes};
use ridematch::routing::Holding;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

fn kind() -> impl Strategy<Value = StopKind> {
    prop_oneof![Just(StopKind::Pickup), Just(StopKind::Dropoff)]
}

fn stop() -> impl Strategy<Value = Stop> {
    (any::<u32>(), kind()).prop_map(|(r, kind)| Stop { request: RequestId(r), kind })
}

fn request() -> impl Strategy<Value = Request> {
    let fields = (any::<u32>(), any::<u32>(), any::<u32>(), any::<[i64; 4]>(), any::<u32>(), any::<Option<i64>>());
    fields.prop_map(|(id, o, d, t, pax, direct_s)| Request {
        id: RequestId(id),
        origin: NodeId(o),
        destination: NodeId(d),
        request_time: t[0],
        earliest_departure: t[1],
        latest_departure: t[2],
        latest_arrival: t[3],
        pax,
        direct_s,
    })
}

fn ids() -> impl Strategy<Value = Vec<RequestId>> {
    prop::collection::vec(any::<u32>().prop_map(RequestId), 0..4)
}

fn vehicle() -> impl Strategy<Value = Vehicle> {
    (any::<u32>(), any::<u32>(), any::<u32>(), any::<i64>(), ids(), ids(), prop::collection::vec(stop(), 0..6))
        .prop_map(|(id, capacity, anchor, anchor_time, onboard, assigned, plan)| Vehicle {
            id: VehicleId(id),
            capacity,
            anchor: NodeId(anchor),
            anchor_time,
            onboard,
            assigned,
            plan,
        })
}

/// Finite floats only: JSON has no NaN or infinity (serde_json writes them as `null`).
fn finite() -> impl Strategy<Value = f64> {
    any::<f64>().prop_filter("finite", |x| x.is_finite())
}

fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        finite().prop_map(Value::from),
        ".{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map(".{0,6}", inner, 0..4).prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

fn meta() -> impl Strategy<Value = BTreeMap<String, Value>> {
    prop::collection::btree_map(".{0,8}", json_value(), 0..3)
}

fn instance_file() -> impl Strategy<Value = InstanceFile> {
    (
        ".{0,12}",
        any::<u32>(),
        ".{0,12}",
        any::<i64>(),
        any::<i64>(),
        prop::collection::vec(request(), 0..5),
        prop::collection::vec(vehicle(), 0..4),
        prop::option::of(prop::collection::vec(any::<i64>(), 0..6)),
        meta(),
    )
        .prop_map(|(format, version, network, now, dwell_s, requests, vehicles, link_times_s, meta)| {
            InstanceFile { format, version, network, now, dwell_s, requests, vehicles, link_times_s, meta }
        })
}

fn solution() -> impl Strategy<Value = Solution> {
    let sol_stop = (any::<u32>(), kind(), any::<u32>(), any::<i64>()).prop_map(|(r, kind, n, time)| SolutionStop {
        request: RequestId(r),
        kind,
        node: NodeId(n),
        time,
    });
    let sol_vehicle = (any::<u32>(), prop::collection::vec(sol_stop, 0..5))
        .prop_map(|(id, stops)| SolutionVehicle { id: VehicleId(id), stops });
    (
        (".{0,10}", any::<u32>(), ".{0,10}", any::<bool>(), ids(), ids(), any::<usize>(), any::<i64>()),
        (
            prop::collection::vec(sol_vehicle, 0..4),
            [finite(), finite(), finite()],
            any::<bool>(),
            meta(),
            termination(),
        ),
    )
        .prop_map(
            |(
                (format, version, algorithm, assigned_reassignable, served, unserved, served_count, total),
                (vehicles, t, verified, details, termination),
            )| Solution {
                format,
                version,
                algorithm,
                assigned_reassignable,
                served,
                unserved,
                served_count,
                total_route_duration_s: total,
                vehicles,
                timing: Timing { cost_s: t[0], solution_s: t[1], total_s: t[2] },
                verified,
                termination,
                details,
            },
        )
}

fn termination() -> impl Strategy<Value = Termination> {
    let limit = prop_oneof![
        Just(Limit::WallClockBudget),
        Just(Limit::TimeLimit),
        Just(Limit::TimeBudget),
        Just(Limit::NodeLimit),
        Just(Limit::ColumnCap),
        Just(Limit::TripCap),
        Just(Limit::RouteNodeCap),
        Just(Limit::IterationCap),
        Just(Limit::Backend),
    ];
    prop_oneof![
        Just(Termination::Complete),
        Just(Termination::ProvenOptimal),
        prop::collection::vec(limit, 1..4).prop_map(Termination::cut),
    ]
}

/// Proptest cases: `default`, or `PROPTEST_CASES` from the environment for longer hunts.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(2000), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn instance_files_round_trip(file in instance_file(), pretty in any::<bool>()) {
        let text = if pretty { serde_json::to_string_pretty(&file) } else { serde_json::to_string(&file) }.unwrap();
        let back: InstanceFile = parse_json(Path::new("x.json"), &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(back, file);
    }

    #[test]
    fn solutions_round_trip(sol in solution(), pretty in any::<bool>()) {
        let text = if pretty { serde_json::to_string_pretty(&sol) } else { serde_json::to_string(&sol) }.unwrap();
        let back: Solution = parse_json(Path::new("x.json"), &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        // Exact equality, floats included: serde_json writes the shortest representation that reads back
        // to the same f64.
        prop_assert_eq!(back, sol);
    }
}

/// A generated instance and its status-quo solution, written to disk by `write_json` and read back by the
/// loaders, are equal to what was written; the files carry their format tag and version.
#[test]
fn generated_instance_and_solution_round_trip_through_files() {
    let net = grid(6, 6);
    let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
    let cfg =
        BatchConfig { vehicles: 6, requests: 5, enroute: 0.7, flexibility_s: 600, seed: 11, ..BatchConfig::default() };
    let inst = generate_batch("grid:6x6", &oracle, &sampler, &cfg).unwrap();
    assert!(inst.vehicles().iter().any(|v| !v.onboard.is_empty() || !v.assigned.is_empty()));
    let dir = tempfile::tempdir().unwrap();
    let ipath = dir.path().join("instance.json");
    write_json(&ipath, inst.file()).unwrap();
    let loaded = load_instance(&ipath).unwrap();
    assert_eq!(loaded.file(), inst.file());
    let raw: Value = read_json(&ipath).unwrap();
    assert_eq!(raw["format"], INSTANCE_FORMAT);
    // Without link times the file keeps version 1, which builds that know only version 1 still read.
    assert_eq!(raw["version"], INSTANCE_VERSION_FREE_FLOW);
    assert!(raw.get("link_times_s").is_none());

    let plans: Vec<Vec<Stop>> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
    let timing = Timing { cost_s: 0.1, solution_s: 1.0 / 3.0, total_s: 0.1 + 1.0 / 3.0 };
    let sol = solution_from_plans(&inst, "status-quo", &plans, Holding::Own, timing).unwrap();
    let spath = dir.path().join("solution.json");
    write_json(&spath, &sol).unwrap();
    assert_eq!(load_solution(&spath).unwrap(), sol);
    let raw: Value = read_json(&spath).unwrap();
    assert_eq!(raw["format"], SOLUTION_FORMAT);
    assert_eq!(raw["version"], SOLUTION_VERSION);
    // docs/cli.md: every solve output carries these.
    for key in ["served", "unserved", "total_route_duration_s", "vehicles", "timing", "verified"] {
        assert!(raw.get(key).is_some(), "solution JSON lacks {key}");
    }
    for key in ["cost_s", "solution_s", "total_s"] {
        assert!(raw["timing"].get(key).is_some(), "timing lacks {key}");
    }
    let stop = &raw["vehicles"][0]["stops"][0];
    assert!(stop["kind"] == "pickup" || stop["kind"] == "dropoff", "{stop}");
    for key in ["request", "node", "time"] {
        assert!(stop[key].is_u64(), "stop {key} is not an integer: {stop}");
    }
    // Nothing else is left in the folder (writes go through a temporary file and a rename).
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

/// Optional fields take their documented defaults: `dwell_s` 0, `pax` 1, empty onboard, assigned, plan
/// and meta; a solution without `timing`, `verified`, `assigned_reassignable` or `details`.
#[test]
fn optional_fields_take_their_defaults() {
    let text = r#"{"format": "ridematch-instance", "version": 1, "network": "grid:1x4", "now": 0,
        "requests": [{"id": 0, "origin": 0, "destination": 3, "request_time": 0, "earliest_departure": 0,
                      "latest_departure": 10, "latest_arrival": 100}],
        "vehicles": [{"id": 0, "capacity": 1, "anchor": 0, "anchor_time": 0}]}"#;
    let file: InstanceFile = parse_json(Path::new("min.json"), text).unwrap();
    assert_eq!((file.dwell_s, file.requests[0].pax), (0, 1));
    let v = &file.vehicles[0];
    assert!(v.onboard.is_empty() && v.assigned.is_empty() && v.plan.is_empty() && file.meta.is_empty());
    // An empty meta is not written back.
    assert!(!serde_json::to_string(&file).unwrap().contains("meta"));

    let text = r#"{"format": "ridematch-solution", "version": 2, "algorithm": "x", "served": [], "unserved": [0],
        "served_count": 0, "total_route_duration_s": 0, "vehicles": [], "termination": {"status": "complete"}}"#;
    let sol: Solution = parse_json(Path::new("min.json"), text).unwrap();
    assert!(!sol.verified && !sol.assigned_reassignable && sol.details.is_empty());
    assert_eq!(sol.timing, Timing::default());
}

/// `termination` is required: a file without it is refused naming the field, and a version-1 file
/// (which had none) by its version, saying why; a cut names its limits.
#[test]
fn termination_is_required_and_typed() {
    let dir = tempfile::tempdir().unwrap();
    let base = r#""format": "ridematch-solution", "algorithm": "x", "served": [], "unserved": [0],
        "served_count": 0, "total_route_duration_s": 0, "vehicles": []"#;
    let load = |name: &str, body: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, format!("{{{base}, {body}}}")).unwrap();
        load_solution(&p).map_err(|e| e.to_string())
    };
    let e = load("old.json", r#""version": 1"#.into()).unwrap_err();
    assert!(e.contains("old.json") && e.contains("version: this build reads version 2, found 1"), "{e}");
    assert!(e.contains("termination"), "{e}");
    let e = load("none.json", r#""version": 2"#.into()).unwrap_err();
    assert!(e.contains("none.json") && e.contains("missing field `termination`"), "{e}");
    let e = load("empty.json", r#""version": 2, "termination": {"status": "cut"}"#.into()).unwrap_err();
    assert!(e.contains("termination"), "{e}");
    let e =
        load("bad.json", r#""version": 2, "termination": {"status": "cut", "limits": ["sunset"]}"#.into()).unwrap_err();
    assert!(e.contains("termination") && e.contains("sunset"), "{e}");
    let sol =
        load("cut.json", r#""version": 2, "termination": {"status": "cut", "limits": ["node-limit"]}"#.into()).unwrap();
    assert_eq!(sol.termination, Termination::cut([Limit::NodeLimit]));
    assert!(sol.termination.is_cut() && !sol.termination.is_wall_clock());
}
