//! A simulation run's files: `summary.json`, `updates.csv`, `requests.csv`, `vehicles.csv`, and with
//! `--events` the log `events.jsonl` from which all of them are computed (`ridematch analyze` computes
//! them again from it). Batches dumped with `--dump-batches` go to their own folder.

use crate::io::{csv_bytes, write_dir};
use crate::model::{Instance, Solution};
use crate::sim::{replay, tables, Event, Observer, Tables};
use crate::Error;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The log's file name in a run's folder.
pub const EVENTS_FILE: &str = "events.jsonl";

/// Writes `bytes` to `dir/name`.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), Error> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).map_err(|source| Error::Io { path, source })
}

/// The log as JSON lines.
///
/// # Errors
/// An event that cannot be serialised (a bug).
pub fn events_jsonl(events: &[Event]) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    for e in events {
        serde_json::to_writer(&mut out, e).map_err(|err| Error::internal(EVENTS_FILE, err.to_string()))?;
        out.push(b'\n');
    }
    Ok(out)
}

/// The files of a run computed from `events`, written into `dir` as one set (with the log itself
/// when `with_events`). Returns the tables.
///
/// # Errors
/// A log the indicators refuse, or a file that cannot be written (then `dir` is left as it was).
pub fn write_run(dir: &Path, events: &[Event], with_events: bool) -> Result<Tables, Error> {
    Ok(write_dir(dir, |staging| write_run_into(staging, events, with_events))?.0)
}

/// The files of a run written into the folder `staging` (which exists), as [`write_run`] does.
///
/// # Errors
/// A log the indicators refuse, or a file that cannot be written.
pub fn write_run_into(staging: &Path, events: &[Event], with_events: bool) -> Result<Tables, Error> {
    let t = tables(events)?;
    write(staging, "summary.json", &pretty(&t.summary)?)?;
    write(staging, "updates.csv", &csv_bytes("updates.csv", &t.updates)?)?;
    write(staging, "requests.csv", &csv_bytes("requests.csv", &t.requests)?)?;
    write(staging, "vehicles.csv", &csv_bytes("vehicles.csv", &t.vehicles)?)?;
    if with_events {
        write(staging, EVENTS_FILE, &events_jsonl(events)?)?;
    }
    Ok(t)
}

/// Reads a saved log as `(line, event)` pairs (1-based lines; blank lines skipped), naming the file
/// and line of the first line that is not an event (`PATH: line N: ...`).
///
/// # Errors
/// The file cannot be read, or a line is not an event (malformed JSON, an unknown event or field, a
/// value of the wrong type).
pub fn read_log(path: &Path) -> Result<Vec<(usize, Event)>, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map(|e| (i + 1, e)).map_err(|e| {
                Error::invalid(format!("line {}", i + 1), crate::error::clip_middle(&e.to_string())).in_file(path)
            })
        })
        .collect()
}

/// Reads a saved log and replays it ([`crate::sim::replay::replay`]) on the network of its start
/// event's scenario: the events of a log that is consistent with itself, ready for
/// [`crate::sim::tables`].
///
/// # Errors
/// As [`read_log`]; the scenario's network cannot be loaded; the first event that breaks a replay
/// rule, as `PATH: line N (event): rule`.
pub fn read_events(path: &Path) -> Result<Vec<Event>, Error> {
    let log = read_log(path)?;
    let scenario = replay::start_scenario(&log).map_err(|e| e.in_file(path))?;
    let start_line = log[0].0;
    let network = scenario
        .load_network()
        .map_err(|e| Error::invalid(format!("line {start_line} (start)"), format!("scenario: {e}")).in_file(path))?;
    let free_flow = network.oracle().map_err(|e| e.in_file(path))?;
    replay::replay(&log, &network.network, &free_flow).map_err(|e| e.in_file(path))?;
    Ok(log.into_iter().map(|(_, e)| e).collect())
}

/// Keeps every batch and its solution for `--dump-batches`, and writes them as one folder at the end:
/// `update-NNNNNN.instance.json` and `update-NNNNNN.solution.json`, re-checkable with `ridematch check`.
#[derive(Debug, Default)]
pub struct BatchDump {
    files: Vec<(String, Vec<u8>)>,
}

impl BatchDump {
    /// Writes the batches into `dir`.
    ///
    /// # Errors
    /// A file that cannot be written (then `dir` is left as it was).
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, Error> {
        Ok(write_dir(dir, |staging| self.files.iter().try_for_each(|(name, bytes)| write(staging, name, bytes)))?.1)
    }
}

impl Observer for BatchDump {
    fn batch(&mut self, update: usize, instance: &Instance, solution: &Solution) -> Result<(), Error> {
        // The batch's file carries the link times it was built with (instance version 2 under traffic).
        self.files.push((format!("update-{update:06}.instance.json"), pretty(instance.file())?));
        self.files.push((format!("update-{update:06}.solution.json"), pretty(solution)?));
        Ok(())
    }
}

/// Pretty JSON with a final newline.
pub(crate) fn pretty<T: Serialize>(value: &T) -> Result<Vec<u8>, Error> {
    let mut v = serde_json::to_vec_pretty(value).map_err(|e| Error::internal("JSON output", e.to_string()))?;
    v.push(b'\n');
    Ok(v)
}
