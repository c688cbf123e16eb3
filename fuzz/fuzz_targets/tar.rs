#![no_main]
//! A location upload: tar or tar.gz (the content decides), unpacked and checked
//! under a scratch root with small limits.
//! The body is `bodies::tar`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::tar(data));
