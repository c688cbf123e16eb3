//! Wavefront OBJ meshes, read with `tobj` (f64 positions, polygons
//! triangulated, every object and group merged into one mesh, materials
//! ignored).
//!
//! `tobj` says what went wrong but not where; on an error the text is scanned
//! again to name the offending line.

use std::path::Path;

use nalgebra::Point3;

use crate::engine::mesh::{Mesh, MeshError};
use crate::io::error::{IoError, Result};

/// Read an OBJ mesh from a file.
pub fn read_obj_file(path: &Path) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    read_obj(&bytes, path)
}

/// Read an OBJ mesh from bytes; `name` is used in error messages.
pub fn read_obj(bytes: &[u8], name: &Path) -> Result<Mesh> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = bytes;
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| Ok(Default::default()))
        .map_err(|e| match locate_error(bytes) {
            Some((line, message)) => IoError::malformed(name, format!("line {line}"), message),
            None => IoError::malformed(name, "file", e.to_string()),
        })?;
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = positions.len();
        positions.extend(m.positions.chunks_exact(3).map(|p| Point3::new(p[0], p[1], p[2])));
        if positions.len() > u32::MAX as usize {
            return Err(IoError::unsupported(
                name,
                "more vertices than u32 indices can address",
            ));
        }
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [t[0] + base as u32, t[1] + base as u32, t[2] + base as u32]),
        );
    }
    Mesh::new(positions, triangles).map_err(|e| match e {
        MeshError::NonFinite { vertex } => {
            IoError::malformed(name, format!("vertex {}", vertex + 1), "coordinate is not finite")
        }
        e => IoError::invalid(name, e.to_string()),
    })
}

/// The first line that breaks the rules `tobj` applies, and why.
fn locate_error(bytes: &[u8]) -> Option<(usize, String)> {
    let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        let Ok(line) = std::str::from_utf8(raw) else {
            return Some((line_no, "line is not UTF-8 text".into()));
        };
        let mut words = line.split_whitespace();
        let floats = |words: &mut std::str::SplitWhitespace, n: usize, what: &str| -> Option<String> {
            for k in 0..n {
                match words.next() {
                    None => return Some(format!("{what} needs {n} numbers, found {k}")),
                    Some(w) if w.parse::<f64>().is_err() => {
                        return Some(format!("{what}: expected a number, found {w:?}"));
                    }
                    _ => {}
                }
            }
            None
        };
        match words.next() {
            Some("v") => {
                if let Some(m) = floats(&mut words, 3, "vertex") {
                    return Some((line_no, m));
                }
                let rest: Vec<&str> = words.collect();
                match rest.len() {
                    0 => {}
                    1 => match rest[0].parse::<f64>() {
                        Ok(w) if w != 0.0 => {}
                        Ok(_) => return Some((line_no, "vertex weight w is zero".into())),
                        Err(_) => {
                            return Some((line_no, format!("vertex weight: not a number {:?}", rest[0])));
                        }
                    },
                    3 => {}
                    n => {
                        return Some((
                            line_no,
                            format!("vertex has {} values; expected 3, 4 or 6", n + 3),
                        ));
                    }
                }
                v += 1;
            }
            Some("vt") => {
                if let Some(m) = floats(&mut words, 2, "texture coordinate") {
                    return Some((line_no, m));
                }
                vt += 1;
            }
            Some("vn") => {
                if let Some(m) = floats(&mut words, 3, "normal") {
                    return Some((line_no, m));
                }
                vn += 1;
            }
            Some("f") => {
                for word in words {
                    for (k, (part, count, what)) in word
                        .split('/')
                        .zip([(v, "vertex"), (vt, "texture coordinate"), (vn, "normal")])
                        .map(|(p, (c, w))| (p, c, w))
                        .enumerate()
                    {
                        if part.is_empty() && k > 0 {
                            continue;
                        }
                        let Ok(index) = part.parse::<i64>() else {
                            return Some((
                                line_no,
                                format!("face corner {word:?}: {part:?} is not an index"),
                            ));
                        };
                        let resolved = if index < 0 { count + index } else { index - 1 };
                        if index == 0 || resolved < 0 || resolved >= count {
                            return Some((
                                line_no,
                                format!(
                                    "face corner {word:?}: {what} index {index} out of range ({count} so far)"
                                ),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<Mesh> {
        read_obj(s.as_bytes(), Path::new("site.obj"))
    }

    #[test]
    fn reads_and_triangulates_and_merges_objects() {
        let m = read(
            "# a square and a triangle\nmtllib missing.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
             f 1/1/1 2/1/1 3/1/1 4/1/1\no b\nv 500000.125 5000000.25 3 1\nf -4 -3 -1\n",
        )
        .unwrap();
        assert_eq!(m.num_triangles(), 3);
        let tri = m.triangle(2);
        // f64 positions kept at UTM-like coordinates.
        assert!(
            tri.contains(&Point3::new(500_000.125, 5_000_000.25, 3.0)),
            "{tri:?}"
        );
        assert_eq!(m.triangle(0)[0], Point3::origin());
    }

    #[test]
    fn errors_name_the_line() {
        let e = read("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("site.obj") && e.contains("line 4") && e.contains("out of range"),
            "{e}"
        );
        let e = read("v 0 0 0\nv 1 x 0\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("\"x\""), "{e}");
        let e = read("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 q\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4") && e.contains("not an index"), "{e}");
        let e = read_obj(b"v 0 0 0\n\xff\xfe\n", Path::new("site.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
    }

    #[test]
    fn from_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.obj");
        std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(read_obj_file(&path).unwrap().num_triangles(), 1);
        let e = read_obj_file(&dir.path().join("none.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("none.obj"), "{e}");
    }
}
