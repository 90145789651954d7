//! Road networks: the graph, the travel-time oracle, generators and importers.
//!
//! A network is named by a NET spec: `downtown` (the embedded default), `grid:ROWSxCOLS`, or
//! `tntp:DIR[?time=UNIT&length=UNIT]` (a folder in TNTP format, see [`tntp`], with optional units that
//! override the folder's README), or `osmnx:FILE` (an OSMnx node-link JSON file, see [`osmnx`]). A spec is taken exactly as written: leading or trailing white space is
//! refused wherever a spec is read (instance files and `--network` alike).

mod generators;
mod graph;
mod oracle;
pub mod osmnx;
pub mod requests_csv;
pub mod tntp;

pub use generators::{downtown, grid, DOWNTOWN_HEIGHT_M, DOWNTOWN_WIDTH_M, GRID_SPACING_M, GRID_SPEED_MPS};
pub use graph::{Link, LinkClass, Node, RoadNetwork};
pub use oracle::{
    OracleKind, TravelTimes, MAX_ALL_PAIRS_NODES, MAX_TABLE_NODES, MIN_CACHED_ROWS, ROW_CACHE_BUDGET_BYTES,
    TABLE_BUDGET_BYTES, UNREACHABLE,
};

use crate::ids::NodeId;
use crate::Error;
use std::path::PathBuf;

/// Largest `grid:RxC` accepted (rows × cols). Grids beyond [`TABLE_BUDGET_BYTES`] (9,459 nodes) get the
/// on-demand oracle ([`OracleKind`]).
pub const MAX_GRID_NODES: usize = 20_000;

/// Origin–destination demand between nodes: `(origin, destination, trips)` with `trips > 0`, in the
/// source's unit (TNTP: trips in the modelled period).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OdMatrix {
    /// The non-zero cells, in a deterministic order.
    pub cells: Vec<(NodeId, NodeId, f64)>,
}

impl OdMatrix {
    /// Sum of all trips.
    pub fn total(&self) -> f64 {
        self.cells.iter().map(|c| c.2).sum()
    }
}

/// A parsed NET spec.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NetSpec {
    /// The embedded default, [`downtown`].
    Downtown,
    /// [`grid`] with rows and columns.
    Grid(usize, usize),
    /// A TNTP folder, with the units given in the spec (each overrides the README's).
    Tntp(PathBuf, tntp::UnitOverride),
    /// An OSMnx node-link JSON file ([`osmnx::load`]).
    Osmnx(PathBuf),
}

impl NetSpec {
    /// Parses `downtown`, `grid:RxC`, `osmnx:FILE` or `tntp:DIR[?time=UNIT&length=UNIT]` (time `s`, `min` or `h`;
    /// length `m`, `km`, `ft` or `mi`).
    ///
    /// # Errors
    /// White space around the spec, an unknown form, a grid size that is zero or over
    /// [`MAX_GRID_NODES`] nodes, an unknown TNTP option or unit.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = |msg: String| Error::invalid(format!("network '{}'", crate::error::clip_middle(s)), msg);
        if s.trim() != s {
            return Err(bad("leading or trailing white space (write the spec without it)".into()));
        }
        if s == "downtown" {
            return Ok(NetSpec::Downtown);
        }
        if let Some(size) = s.strip_prefix("grid:") {
            let (r, c) = size
                .split_once(['x', 'X'])
                .ok_or_else(|| bad("a grid is written grid:ROWSxCOLS, e.g. grid:10x12".into()))?;
            let parse = |t: &str, what: &str| {
                t.parse::<usize>().map_err(|_| bad(format!("{what} '{}' is not a whole number", crate::error::clip(t))))
            };
            let (r, c) = (parse(r, "rows")?, parse(c, "columns")?);
            if r == 0 || c == 0 {
                return Err(bad("rows and columns must be at least 1".into()));
            }
            if r.checked_mul(c).is_none_or(|n| n > MAX_GRID_NODES) {
                return Err(bad(format!("at most {MAX_GRID_NODES} nodes")));
            }
            return Ok(NetSpec::Grid(r, c));
        }
        if let Some(rest) = s.strip_prefix("tntp:") {
            let (dir, options) = match rest.rsplit_once('?') {
                Some((dir, options)) => (dir, Some(options)),
                None => (rest, None),
            };
            if dir.is_empty() {
                return Err(bad("tntp: needs a folder, e.g. tntp:../shared/data/tntp/SiouxFalls".into()));
            }
            let units = match options {
                Some(o) => tntp::UnitOverride::parse(o).map_err(bad)?,
                None => tntp::UnitOverride::default(),
            };
            return Ok(NetSpec::Tntp(PathBuf::from(dir), units));
        }
        if let Some(file) = s.strip_prefix("osmnx:") {
            if file.is_empty() {
                return Err(bad(
                    "osmnx: needs a file, e.g. osmnx:../shared/data/nyc-manhattan-hive/manhattan_network.json".into(),
                ));
            }
            return Ok(NetSpec::Osmnx(PathBuf::from(file)));
        }
        Err(bad("expected downtown, grid:ROWSxCOLS, tntp:DIR or osmnx:FILE".into()))
    }

    /// Builds or reads the network, with its OD demand where the source has one.
    ///
    /// # Errors
    /// TNTP or OSMnx files that are missing or malformed.
    pub fn load(&self) -> Result<LoadedNetwork, Error> {
        Ok(match self {
            NetSpec::Downtown => LoadedNetwork::plain(downtown()),
            NetSpec::Grid(r, c) => LoadedNetwork::plain(grid(*r, *c)),
            NetSpec::Tntp(dir, units) => {
                let t = tntp::load_dir_with(dir, *units)?;
                LoadedNetwork { od: t.trips, net_file: Some(t.files.net), ..LoadedNetwork::plain(t.network) }
            }
            NetSpec::Osmnx(file) => {
                let import = osmnx::load(file)?;
                LoadedNetwork { projection: Some(import.projection), ..LoadedNetwork::plain(import.network) }
            }
        })
    }
}

/// Free-flow speeds of the links with positive length and time, in km/h: `(links, median of the
/// per-link speeds, aggregate Σ length / Σ time)`; `None` when no link has both. A check of a network's
/// units: urban streets run at 20–60 km/h.
pub fn free_flow_speeds(net: &RoadNetwork) -> Option<(usize, f64, f64)> {
    let kmh = |m: i64, s: i64| m as f64 / s as f64 * 3.6;
    let timed: Vec<(i64, i64)> =
        net.links().map(|(_, _, _, l)| (l.length_m, l.free_flow_s)).filter(|&(m, s)| m > 0 && s > 0).collect();
    if timed.is_empty() {
        return None;
    }
    let mut speeds: Vec<f64> = timed.iter().map(|&(m, s)| kmh(m, s)).collect();
    speeds.sort_by(f64::total_cmp);
    let mid = speeds.len() / 2;
    let median = if speeds.len().is_multiple_of(2) { (speeds[mid - 1] + speeds[mid]) / 2.0 } else { speeds[mid] };
    let (m, s) = timed.iter().fold((0i64, 0i64), |(a, b), &(m, s)| (a + m, b + s));
    Some((timed.len(), median, kmh(m, s)))
}

/// A network with the demand that came with it.
#[derive(Clone, Debug)]
pub struct LoadedNetwork {
    /// The graph.
    pub network: RoadNetwork,
    /// OD demand (TNTP trips), if the source had any.
    pub od: Option<OdMatrix>,
    /// The TNTP net file the links came from, if any.
    pub net_file: Option<PathBuf>,
    /// How longitude and latitude map onto the nodes' planar coordinates (OSMnx networks).
    pub projection: Option<osmnx::Equirectangular>,
    /// Requests read from a CSV onto this network ([`LoadedNetwork::read_requests`]), shared so that
    /// runs on one network need not copy them.
    pub requests: Option<std::sync::Arc<requests_csv::RequestImport>>,
}

impl LoadedNetwork {
    /// `network` with no demand, files or projection.
    pub fn plain(network: RoadNetwork) -> Self {
        LoadedNetwork { network, od: None, net_file: None, projection: None, requests: None }
    }

    /// Reads a request CSV onto this network ([`requests_csv::read_onto`]) and keeps it in
    /// [`LoadedNetwork::requests`].
    ///
    /// # Errors
    /// A network without coordinates in longitude and latitude (not an OSMnx import), or an error of
    /// [`requests_csv::read_onto`].
    pub fn read_requests(&mut self, path: &std::path::Path, margin_m: f64) -> Result<(), Error> {
        let projection = self.projection.as_ref().ok_or_else(|| {
            Error::invalid(
                path.display().to_string(),
                format!("network '{}' has no longitude/latitude frame to snap requests to", self.network.name()),
            )
        })?;
        self.requests = Some(std::sync::Arc::new(requests_csv::read_onto(path, &self.network, projection, margin_m)?));
        Ok(())
    }

    /// The free-flow oracle ([`TravelTimes::free_flow`]); a path too long for its tables is named by
    /// 1-based TNTP node numbers and the net file when the network came from one.
    ///
    /// # Errors
    /// As [`TravelTimes::free_flow`].
    pub fn oracle(&self) -> Result<TravelTimes, Error> {
        self.oracle_with(OracleKind::Auto, None)
    }

    /// [`LoadedNetwork::oracle`] in the representation `kind` picks, with `progress` as for
    /// [`TravelTimes::build_with`].
    ///
    /// # Errors
    /// As [`TravelTimes::build_with`].
    pub fn oracle_with(
        &self,
        kind: OracleKind,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<TravelTimes, Error> {
        TravelTimes::build_with(&self.network, &self.network.free_flow_times(), kind, progress)
            .map_err(|e| self.name_path_overflow(e))
    }

    /// `e` unchanged, unless it is an [`Error::PathOverflow`] and the network came from a TNTP net file:
    /// then the path is named by 1-based TNTP node numbers and the file.
    pub(crate) fn name_path_overflow(&self, e: Error) -> Error {
        match (e, &self.net_file) {
            (Error::PathOverflow { from, to, limit }, Some(file)) => Error::invalid(
                file.display().to_string(),
                format!(
                    "the shortest path from TNTP node {} to TNTP node {} exceeds {limit} s or {limit} m \
                     (link times or lengths too large: check the units)",
                    from.0 + 1,
                    to.0 + 1
                ),
            ),
            (e, _) => e,
        }
    }
}
