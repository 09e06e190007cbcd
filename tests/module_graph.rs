//! The module graph has no cycles (issue 9): for every pair of top-level
//! modules of `src/`, at most one imports the other (`crate::name` paths
//! outside `#[cfg(test)]` code, which may use any module it tests).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// Top-level module of a file under `src/` (`src/a/b.rs` → `a`, `src/a.rs` → `a`).
fn top_module(rel: &Path) -> String {
    let first = rel.components().next().expect("non-empty path");
    first
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches(".rs")
        .to_string()
}

/// The `crate::name` modules named by `text` before its first `#[cfg(test)]`.
fn imports(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    code.match_indices("crate::")
        .map(|(i, m)| {
            code[i + m.len()..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect::<String>()
        })
        .filter(|name| !name.is_empty())
        .collect()
}

fn walk(dir: &Path, root: &Path, graph: &mut BTreeMap<String, BTreeSet<String>>) {
    for entry in fs::read_dir(dir).expect("readable src dir") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            walk(&path, root, graph);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let top = top_module(path.strip_prefix(root).expect("under src"));
            if top == "lib" || top == "main" {
                continue;
            }
            let text = fs::read_to_string(&path).expect("readable source");
            let deps: Vec<String> = imports(&text).into_iter().filter(|m| *m != top).collect();
            graph.entry(top).or_default().extend(deps);
        }
    }
}

#[test]
fn no_two_modules_import_each_other() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph = BTreeMap::new();
    walk(&root, &root, &mut graph);
    // The scan must see the modules it is about.
    for m in [
        "simulate",
        "integrate",
        "design",
        "problem",
        "optimize",
        "physics",
    ] {
        assert!(graph.contains_key(m), "module {m} not found in {graph:?}");
    }
    assert!(graph["simulate"].contains("integrate"));
    let mut cycles = Vec::new();
    for (a, deps) in &graph {
        for b in deps {
            if a < b && graph.get(b).is_some_and(|d| d.contains(a)) {
                cycles.push((a.clone(), b.clone()));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "modules importing each other: {cycles:?}"
    );
}
