//! Routing: the schedule checker (the single source of truth for feasibility) and, in later modules,
//! PathCost with exhaustive search and Algorithms 1 and 2.

pub mod schedule;

pub use schedule::{check_plan, Constraint, Holding, Schedule, Violation};
