//! Binary little-endian PLY writer (vertices as f64 or f32, triangles as u32).

use std::io::Write;
use std::path::Path;

use crate::engine::mesh::Mesh;
use crate::io::error::{IoError, Result};

/// Vertex precision of a written PLY.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlyPrecision {
    /// `double` vertices: exact round trip, site coordinates kept.
    #[default]
    F64,
    /// `float` vertices: half the size, for display.
    F32,
}

/// Write `mesh` as binary little-endian PLY to `out`.
pub fn write_ply<W: Write>(mesh: &Mesh, precision: PlyPrecision, out: &mut W) -> std::io::Result<()> {
    let ty = match precision {
        PlyPrecision::F64 => "double",
        PlyPrecision::F32 => "float",
    };
    write!(
        out,
        "ply\nformat binary_little_endian 1.0\ncomment written by gail\nelement vertex {}\n\
         property {ty} x\nproperty {ty} y\nproperty {ty} z\nelement face {}\n\
         property list uchar uint vertex_indices\nend_header\n",
        mesh.num_vertices(),
        mesh.num_triangles()
    )?;
    let mut buf = Vec::with_capacity(mesh.num_vertices() * 24 + mesh.num_triangles() * 13);
    for p in mesh.positions() {
        for c in p.coords.iter() {
            match precision {
                PlyPrecision::F64 => buf.extend_from_slice(&c.to_le_bytes()),
                PlyPrecision::F32 => buf.extend_from_slice(&(*c as f32).to_le_bytes()),
            }
        }
    }
    for t in mesh.triangles() {
        buf.push(3);
        for i in t {
            buf.extend_from_slice(&i.to_le_bytes());
        }
    }
    out.write_all(&buf)
}

/// Write `mesh` to a file (binary little-endian, f64 vertices).
pub fn write_ply_file(mesh: &Mesh, path: &Path) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| IoError::file(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    write_ply(mesh, PlyPrecision::F64, &mut w)
        .and_then(|_| w.flush())
        .map_err(|e| IoError::file(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn header_and_size() {
        let m = Mesh::new(
            vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap();
        let mut out = Vec::new();
        write_ply(&m, PlyPrecision::F64, &mut out).unwrap();
        let text = String::from_utf8_lossy(&out);
        assert!(text.starts_with("ply\nformat binary_little_endian 1.0\n"));
        let header_len = text.find("end_header\n").unwrap() + "end_header\n".len();
        assert_eq!(out.len() - header_len, 3 * 24 + 13);
    }
}
