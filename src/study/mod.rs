//! Studies on generated instances: each takes a config and returns a serializable summary with its
//! per-instance records. They never read files or print; the CLI writes their results.

pub mod tu;
pub mod tu_report;
