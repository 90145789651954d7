//! The travel-time and distance oracle: all-pairs shortest-path tables.

use super::graph::RoadNetwork;
use crate::ids::NodeId;
use crate::units::{Metres, Seconds};
use crate::Error;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The value [`TravelTimes::tt_or_inf`] returns for an unreachable pair: about 36 million years, over
/// a thousand times any time an instance may hold ([`crate::units::MAX_ABS_TIME`]), so any time-window
/// check fails, yet a sum of thousands of them cannot overflow an `i64`.
pub const UNREACHABLE: Seconds = 1 << 50;

/// Largest network for which all-pairs tables are built (two `u32` tables of `n²` entries: 3.2 GB at
/// this size).
pub const MAX_ALL_PAIRS_NODES: usize = 20_000;

const NONE: u32 = u32::MAX;

/// Shortest-path travel times `tt(a, b)` and the lengths `dist(a, b)` of those paths, for every ordered
/// pair of nodes, and the paths themselves ([`TravelTimes::path`]): the shortest-path tree of every
/// source, kept as the last link into each node, from the same Dijkstra pass.
///
/// Paths minimise time, then length (so ties resolve the same way on every run). A node that is not a
/// through node (a TNTP zone) is never passed through: it can only start or end a path.
///
/// Building costs one Dijkstra per node, `O(n · m log n)`, spread over the available cores; memory is
/// `12 n²` bytes (time, length and the tree's last link, `u32` each). The tables are static: a congested state gets a new oracle from new link times.
#[derive(Clone, Debug)]
pub struct TravelTimes {
    n: usize,
    time: Vec<u32>,
    dist: Vec<u32>,
    /// `last[a·n + b]`: the link by which the shortest path from `a` enters `b` (`NONE` for `b = a` or
    /// unreachable); a per-source tree, so walking it back from `b` always ends at `a`.
    last: Vec<u32>,
    /// `from[i]`: the start node of link `i`.
    link_from: Vec<u32>,
    triangle: bool,
}

impl TravelTimes {
    /// All-pairs tables at free-flow link times.
    pub fn free_flow(net: &RoadNetwork) -> Result<Self, Error> {
        Self::build(net, &net.free_flow_times())
    }

    /// All-pairs tables with `link_times[i]` seconds on link `i` (see [`RoadNetwork::links`]).
    ///
    /// # Errors
    /// A wrong-length or negative time vector, a network beyond [`MAX_ALL_PAIRS_NODES`], or a path whose
    /// time or length exceeds `u32::MAX`.
    pub fn build(net: &RoadNetwork, link_times: &[Seconds]) -> Result<Self, Error> {
        let n = net.node_count();
        if link_times.len() != net.link_count() {
            return Err(Error::invalid(
                "link_times",
                format!("{} link times for {} links", link_times.len(), net.link_count()),
            ));
        }
        if n > MAX_ALL_PAIRS_NODES {
            return Err(Error::invalid(
                "network",
                format!("{n} nodes: all-pairs tables are limited to {MAX_ALL_PAIRS_NODES} nodes"),
            ));
        }
        let csr = Csr::new(net, link_times)?;
        let mut time = vec![NONE; n * n];
        let mut dist = vec![NONE; n * n];
        let mut last = vec![NONE; n * n];
        let threads = std::thread::available_parallelism().map_or(1, |p| p.get()).min(n.max(1));
        let rows_per = n.div_ceil(threads.max(1)).max(1);
        let results: Vec<Result<(), Error>> = std::thread::scope(|s| {
            let chunk_len = rows_per * n.max(1);
            let handles: Vec<_> = time
                .chunks_mut(chunk_len)
                .zip(dist.chunks_mut(chunk_len))
                .zip(last.chunks_mut(chunk_len))
                .enumerate()
                .map(|(chunk, ((tchunk, dchunk), lchunk))| {
                    let csr = &csr;
                    s.spawn(move || {
                        let (mut heap, mut key) = (BinaryHeap::new(), Vec::new());
                        let rows = tchunk.chunks_mut(n).zip(dchunk.chunks_mut(n)).zip(lchunk.chunks_mut(n));
                        for (k, ((trow, drow), lrow)) in rows.enumerate() {
                            let row = Row { time: trow, dist: drow, last: lrow };
                            csr.dijkstra(chunk * rows_per + k, row, &mut heap, &mut key)?;
                        }
                        Ok(())
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().expect("Dijkstra worker panicked")).collect()
        });
        results.into_iter().collect::<Result<(), Error>>()?;
        let zones: Vec<usize> = net.nodes().filter(|(_, node)| !node.through).map(|(i, _)| i.index()).collect();
        let triangle = triangle_through(n, &time, &zones);
        let link_from = net.links().map(|(_, from, _, _)| from.0).collect();
        Ok(TravelTimes { n, time, dist, last, link_from, triangle })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.n
    }

    /// Shortest travel time from `a` to `b`; `None` when `b` cannot be reached from `a`.
    #[inline]
    pub fn tt(&self, a: NodeId, b: NodeId) -> Option<Seconds> {
        let t = self.time[a.index() * self.n + b.index()];
        (t != NONE).then_some(t as Seconds)
    }

    /// Shortest travel time, or [`UNREACHABLE`] when there is no path. For hot loops whose time-window
    /// checks reject the unreachable case by themselves.
    #[inline]
    pub fn tt_or_inf(&self, a: NodeId, b: NodeId) -> Seconds {
        let t = self.time[a.index() * self.n + b.index()];
        if t == NONE {
            UNREACHABLE
        } else {
            t as Seconds
        }
    }

    /// Length in metres of the time-shortest path from `a` to `b`; `None` when unreachable.
    #[inline]
    pub fn dist(&self, a: NodeId, b: NodeId) -> Option<Metres> {
        let d = self.dist[a.index() * self.n + b.index()];
        (d != NONE).then_some(d as Metres)
    }

    /// The links of the time-shortest path from `a` to `b`, in driving order (empty for `a = b`);
    /// `None` when `b` cannot be reached. Its times and lengths add up to [`TravelTimes::tt`] and
    /// [`TravelTimes::dist`]. `O(path length)`.
    pub fn path(&self, a: NodeId, b: NodeId) -> Option<Vec<usize>> {
        self.tt(a, b)?;
        let mut links = Vec::new();
        let mut at = b.index();
        while at != a.index() {
            let link = self.last[a.index() * self.n + at];
            debug_assert_ne!(link, NONE, "a reachable node has a last link");
            links.push(link as usize);
            at = self.link_from[link as usize] as usize;
        }
        links.reverse();
        Some(links)
    }

    /// The first link of the time-shortest path from `a` to `b`: the next hop of a vehicle at `a`
    /// heading for `b`. `None` when `a = b` or `b` cannot be reached. `O(path length)`.
    pub fn next_link(&self, a: NodeId, b: NodeId) -> Option<usize> {
        self.path(a, b)?.first().copied()
    }

    /// Whether `tt(a, c) ≤ tt(a, b) + tt(b, c)` for all nodes. Exact shortest paths satisfy it when every
    /// node is a through node; with zones (non-through nodes) it can fail, because a path may not pass
    /// through a zone that a vehicle with a stop there does visit. The build checks the zone
    /// intermediates exactly (`O(zones · n²)`). Pruning rules that rely on the inequality (early exits,
    /// look-ahead, downward closure) are only applied where this is `true`.
    pub fn triangle_inequality(&self) -> bool {
        self.triangle
    }

    /// Number of ordered pairs `(a, b)`, `a ≠ b`, with no path.
    pub fn unreachable_pairs(&self) -> usize {
        self.time.iter().filter(|&&t| t == NONE).count()
    }
}

/// Checks `tt(a, c) ≤ tt(a, b) + tt(b, c)` for every zone `b` (through intermediates satisfy it by
/// construction: the concatenated path is itself allowed). Unreachable counts as infinite.
fn triangle_through(n: usize, time: &[u32], zones: &[usize]) -> bool {
    zones.iter().all(|&b| {
        (0..n).all(|a| {
            let ab = time[a * n + b];
            ab == NONE
                || (0..n).all(|c| {
                    let bc = time[b * n + c];
                    bc == NONE || u64::from(time[a * n + c]) <= u64::from(ab) + u64::from(bc)
                })
        })
    })
}

/// One source's rows of the three tables.
struct Row<'a> {
    time: &'a mut [u32],
    dist: &'a mut [u32],
    last: &'a mut [u32],
}

/// Forward adjacency in compressed sparse rows, with the through flag per node.
struct Csr {
    start: Vec<usize>,
    head: Vec<u32>,
    /// The network's index of each CSR edge.
    id: Vec<u32>,
    time: Vec<u32>,
    len: Vec<u32>,
    through: Vec<bool>,
}

impl Csr {
    fn new(net: &RoadNetwork, link_times: &[Seconds]) -> Result<Self, Error> {
        let n = net.node_count();
        let mut edges: Vec<(u32, u32, u32, u32, u32)> = Vec::with_capacity(net.link_count());
        for (i, from, to, link) in net.links() {
            let t = link_times[i];
            let t = u32::try_from(t).map_err(|_| {
                Error::invalid(format!("link_times[{i}]"), format!("time {t} s is negative or too large"))
            })?;
            let l = u32::try_from(link.length_m).map_err(|_| {
                Error::invalid(format!("link {i}"), format!("length {} m is negative or too large", link.length_m))
            })?;
            edges.push((from.0, to.0, t, l, i as u32));
        }
        // Sorting makes the scan order, and so the tie-breaking among equal (time, length) paths,
        // independent of the order links were added.
        edges.sort_unstable();
        let mut start = vec![0usize; n + 1];
        for e in &edges {
            start[e.0 as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        Ok(Csr {
            start,
            head: edges.iter().map(|e| e.1).collect(),
            time: edges.iter().map(|e| e.2).collect(),
            len: edges.iter().map(|e| e.3).collect(),
            id: edges.iter().map(|e| e.4).collect(),
            through: net.nodes().map(|(_, node)| node.through).collect(),
        })
    }

    /// Dijkstra from `source` on `(time, length)` in lexicographic order, filling the source's row of
    /// each table.
    fn dijkstra(
        &self,
        source: usize,
        row: Row<'_>,
        heap: &mut BinaryHeap<Reverse<(u64, u32)>>,
        key: &mut Vec<u64>,
    ) -> Result<(), Error> {
        let Row { time, dist, last } = row;
        // Time and length packed into one key: time in the high 32 bits.
        key.clear();
        key.resize(time.len(), u64::MAX);
        heap.clear();
        key[source] = 0;
        heap.push(Reverse((0, source as u32)));
        while let Some(Reverse((k, u))) = heap.pop() {
            let u = u as usize;
            if k != key[u] {
                continue;
            }
            time[u] = (k >> 32) as u32;
            dist[u] = (k & 0xFFFF_FFFF) as u32;
            if u != source && !self.through[u] {
                continue;
            }
            for e in self.start[u]..self.start[u + 1] {
                let v = self.head[e] as usize;
                let t = (k >> 32) + self.time[e] as u64;
                let l = (k & 0xFFFF_FFFF) + self.len[e] as u64;
                if t >= NONE as u64 || l >= NONE as u64 {
                    if key[v] == u64::MAX {
                        return Err(Error::PathOverflow {
                            from: NodeId(source as u32),
                            to: NodeId(v as u32),
                            limit: NONE - 1,
                        });
                    }
                    continue;
                }
                let nk = (t << 32) | l;
                if nk < key[v] {
                    key[v] = nk;
                    // The best path's last link so far; final once `v` is settled.
                    last[v] = self.id[e];
                    heap.push(Reverse((nk, v as u32)));
                }
            }
        }
        Ok(())
    }
}
