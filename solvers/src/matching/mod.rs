//! Maximum-weight matching in general graphs (Edmonds' blossom algorithm, primal–dual), with integer weights.
//!
//! The algorithm is Edmonds' primal–dual blossom method organised as in Galil, Micali and Gabow (SIAM J.
//! Comput. 15(1), 1986) and Galil's survey ("Efficient algorithms for finding maximum matching in graphs",
//! ACM Computing Surveys 18(1), 1986): the alternating forest survives augmentations (only the two trees
//! joined by an augmenting path are dissolved), and the next dual change is read from an event queue instead
//! of a scan over all vertices (a radix heap, since event times are integers that never go below the current
//! one; equal times come out first in, first out, which grows the trees breadth-first). Vertex duals `y` and blossom duals `z` are kept in units of half a weight,
//! i.e. slack `π(uv) = y_u + y_v − 2·w(uv) + 2·Σ_{B ∋ u,v} z_B`, so that with integer weights every dual
//! stays an integer. The result carries the duals, and [`verify_certificate`] checks them independently.
//!
//! Modules: [`blossoms`] (the nested blossom structure), [`solver`] (forest, duals, events),
//! [`certificate`] (independent checks).
//!
//! `rustworkx-core`'s `max_weight_matching` was measured first (10,000 vertices / 50,000 edges, random
//! weights 1..1000): 13.6 s against LEMON's 0.086 s, so this crate has its own implementation on flat arrays.

mod blossoms;
mod certificate;
mod solver;

pub use certificate::{max_cardinality, verify_certificate};

use crate::error::{Result, SolverError};

const NIL: usize = usize::MAX;

/// An undirected graph with integer edge weights, validated once (no self-loops, endpoints in range).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WeightedGraph {
    n: usize,
    edges: Vec<(u32, u32, i64)>,
}

/// Largest weight magnitude accepted for a graph with `n` vertices (keeps duals and slacks inside `i64`).
pub fn weight_limit(n: usize) -> i64 {
    (i64::MAX / 16) / (n as i64 + 2)
}

impl WeightedGraph {
    /// Builds a graph on vertices `0..n` from `(u, v, w)` edges. Parallel edges are allowed (the algorithm
    /// picks at most one of them).
    ///
    /// Complexity: O(m).
    ///
    /// # Errors
    /// [`SolverError::IndexOutOfRange`] for an endpoint `≥ n`, [`SolverError::SelfLoop`],
    /// [`SolverError::CostOutOfRange`] for a weight above [`weight_limit`], [`SolverError::Dimension`] when
    /// `n ≥ u32::MAX`.
    pub fn new(n: usize, edges: &[(usize, usize, i64)]) -> Result<Self> {
        if n >= u32::MAX as usize {
            return Err(SolverError::Dimension(format!("{n} vertices exceed u32 indices")));
        }
        let limit = weight_limit(n);
        let mut out = Vec::with_capacity(edges.len());
        for (k, &(u, v, w)) in edges.iter().enumerate() {
            for x in [u, v] {
                if x >= n {
                    return Err(SolverError::IndexOutOfRange { what: "vertex", index: x, bound: n });
                }
            }
            if u == v {
                return Err(SolverError::SelfLoop { edge: k, vertex: u });
            }
            if w.unsigned_abs() > limit.unsigned_abs() {
                return Err(SolverError::CostOutOfRange { value: w, limit });
            }
            out.push((u as u32, v as u32, w));
        }
        Ok(Self { n, edges: out })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.n
    }

    /// The edges `(u, v, w)` in input order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, i64)> + '_ {
        self.edges.iter().map(|&(u, v, w)| (u as usize, v as usize, w))
    }
}

/// Which matchings compete.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// Maximum total weight (edges of negative weight are never useful).
    #[default]
    MaxWeight,
    /// Maximum cardinality first, then maximum total weight among maximum-cardinality matchings.
    MaxCardinalityThenWeight,
}

/// A blossom of the final dual solution with a positive dual.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DualBlossom {
    /// The vertices of the blossom (an odd set), sorted.
    pub vertices: Vec<usize>,
    /// Its dual `z_B` (in half-weight units, like the vertex duals).
    pub dual: i64,
}

/// An optimal matching with its dual certificate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Matching {
    /// Mate of each vertex, if matched.
    pub mate: Vec<Option<usize>>,
    /// Index (in the input edge list) of the edge matching each vertex.
    pub mate_edge: Vec<Option<usize>>,
    /// Total weight of the matched edges.
    pub weight: i64,
    /// Number of matched edges.
    pub cardinality: usize,
    /// Vertex duals `y` (half-weight units: an edge's slack is `y_u + y_v − 2w + 2Σz`).
    pub vertex_dual: Vec<i64>,
    /// Blossoms with positive dual.
    pub blossoms: Vec<DualBlossom>,
    /// The objective this matching is optimal for.
    pub objective: Objective,
}

impl Matching {
    /// The matched pairs `(u, v)` with `u < v`, sorted.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        self.mate.iter().enumerate().filter_map(|(u, m)| m.filter(|&v| u < v).map(|v| (u, v))).collect()
    }
}

/// Solves maximum-weight matching (or maximum-cardinality-then-weight) on `graph`.
///
/// Complexity: an S-vertex keeps its label until its tree dissolves, which happens only at an augmentation
/// or when a dual reaches 0 (at most `n` such events in all), so each vertex's edges are pushed into the
/// event queue O(n) times, and each entry moves at most 64 times inside the radix heap: O(n · m) time, times
/// at most the blossom nesting depth for the rescans of sub-blossoms that a T-blossom expansion leaves
/// unlabelled. Far less in practice, since only the trees involved dissolve (10,000 vertices / 50,000 edges:
/// 0.05–0.25 s on a loaded 2-core machine, whether the weights are mostly distinct or all in {1, 2, 3}). Memory O(n + m) plus the queue's
/// pending entries.
///
/// Never fails (the graph was validated). Under `debug_assertions` the dual certificate is verified and a
/// violation panics (a bug in this module).
///
/// # Example
/// ```
/// use ridematch_solvers::matching::{max_weight_matching, Objective, WeightedGraph};
/// // Path 0-1-2-3 with weights 5, 11, 5 (rustworkx's doc example).
/// let g = WeightedGraph::new(4, &[(0, 1, 5), (1, 2, 11), (2, 3, 5)]).unwrap();
/// assert_eq!(max_weight_matching(&g, Objective::MaxWeight).pairs(), vec![(1, 2)]);
/// let m = max_weight_matching(&g, Objective::MaxCardinalityThenWeight);
/// assert_eq!((m.cardinality, m.weight), (2, 10));
/// ```
pub fn max_weight_matching(graph: &WeightedGraph, objective: Objective) -> Matching {
    let sol = solver::Solver::new(graph, objective == Objective::MaxCardinalityThenWeight).run();
    let mate_edge: Vec<Option<usize>> = sol.mate.iter().map(|&p| (p != NIL).then_some(p / 2)).collect();
    let mate: Vec<Option<usize>> = sol.mate.iter().map(|&p| (p != NIL).then(|| sol.endpoint[p])).collect();
    let (mut weight, mut cardinality) = (0, 0);
    for (v, e) in mate_edge.iter().enumerate() {
        if let (Some(k), Some(u)) = (*e, mate[v]) {
            if v < u {
                weight += graph.edges[k].2;
                cardinality += 1;
            }
        }
    }
    let blossoms = sol.blossoms.into_iter().map(|(vertices, dual)| DualBlossom { vertices, dual }).collect();
    let result = Matching { mate, mate_edge, weight, cardinality, vertex_dual: sol.vertex_dual, blossoms, objective };
    debug_assert_eq!(verify_certificate(graph, &result), Ok(()));
    result
}
