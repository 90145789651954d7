//! The gap study's output directory: `summary.json` (settings, backend, version, every record and
//! aggregate), `instances.csv` (one row per instance and algorithm), `aggregates.csv`, `report.md`,
//! and the figures (SVG and PNG).

use super::figures::{self, LineChart};
use super::table::{cell, num, pct, Table};
use crate::io::{write_atomic, write_json};
use crate::study::gap::GapStudy;
use crate::Error;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Writes every file of `study` into `dir` (created if missing); returns the paths written and, when
/// figures could not be drawn (no font), why.
///
/// # Errors
/// A file that cannot be written, naming it.
pub fn write(dir: &Path, study: &GapStudy) -> Result<(Vec<PathBuf>, Option<String>), Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::invalid(dir.display().to_string(), e.to_string()))?;
    let mut written = Vec::new();
    let (figs, figure_note) = match figure_charts(study).iter().try_fold(Vec::new(), |mut acc, (stem, c)| {
        acc.extend(figures::write(c, &dir.join(stem))?);
        Ok::<_, Error>(acc)
    }) {
        Ok(f) => (f, None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    let mut summary = json!({
        "study": "optimality gap",
        "ridematch_version": env!("CARGO_PKG_VERSION"),
        "network": study.network,
        "exact_backend": study.backend,
        "config": study.config,
        "instances": study.records.len(),
        "figures": figs.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect::<Vec<_>>(),
        "figures_skipped": figure_note,
        "aggregates": study.aggregates,
        "records": study.records,
    });
    // Only a study with library-supplied matchers has the key: the CLI's summary stays as it was.
    if !study.contenders.is_empty() {
        summary["contenders"] = json!(study.contenders);
    }
    let path = dir.join("summary.json");
    write_json(&path, &summary)?;
    written.push(path);
    for (name, bytes) in [("instances.csv", instances_csv(study)?), ("aggregates.csv", aggregates_csv(study)?)] {
        let path = dir.join(name);
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    let path = dir.join("report.md");
    write_atomic(&path, markdown(study, &figs, figure_note.as_deref()).as_bytes())?;
    written.push(path);
    written.extend(figs);
    Ok((written, figure_note))
}

/// A value, or an empty cell when absent.
fn opt<T: std::fmt::Display>(x: Option<T>) -> String {
    x.map_or_else(String::new, |v| v.to_string())
}

/// A run's termination: `complete`, `proven-optimal`, or `cut:` and its limits joined by `+`.
fn termination_cell(t: &crate::model::Termination) -> String {
    use crate::model::Termination;
    let name = |v: serde_json::Value| v.as_str().unwrap_or_default().to_string();
    match t {
        Termination::Complete => "complete".into(),
        Termination::ProvenOptimal => "proven-optimal".into(),
        Termination::Cut { limits } => format!(
            "cut:{}",
            limits.iter().map(|l| name(serde_json::to_value(l).unwrap_or_default())).collect::<Vec<_>>().join("+")
        ),
    }
}

/// The reference's limit cut, as `limit@stage`, or empty.
fn cut_cell(cut: Option<&crate::matching::exact::Cut>) -> String {
    cut.map_or_else(String::new, |c| {
        let name = |v: serde_json::Value| v.as_str().unwrap_or_default().to_string();
        format!("{}@{}", name(json!(c.limit)), name(json!(c.stage)))
    })
}

fn instances_csv(study: &GapStudy) -> Result<Vec<u8>, Error> {
    let header = [
        "family",
        "seed",
        "requests",
        "reference",
        "ref_served",
        "ref_duration_s",
        "ref_drive_s",
        "ref_cut",
        "ref_time_s",
        "algorithm",
        "served",
        "duration_s",
        "drive_s",
        "verified",
        "time_s",
        "served_gap",
        "duration_gap",
        "drive_gap",
        "weighted_gap",
        "optimal",
        "time_limited",
        "termination",
    ];
    let rows = study.records.iter().flat_map(|r| {
        r.outcomes.iter().map(move |o| {
            let re = match &r.reference_reassignable {
                Some(x) if o.algorithm.starts_with("alonso-mora") => x,
                _ => &r.reference,
            };
            vec![
                r.family.clone(),
                r.seed.to_string(),
                r.requests.to_string(),
                re.kind.clone(),
                opt(re.served),
                opt(re.duration_s),
                opt(re.drive_s),
                cut_cell(re.cut.as_ref()),
                format!("{:.6}", re.time_s),
                o.algorithm.clone(),
                o.served.to_string(),
                o.duration_s.to_string(),
                o.drive_s.to_string(),
                o.verified.to_string(),
                format!("{:.6}", o.time_s),
                cell(o.served_gap),
                cell(o.duration_gap),
                cell(o.drive_gap),
                cell(o.weighted_gap),
                opt(o.optimal),
                o.time_limited.to_string(),
                termination_cell(&o.termination),
            ]
        })
    });
    crate::io::csv_records("instances.csv", &header, &rows.collect::<Vec<_>>())
}

fn aggregates_csv(study: &GapStudy) -> Result<Vec<u8>, Error> {
    let header = [
        "family",
        "algorithm",
        "instances",
        "served_gap_mean",
        "served_gap_median",
        "served_gap_p95",
        "duration_gap_n",
        "duration_gap_mean",
        "duration_gap_median",
        "duration_gap_p95",
        "drive_gap_n",
        "drive_gap_mean",
        "drive_gap_median",
        "drive_gap_p95",
        "weighted_gap_mean",
        "weighted_gap_median",
        "weighted_gap_p95",
        "share_optimal",
        "time_median_s",
    ];
    let rows = study.aggregates.iter().map(|a| {
        vec![
            a.family.clone(),
            a.algorithm.clone(),
            a.instances.to_string(),
            cell(a.served_gap.mean),
            cell(a.served_gap.median),
            cell(a.served_gap.p95),
            a.duration_gap.n.to_string(),
            cell(a.duration_gap.mean),
            cell(a.duration_gap.median),
            cell(a.duration_gap.p95),
            a.drive_gap.n.to_string(),
            cell(a.drive_gap.mean),
            cell(a.drive_gap.median),
            cell(a.drive_gap.p95),
            cell(a.weighted_gap.mean),
            cell(a.weighted_gap.median),
            cell(a.weighted_gap.p95),
            cell(a.share_optimal),
            cell(a.time_s.median),
        ]
    });
    crate::io::csv_records("aggregates.csv", &header, &rows.collect::<Vec<_>>())
}

fn markdown(study: &GapStudy, figs: &[PathBuf], figure_note: Option<&str>) -> String {
    let c = &study.config;
    let mut s = format!(
        "# Optimality-gap study\n\nNetwork `{}`; {} instances per family (seeds from {}); exact optimum by \
         Formulation A (set packing, backend `{}`, MIP gap 0) for each functional, route duration and drive \
         time, under work limits only ({} columns, {} exhaustive-search nodes per instance; no wall-clock \
         limit, so the records are the same on every machine); weighted objective = route duration + {} s \
         per unserved request. Gaps are relative: served gap `(served* − served) / served*`, duration gap \
         `(duration − duration*) / duration*` and drive gap `(drive − drive*) / drive*` on instances with \
         equal served, weighted gap likewise. Families marked \"LP bound\" compare with the set-packing LP \
         relaxation's bound on served requests (an upper bound on the true gap). Alonso-Mora may move \
         assigned requests between vehicles (its must-serve rule): on fleets with assigned requests it is \
         compared with the committed-reassignable optimum (or its LP bound) instead, so every gap is \
         measured within the algorithm's own feasible set.\n\n",
        study.network, c.instances, c.seed, study.backend, c.max_columns, c.max_route_nodes, c.penalty_s
    );
    s.push_str("## Algorithms\n\nEach heuristic minimises its own functional; the study measures it on both.\n\n");
    let mut alg = Table::new(&["algorithm", "settings", "optimises"]);
    for a in &c.algorithms {
        alg.push(vec![
            a.label.clone(),
            std::iter::once(format!("`--algo {}", a.algo))
                .chain(a.set.iter().map(|x| format!("--set {x}")))
                .collect::<Vec<_>>()
                .join(" ")
                + "`",
            a.optimises.clone(),
        ]);
    }
    for a in &study.contenders {
        alg.push(vec![a.label.clone(), format!("library matcher `{}`", a.matcher), a.optimises.clone()]);
    }
    s.push_str(&alg.markdown());
    s.push_str("\n## Gaps\n\n");
    let mut t = Table::new(&[
        "family",
        "algorithm",
        "n",
        "served gap mean",
        "median",
        "p95",
        "duration gap mean (n)",
        "drive gap mean (n)",
        "weighted gap mean",
        "p95",
        "optimal",
        "cut runs",
        "time median (ms)",
    ]);
    for a in &study.aggregates {
        // Runs of this algorithm that a limit cut (their termination), whatever their reference.
        let cut = study
            .records
            .iter()
            .filter(|r| r.family == a.family)
            .flat_map(|r| r.outcomes.iter().filter(|o| o.algorithm == a.algorithm))
            .filter(|o| o.termination.is_cut())
            .count();
        t.push(vec![
            a.family.clone(),
            a.algorithm.clone(),
            a.instances.to_string(),
            pct(a.served_gap.mean),
            pct(a.served_gap.median),
            pct(a.served_gap.p95),
            format!("{} ({})", pct(a.duration_gap.mean), a.duration_gap.n),
            format!("{} ({})", pct(a.drive_gap.mean), a.drive_gap.n),
            pct(a.weighted_gap.mean),
            pct(a.weighted_gap.p95),
            pct(a.share_optimal),
            cut.to_string(),
            num(a.time_s.median.map(|t| 1e3 * t), 2),
        ]);
    }
    s.push_str(&t.markdown());
    let mut r = Table::new(&[
        "family",
        "reference",
        "instances",
        "proven",
        "cut by a work limit",
        "median time (s)",
        "max time (s)",
    ]);
    for fam in &c.families {
        let recs: Vec<_> = study.records.iter().filter(|x| x.family == fam.name).collect();
        let times = crate::study::stats::Summary::of(recs.iter().map(|x| x.reference.time_s));
        let kinds: std::collections::BTreeSet<&str> = recs.iter().map(|x| x.reference.kind.as_str()).collect();
        r.push(vec![
            fam.name.clone(),
            kinds.into_iter().collect::<Vec<_>>().join(", "),
            recs.len().to_string(),
            recs.iter().filter(|x| x.reference.proven).count().to_string(),
            recs.iter()
                .filter(|x| {
                    x.reference.cut.is_some() || x.reference_reassignable.as_ref().is_some_and(|y| y.cut.is_some())
                })
                .count()
                .to_string(),
            num(times.median, 3),
            num(times.max, 3),
        ]);
    }
    s.push_str("\n## References\n\n");
    s.push_str(&r.markdown());
    s.push_str("\n## Figures\n\n");
    match figure_note {
        Some(n) => s.push_str(&format!("Not drawn: {n}\n")),
        None => {
            for f in figs.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")) {
                let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                s.push_str(&format!("![{name}]({name})\n\n"));
            }
        }
    }
    s
}

/// The figures: served gap and time against size (the size families), and the distribution (ECDF) of
/// the weighted gap per algorithm over every instance with a proven optimum.
fn figure_charts(study: &GapStudy) -> Vec<(&'static str, LineChart)> {
    let sizes: Vec<&crate::study::gap::Family> = study.config.families.iter().filter(|f| f.factor == "size").collect();
    let per_size = |metric: &dyn Fn(&crate::study::gap::Aggregate) -> Option<f64>| -> Vec<(String, Vec<(f64, f64)>)> {
        study
            .labels()
            .into_iter()
            .map(|label| {
                let pts = sizes
                    .iter()
                    .filter_map(|f| {
                        let a = study.aggregates.iter().find(|a| a.family == f.name && a.algorithm == label)?;
                        Some((f.requests as f64, metric(a)?))
                    })
                    .collect();
                (label.to_string(), pts)
            })
            .collect()
    };
    let gap = LineChart {
        title: "Mean served gap against size (LP bound beyond the exact range)".into(),
        x_label: "pool requests (vehicles = requests / 3 or / 2)".into(),
        y_label: "mean served gap (%)".into(),
        series: per_size(&|a| a.served_gap.mean.map(|g| 100.0 * g)),
        log_y: false,
        markers: true,
        ..LineChart::default()
    };
    let mut time_series = per_size(&|a| a.time_s.median.map(|t| 1e3 * t));
    let exact: Vec<(f64, f64)> = sizes
        .iter()
        .filter(|f| f.exact)
        .filter_map(|f| {
            let t = crate::study::stats::Summary::of(
                study.records.iter().filter(|r| r.family == f.name).map(|r| r.reference.time_s),
            );
            Some((f.requests as f64, 1e3 * t.median?))
        })
        .collect();
    time_series.push(("exact (Formulation A)".into(), exact));
    let time = LineChart {
        title: "Median time per batch against size".into(),
        x_label: "pool requests".into(),
        y_label: "median time (ms, log scale)".into(),
        series: time_series,
        log_y: true,
        markers: true,
        ..LineChart::default()
    };
    let ecdf = study
        .labels()
        .into_iter()
        .map(|label| {
            let mut g: Vec<f64> = study
                .records
                .iter()
                .flat_map(|r| r.outcomes.iter().filter(|o| o.algorithm == label).filter_map(|o| o.weighted_gap))
                .map(|g| 100.0 * g)
                .collect();
            g.sort_by(f64::total_cmp);
            let n = g.len() as f64;
            (label.to_string(), g.iter().enumerate().map(|(i, &x)| (x, (i + 1) as f64 / n)).collect())
        })
        .collect();
    let dist = LineChart {
        title: "Distribution of the weighted objective gap (instances with a proven optimum)".into(),
        x_label: "weighted gap (%)".into(),
        y_label: "share of instances at or below".into(),
        series: ecdf,
        log_y: false,
        markers: false,
        ..LineChart::default()
    };
    vec![("served_gap_by_size", gap), ("time_by_size", time), ("weighted_gap_ecdf", dist)]
}
