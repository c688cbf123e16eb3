//! `gail import`: a site's calibrated photos (COLMAP, Bundler or Open3D) and
//! its mesh become a location folder (see [`crate::io::location`]).
//!
//! Steps, each failing before anything is written:
//! 1. read the calibration and pair each camera with its photo
//!    ([`read_source`]); every photo must exist and have the camera's size, or
//!    a whole multiple or fraction of it (the intrinsics are then scaled);
//! 2. bring the cameras into the mesh's frame with an optional similarity
//!    (`mesh_from_cameras`, [`read_similarity`]);
//! 3. cast rays through each camera onto the mesh and name the cameras that
//!    barely see it (a warning, not an error);
//! 4. write the location into a staged folder (photos hard-linked or copied
//!    into `images/`, the mesh as binary PLY `mesh.ply`, `location.json`)
//!    and rename it into place.
//!
//! [`export_colmap`] and [`export_bundler`] write a location back out.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix4, Vector3};
use serde::{Deserialize, Serialize};

use crate::engine::cmp::not_above;
use crate::engine::geometry::camera::camera_from_bundler;
use crate::engine::geometry::{Camera, CameraJson, Sim3};
use crate::engine::mesh::{DepthKind, DepthMapOptions, Mesh, RayCaster, RayCasterOptions, render_depth};
use crate::io::calibrated::CalibratedPhoto;
use crate::io::error::{IoError, Result};
use crate::io::location::{
    GeoReference, LocationFile, PhotoEntry, StagedDir, read_location_file, write_location_file,
};
use crate::io::text::{lines, read_text};
use crate::io::{bundler, colmap, open3d};

/// Where the location keeps its photos.
pub const IMAGES_DIR: &str = "images";
/// The mesh file an import writes.
pub const MESH_FILE: &str = "mesh.ply";

/// The calibration formats `gail import` reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImportFormat {
    Colmap,
    Bundler,
    Open3d,
}

impl ImportFormat {
    pub fn name(self) -> &'static str {
        match self {
            Self::Colmap => "colmap",
            Self::Bundler => "bundler",
            Self::Open3d => "open3d",
        }
    }
}

impl std::str::FromStr for ImportFormat {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "colmap" => Ok(Self::Colmap),
            "bundler" => Ok(Self::Bundler),
            "open3d" | "redwood" => Ok(Self::Open3d),
            _ => Err(format!("unknown format {s:?} (colmap, bundler or open3d)")),
        }
    }
}

/// The calibration files and the photos they describe.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportSource {
    pub format: ImportFormat,
    /// COLMAP model folder (or its `cameras.txt` / `cameras.bin`), Bundler
    /// `bundle.out`, or Open3D `.log`.
    pub cameras: PathBuf,
    /// The folder the calibration's image names are relative to.
    pub images: PathBuf,
    /// Bundler `list.txt` (default: `list.txt` beside `bundle.out`).
    pub list: Option<PathBuf>,
    /// Open3D `PinholeCameraIntrinsic` JSON (required for open3d).
    pub intrinsic: Option<PathBuf>,
}

/// A camera paired with its photo file.
#[derive(Clone, Debug, PartialEq)]
pub struct SourcePhoto {
    /// Path relative to the image folder (forward slashes); the location keeps
    /// the photo at `images/<name>`.
    pub name: String,
    pub path: PathBuf,
    /// In the source's frame, with intrinsics for the photo as it is on disk.
    pub camera: Camera,
    /// The photo's size over the calibration's, when they differ by a whole factor.
    pub resized_by: Option<f64>,
}

/// What was read from a source.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceReport {
    pub photos: Vec<SourcePhoto>,
    /// Cameras the source lists but did not calibrate (Bundler's all-zero cameras).
    pub uncalibrated: Vec<String>,
    /// Number of 3D points the source holds, when it has any.
    pub points: Option<usize>,
}

/// Read a calibration and pair every camera with its photo. Checks that each
/// photo exists and has the camera's size (or a whole multiple or fraction
/// of it: the intrinsics are then scaled to the photo); every problem found
/// is reported at once.
pub fn read_source(src: &ImportSource) -> Result<SourceReport> {
    let mut uncalibrated = Vec::new();
    let mut points = None;
    let mut problems = Vec::new();
    let mut photos = Vec::new();
    match src.format {
        ImportFormat::Colmap => {
            let model = colmap::read_colmap(&src.cameras)?;
            points = model.points3d.as_ref().map(|p| p.len());
            for p in model.calibrated_photos() {
                match photo_of(&src.images, &p.name, &model.images_path)
                    .and_then(|(name, path)| fit_photo(name, path, p.camera, "camera"))
                {
                    Ok(sp) => photos.push(sp),
                    Err(e) => problems.push(e),
                }
            }
        }
        ImportFormat::Bundler => {
            let list = match &src.list {
                Some(l) => l.clone(),
                None => src.cameras.parent().unwrap_or(Path::new(".")).join("list.txt"),
            };
            let model = bundler::read_bundler(&src.cameras, &list)?;
            points = Some(model.num_points);
            for e in &model.entries {
                let Some(b) = &e.camera else {
                    uncalibrated.push(e.name.clone());
                    continue;
                };
                let found = bundler_photo(&src.images, &e.name).ok_or_else(|| {
                    IoError::malformed(
                        &list,
                        format!("line {}", e.list_line),
                        format!(
                            "photo {:?} not found in {} (tried the path and its file name)",
                            e.name,
                            src.images.display()
                        ),
                    )
                });
                // Bundler keeps no image size: the photo's is the camera's.
                match found.and_then(|(name, path)| {
                    let (w, h) = dimensions(&path)?;
                    Ok(SourcePhoto {
                        name,
                        path,
                        camera: camera_from_bundler(b, w, h),
                        resized_by: None,
                    })
                }) {
                    Ok(sp) => photos.push(sp),
                    Err(e) => problems.push(e),
                }
            }
        }
        ImportFormat::Open3d => {
            let intrinsic = src.intrinsic.as_ref().ok_or_else(|| {
                IoError::invalid(
                    &src.cameras,
                    "an Open3D trajectory needs its intrinsic JSON (--intrinsic FILE)",
                )
            })?;
            let k = open3d::read_open3d_intrinsic(intrinsic)?;
            let frames = open3d::read_open3d_log(&src.cameras)?;
            let files = sorted_images(&src.images)?;
            if files.len() != frames.len() {
                return Err(IoError::invalid(
                    &src.cameras,
                    format!(
                        "holds {} frames but {} holds {} images; Open3D frames pair with images by sorted file name, so the counts must agree",
                        frames.len(),
                        src.images.display(),
                        files.len()
                    ),
                ));
            }
            for (f, name) in frames.iter().zip(files) {
                let path = src.images.join(&name);
                match fit_photo(name, path, Camera::new(k, f.cam_from_world), "intrinsic") {
                    Ok(sp) => photos.push(sp),
                    Err(e) => problems.push(e),
                }
            }
        }
    }
    if let Some(e) = IoError::from_many(problems) {
        return Err(e);
    }
    let mut seen: HashMap<&str, ()> = HashMap::new();
    for p in &photos {
        if seen.insert(&p.name, ()).is_some() {
            return Err(IoError::invalid(
                &src.cameras,
                format!("photo {:?} is calibrated twice", p.name),
            ));
        }
    }
    if photos.is_empty() {
        return Err(IoError::invalid(&src.cameras, "holds no calibrated camera"));
    }
    Ok(SourceReport {
        photos,
        uncalibrated,
        points,
    })
}

/// A plain relative name (forward slashes, no `..`), and its file in `images`.
fn photo_of(images: &Path, name: &str, listed_in: &Path) -> Result<(String, PathBuf)> {
    let clean = plain_relative(name).ok_or_else(|| {
        IoError::invalid(
            listed_in,
            format!("image name {name:?} is not a plain relative path"),
        )
    })?;
    let path = images.join(&clean);
    Ok((clean, path))
}

fn plain_relative(name: &str) -> Option<String> {
    let normalised = name.replace('\\', "/");
    let parts: Vec<&str> = normalised
        .split('/')
        .filter(|s| !s.is_empty() && *s != ".")
        .collect();
    if parts.is_empty() || normalised.starts_with('/') || parts.iter().any(|p| *p == ".." || p.contains(':'))
    {
        return None;
    }
    Some(parts.join("/"))
}

/// Bundler's list paths are often relative to the bundle's folder
/// (`images/0001.jpg`) or absolute: try the path under `images`, then its file name.
fn bundler_photo(images: &Path, name: &str) -> Option<(String, PathBuf)> {
    if let Some(clean) = plain_relative(name) {
        let p = images.join(&clean);
        if p.is_file() {
            return Some((clean, p));
        }
    }
    let file = Path::new(&name.replace('\\', "/"))
        .file_name()?
        .to_string_lossy()
        .into_owned();
    let p = images.join(&file);
    p.is_file().then_some((file, p))
}

fn is_image_file(p: &Path) -> bool {
    p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        matches!(
            e.to_ascii_lowercase().as_str(),
            "jpg" | "jpeg" | "png" | "tif" | "tiff" | "bmp"
        )
    })
}

/// Image files directly in `dir`, sorted by file name.
fn sorted_images(dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| IoError::file(dir, e))? {
        let entry = entry.map_err(|e| IoError::file(dir, e))?;
        let path = entry.path();
        if path.is_file() && is_image_file(&path) {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    Ok(names)
}

/// A photo's size from its header (the pixels are not decoded).
pub fn dimensions(path: &Path) -> Result<(u32, u32)> {
    if !path.is_file() {
        return Err(IoError::invalid(path, "photo not found"));
    }
    image::image_dimensions(path).map_err(|e| match e {
        image::ImageError::IoError(io) => IoError::file(path, io),
        other => IoError::invalid(path, format!("cannot read the image size: {other}")),
    })
}

/// The whole factor relating a photo's size to its camera's: `Some(1)` when
/// equal, `Some(n)` for a photo n times larger, `Some(1/n)` for n times smaller
/// (either size rounded down or up), `None` otherwise.
pub fn resize_factor(camera: (u32, u32), photo: (u32, u32)) -> Option<f64> {
    let (cw, ch) = (camera.0 as u64, camera.1 as u64);
    let (pw, ph) = (photo.0 as u64, photo.1 as u64);
    if (cw, ch) == (pw, ph) {
        return Some(1.0);
    }
    for n in 2..=64u64 {
        if pw == cw * n && ph == ch * n {
            return Some(n as f64);
        }
        let fits = |c: u64, p: u64| p == c / n || p == c.div_ceil(n);
        if fits(cw, pw) && fits(ch, ph) && pw > 0 && ph > 0 {
            return Some(1.0 / n as f64);
        }
    }
    None
}

fn fit_photo(name: String, path: PathBuf, camera: Camera, what: &str) -> Result<SourcePhoto> {
    let (w, h) = dimensions(&path)?;
    let k = camera.intrinsics;
    let factor = resize_factor((k.width, k.height), (w, h)).ok_or_else(|| {
        IoError::invalid(
            &path,
            format!(
                "photo {name:?} is {w}×{h}, its {what} is {}×{} (not the same size, nor resized by a whole factor)",
                k.width, k.height
            ),
        )
    })?;
    let mut camera = camera;
    let mut resized_by = None;
    if factor != 1.0 {
        let mut scaled = k.scaled(factor);
        scaled.width = w;
        scaled.height = h;
        camera.intrinsics = scaled;
        resized_by = Some(factor);
    }
    Ok(SourcePhoto {
        name,
        path,
        camera,
        resized_by,
    })
}

// ----------------------------------------------------------------------------
// Alignment and geo reference

/// Read a 4×4 similarity `mesh_from_cameras` (`[sR t; 0 0 0 1]`, row-major;
/// numbers separated by spaces or commas, `#` comments; the last row may be
/// left out).
pub fn read_similarity(path: &Path) -> Result<Sim3> {
    let text = read_text(path)?;
    let mut values = Vec::new();
    for l in lines(path, &text) {
        let data = l.text.split('#').next().unwrap_or("");
        for token in data
            .split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']' || c == ';')
            .filter(|t| !t.is_empty())
        {
            values.push(l.parse::<f64>(token, "matrix entry")?);
        }
    }
    match values.len() {
        12 => values.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]),
        16 => {}
        n => {
            return Err(IoError::invalid(
                path,
                format!("holds {n} numbers, expected a 4×4 matrix (16, or 12 without the last row)"),
            ));
        }
    }
    let m = Matrix4::from_row_slice(&values);
    Sim3::from_matrix4(&m).ok_or_else(|| {
        IoError::invalid(
            path,
            "is not a similarity [sR t; 0 0 0 1] (s > 0, R a rotation: no reflection, shear or projective row)",
        )
    })
}

/// Check a geo reference's ranges.
pub fn check_geo_reference(geo: &GeoReference) -> std::result::Result<(), String> {
    if !(geo.latitude >= -90.0 && geo.latitude <= 90.0) {
        return Err(format!("latitude {} is outside [-90, 90]", geo.latitude));
    }
    if !(geo.longitude >= -180.0 && geo.longitude <= 180.0) {
        return Err(format!("longitude {} is outside [-180, 180]", geo.longitude));
    }
    if !geo.height.is_finite() {
        return Err("height is not finite".into());
    }
    let q = geo.enu_from_frame_wxyz;
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if not_above(1e-6, (n - 1.0).abs()) {
        return Err(format!(
            "enu_from_frame_wxyz {q:?} is not a unit quaternion (norm {n})"
        ));
    }
    if !(geo.metres_per_unit > 0.0 && geo.metres_per_unit.is_finite()) {
        return Err(format!(
            "metres_per_unit {} must be positive",
            geo.metres_per_unit
        ));
    }
    Ok(())
}

/// Read a geo reference JSON: `{"latitude": …, "longitude": …, "height": …}`
/// with optional `"enu_from_frame_wxyz": [w, x, y, z]` (identity: the frame's
/// axes are east, north, up; otherwise the rotation of a local tangent frame)
/// and `"metres_per_unit"` (default 1).
pub fn read_geo_reference(path: &Path) -> Result<GeoReference> {
    let text = read_text(path)?;
    let geo: GeoReference = serde_json::from_str(&text).map_err(|e| {
        IoError::malformed(
            path,
            format!("line {} column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    check_geo_reference(&geo).map_err(|m| IoError::invalid(path, m))?;
    Ok(geo)
}

// ----------------------------------------------------------------------------
// Import

/// How to import.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportOptions {
    /// The location's name (default: the output folder's name).
    pub name: Option<String>,
    /// The frame's unit (default "m" for open3d, "sfm" otherwise).
    pub units: Option<String>,
    /// `mesh_from_cameras`, applied to every camera.
    pub transform: Option<Sim3>,
    pub geo: Option<GeoReference>,
    /// Replace an existing non-empty output folder.
    pub overwrite: bool,
    /// Copy photos even where a hard link would do.
    pub copy_photos: bool,
    /// Columns of the depth map the coverage is measured on (rows follow the aspect).
    pub coverage_columns: u32,
    /// Cameras whose view the mesh fills less than this share of are named in a warning.
    pub min_coverage: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            name: None,
            units: None,
            transform: None,
            geo: None,
            overwrite: false,
            copy_photos: false,
            coverage_columns: 64,
            min_coverage: 0.02,
        }
    }
}

/// One imported photo.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedPhoto {
    /// Relative to the location folder (`images/…`).
    pub image: String,
    pub camera: Camera,
    pub resized_by: Option<f64>,
    /// Share of the view the mesh fills.
    pub coverage: f64,
}

/// What an import did.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportReport {
    pub location_dir: PathBuf,
    pub name: String,
    pub format: ImportFormat,
    pub photos: Vec<ImportedPhoto>,
    pub uncalibrated: Vec<String>,
    pub source_points: Option<usize>,
    pub mesh_vertices: usize,
    pub mesh_triangles: usize,
    pub transformed: bool,
    pub geo: bool,
    pub linked: usize,
    pub copied: usize,
    pub warnings: Vec<String>,
}

impl fmt::Display for ImportReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "imported location {:?} into {} ({} photos from {}; mesh {} vertices, {} triangles)",
            self.name,
            self.location_dir.display(),
            self.photos.len(),
            self.format.name(),
            self.mesh_vertices,
            self.mesh_triangles
        )?;
        let covs: Vec<f64> = self.photos.iter().map(|p| p.coverage).collect();
        let (lo, hi) = covs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
                (a.min(c), b.max(c))
            });
        let mut sorted = covs.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
        writeln!(
            f,
            "  mesh coverage of the views: min {:.0} %, median {:.0} %, max {:.0} %",
            100.0 * lo,
            100.0 * median,
            100.0 * hi
        )?;
        let resized = self.photos.iter().filter(|p| p.resized_by.is_some()).count();
        if resized > 0 {
            writeln!(
                f,
                "  {resized} photos resized by a whole factor: intrinsics scaled"
            )?;
        }
        if !self.uncalibrated.is_empty() {
            writeln!(
                f,
                "  {} uncalibrated cameras skipped: {}",
                self.uncalibrated.len(),
                self.uncalibrated.join(", ")
            )?;
        }
        if let Some(n) = self.source_points.filter(|&n| n > 0) {
            writeln!(
                f,
                "  the source's {n} 3D points were not imported (the mesh is the model)"
            )?;
        }
        writeln!(
            f,
            "  photos: {} hard-linked, {} copied; alignment: {}; geo reference: {}",
            self.linked,
            self.copied,
            if self.transformed {
                "similarity applied"
            } else {
                "none"
            },
            if self.geo { "stored" } else { "none" }
        )?;
        if !self.warnings.is_empty() {
            writeln!(f, "  {} warnings (see `warnings`)", self.warnings.len())?;
        }
        Ok(())
    }
}

/// Share of a camera's view (in `[0, 1]`) the mesh fills, measured on a
/// `columns`-wide depth map (rows follow the image's aspect ratio).
pub fn view_coverage(caster: &RayCaster, camera: &Camera, columns: u32) -> f64 {
    let k = &camera.intrinsics;
    let width = columns.max(1);
    let height = ((width as f64 * k.height as f64 / k.width.max(1) as f64).round() as u32).max(1);
    let options = DepthMapOptions {
        parallel: true,
        ..DepthMapOptions::new(width, height, DepthKind::Range)
    };
    let map = render_depth(caster, camera, &options);
    map.foreground_count() as f64 / (width as f64 * height as f64)
}

/// A whole import: the source, the mesh file, the output folder.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportRequest {
    pub source: ImportSource,
    /// Any mesh [`crate::io::read_mesh`] reads (PLY, OBJ).
    pub mesh: PathBuf,
    pub out: PathBuf,
    pub options: ImportOptions,
}

/// Read the source and the mesh, check, and write the location (see the module doc).
pub fn import(request: &ImportRequest) -> Result<ImportReport> {
    let source = read_source(&request.source)?;
    let mesh = crate::io::mesh::read_mesh(&request.mesh)?;
    import_with_mesh(&request.source, source, &mesh, &request.out, &request.options)
}

/// Check and write a location from a read source and its mesh (see the module doc).
pub fn import_with_mesh(
    src: &ImportSource,
    source: SourceReport,
    mesh: &Mesh,
    out: &Path,
    options: &ImportOptions,
) -> Result<ImportReport> {
    if mesh.num_triangles() == 0 {
        return Err(IoError::invalid(out, "the mesh has no triangles"));
    }
    if let Some(geo) = &options.geo {
        check_geo_reference(geo).map_err(|m| IoError::invalid(out, format!("geo reference: {m}")))?;
    }
    let name = options.name.clone().unwrap_or_else(|| {
        out.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "location".into())
    });
    // Cameras into the mesh's frame.
    let cameras: Vec<Camera> = source
        .photos
        .iter()
        .map(|p| match &options.transform {
            Some(s) => Camera::new(
                p.camera.intrinsics,
                s.transform_cam_from(&p.camera.cam_from_world),
            ),
            None => p.camera,
        })
        .collect();
    // Does every camera see the mesh?
    let caster = RayCaster::new(mesh, &RayCasterOptions::default());
    let coverage: Vec<f64> = cameras
        .iter()
        .map(|c| view_coverage(&caster, c, options.coverage_columns))
        .collect();
    let mut warnings = Vec::new();
    let blind: Vec<String> = source
        .photos
        .iter()
        .zip(&coverage)
        .filter(|(_, c)| **c < options.min_coverage)
        .map(|(p, c)| format!("{} ({:.1} %)", p.name, 100.0 * c))
        .collect();
    if !blind.is_empty() {
        warnings.push(format!(
            "{} of {} cameras barely see the mesh (under {:.0} % of their view): {}{}",
            blind.len(),
            cameras.len(),
            100.0 * options.min_coverage,
            blind.join(", "),
            if blind.len() == cameras.len() {
                " — is a --transform missing, or the wrong mesh?"
            } else {
                ""
            }
        ));
    }

    // Write.
    let staged = StagedDir::new(out, options.overwrite)?;
    let root = staged.path().to_path_buf();
    let mut linked = 0;
    let mut copied = 0;
    let mut meta = LocationFile::new(
        name.clone(),
        options.units.clone().unwrap_or_else(|| {
            if src.format == ImportFormat::Open3d {
                "m"
            } else {
                "sfm"
            }
            .to_string()
        }),
        MESH_FILE,
    );
    if let Some(geo) = &options.geo {
        let enu_from_frame =
            crate::engine::geometry::Rigid3::from_wxyz(geo.enu_from_frame_wxyz, Vector3::zeros());
        meta.up = Some((enu_from_frame.rotation.inverse() * Vector3::z()).into());
        meta.geo = Some(geo.clone());
    }
    let mut photos = Vec::with_capacity(cameras.len());
    for ((p, camera), cov) in source.photos.iter().zip(&cameras).zip(&coverage) {
        let image = format!("{IMAGES_DIR}/{}", p.name);
        let dest = root.join(&image);
        if let Some(parent) = dest.parent() {
            std::fs::create_dir_all(parent).map_err(|e| IoError::file(parent, e))?;
        }
        if !options.copy_photos && std::fs::hard_link(&p.path, &dest).is_ok() {
            linked += 1;
        } else {
            std::fs::copy(&p.path, &dest).map_err(|e| IoError::file(&p.path, e))?;
            copied += 1;
        }
        meta.photos.push(PhotoEntry {
            image: image.clone(),
            camera: CameraJson::from(camera),
        });
        photos.push(ImportedPhoto {
            image,
            camera: *camera,
            resized_by: p.resized_by,
            coverage: *cov,
        });
    }
    crate::io::ply::write_ply_file(mesh, &root.join(MESH_FILE))?;
    write_location_file(&root, &meta)?;
    // Read back what was written: the location must load.
    read_location_file(&root)?;
    let location_dir = staged.commit()?;
    Ok(ImportReport {
        location_dir,
        name,
        format: src.format,
        photos,
        uncalibrated: source.uncalibrated,
        source_points: source.points,
        mesh_vertices: mesh.num_vertices(),
        mesh_triangles: mesh.num_triangles(),
        transformed: options.transform.is_some(),
        geo: options.geo.is_some(),
        linked,
        copied,
        warnings,
    })
}

// ----------------------------------------------------------------------------
// Export

/// A location's photos with names relative to its `images/` folder (or to the
/// location folder itself when some photo lies outside `images/`).
pub fn location_photos(dir: &Path) -> Result<(LocationFile, PathBuf, Vec<CalibratedPhoto>)> {
    let meta = read_location_file(dir)?;
    let prefix = format!("{IMAGES_DIR}/");
    let all_in_images = meta.photos.iter().all(|p| p.image.starts_with(&prefix));
    let base = if all_in_images {
        dir.join(IMAGES_DIR)
    } else {
        dir.to_path_buf()
    };
    let photos = meta
        .photos
        .iter()
        .map(|p| CalibratedPhoto {
            name: if all_in_images {
                p.image[prefix.len()..].to_string()
            } else {
                p.image.clone()
            },
            camera: Camera::from(&p.camera),
        })
        .collect();
    Ok((meta, base, photos))
}

/// What an export wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportReport {
    pub photos: usize,
    /// The folder the exported image names are relative to (pass it as `--images`).
    pub images_dir: PathBuf,
    pub files: Vec<PathBuf>,
}

/// Write a location's cameras as a COLMAP text model into `out`.
pub fn export_colmap(location: &Path, out: &Path) -> Result<ExportReport> {
    let (_, images_dir, photos) = location_photos(location)?;
    colmap::write_colmap_text(out, &photos)?;
    Ok(ExportReport {
        photos: photos.len(),
        images_dir,
        files: ["cameras.txt", "images.txt", "points3D.txt"]
            .iter()
            .map(|f| out.join(f))
            .collect(),
    })
}

/// Write a location's cameras as Bundler `bundle.out` + `list.txt` into `out`.
pub fn export_bundler(location: &Path, out: &Path) -> Result<ExportReport> {
    let (_, images_dir, photos) = location_photos(location)?;
    let (b, l) = (out.join("bundle.out"), out.join("list.txt"));
    bundler::write_bundler(&b, &l, &photos)?;
    Ok(ExportReport {
        photos: photos.len(),
        images_dir,
        files: vec![b, l],
    })
}

#[cfg(test)]
#[path = "import_tests.rs"]
mod tests;
