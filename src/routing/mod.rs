//! Routing: the schedule checker (the single source of truth for feasibility) and PathCost with
//! exhaustive search, Algorithm 1 (insertion) and Algorithm 2 (tour merge).
//!
//! The fast paths ([`PlanView`], [`insertion`]) never decide feasibility alone in tests: every plan they
//! return is re-checked by [`check_plan`], and a property test compares them position by position with
//! the reference walk.

pub mod exhaustive;
pub mod insertion;
pub mod path_cost;
pub mod schedule;
pub mod view;

pub use exhaustive::{
    best_route, best_route_below, best_route_cost, best_route_within, BestRoute, BudgetExhausted, SearchBudget,
    MAX_EXHAUSTIVE_REQUESTS,
};
pub use insertion::{Insertion, SearchStats};
pub use path_cost::{
    add_request, insert_request, merge_cost, merge_tour, ordered_positions, paper_combinations, path_cost,
    price_request, split_tour, PathCostConfig, Priced,
};
pub use schedule::{check_plan, Constraint, Holding, Schedule, Violation};
pub use view::{PlanView, RouteCost, StopInfo};
