//! Studies built on the matchers: the optimality-gap study (SPEC §4). Algorithms free of I/O; the
//! reports are rendered by [`crate::report`].

pub mod gap;
pub mod stats;
