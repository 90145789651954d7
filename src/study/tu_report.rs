//! The Markdown report of the TU study: the figures of a [`TuSummary`] as tables, every fractional or
//! gap case listed with its instance id and values. Pure: returns text.

use super::tu::{is_fractional, TripContrast, TuSummary};
use std::fmt::Write;

fn pct(n: usize, of: usize) -> String {
    if of == 0 {
        "–".into()
    } else {
        format!("{:.1} %", 100.0 * n as f64 / of as f64)
    }
}

/// `{a, b, c}`'s inside, for the report (no `Debug` formatting in output files).
fn list<T: std::fmt::Display>(xs: &[T]) -> String {
    xs.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
}

/// The report. `runtime_s`, when given, is printed in the header (it is not part of the summary, which
/// stays deterministic).
pub fn markdown(s: &TuSummary, runtime_s: Option<f64>) -> String {
    let c = &s.counts;
    let p = &s.parameters;
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, "# LP relaxation and total unimodularity (paper Lemma 1)\n");
    let _ = writeln!(
        w,
        "{} generated batches on `{}`, seed {}, f ∈ {{{}}} s; vehicles {}..={} and requests {}..={} \
         (every {}-th instance small: vehicles {}..={}, requests {}..={}); capacities {{{}}}; en-route shares {{{}}}.",
        s.instances,
        p.network,
        p.seed,
        list(&p.flexibilities_s),
        p.vehicles.min,
        p.vehicles.max,
        p.requests.min,
        p.requests.max,
        p.small_every,
        p.small_vehicles.min,
        p.small_vehicles.max,
        p.small_requests.min,
        p.small_requests.max,
        list(&p.capacities),
        list(&p.enroute)
    );
    let solvers: Vec<String> = s.solvers.iter().map(|(k, v)| format!("{k}: {v}")).collect();
    let _ = writeln!(w, "Solvers: {}.", solvers.join("; "));
    let _ = writeln!(
        w,
        "Integrality tolerance {}; objectives compared with relative tolerance {}.",
        s.integrality_tol, s.objective_tol
    );
    if let Some(t) = runtime_s {
        let _ = writeln!(w, "Runtime {t:.1} s.");
    }
    let _ = writeln!(w, "\n\"Small\": {}.\n", s.small_definition);

    let _ = writeln!(w, "## Step 1: assignment problem (5)\n");
    let _ = writeln!(
        w,
        "The lexicographic objective (most pairs, then least cost) is solved as two LPs: phase 1 `max Σx`, \
         phase 2 `min Σ c·x` with `Σx = k` at phase 1's optimum `k`; compared with the Hungarian solver's \
         (cardinality, cost).\n"
    );
    let _ = writeln!(w, "| check | holds | of | share |\n|---|---:|---:|---:|");
    let rows = [
        ("Lemma-1 structure", c.lemma1_holds, c.instances),
        ("brute-force TU (small matrices)", c.tu_holds, c.tu_checked),
        ("brute-force TU of phase 2's matrix with the row Σx = k", c.phase2_tu_holds, c.phase2_tu_checked),
        ("LP optimum = exact optimum", c.lp_equals_exact, c.instances),
        ("integral as solved (and exact) after the tie-break", c.integral_after_tiebreak, c.instances),
        ("rounding the tie-broken point gives an exact optimum", c.tiebreak_rounds_to_exact, c.instances),
        ("rounded point certified optimal by integral duals", c.certified_after_rounding, c.instances),
        ("phase 2 fractional without the tie-break", c.fractional_without_tiebreak, c.instances),
        ("phase 1 fractional (never perturbed)", c.phase1_fractional, c.instances),
    ];
    for (name, n, of) in rows {
        let _ = writeln!(w, "| {name} | {n} | {of} | {} |", pct(n, of));
    }
    let bad: Vec<_> =
        s.records.iter().filter(|r| r.assignment.lemma1_violations > 0 || !r.assignment.lp_equals_exact).collect();
    if !bad.is_empty() {
        let _ = writeln!(w, "\nInstances where Lemma 1 or LP = exact fails:\n");
        let _ = writeln!(
            w,
            "| id | links | Lemma-1 violations | exact (k, cost) | LP (k, cost) |\n|---:|---:|---:|---|---|"
        );
        for r in bad {
            let a = &r.assignment;
            let _ = writeln!(
                w,
                "| {} | {} | {} | ({}, {}) | ({:.6}, {:.6}) |",
                r.id, a.links, a.lemma1_violations, a.exact_cardinality, a.exact_cost, a.lp_cardinality, a.lp_cost
            );
        }
    }
    let frac: Vec<_> = s
        .records
        .iter()
        .filter(|r| {
            let a = &r.assignment;
            is_fractional(a.phase2_max_deviation) || !a.integral_after_tiebreak || !a.certified_after_rounding
        })
        .collect();
    let _ = writeln!(
        w,
        "\nPhase 2 fractional without the tie-break (the interior point at the centre of an optimal face):\n"
    );
    let _ = writeln!(
        w,
        "| id | links | exact cost | LP cost | max deviation, plain | max deviation, tie-break | integral after tie-break | rounds to exact | certified |\n|---:|---:|---:|---:|---:|---:|---|---|---|"
    );
    for r in frac {
        let a = &r.assignment;
        let _ = writeln!(
            w,
            "| {} | {} | {} | {:.4} | {:.4} | {:.2e} | {} | {} | {} |",
            r.id,
            a.links,
            a.exact_cost,
            a.lp_cost,
            a.phase2_max_deviation,
            a.tiebreak_max_deviation,
            a.integral_after_tiebreak,
            a.tiebreak_rounds_to_exact,
            a.certified_after_rounding
        );
    }

    let _ = writeln!(w, "\n## Contrast 1: trip–vehicle set packing (Formulation A)\n");
    let _ = writeln!(
        w,
        "LP relaxation against the exact ILP, lexicographic (requests served, then drive time at the ILP's \
         served count). \"Fractional\" means a strict gap: every LP optimum is fractional.\n"
    );
    let _ = writeln!(w, "| measure | count | of |\n|---|---:|---:|");
    for (name, n) in [
        ("LP fractional (strict gap)", c.trip_lp_fractional),
        ("gap in requests served", c.trip_lp_gap_served),
        ("gap in drive time", c.trip_lp_gap_drive),
        ("clarabel's point fractional (gap or face centre)", c.trip_lp_point_fractional),
    ] {
        let _ = writeln!(w, "| {name} | {n} | {} |", c.trip_lp_checked);
    }
    let _ = writeln!(w, "| skipped (too many columns) | {} | {} |", c.trip_lp_skipped, c.instances);
    let _ = writeln!(
        w,
        "\n| id | vehicles | requests | cap | f (s) | columns | ILP served | LP served | ILP drive (s) | LP drive (s) | gap |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in &s.records {
        if let TripContrast::Compared(t) = &r.trips {
            if t.fractional {
                let gap = if t.gap_value { t.lp_value - t.ilp_value } else { t.ilp_cost - t.lp_cost };
                let _ = writeln!(
                    w,
                    "| {} | {} | {} | {} | {} | {} | {:.0} | {:.4} | {:.0} | {:.2} | {:.4} |",
                    r.id,
                    r.vehicles,
                    r.requests,
                    r.capacity,
                    r.flexibility_s,
                    t.columns,
                    t.ilp_value,
                    t.lp_value,
                    t.ilp_cost,
                    t.lp_cost,
                    gap
                );
            }
        }
    }

    let _ = writeln!(w, "\n## Contrast 2: matching LP on Step 2's vehicle graph\n");
    let _ = writeln!(
        w,
        "Degree constraints only (no blossom inequalities), on the first vehicle graph after the exact Step-1 \
         assignment; maximum cardinality, then least total `c_vv'`.\n"
    );
    let _ = writeln!(w, "| measure | count | of |\n|---|---:|---:|");
    let _ = writeln!(w, "| LP fractional (strict gap) | {} | {} |", c.vehicle_lp_fractional, c.vehicle_graphs);
    let _ = writeln!(w, "| gap in cardinality | {} | {} |", c.vehicle_lp_gap_cardinality, c.vehicle_graphs);
    let _ = writeln!(w, "| ILP = blossom | {} | {} |", c.vehicle_ilp_equals_blossom, c.vehicle_graphs);
    let _ = writeln!(
        w,
        "\n| id | nodes | links | ILP pairs | LP pairs | ILP cost | LP cost |\n|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in &s.records {
        if let Some(p) = r.vehicle_graph.packing.as_ref().filter(|p| p.fractional) {
            let _ = writeln!(
                w,
                "| {} | {} | {} | {:.0} | {:.4} | {:.0} | {:.2} |",
                r.id, r.vehicle_graph.nodes, p.columns, p.ilp_value, p.lp_value, p.ilp_cost, p.lp_cost
            );
        }
    }
    let _ = writeln!(w, "\nConstructed cycles (unit costs):\n");
    let _ = writeln!(w, "| cycle | maximum matching | LP optimum | fractional |\n|---|---:|---:|---|");
    for k in &s.cycles {
        let _ = writeln!(
            w,
            "| C{} | {:.0} | {:.4} | {} |",
            k.n, k.packing.ilp_value, k.packing.lp_value, k.packing.fractional
        );
    }
    out
}
