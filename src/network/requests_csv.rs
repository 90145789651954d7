//! Reader of trip-request CSV files in longitude/latitude, snapped to the nodes of an imported
//! [`OsmnxImport`] network.
//!
//! # Format
//! A header row naming (in any order, other columns ignored) `request_id` (whole number, unique),
//! `o_lat`, `o_lon`, `d_lat`, `d_lon` (degrees), `departure_time` (`YYYY-MM-DD HH:MM:SS`) and
//! `passengers` (at least 1).
//!
//! # Treatment of each problem
//! - **Malformed row** (a missing or unparsable field, a coordinate out of range, 0 passengers, a
//!   duplicate id): refused, an [`Error::Parse`] with `file:line` and the column name.
//! - **Outside the network**: an origin or destination farther than the margin (e.g.
//!   [`DEFAULT_SNAP_MARGIN_M`]) from its nearest kept node: dropped, counted in
//!   [`RequestImport::outside`].
//! - **Same node**: origin and destination snap to one node: dropped, counted in
//!   [`RequestImport::same_node`].
//! - **Out of order**: a row departing earlier than the row before it is kept; the requests are sorted
//!   stably by time (rows of equal time keep their file order) and such rows are counted in
//!   [`RequestImport::out_of_order`] (over the rows kept).
//!
//! Times are seconds after midnight of the earliest departure's day.

use super::osmnx::{Equirectangular, OsmnxImport};
use super::RoadNetwork;
use crate::ids::NodeId;
use crate::Error;
use rstar::primitives::GeomWithData;
use rstar::RTree;
use std::path::Path;

/// Default largest distance from a request's point to its node, metres.
pub const DEFAULT_SNAP_MARGIN_M: f64 = 500.0;

/// A spatial index of the kept nodes of an import (an R*-tree over their planar coordinates).
pub struct NodeLocator {
    tree: RTree<GeomWithData<[f64; 2], u32>>,
}

impl NodeLocator {
    /// Indexes the nodes of `import.network`; `O(n log n)`.
    pub fn new(import: &OsmnxImport) -> Self {
        Self::of(&import.network)
    }

    /// Indexes the nodes of `network` by their planar coordinates; `O(n log n)`.
    pub fn of(network: &RoadNetwork) -> Self {
        let points = network.nodes().map(|(id, n)| GeomWithData::new([n.x, n.y], id.0)).collect();
        NodeLocator { tree: RTree::bulk_load(points) }
    }

    /// The node nearest to planar `(x, y)` and its distance in metres; `None` for an empty network.
    /// Among equally near nodes any one may be returned. `O(log n)` expected.
    pub fn nearest(&self, x: f64, y: f64) -> Option<(NodeId, f64)> {
        self.tree.nearest_neighbor(&[x, y]).map(|p| {
            let [px, py] = *p.geom();
            (NodeId(p.data), (px - x).hypot(py - y))
        })
    }
}

/// A trip request read from the CSV.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvRequest {
    /// `request_id`.
    pub id: u64,
    /// Departure, seconds after midnight of the earliest departure's day.
    pub time_s: i64,
    /// Nearest kept node to the origin.
    pub origin: NodeId,
    /// Nearest kept node to the destination.
    pub destination: NodeId,
    /// `passengers`.
    pub pax: u32,
}

/// The requests kept, sorted by time, with the counts of what was dropped or reordered.
#[derive(Clone, Debug, Default)]
pub struct RequestImport {
    /// The requests kept, sorted stably by `time_s`.
    pub requests: Vec<CsvRequest>,
    /// Data rows in the file.
    pub rows: usize,
    /// Rows dropped: origin or destination farther than the margin from any node.
    pub outside: usize,
    /// Rows dropped: origin and destination on one node.
    pub same_node: usize,
    /// Kept rows departing earlier than the kept row before them in the file.
    pub out_of_order: usize,
}

const COLUMNS: [&str; 7] = ["request_id", "o_lat", "o_lon", "d_lat", "d_lon", "departure_time", "passengers"];

/// Reads a request CSV (see the [module docs](self)), snapping to the nodes of `import` within
/// `margin_m` metres. `O(r log n)` for `r` rows.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Parse`] with the line and column for a malformed
/// row or a header without one of the columns.
pub fn read(path: &Path, import: &OsmnxImport, margin_m: f64) -> Result<RequestImport, Error> {
    read_onto(path, &import.network, &import.projection, margin_m)
}

/// As [`read`], onto `network` whose planar coordinates come from `projection`.
///
/// # Errors
/// As [`read`].
pub fn read_onto(
    path: &Path,
    network: &RoadNetwork,
    projection: &Equirectangular,
    margin_m: f64,
) -> Result<RequestImport, Error> {
    let io = |source| Error::Io { path: path.into(), source };
    let perr = |line: u64, msg: String| Error::Parse { path: path.into(), line: line as usize, msg };
    let mut rd = csv::ReaderBuilder::new().from_path(path).map_err(|e| match e.into_kind() {
        csv::ErrorKind::Io(e) => io(e),
        k => perr(1, format!("{k:?}")),
    })?;
    let header = rd.headers().map_err(|e| perr(1, e.to_string()))?.clone();
    let mut col = [0usize; 7];
    for (k, name) in COLUMNS.iter().enumerate() {
        col[k] = header
            .iter()
            .position(|h| h == *name)
            .ok_or_else(|| perr(1, format!("no column {name} (the header needs {})", COLUMNS.join(","))))?;
    }
    let locator = NodeLocator::of(network);
    let mut out = RequestImport::default();
    let mut seen = rustc_hash::FxHashSet::default();
    let mut kept: Vec<(CsvRequest, i64)> = Vec::new(); // request, absolute seconds since 1970
    for record in rd.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            perr(line, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| p.line());
        out.rows += 1;
        let field = |k: usize| record.get(col[k]).unwrap_or("");
        let bad = |k: usize, what: &str| {
            perr(line, format!("column {}: '{}' is not {what}", COLUMNS[k], crate::error::clip(field(k))))
        };
        let id: u64 = field(0).parse().map_err(|_| bad(0, "a whole number"))?;
        let coord = |k: usize, limit: f64| match field(k).parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= limit => Ok(v),
            _ => Err(bad(k, if limit < 100.0 { "a latitude" } else { "a longitude" })),
        };
        let (olat, olon, dlat, dlon) = (coord(1, 90.0)?, coord(2, 180.0)?, coord(3, 90.0)?, coord(4, 180.0)?);
        let t = parse_datetime(field(5)).ok_or_else(|| bad(5, "a time YYYY-MM-DD HH:MM:SS"))?;
        let pax: u32 =
            field(6).parse().ok().filter(|&p| p >= 1).ok_or_else(|| bad(6, "a passenger count of at least 1"))?;
        if !seen.insert(id) {
            return Err(perr(line, format!("column request_id: {id} appears twice")));
        }
        let snap = |lon: f64, lat: f64| {
            let (x, y) = projection.project(lon, lat);
            locator.nearest(x, y).filter(|&(_, d)| d <= margin_m).map(|(n, _)| n)
        };
        let (Some(origin), Some(destination)) = (snap(olon, olat), snap(dlon, dlat)) else {
            out.outside += 1;
            continue;
        };
        if origin == destination {
            out.same_node += 1;
            continue;
        }
        if kept.last().is_some_and(|(_, prev)| t < *prev) {
            out.out_of_order += 1;
        }
        kept.push((CsvRequest { id, time_s: 0, origin, destination, pax }, t));
    }
    let day0 = kept.iter().map(|k| k.1).min().map_or(0, |t| t.div_euclid(86_400) * 86_400);
    out.requests = kept.into_iter().map(|(r, t)| CsvRequest { time_s: t - day0, ..r }).collect();
    out.requests.sort_by_key(|r| r.time_s); // stable
    Ok(out)
}

/// Seconds since 1970-01-01 00:00:00 of `YYYY-MM-DD HH:MM:SS` (proleptic Gregorian, no time zone).
fn parse_datetime(s: &str) -> Option<i64> {
    let (date, time) = s.split_once(' ')?;
    let num = |t: &str, len: usize| {
        (t.len() == len && t.bytes().all(|b| b.is_ascii_digit())).then(|| t.parse::<i64>().ok()).flatten()
    };
    let d: Vec<&str> = date.split('-').collect();
    let h: Vec<&str> = time.split(':').collect();
    if d.len() != 3 || h.len() != 3 {
        return None;
    }
    let (y, m, day) = (num(d[0], 4)?, num(d[1], 2)?, num(d[2], 2)?);
    let (hh, mm, ss) = (num(h[0], 2)?, num(h[1], 2)?, num(h[2], 2)?);
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let month_days = [31, if leap { 29 } else { 28 }, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&m) || day < 1 || day > month_days[(m - 1) as usize] || hh > 23 || mm > 59 || ss > 59 {
        return None;
    }
    // Days from civil (H. Hinnant's algorithm).
    let (y2, m2) = if m <= 2 { (y - 1, m + 9) } else { (y, m - 3) };
    let era = y2.div_euclid(400);
    let yoe = y2 - era * 400;
    let doy = (153 * m2 + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    Some(days * 86_400 + hh * 3600 + mm * 60 + ss)
}

#[cfg(test)]
mod tests {
    use super::parse_datetime;

    #[test]
    fn datetimes() {
        assert_eq!(parse_datetime("1970-01-01 00:00:00"), Some(0));
        // 2014-12-21 is day 16425 after 1970-01-01.
        assert_eq!(parse_datetime("2014-12-21 01:02:03"), Some(16_425 * 86_400 + 3723));
        assert_eq!(parse_datetime("2014-02-29 00:00:00"), None);
        assert_eq!(parse_datetime("2014-12-21T00:00:00"), None);
    }
}
