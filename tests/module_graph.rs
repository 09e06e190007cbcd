//! The module graph has no import cycle of any length, at either level:
//! between the top-level modules of `src/`, and between its files.
//!
//! A file imports another when its code outside `#[cfg(test)]` items (test
//! code may use any module it tests) names a path into it: `use crate::…`,
//! `use super::…`, `use self::…` (grouped `{…}` trees included) or a
//! `crate::a::b` path in an expression. A path resolves to the deepest
//! module file it names (`crate::table::sweep::SweepTable` →
//! `table/sweep.rs`, `crate::problem::ProblemFile` → `problem/mod.rs`, whose
//! re-export is then its own import). The crate root (`lib.rs`, `main.rs`)
//! is the façade over everything and is no node.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// Graph: node → the nodes it imports.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// Every `.rs` file under `src/`, by path relative to it (`a/b.rs`), with
/// its text.
fn sources() -> BTreeMap<String, String> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
        for entry in fs::read_dir(dir).expect("readable src dir") {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                walk(&path, root, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(root).expect("under src");
                let rel = rel.to_string_lossy().replace('\\', "/");
                out.insert(rel, fs::read_to_string(&path).expect("readable source"));
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    walk(&root, &root, &mut out);
    out
}

/// The module path of a file: `a/b.rs` → `[a, b]`, `a/mod.rs` and `a.rs` →
/// `[a]`, `lib.rs` → `[]`.
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    let last = parts.pop().expect("non-empty path");
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The file of a module path, if there is one.
fn file_of(module: &[String], files: &BTreeMap<String, String>) -> Option<String> {
    if module.is_empty() {
        return Some("lib.rs".to_string());
    }
    let joined = module.join("/");
    [format!("{joined}.rs"), format!("{joined}/mod.rs")]
        .into_iter()
        .find(|f| files.contains_key(f))
}

/// `text` without comments (line comments, doc comments and `/* */`
/// blocks) and without string literals' contents, so that neither is read
/// as code.
fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == '"' {
            // A string literal (raw strings in this crate hold no quotes).
            out.push('"');
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            out.push('"');
            i += 1;
        } else if c == '\'' && chars.get(i + 2) == Some(&'\'') {
            // A one-character literal such as '{'.
            out.push_str("' '");
            i += 3;
        } else if c == '\'' && next == Some('\\') {
            // An escaped character literal such as '\n', '\'' or '\u{b0}'.
            i += 3;
            while i < chars.len() && chars[i] != '\'' {
                i += 1;
            }
            out.push_str("' '");
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// `code` without its `#[cfg(test)]` items: the attribute and the item it
/// applies to, up to its `;` or through its balanced `{…}` block.
fn without_tests(code: &str) -> String {
    const MARK: &str = "#[cfg(test)]";
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find(MARK) {
        out.push_str(&rest[..at]);
        let item = &rest[at + MARK.len()..];
        let end = match item.find([';', '{']) {
            Some(i) if item.as_bytes()[i] == b';' => i + 1,
            Some(i) => {
                let mut depth = 0usize;
                let mut end = item.len();
                for (j, b) in item.bytes().enumerate().skip(i) {
                    match b {
                        b'{' => depth += 1,
                        b'}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = j + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            None => item.len(),
        };
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The paths of a use tree starting at `s` (after a `::`): segments, with
/// `{a, b::c}` groups expanded, `*` and `self` ending a path.
fn expand(s: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let s = s.trim_start();
    if let Some(group) = s.strip_prefix('{') {
        let mut depth = 0usize;
        let mut start = 0;
        for (i, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    expand(&group[start..i], prefix, out);
                    return;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&group[start..i], prefix, out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        return;
    }
    let name: String = s.chars().take_while(|&c| is_ident(c)).collect();
    if name.is_empty() || name == "self" {
        out.push(prefix.to_vec());
        return;
    }
    let mut path = prefix.to_vec();
    path.push(name.clone());
    match s[name.len()..].trim_start().strip_prefix("::") {
        Some(more) => expand(more, &path, out),
        None => out.push(path),
    }
}

/// Every `crate::`, `super::` or `self::` path in `code`, expanded.
fn paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (at, _) in code.match_indices("::") {
        let before = &code[..at];
        let head: String = before
            .chars()
            .rev()
            .take_while(|&c| is_ident(c))
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        if !matches!(head.as_str(), "crate" | "super" | "self") {
            continue;
        }
        // Only the first segment of a path: not `a::super`, not `$crate`.
        let lead = before[..before.len() - head.len()].trim_end();
        if lead.ends_with("::") || lead.ends_with('$') {
            continue;
        }
        expand(&code[at + 2..], &[head], &mut out);
    }
    out
}

/// The file a path written in `from` leads to (the deepest module file it
/// names), or `None` when it leads to the crate root.
fn resolve(from: &str, path: &[String], files: &BTreeMap<String, String>) -> Option<String> {
    let mut module = module_of(from);
    let mut segments = path.iter().peekable();
    match segments.next().map(String::as_str) {
        Some("crate") => module.clear(),
        Some("super") => {
            module.pop();
            while segments.peek().is_some_and(|s| *s == "super") {
                segments.next();
                module.pop();
            }
        }
        _ => {}
    }
    let mut target = file_of(&module, files);
    for s in segments {
        module.push(s.clone());
        match file_of(&module, files) {
            Some(f) => target = Some(f),
            None => break,
        }
    }
    target.filter(|t| t != "lib.rs" && t != "main.rs")
}

/// The file-level graph of `files` (`a/b.rs` → the files it imports).
fn file_graph(files: &BTreeMap<String, String>) -> Graph {
    let mut graph = Graph::new();
    for (rel, text) in files {
        if rel == "lib.rs" || rel == "main.rs" {
            continue;
        }
        let deps = graph.entry(rel.clone()).or_default();
        for p in paths(&without_tests(&code_only(text))) {
            if let Some(t) = resolve(rel, &p, files) {
                if t != *rel {
                    deps.insert(t);
                }
            }
        }
    }
    graph
}

/// The top-level module of a file (`a/b.rs` → `a`, `a.rs` → `a`).
fn top(rel: &str) -> String {
    rel.split('/')
        .next()
        .unwrap_or(rel)
        .trim_end_matches(".rs")
        .to_string()
}

/// The graph of top-level modules induced by the file graph.
fn module_graph(files: &Graph) -> Graph {
    let mut graph = Graph::new();
    for (from, deps) in files {
        let entry = graph.entry(top(from)).or_default();
        entry.extend(deps.iter().map(|d| top(d)).filter(|d| *d != top(from)));
    }
    graph
}

/// One cycle of `graph` as its path `a → b → … → a`, or `None` when the
/// graph is acyclic (depth-first search; a node met again on the current
/// path closes a cycle).
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        OnPath,
        Done,
    }
    fn visit<'a>(
        node: &'a str,
        graph: &'a Graph,
        marks: &mut BTreeMap<&'a str, Mark>,
        path: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        match marks.get(node) {
            Some(Mark::Done) => return None,
            Some(Mark::OnPath) => {
                let start = path.iter().position(|n| *n == node).expect("on path");
                let mut cycle: Vec<String> = path[start..].iter().map(|s| s.to_string()).collect();
                cycle.push(node.to_string());
                return Some(cycle);
            }
            None => {}
        }
        marks.insert(node, Mark::OnPath);
        path.push(node);
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, graph, marks, path) {
                return Some(c);
            }
        }
        path.pop();
        marks.insert(node, Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut marks, &mut Vec::new()))
}

#[test]
fn the_cycle_finder_finds_a_three_cycle_and_only_real_ones() {
    let edges = |list: &[(&str, &str)]| {
        let mut g = Graph::new();
        for (a, b) in list {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    // x → a → b → c → a, with a branch c → d → e and a diamond a → d.
    let cyclic = edges(&[
        ("x", "a"),
        ("a", "b"),
        ("b", "c"),
        ("c", "a"),
        ("c", "d"),
        ("a", "d"),
        ("d", "e"),
    ]);
    assert_eq!(
        find_cycle(&cyclic),
        Some(
            vec!["a", "b", "c", "a"]
                .into_iter()
                .map(String::from)
                .collect()
        )
    );
    // The same without c → a: diamonds and shared descendants are no cycle.
    let mut acyclic = cyclic.clone();
    acyclic.get_mut("c").unwrap().remove("a");
    assert_eq!(find_cycle(&acyclic), None);
    // A self-loop is a cycle of length one.
    assert_eq!(
        find_cycle(&edges(&[("p", "p")])),
        Some(vec!["p".to_string(), "p".to_string()])
    );
}

#[test]
fn the_scanner_reads_use_trees_and_skips_tests_comments_and_strings() {
    let code = code_only(
        "use crate::{a::b, c::{d, e::*}};\n\
         use super::f::G; // crate::commented\n\
         /// `crate::doc`\n\
         fn h() { let _ = \"crate::quoted\"; crate::i::j(); let _ = ('{', '\\'', '\\u{7b}'); }\n\
         #[cfg(test)]\nmod tests { use crate::tested; fn k() { if true { } } }\n\
         #[cfg(test)]\nmod fixtures;\n\
         use self::l::M;\n",
    );
    let found: BTreeSet<String> = paths(&without_tests(&code))
        .into_iter()
        .map(|p| p.join("::"))
        .collect();
    let expected: BTreeSet<String> = [
        "crate::a::b",
        "crate::c::d",
        "crate::c::e",
        "super::f::G",
        "crate::i::j",
        "self::l::M",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    assert_eq!(found, expected);
}

#[test]
fn no_import_cycle_between_modules_or_files() {
    let files = sources();
    let graph = file_graph(&files);
    // The scan must see the imports it is about.
    for (from, to) in [
        ("simulate/mod.rs", "integrate/periodic.rs"),
        ("table/merge.rs", "table/sweep.rs"),
        ("table/sweep.rs", "table/journal.rs"),
        ("problem/file.rs", "problem/overrides.rs"),
        ("plot/map.rs", "plot/style.rs"),
        ("report/optimize.rs", "table/history.rs"),
    ] {
        assert!(
            graph.get(from).is_some_and(|d| d.contains(to)),
            "{from} → {to} not found; {from} imports {:?}",
            graph.get(from)
        );
    }
    // Test-only code is no import: the fixtures file has none.
    assert_eq!(graph.get("report/fixtures.rs"), Some(&BTreeSet::new()));
    let modules = module_graph(&graph);
    for m in [
        "simulate",
        "integrate",
        "design",
        "optimize",
        "physics",
        "problem",
        "output",
        "report",
        "table",
        "plot",
        "study",
        "cli",
    ] {
        assert!(
            modules.contains_key(m),
            "module {m} not found in {modules:?}"
        );
    }
    if let Some(cycle) = find_cycle(&modules) {
        panic!(
            "top-level modules import each other in a cycle: {}",
            cycle.join(" → ")
        );
    }
    if let Some(cycle) = find_cycle(&graph) {
        panic!(
            "files of src/ import each other in a cycle: {}",
            cycle.join(" → ")
        );
    }
}
