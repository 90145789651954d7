//! # ridematch
//!
//! A toolkit for research on dynamic many-to-one ride matching: one shared vehicle, several riders,
//! decisions every few seconds on a congested city network. Its centre is GMOMatch (Meshkani & Farooq);
//! around it stand baselines, exact optima and an independent schedule checker.
//!
//! The layers, each importing only those before it (`tests/layers.rs` checks it): [`ids`] and
//! [`units`]; [`network`] (road graphs, the travel-time oracle, generators, importers); [`model`]
//! (requests, vehicles, stops, batch instances and solutions); [`routing`] (the one schedule checker,
//! PathCost); [`batch`] (validation of an instance, batches from a live state); [`check`] (the
//! independent solution checker); [`matching`] (the matchers) and [`generate`] (seeded instance
//! generators); [`sim`] (the rolling-horizon simulation and its event log); [`io`] (files); [`study`]
//! (the gap, TU, sweep and reproduction studies, as data); [`report`] (their tables, figures and run
//! folders). Algorithms never print; files are read by the importers of [`network`], the scenario
//! loader of [`sim`] and [`io`], and written by [`io`] and [`report`].
//!
//! ```
//! use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
//! use ridematch::network::{downtown, TravelTimes};
//! use std::sync::Arc;
//!
//! let net = downtown();
//! assert_eq!((net.node_count(), net.link_count()), (268, 839));
//! let oracle = Arc::new(TravelTimes::free_flow(&net).unwrap());
//! let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform).unwrap();
//! let cfg = BatchConfig { vehicles: 5, requests: 8, enroute: 0.6, ..BatchConfig::default() };
//! let inst = generate_batch("downtown", &oracle, &sampler, &cfg).unwrap();
//! assert_eq!(inst.pool().len(), 8);
//!
//! // The status quo (every vehicle keeps its plan, no pool request served) is a valid solution.
//! let plans: Vec<_> = inst.vehicles().iter().map(|v| v.plan.clone()).collect();
//! let sol = ridematch::check::solution_from_plans(
//!     &inst, "status-quo", &plans, ridematch::routing::Holding::Own, Default::default()).unwrap();
//! assert!(sol.verified);
//! assert_eq!(sol.served_count, 0);
//! ```

pub mod batch;
pub mod check;
mod error;
pub mod generate;
pub mod ids;
pub mod io;
pub mod matching;
pub mod model;
pub mod network;
pub mod report;
pub mod routing;
pub mod sim;
pub mod study;
pub mod units;

pub use error::{short_number, Error, ErrorKind, MAX_SHOWN_PROBLEMS};
