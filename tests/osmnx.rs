//! The OSMnx importer and the request CSV reader: hand-written fixtures (tests/fixtures/osmnx/) and the
//! shared Manhattan files.

#[path = "common/data.rs"]
mod data;

use ridematch::ids::NodeId;
use ridematch::network::osmnx::{self, OsmnxImport};
use ridematch::network::requests_csv::{self, NodeLocator, DEFAULT_SNAP_MARGIN_M};
use ridematch::network::{LinkClass, NetSpec, TravelTimes};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/osmnx").join(name)
}

fn small() -> OsmnxImport {
    osmnx::load(&fixture("small.json")).unwrap()
}

/// The small fixture's text with `from` replaced by `to`, loaded from a temporary file.
fn load_edited(from: &str, to: &str) -> (String, tempfile::TempDir) {
    let text = std::fs::read_to_string(fixture("small.json")).unwrap();
    assert!(text.contains(from), "fixture has no '{from}'");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    (osmnx::load(&path).unwrap_err().to_string(), dir)
}

#[test]
fn small_fixture_keeps_the_largest_component_and_the_fastest_parallel() {
    let imp = small();
    // 11 → 12 → 13 → 11 is the largest component; 14 (a dead end) and 15 (isolated) go.
    assert_eq!(imp.osm_ids, vec![11, 12, 13]);
    assert_eq!((imp.file_nodes, imp.file_links), (5, 6));
    assert_eq!((imp.dropped_nodes, imp.merged_parallel, imp.dropped_links), (2, 1, 1));
    let net = &imp.network;
    assert_eq!((net.node_count(), net.link_count()), (3, 4));
    let links: Vec<_> = net.links().map(|(_, a, b, l)| (a.0, b.0, l.length_m, l.free_flow_s, l.class)).collect();
    assert_eq!(
        links,
        vec![
            (0, 1, 120, 5, LinkClass::Arterial), // key 1, 5.4 s, beats key 0's 10 s
            (1, 0, 111, 1, LinkClass::Local),    // 0.2 s rounds up to 1 s
            (1, 2, 84, 8, LinkClass::Local),
            (2, 0, 140, 1, LinkClass::Local), // travel_time 0 → 1 s; no speed_kmph: length/time
        ]
    );
    for (_, _, _, l) in net.links() {
        let want = if l.class == LinkClass::Arterial { 1800.0 } else { 900.0 };
        assert!((l.capacity_vph - want).abs() < 1e-9, "{l:?}");
    }
    assert_eq!(imp.lon_lat[2], (-73.999, 40.701));
}

#[test]
fn small_fixture_coordinates_are_planar_metres() {
    let imp = small();
    let net = &imp.network;
    let (a, b) = (net.node(NodeId(0)), net.node(NodeId(1)));
    // 0.001° of latitude is 111.2 m.
    let d = (a.x - b.x).hypot(a.y - b.y);
    assert!((d - 111.2).abs() < 0.5, "{d}");
    let (c, _) = (net.node(NodeId(2)), ());
    // 0.001° of longitude at 40.7° N is 84.3 m.
    assert!(((c.x - b.x) - 84.3).abs() < 0.5, "{}", c.x - b.x);
    let (x0, y0, x1, y1) = net.bounds().unwrap();
    assert!((x1 - x0 - 84.3).abs() < 0.5 && (y1 - y0 - 111.2).abs() < 0.5);
}

#[test]
fn bad_inputs_name_the_file_and_the_field() {
    let cases = [
        (r#""length": 84.3"#, r#""length": -3"#, "links[3].length: -3 is not a length"),
        (r#""travel_time": 7.6"#, r#""travel_time": -1"#, "links[3].travel_time: -1 is not a travel time"),
        (r#""target": 13"#, r#""target": 99"#, "links[3].target: 99 is not a node id"),
        (r#""source": 11, "target": 12, "key": 0"#, r#""target": 12, "key": 0"#, "links[0].source: missing"),
        (r#""x": -73.999, "id": 13"#, r#""x": "w", "id": 13"#, "nodes[2].x: \"w\" is not a longitude"),
        (r#""id": 14"#, r#""id": 11"#, "nodes[3].id: 11 is also nodes[0].id"),
        (r#""y": 40.700"#, r#""y": 95"#, "nodes[0].y: 95 is not a latitude"),
        (r#""crs": "epsg:4326""#, r#""crs": "epsg:32618""#, "graph.crs: \"epsg:32618\" is not epsg:4326"),
        (r#""speed_kmph": 80.0"#, r#""speed_kmph": 0"#, "links[1].speed_kmph: 0 is not a positive speed"),
    ];
    for (from, to, want) in cases {
        let (msg, _dir) = load_edited(from, to);
        assert!(msg.contains("bad.json: ") && msg.contains(want), "{to}: got {msg}");
    }
    let (msg, _dir) = load_edited("\"links\"", "\"lanks\"");
    assert!(msg.contains("links: missing, or not an array"), "{msg}");
    let err = NetSpec::parse("osmnx:/no/such/file.json").unwrap().load().unwrap_err();
    assert_eq!(err.kind().exit_code(), 2);
}

#[test]
fn net_spec_reads_osmnx() {
    let spec = format!("osmnx:{}", fixture("small.json").display());
    assert_eq!(NetSpec::parse(&spec).unwrap(), NetSpec::Osmnx(fixture("small.json")));
    assert!(NetSpec::parse("osmnx:").is_err());
    let loaded = NetSpec::parse(&spec).unwrap().load().unwrap();
    assert_eq!(loaded.network.node_count(), 3);
    assert_eq!(loaded.oracle().unwrap().unreachable_pairs(), 0);
}

fn write_csv(dir: &tempfile::TempDir, body: &str) -> PathBuf {
    let path = dir.path().join("req.csv");
    std::fs::write(&path, format!("request_id,o_lat,o_lon,d_lat,d_lon,departure_time,passengers\n{body}")).unwrap();
    path
}

#[test]
fn small_requests_are_snapped_counted_and_sorted() {
    let imp = small();
    let dir = tempfile::tempdir().unwrap();
    let path = write_csv(
        &dir,
        "0,40.7001,-74.0,40.7009,-73.9991,2014-12-21 00:10:00,1\n\
         1,40.7001,-74.0,40.7002,-74.0001,2014-12-21 00:11:00,2\n\
         2,40.80,-74.0,40.701,-74.0,2014-12-21 00:12:00,1\n\
         3,40.701,-74.0,40.7,-74.0,2014-12-21 00:05:00,1\n\
         4,40.701,-73.999,40.7,-74.0,2014-12-22 00:00:01,3\n",
    );
    let r = requests_csv::read(&path, &imp, DEFAULT_SNAP_MARGIN_M).unwrap();
    assert_eq!((r.rows, r.same_node, r.outside, r.out_of_order), (5, 1, 1, 1));
    let got: Vec<_> = r.requests.iter().map(|q| (q.id, q.time_s, q.origin.0, q.destination.0, q.pax)).collect();
    assert_eq!(got, vec![(3, 300, 1, 0, 1), (0, 600, 0, 2, 1), (4, 86_401, 2, 0, 3)]);
}

#[test]
fn malformed_request_rows_are_refused_with_line_and_column() {
    let imp = small();
    let dir = tempfile::tempdir().unwrap();
    let ok = "0,40.7001,-74.0,40.7009,-73.9991,2014-12-21 00:10:00,1\n";
    let cases = [
        ("1,40.7,x,40.7,-74.0,2014-12-21 00:10:00,1\n", ":3: column o_lon: 'x' is not a longitude"),
        ("1,40.7,-74.0,40.7,-74.0,2014-12-21 25:10:00,1\n", ":3: column departure_time: '2014-12-21 25:10:00'"),
        ("1,40.7,-74.0,40.7,-74.0,2014-12-21 00:10:00,0\n", ":3: column passengers: '0'"),
        ("0,40.7,-74.0,40.7,-74.0,2014-12-21 00:10:00,1\n", ":3: column request_id: 0 appears twice"),
        ("1,40.7,-74.0\n", ":3:"),
    ];
    for (row, want) in cases {
        let path = write_csv(&dir, &format!("{ok}{row}"));
        let msg = requests_csv::read(&path, &imp, DEFAULT_SNAP_MARGIN_M).unwrap_err().to_string();
        assert!(msg.contains("req.csv") && msg.contains(want), "{row}: got {msg}");
    }
}

#[test]
fn manhattan_imports_whole_and_its_requests_snap() {
    let Some(dir) = data::nyc_dir("manhattan_imports_whole_and_its_requests_snap") else { return };
    let imp = osmnx::load(&dir.join("manhattan_network.json")).unwrap();
    // The file: 4,197 nodes, 7,534 links; 5 are slower parallels; the graph is strongly connected.
    assert_eq!((imp.file_nodes, imp.file_links), (4197, 7534));
    assert_eq!((imp.merged_parallel, imp.dropped_nodes, imp.dropped_links), (5, 0, 0));
    assert_eq!((imp.network.node_count(), imp.network.link_count()), (4197, 7529));
    let (x0, y0, x1, y1) = imp.network.bounds().unwrap();
    // Manhattan is about 8.5 km wide and 18.6 km long (in the projection's axes).
    assert!((8000.0..9000.0).contains(&(x1 - x0)) && (18_000.0..19_500.0).contains(&(y1 - y0)));
    let tt = TravelTimes::free_flow(&imp.network).unwrap();
    assert_eq!(tt.unreachable_pairs(), 0);

    let r = requests_csv::read(&dir.join("nyc_20k.csv"), &imp, DEFAULT_SNAP_MARGIN_M).unwrap();
    assert_eq!(r.rows, 19_979);
    assert_eq!(
        (r.requests.len(), r.outside, r.same_node, r.out_of_order),
        MANHATTAN_REQUEST_COUNTS,
        "kept, outside, same node, out of order"
    );
    assert!(r.requests.windows(2).all(|w| w[0].time_s <= w[1].time_s));
    assert_eq!(r.requests[0].time_s, 0);

    // Nearest node by the R*-tree agrees with a linear scan on 200 rows' origins.
    let text = std::fs::read_to_string(dir.join("nyc_20k.csv")).unwrap();
    let locator = NodeLocator::new(&imp);
    for line in text.lines().skip(1).step_by(97).take(200) {
        let f: Vec<f64> = line.split(',').skip(1).take(4).map(|v| v.parse().unwrap()).collect();
        for (lat, lon) in [(f[0], f[1]), (f[2], f[3])] {
            let (x, y) = imp.projection.project(lon, lat);
            let (_, d) = locator.nearest(x, y).unwrap();
            let linear = imp.network.nodes().map(|(_, n)| (n.x - x).hypot(n.y - y)).fold(f64::INFINITY, f64::min);
            assert!((d - linear).abs() < 1e-9, "{line}: tree {d} m, scan {linear} m");
        }
    }
}

/// Measured on nyc_20k.csv with a 500 m margin: (kept, outside, same node, out of order).
const MANHATTAN_REQUEST_COUNTS: (usize, usize, usize, usize) = (18_021, 1_779, 179, 0);

#[test]
fn ten_node_grid_imports_whole() {
    let imp = osmnx::load(&fixture("grid10.json")).unwrap();
    assert_eq!((imp.file_nodes, imp.file_links, imp.network.node_count(), imp.network.link_count()), (10, 26, 10, 26));
    assert_eq!((imp.merged_parallel, imp.dropped_nodes, imp.dropped_links), (0, 0, 0));
    assert_eq!(TravelTimes::free_flow(&imp.network).unwrap().unreachable_pairs(), 0);
}

#[test]
fn nan_coordinates_and_empty_files_are_refused() {
    // OSMnx (Python's json) writes NaN for a missing float; it is not a longitude.
    let (msg, _dir) = load_edited(r#""x": -73.999, "id": 13"#, r#""x": NaN, "id": 13"#);
    assert!(msg.contains("bad.json") && msg.contains("NaN"), "{msg}");
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.json");
    std::fs::write(&empty, "").unwrap();
    let msg = osmnx::load(&empty).unwrap_err().to_string();
    assert!(msg.contains("empty.json") && msg.contains("empty"), "{msg}");
    let imp = small();
    let path = write_csv(&dir, "0,NaN,-74.0,40.7009,-73.9991,2014-12-21 00:10:00,1\n");
    let msg = requests_csv::read(&path, &imp, DEFAULT_SNAP_MARGIN_M).unwrap_err().to_string();
    assert!(msg.contains("req.csv:2: column o_lat: 'NaN' is not a latitude"), "{msg}");
    let path = write_csv(&dir, "0,40.7,inf,40.7009,-73.9991,2014-12-21 00:10:00,1\n");
    let msg = requests_csv::read(&path, &imp, DEFAULT_SNAP_MARGIN_M).unwrap_err().to_string();
    assert!(msg.contains("column o_lon: 'inf' is not a longitude"), "{msg}");
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let msg = requests_csv::read(&empty, &imp, DEFAULT_SNAP_MARGIN_M).unwrap_err().to_string();
    assert!(msg.contains("empty.csv") && msg.contains("no column request_id"), "{msg}");
    // A header alone is a file without requests: nothing to keep, nothing refused.
    let path = write_csv(&dir, "");
    let r = requests_csv::read(&path, &imp, DEFAULT_SNAP_MARGIN_M).unwrap();
    assert_eq!((r.rows, r.requests.len()), (0, 0));
}
