//! The fleet-size-curve report of a sweep (`ridematch report fleet DIR`): per setting of
//! [`crate::study::fleet_curves`] a table (`fleet-NAME.csv`, `fleet-NAME.md`) of every indicator's mean
//! and 95 % half-width over seeds against fleet size, per algorithm, with the runs cut, failed or
//! capped per point; figures of service rate, wait and detour and (log y) computation time per update
//! against fleet size, one line per algorithm with its 95 % band (`fleet-NAME-*.svg`, `.png`); and
//! `README.md` tying them together. The same records give the same bytes.

use super::figures::{self, LineChart, Style};
use super::sweep::{Manifest, RUNS_DIR, SWEEP_FORMAT};
use super::table::{cell, Table};
use crate::io::write_atomic;
use crate::study::fleet_curves::{describe, fleet_curves, Curve, CurveKey, Setting, INDICATORS};
use crate::study::paper_claims::fmt_ci;
use crate::study::paper_stats::{run_issues, Indicator, RunIssue};
use crate::study::sweep::RunRecord;
use crate::Error;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The README's first line; a README.md in the output folder that does not start with it belongs to
/// another report and is not overwritten.
pub const README_TITLE: &str = "# Fleet-size curves";

/// The figures of a setting: file suffix, indicator, log y axis.
const FIGURES: [(&str, Indicator, bool); 4] = [
    ("service-rate", Indicator::ServiceRatePct, false),
    ("wait", Indicator::WaitMin, false),
    ("detour", Indicator::DetourMin, false),
    ("computation-time", Indicator::ComputationTimeS, true),
];

/// What [`write_fleet_report`] produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FleetReport {
    /// The settings with their curves.
    pub settings: Vec<Setting>,
    /// Runs that hit the time cap, had updates cut, or solver failures.
    pub run_issues: Vec<RunIssue>,
    /// The files written, sorted.
    pub files: Vec<PathBuf>,
    /// Why the figures were not drawn (no font), if so.
    pub figure_note: Option<String>,
}

/// The finished runs of the sweep folder `dir`.
///
/// # Errors
/// Bad input naming `dir`: no such folder, no `sweep.json` (not a sweep folder), a manifest of another
/// format, or no finished run; a run folder that cannot be read.
pub fn read_sweep(dir: &Path) -> Result<Vec<RunRecord>, Error> {
    let bad = |msg: &str| Err(Error::invalid(dir.display().to_string(), msg.to_string()));
    if !dir.is_dir() {
        return bad("no such folder");
    }
    let manifest = dir.join("sweep.json");
    if !manifest.is_file() {
        return bad("not a sweep folder (no sweep.json; `ridematch sweep --out` makes one)");
    }
    let m: Manifest = crate::io::read_json(&manifest)?;
    if m.format != SWEEP_FORMAT {
        return Err(Error::invalid("format", format!("expected '{SWEEP_FORMAT}'")).in_file(&manifest));
    }
    let records = super::sweep::load_records(dir)?;
    if records.is_empty() {
        return bad(&format!("no finished run in {RUNS_DIR}/"));
    }
    Ok(records)
}

/// Refuses to write into `out` when its `README.md` is another report's (it does not start with
/// [`README_TITLE`]).
///
/// # Errors
/// Bad input naming the README.
pub fn check_out(out: &Path) -> Result<(), Error> {
    let readme = out.join("README.md");
    match std::fs::read_to_string(&readme) {
        Ok(text) if !text.starts_with(README_TITLE) => Err(Error::invalid(
            readme.display().to_string(),
            "is another report's README: give another --out".to_string(),
        )),
        _ => Ok(()),
    }
}

/// Writes the report of `records` into the existing folder `out` (the caller stages it, see
/// [`crate::io::write_dir`]). Figures that cannot be drawn (no font) are skipped, the reason returned
/// and written in the README; every other file is always written.
///
/// # Errors
/// A file that cannot be written, naming it.
pub fn write_fleet_report(records: &[RunRecord], out: &Path) -> Result<FleetReport, Error> {
    let settings = fleet_curves(records);
    let issues = run_issues(records);
    let palette = palette(&settings);
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), Error> {
        let path = out.join(name);
        write_atomic(&path, bytes)?;
        files.push(path);
        Ok(())
    };
    let mut tables = Vec::new();
    for s in &settings {
        let (csv, md) = (csv_table(s), md_table(s));
        put(&format!("fleet-{}.csv", s.name), csv.csv().as_bytes())?;
        put(&format!("fleet-{}.md", s.name), md.markdown().as_bytes())?;
        tables.push(md);
    }
    let charts: Vec<(String, LineChart)> = settings
        .iter()
        .flat_map(|s| {
            FIGURES
                .iter()
                .map(|&(suffix, ind, log_y)| (format!("fleet-{}-{suffix}", s.name), chart(s, ind, log_y, &palette)))
        })
        .collect();
    let (figs, figure_note) = figures::write_all(out, &charts);
    put("README.md", readme(records, &settings, &tables, &issues, figure_note.as_deref()).as_bytes())?;
    files.extend(figs);
    files.sort();
    Ok(FleetReport { settings, run_issues: issues, files, figure_note })
}

/// The curves' keys over every setting, sorted: a curve's colour is its key's position, the same in
/// every figure.
fn palette(settings: &[Setting]) -> Vec<CurveKey> {
    let mut keys: Vec<_> = settings.iter().flat_map(|s| s.curves.iter().map(Curve::key)).collect();
    keys.sort();
    keys.dedup();
    keys
}

fn seeds_text(seeds: &[u64]) -> String {
    seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(" ")
}

/// One row per curve and fleet size: per indicator `_mean` and `_ci95` (empty for one run), the runs
/// cut, failed and capped.
fn csv_table(s: &Setting) -> Table {
    let mut header: Vec<String> =
        ["setting", "algorithm", "label", "options", "fleet", "runs", "seeds"].iter().map(|h| h.to_string()).collect();
    header.extend(INDICATORS.iter().flat_map(|i| [format!("{}_mean", i.key()), format!("{}_ci95", i.key())]));
    header.extend(["runs_cut", "runs_failed", "runs_time_cap"].map(String::from));
    let mut t = Table { header, rows: Vec::new() };
    for c in &s.curves {
        for p in &c.points {
            let mut row = vec![
                s.name.clone(),
                c.algorithm.clone(),
                c.label.clone(),
                c.options.join(" "),
                p.fleet.to_string(),
                p.runs.len().to_string(),
                seeds_text(&p.seeds),
            ];
            row.extend(p.stats.iter().flat_map(|m| [cell(m.map(|m| m.mean)), cell(m.and_then(|m| m.half_width))]));
            row.extend([p.runs_cut, p.runs_failed, p.runs_time_cap].map(|n| n.to_string()));
            t.push(row);
        }
    }
    t
}

/// `mean ± half-width` cells, and the runs cut / failed / capped.
fn md_table(s: &Setting) -> Table {
    let mut header: Vec<String> = vec!["algorithm".into(), "fleet".into(), "runs".into()];
    header.extend(INDICATORS.iter().map(|i| i.label().to_string()));
    header.push("cut / failed / time cap".into());
    let mut t = Table { header, rows: Vec::new() };
    for c in &s.curves {
        for p in &c.points {
            let mut row = vec![c.name(), p.fleet.to_string(), p.runs.len().to_string()];
            row.extend(
                INDICATORS.iter().zip(&p.stats).map(|(i, m)| m.map_or_else(|| "–".into(), |m| fmt_ci(&m, i.digits()))),
            );
            row.push(format!("{} / {} / {}", p.runs_cut, p.runs_failed, p.runs_time_cap));
            t.push(row);
        }
    }
    t
}

/// `ind` against fleet size, one line per curve with its 95 % band (none where every point has one run).
fn chart(s: &Setting, ind: Indicator, log_y: bool, palette: &[CurveKey]) -> LineChart {
    let mut c = LineChart {
        title: format!("{}: {} (mean ± 95 % CI)", s.name, ind.label()),
        x_label: "fleet size (vehicles)".into(),
        y_label: if log_y { format!("{}, log scale", ind.label()) } else { ind.label().to_string() },
        log_y,
        markers: true,
        ..LineChart::default()
    };
    for curve in &s.curves {
        let pts: Vec<(f64, f64, f64)> =
            curve.points.iter().filter_map(|p| Some((p.fleet as f64, p.get(ind)?.mean, p.get(ind)?.hw()))).collect();
        if pts.is_empty() {
            continue;
        }
        let band = if pts.iter().any(|&(_, _, h)| h > 0.0) {
            pts.iter().map(|&(x, y, h)| (x, y - h, y + h)).collect()
        } else {
            Vec::new()
        };
        c.series.push((curve.name(), pts.iter().map(|&(x, y, _)| (x, y)).collect()));
        c.styles.push(Style { color: palette.iter().position(|k| *k == curve.key()), band, ..Style::default() });
    }
    c
}

fn readme(
    records: &[RunRecord],
    settings: &[Setting],
    tables: &[Table],
    issues: &[RunIssue],
    figure_note: Option<&str>,
) -> String {
    let mut s = format!("{README_TITLE}\n\n");
    s.push_str(&format!(
        "{} finished runs in {} setting(s); ridematch {}. A setting is the runs whose scenarios are equal once \
         the name, the seed, the fleet size and the matcher are set aside; it is named after its scenario names \
         with the `fleetN` token removed (`SETTING-fleetN`, e.g. `anaheim-fleet200` → `anaheim`), or `setting-K` \
         when that does not name it alone. Each cell is the mean over the point's runs (its seeds) with the \
         half-width of the 95 % confidence interval, `t(0.975, n − 1) · s / √n` (none for one run, marked `(1 \
         seed)`); the figures draw the means as lines and the intervals as shaded bands. The computation time \
         is the matcher's cost-calculation plus solution time per update with an open request (wall clock, so \
         it depends on the machine and its load).\n\n",
        records.len(),
        settings.len(),
        env!("CARGO_PKG_VERSION")
    ));
    if let Some(n) = figure_note {
        s.push_str(&format!("Figures not drawn: {n}\n\n"));
    }
    for (setting, table) in settings.iter().zip(tables) {
        s.push_str(&format!("## {}\n\n", setting.name));
        let names = setting.scenario_names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
        let fleets = setting.fleets.iter().map(usize::to_string).collect::<Vec<_>>().join(", ");
        let mut d = Table::new(&["", ""]);
        d.push(vec!["scenarios".into(), names]);
        d.push(vec!["fleet sizes".into(), fleets]);
        for (k, v) in describe(&setting.scenario, setting.requests_csv.as_ref()) {
            d.push(vec![k, v]);
        }
        s.push_str(&d.markdown());
        s.push_str(&format!(
            "\n`cut / failed / time cap`: the point's runs with an update cut by a limit, with an update whose \
             matcher could not run (the status quo kept), that ended at the time cap. The same table with \
             separate columns: [`fleet-{0}.csv`](fleet-{0}.csv).\n\n{1}\n",
            setting.name,
            table.markdown()
        ));
        if figure_note.is_none() {
            for (suffix, _, _) in FIGURES {
                let f = format!("fleet-{}-{suffix}", setting.name);
                s.push_str(&format!("![{f}]({f}.svg) ([PNG]({f}.png))\n\n"));
            }
        }
        let mine: Vec<&RunIssue> = issues
            .iter()
            .filter(|i| setting.curves.iter().any(|c| c.points.iter().any(|p| p.runs.contains(&i.id))))
            .collect();
        s.push_str("Runs cut, failed or capped:");
        if mine.is_empty() {
            s.push_str(" none.\n\n");
        } else {
            s.push_str("\n\n");
            for i in mine {
                s.push_str(&format!("- `{}`: {}\n", i.id, i.what.join("; ")));
            }
            s.push('\n');
        }
    }
    s.push_str(
        "## Files\n\n- `fleet-SETTING.csv`, `fleet-SETTING.md`: the tables (CSV: `_mean`, `_ci95` per indicator).\n\
         - `fleet-SETTING-{service-rate,wait,detour,computation-time}.{svg,png}`: the figures.\n\n\
         Made by `ridematch report fleet DIR [--out OUT]` from the sweep folder's finished runs alone.\n",
    );
    s
}
