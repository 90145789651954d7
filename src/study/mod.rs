//! Studies on generated instances: the optimality-gap study (SPEC §4) and the LP-relaxation / TU study
//! (SPEC §5). Each takes a config and returns a serializable result with its per-instance records;
//! none reads files or prints: the CLI and [`crate::report`] write their results.

pub mod gap;
pub mod paper_claims;
pub mod paper_stats;
pub mod stats;
pub mod sweep;
pub mod tu;
pub mod tu_report;
