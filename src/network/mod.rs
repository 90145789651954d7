//! Road networks: the graph, the travel-time oracle, generators and importers.
//!
//! A network is named by a NET spec (SPEC §8): `downtown` (the embedded default), `grid:ROWSxCOLS`, or
//! `tntp:DIR` (a folder in TNTP format, see [`tntp`]).

mod generators;
mod graph;
mod oracle;
pub mod tntp;

pub use generators::{downtown, grid, DOWNTOWN_HEIGHT_M, DOWNTOWN_WIDTH_M, GRID_SPACING_M, GRID_SPEED_MPS};
pub use graph::{Link, LinkClass, Node, RoadNetwork};
pub use oracle::{TravelTimes, MAX_ALL_PAIRS_NODES, UNREACHABLE};

use crate::ids::NodeId;
use crate::Error;
use std::path::PathBuf;

/// Largest `grid:RxC` accepted (rows × cols), to keep the all-pairs tables in memory.
pub const MAX_GRID_NODES: usize = MAX_ALL_PAIRS_NODES;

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
    /// A TNTP folder.
    Tntp(PathBuf),
}

impl NetSpec {
    /// Parses `downtown`, `grid:RxC` or `tntp:DIR`.
    ///
    /// # Errors
    /// An unknown form or a grid size that is zero or over [`MAX_GRID_NODES`] nodes.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = |msg: String| Error::invalid(format!("network '{s}'"), msg);
        if s == "downtown" {
            return Ok(NetSpec::Downtown);
        }
        if let Some(size) = s.strip_prefix("grid:") {
            let (r, c) = size
                .split_once(['x', 'X'])
                .ok_or_else(|| bad("a grid is written grid:ROWSxCOLS, e.g. grid:10x12".into()))?;
            let parse = |t: &str, what: &str| {
                t.trim().parse::<usize>().map_err(|_| bad(format!("{what} '{t}' is not a whole number")))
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
        if let Some(dir) = s.strip_prefix("tntp:") {
            if dir.is_empty() {
                return Err(bad("tntp: needs a folder, e.g. tntp:../shared/data/tntp/SiouxFalls".into()));
            }
            return Ok(NetSpec::Tntp(PathBuf::from(dir)));
        }
        Err(bad("expected downtown, grid:ROWSxCOLS or tntp:DIR".into()))
    }

    /// Builds or reads the network, with its OD demand where the source has one.
    ///
    /// # Errors
    /// TNTP files that are missing or malformed.
    pub fn load(&self) -> Result<LoadedNetwork, Error> {
        Ok(match self {
            NetSpec::Downtown => LoadedNetwork { network: downtown(), od: None },
            NetSpec::Grid(r, c) => LoadedNetwork { network: grid(*r, *c), od: None },
            NetSpec::Tntp(dir) => {
                let t = tntp::load_dir(dir)?;
                LoadedNetwork { network: t.network, od: t.trips }
            }
        })
    }
}

/// A network with the demand that came with it.
#[derive(Clone, Debug)]
pub struct LoadedNetwork {
    /// The graph.
    pub network: RoadNetwork,
    /// OD demand (TNTP trips), if the source had any.
    pub od: Option<OdMatrix>,
}
