#![no_main]
//! Photo intake: the service's submit-time check (`service::photo::probe`), the
//! header probe, and the decoder with EXIF (orientation, focal prior), under small
//! limits so that each run stays fast.
//! The body is `bodies::image`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::image(data));
