//! The oracle's paths (`TravelTimes::path`, the shortest-path tree kept from the same Dijkstra pass):
//! every path is a chain of adjacent links from `a` to `b`, passes through no zone, and its link times
//! and lengths add up to the tables' `tt(a, b)` and `dist(a, b)`, under free flow and under random
//! (congested) link times; no shorter path exists (checked against a plain Bellman–Ford).

mod common;

use common::with_zone;
use proptest::prelude::*;
use ridematch::model::{NodeId, Seconds};
use ridematch::network::{downtown, grid, RoadNetwork, TravelTimes};

/// Shortest `(time, length)` from `a` to every node by Bellman–Ford, zones not passed through.
fn bellman_ford(net: &RoadNetwork, times: &[Seconds], a: NodeId) -> Vec<Option<(i64, i64)>> {
    let mut best: Vec<Option<(i64, i64)>> = vec![None; net.node_count()];
    best[a.index()] = Some((0, 0));
    for _ in 0..net.node_count() {
        let mut changed = false;
        for (i, from, to, link) in net.links() {
            let Some((t, l)) = best[from.index()] else { continue };
            if from != a && !net.node(from).through {
                continue;
            }
            let cand = (t + times[i], l + link.length_m);
            if best[to.index()].is_none_or(|b| cand < b) {
                best[to.index()] = Some(cand);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    best
}

fn check_all_paths(net: &RoadNetwork, times: &[Seconds], sources: &[NodeId]) {
    let oracle = TravelTimes::build(net, times).unwrap();
    for &a in sources {
        let reference = bellman_ford(net, times, a);
        for (b, _) in net.nodes() {
            let path = oracle.path(a, b);
            assert_eq!(path.is_some(), oracle.tt(a, b).is_some(), "{a} → {b}: path and table agree on reach");
            let Some(path) = path else {
                assert!(reference[b.index()].is_none());
                continue;
            };
            let mut at = a;
            let (mut t, mut l) = (0, 0);
            for (k, &link) in path.iter().enumerate() {
                let (from, to) = net.link_ends(link);
                assert_eq!(from, at, "{a} → {b}: link {k} starts where the previous one ended");
                if k > 0 {
                    assert!(net.node(from).through, "{a} → {b}: passes through zone {from}");
                }
                t += times[link];
                l += net.link(link).length_m;
                at = to;
            }
            assert_eq!(at, b, "{a} → {b}: the path ends at b");
            assert_eq!((Some(t), Some(l)), (oracle.tt(a, b), oracle.dist(a, b)), "{a} → {b}: sums equal the tables");
            assert_eq!(Some((t, l)), reference[b.index()], "{a} → {b}: no shorter (time, length) path");
            assert_eq!(oracle.next_link(a, b), path.first().copied());
        }
    }
}

#[test]
fn downtown_free_flow_paths_from_every_tenth_node() {
    let net = downtown();
    let sources: Vec<NodeId> = (0..net.node_count() as u32).step_by(10).map(NodeId).collect();
    check_all_paths(&net, &net.free_flow_times(), &sources);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random link times (congestion can make any link slower; ties are frequent with small values).
    #[test]
    fn paths_under_random_link_times(seed in any::<u64>(), zone in any::<bool>(), max_t in 1i64..60) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let base = grid(4, 5);
        let net = if zone { with_zone(base) } else { base };
        let times: Vec<Seconds> = (0..net.link_count()).map(|_| rng.gen_range(0..=max_t)).collect();
        let sources: Vec<NodeId> = net.nodes().map(|(n, _)| n).collect();
        check_all_paths(&net, &times, &sources);
    }
}
