#![no_main]
//! OBJ (tobj) through `read_mesh_bytes`.
//! The body is `bodies::obj`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::obj(data));
