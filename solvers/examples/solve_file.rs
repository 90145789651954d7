//! Reads an assignment or edge-list file, solves it, and prints one JSON line timing the solve alone.
//!
//! ```text
//! solve_file assign FILE orlib-dense|orlib-sparse
//! solve_file match FILE [--max-cardinality]
//! ```
//! Output: `{"cost": C, "cardinality": K, "solve_seconds": S}` or `{"weight": W, "cardinality": K,
//! "solve_seconds": S}`. Bad input prints the error and exits with status 2.

use ridematch_solvers::io::{read_edge_list, read_orlib_dense, read_orlib_sparse};
use ridematch_solvers::{assignment, matching};
use std::time::Instant;

fn run(args: &[String]) -> Result<String, String> {
    match args {
        [verb, file, format] if verb == "assign" => {
            let path = std::path::Path::new(file);
            let (cost, card, secs) = if format == "orlib-dense" {
                let dense = read_orlib_dense(path).map_err(|e| e.to_string())?;
                let t = Instant::now();
                let a = assignment::solve_dense(dense.n, dense.n, &dense.costs).map_err(|e| e.to_string())?;
                (a.total_cost, a.cardinality, t.elapsed().as_secs_f64())
            } else if format == "orlib-sparse" {
                let costs = read_orlib_sparse(path).map_err(|e| e.to_string())?;
                let t = Instant::now();
                let a = assignment::solve_sparse(&costs);
                (a.total_cost, a.cardinality, t.elapsed().as_secs_f64())
            } else {
                return Err(format!("unknown format {format}"));
            };
            Ok(format!("{{\"cost\": {cost}, \"cardinality\": {card}, \"solve_seconds\": {secs:.6}}}"))
        }
        [verb, file, rest @ ..] if verb == "match" && rest.len() <= 1 => {
            let objective = match rest {
                [] => matching::Objective::MaxWeight,
                [flag] if flag == "--max-cardinality" => matching::Objective::MaxCardinalityThenWeight,
                _ => return Err(format!("unknown option {rest:?}")),
            };
            let g = read_edge_list(std::path::Path::new(file)).map_err(|e| e.to_string())?;
            let t = Instant::now();
            let m = matching::max_weight_matching(&g, objective);
            let secs = t.elapsed().as_secs_f64();
            Ok(format!(
                "{{\"weight\": {}, \"cardinality\": {}, \"solve_seconds\": {secs:.6}}}",
                m.weight, m.cardinality
            ))
        }
        _ => {
            Err("usage: solve_file assign FILE orlib-dense|orlib-sparse | solve_file match FILE [--max-cardinality]"
                .into())
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(line) => println!("{line}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
