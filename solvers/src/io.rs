//! Parsers for instance files — the only module of the crate that reads files.
//!
//! - OR-Library dense assignment (`assignNNN.txt`, Beasley 1990): `n`, then `n·n` integer costs, row-major,
//!   whitespace separated (line breaks anywhere).
//! - OR-Library sparse assignment (`assignpNNNN.txt`): `n`, then `i j c` triples, 1-based; absent pairs are
//!   forbidden.
//! - Weighted edge list: first line `n m`, then `m` lines `u v w` (0-based vertices, integer weights).
//!
//! Every problem is an [`SolverError::Parse`] naming the 1-based line (or [`SolverError::Io`]); nothing panics.
//!
//! A size header never drives an allocation by itself: a dense size must be at most [`MAX_DENSE`], a
//! sparse size or a vertex count at most [`MAX_SIZE`] (rows and vertices cost memory in the solvers
//! whether or not the file mentions them), and costs and edges are reserved only up to what the file can
//! hold (every number takes at least two bytes with its separator), growing as the data arrives; a
//! header that promises more than the file gives is a "file ends early" error at the last line.

use crate::assignment::{cost_limit, SparseCosts};
use crate::error::{Result, SolverError};
use crate::matching::{weight_limit, WeightedGraph};
use std::num::IntErrorKind;
use std::path::Path;

/// A dense square assignment instance as read from a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DenseAssignment {
    /// Number of rows (= columns).
    pub n: usize,
    /// Row-major `n × n` costs.
    pub costs: Vec<i64>,
}

/// Whitespace tokens with their 1-based line numbers.
struct Tokens<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: Option<(usize, std::str::SplitAsciiWhitespace<'a>)>,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Self { lines: text.lines().enumerate(), current: None, last_line: 0 }
    }

    fn next_token(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some((line, words)) = &mut self.current {
                if let Some(w) = words.next() {
                    return Some((*line, w));
                }
            }
            let (i, l) = self.lines.next()?;
            self.last_line = i + 1;
            self.current = Some((i + 1, l.split_ascii_whitespace()));
        }
    }

    /// Next integer; `what` names the expected field in the error.
    fn int(&mut self, what: &str) -> Result<(usize, i64)> {
        let Some((line, tok)) = self.next_token() else {
            return Err(SolverError::Parse {
                line: self.last_line,
                message: format!("file ends early: expected {what}"),
            });
        };
        parse_int(line, tok, what).map(|v| (line, v))
    }
}

/// At most 60 characters of a token, for messages.
fn clip(tok: &str) -> String {
    match tok.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &tok[..i]),
        None => tok.to_string(),
    }
}

fn parse_int(line: usize, tok: &str, what: &str) -> Result<i64> {
    tok.parse::<i64>().map_err(|e| SolverError::Parse {
        line,
        message: match e.kind() {
            IntErrorKind::PosOverflow | IntErrorKind::NegOverflow => format!("{what} `{}` overflows i64", clip(tok)),
            _ => format!("{what} `{}` is not an integer", clip(tok)),
        },
    })
}

fn size(line: usize, value: i64, what: &str, max: usize) -> Result<usize> {
    if value < 0 {
        return Err(SolverError::Parse { line, message: format!("{what} {value} is negative") });
    }
    if value as u64 > max as u64 {
        return Err(SolverError::Parse { line, message: format!("{what} {value} is too large (limit {max})") });
    }
    Ok(value as usize)
}

fn bounded(line: usize, value: i64, limit: i64, what: &str) -> Result<i64> {
    if value.unsigned_abs() > limit.unsigned_abs() {
        return Err(SolverError::Parse {
            line,
            message: format!("{what} {value} exceeds the supported magnitude {limit}"),
        });
    }
    Ok(value)
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| SolverError::Io { path: path.display().to_string(), message: e.to_string() })
}

fn no_trailing(tokens: &mut Tokens<'_>) -> Result<()> {
    match tokens.next_token() {
        None => Ok(()),
        Some((line, tok)) => {
            Err(SolverError::Parse { line, message: format!("unexpected extra content `{}`", clip(tok)) })
        }
    }
}

/// Largest dense size accepted (about 8 GiB of costs): a size beyond it is a corrupt header.
pub const MAX_DENSE: usize = 1 << 15;
/// Largest sparse size `n` and vertex count `n` accepted from a file header: rows or vertices the file
/// never mentions still cost memory in the solvers (about 130 bytes per vertex in the matching code), so a
/// header beyond a million is taken as corrupt.
pub const MAX_SIZE: usize = 1_000_000;

/// The most numbers a text of `bytes` bytes can hold: each takes at least two bytes with its separator.
/// Vectors are reserved up to this, never up to what a header promises, and grow as data arrives.
fn room(bytes: usize) -> usize {
    bytes.div_ceil(2)
}

/// Parses an OR-Library dense assignment file. Complexity O(file length).
///
/// # Errors
/// [`SolverError::Parse`] naming the line: missing or negative size, a non-integer, an overflowing or
/// out-of-range cost, too few or too many numbers.
///
/// # Example
/// ```
/// let d = ridematch_solvers::io::parse_orlib_dense("2\n 1 2\n 3 4\n").unwrap();
/// assert_eq!((d.n, d.costs), (2, vec![1, 2, 3, 4]));
/// ```
pub fn parse_orlib_dense(text: &str) -> Result<DenseAssignment> {
    let mut t = Tokens::new(text);
    let (line, n) = t.int("the size n")?;
    let n = size(line, n, "size n", MAX_DENSE)?;
    let limit = cost_limit(n, n);
    let mut costs = Vec::with_capacity((n * n).min(room(text.len())));
    for k in 0..n * n {
        let (line, c) = t.int(&format!("cost {} of {} (row {}, column {})", k + 1, n * n, k / n + 1, k % n + 1))?;
        costs.push(bounded(line, c, limit, "cost")?);
    }
    no_trailing(&mut t)?;
    Ok(DenseAssignment { n, costs })
}

/// Reads and parses an OR-Library dense assignment file ([`parse_orlib_dense`]).
///
/// # Errors
/// [`SolverError::Io`] when the file cannot be read; otherwise as [`parse_orlib_dense`].
pub fn read_orlib_dense(path: &Path) -> Result<DenseAssignment> {
    parse_orlib_dense(&read(path)?)
}

/// Parses an OR-Library sparse assignment file into an `n × n` [`SparseCosts`] (1-based `i j c` triples;
/// repeated pairs keep the cheapest cost). Complexity O(file length + E log E).
///
/// # Errors
/// [`SolverError::Parse`] naming the line: missing or negative size, a non-integer, an index outside
/// `1..=n`, an overflowing or out-of-range cost, a truncated last triple.
pub fn parse_orlib_sparse(text: &str) -> Result<SparseCosts> {
    let mut t = Tokens::new(text);
    let (line, n) = t.int("the size n")?;
    let n = size(line, n, "size n", MAX_SIZE)?;
    let limit = cost_limit(n, n);
    let mut triples = Vec::new();
    while let Some((line, tok)) = t.next_token() {
        let i = parse_int(line, tok, "row index")?;
        let (line_j, j) = t.int("a column index (truncated triple)")?;
        let (line_c, c) = t.int("a cost (truncated triple)")?;
        let index = |line: usize, v: i64, what: &str| -> Result<usize> {
            if v < 1 || v as u64 > n as u64 {
                return Err(SolverError::Parse { line, message: format!("{what} {v} is outside 1..={n}") });
            }
            Ok(v as usize - 1)
        };
        triples.push((
            index(line, i, "row index")?,
            index(line_j, j, "column index")?,
            bounded(line_c, c, limit, "cost")?,
        ));
    }
    SparseCosts::from_triples(n, n, &triples)
}

/// Reads and parses an OR-Library sparse assignment file ([`parse_orlib_sparse`]).
///
/// # Errors
/// [`SolverError::Io`] when the file cannot be read; otherwise as [`parse_orlib_sparse`].
pub fn read_orlib_sparse(path: &Path) -> Result<SparseCosts> {
    parse_orlib_sparse(&read(path)?)
}

/// Parses a weighted edge list: `n m`, then `m` lines `u v w` (0-based). Complexity O(file length).
///
/// # Errors
/// [`SolverError::Parse`] naming the line: a missing or negative `n` or `m`, a non-integer, a vertex outside
/// `0..n`, a self-loop, an overflowing or out-of-range weight, fewer or more than `m` edges.
///
/// # Example
/// ```
/// let g = ridematch_solvers::io::parse_edge_list("3 2\n0 1 4\n1 2 5\n").unwrap();
/// assert_eq!(g.edges().collect::<Vec<_>>(), vec![(0, 1, 4), (1, 2, 5)]);
/// ```
pub fn parse_edge_list(text: &str) -> Result<WeightedGraph> {
    let mut t = Tokens::new(text);
    let (line, n) = t.int("the vertex count n")?;
    let n = size(line, n, "vertex count n", MAX_SIZE)?;
    let (line, m) = t.int("the edge count m")?;
    let m = size(line, m, "edge count m", usize::MAX)?;
    let limit = weight_limit(n);
    let mut edges = Vec::with_capacity(m.min(room(text.len()) / 3));
    for k in 0..m {
        let mut vertex = |what: &str| -> Result<(usize, usize)> {
            let (line, v) = t.int(&format!("{what} of edge {} of {m}", k + 1))?;
            if v < 0 || v as u64 >= n as u64 {
                return Err(SolverError::Parse { line, message: format!("vertex {v} is outside 0..{n}") });
            }
            Ok((line, v as usize))
        };
        let (line, u) = vertex("first vertex")?;
        let (_, v) = vertex("second vertex")?;
        if u == v {
            return Err(SolverError::Parse { line, message: format!("self-loop at vertex {u}") });
        }
        let (line, w) = t.int(&format!("weight of edge {} of {m}", k + 1))?;
        edges.push((u, v, bounded(line, w, limit, "weight")?));
    }
    no_trailing(&mut t)?;
    WeightedGraph::new(n, &edges)
}

/// Reads and parses a weighted edge list ([`parse_edge_list`]).
///
/// # Errors
/// [`SolverError::Io`] when the file cannot be read; otherwise as [`parse_edge_list`].
pub fn read_edge_list(path: &Path) -> Result<WeightedGraph> {
    parse_edge_list(&read(path)?)
}
