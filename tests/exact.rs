//! The exact solver (`--algo exact`, Formulation A) against the brute-force oracle of BASELINES.md
//! §3.4 on tiny instances, the hand example G of §3.7, and as an upper bound on every heuristic.

#[path = "common/line.rs"]
mod line;
#[path = "common/tiny.rs"]
mod tiny;

use proptest::prelude::*;
use ridematch::matching::exact::{Exact, ExactConfig};
use ridematch::matching::gmomatch::GmoMatch;
use ridematch::matching::simonetto::{paper_config, Simonetto};
use ridematch::matching::solve;
use tiny::{brute_force, brute_force_reassignable, example_g, example_i, served_drive, tiny};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Exact equals brute force on (served, total drive), proves optimality, and bounds GMOMatch and
    /// Simonetto from above on served requests.
    #[test]
    fn exact_equals_brute_force(seed in any::<u64>()) {
        let inst = tiny(seed);
        let sol = solve(&Exact::default(), &inst).unwrap();
        prop_assert!(sol.verified);
        prop_assert_eq!(&sol.details["exact"]["proven_optimal"], &serde_json::json!(true));
        prop_assert_eq!(served_drive(&inst, &sol), brute_force(&inst));
        for heuristic in [solve(&GmoMatch::default(), &inst).unwrap(), solve(&Simonetto::new(paper_config()), &inst).unwrap()] {
            prop_assert!(heuristic.served_count <= sol.served_count);
        }
    }
}

/// BASELINES.md §3.7 Example G (lexicographic): one vehicle at 0, capacity 2; r1: 1→2 and r2: −3→−4,
/// windows [0, 10], latest arrival 21. Expected (2, 8) via 0→1→2→−3→−4: serving only r1 would cost 2,
/// but one more served request always wins.
#[test]
fn example_g_lexicographic() {
    let inst = example_g();
    let sol = solve(&Exact::default(), &inst).unwrap();
    assert_eq!(served_drive(&inst, &sol), (2, 8));
}

fn reassignable() -> Exact {
    Exact { config: ExactConfig { committed_reassignable: true, ..ExactConfig::default() } }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// The committed-reassignable variant equals its brute force (assigned requests may move, never
    /// be dropped).
    #[test]
    fn reassignable_equals_brute_force(seed in any::<u64>()) {
        let inst = tiny(seed);
        let sol = solve(&reassignable(), &inst).unwrap();
        prop_assert!(sol.verified && sol.assigned_reassignable);
        prop_assert_eq!(served_drive(&inst, &sol), brute_force_reassignable(&inst));
    }
}

/// BASELINES.md §3.7 Example I′: r1 committed to v1; with the flag false r2 cannot be served (0, 6);
/// with it true v1 takes r2 and v2 takes r1 (2, 11).
#[test]
fn example_i_prime_both_flags() {
    let inst = example_i();
    assert_eq!(served_drive(&inst, &solve(&Exact::default(), &inst).unwrap()), (0, 6));
    // Served counts pool requests only: r2 (r1 was already assigned) — the spec's 2 counts both.
    assert_eq!(served_drive(&inst, &solve(&reassignable(), &inst).unwrap()), (1, 11));
}
