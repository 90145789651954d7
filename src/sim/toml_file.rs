//! TOML documents (scenario and grid files) read with messages that name the file, the line and the
//! column of the first problem.

use crate::Error;
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parses `text`, the contents of `path`, as a `T` (a leading UTF-8 byte-order mark is skipped).
///
/// # Errors
/// An [`Error::Document`] naming the file, the field where serde knows it, the line and column, and the
/// problem (a syntax error, an
/// unknown field, a value of the wrong type).
pub fn parse_toml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    serde_path_to_error::deserialize(toml::Deserializer::new(text)).map_err(|e| {
        // The field's path (`fleet.capacity`) where serde knows it: a type error's message lacks it.
        let field = Some(e.path().to_string()).filter(|f| f != "." && f != "?");
        let e = e.into_inner();
        let at = e.span().map(|s| {
            let before = &text[..s.start.min(text.len())];
            (before.matches('\n').count() + 1, before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1)
        });
        Error::Document {
            path: path.into(),
            field: match (field, at) {
                (None, None) => "(document)".into(),
                (None, Some((line, col))) => format!("line {line}, column {col}"),
                (Some(f), None) => f,
                (Some(f), Some((line, col))) => format!("{f} (line {line}, column {col})"),
            },
            msg: crate::error::clip_middle(e.message()),
        }
    })
}
