//! A traffic model of your own, plugged into the rolling-horizon simulator: every vehicle drives at a
//! constant share of the speed limit, so each link takes `factor` times its free-flow time whatever
//! the traffic (a city-wide slowdown, say). It implements the `TrafficModel` trait from scratch, the
//! way a bridge to an external simulator would, and runs through `simulate_with`.
//!
//! ```text
//! cargo run --release --example custom_traffic
//! ```
//!
//! The guide is `docs/simulation.md` ("Your own traffic model"); `tests/example_traffic.rs` tests it.

use ridematch::ids::NodeId;
use ridematch::matching::gmomatch::GmoMatch;
use ridematch::network::{LoadedNetwork, RoadNetwork};
use ridematch::sim::{
    scenario_demand, simulate_with, tables, AgentId, Arrival, Event, LinkId, Millis, Position, Quiet, Scenario,
    TrafficModel, Traversal, MS,
};
use ridematch::units::Seconds;
use ridematch::Error;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::Path;

/// Every link takes `factor` × its free-flow time, rounded to the millisecond; vehicles never meet.
#[derive(Clone, Debug)]
pub struct ConstantSpeed {
    /// Each link's `(from, to, traversal time)`.
    links: Vec<(NodeId, NodeId, Millis)>,
    nodes: usize,
    agents: Vec<Agent>,
    /// Each agent's next move `(time, order, agent, generation)`: leave its node or its link.
    moves: BinaryHeap<Reverse<(Millis, u64, AgentId, u64)>>,
    order: u64,
    now: Millis,
    done: Vec<Traversal>,
}

#[derive(Clone, Debug)]
struct Agent {
    route: Vec<LinkId>,
    /// The current link's index in `route`.
    at: usize,
    position: Position,
    /// Bumped by a new departure, so that an older pending move is ignored.
    generation: u64,
}

impl ConstantSpeed {
    /// The model on `net` with every link `factor` times slower than free flow (`factor > 0`).
    pub fn new(net: &RoadNetwork, factor: f64) -> Self {
        let links = net
            .links()
            .map(|(_, a, b, l)| (a, b, (l.free_flow_s as f64 * factor * MS as f64).round() as Millis))
            .collect();
        ConstantSpeed {
            links,
            nodes: net.node_count(),
            agents: Vec::new(),
            moves: BinaryHeap::new(),
            order: 0,
            now: 0,
            done: Vec::new(),
        }
    }

    fn schedule(&mut self, at: Millis, agent: AgentId) {
        self.order += 1;
        let generation = self.agents[agent.index()].generation;
        self.moves.push(Reverse((at, self.order, agent, generation)));
    }

    /// `agent` enters the link at `route[at]` now.
    fn enter(&mut self, agent: AgentId, at: usize) {
        let a = &mut self.agents[agent.index()];
        let link = a.route[at];
        let exit = self.now + self.links[link.index()].2;
        a.at = at;
        a.position = Position::OnLink { link, entered: self.now, earliest_exit: exit, forced: false };
        self.schedule(exit, agent);
    }

    fn bad(msg: String) -> Error {
        Error::internal("constant-speed traffic", msg)
    }
}

impl TrafficModel for ConstantSpeed {
    fn add_agent(&mut self, node: NodeId) -> Result<AgentId, Error> {
        if node.index() >= self.nodes {
            return Err(Self::bad(format!("{node} is not a node")));
        }
        self.agents.push(Agent { route: Vec::new(), at: 0, position: Position::AtNode(node), generation: 0 });
        Ok(AgentId(self.agents.len() as u32 - 1))
    }

    fn depart(&mut self, agent: AgentId, at: Millis, route: Vec<LinkId>) -> Result<(), Error> {
        let a = self.agents.get_mut(agent.index()).ok_or_else(|| Self::bad(format!("{agent} is unknown")))?;
        if !matches!(a.position, Position::AtNode(_)) {
            return Err(Self::bad(format!("{agent} departs while not at a node")));
        }
        a.route = route;
        a.generation += 1;
        self.schedule(at.max(self.now), agent);
        Ok(())
    }

    fn reroute(&mut self, agent: AgentId, rest: Vec<LinkId>) -> Result<(), Error> {
        let a = self.agents.get_mut(agent.index()).ok_or_else(|| Self::bad(format!("{agent} is unknown")))?;
        // Nobody ever waits to depart here: only an agent on a link has a route to change.
        if let Position::OnLink { .. } = a.position {
            a.route.truncate(a.at + 1);
            a.route.extend(rest);
        }
        Ok(())
    }

    fn advance(&mut self, until: Millis) -> Result<Option<Arrival>, Error> {
        while let Some(&Reverse((t, _, agent, generation))) = self.moves.peek() {
            if t > until {
                break;
            }
            self.moves.pop();
            self.now = t;
            let a = &self.agents[agent.index()];
            if a.generation != generation {
                continue; // superseded by a later departure
            }
            let next = match a.position {
                Position::AtNode(node) if a.route.is_empty() => return Ok(Some(Arrival { agent, node, time: t })),
                Position::AtNode(_) | Position::Departing { .. } => 0,
                Position::OnLink { link, entered, .. } => {
                    self.done.push(Traversal { agent, link, entered, exited: t, forced: false });
                    a.at + 1
                }
            };
            if next < self.agents[agent.index()].route.len() {
                self.enter(agent, next);
            } else {
                let a = &mut self.agents[agent.index()];
                let node = self.links[a.route[a.at].index()].1;
                a.position = Position::AtNode(node);
                a.route.clear();
                return Ok(Some(Arrival { agent, node, time: t }));
            }
        }
        self.now = self.now.max(until);
        Ok(None)
    }

    fn position(&self, agent: AgentId) -> Position {
        self.agents[agent.index()].position
    }

    fn drain_traversals(&mut self) -> Vec<Traversal> {
        std::mem::take(&mut self.done)
    }

    /// Every vehicle takes the same time on a link, so the estimate is that time whatever the window.
    fn estimates(&mut self, _window: Millis) -> Result<Vec<Seconds>, Error> {
        Ok(self.links.iter().map(|&(_, _, ms)| (ms + MS / 2) / MS).collect())
    }

    fn now(&self) -> Millis {
        self.now
    }
}

/// A small scenario on `downtown`: 120 expected trips over 15 minutes, half of them shared, 20
/// vehicles of 4 seats, an update every 30 s.
pub const SCENARIO: &str = r#"
version = 1
network = "downtown"
seed = 7
update_interval_s = 30
[demand]
start = "07:45"
end = "08:00"
trips = 120
shared_share = 0.5
[fleet]
size = 20
capacity = 4
"#;

/// Runs [`SCENARIO`] with GMOMatch under [`ConstantSpeed`] traffic with `factor`, and returns the
/// event log.
///
/// # Errors
/// The run's errors.
pub fn run(factor: f64) -> Result<Vec<Event>, Error> {
    let scenario = Scenario::parse(Path::new("custom_traffic.toml"), SCENARIO)?;
    let network: LoadedNetwork = scenario.load_network()?;
    let demand = scenario_demand(&scenario, &network, &network.oracle()?)?;
    let mut traffic = ConstantSpeed::new(&network.network, factor);
    simulate_with(&scenario, &network, &demand, &mut traffic, &GmoMatch::default(), &mut Quiet)
}

fn main() -> Result<(), Error> {
    for factor in [1.0, 1.5] {
        let summary = tables(&run(factor)?)?.summary;
        println!(
            "factor {factor}: service rate {}, wait {:.2} min, {:.2} km per vehicle, {} updates",
            summary.service_rate.map_or("undefined (no request)".into(), |r| format!("{r:.3}")),
            summary.wait_min,
            summary.vkt_km_per_vehicle,
            summary.updates
        );
    }
    Ok(())
}
