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
const EXCEPTIONS: &[(&str, &str, &str)] = &[(
    "src/engine/result.rs",
    "utoipa",
    "the result types derive utoipa::ToSchema for the service's OpenAPI document \
     (shape only, no behaviour); schema-free mirrors in the service are issue 22's \
     remaining work",
)];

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
