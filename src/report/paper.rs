//! The reproduction report of Meshkani & Farooq's Fig. 10 and Table 3 from a sweep's records:
//! `README.md` (claim by claim, ours against theirs, with a verdict by a stated rule), `fig10.csv/md`,
//! `table3.csv/md`, `aggregates.csv` (every group and simulated indicator), `claims.csv`, the
//! published numbers `paper_results.csv`, and the figures (SVG and PNG). The measured (wall-clock)
//! times and the claim on them are in files of their own, [`TIMING_FILES`]: every other file is the
//! same bytes for the same runs. Numbers come from [`crate::study::paper_stats`], verdicts from
//! [`crate::study::paper_claims`].

use super::figures::{self, LineChart, Marker, PointSet, Style};
use super::table::{cell, Table};
use crate::io::write_atomic;
use crate::study::paper_claims::{self, fmt_ci, Claim, Verdict};
use crate::study::paper_stats::{self, algo_rank, paper_row, Group, Indicator, PaperPoint, PaperRow, RunIssue};
use crate::study::stats::MeanCi;
use crate::study::sweep::RunRecord;
use crate::Error;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub use crate::study::paper::PAPER_RESULTS_CSV;

/// Where they come from.
pub const PAPER_SOURCE: &str = "Meshkani & Farooq, Table 3 and Fig. 10";

/// The batch optimality gap of one algorithm in one family of the gap study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapPoint {
    /// The family, e.g. `size 20x60`.
    pub family: String,
    /// Instances in it.
    pub instances: usize,
    /// Mean served gap, a share (0.2 = 20 %).
    pub served_gap_mean: f64,
}

/// An algorithm's batch optimality gap: in the largest size family with proven optima, and in the
/// largest against the LP bound (an upper bound on the true gap).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapEntry {
    /// The gap study's name of the algorithm and options, e.g. `gmomatch cost=marginal`.
    pub algorithm: String,
    /// The largest `size` family with an exact optimum.
    pub exact: Option<GapPoint>,
    /// The largest `size` family against the LP bound.
    pub lp_bound: Option<GapPoint>,
}

/// The gap study's served gaps per algorithm, to show beside the dynamic service rates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapReference {
    /// Where they were read from.
    pub source: String,
    /// Per algorithm, in the file's order.
    pub entries: Vec<GapEntry>,
}

impl GapReference {
    /// The entry of the gap study's algorithm name `name`.
    pub fn get(&self, name: &str) -> Option<&GapEntry> {
        self.entries.iter().find(|e| e.algorithm == name)
    }
}

/// Reads a gap study's `aggregates.csv` (columns `family`, `algorithm`, `instances`,
/// `served_gap_mean`, others ignored) and keeps per algorithm the largest `size AxB` family (by `B`,
/// the pool's requests) with exact optima and the largest marked `(LP bound)`.
///
/// # Errors
/// The file cannot be read, lacks a column, or has a value that is not a number (with its line).
pub fn read_gap_reference(path: &Path) -> Result<GapReference, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?;
    let mut rd = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
    let header = rd.headers().map_err(|e| Error::Parse { path: path.into(), line: 1, msg: e.to_string() })?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| Error::Parse {
            path: path.into(),
            line: 1,
            msg: format!("no column '{name}'"),
        })
    };
    let (cf, ca, cn, cg) = (col("family")?, col("algorithm")?, col("instances")?, col("served_gap_mean")?);
    let mut entries: Vec<(GapEntry, u32, u32)> = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| Error::Parse {
            path: path.into(),
            line: e.position().map_or(0, |p| p.line() as usize),
            msg: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        let bad = |msg: String| Error::Parse { path: path.into(), line, msg };
        let family = rec.get(cf).unwrap_or("").to_string();
        let Some(requests) = size_requests(&family) else { continue };
        let gap = rec.get(cg).unwrap_or("");
        if gap.is_empty() {
            continue;
        }
        let served_gap_mean =
            gap.parse::<f64>().ok().filter(|g| g.is_finite()).ok_or_else(|| bad(format!("'{gap}' is not a number")))?;
        let n = rec.get(cn).unwrap_or("");
        let instances = n.parse::<usize>().map_err(|_| bad(format!("'{n}' is not a count")))?;
        let algorithm = rec.get(ca).unwrap_or("").to_string();
        let lp = family.contains("LP bound");
        let point = GapPoint { family, instances, served_gap_mean };
        let i = match entries.iter().position(|(e, _, _)| e.algorithm == algorithm) {
            Some(i) => i,
            None => {
                entries.push((GapEntry { algorithm, exact: None, lp_bound: None }, 0, 0));
                entries.len() - 1
            }
        };
        let (entry, best_exact, best_lp) = &mut entries[i];
        let (slot, best) = if lp { (&mut entry.lp_bound, best_lp) } else { (&mut entry.exact, best_exact) };
        if requests > *best {
            *slot = Some(point);
            *best = requests;
        }
    }
    Ok(GapReference { source: path.display().to_string(), entries: entries.into_iter().map(|(e, _, _)| e).collect() })
}

/// `B` of a family `size AxB…`.
fn size_requests(family: &str) -> Option<u32> {
    let dims = family.strip_prefix("size ")?.split_whitespace().next()?;
    dims.split_once('x')?.1.parse().ok()
}

/// The report's files that hold measured (wall-clock) times: `timing.md` (the computation-time
/// claim with its verdict, the times per group), `timing.csv` (the times per group) and Fig. 10h.
/// They differ from run to run; every other file of the report is the same bytes for the same runs.
pub const TIMING_FILES: [&str; 4] =
    ["timing.md", "timing.csv", "fig10h-computation-time.svg", "fig10h-computation-time.png"];

/// The figure of the computation times (a timing file).
const TIMING_FIGURE: &str = "fig10h-computation-time";

/// How [`write_paper_report`] writes the report.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperReportOptions<'a> {
    /// The gap study's served gaps, shown beside each algorithm's dynamic service rate.
    pub gap: Option<&'a GapReference>,
    /// The records are `reproduce paper --quick`'s smoke test (one seed, a subset of the points, scaled
    /// down): the report says so and labels its verdicts as a smoke test's, not findings.
    pub smoke_test: bool,
}

/// What [`write_paper_report`] produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperReport {
    /// Every claim on simulated quantities with its verdict, in the report's order (`claims.csv`).
    pub claims: Vec<Claim>,
    /// The claims on measured times with their verdicts (`timing.md`).
    pub timing_claims: Vec<Claim>,
    /// The per (scenario, algorithm, label) summaries.
    pub groups: Vec<Group>,
    /// Runs that hit the time cap, had updates cut, or solver failures.
    pub run_issues: Vec<RunIssue>,
    /// The files written, sorted.
    pub files: Vec<PathBuf>,
    /// Why the figures were not drawn (no font), if so.
    pub figure_note: Option<String>,
}

/// Writes the reproduction report of `records` into the existing folder `out` (see the module docs).
/// Figures that cannot be drawn (no font) are skipped and the reason returned and written in the
/// report; every other file is always written.
///
/// # Errors
/// A file that cannot be written, naming it.
pub fn write_paper_report(
    records: &[RunRecord],
    opts: &PaperReportOptions<'_>,
    out: &Path,
) -> Result<PaperReport, Error> {
    let paper = paper_stats::parse_paper_results("paper_results.csv", PAPER_RESULTS_CSV)?;
    let groups = paper_stats::aggregate(records);
    let claims = paper_claims::claims(&groups, &paper);
    let timing_claims = paper_claims::timing_claims(&groups);
    let run_issues = paper_stats::run_issues(records);
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), Error> {
        let path = out.join(name);
        write_atomic(&path, bytes)?;
        files.push(path);
        Ok(())
    };
    let sim = &Indicator::SIMULATED;
    let fig10 = points_table(&groups, &paper, is_fig10, sim);
    let table3 = points_table(&groups, &paper, |p| !is_fig10(p), sim);
    put("paper_results.csv", PAPER_RESULTS_CSV.as_bytes())?;
    put("fig10.csv", fig10.csv.csv().as_bytes())?;
    put("fig10.md", fig10.markdown.markdown().as_bytes())?;
    put("table3.csv", table3.csv.csv().as_bytes())?;
    put("table3.md", table3.markdown.markdown().as_bytes())?;
    put("aggregates.csv", aggregates_table(&groups).csv().as_bytes())?;
    put("claims.csv", claims_table(&claims, opts.smoke_test).csv().as_bytes())?;
    put("timing.csv", timing_table(&groups, &paper).csv().as_bytes())?;
    let (figs, figure_note) = figures::write_all(out, &charts(&groups, &paper));
    let timing = Timing {
        groups: &groups,
        paper: &paper,
        claims: &timing_claims,
        figs: &figs,
        figure_note: figure_note.as_deref(),
        smoke_test: opts.smoke_test,
    };
    put("timing.md", timing_md(&timing).as_bytes())?;
    let readme = readme(&Readme {
        records,
        groups: &groups,
        claims: &claims,
        timing_claims: &timing_claims,
        issues: &run_issues,
        gap: opts.gap,
        figs: &figs,
        figure_note: figure_note.as_deref(),
        fig10: &fig10.markdown,
        table3: &table3.markdown,
        smoke_test: opts.smoke_test,
    });
    put("README.md", readme.as_bytes())?;
    files.extend(figs);
    files.sort();
    Ok(PaperReport { claims, timing_claims, groups, run_issues, files, figure_note })
}

fn is_fig10(p: &PaperPoint) -> bool {
    matches!(p, PaperPoint::Fig10 { .. })
}

/// A table in its two renderings: the CSV with separate columns, the Markdown with `mean ± CI [paper]`.
struct Rendered {
    csv: Table,
    markdown: Table,
}

fn point_order(p: &PaperPoint) -> (u8, u32, u32) {
    match *p {
        PaperPoint::Fig10 { fleet } => (0, fleet, 0),
        PaperPoint::Demand { demand_pct } => (1, demand_pct, 0),
        PaperPoint::Capacity { fleet, cap } => (2, fleet, cap),
        PaperPoint::Flexibility { fleet, f_min } => (3, fleet, f_min),
    }
}

/// The paper's coordinates of a point: fleet, demand %, f (min), capacity.
fn coordinates(p: PaperPoint) -> (u32, u32, u32, u32) {
    match p {
        PaperPoint::Fig10 { fleet } => (fleet, 25, 5, 4),
        PaperPoint::Demand { demand_pct } => (150, demand_pct, 5, 6),
        PaperPoint::Capacity { fleet, cap } => (fleet, 25, 5, cap),
        PaperPoint::Flexibility { fleet, f_min } => (fleet, 25, f_min, 6),
    }
}

/// `mean ± h`, with ` [paper]` when the paper has a value; `–` for none of either.
fn md_cell(ours: Option<&MeanCi>, paper: Option<f64>, ind: Indicator) -> String {
    let digits = ind.digits();
    // The paper's values as it prints them: two decimals, cost times whole, solution times three.
    let paper_digits = match ind {
        Indicator::CostTimeS => 0,
        Indicator::SolutionTimeS => 3,
        _ => 2,
    };
    let o = ours.map(|m| match m.half_width {
        Some(h) => format!("{:.digits$} ± {h:.digits$}", m.mean),
        None => format!("{:.digits$}", m.mean),
    });
    match (o, paper.map(|p| format!("{p:.0$}", paper_digits))) {
        (Some(o), Some(p)) => format!("{o} [{p}]"),
        (Some(o), None) => o,
        (None, Some(p)) => format!("not run [{p}]"),
        (None, None) => "–".to_string(),
    }
}

/// The CSV's cells of one row: per indicator of `inds` the mean, the half-width and the paper's value.
fn csv_cells(g: Option<&Group>, paper: Option<&PaperRow>, inds: &[Indicator]) -> Vec<String> {
    inds.iter()
        .flat_map(|&ind| {
            let m = g.and_then(|g| g.get(ind));
            [cell(m.map(|m| m.mean)), cell(m.and_then(|m| m.half_width)), cell(paper.and_then(|p| p.value(ind)))]
        })
        .collect()
}

fn csv_header(keys: &[&str], inds: &[Indicator]) -> Vec<String> {
    keys.iter()
        .map(|k| k.to_string())
        .chain(inds.iter().flat_map(|i| {
            let k = i.key();
            [format!("{k}_mean"), format!("{k}_ci95"), format!("{k}_paper")]
        }))
        .collect()
}

/// A row of a table: a point and algorithm with our group and the published row, either may be absent.
struct Row<'a> {
    point: PaperPoint,
    algorithm: String,
    label: String,
    group: Option<&'a Group>,
    published: Option<&'a PaperRow>,
}

/// The rows of a table: every (point, algorithm, label) we ran, or the paper published a value of
/// `inds` for, at the points `keep` selects, in point then algorithm order.
fn rows<'a>(
    groups: &'a [Group],
    paper: &'a [PaperRow],
    keep: impl Fn(&PaperPoint) -> bool,
    inds: &[Indicator],
) -> Vec<Row<'a>> {
    let mut out: Vec<Row<'a>> = Vec::new();
    for g in groups {
        let Some(point) = g.point.filter(|p| keep(p)) else { continue };
        let published = if g.label.is_empty() { paper_row(paper, point, &g.algorithm) } else { None };
        out.push(Row { point, algorithm: g.algorithm.clone(), label: g.label.clone(), group: Some(g), published });
    }
    for r in paper {
        let Some(point) = r.point().filter(|p| keep(p)) else { continue };
        if !inds.iter().any(|&i| r.value(i).is_some()) {
            continue;
        }
        if !out.iter().any(|o| o.point == point && o.algorithm == r.algorithm && o.label.is_empty()) {
            out.push(Row {
                point,
                algorithm: r.algorithm.clone(),
                label: String::new(),
                group: None,
                published: Some(r),
            });
        }
    }
    out.sort_by(|a, b| {
        let key =
            |r: &Row<'_>| (point_order(&r.point), algo_rank(&r.algorithm).0, r.algorithm.clone(), r.label.clone());
        key(a).cmp(&key(b))
    });
    out
}

fn md_header(keys: &[&str], inds: &[Indicator]) -> Vec<String> {
    keys.iter().map(|k| k.to_string()).chain(inds.iter().map(|i| i.label().to_string())).collect()
}

/// One table of the indicators `inds` over the points `keep` selects.
fn points_table(
    groups: &[Group],
    paper: &[PaperRow],
    keep: impl Fn(&PaperPoint) -> bool,
    inds: &[Indicator],
) -> Rendered {
    let keys = ["scenario", "fleet", "demand_pct", "f_min", "cap", "algorithm", "label", "seeds", "setup_as_paper"];
    let mut csv = Table { header: csv_header(&keys, inds), rows: Vec::new() };
    let md_keys = ["scenario", "fleet", "demand %", "f (min)", "cap", "algorithm", "seeds"];
    let mut md = Table { header: md_header(&md_keys, inds), rows: Vec::new() };
    for Row { point: p, algorithm: algo, label, group: g, published: r } in rows(groups, paper, keep, inds) {
        let (fleet, demand, f, cap) = coordinates(p);
        let name = g.map_or_else(|| p.name(), |g| g.scenario_name.clone());
        let seeds = g.map_or(0, |g| g.seeds.len());
        let as_paper = g.map_or_else(String::new, |g| g.setup.matches(p).to_string());
        let mut row = vec![
            name.clone(),
            fleet.to_string(),
            demand.to_string(),
            f.to_string(),
            cap.to_string(),
            algo.clone(),
            label.clone(),
            seeds.to_string(),
            as_paper,
        ];
        row.extend(csv_cells(g, r, inds));
        csv.push(row);
        let variant = if label.is_empty() { algo } else { format!("{algo} ({label})") };
        let scaled = g.is_some_and(|g| !g.setup.matches(p));
        let mut row = vec![
            if scaled { format!("{name} *") } else { name },
            fleet.to_string(),
            demand.to_string(),
            f.to_string(),
            cap.to_string(),
            variant,
            seeds.to_string(),
        ];
        row.extend(inds.iter().map(|&i| md_cell(g.and_then(|g| g.get(i)), r.and_then(|r| r.value(i)), i)));
        md.push(row);
    }
    Rendered { csv, markdown: md }
}

/// Every group (paper scenario or not) with every simulated indicator.
fn aggregates_table(groups: &[Group]) -> Table {
    let mut header = vec!["scenario".to_string(), "algorithm".into(), "label".into(), "options".into(), "seeds".into()];
    header.extend(Indicator::SIMULATED.iter().flat_map(|i| [format!("{}_mean", i.key()), format!("{}_ci95", i.key())]));
    let mut t = Table { header, rows: Vec::new() };
    for g in groups {
        let mut row = vec![
            g.scenario_name.clone(),
            g.algorithm.clone(),
            g.label.clone(),
            g.setup.options.join(" "),
            g.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(" "),
        ];
        row.extend(Indicator::SIMULATED.iter().flat_map(|&i| {
            let m = g.get(i);
            [cell(m.map(|m| m.mean)), cell(m.and_then(|m| m.half_width))]
        }));
        t.push(row);
    }
    t
}

/// `timing.csv`: every group with the measured times per update (`_mean`, `_ci95`) and, for the
/// paper's own algorithm settings, Table 3's printed cost and solution times (`_paper`).
fn timing_table(groups: &[Group], paper: &[PaperRow]) -> Table {
    let keys = ["scenario", "algorithm", "label", "options", "seeds"];
    let mut t = Table { header: csv_header(&keys, &Indicator::WALL_CLOCK), rows: Vec::new() };
    for g in groups {
        let published = match g.point {
            Some(p) if g.label.is_empty() => paper_row(paper, p, &g.algorithm),
            _ => None,
        };
        let mut row = vec![
            g.scenario_name.clone(),
            g.algorithm.clone(),
            g.label.clone(),
            g.setup.options.join(" "),
            g.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(" "),
        ];
        row.extend(csv_cells(Some(g), published, &Indicator::WALL_CLOCK));
        t.push(row);
    }
    t
}

/// What a verdict rests on: the smoke test's runs, or the reproduction's.
fn evidence(smoke_test: bool) -> &'static str {
    if smoke_test {
        "smoke test"
    } else {
        "reproduction"
    }
}

fn claims_table(claims: &[Claim], smoke_test: bool) -> Table {
    let mut t = Table::new(&["id", "claim", "paper", "ours", "verdict", "reason", "rule", "evidence"]);
    for c in claims {
        t.push(vec![
            c.id.clone(),
            c.statement.clone(),
            c.theirs.clone(),
            c.ours.clone(),
            c.verdict.as_str().to_string(),
            c.reason.clone(),
            c.rule.to_string(),
            evidence(smoke_test).to_string(),
        ]);
    }
    t
}

// ---------------------------------------------------------------------------------------------------
// Figures

/// The palette index of the paper's two algorithms; other variants follow.
fn algo_color(a: &str) -> usize {
    match a {
        "gmomatch" => 0,
        "simonetto" => 1,
        _ => 2,
    }
}

/// `(x, y)` points.
type Xy = Vec<(f64, f64)>;
/// `(x, y, half-width)` or `(x, low, high)` points.
type Xyz = Vec<(f64, f64, f64)>;

/// Our line of `groups` over `x`: points `(x, mean)` and the band `(x, mean ± h)`, sorted by x.
fn line_of<'a>(
    groups: impl Iterator<Item = &'a Group>,
    x: impl Fn(PaperPoint) -> Option<f64>,
    ind: Indicator,
) -> (Xy, Xyz) {
    let mut pts: Vec<(f64, MeanCi)> = groups.filter_map(|g| Some((x(g.point?)?, *g.get(ind)?))).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let line = pts.iter().map(|(x, m)| (*x, m.mean)).collect();
    let band = if pts.iter().any(|(_, m)| m.hw() > 0.0) {
        pts.iter().map(|(x, m)| (*x, m.mean - m.hw(), m.mean + m.hw())).collect()
    } else {
        Vec::new()
    };
    (line, band)
}

/// The paper's points of `algorithm` over `x` on `ind`.
fn paper_points(
    paper: &[PaperRow],
    algorithm: &str,
    x: impl Fn(PaperPoint) -> Option<f64>,
    ind: Indicator,
) -> Vec<(f64, f64, f64)> {
    paper
        .iter()
        .filter(|r| r.algorithm == algorithm)
        .filter_map(|r| Some((x(r.point()?)?, r.value(ind)?, 0.0)))
        .collect()
}

const VARIANT_MARKERS: [Marker; 3] = [Marker::Square, Marker::Triangle, Marker::Circle];

/// A chart of `ind` over `x`: one line (with its 95 % band) per series `(name, colour, groups)`, the
/// paper's points of each `(name, colour, algorithm)` as crosses, and `extra` point sets.
struct ChartSpec<'a> {
    title: String,
    x_label: &'a str,
    ind: Indicator,
    lines: Vec<(String, usize, Vec<&'a Group>)>,
    published: Vec<(String, usize, Xyz)>,
    extra: Vec<PointSet>,
}

/// The values an indicator can take: a percentage 0–100, every other one 0 or more.
fn limits(ind: Indicator) -> (f64, f64) {
    match ind {
        Indicator::ServiceRatePct => (0.0, 100.0),
        _ => (0.0, f64::INFINITY),
    }
}

/// `Δ = 30 s`: the update interval of `groups` (the distinct ones, joined).
fn delta_text<'a>(groups: impl Iterator<Item = &'a Group>) -> String {
    let mut d: Vec<i64> = groups.map(|g| g.setup.update_interval_s).collect();
    d.sort_unstable();
    d.dedup();
    format!("Δ = {} s", d.iter().map(i64::to_string).collect::<Vec<_>>().join(", "))
}

fn build(spec: ChartSpec<'_>, x: &dyn Fn(PaperPoint) -> Option<f64>) -> Option<LineChart> {
    let mut c = LineChart {
        title: spec.title,
        x_label: spec.x_label.to_string(),
        y_label: spec.ind.label().to_string(),
        markers: true,
        y_limits: Some(limits(spec.ind)),
        ..LineChart::default()
    };
    for (name, color, gs) in spec.lines {
        let (line, band) = line_of(gs.into_iter(), x, spec.ind);
        if line.is_empty() {
            continue;
        }
        c.series.push((name, line));
        c.styles.push(Style { color: Some(color), band, ..Style::default() });
    }
    if c.series.is_empty() && spec.extra.iter().all(|p| p.points.is_empty()) {
        return None;
    }
    c.points.extend(spec.extra.into_iter().filter(|p| !p.points.is_empty()));
    for (name, color, pts) in spec.published {
        if !pts.is_empty() {
            c.points.push(PointSet { name, points: pts, marker: Marker::Cross, color });
        }
    }
    Some(c)
}

fn fig10_x(p: PaperPoint) -> Option<f64> {
    match p {
        PaperPoint::Fig10 { fleet } => Some(f64::from(fleet)),
        _ => None,
    }
}

/// Fig. 10's eight panels, then Table 3's sensitivity figures; a figure without any run is left out.
fn charts(groups: &[Group], paper: &[PaperRow]) -> Vec<(String, LineChart)> {
    let mut out = Vec::new();
    let fig10: Vec<&Group> = groups.iter().filter(|g| matches!(g.point, Some(PaperPoint::Fig10 { .. }))).collect();
    let plain = |algo: &str| fig10.iter().copied().filter(|g| g.is_plain(algo)).collect::<Vec<_>>();
    let mut variants: Vec<(String, Vec<&Group>)> = Vec::new();
    for g in fig10.iter().filter(|g| !g.is_plain("gmomatch") && !g.is_plain("simonetto")) {
        match variants.iter_mut().find(|(v, _)| *v == g.variant()) {
            Some((_, gs)) => gs.push(g),
            None => variants.push((g.variant(), vec![g])),
        }
    }
    let variant_points = |ind: Indicator| -> Vec<PointSet> {
        variants
            .iter()
            .enumerate()
            .map(|(k, (name, gs))| PointSet {
                name: name.clone(),
                points: gs
                    .iter()
                    .filter_map(|g| Some((fig10_x(g.point?)?, g.get(ind)?)))
                    .map(|(x, m)| (x, m.mean, m.hw()))
                    .collect(),
                marker: VARIANT_MARKERS[k % VARIANT_MARKERS.len()],
                color: 2 + k,
            })
            .collect()
    };
    let panels = [
        ("fig10a-service-rate", "a", Indicator::ServiceRatePct),
        ("fig10b-vkt", "b", Indicator::VktKmPerVehicle),
        ("fig10c-wait", "c", Indicator::WaitMin),
        ("fig10d-detour", "d", Indicator::DetourMin),
        ("fig10e-traffic-travel-time", "e", Indicator::TrafficTravelTimeMin),
        ("fig10f-traffic-speed", "f", Indicator::TrafficSpeedKmh),
        ("fig10g-assignments", "g", Indicator::AssignmentsPerVehicle),
    ];
    let ci = format!("{}, mean ± 95 % CI", delta_text(fig10.iter().copied()));
    for (stem, letter, ind) in panels {
        let spec = ChartSpec {
            title: format!("Fig. 10{letter}: {} by fleet size ({ci})", ind.label()),
            x_label: "fleet size (vehicles)",
            ind,
            lines: ["gmomatch", "simonetto"].iter().map(|a| (a.to_string(), algo_color(a), plain(a))).collect(),
            published: ["gmomatch", "simonetto"]
                .iter()
                .map(|a| (format!("paper: {a}"), algo_color(a), paper_points(paper, a, fig10_x, ind)))
                .collect(),
            extra: variant_points(ind),
        };
        out.extend(build(spec, &fig10_x).map(|c| (stem.to_string(), c)));
    }
    // Fig. 10h: total per algorithm (solid, with its band) and the cost-calculation part (dashed).
    let total = ChartSpec {
        title: format!("Fig. 10h: computation time per update by fleet size ({ci})"),
        x_label: "fleet size (vehicles)",
        ind: Indicator::ComputationTimeS,
        lines: ["gmomatch", "simonetto"].iter().map(|a| (format!("{a} total"), algo_color(a), plain(a))).collect(),
        published: Vec::new(),
        extra: variant_points(Indicator::ComputationTimeS),
    };
    if let Some(mut c) = build(total, &fig10_x) {
        c.y_label = "computation time per update (s, log scale)".into();
        c.log_y = true;
        for a in ["gmomatch", "simonetto"] {
            let (line, _) = line_of(plain(a).into_iter(), fig10_x, Indicator::CostTimeS);
            if !line.is_empty() {
                c.series.push((format!("{a} cost calculation"), line));
                c.styles.push(Style { color: Some(algo_color(a)), dashed: true, ..Style::default() });
            }
        }
        out.push(("fig10h-computation-time".to_string(), c));
    }
    out.extend(table3_charts(groups, paper));
    out
}

fn table3_charts(groups: &[Group], paper: &[PaperRow]) -> Vec<(String, LineChart)> {
    let mut out = Vec::new();
    let demand_x = |p: PaperPoint| match p {
        PaperPoint::Demand { demand_pct } => Some(f64::from(demand_pct)),
        _ => None,
    };
    for (stem, ind) in [
        ("table3-s1-service-rate", Indicator::ServiceRatePct),
        ("table3-s1-detour", Indicator::DetourMin),
        ("table3-s1-wait", Indicator::WaitMin),
    ] {
        let lines = ["gmomatch", "simonetto"]
            .iter()
            .map(|a| {
                let gs = groups.iter().filter(|g| g.is_plain(a) && g.point.and_then(demand_x).is_some()).collect();
                (a.to_string(), algo_color(a), gs)
            })
            .collect();
        let s1 = groups.iter().filter(|g| g.point.and_then(demand_x).is_some());
        let spec = ChartSpec {
            title: format!("Table 3, s1: {} by demand (fleet 150, cap 6, {})", ind.label(), delta_text(s1)),
            x_label: "shared demand (% of trips)",
            ind,
            lines,
            published: vec![("paper: gmomatch".into(), 0, paper_points(paper, "gmomatch", demand_x, ind))],
            extra: Vec::new(),
        };
        out.extend(build(spec, &demand_x).map(|c| (stem.to_string(), c)));
    }
    // Scenarios 2 and 3: x is the capacity or the flexibility, one GMOMatch line per fleet.
    let per_fleet = |stem: &str, what: String, x_label: &'static str, ind: Indicator, s2: bool| {
        let x = move |p: PaperPoint| match (p, s2) {
            (PaperPoint::Capacity { cap, .. }, true) => Some(f64::from(cap)),
            (PaperPoint::Flexibility { f_min, .. }, false) => Some(f64::from(f_min)),
            _ => None,
        };
        let fleet_of = |p: PaperPoint| match p {
            PaperPoint::Capacity { fleet, .. } | PaperPoint::Flexibility { fleet, .. } => Some(fleet),
            _ => None,
        };
        let mut fleets: Vec<u32> = groups
            .iter()
            .filter(|g| g.is_plain("gmomatch"))
            .filter_map(|g| g.point.filter(|&p| x(p).is_some()).and_then(fleet_of))
            .chain(paper.iter().filter_map(|r| r.point().filter(|&p| x(p).is_some()).and_then(fleet_of)))
            .collect();
        fleets.sort_unstable();
        fleets.dedup();
        let of_fleet = |p: PaperPoint, f: u32| fleet_of(p) == Some(f) && x(p).is_some();
        let delta = delta_text(groups.iter().filter(|g| g.point.is_some_and(|p| x(p).is_some())));
        let spec = ChartSpec {
            title: format!("{what}, {delta})"),
            x_label,
            ind,
            lines: fleets
                .iter()
                .enumerate()
                .map(|(k, &f)| {
                    let gs =
                        groups.iter().filter(|g| g.is_plain("gmomatch") && g.point.is_some_and(|p| of_fleet(p, f)));
                    (format!("gmomatch, fleet {f}"), k, gs.collect())
                })
                .collect(),
            published: fleets
                .iter()
                .enumerate()
                .map(|(k, &f)| {
                    let pts = paper
                        .iter()
                        .filter(|r| r.algorithm == "gmomatch" && r.point().is_some_and(|p| of_fleet(p, f)))
                        .filter_map(|r| Some((x(r.point()?)?, r.value(ind)?, 0.0)))
                        .collect();
                    (format!("paper, fleet {f}"), k, pts)
                })
                .collect(),
            extra: Vec::new(),
        };
        build(spec, &x).map(|c| (stem.to_string(), c))
    };
    out.extend(per_fleet(
        "table3-s2-service-rate",
        "Table 3, s2: GMOMatch service rate by capacity, per fleet (demand 25 %".into(),
        "vehicle capacity (riders)",
        Indicator::ServiceRatePct,
        true,
    ));
    for (stem, ind) in [
        ("table3-s3-service-rate", Indicator::ServiceRatePct),
        ("table3-s3-wait", Indicator::WaitMin),
        ("table3-s3-detour", Indicator::DetourMin),
    ] {
        out.extend(per_fleet(
            stem,
            format!("Table 3, s3: GMOMatch {} by flexibility, per fleet (cap 6", ind.label()),
            "flexibility f (min)",
            ind,
            false,
        ));
    }
    out
}

// ---------------------------------------------------------------------------------------------------
// README.md

struct Readme<'a> {
    records: &'a [RunRecord],
    groups: &'a [Group],
    claims: &'a [Claim],
    timing_claims: &'a [Claim],
    issues: &'a [RunIssue],
    gap: Option<&'a GapReference>,
    figs: &'a [PathBuf],
    figure_note: Option<&'a str>,
    fig10: &'a Table,
    table3: &'a Table,
    smoke_test: bool,
}

/// The distinct values of `f` over the records, joined.
fn distinct(records: &[RunRecord], f: impl Fn(&RunRecord) -> String) -> String {
    let mut v: Vec<String> = records.iter().map(f).collect();
    v.sort();
    v.dedup();
    if v.is_empty() {
        "–".into()
    } else {
        v.join(", ")
    }
}

/// The smoke test's warning, at the top of its README and `timing.md`.
fn smoke_banner() -> String {
    format!(
        "**A smoke test, not findings.** These are the runs of `ridematch reproduce paper --quick`: one seed per \
         point, a subset of the points, demand and fleet scaled by {}. They check that the pipeline runs from \
         the scenarios to this report; their verdicts say nothing about the paper (the full run, `ridematch \
         reproduce paper`, gives other ones).\n\n",
        crate::study::paper::QUICK_SCALE
    )
}

/// `N claims on simulated quantities: a hold, b hold in direction only, c do not hold, d not run`:
/// the README's count of `claims`.
pub fn count_sentence(claims: &[Claim]) -> String {
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    format!(
        "{} claims on simulated quantities: {} hold, {} hold in direction only, {} do not hold, {} not run",
        claims.len(),
        count(Verdict::Holds),
        count(Verdict::DirectionOnly),
        count(Verdict::DoesNotHold),
        count(Verdict::NotRun),
    )
}

/// A verdict cell: `**holds**`, with ` (smoke test)` in a smoke test.
/// A claim as a row of the Markdown claims tables: statement, paper, ours, verdict, reason.
fn claim_row(c: &Claim, smoke_test: bool) -> Vec<String> {
    vec![c.statement.clone(), c.theirs.clone(), c.ours.clone(), verdict_cell(c.verdict, smoke_test), c.reason.clone()]
}

fn verdict_cell(v: Verdict, smoke_test: bool) -> String {
    if smoke_test {
        format!("**{v}** (smoke test)")
    } else {
        format!("**{v}**")
    }
}

fn readme(r: &Readme<'_>) -> String {
    let mut s = if r.smoke_test {
        String::from("# Smoke test of the reproduction of Meshkani & Farooq (GMOMatch): Fig. 10 and Table 3\n\n")
    } else {
        String::from("# Reproduction of Meshkani & Farooq (GMOMatch): Fig. 10 and Table 3\n\n")
    };
    if r.smoke_test {
        s.push_str(&smoke_banner());
    }
    let seeds = distinct(r.records, |x| x.spec.seed.to_string());
    s.push_str(&format!(
        "{} runs in {} groups (scenario × algorithm × option set), seeds {seeds}; ridematch {}. Each indicator is \
         the mean over seeds with its 95 % confidence half-width (Student t, n − 1 degrees of freedom; none for \
         one seed). The published numbers are `paper_results.csv` ({PAPER_SOURCE}), copied here from \
         `instances/paper/paper_results.csv`.\n\n",
        r.records.len(),
        r.groups.len(),
        env!("CARGO_PKG_VERSION"),
    ));
    let what = if r.smoke_test { " (smoke-test verdicts: not findings)" } else { "" };
    s.push_str(&format!(
        "## Claims\n\n{}{what}. The claim on computation time rests on measured (wall-clock) times, which \
         differ from run to run: it is judged in `timing.md`.\n\n",
        count_sentence(r.claims)
    ));
    let mut t =
        Table::new(&["claim", "paper", "ours (GMOMatch vs Simonetto, or the two settings)", "verdict", "reason"]);
    for c in r.claims {
        t.push(claim_row(c, r.smoke_test));
    }
    for c in r.timing_claims {
        t.push(vec![
            c.statement.clone(),
            c.theirs.clone(),
            "measured times: in `timing.md`".into(),
            "in `timing.md`".into(),
            "wall-clock times, judged apart".into(),
        ]);
    }
    s.push_str(&t.markdown());
    s.push_str(
        "\nOurs: `mean ± 95 % half-width` per side, then the relative change. The same list is in `claims.csv` \
         (without the computation-time claim, which is in `timing.md`).\n\n",
    );
    s.push_str(&format!(
        "### Verdict rules\n\n\
         Each side is a mean over seeds with its 95 % half-width `h` (0 for one seed); `a` is the treatment \
         (GMOMatch, more demand, capacity 10, f = 10 min), `b` the baseline, `c = a / b − 1` our relative change \
         and `p` the paper's.\n\n\
         - **Change claims**: the direction is *resolved* when `|a − b| > √(h_a² + h_b²)` (one seed each: when \
         `a ≠ b`). `holds` when resolved with the sign of `p` and `|c − p| ≤ max({:.0} % · |p|, {:.0} points)`; \
         `holds in direction only` when resolved with the sign of `p` but outside that band; `does not hold` for \
         the opposite sign or an unresolved difference.\n\
         - **About equal** (wait, detour): `holds` when `|c| ≤ {:.0} %`, else `does not hold`.\n\
         - **Capacity 10 at fleet 210**: `holds` when the mean service rate is at least {} % and the gain over \
         capacity 4 holds as a change claim, with the paper's gain from its two rows (as for the capacity claim \
         below it); `holds in direction only` when the gain is resolved upward but the level or the magnitude \
         misses; else `does not hold`.\n\
         - A claim over several fleets takes the worst verdict of those that ran; `not run` when none ran (the \
         reason names the missing runs). Table 3's changes are the paper's own between its rows.\n\n",
        100.0 * paper_claims::MAGNITUDE_TOLERANCE,
        100.0 * paper_claims::MAGNITUDE_FLOOR,
        100.0 * paper_claims::EQUAL_TOLERANCE,
        paper_claims::FULL_SERVICE_PCT,
    ));
    s.push_str(&setting_section(r.records));
    s.push_str(&format!(
        "## Fig. 10\n\nCells: ours `mean ± 95 % half-width` over seeds, the paper's value in brackets where \
         `paper_results.csv` has one (Fig. 10's are read off the text: service rate at fleet 290, VKT at 230–270). \
         `fig10.csv` has the same with separate columns; the computation times (Fig. 10h) are in `timing.md`.\n\n{}",
        r.fig10.markdown()
    ));
    s.push_str(&scaled_note(r.groups, |p| is_fig10(&p)));
    s.push_str(&figure_list(r.figs, r.figure_note, "fig10"));
    s.push_str(&format!(
        "## Table 3\n\nEvery row of the paper's Table 3 (GMOMatch only; its values in brackets) with ours for \
         GMOMatch and Simonetto. Its cost and solution time columns are in `timing.md`, beside our measured \
         times.\n\n{}",
        r.table3.markdown()
    ));
    s.push_str(&scaled_note(r.groups, |p| !is_fig10(&p)));
    s.push_str(&figure_list(r.figs, None, "table3"));
    s.push_str(&others_section(r.groups, r.gap));
    s.push_str(
        "## Runs to note\n\nRuns that ended at the time cap, had updates cut by a limit, or a solver failure:\n\n",
    );
    if r.issues.is_empty() {
        s.push_str("none.\n\n");
    } else {
        for i in r.issues {
            s.push_str(&format!("- `{}`: {}\n", i.id, i.what.join("; ")));
        }
        s.push('\n');
    }
    s.push_str(&files_section(r.figs, r.figure_note));
    s
}

/// The report's files. The figures are listed as drawn: SVG, and the same as PNG bitmaps (which the
/// repository does not keep: `.gitignore` has `reports/**/*.png`).
fn files_section(figs: &[PathBuf], figure_note: Option<&str>) -> String {
    let mut s = String::from(
        "## Files\n\n- `fig10.csv`, `fig10.md`, `table3.csv`, `table3.md`: the tables above (CSV: `_mean`, `_ci95`, \
         `_paper` per indicator).\n- `aggregates.csv`: every group, paper scenario or not, every simulated \
         indicator.\n- `claims.csv`: the claims on simulated quantities and their verdicts.\n\
         - `paper_results.csv`: the published numbers.\n\
         - `timing.md`, `timing.csv`: the measured computation times per update and the claim on them.\n",
    );
    let svgs = figs.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")).count();
    match figure_note {
        Some(n) => s.push_str(&format!("- no figures: {n}\n")),
        None if svgs > 0 => s.push_str(&format!(
            "- {svgs} figures, each as `.svg` and as a `.png` bitmap (a repository may keep the SVGs only).\n"
        )),
        None => {}
    }
    s.push_str(&format!(
        "\nEvery file but {} is the same bytes for the same runs: those hold wall-clock times.\n",
        TIMING_FILES.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", ")
    ));
    s
}

// ---------------------------------------------------------------------------------------------------
// timing.md

struct Timing<'a> {
    groups: &'a [Group],
    paper: &'a [PaperRow],
    claims: &'a [Claim],
    figs: &'a [PathBuf],
    figure_note: Option<&'a str>,
    smoke_test: bool,
}

fn timing_md(t: &Timing<'_>) -> String {
    let mut s = String::from("# Computation times of the reproduction (wall-clock)\n\n");
    if t.smoke_test {
        s.push_str(&smoke_banner());
    }
    s.push_str(
        "The matcher's measured times per update: cost calculation, solution, and their sum, the computation \
         time, as mean ± 95 % half-width over seeds. They are wall-clock seconds on the machine that ran the \
         runs, with other runs in parallel (`--jobs`): they differ from run to run and from machine to machine, \
         so they are kept here, apart from the rest of the report (`README.md`), which is the same bytes for \
         the same runs. `timing.csv` has every group.\n\n## Claim\n\n",
    );
    let mut c = Table::new(&["claim", "paper", "ours (GMOMatch vs Simonetto)", "verdict", "reason"]);
    for cl in t.claims {
        c.push(claim_row(cl, t.smoke_test));
    }
    s.push_str(&c.markdown());
    s.push_str(&format!(
        "\nThe change rule of `README.md` on the ratio of the two means: `holds` when GMOMatch's time is \
         resolved above Simonetto's and the ratio is within a quarter of the paper's excess (`×6.8`, `p = 5.8`: \
         ×{:.2} … ×{:.2}).\n\n",
        1.0 + 5.8 * (1.0 - paper_claims::MAGNITUDE_TOLERANCE),
        1.0 + 5.8 * (1.0 + paper_claims::MAGNITUDE_TOLERANCE),
    ));
    let wall = &Indicator::WALL_CLOCK;
    let fig10 = points_table(t.groups, t.paper, is_fig10, wall);
    s.push_str(&format!(
        "## Fig. 10h\n\nEvery algorithm and option set at the Fig. 10 fleets.\n\n{}",
        fig10.markdown.markdown()
    ));
    if let Some(n) = t.figure_note {
        s.push_str(&format!("\nFigures not drawn: {n}\n"));
    }
    if t.figs.iter().any(|p| p.file_name().is_some_and(|n| n == format!("{TIMING_FIGURE}.svg").as_str())) {
        s.push_str(&format!("\n![{TIMING_FIGURE}.svg]({TIMING_FIGURE}.svg)\n"));
    }
    let table3 = points_table(t.groups, t.paper, |p| !is_fig10(p), wall);
    s.push_str(&format!(
        "\n## Table 3\n\nThe paper's cost and solution times in brackets, as printed: it does not say per what they \
         are (its Fig. 10h gives seconds per call), so no claim rests on them; ours are seconds per update.\n\n{}",
        table3.markdown.markdown()
    ));
    s
}

/// What differs from the paper's setting, as facts of the runs.
fn setting_section(records: &[RunRecord]) -> String {
    let networks = distinct(records, |x| format!("`{}`", x.spec.scenario.network));
    let traffic = distinct(records, |x| {
        format!("{:?} (flow capacity factor {})", x.summary.traffic, x.spec.scenario.traffic.flow_capacity_factor)
            .to_lowercase()
    });
    let od = distinct(records, |x| format!("{:?}", x.spec.scenario.demand.od).to_lowercase());
    let on_downtown = records.iter().all(|x| x.spec.scenario.network == "downtown");
    let network_note = if on_downtown {
        "The embedded `downtown` is a synthetic grid stand-in of the paper's extent (3.14 × 3.31 km, 268 \
         nodes, 839 links), not the Downtown Toronto network; trips on it are short (the private trips drive \
         about 2.4 km on average), so travel times are shorter than the paper's."
    } else {
        "Not the paper's Downtown Toronto: every scenario keeps the paper's load per node (trips and fleet \
         scaled by nodes / 268) on this network's own links and capacities, with its own OD matrix where it \
         has one."
    };
    let traffic_note = if on_downtown {
        "link queues, not the paper's micro-traffic simulator; the flow capacity factor 0.44 was calibrated \
         to the paper's speed band (21.5–23.5 km/h), not its travel times."
    } else {
        "link queues, not the paper's micro-traffic simulator; the network's own capacities, not calibrated \
         to the paper's speed band."
    };
    format!(
        "## The setting against the paper's\n\n\
         - **Network**: {networks}. {network_note}\n\
         - **Traffic**: {traffic}: {traffic_note}\n\
         - **Demand**: OD model {od}; the paper's OD data are not public.\n\
         - **Repetitions**: several seeds per point with 95 % intervals; the paper reports one run per point.\n\n"
    )
}

/// The groups run with another setting than their paper point's (scaled-down copies).
fn scaled_note(groups: &[Group], keep: impl Fn(PaperPoint) -> bool) -> String {
    let scaled: Vec<String> = groups
        .iter()
        .filter(|g| g.point.is_some_and(|p| keep(p) && !g.setup.matches(p)))
        .map(|g| format!("`{}` {}: {}", g.scenario_name, g.variant(), g.setup.describe()))
        .collect();
    if scaled.is_empty() {
        return "\n".into();
    }
    format!(
        "\n\\* ran with another setting than the paper point its name stands for (a scaled-down copy): {}.\n\n",
        scaled.join("; ")
    )
}

fn figure_list(figs: &[PathBuf], note: Option<&str>, prefix: &str) -> String {
    let mut s = String::new();
    if let Some(n) = note {
        s.push_str(&format!("Figures not drawn: {n}\n\n"));
    }
    for f in figs.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()) {
        if f.starts_with(prefix) && f.ends_with(".svg") && !f.starts_with(TIMING_FIGURE) {
            s.push_str(&format!("![{f}]({f})\n\n"));
        }
    }
    s
}

/// Every variant at the Fig. 10 fleets where others than the paper's two ran (all Fig. 10 fleets when
/// none did), with the gap study's served gap beside the dynamic service rate.
fn others_section(groups: &[Group], gap: Option<&GapReference>) -> String {
    let fig10: Vec<&Group> = groups.iter().filter(|g| matches!(g.point, Some(PaperPoint::Fig10 { .. }))).collect();
    let mut fleets: Vec<PaperPoint> =
        fig10.iter().filter(|g| !g.is_plain("gmomatch") && !g.is_plain("simonetto")).filter_map(|g| g.point).collect();
    if fleets.is_empty() {
        fleets = fig10.iter().filter_map(|g| g.point).collect();
    }
    fleets.sort_by_key(point_order);
    fleets.dedup();
    let mut s = String::from(
        "## Alonso-Mora and GMOMatch options in the same runs; batch optimality gap\n\n\
         Every algorithm and option set at the Fig. 10 fleets where more than the paper's two ran, beside its \
         batch optimality gap from the gap study (mean served gap `(served* − served) / served*` in the \
         largest family with proven optima, and in the largest against the LP bound, an upper bound on the \
         gap). ",
    );
    match gap {
        Some(g) => s.push_str(&format!("Gap reference: `{}`.\n\n", g.source)),
        None => s.push_str("No gap reference was given: the gap columns are empty.\n\n"),
    }
    let mut t = Table::new(&[
        "fleet",
        "algorithm",
        "options",
        "seeds",
        "service rate (%)",
        "batch served gap (exact)",
        "batch served gap (LP bound)",
        "VKT (km per vehicle)",
        "wait (min)",
        "detour (min)",
    ]);
    let gap_cell = |p: Option<&GapPoint>| {
        p.map_or_else(
            || "–".to_string(),
            |p| format!("{:.1} % ({}, n = {})", 100.0 * p.served_gap_mean, p.family, p.instances),
        )
    };
    let mut rows: Vec<&&Group> = fig10.iter().filter(|g| g.point.is_some_and(|p| fleets.contains(&p))).collect();
    rows.sort_by(|a, b| {
        (a.point.map(|p| point_order(&p)), algo_rank(&a.algorithm), &a.label).cmp(&(
            b.point.map(|p| point_order(&p)),
            algo_rank(&b.algorithm),
            &b.label,
        ))
    });
    for g in rows {
        let entry = gap.and_then(|r| r.get(&g.gap_name()));
        let ci = |i: Indicator| g.get(i).map_or_else(|| "–".to_string(), |m| fmt_ci(m, i.digits()));
        t.push(vec![
            g.point.map_or(0, |p| coordinates(p).0).to_string(),
            g.variant(),
            if g.setup.options.is_empty() { "–".into() } else { g.setup.options.join(" ") },
            g.seeds.len().to_string(),
            ci(Indicator::ServiceRatePct),
            gap_cell(entry.and_then(|e| e.exact.as_ref())),
            gap_cell(entry.and_then(|e| e.lp_bound.as_ref())),
            ci(Indicator::VktKmPerVehicle),
            ci(Indicator::WaitMin),
            ci(Indicator::DetourMin),
        ]);
    }
    if t.rows.is_empty() {
        s.push_str("No Fig. 10 run.\n\n");
    } else {
        s.push_str(&t.markdown());
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_reference_keeps_the_largest_families() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("aggregates.csv");
        std::fs::write(
            &path,
            "family,algorithm,instances,served_gap_mean,x\nsize 2x4,gmomatch,5,0.0,1\nsize 20x60,gmomatch,5,0.235879,1\n\
             size 10x30,gmomatch,5,0.25,1\nsize 40x120 (LP bound),gmomatch,5,0.254271,1\ncapacity 2,gmomatch,5,0.9,1\n\
             size 4x8,simonetto,4,0.4,1\n",
        )
        .expect("write");
        let g = read_gap_reference(&path).expect("reads");
        let gm = g.get("gmomatch").expect("gmomatch");
        assert_eq!(gm.exact.as_ref().map(|p| (p.family.as_str(), p.served_gap_mean)), Some(("size 20x60", 0.235879)));
        assert_eq!(gm.lp_bound.as_ref().map(|p| p.family.as_str()), Some("size 40x120 (LP bound)"));
        let sim = g.get("simonetto").expect("simonetto");
        assert_eq!((sim.exact.as_ref().map(|p| p.instances), sim.lp_bound.is_none()), (Some(4), true));
        std::fs::write(&path, "family,algorithm\nsize 2x4,gmomatch\n").expect("write");
        assert!(read_gap_reference(&path).unwrap_err().to_string().contains("no column 'instances'"));
    }

    #[test]
    fn the_shipped_gap_study_reads() {
        let g = read_gap_reference(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/reports/gap/aggregates.csv")))
            .expect("reports/gap/aggregates.csv reads");
        for a in ["gmomatch", "simonetto", "alonso-mora"] {
            assert!(g.get(a).is_some_and(|e| e.exact.is_some() && e.lp_bound.is_some()), "{a}");
        }
    }
}
