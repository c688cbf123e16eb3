//! Tidy (rust-analyzer style): the layering rules of ARCHITECTURE.md, checked
//! on the source text. The engine does no I/O and runs on no clock, so no file
//! under `src/engine/` names a file system, socket, environment, clock, async
//! runtime, HTTP, SQL or OpenAPI item; and `src/io/` never reaches up into the
//! service or the CLI. A violation is reported as `path:line: …`.
//!
//! The check is on text, line by line, comment lines (`//`, `//!`, `///`)
//! skipped: it sees paths and names as written (`std::fs::read`, `use
//! std::{fs, io}`, `tokio::spawn`, `Instant`), not what a macro expands to.

use std::path::{Path, PathBuf};

/// What the files under a folder of `src/` must not name.
struct Rule {
    under: &'static str,
    forbidden: &'static [&'static str],
    why: &'static str,
}

const RULES: &[Rule] = &[
    Rule {
        under: "src/engine/",
        forbidden: &[
            "std::fs",
            "std::net",
            "tokio",
            "sqlx",
            "axum",
            "reqwest",
            "utoipa",
            "Instant",
            "SystemTime",
            "std::env",
        ],
        why: "the engine does no I/O: no files, sockets, env vars, clocks, async runtimes, HTTP, SQL or OpenAPI types",
    },
    Rule {
        under: "src/io/",
        forbidden: &["crate::service", "crate::cli"],
        why: "io never reaches up into the service or the CLI",
    },
];

/// Known exceptions, each with its reason: (file, forbidden name).
const EXCEPTIONS: &[(&str, &str, &str)] = &[];

fn is_ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `line` names `name` as a whole path or word: not as part of a
/// longer identifier (`Instant` in `InstantX` or `tokio` in `my_tokio`), and
/// `std::fs` in a `use std::{…, fs, …}` group too.
fn names(line: &str, name: &str) -> bool {
    let whole = line.match_indices(name).any(|(at, _)| {
        let before = line[..at].chars().next_back();
        let after = line[at + name.len()..].chars().next();
        !before.is_some_and(is_ident_char) && !after.is_some_and(is_ident_char)
    });
    if whole {
        return true;
    }
    // `use std::{env, fs::File}`: a one-line group of the same crate root.
    let Some((root, leaf)) = name.rsplit_once("::") else {
        return false;
    };
    let open = format!("{root}::{{");
    line.match_indices(&open).any(|(at, _)| {
        let group = &line[at + open.len()..];
        let group = &group[..group.find('}').unwrap_or(group.len())];
        group.split(',').any(|item| {
            item.trim()
                .split("::")
                .next()
                .is_some_and(|first| first.trim() == leaf)
        })
    })
}

/// The violations in one file's text, as `path:line: names `X`: why`.
/// `path` is relative to the crate root with forward slashes (`src/engine/…`).
fn violations(path: &str, text: &str) -> Vec<String> {
    let mut found = Vec::new();
    for rule in RULES.iter().filter(|r| path.starts_with(r.under)) {
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            for name in rule.forbidden {
                let excepted = EXCEPTIONS.iter().any(|(p, x, _)| *p == path && x == name);
                if !excepted && names(line, name) {
                    found.push(format!("{path}:{}: names `{name}`: {}", n + 1, rule.why));
                }
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_layers_hold_in_the_source_tree() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for rule in RULES {
        rust_files(&root.join(rule.under), &mut files);
    }
    assert!(
        files.len() > 50,
        "only {} files found under {}",
        files.len(),
        root.display()
    );
    let mut found = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(root).expect("under the root");
        let rel = rel.to_string_lossy().replace('\\', "/");
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("reading {rel}: {e}"));
        found.extend(violations(&rel, &text));
    }
    assert!(found.is_empty(), "layering violations:\n{}", found.join("\n"));
    // An exception that no longer applies is removed, not kept.
    for (path, name, _) in EXCEPTIONS {
        let text = std::fs::read_to_string(root.join(path)).unwrap_or_default();
        assert!(
            text.lines()
                .any(|l| !l.trim_start().starts_with("//") && names(l, name)),
            "{path} no longer names `{name}`: remove its exception"
        );
    }
}

#[test]
fn the_checker_catches_violations() {
    let engine = "use nalgebra::Vector3;\n\
                  use std::fs::File;\n\
                  // std::fs in a comment is not a use\n\
                  fn f() { let t = std::time::Instant::now(); }\n\
                  use std::{env, io};\n\
                  async fn g() { tokio::task::yield_now().await }\n";
    // "path:line name" of each violation.
    let short = |v: &String| {
        let (place, rest) = v.split_once(": names `").expect("the message's form");
        format!("{place} {}", rest.split('`').next().unwrap_or_default())
    };
    assert_eq!(
        violations("src/engine/solvers/x.rs", engine)
            .iter()
            .map(short)
            .collect::<Vec<_>>(),
        [
            "src/engine/solvers/x.rs:2 std::fs",
            "src/engine/solvers/x.rs:4 Instant",
            "src/engine/solvers/x.rs:5 std::env",
            "src/engine/solvers/x.rs:6 tokio",
        ]
    );
    // Whole names only: a longer identifier is not the name.
    assert!(
        violations(
            "src/engine/x.rs",
            "struct InstantLike; let tokio_free = 1; use std::fsx;"
        )
        .is_empty()
    );
    // The io rule, with file and line in the message.
    let io = "use crate::io::text;\nuse crate::service::state::AppState;\nfn f() { crate::cli::run() }\n";
    let v = violations("src/io/x.rs", io);
    assert_eq!(v.len(), 2, "{v:?}");
    assert!(
        v[0].starts_with("src/io/x.rs:2: names `crate::service`"),
        "{}",
        v[0]
    );
    assert!(v[1].starts_with("src/io/x.rs:3: names `crate::cli`"), "{}", v[1]);
    // The rules are per folder: the service may name tokio, io may name std::fs.
    assert!(violations("src/service/x.rs", "use tokio::sync::Notify;").is_empty());
    assert!(violations("src/io/x.rs", "use std::fs;").is_empty());
}

// ---------------------------------------------------------------------------
// No import circles (issue 22): no two modules import each other, directly or
// through others. Modules are compared as siblings: `a::x` naming `b::y` is an
// arrow from `a` to `b` under their common parent, and an arrow between a module
// and its own ancestor or descendant (a child using its parent's items, a
// parent re-exporting its child's) is no circle. Paths are read from the text:
// `use` trees with their braces, and `crate::`, `super::` and `self::` paths
// in code; comment lines and the trailing `#[cfg(test)] mod …` are skipped.

/// The module a file under `src/` defines: `src/a/b.rs` and `src/a/b/mod.rs`
/// are `["a", "b"]`; `src/lib.rs` and `src/main.rs` the crate root.
fn module_of(rel: &str) -> Vec<String> {
    let rel = rel.strip_prefix("src/").unwrap_or(rel);
    let rel = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts
}

/// The code of a file the checker reads: comment lines blanked, and nothing
/// from the first `#[cfg(test)]` that opens a module on.
fn production_code(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    for (i, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]")
            && lines
                .get(i + 1)
                .is_some_and(|n| n.trim_start().starts_with("mod "))
        {
            break;
        }
        if !t.starts_with("//") {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// Every path a `use` tree names, braces expanded: `a::{b, c::{d, e}}` is
/// `a::b`, `a::c::d`, `a::c::e` (`self` in a group is the group's own path, an
/// alias is dropped).
fn expand_use_tree(tree: &str) -> Vec<String> {
    fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
        let join = |p: &str, s: &str| {
            if p.is_empty() {
                s.to_string()
            } else {
                format!("{p}::{s}")
            }
        };
        let tree = tree.trim();
        match tree.find('{') {
            None => {
                let path = tree.split_whitespace().next().unwrap_or_default();
                let path = path.trim_end_matches("::*");
                let path = path.strip_suffix("::self").unwrap_or(path);
                if path == "self" {
                    out.push(prefix.to_string());
                } else if !path.is_empty() {
                    out.push(join(prefix, path));
                }
            }
            Some(open) => {
                let head = tree[..open].trim().trim_end_matches("::");
                let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
                let prefix = join(prefix, head);
                // Split the group at its top-level commas.
                let (mut depth, mut start) = (0, 0);
                for (i, c) in inner.char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => depth -= 1,
                        ',' if depth == 0 => {
                            expand(&prefix, &inner[start..i], out);
                            start = i + 1;
                        }
                        _ => {}
                    }
                }
                expand(&prefix, &inner[start..], out);
            }
        }
    }
    let mut out = Vec::new();
    expand("", tree, &mut out);
    out
}

/// The `crate::`/`super::`/`self::` paths a file's code names: its `use`
/// statements (a line that begins with `use` or `pub… use`, to its `;`) and
/// the paths in the rest.
fn named_paths(code: &str) -> Vec<String> {
    let mut paths = Vec::new();
    let mut other = String::new();
    let mut lines = code.lines();
    while let Some(line) = lines.next() {
        let t = line.trim_start();
        let t = if t.starts_with("pub") {
            t.split_once(' ').map_or("", |(_, rest)| rest)
        } else {
            t
        };
        let Some(tree) = t.strip_prefix("use ") else {
            other.push_str(line);
            other.push('\n');
            continue;
        };
        let mut statement = tree.to_string();
        while !statement.contains(';') {
            let Some(next) = lines.next() else { break };
            statement.push_str(next);
        }
        let tree = statement.split(';').next().unwrap_or_default();
        paths.extend(expand_use_tree(tree));
    }
    // Paths in code: `super::cluster::held(`, `crate::service::state::AppState`.
    let bytes = other.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(i) = other[from..].find(start) {
            let at = from + i;
            from = at + start.len();
            if at > 0
                && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_' || bytes[at - 1] == b':')
            {
                continue;
            }
            let len = other[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(other.len() - at);
            paths.push(other[at..at + len].trim_end_matches(':').to_string());
        }
    }
    paths.retain(|p| p.starts_with("crate") || p.starts_with("super") || p.starts_with("self"));
    paths
}

/// The module `path` (named in module `from`) reaches: its longest prefix that
/// is a module of `modules`.
fn resolve(
    from: &[String],
    path: &str,
    modules: &std::collections::BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let mut segments = path.split("::").peekable();
    let mut at: Vec<String> = match segments.peek().copied() {
        Some("crate") => {
            segments.next();
            Vec::new()
        }
        Some("self") => {
            segments.next();
            from.to_vec()
        }
        Some("super") => {
            let mut m = from.to_vec();
            while segments.peek() == Some(&"super") {
                segments.next();
                m.pop()?;
            }
            m
        }
        _ => return None,
    };
    for s in segments {
        at.push(s.to_string());
        if !modules.contains(&at) {
            at.pop();
            break;
        }
    }
    Some(at)
}

/// The import circles among the files (`src/…` path, text): each as the modules
/// around it, `a → b → … → a`.
fn import_circles(files: &[(String, String)]) -> Vec<String> {
    use std::collections::{BTreeMap, BTreeSet};
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(p, _)| module_of(p)).collect();
    let mut arrows: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (path, text) in files {
        let from = module_of(path);
        for named in named_paths(&production_code(text)) {
            let Some(to) = resolve(&from, &named, &modules) else {
                continue;
            };
            let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
            if common == from.len() || common == to.len() {
                continue; // an ancestor or a descendant
            }
            arrows
                .entry(from[..=common].to_vec())
                .or_default()
                .insert(to[..=common].to_vec());
        }
    }
    // Depth-first, each circle reported once (from its smallest module).
    let mut circles = BTreeSet::new();
    fn walk(
        at: &Vec<String>,
        path: &mut Vec<Vec<String>>,
        arrows: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        circles: &mut BTreeSet<String>,
    ) {
        for next in arrows.get(at).into_iter().flatten() {
            if let Some(i) = path.iter().position(|m| m == next) {
                let mut circle: Vec<Vec<String>> = path[i..].to_vec();
                let smallest = (0..circle.len()).min_by_key(|&k| &circle[k]).unwrap_or(0);
                circle.rotate_left(smallest);
                circle.push(circle[0].clone());
                circles.insert(
                    circle
                        .iter()
                        .map(|m| m.join("::"))
                        .collect::<Vec<_>>()
                        .join(" → "),
                );
            } else if path.len() < 12 {
                path.push(next.clone());
                walk(next, path, arrows, circles);
                path.pop();
            }
        }
    }
    for start in arrows.keys() {
        walk(start, &mut vec![start.clone()], &arrows, &mut circles);
    }
    circles.into_iter().collect()
}

#[test]
fn no_module_imports_itself_through_others() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = Vec::new();
    rust_files(&root.join("src"), &mut paths);
    let files: Vec<(String, String)> = paths
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(root).expect("under the root");
            let rel = rel.to_string_lossy().replace('\\', "/");
            let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("reading {rel}: {e}"));
            (rel, text)
        })
        .collect();
    assert!(files.len() > 100, "only {} files under src", files.len());
    let circles = import_circles(&files);
    assert!(circles.is_empty(), "import circles:\n{}", circles.join("\n"));
}

#[test]
fn the_circle_checker_sees_use_trees_paths_and_parents() {
    assert_eq!(
        expand_use_tree("super::{state::{self, AppState},\n    cluster, db::Db as D, assets::*}"),
        [
            "super::state",
            "super::state::AppState",
            "super::cluster",
            "super::db::Db",
            "super::assets"
        ]
    );
    let file = |p: &str, t: &str| (p.to_string(), t.to_string());
    // A circle through a third module, named by a use group and by a path in code.
    let tree = [
        file("src/lib.rs", "pub mod s;\n"),
        file(
            "src/s/mod.rs",
            "pub mod a;\npub mod b;\npub mod c;\npub use a::X;\n",
        ),
        file("src/s/a.rs", "use super::{b::Y, d};\npub struct X;\n"),
        file("src/s/d.rs", "pub struct Z;\n"),
        file("src/s/b.rs", "pub struct Y;\nfn f() { crate::s::c::g() }\n"),
        file(
            "src/s/c.rs",
            "// use super::b; a comment\npub fn g() { let _ = super::a::X; }\n",
        ),
    ];
    assert_eq!(import_circles(&tree), ["s::a → s::b → s::c → s::a"]);
    // A child using its parent's items, and the parent re-exporting it: no circle;
    // nor is a test module's import.
    let tree = [
        file("src/s/mod.rs", "pub mod a;\npub use a::X;\npub struct P;\n"),
        file("src/s/a.rs", "use super::P;\npub struct X;\n"),
        file("src/s/b.rs", "use super::a::X;\nuse super::c::g;\n"),
        file(
            "src/s/c.rs",
            "pub fn g() {}\n#[cfg(test)]\nmod tests {\n    use crate::s::b;\n}\n",
        ),
        file("src/s/d.rs", "use super::c::g;\n"),
        file("src/t.rs", "use crate::s::d; fn f() { crate::s::b::h() }\n"),
    ];
    assert!(import_circles(&tree).is_empty(), "{:?}", import_circles(&tree));
    // The same, with the test module's import made real: b → c → b.
    let tree = [
        file("src/s/b.rs", "use super::c::g;\n"),
        file("src/s/c.rs", "pub fn g() { super::b::h() }\n"),
    ];
    assert_eq!(import_circles(&tree), ["s::b → s::c → s::b"]);
}
