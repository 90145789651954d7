//! The crate's layers have no circles: each top-level module of `src/` may import only the modules of
//! the layers before it. Read from the source, so that a new `use crate::…` that points upward fails here.

use std::collections::BTreeMap;
use std::path::Path;

/// The layers, lowest first; a module may use any module of an earlier layer or its own.
const LAYERS: &[&[&str]] = &[
    &["ids", "units", "error"],
    &["network"],
    &["model"],
    &["routing"],
    &["batch"],
    &["check"],
    &["matching", "generate"],
    &["sim"],
    &["io"],
    &["study"],
    &["report"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut upward: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut seen = 0;
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_str().unwrap().trim_end_matches(".rs");
        if top == "lib" || top == "main" {
            continue;
        }
        let own = layer_of(top).unwrap_or_else(|| panic!("src/{top} is in no layer: add it to LAYERS"));
        let text = std::fs::read_to_string(file).unwrap();
        for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for (i, _) in line.match_indices("crate::") {
                let name: String = line[i + 7..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                let Some(used) = layer_of(&name) else { continue };
                seen += 1;
                if used > own {
                    upward.entry(format!("{} (layer {own})", rel.display())).or_default().push(name);
                }
            }
        }
    }
    assert!(seen > 50, "the scan found only {seen} crate paths: is it reading src/?");
    assert!(upward.is_empty(), "imports from a layer above: {upward:#?}");
}
