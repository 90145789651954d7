//! Importer for OSMnx node-link JSON (`networkx.node_link_data` of an OSMnx graph, as written by OSMnx
//! 1.x): a street network in longitude/latitude (`graph.crs` = `epsg:4326`).
//!
//! # Fields read
//! - `nodes[i].id` (OSM node id, a whole number), `nodes[i].x` (longitude), `nodes[i].y` (latitude);
//! - `links[j].source`, `links[j].target` (node ids), `links[j].length` (metres),
//!   `links[j].travel_time` (seconds), `links[j].speed_kmph` (optional; without it the speed is
//!   `length / travel_time`). Every other field is ignored.
//!
//! # Rules
//! - **Rounding**: lengths to the nearest metre; travel times to the nearest second but at least 1 s (a
//!   `travel_time` of 0, or under 0.5 s, becomes 1 s: the oracle needs positive link times to keep
//!   shortest paths loop-free and ties meaningful).
//! - **Capacity** (OSMnx has none): 1,800 veh/h for a speed of at least 50 km/h (one lane of an arterial,
//!   the lane rule), else 900 veh/h; BPR `b = 0.15`, `p = 4`. Class [`LinkClass::Arterial`] at ≥ 50 km/h,
//!   else [`LinkClass::Local`].
//! - **Parallel links** (multigraph keys, same source and target): the fastest is kept (least rounded
//!   time, then least unrounded time, then shortest, then first in the file).
//! - **Strong connectivity**: only the largest strongly connected component is kept (ties: the one
//!   holding the earliest node of the file); the nodes and links dropped are counted in [`OsmnxImport`].
//! - **Coordinates**: [`Node::x`]/[`Node::y`] are planar metres of an equirectangular projection around
//!   the mean longitude and latitude of all the file's nodes ([`Equirectangular`]), so distances and
//!   [`RoadNetwork::bounds`] are in metres (error under 0.1 % over a city). The longitude and latitude
//!   of each kept node stay in [`OsmnxImport::lon_lat`].
//!
//! # Errors
//! An [`Error::Io`] if the file cannot be read; an [`Error::Document`] naming the file and the field
//! (`links[17].length: -3 is not a length`) for malformed JSON, a missing or ill-typed field, a
//! non-finite or negative value, a link length or time above [`MAX_LINK_MEASURE`] (metres, seconds), a
//! coordinate out of range, a duplicate node id, a link to an unknown
//! node, a `graph.crs` other than `epsg:4326`, or a file without links.

use super::graph::{Link, LinkClass, Node, RoadNetwork};
use super::tntp::MAX_LINK_MEASURE;
use crate::ids::NodeId;
use crate::{short_number, Error};
use petgraph::graph::{DiGraph, NodeIndex};
use rustc_hash::FxHashMap;
use serde_json::Value;
use std::path::Path;

/// Capacity of a link at or above [`ARTERIAL_KMPH`], veh/h.
pub const ARTERIAL_CAPACITY_VPH: f64 = 1800.0;
/// Capacity of a slower link, veh/h.
pub const LOCAL_CAPACITY_VPH: f64 = 900.0;
/// Speed from which a link counts as an arterial, km/h.
pub const ARTERIAL_KMPH: f64 = 50.0;
/// Mean Earth radius (IUGG), metres.
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// An equirectangular projection around `(lon0, lat0)`: `x = R·Δlon·cos(lat0)`, `y = R·Δlat` (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equirectangular {
    /// Longitude of the origin, degrees.
    pub lon0: f64,
    /// Latitude of the origin (and of true scale), degrees.
    pub lat0: f64,
}

impl Equirectangular {
    /// Planar `(x, y)` in metres of a longitude and latitude in degrees.
    pub fn project(&self, lon: f64, lat: f64) -> (f64, f64) {
        let x = EARTH_RADIUS_M * (lon - self.lon0).to_radians() * self.lat0.to_radians().cos();
        let y = EARTH_RADIUS_M * (lat - self.lat0).to_radians();
        (x, y)
    }
}

/// An imported OSMnx network with what the import dropped.
#[derive(Clone, Debug)]
pub struct OsmnxImport {
    /// The largest strongly connected component, nodes in file order, coordinates in planar metres.
    pub network: RoadNetwork,
    /// OSM id of each kept node, indexed by [`NodeId`].
    pub osm_ids: Vec<u64>,
    /// `(longitude, latitude)` of each kept node, indexed by [`NodeId`].
    pub lon_lat: Vec<(f64, f64)>,
    /// The projection used for the planar coordinates.
    pub projection: Equirectangular,
    /// Nodes in the file.
    pub file_nodes: usize,
    /// Links in the file.
    pub file_links: usize,
    /// Links dropped as a slower parallel of another link.
    pub merged_parallel: usize,
    /// Nodes outside the largest strongly connected component.
    pub dropped_nodes: usize,
    /// Links (after merging parallels) with an end outside the largest strongly connected component.
    pub dropped_links: usize,
}

/// Reads an OSMnx node-link JSON file; see the [module docs](self) for fields, rules and errors.
///
/// Linear in the file's size plus `O(n + m)` for the components.
pub fn load(path: &Path) -> Result<OsmnxImport, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
    let name = format!("osmnx:{}", path.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default());
    parse(&text, path, name)
}

/// Rounds a travel time to whole seconds, at least 1 s (see the module docs).
pub fn round_time(travel_time_s: f64) -> i64 {
    (travel_time_s.round() as i64).max(1)
}

fn parse(text: &str, path: &Path, name: String) -> Result<OsmnxImport, Error> {
    let err = |field: String, msg: String| Error::Document { path: path.into(), field, msg };
    if text.trim().is_empty() {
        return Err(err("file".into(), "empty (expected an OSMnx node-link JSON document)".into()));
    }
    let doc: Value = serde_json::from_str(text).map_err(|e| {
        let at = format!("line {} column {}", e.line(), e.column());
        // Python's json writes NaN and Infinity, which JSON has not: name them.
        let rest = text.lines().nth(e.line().saturating_sub(1)).and_then(|l| l.get(e.column().saturating_sub(1)..));
        match rest.and_then(|r| ["NaN", "Infinity", "-Infinity"].into_iter().find(|w| r.starts_with(w))) {
            Some(word) => err(at, format!("{word} is not a number (every coordinate, length and time must be given)")),
            None => err(at, e.to_string()),
        }
    })?;
    if let Some(crs) = doc.pointer("/graph/crs") {
        let ok = crs.as_str().is_some_and(|c| c.eq_ignore_ascii_case("epsg:4326"));
        if !ok {
            return Err(err(
                "graph.crs".into(),
                format!("{crs} is not epsg:4326 (save the graph unprojected, in longitude/latitude)"),
            ));
        }
    }
    let array = |key: &str| {
        doc.get(key).and_then(Value::as_array).ok_or_else(|| err(key.into(), "missing, or not an array".into()))
    };
    let (nodes, links) = (array("nodes")?, array("links")?);
    let id_of = |v: Option<&Value>, field: String| {
        let v = v.ok_or_else(|| err(field.clone(), "missing".into()))?;
        v.as_u64().ok_or_else(|| err(field, format!("{v} is not an OSM id (a whole number)")))
    };
    let number = |v: Option<&Value>, field: String, what: &str| {
        let v = v.ok_or_else(|| err(field.clone(), "missing".into()))?;
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(err(field, format!("{v} is not {what}"))),
        }
    };

    let mut index: FxHashMap<u64, u32> = FxHashMap::default();
    let mut raw_nodes: Vec<(u64, f64, f64)> = Vec::with_capacity(nodes.len());
    for (i, n) in nodes.iter().enumerate() {
        let id = id_of(n.get("id"), format!("nodes[{i}].id"))?;
        let lon = number(n.get("x"), format!("nodes[{i}].x"), "a longitude")?;
        let lat = number(n.get("y"), format!("nodes[{i}].y"), "a latitude")?;
        if !(-180.0..=180.0).contains(&lon) {
            return Err(err(
                format!("nodes[{i}].x"),
                format!("{} is not a longitude (-180 to 180)", short_number(lon)),
            ));
        }
        if !(-90.0..=90.0).contains(&lat) {
            return Err(err(format!("nodes[{i}].y"), format!("{} is not a latitude (-90 to 90)", short_number(lat))));
        }
        if let Some(first) = index.insert(id, i as u32) {
            return Err(err(format!("nodes[{i}].id"), format!("{id} is also nodes[{first}].id")));
        }
        raw_nodes.push((id, lon, lat));
    }
    if links.is_empty() {
        return Err(err("links".into(), "no links".into()));
    }

    // Parallel links merged: (source, target) → position in `merged`, keeping the fastest.
    let mut slot: FxHashMap<(u32, u32), usize> = FxHashMap::default();
    let mut merged: Vec<(u32, u32, Link, f64)> = Vec::new();
    for (j, l) in links.iter().enumerate() {
        let end = |key: &str| {
            let id = id_of(l.get(key), format!("links[{j}].{key}"))?;
            index.get(&id).copied().ok_or_else(|| err(format!("links[{j}].{key}"), format!("{id} is not a node id")))
        };
        let (s, t) = (end("source")?, end("target")?);
        let length = number(l.get("length"), format!("links[{j}].length"), "a length")?;
        if length < 0.0 {
            return Err(err(format!("links[{j}].length"), format!("{} is not a length", short_number(length))));
        }
        // The oracle keeps path lengths and times as `u32`: a longer link is a file in another unit.
        if length.round() > MAX_LINK_MEASURE as f64 {
            let msg = format!("{} m is too long (at most {MAX_LINK_MEASURE} m)", short_number(length));
            return Err(err(format!("links[{j}].length"), msg));
        }
        let time = number(l.get("travel_time"), format!("links[{j}].travel_time"), "a travel time")?;
        if time < 0.0 {
            return Err(err(format!("links[{j}].travel_time"), format!("{} is not a travel time", short_number(time))));
        }
        if time.round() > MAX_LINK_MEASURE as f64 {
            let msg = format!("{} s is too long (at most {MAX_LINK_MEASURE} s)", short_number(time));
            return Err(err(format!("links[{j}].travel_time"), msg));
        }
        let kmph = match l.get("speed_kmph") {
            Some(v) => {
                let s = number(Some(v), format!("links[{j}].speed_kmph"), "a speed")?;
                if s <= 0.0 {
                    return Err(err(
                        format!("links[{j}].speed_kmph"),
                        format!("{} is not a positive speed", short_number(s)),
                    ));
                }
                s
            }
            None if time > 0.0 => length / time * 3.6,
            None => 0.0,
        };
        let arterial = kmph >= ARTERIAL_KMPH;
        let link = Link {
            length_m: length.round() as i64,
            free_flow_s: round_time(time),
            capacity_vph: if arterial { ARTERIAL_CAPACITY_VPH } else { LOCAL_CAPACITY_VPH },
            bpr_b: 0.15,
            bpr_power: 4.0,
            class: if arterial { LinkClass::Arterial } else { LinkClass::Local },
        };
        match slot.get(&(s, t)) {
            Some(&k) => {
                let old = &merged[k];
                let key = |l: &Link, time: f64| (l.free_flow_s, time, l.length_m);
                let faster = key(&link, time).partial_cmp(&key(&old.2, old.3)) == Some(std::cmp::Ordering::Less);
                if faster {
                    merged[k] = (s, t, link, time);
                }
            }
            None => {
                slot.insert((s, t), merged.len());
                merged.push((s, t, link, time));
            }
        }
    }

    let mut g: DiGraph<(), (), u32> = DiGraph::with_capacity(raw_nodes.len(), merged.len());
    for _ in &raw_nodes {
        g.add_node(());
    }
    for (s, t, _, _) in &merged {
        g.add_edge(NodeIndex::new(*s as usize), NodeIndex::new(*t as usize), ());
    }
    let largest = petgraph::algo::tarjan_scc(&g)
        .into_iter()
        .max_by_key(|c| (c.len(), std::cmp::Reverse(c.iter().map(|n| n.index()).min())))
        .unwrap_or_default();
    let mut keep = vec![u32::MAX; raw_nodes.len()];
    for n in &largest {
        keep[n.index()] = 0;
    }

    let count = raw_nodes.len().max(1) as f64;
    let projection = Equirectangular {
        lon0: raw_nodes.iter().map(|n| n.1).sum::<f64>() / count,
        lat0: raw_nodes.iter().map(|n| n.2).sum::<f64>() / count,
    };
    let mut network = RoadNetwork::new(name);
    let (mut osm_ids, mut lon_lat) = (Vec::new(), Vec::new());
    for (i, &(id, lon, lat)) in raw_nodes.iter().enumerate() {
        if keep[i] == u32::MAX {
            continue;
        }
        let (x, y) = projection.project(lon, lat);
        keep[i] = network.add_node(Node { x, y, through: true }).0;
        osm_ids.push(id);
        lon_lat.push((lon, lat));
    }
    let mut dropped_links = 0;
    for (s, t, link, _) in merged.iter() {
        let (a, b) = (keep[*s as usize], keep[*t as usize]);
        if a == u32::MAX || b == u32::MAX {
            dropped_links += 1;
        } else {
            network.add_link(NodeId(a), NodeId(b), link.clone());
        }
    }
    Ok(OsmnxImport {
        dropped_nodes: raw_nodes.len() - network.node_count(),
        dropped_links,
        merged_parallel: links.len() - merged.len(),
        file_nodes: raw_nodes.len(),
        file_links: links.len(),
        network,
        osm_ids,
        lon_lat,
        projection,
    })
}
