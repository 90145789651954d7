//! The `queue` model, in the style of MATSim's QSim: each link a FIFO queue with a free-flow time, a
//! flow capacity (the spacing of exits) and a storage capacity (the vehicles that fit). A vehicle
//! leaves its link no earlier than `t0` after entering, behind the vehicles ahead, no faster than the
//! flow capacity, and only when the next link has room (spillback); a vehicle departing onto a full
//! link waits at its node. **Gridlock rule**: a head (or a departing vehicle) blocked for
//! [`QueueParams::stuck_s`] moves on regardless, and the move marks a traversal `forced`: the one it
//! leaves (a head) or the one it enters (a departure).

use super::{
    check_route, round_s, secs_to_ms, unknown_agent, AgentId, Arrival, LinkBase, LinkId, Millis, Position, QueueParams,
    Recent, TrafficModel, Traversal,
};
use crate::ids::NodeId;
use crate::network::RoadNetwork;
use crate::units::Seconds;
use crate::Error;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Event {
    /// The agent leaves its node onto the first link of its route.
    Depart(AgentId),
    /// The head of the link's queue may leave.
    Head(LinkId),
    /// The head of the link has been blocked since the given time; the gridlock rule applies.
    HeadStuck(LinkId, Millis),
    /// The departing agent has been blocked since the given time; the gridlock rule applies.
    DepartStuck(AgentId, Millis),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Waiter {
    Head(LinkId),
    Departure(AgentId),
}

#[derive(Clone, Debug)]
struct LinkState {
    /// Minimum spacing of exits (flow capacity); 0 for unbounded capacity.
    headway: Millis,
    storage: usize,
    /// Vehicles on the link in entry order, with their free-flow exit times.
    queue: VecDeque<(AgentId, Millis)>,
    /// The earliest time the next vehicle may leave (flow capacity).
    next_exit: Millis,
    /// The pending `Head` event's time, if any.
    head_at: Option<Millis>,
    /// When the current head found the next link full.
    blocked_since: Option<Millis>,
    /// Vehicles waiting for room on this link, in the order they found it full.
    waiting: VecDeque<Waiter>,
    recent: Recent,
}

impl LinkState {
    fn occupancy(&self) -> usize {
        self.queue.len()
    }

    fn full(&self) -> bool {
        self.occupancy() >= self.storage
    }
}

#[derive(Clone, Debug)]
struct Agent {
    route: Vec<LinkId>,
    /// Index in `route` of the current link (or of the first link while departing).
    at: usize,
    position: Position,
    /// When a departing agent found its first link full.
    waiting_since: Option<Millis>,
}

/// The `queue` model: agents, link queues, and the pending movement events.
#[derive(Clone, Debug)]
pub struct QueueModel {
    params: QueueParams,
    nodes: usize,
    bases: Vec<LinkBase>,
    links: Vec<LinkState>,
    agents: Vec<Agent>,
    events: BinaryHeap<Reverse<(Millis, u64, Event)>>,
    seq: u64,
    now: Millis,
    traversals: Vec<Traversal>,
    gridlock_moves: u64,
}

impl QueueModel {
    /// The model on `net` with `params`, every link empty and no agent, at time 0.
    pub fn new(net: &RoadNetwork, params: QueueParams) -> Self {
        let bases = LinkBase::all(net);
        let links = bases
            .iter()
            .zip(net.links())
            .map(|(base, (_, _, _, l))| {
                let finite = base.finite();
                let lanes = if finite { (l.capacity_vph / params.lane_capacity_vph).ceil().max(1.0) } else { 1.0 };
                let storage = ((l.length_m as f64 * lanes / params.vehicle_length_m).floor() as usize).max(1);
                LinkState {
                    headway: if finite { secs_to_ms(3600.0 / l.capacity_vph) } else { 0 },
                    storage,
                    queue: VecDeque::new(),
                    next_exit: Millis::MIN,
                    head_at: None,
                    blocked_since: None,
                    waiting: VecDeque::new(),
                    recent: Recent::default(),
                }
            })
            .collect();
        QueueModel {
            params,
            nodes: net.node_count(),
            bases,
            links,
            agents: Vec::new(),
            events: BinaryHeap::new(),
            seq: 0,
            now: 0,
            traversals: Vec::new(),
            gridlock_moves: 0,
        }
    }

    /// The links of `agent`'s route still ahead of it, the current one first when it is on a link.
    pub fn route_ahead(&self, agent: AgentId) -> &[LinkId] {
        let a = &self.agents[agent.index()];
        match a.position {
            Position::AtNode(_) => &[],
            _ => &a.route[a.at..],
        }
    }

    /// The storage capacity of `link` (vehicles).
    pub fn storage(&self, link: LinkId) -> usize {
        self.links[link.index()].storage
    }

    /// Vehicles on `link` now.
    pub fn occupancy(&self, link: LinkId) -> usize {
        self.links[link.index()].occupancy()
    }

    /// Gridlock moves so far (heads and departures moved by the gridlock rule).
    pub fn gridlock_moves(&self) -> u64 {
        self.gridlock_moves
    }

    fn push(&mut self, t: Millis, ev: Event) {
        self.seq += 1;
        self.events.push(Reverse((t, self.seq, ev)));
    }

    fn schedule_head(&mut self, link: LinkId, t: Millis) {
        let l = &mut self.links[link.index()];
        if l.head_at.is_none_or(|s| t < s) {
            l.head_at = Some(t);
            self.push(t, Event::Head(link));
        }
    }

    fn stuck(&self) -> Millis {
        secs_to_ms(self.params.stuck_s)
    }

    fn process(&mut self, ev: Event) -> Option<Arrival> {
        match ev {
            Event::Depart(agent) => self.on_depart(agent, false),
            Event::DepartStuck(agent, since) => {
                let a = &self.agents[agent.index()];
                let Position::Departing { link, .. } = a.position else { return None };
                if a.waiting_since == Some(since) && since + self.stuck() <= self.now {
                    self.links[link.index()].waiting.retain(|x| *x != Waiter::Departure(agent));
                    return self.on_depart(agent, true);
                }
                None
            }
            Event::Head(link) => {
                if self.links[link.index()].head_at != Some(self.now) {
                    return None; // superseded
                }
                self.links[link.index()].head_at = None;
                self.on_head(link, false)
            }
            Event::HeadStuck(link, since) => {
                if self.links[link.index()].blocked_since == Some(since) && since + self.stuck() <= self.now {
                    return self.on_head(link, true);
                }
                None
            }
        }
    }

    /// `agent` tries to leave its node onto its first link now; `forced` by the gridlock rule.
    fn on_depart(&mut self, agent: AgentId, forced: bool) -> Option<Arrival> {
        let i = agent.index();
        let node = match self.agents[i].position {
            Position::AtNode(n) | Position::Departing { node: n, .. } => n,
            Position::OnLink { .. } => return None,
        };
        let Some(&first) = self.agents[i].route.first() else {
            self.agents[i].position = Position::AtNode(node);
            return Some(Arrival { agent, node, time: self.now });
        };
        if self.links[first.index()].full() && !forced {
            self.agents[i].position = Position::Departing { node, link: first };
            if !self.links[first.index()].waiting.contains(&Waiter::Departure(agent)) {
                self.links[first.index()].waiting.push_back(Waiter::Departure(agent));
            }
            if self.agents[i].waiting_since.is_none() {
                self.agents[i].waiting_since = Some(self.now);
                let stuck_at = self.now + self.stuck();
                self.push(stuck_at, Event::DepartStuck(agent, self.now));
            }
            return None;
        }
        self.agents[i].at = 0;
        self.agents[i].waiting_since = None;
        self.enter(agent, 0, forced);
        None
    }

    /// The head of `link` tries to leave now; `forced` by the gridlock rule.
    fn on_head(&mut self, link: LinkId, forced: bool) -> Option<Arrival> {
        let &(agent, earliest) = self.links[link.index()].queue.front()?;
        let ready = earliest.max(self.links[link.index()].next_exit);
        if ready > self.now {
            self.schedule_head(link, ready);
            return None;
        }
        let a = &self.agents[agent.index()];
        let next = a.route.get(a.at + 1).copied();
        if let Some(n) = next {
            if self.links[n.index()].full() && !forced {
                if self.links[link.index()].blocked_since.is_none() {
                    self.links[link.index()].blocked_since = Some(self.now);
                    self.links[n.index()].waiting.push_back(Waiter::Head(link));
                    let stuck_at = self.now + self.stuck();
                    self.push(stuck_at, Event::HeadStuck(link, self.now));
                }
                return None;
            }
            if forced {
                self.links[n.index()].waiting.retain(|x| *x != Waiter::Head(link));
                self.gridlock_moves += 1;
            }
        }
        self.links[link.index()].blocked_since = None;
        self.links[link.index()].queue.pop_front();
        // A forced head with nowhere to go (its route ends here) made no gridlock move.
        self.leave(agent, link, forced && next.is_some());
        if let Some(&(_, e)) = self.links[link.index()].queue.front() {
            let t = e.max(self.links[link.index()].next_exit);
            self.schedule_head(link, t);
        }
        match next {
            Some(_) => {
                self.enter(agent, 1, false);
                None
            }
            None => {
                let node = self.bases[link.index()].to;
                let a = &mut self.agents[agent.index()];
                a.position = Position::AtNode(node);
                a.route.clear();
                a.at = 0;
                Some(Arrival { agent, node, time: self.now })
            }
        }
    }

    /// `agent` enters the link `step` places ahead of its current position on its route (0 when it
    /// departs, 1 from one link to the next); `forced` when the gridlock rule moved it from its node.
    fn enter(&mut self, agent: AgentId, step: usize, forced: bool) {
        let now = self.now;
        let a = &mut self.agents[agent.index()];
        a.at += step;
        let link = a.route[a.at];
        let l = &mut self.links[link.index()];
        let earliest = now + self.bases[link.index()].t0;
        a.position = Position::OnLink { link, entered: now, earliest_exit: earliest, forced };
        if forced {
            self.gridlock_moves += 1;
        }
        l.queue.push_back((agent, earliest));
        if l.queue.len() == 1 {
            let t = earliest.max(l.next_exit);
            self.schedule_head(link, t);
        }
    }

    /// `agent` leaves `link` now (`forced`: onto a full next link by the gridlock rule): the traversal
    /// is recorded and the freed slot goes to the first vehicle waiting for it.
    fn leave(&mut self, agent: AgentId, link: LinkId, forced: bool) {
        let now = self.now;
        let Position::OnLink { entered, forced: forced_in, .. } = self.agents[agent.index()].position else {
            unreachable!("the head of a link is on it")
        };
        let l = &mut self.links[link.index()];
        l.next_exit = now + l.headway;
        l.recent.record(now, now - entered);
        self.traversals.push(Traversal { agent, link, entered, exited: now, forced: forced || forced_in });
        if !self.links[link.index()].full() {
            if let Some(w) = self.links[link.index()].waiting.pop_front() {
                match w {
                    Waiter::Head(up) => {
                        self.links[up.index()].blocked_since = None;
                        self.schedule_head(up, now);
                    }
                    Waiter::Departure(a) => self.push(now, Event::Depart(a)),
                }
            }
        }
    }
}

impl TrafficModel for QueueModel {
    fn add_agent(&mut self, node: NodeId) -> Result<AgentId, Error> {
        if node.index() >= self.nodes {
            return Err(Error::internal("traffic", format!("{node} is not a node of the network")));
        }
        self.agents.push(Agent { route: Vec::new(), at: 0, position: Position::AtNode(node), waiting_since: None });
        Ok(AgentId(self.agents.len() as u32 - 1))
    }

    fn depart(&mut self, agent: AgentId, at: Millis, route: Vec<LinkId>) -> Result<(), Error> {
        let a = self.agents.get(agent.index()).ok_or_else(|| unknown_agent(agent))?;
        let Position::AtNode(node) = a.position else {
            return Err(Error::internal("traffic", format!("{agent} departs while not at a node")));
        };
        check_route(&self.bases, Some(node), &route)?;
        let a = &mut self.agents[agent.index()];
        a.route = route;
        a.at = 0;
        self.push(at.max(self.now), Event::Depart(agent));
        Ok(())
    }

    /// An agent blocked by a full link that the new route still takes next stays blocked as it was:
    /// its place among the waiting and its time for the gridlock rule are kept.
    fn reroute(&mut self, agent: AgentId, rest: Vec<LinkId>) -> Result<(), Error> {
        let i = agent.index();
        let a = self.agents.get(i).ok_or_else(|| unknown_agent(agent))?;
        match a.position {
            Position::AtNode(_) => {}
            Position::Departing { node, link } => {
                check_route(&self.bases, Some(node), &rest)?;
                if rest.first() == Some(&link) {
                    self.agents[i].route = rest;
                } else {
                    self.links[link.index()].waiting.retain(|x| *x != Waiter::Departure(agent));
                    let a = &mut self.agents[i];
                    a.route = rest;
                    a.at = 0;
                    a.position = Position::AtNode(node);
                    a.waiting_since = None;
                    self.push(self.now, Event::Depart(agent));
                }
            }
            Position::OnLink { link, .. } => {
                check_route(&self.bases, Some(self.bases[link.index()].to), &rest)?;
                let old_next = self.agents[i].route.get(self.agents[i].at + 1).copied();
                let a = &mut self.agents[i];
                a.route.truncate(a.at + 1);
                a.route.extend(rest);
                // A blocked head waiting for another link re-evaluates now.
                let is_head = self.links[link.index()].queue.front().is_some_and(|&(h, _)| h == agent);
                let new_next = self.agents[i].route.get(self.agents[i].at + 1).copied();
                if let (true, Some(old), true) = (is_head, old_next, new_next != old_next) {
                    if self.links[link.index()].blocked_since.is_some() {
                        self.links[old.index()].waiting.retain(|x| *x != Waiter::Head(link));
                        self.links[link.index()].blocked_since = None;
                        self.schedule_head(link, self.now);
                    }
                }
            }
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

    /// When nobody left a link in the window: the time for a vehicle entering now, free flow or
    /// behind everyone on the link at the flow capacity.
    fn estimates(&mut self, window: Millis) -> Result<Vec<Seconds>, Error> {
        let now = self.now;
        Ok(self
            .links
            .iter_mut()
            .zip(&self.bases)
            .map(|(l, base)| {
                let ms = l.recent.mean(now, window).unwrap_or_else(|| {
                    let clear = l.next_exit.max(now) + l.headway * l.occupancy() as Millis - now;
                    base.t0.max(clear)
                });
                round_s(ms)
            })
            .collect())
    }

    fn now(&self) -> Millis {
        self.now
    }
}
