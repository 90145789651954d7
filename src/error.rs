//! The crate's error type: `Err` means a call could not run (bad input, I/O). Outcomes such as
//! "infeasible" or "no vehicle in reach" are data in results, never errors.

use std::fmt;
use std::path::PathBuf;

/// Why a call could not run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A text file is malformed at a line.
    #[error("{}:{line}: {msg}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The problem.
        msg: String,
    },
    /// A JSON or TOML document is malformed or of the wrong shape.
    #[error("{}: {field}: {msg}", path.display())]
    Document {
        /// The file.
        path: PathBuf,
        /// Where in the document, e.g. `requests[3].latest_arrival` (with line and column if known).
        field: String,
        /// The problem.
        msg: String,
    },
    /// A value is invalid: the field (or entity and id) and the problem.
    #[error("{field}: {msg}")]
    Invalid {
        /// Which field or entity, e.g. `request 4` or `--capacity`.
        field: String,
        /// The problem, with the offending value.
        msg: String,
    },
    /// Several values are invalid (every problem of an instance is reported at once).
    #[error("{}", Problems(.0))]
    Many(Vec<Error>),
    /// An error inside a file: the file, then the error.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error.
        source: Box<Error>,
    },
}

struct Problems<'a>(&'a [Error]);

impl fmt::Display for Problems<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} problem{}", self.0.len(), if self.0.len() == 1 { "" } else { "s" })?;
        for e in self.0 {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

impl Error {
    /// An [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), msg: msg.into() }
    }

    /// Wraps the error with the file it came from (unless it already names one).
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        match self {
            e @ (Error::Io { .. } | Error::Parse { .. } | Error::Document { .. } | Error::InFile { .. }) => e,
            e => Error::InFile { path: path.into(), source: Box::new(e) },
        }
    }

    /// `Ok(())` for no problems, the single problem, or [`Error::Many`].
    pub fn from_problems(mut problems: Vec<Error>) -> Result<(), Error> {
        match problems.len() {
            0 => Ok(()),
            1 => Err(problems.pop().expect("one problem")),
            _ => Err(Error::Many(problems)),
        }
    }
}
