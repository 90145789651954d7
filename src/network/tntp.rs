//! TNTP importer (placeholder, being written).
use super::{OdMatrix, RoadNetwork};
use crate::Error;
use std::path::Path;

/// A TNTP network.
pub struct TntpNetwork {
    /// The graph.
    pub network: RoadNetwork,
    /// The trips.
    pub trips: Option<OdMatrix>,
}

/// Loads a TNTP folder.
pub fn load_dir(dir: &Path) -> Result<TntpNetwork, Error> {
    Err(Error::invalid(dir.display().to_string(), "TNTP import not yet available"))
}
