//! TNTP importer: a folder in the format of the Transportation Networks for Research collection
//! (<https://github.com/bstabler/TransportationNetworks>) becomes a [`RoadNetwork`] and an [`OdMatrix`].
//!
//! # Files
//!
//! [`find_files`] looks in the folder (not below it) for, by file name, case-insensitively:
//!
//! | file | role | |
//! |---|---|---|
//! | `*_net.tntp` | links and the metadata counts | required, exactly one |
//! | `*_node.tntp` (or `*_nodes.tntp`) | node coordinates, rows `Node X Y ;` | optional |
//! | `*.geojson` | node coordinates when there is no node file: `properties.id`, `geometry.coordinates` | optional |
//! | `*_trips.tntp` | OD demand, blocks `Origin k` of `d : trips;` | optional |
//! | `README.md` | its `## Units` section | optional |
//!
//! When several GeoJSON files are present the one whose name contains `node` is taken. Other files
//! (`*_flow.tntp`, CSV copies, node-conversion tables) are ignored.
//!
//! # Syntax
//!
//! The net and trips files start with metadata tags `<NAME> value`, ended by `<END OF METADATA>`. A `~`
//! starts a comment running to the end of the line; blank lines are skipped; tabs and spaces are
//! interchangeable; `\r\n` line ends and a UTF-8 byte-order mark are accepted. A net row is the ten columns
//! [`NET_COLUMNS`], optionally followed by `;`.
//!
//! # Nodes and zones
//!
//! TNTP node `k` (numbered from 1) becomes [`NodeId`]`(k - 1)`; the network has exactly
//! `<NUMBER OF NODES>` nodes and `<NUMBER OF LINKS>` links, in file order (link `i` of
//! [`RoadNetwork::links`] is row `i` of the net file). Nodes `1..<FIRST THRU NODE>` are zone centroids
//! and get [`Node::through`]` = false`, so no shortest path of the oracle passes through them; SiouxFalls
//! has `<FIRST THRU NODE> 1`, so all its nodes, zones included, are through nodes. Zones (origins and
//! destinations of trips) are nodes `1..=<NUMBER OF ZONES>`.
//!
//! # Links
//!
//! - `link_type` 0 is a zone connector, [`LinkClass::Connector`]. In the Berlin files these have zero length,
//!   zero time, capacity 999999 and `b = 0`; they are kept as they are (a zero-time link is fine for the
//!   oracle). Every other type `t` becomes [`LinkClass::Other`]`(t)`: TNTP gives the types no common meaning
//!   (Anaheim and SiouxFalls mark every link 1), so none is guessed to be arterial or local.
//! - `capacity` (veh/h), `b` and `power` are kept as given, as floats; they must be finite and not
//!   negative. `speed` and `toll` must be finite numbers and are otherwise unused.
//!
//! # Units and rounding
//!
//! Time and distance units are read from `README.md`'s `## Units` section, lines `Time: minutes` and
//! `Distance: feet` ([`parse_units`]; time in seconds, minutes or hours, distance in metres, kilometres,
//! feet or miles). When the README, its section or a line is missing, or the value is blank, time is in
//! **minutes** (the TNTP convention) and distance in **metres**. Of the bundled networks only Anaheim states
//! units (minutes, feet). The Berlin networks (Friedrichshain, Mitte-Center, Prenzlauerberg-Center,
//! Tiergarten) state none, so they are read as minutes and metres; SiouxFalls states none either (its README
//! says times are 0.01 h "often viewed as minutes" and lengths are set equal to the times, so its lengths
//! are arbitrary). The units used are returned in [`TntpNetwork::units`].
//!
//! Each length and free-flow time is converted to metres and seconds and then rounded **once**, to the
//! nearest integer with halves away from zero, by [`round_to_i64`]: `length_m = round(length × metres per
//! unit)`, `free_flow_s = round(free_flow_time × seconds per unit)`. E.g. Anaheim's 5280 ft, 1.090458488 min
//! become 1609 m, 65 s. A converted value over [`MAX_LINK_MEASURE`] is rejected as an overflow.
//!
//! # Coordinates
//!
//! Coordinates are kept as given, in the planar units of the source: the Berlin node files use small
//! planar numbers, while SiouxFalls' node file and Anaheim's GeoJSON hold longitude and latitude in degrees.
//! Nothing is projected, so coordinates serve for plots and bounding boxes, never for distances (those come
//! from the links). Without a coordinate file every node is at `(0, 0)`. A coordinate file must list every
//! node exactly once.
//!
//! # Trips
//!
//! [`parse_trips`] returns the cells with positive trips between different zones, ordered by origin then
//! destination; zero cells and intrazonal trips are dropped. A `<TOTAL OD FLOW>`, when given, must match
//! the sum of the entries.
//!
//! # Errors
//!
//! Problems in a TNTP text file are [`Error::Parse`] naming the file, the 1-based line and the problem:
//! missing or non-numeric metadata counts, too few or too many columns, a non-numeric, NaN, infinite or
//! negative value, a value that overflows, a node numbered 0 or beyond `<NUMBER OF NODES>`, a link count
//! that differs from `<NUMBER OF LINKS>`, trips referring to a number that is not a zone. A GeoJSON problem
//! is an [`Error::Document`] naming the feature; a folder without a net file is an [`Error::Invalid`]
//! naming the folder; unreadable files are [`Error::Io`]. Nothing panics.
//!
//! Loading is linear in the size of the files (plus sorting the OD cells).

use super::{Link, LinkClass, Node, OdMatrix, RoadNetwork};
use crate::error::clip;
use crate::ids::NodeId;
use crate::units::{round_to_i64, Metres, Seconds};
use crate::Error;
use std::fmt;
use std::path::{Path, PathBuf};

/// The columns of a net-file row, in order.
pub const NET_COLUMNS: [&str; 10] =
    ["init_node", "term_node", "capacity", "length", "free_flow_time", "b", "power", "speed", "toll", "link_type"];

/// Largest `<NUMBER OF NODES>` accepted (the largest networks of the TNTP collection have tens of thousands).
pub const MAX_NODES: usize = 1_000_000;

/// Largest link length (metres) or free-flow time (seconds) accepted after conversion: the oracle stores
/// path times and lengths as `u32`, with `u32::MAX` reserved for "unreachable".
pub const MAX_LINK_MEASURE: i64 = u32::MAX as i64 - 1;

/// A unit of time in a TNTP net file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TimeUnit {
    /// Seconds.
    Seconds,
    /// Minutes (the default).
    Minutes,
    /// Hours.
    Hours,
}

impl TimeUnit {
    /// Seconds in one unit.
    pub fn seconds(self) -> f64 {
        match self {
            TimeUnit::Seconds => 1.0,
            TimeUnit::Minutes => 60.0,
            TimeUnit::Hours => 3600.0,
        }
    }

    /// The unit's name, e.g. `minutes`.
    pub fn name(self) -> &'static str {
        match self {
            TimeUnit::Seconds => "seconds",
            TimeUnit::Minutes => "minutes",
            TimeUnit::Hours => "hours",
        }
    }

    /// Reads a README unit name (case-insensitive): `s`, `sec`, `second(s)`, `min`, `minute(s)`, `h`, `hr`,
    /// `hour(s)`.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "s" | "sec" | "secs" | "second" | "seconds" => TimeUnit::Seconds,
            "min" | "mins" | "minute" | "minutes" => TimeUnit::Minutes,
            "h" | "hr" | "hrs" | "hour" | "hours" => TimeUnit::Hours,
            _ => return None,
        })
    }
}

/// A unit of distance in a TNTP net file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DistanceUnit {
    /// Metres (the default).
    Metres,
    /// Kilometres.
    Kilometres,
    /// International feet, 0.3048 m.
    Feet,
    /// International miles, 1609.344 m.
    Miles,
}

impl DistanceUnit {
    /// Metres in one unit.
    pub fn metres(self) -> f64 {
        match self {
            DistanceUnit::Metres => 1.0,
            DistanceUnit::Kilometres => 1000.0,
            DistanceUnit::Feet => 0.3048,
            DistanceUnit::Miles => 1609.344,
        }
    }

    /// The unit's name, e.g. `feet`.
    pub fn name(self) -> &'static str {
        match self {
            DistanceUnit::Metres => "metres",
            DistanceUnit::Kilometres => "kilometres",
            DistanceUnit::Feet => "feet",
            DistanceUnit::Miles => "miles",
        }
    }

    /// Reads a README unit name (case-insensitive): `m`, `metre(s)`, `meter(s)`, `km`, `kilometre(s)`,
    /// `kilometer(s)`, `ft`, `foot`, `feet`, `mi`, `mile(s)`.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "m" | "metre" | "metres" | "meter" | "meters" => DistanceUnit::Metres,
            "km" | "kilometre" | "kilometres" | "kilometer" | "kilometers" => DistanceUnit::Kilometres,
            "ft" | "foot" | "feet" => DistanceUnit::Feet,
            "mi" | "mile" | "miles" => DistanceUnit::Miles,
            _ => return None,
        })
    }
}

/// The units of a net file's `free_flow_time` and `length` columns, and whether the README stated them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Units {
    /// Unit of `free_flow_time`.
    pub time: TimeUnit,
    /// Unit of `length`.
    pub distance: DistanceUnit,
    /// `true` when README.md stated the time unit, `false` when the default (minutes) was taken.
    pub time_stated: bool,
    /// `true` when README.md stated the distance unit, `false` when the default (metres) was taken.
    pub distance_stated: bool,
}

impl Default for Units {
    /// Minutes and metres, not stated.
    fn default() -> Self {
        Units { time: TimeUnit::Minutes, distance: DistanceUnit::Metres, time_stated: false, distance_stated: false }
    }
}

impl fmt::Display for Units {
    /// E.g. `time in minutes (default), distance in feet`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let note = |stated: bool| if stated { "" } else { " (default)" };
        write!(
            f,
            "time in {}{}, distance in {}{}",
            self.time.name(),
            note(self.time_stated),
            self.distance.name(),
            note(self.distance_stated)
        )
    }
}

/// Units given in a NET spec (`tntp:DIR?time=min&length=ft`), each overriding the README's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct UnitOverride {
    /// `time=s|min|h`.
    pub time: Option<TimeUnit>,
    /// `length=m|km|ft|mi`.
    pub distance: Option<DistanceUnit>,
}

impl UnitOverride {
    /// Parses the options after `?`: `key=value` pairs joined by `&`, keys `time` (`s`, `min`, `h`) and
    /// `length` (`m`, `km`, `ft`, `mi`), each at most once.
    ///
    /// # Errors
    /// The problem, naming the option: an unknown key or unit, a missing `=`, a repeated key.
    pub fn parse(options: &str) -> Result<Self, String> {
        let mut o = UnitOverride::default();
        for pair in options.split('&') {
            let (key, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("option '{pair}' is not KEY=VALUE (time=..., length=...)"))?;
            match key {
                "time" => {
                    let unit = match value {
                        "s" => TimeUnit::Seconds,
                        "min" => TimeUnit::Minutes,
                        "h" => TimeUnit::Hours,
                        _ => return Err(format!("time '{value}' is not a time unit (s, min or h)")),
                    };
                    if o.time.replace(unit).is_some() {
                        return Err("time is given twice".into());
                    }
                }
                "length" => {
                    let unit = match value {
                        "m" => DistanceUnit::Metres,
                        "km" => DistanceUnit::Kilometres,
                        "ft" => DistanceUnit::Feet,
                        "mi" => DistanceUnit::Miles,
                        _ => return Err(format!("length '{value}' is not a length unit (m, km, ft or mi)")),
                    };
                    if o.distance.replace(unit).is_some() {
                        return Err("length is given twice".into());
                    }
                }
                _ => return Err(format!("unknown option '{key}' (time or length)")),
            }
        }
        Ok(o)
    }

    /// `units` with the overridden entries replaced (and marked stated).
    pub fn apply(self, mut units: Units) -> Units {
        if let Some(t) = self.time {
            units.time = t;
            units.time_stated = true;
        }
        if let Some(d) = self.distance {
            units.distance = d;
            units.distance_stated = true;
        }
        units
    }
}

/// The metadata counts of a net file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NetHeader {
    /// `<NUMBER OF ZONES>`: nodes `1..=zones` are the zones trips refer to.
    pub zones: usize,
    /// `<NUMBER OF NODES>`.
    pub nodes: usize,
    /// `<FIRST THRU NODE>`: nodes below it are not through nodes.
    pub first_thru_node: usize,
    /// `<NUMBER OF LINKS>`.
    pub links: usize,
}

/// A parsed net file: its counts and its links, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct NetFile {
    /// The metadata counts.
    pub header: NetHeader,
    /// `(from, to, link)` per row; ids are already 0-based.
    pub links: Vec<(NodeId, NodeId, Link)>,
}

impl NetFile {
    /// Builds the network called `name`, node `i` at `coordinates[i]` (`(0, 0)` everywhere when
    /// `coordinates` is empty). Zone nodes below `<FIRST THRU NODE>` are not through nodes.
    ///
    /// # Errors
    /// `coordinates` neither empty nor of length `<NUMBER OF NODES>`.
    pub fn into_network(self, name: impl Into<String>, coordinates: &[(f64, f64)]) -> Result<RoadNetwork, Error> {
        let n = self.header.nodes;
        if !coordinates.is_empty() && coordinates.len() != n {
            return Err(Error::invalid("coordinates", format!("{} coordinates for {n} nodes", coordinates.len())));
        }
        let mut net = RoadNetwork::new(name);
        for i in 0..n {
            let (x, y) = coordinates.get(i).copied().unwrap_or((0.0, 0.0));
            // TNTP node i + 1 is a through node from <FIRST THRU NODE> on.
            net.add_node(Node { x, y, through: i + 1 >= self.header.first_thru_node });
        }
        for (i, (from, to, link)) in self.links.into_iter().enumerate() {
            if from.index() >= n || to.index() >= n {
                return Err(Error::invalid(format!("link {i}"), format!("{from} → {to} is not within the {n} nodes")));
            }
            net.add_link(from, to, link);
        }
        Ok(net)
    }
}

/// The files of a TNTP folder, as found by [`find_files`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TntpFiles {
    /// The `*_net.tntp` file.
    pub net: PathBuf,
    /// The `*_node.tntp` or GeoJSON coordinate file, if any.
    pub coordinates: Option<PathBuf>,
    /// The `*_trips.tntp` file, if any.
    pub trips: Option<PathBuf>,
    /// `README.md`, if any.
    pub readme: Option<PathBuf>,
}

/// A TNTP network with its demand, as loaded by [`load_dir`].
#[derive(Clone, Debug)]
pub struct TntpNetwork {
    /// The graph, named `tntp:DIR`.
    pub network: RoadNetwork,
    /// The trips, if the folder has a trips file.
    pub trips: Option<OdMatrix>,
    /// `<NUMBER OF ZONES>`: nodes `0..zones` (TNTP `1..=zones`) are zones.
    pub zones: usize,
    /// `<FIRST THRU NODE>` (1-based, as in the file).
    pub first_thru_node: usize,
    /// The units the net file was read in.
    pub units: Units,
    /// The files read.
    pub files: TntpFiles,
}

/// Finds the files of a TNTP folder (see the [module docs](self)). Names are taken in sorted order, so the
/// choice does not depend on the file system.
///
/// # Errors
/// The folder cannot be read ([`Error::Io`]); it has no `*_net.tntp` file, or several net, node, trips or
/// (ambiguous) GeoJSON files ([`Error::Invalid`] naming the folder).
pub fn find_files(dir: &Path) -> Result<TntpFiles, Error> {
    let io = |source| Error::Io { path: dir.into(), source };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_file() {
            if let Some(name) = path.file_name().and_then(|n| n.to_str()) {
                names.push(name.to_string());
            }
        }
    }
    names.sort();
    let with = |pred: &dyn Fn(&str) -> bool| -> Vec<&String> {
        names.iter().filter(|n| pred(&n.to_ascii_lowercase())).collect()
    };
    let folder = dir.display().to_string();
    let at_most_one = |found: Vec<&String>, what: &str| -> Result<Option<PathBuf>, Error> {
        match found.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(dir.join(one))),
            many => Err(Error::invalid(
                folder.clone(),
                format!("several {what} files: {}", many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")),
            )),
        }
    };
    let net = at_most_one(with(&|n| n.ends_with("_net.tntp")), "*_net.tntp")?.ok_or_else(|| {
        Error::invalid(folder.clone(), format!("no *_net.tntp file in {folder} (found: {})", names.join(", ")))
    })?;
    let node_file = at_most_one(with(&|n| n.ends_with("_node.tntp") || n.ends_with("_nodes.tntp")), "*_node.tntp")?;
    let coordinates = match node_file {
        Some(p) => Some(p),
        None => {
            let geo = with(&|n| n.ends_with(".geojson"));
            if geo.len() > 1 {
                at_most_one(with(&|n| n.ends_with(".geojson") && n.contains("node")), "*node*.geojson")?
                    .map_or_else(|| at_most_one(geo, "*.geojson"), |p| Ok(Some(p)))?
            } else {
                at_most_one(geo, "*.geojson")?
            }
        }
    };
    let trips = at_most_one(with(&|n| n.ends_with("_trips.tntp")), "*_trips.tntp")?;
    let readme = at_most_one(with(&|n| n == "readme.md"), "README.md")?;
    Ok(TntpFiles { net, coordinates, trips, readme })
}

/// Loads a TNTP folder: the net file, coordinates, trips and units (see the [module docs](self)).
///
/// # Errors
/// Any problem of any file, naming the file and, for text files, the line.
pub fn load_dir(dir: &Path) -> Result<TntpNetwork, Error> {
    load_dir_with(dir, UnitOverride::default())
}

/// [`load_dir`] with units that override the README's (from a NET spec's `?time=..&length=..`).
///
/// # Errors
/// As [`load_dir`].
pub fn load_dir_with(dir: &Path, over: UnitOverride) -> Result<TntpNetwork, Error> {
    let files = find_files(dir)?;
    let units = match &files.readme {
        Some(p) => parse_units(p, &read(p)?)?,
        None => Units::default(),
    };
    let units = over.apply(units);
    let net = parse_net(&files.net, &read(&files.net)?, units)?;
    let header = net.header;
    let coordinates = match &files.coordinates {
        Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("geojson")) => {
            parse_geojson_nodes(p, &read(p)?, header.nodes)?
        }
        Some(p) => parse_node_file(p, &read(p)?, header.nodes)?,
        None => Vec::new(),
    };
    let trips = match &files.trips {
        Some(p) => Some(parse_trips(p, &read(p)?, header.zones)?),
        None => None,
    };
    let network = net.into_network(format!("tntp:{}", dir.display()), &coordinates)?;
    if network.node_count() != header.nodes || network.link_count() != header.links {
        return Err(Error::invalid(
            files.net.display().to_string(),
            format!(
                "built {} nodes and {} links, the header says {} and {}",
                network.node_count(),
                network.link_count(),
                header.nodes,
                header.links
            ),
        ));
    }
    Ok(TntpNetwork { network, trips, zones: header.zones, first_thru_node: header.first_thru_node, units, files })
}

fn read(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })
}

/// Reads the units from a README's `## Units` section: `Time: UNIT` ([`TimeUnit::from_name`]) and
/// `Distance: UNIT` ([`DistanceUnit::from_name`]). Missing or blank entries take the defaults, minutes and
/// metres; other entries (`Speed`, `Cost`) are ignored.
///
/// # Errors
/// A unit name that is not recognised, with the README's line.
pub fn parse_units(path: &Path, text: &str) -> Result<Units, Error> {
    let mut units = Units::default();
    let mut in_units = false;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.starts_with('#') {
            in_units = l.trim_start_matches('#').trim().eq_ignore_ascii_case("units");
            continue;
        }
        let Some((key, value)) = l.split_once(':').filter(|_| in_units) else { continue };
        let key = key.trim_matches(|c: char| c == '-' || c == '*' || c.is_whitespace()).to_ascii_lowercase();
        let value = value.trim_matches(|c: char| c == '*' || c == '.' || c.is_whitespace());
        if value.is_empty() {
            continue;
        }
        match key.as_str() {
            "time" => {
                units.time = TimeUnit::from_name(value).ok_or_else(|| {
                    perr(
                        path,
                        i + 1,
                        format!("unknown time unit '{}' (expected seconds, minutes or hours)", clip(value)),
                    )
                })?;
                units.time_stated = true;
            }
            "distance" | "length" => {
                units.distance = DistanceUnit::from_name(value).ok_or_else(|| {
                    perr(
                        path,
                        i + 1,
                        format!("unknown distance unit '{}' (expected metres, kilometres, feet or miles)", clip(value)),
                    )
                })?;
                units.distance_stated = true;
            }
            _ => {}
        }
    }
    Ok(units)
}

/// Parses a net file (the text of `path`), converting lengths and times from `units`.
///
/// # Errors
/// [`Error::Parse`] with the line: missing, repeated or non-numeric metadata counts; rows with too few or
/// too many columns; non-numeric, non-finite, negative or overflowing values; node numbers 0 or beyond
/// `<NUMBER OF NODES>`; a number of rows other than `<NUMBER OF LINKS>`.
pub fn parse_net(path: &Path, text: &str, units: Units) -> Result<NetFile, Error> {
    let doc = split_metadata(path, text, "net")?;
    let count = |name: &str| -> Result<(usize, usize), Error> {
        let tag = doc.tag(name).ok_or_else(|| {
            perr(path, doc.end_line, format!("the metadata has no <{name}> (needed before <END OF METADATA>)"))
        })?;
        Ok((parse_count(path, tag)?, tag.line))
    };
    let (zones, zones_line) = count("NUMBER OF ZONES")?;
    let (nodes, nodes_line) = count("NUMBER OF NODES")?;
    let (first_thru_node, ftn_line) = count("FIRST THRU NODE")?;
    let (links, links_line) = count("NUMBER OF LINKS")?;
    if nodes == 0 || nodes > MAX_NODES {
        return Err(perr(path, nodes_line, format!("<NUMBER OF NODES> {nodes} is not in 1..={MAX_NODES}")));
    }
    if zones > nodes {
        return Err(perr(path, zones_line, format!("<NUMBER OF ZONES> {zones} exceeds <NUMBER OF NODES> {nodes}")));
    }
    if first_thru_node == 0 || first_thru_node > nodes + 1 {
        return Err(perr(
            path,
            ftn_line,
            format!("<FIRST THRU NODE> {first_thru_node} is not in 1..={} (nodes are 1..={nodes})", nodes + 1),
        ));
    }
    let header = NetHeader { zones, nodes, first_thru_node, links };

    let mut out = Vec::with_capacity(links.min(1 << 20));
    for (no, l) in doc.body {
        let row = l.strip_suffix(';').unwrap_or(l);
        let cols: Vec<&str> = row.split_whitespace().collect();
        if cols.len() != NET_COLUMNS.len() {
            let which = if cols.len() < NET_COLUMNS.len() { "too few" } else { "too many" };
            return Err(perr(
                path,
                no,
                format!(
                    "{which} columns: found {}, expected {} ({})",
                    cols.len(),
                    NET_COLUMNS.len(),
                    NET_COLUMNS.join(" ")
                ),
            ));
        }
        let node = |i: usize| node_number(path, no, NET_COLUMNS[i], cols[i], nodes);
        let value = |i: usize| non_negative(path, no, NET_COLUMNS[i], cols[i]);
        let (from, to) = (node(0)?, node(1)?);
        let capacity_vph = value(2)?;
        let length = value(3)?;
        let time = value(4)?;
        let bpr_b = value(5)?;
        let bpr_power = value(6)?;
        number(path, no, NET_COLUMNS[7], cols[7])?;
        number(path, no, NET_COLUMNS[8], cols[8])?;
        let link_type = whole_u32(path, no, NET_COLUMNS[9], cols[9])?;
        let length_m: Metres =
            convert(path, no, NET_COLUMNS[3], cols[3], length, units.distance.metres(), units.distance.name(), "m")?;
        let free_flow_s: Seconds =
            convert(path, no, NET_COLUMNS[4], cols[4], time, units.time.seconds(), units.time.name(), "s")?;
        let class = if link_type == 0 { LinkClass::Connector } else { LinkClass::Other(link_type) };
        out.push((
            NodeId(from - 1),
            NodeId(to - 1),
            Link { length_m, free_flow_s, capacity_vph, bpr_b, bpr_power, class },
        ));
    }
    if out.len() != links {
        return Err(perr(
            path,
            links_line,
            format!("<NUMBER OF LINKS> is {links} but the file has {} links", out.len()),
        ));
    }
    Ok(NetFile { header, links: out })
}

/// Parses a node-coordinate file: an optional heading row `Node X Y ;`, then one row `node x y ;` per node.
/// Returns `(x, y)` per node, index `k - 1` for TNTP node `k`.
///
/// # Errors
/// [`Error::Parse`] with the line: wrong column count, a bad node number, non-numeric or non-finite
/// coordinates, a node listed twice, and (at the last line) a node not listed.
pub fn parse_node_file(path: &Path, text: &str, nodes: usize) -> Result<Vec<(f64, f64)>, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut coords: Vec<Option<(f64, f64, usize)>> = vec![None; nodes];
    let mut last = 1;
    let mut first_row = true;
    for (no, raw) in text.lines().enumerate().map(|(i, l)| (i + 1, l)) {
        last = no;
        let l = content(raw);
        if l.is_empty() || l.starts_with('<') {
            continue;
        }
        let cols: Vec<&str> = l.strip_suffix(';').unwrap_or(l).split_whitespace().collect();
        if std::mem::take(&mut first_row) && cols.first().is_some_and(|c| c.eq_ignore_ascii_case("node")) {
            continue;
        }
        if cols.len() != 3 {
            let which = if cols.len() < 3 { "too few" } else { "too many" };
            return Err(perr(path, no, format!("{which} columns: found {}, expected 3 (node x y)", cols.len())));
        }
        let k = node_number(path, no, "node", cols[0], nodes)?;
        let x = number(path, no, "x", cols[1])?;
        let y = number(path, no, "y", cols[2])?;
        let slot = &mut coords[(k - 1) as usize];
        if let Some((_, _, first)) = slot {
            return Err(perr(path, no, format!("node {k} is listed twice (first on line {first})")));
        }
        *slot = Some((x, y, no));
    }
    complete(coords, |k, listed| {
        perr(path, last, format!("node {k} has no coordinates (the file lists {listed} of {nodes} nodes)"))
    })
}

/// Parses a GeoJSON FeatureCollection of Point features with a node number in `properties.id` (a whole
/// number or a string of one) and `[x, y]` in `geometry.coordinates`. Returns `(x, y)` per node, index
/// `k - 1` for TNTP node `k`.
///
/// # Errors
/// [`Error::Document`] naming the feature and field: malformed JSON, a missing or bad id or coordinates,
/// a non-Point geometry, a node listed twice or not listed.
pub fn parse_geojson_nodes(path: &Path, text: &str, nodes: usize) -> Result<Vec<(f64, f64)>, Error> {
    use serde_json::Value;
    let err = |field: String, msg: String| Error::Document { path: path.into(), field, msg };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let doc: Value = serde_json::from_str(text).map_err(|e| err("(document)".into(), e.to_string()))?;
    let features = doc
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| err("features".into(), "missing, or not an array of features".into()))?;
    let mut coords: Vec<Option<(f64, f64, usize)>> = vec![None; nodes];
    for (i, f) in features.iter().enumerate() {
        let field = |s: &str| format!("features[{i}].{s}");
        let id = f.pointer("/properties/id").ok_or_else(|| err(field("properties.id"), "missing".into()))?;
        let k = match id {
            Value::Number(n) => n.as_u64(),
            Value::String(s) => s.trim().parse::<u64>().ok(),
            _ => None,
        }
        .filter(|&k| k >= 1)
        .ok_or_else(|| err(field("properties.id"), format!("{id} is not a node number (a whole number from 1)")))?;
        if k > nodes as u64 {
            return Err(err(field("properties.id"), format!("node {k} is beyond <NUMBER OF NODES> {nodes}")));
        }
        if let Some(t) = f.pointer("/geometry/type").and_then(Value::as_str).filter(|t| *t != "Point") {
            return Err(err(field("geometry.type"), format!("'{t}', expected 'Point'")));
        }
        let xy = f
            .pointer("/geometry/coordinates")
            .and_then(Value::as_array)
            .and_then(|c| Some((c.first()?.as_f64()?, c.get(1)?.as_f64()?)))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .ok_or_else(|| err(field("geometry.coordinates"), "missing or not [x, y] numbers".into()))?;
        let slot = &mut coords[(k - 1) as usize];
        if let Some((_, _, first)) = slot {
            return Err(err(field("properties.id"), format!("node {k} is listed twice (first in features[{first}])")));
        }
        *slot = Some((xy.0, xy.1, i));
    }
    complete(coords, |k, listed| {
        err("features".into(), format!("node {k} has no coordinates (the file lists {listed} of {nodes} nodes)"))
    })
}

/// Parses a trips file for a network with `zones` zones: blocks `Origin o` followed by entries
/// `d : trips;`, several to a line. Returns the cells with positive trips and `o ≠ d`, sorted by origin then
/// destination.
///
/// # Errors
/// [`Error::Parse`] with the line: no `<END OF METADATA>`; a `<NUMBER OF ZONES>` other than `zones`; an
/// origin or destination that is not a zone; non-numeric, non-finite or negative trips; an entry before the
/// first `Origin`; a cell given twice; a `<TOTAL OD FLOW>` that differs from the entries' sum.
pub fn parse_trips(path: &Path, text: &str, zones: usize) -> Result<OdMatrix, Error> {
    let doc = split_metadata(path, text, "trips")?;
    if let Some(tag) = doc.tag("NUMBER OF ZONES") {
        let z = parse_count(path, tag)?;
        if z != zones {
            return Err(perr(path, tag.line, format!("<NUMBER OF ZONES> is {z} here but {zones} in the net file")));
        }
    }
    let stated_total = match doc.tag("TOTAL OD FLOW") {
        Some(tag) => Some((number(path, tag.line, "<TOTAL OD FLOW>", tag.value)?, tag.line)),
        None => None,
    };
    let zone = |no: usize, what: &str, tok: &str| -> Result<u32, Error> {
        let k = whole_u32(path, no, what, tok)?;
        if k == 0 || k as usize > zones {
            return Err(perr(path, no, format!("{what} {k} is not a zone (zones are 1..={zones})")));
        }
        Ok(k)
    };
    let mut origin = None;
    let mut sum = 0.0;
    let mut cells: Vec<(u32, u32, f64, usize)> = Vec::new();
    for (no, l) in doc.body {
        let mut toks = l.split_whitespace();
        if toks.next().is_some_and(|t| t.eq_ignore_ascii_case("origin")) {
            match (toks.next(), toks.next()) {
                (Some(o), None) => origin = Some(zone(no, "origin", o)?),
                _ => return Err(perr(path, no, format!("expected 'Origin ZONE', found '{}'", clip(l)))),
            }
            continue;
        }
        let o = origin.ok_or_else(|| perr(path, no, "an entry before the first 'Origin ZONE' line"))?;
        for entry in l.split(';').map(str::trim).filter(|e| !e.is_empty()) {
            let (d, trips) = entry.split_once(':').ok_or_else(|| {
                perr(path, no, format!("expected entries 'DESTINATION : TRIPS;', found '{}'", clip(entry)))
            })?;
            let d = zone(no, "destination", d.trim())?;
            let trips = non_negative(path, no, "trips", trips.trim())?;
            sum += trips;
            cells.push((o, d, trips, no));
        }
    }
    cells.sort_unstable_by_key(|c| (c.0, c.1, c.3));
    if let Some(w) = cells.windows(2).find(|w| (w[0].0, w[0].1) == (w[1].0, w[1].1)) {
        return Err(perr(
            path,
            w[1].3,
            format!("origin {} destination {} is given twice (first on line {})", w[1].0, w[1].1, w[0].3),
        ));
    }
    if let Some((total, line)) = stated_total {
        // The stated total is printed with few decimals; a truncated or edited file misses by far more.
        if (sum - total).abs() > 0.01 + 1e-6 * total.abs() {
            return Err(perr(path, line, format!("<TOTAL OD FLOW> is {total} but the entries sum to {sum}")));
        }
    }
    Ok(OdMatrix {
        cells: cells
            .into_iter()
            .filter(|&(o, d, t, _)| o != d && t > 0.0)
            .map(|(o, d, t, _)| (NodeId(o - 1), NodeId(d - 1), t))
            .collect(),
    })
}

// ---- lexing helpers ----

fn perr(path: &Path, line: usize, msg: impl Into<String>) -> Error {
    Error::Parse { path: path.into(), line, msg: msg.into() }
}

/// A line without its `~` comment and surrounding whitespace.
fn content(raw: &str) -> &str {
    raw.find('~').map_or(raw, |i| &raw[..i]).trim()
}

struct Tag<'a> {
    name: String,
    value: &'a str,
    line: usize,
}

struct Sections<'a> {
    tags: Vec<Tag<'a>>,
    end_line: usize,
    /// `(line, content)` of the non-empty lines after the metadata.
    body: Vec<(usize, &'a str)>,
}

impl Sections<'_> {
    fn tag(&self, name: &str) -> Option<&Tag<'_>> {
        self.tags.iter().find(|t| t.name == name)
    }
}

/// Splits a net or trips file into its metadata tags and body lines.
fn split_metadata<'a>(path: &Path, text: &'a str, what: &str) -> Result<Sections<'a>, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut tags: Vec<Tag<'a>> = Vec::new();
    let mut last = 1;
    for (no, raw) in lines.by_ref() {
        last = no;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('~') {
            continue;
        }
        let (name, value) = l.strip_prefix('<').and_then(|r| r.split_once('>')).ok_or_else(|| {
            perr(
                path,
                no,
                format!("expected a metadata tag such as <NUMBER OF NODES> or <END OF METADATA>, found '{}'", clip(l)),
            )
        })?;
        let name = name.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_uppercase();
        if name == "END OF METADATA" {
            let body = lines.map(|(no, raw)| (no, content(raw))).filter(|(_, l)| !l.is_empty()).collect();
            return Ok(Sections { tags, end_line: no, body });
        }
        if let Some(first) = tags.iter().find(|t| t.name == name) {
            return Err(perr(path, no, format!("<{name}> is repeated (first on line {})", first.line)));
        }
        tags.push(Tag { name, value: value.trim(), line: no });
    }
    Err(perr(
        path,
        last,
        format!("no <END OF METADATA> line: a TNTP {what} file starts with metadata tags ending there"),
    ))
}

fn parse_count(path: &Path, tag: &Tag<'_>) -> Result<usize, Error> {
    let v = tag.value;
    if v.is_empty() {
        return Err(perr(path, tag.line, format!("<{}> has no value", tag.name)));
    }
    if !v.bytes().all(|b| b.is_ascii_digit()) {
        return Err(perr(path, tag.line, format!("<{}> '{}' is not a whole number", tag.name, clip(v))));
    }
    v.parse().map_err(|_| perr(path, tag.line, format!("<{}> {} overflows", tag.name, clip(v))))
}

/// A finite number.
fn number(path: &Path, line: usize, what: &str, tok: &str) -> Result<f64, Error> {
    let v: f64 = tok.parse().map_err(|_| perr(path, line, format!("{what} '{}' is not a number", clip(tok))))?;
    if !v.is_finite() {
        let lower = tok.to_ascii_lowercase();
        let msg = if lower.contains("nan") || lower.contains("inf") {
            format!("{what} '{tok}' is not a finite number")
        } else {
            format!("{what} {} overflows a 64-bit float", clip(tok))
        };
        return Err(perr(path, line, msg));
    }
    Ok(v)
}

/// A finite number that is not negative.
fn non_negative(path: &Path, line: usize, what: &str, tok: &str) -> Result<f64, Error> {
    let v = number(path, line, what, tok)?;
    if v < 0.0 {
        return Err(perr(path, line, format!("{what} {tok} is negative")));
    }
    Ok(v)
}

/// A whole number that fits a `u32`.
fn whole_u32(path: &Path, line: usize, what: &str, tok: &str) -> Result<u32, Error> {
    if tok.is_empty() || !tok.bytes().all(|b| b.is_ascii_digit()) {
        return Err(perr(path, line, format!("{what} '{}' is not a whole number", clip(tok))));
    }
    tok.parse().map_err(|_| perr(path, line, format!("{what} {} overflows (over {})", clip(tok), u32::MAX)))
}

/// A TNTP node number in `1..=nodes`.
fn node_number(path: &Path, line: usize, what: &str, tok: &str, nodes: usize) -> Result<u32, Error> {
    if tok.is_empty() || !tok.bytes().all(|b| b.is_ascii_digit()) {
        return Err(perr(path, line, format!("{what} '{}' is not a node number (a whole number from 1)", clip(tok))));
    }
    let k: u32 = tok.parse().map_err(|_| {
        perr(path, line, format!("{what} {} is out of range (beyond <NUMBER OF NODES> {nodes})", clip(tok)))
    })?;
    if k == 0 {
        return Err(perr(path, line, format!("{what} 0 is out of range: TNTP nodes are numbered from 1")));
    }
    if k as usize > nodes {
        return Err(perr(path, line, format!("{what} {k} is beyond <NUMBER OF NODES> {nodes}")));
    }
    Ok(k)
}

/// `value` (read from `tok`, in `unit`) times `factor`, rounded once to an integer in `0..=MAX_LINK_MEASURE`.
#[allow(clippy::too_many_arguments)]
fn convert(
    path: &Path,
    line: usize,
    what: &str,
    tok: &str,
    value: f64,
    factor: f64,
    unit: &str,
    to: &str,
) -> Result<i64, Error> {
    let x = value * factor;
    round_to_i64(x).filter(|&v| (0..=MAX_LINK_MEASURE).contains(&v)).ok_or_else(|| {
        perr(path, line, format!("{what} {} {unit} overflows: {x:e} {to} is over {MAX_LINK_MEASURE} {to}", clip(tok)))
    })
}

/// The coordinates, or the error `missing(node, listed)` for the first node not listed.
fn complete(
    coords: Vec<Option<(f64, f64, usize)>>,
    missing: impl FnOnce(usize, usize) -> Error,
) -> Result<Vec<(f64, f64)>, Error> {
    if let Some(i) = coords.iter().position(Option::is_none) {
        let listed = coords.iter().filter(|c| c.is_some()).count();
        return Err(missing(i + 1, listed));
    }
    Ok(coords.into_iter().flatten().map(|(x, y, _)| (x, y)).collect())
}
