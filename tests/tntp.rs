//! The TNTP importer: hand-written fixtures in `tests/fixtures/tntp/`, one test per class of bad input, and
//! every network of `../shared/data/tntp/`.

use ridematch::model::NodeId;
use ridematch::network::tntp::{
    self, load_dir, parse_geojson_nodes, parse_net, parse_node_file, parse_trips, parse_units, DistanceUnit, TimeUnit,
    Units,
};
use ridematch::network::{LinkClass, TravelTimes};
use ridematch::Error;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tntp").join(name)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Asserts `r` is an [`Error::Parse`] for `file` at `line` whose message contains `needle`, and that the
/// displayed error starts with `file:line:`.
#[track_caller]
fn assert_parse_error<T: std::fmt::Debug>(r: Result<T, Error>, file: &str, line: usize, needle: &str) {
    let e = r.expect_err("expected a parse error");
    let shown = e.to_string();
    match &e {
        Error::Parse { path, line: l, msg } => {
            assert!(path.ends_with(file), "path {} does not name {file}: {shown}", path.display());
            assert_eq!(*l, line, "wrong line: {shown}");
            assert!(msg.contains(needle), "message lacks '{needle}': {shown}");
        }
        other => panic!("expected Error::Parse, got {other:?}"),
    }
    assert!(shown.contains(&format!("{file}:{line}: ")), "display lacks file:line: {shown}");
}

// ---------------------------------------------------------------------------------------------------------
// The `tiny` fixture: zones 1, 2 (first thru node 3), through nodes 3..=6, 6 connectors and 6 streets, in
// feet and minutes (README.md). See the comments in tests/fixtures/tntp/tiny/tiny_net.tntp.

#[test]
fn tiny_fixture_counts_units_and_links() {
    let t = load_dir(&fixture("tiny")).unwrap();
    let net = &t.network;
    assert_eq!((net.node_count(), net.link_count()), (6, 12));
    assert_eq!((t.zones, t.first_thru_node), (2, 3));
    assert_eq!(
        t.units,
        Units { time: TimeUnit::Minutes, distance: DistanceUnit::Feet, time_stated: true, distance_stated: true }
    );
    assert!(net.name().starts_with("tntp:") && net.name().ends_with("tiny"));
    assert!(t.files.net.ends_with("tiny_net.tntp"));
    assert!(t.files.coordinates.as_ref().unwrap().ends_with("tiny_node.tntp"));
    assert!(t.files.trips.as_ref().unwrap().ends_with("tiny_trips.tntp"));

    // Zones 1, 2 (ids 0, 1) are not through nodes; 3..=6 are. Coordinates as in tiny_node.tntp.
    let through: Vec<bool> = net.nodes().map(|(_, n)| n.through).collect();
    assert_eq!(through, [false, false, true, true, true, true]);
    let n2 = net.node(NodeId(1));
    assert!(close(n2.x, 3000.0) && close(n2.y, 0.0));
    let n6 = net.node(NodeId(5));
    assert!(close(n6.x, 1500.0) && close(n6.y, 1500.0));

    // Links in file order; TNTP node k is NodeId(k - 1).
    let links: Vec<_> = net.links().map(|(i, a, b, l)| (i, a.0, b.0, l.clone())).collect();
    let (i, a, b, c) = &links[0];
    assert_eq!((*i, *a, *b), (0, 0, 2));
    assert_eq!((c.length_m, c.free_flow_s, c.class), (0, 0, LinkClass::Connector));
    assert!(close(c.capacity_vph, 999_999.0) && close(c.bpr_b, 0.0) && close(c.bpr_power, 4.0));
    assert_eq!(links.iter().filter(|l| l.3.class == LinkClass::Connector).count(), 6);

    // 5280 ft = 1609.344 m -> 1609; 10 min = 600 s.
    let (_, a, b, s) = &links[6];
    assert_eq!((*a, *b, s.length_m, s.free_flow_s, s.class), (2, 3, 1609, 600, LinkClass::Other(1)));
    assert!(close(s.capacity_vph, 1800.0) && close(s.bpr_b, 0.15) && close(s.bpr_power, 4.0));
    // 2640 ft = 804.672 m -> 805; 1.5 min = 90 s; link_type 2 -> Other(2).
    assert_eq!((links[8].3.length_m, links[8].3.free_flow_s, links[8].3.class), (805, 90, LinkClass::Other(2)));
    // Anaheim's 1.090458488 min = 65.43 s -> 65 (rounded once, from the converted value).
    assert_eq!((links[9].3.length_m, links[9].3.free_flow_s), (805, 65));
    // 1000 ft = 304.8 m -> 305; 2 min = 120 s.
    assert_eq!((links[10].1, links[10].2, links[10].3.length_m, links[10].3.free_flow_s), (5, 3, 305, 120));
}

#[test]
fn shortest_paths_never_pass_through_a_zone() {
    let t = load_dir(&fixture("tiny")).unwrap();
    let tt = TravelTimes::free_flow(&t.network).unwrap();
    // TNTP numbering.
    let n = |k: u32| NodeId(k - 1);
    // 3 -> 1 -> 4 through zone 1 would take 0 s; the oracle takes the streets 3 -> 5 -> 6 -> 4.
    assert_eq!(tt.tt(n(3), n(4)), Some(90 + 65 + 120));
    assert_eq!(tt.dist(n(3), n(4)), Some(805 + 805 + 305));
    // 4 -> 1 -> 3 would be 0 s; the only street path is the direct 10-minute link.
    assert_eq!(tt.tt(n(4), n(3)), Some(600));
    // Zones may start and end paths: 1 -> 4 -> 6 -> 2, and 3 -> 1 by its connector.
    assert_eq!(tt.tt(n(1), n(2)), Some(120));
    assert_eq!(tt.tt(n(2), n(1)), Some(120));
    assert_eq!(tt.tt(n(3), n(1)), Some(0));
    assert_eq!(tt.tt(n(1), n(4)), Some(0));

    // Control: the same links with every node a through node do take the zone shortcut.
    let text = std::fs::read_to_string(fixture("tiny/tiny_net.tntp")).unwrap();
    let all_through = text.replace("<FIRST THRU NODE> 3", "<FIRST THRU NODE> 1");
    let net = parse_net(Path::new("tiny_net.tntp"), &all_through, t.units).unwrap().into_network("ctl", &[]).unwrap();
    assert!(net.nodes().all(|(_, n)| n.through));
    let ctl = TravelTimes::free_flow(&net).unwrap();
    assert_eq!(ctl.tt(n(3), n(4)), Some(0));
    assert_eq!(ctl.tt(n(4), n(3)), Some(0));
}

#[test]
fn trips_are_positive_interzonal_cells_in_order() {
    let t = load_dir(&fixture("tiny")).unwrap();
    let od = t.trips.unwrap();
    // 1 -> 1 (0.0) and the intrazonal 2 -> 2 (6.0) are dropped; the file's total 176.5 includes the latter.
    assert_eq!(od.cells.len(), 2);
    assert_eq!((od.cells[0].0, od.cells[0].1), (NodeId(0), NodeId(1)));
    assert!(close(od.cells[0].2, 150.5));
    assert_eq!((od.cells[1].0, od.cells[1].1), (NodeId(1), NodeId(0)));
    assert!(close(od.cells[1].2, 20.0));
    assert!(close(od.total(), 170.5));
}

#[test]
fn trips_order_does_not_depend_on_file_order() {
    let a = "<NUMBER OF ZONES> 3\n<END OF METADATA>\nOrigin 2\n3 : 1; 1 : 2;\nOrigin 1\n3 : 4;\n2 : 5;\n";
    let b = "<END OF METADATA>\nOrigin 1\n2 : 5; 3 : 4;\nOrigin 2\n1 : 2;\n3 : 1;\n";
    let (a, b) = (parse_trips(Path::new("a"), a, 3).unwrap(), parse_trips(Path::new("b"), b, 3).unwrap());
    assert_eq!(a, b);
    let pairs: Vec<_> = a.cells.iter().map(|c| (c.0 .0, c.1 .0)).collect();
    assert_eq!(pairs, [(0, 1), (0, 2), (1, 0), (1, 2)]);
}

#[test]
fn geojson_coordinates_crlf_bom_and_default_units() {
    // geo/: a CRLF net file with a byte-order mark and trailing whitespace, first thru node 1, GeoJSON
    // coordinates (one id written as a string, one point with a third coordinate), no README, no trips.
    let t = load_dir(&fixture("geo")).unwrap();
    assert_eq!((t.network.node_count(), t.network.link_count(), t.zones, t.first_thru_node), (3, 4, 3, 1));
    assert_eq!(t.units, Units::default());
    assert_eq!((t.units.time, t.units.distance), (TimeUnit::Minutes, DistanceUnit::Metres));
    assert!(t.trips.is_none() && t.files.readme.is_none());
    assert!(t.network.nodes().all(|(_, n)| n.through));
    // Longitude and latitude are kept as given.
    let n1 = t.network.node(NodeId(0));
    assert!(close(n1.x, -96.77) && close(n1.y, 43.61));
    let n3 = t.network.node(NodeId(2));
    assert!(close(n3.x, -96.75) && close(n3.y, 43.51));
    // Metres and minutes: 100.4 -> 100, 100.5 -> 101 (halves away from zero); 0.5 min = 30 s, 1.25 = 75 s.
    let got: Vec<_> = t.network.links().map(|(_, _, _, l)| (l.length_m, l.free_flow_s, l.class)).collect();
    assert_eq!(
        got,
        [
            (100, 30, LinkClass::Other(1)),
            (101, 30, LinkClass::Other(1)),
            (250, 75, LinkClass::Other(3)),
            (300, 120, LinkClass::Other(3))
        ]
    );
    assert!(close(t.network.link(0).capacity_vph, 2500.5));
    // The oracle reaches every pair: 1 -> 2 -> 3 -> 1.
    let tt = TravelTimes::free_flow(&t.network).unwrap();
    assert_eq!(tt.unreachable_pairs(), 0);
    assert_eq!(tt.tt(NodeId(0), NodeId(2)), Some(105));
}

#[test]
fn crlf_and_lf_files_parse_the_same() {
    let units = Units::default();
    for f in ["tiny/tiny_net.tntp", "tiny/tiny_trips.tntp", "tiny/tiny_node.tntp"] {
        let lf = std::fs::read_to_string(fixture(f)).unwrap();
        assert!(!lf.contains('\r'));
        let crlf = lf.replace('\n', "\r\n");
        let p = Path::new(f);
        if f.ends_with("_net.tntp") {
            assert_eq!(parse_net(p, &lf, units).unwrap(), parse_net(p, &crlf, units).unwrap());
        } else if f.ends_with("_trips.tntp") {
            assert_eq!(parse_trips(p, &lf, 2).unwrap(), parse_trips(p, &crlf, 2).unwrap());
        } else {
            assert_eq!(parse_node_file(p, &lf, 6).unwrap(), parse_node_file(p, &crlf, 6).unwrap());
        }
    }
}

#[test]
fn units_rule() {
    let p = Path::new("README.md");
    let units = |s: &str| parse_units(p, s).unwrap();
    // No README section, or blank entries (the Berlin and SiouxFalls READMEs): minutes and metres.
    assert_eq!(units("# Net\n\nNo units here.\n"), Units::default());
    assert_eq!(units("## Units\nTime:\nDistance: \nSpeed: \nCost: \n"), Units::default());
    let u = units("## Units\nTime: seconds\nDistance: km\n");
    assert_eq!(
        (u.time, u.distance, u.time_stated, u.distance_stated),
        (TimeUnit::Seconds, DistanceUnit::Kilometres, true, true)
    );
    let u = units("## Units  \n- Time: Hours\n- Distance: Miles  \n");
    assert_eq!((u.time, u.distance), (TimeUnit::Hours, DistanceUnit::Miles));
    let u = units("## Units\nTime: min\n## Other\nDistance: feet\n");
    assert_eq!(
        (u.time, u.time_stated, u.distance, u.distance_stated),
        (TimeUnit::Minutes, true, DistanceUnit::Metres, false)
    );
    assert_eq!(u.to_string(), "time in minutes, distance in metres (default)");
    assert_eq!((TimeUnit::Hours.seconds(), DistanceUnit::Feet.metres()), (3600.0, 0.3048));
    assert_parse_error(
        parse_units(p, "# X\n\n## Units\nTime: fortnights\n"),
        "README.md",
        4,
        "unknown time unit 'fortnights'",
    );
    assert_parse_error(
        parse_units(p, "## Units\nDistance: cubits\n"),
        "README.md",
        2,
        "unknown distance unit 'cubits'",
    );
}

// ---------------------------------------------------------------------------------------------------------
// Bad input: one test per class. `NET` is a valid 3-node, 2-link net file; its lines are numbered below.

const NET: &str = "\
<NUMBER OF ZONES> 1
<NUMBER OF NODES> 3
<FIRST THRU NODE> 2
<NUMBER OF LINKS> 2
<END OF METADATA>

~ init_node term_node capacity length free_flow_time b power speed toll link_type ;
1 2 999999 0 0 0 4 0 0 0 ;
2 3 1800 100 1 0.15 4 0 0 1 ;
";

/// `NET` with its second link row (line 9) replaced.
fn net_row(row: &str) -> String {
    NET.replace("2 3 1800 100 1 0.15 4 0 0 1 ;", row)
}

fn net(text: &str) -> Result<tntp::NetFile, Error> {
    parse_net(Path::new("data/bad_net.tntp"), text, Units::default())
}

#[test]
fn valid_base_net_parses() {
    let f = net(NET).unwrap();
    assert_eq!((f.header.zones, f.header.nodes, f.header.first_thru_node, f.header.links), (1, 3, 2, 2));
    assert_eq!((f.links[1].2.length_m, f.links[1].2.free_flow_s), (100, 60));
}

#[test]
fn missing_net_file_names_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("README.md"), "# nothing\n").unwrap();
    std::fs::write(dir.path().join("x_trips.tntp"), "<END OF METADATA>\n").unwrap();
    let e = load_dir(dir.path()).unwrap_err();
    let shown = e.to_string();
    assert!(matches!(e, Error::Invalid { .. }), "{e:?}");
    assert!(shown.contains(&format!("no *_net.tntp file in {}", dir.path().display())), "{shown}");
    assert!(shown.contains("x_trips.tntp"), "lists what it found: {shown}");
    // A folder that does not exist is an I/O error naming it.
    let gone = dir.path().join("gone");
    let e = load_dir(&gone).unwrap_err();
    assert!(matches!(&e, Error::Io { path, .. } if *path == gone), "{e:?}");
}

#[test]
fn several_net_files_are_ambiguous() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a_net.tntp"), NET).unwrap();
    std::fs::write(dir.path().join("b_net.tntp"), NET).unwrap();
    let shown = load_dir(dir.path()).unwrap_err().to_string();
    assert!(shown.contains("several *_net.tntp files: a_net.tntp, b_net.tntp"), "{shown}");
}

#[test]
fn header_count_missing() {
    let text = NET.replace("<NUMBER OF LINKS> 2\n", "");
    // Reported at <END OF METADATA>, now line 4.
    assert_parse_error(net(&text), "bad_net.tntp", 4, "the metadata has no <NUMBER OF LINKS>");
    let text = NET.replace("<FIRST THRU NODE> 2\n", "");
    assert_parse_error(net(&text), "bad_net.tntp", 4, "no <FIRST THRU NODE>");
    // Without <END OF METADATA> the first link row (now line 7) is not a tag.
    let text = NET.replace("<END OF METADATA>\n", "");
    assert_parse_error(net(&text), "bad_net.tntp", 7, "expected a metadata tag");
    assert_parse_error(net("<NUMBER OF NODES> 3\n\n"), "bad_net.tntp", 2, "no <END OF METADATA> line");
    let text = NET.replace("<NUMBER OF LINKS> 2", "<NUMBER OF LINKS> 2\n<NUMBER OF NODES> 4");
    assert_parse_error(net(&text), "bad_net.tntp", 5, "<NUMBER OF NODES> is repeated (first on line 2)");
}

#[test]
fn header_count_not_numeric() {
    assert_parse_error(
        net(&NET.replace("<NUMBER OF NODES> 3", "<NUMBER OF NODES> three")),
        "bad_net.tntp",
        2,
        "<NUMBER OF NODES> 'three' is not a whole number",
    );
    assert_parse_error(
        net(&NET.replace("<NUMBER OF ZONES> 1", "<NUMBER OF ZONES> -1")),
        "bad_net.tntp",
        1,
        "'-1' is not a whole number",
    );
    assert_parse_error(
        net(&NET.replace("<NUMBER OF LINKS> 2", "<NUMBER OF LINKS>")),
        "bad_net.tntp",
        4,
        "<NUMBER OF LINKS> has no value",
    );
    assert_parse_error(
        net(&NET.replace("<NUMBER OF NODES> 3", "<NUMBER OF NODES> 0")),
        "bad_net.tntp",
        2,
        "not in 1..=",
    );
    assert_parse_error(
        net(&NET.replace("<NUMBER OF ZONES> 1", "<NUMBER OF ZONES> 4")),
        "bad_net.tntp",
        1,
        "<NUMBER OF ZONES> 4 exceeds <NUMBER OF NODES> 3",
    );
    assert_parse_error(
        net(&NET.replace("<FIRST THRU NODE> 2", "<FIRST THRU NODE> 0")),
        "bad_net.tntp",
        3,
        "<FIRST THRU NODE> 0 is not in 1..=4",
    );
}

#[test]
fn node_id_out_of_range() {
    assert_parse_error(
        net(&net_row("0 3 1800 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "init_node 0 is out of range: TNTP nodes are numbered from 1",
    );
    assert_parse_error(
        net(&net_row("2 -3 1800 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "term_node '-3' is not a node number",
    );
    assert_parse_error(
        net(&net_row("2 3.0 1800 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "term_node '3.0' is not a node number",
    );
    assert_parse_error(
        net(&net_row("99999999999 3 1800 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "init_node 99999999999 is out of range",
    );
}

#[test]
fn node_beyond_number_of_nodes() {
    assert_parse_error(
        net(&net_row("2 4 1800 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "term_node 4 is beyond <NUMBER OF NODES> 3",
    );
    // The same in a coordinate file.
    assert_parse_error(
        parse_node_file(Path::new("n_node.tntp"), "Node X Y ;\n1 0 0 ;\n4 1 1 ;\n", 3),
        "n_node.tntp",
        3,
        "node 4 is beyond <NUMBER OF NODES> 3",
    );
}

#[test]
fn non_numeric_field() {
    assert_parse_error(
        net(&net_row("2 3 lots 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "capacity 'lots' is not a number",
    );
    assert_parse_error(
        net(&net_row("2 3 1800 100 1 0.15 4 fast 0 1 ;")),
        "bad_net.tntp",
        9,
        "speed 'fast' is not a number",
    );
    assert_parse_error(
        net(&net_row("2 3 1800 100 1 0.15 4 0 0 1.5 ;")),
        "bad_net.tntp",
        9,
        "link_type '1.5' is not a whole number",
    );
    assert_parse_error(
        parse_node_file(Path::new("n_node.tntp"), "1 0 0 ;\n2 east 0 ;\n3 0 0;\n", 3),
        "n_node.tntp",
        2,
        "x 'east' is not a number",
    );
}

#[test]
fn nan_and_infinity_rejected() {
    for (row, needle) in [
        ("2 3 1800 NaN 1 0.15 4 0 0 1 ;", "length 'NaN' is not a finite number"),
        ("2 3 1800 100 inf 0.15 4 0 0 1 ;", "free_flow_time 'inf' is not a finite number"),
        ("2 3 1800 100 1 0.15 -infinity 0 0 1 ;", "power '-infinity' is not a finite number"),
        ("2 3 1800 100 1 0.15 4 0 nan 1 ;", "toll 'nan' is not a finite number"),
    ] {
        assert_parse_error(net(&net_row(row)), "bad_net.tntp", 9, needle);
    }
    assert_parse_error(
        parse_node_file(Path::new("n_node.tntp"), "1 0 0 ;\n2 0 NaN ;\n", 2),
        "n_node.tntp",
        2,
        "y 'NaN' is not a finite number",
    );
}

#[test]
fn negative_length_time_capacity() {
    for (row, needle) in [
        ("2 3 1800 -100 1 0.15 4 0 0 1 ;", "length -100 is negative"),
        ("2 3 1800 100 -0.5 0.15 4 0 0 1 ;", "free_flow_time -0.5 is negative"),
        ("2 3 -1800 100 1 0.15 4 0 0 1 ;", "capacity -1800 is negative"),
        ("2 3 1800 100 1 -0.15 4 0 0 1 ;", "b -0.15 is negative"),
    ] {
        assert_parse_error(net(&net_row(row)), "bad_net.tntp", 9, needle);
    }
    // Negative zero is zero.
    assert_eq!(net(&net_row("2 3 1800 -0 1 0.15 4 0 0 1 ;")).unwrap().links[1].2.length_m, 0);
}

#[test]
fn overflowing_numbers() {
    assert_parse_error(
        net(&net_row("2 3 1800 1e300 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "length 1e300 metres overflows",
    );
    // 8e7 minutes is 4.8e9 s, beyond what the oracle's 32-bit tables hold.
    assert_parse_error(
        net(&net_row("2 3 1800 100 8e7 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "free_flow_time 8e7 minutes overflows: 4.8e9 s is over 4294967294 s",
    );
    assert_parse_error(
        net(&net_row("2 3 1e999 100 1 0.15 4 0 0 1 ;")),
        "bad_net.tntp",
        9,
        "capacity 1e999 overflows a 64-bit float",
    );
    assert_parse_error(
        net(&net_row("2 3 1800 100 1 0.15 4 0 0 4294967296 ;")),
        "bad_net.tntp",
        9,
        "link_type 4294967296 overflows",
    );
    assert_parse_error(
        net(&NET.replace("<NUMBER OF LINKS> 2", "<NUMBER OF LINKS> 99999999999999999999999")),
        "bad_net.tntp",
        4,
        "<NUMBER OF LINKS> 99999999999999999999999 overflows",
    );
}

#[test]
fn too_few_or_too_many_columns() {
    assert_parse_error(
        net(&net_row("2 3 1800 100 1 0.15 4 ;")),
        "bad_net.tntp",
        9,
        "too few columns: found 7, expected 10 (init_node term_node capacity",
    );
    assert_parse_error(
        net(&net_row("2 3 1800 100 1 0.15 4 0 0 1 7 ;")),
        "bad_net.tntp",
        9,
        "too many columns: found 11, expected 10",
    );
    assert_parse_error(
        parse_node_file(Path::new("n_node.tntp"), "Node X Y ;\n1 0 ;\n", 1),
        "n_node.tntp",
        2,
        "too few columns: found 2, expected 3 (node x y)",
    );
}

#[test]
fn link_count_differs_from_header() {
    assert_parse_error(
        net(&NET.replace("<NUMBER OF LINKS> 2", "<NUMBER OF LINKS> 3")),
        "bad_net.tntp",
        4,
        "<NUMBER OF LINKS> is 3 but the file has 2 links",
    );
    let extra = format!("{NET}3 1 1800 100 1 0.15 4 0 0 1 ;\n");
    assert_parse_error(net(&extra), "bad_net.tntp", 4, "<NUMBER OF LINKS> is 2 but the file has 3 links");
}

const TRIPS: &str =
    "<NUMBER OF ZONES> 2\n<TOTAL OD FLOW> 30\n<END OF METADATA>\n\nOrigin 1\n2 : 10.0;\nOrigin 2\n1 : 20.0;\n";

fn trips(text: &str) -> Result<ridematch::network::OdMatrix, Error> {
    parse_trips(Path::new("data/bad_trips.tntp"), text, 2)
}

#[test]
fn trips_referencing_unknown_zones() {
    assert!(close(trips(TRIPS).unwrap().total(), 30.0));
    assert_parse_error(
        trips(&TRIPS.replace("2 : 10.0;", "3 : 10.0;")),
        "bad_trips.tntp",
        6,
        "destination 3 is not a zone (zones are 1..=2)",
    );
    assert_parse_error(trips(&TRIPS.replace("Origin 2", "Origin 0")), "bad_trips.tntp", 7, "origin 0 is not a zone");
    assert_parse_error(
        trips(&TRIPS.replace("<NUMBER OF ZONES> 2", "<NUMBER OF ZONES> 3")),
        "bad_trips.tntp",
        1,
        "<NUMBER OF ZONES> is 3 here but 2 in the net file",
    );
}

#[test]
fn trips_other_bad_input() {
    assert_parse_error(
        trips(&TRIPS.replace("1 : 20.0;", "1 : -20.0;")),
        "bad_trips.tntp",
        8,
        "trips -20.0 is negative",
    );
    assert_parse_error(
        trips(&TRIPS.replace("1 : 20.0;", "1 : NaN;")),
        "bad_trips.tntp",
        8,
        "trips 'NaN' is not a finite",
    );
    assert_parse_error(
        trips(&TRIPS.replace("1 : 20.0;", "1 : 2 0;")),
        "bad_trips.tntp",
        8,
        "trips '2 0' is not a number",
    );
    assert_parse_error(trips(&TRIPS.replace("1 : 20.0;", "1 = 20.0;")), "bad_trips.tntp", 8, "expected entries");
    assert_parse_error(trips(&TRIPS.replace("Origin 1\n", "")), "bad_trips.tntp", 5, "before the first 'Origin ZONE'");
    assert_parse_error(trips(&TRIPS.replace("Origin 2", "Origin")), "bad_trips.tntp", 7, "expected 'Origin ZONE'");
    assert_parse_error(
        trips(&TRIPS.replace("2 : 10.0;", "2 : 4.0;\n2 : 6.0;")),
        "bad_trips.tntp",
        7,
        "origin 1 destination 2 is given twice (first on line 6)",
    );
    assert_parse_error(
        trips(&TRIPS.replace("1 : 20.0;", "1 : 21.0;")),
        "bad_trips.tntp",
        2,
        "<TOTAL OD FLOW> is 30 but the entries sum to 31",
    );
}

#[test]
fn coordinate_files_must_list_every_node_once() {
    let p = Path::new("n_node.tntp");
    assert_parse_error(
        parse_node_file(p, "1 0 0 ;\n2 0 0 ;\n1 5 5 ;\n", 2),
        "n_node.tntp",
        3,
        "node 1 is listed twice",
    );
    assert_parse_error(
        parse_node_file(p, "Node X Y ;\n1 0 0 ;\n3 0 0 ;\n", 3),
        "n_node.tntp",
        3,
        "node 2 has no coordinates (the file lists 2 of 3 nodes)",
    );
    // GeoJSON problems name the feature.
    let g = Path::new("n.geojson");
    let doc = |features: &str| format!("{{\"type\": \"FeatureCollection\", \"features\": [{features}]}}");
    let pt = |id: &str, xy: &str| {
        format!(
            "{{\"type\": \"Feature\", \"properties\": {{\"id\": {id}}}, \
             \"geometry\": {{\"type\": \"Point\", \"coordinates\": {xy}}}}}"
        )
    };
    let ok = doc(&[pt("1", "[1, 2]"), pt("2", "[3, 4]")].join(","));
    assert_eq!(parse_geojson_nodes(g, &ok, 2).unwrap(), [(1.0, 2.0), (3.0, 4.0)]);
    for (text, field, needle) in [
        (doc(&[pt("1", "[1, 2]"), pt("3", "[3, 4]")].join(",")), "features[1].properties.id", "node 3 is beyond"),
        (doc(&[pt("1", "[1, 2]"), pt("1", "[3, 4]")].join(",")), "features[1].properties.id", "listed twice"),
        (doc(&[pt("1", "[1, 2]"), pt("2", "[3]")].join(",")), "features[1].geometry.coordinates", "not [x, y]"),
        (doc(&[pt("1", "[1, 2]"), pt("-2", "[3, 4]")].join(",")), "features[1].properties.id", "not a node number"),
        (doc(&pt("1", "[1, 2]")), "features", "node 2 has no coordinates"),
        ("{\"features\": [".to_string(), "(document)", "EOF"),
    ] {
        let e = parse_geojson_nodes(g, &text, 2).unwrap_err();
        let shown = e.to_string();
        match &e {
            Error::Document { path, field: f, msg } => {
                assert_eq!((path.as_path(), f.as_str()), (g, field), "{shown}");
                assert!(msg.contains(needle), "{shown}");
            }
            other => panic!("expected Error::Document, got {other:?}"),
        }
    }
}

#[test]
fn load_dir_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for f in ["tiny_net.tntp", "tiny_node.tntp", "tiny_trips.tntp", "README.md"] {
        std::fs::copy(fixture("tiny").join(f), dir.path().join(f)).unwrap();
    }
    assert_eq!(load_dir(dir.path()).unwrap().network.link_count(), 12);
    let trips_file = dir.path().join("tiny_trips.tntp");
    let text = std::fs::read_to_string(&trips_file).unwrap();
    std::fs::write(&trips_file, text.replace("2 :    150.5", "9 :    150.5")).unwrap();
    let e = load_dir(dir.path()).unwrap_err();
    assert!(matches!(&e, Error::Parse { path, line: 7, .. } if *path == trips_file), "{e:?}");
    assert!(e.to_string().contains("destination 9 is not a zone (zones are 1..=2)"), "{e}");
    // A broken README unit stops the load too, naming README.md.
    std::fs::write(&trips_file, text).unwrap();
    std::fs::write(dir.path().join("README.md"), "## Units\nTime: jiffies\n").unwrap();
    assert_parse_error(load_dir(dir.path()), "README.md", 2, "unknown time unit 'jiffies'");
}

// ---------------------------------------------------------------------------------------------------------
// The real networks of ../shared/data/tntp/.

/// `(folder, nodes, links, zones)`, from each README's "Dimensions" and the net files' headers.
const REAL: [(&str, usize, usize, usize); 6] = [
    ("Anaheim", 416, 914, 38),
    ("Berlin-Friedrichshain", 224, 523, 23),
    ("Berlin-Mitte-Center", 398, 871, 36),
    ("Berlin-Prenzlauerberg-Center", 352, 749, 38),
    ("Berlin-Tiergarten", 361, 766, 26),
    ("SiouxFalls", 24, 76, 24),
];

/// The value of `<TAG>` in a TNTP file, read independently of the importer.
fn header_value(text: &str, tag: &str) -> Option<usize> {
    text.lines().find_map(|l| l.trim().strip_prefix(tag)).and_then(|v| v.trim().parse().ok())
}

/// The folder of the shared TNTP networks, or `None` (with a note) outside CI when it is missing.
fn shared_tntp(test: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/tntp");
    if root.is_dir() {
        return Some(root);
    }
    assert!(std::env::var_os("CI").is_none(), "CI is set but the TNTP data folder {} is missing", root.display());
    eprintln!("skipping {test}: no data folder at {}", root.display());
    None
}

#[test]
fn real_networks_load_with_header_counts() {
    let Some(root) = shared_tntp("real_networks_load_with_header_counts") else { return };
    for (name, nodes, links, zones) in REAL {
        let dir = root.join(name);
        let t = load_dir(&dir).unwrap_or_else(|e| panic!("{name}: {e}"));
        let raw = std::fs::read_to_string(&t.files.net).unwrap();
        let hdr = |tag| header_value(&raw, tag).unwrap_or_else(|| panic!("{name}: no {tag}"));
        let net = &t.network;
        assert_eq!(
            (net.node_count(), net.link_count(), t.zones),
            (hdr("<NUMBER OF NODES>"), hdr("<NUMBER OF LINKS>"), hdr("<NUMBER OF ZONES>")),
            "{name}: counts differ from the header"
        );
        assert_eq!((net.node_count(), net.link_count(), t.zones), (nodes, links, zones), "{name}: known counts");
        assert_eq!(t.first_thru_node, hdr("<FIRST THRU NODE>"));
        let non_through = net.nodes().filter(|(_, n)| !n.through).count();
        assert_eq!(non_through, t.first_thru_node - 1, "{name}");

        // Every bundled network has coordinates and trips; the node file wins over SiouxFalls' GeoJSON.
        let coords = t.files.coordinates.as_ref().unwrap().to_string_lossy().into_owned();
        assert!(coords.ends_with(if name == "Anaheim" { ".geojson" } else { "_node.tntp" }), "{name}: {coords}");
        let od = t.trips.as_ref().unwrap();
        assert!(od.cells.iter().all(|&(o, d, w)| o != d && w > 0.0 && o.index() < zones && d.index() < zones));
        assert!(od.cells.windows(2).all(|w| (w[0].0, w[0].1) < (w[1].0, w[1].1)), "{name}: cells sorted");
        let trips_raw = std::fs::read_to_string(t.files.trips.as_ref().unwrap()).unwrap();
        let stated: f64 = trips_raw
            .lines()
            .find_map(|l| l.trim().strip_prefix("<TOTAL OD FLOW>"))
            .and_then(|v| v.trim().parse().ok())
            .unwrap();
        assert!((od.total() - stated).abs() < 0.01, "{name}: trips {} vs stated {stated}", od.total());

        // Units: only Anaheim states them.
        let expect = if name == "Anaheim" {
            Units { time: TimeUnit::Minutes, distance: DistanceUnit::Feet, time_stated: true, distance_stated: true }
        } else {
            Units::default()
        };
        assert_eq!(t.units, expect, "{name}");
        let connectors = net.links().filter(|l| l.3.class == LinkClass::Connector).count();
        assert!(net.links().filter(|l| l.3.class == LinkClass::Connector).all(|l| l.3.free_flow_s == 0));

        let tt = TravelTimes::free_flow(net).unwrap_or_else(|e| panic!("{name}: oracle: {e}"));
        assert_eq!(tt.node_count(), nodes);
        // Every zone can reach every other zone.
        for a in 0..zones as u32 {
            for b in 0..zones as u32 {
                assert!(tt.tt(NodeId(a), NodeId(b)).is_some(), "{name}: zone {} cannot reach zone {}", a + 1, b + 1);
            }
        }
        println!(
            "{name}: {} nodes, {} links, {zones} zones (first thru node {}), {connectors} connectors, {} OD cells \
             ({:.2} trips), {}, {} unreachable ordered pairs",
            net.node_count(),
            net.link_count(),
            t.first_thru_node,
            od.cells.len(),
            od.total(),
            t.units,
            tt.unreachable_pairs(),
        );
    }
}

// ---------------------------------------------------------------------------------------------------------
// Units in the NET spec: `tntp:DIR?time=UNIT&length=UNIT` overrides the README.

use ridematch::network::tntp::UnitOverride;
use ridematch::network::NetSpec;

/// Link 3 -> 4 of `tiny` (row 7 of the net file): length 5280, free-flow time 10.
fn street(spec: &str) -> (i64, i64, Units) {
    let spec = NetSpec::parse(spec).unwrap();
    let NetSpec::Tntp(dir, over) = &spec else { panic!("a TNTP spec") };
    let t = tntp::load_dir_with(dir, *over).unwrap();
    let (_, from, to, link) = t.network.links().nth(6).unwrap();
    assert_eq!((from, to), (NodeId(2), NodeId(3)));
    (link.length_m, link.free_flow_s, t.units)
}

#[test]
fn net_spec_units_parse() {
    let d = fixture("tiny");
    let d = d.to_str().unwrap();
    assert_eq!(NetSpec::parse(&format!("tntp:{d}")).unwrap(), NetSpec::Tntp(d.into(), UnitOverride::default()));
    for (options, time, distance) in [
        ("time=s", Some(TimeUnit::Seconds), None),
        ("length=km", None, Some(DistanceUnit::Kilometres)),
        ("time=h&length=mi", Some(TimeUnit::Hours), Some(DistanceUnit::Miles)),
        ("length=ft&time=min", Some(TimeUnit::Minutes), Some(DistanceUnit::Feet)),
        ("length=m", None, Some(DistanceUnit::Metres)),
    ] {
        assert_eq!(
            NetSpec::parse(&format!("tntp:{d}?{options}")).unwrap(),
            NetSpec::Tntp(d.into(), UnitOverride { time, distance }),
            "{options}"
        );
    }
}

#[test]
fn net_spec_bad_units_are_named() {
    for (options, problem) in [
        ("time=fortnight", "time 'fortnight' is not a time unit (s, min or h)"),
        ("time=minutes", "time 'minutes' is not a time unit (s, min or h)"),
        ("length=cubit", "length 'cubit' is not a length unit (m, km, ft or mi)"),
        ("speed=5", "unknown option 'speed' (time or length)"),
        ("time", "option 'time' is not KEY=VALUE"),
        ("time=s&time=h", "time is given twice"),
        ("", "option '' is not KEY=VALUE"),
    ] {
        let spec = format!("tntp:some/Town?{options}");
        let e = NetSpec::parse(&spec).expect_err(options).to_string();
        assert!(e.contains(&format!("network '{spec}'")) && e.contains(problem), "{options}: {e}");
    }
}

#[test]
fn net_spec_units_change_link_time_and_length() {
    let d = fixture("tiny");
    let d = d.to_str().unwrap();
    // The README says minutes and feet: 5280 ft = 1609 m, 10 min = 600 s.
    let (m, s, units) = street(&format!("tntp:{d}"));
    assert_eq!((m, s), (1609, 600));
    assert_eq!((units.time, units.distance), (TimeUnit::Minutes, DistanceUnit::Feet));
    let (m, s, units) = street(&format!("tntp:{d}?time=s&length=m"));
    assert_eq!((m, s), (5280, 10));
    assert_eq!((units.time, units.distance), (TimeUnit::Seconds, DistanceUnit::Metres));
    assert!(units.time_stated && units.distance_stated);
    // Only the time overridden: the README's feet stay.
    let (m, s, units) = street(&format!("tntp:{d}?time=h"));
    assert_eq!((m, s, units.distance), (1609, 36_000, DistanceUnit::Feet));
    let (m, _, _) = street(&format!("tntp:{d}?length=mi"));
    assert_eq!(m, 8_497_336); // 5280 mi × 1609.344 m
    let (m, _, _) = street(&format!("tntp:{d}?length=km"));
    assert_eq!(m, 5_280_000);
}

/// The `network` verb reports the free-flow speeds, which the units move.
#[test]
fn network_verb_reports_speeds_under_the_spec_units() {
    let d = fixture("tiny");
    let speeds = |spec: String| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ridematch"))
            .args(["network", "--network", &spec])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["free_flow_speed_kmh"].clone()
    };
    let base = speeds(format!("tntp:{}", d.display()));
    let fast = speeds(format!("tntp:{}?time=s", d.display()));
    let (b, f) = (base["median"].as_f64().unwrap(), fast["median"].as_f64().unwrap());
    assert!(b > 5.0 && b < 100.0, "{base}");
    // Seconds instead of minutes: every time 60 × shorter (up to the rounding to whole seconds).
    assert!((f / b - 60.0).abs() < 3.0, "{base} {fast}");
}

/// A path too long for the oracle's tables is named by 1-based TNTP node numbers and the net file.
#[test]
fn path_overflow_names_tntp_nodes_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("Long_net.tntp");
    // Two links of 5·10^7 min = 3·10^9 s each: each fits, the path 1 -> 2 -> 3 does not.
    std::fs::write(
        &net,
        "<NUMBER OF ZONES> 0\n<NUMBER OF NODES> 3\n<FIRST THRU NODE> 1\n<NUMBER OF LINKS> 2\n<END OF METADATA>\n\
         1 2 100 10 50000000 0 4 0 0 1 ;\n2 3 100 10 50000000 0 4 0 0 1 ;\n",
    )
    .unwrap();
    let spec = format!("tntp:{}", dir.path().display());
    let loaded = NetSpec::parse(&spec).unwrap().load().unwrap();
    let e = loaded.oracle().expect_err("the path overflows").to_string();
    let file = net.display().to_string();
    assert!(e.contains(&file) && e.contains("from TNTP node 1 to TNTP node 3"), "{e}");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["network", "--network", &spec])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&file) && stderr.contains("from TNTP node 1 to TNTP node 3"), "{stderr}");
}

/// A byte-order mark before a README's first line does not hide its `## Units` heading.
#[test]
fn a_byte_order_mark_in_the_readme_is_skipped() {
    let p = Path::new("README.md");
    let u = parse_units(p, "\u{feff}## Units\nTime: seconds\nDistance: km\n").unwrap();
    assert_eq!((u.time, u.distance), (TimeUnit::Seconds, DistanceUnit::Kilometres));
}

/// The units docs/networks.md recommends for each shared network give urban free-flow speeds (median
/// and aggregate in 20–60 km/h), and the defaults do not for Berlin and Sioux Falls.
#[test]
fn recommended_units_give_urban_speeds_on_the_shared_networks() {
    let Some(root) = shared_tntp("recommended_units_give_urban_speeds_on_the_shared_networks") else { return };
    let speeds = |name: &str, options: &str| {
        let spec = format!("tntp:{}{options}", root.join(name).display());
        let loaded = NetSpec::parse(&spec).unwrap().load().unwrap();
        let (_, median, aggregate) = ridematch::network::free_flow_speeds(&loaded.network).unwrap();
        (median, aggregate)
    };
    // 20–60 km/h, with a tolerance for Sioux Falls' 60 km/h exactly.
    let urban = |(m, a): (f64, f64)| [m, a].iter().all(|s| (20.0..=60.0 + 1e-6).contains(s));
    for (name, recommended) in [
        ("Anaheim", ""),
        ("Berlin-Friedrichshain", "?time=s&length=ft"),
        ("Berlin-Mitte-Center", "?time=s&length=ft"),
        ("Berlin-Prenzlauerberg-Center", "?time=s&length=ft"),
        ("Berlin-Tiergarten", "?time=s&length=ft"),
        ("SiouxFalls", "?length=km"),
    ] {
        let s = speeds(name, recommended);
        assert!(urban(s), "{name}{recommended}: {s:?} km/h");
        if !recommended.is_empty() {
            assert!(!urban(speeds(name, "")), "{name}: the default units already give urban speeds");
        }
    }
}
