//! Parsers (bad input names the line, never panics) and every OR-Library assignment instance in
//! `../shared/data/orlib-assign/`, solved with a verified certificate.

use ridematch_solvers::assignment::{solve_dense, solve_sparse, verify_certificate, SparseCosts};
use ridematch_solvers::io::{
    parse_edge_list, parse_orlib_dense, parse_orlib_sparse, read_orlib_dense, read_orlib_sparse,
};
use ridematch_solvers::SolverError;
use std::path::PathBuf;
use std::time::Instant;

fn line_of(r: Result<impl std::fmt::Debug, SolverError>) -> (usize, String) {
    match r {
        Err(SolverError::Parse { line, message }) => (line, message),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn dense_parser() {
    let d = parse_orlib_dense(" 2\n 1 2\n 3\n 4\n").unwrap();
    assert_eq!((d.n, d.costs), (2, vec![1, 2, 3, 4]));
    assert_eq!(line_of(parse_orlib_dense("2\n1 2\n3\n")).0, 3); // truncated
    let (line, msg) = line_of(parse_orlib_dense("2\n1 x\n3 4\n"));
    assert!(line == 2 && msg.contains("not an integer"), "{msg}");
    assert!(line_of(parse_orlib_dense("-2\n")).1.contains("negative"));
    assert!(line_of(parse_orlib_dense("1\n99999999999999999999\n")).1.contains("overflows"));
    assert!(line_of(parse_orlib_dense("1\n4611686018427387903\n")).1.contains("exceeds"));
    assert!(line_of(parse_orlib_dense("1\n1 2\n")).1.contains("extra"));
    assert!(line_of(parse_orlib_dense("")).1.contains("ends early"));
}

#[test]
fn sparse_parser() {
    let c = parse_orlib_sparse("2\n1 1 5\n2 2 7\n1 2 3\n").unwrap();
    assert_eq!((c.n_rows(), c.n_entries(), c.get(0, 1)), (2, 3, Some(3)));
    assert_eq!(line_of(parse_orlib_sparse("2\n1 1 5\n2 2\n")).0, 3); // truncated triple
    let (line, msg) = line_of(parse_orlib_sparse("2\n1 1 5\n0 2 1\n"));
    assert!(line == 3 && msg.contains("outside"), "{msg}");
    assert!(line_of(parse_orlib_sparse("2\n1 3 5\n")).1.contains("outside"));
    assert!(line_of(parse_orlib_sparse("2\n1 1 five\n")).1.contains("not an integer"));
}

#[test]
fn edge_list_parser() {
    let g = parse_edge_list("3 2\n0 1 4\n1 2 -5\n").unwrap();
    assert_eq!(g.edges().collect::<Vec<_>>(), vec![(0, 1, 4), (1, 2, -5)]);
    let (line, msg) = line_of(parse_edge_list("3 2\n0 1 4\n1 3 5\n"));
    assert!(line == 3 && msg.contains("outside"), "{msg}");
    assert!(line_of(parse_edge_list("3 2\n0 1 4\n")).1.contains("ends early"));
    assert!(line_of(parse_edge_list("3 1\n1 1 4\n")).1.contains("self-loop"));
    assert!(line_of(parse_edge_list("-3 1\n")).1.contains("negative"));
    assert!(line_of(parse_edge_list("3 -1\n")).1.contains("negative"));
    assert!(line_of(parse_edge_list("3 1\n0 1 4.5\n")).1.contains("not an integer"));
    assert!(line_of(parse_edge_list("3 1\n0 1 4\n2 1 1\n")).1.contains("extra"));
    assert!(line_of(parse_edge_list("3 1\n0 1 123456789012345678901\n")).1.contains("overflows"));
    assert!(line_of(parse_edge_list("3 1\n0 1 922337203685477580\n")).1.contains("exceeds"));
}

/// `../shared/data/orlib-assign`, or `None` (with the reason printed) outside CI; fails under CI.
fn data_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/orlib-assign");
    if dir.join("assign100.txt").exists() {
        return Some(dir);
    }
    assert!(std::env::var_os("CI").is_none(), "CI is set but {} is missing", dir.display());
    eprintln!("skipping: OR-Library data not found at {}", dir.display());
    None
}

/// Optimal values of the dense instances as listed in OR-Library's `assigninfo.txt` (Beasley 1990).
const DENSE_OPTIMA: [(usize, i64); 8] =
    [(100, 305), (200, 475), (300, 626), (400, 804), (500, 991), (600, 1176), (700, 1362), (800, 1552)];

/// Every OR-Library instance, dense through both entry points, sparse through the sparse one; each
/// certificate verified. The sparse optima have no published value in the data's SOURCE.txt, so they are
/// pinned here as regression values found by this crate and certified by the dual check.
#[test]
fn orlib_every_instance() {
    let Some(dir) = data_dir() else { return };
    for (n, optimum) in DENSE_OPTIMA {
        let d = read_orlib_dense(&dir.join(format!("assign{n}.txt"))).unwrap();
        let t = Instant::now();
        let a = solve_dense(d.n, d.n, &d.costs).unwrap();
        let secs = t.elapsed().as_secs_f64();
        let sparse = SparseCosts::from_dense(d.n, d.n, &d.costs).unwrap();
        assert_eq!(verify_certificate(&sparse, &a), Ok(()));
        assert_eq!((a.cardinality, a.total_cost), (n, optimum), "assign{n}");
        assert_eq!(solve_sparse(&sparse).total_cost, optimum);
        eprintln!("assign{n}: optimum {} in {secs:.4} s (dense entry point)", a.total_cost);
    }
    for (n, optimum) in [(800, 2239), (1500, 5839), (3000, 18696), (5000, 48533)] {
        let c = read_orlib_sparse(&dir.join(format!("assignp{n}.txt"))).unwrap();
        let t = Instant::now();
        let a = solve_sparse(&c);
        let secs = t.elapsed().as_secs_f64();
        assert_eq!(verify_certificate(&c, &a), Ok(()));
        assert_eq!((a.cardinality, a.total_cost), (n, optimum), "assignp{n}");
        eprintln!("assignp{n}: optimum {} in {secs:.4} s", a.total_cost);
    }
}

/// Size headers are bounded by fixed limits and never reserve beyond what the text holds (these headers
/// used to drive allocations of 8 to 34 GB until the process aborted): a refusal at the header, or a
/// "file ends early" at the last line.
#[test]
fn size_headers_are_bounded() {
    use ridematch_solvers::io::{MAX_DENSE, MAX_SIZE};
    // Dense: 900 million costs promised by a 10-byte file end early at once, without reserving them.
    let (line, msg) = line_of(parse_orlib_dense("30000\n1 2\n"));
    assert!(line == 2 && msg.contains("file ends early: expected cost 3 of 900000000"), "{msg}");
    assert!(line_of(parse_orlib_dense(&format!("{}\n", MAX_DENSE + 1))).1.contains("too large"));
    // Sparse and edge lists: the row or vertex count is capped.
    let (line, msg) = line_of(parse_orlib_sparse("4294967294\n1 1 1\n"));
    assert!(line == 1 && msg.contains(&format!("size n 4294967294 is too large (limit {MAX_SIZE})")), "{msg}");
    assert!(parse_orlib_sparse(&format!("{MAX_SIZE}\n1 1 1\n")).is_ok());
    assert!(line_of(parse_edge_list("4294967294 0\n")).1.contains("vertex count n 4294967294 is too large"));
    assert!(line_of(parse_edge_list("100000000 0\n")).1.contains("too large"));
    assert!(parse_edge_list(&format!("{MAX_SIZE} 0\n")).is_ok());
    // A huge edge count in a short file ends early, without reserving the edges.
    let (line, msg) = line_of(parse_edge_list("3 100000000000\n0 1 1\n"));
    assert!(line == 2 && msg.contains("file ends early: expected first vertex of edge 2 of 100000000000"), "{msg}");
}
