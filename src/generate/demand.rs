//! Where requests come from: uniform, an OD matrix, a gravity model, or first/last-mile hotspots.

use crate::model::NodeId;
use crate::network::{OdMatrix, OracleKind, RoadNetwork, TravelTimes};
use crate::Error;
use rand::Rng;

/// Trips shorter than this many seconds are not generated (they would be walked).
pub const MIN_TRIP_S: i64 = 60;

/// Hotspots of `--demand hotspots`.
pub const DEFAULT_HOTSPOTS: usize = 4;

/// Gravity model parameters: `P(o, d) ∝ P_o · A_d · exp(−tt(o, d) / scale)` for `tt(o, d) ≥ MIN_TRIP_S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    /// Decay scale in seconds.
    pub scale_s: f64,
}

impl Default for Gravity {
    fn default() -> Self {
        Gravity { scale_s: 600.0 }
    }
}

/// A demand model on a network.
#[derive(Clone, Debug, PartialEq)]
pub enum DemandModel {
    /// Origin and destination uniform over the nodes (through nodes for networks with zones).
    Uniform,
    /// Drawn from an OD matrix in proportion to its cells.
    Od(OdMatrix),
    /// A gravity model: origins spread over the area, destinations concentrated on a business
    /// district in the south centre (a morning peak), with distance decay.
    Gravity(Gravity),
    /// First- and last-mile trips: every trip starts or ends (with equal weight) at one of `count`
    /// hotspots (stations), the through nodes nearest to points spread over the area; the other end is
    /// uniform.
    Hotspots(usize),
}

/// The hotspot nodes of [`DemandModel::Hotspots`]: the through nodes nearest to `count` points of a
/// fixed spiral over the network's bounding box (deterministic, distinct).
pub fn hotspot_nodes(net: &RoadNetwork, count: usize) -> Vec<NodeId> {
    let (x0, y0, x1, y1) = net.bounds().unwrap_or((0.0, 0.0, 0.0, 0.0));
    let through: Vec<NodeId> = net.nodes().filter(|(_, n)| n.through).map(|(i, _)| i).collect();
    let mut chosen: Vec<NodeId> = Vec::new();
    for k in 0..count.min(through.len()) {
        // The golden-angle spiral: evenly spread, inside the box.
        let r = 0.4 * ((k as f64 + 0.5) / count as f64).sqrt();
        let a = k as f64 * 2.399_963_229_728_653;
        let (px, py) = (x0 + (0.5 + r * a.cos()) * (x1 - x0), y0 + (0.5 + r * a.sin()) * (y1 - y0));
        let d2 = |n: &NodeId| {
            let p = net.node(*n);
            (p.x - px).powi(2) + (p.y - py).powi(2)
        };
        let best = through.iter().filter(|n| !chosen.contains(n)).min_by(|a, b| d2(a).total_cmp(&d2(b))).copied();
        chosen.extend(best);
    }
    chosen
}

/// A sampler of OD pairs: cumulative weights over candidate pairs, `O(log pairs)` per draw.
#[derive(Clone, Debug)]
pub struct OdSampler {
    pairs: Vec<(NodeId, NodeId)>,
    cumulative: Vec<f64>,
    origin_nodes: Vec<NodeId>,
    origin_cumulative: Vec<f64>,
}

impl OdSampler {
    /// Builds the sampler for `model`. Only pairs with a path and a direct time of at least
    /// [`MIN_TRIP_S`] are kept.
    ///
    /// # Errors
    /// When no pair qualifies; a uniform or gravity model on a network whose oracle is on demand
    /// (beyond [`crate::network::TABLE_BUDGET_BYTES`]): they weigh every pair of nodes, `n²` travel
    /// times and tens of bytes a pair, which such a network cannot afford.
    pub fn new(net: &RoadNetwork, tt: &TravelTimes, model: &DemandModel) -> Result<Self, Error> {
        if matches!(model, DemandModel::Uniform | DemandModel::Gravity(_)) && tt.kind() == OracleKind::OnDemand {
            return Err(Error::invalid(
                "demand",
                format!(
                    "the uniform and gravity models weigh every pair of nodes: network '{}' has {} nodes, more \
                     than the {} the all-pairs budget allows (list the trips, or use OD or CSV demand)",
                    net.name(),
                    net.node_count(),
                    crate::network::MAX_TABLE_NODES
                ),
            ));
        }
        let ok = |o: NodeId, d: NodeId| o != d && tt.tt(o, d).is_some_and(|t| t >= MIN_TRIP_S);
        let mut weighted: Vec<((NodeId, NodeId), f64)> = Vec::new();
        match model {
            DemandModel::Uniform => {
                let nodes: Vec<NodeId> = net.nodes().filter(|(_, n)| n.through).map(|(i, _)| i).collect();
                for &o in &nodes {
                    for &d in &nodes {
                        if ok(o, d) {
                            weighted.push(((o, d), 1.0));
                        }
                    }
                }
            }
            DemandModel::Od(m) => {
                for &(o, d, w) in &m.cells {
                    if w > 0.0 && w.is_finite() && ok(o, d) {
                        weighted.push(((o, d), w));
                    }
                }
            }
            DemandModel::Gravity(g) => {
                let (x0, y0, x1, y1) = net.bounds().unwrap_or((0.0, 0.0, 0.0, 0.0));
                let (w, h) = ((x1 - x0).max(1.0), (y1 - y0).max(1.0));
                let (cx, cy) = (x0 + 0.5 * w, y0 + 0.15 * h);
                let sigma2 = 2.0 * (0.2 * w.max(h)).powi(2);
                let attraction = |n: NodeId| {
                    let p = net.node(n);
                    1.0 + 6.0 * (-((p.x - cx).powi(2) + (p.y - cy).powi(2)) / sigma2).exp()
                };
                let nodes: Vec<NodeId> = net.nodes().filter(|(_, n)| n.through).map(|(i, _)| i).collect();
                for &o in &nodes {
                    for &d in &nodes {
                        if ok(o, d) {
                            let t = tt.tt(o, d).unwrap_or(0) as f64;
                            weighted.push(((o, d), attraction(d) * (-t / g.scale_s).exp()));
                        }
                    }
                }
            }
            DemandModel::Hotspots(count) => {
                let hubs = hotspot_nodes(net, *count);
                let nodes: Vec<NodeId> = net.nodes().filter(|(_, n)| n.through).map(|(i, _)| i).collect();
                for &h in &hubs {
                    for &n in &nodes {
                        for (o, d) in [(h, n), (n, h)] {
                            if ok(o, d) {
                                weighted.push(((o, d), 1.0));
                            }
                        }
                    }
                }
            }
        }
        if weighted.is_empty() {
            return Err(Error::invalid(
                "demand",
                format!("network '{}' has no origin–destination pair at least {MIN_TRIP_S} s apart", net.name()),
            ));
        }
        let mut origin_weight = vec![0.0; net.node_count()];
        for &((o, _), w) in &weighted {
            origin_weight[o.index()] += w;
        }
        let (origin_nodes, origin_cumulative) =
            cumulate(origin_weight.iter().enumerate().filter(|(_, &w)| w > 0.0).map(|(i, &w)| (NodeId(i as u32), w)));
        let (pairs, cumulative) = cumulate(weighted.into_iter());
        Ok(OdSampler { pairs, cumulative, origin_nodes, origin_cumulative })
    }

    /// Draws an OD pair.
    pub fn pair(&self, rng: &mut impl Rng) -> (NodeId, NodeId) {
        self.pairs[draw(&self.cumulative, rng)]
    }

    /// Draws a node in proportion to the demand that starts there (for placing vehicles).
    pub fn origin(&self, rng: &mut impl Rng) -> NodeId {
        self.origin_nodes[draw(&self.origin_cumulative, rng)]
    }

    /// Number of OD pairs with positive weight.
    /// Every candidate pair with its weight `(origin, destination, weight)`, in the sampler's order
    /// (the weights are the differences of the cumulative weights, so they sum to the total).
    pub fn cells(&self) -> Vec<(NodeId, NodeId, f64)> {
        let mut prev = 0.0;
        self.pairs
            .iter()
            .zip(&self.cumulative)
            .map(|(&(o, d), &c)| {
                let w = c - prev;
                prev = c;
                (o, d, w)
            })
            .collect()
    }

    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }
}

fn cumulate<T>(items: impl Iterator<Item = (T, f64)>) -> (Vec<T>, Vec<f64>) {
    let mut total = 0.0;
    items
        .map(|(x, w)| {
            total += w;
            (x, total)
        })
        .unzip()
}

/// Index of the cumulative weight a uniform draw falls under. Not `rand::distributions::WeightedIndex`: it
/// draws its variate through `Uniform<f64>` (52 random bits) where this takes `gen::<f64>()` (53 bits), so
/// the two disagree whenever a cumulative weight lies between their variates, and generated instances must
/// stay the same for a seed. (On 60 million draws from ChaCha8 over 70,000 weights they never disagreed,
/// but the variates differ in about half of the draws.)
fn draw(cumulative: &[f64], rng: &mut impl Rng) -> usize {
    let total = *cumulative.last().expect("non-empty sampler");
    let u = rng.gen::<f64>() * total;
    cumulative.partition_point(|&c| c <= u).min(cumulative.len() - 1)
}
