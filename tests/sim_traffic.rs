//! The traffic models on hand-made networks, with times worked out by hand: free flow, the queue
//! model's flow capacity, storage and spillback, the gridlock rule, BPR times, and the routing agent's
//! estimates.

use ridematch::model::NodeId;
use ridematch::network::{Link, LinkClass, Node, RoadNetwork};
use ridematch::sim::traffic::{
    AgentId, Arrival, BprModel, BprParams, FreeFlowModel, LinkId, Position, QueueModel, QueueParams, TrafficModel, MS,
};

/// A line of nodes 0 → 1 → 2 → … with one link per `(length_m, free_flow_s, capacity_vph)`, in order;
/// link `i` runs from node `i` to node `i + 1`. BPR `b = 0.15`, `p = 4`.
fn line(links: &[(i64, i64, f64)]) -> RoadNetwork {
    let mut net = RoadNetwork::new("line");
    for i in 0..=links.len() {
        net.add_node(Node { x: i as f64, y: 0.0, through: true });
    }
    for (i, &(length_m, free_flow_s, capacity_vph)) in links.iter().enumerate() {
        let link = Link { length_m, free_flow_s, capacity_vph, bpr_b: 0.15, bpr_power: 4.0, class: LinkClass::Local };
        net.add_link(NodeId(i as u32), NodeId(i as u32 + 1), link);
    }
    net
}

fn queue(stuck_s: f64) -> QueueParams {
    QueueParams { stuck_s, ..QueueParams::default() }
}

/// Links by index.
fn links(l: &[u32]) -> Vec<LinkId> {
    l.iter().map(|&i| LinkId(i)).collect()
}

/// A new agent at node `n`.
fn agent(t: &mut dyn TrafficModel, n: u32) -> AgentId {
    t.add_agent(NodeId(n)).unwrap()
}

/// Runs until `until` (seconds); the arrivals in order.
fn run_to(t: &mut dyn TrafficModel, until: i64) -> Vec<Arrival> {
    let mut out = Vec::new();
    while let Some(a) = t.advance(until * MS).unwrap() {
        out.push(a);
    }
    out
}

/// Runs for a simulated day.
fn run(t: &mut dyn TrafficModel) -> Vec<Arrival> {
    run_to(t, 86_400)
}

fn arrival_times(arrivals: &[Arrival]) -> Vec<(u32, i64)> {
    arrivals.iter().map(|a| (a.agent.0, a.time / MS)).collect()
}

#[test]
fn free_flow_adds_the_link_times() {
    let net = line(&[(100, 10, 600.0), (200, 20, 600.0)]);
    let mut t = FreeFlowModel::free_flow(&net);
    let a = agent(&mut t, 0);
    t.depart(a, 5 * MS, links(&[0, 1])).unwrap();
    assert_eq!(arrival_times(&run(&mut t)), vec![(0, 35)]);
    let tr = t.drain_traversals();
    assert_eq!(
        tr.iter().map(|x| (x.link.0, x.entered / MS, x.exited / MS)).collect::<Vec<_>>(),
        [(0, 5, 15), (1, 15, 35)]
    );
    assert_eq!(t.position(a), Position::AtNode(NodeId(2)));
}

#[test]
fn queue_exits_are_spaced_by_the_flow_capacity() {
    // 360 veh/h: one exit every 10 s; t0 = 5 s; storage 133 (1,000 m, one lane).
    let net = line(&[(1000, 5, 360.0)]);
    let mut t = QueueModel::new(&net, queue(60.0));
    assert_eq!(t.storage(LinkId(0)), 133);
    let agents: Vec<AgentId> = (0..3).map(|_| agent(&mut t, 0)).collect();
    for &a in &agents {
        t.depart(a, 0, links(&[0])).unwrap();
    }
    assert_eq!(arrival_times(&run_to(&mut t, 25)), vec![(0, 5), (1, 15), (2, 25)]);
    // The routing agent at 25 s: the mean traversal time of the three exits in the last minute.
    assert_eq!(t.estimates(60 * MS).unwrap(), vec![(5 + 15 + 25) / 3]);
    // At 40 s nobody left in the last 10 s: the model's time for a vehicle entering now (the link is
    // empty and its flow capacity free again since 35 s: free flow).
    run_to(&mut t, 40);
    assert_eq!(t.estimates(10 * MS).unwrap(), vec![5]);
}

#[test]
fn a_full_link_holds_the_upstream_head_back() {
    // Link 1 stores one vehicle (7 m, one lane) and takes 100 s; link 0 takes 5 s at 3,600 veh/h (1 s).
    let net = line(&[(1000, 5, 3600.0), (7, 100, 1800.0)]);
    let mut t = QueueModel::new(&net, queue(1000.0));
    assert_eq!(t.storage(LinkId(1)), 1);
    let (a, b) = (agent(&mut t, 0), agent(&mut t, 0));
    t.depart(a, 0, links(&[0, 1])).unwrap();
    t.depart(b, 0, links(&[0, 1])).unwrap();
    // a: link 0 over 0–5, link 1 over 5–105. b: ready to leave link 0 at 6 (one headway after a), but
    // link 1 is full until a leaves it at 105: b enters then and leaves at 205.
    assert_eq!(t.advance(50 * MS).unwrap(), None);
    assert_eq!(t.occupancy(LinkId(0)), 1, "b waits on link 0 (spillback)");
    assert!(matches!(t.position(b), Position::OnLink { link: LinkId(0), .. }));
    assert_eq!(arrival_times(&run(&mut t)), vec![(0, 105), (1, 205)]);
    let tr = t.drain_traversals();
    let b_link0 = tr.iter().find(|x| x.agent == b && x.link == LinkId(0)).unwrap();
    assert_eq!((b_link0.entered / MS, b_link0.exited / MS), (0, 105), "b's time on link 0 includes the wait");
    assert_eq!(t.gridlock_moves(), 0);
}

#[test]
fn the_gridlock_rule_moves_a_head_stuck_for_stuck_s() {
    let net = line(&[(1000, 5, 3600.0), (7, 100, 1800.0)]);
    let mut t = QueueModel::new(&net, queue(60.0));
    let (a, b) = (agent(&mut t, 0), agent(&mut t, 0));
    t.depart(a, 0, links(&[0, 1])).unwrap();
    t.depart(b, 0, links(&[0, 1])).unwrap();
    // b is blocked at 6 s and moves on at 66 s into the full link; it leaves link 1 at 166 s.
    assert_eq!(arrival_times(&run(&mut t)), vec![(0, 105), (1, 166)]);
    assert_eq!(t.gridlock_moves(), 1);
    let forced: Vec<_> = t.drain_traversals().into_iter().filter(|x| x.forced).map(|x| (x.agent, x.link)).collect();
    assert_eq!(forced, vec![(b, LinkId(0))]);
}

#[test]
fn a_departure_onto_a_full_link_waits_at_its_node() {
    // Link 0 stores one vehicle and takes 30 s.
    let net = line(&[(7, 30, 1800.0)]);
    let mut t = QueueModel::new(&net, queue(1000.0));
    let (a, b) = (agent(&mut t, 0), agent(&mut t, 0));
    t.depart(a, 0, links(&[0])).unwrap();
    t.depart(b, 10 * MS, links(&[0])).unwrap();
    assert_eq!(t.advance(20 * MS).unwrap(), None);
    assert_eq!(t.position(b), Position::Departing { node: NodeId(0), link: LinkId(0) });
    // a leaves at 30 s; b enters then (its first link was full) and leaves at 60 s.
    assert_eq!(arrival_times(&run(&mut t)), vec![(0, 30), (1, 60)]);
}

#[test]
fn bpr_times_grow_with_the_trailing_entry_flow() {
    // t0 = 60 s, c = 60 veh/h, a 300 s window: the n-th entry sees x = 12 n veh/h, x/c = 0.2 n, and takes
    // 60 · (1 + 0.15 · (0.2 n)^4) s: 60.0144 s for n = 1, 69 s for n = 5, 204 s for n = 10.
    let net = line(&[(500, 60, 60.0)]);
    let mut t = BprModel::bpr(&net, BprParams::default());
    let agents: Vec<AgentId> = (0..10).map(|_| agent(&mut t, 0)).collect();
    for &a in &agents {
        t.depart(a, 0, links(&[0])).unwrap();
    }
    run(&mut t);
    let mut took: Vec<(u32, i64)> = t.drain_traversals().iter().map(|x| (x.agent.0, x.exited - x.entered)).collect();
    took.sort_unstable();
    assert_eq!(took[0], (0, 60_014));
    assert_eq!(took[4], (4, 69_000));
    assert_eq!(took[9], (9, 204_000));
}

#[test]
fn a_rerouted_blocked_head_takes_its_new_link() {
    // Node 1 has two ways on: link 1 (full: it stores one vehicle) and link 2 to node 3 (free).
    let mut net = line(&[(1000, 5, 3600.0), (7, 100, 1800.0)]);
    let n3 = net.add_node(Node { x: 9.0, y: 9.0, through: true });
    let free = Link {
        length_m: 500,
        free_flow_s: 10,
        capacity_vph: 1800.0,
        bpr_b: 0.15,
        bpr_power: 4.0,
        class: LinkClass::Local,
    };
    net.add_link(NodeId(1), n3, free);
    let mut t = QueueModel::new(&net, queue(1000.0));
    let (a, b) = (agent(&mut t, 0), agent(&mut t, 0));
    t.depart(a, 0, links(&[0, 1])).unwrap();
    t.depart(b, 0, links(&[0, 1])).unwrap();
    assert_eq!(t.advance(20 * MS).unwrap(), None, "b is blocked on link 0 since 6 s");
    t.reroute(b, links(&[2])).unwrap();
    // b leaves link 0 at once (20 s) by link 2 and reaches node 3 at 30 s.
    assert_eq!(arrival_times(&run(&mut t)), vec![(1, 30), (0, 105)]);
    assert_eq!(t.route_ahead(b), &[] as &[LinkId]);
}

#[test]
fn the_same_inputs_give_the_same_movements() {
    let net = ridematch::network::downtown();
    let oracle = ridematch::network::TravelTimes::free_flow(&net).unwrap();
    let go = || {
        let mut t = QueueModel::new(&net, queue(60.0));
        for k in 0..400u32 {
            let (o, d) = (NodeId(k % 268), NodeId((k * 97 + 13) % 268));
            let a = t.add_agent(o).unwrap();
            let path = oracle.path(o, d).unwrap().into_iter().map(LinkId::of).collect();
            t.depart(a, i64::from(k % 50) * MS, path).unwrap();
        }
        let arrivals = run(&mut t);
        (arrivals, t.drain_traversals(), t.gridlock_moves())
    };
    let (a1, t1, g1) = go();
    assert_eq!(a1.len(), 400, "everyone arrives");
    assert_eq!((a1, t1, g1), go());
}

/// The gridlock rule at a departure: the move marks the traversal of the link the agent was pushed
/// onto (while it is on it, its position says so), one traversal per move.
#[test]
fn a_departure_moved_by_the_gridlock_rule_marks_its_traversal_forced() {
    // Link 0 stores one vehicle and takes 100 s at 1,800 veh/h (exits 2 s apart).
    let net = line(&[(7, 100, 1800.0)]);
    let mut t = QueueModel::new(&net, queue(10.0));
    let (a, b) = (agent(&mut t, 0), agent(&mut t, 0));
    t.depart(a, 0, links(&[0])).unwrap();
    t.depart(b, 0, links(&[0])).unwrap();
    // b finds link 0 full at 0 s and is pushed onto it at 10 s; behind a (out at 100 s) it leaves at
    // its free-flow exit, 110 s.
    assert_eq!(t.advance(50 * MS).unwrap(), None);
    assert!(
        matches!(t.position(b), Position::OnLink { link: LinkId(0), entered: 10_000, forced: true, .. }),
        "{:?}",
        t.position(b)
    );
    assert!(matches!(t.position(a), Position::OnLink { forced: false, .. }));
    assert_eq!(arrival_times(&run(&mut t)), vec![(0, 100), (1, 110)]);
    assert_eq!(t.gridlock_moves(), 1);
    let forced: Vec<_> =
        t.drain_traversals().into_iter().filter(|x| x.forced).map(|x| (x.agent, x.link, x.entered / MS)).collect();
    assert_eq!(forced, vec![(b, LinkId(0), 10)]);
}
