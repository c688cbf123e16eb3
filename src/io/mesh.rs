//! Mesh files by format: PLY or OBJ, from a path (by extension, else by
//! content) or from bytes (uploads).

use std::path::Path;
#[cfg(test)]
use std::path::PathBuf;

use crate::engine::mesh::Mesh;
use crate::io::error::{IoError, Result};
use crate::io::{obj, ply};

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Ply,
    Obj,
}

impl MeshFormat {
    /// The format of a file name's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "ply" => Some(Self::Ply),
            "obj" => Some(Self::Obj),
            _ => None,
        }
    }

    /// Guess from content: PLY starts with its magic; anything else is tried as OBJ.
    pub fn sniff(bytes: &[u8]) -> Self {
        if bytes.starts_with(b"ply") {
            Self::Ply
        } else {
            Self::Obj
        }
    }
}

/// Read a mesh file, choosing the reader by extension (by content when the
/// extension is neither `.ply` nor `.obj`).
pub fn read_mesh(path: &Path) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    let format = MeshFormat::from_path(path).unwrap_or_else(|| MeshFormat::sniff(&bytes));
    read_mesh_bytes(&bytes, format, path)
}

/// Read a mesh from bytes in a known format; `name` appears in errors.
pub fn read_mesh_bytes(bytes: &[u8], format: MeshFormat, name: &Path) -> Result<Mesh> {
    match format {
        MeshFormat::Ply => ply::read_ply(bytes, name),
        MeshFormat::Obj => obj::read_obj(bytes, name),
    }
}

/// A file of the shared real data (`../shared/data` beside the checkout), for
/// tests: `None` with a notice when absent, a panic when absent under CI.
#[cfg(test)]
pub(crate) fn shared_data(relative: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(relative);
    if path.exists() {
        return Some(path);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "{} is missing, and CI=true requires the shared data",
            path.display()
        );
    }
    eprintln!("notice: {} is absent; skipping", path.display());
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::ply::write_ply_file;
    use nalgebra::Point3;

    #[test]
    fn dispatches_on_extension_and_content() {
        let dir = tempfile::tempdir().unwrap();
        let m = Mesh::new(
            vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap();
        let ply = dir.path().join("a.PLY");
        write_ply_file(&m, &ply).unwrap();
        assert_eq!(read_mesh(&ply).unwrap(), m);
        let odd = dir.path().join("a.mesh");
        std::fs::copy(&ply, &odd).unwrap();
        assert_eq!(read_mesh(&odd).unwrap(), m);
        let obj = dir.path().join("b.obj");
        std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(read_mesh(&obj).unwrap(), m);
        let bytes = std::fs::read(&obj).unwrap();
        assert_eq!(
            read_mesh_bytes(&bytes, MeshFormat::Obj, Path::new("upload")).unwrap(),
            m
        );
        let e = read_mesh(&dir.path().join("missing.ply"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing.ply"));
    }
}
