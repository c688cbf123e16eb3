//! The fuzz corpus as regression tests (issue 19): every seed in `fuzz/corpus/TARGET`
//! (and every crash input kept in `fuzz/regressions/TARGET`) is fed through the
//! target's own body (`fuzz/fuzz_targets/bodies.rs`, the code `fuzz/run TARGET`
//! fuzzes), which must return without panicking. No fuzzer is needed: this runs in
//! `cargo test` on stable Rust, so an input that once crashed a parser stays fixed.

use std::path::{Path, PathBuf};

#[path = "../../fuzz/fuzz_targets/bodies.rs"]
mod bodies;

/// The files of `fuzz/corpus/TARGET` and `fuzz/regressions/TARGET`, sorted.
fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut files = Vec::new();
    for dir in [
        root.join("corpus").join(target),
        root.join("regressions").join(target),
    ] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            if path.is_file() {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn run(target: &str, body: fn(&[u8])) {
    let files = inputs(target);
    assert!(!files.is_empty(), "fuzz/corpus/{target} has no seed");
    for path in &files {
        let data = std::fs::read(path).unwrap();
        let outcome = std::panic::catch_unwind(|| body(&data));
        assert!(outcome.is_ok(), "{target}: {} panicked", path.display());
    }
    eprintln!("{target}: {} inputs", files.len());
}

macro_rules! corpus_tests {
    ($($target:ident),* $(,)?) => {
        $(
            #[test]
            fn $target() {
                run(stringify!($target), bodies::$target);
            }
        )*
    };
}

corpus_tests!(
    ply,
    obj,
    colmap_text,
    colmap_binary,
    bundler,
    open3d,
    location_json,
    image,
    tar,
    multipart,
);

/// Every target of `fuzz/Cargo.toml` is tested here (a new target without a test fails).
#[test]
fn every_fuzz_target_runs_its_corpus() {
    let manifest =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/Cargo.toml")).unwrap();
    let here = include_str!("fuzz_corpus.rs");
    let listed = here
        .split("corpus_tests!(")
        .nth(1)
        .unwrap()
        .split(");")
        .next()
        .unwrap();
    let mut targets = 0;
    for line in manifest.lines() {
        if let Some(name) = line.strip_prefix("name = \"").and_then(|l| l.strip_suffix('"'))
            && name != "gail-fuzz"
        {
            targets += 1;
            assert!(
                listed.split(',').any(|t| t.trim() == name),
                "fuzz target {name} is not in corpus_tests!"
            );
        }
    }
    assert_eq!(targets, 10);
}
