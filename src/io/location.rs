//! The location format on disk: one folder per site.
//!
//! ```text
//! LOCATION_DIR/
//!   location.json   metadata, cameras, list of photos (this module's `LocationFile`)
//!   mesh.ply        the site model (any mesh format the io layer reads; binary PLY when written)
//!   images/…        the support photos, named relative to LOCATION_DIR in location.json
//!   queries/        (synthetic sites only) query photos and queries.json with their true cameras
//!   negatives/      (synthetic sites only) photos of another site, to be rejected
//!   .gail-cache/    derived data (features, index), rebuilt when stale; never authoritative
//! ```
//!
//! Cameras follow the project conventions (see `engine::geometry::camera`):
//! `cam_from_world` with the quaternion in `[w, x, y, z]`, pixel (0, 0) at the
//! top-left corner, in the mesh's frame. A location is written to a temporary
//! sibling folder and renamed into place, so a failed write leaves nothing
//! half-written.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::engine::geometry::{Camera, CameraJson};
use crate::io::error::{IoError, Result};

pub const FORMAT: &str = "gail-location";
pub const VERSION: u32 = 1;
pub const META_FILE: &str = "location.json";

/// Geographic reference of the location's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeoReference {
    /// WGS84 latitude and longitude of the frame's origin, degrees.
    pub latitude: f64,
    pub longitude: f64,
    /// Ellipsoidal height of the origin, metres.
    pub height: f64,
    /// Rotation `enu_from_frame` as a quaternion `[w, x, y, z]`: identity when the
    /// frame's axes are east, north, up.
    #[serde(default = "identity_wxyz")]
    pub enu_from_frame_wxyz: [f64; 4],
    /// Metres per frame unit (frames from SfM are often not metric).
    #[serde(default = "one")]
    pub metres_per_unit: f64,
}

fn identity_wxyz() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

fn one() -> f64 {
    1.0
}

/// A support photo: its file and its calibration in the mesh's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhotoEntry {
    /// Path relative to the location folder (forward slashes).
    pub image: String,
    pub camera: CameraJson,
}

/// `location.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocationFile {
    pub format: String,
    pub version: u32,
    pub name: String,
    /// Unit of the frame: "m" for metric sites, "sfm" for arbitrary SfM units.
    pub units: String,
    /// The up direction of the frame, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<GeoReference>,
    /// Mesh file, relative to the location folder.
    pub mesh: String,
    pub photos: Vec<PhotoEntry>,
}

impl LocationFile {
    pub fn new(name: impl Into<String>, units: impl Into<String>, mesh: impl Into<String>) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            name: name.into(),
            units: units.into(),
            up: None,
            geo: None,
            mesh: mesh.into(),
            photos: Vec::new(),
        }
    }

    pub fn cameras(&self) -> impl Iterator<Item = Camera> + '_ {
        self.photos.iter().map(|p| Camera::from(&p.camera))
    }
}

/// Read and check `DIR/location.json` (not the mesh nor the photos).
pub fn read_location_file(dir: &Path) -> Result<LocationFile> {
    let path = dir.join(META_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| IoError::file(&path, e))?;
    let meta: LocationFile = serde_json::from_str(&text).map_err(|e| {
        IoError::malformed(
            &path,
            format!("line {} column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    if meta.format != FORMAT {
        return Err(IoError::invalid(
            &path,
            format!("format is {:?}, expected {FORMAT:?}", meta.format),
        ));
    }
    if meta.version != VERSION {
        return Err(IoError::unsupported(
            &path,
            format!(
                "location format version {} (this build reads {VERSION})",
                meta.version
            ),
        ));
    }
    for (i, p) in meta.photos.iter().enumerate() {
        check_relative(&path, &p.image).map_err(|m| IoError::invalid(&path, format!("photo {i}: {m}")))?;
        let k = &p.camera.intrinsics;
        if k.width == 0
            || k.height == 0
            || !(k.fx > 0.0 && k.fy > 0.0)
            || !k.cx.is_finite()
            || !k.cy.is_finite()
        {
            return Err(IoError::invalid(
                &path,
                format!("photo {i} ({}): camera has a bad size or focal length", p.image),
            ));
        }
    }
    check_relative(&path, &meta.mesh).map_err(|m| IoError::invalid(&path, format!("mesh: {m}")))?;
    Ok(meta)
}

/// A path inside the location folder: relative, no `..`.
fn check_relative(_file: &Path, rel: &str) -> std::result::Result<(), String> {
    let p = Path::new(rel);
    if rel.is_empty()
        || p.is_absolute()
        || p.components()
            .any(|c| !matches!(c, std::path::Component::Normal(_)))
    {
        return Err(format!(
            "{rel:?} is not a plain relative path inside the location"
        ));
    }
    Ok(())
}

/// Write `location.json` into `dir` (which must exist).
pub fn write_location_file(dir: &Path, meta: &LocationFile) -> Result<()> {
    let path = dir.join(META_FILE);
    let text = serde_json::to_string_pretty(meta).expect("location metadata serialises");
    std::fs::write(&path, text + "\n").map_err(|e| IoError::file(&path, e))
}

/// A folder being written: created beside its final place, renamed into it by
/// [`StagedDir::commit`], removed if dropped uncommitted.
pub struct StagedDir {
    temp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Stage `target`. Refuses an existing non-empty target unless `overwrite`.
    pub fn new(target: &Path, overwrite: bool) -> Result<Self> {
        if target.exists() && !overwrite {
            let non_empty = std::fs::read_dir(target)
                .map_err(|e| IoError::file(target, e))?
                .next()
                .is_some();
            if non_empty {
                return Err(IoError::invalid(
                    target,
                    "exists and is not empty (pass overwrite to replace it)",
                ));
            }
        }
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| IoError::file(parent, e))?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "location".into());
        let temp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if temp.exists() {
            std::fs::remove_dir_all(&temp).map_err(|e| IoError::file(&temp, e))?;
        }
        std::fs::create_dir_all(&temp).map_err(|e| IoError::file(&temp, e))?;
        Ok(Self {
            temp,
            target: target.to_path_buf(),
            committed: false,
        })
    }

    /// Where to write the content.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// Move the staged folder into place (replacing an old one).
    pub fn commit(mut self) -> Result<PathBuf> {
        if self.target.exists() {
            std::fs::remove_dir_all(&self.target).map_err(|e| IoError::file(&self.target, e))?;
        }
        std::fs::rename(&self.temp, &self.target).map_err(|e| IoError::file(&self.target, e))?;
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.temp);
        }
    }
}

/// A location's mesh path, resolved.
pub fn mesh_path(dir: &Path, meta: &LocationFile) -> PathBuf {
    dir.join(&meta.mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::{Intrinsics, Rigid3};

    fn sample() -> LocationFile {
        let mut meta = LocationFile::new("square", "m", "mesh.ply");
        meta.up = Some([0.0, 0.0, 1.0]);
        let cam = Camera::new(Intrinsics::centred(640, 480, 500.0), Rigid3::identity());
        meta.photos.push(PhotoEntry {
            image: "images/0001.jpg".into(),
            camera: CameraJson::from(&cam),
        });
        meta
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let meta = sample();
        write_location_file(dir.path(), &meta).unwrap();
        assert_eq!(read_location_file(dir.path()).unwrap(), meta);
    }

    #[test]
    fn refuses_escaping_paths_bad_cameras_and_versions() {
        let dir = tempfile::tempdir().unwrap();
        let mut meta = sample();
        meta.photos[0].image = "../etc/passwd".into();
        write_location_file(dir.path(), &meta).unwrap();
        let err = read_location_file(dir.path()).unwrap_err().to_string();
        assert!(err.contains("photo 0") && err.contains("relative path"), "{err}");

        let mut meta = sample();
        meta.photos[0].camera.intrinsics.fx = -1.0;
        write_location_file(dir.path(), &meta).unwrap();
        assert!(
            read_location_file(dir.path())
                .unwrap_err()
                .to_string()
                .contains("focal")
        );

        let mut meta = sample();
        meta.version = 99;
        write_location_file(dir.path(), &meta).unwrap();
        assert!(
            read_location_file(dir.path())
                .unwrap_err()
                .to_string()
                .contains("version 99")
        );

        std::fs::write(dir.path().join(META_FILE), "{ \"format\": ").unwrap();
        assert!(
            read_location_file(dir.path())
                .unwrap_err()
                .to_string()
                .contains("line 1")
        );
    }

    #[test]
    fn staged_dir_commits_or_vanishes() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("loc");
        {
            let staged = StagedDir::new(&target, false).unwrap();
            std::fs::write(staged.path().join("x"), "1").unwrap();
            // dropped without commit
        }
        assert!(!target.exists());
        assert_eq!(
            std::fs::read_dir(root.path()).unwrap().count(),
            0,
            "no partial folder left"
        );
        let staged = StagedDir::new(&target, false).unwrap();
        std::fs::write(staged.path().join("x"), "1").unwrap();
        staged.commit().unwrap();
        assert!(target.join("x").exists());
        assert!(StagedDir::new(&target, false).is_err(), "refuses to overwrite");
        assert!(StagedDir::new(&target, true).is_ok());
    }
}
