#![no_main]
//! Open3D: a trajectory .log, then `\0`, then a PinholeCameraIntrinsic JSON.
//! The body is `bodies::open3d`, which `cargo test` also runs on every seed.
use libfuzzer_sys::fuzz_target;

#[path = "bodies.rs"]
mod bodies;

fuzz_target!(|data: &[u8]| bodies::open3d(data));
