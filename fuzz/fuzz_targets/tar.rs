#![no_main]
//! A location upload: tar or tar.gz (the content decides), unpacked and checked
//! under a scratch root with small limits.
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let dir = common::write(&["upload.tar"], &[Some(data)]);
    let root = dir.join("root");
    std::fs::create_dir_all(&root).unwrap();
    let opts = gail::io::archive::ArchiveOptions {
        max_total_bytes: 4 << 20,
        max_entries: 1000,
        expansion_floor_bytes: 1 << 20,
        ..Default::default()
    };
    if let Ok(unpacked) = gail::io::archive::unpack_location(&dir.join("upload.tar"), &root, &opts) {
        // Installed then rolled back: every run starts from an empty root.
        if let Ok(installed) = unpacked.install(false) {
            let _ = installed.rollback();
        }
    }
});
