#![no_main]
//! COLMAP text model: cameras.txt, then `\0`, then images.txt.
//! The body is `bodies::colmap_text`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::colmap_text(data));
