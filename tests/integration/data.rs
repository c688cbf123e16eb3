//! The real scenes of ../shared/data, shared by every integration module.

use std::path::{Path, PathBuf};

/// `../shared/data/REL` beside the checkout; `None` (with a notice) when it
/// is absent, a failure when `CI=true`.
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel);
    if p.exists() {
        return Some(p);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("shared data {} is missing (required when CI=true)", p.display());
    }
    eprintln!("notice: {} not found, test skipped", p.display());
    None
}
