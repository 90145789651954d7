//! Traffic: vehicles moving link by link on the road network, in continuous time. What the simulator
//! asks of it is the [`TrafficModel`] trait; three models implement it (a scenario's `traffic` field
//! picks one, [`model`] builds it):
//!
//! - **`queue`** ([`QueueModel`], the default), a link-queue model in the style of MATSim's QSim. Each
//!   link has a free-flow time `t0` (length / speed limit), a flow capacity (its veh/h, the largest
//!   outflow rate: one exit per `3600 / capacity` seconds) and a storage capacity (the vehicles that fit:
//!   `max(1, ⌊length · lanes / 7.5 m⌋)`, lanes = `⌈capacity / 1,800 veh/h⌉`, at least 1). A vehicle that
//!   enters a link leaves it no earlier than `t0` later, in FIFO order, no faster than the flow capacity,
//!   and only when the next link of its route has storage room (spillback). **Gridlock rule**: a vehicle
//!   at the head of its link, or at its node before the first link, that has waited
//!   [`QueueParams::stuck_s`] for room moves on regardless (the next link then holds more than its
//!   storage); every such move marks a traversal [`Traversal::forced`].
//! - **`bpr`** ([`BprModel`]): a vehicle entering a link at `t` takes `t0 · (1 + b (x / c)^p)`, `x` the
//!   link's entry flow over the trailing [`BprParams::window_s`] in veh/h (this entry included), `c` its
//!   capacity; no queues, so vehicles may overtake.
//! - **`off`** ([`FreeFlowModel`]): free flow, every link takes `t0`.
//!
//! Times are kept in milliseconds inside ([`Millis`]); the simulator rounds them once when it reports.
//! The models are deterministic: events at equal times are processed in the order they were scheduled.

mod bpr;
mod free_flow;
mod queue;
mod unqueued;

pub use bpr::{BprModel, BprRule};
pub use free_flow::{FreeFlowModel, FreeFlowRule};
pub use queue::QueueModel;
pub use unqueued::{LinkBaseView, LinkRule, Unqueued};

pub use crate::sim::ids::{AgentId, LinkId};

use crate::ids::NodeId;
use crate::network::RoadNetwork;
use crate::units::Seconds;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Simulated time in milliseconds.
pub type Millis = i64;

/// Milliseconds per second.
pub const MS: Millis = 1000;

/// What the simulator asks of traffic. A model owns the agents (shared vehicles and private cars) it
/// was given and moves them along the routes it was given; it decides nothing about where they go.
///
/// **Contract.** Times are simulated milliseconds ([`Millis`]) on one clock that starts at 0 and
/// never goes back. Agents are numbered 0, 1, … in the order [`add_agent`](Self::add_agent) created
/// them. A route is a list of links, each starting at the previous one's end node, the first at the
/// agent's node. The simulator calls [`advance`](Self::advance) with non-decreasing times and asks
/// for positions, traversals and estimates between calls. Same calls in the same order must give the
/// same answers (a run is reproducible from its seed). `Err` means the model could not do what was
/// asked (a call against the contract, or an external simulator's failure); the run stops with it.
pub trait TrafficModel {
    /// A new agent standing at `node`, idle; its id is the number of agents added before it.
    ///
    /// # Errors
    /// `node` is not a node of the network (or the model cannot add an agent).
    fn add_agent(&mut self, node: NodeId) -> Result<AgentId, Error>;

    /// Sends `agent`, standing at a node ([`Position::AtNode`]), along `route` from time `at` (or now,
    /// if `at` has passed). An empty route arrives at once: the next [`advance`](Self::advance) reports
    /// the arrival at the agent's node.
    ///
    /// # Errors
    /// The agent is unknown or not at a node, or the route is not a chain of links from its node.
    fn depart(&mut self, agent: AgentId, at: Millis, route: Vec<LinkId>) -> Result<(), Error>;

    /// Replaces what is left of `agent`'s route: the links after its current one while it is on a link
    /// (`rest` starting at that link's end node), its whole route while it waits to depart (`rest`
    /// starting at its node). An agent at a node with no route is left as it is.
    ///
    /// # Errors
    /// The agent is unknown, or `rest` does not continue its position.
    fn reroute(&mut self, agent: AgentId, rest: Vec<LinkId>) -> Result<(), Error>;

    /// Moves everything up to and including time `until` and returns the first arrival on the way (an
    /// agent at the end of its route, now [`Position::AtNode`]); the clock then stands at the arrival's
    /// time and the caller calls again after handling it. `None`: nobody arrives by `until`, and the
    /// clock stands at `until`.
    ///
    /// # Errors
    /// The model cannot move (an external simulator's failure).
    fn advance(&mut self, until: Millis) -> Result<Option<Arrival>, Error>;

    /// Where `agent` is now (as of the last [`advance`](Self::advance)). The simulator asks only about
    /// agents the model gave it.
    fn position(&self, agent: AgentId) -> Position;

    /// Takes the link traversals completed since the last call, in the order they ended.
    fn drain_traversals(&mut self) -> Vec<Traversal>;

    /// The routing agent's estimate of every link's traversal time now, in whole seconds, in the
    /// network's link order: what vehicles took over the trailing `window` ms (the built-in models: the
    /// mean traversal time of the vehicles that left the link in the window, or, if none did, the model's
    /// time for a vehicle entering now).
    ///
    /// # Errors
    /// The model cannot tell (an external simulator's failure).
    fn estimates(&mut self, window: Millis) -> Result<Vec<Seconds>, Error>;

    /// The current time.
    fn now(&self) -> Millis;

    /// Whether the estimates are always the network's free-flow times (`off`): the simulator then
    /// keeps its free-flow oracle, and the batches carry no link times.
    fn is_free_flow(&self) -> bool {
        false
    }
}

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

/// The built-in model of `mode` on `net`, every link empty and no agent, at time 0.
pub fn model(net: &RoadNetwork, mode: TrafficMode, queue: QueueParams, bpr: BprParams) -> Box<dyn TrafficModel> {
    match mode {
        TrafficMode::Queue => Box::new(QueueModel::new(net, queue)),
        TrafficMode::Bpr => Box::new(BprModel::bpr(net, bpr)),
        TrafficMode::Off => Box::new(FreeFlowModel::free_flow(net)),
    }
}

/// Where an agent is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Position {
    /// Off the links, at a node (idle, at a stop, or arrived).
    AtNode(NodeId),
    /// Waiting at a node to enter the first link of its route, which is full.
    Departing {
        /// The node.
        node: NodeId,
        /// The link it waits for.
        link: LinkId,
    },
    /// On a link.
    OnLink {
        /// The link.
        link: LinkId,
        /// When it entered.
        entered: Millis,
        /// The earliest time it can leave (free flow; congestion may add to it).
        earliest_exit: Millis,
        /// The gridlock rule put it on the link from its node: the traversal is already `forced`.
        forced: bool,
    },
}

/// An agent reaching the end of its route.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arrival {
    /// Who.
    pub agent: AgentId,
    /// The node reached.
    pub node: NodeId,
    /// When.
    pub time: Millis,
}

/// One link traversal, complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Traversal {
    /// Who.
    pub agent: AgentId,
    /// The link.
    pub link: LinkId,
    /// Entry time.
    pub entered: Millis,
    /// Exit time.
    pub exited: Millis,
    /// A gridlock move: the agent left the link onto a full next link, or was moved from its node onto
    /// this full link. One traversal per move (both at once mark it once).
    pub forced: bool,
}

pub(crate) fn secs_to_ms(s: f64) -> Millis {
    (s * MS as f64).round() as Millis
}

/// Whole seconds nearest to `ms`.
fn round_s(ms: Millis) -> Seconds {
    (ms + MS / 2) / MS
}

/// What every model knows of a link.
#[derive(Clone, Copy, Debug)]
struct LinkBase {
    from: NodeId,
    to: NodeId,
    /// Free-flow time.
    t0: Millis,
    capacity_vph: f64,
    bpr_b: f64,
    bpr_power: f64,
}

impl LinkBase {
    fn all(net: &RoadNetwork) -> Vec<LinkBase> {
        net.links()
            .map(|(_, from, to, l)| LinkBase {
                from,
                to,
                t0: l.free_flow_s * MS,
                capacity_vph: l.capacity_vph,
                bpr_b: l.bpr_b,
                bpr_power: l.bpr_power,
            })
            .collect()
    }

    /// Whether the link has a (positive, finite) flow capacity.
    fn finite(&self) -> bool {
        self.capacity_vph.is_finite() && self.capacity_vph > 0.0
    }
}

/// Recent `(exit time, traversal time)` of a link, for the routing agent's estimates.
#[derive(Clone, Debug, Default)]
struct Recent(VecDeque<(Millis, Millis)>);

impl Recent {
    fn record(&mut self, exited: Millis, took: Millis) {
        self.0.push_back((exited, took));
    }

    /// The mean traversal time of the exits after `now - window` (older ones are forgotten), if any.
    fn mean(&mut self, now: Millis, window: Millis) -> Option<Millis> {
        while self.0.front().is_some_and(|&(t, _)| t <= now - window) {
            self.0.pop_front();
        }
        (!self.0.is_empty()).then(|| self.0.iter().map(|&(_, d)| d).sum::<Millis>() / self.0.len() as Millis)
    }
}

fn unknown_agent(agent: AgentId) -> Error {
    Error::internal("traffic", format!("{agent} is unknown"))
}

/// Checks that `route` is a chain of links of `links` whose first starts at `node` (if any).
fn check_route(links: &[LinkBase], node: Option<NodeId>, route: &[LinkId]) -> Result<(), Error> {
    let bad = |msg: String| Err(Error::internal("traffic", msg));
    if let Some(l) = route.iter().find(|l| l.index() >= links.len()) {
        return bad(format!("{l} is not a link of the network ({} links)", links.len()));
    }
    if let (Some(n), Some(first)) = (node, route.first()) {
        if links[first.index()].from != n {
            return bad(format!("the route starts with {first}, which does not leave {n}"));
        }
    }
    if let Some(w) = route.windows(2).find(|w| links[w[0].index()].to != links[w[1].index()].from) {
        return bad(format!("the route is not a chain: {} does not follow {}", w[1], w[0]));
    }
    Ok(())
}
