#![no_main]
//! COLMAP binary model: the first byte says where to cut the rest into cameras.bin
//! and images.bin.
//! The body is `bodies::colmap_binary`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::colmap_binary(data));
