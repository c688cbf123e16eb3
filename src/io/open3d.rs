//! Open3D / Redwood camera files: a trajectory `.log` and a
//! `PinholeCameraIntrinsic` JSON; readers and writers.
//!
//! - `.log`: per frame a metadata line of three integers (`i i i+1` in the
//!   Redwood files), then a 4×4 row-major matrix, **world_from_cam**.
//! - intrinsic JSON: `{"width": W, "height": H, "intrinsic_matrix": [9 numbers]}`
//!   with the 3×3 `K` stored **column-major**.
//!
//! Open3D's camera looks down +z, x right, y down, like ours, but its pixel
//! (0, 0) is the *centre* of the top-left pixel: its `cx`, `cy` are ours
//! minus 0.5. Both conversions happen here and nowhere else.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Matrix3, Matrix4};
use serde::{Deserialize, Serialize};

use crate::engine::cmp::not_above;
use crate::engine::geometry::{Distortion, Intrinsics, Rigid3};
use crate::io::error::{IoError, Result};
use crate::io::text::{lines, read_text};

/// One frame of a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Open3dFrame {
    /// The metadata line's three integers.
    pub metadata: [i64; 3],
    /// The pose as the file holds it.
    pub world_from_cam: Matrix4<f64>,
    /// In the project's convention.
    pub cam_from_world: Rigid3,
    /// 1-based line of the metadata line.
    pub line: usize,
}

/// Read an Open3D / Redwood trajectory `.log`.
pub fn read_open3d_log(path: &Path) -> Result<Vec<Open3dFrame>> {
    let text = read_text(path)?;
    let mut it = lines(path, &text).filter(|l| !l.text.trim().is_empty());
    let mut frames = Vec::new();
    while let Some(meta) = it.next() {
        let i = frames.len();
        let ids: Vec<i64> = meta.parse_exactly(3, &format!("frame {i} metadata integers"))?;
        let mut m = Matrix4::zeros();
        for row in 0..4 {
            let l = it.next().ok_or_else(|| {
                IoError::malformed(
                    path,
                    "end of file",
                    format!(
                        "truncated: frame {i} (from line {}) needs 4 matrix rows, found {row}",
                        meta.number
                    ),
                )
            })?;
            let v: Vec<f64> = l.parse_exactly(4, &format!("frame {i} matrix row {row} values"))?;
            for (col, x) in v.into_iter().enumerate() {
                m[(row, col)] = x;
            }
        }
        let world_from_cam = rigid_from_matrix(&m).map_err(|msg| meta.error(format!("frame {i}: {msg}")))?;
        frames.push(Open3dFrame {
            metadata: [ids[0], ids[1], ids[2]],
            world_from_cam: m,
            cam_from_world: world_from_cam.inverse(),
            line: meta.number,
        });
    }
    Ok(frames)
}

/// A rigid motion from a 4×4 matrix read from a file (rounded to a few digits).
fn rigid_from_matrix(m: &Matrix4<f64>) -> std::result::Result<Rigid3, String> {
    let last = m.fixed_view::<1, 4>(3, 0);
    if last[0].abs() > 1e-6 || last[1].abs() > 1e-6 || last[2].abs() > 1e-6 || (last[3] - 1.0).abs() > 1e-6 {
        return Err(format!(
            "the matrix's last row is [{} {} {} {}], expected [0 0 0 1]",
            last[0], last[1], last[2], last[3]
        ));
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let orthogonality = (r.transpose() * r - Matrix3::identity()).norm();
    if orthogonality > 1e-3 || not_above(r.determinant(), 0.0) {
        return Err(format!(
            "the matrix's 3×3 block is not a rotation (‖RᵀR − I‖ = {orthogonality:.2e}, det = {:.3})",
            r.determinant()
        ));
    }
    Ok(Rigid3::from_matrix4(m))
}

/// Write a trajectory `.log` (metadata `i i i+1`, world_from_cam row-major).
pub fn write_open3d_log(path: &Path, cam_from_world: &[Rigid3]) -> Result<()> {
    let mut out = String::new();
    for (i, c) in cam_from_world.iter().enumerate() {
        let _ = writeln!(out, "{i}\t{i}\t{}", i + 1);
        let m = c.inverse().to_matrix4();
        for row in 0..4 {
            let _ = writeln!(
                out,
                "{:?} {:?} {:?} {:?}",
                m[(row, 0)],
                m[(row, 1)],
                m[(row, 2)],
                m[(row, 3)]
            );
        }
    }
    std::fs::write(path, out).map_err(|e| IoError::file(path, e))
}

#[derive(Serialize, Deserialize)]
struct IntrinsicJson {
    width: u32,
    height: u32,
    intrinsic_matrix: Vec<f64>,
}

/// Read an Open3D `PinholeCameraIntrinsic` JSON into the project's intrinsics.
pub fn read_open3d_intrinsic(path: &Path) -> Result<Intrinsics> {
    let text = read_text(path)?;
    let j: IntrinsicJson = serde_json::from_str(&text).map_err(|e| {
        IoError::malformed(
            path,
            format!("line {} column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    let m = &j.intrinsic_matrix;
    let bad = |message: String| IoError::invalid(path, message);
    if m.len() != 9 {
        return Err(bad(format!(
            "intrinsic_matrix has {} numbers, expected 9",
            m.len()
        )));
    }
    if j.width == 0 || j.height == 0 {
        return Err(bad(format!("image size {}×{} is empty", j.width, j.height)));
    }
    // Column-major: [fx, 0, 0, skew, fy, 0, cx, cy, 1].
    let (fx, skew, fy, cx, cy) = (m[0], m[3], m[4], m[6], m[7]);
    if m[2] != 0.0 || m[5] != 0.0 || m[8] != 1.0 || m[1] != 0.0 {
        let hint = if m[6] == 0.0 && m[7] == 0.0 && (m[2] != 0.0 || m[5] != 0.0) {
            " (it looks row-major; Open3D stores K column-major)"
        } else {
            ""
        };
        return Err(bad(format!(
            "intrinsic_matrix {m:?} is not a pinhole K [fx 0 0, skew fy 0, cx cy 1] in column-major order{hint}"
        )));
    }
    if skew != 0.0 {
        return Err(IoError::unsupported(
            path,
            format!("skew {skew} (only zero skew is supported)"),
        ));
    }
    if !(fx > 0.0 && fy > 0.0) {
        return Err(bad(format!("focal lengths fx {fx} and fy {fy} must be positive")));
    }
    Ok(Intrinsics {
        width: j.width,
        height: j.height,
        fx,
        fy,
        cx: cx + 0.5,
        cy: cy + 0.5,
        distortion: Distortion::default(),
    })
}

/// Write an Open3D `PinholeCameraIntrinsic` JSON (no distortion: Open3D has none).
pub fn write_open3d_intrinsic(path: &Path, k: &Intrinsics) -> Result<()> {
    if !k.distortion.is_zero() {
        return Err(IoError::invalid(
            path,
            "Open3D intrinsics cannot hold lens distortion",
        ));
    }
    let j = IntrinsicJson {
        width: k.width,
        height: k.height,
        intrinsic_matrix: vec![k.fx, 0.0, 0.0, 0.0, k.fy, 0.0, k.cx - 0.5, k.cy - 0.5, 1.0],
    };
    let text = serde_json::to_string_pretty(&j).expect("serialises");
    std::fs::write(path, text + "\n").map_err(|e| IoError::file(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Camera;
    use nalgebra::{Point3, UnitQuaternion, Vector3};

    #[test]
    fn intrinsic_json_is_column_major_with_centre_origin() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("intrinsic.json");
        std::fs::write(
            &p,
            r#"{"width": 640, "height": 480, "intrinsic_matrix": [525.0, 0.0, 0.0, 0.0, 526.0, 0.0, 319.5, 239.5, 1.0]}"#,
        )
        .unwrap();
        let k = read_open3d_intrinsic(&p).unwrap();
        assert_eq!((k.fx, k.fy, k.cx, k.cy), (525.0, 526.0, 320.0, 240.0));
        write_open3d_intrinsic(&p, &k).unwrap();
        assert_eq!(read_open3d_intrinsic(&p).unwrap(), k);
        // Row-major by mistake.
        std::fs::write(
            &p,
            r#"{"width": 640, "height": 480, "intrinsic_matrix": [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]}"#,
        )
        .unwrap();
        assert!(
            read_open3d_intrinsic(&p)
                .unwrap_err()
                .to_string()
                .contains("row-major")
        );
        std::fs::write(&p, r#"{"width": 640, "height": 480, "intrinsic_matrix": [1, 2]}"#).unwrap();
        assert!(
            read_open3d_intrinsic(&p)
                .unwrap_err()
                .to_string()
                .contains("2 numbers")
        );
        std::fs::write(&p, "{\n\"width\": \"x\"}").unwrap();
        let e = read_open3d_intrinsic(&p).unwrap_err().to_string();
        assert!(e.contains("intrinsic.json: line 2"), "{e}");
    }

    #[test]
    fn log_round_trip_and_convention() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("key.log");
        // A camera at (1, 2, 3) looking down world +x.
        let k = Intrinsics::centred(640, 480, 525.0);
        let c = Camera::look_at(
            k,
            Point3::new(1.0, 2.0, 3.0),
            Point3::new(5.0, 2.0, 3.0),
            Vector3::z(),
        );
        let other = Rigid3::new(
            UnitQuaternion::from_scaled_axis(Vector3::new(0.2, 0.3, -0.1)),
            Vector3::new(0.5, -1.0, 2.0),
        );
        write_open3d_log(&p, &[c.cam_from_world, other]).unwrap();
        let frames = read_open3d_log(&p).unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[1].metadata, [1, 1, 2]);
        assert_eq!(frames[1].line, 6);
        // world_from_cam: its translation column is the camera centre.
        let m = frames[0].world_from_cam;
        assert!((Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]) - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
        let back = Camera::new(k, frames[0].cam_from_world);
        assert!((back.view_dir_in_world() - Vector3::x()).norm() < 1e-12);
        assert!((frames[1].cam_from_world.rotation_matrix() - other.rotation_matrix()).norm() < 1e-10);
        assert!((frames[1].cam_from_world.translation - other.translation).norm() < 1e-10);
    }

    #[test]
    fn log_errors_name_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("key.log");
        let id = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
        let cases: Vec<(String, &str, &str)> = vec![
            (
                format!("0 0 1\n{id}0 1\n"),
                "key.log: line 6",
                "expected 3 frame 1 metadata",
            ),
            (
                "0 0 1\n1 0 0 0\n0 1 0 0\n".into(),
                "key.log: end of file",
                "found 2",
            ),
            (
                "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 z\n0 0 0 1\n".into(),
                "key.log: line 4",
                "\"z\"",
            ),
            (
                "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0 7\n0 0 0 1\n".into(),
                "key.log: line 4",
                "found 5 fields",
            ),
            (
                "0 0 1\n2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n".into(),
                "key.log: line 1",
                "not a rotation",
            ),
            (
                "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n".into(),
                "key.log: line 1",
                "last row",
            ),
        ];
        for (text, at, message) in cases {
            std::fs::write(&p, text).unwrap();
            let err = read_open3d_log(&p).unwrap_err().to_string();
            assert!(
                err.contains(at) && err.contains(message),
                "{err:?} should contain {at:?} and {message:?}"
            );
        }
    }
}
