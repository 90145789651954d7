//! The crate's error type: `Err` means a call could not run. Outcomes such as "infeasible", "no
//! vehicle in reach" or "time limit reached" are data in results, never errors.
//!
//! Every error has a [`ErrorKind`]: bad input (a file, a field, an option), a solver that failed to
//! run, or an internal error (a bug caught by a check, e.g. a matcher returning an infeasible plan).
//! The command line maps them to exit codes 2, 3 and 4 ([`ErrorKind::exit_code`]).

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
    /// A solver (LP/ILP backend, assignment or matching code) could not run on a model built from valid
    /// input. Not an outcome such as a time limit, which is a status.
    #[error("{context}: solver failure: {msg}")]
    Solver {
        /// Which solve, e.g. `--algo exact` or `tu study`.
        context: String,
        /// What the solver said.
        msg: String,
    },
    /// A bug caught by a check: the code produced something its own verification refuses.
    #[error("{context}: internal error: {msg}")]
    Internal {
        /// Where, e.g. `--algo gmomatch`.
        context: String,
        /// What failed.
        msg: String,
    },
    /// A shortest path of the network is too long for the oracle's tables (a network's measures are
    /// wrong, e.g. read in the wrong unit). Node ids are 0-based.
    #[error("network: the shortest path from node {} to node {} exceeds {limit} s or {limit} m", from.0, to.0)]
    PathOverflow {
        /// Where the path starts.
        from: crate::ids::NodeId,
        /// Where it ends.
        to: crate::ids::NodeId,
        /// The largest time (s) or length (m) a path may have.
        limit: u32,
    },
    /// Several values are invalid (every problem of an instance is found at once; the message shows the
    /// first [`MAX_SHOWN_PROBLEMS`] and counts the rest).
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

/// Most problems an [`Error::Many`] shows; the rest are counted.
pub const MAX_SHOWN_PROBLEMS: usize = 20;

impl fmt::Display for Problems<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.0.len();
        write!(f, "{n} problem{}", if n == 1 { "" } else { "s" })?;
        for e in self.0.iter().take(MAX_SHOWN_PROBLEMS) {
            write!(f, "\n  - {e}")?;
        }
        if n > MAX_SHOWN_PROBLEMS {
            write!(f, "\n  ... and {} more (the first {MAX_SHOWN_PROBLEMS} shown)", n - MAX_SHOWN_PROBLEMS)?;
        }
        Ok(())
    }
}

/// What kind of failure an [`Error`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A file, field or option is wrong (or a file cannot be read or written): exit code 2.
    BadInput,
    /// A solver could not run: exit code 3.
    Solver,
    /// A bug caught by a check: exit code 4.
    Internal,
}

impl ErrorKind {
    /// The command line's exit code: 2 bad input, 3 solver failure, 4 internal error (0 is success and
    /// 1 a solution that `check` finds violations in).
    pub fn exit_code(self) -> u8 {
        match self {
            ErrorKind::BadInput => 2,
            ErrorKind::Solver => 3,
            ErrorKind::Internal => 4,
        }
    }
}

impl Error {
    /// The kind of failure; for [`Error::Many`] the most severe of its parts (internal over solver over
    /// bad input).
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Solver { .. } => ErrorKind::Solver,
            Error::Internal { .. } => ErrorKind::Internal,
            Error::InFile { source, .. } => source.kind(),
            Error::Many(all) => {
                all.iter().map(Error::kind).max_by_key(|k| k.exit_code()).unwrap_or(ErrorKind::BadInput)
            }
            Error::Io { .. }
            | Error::Parse { .. }
            | Error::Document { .. }
            | Error::Invalid { .. }
            | Error::PathOverflow { .. } => ErrorKind::BadInput,
        }
    }

    /// An [`Error::Solver`]: `context` names the solve.
    pub fn solver(context: impl Into<String>, msg: impl ToString) -> Self {
        Error::Solver { context: context.into(), msg: msg.to_string() }
    }

    /// An [`Error::Internal`]: `context` names where.
    pub fn internal(context: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Internal { context: context.into(), msg: msg.into() }
    }

    /// The same error said within `context` (a study's family and seed, say), keeping its kind and so
    /// its exit code.
    pub fn within(self, context: impl Into<String>) -> Self {
        let context = context.into();
        match self {
            Error::Solver { context: c, msg } => Error::Solver { context: format!("{context}: {c}"), msg },
            Error::Internal { context: c, msg } => Error::Internal { context: format!("{context}: {c}"), msg },
            e => Error::invalid(context, e.to_string()),
        }
    }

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

/// At most 60 characters of `s` (a value echoed from the input), for messages.
pub(crate) fn clip(s: &str) -> String {
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// `s` whole when it has at most 300 characters, else its first 200 and last 80 characters around an
/// ellipsis: for messages of a parser that quote the input, so that both the quote's start and the
/// parser's position and expectation at the end stay readable.
pub(crate) fn clip_middle(s: &str) -> String {
    let n = s.chars().count();
    if n <= 300 {
        return s.to_string();
    }
    let head: String = s.chars().take(200).collect();
    let tail: String = s.chars().skip(n - 80).collect();
    format!("{head} … {tail}")
}

/// A float for a message: as Rust prints it when moderate (`0.25`, `1800`, `-3`), in exponent form when
/// huge or tiny (`1e308`, `-2.5e-7`), never as a 309-digit number; `NaN`, `inf` and `-inf` as such.
/// Every range message that echoes a float uses it.
///
/// ```
/// assert_eq!(ridematch::short_number(1e308), "1e308");
/// assert_eq!(ridematch::short_number(-1e308), "-1e308");
/// assert_eq!(ridematch::short_number(0.25), "0.25");
/// assert_eq!(ridematch::short_number(1.5e-7), "1.5e-7");
/// ```
pub fn short_number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_stay_short() {
        for (x, text) in [
            (1e308, "1e308"),
            (-1e308, "-1e308"),
            (f64::MAX, "1.7976931348623157e308"),
            (1e15, "1e15"),
            (999_999.5, "999999.5"),
            (0.0001, "0.0001"),
            (0.00001, "1e-5"),
            (0.0, "0"),
            (-3.0, "-3"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(short_number(x), text);
        }
    }

    #[test]
    fn within_keeps_the_kind() {
        let solver = Error::solver("--algo exact", "singular matrix").within("gap study, seed 3");
        assert!(matches!(solver, Error::Solver { .. }));
        assert_eq!(solver.to_string(), "gap study, seed 3: --algo exact: solver failure: singular matrix");
        let internal = Error::internal("--algo gmomatch", "infeasible plan").within("gap study");
        assert!(matches!(internal, Error::Internal { .. }));
        let invalid = Error::invalid("--capacity", "must be at least 1").within("gap study");
        assert_eq!(invalid.to_string(), "gap study: --capacity: must be at least 1");
    }
}
