//! Traffic: vehicles moving link by link on the road network, in continuous time, under one of three
//! link models (a scenario's `traffic` field):
//!
//! - **`queue`** (the default), a link-queue model in the style of MATSim's QSim. Each link has a
//!   free-flow time `t0` (length / speed limit), a flow capacity (its veh/h, the largest outflow rate:
//!   one exit per `3600 / capacity` seconds) and a storage capacity (the vehicles that fit:
//!   `max(1, ⌊length · lanes / 7.5 m⌋)`, lanes = `⌈capacity / 1,800 veh/h⌉`, at least 1). A vehicle that
//!   enters a link leaves it no earlier than `t0` later, in FIFO order, no faster than the flow capacity,
//!   and only when the next link of its route has storage room (spillback). **Gridlock rule**: a vehicle
//!   at the head of its link that has waited [`QueueParams::stuck_s`] for room moves on regardless (the
//!   next link then holds more than its storage); every such move is counted.
//! - **`bpr`**: a vehicle entering a link at `t` takes `t0 · (1 + b (x / c)^p)`, `x` the link's entry
//!   flow over the trailing [`BprParams::window_s`] in veh/h (this entry included), `c` its capacity;
//!   no queues, so vehicles may overtake.
//! - **`off`**: free flow, every link takes `t0`.
//!
//! Times are kept in milliseconds inside ([`Millis`]); the simulator rounds them once when it reports.
//! The model is deterministic: events at equal times are processed in the order they were scheduled.

use crate::network::RoadNetwork;
use crate::units::Seconds;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Simulated time in milliseconds.
pub type Millis = i64;

/// Milliseconds per second.
pub const MS: Millis = 1000;

/// The link model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrafficMode {
    /// Link queues with flow and storage capacity and spillback.
    #[default]
    Queue,
    /// BPR volume-delay functions of the trailing entry flow.
    Bpr,
    /// Free flow.
    Off,
}

/// Parameters of the `queue` model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QueueParams {
    /// Space one vehicle takes in a lane, metres (storage = length · lanes / this).
    pub vehicle_length_m: f64,
    /// Capacity of one lane, veh/h (lanes = ⌈capacity / this⌉).
    pub lane_capacity_vph: f64,
    /// A head vehicle blocked this many seconds by a full next link moves on (the gridlock rule).
    pub stuck_s: f64,
}

impl Default for QueueParams {
    fn default() -> Self {
        QueueParams { vehicle_length_m: 7.5, lane_capacity_vph: 1800.0, stuck_s: 60.0 }
    }
}

/// Parameters of the `bpr` model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BprParams {
    /// The trailing window over which a link's entry flow is measured, seconds.
    pub window_s: f64,
}

impl Default for BprParams {
    fn default() -> Self {
        BprParams { window_s: 300.0 }
    }
}

/// A vehicle known to the traffic model (shared or private), by its position in the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct AgentId(pub u32);

/// Where an agent is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Position {
    /// Off the links, at a node (idle, at a stop, or arrived).
    AtNode(usize),
    /// Waiting at a node to enter the first link of its route, which is full.
    Departing {
        /// The node.
        node: usize,
        /// The link it waits for.
        link: usize,
    },
    /// On a link.
    OnLink {
        /// The link.
        link: usize,
        /// When it entered.
        entered: Millis,
        /// The earliest time it can leave (free flow; congestion may add to it).
        earliest_exit: Millis,
    },
}

/// An agent reaching the end of its route.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arrival {
    /// Who.
    pub agent: AgentId,
    /// The node reached.
    pub node: usize,
    /// When.
    pub time: Millis,
}

/// One link traversal, complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Traversal {
    /// Who.
    pub agent: AgentId,
    /// The link.
    pub link: usize,
    /// Entry time.
    pub entered: Millis,
    /// Exit time.
    pub exited: Millis,
    /// Whether the exit was a gridlock move (it entered a full link).
    pub forced: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Event {
    /// The agent leaves its node onto the first link of its route.
    Depart(AgentId),
    /// The head of the link's queue may leave (queue model).
    Head(usize),
    /// The agent leaves its link (bpr and off models: no queue).
    Leave(AgentId),
    /// The head of the link has been blocked since the given time; the gridlock rule applies.
    HeadStuck(usize, Millis),
    /// The departing agent has been blocked since the given time; the gridlock rule applies.
    DepartStuck(AgentId, Millis),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Waiter {
    Head(usize),
    Departure(AgentId),
}

#[derive(Clone, Debug)]
struct LinkState {
    from: usize,
    to: usize,
    t0: Millis,
    /// Minimum spacing of exits (flow capacity); 0 for unbounded capacity.
    headway: Millis,
    storage: usize,
    capacity_vph: f64,
    bpr_b: f64,
    bpr_power: f64,
    /// Vehicles on the link in entry order, with their free-flow exit times (queue model).
    queue: VecDeque<(AgentId, Millis)>,
    /// Vehicles on the link (every model).
    occupancy: usize,
    /// The earliest time the next vehicle may leave (flow capacity).
    next_exit: Millis,
    /// The pending `Head` event's time, if any.
    head_at: Option<Millis>,
    /// When the current head found the next link full (queue model).
    blocked_since: Option<Millis>,
    /// Vehicles waiting for room on this link, in the order they found it full.
    waiting: VecDeque<Waiter>,
    /// Entry times over the trailing window (bpr model).
    entries: VecDeque<Millis>,
    /// Recent `(exit time, traversal time)`, for the routing agent's estimates.
    recent: VecDeque<(Millis, Millis)>,
}

#[derive(Clone, Debug)]
struct Agent {
    route: Vec<usize>,
    /// Index in `route` of the current link (or of the first link while departing).
    at: usize,
    position: Position,
    /// When a departing agent found its first link full.
    waiting_since: Option<Millis>,
}

/// The traffic model: agents, links, and the pending movement events.
#[derive(Clone, Debug)]
pub struct Traffic {
    mode: TrafficMode,
    queue: QueueParams,
    bpr: BprParams,
    links: Vec<LinkState>,
    agents: Vec<Agent>,
    events: BinaryHeap<Reverse<(Millis, u64, Event)>>,
    seq: u64,
    now: Millis,
    traversals: Vec<Traversal>,
    gridlock_moves: u64,
}

fn secs_to_ms(s: f64) -> Millis {
    (s * MS as f64).round() as Millis
}

impl Traffic {
    /// The model on `net` with every link empty and no agent, at time 0.
    pub fn new(net: &RoadNetwork, mode: TrafficMode, queue: QueueParams, bpr: BprParams) -> Self {
        let links = net
            .links()
            .map(|(_, from, to, l)| {
                let finite = l.capacity_vph.is_finite() && l.capacity_vph > 0.0;
                let lanes = if finite { (l.capacity_vph / queue.lane_capacity_vph).ceil().max(1.0) } else { 1.0 };
                let storage = ((l.length_m as f64 * lanes / queue.vehicle_length_m).floor() as usize).max(1);
                LinkState {
                    from: from.index(),
                    to: to.index(),
                    t0: l.free_flow_s * MS,
                    headway: if finite { secs_to_ms(3600.0 / l.capacity_vph) } else { 0 },
                    storage,
                    capacity_vph: l.capacity_vph,
                    bpr_b: l.bpr_b,
                    bpr_power: l.bpr_power,
                    queue: VecDeque::new(),
                    occupancy: 0,
                    next_exit: Millis::MIN,
                    head_at: None,
                    blocked_since: None,
                    waiting: VecDeque::new(),
                    entries: VecDeque::new(),
                    recent: VecDeque::new(),
                }
            })
            .collect();
        Traffic {
            mode,
            queue,
            bpr,
            links,
            agents: Vec::new(),
            events: BinaryHeap::new(),
            seq: 0,
            now: 0,
            traversals: Vec::new(),
            gridlock_moves: 0,
        }
    }

    /// The link model.
    pub fn mode(&self) -> TrafficMode {
        self.mode
    }

    /// The current time.
    pub fn now(&self) -> Millis {
        self.now
    }

    /// A new agent standing at `node`.
    pub fn add_agent(&mut self, node: usize) -> AgentId {
        self.agents.push(Agent { route: Vec::new(), at: 0, position: Position::AtNode(node), waiting_since: None });
        AgentId(self.agents.len() as u32 - 1)
    }

    /// Where `agent` is.
    pub fn position(&self, agent: AgentId) -> Position {
        self.agents[agent.0 as usize].position
    }

    /// The links of `agent`'s route still ahead of it, the current one first when it is on a link.
    pub fn route_ahead(&self, agent: AgentId) -> &[usize] {
        let a = &self.agents[agent.0 as usize];
        match a.position {
            Position::AtNode(_) => &[],
            _ => &a.route[a.at..],
        }
    }

    /// The storage capacity of `link` (vehicles).
    pub fn storage(&self, link: usize) -> usize {
        self.links[link].storage
    }

    /// Vehicles on `link` now.
    pub fn occupancy(&self, link: usize) -> usize {
        self.links[link].occupancy
    }

    /// Gridlock moves so far.
    pub fn gridlock_moves(&self) -> u64 {
        self.gridlock_moves
    }

    /// Takes the traversals completed since the last call, in the order they happened.
    pub fn drain_traversals(&mut self) -> Vec<Traversal> {
        std::mem::take(&mut self.traversals)
    }

    /// Sends `agent`, standing at a node, along `route` (links, the first leaving that node) at time `at`
    /// (not before now). An empty route arrives at once. Panics if the agent is not at a node or the route
    /// is not a chain from its node (a simulator bug).
    pub fn depart(&mut self, agent: AgentId, at: Millis, route: Vec<usize>) {
        let a = &mut self.agents[agent.0 as usize];
        let Position::AtNode(node) = a.position else { panic!("{agent:?} departs while not at a node") };
        debug_assert!(route.first().is_none_or(|&l| self.links[l].from == node), "route starts at the node");
        debug_assert!(route.windows(2).all(|w| self.links[w[0]].to == self.links[w[1]].from), "route is a chain");
        a.route = route;
        a.at = 0;
        self.push(at.max(self.now), Event::Depart(agent));
    }

    /// Replaces the links after `agent`'s current one (or its whole route while it waits to depart)
    /// by `rest`, which must start at the current link's end node (the departure node). An agent
    /// blocked by a full link that the new route still takes next stays blocked as it was: its place
    /// among the waiting and its time for the gridlock rule are kept.
    pub fn reroute(&mut self, agent: AgentId, rest: Vec<usize>) {
        let i = agent.0 as usize;
        match self.agents[i].position {
            Position::AtNode(_) => {}
            Position::Departing { link, .. } if rest.first() == Some(&link) => self.agents[i].route = rest,
            Position::Departing { node, link } => {
                debug_assert!(rest.first().is_none_or(|&l| self.links[l].from == node));
                self.links[link].waiting.retain(|x| *x != Waiter::Departure(agent));
                let a = &mut self.agents[i];
                a.route = rest;
                a.at = 0;
                a.position = Position::AtNode(node);
                a.waiting_since = None;
                self.push(self.now, Event::Depart(agent));
            }
            Position::OnLink { link, .. } => {
                debug_assert!(rest.first().is_none_or(|&l| self.links[l].from == self.links[link].to));
                let old_next = self.agents[i].route.get(self.agents[i].at + 1).copied();
                let a = &mut self.agents[i];
                a.route.truncate(a.at + 1);
                a.route.extend(rest);
                // A blocked head waiting for another link re-evaluates now.
                let is_head = self.links[link].queue.front().is_some_and(|&(h, _)| h == agent);
                let new_next = self.agents[i].route.get(self.agents[i].at + 1).copied();
                if let (true, Some(old), true) = (is_head, old_next, new_next != old_next) {
                    if self.links[link].blocked_since.is_some() {
                        self.links[old].waiting.retain(|x| *x != Waiter::Head(link));
                        self.links[link].blocked_since = None;
                        self.schedule_head(link, self.now);
                    }
                }
            }
        }
    }

    /// Processes events up to and including time `until` and returns the first arrival on the way
    /// (the clock then stands at the arrival's time), or `None` when none happens by `until` (the clock
    /// then stands at `until`). Call it again after handling an arrival.
    pub fn advance(&mut self, until: Millis) -> Option<Arrival> {
        while let Some(&Reverse((t, _, ev))) = self.events.peek() {
            if t > until {
                break;
            }
            self.events.pop();
            self.now = t;
            if let Some(arrival) = self.process(ev) {
                return Some(arrival);
            }
        }
        self.now = self.now.max(until);
        None
    }

    /// Whether any movement is pending.
    pub fn idle(&self) -> bool {
        self.events.is_empty()
    }

    /// The routing agent's estimate of every link's traversal time at `now`, in whole seconds: the mean
    /// traversal time of the vehicles that left the link during the last `window` ms, or, if none did,
    /// the model's time for a vehicle entering now.
    pub fn estimates(&mut self, window: Millis) -> Vec<Seconds> {
        let now = self.now;
        let (mode, bpr_window) = (self.mode, secs_to_ms(self.bpr.window_s));
        self.links
            .iter_mut()
            .map(|l| {
                while l.recent.front().is_some_and(|&(t, _)| t <= now - window) {
                    l.recent.pop_front();
                }
                let ms = if l.recent.is_empty() {
                    match mode {
                        TrafficMode::Off => l.t0,
                        TrafficMode::Bpr => bpr_time(l, count_since(&l.entries, now - bpr_window) + 1, bpr_window),
                        // Entering now: free flow, or behind everyone on the link at the flow capacity.
                        TrafficMode::Queue => {
                            let clear = l.next_exit.max(now) + l.headway * l.occupancy as Millis - now;
                            l.t0.max(clear)
                        }
                    }
                } else {
                    l.recent.iter().map(|&(_, d)| d).sum::<Millis>() / l.recent.len() as Millis
                };
                (ms + MS / 2) / MS
            })
            .collect()
    }

    fn push(&mut self, t: Millis, ev: Event) {
        self.seq += 1;
        self.events.push(Reverse((t, self.seq, ev)));
    }

    fn schedule_head(&mut self, link: usize, t: Millis) {
        let l = &mut self.links[link];
        if l.head_at.is_none_or(|s| t < s) {
            l.head_at = Some(t);
            self.push(t, Event::Head(link));
        }
    }

    fn process(&mut self, ev: Event) -> Option<Arrival> {
        match ev {
            Event::Depart(agent) => self.on_depart(agent, false),
            Event::DepartStuck(agent, since) => {
                let a = &self.agents[agent.0 as usize];
                let Position::Departing { link, .. } = a.position else { return None };
                if a.waiting_since == Some(since) && since + self.stuck() <= self.now {
                    self.links[link].waiting.retain(|x| *x != Waiter::Departure(agent));
                    return self.on_depart(agent, true);
                }
                None
            }
            Event::Head(link) => {
                if self.links[link].head_at != Some(self.now) {
                    return None; // superseded
                }
                self.links[link].head_at = None;
                self.on_head(link, false)
            }
            Event::HeadStuck(link, since) => {
                if self.links[link].blocked_since == Some(since) && since + self.stuck() <= self.now {
                    return self.on_head(link, true);
                }
                None
            }
            Event::Leave(agent) => {
                let a = &self.agents[agent.0 as usize];
                let Position::OnLink { link, .. } = a.position else { return None };
                let has_next = a.at + 1 < a.route.len();
                self.leave(agent, link, false);
                if has_next {
                    self.enter(agent, 1);
                    None
                } else {
                    self.arrive(agent, link)
                }
            }
        }
    }

    fn stuck(&self) -> Millis {
        secs_to_ms(self.queue.stuck_s)
    }

    fn on_depart(&mut self, agent: AgentId, forced: bool) -> Option<Arrival> {
        let i = agent.0 as usize;
        let node = match self.agents[i].position {
            Position::AtNode(n) | Position::Departing { node: n, .. } => n,
            Position::OnLink { .. } => return None,
        };
        let Some(&first) = self.agents[i].route.first() else {
            self.agents[i].position = Position::AtNode(node);
            return Some(Arrival { agent, node, time: self.now });
        };
        let full = self.mode == TrafficMode::Queue && self.links[first].occupancy >= self.links[first].storage;
        if full && !forced {
            self.agents[i].position = Position::Departing { node, link: first };
            if !self.links[first].waiting.contains(&Waiter::Departure(agent)) {
                self.links[first].waiting.push_back(Waiter::Departure(agent));
            }
            if self.agents[i].waiting_since.is_none() {
                self.agents[i].waiting_since = Some(self.now);
                let stuck_at = self.now + self.stuck();
                self.push(stuck_at, Event::DepartStuck(agent, self.now));
            }
            return None;
        }
        if forced {
            self.gridlock_moves += 1;
        }
        self.agents[i].at = 0;
        self.agents[i].waiting_since = None;
        self.enter(agent, 0);
        None
    }

    /// The head of `link` tries to leave now.
    fn on_head(&mut self, link: usize, forced: bool) -> Option<Arrival> {
        let &(agent, earliest) = self.links[link].queue.front()?;
        let ready = earliest.max(self.links[link].next_exit);
        if ready > self.now {
            self.schedule_head(link, ready);
            return None;
        }
        let a = &self.agents[agent.0 as usize];
        let next = a.route.get(a.at + 1).copied();
        if let Some(n) = next {
            if self.links[n].occupancy >= self.links[n].storage && !forced {
                if self.links[link].blocked_since.is_none() {
                    self.links[link].blocked_since = Some(self.now);
                    self.links[n].waiting.push_back(Waiter::Head(link));
                    let stuck_at = self.now + self.stuck();
                    self.push(stuck_at, Event::HeadStuck(link, self.now));
                }
                return None;
            }
            if forced {
                self.links[n].waiting.retain(|x| *x != Waiter::Head(link));
                self.gridlock_moves += 1;
            }
        }
        self.links[link].blocked_since = None;
        self.links[link].queue.pop_front();
        self.leave(agent, link, forced);
        if let Some(&(_, e)) = self.links[link].queue.front() {
            let t = e.max(self.links[link].next_exit);
            self.schedule_head(link, t);
        }
        match next {
            Some(_) => {
                self.enter(agent, 1);
                None
            }
            None => self.arrive(agent, link),
        }
    }

    /// `agent` enters the link `step` places ahead of its current position on its route (0 when it
    /// departs, 1 from one link to the next).
    fn enter(&mut self, agent: AgentId, step: usize) {
        let now = self.now;
        let i = agent.0 as usize;
        self.agents[i].at += step;
        let link = self.agents[i].route[self.agents[i].at];
        let l = &mut self.links[link];
        l.occupancy += 1;
        let earliest = now + l.t0;
        self.agents[i].position = Position::OnLink { link, entered: now, earliest_exit: earliest };
        match self.mode {
            TrafficMode::Queue => {
                l.queue.push_back((agent, earliest));
                if l.queue.len() == 1 {
                    let t = earliest.max(l.next_exit);
                    self.schedule_head(link, t);
                }
            }
            TrafficMode::Bpr => {
                let window = secs_to_ms(self.bpr.window_s);
                while l.entries.front().is_some_and(|&t| t <= now - window) {
                    l.entries.pop_front();
                }
                l.entries.push_back(now);
                let d = bpr_time(l, l.entries.len(), window);
                self.agents[i].position = Position::OnLink { link, entered: now, earliest_exit: now + d };
                self.push(now + d, Event::Leave(agent));
            }
            TrafficMode::Off => self.push(earliest, Event::Leave(agent)),
        }
    }

    /// `agent` leaves `link` now: the traversal is recorded and, in the queue model, the freed slot goes
    /// to the first vehicle waiting for it.
    fn leave(&mut self, agent: AgentId, link: usize, forced: bool) {
        let now = self.now;
        let Position::OnLink { entered, .. } = self.agents[agent.0 as usize].position else { unreachable!() };
        let l = &mut self.links[link];
        l.occupancy -= 1;
        l.next_exit = now + l.headway;
        l.recent.push_back((now, now - entered));
        self.traversals.push(Traversal { agent, link, entered, exited: now, forced });
        if self.mode == TrafficMode::Queue && l.occupancy < l.storage {
            if let Some(w) = l.waiting.pop_front() {
                match w {
                    Waiter::Head(up) => {
                        self.links[up].blocked_since = None;
                        self.schedule_head(up, now);
                    }
                    Waiter::Departure(a) => self.push(now, Event::Depart(a)),
                }
            }
        }
    }

    fn arrive(&mut self, agent: AgentId, link: usize) -> Option<Arrival> {
        let node = self.links[link].to;
        let a = &mut self.agents[agent.0 as usize];
        a.position = Position::AtNode(node);
        a.route.clear();
        a.at = 0;
        Some(Arrival { agent, node, time: self.now })
    }
}

fn count_since(entries: &VecDeque<Millis>, after: Millis) -> usize {
    entries.iter().filter(|&&t| t > after).count()
}

/// BPR time in ms for `n` entries in the trailing `window` ms.
fn bpr_time(l: &LinkState, n: usize, window: Millis) -> Millis {
    if !(l.capacity_vph.is_finite() && l.capacity_vph > 0.0) || window <= 0 {
        return l.t0;
    }
    let x = n as f64 * (3600.0 * MS as f64) / window as f64;
    let factor = 1.0 + l.bpr_b * (x / l.capacity_vph).powf(l.bpr_power);
    (l.t0 as f64 * factor).round() as Millis
}
