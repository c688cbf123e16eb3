#![no_main]
//! A submission's multipart/form-data body, read field by field as the submit
//! handler reads it (axum's `Multipart`, a fixed boundary).
//! The body is `bodies::multipart`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::multipart(data));
