//! The travel-time and distance oracle: shortest paths as all-pairs tables on networks that fit a
//! memory budget, and per source on demand (a bounded cache of Dijkstra rows) on larger ones.

use super::graph::RoadNetwork;
use crate::ids::NodeId;
use crate::units::{Metres, Seconds};
use crate::Error;
use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError, RwLock};

/// The value [`TravelTimes::tt_or_inf`] returns for an unreachable pair: about 36 million years, over
/// a thousand times any time an instance may hold ([`crate::units::MAX_ABS_TIME`]), so any time-window
/// check fails, yet a sum of thousands of them cannot overflow an `i64`.
pub const UNREACHABLE: Seconds = 1 << 50;

/// Largest network for which all-pairs tables are built when asked for ([`OracleKind::Table`]; three
/// `u32` tables of `n²` entries: 4.8 GB at this size). [`OracleKind::Auto`] builds tables only within
/// [`TABLE_BUDGET_BYTES`].
pub const MAX_ALL_PAIRS_NODES: usize = 20_000;

/// The memory [`OracleKind::Auto`] allows the all-pairs tables (`12 n²` bytes): 1 GiB, i.e. networks
/// of up to [`MAX_TABLE_NODES`] (9,459) nodes. Larger networks get the on-demand oracle.
pub const TABLE_BUDGET_BYTES: usize = 1 << 30;

/// The largest network [`OracleKind::Auto`] builds tables for: `12 n² ≤` [`TABLE_BUDGET_BYTES`].
pub const MAX_TABLE_NODES: usize = 9_459;
const _: () = assert!(12 * MAX_TABLE_NODES * MAX_TABLE_NODES <= TABLE_BUDGET_BYTES);
const _: () = assert!(12 * (MAX_TABLE_NODES + 1) * (MAX_TABLE_NODES + 1) > TABLE_BUDGET_BYTES);

/// The memory the on-demand oracle allows its cache of per-source rows (`12 n` bytes a row, at least
/// [`MIN_CACHED_ROWS`] rows): 512 MiB, e.g. 2,251 rows of a 141 × 141 grid.
pub const ROW_CACHE_BUDGET_BYTES: usize = 512 << 20;

/// The fewest rows the on-demand cache keeps, whatever the network's size.
pub const MIN_CACHED_ROWS: usize = 16;

const NONE: u32 = u32::MAX;

/// How a [`TravelTimes`] keeps its shortest paths. Both answer every query identically (same times,
/// lengths and paths, ties included); they differ in memory and speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OracleKind {
    /// [`OracleKind::Table`] when its `12 n²` bytes fit [`TABLE_BUDGET_BYTES`], else
    /// [`OracleKind::OnDemand`].
    #[default]
    Auto,
    /// All-pairs tables, built up front: one Dijkstra per node, `12 n²` bytes, `O(1)` queries. At most
    /// [`MAX_ALL_PAIRS_NODES`] nodes.
    Table,
    /// A source's row (times, lengths, shortest-path tree) computed by one Dijkstra the first time a
    /// query from it comes, and cached (at most [`ROW_CACHE_BUDGET_BYTES`], the least recently used
    /// rows evicted first, approximately). Building costs `O(m)`, so a rebuild under new link times is
    /// cheap.
    OnDemand,
}

impl OracleKind {
    /// The representation `self` picks for a network of `n` nodes: [`OracleKind::Table`] or
    /// [`OracleKind::OnDemand`].
    pub fn resolve(self, n: usize) -> OracleKind {
        match self {
            OracleKind::Auto if n <= MAX_TABLE_NODES => OracleKind::Table,
            OracleKind::Auto => OracleKind::OnDemand,
            kind => kind,
        }
    }
}

/// Shortest-path travel times `tt(a, b)` and the lengths `dist(a, b)` of those paths, for every ordered
/// pair of nodes, and the paths themselves ([`TravelTimes::path`]): the shortest-path tree of every
/// source, kept as the last link into each node, from the same Dijkstra pass.
///
/// Paths minimise time, then length; among equal (time, length) paths the tree keeps, for each node,
/// the link from the predecessor Dijkstra settles first (nodes are settled by (time, length), then node
/// id; links are scanned by (head, time, length, link index)), so ties resolve the same way on every
/// run and in both representations. A node that is not a through node (a TNTP zone) is never passed
/// through: it can only start or end a path.
///
/// The representation ([`OracleKind`]) is chosen at build: all-pairs tables (one Dijkstra per node,
/// `O(n · m log n)` spread over the available cores, `12 n²` bytes) within [`TABLE_BUDGET_BYTES`], else
/// rows computed on demand and cached. The answers are static either way: a congested state gets a new
/// oracle from new link times. The oracle is `Sync`: share it as `Arc<TravelTimes>`.
#[derive(Clone, Debug)]
pub struct TravelTimes {
    n: usize,
    store: Store,
    /// `from[i]`: the start node of link `i`.
    link_from: Vec<u32>,
    triangle: bool,
}

#[derive(Clone, Debug)]
enum Store {
    Table {
        time: Vec<u32>,
        dist: Vec<u32>,
        /// `last[a·n + b]`: the link by which the shortest path from `a` enters `b` (`NONE` for `b = a`
        /// or unreachable); a per-source tree, so walking it back from `b` always ends at `a`.
        last: Vec<u32>,
    },
    OnDemand(RowCache),
}

impl TravelTimes {
    /// The oracle at free-flow link times ([`OracleKind::Auto`]).
    pub fn free_flow(net: &RoadNetwork) -> Result<Self, Error> {
        Self::build(net, &net.free_flow_times())
    }

    /// The oracle with `link_times[i]` seconds on link `i` (see [`RoadNetwork::links`]), in the
    /// representation [`OracleKind::Auto`] picks.
    ///
    /// # Errors
    /// A wrong-length or negative time vector, or a path whose time or length exceeds `u32::MAX`.
    pub fn build(net: &RoadNetwork, link_times: &[Seconds]) -> Result<Self, Error> {
        Self::build_with(net, link_times, OracleKind::Auto, None)
    }

    /// The oracle in the representation `kind` resolves to for this network. `progress`, when given, is
    /// called from the worker threads with `(sources done, sources)` while all-pairs tables are built
    /// (every 64 sources and at the end); the on-demand oracle builds in `O(m)` and does not call it.
    ///
    /// # Errors
    /// As [`TravelTimes::build`]; and [`OracleKind::Table`] on a network beyond
    /// [`MAX_ALL_PAIRS_NODES`].
    pub fn build_with(
        net: &RoadNetwork,
        link_times: &[Seconds],
        kind: OracleKind,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<Self, Error> {
        let n = net.node_count();
        if link_times.len() != net.link_count() {
            return Err(Error::invalid(
                "link_times",
                format!("{} link times for {} links", link_times.len(), net.link_count()),
            ));
        }
        let kind = kind.resolve(n);
        if kind == OracleKind::Table && n > MAX_ALL_PAIRS_NODES {
            return Err(Error::invalid(
                "network",
                format!("{n} nodes: all-pairs tables are limited to {MAX_ALL_PAIRS_NODES} nodes"),
            ));
        }
        let csr = Csr::new(net, link_times)?;
        let link_from = net.links().map(|(_, from, _, _)| from.0).collect();
        let zones: Vec<usize> = net.nodes().filter(|(_, node)| !node.through).map(|(i, _)| i.index()).collect();
        if kind == OracleKind::OnDemand {
            csr.check_overflow()?;
            // The exact check over zone intermediates needs every pair: without the tables, a network
            // with zones is taken not to satisfy the inequality (the pruning rules that rely on it are
            // then left out, which is always safe).
            let triangle = zones.is_empty();
            return Ok(TravelTimes { n, store: Store::OnDemand(RowCache::new(csr)), link_from, triangle });
        }
        let (time, dist, last) = csr.all_pairs(progress)?;
        let triangle = triangle_through(n, &time, &zones);
        Ok(TravelTimes { n, store: Store::Table { time, dist, last }, link_from, triangle })
    }

    /// The oracle under new link times, in the same representation as `self` ([`TravelTimes::kind`]):
    /// the answers of [`TravelTimes::build_with`] with that kind. On demand, the rows `self` holds
    /// that the change cannot affect are kept (shared, not copied): a row stays exact when no link of
    /// its shortest-path tree changed and every changed link it could relax is still strictly worse
    /// than the node's time and length (so no time, length, tie or settling order moves). This is
    /// what makes the simulator's rebuild at every update cheap on a large network where traffic
    /// touches few links. `O(m + rows held · changed links)`.
    ///
    /// # Errors
    /// As [`TravelTimes::build_with`].
    pub fn rebuild(&self, net: &RoadNetwork, link_times: &[Seconds]) -> Result<Self, Error> {
        let new = Self::build_with(net, link_times, self.kind(), None)?;
        if let (Store::OnDemand(old), Store::OnDemand(fresh)) = (&self.store, &new.store) {
            if old.slots.len() == fresh.slots.len() && self.link_from.len() == new.link_from.len() {
                fresh.carry_over(old, &self.link_from);
            }
        }
        Ok(new)
    }

    /// The representation in use: [`OracleKind::Table`] or [`OracleKind::OnDemand`].
    pub fn kind(&self) -> OracleKind {
        match self.store {
            Store::Table { .. } => OracleKind::Table,
            Store::OnDemand(_) => OracleKind::OnDemand,
        }
    }

    /// Rows (single-source Dijkstra runs) the on-demand oracle has computed so far, evicted and
    /// recomputed ones included; `0` for tables. With the number of queries it measures the cache.
    pub fn rows_computed(&self) -> u64 {
        match &self.store {
            Store::Table { .. } => 0,
            Store::OnDemand(cache) => cache.computed.load(Ordering::Relaxed),
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.n
    }

    /// The raw time entry (`NONE` when unreachable).
    #[inline]
    fn time_raw(&self, a: NodeId, b: NodeId) -> u32 {
        match &self.store {
            Store::Table { time, .. } => time[a.index() * self.n + b.index()],
            Store::OnDemand(cache) => cache.with_row(a.index(), |row| row[b.index()]),
        }
    }

    /// Shortest travel time from `a` to `b`; `None` when `b` cannot be reached from `a`.
    #[inline]
    pub fn tt(&self, a: NodeId, b: NodeId) -> Option<Seconds> {
        let t = self.time_raw(a, b);
        (t != NONE).then_some(t as Seconds)
    }

    /// Shortest travel time, or [`UNREACHABLE`] when there is no path. For hot loops whose time-window
    /// checks reject the unreachable case by themselves.
    #[inline]
    pub fn tt_or_inf(&self, a: NodeId, b: NodeId) -> Seconds {
        let t = self.time_raw(a, b);
        if t == NONE {
            UNREACHABLE
        } else {
            t as Seconds
        }
    }

    /// Length in metres of the time-shortest path from `a` to `b`; `None` when unreachable.
    #[inline]
    pub fn dist(&self, a: NodeId, b: NodeId) -> Option<Metres> {
        let d = match &self.store {
            Store::Table { dist, .. } => dist[a.index() * self.n + b.index()],
            Store::OnDemand(cache) => cache.with_row(a.index(), |row| row[self.n + b.index()]),
        };
        (d != NONE).then_some(d as Metres)
    }

    /// The links of the time-shortest path from `a` to `b`, in driving order (empty for `a = b`);
    /// `None` when `b` cannot be reached. Its times and lengths add up to [`TravelTimes::tt`] and
    /// [`TravelTimes::dist`]. `O(path length)` (plus one Dijkstra on a cache miss of the on-demand
    /// oracle).
    pub fn path(&self, a: NodeId, b: NodeId) -> Option<Vec<usize>> {
        let n = self.n;
        match &self.store {
            Store::Table { time, last, .. } => {
                let row = a.index() * n;
                self.walk(a, b, &time[row..row + n], &last[row..row + n])
            }
            Store::OnDemand(cache) => cache.with_row(a.index(), |row| self.walk(a, b, &row[..n], &row[2 * n..])),
        }
    }

    /// Walks source `a`'s tree (`time` and `last`, its rows) back from `b`.
    fn walk(&self, a: NodeId, b: NodeId, time: &[u32], last: &[u32]) -> Option<Vec<usize>> {
        if time[b.index()] == NONE {
            return None;
        }
        let mut links = Vec::new();
        let mut at = b.index();
        while at != a.index() {
            let link = last[at];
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
    /// through a zone that a vehicle with a stop there does visit. The table build checks the zone
    /// intermediates exactly (`O(zones · n²)`); the on-demand oracle cannot, and reports `false` for a
    /// network with zones. Pruning rules that rely on the inequality (early exits, look-ahead, downward
    /// closure) are only applied where this is `true`.
    pub fn triangle_inequality(&self) -> bool {
        self.triangle
    }

    /// Number of ordered pairs `(a, b)`, `a ≠ b`, with no path. From the tables, `O(n²)`; on demand,
    /// `O(n + m)` when the through nodes are strongly connected and every zone has a link to and from
    /// them (then `0`), else one search per source (`O(n · m)`; `progress` is called with
    /// `(sources done, sources)` as for [`TravelTimes::build_with`]).
    pub fn unreachable_pairs_with(&self, progress: Option<&(dyn Fn(usize, usize) + Sync)>) -> usize {
        match &self.store {
            Store::Table { time, .. } => time.iter().filter(|&&t| t == NONE).count(),
            Store::OnDemand(cache) => cache.csr.unreachable_pairs(progress),
        }
    }

    /// [`TravelTimes::unreachable_pairs_with`] without progress.
    pub fn unreachable_pairs(&self) -> usize {
        self.unreachable_pairs_with(None)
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

/// The rows of the on-demand oracle: slot `a` holds source `a`'s times, lengths and tree (`3 n`
/// entries, in that order) once computed. Reads share a slot's lock; a miss computes the row without
/// any lock, then stores it. When more than `capacity` rows are held, a clock sweep (second chance
/// for rows read since the last sweep) evicts rows until the count is back at `capacity`.
struct RowCache {
    csr: Csr,
    slots: Vec<RwLock<Option<Arc<[u32]>>>>,
    used: Vec<AtomicBool>,
    held: AtomicUsize,
    capacity: usize,
    hand: Mutex<usize>,
    computed: AtomicU64,
}

impl RowCache {
    fn new(csr: Csr) -> Self {
        let n = csr.through.len();
        let capacity = (ROW_CACHE_BUDGET_BYTES / (12 * n.max(1))).max(MIN_CACHED_ROWS);
        RowCache {
            csr,
            slots: (0..n).map(|_| RwLock::new(None)).collect(),
            used: (0..n).map(|_| AtomicBool::new(false)).collect(),
            held: AtomicUsize::new(0),
            capacity,
            hand: Mutex::new(0),
            computed: AtomicU64::new(0),
        }
    }

    /// `f` of source `a`'s row, computing and caching the row on a miss.
    #[inline]
    fn with_row<R>(&self, a: usize, f: impl FnOnce(&[u32]) -> R) -> R {
        {
            let slot = self.slots[a].read().unwrap_or_else(PoisonError::into_inner);
            if let Some(row) = slot.as_deref() {
                if !self.used[a].load(Ordering::Relaxed) {
                    self.used[a].store(true, Ordering::Relaxed);
                }
                return f(row);
            }
        }
        let row = self.csr.row(a);
        self.computed.fetch_add(1, Ordering::Relaxed);
        let out = f(&row);
        self.insert(a, row);
        out
    }

    fn insert(&self, a: usize, row: Arc<[u32]>) {
        {
            let mut slot = self.slots[a].write().unwrap_or_else(PoisonError::into_inner);
            if slot.is_some() {
                return; // another thread computed it meanwhile (the same row)
            }
            *slot = Some(row);
        }
        self.used[a].store(true, Ordering::Relaxed);
        if self.held.fetch_add(1, Ordering::AcqRel) + 1 > self.capacity {
            self.evict();
        }
    }

    /// The clock sweep. No slot lock is held while waiting for the hand, so it cannot deadlock with
    /// readers or inserters.
    fn evict(&self) {
        let mut hand = self.hand.lock().unwrap_or_else(PoisonError::into_inner);
        let n = self.slots.len();
        while self.held.load(Ordering::Acquire) > self.capacity {
            let i = *hand;
            *hand = (i + 1) % n;
            if self.used[i].swap(false, Ordering::Relaxed) {
                continue;
            }
            let taken = self.slots[i].write().unwrap_or_else(PoisonError::into_inner).take();
            if taken.is_some() {
                self.held.fetch_sub(1, Ordering::AcqRel);
            }
        }
    }
}

impl RowCache {
    /// Takes over the rows of `old` (the same network under other link times) that stay exact here
    /// (see [`TravelTimes::rebuild`]). `link_from[i]`: the start node of link `i`.
    fn carry_over(&self, old: &RowCache, link_from: &[u32]) {
        let n = self.slots.len();
        let times = |csr: &Csr| {
            let mut t = vec![(0u32, 0u32, 0u32); csr.id.len()];
            for e in 0..csr.id.len() {
                t[csr.id[e] as usize] = (csr.time[e], csr.len[e], csr.head[e]);
            }
            t
        };
        let (before, after) = (times(&old.csr), times(&self.csr));
        // Changed links: (link, from, to, new time, length).
        let changed: Vec<(u32, usize, usize, (u64, u64))> = (0..before.len())
            .filter(|&i| before[i].0 != after[i].0)
            .map(|i| {
                let (t, l, to) = after[i];
                (i as u32, link_from[i] as usize, to as usize, (u64::from(t), u64::from(l)))
            })
            .collect();
        let key = |row: &[u32], v: usize| (u64::from(row[v]), u64::from(row[n + v]));
        let mut carried = 0;
        for a in 0..n {
            let Some(row) = old.slots[a].read().unwrap_or_else(PoisonError::into_inner).clone() else { continue };
            let exact = changed.iter().all(|&(link, u, v, w)| {
                if row[u] == NONE || (u != a && !self.csr.through[u]) {
                    return true; // never relaxed from this source
                }
                let ((tu, lu), (te, le)) = (key(&row, u), w);
                row[v] != NONE && row[2 * n + v] != link && (tu + te, lu + le) > key(&row, v)
            });
            if exact && carried < self.capacity {
                *self.slots[a].write().unwrap_or_else(PoisonError::into_inner) = Some(row);
                carried += 1;
            }
        }
        self.held.store(carried, Ordering::Release);
    }
}

impl Clone for RowCache {
    /// The same network and link times, with an empty cache.
    fn clone(&self) -> Self {
        RowCache::new(self.csr.clone())
    }
}

impl std::fmt::Debug for RowCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RowCache")
            .field("nodes", &self.slots.len())
            .field("held", &self.held.load(Ordering::Relaxed))
            .field("capacity", &self.capacity)
            .field("computed", &self.computed.load(Ordering::Relaxed))
            .finish()
    }
}

/// A thread's Dijkstra heap and key array, reused across the rows it computes.
type Scratch = (BinaryHeap<Reverse<(u64, u32)>>, Vec<u64>);

thread_local! {
    static SCRATCH: RefCell<Scratch> = const { RefCell::new((BinaryHeap::new(), Vec::new())) };
}

/// One source's rows of the three tables.
struct Row<'a> {
    time: &'a mut [u32],
    dist: &'a mut [u32],
    last: &'a mut [u32],
}

/// Forward adjacency in compressed sparse rows, with the through flag per node.
#[derive(Clone, Debug)]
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

    fn node_count(&self) -> usize {
        self.through.len()
    }

    /// The three all-pairs tables (time, length, last link), one Dijkstra per source spread over the
    /// available cores, sources in consecutive chunks. The error is the lowest failing source's.
    #[allow(clippy::type_complexity)]
    fn all_pairs(
        &self,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<(Vec<u32>, Vec<u32>, Vec<u32>), Error> {
        let n = self.node_count();
        let mut time = vec![NONE; n * n];
        let mut dist = vec![NONE; n * n];
        let mut last = vec![NONE; n * n];
        let threads = std::thread::available_parallelism().map_or(1, |p| p.get()).min(n.max(1));
        let rows_per = n.div_ceil(threads.max(1)).max(1);
        let done = AtomicUsize::new(0);
        let results: Vec<Result<(), Error>> = std::thread::scope(|s| {
            let chunk_len = rows_per * n.max(1);
            let handles: Vec<_> = time
                .chunks_mut(chunk_len)
                .zip(dist.chunks_mut(chunk_len))
                .zip(last.chunks_mut(chunk_len))
                .enumerate()
                .map(|(chunk, ((tchunk, dchunk), lchunk))| {
                    let done = &done;
                    s.spawn(move || {
                        let (mut heap, mut key) = (BinaryHeap::new(), Vec::new());
                        let rows = tchunk.chunks_mut(n).zip(dchunk.chunks_mut(n)).zip(lchunk.chunks_mut(n));
                        for (k, ((trow, drow), lrow)) in rows.enumerate() {
                            let row = Row { time: trow, dist: drow, last: lrow };
                            self.dijkstra(chunk * rows_per + k, row, &mut heap, &mut key, true)?;
                            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                            if let Some(p) = progress.filter(|_| d.is_multiple_of(64) || d == n) {
                                p(d, n);
                            }
                        }
                        Ok(())
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().expect("Dijkstra worker panicked")).collect()
        });
        results.into_iter().collect::<Result<(), Error>>()?;
        Ok((time, dist, last))
    }

    /// Source `source`'s row for the on-demand cache: times, lengths and last links, `n` each.
    /// Overflow was ruled out at build ([`Csr::check_overflow`]).
    fn row(&self, source: usize) -> Arc<[u32]> {
        let n = self.node_count();
        let mut row = vec![NONE; 3 * n].into_boxed_slice();
        let (time, rest) = row.split_at_mut(n);
        let (dist, last) = rest.split_at_mut(n);
        SCRATCH.with(|scratch| {
            let (heap, key) = &mut *scratch.borrow_mut();
            // Not strict: the build's overflow check passed, so no sum overflows here.
            let _ = self.dijkstra(source, Row { time, dist, last }, heap, key, false);
        });
        row.into()
    }

    /// The error [`Csr::all_pairs`] would return for a path time or length beyond `u32::MAX`, without
    /// the tables: none when the `n` largest link times (and lengths) sum below it (a relaxed path has
    /// at most `n` links), else one Dijkstra per source until the lowest failing one.
    fn check_overflow(&self) -> Result<(), Error> {
        let n = self.node_count();
        let bound = |values: &[u32]| {
            let mut v = values.to_vec();
            v.sort_unstable_by(|a, b| b.cmp(a));
            v.iter().take(n).map(|&x| u64::from(x)).sum::<u64>()
        };
        if bound(&self.time) < u64::from(NONE) && bound(&self.len) < u64::from(NONE) {
            return Ok(());
        }
        let (mut heap, mut key) = (BinaryHeap::new(), Vec::new());
        let (mut time, mut dist, mut last) = (vec![NONE; n], vec![NONE; n], vec![NONE; n]);
        for source in 0..n {
            time.fill(NONE);
            let row = Row { time: &mut time, dist: &mut dist, last: &mut last };
            self.dijkstra(source, row, &mut heap, &mut key, true)?;
        }
        Ok(())
    }

    /// Ordered pairs with no path (zones not passed through). `0` without searching when the through
    /// nodes are strongly connected and every zone has a link to and from one; else one breadth-first
    /// search per source.
    fn unreachable_pairs(&self, progress: Option<&(dyn Fn(usize, usize) + Sync)>) -> usize {
        let n = self.node_count();
        if n == 0 {
            return 0;
        }
        if self.through_strongly_connected() {
            return 0;
        }
        let done = AtomicUsize::new(0);
        let threads = std::thread::available_parallelism().map_or(1, |p| p.get()).min(n);
        let per = n.div_ceil(threads);
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let done = &done;
                    s.spawn(move || {
                        let (mut seen, mut queue) = (vec![false; n], Vec::new());
                        let mut missing = 0;
                        for source in t * per..((t + 1) * per).min(n) {
                            seen.fill(false);
                            seen[source] = true;
                            queue.clear();
                            queue.push(source);
                            let mut reached = 1;
                            while let Some(u) = queue.pop() {
                                if u != source && !self.through[u] {
                                    continue;
                                }
                                for e in self.start[u]..self.start[u + 1] {
                                    let v = self.head[e] as usize;
                                    if !seen[v] {
                                        seen[v] = true;
                                        reached += 1;
                                        queue.push(v);
                                    }
                                }
                            }
                            missing += n - reached;
                            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                            if let Some(p) = progress.filter(|_| d.is_multiple_of(64) || d == n) {
                                p(d, n);
                            }
                        }
                        missing
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().expect("search worker panicked")).sum()
        })
    }

    /// Whether every node reaches every other: the links between through nodes make them one strongly
    /// connected set (checked by a search forward and one backward from a through node), and every zone
    /// has a link to and a link from a through node.
    fn through_strongly_connected(&self) -> bool {
        let n = self.node_count();
        let Some(root) = (0..n).find(|&i| self.through[i]) else { return n <= 1 };
        let mut reverse: Vec<Vec<u32>> = vec![Vec::new(); n];
        for u in 0..n {
            for e in self.start[u]..self.start[u + 1] {
                reverse[self.head[e] as usize].push(u as u32);
            }
        }
        let through_reach = |next: &dyn Fn(usize) -> Vec<usize>| {
            let mut seen = vec![false; n];
            seen[root] = true;
            let mut stack = vec![root];
            let mut count = 1;
            while let Some(u) = stack.pop() {
                for v in next(u) {
                    if self.through[v] && !seen[v] {
                        seen[v] = true;
                        count += 1;
                        stack.push(v);
                    }
                }
            }
            count
        };
        let forward = |u: usize| (self.start[u]..self.start[u + 1]).map(|e| self.head[e] as usize).collect();
        let backward = |u: usize| reverse[u].iter().map(|&v| v as usize).collect();
        let through = self.through.iter().filter(|&&t| t).count();
        if through_reach(&forward) != through || through_reach(&backward) != through {
            return false;
        }
        (0..n).filter(|&z| !self.through[z]).all(|z| {
            (self.start[z]..self.start[z + 1]).any(|e| self.through[self.head[e] as usize])
                && reverse[z].iter().any(|&u| self.through[u as usize])
        })
    }

    /// Dijkstra from `source` on `(time, length)` in lexicographic order, filling the source's row of
    /// each table (`time` must come in as all `NONE`). `strict`: a sum beyond `u32::MAX` is an error
    /// (else the link is skipped).
    fn dijkstra(
        &self,
        source: usize,
        row: Row<'_>,
        heap: &mut BinaryHeap<Reverse<(u64, u32)>>,
        key: &mut Vec<u64>,
        strict: bool,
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
                    if strict && key[v] == u64::MAX {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::grid;

    /// A cache of 3 rows on a 36-node grid, read by 4 threads in different orders: every answer is the
    /// table's, rows are evicted and recomputed, and the cache ends within its capacity.
    #[test]
    fn a_small_cache_under_concurrent_reads_answers_as_the_tables() {
        let net = grid(6, 6);
        let times: Vec<Seconds> = (0..net.link_count()).map(|i| (i * 7 % 5) as Seconds).collect();
        let table = TravelTimes::build_with(&net, &times, OracleKind::Table, None).unwrap();
        let mut lazy = TravelTimes::build_with(&net, &times, OracleKind::OnDemand, None).unwrap();
        let Store::OnDemand(cache) = &mut lazy.store else { panic!("on demand") };
        cache.capacity = 3;
        let n = net.node_count() as u32;
        std::thread::scope(|s| {
            for t in 0..4u32 {
                let (table, lazy) = (&table, &lazy);
                s.spawn(move || {
                    for k in 0..n * n {
                        let (a, b) = (NodeId((k * (2 * t + 1) + t) % n), NodeId(k / n));
                        assert_eq!(table.tt(a, b), lazy.tt(a, b));
                        assert_eq!(table.path(a, b), lazy.path(a, b));
                    }
                });
            }
        });
        let Store::OnDemand(cache) = &lazy.store else { panic!("on demand") };
        assert!(cache.held.load(Ordering::Relaxed) <= 3);
        assert!(lazy.rows_computed() > u64::from(n), "rows were evicted and recomputed");
    }

    #[test]
    fn on_demand_reports_the_tables_overflow_error() {
        let mut net = grid(1, 3);
        let big = Seconds::from(u32::MAX / 2 + 1);
        let times = vec![big; net.link_count()];
        let table = TravelTimes::build_with(&net, &times, OracleKind::Table, None).unwrap_err();
        let lazy = TravelTimes::build_with(&net, &times, OracleKind::OnDemand, None).unwrap_err();
        assert_eq!(table.to_string(), lazy.to_string());
        net = grid(1, 2);
        let times = vec![big; net.link_count()];
        assert!(TravelTimes::build_with(&net, &times, OracleKind::OnDemand, None).is_ok(), "one link fits");
    }
}
