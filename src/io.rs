//! Reading and writing files: instances, solutions, any JSON document. Errors name the file and the
//! field (with line and column); a file is written to a temporary name and renamed into place, so a
//! failed write leaves nothing half-written.

use crate::model::{Instance, InstanceFile, Solution};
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
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        Error::Document {
            path: path.into(),
            // `?` is serde_path_to_error's "position unknown" (e.g. a syntax error between fields).
            field: if field == "." || field == "?" { "(document)".into() } else { field },
            msg: format!("{inner}{}", non_number_hint(text, &inner)),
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

/// Builds the free-flow oracle of a NET spec.
pub fn oracle_for(spec: &str) -> Result<Arc<TravelTimes>, Error> {
    let net = NetSpec::parse(spec)?.load()?;
    Ok(Arc::new(TravelTimes::free_flow(&net.network)?))
}

/// Reads and validates an instance file, building its network's oracle.
///
/// # Errors
/// Any problem, with the file's name in front.
pub fn load_instance(path: &Path) -> Result<Instance, Error> {
    let file: InstanceFile = read_json(path)?;
    let oracle = oracle_for(&file.network).map_err(|e| e.in_file(path))?;
    Instance::new(file, oracle).map_err(|e| e.in_file(path))
}

/// Reads a solution file (its shape only; [`crate::check::check_solution`] checks the content).
pub fn load_solution(path: &Path) -> Result<Solution, Error> {
    read_json(path)
}
