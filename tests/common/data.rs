//! The shared data beside the clone (`../shared/data`), for the tests that read it. Included with
//! `#[path]`.
#![allow(dead_code)]

use std::path::PathBuf;

/// The NYC folder (`manhattan_network.json`, `nyc_20k.csv`): `$RIDEMATCH_NYC_DATA` when set, else
/// `../shared/data/nyc-manhattan-hive` beside the crate; `None` (with a note naming `test`) when it is
/// missing outside CI. In CI a missing folder fails the test.
pub fn nyc_dir(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("RIDEMATCH_NYC_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/nyc-manhattan-hive")));
    if dir.join("manhattan_network.json").is_file() {
        return Some(dir);
    }
    assert!(std::env::var_os("CI").is_none(), "CI is set but the NYC data folder {} is missing", dir.display());
    eprintln!("skipping {test}: no data folder at {}", dir.display());
    None
}

/// The TNTP network folder `name` of `../shared/data/tntp` beside the crate; `None` (with a note naming
/// `test`) when it is missing outside CI. In CI a missing folder fails the test.
pub fn tntp_dir(name: &str, test: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/tntp")).join(name);
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(std::env::var_os("CI").is_none(), "CI is set but the TNTP data folder {} is missing", dir.display());
    eprintln!("skipping {test}: no data folder at {}", dir.display());
    None
}
