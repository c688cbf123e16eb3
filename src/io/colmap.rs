//! COLMAP sparse models: `cameras`, `images` and (optionally) `points3D`, in
//! COLMAP's text (`*.txt`) and binary (`*.bin`) encodings; and a text writer.
//!
//! COLMAP's conventions are the project's (`cam_from_world`, quaternion
//! `[w, x, y, z]`, +z forward, pixel (0, 0) at the top-left corner), so the
//! conversion at this border is [`intrinsics_from_colmap`] and
//! [`pose_from_colmap`] and nothing else.
//!
//! Binary layout (little-endian), as COLMAP writes it:
//! - `cameras.bin`: `u64` count; per camera `u32` id, `i32` model id,
//!   `u64` width, `u64` height, `f64` × (the model's parameter count).
//! - `images.bin`: `u64` count; per image `u32` id, `f64` × 4 qvec, `f64` × 3
//!   tvec, `u32` camera id, NUL-terminated name, `u64` number of 2D points,
//!   then per point `f64` x, `f64` y, `u64` point3D id (`u64::MAX` for none).
//! - `points3D.bin`: `u64` count; per point `u64` id, `f64` × 3 xyz, `u8` × 3
//!   rgb, `f64` error, `u64` track length, then per element `u32` image id and
//!   `u32` point2D index.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::Point3;

use crate::engine::cmp::not_above;
use crate::engine::geometry::camera::{
    ColmapModel, intrinsics_from_colmap, intrinsics_to_colmap, pose_from_colmap, pose_to_colmap,
};
use crate::engine::geometry::{Camera, Intrinsics, Rigid3};
use crate::io::calibrated::CalibratedPhoto;
use crate::io::error::{IoError, Result};
use crate::io::text::{BinCursor, Line, lines, parse_token, read_bytes, read_text};

/// The camera model names this reader accepts (for error messages).
const SUPPORTED: &str = "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV";

/// A COLMAP camera (intrinsics shared by one or more images).
#[derive(Clone, Debug, PartialEq)]
pub struct ColmapCamera {
    pub camera_id: u32,
    pub model: ColmapModel,
    pub width: u32,
    pub height: u32,
    pub params: Vec<f64>,
}

impl ColmapCamera {
    /// The intrinsics in the project's conventions (identical to COLMAP's).
    pub fn intrinsics(&self) -> Intrinsics {
        intrinsics_from_colmap(self.model, self.width, self.height, &self.params)
            .expect("parameter count checked when read")
    }
}

/// A registered COLMAP image: its pose and the camera it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct ColmapImage {
    pub image_id: u32,
    pub camera_id: u32,
    /// The image's path relative to the image folder, as COLMAP stores it.
    pub name: String,
    pub cam_from_world: Rigid3,
    /// Number of 2D points listed for the image (their content is not kept).
    pub num_points2d: usize,
}

/// A COLMAP 3D point (its track is counted, not kept).
#[derive(Clone, Debug, PartialEq)]
pub struct ColmapPoint3D {
    pub point3d_id: u64,
    pub xyz: Point3<f64>,
    pub rgb: [u8; 3],
    pub error: f64,
    pub track_len: usize,
}

/// Which encoding a model folder holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColmapEncoding {
    Text,
    Binary,
}

/// A COLMAP model folder, read and cross-checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ColmapReconstruction {
    pub encoding: ColmapEncoding,
    /// The `cameras` and `images` files read (for messages).
    pub cameras_path: PathBuf,
    pub images_path: PathBuf,
    pub cameras: BTreeMap<u32, ColmapCamera>,
    /// In file order.
    pub images: Vec<ColmapImage>,
    /// `None` when the model has no `points3D` file.
    pub points3d: Option<Vec<ColmapPoint3D>>,
}

impl ColmapReconstruction {
    /// Every image as a named calibrated camera, in file order.
    pub fn calibrated_photos(&self) -> Vec<CalibratedPhoto> {
        self.images
            .iter()
            .map(|im| CalibratedPhoto {
                name: im.name.clone(),
                camera: Camera::new(self.cameras[&im.camera_id].intrinsics(), im.cam_from_world),
            })
            .collect()
    }
}

/// Read a COLMAP model from a folder (text preferred when both encodings are
/// there) or from its `cameras.txt` / `cameras.bin` file.
pub fn read_colmap(path: &Path) -> Result<ColmapReconstruction> {
    if !path.exists() {
        return Err(IoError::file(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
        ));
    }
    let dir = if path.is_file() {
        path.parent().unwrap_or(Path::new("."))
    } else {
        path
    };
    let prefer_binary = path.is_file() && path.extension().is_some_and(|e| e == "bin");
    let has = |f: &str| dir.join(f).is_file();
    let text = has("cameras.txt") && has("images.txt");
    let binary = has("cameras.bin") && has("images.bin");
    match (text, binary) {
        (_, true) if prefer_binary || !text => read_colmap_binary(dir),
        (true, _) => read_colmap_text(dir),
        _ => {
            let mut message =
                "no COLMAP model here: expected cameras.txt and images.txt, or cameras.bin and images.bin"
                    .to_string();
            if dir.join("0").is_dir() {
                message.push_str(" (a reconstruction folder? try its sub-folder 0/)");
            }
            Err(IoError::invalid(dir, message))
        }
    }
}

/// Read `cameras.txt`, `images.txt` and, if present, `points3D.txt` from `dir`.
pub fn read_colmap_text(dir: &Path) -> Result<ColmapReconstruction> {
    let cameras_path = dir.join("cameras.txt");
    let images_path = dir.join("images.txt");
    let cameras = read_cameras_text(&cameras_path)?;
    let images = read_images_text_located(&images_path)?;
    let points_path = dir.join("points3D.txt");
    let points3d = if points_path.is_file() {
        Some(read_points3d_text(&points_path)?)
    } else {
        None
    };
    assemble(
        ColmapEncoding::Text,
        cameras_path,
        images_path,
        cameras,
        images,
        points3d,
    )
}

/// Read `cameras.bin`, `images.bin` and, if present, `points3D.bin` from `dir`.
pub fn read_colmap_binary(dir: &Path) -> Result<ColmapReconstruction> {
    let cameras_path = dir.join("cameras.bin");
    let images_path = dir.join("images.bin");
    let cameras = read_cameras_binary(&cameras_path)?;
    let images = read_images_binary_located(&images_path)?;
    let points_path = dir.join("points3D.bin");
    let points3d = if points_path.is_file() {
        Some(read_points3d_binary(&points_path)?)
    } else {
        None
    };
    assemble(
        ColmapEncoding::Binary,
        cameras_path,
        images_path,
        cameras,
        images,
        points3d,
    )
}

fn assemble(
    encoding: ColmapEncoding,
    cameras_path: PathBuf,
    images_path: PathBuf,
    cameras: Vec<ColmapCamera>,
    images: Vec<(ColmapImage, String)>,
    points3d: Option<Vec<ColmapPoint3D>>,
) -> Result<ColmapReconstruction> {
    let cameras: BTreeMap<u32, ColmapCamera> = cameras.into_iter().map(|c| (c.camera_id, c)).collect();
    for (im, at) in &images {
        if !cameras.contains_key(&im.camera_id) {
            return Err(IoError::malformed(
                &images_path,
                at,
                format!(
                    "image {} ({}) uses camera {}, which {} does not define",
                    im.image_id,
                    im.name,
                    im.camera_id,
                    cameras_path.display()
                ),
            ));
        }
    }
    Ok(ColmapReconstruction {
        encoding,
        cameras_path,
        images_path,
        cameras,
        images: images.into_iter().map(|(im, _)| im).collect(),
        points3d,
    })
}

// ----------------------------------------------------------------------------
// Text

/// Data lines of a COLMAP text file (comments and blank lines skipped), and the
/// count its header comment announces (`# Number of cameras: 3`), if any.
fn header_count(line: &Line, key: &str) -> Option<usize> {
    let rest = line.text.trim_start().strip_prefix('#')?.trim_start();
    let rest = rest.strip_prefix(key)?.trim_start().strip_prefix(':')?;
    let number: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    number.parse().ok()
}

fn is_skipped(line: &Line) -> bool {
    let t = line.text.trim();
    t.is_empty() || t.starts_with('#')
}

fn check_announced(path: &Path, announced: Option<(usize, usize)>, found: usize, what: &str) -> Result<()> {
    if let Some((n, line)) = announced
        && n != found
    {
        return Err(IoError::malformed(
            path,
            format!("line {line}"),
            format!("the header announces {n} {what}, the file holds {found}"),
        ));
    }
    Ok(())
}

fn parse_camera_fields(fields: &[&str], err: &dyn Fn(String) -> IoError) -> Result<ColmapCamera> {
    if fields.len() < 4 {
        return Err(err(format!(
            "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS…, found {} fields",
            fields.len()
        )));
    }
    let camera_id: u32 = parse_token(fields[0], "CAMERA_ID").map_err(err)?;
    let model = ColmapModel::from_name(fields[1]).ok_or_else(|| {
        err(format!(
            "unknown camera model {:?} (supported: {SUPPORTED})",
            fields[1]
        ))
    })?;
    let width: u32 = parse_token(fields[2], "WIDTH").map_err(err)?;
    let height: u32 = parse_token(fields[3], "HEIGHT").map_err(err)?;
    let params = fields[4..]
        .iter()
        .map(|t| parse_token::<f64>(t, "camera parameter"))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(err)?;
    build_camera(camera_id, model, width as u64, height as u64, params).map_err(err)
}

fn build_camera(
    camera_id: u32,
    model: ColmapModel,
    width: u64,
    height: u64,
    params: Vec<f64>,
) -> std::result::Result<ColmapCamera, String> {
    if params.len() != model.num_params() {
        return Err(format!(
            "camera {camera_id}: model {} takes {} parameters, found {}",
            model.name(),
            model.num_params(),
            params.len()
        ));
    }
    let (Ok(width), Ok(height)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(format!(
            "camera {camera_id}: size {width}×{height} is out of range"
        ));
    };
    if width == 0 || height == 0 {
        return Err(format!("camera {camera_id}: size {width}×{height} is empty"));
    }
    let k = intrinsics_from_colmap(model, width, height, &params).expect("count checked");
    if !(k.fx > 0.0 && k.fy > 0.0) || params.iter().any(|p| !p.is_finite()) {
        return Err(format!(
            "camera {camera_id}: focal length must be positive and parameters finite"
        ));
    }
    Ok(ColmapCamera {
        camera_id,
        model,
        width,
        height,
        params,
    })
}

/// Read a COLMAP `cameras.txt`.
pub fn read_cameras_text(path: &Path) -> Result<Vec<ColmapCamera>> {
    let text = read_text(path)?;
    let mut cameras = Vec::new();
    let mut seen: HashMap<u32, usize> = HashMap::new();
    let mut announced = None;
    for line in lines(path, &text) {
        if let Some(n) = header_count(&line, "Number of cameras") {
            announced = Some((n, line.number));
        }
        if is_skipped(&line) {
            continue;
        }
        let camera = parse_camera_fields(&line.fields(), &|m| line.error(m))?;
        if let Some(first) = seen.insert(camera.camera_id, line.number) {
            return Err(line.error(format!(
                "camera id {} appears twice (first on line {first})",
                camera.camera_id
            )));
        }
        cameras.push(camera);
    }
    check_announced(path, announced, cameras.len(), "cameras")?;
    Ok(cameras)
}

/// Read a COLMAP `images.txt` (two lines per image: the pose, then the 2D points).
pub fn read_images_text(path: &Path) -> Result<Vec<ColmapImage>> {
    Ok(read_images_text_located(path)?
        .into_iter()
        .map(|(im, _)| im)
        .collect())
}

fn read_images_text_located(path: &Path) -> Result<Vec<(ColmapImage, String)>> {
    let text = read_text(path)?;
    let mut images = Vec::new();
    let mut ids: HashMap<u32, usize> = HashMap::new();
    let mut names: HashMap<String, usize> = HashMap::new();
    let mut announced = None;
    let mut it = lines(path, &text);
    while let Some(line) = it.next() {
        if let Some(n) = header_count(&line, "Number of images") {
            announced = Some((n, line.number));
        }
        if is_skipped(&line) {
            continue;
        }
        let fields = line.fields();
        if fields.len() < 10 {
            return Err(line.error(format!(
                "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found {} fields",
                fields.len()
            )));
        }
        let image_id: u32 = line.parse(fields[0], "IMAGE_ID")?;
        let mut v = [0.0; 7];
        for (i, name) in ["QW", "QX", "QY", "QZ", "TX", "TY", "TZ"].iter().enumerate() {
            v[i] = line.parse(fields[1 + i], name)?;
        }
        let camera_id: u32 = line.parse(fields[8], "CAMERA_ID")?;
        // Names may contain spaces: the rest of the line is the name.
        let name = fields[9..].join(" ");
        let cam_from_world = pose(&v).map_err(|m| line.error(format!("image {image_id}: {m}")))?;
        // The next physical line lists the 2D points (it may be empty or absent at the end).
        let num_points2d = match it.next() {
            None => 0,
            Some(points) => {
                let values: Vec<&str> = points.fields();
                if !values.len().is_multiple_of(3) {
                    let hint = if values.len() >= 10 && values[0].parse::<u32>().is_ok() {
                        " (this looks like an image line: images.txt holds two lines per image, is a POINTS2D line missing?)"
                    } else {
                        ""
                    };
                    return Err(points.error(format!(
                        "image {image_id}: POINTS2D must be triples (X Y POINT3D_ID), found {} values{hint}",
                        values.len()
                    )));
                }
                for chunk in values.chunks(3) {
                    points.parse::<f64>(chunk[0], "POINTS2D X")?;
                    points.parse::<f64>(chunk[1], "POINTS2D Y")?;
                    points.parse::<i64>(chunk[2], "POINTS2D POINT3D_ID")?;
                }
                values.len() / 3
            }
        };
        if let Some(first) = ids.insert(image_id, line.number) {
            return Err(line.error(format!(
                "image id {image_id} appears twice (first on line {first})"
            )));
        }
        if let Some(first) = names.insert(name.clone(), line.number) {
            return Err(line.error(format!("image {name:?} appears twice (first on line {first})")));
        }
        images.push((
            ColmapImage {
                image_id,
                camera_id,
                name,
                cam_from_world,
                num_points2d,
            },
            line.at(),
        ));
    }
    check_announced(path, announced, images.len(), "images")?;
    Ok(images)
}

fn pose(v: &[f64; 7]) -> std::result::Result<Rigid3, String> {
    let q = [v[0], v[1], v[2], v[3]];
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    // COLMAP writes unit quaternions to 12+ digits; far from unit means a corrupt line.
    if not_above(norm, 1e-6) || (norm - 1.0).abs() > 1e-3 {
        return Err(format!("quaternion has norm {norm}, expected 1"));
    }
    Ok(pose_from_colmap(q, [v[4], v[5], v[6]]))
}

/// Read a COLMAP `points3D.txt`.
pub fn read_points3d_text(path: &Path) -> Result<Vec<ColmapPoint3D>> {
    let text = read_text(path)?;
    let mut points = Vec::new();
    let mut seen: HashSet<u64> = HashSet::new();
    let mut announced = None;
    for line in lines(path, &text) {
        if let Some(n) = header_count(&line, "Number of points") {
            announced = Some((n, line.number));
        }
        if is_skipped(&line) {
            continue;
        }
        let f = line.fields();
        if f.len() < 8 || (f.len() - 8) % 2 != 0 {
            return Err(line.error(format!(
                "expected POINT3D_ID X Y Z R G B ERROR followed by (IMAGE_ID POINT2D_IDX) pairs, found {} fields",
                f.len()
            )));
        }
        let point3d_id: u64 = line.parse(f[0], "POINT3D_ID")?;
        let xyz = Point3::new(
            line.parse(f[1], "X")?,
            line.parse(f[2], "Y")?,
            line.parse(f[3], "Z")?,
        );
        let rgb = [
            line.parse(f[4], "R")?,
            line.parse(f[5], "G")?,
            line.parse(f[6], "B")?,
        ];
        let error: f64 = line.parse(f[7], "ERROR")?;
        for pair in f[8..].chunks(2) {
            line.parse::<u32>(pair[0], "track IMAGE_ID")?;
            line.parse::<u32>(pair[1], "track POINT2D_IDX")?;
        }
        if !seen.insert(point3d_id) {
            return Err(line.error(format!("point id {point3d_id} appears twice")));
        }
        points.push(ColmapPoint3D {
            point3d_id,
            xyz,
            rgb,
            error,
            track_len: (f.len() - 8) / 2,
        });
    }
    check_announced(path, announced, points.len(), "points")?;
    Ok(points)
}

// ----------------------------------------------------------------------------
// Binary

fn expect_end(c: &BinCursor, what: &str) -> Result<()> {
    if c.remaining() != 0 {
        return Err(c.error(
            &format!("after the last {what}"),
            format!("{} unexpected trailing bytes", c.remaining()),
        ));
    }
    Ok(())
}

/// Read a COLMAP `cameras.bin`.
pub fn read_cameras_binary(path: &Path) -> Result<Vec<ColmapCamera>> {
    let data = read_bytes(path)?;
    let mut c = BinCursor::new(path, &data);
    // Smallest record: id, model, width, height, 3 params.
    let n = c.count(4 + 4 + 8 + 8 + 3 * 8, "header", "number of cameras")?;
    let mut cameras = Vec::with_capacity(n);
    let mut seen = HashSet::new();
    for i in 0..n {
        let record = format!("camera record {i}");
        let camera_id = c.u32(&record, "CAMERA_ID")?;
        let record = format!("camera record {i} (id {camera_id})");
        let start = c.position();
        let model_id = c.i32(&record, "model id")?;
        let model = ColmapModel::from_id(model_id).ok_or_else(|| {
            c.error(
                &record,
                format!("unknown camera model id {model_id} (supported: {SUPPORTED}, ids 0–4)"),
            )
        })?;
        let width = c.u64(&record, "width")?;
        let height = c.u64(&record, "height")?;
        let mut params = Vec::with_capacity(model.num_params());
        for _ in 0..model.num_params() {
            params.push(c.f64(&record, "camera parameter")?);
        }
        let camera = build_camera(camera_id, model, width, height, params)
            .map_err(|m| IoError::malformed(path, format!("{record} (byte {start})"), m))?;
        if !seen.insert(camera_id) {
            return Err(c.error(&record, format!("camera id {camera_id} appears twice")));
        }
        cameras.push(camera);
    }
    expect_end(&c, "camera")?;
    Ok(cameras)
}

/// Read a COLMAP `images.bin`.
pub fn read_images_binary(path: &Path) -> Result<Vec<ColmapImage>> {
    Ok(read_images_binary_located(path)?
        .into_iter()
        .map(|(im, _)| im)
        .collect())
}

fn read_images_binary_located(path: &Path) -> Result<Vec<(ColmapImage, String)>> {
    let data = read_bytes(path)?;
    let mut c = BinCursor::new(path, &data);
    // Smallest record: id, 7 doubles, camera id, an empty name, a zero count.
    let n = c.count(4 + 56 + 4 + 1 + 8, "header", "number of images")?;
    let mut images = Vec::with_capacity(n);
    let mut ids = HashSet::new();
    let mut names = HashSet::new();
    for i in 0..n {
        let record = format!("image record {i}");
        let start = c.position();
        let image_id = c.u32(&record, "IMAGE_ID")?;
        let record = format!("image record {i} (id {image_id})");
        let mut v = [0.0; 7];
        for (j, name) in ["QW", "QX", "QY", "QZ", "TX", "TY", "TZ"].iter().enumerate() {
            v[j] = c.f64(&record, name)?;
        }
        let camera_id = c.u32(&record, "CAMERA_ID")?;
        let name = c.c_string(&record, "NAME")?;
        let num_points2d = c.count(24, &record, "number of 2D points")?;
        c.take(num_points2d * 24, &record, "2D points")?;
        let at = format!("{record} (byte {start})");
        let cam_from_world = pose(&v).map_err(|m| IoError::malformed(path, &at, m))?;
        if !ids.insert(image_id) {
            return Err(IoError::malformed(
                path,
                &at,
                format!("image id {image_id} appears twice"),
            ));
        }
        if !names.insert(name.clone()) {
            return Err(IoError::malformed(
                path,
                &at,
                format!("image {name:?} appears twice"),
            ));
        }
        images.push((
            ColmapImage {
                image_id,
                camera_id,
                name,
                cam_from_world,
                num_points2d,
            },
            at,
        ));
    }
    expect_end(&c, "image")?;
    Ok(images)
}

/// Read a COLMAP `points3D.bin`.
pub fn read_points3d_binary(path: &Path) -> Result<Vec<ColmapPoint3D>> {
    let data = read_bytes(path)?;
    let mut c = BinCursor::new(path, &data);
    let n = c.count(8 + 24 + 3 + 8 + 8, "header", "number of points")?;
    let mut points = Vec::with_capacity(n);
    let mut seen = HashSet::new();
    for i in 0..n {
        let record = format!("point record {i}");
        let point3d_id = c.u64(&record, "POINT3D_ID")?;
        let record = format!("point record {i} (id {point3d_id})");
        let xyz = Point3::new(c.f64(&record, "X")?, c.f64(&record, "Y")?, c.f64(&record, "Z")?);
        let rgb = [c.u8(&record, "R")?, c.u8(&record, "G")?, c.u8(&record, "B")?];
        let error = c.f64(&record, "ERROR")?;
        let track_len = c.count(8, &record, "track length")?;
        c.take(track_len * 8, &record, "track")?;
        if !seen.insert(point3d_id) {
            return Err(c.error(&record, format!("point id {point3d_id} appears twice")));
        }
        points.push(ColmapPoint3D {
            point3d_id,
            xyz,
            rgb,
            error,
            track_len,
        });
    }
    expect_end(&c, "point")?;
    Ok(points)
}

// ----------------------------------------------------------------------------
// Writers

/// Write `cameras.txt`, `images.txt` and an empty `points3D.txt` into `dir`
/// (created if needed): one COLMAP camera per photo (ids 1, 2, …, in order),
/// each in the smallest model that holds its intrinsics exactly; numbers are
/// written in full (shortest round-trip) precision.
pub fn write_colmap_text(dir: &Path, photos: &[CalibratedPhoto]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::file(dir, e))?;
    for p in photos {
        if p.name.is_empty() || p.name.contains(['\n', '\r']) || p.name.trim() != p.name {
            return Err(IoError::invalid(
                dir,
                format!("image name {:?} cannot be written to images.txt", p.name),
            ));
        }
    }
    let mut cameras = String::from(
        "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n",
    );
    let _ = writeln!(cameras, "# Number of cameras: {}", photos.len());
    let mut images = String::from(
        "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n",
    );
    let _ = writeln!(
        images,
        "# Number of images: {}, mean observations per image: 0",
        photos.len()
    );
    for (i, p) in photos.iter().enumerate() {
        let id = i + 1;
        let (model, params) = intrinsics_to_colmap(&p.camera.intrinsics);
        let k = &p.camera.intrinsics;
        let _ = write!(cameras, "{id} {} {} {}", model.name(), k.width, k.height);
        for v in params {
            let _ = write!(cameras, " {v:?}");
        }
        cameras.push('\n');
        let (q, t) = pose_to_colmap(&p.camera.cam_from_world);
        let _ = writeln!(
            images,
            "{id} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {id} {}\n",
            q[0], q[1], q[2], q[3], t[0], t[1], t[2], p.name
        );
    }
    let points = "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n# Number of points: 0, mean track length: 0\n";
    for (file, content) in [
        ("cameras.txt", cameras.as_str()),
        ("images.txt", images.as_str()),
        ("points3D.txt", points),
    ] {
        let path = dir.join(file);
        std::fs::write(&path, content).map_err(|e| IoError::file(&path, e))?;
    }
    Ok(())
}

/// Write `cameras.bin`, `images.bin` and an empty `points3D.bin` into `dir`
/// (created if needed), numbered as [`write_colmap_text`] numbers them.
pub fn write_colmap_binary(dir: &Path, photos: &[CalibratedPhoto]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::file(dir, e))?;
    let mut cams = Vec::new();
    let mut ims = Vec::new();
    cams.extend_from_slice(&(photos.len() as u64).to_le_bytes());
    ims.extend_from_slice(&(photos.len() as u64).to_le_bytes());
    for (i, p) in photos.iter().enumerate() {
        if p.name.is_empty() || p.name.contains('\0') {
            return Err(IoError::invalid(
                dir,
                format!("image name {:?} cannot be written to images.bin", p.name),
            ));
        }
        let id = u32::try_from(i + 1).map_err(|_| IoError::invalid(dir, "too many images"))?;
        let k = &p.camera.intrinsics;
        let (model, params) = intrinsics_to_colmap(k);
        cams.extend_from_slice(&id.to_le_bytes());
        cams.extend_from_slice(&model.id().to_le_bytes());
        cams.extend_from_slice(&(k.width as u64).to_le_bytes());
        cams.extend_from_slice(&(k.height as u64).to_le_bytes());
        for v in params {
            cams.extend_from_slice(&v.to_le_bytes());
        }
        let (q, t) = pose_to_colmap(&p.camera.cam_from_world);
        ims.extend_from_slice(&id.to_le_bytes());
        for v in q.iter().chain(t.iter()) {
            ims.extend_from_slice(&v.to_le_bytes());
        }
        ims.extend_from_slice(&id.to_le_bytes());
        ims.extend_from_slice(p.name.as_bytes());
        ims.push(0);
        ims.extend_from_slice(&0u64.to_le_bytes());
    }
    for (file, content) in [
        ("cameras.bin", cams),
        ("images.bin", ims),
        ("points3D.bin", 0u64.to_le_bytes().to_vec()),
    ] {
        let path = dir.join(file);
        std::fs::write(&path, content).map_err(|e| IoError::file(&path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Distortion;
    use nalgebra::{UnitQuaternion, Vector3};

    fn photos() -> Vec<CalibratedPhoto> {
        let mut out = Vec::new();
        let models = [
            Intrinsics::centred(640, 480, 500.0),
            Intrinsics {
                fy: 510.25,
                cx: 321.5,
                ..Intrinsics::centred(640, 480, 500.0)
            },
            Intrinsics {
                distortion: Distortion {
                    k1: -0.05,
                    ..Default::default()
                },
                ..Intrinsics::centred(800, 600, 700.0)
            },
            Intrinsics {
                distortion: Distortion {
                    k1: -0.05,
                    k2: 0.01,
                    ..Default::default()
                },
                ..Intrinsics::centred(800, 600, 700.0)
            },
            Intrinsics {
                fy: 705.0,
                distortion: Distortion {
                    k1: -0.05,
                    k2: 0.01,
                    p1: 0.001,
                    p2: -0.002,
                },
                ..Intrinsics::centred(1024, 768, 900.0)
            },
        ];
        for (i, k) in models.into_iter().enumerate() {
            let r = UnitQuaternion::from_scaled_axis(Vector3::new(0.1 * i as f64, -0.7, 0.3 + i as f64));
            let t = Vector3::new(1.0 / 3.0, -2.0 * i as f64, 7.123456789);
            out.push(CalibratedPhoto {
                name: format!("dir/img {i}.jpg"),
                camera: Camera::new(k, Rigid3::new(r, t)),
            });
        }
        out
    }

    /// Write the same photos as a binary model, as COLMAP would.
    pub(crate) fn write_binary(dir: &Path, photos: &[CalibratedPhoto], points: usize) {
        let mut cams = Vec::new();
        cams.extend_from_slice(&(photos.len() as u64).to_le_bytes());
        let mut ims = Vec::new();
        ims.extend_from_slice(&(photos.len() as u64).to_le_bytes());
        for (i, p) in photos.iter().enumerate() {
            let id = (i + 1) as u32;
            let (model, params) = intrinsics_to_colmap(&p.camera.intrinsics);
            cams.extend_from_slice(&id.to_le_bytes());
            cams.extend_from_slice(&model.id().to_le_bytes());
            cams.extend_from_slice(&(p.camera.intrinsics.width as u64).to_le_bytes());
            cams.extend_from_slice(&(p.camera.intrinsics.height as u64).to_le_bytes());
            for v in params {
                cams.extend_from_slice(&v.to_le_bytes());
            }
            let (q, t) = pose_to_colmap(&p.camera.cam_from_world);
            ims.extend_from_slice(&id.to_le_bytes());
            for v in q.iter().chain(t.iter()) {
                ims.extend_from_slice(&v.to_le_bytes());
            }
            ims.extend_from_slice(&id.to_le_bytes());
            ims.extend_from_slice(p.name.as_bytes());
            ims.push(0);
            ims.extend_from_slice(&2u64.to_le_bytes());
            for (x, y, pid) in [(1.5f64, 2.5f64, u64::MAX), (3.0, 4.0, 7u64)] {
                ims.extend_from_slice(&x.to_le_bytes());
                ims.extend_from_slice(&y.to_le_bytes());
                ims.extend_from_slice(&pid.to_le_bytes());
            }
        }
        let mut pts = Vec::new();
        pts.extend_from_slice(&(points as u64).to_le_bytes());
        for i in 0..points {
            pts.extend_from_slice(&(i as u64 + 1).to_le_bytes());
            for v in [1.0f64, 2.0, 3.0] {
                pts.extend_from_slice(&v.to_le_bytes());
            }
            pts.extend_from_slice(&[10, 20, 30]);
            pts.extend_from_slice(&0.5f64.to_le_bytes());
            pts.extend_from_slice(&1u64.to_le_bytes());
            pts.extend_from_slice(&1u32.to_le_bytes());
            pts.extend_from_slice(&1u32.to_le_bytes());
        }
        std::fs::write(dir.join("cameras.bin"), cams).unwrap();
        std::fs::write(dir.join("images.bin"), ims).unwrap();
        std::fs::write(dir.join("points3D.bin"), pts).unwrap();
    }

    fn assert_same(a: &[CalibratedPhoto], b: &[CalibratedPhoto]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.name, y.name);
            assert_eq!(x.camera.intrinsics, y.camera.intrinsics);
            assert!(
                (x.camera.cam_from_world.rotation_matrix() - y.camera.cam_from_world.rotation_matrix())
                    .norm()
                    < 1e-12
            );
            assert!(
                (x.camera.cam_from_world.translation - y.camera.cam_from_world.translation).norm() < 1e-12
            );
        }
    }

    #[test]
    fn text_round_trip_every_model() {
        let dir = tempfile::tempdir().unwrap();
        let ps = photos();
        write_colmap_text(dir.path(), &ps).unwrap();
        let model = read_colmap(dir.path()).unwrap();
        assert_eq!(model.encoding, ColmapEncoding::Text);
        let models: Vec<_> = model.cameras.values().map(|c| c.model).collect();
        assert_eq!(
            models,
            [
                ColmapModel::SimplePinhole,
                ColmapModel::Pinhole,
                ColmapModel::SimpleRadial,
                ColmapModel::Radial,
                ColmapModel::OpenCv
            ]
        );
        assert_eq!(model.points3d.as_deref(), Some(&[][..]));
        assert_same(&model.calibrated_photos(), &ps);
    }

    #[test]
    fn binary_matches_text() {
        let dir = tempfile::tempdir().unwrap();
        let ps = photos();
        write_binary(dir.path(), &ps, 3);
        let model = read_colmap(dir.path()).unwrap();
        assert_eq!(model.encoding, ColmapEncoding::Binary);
        assert_eq!(model.images[0].num_points2d, 2);
        let pts = model.points3d.as_ref().unwrap();
        assert_eq!(pts.len(), 3);
        assert_eq!(pts[2].rgb, [10, 20, 30]);
        assert_eq!(pts[2].track_len, 1);
        assert_same(&model.calibrated_photos(), &ps);
        // The writer's output reads back the same.
        let other = tempfile::tempdir().unwrap();
        write_colmap_binary(other.path(), &ps).unwrap();
        let back = read_colmap(other.path()).unwrap();
        assert_eq!(back.encoding, ColmapEncoding::Binary);
        assert_eq!(back.points3d.as_deref(), Some(&[][..]));
        assert_same(&back.calibrated_photos(), &ps);
        // Pointing at the file selects its encoding.
        write_colmap_text(dir.path(), &ps).unwrap();
        assert_eq!(read_colmap(dir.path()).unwrap().encoding, ColmapEncoding::Text);
        assert_eq!(
            read_colmap(&dir.path().join("cameras.bin")).unwrap().encoding,
            ColmapEncoding::Binary
        );
    }

    #[test]
    fn points3d_text_and_comments() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("points3D.txt");
        std::fs::write(
            &path,
            "# Number of points: 2, mean track length: 1\n1 0.5 1 2 255 0 0 0.25 3 4\n\n2 0 0 0 1 2 3 0.1\n",
        )
        .unwrap();
        let pts = read_points3d_text(&path).unwrap();
        assert_eq!(pts.len(), 2);
        assert_eq!(pts[0].track_len, 1);
        assert_eq!(pts[1].rgb, [1, 2, 3]);
    }

    fn text_model(cameras: &str, images: &str) -> (tempfile::TempDir, String) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("cameras.txt"), cameras).unwrap();
        std::fs::write(dir.path().join("images.txt"), images).unwrap();
        let err = read_colmap(dir.path()).unwrap_err().to_string();
        (dir, err)
    }

    const CAM: &str = "# c\n1 PINHOLE 640 480 500 500 320 240\n";
    const IMG: &str = "1 1 0 0 0 0 0 0 1 a.jpg\n\n";

    #[test]
    fn text_errors_name_file_and_line() {
        let cases: &[(&str, &str, &str, &str)] = &[
            (
                "1 FISHEYE 640 480 1 2 3\n",
                IMG,
                "cameras.txt: line 1",
                "unknown camera model \"FISHEYE\"",
            ),
            (
                "# c\n1 PINHOLE 640 480 500 500 320\n",
                IMG,
                "cameras.txt: line 2",
                "takes 4 parameters, found 3",
            ),
            (
                "1 PINHOLE 640 abc 500 500 320 240\n",
                IMG,
                "cameras.txt: line 1",
                "HEIGHT: \"abc\"",
            ),
            (
                "1 PINHOLE 640 480 500 nan 320 240\n",
                IMG,
                "cameras.txt: line 1",
                "not a finite number",
            ),
            (
                "1 PINHOLE 640 480 -5 500 320 240\n",
                IMG,
                "cameras.txt: line 1",
                "focal length",
            ),
            ("1 PINHOLE 640\n", IMG, "cameras.txt: line 1", "found 3 fields"),
            (
                "1 PINHOLE 640 480 500 500 320 240\n1 PINHOLE 640 480 500 500 320 240\n",
                IMG,
                "cameras.txt: line 2",
                "camera id 1 appears twice",
            ),
            (
                "# Number of cameras: 2\n1 PINHOLE 640 480 500 500 320 240\n",
                IMG,
                "cameras.txt: line 1",
                "announces 2 cameras",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1 a.jpg\n\n1 1 0 0 0 0 0 0 1 b.jpg\n\n",
                "images.txt: line 3",
                "image id 1 appears twice",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1 a.jpg\n\n2 1 0 0 0 0 0 0 1 a.jpg\n\n",
                "images.txt: line 3",
                "\"a.jpg\" appears twice",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 7 a.jpg\n\n",
                "images.txt: line 1",
                "uses camera 7, which",
            ),
            (
                CAM,
                "1 1 0 0 0 x 0 0 1 a.jpg\n\n",
                "images.txt: line 1",
                "TX: \"x\"",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1\n\n",
                "images.txt: line 1",
                "found 9 fields",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1 a.jpg\n1.0 2.0\n",
                "images.txt: line 2",
                "must be triples",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1 a.jpg\n1.0 2.0 q\n",
                "images.txt: line 2",
                "POINT3D_ID",
            ),
            (
                CAM,
                "1 1 0 0 0 0 0 0 1 a.jpg\n2 1 0 0 0 0 0 0 1 b.jpg\n",
                "images.txt: line 2",
                "POINTS2D line missing",
            ),
            (
                CAM,
                "1 0 0 0 0 0 0 0 1 a.jpg\n\n",
                "images.txt: line 1",
                "quaternion has norm 0",
            ),
            (
                CAM,
                "# Number of images: 3, mean observations per image: 0\n1 1 0 0 0 0 0 0 1 a.jpg\n\n",
                "images.txt: line 1",
                "announces 3 images",
            ),
        ];
        for (cameras, images, at, message) in cases {
            let (_dir, err) = text_model(cameras, images);
            assert!(
                err.contains(at) && err.contains(message),
                "{err:?} should contain {at:?} and {message:?}"
            );
        }
        // A name with spaces survives.
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("cameras.txt"), CAM).unwrap();
        std::fs::write(dir.path().join("images.txt"), "1 1 0 0 0 0 0 0 1 my photo.jpg\n").unwrap();
        assert_eq!(read_colmap(dir.path()).unwrap().images[0].name, "my photo.jpg");
    }

    #[test]
    fn missing_model_is_explained() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("0")).unwrap();
        let err = read_colmap(dir.path()).unwrap_err().to_string();
        assert!(err.contains("no COLMAP model") && err.contains("0/"), "{err}");
    }

    #[test]
    fn binary_errors_name_file_and_record() {
        let dir = tempfile::tempdir().unwrap();
        let ps = photos();
        write_binary(dir.path(), &ps, 2);
        let cams = std::fs::read(dir.path().join("cameras.bin")).unwrap();
        let ims = std::fs::read(dir.path().join("images.bin")).unwrap();
        let pts = std::fs::read(dir.path().join("points3D.bin")).unwrap();
        let err_with = |file: &str, bytes: &[u8]| {
            std::fs::write(dir.path().join(file), bytes).unwrap();
            let e = read_colmap_binary(dir.path()).unwrap_err().to_string();
            std::fs::write(dir.path().join("cameras.bin"), &cams).unwrap();
            std::fs::write(dir.path().join("images.bin"), &ims).unwrap();
            std::fs::write(dir.path().join("points3D.bin"), &pts).unwrap();
            e
        };
        // Every truncation of every file is an error, never a panic.
        for (file, bytes) in [
            ("cameras.bin", &cams),
            ("images.bin", &ims),
            ("points3D.bin", &pts),
        ] {
            for len in 0..bytes.len() {
                let e = err_with(file, &bytes[..len]);
                assert!(e.contains(file), "{e}");
            }
        }
        let e = err_with("cameras.bin", &cams[..cams.len() - 3]);
        assert!(
            e.contains("camera record 4 (id 5)") && e.contains("truncated"),
            "{e}"
        );
        let e = err_with("images.bin", &ims[..ims.len() - 30]);
        assert!(
            e.contains("image record 4 (id 5)") && e.contains("truncated"),
            "{e}"
        );
        // An unknown model id.
        let mut bad = cams.clone();
        bad[12..16].copy_from_slice(&9i32.to_le_bytes());
        let e = err_with("cameras.bin", &bad);
        assert!(
            e.contains("camera record 0 (id 1)") && e.contains("unknown camera model id 9"),
            "{e}"
        );
        // A huge count.
        let mut bad = ims.clone();
        bad[..8].copy_from_slice(&u64::MAX.to_le_bytes());
        let e = err_with("images.bin", &bad);
        assert!(e.contains("header") && e.contains("truncated or corrupt"), "{e}");
        // Trailing bytes.
        let mut bad = cams.clone();
        bad.push(0);
        assert!(err_with("cameras.bin", &bad).contains("trailing"));
        // An image id twice: make the second record's id equal the first.
        let first_len = 4 + 56 + 4 + ps[0].name.len() + 1 + 8 + 2 * 24;
        let mut bad = ims.clone();
        bad[8 + first_len..8 + first_len + 4].copy_from_slice(&1u32.to_le_bytes());
        let e = err_with("images.bin", &bad);
        assert!(
            e.contains("image record 1 (id 1)") && e.contains("appears twice"),
            "{e}"
        );
        // A camera id referenced but missing.
        let mut bad = ims.clone();
        bad[8 + 4 + 56..8 + 4 + 56 + 4].copy_from_slice(&42u32.to_le_bytes());
        let e = err_with("images.bin", &bad);
        assert!(
            e.contains("image record 0 (id 1)") && e.contains("uses camera 42"),
            "{e}"
        );
    }
}
