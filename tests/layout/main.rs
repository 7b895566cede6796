//! The workspace's layout rules, checked over its own source (std only, no parser crate):
//!
//! 1. **No file over 700 lines**: every `.rs` file under `crates/`, `src/`, `tests/` and
//!    `examples/` has at most [`MAX_LINES`] lines.
//! 2. **No import circle between the files of a crate**: file A depends on file B when code in
//!    A names an item *defined* in B through a path inside the crate: `use crate::…`,
//!    `use super::…`, `use self::…`, `use child::…`, or such a path written in code
//!    (`crate::x::Y`, `super::f()`, `child::g()`, `Alias::new()` after `use crate::x::Alias`).
//!    Paths are resolved through the crate's module tree and its re-exports: a `pub use` in a
//!    `lib.rs` or `mod.rs` does not make its users depend on the re-exporting file, and is not
//!    an edge itself; the re-exporting file's own code naming the re-exported item is an edge
//!    to the file that defines it. A `mod child;` line alone is not an edge. Comments, string
//!    literals, other crates, method calls (`x.f()`, which name no path), and a file's
//!    references to itself do not count. Every crate target (`src/lib.rs`, `src/main.rs`) of
//!    `crates/*` and of the root package is checked; a circle is printed as its files in
//!    order, each with the names that lead to the next.
//!
//! The reader (`parse.rs`, beside this file) tokenizes (comments and literals dropped), follows
//! brace depth to tell a module's own items from those of `impl`, `fn` and `trait` bodies,
//! knows inline modules (`mod tests { use super::*; … }`) and takes an enum's variant names
//! and a `name: Type` for declarations, not references. The last test runs it on a small tree
//! written to a temporary folder, where it must find the circle and the long file put there.
//!
//! `cargo test --release --test layout` runs these alone (a second or so).

// Helpers outside #[test] functions: a failed step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod parse;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use parse::Crate;

/// The most lines a source file may have.
const MAX_LINES: usize = 700;

/// The circles among a crate's files: each as its files in order, with the names that lead
/// from each to the next.
fn circles(krate: &Crate) -> Vec<Vec<(PathBuf, String)>> {
    let edges = krate.edges();
    let n = krate.files.len();
    let mut next: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in edges.keys() {
        next[a].push(b);
    }
    let mut found = Vec::new();
    let mut seen_in_circle = BTreeSet::new();
    for start in 0..n {
        if seen_in_circle.contains(&start) {
            continue;
        }
        // The shortest way back to `start`, breadth first.
        let mut from = vec![usize::MAX; n];
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(a) = queue.pop_front() {
            for &b in &next[a] {
                if from[b] == usize::MAX {
                    from[b] = a;
                    queue.push_back(b);
                }
            }
        }
        if from[start] == usize::MAX {
            continue;
        }
        let mut ring = vec![start];
        let mut at = from[start];
        while at != start {
            ring.push(at);
            at = from[at];
        }
        ring.reverse();
        ring.rotate_right(1);
        seen_in_circle.extend(ring.iter().copied());
        let named = (0..ring.len())
            .map(|k| {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                let names: Vec<&str> = edges[&(a, b)].iter().map(String::as_str).collect();
                (krate.files[a].0.clone(), names.join(", "))
            })
            .collect();
        found.push(named);
    }
    found
}

/// The root files of every crate target under `workspace`: `crates/*/src/{lib,main}.rs` and
/// the root package's `src/{lib,main}.rs`.
fn crate_roots(workspace: &Path) -> Vec<PathBuf> {
    let mut packages = vec![workspace.to_path_buf()];
    if let Ok(dirs) = std::fs::read_dir(workspace.join("crates")) {
        packages.extend(dirs.map(|d| d.unwrap().path()));
    }
    packages.sort();
    let mut roots = Vec::new();
    for package in packages {
        for root in ["src/lib.rs", "src/main.rs"] {
            if package.join(root).exists() {
                roots.push(package.join(root));
            }
        }
    }
    roots
}

/// The circles of every crate under `workspace`, printed one a line.
fn workspace_circles(workspace: &Path) -> Vec<String> {
    let mut report = Vec::new();
    for root in crate_roots(workspace) {
        for circle in circles(&Crate::read(&root)) {
            let steps: Vec<String> = circle
                .iter()
                .map(|(file, name)| {
                    let file = file.strip_prefix(workspace).unwrap_or(file);
                    format!("{} ({name})", file.display())
                })
                .collect();
            report.push(format!("{} -> back", steps.join(" -> ")));
        }
    }
    report
}

/// Every `.rs` file under `crates/`, `src/`, `tests/` and `examples/` over [`MAX_LINES`].
fn long_files(workspace: &Path) -> Vec<(PathBuf, usize)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() && !path.ends_with("target") {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    for top in ["crates", "src", "tests", "examples"] {
        walk(&workspace.join(top), &mut files);
    }
    files.sort();
    files
        .into_iter()
        .map(|f| {
            let lines = std::fs::read_to_string(&f).unwrap().lines().count();
            (f, lines)
        })
        .filter(|(_, lines)| *lines > MAX_LINES)
        .collect()
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn no_crate_has_an_import_circle_between_its_files() {
    let report = workspace_circles(&workspace());
    for line in &report {
        println!("circle: {line}");
    }
    assert!(report.is_empty(), "import circles:\n{}", report.join("\n"));
}

#[test]
fn no_source_file_is_over_700_lines() {
    let root = workspace();
    let long: Vec<String> = long_files(&root)
        .iter()
        .map(|(file, lines)| {
            let file = file.strip_prefix(&root).unwrap_or(file);
            format!("{}: {lines} lines", file.display())
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_checker_finds_a_circle_and_a_long_file_in_a_small_tree() {
    let root = std::env::temp_dir().join(format!("softleg-test-{}-layout", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let src = root.join("crates/demo/src");
    std::fs::create_dir_all(src.join("deep")).unwrap();
    let write = |path: &str, text: &str| std::fs::write(src.join(path), text).unwrap();
    // lib.rs re-exports A and names nothing: no edge. c.rs uses A through the re-export: an
    // edge to a.rs, not to lib.rs. a.rs -> deep/b.rs (through a written path) -> a.rs (through
    // `super::super`): the circle. deep/mod.rs calls its child: deep/mod.rs -> deep/b.rs.
    write("lib.rs", "mod a;\nmod c;\nmod deep;\npub use a::A;\n");
    write(
        "a.rs",
        "/// Not code: crate::c::C.\npub struct A;\npub fn make() -> crate::deep::b::B { crate::deep::b::B }\n",
    );
    write(
        "c.rs",
        "use crate::A;\npub struct C(A);\nconst S: &str = \"crate::deep::f\";\n",
    );
    write("deep/mod.rs", "pub mod b;\npub fn f() { b::g(); }\n");
    write(
        "deep/b.rs",
        "pub struct B;\npub fn g() {}\nfn h(_: super::super::a::A) {}\n#[cfg(test)]\nmod tests {\n    use super::*;\n    fn t() { g(); }\n}\n",
    );
    let krate = Crate::read(&src.join("lib.rs"));
    let name = |k: usize| {
        let path = &krate.files[k].0;
        path.strip_prefix(&src).unwrap().display().to_string()
    };
    let edges: BTreeSet<(String, String)> = krate
        .edges()
        .keys()
        .map(|&(a, b)| (name(a), name(b)))
        .collect();
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    let expected = BTreeSet::from([
        pair("a.rs", "deep/b.rs"),
        pair("c.rs", "a.rs"),
        pair("deep/mod.rs", "deep/b.rs"),
        pair("deep/b.rs", "a.rs"),
    ]);
    assert_eq!(edges, expected);
    let report = workspace_circles(&root);
    assert_eq!(
        report,
        [
            "crates/demo/src/a.rs (crate::deep::b::B) -> crates/demo/src/deep/b.rs (super::super::a::A) -> back"
        ]
    );
    // Without the way back, no circle.
    write("deep/b.rs", "pub struct B;\npub fn g() {}\n");
    assert!(workspace_circles(&root).is_empty());
    // One line over the limit.
    assert!(long_files(&root).is_empty());
    write("deep/b.rs", &"//\n".repeat(MAX_LINES + 1));
    assert_eq!(long_files(&root), [(src.join("deep/b.rs"), MAX_LINES + 1)]);
    std::fs::remove_dir_all(&root).unwrap();
}
