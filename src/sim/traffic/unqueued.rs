//! Models without queues (`bpr`, `off`): a vehicle entering a link learns at once when it leaves it,
//! from the model's [`LinkRule`]; vehicles never wait for room and may overtake.

use super::{
    check_route, round_s, unknown_agent, AgentId, Arrival, LinkBase, LinkId, Millis, Position, Recent, TrafficModel,
    Traversal,
};
use crate::ids::NodeId;
use crate::network::RoadNetwork;
use crate::units::Seconds;
use crate::Error;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// How long a link takes, in a model without queues.
pub trait LinkRule {
    /// Records a vehicle entering `link` (its data `base`) at `now` and returns its traversal time.
    fn enter(&mut self, link: LinkId, base: &LinkBaseView, now: Millis) -> Millis;

    /// The traversal time of a vehicle entering `link` at `now`, without recording it (the routing
    /// agent's estimate when nobody left the link lately).
    fn probe(&self, link: LinkId, base: &LinkBaseView, now: Millis) -> Millis;

    /// Whether every link always takes its free-flow time.
    fn is_free_flow(&self) -> bool {
        false
    }
}

/// What a [`LinkRule`] sees of a link.
#[derive(Clone, Copy, Debug)]
pub struct LinkBaseView {
    /// Free-flow time, ms.
    pub t0: Millis,
    /// Flow capacity, veh/h (infinite or 0: unbounded).
    pub capacity_vph: f64,
    /// BPR `b`.
    pub bpr_b: f64,
    /// BPR power `p`.
    pub bpr_power: f64,
}

impl From<&LinkBase> for LinkBaseView {
    fn from(l: &LinkBase) -> Self {
        LinkBaseView { t0: l.t0, capacity_vph: l.capacity_vph, bpr_b: l.bpr_b, bpr_power: l.bpr_power }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Event {
    /// The agent leaves its node onto the first link of its route.
    Depart(AgentId),
    /// The agent leaves its link.
    Leave(AgentId),
}

#[derive(Clone, Debug)]
struct Agent {
    route: Vec<LinkId>,
    /// Index in `route` of the current link.
    at: usize,
    position: Position,
}

/// A model without queues, its link times from the rule `R`.
#[derive(Clone, Debug)]
pub struct Unqueued<R> {
    rule: R,
    nodes: usize,
    links: Vec<LinkBase>,
    recent: Vec<Recent>,
    agents: Vec<Agent>,
    events: BinaryHeap<Reverse<(Millis, u64, Event)>>,
    seq: u64,
    now: Millis,
    traversals: Vec<Traversal>,
}

impl<R: LinkRule> Unqueued<R> {
    /// The model on `net` with the link rule `rule`, every link empty and no agent, at time 0.
    pub fn with_rule(net: &RoadNetwork, rule: R) -> Self {
        let links = LinkBase::all(net);
        Unqueued {
            rule,
            nodes: net.node_count(),
            recent: vec![Recent::default(); links.len()],
            links,
            agents: Vec::new(),
            events: BinaryHeap::new(),
            seq: 0,
            now: 0,
            traversals: Vec::new(),
        }
    }

    fn push(&mut self, t: Millis, ev: Event) {
        self.seq += 1;
        self.events.push(Reverse((t, self.seq, ev)));
    }

    fn process(&mut self, ev: Event) -> Option<Arrival> {
        match ev {
            Event::Depart(agent) => {
                let a = &self.agents[agent.index()];
                let Position::AtNode(node) = a.position else { return None }; // already on its way
                if a.route.is_empty() {
                    return Some(Arrival { agent, node, time: self.now });
                }
                self.enter(agent, 0);
                None
            }
            Event::Leave(agent) => {
                let a = &self.agents[agent.index()];
                let Position::OnLink { link, entered, .. } = a.position else { return None };
                let has_next = a.at + 1 < a.route.len();
                let now = self.now;
                self.recent[link.index()].record(now, now - entered);
                self.traversals.push(Traversal { agent, link, entered, exited: now, forced: false });
                if has_next {
                    self.enter(agent, 1);
                    None
                } else {
                    let node = self.links[link.index()].to;
                    let a = &mut self.agents[agent.index()];
                    a.position = Position::AtNode(node);
                    a.route.clear();
                    a.at = 0;
                    Some(Arrival { agent, node, time: now })
                }
            }
        }
    }

    /// `agent` enters the link `step` places ahead on its route (0 when it departs, 1 from one link to
    /// the next).
    fn enter(&mut self, agent: AgentId, step: usize) {
        let now = self.now;
        let a = &mut self.agents[agent.index()];
        a.at += step;
        let link = a.route[a.at];
        let d = self.rule.enter(link, &(&self.links[link.index()]).into(), now);
        a.position = Position::OnLink { link, entered: now, earliest_exit: now + d, forced: false };
        self.push(now + d, Event::Leave(agent));
    }
}

impl<R: LinkRule> TrafficModel for Unqueued<R> {
    fn add_agent(&mut self, node: NodeId) -> Result<AgentId, Error> {
        if node.index() >= self.nodes {
            return Err(Error::internal("traffic", format!("{node} is not a node of the network")));
        }
        self.agents.push(Agent { route: Vec::new(), at: 0, position: Position::AtNode(node) });
        Ok(AgentId(self.agents.len() as u32 - 1))
    }

    fn depart(&mut self, agent: AgentId, at: Millis, route: Vec<LinkId>) -> Result<(), Error> {
        let a = self.agents.get(agent.index()).ok_or_else(|| unknown_agent(agent))?;
        let Position::AtNode(node) = a.position else {
            return Err(Error::internal("traffic", format!("{agent} departs while not at a node")));
        };
        check_route(&self.links, Some(node), &route)?;
        let a = &mut self.agents[agent.index()];
        a.route = route;
        a.at = 0;
        self.push(at.max(self.now), Event::Depart(agent));
        Ok(())
    }

    fn reroute(&mut self, agent: AgentId, rest: Vec<LinkId>) -> Result<(), Error> {
        let a = self.agents.get(agent.index()).ok_or_else(|| unknown_agent(agent))?;
        // Without queues nobody waits to depart: only an agent on a link has a route to change.
        if let Position::OnLink { link, .. } = a.position {
            check_route(&self.links, Some(self.links[link.index()].to), &rest)?;
            let a = &mut self.agents[agent.index()];
            a.route.truncate(a.at + 1);
            a.route.extend(rest);
        }
        Ok(())
    }

    fn advance(&mut self, until: Millis) -> Result<Option<Arrival>, Error> {
        while let Some(&Reverse((t, _, ev))) = self.events.peek() {
            if t > until {
                break;
            }
            self.events.pop();
            self.now = t;
            if let Some(arrival) = self.process(ev) {
                return Ok(Some(arrival));
            }
        }
        self.now = self.now.max(until);
        Ok(None)
    }

    fn position(&self, agent: AgentId) -> Position {
        self.agents[agent.index()].position
    }

    fn drain_traversals(&mut self) -> Vec<Traversal> {
        std::mem::take(&mut self.traversals)
    }

    fn estimates(&mut self, window: Millis) -> Result<Vec<Seconds>, Error> {
        let now = self.now;
        Ok(self
            .links
            .iter()
            .zip(self.recent.iter_mut())
            .enumerate()
            .map(|(i, (l, recent))| {
                let ms = recent.mean(now, window).unwrap_or_else(|| self.rule.probe(LinkId::of(i), &l.into(), now));
                round_s(ms)
            })
            .collect())
    }

    fn now(&self) -> Millis {
        self.now
    }

    fn is_free_flow(&self) -> bool {
        self.rule.is_free_flow()
    }
}
