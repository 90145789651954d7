//! Reading and writing files: instances, solutions, any JSON document. Errors name the file and the
//! field (with line and column); a file is written to a temporary name and renamed into place, so a
//! failed write leaves nothing half-written, and a set of files (a study's folder) is written into a
//! staging folder and moved into place only when every file was written ([`write_dir`]).
//!
//! A UTF-8 byte-order mark at the start of a JSON file is skipped.

use crate::model::{Instance, InstanceFile, Seconds, Solution, MAX_LINK_TIME_S, SOLUTION_FORMAT, SOLUTION_VERSION};
use crate::network::{NetSpec, TravelTimes};
use crate::Error;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

/// Reads a JSON document of type `T`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::Document`] naming the field path (e.g.
/// `requests[3].latest_arrival`), line and column of the first problem.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
    parse_json(path, &text)
}

/// Parses `text` (the contents of `path`) as a JSON document of type `T`.
pub fn parse_json<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        Error::Document {
            path: path.into(),
            // `?` is serde_path_to_error's "position unknown" (e.g. a syntax error between fields).
            field: if field == "." || field == "?" { "(document)".into() } else { field },
            msg: format!("{}{}", crate::error::clip_middle(&inner.to_string()), non_number_hint(text, &inner)),
        }
    })?;
    de.end().map_err(|e| Error::Document { path: path.into(), field: "(document)".into(), msg: e.to_string() })?;
    Ok(value)
}

/// A hint when a syntax error sits on `NaN` or `Infinity`, which JSON does not have.
fn non_number_hint(text: &str, e: &serde_json::Error) -> &'static str {
    if !e.is_syntax() || e.line() == 0 || e.column() == 0 {
        return "";
    }
    let rest = text.lines().nth(e.line() - 1).and_then(|l| l.get(e.column() - 1..)).unwrap_or("");
    let rest = rest.trim_start_matches(['-', '+']);
    if ["NaN", "nan", "Infinity", "inf"].iter().any(|w| rest.starts_with(w)) {
        " (JSON has no NaN or infinity: write a finite number)"
    } else {
        ""
    }
}

/// Writes `value` as pretty JSON with a final newline, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), Error> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|e| Error::invalid(path.display().to_string(), e.to_string()))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let io = |source| Error::Io { path: path.into(), source };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| Error::invalid(path.display().to_string(), "not a file name"))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Rows as CSV bytes: a header from the row type's field names, then one record per row, quoted where
/// needed (RFC 4180), `\n` line ends. Every CSV file the toolkit writes goes through it or through
/// [`csv_records`]. `name` (the file's name) says which table in an error.
///
/// # Errors
/// A row the `csv` crate cannot write (a nested field: a bug), as an internal error.
pub fn csv_bytes<T: Serialize>(name: &str, rows: &[T]) -> Result<Vec<u8>, Error> {
    let fail = |e: &dyn std::fmt::Display| Error::internal(name.to_string(), e.to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| fail(&e))?;
    }
    w.into_inner().map_err(|e| fail(&e))
}

/// A header and rows of text cells as CSV bytes, as [`csv_bytes`] writes them (rows may differ in
/// length from the header).
///
/// # Errors
/// None in practice (the writer writes to memory); an internal error naming `name` otherwise.
pub fn csv_records<R: AsRef<[String]>>(name: &str, header: &[&str], rows: &[R]) -> Result<Vec<u8>, Error> {
    let fail = |e: &dyn std::fmt::Display| Error::internal(name.to_string(), e.to_string());
    let mut w = csv::WriterBuilder::new().flexible(true).from_writer(Vec::new());
    w.write_record(header).map_err(|e| fail(&e))?;
    for r in rows {
        w.write_record(r.as_ref()).map_err(|e| fail(&e))?;
    }
    w.into_inner().map_err(|e| fail(&e))
}

/// Every link of `net` as CSV `from,to,length_m,free_flow_s` (0-based node indices), in link order:
/// `ridematch network --links-csv`.
///
/// # Errors
/// As [`csv_bytes`].
pub fn links_csv(net: &crate::network::RoadNetwork) -> Result<Vec<u8>, Error> {
    #[derive(Serialize)]
    struct Row {
        from: usize,
        to: usize,
        length_m: crate::units::Metres,
        free_flow_s: Seconds,
    }
    let rows: Vec<Row> = net
        .links()
        .map(|(_, from, to, link)| Row {
            from: from.index(),
            to: to.index(),
            length_m: link.length_m,
            free_flow_s: link.free_flow_s,
        })
        .collect();
    csv_bytes("links CSV", &rows)
}

/// Builds the free-flow oracle of a NET spec.
pub fn oracle_for(spec: &str) -> Result<Arc<TravelTimes>, Error> {
    let net = NetSpec::parse(spec)?.load()?;
    Ok(Arc::new(net.oracle()?))
}

/// Builds the oracle of NET spec `spec` under `times`, one time per link in
/// [`crate::network::RoadNetwork::links`] order (an instance file's `link_times_s`): with
/// [`TravelTimes::build`] when given, else the free-flow oracle. For the simulator, which rebuilds its
/// oracle from link-time estimates, and for [`load_instance`].
///
/// Complexity: that of [`TravelTimes::build`], `O(n · m log n)`, plus `O(m)` for the checks.
///
/// # Errors
/// [`Error::Invalid`] under the instance file's field names: `network` for a bad spec, a network that
/// cannot be loaded or whose free-flow paths overflow (the network's own message after it);
/// `link_times_s` for a count other than the network's link count (`838 times for 839 links of network
/// 'downtown'`) or, under these times, a shortest path too long for the oracle's tables; `link_times_s[i]`
/// for a time below 0 or above [`MAX_LINK_TIME_S`] (every such time is listed, in an [`Error::Many`]).
///
/// ```
/// use ridematch::io::oracle_with_link_times;
/// use ridematch::model::NodeId;
/// let slow = oracle_with_link_times("grid:1x3", Some(&[50, 50, 50, 50])).unwrap();
/// assert_eq!(slow.tt(NodeId(0), NodeId(2)), Some(100));
/// let e = oracle_with_link_times("grid:1x3", Some(&[50])).unwrap_err();
/// assert_eq!(e.to_string(), "link_times_s: 1 times for 4 links of network 'grid:1x3'");
/// ```
pub fn oracle_with_link_times(spec: &str, times: Option<&[Seconds]>) -> Result<Arc<TravelTimes>, Error> {
    let network = |e: Error| Error::invalid("network", e.to_string());
    let loaded = NetSpec::parse(spec).and_then(|s| s.load()).map_err(network)?;
    let Some(times) = times else {
        return loaded.oracle().map(Arc::new).map_err(network);
    };
    let links = loaded.network.link_count();
    if times.len() != links {
        let msg = format!("{} times for {links} links of network '{}'", times.len(), crate::error::clip(spec));
        return Err(Error::invalid("link_times_s", msg));
    }
    let out_of_range = times.iter().enumerate().filter(|(_, t)| !(0..=MAX_LINK_TIME_S).contains(*t));
    Error::from_problems(
        out_of_range
            .map(|(i, t)| {
                let why = if *t < 0 { "is negative" } else { "is over a day" };
                Error::invalid(format!("link_times_s[{i}]"), format!("{t} s {why} (0 to {MAX_LINK_TIME_S} s)"))
            })
            .collect(),
    )?;
    TravelTimes::build(&loaded.network, times).map(Arc::new).map_err(|e| match e {
        e @ Error::PathOverflow { .. } => {
            Error::invalid("link_times_s", format!("under these times, {}", loaded.name_path_overflow(e)))
        }
        e => network(e),
    })
}

/// Reads and validates an instance file, building its oracle from its `link_times_s` when it has them
/// ([`oracle_with_link_times`]), else the free-flow oracle of its network.
///
/// # Errors
/// Any problem, with the file's name in front.
pub fn load_instance(path: &Path) -> Result<Instance, Error> {
    let file: InstanceFile = read_json(path)?;
    // The network's own error may name a TNTP file or folder; the instance file and field come first.
    let oracle = oracle_with_link_times(&file.network, file.link_times_s.as_deref()).map_err(|e| e.in_file(path))?;
    Instance::new(file, oracle).map_err(|e| e.in_file(path))
}

/// Reads a solution file: its shape, its `format` and its `version` (a file that is not a solution of
/// this version is bad input); [`crate::check::check_solution`] checks the content.
///
/// The format and version are read first, so that a file of another version is refused by its
/// version (version 1 lacked the required `termination`), not by a field it lacks.
pub fn load_solution(path: &Path) -> Result<Solution, Error> {
    /// The two fields every solution version has.
    #[derive(serde::Deserialize)]
    struct Header {
        format: String,
        version: u32,
    }
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
    let header: Header = parse_json(path, &text)?;
    let field = |field: &str, msg: String| Error::Document { path: path.into(), field: field.into(), msg };
    if header.format != SOLUTION_FORMAT {
        return Err(field(
            "format",
            format!("expected '{SOLUTION_FORMAT}', found '{}'", crate::error::clip(&header.format)),
        ));
    }
    if header.version != SOLUTION_VERSION {
        let why = if header.version == 1 {
            " (version 1 has no `termination`: solve the batch again to write the current version)"
        } else {
            ""
        };
        return Err(field(
            "version",
            format!("this build reads version {SOLUTION_VERSION}, found {}{why}", header.version),
        ));
    }
    parse_json(path, &text)
}

/// Writes a set of files into folder `dir` as one: `write` is called with a fresh staging folder beside
/// `dir` (`.NAME.staging-PID` in `dir`'s parent) and writes every file there; only when it succeeds is
/// every staged path checked against `dir` (a staged file whose target is a folder, or a staged folder
/// whose target is a file, is refused) and then moved into place. When `dir` does not exist the staging
/// folder is renamed to it in one step; otherwise each file is renamed into `dir`, after every check
/// passed. On any failure the staging folder is removed and `dir` is left as it was.
///
/// Returns `write`'s value and the final paths of the files moved, sorted.
///
/// # Errors
/// `write`'s error, or an [`Error::Io`] / [`Error::Invalid`] naming the path that cannot be written.
pub fn write_dir<T>(
    dir: &Path,
    write: impl FnOnce(&Path) -> Result<T, Error>,
) -> Result<(T, Vec<std::path::PathBuf>), Error> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    // `.`, `..` or `x/..` have no name of their own: take the folder they stand for.
    let resolved;
    let dir = if dir.file_name().is_none() {
        resolved = dir.canonicalize().map_err(io(dir))?;
        resolved.as_path()
    } else {
        dir
    };
    let name = dir.file_name().ok_or_else(|| Error::invalid(dir.display().to_string(), "not a folder name"))?;
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if dir.exists() && !dir.is_dir() {
        return Err(Error::invalid(dir.display().to_string(), "exists and is not a folder"));
    }
    std::fs::create_dir_all(parent).map_err(io(parent))?;
    let staging = parent.join(format!(".{}.staging-{}", name.to_string_lossy(), std::process::id()));
    // The staging folder is ours, not the user's: a failure in it is said of `dir` and its files.
    let as_target = |e: Error| match e {
        Error::Io { path, source } => match path.strip_prefix(&staging) {
            Ok(rel) if rel.as_os_str().is_empty() => Error::Io { path: dir.into(), source },
            Ok(rel) => Error::Io { path: dir.join(rel), source },
            Err(_) => Error::Io { path, source },
        },
        e => e,
    };
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(io(&staging)).map_err(as_target)?;
    }
    std::fs::create_dir(&staging).map_err(io(&staging)).map_err(as_target)?;
    let result =
        write(&staging).map_err(as_target).and_then(|value| move_into_place(&staging, dir).map(|files| (value, files)));
    if staging.exists() {
        let _ = std::fs::remove_dir_all(&staging);
    }
    result
}

/// Checks every path staged in `staging` against `dir`, then moves them there (see [`write_dir`]).
fn move_into_place(staging: &Path, dir: &Path) -> Result<Vec<std::path::PathBuf>, Error> {
    let mut staged = Vec::new();
    walk(staging, Path::new(""), &mut staged)?;
    staged.sort();
    let refuse = |target: &Path, msg: &str| Error::invalid(target.display().to_string(), msg.to_string());
    for (rel, is_dir) in &staged {
        let target = dir.join(rel);
        match std::fs::symlink_metadata(&target) {
            Ok(m) if *is_dir && !m.is_dir() => return Err(refuse(&target, "is in the way: a folder goes here")),
            Ok(m) if !*is_dir && !m.is_file() => {
                return Err(refuse(&target, "is in the way: it is not a regular file, and a file goes here"))
            }
            _ => {}
        }
    }
    let files: Vec<std::path::PathBuf> = staged.iter().filter(|(_, d)| !d).map(|(rel, _)| dir.join(rel)).collect();
    if !dir.exists() {
        std::fs::rename(staging, dir).map_err(|source| Error::Io { path: dir.into(), source })?;
        return Ok(files);
    }
    for (rel, is_dir) in &staged {
        let target = dir.join(rel);
        let done = if *is_dir { std::fs::create_dir_all(&target) } else { std::fs::rename(staging.join(rel), &target) };
        done.map_err(|source| Error::Io { path: target, source })?;
    }
    Ok(files)
}

/// Every path below `root/rel` (relative to `root`), with whether it is a folder; folders before
/// their contents.
fn walk(root: &Path, rel: &Path, out: &mut Vec<(std::path::PathBuf, bool)>) -> Result<(), Error> {
    let here = root.join(rel);
    let entries = std::fs::read_dir(&here).map_err(|source| Error::Io { path: here.clone(), source })?;
    for entry in entries {
        let entry = entry.map_err(|source| Error::Io { path: here.clone(), source })?;
        let path = rel.join(entry.file_name());
        let is_dir = entry.file_type().map_err(|source| Error::Io { path: entry.path(), source })?.is_dir();
        out.push((path.clone(), is_dir));
        if is_dir {
            walk(root, &path, out)?;
        }
    }
    Ok(())
}
