#![no_main]
//! PLY: ASCII and binary, any property types (`io::ply` through `read_mesh_bytes`).
//! The body is `bodies::ply`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::ply(data));
