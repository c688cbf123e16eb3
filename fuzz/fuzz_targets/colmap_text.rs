#![no_main]
//! COLMAP text model: cameras.txt, then `\0`, then images.txt.
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (cameras, images) = common::split2(data);
    let dir = common::write(&["cameras.txt", "images.txt"], &[Some(cameras), Some(images.unwrap_or(b""))]);
    let _ = gail::io::colmap::read_colmap_text(dir);
});
