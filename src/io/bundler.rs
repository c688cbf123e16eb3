//! Bundler v0.3: `bundle.out` (cameras and points) with its `list.txt` (one
//! image per camera, in the same order); and a writer for both.
//!
//! Bundler's camera looks down −z with y up and measures image coordinates
//! from the image centre; the conversion to the project's conventions is
//! [`camera_from_bundler`] / [`camera_to_bundler`], at this border. Bundler
//! does not store image sizes: the importer takes them from the photos.
//! Cameras Bundler could not register are written as all zeros; they are
//! read as `None`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Point3, Vector3};

use crate::engine::cmp::not_above;
use crate::engine::geometry::camera::{BundlerCamera, camera_to_bundler};
use crate::io::calibrated::CalibratedPhoto;
use crate::io::error::{IoError, Result};
use crate::io::text::{Line, lines, read_text};

/// A 3D point of a bundle (its view list is counted and checked, not kept).
#[derive(Clone, Debug, PartialEq)]
pub struct BundlerPoint {
    pub position: Point3<f64>,
    pub color: [u8; 3],
    pub num_views: usize,
}

/// The content of a `bundle.out`.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleFile {
    /// One entry per camera, `None` for a camera Bundler did not register.
    pub cameras: Vec<Option<BundlerCamera>>,
    pub points: Vec<BundlerPoint>,
}

/// One image of a Bundler reconstruction.
#[derive(Clone, Debug, PartialEq)]
pub struct BundlerEntry {
    /// The image path as `list.txt` gives it.
    pub name: String,
    /// The focal length `list.txt` gives (from EXIF), if any.
    pub list_focal: Option<f64>,
    pub camera: Option<BundlerCamera>,
    /// 1-based line of the entry in `list.txt` (for messages).
    pub list_line: usize,
}

/// A `bundle.out` paired with its `list.txt`.
#[derive(Clone, Debug, PartialEq)]
pub struct BundlerModel {
    pub bundle_path: PathBuf,
    pub list_path: PathBuf,
    pub entries: Vec<BundlerEntry>,
    pub num_points: usize,
}

/// Data lines (blank lines and `#` comments skipped).
fn data_lines<'a>(path: &'a Path, text: &'a str) -> impl Iterator<Item = Line<'a>> + 'a {
    lines(path, text).filter(|l| {
        let t = l.text.trim();
        !t.is_empty() && !t.starts_with('#')
    })
}

/// Read a Bundler v0.3 `bundle.out`.
pub fn read_bundle_out(path: &Path) -> Result<BundleFile> {
    let text = read_text(path)?;
    if let Some(first) = lines(path, &text).next()
        && let Some(version) = first.text.trim().strip_prefix("# Bundle file v")
        && version.trim() != "0.3"
    {
        return Err(IoError::unsupported(
            path,
            format!("Bundle file v{} (this reader reads v0.3)", version.trim()),
        ));
    }
    let mut it = data_lines(path, &text);
    let end = |what: &str| IoError::malformed(path, "end of file", format!("truncated: expected {what}"));
    let header = it
        .next()
        .ok_or_else(|| end("the header line <num_cameras> <num_points>"))?;
    let counts: Vec<usize> = header.parse_exactly(2, "counts (<num_cameras> <num_points>)")?;
    let (num_cameras, num_points) = (counts[0], counts[1]);
    let mut cameras = Vec::with_capacity(num_cameras.min(1 << 20));
    for i in 0..num_cameras {
        let what = |part: &str| format!("camera {i} {part}");
        let l = it.next().ok_or_else(|| end(&what("<f> <k1> <k2>")))?;
        let fk: Vec<f64> = l.parse_exactly(3, &what("<f> <k1> <k2>"))?;
        let first_line = l;
        let mut r = Matrix3::zeros();
        for row in 0..3 {
            let l = it.next().ok_or_else(|| end(&what("rotation row")))?;
            let v: Vec<f64> = l.parse_exactly(3, &what("rotation row"))?;
            for (col, x) in v.into_iter().enumerate() {
                r[(row, col)] = x;
            }
        }
        let l = it.next().ok_or_else(|| end(&what("translation")))?;
        let t: Vec<f64> = l.parse_exactly(3, &what("translation"))?;
        let t = Vector3::new(t[0], t[1], t[2]);
        let all_zero = fk.iter().all(|&x| x == 0.0) && r.iter().all(|&x| x == 0.0) && t == Vector3::zeros();
        if all_zero || fk[0] == 0.0 {
            cameras.push(None);
            continue;
        }
        if not_above(fk[0], 0.0) {
            return Err(first_line.error(format!("camera {i}: focal length {} is not positive", fk[0])));
        }
        let orthogonality = (r.transpose() * r - Matrix3::identity()).norm();
        if orthogonality > 1e-3 || not_above(r.determinant(), 0.0) {
            return Err(first_line.error(format!(
                "camera {i}: the 3×3 matrix on the next lines is not a rotation (‖RᵀR − I‖ = {orthogonality:.2e}, det = {:.3})",
                r.determinant()
            )));
        }
        cameras.push(Some(BundlerCamera {
            focal: fk[0],
            k1: fk[1],
            k2: fk[2],
            rotation: r,
            translation: t,
        }));
    }
    let mut points = Vec::with_capacity(num_points.min(1 << 22));
    for i in 0..num_points {
        let what = |part: &str| format!("point {i} {part}");
        let l = it.next().ok_or_else(|| end(&what("position")))?;
        let p: Vec<f64> = l.parse_exactly(3, &what("position"))?;
        let l = it.next().ok_or_else(|| end(&what("colour")))?;
        let c: Vec<u8> = l.parse_exactly(3, &what("colour (0–255)"))?;
        let l = it.next().ok_or_else(|| end(&what("view list")))?;
        let f = l.fields();
        let n: usize = match f.first() {
            Some(t) => l.parse(t, &what("view count"))?,
            None => 0,
        };
        if n.checked_mul(4).and_then(|x| x.checked_add(1)) != Some(f.len()) {
            return Err(l.error(format!(
                "point {i}: a view list of {n} views needs {} fields (<n> then <camera> <key> <x> <y> per view), found {}",
                (n as u128) * 4 + 1,
                f.len()
            )));
        }
        for v in f[1..].chunks(4) {
            let cam: usize = l.parse(v[0], &what("view camera"))?;
            if cam >= num_cameras {
                return Err(l.error(format!(
                    "point {i}: view of camera {cam}, but the bundle has {num_cameras} cameras"
                )));
            }
            l.parse::<i64>(v[1], &what("view key"))?;
            l.parse::<f64>(v[2], &what("view x"))?;
            l.parse::<f64>(v[3], &what("view y"))?;
        }
        points.push(BundlerPoint {
            position: Point3::new(p[0], p[1], p[2]),
            color: [c[0], c[1], c[2]],
            num_views: n,
        });
    }
    if let Some(extra) = it.next() {
        return Err(extra.error(format!(
            "unexpected data after the {num_cameras} cameras and {num_points} points the header announces"
        )));
    }
    Ok(BundleFile { cameras, points })
}

/// One `list.txt` entry: the path and the optional EXIF focal (`path 0 focal`).
#[derive(Clone, Debug, PartialEq)]
pub struct ListEntry {
    pub name: String,
    pub focal: Option<f64>,
    pub line: usize,
}

/// Read a Bundler `list.txt` (blank lines skipped).
pub fn read_bundler_list(path: &Path) -> Result<Vec<ListEntry>> {
    let text = read_text(path)?;
    let mut out = Vec::new();
    for l in lines(path, &text) {
        let t = l.text.trim();
        if t.is_empty() {
            continue;
        }
        let f = l.fields();
        let (name, focal) = if f.len() == 3 && f[1] == "0" {
            let focal: f64 = l.parse(f[2], "focal length")?;
            (f[0].to_string(), Some(focal))
        } else if f.len() == 1 {
            (f[0].to_string(), None)
        } else {
            // A path with spaces and no focal.
            (t.to_string(), None)
        };
        out.push(ListEntry {
            name,
            focal,
            line: l.number,
        });
    }
    Ok(out)
}

/// Read a `bundle.out` and its `list.txt`; their counts must agree.
pub fn read_bundler(bundle_path: &Path, list_path: &Path) -> Result<BundlerModel> {
    let bundle = read_bundle_out(bundle_path)?;
    let list = read_bundler_list(list_path)?;
    if list.len() != bundle.cameras.len() {
        return Err(IoError::invalid(
            list_path,
            format!(
                "lists {} images, but {} has {} cameras",
                list.len(),
                bundle_path.display(),
                bundle.cameras.len()
            ),
        ));
    }
    let mut seen = std::collections::HashMap::new();
    for e in &list {
        if let Some(first) = seen.insert(e.name.clone(), e.line) {
            return Err(IoError::malformed(
                list_path,
                format!("line {}", e.line),
                format!("image {:?} appears twice (first on line {first})", e.name),
            ));
        }
    }
    let entries = list
        .into_iter()
        .zip(bundle.cameras)
        .map(|(l, camera)| BundlerEntry {
            name: l.name,
            list_focal: l.focal,
            camera,
            list_line: l.line,
        })
        .collect();
    Ok(BundlerModel {
        bundle_path: bundle_path.to_path_buf(),
        list_path: list_path.to_path_buf(),
        entries,
        num_points: bundle.points.len(),
    })
}

/// Write `bundle.out` (cameras, no points) and `list.txt` (the photos' names,
/// `name 0 focal`). Bundler holds one focal length, radial k1 and k2 and a
/// centred principal point: a photo whose camera does not fit is an error.
pub fn write_bundler(bundle_path: &Path, list_path: &Path, photos: &[CalibratedPhoto]) -> Result<()> {
    let mut bundle = String::from("# Bundle file v0.3\n");
    let _ = writeln!(bundle, "{} 0", photos.len());
    let mut list = String::new();
    for p in photos {
        if p.name.is_empty() || p.name.contains(char::is_whitespace) {
            return Err(IoError::invalid(
                list_path,
                format!(
                    "image name {:?} cannot be written to list.txt (empty or with spaces)",
                    p.name
                ),
            ));
        }
        let b = camera_to_bundler(&p.camera).ok_or_else(|| {
            let k = &p.camera.intrinsics;
            IoError::invalid(
                bundle_path,
                format!(
                    "{}: Bundler cannot hold this camera (fx {} fy {}, principal point ({}, {}) on a {}×{} image, tangential distortion {}, {}): it needs fx = fy, the principal point at the centre and no tangential distortion",
                    p.name, k.fx, k.fy, k.cx, k.cy, k.width, k.height, k.distortion.p1, k.distortion.p2
                ),
            )
        })?;
        let _ = writeln!(bundle, "{:?} {:?} {:?}", b.focal, b.k1, b.k2);
        for row in 0..3 {
            let _ = writeln!(
                bundle,
                "{:?} {:?} {:?}",
                b.rotation[(row, 0)],
                b.rotation[(row, 1)],
                b.rotation[(row, 2)]
            );
        }
        let _ = writeln!(
            bundle,
            "{:?} {:?} {:?}",
            b.translation.x, b.translation.y, b.translation.z
        );
        let _ = writeln!(list, "{} 0 {:?}", p.name, b.focal);
    }
    for (path, content) in [(bundle_path, bundle), (list_path, list)] {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| IoError::file(parent, e))?;
        }
        std::fs::write(path, content).map_err(|e| IoError::file(path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::camera::camera_from_bundler;
    use crate::engine::geometry::{Camera, Distortion, Intrinsics, Rigid3};
    use nalgebra::UnitQuaternion;

    fn photos() -> Vec<CalibratedPhoto> {
        (0..3)
            .map(|i| {
                let mut k = Intrinsics::centred(640 + 2 * i, 480, 500.0 + i as f64);
                k.distortion = Distortion {
                    k1: -0.01 * i as f64,
                    k2: 0.001,
                    ..Default::default()
                };
                CalibratedPhoto {
                    name: format!("images/{i:04}.jpg"),
                    camera: Camera::new(
                        k,
                        Rigid3::new(
                            UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -(i as f64), 2.0)),
                            Vector3::new(1.0, 2.0 / 3.0, -5.0 - i as f64),
                        ),
                    ),
                }
            })
            .collect()
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let (b, l) = (dir.path().join("bundle.out"), dir.path().join("list.txt"));
        let ps = photos();
        write_bundler(&b, &l, &ps).unwrap();
        let model = read_bundler(&b, &l).unwrap();
        assert_eq!(model.entries.len(), 3);
        for (e, p) in model.entries.iter().zip(&ps) {
            assert_eq!(e.name, p.name);
            let k = p.camera.intrinsics;
            let c = camera_from_bundler(e.camera.as_ref().unwrap(), k.width, k.height);
            assert_eq!(c.intrinsics, k);
            let d = (c.cam_from_world.rotation_matrix() - p.camera.cam_from_world.rotation_matrix()).norm();
            assert!(d < 1e-10, "{d}");
            assert!((c.cam_from_world.translation - p.camera.cam_from_world.translation).norm() < 1e-12);
            assert_eq!(e.list_focal, Some(k.fx));
        }
    }

    #[test]
    fn unregistered_cameras_and_points() {
        let dir = tempfile::tempdir().unwrap();
        let b = dir.path().join("bundle.out");
        std::fs::write(
            &b,
            "# Bundle file v0.3\n2 2\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n\
             500 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -5\n\
             1 2 3\n255 0 10\n1 1 4 -2.5 3.5\n0 0 0\n1 1 1\n0\n",
        )
        .unwrap();
        let f = read_bundle_out(&b).unwrap();
        assert_eq!(f.cameras[0], None);
        assert!(f.cameras[1].is_some());
        assert_eq!(f.points.len(), 2);
        assert_eq!(f.points[0].num_views, 1);
        assert_eq!(f.points[0].color, [255, 0, 10]);
    }

    #[test]
    fn errors_name_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let b = dir.path().join("bundle.out");
        let l = dir.path().join("list.txt");
        let cam = "500 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -5\n";
        let cases: Vec<(String, &str, &str, &str)> = vec![
            (
                "# Bundle file v0.1\n1 0\n".into(),
                "a.jpg\n",
                "bundle.out",
                "v0.1",
            ),
            (
                "# Bundle file v0.3\n1\n".into(),
                "a.jpg\n",
                "bundle.out: line 2",
                "expected 2 counts",
            ),
            (
                "# Bundle file v0.3\n1 x\n".into(),
                "a.jpg\n",
                "bundle.out: line 2",
                "\"x\"",
            ),
            (
                "# Bundle file v0.3\n2 0\n".to_string() + cam,
                "a.jpg\nb.jpg\n",
                "bundle.out: end of file",
                "camera 1",
            ),
            (
                "# Bundle file v0.3\n1 0\n500 0\n".into(),
                "a.jpg\n",
                "bundle.out: line 3",
                "expected 3 camera 0",
            ),
            (
                "# Bundle file v0.3\n1 0\n500 0 0\n1 0 0\n0 1 0\n0 0 2\n0 0 -5\n".into(),
                "a.jpg\n",
                "bundle.out: line 3",
                "not a rotation",
            ),
            (
                "# Bundle file v0.3\n1 0\n".to_string() + cam,
                "a.jpg\nb.jpg\n",
                "list.txt",
                "lists 2 images",
            ),
            (
                "# Bundle file v0.3\n2 0\n".to_string() + cam + cam,
                "a.jpg\na.jpg\n",
                "list.txt: line 2",
                "appears twice",
            ),
            (
                "# Bundle file v0.3\n1 0\n".to_string() + cam + "5\n",
                "a.jpg\n",
                "bundle.out: line 8",
                "unexpected data",
            ),
            (
                "# Bundle file v0.3\n1 1\n".to_string() + cam + "1 2 3\n1 2 3\n1 3 0 1 1\n",
                "a.jpg\n",
                "bundle.out: line 10",
                "view of camera 3",
            ),
            (
                "# Bundle file v0.3\n1 1\n".to_string() + cam + "1 2 3\n1 2 3\n2 0 0 1 1\n",
                "a.jpg\n",
                "bundle.out: line 10",
                "needs 9 fields",
            ),
            (
                "# Bundle file v0.3\n1 1\n".to_string() + cam + "1 2 3\n1 2 3\n18446744073709551615 0\n",
                "a.jpg\n",
                "bundle.out: line 10",
                "18446744073709551615 views",
            ),
            (
                "# Bundle file v0.3\n1 0\n".to_string() + cam,
                "a.jpg 0 abc\n",
                "list.txt: line 1",
                "focal length",
            ),
        ];
        for (bundle, list, at, message) in cases {
            std::fs::write(&b, &bundle).unwrap();
            std::fs::write(&l, list).unwrap();
            let err = read_bundler(&b, &l).unwrap_err().to_string();
            assert!(
                err.contains(at) && err.contains(message),
                "{err:?} should contain {at:?} and {message:?}"
            );
        }
    }

    #[test]
    fn writer_refuses_what_bundler_cannot_hold() {
        let dir = tempfile::tempdir().unwrap();
        let mut ps = photos();
        ps[1].camera.intrinsics.cx += 10.0;
        let err = write_bundler(&dir.path().join("b.out"), &dir.path().join("l.txt"), &ps)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("images/0001.jpg") && err.contains("principal point"),
            "{err}"
        );
    }
}
