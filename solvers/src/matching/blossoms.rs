//! The nested blossom structure: which top-level blossom holds each vertex, each blossom's cycle of
//! sub-blossoms with the edges joining them, and rotation of a blossom when an augmenting path enters it.
//!
//! Ids `0..n` are the vertices (trivial blossoms), ids `n..2n` the non-trivial blossoms (at most `n/2` are
//! alive at once). Edges are named by endpoints: endpoint `2k` is the first vertex of edge `k`, `2k + 1` the
//! second, so `p ^ 1` is the other end of the edge of endpoint `p`.

pub(super) const NIL: usize = usize::MAX;

pub(super) struct Blossoms {
    n: usize,
    /// Enclosing blossom, `NIL` for top-level ones.
    pub parent: Vec<usize>,
    /// Sub-blossoms in cyclic order, starting with the one holding the base.
    pub childs: Vec<Vec<usize>>,
    /// `endps[b][i]` is the endpoint, in `childs[b][i]`, of the edge joining it to `childs[b][i + 1]`.
    pub endps: Vec<Vec<usize>>,
    /// Base vertex; `NIL` for an unused blossom id.
    pub base: Vec<usize>,
    /// Number of vertices of each blossom.
    size: Vec<usize>,
    /// Each vertex's group; each top-level blossom owns one group (`owner`, `group_of`). A new blossom
    /// takes over its largest child's group and only the other children's vertices move, so a vertex
    /// moves only into a group at least twice as large as its old one.
    group: Vec<usize>,
    owner: Vec<usize>,
    group_of: Vec<usize>,
    unused_groups: Vec<usize>,
    unused: Vec<usize>,
}

impl Blossoms {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            parent: vec![NIL; 2 * n],
            childs: vec![Vec::new(); 2 * n],
            endps: vec![Vec::new(); 2 * n],
            base: (0..n).chain(std::iter::repeat_n(NIL, n)).collect(),
            size: vec![1; 2 * n],
            group: (0..n).collect(),
            owner: (0..n).chain(std::iter::repeat_n(NIL, n)).collect(),
            group_of: (0..n).chain(std::iter::repeat_n(NIL, n)).collect(),
            unused_groups: (n..2 * n).rev().collect(),
            unused: (n..2 * n).rev().collect(),
        }
    }

    /// A fresh blossom id (the caller fills its fields).
    pub fn alloc(&mut self) -> usize {
        self.unused.pop().expect("at most n/2 blossoms are alive")
    }

    /// Gives the id of an expanded blossom back.
    pub fn release(&mut self, b: usize) {
        self.childs[b].clear();
        self.endps[b].clear();
        self.base[b] = NIL;
        self.parent[b] = NIL;
        self.unused.push(b);
    }

    /// Appends the vertices of `b` to `out` (in no particular order).
    pub fn leaves(&self, b: usize, out: &mut Vec<usize>) {
        let start = out.len();
        out.push(b);
        let mut i = start;
        while i < out.len() {
            let x = out[i];
            if x >= self.n {
                out.swap_remove(i);
                out.extend_from_slice(&self.childs[x]);
            } else {
                i += 1;
            }
        }
    }

    /// Top-level blossom of vertex `v`.
    pub fn top(&self, v: usize) -> usize {
        self.owner[self.group[v]]
    }

    /// Moves the vertices of `c` into group `g`.
    fn move_to_group(&mut self, c: usize, g: usize, scratch: &mut Vec<usize>) {
        scratch.clear();
        self.leaves(c, scratch);
        for &x in scratch.iter() {
            self.group[x] = g;
        }
    }

    /// The children of `b` (taken out; the caller puts them back) and the largest of them.
    fn take_childs(&mut self, b: usize) -> (Vec<usize>, usize) {
        let childs = std::mem::take(&mut self.childs[b]);
        let largest = *childs.iter().max_by_key(|&&c| self.size[c]).expect("a blossom has children");
        (childs, largest)
    }

    /// Makes the new blossom `b` (children set) the top-level blossom of its vertices.
    pub fn merge(&mut self, b: usize, scratch: &mut Vec<usize>) {
        let (childs, largest) = self.take_childs(b);
        let g = self.group_of[largest];
        for &c in &childs {
            if c != largest {
                self.unused_groups.push(self.group_of[c]);
                self.move_to_group(c, g, scratch);
            }
        }
        self.size[b] = childs.iter().map(|&c| self.size[c]).sum();
        self.owner[g] = b;
        self.group_of[b] = g;
        self.childs[b] = childs;
    }

    /// Makes the children of top-level blossom `b` top-level (the caller then expands or releases `b`).
    pub fn split(&mut self, b: usize, scratch: &mut Vec<usize>) {
        let (childs, largest) = self.take_childs(b);
        let g = self.group_of[b];
        for &c in &childs {
            self.parent[c] = NIL;
            let gc = if c == largest {
                g
            } else {
                let fresh = self.unused_groups.pop().expect("at most n top-level blossoms");
                self.move_to_group(c, fresh, scratch);
                fresh
            };
            self.owner[gc] = c;
            self.group_of[c] = gc;
        }
        self.group_of[b] = NIL;
        self.childs[b] = childs;
    }

    /// Swaps matched and unmatched edges on the even path from the base of `b` to vertex `v` inside it, so
    /// that `v` becomes the base (recursively in the sub-blossoms). `mate[x]` is the endpoint of `x`'s mate.
    pub fn augment(&mut self, b: usize, v: usize, mate: &mut [usize], endpoint: &[usize]) {
        let mut t = v;
        while self.parent[t] != b {
            t = self.parent[t];
        }
        if t >= self.n {
            self.augment(t, v, mate, endpoint);
        }
        let len = self.childs[b].len() as isize;
        let i = self.childs[b].iter().position(|&c| c == t).expect("child") as isize;
        let (mut j, jstep, trick) = if i & 1 == 1 { (i - len, 1, 0) } else { (i, -1, 1) };
        while j != 0 {
            j += jstep;
            let t1 = self.childs[b][j.rem_euclid(len) as usize];
            let p = self.endps[b][(j - trick as isize).rem_euclid(len) as usize] ^ trick;
            if t1 >= self.n {
                self.augment(t1, endpoint[p], mate, endpoint);
            }
            j += jstep;
            let t2 = self.childs[b][j.rem_euclid(len) as usize];
            if t2 >= self.n {
                self.augment(t2, endpoint[p ^ 1], mate, endpoint);
            }
            mate[endpoint[p]] = p ^ 1;
            mate[endpoint[p ^ 1]] = p;
        }
        let i = i as usize;
        self.childs[b].rotate_left(i);
        self.endps[b].rotate_left(i);
        self.base[b] = self.base[self.childs[b][0]];
        debug_assert_eq!(self.base[b], v);
    }
}
