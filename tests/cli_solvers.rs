//! `ridematch assign` and `ridematch match` (docs/cli.md): results, output shape and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn ridematch(args: &[&str]) -> (i32, serde_json::Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ridematch")).args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let json = serde_json::from_str(stdout.trim()).unwrap_or(serde_json::Value::Null);
    (out.status.code().unwrap_or(-1), json, String::from_utf8_lossy(&out.stderr).to_string())
}

fn data(rel: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data").join(rel);
    if p.exists() {
        return Some(p);
    }
    assert!(std::env::var_os("CI").is_none(), "CI: test data {} is missing", p.display());
    eprintln!("skipping: {} not found (outside CI)", p.display());
    None
}

/// OR-Library assign100: optimum 305 (Beasley's OR-Library, assigninfo: "assign100 305").
#[test]
fn assign_orlib_dense_optimum() {
    let Some(p) = data("orlib-assign/assign100.txt") else { return };
    let (code, json, err) = ridematch(&["assign", p.to_str().unwrap(), "--format", "orlib-dense"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json["cost"], 305);
    assert_eq!(json["cardinality"], 100);
    let pairs = json["assignment"].as_array().unwrap();
    assert_eq!(pairs.len(), 100);
    let mut cols: Vec<u64> = pairs.iter().map(|p| p[1].as_u64().unwrap()).collect();
    cols.sort_unstable();
    cols.dedup();
    assert_eq!(cols.len(), 100, "a permutation");
    assert!(json["solve_seconds"].as_f64().unwrap() >= 0.0);
}

/// The path 0-1-2-3 with weights 5, 11, 5 plus edge 0-3 of weight 1: the maximum-weight matching is
/// {0-3, 1-2} (12) rather than {1-2} (11) or {0-1, 2-3} (10); worked by hand.
#[test]
fn match_edge_list() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("g.txt");
    std::fs::write(&f, "4 4\n0 1 5\n1 2 11\n2 3 5\n0 3 1\n").unwrap();
    let (code, json, err) = ridematch(&["match", f.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json["weight"], 12);
    assert_eq!(json["pairs"], serde_json::json!([[0, 3], [1, 2]]));
    // Without the 0-3 edge: max weight takes {1-2} (11), max cardinality {0-1, 2-3} (10).
    std::fs::write(&f, "4 3\n0 1 5\n1 2 11\n2 3 5\n").unwrap();
    let (_, json, _) = ridematch(&["match", f.to_str().unwrap()]);
    assert_eq!((json["weight"].as_i64(), json["cardinality"].as_u64()), (Some(11), Some(1)));
    let (_, json, _) = ridematch(&["match", f.to_str().unwrap(), "--max-cardinality"]);
    assert_eq!((json["weight"].as_i64(), json["cardinality"].as_u64()), (Some(10), Some(2)));
}

#[test]
fn bad_input_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.txt");
    std::fs::write(&f, "4 2\n0 1 5\n1 2 x\n").unwrap();
    let (code, _, err) = ridematch(&["match", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    // `FILE:LINE: problem`, as every text-file error of ridematch.
    assert!(err.contains("bad.txt:3: weight of edge 2 of 2 `x` is not an integer"), "{err}");
    std::fs::write(&f, "3\n1 2 3\n4 5\n").unwrap();
    let (code, _, err) = ridematch(&["assign", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.txt:3: file ends early"), "{err}");
    let (code, _, err) = ridematch(&["assign", f.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("--format"), "{err}");
    let (code, _, err) = ridematch(&["match", dir.path().join("missing.txt").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("missing.txt"), "{err}");
    assert!(!err.contains("panicked"));
}
