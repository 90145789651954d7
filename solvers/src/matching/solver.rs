//! The primal–dual blossom algorithm with an alternating forest kept across augmentations and the four
//! kinds of dual change found in one event queue (Galil, Micali and Gabow's organisation, with lazy
//! deletion).
//!
//! Units: vertex duals `y` and blossom duals `z` in half weights, slack `y_u + y_v − 2w + 2Σz`.
//! Lazy duals: `t` is the total dual change so far. A vertex in an S-blossom stores `y + t`, one in a
//! T-blossom `y − t`, an unlabelled one `y`; a top-level S-blossom stores `z − t`, a T-blossom `z + t`, any
//! other blossom `z`. So nothing is touched when `t` grows, and each event is found at a fixed time:
//! - `ZERO` (maximum weight only): an S-vertex dual reaches 0 at `t = stored y`;
//! - `GROW`: an edge from an S-vertex to an unlabelled vertex becomes tight;
//! - `JOIN`: an edge between two S-blossoms becomes tight (at half its slack: both ends move);
//! - `EXPAND`: a T-blossom dual reaches 0 at `t = stored z`.
//!
//! Queue entries are checked when they come out (still the same kind of edge, same key), so stale ones
//! cost nothing but their push. Events at the same time come out in the order they were scheduled: the
//! trees then grow breadth-first and meet while they are small, which matters when weights are heavily
//! tied (weights in {1, 2, 3} on 10,000 vertices / 50,000 edges: 0.25 million events scheduled, against 0.9
//! million with binary heaps ordered by edge index and 9 million when equal times came out last in, first
//! out). Every free vertex with a positive dual is the root of a tree; an
//! augmentation dissolves just the two trees it joins. The initial duals are each vertex's largest
//! incident weight (maximum weight) with a greedy matching on tight edges; free vertices get even duals so
//! that all roots share a parity and `JOIN` times are integers.

use super::blossoms::{Blossoms, NIL};
use super::WeightedGraph;
use crate::radix::RadixHeap;

const FREE: u8 = 0;
const S: u8 = 1;
const T: u8 = 2;

const JOIN: usize = 0;
const GROW: usize = 1;
const EXPAND: usize = 2;
const ZERO: usize = 3;

pub(super) struct Solution {
    pub mate: Vec<usize>,
    pub endpoint: Vec<usize>,
    pub vertex_dual: Vec<i64>,
    pub blossoms: Vec<(Vec<usize>, i64)>,
}

pub(super) struct Solver<'g> {
    edges: &'g [(u32, u32, i64)],
    n: usize,
    max_weight: bool,
    endpoint: Vec<usize>,
    adj_start: Vec<usize>,
    /// Remote endpoints of each vertex's edges.
    adj: Vec<usize>,
    /// Endpoint of the mate of each vertex (`NIL` if free).
    mate: Vec<usize>,
    bl: Blossoms,
    label: Vec<u8>,
    /// Remote endpoint of the edge through which a top-level blossom got its label (`NIL` for roots).
    labelend: Vec<usize>,
    y: Vec<i64>,
    z: Vec<i64>,
    t: i64,
    /// Root vertex of the tree holding each vertex, `NIL` if unlabelled.
    tree: Vec<usize>,
    /// Vertices labelled in each tree (may hold stale entries, checked against `tree`).
    members: Vec<Vec<usize>>,
    /// Events of all four kinds at their times (never below `t`, which starts at 0), item `4 · id + kind`.
    events: RadixHeap<usize>,
    mark: Vec<u32>,
    stamp: u32,
    scratch: Vec<usize>,
}

impl<'g> Solver<'g> {
    pub fn new(g: &'g WeightedGraph, max_card: bool) -> Self {
        let n = g.n;
        let edges = &g.edges[..];
        let endpoint: Vec<usize> = edges.iter().flat_map(|&(a, b, _)| [a as usize, b as usize]).collect();
        let mut adj_start = vec![0usize; n + 1];
        for &(a, b, _) in edges {
            adj_start[a as usize + 1] += 1;
            adj_start[b as usize + 1] += 1;
        }
        for v in 0..n {
            adj_start[v + 1] += adj_start[v];
        }
        let mut fill = adj_start.clone();
        let mut adj = vec![0usize; 2 * edges.len()];
        for (k, &(a, b, _)) in edges.iter().enumerate() {
            adj[fill[a as usize]] = 2 * k + 1;
            fill[a as usize] += 1;
            adj[fill[b as usize]] = 2 * k;
            fill[b as usize] += 1;
        }
        let y = if max_card {
            vec![edges.iter().map(|e| e.2).max().unwrap_or(0).max(0); n]
        } else {
            let mut y = vec![0i64; n];
            for &(a, b, w) in edges {
                y[a as usize] = y[a as usize].max(w);
                y[b as usize] = y[b as usize].max(w);
            }
            y
        };
        let mut s = Self {
            edges,
            n,
            max_weight: !max_card,
            endpoint,
            adj_start,
            adj,
            mate: vec![NIL; n],
            bl: Blossoms::new(n),
            label: vec![FREE; 2 * n],
            labelend: vec![NIL; 2 * n],
            y,
            z: vec![0; 2 * n],
            t: 0,
            tree: vec![NIL; n],
            members: vec![Vec::new(); n],
            events: RadixHeap::first_in_first_out(),
            mark: vec![0; 2 * n],
            stamp: 0,
            scratch: Vec::new(),
        };
        s.jump_start();
        s
    }

    /// Greedy matching on the edges tight under the initial duals, then one tree per free vertex.
    fn jump_start(&mut self) {
        for (k, &(a, b, w)) in self.edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            if self.mate[a] == NIL && self.mate[b] == NIL && self.y[a] + self.y[b] == 2 * w {
                self.mate[a] = 2 * k + 1;
                self.mate[b] = 2 * k;
            }
        }
        for v in 0..self.n {
            if self.mate[v] == NIL {
                if self.max_weight {
                    // Raising a free vertex's dual keeps feasibility; even duals give roots one parity.
                    self.y[v] += self.y[v] & 1;
                }
                if !self.max_weight || self.y[v] > 0 {
                    self.set_label(v, S, NIL, v);
                }
            }
        }
    }

    fn weight(&self, k: usize) -> i64 {
        self.edges[k].2
    }

    fn top(&self, v: usize) -> usize {
        self.bl.top(v)
    }

    fn y_actual(&self, v: usize) -> i64 {
        match self.label[self.top(v)] {
            S => self.y[v] - self.t,
            T => self.y[v] + self.t,
            _ => self.y[v],
        }
    }

    /// Dual of a top-level blossom.
    fn z_actual(&self, b: usize) -> i64 {
        match self.label[b] {
            S => self.z[b] + self.t,
            T => self.z[b] - self.t,
            _ => self.z[b],
        }
    }

    fn push(&mut self, kind: usize, key: i64, id: usize) {
        debug_assert!(key >= self.t, "event in the past: kind {kind} key {key} t {}", self.t);
        self.events.push(key as u64, 4 * id + kind);
    }

    /// Labels the unlabelled top-level blossom `b` (S or T, in the tree of `root`); S-vertices are scanned.
    fn set_label(&mut self, b: usize, lab: u8, labelend: usize, root: usize) {
        debug_assert_eq!(self.label[b], FREE);
        self.label[b] = lab;
        self.labelend[b] = labelend;
        let mut leaves = std::mem::take(&mut self.scratch);
        leaves.clear();
        self.bl.leaves(b, &mut leaves);
        let shift = if lab == S { self.t } else { -self.t };
        for &x in &leaves {
            self.y[x] += shift;
            if self.tree[x] != root {
                self.tree[x] = root;
                self.members[root].push(x);
            }
        }
        if b >= self.n {
            self.z[b] -= shift;
            if lab == T {
                self.push(EXPAND, self.z[b], b);
            }
        }
        if lab == S {
            for &x in &leaves {
                self.new_s_vertex(x);
            }
        }
        self.scratch = leaves;
    }

    /// Labels `b` T through endpoint `p` and the blossom of its base's mate S.
    fn grow(&mut self, b: usize, p: usize, root: usize) {
        self.set_label(b, T, p, root);
        let mb = self.mate[self.bl.base[b]];
        debug_assert_ne!(mb, NIL);
        let sb = self.top(self.endpoint[mb]);
        self.set_label(sb, S, mb ^ 1, root);
    }

    /// Records the events of a vertex that just became S: its dual reaching 0, its edges to S-blossoms and
    /// to unlabelled vertices.
    fn new_s_vertex(&mut self, x: usize) {
        if self.max_weight {
            self.push(ZERO, self.y[x], x);
        }
        let bx = self.top(x);
        for i in self.adj_start[x]..self.adj_start[x + 1] {
            let p = self.adj[i];
            let u = self.endpoint[p];
            let bu = self.top(u);
            if bu == bx {
                continue;
            }
            let key = self.y[x] + self.y[u] - 2 * self.weight(p / 2);
            match self.label[bu] {
                S => {
                    debug_assert_eq!(key % 2, 0);
                    self.push(JOIN, key / 2, p / 2);
                }
                FREE => self.push(GROW, key, p / 2),
                _ => {}
            }
        }
    }

    /// Records the edges from a vertex that just became unlabelled to S-vertices.
    fn new_free_vertex(&mut self, x: usize) {
        for i in self.adj_start[x]..self.adj_start[x + 1] {
            let p = self.adj[i];
            let u = self.endpoint[p];
            if self.label[self.top(u)] == S {
                let key = self.y[x] + self.y[u] - 2 * self.weight(p / 2);
                self.push(GROW, key, p / 2);
            }
        }
    }

    fn valid(&self, kind: usize, key: i64, id: usize) -> bool {
        match kind {
            ZERO => self.label[self.top(id)] == S && self.y[id] == key,
            EXPAND => self.bl.base[id] != NIL && self.bl.parent[id] == NIL && self.label[id] == T && self.z[id] == key,
            _ => {
                let (a, b, w) = self.edges[id];
                let (a, b) = (a as usize, b as usize);
                let (ba, bb) = (self.top(a), self.top(b));
                let (la, lb) = (self.label[ba], self.label[bb]);
                let sum = self.y[a] + self.y[b] - 2 * w;
                if kind == JOIN {
                    la == S && lb == S && ba != bb && sum == 2 * key
                } else {
                    ((la == S && lb == FREE) || (la == FREE && lb == S)) && sum == key
                }
            }
        }
    }

    pub fn run(mut self) -> Solution {
        while let Some((key, item)) = self.events.pop() {
            let (key, kind, id) = (key as i64, item & 3, item >> 2);
            if !self.valid(kind, key, id) {
                continue;
            }
            debug_assert!(key >= self.t);
            self.t = key;
            match kind {
                JOIN => self.join(id),
                GROW => self.grow_or_augment(id),
                EXPAND => self.expand_t(id),
                _ => {
                    let root = self.tree[id];
                    self.walk_up(id, NIL);
                    self.dissolve(&[root]);
                }
            }
        }
        self.finish()
    }

    fn join(&mut self, k: usize) {
        let (a, b, _) = self.edges[k];
        let (a, b) = (a as usize, b as usize);
        let (ra, rb) = (self.tree[a], self.tree[b]);
        if ra == rb {
            let base = self.common_ancestor(self.top(a), self.top(b));
            self.add_blossom(base, k);
        } else {
            self.augment(k);
            self.dissolve(&[ra, rb]);
        }
    }

    fn grow_or_augment(&mut self, k: usize) {
        let (a, b, _) = self.edges[k];
        let (a, b) = (a as usize, b as usize);
        let (s, u, p) = if self.label[self.top(a)] == S { (a, b, 2 * k) } else { (b, a, 2 * k + 1) };
        let bu = self.top(u);
        let root = self.tree[s];
        if self.mate[self.bl.base[bu]] == NIL {
            // A free vertex whose dual is already 0: an augmenting path.
            self.augment(k);
            self.dissolve(&[root]);
        } else {
            self.grow(bu, p, root);
        }
    }

    /// The S-blossom parent of S-blossom `b` in its tree (`NIL` for the root).
    fn s_parent(&self, b: usize) -> usize {
        if self.labelend[b] == NIL {
            return NIL;
        }
        let bt = self.top(self.endpoint[self.labelend[b]]);
        self.top(self.endpoint[self.labelend[bt]])
    }

    fn common_ancestor(&mut self, a: usize, b: usize) -> usize {
        self.stamp += 1;
        let mut cur = [a, b];
        let mut i = 0;
        loop {
            let x = cur[i];
            if x != NIL {
                if self.mark[x] == self.stamp {
                    return x;
                }
                self.mark[x] = self.stamp;
                cur[i] = self.s_parent(x);
            }
            i ^= 1;
        }
    }

    /// Contracts the odd cycle closed by tight edge `k` through S-blossom `bb` (the cycle's base) into a
    /// new S-blossom.
    fn add_blossom(&mut self, bb: usize, k: usize) {
        let (v, w, _) = self.edges[k];
        let (mut bv, mut bw) = (self.top(v as usize), self.top(w as usize));
        let b = self.bl.alloc();
        self.bl.base[b] = self.bl.base[bb];
        self.bl.parent[b] = NIL;
        self.bl.parent[bb] = b;
        let mut path = Vec::new();
        let mut endps = Vec::new();
        while bv != bb {
            self.bl.parent[bv] = b;
            path.push(bv);
            endps.push(self.labelend[bv]);
            bv = self.top(self.endpoint[self.labelend[bv]]);
        }
        path.push(bb);
        path.reverse();
        endps.reverse();
        endps.push(2 * k);
        while bw != bb {
            self.bl.parent[bw] = b;
            path.push(bw);
            endps.push(self.labelend[bw] ^ 1);
            bw = self.top(self.endpoint[self.labelend[bw]]);
        }
        self.label[b] = S;
        self.labelend[b] = self.labelend[bb];
        self.z[b] = -self.t;
        let mut leaves = Vec::new();
        let mut to_scan = Vec::new();
        for &c in &path {
            let lab = self.label[c];
            if c >= self.n {
                self.z[c] = self.z_actual(c);
            }
            if lab == T {
                leaves.clear();
                self.bl.leaves(c, &mut leaves);
                for &x in &leaves {
                    self.y[x] += 2 * self.t;
                    to_scan.push(x);
                }
            }
        }
        self.bl.childs[b] = path;
        self.bl.endps[b] = endps;
        self.bl.merge(b, &mut leaves);
        for x in to_scan {
            self.new_s_vertex(x);
        }
    }

    /// Expands T-blossom `b` (its dual reached 0): the sub-blossoms on the even path from where the tree
    /// enters to the base keep alternating T and S labels, the others become unlabelled.
    fn expand_t(&mut self, b: usize) {
        let root = self.tree[self.bl.base[b]];
        let mut leaves = Vec::new();
        self.bl.split(b, &mut leaves);
        let childs = std::mem::take(&mut self.bl.childs[b]);
        let endps = std::mem::take(&mut self.bl.endps[b]);
        for &c in &childs {
            leaves.clear();
            self.bl.leaves(c, &mut leaves);
            for &x in &leaves {
                self.y[x] += self.t;
                self.tree[x] = NIL;
            }
            self.label[c] = FREE;
            self.labelend[c] = NIL;
        }
        let entry_child = self.top(self.endpoint[self.labelend[b] ^ 1]);
        let len = childs.len() as isize;
        let at = |j: isize| childs[j.rem_euclid(len) as usize];
        let ep = |j: isize| endps[j.rem_euclid(len) as usize];
        let i = childs.iter().position(|&c| c == entry_child).expect("entry child") as isize;
        let (mut j, jstep, trick) = if i & 1 == 1 { (i - len, 1, 0) } else { (i, -1, 1) };
        let mut p = self.labelend[b];
        while j != 0 {
            let q = self.endpoint[p ^ 1];
            self.grow(self.top(q), p, root);
            j += jstep;
            p = ep(j - trick as isize) ^ trick;
            j += jstep;
        }
        let base_child = at(j);
        debug_assert_eq!(base_child, self.top(self.endpoint[p ^ 1]));
        self.set_label(base_child, T, p, root);
        j += jstep;
        while at(j) != entry_child {
            let c = at(j);
            if self.label[c] == FREE {
                leaves.clear();
                self.bl.leaves(c, &mut leaves);
                for &x in &leaves {
                    self.new_free_vertex(x);
                }
            }
            j += jstep;
        }
        self.label[b] = FREE;
        self.labelend[b] = NIL;
        self.bl.release(b);
    }

    /// From vertex `s` (an S-vertex, or the unlabelled free end of an augmenting edge) up to its tree's
    /// root, flips matched and unmatched edges; `s` gets mate endpoint `p` (`NIL`: `s` becomes free).
    fn walk_up(&mut self, mut s: usize, mut p: usize) {
        loop {
            let bs = self.top(s);
            if bs >= self.n {
                self.bl.augment(bs, s, &mut self.mate, &self.endpoint);
            }
            self.mate[s] = p;
            if self.label[bs] != S || self.labelend[bs] == NIL {
                break;
            }
            let bt = self.top(self.endpoint[self.labelend[bs]]);
            let le = self.labelend[bt];
            s = self.endpoint[le];
            let j = self.endpoint[le ^ 1];
            if bt >= self.n {
                self.bl.augment(bt, j, &mut self.mate, &self.endpoint);
            }
            self.mate[j] = le;
            p = le ^ 1;
        }
    }

    fn augment(&mut self, k: usize) {
        let (v, w, _) = self.edges[k];
        self.walk_up(v as usize, 2 * k + 1);
        self.walk_up(w as usize, 2 * k);
    }

    /// Unlabels every vertex of the trees of `roots`, expands their blossoms whose dual is 0, and records
    /// the edges from the freed vertices to the remaining S-vertices.
    fn dissolve(&mut self, roots: &[usize]) {
        let mut verts = Vec::new();
        for &r in roots {
            for x in std::mem::take(&mut self.members[r]) {
                if self.tree[x] == r {
                    self.tree[x] = NIL;
                    verts.push(x);
                }
            }
        }
        for &x in &verts {
            self.y[x] = self.y_actual(x);
        }
        let mut tops = Vec::new();
        for &x in &verts {
            let b = self.top(x);
            if self.label[b] != FREE {
                if b >= self.n {
                    self.z[b] = self.z_actual(b);
                    tops.push(b);
                }
                self.label[b] = FREE;
                self.labelend[b] = NIL;
            }
        }
        for b in tops {
            if self.z[b] == 0 {
                self.expand_free(b);
            }
        }
        for &x in &verts {
            self.new_free_vertex(x);
        }
    }

    /// Expands an unlabelled blossom with dual 0, and recursively its sub-blossoms with dual 0.
    fn expand_free(&mut self, b: usize) {
        let mut scratch = std::mem::take(&mut self.scratch);
        self.bl.split(b, &mut scratch);
        self.scratch = scratch;
        let childs = std::mem::take(&mut self.bl.childs[b]);
        for &c in &childs {
            self.label[c] = FREE;
            self.labelend[c] = NIL;
            if c >= self.n && self.z[c] == 0 {
                self.expand_free(c);
            }
        }
        self.bl.release(b);
    }

    fn finish(self) -> Solution {
        let vertex_dual = (0..self.n).map(|v| self.y_actual(v)).collect();
        let mut blossoms = Vec::new();
        for b in self.n..2 * self.n {
            if self.bl.base[b] == NIL {
                continue;
            }
            let z = if self.bl.parent[b] == NIL { self.z_actual(b) } else { self.z[b] };
            if z != 0 {
                let mut vertices = Vec::new();
                self.bl.leaves(b, &mut vertices);
                vertices.sort_unstable();
                blossoms.push((vertices, z));
            }
        }
        Solution { mate: self.mate, endpoint: self.endpoint, vertex_dual, blossoms }
    }
}
