//! `ridematch-solvers`: generic optimisation that knows nothing of rides.
//!
//! - [`assignment`]: rectangular sparse linear assignment (maximum cardinality, then minimum cost) with a
//!   dual certificate;
//! - [`matching`]: maximum-weight matching in general graphs (Edmonds' blossom algorithm), optionally among
//!   maximum-cardinality matchings;
//! - [`lp`]: LP/ILP models through good_lp (backend chosen by cargo feature: `microlp` default, `highs`)
//!   and general LPs through clarabel;
//! - [`set_packing`]: penalised set packing (groups, items, columns): parts, the lexicographic two-phase
//!   ILP, the LP relaxation, the Lagrangian bound, reduced-cost fixing and branch and bound;
//! - [`tu`]: total-unimodularity tools (Lemma-1 structure, brute-force determinants, integrality);
//! - [`io`]: parsers for OR-Library assignment files and weighted edge lists (the only module doing I/O).
//!
//! Algorithms never print or read files; outcomes (infeasible, time limit) are statuses, and
//! [`SolverError`] means a call could not run.

pub mod assignment;
pub mod error;
pub mod io;
pub mod lp;
pub mod matching;
mod radix;
pub mod set_packing;
pub mod tu;

pub use error::{Result, SolverError};

/// The crate's version, recorded in every result file next to the solver backend.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
