#![no_main]
//! Bundler v0.3: bundle.out, then `\0`, then list.txt.
//! The body is `bodies::bundler`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::bundler(data));
