#![no_main]
//! Bundler v0.3: bundle.out, then `\0`, then list.txt.
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (bundle, list) = common::split2(data);
    let dir = common::write(&["bundle.out", "list.txt"], &[Some(bundle), Some(list.unwrap_or(b""))]);
    let _ = gail::io::bundler::read_bundler(&dir.join("bundle.out"), &dir.join("list.txt"));
});
