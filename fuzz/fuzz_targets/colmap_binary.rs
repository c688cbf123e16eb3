#![no_main]
//! COLMAP binary model: cameras.bin, then `\0`, then images.bin (the first `\0`
//! splits them, so cameras.bin is fuzzed without zero bytes and images.bin freely).
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    // A binary file is full of zeros: the first byte says where to split instead.
    let Some((&cut, rest)) = data.split_first() else { return };
    let cut = (cut as usize * rest.len()) / 255;
    let (cameras, images) = rest.split_at(cut.min(rest.len()));
    let dir = common::write(&["cameras.bin", "images.bin"], &[Some(cameras), Some(images)]);
    let _ = gail::io::colmap::read_colmap_binary(dir);
});
