//! The crate's one error type. Outcomes of a solve (infeasible, time limit, unbounded) are statuses in the
//! result structs, never errors: an `Err` means the call could not run.

/// Everything that can make a call of this crate fail.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SolverError {
    /// An index (row, column, vertex) is outside its range.
    #[error("{what} index {index} is out of range 0..{bound}")]
    IndexOutOfRange {
        /// What the index designates ("row", "column", "vertex", ...).
        what: &'static str,
        /// The offending index.
        index: usize,
        /// The exclusive upper bound.
        bound: usize,
    },
    /// A cost or weight is too large in magnitude for exact integer arithmetic on this instance.
    #[error("cost {value} exceeds the supported magnitude {limit} for this instance size")]
    CostOutOfRange {
        /// The offending value.
        value: i64,
        /// The largest magnitude accepted.
        limit: i64,
    },
    /// Sizes that do not fit together (matrix length, vector length, ...).
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A graph edge joins a vertex to itself.
    #[error("edge {edge} is a self-loop at vertex {vertex}")]
    SelfLoop {
        /// Position of the edge in the input.
        edge: usize,
        /// The vertex.
        vertex: usize,
    },
    /// A model that cannot be built (empty group, non-finite coefficient, ...).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// A parse error in an input file: the line (1-based) and the problem.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line number (0 when the file ended early and no line is left to name).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// An LP/ILP backend failed to run (not an outcome such as infeasibility).
    #[error("solver backend failed: {0}")]
    Backend(String),
    /// An optimality certificate does not hold (a bug in a solver, reported rather than hidden).
    #[error("certificate violated: {0}")]
    CertificateViolated(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, SolverError>;
