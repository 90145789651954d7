//! The on-demand oracle (`OracleKind::OnDemand`, per-source Dijkstra rows computed when asked for and
//! cached) answers exactly as the all-pairs tables: every `tt`, `dist`, `path` and `next_link`, ties
//! included, on random grids under random link times (small values, so equal-time paths abound), with
//! and without a zone, and on TNTP networks (zones) under free flow and random times. `Auto` picks the
//! tables within the memory budget and the on-demand oracle beyond it, where `grid:141x141` (the
//! largest documented grid size's neighbourhood, 19,881 nodes) builds at once and answers queries.

mod common;
#[path = "common/data.rs"]
mod data;

use common::with_zone;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use ridematch::model::{NodeId, Seconds};
use ridematch::network::{
    grid, tntp, NetSpec, OracleKind, RoadNetwork, TravelTimes, GRID_SPACING_M, GRID_SPEED_MPS, TABLE_BUDGET_BYTES,
};

fn both(net: &RoadNetwork, times: &[Seconds]) -> (TravelTimes, TravelTimes) {
    let table = TravelTimes::build_with(net, times, OracleKind::Table, None).unwrap();
    let lazy = TravelTimes::build_with(net, times, OracleKind::OnDemand, None).unwrap();
    assert_eq!((table.kind(), lazy.kind()), (OracleKind::Table, OracleKind::OnDemand));
    (table, lazy)
}

/// Every query from every source equal, the sources visited in a shuffled order (the cache's order
/// must not matter).
fn assert_same(net: &RoadNetwork, times: &[Seconds], seed: u64) {
    let (table, lazy) = both(net, times);
    let n = net.node_count();
    let mut sources: Vec<u32> = (0..n as u32).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for i in (1..sources.len()).rev() {
        sources.swap(i, rng.gen_range(0..=i));
    }
    for a in sources.into_iter().map(NodeId) {
        for b in (0..n as u32).map(NodeId) {
            assert_eq!(table.tt(a, b), lazy.tt(a, b), "tt({a}, {b})");
            assert_eq!(table.tt_or_inf(a, b), lazy.tt_or_inf(a, b), "tt_or_inf({a}, {b})");
            assert_eq!(table.dist(a, b), lazy.dist(a, b), "dist({a}, {b})");
            assert_eq!(table.path(a, b), lazy.path(a, b), "path({a}, {b})");
            assert_eq!(table.next_link(a, b), lazy.next_link(a, b), "next_link({a}, {b})");
        }
    }
    assert_eq!(table.unreachable_pairs(), lazy.unreachable_pairs(), "unreachable pairs");
    assert_eq!(lazy.rows_computed(), n as u64, "one Dijkstra per source (nothing evicted at this size)");
    let zones = net.nodes().any(|(_, node)| !node.through);
    if zones {
        assert!(!lazy.triangle_inequality(), "on demand, a network with zones is not taken as metric");
    } else {
        assert!(table.triangle_inequality() && lazy.triangle_inequality());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn on_demand_equals_tables_on_random_grids(
        seed in any::<u64>(), rows in 1usize..8, cols in 1usize..9, zone in any::<bool>(), max_t in 0i64..30,
    ) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let base = grid(rows, cols);
        let net = if zone { with_zone(base) } else { base };
        let times: Vec<Seconds> = (0..net.link_count()).map(|_| rng.gen_range(0..=max_t)).collect();
        assert_same(&net, &times, seed);
    }
}

#[test]
fn on_demand_equals_tables_on_free_flow_grids() {
    // Free flow: every link 20 s and 200 m, so almost every pair has many equal shortest paths.
    for (r, c) in [(1, 1), (1, 7), (6, 6), (12, 17)] {
        let net = grid(r, c);
        assert_same(&net, &net.free_flow_times(), 7);
    }
}

#[test]
fn on_demand_equals_tables_on_tntp_networks() {
    for name in ["SiouxFalls", "Anaheim"] {
        let Some(dir) = data::tntp_dir(name, "on_demand_equals_tables_on_tntp_networks") else { return };
        let net = tntp::load_dir(&dir).unwrap_or_else(|e| panic!("{name}: {e}")).network;
        assert_same(&net, &net.free_flow_times(), 1);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let slow: Vec<Seconds> = net.free_flow_times().iter().map(|&t| t * rng.gen_range(1..=3)).collect();
        assert_same(&net, &slow, 2);
    }
}

#[test]
fn auto_uses_tables_within_the_budget_only() {
    let fits = |n: usize| 12 * n * n <= TABLE_BUDGET_BYTES;
    for n in [0, 1, 272, 4_197, 9_459, 9_460, 19_881, 200_000] {
        let expected = if fits(n) { OracleKind::Table } else { OracleKind::OnDemand };
        assert_eq!(OracleKind::Auto.resolve(n), expected, "{n} nodes");
    }
    assert_eq!(OracleKind::Auto.resolve(9_459), OracleKind::Table, "the documented largest table");
    assert_eq!(OracleKind::Auto.resolve(9_460), OracleKind::OnDemand);
    assert_eq!(OracleKind::Table.resolve(19_881), OracleKind::Table);
    assert_eq!(OracleKind::OnDemand.resolve(4), OracleKind::OnDemand);
    let small = TravelTimes::free_flow(&grid(3, 3)).unwrap();
    assert_eq!(small.kind(), OracleKind::Table);
}

/// Issue 20, defect 5: `grid:141x141` (19,881 nodes, within the documented grid limit) took 38 s and
/// 4.6 GB to build its tables. Now it is on demand: built at once, each source's row on first use.
#[test]
fn a_141_by_141_grid_builds_on_demand_and_answers() {
    let loaded = NetSpec::parse("grid:141x141").unwrap().load().unwrap();
    let tt = loaded.oracle().unwrap();
    assert_eq!(tt.kind(), OracleKind::OnDemand);
    assert_eq!(tt.node_count(), 141 * 141);
    assert_eq!(tt.rows_computed(), 0, "nothing computed before a query");
    let (corner, far) = (NodeId(0), NodeId(141 * 141 - 1));
    let link_s = GRID_SPACING_M / GRID_SPEED_MPS;
    assert_eq!(tt.tt(corner, far), Some(280 * link_s));
    assert_eq!(tt.dist(corner, far), Some(280 * GRID_SPACING_M));
    assert_eq!(tt.path(corner, far).map(|p| p.len()), Some(280));
    assert_eq!(tt.tt(far, corner), Some(280 * link_s));
    assert_eq!(tt.rows_computed(), 2);
    assert!(tt.triangle_inequality());
    assert_eq!(tt.unreachable_pairs(), 0, "a grid is strongly connected (found without a search per source)");
    // A rebuild under other link times is as cheap, and keeps the representation.
    let slow: Vec<Seconds> = loaded.network.free_flow_times().iter().map(|t| 2 * t).collect();
    let congested = TravelTimes::build_with(&loaded.network, &slow, tt.kind(), None).unwrap();
    assert_eq!(congested.tt(corner, far), Some(560 * link_s));
}

#[test]
fn forced_tables_beyond_their_limit_are_refused() {
    let net = grid(150, 150);
    let e = TravelTimes::build_with(&net, &net.free_flow_times(), OracleKind::Table, None).unwrap_err();
    assert!(e.to_string().contains("22500 nodes: all-pairs tables are limited to 20000 nodes"), "{e}");
    assert_eq!(TravelTimes::free_flow(&net).unwrap().kind(), OracleKind::OnDemand);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A rebuild under new link times (`TravelTimes::rebuild`) keeps the on-demand rows that the change
    /// cannot affect and answers exactly as tables built from scratch under the new times.
    #[test]
    fn an_on_demand_rebuild_equals_fresh_tables(
        seed in any::<u64>(), rows in 1usize..7, cols in 2usize..8, zone in any::<bool>(), max_t in 1i64..30,
        changes in 0usize..12,
    ) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let base = grid(rows, cols);
        let net = if zone { with_zone(base) } else { base };
        let before: Vec<Seconds> = (0..net.link_count()).map(|_| rng.gen_range(0..=max_t)).collect();
        let old = TravelTimes::build_with(&net, &before, OracleKind::OnDemand, None).unwrap();
        let n = net.node_count() as u32;
        for a in 0..n {
            old.tt(NodeId(a), NodeId(0));
        }
        let mut after = before.clone();
        for _ in 0..changes {
            let i = rng.gen_range(0..after.len());
            after[i] = (after[i] + rng.gen_range(-5i64..=20)).max(0);
        }
        let new = old.rebuild(&net, &after).unwrap();
        prop_assert_eq!(new.kind(), OracleKind::OnDemand);
        let table = TravelTimes::build_with(&net, &after, OracleKind::Table, None).unwrap();
        for a in (0..n).map(NodeId) {
            for b in (0..n).map(NodeId) {
                prop_assert_eq!(table.tt(a, b), new.tt(a, b), "tt({}, {})", a, b);
                prop_assert_eq!(table.dist(a, b), new.dist(a, b), "dist({}, {})", a, b);
                prop_assert_eq!(table.path(a, b), new.path(a, b), "path({}, {})", a, b);
            }
        }
        if changes == 0 {
            prop_assert_eq!(new.rows_computed(), 0, "unchanged times: every row kept");
        }
    }
}

#[test]
fn a_rebuild_keeps_the_rows_a_local_slowdown_cannot_reach() {
    let net = grid(10, 10);
    let free = net.free_flow_times();
    let old = TravelTimes::build_with(&net, &free, OracleKind::OnDemand, None).unwrap();
    for a in 0..100 {
        old.tt(NodeId(a), NodeId(99));
    }
    // Slow down the link 0 → 1 only: sources whose trees do not use it keep their rows.
    let mut slow = free.clone();
    let link = net.links().find(|&(_, f, t, _)| (f, t) == (NodeId(0), NodeId(1))).unwrap().0;
    slow[link] *= 3;
    let new = old.rebuild(&net, &slow).unwrap();
    let table = TravelTimes::build_with(&net, &slow, OracleKind::Table, None).unwrap();
    for a in (0..100).map(NodeId) {
        for b in (0..100).map(NodeId) {
            assert_eq!(table.path(a, b), new.path(a, b), "path({a}, {b})");
        }
    }
    let recomputed = new.rows_computed();
    assert!(recomputed > 0 && recomputed < 100, "{recomputed} of 100 rows recomputed");
}

/// Drawn uniform or gravity demand weighs every pair of nodes: beyond the table budget it is refused
/// at once, naming the field, instead of running out of time and memory (issue 20: `simulate` on
/// `grid:141x141` timed out).
#[test]
fn drawn_pairwise_demand_beyond_the_budget_is_refused() {
    use ridematch::sim::{scenario_matcher, simulate, Quiet, Scenario};
    for od in ["gravity", "uniform"] {
        let text = format!(
            "version = 1\nname = \"big\"\nnetwork = \"grid:141x141\"\n[demand]\nod = \"{od}\"\ntrips = 100\n\
             shared_share = 0.5\n[fleet]\nsize = 2\ncapacity = 4\n"
        );
        let s = Scenario::parse(std::path::Path::new("big.toml"), &text).unwrap();
        let network = s.load_network().unwrap();
        let e = simulate(&s, &network, scenario_matcher(&s).unwrap().as_ref(), &mut Quiet).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("demand.od") && msg.contains("19881 nodes, more than the 9459"), "{od}: {msg}");
    }
}
