#![no_main]
//! location.json, then `\0`, then queries/queries.json.
//! The body is `bodies::location_json`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::location_json(data));
