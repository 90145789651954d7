//! Studies: the optimality-gap study and the LP-relaxation / TU study on generated instances; sweeps of
//! simulations and the paper's reproduction (its grid, aggregation over seeds and claims). Each takes a
//! config and returns a serializable result; none writes files or prints: the CLI and
//! [`crate::report`] write their results.

pub mod fleet_curves;
pub mod gap;
pub mod paper;
pub mod paper_claims;
pub mod paper_stats;
pub mod stats;
pub mod sweep;
pub mod tu;
pub mod tu_report;
