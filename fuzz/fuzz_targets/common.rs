//! Shared by the targets: the readers take paths, so inputs are written to files in
//! one scratch folder per process (on tmpfs where there is one).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The process's scratch folder (kept for its life).
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        tempfile::Builder::new()
            .prefix("gail-fuzz-")
            .tempdir_in(base)
            .expect("a scratch folder")
    })
    .path()
}

/// Write `parts` as `names` in the scratch folder (each part replaces the last run's);
/// a part left `None` removes the file.
pub fn write(names: &[&str], parts: &[Option<&[u8]>]) -> &'static Path {
    let dir = scratch();
    for (name, part) in names.iter().zip(parts) {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        match part {
            Some(bytes) => std::fs::write(&path, bytes).unwrap(),
            None => {
                let _ = std::fs::remove_file(&path);
            }
        }
    }
    dir
}

/// The input split at its first `\0` into two files' contents (the second absent
/// when there is no `\0`), so one target can feed a pair of files.
pub fn split2(data: &[u8]) -> (&[u8], Option<&[u8]>) {
    match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    }
}
