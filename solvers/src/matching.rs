//! Maximum-weight matching in general graphs (Edmonds' blossom algorithm, primal–dual), with integer weights.
//!
//! The algorithm follows Galil, "Efficient algorithms for finding maximum matching in graphs" (ACM Computing
//! Surveys 18(1), 1986) in the formulation of J. van Rantwijk's `mwmatching.py` (also the basis of networkx's
//! `max_weight_matching`): O(n³) time, vertex duals `y` and blossom duals `z` kept in units of half a weight,
//! i.e. slack `π(uv) = y_u + y_v − 2·w(uv) + 2·Σ_{B ∋ u,v} z_B`, so that with integer weights every dual stays
//! an integer. The result carries the duals, and [`verify_certificate`] checks them independently.
//!
//! `rustworkx-core`'s `max_weight_matching` was measured first (10,000 vertices / 50,000 edges, random
//! weights 1..1000): 13.6 s against LEMON's 0.086 s, so this crate has its own implementation on flat arrays.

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
/// Complexity: O(n³) worst case, O(n · (n + m)) per augmentation stage count in practice; memory O(n + m).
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
    let result = Solver::new(graph, objective == Objective::MaxCardinalityThenWeight).run(objective);
    debug_assert_eq!(verify_certificate(graph, &result), Ok(()));
    result
}

struct Solver<'g> {
    g: &'g WeightedGraph,
    nv: usize,
    max_card: bool,
    endpoint: Vec<usize>,
    nb_start: Vec<usize>,
    nb: Vec<usize>,
    mate: Vec<usize>,
    label: Vec<u8>,
    labelend: Vec<usize>,
    inblossom: Vec<usize>,
    blossomparent: Vec<usize>,
    blossomchilds: Vec<Vec<usize>>,
    blossombase: Vec<usize>,
    blossomendps: Vec<Vec<usize>>,
    bestedge: Vec<usize>,
    blossombestedges: Vec<Option<Vec<usize>>>,
    unusedblossoms: Vec<usize>,
    dualvar: Vec<i64>,
    allowedge: Vec<bool>,
    queue: Vec<usize>,
    bestedgeto: Vec<usize>,
}

impl<'g> Solver<'g> {
    fn new(g: &'g WeightedGraph, max_card: bool) -> Self {
        let nv = g.n;
        let ne = g.edges.len();
        let maxweight = g.edges.iter().map(|e| e.2).max().unwrap_or(0).max(0);
        let endpoint: Vec<usize> =
            (0..2 * ne).map(|p| if p % 2 == 0 { g.edges[p / 2].0 } else { g.edges[p / 2].1 } as usize).collect();
        let mut nb_start = vec![0usize; nv + 1];
        for &(i, j, _) in &g.edges {
            nb_start[i as usize + 1] += 1;
            nb_start[j as usize + 1] += 1;
        }
        for v in 0..nv {
            nb_start[v + 1] += nb_start[v];
        }
        let mut fill = nb_start.clone();
        let mut nb = vec![0usize; 2 * ne];
        for (k, &(i, j, _)) in g.edges.iter().enumerate() {
            nb[fill[i as usize]] = 2 * k + 1;
            fill[i as usize] += 1;
            nb[fill[j as usize]] = 2 * k;
            fill[j as usize] += 1;
        }
        let mut dualvar = vec![maxweight; nv];
        dualvar.extend(std::iter::repeat_n(0, nv));
        Self {
            g,
            nv,
            max_card,
            endpoint,
            nb_start,
            nb,
            mate: vec![NIL; nv],
            label: vec![0; 2 * nv],
            labelend: vec![NIL; 2 * nv],
            inblossom: (0..nv).collect(),
            blossomparent: vec![NIL; 2 * nv],
            blossomchilds: vec![Vec::new(); 2 * nv],
            blossombase: (0..nv).chain(std::iter::repeat_n(NIL, nv)).collect(),
            blossomendps: vec![Vec::new(); 2 * nv],
            bestedge: vec![NIL; 2 * nv],
            blossombestedges: vec![None; 2 * nv],
            unusedblossoms: (nv..2 * nv).rev().collect(),
            dualvar,
            allowedge: vec![false; ne],
            queue: Vec::new(),
            bestedgeto: vec![NIL; 2 * nv],
        }
    }

    #[inline]
    fn slack(&self, k: usize) -> i64 {
        let (i, j, w) = self.g.edges[k];
        self.dualvar[i as usize] + self.dualvar[j as usize] - 2 * w
    }

    fn leaves(&self, b: usize, out: &mut Vec<usize>) {
        if b < self.nv {
            out.push(b);
            return;
        }
        let mut stack = vec![b];
        while let Some(t) = stack.pop() {
            if t < self.nv {
                out.push(t);
            } else {
                stack.extend(self.blossomchilds[t].iter().rev());
            }
        }
    }

    fn leaves_of(&self, b: usize) -> Vec<usize> {
        let mut out = Vec::new();
        self.leaves(b, &mut out);
        out
    }

    fn assign_label(&mut self, mut w: usize, mut t: u8, mut p: usize) {
        loop {
            let b = self.inblossom[w];
            debug_assert!(self.label[w] == 0 && self.label[b] == 0);
            self.label[w] = t;
            self.label[b] = t;
            self.labelend[w] = p;
            self.labelend[b] = p;
            self.bestedge[w] = NIL;
            self.bestedge[b] = NIL;
            if t == 1 {
                let mut q = std::mem::take(&mut self.queue);
                self.leaves(b, &mut q);
                self.queue = q;
                return;
            }
            let base = self.blossombase[b];
            let mb = self.mate[base];
            debug_assert!(mb != NIL);
            w = self.endpoint[mb];
            t = 1;
            p = mb ^ 1;
        }
    }

    fn scan_blossom(&mut self, mut v: usize, mut w: usize) -> usize {
        let mut path = Vec::new();
        let mut base = NIL;
        while v != NIL || w != NIL {
            let mut b = self.inblossom[v];
            if self.label[b] & 4 != 0 {
                base = self.blossombase[b];
                break;
            }
            path.push(b);
            self.label[b] = 5;
            if self.labelend[b] == NIL {
                v = NIL;
            } else {
                v = self.endpoint[self.labelend[b]];
                b = self.inblossom[v];
                v = self.endpoint[self.labelend[b]];
            }
            if w != NIL {
                std::mem::swap(&mut v, &mut w);
            }
        }
        for b in path {
            self.label[b] = 1;
        }
        base
    }

    fn add_blossom(&mut self, base: usize, k: usize) {
        let (v, w, _) = self.g.edges[k];
        let (mut v, mut w) = (v as usize, w as usize);
        let bb = self.inblossom[base];
        let mut bv = self.inblossom[v];
        let mut bw = self.inblossom[w];
        let b = self.unusedblossoms.pop().expect("at most n/2 blossoms");
        self.blossombase[b] = base;
        self.blossomparent[b] = NIL;
        self.blossomparent[bb] = b;
        let mut path = Vec::new();
        let mut endps = Vec::new();
        while bv != bb {
            self.blossomparent[bv] = b;
            path.push(bv);
            endps.push(self.labelend[bv]);
            v = self.endpoint[self.labelend[bv]];
            bv = self.inblossom[v];
        }
        path.push(bb);
        path.reverse();
        endps.reverse();
        endps.push(2 * k);
        while bw != bb {
            self.blossomparent[bw] = b;
            path.push(bw);
            endps.push(self.labelend[bw] ^ 1);
            w = self.endpoint[self.labelend[bw]];
            bw = self.inblossom[w];
        }
        self.label[b] = 1;
        self.labelend[b] = self.labelend[bb];
        self.dualvar[b] = 0;
        for leaf in self.leaves_of_children(&path) {
            if self.label[self.inblossom[leaf]] == 2 {
                self.queue.push(leaf);
            }
            self.inblossom[leaf] = b;
        }
        // Best edges from the new blossom to each neighbouring S-blossom.
        let mut touched = Vec::new();
        for &sub in &path {
            let lists: Vec<usize> = match self.blossombestedges[sub].take() {
                Some(list) => list,
                None => {
                    let mut all = Vec::new();
                    for leaf in self.leaves_of(sub) {
                        all.extend(self.nb[self.nb_start[leaf]..self.nb_start[leaf + 1]].iter().map(|p| p / 2));
                    }
                    all
                }
            };
            for kk in lists {
                let (i, j, _) = self.g.edges[kk];
                let (i, j) = (i as usize, j as usize);
                let j = if self.inblossom[j] == b { i } else { j };
                let bj = self.inblossom[j];
                if bj != b
                    && self.label[bj] == 1
                    && (self.bestedgeto[bj] == NIL || self.slack(kk) < self.slack(self.bestedgeto[bj]))
                {
                    if self.bestedgeto[bj] == NIL {
                        touched.push(bj);
                    }
                    self.bestedgeto[bj] = kk;
                }
            }
            self.bestedge[sub] = NIL;
        }
        touched.sort_unstable();
        let best: Vec<usize> = touched.iter().map(|&bj| self.bestedgeto[bj]).collect();
        for &bj in &touched {
            self.bestedgeto[bj] = NIL;
        }
        self.bestedge[b] = NIL;
        for &kk in &best {
            if self.bestedge[b] == NIL || self.slack(kk) < self.slack(self.bestedge[b]) {
                self.bestedge[b] = kk;
            }
        }
        self.blossombestedges[b] = Some(best);
        self.blossomchilds[b] = path;
        self.blossomendps[b] = endps;
    }

    fn leaves_of_children(&self, children: &[usize]) -> Vec<usize> {
        let mut out = Vec::new();
        for &c in children {
            self.leaves(c, &mut out);
        }
        out
    }

    fn expand_blossom(&mut self, b: usize, endstage: bool) {
        let childs = self.blossomchilds[b].clone();
        for &s in &childs {
            self.blossomparent[s] = NIL;
            if s < self.nv {
                self.inblossom[s] = s;
            } else if endstage && self.dualvar[s] == 0 {
                self.expand_blossom(s, endstage);
            } else {
                for leaf in self.leaves_of(s) {
                    self.inblossom[leaf] = s;
                }
            }
        }
        if !endstage && self.label[b] == 2 {
            let len = childs.len() as isize;
            let at = |j: isize| childs[j.rem_euclid(len) as usize];
            let endps = self.blossomendps[b].clone();
            let ep = |j: isize| endps[j.rem_euclid(len) as usize];
            let entrychild = self.inblossom[self.endpoint[self.labelend[b] ^ 1]];
            let mut j = childs.iter().position(|&c| c == entrychild).expect("entry child") as isize;
            let (jstep, endptrick): (isize, usize) = if j & 1 == 1 {
                j -= len;
                (1, 0)
            } else {
                (-1, 1)
            };
            let mut p = self.labelend[b];
            while j != 0 {
                let q = self.endpoint[p ^ 1];
                self.label[q] = 0;
                let r = self.endpoint[ep(j - endptrick as isize) ^ endptrick ^ 1];
                self.label[r] = 0;
                self.assign_label(q, 2, p);
                self.allowedge[ep(j - endptrick as isize) / 2] = true;
                j += jstep;
                p = ep(j - endptrick as isize) ^ endptrick;
                self.allowedge[p / 2] = true;
                j += jstep;
            }
            let bv = at(j);
            let q = self.endpoint[p ^ 1];
            self.label[q] = 2;
            self.label[bv] = 2;
            self.labelend[q] = p;
            self.labelend[bv] = p;
            self.bestedge[bv] = NIL;
            j += jstep;
            while at(j) != entrychild {
                let bv = at(j);
                if self.label[bv] == 1 {
                    j += jstep;
                    continue;
                }
                let reached = self.leaves_of(bv).into_iter().find(|&v| self.label[v] != 0);
                if let Some(v) = reached {
                    self.label[v] = 0;
                    let m = self.endpoint[self.mate[self.blossombase[bv]]];
                    self.label[m] = 0;
                    let le = self.labelend[v];
                    self.assign_label(v, 2, le);
                }
                j += jstep;
            }
        }
        self.label[b] = u8::MAX;
        self.labelend[b] = NIL;
        self.blossomchilds[b].clear();
        self.blossomendps[b].clear();
        self.blossombase[b] = NIL;
        self.blossombestedges[b] = None;
        self.bestedge[b] = NIL;
        self.unusedblossoms.push(b);
    }

    fn augment_blossom(&mut self, b: usize, v: usize) {
        let mut t = v;
        while self.blossomparent[t] != b {
            t = self.blossomparent[t];
        }
        if t >= self.nv {
            self.augment_blossom(t, v);
        }
        let len = self.blossomchilds[b].len() as isize;
        let i = self.blossomchilds[b].iter().position(|&c| c == t).expect("child") as isize;
        let mut j = i;
        let (jstep, endptrick): (isize, usize) = if i & 1 == 1 {
            j -= len;
            (1, 0)
        } else {
            (-1, 1)
        };
        while j != 0 {
            j += jstep;
            let t1 = self.blossomchilds[b][j.rem_euclid(len) as usize];
            let p = self.blossomendps[b][(j - endptrick as isize).rem_euclid(len) as usize] ^ endptrick;
            if t1 >= self.nv {
                let e = self.endpoint[p];
                self.augment_blossom(t1, e);
            }
            j += jstep;
            let t2 = self.blossomchilds[b][j.rem_euclid(len) as usize];
            if t2 >= self.nv {
                let e = self.endpoint[p ^ 1];
                self.augment_blossom(t2, e);
            }
            let (a, c) = (self.endpoint[p], self.endpoint[p ^ 1]);
            self.mate[a] = p ^ 1;
            self.mate[c] = p;
        }
        let i = i as usize;
        self.blossomchilds[b].rotate_left(i);
        self.blossomendps[b].rotate_left(i);
        self.blossombase[b] = self.blossombase[self.blossomchilds[b][0]];
        debug_assert_eq!(self.blossombase[b], v);
    }

    fn augment_matching(&mut self, k: usize) {
        let (v, w, _) = self.g.edges[k];
        for (mut s, mut p) in [(v as usize, 2 * k + 1), (w as usize, 2 * k)] {
            loop {
                let bs = self.inblossom[s];
                if bs >= self.nv {
                    self.augment_blossom(bs, s);
                }
                self.mate[s] = p;
                if self.labelend[bs] == NIL {
                    break;
                }
                let t = self.endpoint[self.labelend[bs]];
                let bt = self.inblossom[t];
                s = self.endpoint[self.labelend[bt]];
                let j = self.endpoint[self.labelend[bt] ^ 1];
                if bt >= self.nv {
                    self.augment_blossom(bt, j);
                }
                self.mate[j] = self.labelend[bt];
                p = self.labelend[bt] ^ 1;
            }
        }
    }

    fn run(mut self, objective: Objective) -> Matching {
        let nv = self.nv;
        for _stage in 0..nv {
            self.label.iter_mut().for_each(|l| *l = 0);
            self.bestedge.iter_mut().for_each(|e| *e = NIL);
            for b in nv..2 * nv {
                self.blossombestedges[b] = None;
            }
            self.allowedge.iter_mut().for_each(|a| *a = false);
            self.queue.clear();
            for v in 0..nv {
                if self.mate[v] == NIL && self.label[self.inblossom[v]] == 0 {
                    self.assign_label(v, 1, NIL);
                }
            }
            let mut augmented = false;
            loop {
                while let Some(v) = self.queue.pop() {
                    for idx in self.nb_start[v]..self.nb_start[v + 1] {
                        let p = self.nb[idx];
                        let k = p / 2;
                        let w = self.endpoint[p];
                        if self.inblossom[v] == self.inblossom[w] {
                            continue;
                        }
                        let mut kslack = 0;
                        if !self.allowedge[k] {
                            kslack = self.slack(k);
                            if kslack <= 0 {
                                self.allowedge[k] = true;
                            }
                        }
                        let bw = self.inblossom[w];
                        if self.allowedge[k] {
                            if self.label[bw] == 0 {
                                self.assign_label(w, 2, p ^ 1);
                            } else if self.label[bw] == 1 {
                                let base = self.scan_blossom(v, w);
                                if base != NIL {
                                    self.add_blossom(base, k);
                                } else {
                                    self.augment_matching(k);
                                    augmented = true;
                                    break;
                                }
                            } else if self.label[w] == 0 {
                                self.label[w] = 2;
                                self.labelend[w] = p ^ 1;
                            }
                        } else if self.label[bw] == 1 {
                            let b = self.inblossom[v];
                            if self.bestedge[b] == NIL || kslack < self.slack(self.bestedge[b]) {
                                self.bestedge[b] = k;
                            }
                        } else if self.label[w] == 0
                            && (self.bestedge[w] == NIL || kslack < self.slack(self.bestedge[w]))
                        {
                            self.bestedge[w] = k;
                        }
                    }
                    if augmented {
                        break;
                    }
                }
                if augmented {
                    break;
                }
                // Dual adjustment: the smallest of the four kinds of delta.
                let mut deltatype = 0u8;
                let mut delta = 0i64;
                let mut deltaedge = NIL;
                let mut deltablossom = NIL;
                if !self.max_card {
                    deltatype = 1;
                    delta = self.dualvar[..nv].iter().copied().min().unwrap_or(0);
                }
                for v in 0..nv {
                    if self.label[self.inblossom[v]] == 0 && self.bestedge[v] != NIL {
                        let d = self.slack(self.bestedge[v]);
                        if deltatype == 0 || d < delta {
                            delta = d;
                            deltatype = 2;
                            deltaedge = self.bestedge[v];
                        }
                    }
                }
                for b in 0..2 * nv {
                    if self.blossomparent[b] == NIL && self.label[b] == 1 && self.bestedge[b] != NIL {
                        let kslack = self.slack(self.bestedge[b]);
                        debug_assert_eq!(kslack % 2, 0);
                        let d = kslack / 2;
                        if deltatype == 0 || d < delta {
                            delta = d;
                            deltatype = 3;
                            deltaedge = self.bestedge[b];
                        }
                    }
                }
                for b in nv..2 * nv {
                    if self.blossombase[b] != NIL
                        && self.blossomparent[b] == NIL
                        && self.label[b] == 2
                        && (deltatype == 0 || self.dualvar[b] < delta)
                    {
                        delta = self.dualvar[b];
                        deltatype = 4;
                        deltablossom = b;
                    }
                }
                if deltatype == 0 {
                    // Only in maximum-cardinality mode: no further growth is possible.
                    deltatype = 1;
                    delta = self.dualvar[..nv].iter().copied().min().unwrap_or(0).max(0);
                }
                for v in 0..nv {
                    match self.label[self.inblossom[v]] {
                        1 => self.dualvar[v] -= delta,
                        2 => self.dualvar[v] += delta,
                        _ => {}
                    }
                }
                for b in nv..2 * nv {
                    if self.blossombase[b] != NIL && self.blossomparent[b] == NIL {
                        match self.label[b] {
                            1 => self.dualvar[b] += delta,
                            2 => self.dualvar[b] -= delta,
                            _ => {}
                        }
                    }
                }
                match deltatype {
                    1 => break,
                    2 => {
                        self.allowedge[deltaedge] = true;
                        let (i, j, _) = self.g.edges[deltaedge];
                        let (i, j) = (i as usize, j as usize);
                        let i = if self.label[self.inblossom[i]] == 0 { j } else { i };
                        self.queue.push(i);
                    }
                    3 => {
                        self.allowedge[deltaedge] = true;
                        let (i, _, _) = self.g.edges[deltaedge];
                        self.queue.push(i as usize);
                    }
                    _ => self.expand_blossom(deltablossom, false),
                }
            }
            if !augmented {
                break;
            }
            for b in nv..2 * nv {
                if self.blossomparent[b] == NIL
                    && self.blossombase[b] != NIL
                    && self.label[b] == 1
                    && self.dualvar[b] == 0
                {
                    self.expand_blossom(b, true);
                }
            }
        }
        self.finish(objective)
    }

    fn finish(self, objective: Objective) -> Matching {
        let nv = self.nv;
        let mate_edge: Vec<Option<usize>> = self.mate.iter().map(|&p| (p != NIL).then_some(p / 2)).collect();
        let mate: Vec<Option<usize>> = self.mate.iter().map(|&p| (p != NIL).then(|| self.endpoint[p])).collect();
        let mut weight = 0;
        let mut cardinality = 0;
        for (v, e) in mate_edge.iter().enumerate() {
            if let Some(k) = *e {
                if mate[v].is_some_and(|u| v < u) {
                    weight += self.g.edges[k].2;
                    cardinality += 1;
                }
            }
        }
        let mut blossoms = Vec::new();
        for b in nv..2 * nv {
            if self.blossombase[b] != NIL && self.dualvar[b] != 0 {
                let mut vertices = self.leaves_of(b);
                vertices.sort_unstable();
                blossoms.push(DualBlossom { vertices, dual: self.dualvar[b] });
            }
        }
        Matching { mate, mate_edge, weight, cardinality, vertex_dual: self.dualvar[..nv].to_vec(), blossoms, objective }
    }
}

/// Checks the dual certificate of `m` for `graph`, independently of how `m` was found.
///
/// Checks: a consistent matching over existing edges with the stated weight and cardinality; blossom duals
/// `z_B ≥ 0` on odd sets forming a laminar family; every edge's slack `y_u + y_v − 2w + 2Σ_{B∋u,v} z_B ≥ 0`,
/// `= 0` on matched edges; every blossom with `z_B > 0` full (`(|B| − 1)/2` matched edges inside).
/// For [`Objective::MaxWeight`]: `y ≥ 0` and `y = 0` on unmatched vertices — then `m` has maximum weight.
/// For [`Objective::MaxCardinalityThenWeight`]: unmatched vertices share the smallest `y` — then `m` has
/// maximum weight among matchings of its cardinality; that the cardinality is maximum is checked separately
/// (see [`max_cardinality`]).
///
/// Complexity: O(m · d + Σ|B|) where `d` is the blossom nesting depth.
///
/// # Errors
/// [`SolverError::CertificateViolated`] naming the first failed condition; [`SolverError::Dimension`] when
/// vector sizes do not match the graph.
pub fn verify_certificate(graph: &WeightedGraph, m: &Matching) -> Result<()> {
    let n = graph.n;
    if m.mate.len() != n || m.mate_edge.len() != n || m.vertex_dual.len() != n {
        return Err(SolverError::Dimension("matching vectors do not match the graph".into()));
    }
    let bad = |s: String| Err(SolverError::CertificateViolated(s));
    let mut weight = 0i64;
    let mut card = 0usize;
    for v in 0..n {
        match (m.mate[v], m.mate_edge[v]) {
            (None, None) => {}
            (Some(u), Some(k)) => {
                let Some(&(a, b, w)) = graph.edges.get(k) else {
                    return bad(format!("vertex {v} matched by unknown edge {k}"));
                };
                let (a, b) = (a as usize, b as usize);
                if !((a == v && b == u) || (a == u && b == v)) || m.mate[u] != Some(v) || m.mate_edge[u] != Some(k) {
                    return bad(format!("vertex {v}: mate {u} and edge {k} are inconsistent"));
                }
                if v < u {
                    weight += w;
                    card += 1;
                }
            }
            _ => return bad(format!("vertex {v}: mate and mate edge disagree")),
        }
    }
    if weight != m.weight || card != m.cardinality {
        return bad(format!("stated weight/cardinality {}/{} but edges give {weight}/{card}", m.weight, m.cardinality));
    }
    // Blossom chains per vertex, from the innermost blossom out (laminarity check included).
    let mut order: Vec<usize> = (0..m.blossoms.len()).collect();
    order.sort_by_key(|&i| m.blossoms[i].vertices.len());
    let mut chain: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &bi in &order {
        let b = &m.blossoms[bi];
        if b.dual < 0 || b.vertices.len().is_multiple_of(2) || b.vertices.len() < 3 {
            return bad(format!("blossom {bi} has dual {} and {} vertices", b.dual, b.vertices.len()));
        }
        if b.vertices.iter().any(|&v| v >= n) || b.vertices.windows(2).any(|w| w[0] >= w[1]) {
            return bad(format!("blossom {bi} has vertices out of range or unsorted"));
        }
        // Laminar: every blossom already holding one of these vertices lies inside this one.
        let mut outers: Vec<usize> = b.vertices.iter().filter_map(|&v| chain[v].last().copied()).collect();
        outers.sort_unstable();
        outers.dedup();
        for last in outers {
            if !m.blossoms[last].vertices.iter().all(|x| b.vertices.binary_search(x).is_ok()) {
                return bad(format!("blossoms {last} and {bi} cross"));
            }
        }
        for &v in &b.vertices {
            chain[v].push(bi);
        }
    }
    let blossom_sum = |u: usize, v: usize| -> i64 {
        // Blossoms containing both: the common outer part of the two chains.
        let (cu, cv) = (&chain[u], &chain[v]);
        let mut s = 0;
        let (mut i, mut j) = (cu.len(), cv.len());
        while i > 0 && j > 0 && cu[i - 1] == cv[j - 1] {
            s += m.blossoms[cu[i - 1]].dual;
            i -= 1;
            j -= 1;
        }
        s
    };
    let y = &m.vertex_dual;
    for (k, &(a, b, w)) in graph.edges.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        let slack = y[a] + y[b] - 2 * w + 2 * blossom_sum(a, b);
        if slack < 0 {
            return bad(format!("edge {k} ({a}, {b}) has negative slack {slack}"));
        }
        if m.mate_edge[a] == Some(k) && slack != 0 {
            return bad(format!("matched edge {k} ({a}, {b}) has slack {slack}"));
        }
    }
    for (bi, b) in m.blossoms.iter().enumerate() {
        if b.dual > 0 {
            let inside =
                b.vertices.iter().filter(|&&v| m.mate[v].is_some_and(|u| b.vertices.binary_search(&u).is_ok())).count();
            if inside + 1 != b.vertices.len() {
                return bad(format!("blossom {bi} with positive dual is not full"));
            }
        }
    }
    let min_y = y.iter().copied().min().unwrap_or(0);
    for (v, &yv) in y.iter().enumerate() {
        if m.mate[v].is_none() {
            let required = match m.objective {
                Objective::MaxWeight => 0,
                Objective::MaxCardinalityThenWeight => min_y,
            };
            if yv != required {
                return bad(format!("unmatched vertex {v} has dual {yv} instead of {required}"));
            }
        }
    }
    if m.objective == Objective::MaxWeight && min_y < 0 {
        return bad(format!("a vertex dual is negative ({min_y})"));
    }
    Ok(())
}

/// Size of a maximum-cardinality matching, by Edmonds' unweighted blossom algorithm (BFS with blossom
/// contraction) — independent of [`max_weight_matching`], used to check its cardinality.
///
/// Complexity: O(n · (n + m)) time (with the base relabelling on each contraction O(n)), O(n + m) memory.
pub fn max_cardinality(graph: &WeightedGraph) -> usize {
    let n = graph.n;
    let mut adj = vec![Vec::new(); n];
    for &(a, b, _) in &graph.edges {
        adj[a as usize].push(b as usize);
        adj[b as usize].push(a as usize);
    }
    let mut mate = vec![NIL; n];
    let mut count = 0;
    let (mut parent, mut base, mut used, mut blossom) = (vec![NIL; n], vec![0; n], vec![false; n], vec![false; n]);
    let lca = |mate: &[usize], base: &[usize], parent: &[usize], mut a: usize, mut b: usize| -> usize {
        let mut seen = vec![false; n];
        loop {
            a = base[a];
            seen[a] = true;
            if mate[a] == NIL {
                break;
            }
            a = parent[mate[a]];
        }
        loop {
            b = base[b];
            if seen[b] {
                return b;
            }
            b = parent[mate[b]];
        }
    };
    for root in 0..n {
        if mate[root] != NIL {
            continue;
        }
        parent.fill(NIL);
        used.fill(false);
        for (i, b) in base.iter_mut().enumerate() {
            *b = i;
        }
        used[root] = true;
        let mut queue = std::collections::VecDeque::from([root]);
        let mut found = NIL;
        'bfs: while let Some(v) = queue.pop_front() {
            for &to in &adj[v] {
                if base[v] == base[to] || mate[v] == to {
                    continue;
                }
                if to == root || (mate[to] != NIL && parent[mate[to]] != NIL) {
                    let cur = lca(&mate, &base, &parent, v, to);
                    blossom.fill(false);
                    for (mut x, child) in [(v, to), (to, v)] {
                        let mut c = child;
                        while base[x] != cur {
                            blossom[base[x]] = true;
                            blossom[base[mate[x]]] = true;
                            parent[x] = c;
                            c = mate[x];
                            x = parent[mate[x]];
                        }
                    }
                    for i in 0..n {
                        if blossom[base[i]] {
                            base[i] = cur;
                            if !used[i] {
                                used[i] = true;
                                queue.push_back(i);
                            }
                        }
                    }
                } else if parent[to] == NIL {
                    parent[to] = v;
                    if mate[to] == NIL {
                        found = to;
                        break 'bfs;
                    }
                    used[mate[to]] = true;
                    queue.push_back(mate[to]);
                }
            }
        }
        let mut v = found;
        while v != NIL {
            let pv = parent[v];
            let ppv = mate[pv];
            mate[v] = pv;
            mate[pv] = v;
            v = ppv;
        }
        if found != NIL {
            count += 1;
        }
    }
    count
}
