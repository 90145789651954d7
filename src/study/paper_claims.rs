//! The paper's claims (Meshkani & Farooq, §4: Fig. 10 and Table 3) checked against our runs, each by a
//! stated rule on the numbers, never a fixed verdict. No I/O; [`crate::report::paper`] writes them.
//!
//! The rules (`a` the treatment, e.g. GMOMatch or the larger capacity, `b` the baseline; each a mean
//! over seeds with its 95 % half-width `h`, 0 for one seed):
//! - **a change** (the paper states a relative change `p`): the direction is *resolved* when
//!   `|a − b| > √(h_a² + h_b²)` (with one seed each: when `a ≠ b`). Ours is `c = a / b − 1`. The claim
//!   **holds** when the direction is resolved, `c` has the sign of `p` and `|c − p| ≤ max(0.25·|p|, 0.02)`
//!   (within a quarter of the paper's effect, at least two percentage points); **holds in direction
//!   only** when resolved with the sign of `p` but outside that band; else it **does not hold**
//!   (opposite sign, or a difference the intervals do not resolve).
//! - **about equal** (the paper: "no significant differences"): holds when `|c| ≤ 10 %`, else does not
//!   hold.
//! - **a level** (100 % service): holds when the mean is at least 99 %.
//! - A claim over several points (fleets, say) takes the worst verdict of the points that ran, and is
//!   **not run** only when none ran; every claim always gets a verdict.

use crate::study::paper_stats::{paper_row, Group, Indicator, PaperPoint, PaperRow};
use crate::study::stats::MeanCi;
use serde::Serialize;

/// A quarter of the paper's effect: the magnitude band of a change claim.
pub const MAGNITUDE_TOLERANCE: f64 = 0.25;
/// The band is at least this wide (two percentage points) around small effects.
pub const MAGNITUDE_FLOOR: f64 = 0.02;
/// "About equal": relative difference at most 10 %.
pub const EQUAL_TOLERANCE: f64 = 0.10;
/// "Reaches 100 % service": a mean service rate of at least 99 %.
pub const FULL_SERVICE_PCT: f64 = 99.0;

/// A claim's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Verdict {
    /// Direction and magnitude within the tolerance.
    Holds,
    /// The direction, not the magnitude.
    DirectionOnly,
    /// The opposite direction, an unresolved difference, or outside an equality band.
    DoesNotHold,
    /// A run the claim needs is missing.
    NotRun,
}

impl Verdict {
    /// The report's word for it.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::DirectionOnly => "holds in direction only",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotRun => "not run",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A verdict on one comparison, with our relative change and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Judgement {
    /// The verdict.
    pub verdict: Verdict,
    /// Our relative change `a / b − 1` (`None`: `b` is 0).
    pub change: Option<f64>,
    /// Why, when the verdict is not `holds` (empty otherwise).
    pub reason: String,
}

/// `+12.3 %`, or `×6.8` when `ratio`.
pub fn fmt_change(c: f64, ratio: bool) -> String {
    if ratio {
        format!("×{:.2}", 1.0 + c)
    } else {
        format!("{:+.1} %", 100.0 * c)
    }
}

/// `80.1 ± 1.2`, or `80.1 (1 seed)` without an interval.
pub fn fmt_ci(m: &MeanCi, digits: usize) -> String {
    match m.half_width {
        Some(h) => format!("{:.digits$} ± {h:.digits$}", m.mean),
        None => format!("{:.digits$} (1 seed)", m.mean),
    }
}

fn resolved(a: &MeanCi, b: &MeanCi) -> (bool, f64) {
    let hd = a.hw().hypot(b.hw());
    ((a.mean - b.mean).abs() > hd, hd)
}

fn relative(a: &MeanCi, b: &MeanCi) -> Option<f64> {
    (b.mean.abs() > 1e-12).then(|| a.mean / b.mean - 1.0)
}

/// The change rule: `a` against `b` where the paper states the relative change `paper`; `ratio` shows
/// changes as factors (`×6.8`) in the reason.
///
/// ```
/// use ridematch::study::paper_claims::{judge_change, Verdict};
/// use ridematch::study::stats::MeanCi;
/// let m = |mean, h| MeanCi { n: 5, mean, half_width: Some(h) };
/// assert_eq!(judge_change(&m(130.0, 2.0), &m(100.0, 2.0), 0.32, false).verdict, Verdict::Holds);
/// assert_eq!(judge_change(&m(105.0, 2.0), &m(100.0, 2.0), 0.32, false).verdict, Verdict::DirectionOnly);
/// assert_eq!(judge_change(&m(101.0, 2.0), &m(100.0, 2.0), 0.32, false).verdict, Verdict::DoesNotHold);
/// ```
pub fn judge_change(a: &MeanCi, b: &MeanCi, paper: f64, ratio: bool) -> Judgement {
    let (ok, hd) = resolved(a, b);
    let change = relative(a, b);
    let same_sign = (a.mean - b.mean).signum() == paper.signum();
    let (verdict, reason) = if !ok {
        (Verdict::DoesNotHold, format!("difference {:+.4} within the 95 % intervals (±{hd:.4})", a.mean - b.mean))
    } else if !same_sign {
        (Verdict::DoesNotHold, "opposite direction".to_string())
    } else {
        match change {
            None => (Verdict::DirectionOnly, "baseline 0: no relative change".to_string()),
            Some(c) => {
                let tol = (MAGNITUDE_TOLERANCE * paper.abs()).max(MAGNITUDE_FLOOR);
                if (c - paper).abs() <= tol {
                    (Verdict::Holds, String::new())
                } else {
                    let (lo, hi) = (fmt_change(paper - tol, ratio), fmt_change(paper + tol, ratio));
                    (Verdict::DirectionOnly, format!("magnitude {} outside {lo} … {hi}", fmt_change(c, ratio)))
                }
            }
        }
    };
    Judgement { verdict, change, reason }
}

/// The "about equal" rule: holds when `|a / b − 1| ≤ 10 %` (both 0 counts as equal).
pub fn judge_equal(a: &MeanCi, b: &MeanCi) -> Judgement {
    let change = relative(a, b);
    let equal = match change {
        Some(c) => c.abs() <= EQUAL_TOLERANCE,
        None => a.mean.abs() <= 1e-12,
    };
    if equal {
        return Judgement { verdict: Verdict::Holds, change, reason: String::new() };
    }
    let (ok, _) = resolved(a, b);
    let by = change.map_or_else(|| format!("{:+.3}", a.mean - b.mean), |c| fmt_change(c, false));
    let ci = if ok { "resolved by the 95 % intervals" } else { "though within the 95 % intervals" };
    Judgement {
        verdict: Verdict::DoesNotHold,
        change,
        reason: format!("differs by {by}, beyond ±{:.0} % ({ci})", 100.0 * EQUAL_TOLERANCE),
    }
}

/// The level rule: holds when the mean is at least `threshold`.
pub fn judge_level(a: &MeanCi, threshold: f64) -> Judgement {
    if a.mean >= threshold {
        Judgement { verdict: Verdict::Holds, change: None, reason: String::new() }
    } else {
        Judgement {
            verdict: Verdict::DoesNotHold,
            change: None,
            reason: format!("mean {:.2} below {threshold}", a.mean),
        }
    }
}

/// A claim of the paper with our number, theirs and the verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// A stable id, e.g. `fig10-service-290`.
    pub id: String,
    /// What the paper says.
    pub statement: String,
    /// The paper's number.
    pub theirs: String,
    /// Ours.
    pub ours: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Why, when it is not `holds` (or what was not run).
    pub reason: String,
    /// The rule applied.
    pub rule: &'static str,
}

const RULE_CHANGE: &str = "change";
const RULE_EQUAL: &str = "about equal";
const RULE_LEVEL: &str = "level and change";

/// Which comparison a point is judged by.
#[derive(Clone, Copy)]
enum Kind {
    Change { ratio: bool },
    Equal,
}

/// One point of a claim: where, our two sides (or why missing) and the paper's change.
struct Point {
    at: String,
    a: Result<MeanCi, String>,
    b: Result<MeanCi, String>,
    paper: f64,
}

/// The plain (no option label) group of `algorithm` at `point`.
fn group<'a>(groups: &'a [Group], point: PaperPoint, algorithm: &str) -> Option<&'a Group> {
    groups.iter().find(|g| g.point == Some(point) && g.is_plain(algorithm))
}

/// `ind` of `algorithm` at `point`, or why it is missing.
fn side(groups: &[Group], point: PaperPoint, algorithm: &str, ind: Indicator) -> Result<MeanCi, String> {
    let g = group(groups, point, algorithm).ok_or_else(|| format!("no {algorithm} run of {}", point.name()))?;
    g.get(ind).copied().ok_or_else(|| format!("{} has no {} (traffic off?)", point.name(), ind.label()))
}

fn judge_points(id: &str, statement: String, theirs: String, ind: Indicator, kind: Kind, points: Vec<Point>) -> Claim {
    let rule = match kind {
        Kind::Change { .. } => RULE_CHANGE,
        Kind::Equal => RULE_EQUAL,
    };
    let (mut ours, mut reasons, mut missing, mut verdict) = (Vec::new(), Vec::new(), Vec::new(), None::<Verdict>);
    for p in points {
        let (a, b) = match (p.a, p.b) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => {
                missing.push(format!("{}: {e}", p.at));
                continue;
            }
        };
        let j = match kind {
            Kind::Change { ratio } => judge_change(&a, &b, p.paper, ratio),
            Kind::Equal => judge_equal(&a, &b),
        };
        let ratio = matches!(kind, Kind::Change { ratio: true });
        let change = j.change.map_or_else(|| "–".to_string(), |c| fmt_change(c, ratio));
        let d = ind.digits();
        ours.push(format!("{}: {} vs {} → {change}", p.at, fmt_ci(&a, d), fmt_ci(&b, d)));
        if !j.reason.is_empty() {
            reasons.push(format!("{}: {}", p.at, j.reason));
        }
        verdict = Some(verdict.map_or(j.verdict, |v| v.max(j.verdict)));
    }
    let verdict = verdict.unwrap_or(Verdict::NotRun);
    if verdict == Verdict::NotRun && missing.is_empty() {
        missing.push("the paper gives no value to compare with".into());
    }
    if !missing.is_empty() {
        let what = if verdict == Verdict::NotRun { "not run" } else { "judged without (not run)" };
        reasons.push(format!("{what}: {}", missing.join("; ")));
    }
    Claim {
        id: id.to_string(),
        statement,
        theirs,
        ours: if ours.is_empty() { "–".to_string() } else { ours.join("; ") },
        verdict,
        reason: reasons.join("; "),
        rule,
    }
}

/// GMOMatch against Simonetto at Fig. 10's fleet `fleet` on `ind`.
fn fig10_point(groups: &[Group], fleet: u32, ind: Indicator, paper: f64) -> Point {
    let p = PaperPoint::Fig10 { fleet };
    Point {
        at: format!("fleet {fleet}"),
        a: side(groups, p, "gmomatch", ind),
        b: side(groups, p, "simonetto", ind),
        paper,
    }
}

/// The published Fig. 10 pair at `fleet` on `ind`, e.g. ` (95.39 vs 72.13)`, or nothing.
fn fig10_published(paper: &[PaperRow], fleet: u32, ind: Indicator) -> String {
    let p = PaperPoint::Fig10 { fleet };
    let v = |algo| paper_row(paper, p, algo).and_then(|r| r.value(ind));
    match (v("gmomatch"), v("simonetto")) {
        (Some(a), Some(b)) => format!(" ({a:.2} vs {b:.2})"),
        _ => String::new(),
    }
}

/// GMOMatch's published change from `lo` to `hi` on `ind` (Table 3).
fn table3_change(paper: &[PaperRow], hi: PaperPoint, lo: PaperPoint, ind: Indicator) -> Option<f64> {
    let a = paper_row(paper, hi, "gmomatch")?.value(ind)?;
    let b = paper_row(paper, lo, "gmomatch")?.value(ind)?;
    (b.abs() > 1e-12).then(|| a / b - 1.0)
}

/// A Table 3 sensitivity claim: GMOMatch at `hi` against `lo`, for each `(label, hi, lo)`.
fn table3_claim(
    id: &str,
    statement: &str,
    paper: &[PaperRow],
    ind: Indicator,
    pairs: &[(String, PaperPoint, PaperPoint)],
    groups: &[Group],
) -> Claim {
    let mut theirs = Vec::new();
    let mut points = Vec::new();
    for (at, hi, lo) in pairs {
        let Some(c) = table3_change(paper, *hi, *lo, ind) else { continue };
        theirs.push(format!("{at}: {}", fmt_change(c, false)));
        points.push(Point {
            at: at.clone(),
            a: side(groups, *hi, "gmomatch", ind),
            b: side(groups, *lo, "gmomatch", ind),
            paper: c,
        });
    }
    judge_points(id, statement.to_string(), theirs.join("; "), ind, Kind::Change { ratio: false }, points)
}

/// Fig. 10's fleets.
pub const FIG10_FLEETS: [u32; 5] = [210, 230, 250, 270, 290];

/// Every claim on simulated quantities, in the report's order, each with a verdict computed from
/// `groups` (see the module's rules) against the published `paper` rows; the claim on computation
/// times is [`timing_claims`].
pub fn claims(groups: &[Group], paper: &[PaperRow]) -> Vec<Claim> {
    use Indicator::*;
    let mut out = Vec::new();
    let change = Kind::Change { ratio: false };
    for (fleet, p) in [(290, 0.32), (270, 0.33), (210, 0.25)] {
        out.push(judge_points(
            &format!("fig10-service-{fleet}"),
            format!("Fig. 10a: at fleet {fleet} GMOMatch serves {:.0} % more requests than Simonetto", 100.0 * p),
            format!("{}{}", fmt_change(p, false), fig10_published(paper, fleet, ServiceRatePct)),
            ServiceRatePct,
            change,
            vec![fig10_point(groups, fleet, ServiceRatePct, p)],
        ));
    }
    for (id, ind, p, what) in [
        (
            "fig10-vkt-290",
            VktKmPerVehicle,
            -0.1607,
            "Fig. 10b: at fleet 290 GMOMatch drives 16.07 % fewer km per vehicle",
        ),
        (
            "fig10-assignments-290",
            AssignmentsPerVehicle,
            0.32,
            "Fig. 10g: at fleet 290 GMOMatch makes 32 % more assignments per vehicle",
        ),
        (
            "fig10-travel-time-290",
            TrafficTravelTimeMin,
            -0.0426,
            "Fig. 10e: at fleet 290 the traffic travel time is 4.26 % lower with GMOMatch",
        ),
        (
            "fig10-speed-290",
            TrafficSpeedKmh,
            0.0407,
            "Fig. 10f: at fleet 290 the traffic speed is 4.07 % higher with GMOMatch",
        ),
    ] {
        out.push(judge_points(
            id,
            what.to_string(),
            fmt_change(p, false),
            ind,
            change,
            vec![fig10_point(groups, 290, ind, p)],
        ));
    }
    for (id, ind, what) in [
        ("fig10-wait-equal", WaitMin, "Fig. 10c: wait about equal for GMOMatch and Simonetto at every fleet"),
        ("fig10-detour-equal", DetourMin, "Fig. 10d: detour about equal for GMOMatch and Simonetto at every fleet"),
    ] {
        let points = FIG10_FLEETS.iter().map(|&f| fig10_point(groups, f, ind, 0.0)).collect();
        out.push(judge_points(id, what.to_string(), "no significant difference".into(), ind, Kind::Equal, points));
    }
    out.push(capacity_full(groups, paper));
    let cap = |fleet| {
        (format!("fleet {fleet}"), PaperPoint::Capacity { fleet, cap: 10 }, PaperPoint::Capacity { fleet, cap: 4 })
    };
    out.push(table3_claim(
        "table3-capacity-service",
        "Table 3 s2: raising capacity from 4 to 10 raises service at fleets 210, 230, 250",
        paper,
        ServiceRatePct,
        &[cap(210), cap(230), cap(250)],
        groups,
    ));
    let flex: Vec<(String, PaperPoint, PaperPoint)> = [170, 190, 210, 230]
        .into_iter()
        .map(|fleet| {
            (
                format!("fleet {fleet}"),
                PaperPoint::Flexibility { fleet, f_min: 10 },
                PaperPoint::Flexibility { fleet, f_min: 5 },
            )
        })
        .collect();
    let sensitivity = [
        (
            "table3-demand",
            "Table 3 s1: more demand at fixed fleet (150)",
            "",
            demand_pair(groups),
            [
                ("service", ServiceRatePct, "lowers the service rate"),
                ("detour", DetourMin, "lowers the detour"),
                ("wait", WaitMin, "lowers the wait"),
            ],
        ),
        (
            "table3-flexibility",
            "Table 3 s3: flexibility 10 min instead of 5",
            " at fleets 170–230",
            flex,
            [
                ("service", ServiceRatePct, "raises the service rate"),
                ("wait", WaitMin, "raises the wait"),
                ("detour", DetourMin, "raises the detour"),
            ],
        ),
    ];
    for (prefix, lead, tail, pairs, items) in sensitivity {
        for (suffix, ind, what) in items {
            let (id, statement) = (format!("{prefix}-{suffix}"), format!("{lead} {what}{tail}"));
            out.push(table3_claim(&id, &statement, paper, ind, &pairs, groups));
        }
    }
    out
}

/// The claims on measured (wall-clock) times, kept apart from [`claims`]: their numbers differ from
/// run to run and machine to machine. Fig. 10h: GMOMatch's computation time per update against
/// Simonetto's, as a ratio.
pub fn timing_claims(groups: &[Group]) -> Vec<Claim> {
    use Indicator::*;
    let comp = [(210, 4.0), (270, 5.0), (290, 5.8)];
    vec![judge_points(
        "fig10-computation",
        "Fig. 10h: GMOMatch's computation time per update is ×5 (fleet 210), ×6 (270), ×6.8 (290) Simonetto's"
            .to_string(),
        comp.iter().map(|&(f, p)| format!("fleet {f}: {}", fmt_change(p, true))).collect::<Vec<_>>().join("; "),
        ComputationTimeS,
        Kind::Change { ratio: true },
        comp.iter().map(|&(f, p)| fig10_point(groups, f, ComputationTimeS, p)).collect(),
    )]
}

/// The lowest and highest demand of Table 3's scenario 1 that GMOMatch ran (the paper's 10 % and 25 %
/// when both ran); the pair the paper's endpoints stand for otherwise, to be reported as not run.
fn demand_pair(groups: &[Group]) -> Vec<(String, PaperPoint, PaperPoint)> {
    let mut ran: Vec<u32> = groups
        .iter()
        .filter(|g| g.is_plain("gmomatch"))
        .filter_map(|g| match g.point {
            Some(PaperPoint::Demand { demand_pct }) if [10, 15, 20, 25].contains(&demand_pct) => Some(demand_pct),
            _ => None,
        })
        .collect();
    ran.sort_unstable();
    let (lo, hi) = match (ran.first(), ran.last()) {
        (Some(&lo), Some(&hi)) if hi > lo => (lo, hi),
        _ => (10, 25),
    };
    vec![(
        format!("demand {lo} → {hi} %"),
        PaperPoint::Demand { demand_pct: hi },
        PaperPoint::Demand { demand_pct: lo },
    )]
}

/// Table 3 s2: capacity 10 reaches 100 % service at fleet 210, with the gain over capacity 4 that
/// the paper's two rows give (100.00 against 79.44: +25.9 %), computed as the companion claim
/// `table3-capacity-service` computes it.
fn capacity_full(groups: &[Group], paper: &[PaperRow]) -> Claim {
    let (p10, p4) = (PaperPoint::Capacity { fleet: 210, cap: 10 }, PaperPoint::Capacity { fleet: 210, cap: 4 });
    let ind = Indicator::ServiceRatePct;
    let published = |p| paper_row(paper, p, "gmomatch").and_then(|r| r.value(ind));
    let gain = table3_change(paper, p10, p4, ind);
    let stated = gain.map_or_else(String::new, |c| format!(", {} over capacity 4", fmt_change(c, false)));
    let theirs = match (published(p10), published(p4), gain) {
        (Some(a), Some(b), Some(c)) => format!("{a:.2} % vs {b:.2} % ({})", fmt_change(c, false)),
        _ => "100 %".to_string(),
    };
    let mut claim = Claim {
        id: "table3-capacity-full-210".into(),
        statement: format!("Table 3 s2: capacity 10 reaches 100 % service at fleet 210{stated}"),
        theirs,
        ours: "–".into(),
        verdict: Verdict::NotRun,
        reason: String::new(),
        rule: RULE_LEVEL,
    };
    let Some(paper_gain) = gain else {
        claim.reason = "not run: the paper gives no value to compare with".into();
        return claim;
    };
    let (a, b) = match (side(groups, p10, "gmomatch", ind), side(groups, p4, "gmomatch", ind)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            claim.reason = format!("not run: {e}");
            return claim;
        }
    };
    let level = judge_level(&a, FULL_SERVICE_PCT);
    let gain = judge_change(&a, &b, paper_gain, false);
    claim.ours = format!(
        "{} vs {} → {}",
        fmt_ci(&a, 1),
        fmt_ci(&b, 1),
        gain.change.map_or_else(|| "–".to_string(), |c| fmt_change(c, false))
    );
    claim.verdict = match (level.verdict, gain.verdict) {
        (Verdict::Holds, Verdict::Holds) => Verdict::Holds,
        (_, Verdict::Holds | Verdict::DirectionOnly) => Verdict::DirectionOnly,
        _ => Verdict::DoesNotHold,
    };
    claim.reason = [level.reason, gain.reason].into_iter().filter(|r| !r.is_empty()).collect::<Vec<_>>().join("; ");
    claim
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(mean: f64, h: Option<f64>) -> MeanCi {
        MeanCi { n: if h.is_some() { 5 } else { 1 }, mean, half_width: h }
    }

    #[test]
    fn every_verdict_of_the_change_rule() {
        // +30 % against a stated +32 %: within the band 24 … 40 %.
        assert_eq!(judge_change(&m(65.0, Some(1.0)), &m(50.0, Some(1.0)), 0.32, false).verdict, Verdict::Holds);
        // +10 %: right direction, too small.
        let j = judge_change(&m(55.0, Some(1.0)), &m(50.0, Some(1.0)), 0.32, false);
        assert_eq!(j.verdict, Verdict::DirectionOnly);
        assert!(j.reason.contains("+10.0 %"), "{}", j.reason);
        // The intervals overlap: not resolved.
        let j = judge_change(&m(55.0, Some(4.0)), &m(50.0, Some(4.0)), 0.32, false);
        assert_eq!(j.verdict, Verdict::DoesNotHold);
        assert!(j.reason.contains("within the 95 %"), "{}", j.reason);
        // Opposite direction.
        assert_eq!(judge_change(&m(45.0, Some(1.0)), &m(50.0, Some(1.0)), 0.32, false).verdict, Verdict::DoesNotHold);
        // One seed each: the sign of the difference decides the direction.
        assert_eq!(judge_change(&m(9.6, None), &m(10.0, None), -0.0426, false).verdict, Verdict::Holds);
        // A small effect has a band of at least 2 points: −4.26 % ± 2 points.
        assert_eq!(judge_change(&m(9.4, None), &m(10.0, None), -0.0426, false).verdict, Verdict::Holds);
        assert_eq!(judge_change(&m(9.0, None), &m(10.0, None), -0.0426, false).verdict, Verdict::DirectionOnly);
        // Ratios: ×6.8 stated, ×6 is within ±1.45.
        let j = judge_change(&m(6.0, None), &m(1.0, None), 5.8, true);
        assert_eq!((j.verdict, fmt_change(j.change.unwrap(), true)), (Verdict::Holds, "×6.00".to_string()));
        assert_eq!(judge_change(&m(2.0, None), &m(1.0, None), 5.8, true).verdict, Verdict::DirectionOnly);
    }

    #[test]
    fn equality_and_level_rules() {
        assert_eq!(judge_equal(&m(4.2, Some(0.3)), &m(4.0, Some(0.3))).verdict, Verdict::Holds);
        let j = judge_equal(&m(5.0, Some(0.1)), &m(4.0, Some(0.1)));
        assert_eq!(j.verdict, Verdict::DoesNotHold);
        assert!(j.reason.contains("+25.0 %") && j.reason.contains("resolved"), "{}", j.reason);
        assert_eq!(judge_equal(&m(0.0, None), &m(0.0, None)).verdict, Verdict::Holds);
        assert_eq!(judge_level(&m(99.5, None), FULL_SERVICE_PCT).verdict, Verdict::Holds);
        assert_eq!(judge_level(&m(97.0, None), FULL_SERVICE_PCT).verdict, Verdict::DoesNotHold);
    }

    fn shipped_paper() -> Vec<PaperRow> {
        crate::study::paper_stats::parse_paper_results(
            "paper_results.csv",
            include_str!("../../instances/paper/paper_results.csv"),
        )
        .expect("the shipped file parses")
    }

    /// GMOMatch at `point` with a service rate of `sr` % (5 seeds, half-width 0.1).
    fn gm_group(point: PaperPoint, sr: f64) -> Group {
        let mut stats = vec![None; Indicator::ALL.len()];
        stats[0] = Some(MeanCi { n: 5, mean: sr, half_width: Some(0.1) });
        Group {
            scenario_name: point.name(),
            algorithm: "gmomatch".into(),
            label: String::new(),
            point: Some(point),
            seeds: vec![1, 2, 3, 4, 5],
            setup: crate::study::paper_stats::Setup {
                fleet: 210,
                capacity: 4,
                flexibility_min: 5.0,
                update_interval_s: 30,
                trips: 5487.0,
                shared_share: 0.25,
                options: Vec::new(),
            },
            stats,
        }
    }

    #[test]
    fn both_capacity_claims_judge_the_papers_own_gain() {
        // Table 3: 100.00 % at capacity 10 against 79.44 % at capacity 4, a gain of +25.9 % (not +25 %).
        // Ours +19.0 % with full service: inside +25 % ± a quarter (18.75 … 31.25 %), outside +25.9 % ±
        // a quarter (19.4 … 32.4 %).
        let groups = [
            gm_group(PaperPoint::Capacity { fleet: 210, cap: 10 }, 99.5),
            gm_group(PaperPoint::Capacity { fleet: 210, cap: 4 }, 99.5 / 1.19),
        ];
        let all = claims(&groups, &shipped_paper());
        let by_id = |id: &str| all.iter().find(|c| c.id == id).expect(id);
        let (full, service) = (by_id("table3-capacity-full-210"), by_id("table3-capacity-service"));
        assert!(full.statement.ends_with("+25.9 % over capacity 4"), "{}", full.statement);
        assert_eq!(full.theirs, "100.00 % vs 79.44 % (+25.9 %)");
        assert_eq!(full.verdict, Verdict::DirectionOnly, "{}", full.reason);
        let band = |r: &str| r.split("outside ").nth(1).map(|b| b.split(';').next().unwrap_or(b).to_string());
        assert_eq!(band(&full.reason), Some("+19.4 % … +32.4 %".to_string()), "{}", full.reason);
        assert_eq!(band(&full.reason), band(&service.reason), "{} / {}", full.reason, service.reason);
    }

    #[test]
    fn the_computation_time_claim_is_apart() {
        let paper = shipped_paper();
        assert!(claims(&[], &paper).iter().all(|c| c.id != "fig10-computation"));
        let t = timing_claims(&[]);
        assert_eq!((t.len(), t[0].id.as_str(), t[0].verdict), (1, "fig10-computation", Verdict::NotRun));
    }

    #[test]
    fn no_runs_give_not_run_for_every_claim() {
        let paper = shipped_paper();
        let all: Vec<Claim> = claims(&[], &paper).into_iter().chain(timing_claims(&[])).collect();
        assert!(all.len() >= 17);
        for c in &all {
            assert_eq!(c.verdict, Verdict::NotRun, "{}", c.id);
            assert!(c.reason.starts_with("not run: "), "{}: {}", c.id, c.reason);
            assert!(!c.theirs.is_empty(), "{}", c.id);
        }
    }
}
