//! The road network: a petgraph directed graph of intersections and links.

use crate::ids::NodeId;
use crate::units::{Metres, Seconds};
use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};
use petgraph::visit::EdgeRef;

/// An intersection, or a TNTP zone centroid.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Easting in metres (or the source file's planar unit, see the importer's docs).
    pub x: f64,
    /// Northing in metres (or the source file's planar unit).
    pub y: f64,
    /// `false` for a zone centroid: shortest paths may start or end there but never pass through.
    pub through: bool,
}

/// The role of a link, used for speeds and reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkClass {
    /// A main street.
    Arterial,
    /// A side street.
    Local,
    /// A zone connector (TNTP `link_type` 0): joins a zone centroid to the street network.
    Connector,
    /// Any other TNTP `link_type`.
    Other(u32),
}

/// A directed link with its free-flow time and BPR congestion parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Length in metres.
    pub length_m: Metres,
    /// Free-flow travel time `t0` in seconds.
    pub free_flow_s: Seconds,
    /// Capacity `c` in vehicles per hour (`f64::INFINITY` where unknown).
    pub capacity_vph: f64,
    /// BPR coefficient `b` in `t = t0 · (1 + b·(v/c)^p)`.
    pub bpr_b: f64,
    /// BPR power `p`.
    pub bpr_power: f64,
    /// What kind of street this is.
    pub class: LinkClass,
}

impl Link {
    /// BPR travel time in seconds for a flow of `flow_vph` vehicles per hour, rounded to the nearest
    /// second. Returns the free-flow time where capacity is unknown or the flow is not positive.
    pub fn bpr_time(&self, flow_vph: f64) -> Seconds {
        let usable = flow_vph > 0.0 && self.capacity_vph > 0.0 && self.capacity_vph.is_finite();
        if !usable {
            return self.free_flow_s;
        }
        let factor = 1.0 + self.bpr_b * (flow_vph / self.capacity_vph).powf(self.bpr_power);
        (self.free_flow_s as f64 * factor).round() as Seconds
    }
}

/// A road network. Nodes are numbered densely from 0; [`NodeId`] is the node's index.
#[derive(Clone, Debug)]
pub struct RoadNetwork {
    name: String,
    graph: DiGraph<Node, Link, u32>,
}

impl RoadNetwork {
    /// Multiplies every link's capacity by `factor` (a scenario's flow capacity factor).
    pub fn scale_capacities(&mut self, factor: f64) {
        for link in self.graph.edge_weights_mut() {
            link.capacity_vph *= factor;
        }
    }

    /// An empty network called `name`.
    pub fn new(name: impl Into<String>) -> Self {
        RoadNetwork { name: name.into(), graph: DiGraph::default() }
    }

    /// The network's name, e.g. `downtown` or `grid:10x10`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Adds a node and returns its id.
    pub fn add_node(&mut self, node: Node) -> NodeId {
        NodeId(self.graph.add_node(node).index() as u32)
    }

    /// Adds a directed link `from → to`. Both nodes must exist (debug assertion; importers check first).
    pub fn add_link(&mut self, from: NodeId, to: NodeId, link: Link) {
        debug_assert!(from.index() < self.node_count() && to.index() < self.node_count());
        self.graph.add_edge(NodeIndex::new(from.index()), NodeIndex::new(to.index()), link);
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    /// Number of directed links.
    pub fn link_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Whether `n` is a node of this network.
    pub fn contains(&self, n: NodeId) -> bool {
        n.index() < self.node_count()
    }

    /// The node `n`. Panics if `n` is not in the network.
    pub fn node(&self, n: NodeId) -> &Node {
        &self.graph[NodeIndex::new(n.index())]
    }

    /// Every node with its id, in id order.
    pub fn nodes(&self) -> impl Iterator<Item = (NodeId, &Node)> + '_ {
        self.graph.node_indices().map(|i| (NodeId(i.index() as u32), &self.graph[i]))
    }

    /// Every link as `(index, from, to, link)`, in insertion order. The index is the link's position,
    /// as used by per-link time vectors such as [`super::TravelTimes::build`]'s.
    pub fn links(&self) -> impl Iterator<Item = (usize, NodeId, NodeId, &Link)> + '_ {
        self.graph
            .edge_references()
            .map(|e| (e.id().index(), NodeId(e.source().index() as u32), NodeId(e.target().index() as u32), e.weight()))
    }

    /// The link at position `index`.
    pub fn link(&self, index: usize) -> &Link {
        &self.graph[EdgeIndex::new(index)]
    }

    /// The start and end node of the link at position `index`.
    pub fn link_ends(&self, index: usize) -> (NodeId, NodeId) {
        let (a, b) = self.graph.edge_endpoints(EdgeIndex::new(index)).expect("a link of this network");
        (NodeId(a.index() as u32), NodeId(b.index() as u32))
    }

    /// Free-flow time of every link, in link order.
    pub fn free_flow_times(&self) -> Vec<Seconds> {
        self.graph.edge_weights().map(|l| l.free_flow_s).collect()
    }

    /// The underlying petgraph graph, for algorithms that want it.
    pub fn graph(&self) -> &DiGraph<Node, Link, u32> {
        &self.graph
    }

    /// Bounding box `(min_x, min_y, max_x, max_y)` of the node coordinates; `None` when empty.
    pub fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let mut it = self.graph.node_weights();
        let first = it.next()?;
        Some(it.fold((first.x, first.y, first.x, first.y), |(a, b, c, d), n| {
            (a.min(n.x), b.min(n.y), c.max(n.x), d.max(n.y))
        }))
    }
}
