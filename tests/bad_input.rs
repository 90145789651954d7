//! Bad input (issue 2, "Bad input"; docs/cli.md): one test per class, through the library loaders and the
//! CLI. Each must give a message naming the file, the field or line, and the problem; a non-zero exit;
//! never a panic; and no output file when `--out` was given.
//!
//! Every instance fixture in `tests/fixtures/bad/` is `valid.json` (grid:3x3, 20 s per link, so
//! `tt(a, b)` = 20 s × the Manhattan distance) with exactly one defect, named by the file.

use ridematch::io::{load_instance, load_solution};
use ridematch::network::NetSpec;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bad(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad").join(name)
}

fn cli_fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cli").join(name)
}

/// Runs the binary, expecting failure: returns (exit code, stderr).
fn fails(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeded; stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?} wrote to stdout on failure: {}", String::from_utf8_lossy(&out.stdout));
    (out.status.code().expect("exited, not killed"), stderr)
}

fn assert_mentions(msg: &str, fragments: &[&str]) {
    for f in fragments {
        assert!(msg.contains(f), "message lacks {f:?}:\n{msg}");
    }
}

/// A CLI command given `--out OUT` in a fresh folder fails with every fragment in its message and leaves
/// the folder empty (no output, no temporary file).
fn fails_without_output(args: &[&str], fragments: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", out.to_str().unwrap()]);
    let (code, stderr) = fails(&all);
    assert_eq!(code, 2, "errors exit 2 (1 is reserved for a solution that fails `check`): {stderr}");
    assert_mentions(&stderr, fragments);
    assert!(!out.exists(), "{args:?} failed but wrote {}", out.display());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{args:?} left files behind");
    stderr
}

/// The instance fixture `name` is rejected by `load_instance`, by `solve` and by `check`, each message
/// naming the file and holding every fragment.
fn rejects_instance(name: &str, fragments: &[&str]) {
    let path = bad(name);
    let p = path.to_str().unwrap();
    let e = load_instance(&path).err().unwrap_or_else(|| panic!("{name} was accepted"));
    let msg = e.to_string();
    assert_mentions(&msg, &[p]);
    assert_mentions(&msg, fragments);
    let stderr = fails_without_output(&["solve", "--instance", p, "--algo", "status-quo"], fragments);
    assert_mentions(&stderr, &[p]);
    // The message is said once, not repeated by the error chain.
    assert_eq!(stderr.matches(fragments[0]).count(), 1, "repeated message: {stderr}");
    let sol = cli_fixture("solution.json");
    let (code, stderr) = fails(&["check", "--instance", p, "--solution", sol.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &[p]);
    assert_mentions(&stderr, fragments);
}

#[test]
fn the_base_fixture_is_valid() {
    // So that each bad fixture fails for its own defect only.
    let inst = load_instance(&bad("valid.json")).unwrap();
    assert_eq!((inst.requests().len(), inst.vehicles().len(), inst.pool().len()), (3, 2, 2));
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["solve", "--instance", bad("valid.json").to_str().unwrap(), "--algo", "status-quo"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

// --- Malformed documents: serde errors carry the field path, line and column. ----------------------

#[test]
fn malformed_json_names_line_and_column() {
    // syntax.json lacks the comma after `"now": 1000` on line 5; the parser notices at line 6 column 3.
    rejects_instance("syntax.json", &["expected `,` or `}` at line 6 column 3"]);
}

#[test]
fn wrong_type_names_the_field() {
    rejects_instance(
        "wrong_type.json",
        &["vehicles[0].capacity", "invalid type: string \"four\", expected u32", "line 42"],
    );
}

#[test]
fn missing_field_is_named() {
    rejects_instance("missing_field.json", &["missing field `latest_arrival`", "requests[1]"]);
}

#[test]
fn unknown_field_is_named() {
    rejects_instance("unknown_field.json", &["unknown field `colour`", "vehicles[1].colour"]);
}

#[test]
fn nan_is_not_a_number() {
    rejects_instance("nan.json", &["JSON has no NaN", "now", "line 5 column 10"]);
}

#[test]
fn negative_capacity_is_rejected() {
    rejects_instance("negative_capacity.json", &["invalid value: integer `-1`, expected u32", "vehicles[0].capacity"]);
}

#[test]
fn negative_pax_is_rejected() {
    rejects_instance("negative_pax.json", &["invalid value: integer `-1`, expected u32", "requests[1].pax"]);
}

#[test]
fn negative_dwell_is_rejected() {
    rejects_instance("negative_dwell.json", &["dwell_s: -5 s must be between 0 and 86400"]);
}

#[test]
fn float_time_that_would_overflow_is_rejected() {
    rejects_instance("overflow_float.json", &["floating point `1e+30`, expected i64", "vehicles[1].anchor_time"]);
}

#[test]
fn integer_time_beyond_i64_is_rejected() {
    // 99999999999999999999 > i64::MAX: serde_json reads it as a float, which an i64 field refuses.
    rejects_instance("overflow_integer.json", &["expected i64", "requests[1].latest_arrival", "line 25"]);
}

#[test]
fn time_beyond_the_accepted_range_is_rejected() {
    // 9e18 fits an i64 but is beyond MAX_ABS_TIME (1e12 s), where sums of times could overflow.
    rejects_instance(
        "beyond_max_time.json",
        &["requests[0] (request 0).latest_arrival: 9000000000000000000 is beyond ±1000000000000 s"],
    );
}

// --- Semantic faults: Instance::new names the entity, the field and the value. -------------------

#[test]
fn latest_departure_before_earliest_is_rejected() {
    rejects_instance("q_before_e.json", &["requests[0] (request 0).latest_departure: q_r = 980 is before e_r = 990"]);
}

#[test]
fn latest_arrival_before_direct_arrival_is_rejected() {
    // r0 goes from node 0 to node 8 of grid:3x3: 4 links, H = 80 s.
    rejects_instance(
        "l_before_e_plus_h.json",
        &["requests[0] (request 0).latest_arrival: l_r = 1060 is before e_r + H_r = 990 + 80 = 1070"],
    );
}

#[test]
fn unknown_node_is_rejected() {
    rejects_instance(
        "unknown_node.json",
        &["requests[1] (request 1).destination: unknown node 9 (the network has 9 nodes)"],
    );
}

#[test]
fn capacity_zero_is_rejected() {
    rejects_instance("capacity_zero.json", &["vehicles[0] (vehicle 0).capacity: must be at least 1"]);
}

#[test]
fn duplicate_id_is_rejected() {
    rejects_instance("duplicate_id.json", &["requests[1] (request 0): id 0 must equal its position 1"]);
}

#[test]
fn non_dense_id_is_rejected() {
    rejects_instance("non_dense_id.json", &["vehicles[1] (vehicle 3): id 3 must equal its position 1"]);
}

#[test]
fn onboard_load_over_capacity_is_rejected() {
    rejects_instance(
        "onboard_over_capacity.json",
        &["vehicles[1] (vehicle 1).onboard: 2 passengers on board exceed capacity 1"],
    );
}

#[test]
fn infeasible_existing_plan_is_rejected() {
    // Vehicle 1 is at node 4 at 1005; r2's destination, node 8, is 40 s away: 1045 > l = 1030.
    rejects_instance(
        "infeasible_plan.json",
        &["vehicles[1].plan: vehicle 1, stop 0, request 2: z2 latest arrival broken by 15 s"],
    );
}

#[test]
fn request_held_by_two_vehicles_is_rejected() {
    rejects_instance("held_twice.json", &["vehicles[1] (vehicle 1).onboard: request 2 is already held by vehicle 0"]);
}

#[test]
fn anchor_time_before_now_is_rejected() {
    rejects_instance("anchor_before_now.json", &["vehicles[0] (vehicle 0).anchor_time: 999 is before now = 1000"]);
}

// --- Networks. ------------------------------------------------------------------------------------

#[test]
fn bad_net_spec_in_an_instance_is_rejected() {
    rejects_instance("net_grid_0x3.json", &["network 'grid:0x3': rows and columns must be at least 1"]);
    rejects_instance("net_grid_ax3.json", &["network 'grid:ax3': rows 'a' is not a whole number"]);
    rejects_instance("net_foo.json", &["network 'foo': expected downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE"]);
}

#[test]
fn bad_net_spec_on_the_command_line_is_rejected() {
    for (net, problem) in [
        ("grid:0x3", "rows and columns must be at least 1"),
        ("grid:3x0", "rows and columns must be at least 1"),
        ("grid:ax3", "rows 'a' is not a whole number"),
        ("grid:3", "a grid is written grid:ROWSxCOLS"),
        ("grid:99999x99999", "at most 20000 nodes"),
        ("foo", "expected downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE"),
        ("tntp:", "tntp: needs a folder"),
    ] {
        let label = format!("network '{net}'");
        fails_without_output(
            &["generate", "batch", "--vehicles", "2", "--requests", "2", "--network", net],
            &[label.as_str(), problem],
        );
        let (code, stderr) = fails(&["network", "--network", net]);
        assert_eq!(code, 2);
        assert_mentions(&stderr, &[label.as_str(), problem]);
    }
}

#[test]
fn tntp_folder_without_a_net_file_is_rejected() {
    // The importer (src/network/tntp.rs) is written elsewhere; whatever it says must name the folder.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("Town_trips.tntp"), "<NUMBER OF ZONES> 1\n<TOTAL OD FLOW> 0\n<END OF METADATA>\n")
        .unwrap();
    let d = dir.path().to_str().unwrap();
    let spec = format!("tntp:{d}");
    let e = NetSpec::parse(&spec).unwrap().load().expect_err("no net file, no network");
    assert_mentions(&e.to_string(), &[d]);
    let (code, stderr) = fails(&["network", "--network", &spec]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &[d]);
    fails_without_output(&["generate", "batch", "--vehicles", "2", "--requests", "2", "--network", &spec], &[d]);
}

#[test]
fn network_without_long_enough_trips_is_rejected() {
    // grid:2x2: every trip is at most 2 links (40 s), under MIN_TRIP_S = 60 s.
    fails_without_output(
        &["generate", "batch", "--vehicles", "2", "--requests", "2", "--network", "grid:2x2"],
        &["grid:2x2", "no origin–destination pair at least 60 s apart"],
    );
}

/// A congested batch's link times (`link_times_s`, version 2): the fixtures are `valid.json` at version 2
/// with 24 link times of 20 s (grid:3x3's free flow), one of them or their count wrong.
#[test]
fn bad_link_times_in_an_instance_are_rejected() {
    rejects_instance("link_times_count.json", &["link_times_s: 23 times for 24 links of network 'grid:3x3'"]);
    rejects_instance("link_times_negative.json", &["link_times_s[5]: -20 s is negative (0 to 86400 s)"]);
    rejects_instance(
        "link_times_float.json",
        &["link_times_s[7]: invalid type: floating point `20.5`, expected i64", "line 5"],
    );
}

// --- Command-line values. -------------------------------------------------------------------------

#[test]
fn bad_generator_values_are_rejected() {
    let batch = ["generate", "batch", "--vehicles", "3", "--requests", "3", "--network", "grid:4x4"];
    for (extra, fragments) in [
        (&["--enroute", "2"][..], &["--enroute: 2 must be a fraction in [0, 1]"][..]),
        (&["--enroute", "-0.5"], &["--enroute: -0.5 must be a fraction in [0, 1]"]),
        (&["--enroute", "NaN"], &["--enroute: NaN must be a fraction in [0, 1]"]),
        (&["--capacity", "0"], &["--capacity: 0 must be between 1 and 1000"]),
        (&["--capacity", "-1"], &["'-1'", "--capacity"]),
        (&["--flexibility-min", "-1"], &["--flexibility-min: -1 is not a non-negative number of minutes"]),
        (&["--flexibility-min=-1"], &["--flexibility-min: -1 is not a non-negative number of minutes"]),
        (&["--flexibility-min", "NaN"], &["--flexibility-min: NaN is not a non-negative number of minutes"]),
        (&["--flexibility-min", "1e300"], &["--flexibility-min: 1e300 is not a non-negative number of minutes"]),
        (&["--flexibility-min", "1e308"], &["--flexibility-min: 1e308 is not a non-negative number of minutes"]),
        (&["--enroute", "1e308"], &["--enroute: 1e308 must be a fraction in [0, 1]"]),
        (&["--seed", "x"], &["'x'", "--seed"]),
        (&["--demand", "psychic"], &["invalid value 'psychic' for '--demand", "auto, uniform, od, gravity, hotspots"]),
        (&["--demand", "od"], &["--demand od: network 'grid:4x4' has no OD matrix"]),
    ] {
        let mut args = batch.to_vec();
        args.extend_from_slice(extra);
        fails_without_output(&args, fragments);
    }
    // The fleet size: zero, negative, not a number.
    for (v, fragment) in [("0", "--vehicles: 0 must be between 1"), ("-3", "'-3'"), ("many", "'many'")] {
        let args = ["generate", "batch", "--vehicles", v, "--requests", "3", "--network", "grid:4x4"];
        let stderr = fails_without_output(&args, &[fragment]);
        assert_mentions(&stderr, &["--vehicles"]);
    }
}

#[test]
fn unknown_algorithm_is_rejected() {
    let p = bad("valid.json");
    fails_without_output(
        &["solve", "--instance", p.to_str().unwrap(), "--algo", "oracle"],
        &["invalid value 'oracle' for '--algo", "gmomatch, simonetto, alonso-mora, exact, status-quo"],
    );
}

/// Every float flag gives a short message: no value is printed with hundreds of digits.
#[test]
fn huge_float_flags_give_short_messages() {
    let batch = ["generate", "batch", "--vehicles", "3", "--requests", "3", "--network", "grid:4x4"];
    for flag in ["--flexibility-min", "--enroute"] {
        for value in ["1e308", "-1e308", "1e-300"] {
            let mut args = batch.to_vec();
            args.extend([flag, value]);
            let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(&args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            if out.status.success() {
                assert_eq!(value, "1e-300", "{args:?} accepted");
                continue;
            }
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(stderr.len() < 200 && stderr.contains(flag), "{args:?}: {stderr}");
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gap");
    // The gap study's limits are work limits (whole numbers with a range) since it became deterministic.
    let (code, stderr) = fails(&["gap", "--quick", "--max-columns", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &["--max-columns: must be from 1 to"]);
    assert!(!out.exists());
}

/// `--format` of `assign` takes exactly the two OR-Library names.
#[test]
fn unknown_assign_format_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("a.txt");
    std::fs::write(
        &f, "1
5
",
    )
    .unwrap();
    let (code, stderr) = fails(&["assign", f.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &["invalid value 'csv' for '--format", "orlib-dense, orlib-sparse"]);
}

/// Writes `text` to `dir/name` and runs `verb[0] FILE verb[1..]`, expecting exit 2: returns the file's
/// path and the message.
fn text_file_fails(dir: &Path, name: &str, text: &str, verb: &[&str]) -> (String, String) {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap().to_string();
    let mut args = vec![verb[0], &p];
    args.extend_from_slice(&verb[1..]);
    let (code, stderr) = fails(&args);
    assert_eq!(code, 2, "{name}: {stderr}");
    (p, stderr)
}

/// Size headers are bounded (a fixed limit on rows and vertices; costs and edges reserved only up to
/// what the file holds), instead of driving an allocation until the process aborts; each refusal names
/// the file and line, exit 2.
#[test]
fn size_headers_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, verb, line, fragment) in [
        (
            "sparse.txt",
            "4294967294\n1 1 1\n",
            &["assign", "--format", "orlib-sparse"][..],
            1,
            "size n 4294967294 is too large",
        ),
        ("dense.txt", "30000\n1 2\n", &["assign", "--format", "orlib-dense"], 2, "expected cost 3 of 900000000"),
        ("huge-n.txt", "4294967294 0\n", &["match"], 1, "vertex count n 4294967294 is too large"),
        ("twelve.txt", "100000000 0\n", &["match"], 1, "vertex count n 100000000 is too large"),
        ("many-m.txt", "3 100000000000\n0 1 1\n", &["match"], 2, "expected first vertex of edge 2 of 100000000000"),
    ] {
        let (p, stderr) = text_file_fails(dir.path(), name, text, verb);
        assert_mentions(&stderr, &[&format!("{p}:{line}: "), fragment]);
    }
}

/// A NET spec with white space around it is refused alike for every form, on the command line and in
/// an instance file (before, `grid:5x5 ` was accepted and `downtown ` refused).
#[test]
fn white_space_around_a_net_spec_is_refused_everywhere() {
    for net in ["grid:5x5 ", "downtown ", " downtown", "grid: 5x5", "grid:5 x5"] {
        let (code, stderr) = fails(&["network", "--network", net]);
        assert_eq!(code, 2, "{net:?}");
        assert_mentions(&stderr, &[&format!("network '{net}'")]);
    }
    let (_, stderr) = fails(&["network", "--network", "downtown "]);
    assert_mentions(&stderr, &["leading or trailing white space"]);
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(bad("valid.json")).unwrap();
    assert!(text.contains("\"network\": \"grid:3x3\""));
    let path = dir.path().join("spaced.json");
    std::fs::write(&path, text.replace("\"grid:3x3\"", "\"grid:3x3 \"")).unwrap();
    let msg = load_instance(&path).expect_err("a spaced spec is refused").to_string();
    assert_mentions(&msg, &[path.to_str().unwrap(), "network", "leading or trailing white space"]);
}

/// An instance whose `network` is a TNTP folder that does not exist names the instance file, the field
/// and the folder.
#[test]
fn missing_tntp_folder_names_the_instance_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(bad("valid.json")).unwrap();
    let path = dir.path().join("tntp.json");
    std::fs::write(&path, text.replace("\"grid:3x3\"", "\"tntp:/nowhere/Town\"")).unwrap();
    let p = path.to_str().unwrap();
    let msg = load_instance(&path).expect_err("no such folder").to_string();
    assert_mentions(&msg, &[&format!("{p}: network: "), "/nowhere/Town"]);
    let sol = cli_fixture("solution.json");
    let (code, stderr) = fails(&["check", "--instance", p, "--solution", sol.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &[&format!("{p}: network: "), "/nowhere/Town"]);
}

/// A UTF-8 byte-order mark at the start of an instance or solution file is skipped.
#[test]
fn a_byte_order_mark_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let inst = dir.path().join("bom-instance.json");
    let sol = dir.path().join("bom-solution.json");
    let with_bom = |from: &Path, to: &Path| {
        let mut bytes = vec![0xEF, 0xBB, 0xBF];
        bytes.extend(std::fs::read(from).unwrap());
        std::fs::write(to, bytes).unwrap();
    };
    with_bom(&cli_fixture("instance.json"), &inst);
    with_bom(&cli_fixture("solution.json"), &sol);
    assert!(load_instance(&inst).is_ok());
    assert!(load_solution(&sol).is_ok());
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["check", "--instance", inst.to_str().unwrap(), "--solution", sol.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

// --- Files. ---------------------------------------------------------------------------------------

#[test]
fn missing_instance_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nowhere.json");
    let m = missing.to_str().unwrap();
    let e = load_instance(&missing).err().unwrap().to_string();
    assert_mentions(&e, &[m, "No such file"]);
    let stderr = fails_without_output(&["solve", "--instance", m, "--algo", "status-quo"], &[m, "No such file"]);
    assert_eq!(stderr.matches("No such file").count(), 1, "repeated message: {stderr}");
}

#[test]
fn unwritable_output_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no-such-folder").join("out.json");
    let p = bad("valid.json");
    let (code, stderr) =
        fails(&["solve", "--instance", p.to_str().unwrap(), "--algo", "status-quo", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &["no-such-folder"]);
    assert!(!out.exists());
}

#[test]
fn malformed_solution_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let inst = bad("valid.json");
    let good = std::fs::read_to_string(cli_fixture("solution.json")).unwrap();
    for (name, text, fragments) in [
        ("syntax.json", good.replacen("\"served\": [", "\"served\": [[", 1), &["line"][..]),
        (
            "type.json",
            good.replacen("\"served_count\": 1", "\"served_count\": \"one\"", 1),
            &["served_count", "invalid type"],
        ),
        (
            "negative.json",
            good.replacen("\"served_count\": 1", "\"served_count\": -1", 1),
            &["served_count", "integer `-1`"],
        ),
        (
            "kind.json",
            good.replacen("\"pickup\"", "\"board\"", 1),
            &["vehicles[0].stops[0].kind", "unknown variant `board`"],
        ),
        ("nan.json", good.replacen("\"cost_s\": 0.0", "\"cost_s\": NaN", 1), &["JSON has no NaN"]),
        ("missing.json", good.replacen("\"algorithm\": \"hand\",", "", 1), &["missing field `algorithm`"]),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap();
        let e = load_solution(&path).err().unwrap_or_else(|| panic!("{name} was accepted")).to_string();
        assert_mentions(&e, &[p]);
        assert_mentions(&e, fragments);
        let (code, stderr) = fails(&["check", "--instance", inst.to_str().unwrap(), "--solution", p]);
        assert_eq!(code, 2, "a file that cannot be read is an error, not a violation: {stderr}");
        assert_mentions(&stderr, &[p]);
        assert_mentions(&stderr, fragments);
    }
}

// --- Error kinds. -----------------------------------------------------------------------------------

/// A matcher that drops vehicle 1's onboard rider: its plan is infeasible, a bug, not bad input.
struct Broken;

impl ridematch::matching::Matcher for Broken {
    fn name(&self) -> &'static str {
        "broken"
    }

    fn run(
        &self,
        inst: &ridematch::model::Instance,
        _budget: &ridematch::matching::Budget,
    ) -> Result<ridematch::matching::MatchOutcome, ridematch::Error> {
        Ok(ridematch::matching::MatchOutcome {
            plans: vec![Vec::new(); inst.vehicles().len()],
            holding: ridematch::routing::Holding::Own,
            timing: Default::default(),
            termination: ridematch::model::Termination::Complete,
            details: Default::default(),
            rebalancing: Vec::new(),
        })
    }
}

/// An infeasible plan from a matcher is an internal error (exit 4), no longer an "invalid value".
#[test]
fn an_infeasible_matcher_plan_is_an_internal_error() {
    let inst = load_instance(&bad("valid.json")).unwrap();
    let e = ridematch::matching::solve(&Broken, &inst).expect_err("the plan drops no onboard rider");
    assert_eq!(e.kind(), ridematch::ErrorKind::Internal);
    assert_eq!(e.kind().exit_code(), 4);
    assert_mentions(&e.to_string(), &["--algo broken: internal error: the matcher returned infeasible plans"]);
}

/// The kinds and their exit codes; a wrapped error keeps its kind; the most severe part of several wins.
#[test]
fn error_kinds_map_to_documented_exit_codes() {
    use ridematch::{Error, ErrorKind};
    let bad_input = Error::invalid("--capacity", "0 must be between 1 and 1000");
    let solver = Error::solver("--algo exact", "backend failed");
    let internal = Error::internal("--algo x", "infeasible plan");
    assert_eq!(
        [bad_input.kind(), solver.kind(), internal.kind()],
        [ErrorKind::BadInput, ErrorKind::Solver, ErrorKind::Internal]
    );
    let codes: Vec<u8> =
        [ErrorKind::BadInput, ErrorKind::Solver, ErrorKind::Internal].iter().map(|k| k.exit_code()).collect();
    assert_eq!(codes, vec![2, 3, 4]);
    assert_eq!(solver.to_string(), "--algo exact: solver failure: backend failed");
    let wrapped = Error::solver("tu study", "x").in_file("a.json");
    assert_eq!(wrapped.kind(), ErrorKind::Solver);
    let many = Error::Many(vec![Error::invalid("a", "b"), Error::internal("c", "d"), Error::solver("e", "f")]);
    assert_eq!(many.kind(), ErrorKind::Internal);
    assert_eq!(Error::Many(vec![Error::invalid("a", "b")]).kind(), ErrorKind::BadInput);
}

/// `write_dir` checks every target before moving anything: a staged file whose target is a folder is
/// refused, the folder keeps what it had, and no staging folder is left.
#[test]
fn write_dir_moves_all_files_or_none() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    std::fs::create_dir_all(out.join("b.txt")).unwrap();
    std::fs::write(out.join("old.txt"), "kept").unwrap();
    let write = |d: &Path| -> Result<(), ridematch::Error> {
        for name in ["a.txt", "b.txt", "c.txt"] {
            ridematch::io::write_atomic(&d.join(name), name.as_bytes())?;
        }
        Ok(())
    };
    let e = ridematch::io::write_dir(&out, write).expect_err("b.txt is a folder");
    assert_mentions(&e.to_string(), &["b.txt", "in the way"]);
    let mut left: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, vec!["b.txt", "old.txt"]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no staging folder left");
    // A failing writer leaves nothing either.
    let fresh = dir.path().join("fresh");
    let e = ridematch::io::write_dir(&fresh, |d| {
        ridematch::io::write_atomic(&d.join("a.txt"), b"a")?;
        Err::<(), _>(ridematch::Error::invalid("writer", "failed half-way"))
    })
    .expect_err("the writer fails");
    assert_mentions(&e.to_string(), &["failed half-way"]);
    assert!(!fresh.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no staging folder left");
    // With the way clear every file lands, including in an existing folder, and the list is returned.
    std::fs::remove_dir(out.join("b.txt")).unwrap();
    let ((), files) = ridematch::io::write_dir(&out, write).unwrap();
    assert_eq!(files, vec![out.join("a.txt"), out.join("b.txt"), out.join("c.txt")]);
    assert_eq!(std::fs::read_to_string(out.join("b.txt")).unwrap(), "b.txt");
    assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "kept");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "only study: no staging folder");
}

/// An instance with many problems reports their count and the first 20, not every one.
#[test]
fn many_instance_problems_are_capped() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("many.json");
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch"))
        .args(["generate", "batch", "--vehicles", "2", "--requests", "30", "--network", "grid:4x4", "--seed", "1"])
        .args(["--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for r in v["requests"].as_array_mut().unwrap() {
        r["pax"] = serde_json::Value::from(0);
    }
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let msg = load_instance(&path).expect_err("pax 0 everywhere").to_string();
    assert_mentions(&msg, &["30 problems", "... and 10 more (the first 20 shown)"]);
    assert_eq!(msg.lines().filter(|l| l.starts_with("  - ")).count(), 20, "{msg}");
}

/// `write_dir` into `DIR/..`-style paths, which have no file name of their own, writes into the folder
/// they stand for.
#[test]
fn write_dir_into_a_dot_path() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let dotted = sub.join("..");
    let ((), files) =
        ridematch::io::write_dir(&dotted, |d| ridematch::io::write_atomic(&d.join("x.txt"), b"x")).unwrap();
    let target = dir.path().canonicalize().unwrap().join("x.txt");
    assert_eq!(files, vec![target.clone()]);
    assert_eq!(std::fs::read_to_string(target).unwrap(), "x");
}

/// A value echoed from the input is clipped in the message, so a 5,000-character token gives a short
/// message that still names the file or option, the field and the problem (before, each was quoted whole).
#[test]
fn echoed_values_are_clipped() {
    let long = "x".repeat(5000);
    let dir = tempfile::tempdir().unwrap();
    let short = |stderr: &str| assert!(stderr.len() < 600, "{} bytes: {}", stderr.len(), &stderr[..300]);
    let inst = bad("valid.json");
    let i = inst.to_str().unwrap();
    // --set: a bad value, an unknown key, an item without `=`.
    for (set, fragment) in [
        (format!("ilp_node_limit={long}"), "--set ilp_node_limit: 'xxx"),
        (format!("{long}=1"), "unknown setting"),
        (long.clone(), "is not key=value"),
    ] {
        let stderr =
            fails_without_output(&["solve", "--instance", i, "--algo", "alonso-mora", "--set", &set], &[fragment]);
        short(&stderr);
    }
    // A NET spec.
    for net in [format!("grid:{long}x3"), format!("grid:3x{long}"), long.clone()] {
        let (code, stderr) = fails(&["network", "--network", &net]);
        assert_eq!(code, 2);
        assert_mentions(&stderr, &["network '", "…"]);
        short(&stderr);
    }
    // A token of an edge list and of an OR-Library file.
    for (name, text, verb) in [
        ("edges.txt", format!("{long} 0\n"), &["match"][..]),
        ("edges2.txt", format!("2 1\n0 1 {long}\n"), &["match"]),
        ("dense.txt", format!("1\n{long}\n"), &["assign", "--format", "orlib-dense"]),
        ("trailing.txt", format!("1\n5 {long}\n"), &["assign", "--format", "orlib-dense"]),
    ] {
        let (p, stderr) = text_file_fails(dir.path(), name, &text, verb);
        assert_mentions(&stderr, &[&p, "…"]);
        short(&stderr);
    }
    // A string where the instance has a number: the file, the field and serde's expectation stay.
    let text = std::fs::read_to_string(&inst).unwrap();
    let path = dir.path().join("long-string.json");
    std::fs::write(&path, text.replacen("\"pax\": 1", &format!("\"pax\": \"{long}\""), 1)).unwrap();
    let p = path.to_str().unwrap();
    let stderr = fails_without_output(
        &["solve", "--instance", p, "--algo", "status-quo"],
        &[p, "requests[", "].pax", "expected"],
    );
    short(&stderr);
    // A long `format` of an instance and of a solution.
    let path = dir.path().join("long-format.json");
    std::fs::write(&path, text.replacen("\"ridematch-instance\"", &format!("\"{long}\""), 1)).unwrap();
    let p = path.to_str().unwrap();
    short(&fails_without_output(&["solve", "--instance", p, "--algo", "status-quo"], &[p, "format", "…"]));
    let sol = std::fs::read_to_string(cli_fixture("solution.json")).unwrap();
    assert!(sol.contains("\"ridematch-solution\""));
    let path = dir.path().join("long-format-solution.json");
    std::fs::write(&path, sol.replacen("\"ridematch-solution\"", &format!("\"{long}\""), 1)).unwrap();
    let p = path.to_str().unwrap();
    let i = cli_fixture("instance.json");
    let (code, stderr) = fails(&["check", "--instance", i.to_str().unwrap(), "--solution", p]);
    assert_eq!(code, 2);
    assert_mentions(&stderr, &[p, "format", "…"]);
    short(&stderr);
}

/// A stored plan that holds a request the vehicle neither carries nor was assigned is refused, naming the
/// stop. Before, it was accepted (the request stayed in the pool too): `status-quo` served it from the
/// plan while reporting it unserved, and `gmomatch` planned it a second time and stopped with an
/// internal error (exit 4).
#[test]
fn a_plan_with_a_pool_request_is_refused() {
    let mut inst: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(bad("valid.json")).unwrap()).unwrap();
    assert_eq!(inst["vehicles"][0]["assigned"], serde_json::json!([]));
    inst["vehicles"][0]["plan"] =
        serde_json::json!([{"request": 0, "kind": "pickup"}, {"request": 0, "kind": "dropoff"}]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pool_in_plan.json");
    std::fs::write(&path, serde_json::to_string_pretty(&inst).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    let fragments = ["vehicles[0].plan[0]", "request 0 is neither onboard nor assigned to vehicle 0"];
    let msg = load_instance(&path).expect_err("accepted").to_string();
    assert_mentions(&msg, &[p]);
    assert_mentions(&msg, &fragments);
    for algo in ["status-quo", "gmomatch"] {
        let stderr = fails_without_output(&["solve", "--instance", p, "--algo", algo], &fragments);
        assert_mentions(&stderr, &[p, "vehicles[0].plan[1]"]);
    }
    // With the request assigned, the same plan is valid.
    inst["vehicles"][0]["assigned"] = serde_json::json!([0]);
    std::fs::write(&path, serde_json::to_string_pretty(&inst).unwrap()).unwrap();
    load_instance(&path).expect("the plan of an assigned request is valid");
}

/// The names in folder `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// `network --links-csv` on a network it refuses names the input file and writes nothing: a link too
/// long for the oracle (refused by the importer, with the number as given), and links each in range
/// whose shortest path overflows the oracle's tables (found when the oracle is built, which is before
/// the CSV is written).
#[test]
fn links_csv_of_a_bad_network_is_not_written() {
    let small =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/osmnx/small.json")).unwrap();
    let long = small.replacen("\"length\": 111.2", "\"length\": 1e30", 1);
    let overflow = small
        .replace("\"length\": 120.0", "\"length\": 4294967294")
        .replace("\"length\": 84.3", "\"length\": 4294967294");
    for (name, text, fragments) in [
        ("long.json", long, vec!["links[0].length", "1e30 m is too long"]),
        ("overflow.json", overflow, vec!["--network osmnx:", "exceeds"]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let net = dir.path().join(name);
        std::fs::write(&net, text).unwrap();
        let before = listing(dir.path());
        let csv = dir.path().join("links.csv");
        let spec = format!("osmnx:{}", net.display());
        let (code, stderr) = fails(&["network", "--network", &spec, "--links-csv", csv.to_str().unwrap()]);
        assert_eq!(code, 2, "{stderr}");
        assert_mentions(&stderr, &fragments);
        assert_mentions(&stderr, &[&net.display().to_string()]);
        assert!(!stderr.contains("9223372036854775807"), "the number as given: {stderr}");
        assert_eq!(listing(dir.path()), before, "{name}: nothing written");
    }
}

/// Range messages print floats short: 1e308 as `1e308`, not as 309 digits.
#[test]
fn scenario_range_messages_print_huge_numbers_short() {
    let base = "version = 1\nupdate_interval_s = 30\n[demand]\ntrips = 20\nshared_share = 0.5\nstart = \"07:45\"\n\
                end = \"07:50\"\n[fleet]\nsize = 2\ncapacity = 4\n";
    let dir = tempfile::tempdir().unwrap();
    for (field, text) in [
        ("flexibility_min", format!("flexibility_min = 1e308\n{base}")),
        ("end_cap_h", format!("end_cap_h = 1e308\n{base}")),
        ("demand.shared_share", base.replace("shared_share = 0.5", "shared_share = 1e308")),
        ("demand.trips", base.replace("trips = 20", "trips = 1e308")),
        ("demand.gravity_scale_s", base.replace("trips = 20", "trips = 20\ngravity_scale_s = 1e308")),
        ("traffic.flow_capacity_factor", format!("{base}[traffic]\nflow_capacity_factor = 1e308\n")),
    ] {
        let path = dir.path().join("huge.toml");
        std::fs::write(&path, text).unwrap();
        let (code, stderr) = fails(&["simulate", "--scenario", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{field}: {stderr}");
        assert_mentions(&stderr, &[field, "1e308 is outside"]);
        assert!(stderr.len() < 300, "{field}: a short message: {stderr}");
    }
}

/// A `--out` that cannot be written is named as given, never by the staging folder beside it.
#[test]
fn an_unwritable_out_is_named_not_its_staging_folder() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("s.toml");
    std::fs::write(
        &scenario,
        "version = 1\nupdate_interval_s = 30\n[demand]\ntrips = 20\nshared_share = 0.5\nstart = \"07:45\"\n\
         end = \"07:50\"\n[fleet]\nsize = 2\ncapacity = 4\n",
    )
    .unwrap();
    // /proc takes no new folder, even from root (permissions would not stop a test run as root).
    let out = "/proc/ridematch-unwritable-out";
    let (code, stderr) = fails(&["simulate", "--scenario", scenario.to_str().unwrap(), "--out", out]);
    assert_eq!(code, 2, "{stderr}");
    assert_mentions(&stderr, &[out]);
    assert!(!stderr.contains("staging"), "{stderr}");
}
