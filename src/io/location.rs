//! The location format on disk: one folder per site.
//!
//! ```text
//! LOCATION_DIR/
//!   location.json   metadata, cameras, list of photos (this module's `LocationFile`)
//!   mesh.ply        the site model (any mesh format the io layer reads; binary PLY when written)
//!   images/…        the support photos, named relative to LOCATION_DIR in location.json
//!   queries/        optional: query photos and queries.json with their true cameras (`QueriesFile`)
//!   negatives/      optional: photos of other places, to be rejected, and negatives.json (`NegativesFile`)
//!   .gail-cache/    derived data (features, index), rebuilt when stale; never authoritative
//! ```
//!
//! `location.json`:
//!
//! ```json
//! {
//!   "format": "gail-location", "version": 1,
//!   "name": "synth-1", "units": "m", "up": [0.0, 0.0, 1.0],
//!   "geo": { "latitude": 43.7, "longitude": 10.4, "height": 12.0 },
//!   "accuracy": { "position_factor": 0.4, "rotation_factor": 0.6, "cases": 24 },
//!   "mesh": "mesh.ply",
//!   "photos": [
//!     { "image": "images/0000.png",
//!       "camera": { "width": 640, "height": 480, "fx": 612.0, "fy": 612.0, "cx": 320.0, "cy": 240.0,
//!                   "distortion": { "k1": 0.0, "k2": 0.0, "p1": 0.0, "p2": 0.0 },
//!                   "cam_from_world": { "rotation_wxyz": [1.0, 0.0, 0.0, 0.0], "translation": [0.0, 0.0, 0.0] } } }
//!   ]
//! }
//! ```
//!
//! `units` is `"m"` for metric sites or `"sfm"` for arbitrary units; `up`,
//! `geo` and `accuracy` are optional, and so is `distortion` (absent means
//! none). `accuracy` is the location's own scale of the accuracies its
//! results state (`engine::pipeline::AccuracyScale`, each factor within
//! 0.01–100), written by `gail eval --fit-accuracy` with the number of
//! photos it was measured on; its optional `known_intrinsics` (the same
//! three fields) is the scale of photos whose intrinsics are given. Every path
//! is relative to the folder of the JSON file that names it, with forward
//! slashes and no `..`: `location.json`'s to the location folder,
//! `queries.json`'s to `queries/`, `negatives.json`'s to `negatives/`.
//! `queries/queries.json` is `{"format": "gail-queries", "version": 1,
//! "photos": [...]}` with entries shaped as in `location.json` (the camera is
//! the ground truth, in the mesh's frame); `negatives/negatives.json` is
//! `{"format": "gail-negatives", "version": 1, "photos": [{"image": "0000.png",
//! "width": 640, "height": 480}]}`.
//!
//! Cameras follow the project conventions (see `engine::geometry::camera`):
//! `cam_from_world` (x_in_cam = R·x_in_world + t) with the quaternion in
//! `[w, x, y, z]`, the camera looking down +z with y down, pixel (0, 0) at the
//! top-left corner of the top-left pixel, in the mesh's frame. A location is
//! written to a temporary sibling folder and renamed into place
//! ([`StagedDir`]), so a failed write leaves nothing half-written.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::engine::cmp::not_above;
use crate::engine::geometry::geo::GeoFrame;
use crate::engine::geometry::{Camera, CameraJson};
use crate::engine::mesh::Mesh;
use crate::io::error::{IoError, Result};

pub const FORMAT: &str = "gail-location";
pub const VERSION: u32 = 1;
pub const META_FILE: &str = "location.json";
/// Query photos and their true cameras: `queries/queries.json`.
pub const QUERIES_DIR: &str = "queries";
pub const QUERIES_FILE: &str = "queries.json";
pub const QUERIES_FORMAT: &str = "gail-queries";
/// Photos of other places: `negatives/negatives.json`.
pub const NEGATIVES_DIR: &str = "negatives";
pub const NEGATIVES_FILE: &str = "negatives.json";
pub const NEGATIVES_FORMAT: &str = "gail-negatives";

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

/// The engine's view of a geo reference (for `engine::geometry::geo::geopose`).
impl From<&GeoReference> for GeoFrame {
    fn from(g: &GeoReference) -> Self {
        let [w, x, y, z] = g.enu_from_frame_wxyz;
        GeoFrame {
            latitude_deg: g.latitude,
            longitude_deg: g.longitude,
            height_m: g.height,
            enu_from_frame: nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
            metres_per_unit: g.metres_per_unit,
        }
    }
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

/// `location.json`'s `accuracy`: the scale `gail eval --fit-accuracy` measured.
/// Its own factors are for photos of unknown intrinsics; `known_intrinsics`
/// (optional) holds those measured with the true intrinsics given.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccuracyJson {
    pub position_factor: f64,
    pub rotation_factor: f64,
    /// The accepted photos it was measured on.
    pub cases: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub known_intrinsics: Option<AccuracyFactors>,
}

/// One measured pair of factors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccuracyFactors {
    pub position_factor: f64,
    pub rotation_factor: f64,
    pub cases: usize,
}

impl AccuracyJson {
    /// The engine's scale for photos of unknown intrinsics, checked.
    pub fn scale(&self) -> std::result::Result<crate::engine::pipeline::AccuracyScale, String> {
        crate::engine::pipeline::AccuracyScale::new(self.position_factor, self.rotation_factor)
    }

    /// … and for photos of known intrinsics (1 when not measured).
    pub fn known_intrinsics_scale(
        &self,
    ) -> std::result::Result<crate::engine::pipeline::AccuracyScale, String> {
        match &self.known_intrinsics {
            Some(k) => crate::engine::pipeline::AccuracyScale::new(k.position_factor, k.rotation_factor)
                .map_err(|e| format!("known_intrinsics: {e}")),
            None => Ok(Default::default()),
        }
    }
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
    /// The location's own scale of its stated accuracies, as measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<AccuracyJson>,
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
            accuracy: None,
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
    check_photos(&path, &meta.photos)?;
    if let Some(up) = meta.up {
        let n = up.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(n > 1e-9 && n.is_finite()) {
            return Err(IoError::invalid(&path, format!("up {up:?} is not a direction")));
        }
    }
    check_relative(&path, &meta.mesh).map_err(|m| IoError::invalid(&path, format!("mesh: {m}")))?;
    if let Some(a) = &meta.accuracy {
        a.scale()
            .and(a.known_intrinsics_scale())
            .map_err(|m| IoError::invalid(&path, format!("accuracy: {m}")))?;
    }
    Ok(meta)
}

/// Parse a JSON file of the format, with errors naming the file and line.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::file(path, e))?;
    serde_json::from_str(&text).map_err(|e| {
        IoError::malformed(
            path,
            format!("line {} column {}", e.line(), e.column()),
            e.to_string(),
        )
    })
}

/// Written beside and renamed into place, so that rewriting an existing
/// file (`gail eval --fit-accuracy`) never leaves half of one.
fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value).expect("location metadata serialises");
    let mut temp = path.as_os_str().to_owned();
    temp.push(format!(".partial-{}", std::process::id()));
    let temp = PathBuf::from(temp);
    std::fs::write(&temp, text + "\n").map_err(|e| IoError::file(&temp, e))?;
    std::fs::rename(&temp, path).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        IoError::file(path, e)
    })
}

fn check_header(path: &Path, format: &str, expected: &str, version: u32) -> Result<()> {
    if format != expected {
        return Err(IoError::invalid(
            path,
            format!("format is {format:?}, expected {expected:?}"),
        ));
    }
    if version != VERSION {
        return Err(IoError::unsupported(
            path,
            format!("{expected} version {version} (this build reads {VERSION})"),
        ));
    }
    Ok(())
}

/// Paths relative and cameras sane (positive size and focal, finite values).
fn check_photos(path: &Path, photos: &[PhotoEntry]) -> Result<()> {
    for (i, p) in photos.iter().enumerate() {
        check_relative(path, &p.image).map_err(|m| IoError::invalid(path, format!("photo {i}: {m}")))?;
        let k = &p.camera.intrinsics;
        if k.width == 0
            || k.height == 0
            || not_above(k.fx, 0.0)
            || not_above(k.fy, 0.0)
            || !k.fx.is_finite()
            || !k.fy.is_finite()
            || !k.cx.is_finite()
            || !k.cy.is_finite()
        {
            return Err(IoError::invalid(
                path,
                format!("photo {i} ({}): camera has a bad size or focal length", p.image),
            ));
        }
        let t = &p.camera.cam_from_world;
        let q = t.rotation_wxyz;
        let qn = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !t.translation.iter().chain(&q).all(|c| c.is_finite()) || not_above(qn, 1e-6) {
            return Err(IoError::invalid(
                path,
                format!(
                    "photo {i} ({}): cam_from_world is not a finite rotation and translation",
                    p.image
                ),
            ));
        }
    }
    Ok(())
}

/// `queries/queries.json`: query photos with their true cameras.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QueriesFile {
    pub format: String,
    pub version: u32,
    /// Images relative to the `queries/` folder.
    pub photos: Vec<QueryEntry>,
}

/// A query photo with its true camera, and the support photos (their
/// `image` in `location.json`) to leave out while it is localized: the
/// undistorted twin of a photo as the camera wrote it, say.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QueryEntry {
    #[serde(flatten)]
    pub photo: PhotoEntry,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub exclude: Vec<String>,
}

impl From<PhotoEntry> for QueryEntry {
    fn from(photo: PhotoEntry) -> Self {
        Self {
            photo,
            exclude: Vec::new(),
        }
    }
}

/// A query of [`Location::queries`]: its file, true camera and exclusions.
#[derive(Clone, Debug)]
pub struct Query {
    pub path: PathBuf,
    pub truth: Camera,
    /// Support photos (`location.json` image paths) left out of its retrieval.
    pub exclude: Vec<String>,
}

impl QueriesFile {
    pub fn new(photos: Vec<QueryEntry>) -> Self {
        Self {
            format: QUERIES_FORMAT.into(),
            version: VERSION,
            photos,
        }
    }
}

/// A photo of another place.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NegativeEntry {
    /// Relative to the `negatives/` folder.
    pub image: String,
    pub width: u32,
    pub height: u32,
}

/// `negatives/negatives.json`: photos that must not localize on this location.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NegativesFile {
    pub format: String,
    pub version: u32,
    pub photos: Vec<NegativeEntry>,
}

impl NegativesFile {
    pub fn new(photos: Vec<NegativeEntry>) -> Self {
        Self {
            format: NEGATIVES_FORMAT.into(),
            version: VERSION,
            photos,
        }
    }
}

/// Read `DIR/queries/queries.json`; `None` if the location has no queries.
pub fn read_queries(dir: &Path) -> Result<Option<QueriesFile>> {
    let path = dir.join(QUERIES_DIR).join(QUERIES_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let q: QueriesFile = read_json(&path)?;
    check_header(&path, &q.format, QUERIES_FORMAT, q.version)?;
    let photos: Vec<PhotoEntry> = q.photos.iter().map(|e| e.photo.clone()).collect();
    check_photos(&path, &photos)?;
    Ok(Some(q))
}

/// Write `DIR/queries/queries.json` (the folder is created).
pub fn write_queries(dir: &Path, queries: &QueriesFile) -> Result<()> {
    let folder = dir.join(QUERIES_DIR);
    std::fs::create_dir_all(&folder).map_err(|e| IoError::file(&folder, e))?;
    write_json(&folder.join(QUERIES_FILE), queries)
}

/// Read `DIR/negatives/negatives.json`; `None` if the location has none.
pub fn read_negatives(dir: &Path) -> Result<Option<NegativesFile>> {
    let path = dir.join(NEGATIVES_DIR).join(NEGATIVES_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let n: NegativesFile = read_json(&path)?;
    check_header(&path, &n.format, NEGATIVES_FORMAT, n.version)?;
    for (i, p) in n.photos.iter().enumerate() {
        check_relative(&path, &p.image).map_err(|m| IoError::invalid(&path, format!("photo {i}: {m}")))?;
    }
    Ok(Some(n))
}

/// Write `DIR/negatives/negatives.json` (the folder is created).
pub fn write_negatives(dir: &Path, negatives: &NegativesFile) -> Result<()> {
    let folder = dir.join(NEGATIVES_DIR);
    std::fs::create_dir_all(&folder).map_err(|e| IoError::file(&folder, e))?;
    write_json(&folder.join(NEGATIVES_FILE), negatives)
}

/// A location loaded from disk ([`Location::open`]): its metadata and its
/// mesh. Photos stay on disk ([`Location::photo_path`]); queries and
/// negatives load on demand.
#[derive(Clone, Debug)]
pub struct Location {
    pub dir: PathBuf,
    pub meta: LocationFile,
    pub mesh: Mesh,
}

impl Location {
    /// Load `dir`: `location.json` checked, the mesh read by
    /// [`crate::io::read_mesh`] (PLY or OBJ), every support photo present.
    pub fn open(dir: &Path) -> Result<Self> {
        Self::open_with(dir, crate::io::read_mesh)
    }

    /// Load `dir` with the given mesh reader. Checks `location.json`, that the
    /// mesh and every support photo exist, and that the mesh has triangles.
    pub fn open_with(dir: &Path, read_mesh: impl FnOnce(&Path) -> Result<Mesh>) -> Result<Self> {
        let meta = read_location_file(dir)?;
        let mesh_file = mesh_path(dir, &meta);
        if !mesh_file.is_file() {
            return Err(IoError::invalid(
                dir.join(META_FILE),
                format!("mesh {:?} does not exist", meta.mesh),
            ));
        }
        for (i, p) in meta.photos.iter().enumerate() {
            if !dir.join(&p.image).is_file() {
                return Err(IoError::invalid(
                    dir.join(META_FILE),
                    format!("photo {i}: {:?} does not exist", p.image),
                ));
            }
        }
        let mesh = read_mesh(&mesh_file)?;
        if mesh.num_triangles() == 0 {
            return Err(IoError::invalid(&mesh_file, "the mesh has no triangles"));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            meta,
            mesh,
        })
    }

    pub fn name(&self) -> &str {
        &self.meta.name
    }

    /// The support cameras, in photo order.
    pub fn cameras(&self) -> Vec<Camera> {
        self.meta.cameras().collect()
    }

    /// The file of support photo `i`.
    pub fn photo_path(&self, i: usize) -> PathBuf {
        self.dir.join(&self.meta.photos[i].image)
    }

    /// The query photos (file, true camera), if the location has any.
    pub fn queries(&self) -> Result<Vec<Query>> {
        let folder = self.dir.join(QUERIES_DIR);
        let Some(q) = read_queries(&self.dir)? else {
            return Ok(Vec::new());
        };
        let file = folder.join(QUERIES_FILE);
        let mut out = Vec::with_capacity(q.photos.len());
        for (i, e) in q.photos.iter().enumerate() {
            if let Some(name) = e
                .exclude
                .iter()
                .find(|n| !self.meta.photos.iter().any(|p| &p.image == *n))
            {
                return Err(IoError::invalid(
                    &file,
                    format!(
                        "photo {i} ({}): exclude names {name:?}, which is not a photo of location.json",
                        e.photo.image
                    ),
                ));
            }
            out.push(Query {
                path: folder.join(&e.photo.image),
                truth: Camera::from(&e.photo.camera),
                exclude: e.exclude.clone(),
            });
        }
        Ok(out)
    }

    /// The negative photos' files, if the location has any.
    pub fn negatives(&self) -> Result<Vec<PathBuf>> {
        let folder = self.dir.join(NEGATIVES_DIR);
        Ok(read_negatives(&self.dir)?
            .map(|n| n.photos.iter().map(|p| folder.join(&p.image)).collect())
            .unwrap_or_default())
    }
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
    write_json(&dir.join(META_FILE), meta)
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
    fn geo_reference_gives_the_engine_frame() {
        let json = r#"{"latitude": 48.77, "longitude": 2.29, "height": 80.5,
                       "enu_from_frame_wxyz": [2.0, 0.0, 0.0, 2.0], "metres_per_unit": 0.25}"#;
        let g: GeoReference = serde_json::from_str(json).unwrap();
        let f = GeoFrame::from(&g);
        assert_eq!((f.latitude_deg, f.longitude_deg, f.height_m), (48.77, 2.29, 80.5));
        assert_eq!(f.metres_per_unit, 0.25);
        // Normalised: a quarter turn about up (frame x is north).
        let north = f.enu_from_frame * nalgebra::Vector3::x();
        assert!((north - nalgebra::Vector3::y()).norm() < 1e-12, "{north}");
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let meta = sample();
        write_location_file(dir.path(), &meta).unwrap();
        assert_eq!(read_location_file(dir.path()).unwrap(), meta);
    }

    #[test]
    fn accuracy_scale_round_trips_and_is_checked() {
        let dir = tempfile::tempdir().unwrap();
        let mut meta = sample();
        meta.accuracy = Some(AccuracyJson {
            position_factor: 0.4,
            rotation_factor: 0.6,
            cases: 24,
            known_intrinsics: Some(AccuracyFactors {
                position_factor: 0.8,
                rotation_factor: 0.5,
                cases: 20,
            }),
        });
        write_location_file(dir.path(), &meta).unwrap();
        let read = read_location_file(dir.path()).unwrap();
        assert_eq!(read, meta);
        let scale = read.accuracy.unwrap().scale().unwrap();
        assert_eq!((scale.position, scale.rotation), (0.4, 0.6));
        let known = read.accuracy.unwrap().known_intrinsics_scale().unwrap();
        assert_eq!((known.position, known.rotation), (0.8, 0.5));
        meta.accuracy
            .as_mut()
            .unwrap()
            .known_intrinsics
            .as_mut()
            .unwrap()
            .rotation_factor = 0.0;
        write_location_file(dir.path(), &meta).unwrap();
        let err = read_location_file(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains("known_intrinsics") && err.contains("rotation factor"),
            "{err}"
        );
        meta.accuracy.as_mut().unwrap().known_intrinsics = None;
        for bad in [0.0, -1.0, 1e3] {
            meta.accuracy.as_mut().unwrap().position_factor = bad;
            write_location_file(dir.path(), &meta).unwrap();
            let err = read_location_file(dir.path()).unwrap_err().to_string();
            assert!(
                err.contains("accuracy") && err.contains("position factor"),
                "{bad}: {err}"
            );
        }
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

    fn triangle() -> Mesh {
        use nalgebra::Point3;
        Mesh::new(
            vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap()
    }

    #[test]
    fn open_reads_the_mesh_and_names_what_is_missing() {
        let dir = tempfile::tempdir().unwrap();
        let meta = sample();
        write_location_file(dir.path(), &meta).unwrap();
        let err = Location::open(dir.path()).unwrap_err().to_string();
        assert!(err.contains("mesh \"mesh.ply\" does not exist"), "{err}");
        crate::io::ply::write_ply_file(&triangle(), &dir.path().join("mesh.ply")).unwrap();
        let err = Location::open(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains("photo 0") && err.contains("images/0001.jpg"),
            "{err}"
        );
        std::fs::create_dir_all(dir.path().join("images")).unwrap();
        std::fs::write(dir.path().join("images/0001.jpg"), b"not decoded here").unwrap();
        let loc = Location::open(dir.path()).unwrap();
        assert_eq!(loc.mesh, triangle());
        assert_eq!(loc.name(), "square");
        assert_eq!(loc.cameras().len(), 1);
        assert!(loc.queries().unwrap().is_empty() && loc.negatives().unwrap().is_empty());
        let err = Location::open_with(dir.path(), |_| Ok(Mesh::default()))
            .unwrap_err()
            .to_string();
        assert!(err.contains("no triangles"), "{err}");
    }

    #[test]
    fn queries_and_negatives_round_trip_and_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let q = QueriesFile::new(sample().photos.into_iter().map(QueryEntry::from).collect());
        write_queries(dir.path(), &q).unwrap();
        assert_eq!(read_queries(dir.path()).unwrap(), Some(q.clone()));
        let n = NegativesFile::new(vec![NegativeEntry {
            image: "0000.png".into(),
            width: 64,
            height: 48,
        }]);
        write_negatives(dir.path(), &n).unwrap();
        assert_eq!(read_negatives(dir.path()).unwrap(), Some(n.clone()));

        let mut bad = q;
        bad.format = "gail-location".into();
        write_queries(dir.path(), &bad).unwrap();
        let err = read_queries(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains("queries.json") && err.contains("expected \"gail-queries\""),
            "{err}"
        );
        let mut bad = n;
        bad.photos[0].image = "/etc/passwd".into();
        write_negatives(dir.path(), &bad).unwrap();
        assert!(read_negatives(dir.path()).is_err());

        let mut meta = sample();
        meta.up = Some([0.0, 0.0, 0.0]);
        write_location_file(dir.path(), &meta).unwrap();
        assert!(
            read_location_file(dir.path())
                .unwrap_err()
                .to_string()
                .contains("up")
        );
    }
}
