//! What the web page's 3D view and locations page need of a location, derived
//! from its folder: a decimated mesh for the browser (binary PLY, recentred), the
//! support cameras, a thumbnail. Computed once per location on first request and
//! cached until its `location.json` changes (every gail writer rewrites it).
//!
//! This sits beside the [`super::Localizer`], not inside it, so the pipeline need
//! not know about the page: it reads the folders the service registered
//! (`AppState::location_dirs`) through [`crate::io::location::Location::open`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::SystemTime;

use axum::body::Bytes;
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::engine::geometry::camera::Camera;
use crate::engine::mesh::{Mesh, decimate};
use crate::engine::result::PoseJson;
use crate::io::IoError;
use crate::io::location::{Location, META_FILE};
use crate::io::ply::{PlyPrecision, write_ply};
use crate::io::thumbnail::thumbnail_jpeg;

use super::conditional;

/// How the browser's copies are made.
#[derive(Clone, Debug, PartialEq)]
pub struct AssetOptions {
    /// Triangle budget of the mesh sent to the browser (default 150 000: a few
    /// MB of PLY, drawn smoothly by a phone's GPU).
    pub max_triangles: usize,
    /// Longest side of a location's thumbnail, pixels (default 320).
    pub thumbnail_px: u32,
}

impl Default for AssetOptions {
    fn default() -> Self {
        Self {
            max_triangles: 150_000,
            thumbnail_px: 320,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum AssetError {
    #[error("unknown location {0:?}")]
    UnknownLocation(String),
    #[error("location {name:?} has no support photo to make a thumbnail of")]
    NoThumbnail { name: String },
    /// The folder could not be read (the message names the file).
    #[error("location data: {0}")]
    Location(String),
}

/// A location's scene for the 3D view. Coordinates are the location's frame;
/// the mesh file is recentred: its vertices are `x_in_world - origin`, so f32 on
/// the GPU stays precise at site (e.g. UTM) coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SceneDoc {
    pub name: String,
    /// "m" or "sfm".
    pub units: String,
    /// Subtract from world coordinates to get the mesh file's.
    pub origin: [f64; 3],
    /// World "up": the location's own, else the mean of the support cameras' image-up directions.
    pub up: [f64; 3],
    /// Where `up` came from: "location" or "cameras".
    pub up_source: String,
    /// Bounds of the full mesh, world frame.
    pub bounds_min: [f64; 3],
    pub bounds_max: [f64; 3],
    pub mesh: MeshStats,
    pub cameras: Vec<SupportCamera>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MeshStats {
    /// Of the location's mesh.
    pub triangles: u64,
    pub vertices: u64,
    /// Of the decimated copy served as `mesh.ply`.
    pub display_triangles: u64,
    pub display_vertices: u64,
}

/// A support photo's camera (pinhole part; distortion is irrelevant to drawing a frustum).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SupportCamera {
    /// The photo's path inside the location folder.
    pub image: String,
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    #[schema(value_type = crate::service::result_schema::PoseJson)]
    pub cam_from_world: PoseJson,
    /// Camera centre, world frame.
    pub position: [f64; 3],
}

/// A location's derived assets.
#[derive(Debug)]
pub struct Prepared {
    pub scene: SceneDoc,
    /// Binary little-endian PLY, f32 vertices about `scene.origin`. `Bytes`, so that a
    /// download shares these bytes rather than copying megabytes.
    pub mesh_ply: Bytes,
    /// JPEG of the first support photo, when it decodes.
    pub thumbnail: Option<Bytes>,
    /// The ETags of the scene's JSON, the mesh and the thumbnail
    /// ([`conditional::etag_of`]), computed once here rather than at each request.
    pub scene_etag: String,
    pub mesh_etag: String,
    pub thumbnail_etag: Option<String>,
    /// `mesh_ply` gzip-compressed, once: compressing the 3.5 MB of a 150k-triangle
    /// mesh takes 0.2–0.4 s of a core, too much to spend on every download.
    pub mesh_ply_gzip: Bytes,
    pub mesh_gzip_etag: String,
}

type Stamp = Option<(SystemTime, u64)>;

struct Slot {
    stamp: Stamp,
    value: OnceLock<Result<Arc<Prepared>, String>>,
}

/// The cache of [`Prepared`] assets, by location folder.
#[derive(Default)]
pub struct LocationAssets {
    options: AssetOptions,
    slots: Mutex<HashMap<PathBuf, Arc<Slot>>>,
}

impl LocationAssets {
    pub fn new(options: AssetOptions) -> Self {
        Self {
            options,
            slots: Mutex::new(HashMap::new()),
        }
    }

    /// The assets of the location stored in `dir`, computed on first use (slow:
    /// reads and decimates the mesh; call off the async runtime). Concurrent
    /// callers for the same folder wait for one computation. A failure is cached
    /// too, until `location.json` changes.
    pub fn get(&self, dir: &Path) -> Result<Arc<Prepared>, AssetError> {
        let stamp = stamp_of(dir);
        let slot = {
            let mut slots = self.slots.lock().unwrap_or_else(|e| e.into_inner());
            let slot = slots.entry(dir.to_path_buf()).or_insert_with(|| {
                Arc::new(Slot {
                    stamp,
                    value: OnceLock::new(),
                })
            });
            if slot.stamp != stamp {
                *slot = Arc::new(Slot {
                    stamp,
                    value: OnceLock::new(),
                });
            }
            slot.clone()
        };
        slot.value
            .get_or_init(|| {
                prepare(dir, &self.options)
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            })
            .clone()
            .map_err(AssetError::Location)
    }
}

fn stamp_of(dir: &Path) -> Stamp {
    let m = std::fs::metadata(dir.join(META_FILE)).ok()?;
    Some((m.modified().ok()?, m.len()))
}

/// Read the location in `dir` and derive its assets.
pub fn prepare(dir: &Path, options: &AssetOptions) -> Result<Prepared, IoError> {
    let location = Location::open(dir)?;
    let mesh = &location.mesh;
    let bounds = mesh.bounds();
    let origin = bounds.centre();
    let small = decimate(mesh, options.max_triangles);
    let local = Mesh::new(
        small
            .positions()
            .iter()
            .map(|p| Point3::from(p - origin))
            .collect(),
        small.triangles().to_vec(),
    )
    .map_err(|e| IoError::invalid(dir, format!("decimated mesh: {e}")))?;
    let mut mesh_ply = Vec::new();
    write_ply(&local, PlyPrecision::F32, &mut mesh_ply).map_err(|e| IoError::file(dir, e))?;

    let cameras: Vec<SupportCamera> = location
        .meta
        .photos
        .iter()
        .map(|p| {
            let camera = Camera::from(&p.camera);
            let k = &p.camera.intrinsics;
            SupportCamera {
                image: p.image.clone(),
                width: k.width,
                height: k.height,
                fx: k.fx,
                fy: k.fy,
                cx: k.cx,
                cy: k.cy,
                cam_from_world: PoseJson {
                    rotation_wxyz: p.camera.cam_from_world.rotation_wxyz,
                    translation: p.camera.cam_from_world.translation,
                },
                position: camera.position().into(),
            }
        })
        .collect();
    let (up, up_source) = match location
        .meta
        .up
        .map(Vector3::from)
        .and_then(|u| u.try_normalize(0.0))
    {
        Some(u) => (u, "location"),
        None => (
            up_from_cameras(location.meta.cameras()).unwrap_or_else(Vector3::z),
            "cameras",
        ),
    };
    let thumbnail = match location.meta.photos.first() {
        Some(_) => match thumbnail_jpeg(&location.photo_path(0), options.thumbnail_px) {
            Ok(t) => Some(t),
            Err(e) => {
                tracing::warn!(location = %location.name(), error = %e, "no thumbnail");
                None
            }
        },
        None => None,
    };
    let scene = SceneDoc {
        name: location.meta.name.clone(),
        units: location.meta.units.clone(),
        origin: origin.into(),
        up: up.into(),
        up_source: up_source.into(),
        bounds_min: bounds.min.into(),
        bounds_max: bounds.max.into(),
        mesh: MeshStats {
            triangles: mesh.num_triangles() as u64,
            vertices: mesh.num_vertices() as u64,
            display_triangles: local.num_triangles() as u64,
            display_vertices: local.num_vertices() as u64,
        },
        cameras,
    };
    // Numbers and strings only: serializing cannot fail (serde_json writes a
    // non-finite number as null), and the JSON is the bytes the route sends.
    let scene_json = serde_json::to_vec(&scene).unwrap_or_default();
    let mesh_ply_gzip = gzip(&mesh_ply);
    Ok(Prepared {
        mesh_gzip_etag: conditional::etag_of(&mesh_ply_gzip),
        mesh_ply_gzip: mesh_ply_gzip.into(),
        scene_etag: conditional::etag_of(&scene_json),
        mesh_etag: conditional::etag_of(&mesh_ply),
        thumbnail_etag: thumbnail.as_deref().map(conditional::etag_of),
        scene,
        mesh_ply: mesh_ply.into(),
        thumbnail: thumbnail.map(Bytes::from),
    })
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut z = flate2::write::GzEncoder::new(
        Vec::with_capacity(bytes.len() / 3),
        flate2::Compression::default(),
    );
    // Writing to a Vec cannot fail.
    let _ = z.write_all(bytes);
    z.finish().unwrap_or_default()
}

/// People hold cameras upright: the mean of the cameras' image-up directions
/// (−y of each camera, in the world) is a fair guess at the world's up.
fn up_from_cameras(cameras: impl Iterator<Item = Camera>) -> Option<Vector3<f64>> {
    let sum: Vector3<f64> = cameras
        .map(|c| c.cam_from_world.rotation.inverse() * -Vector3::y())
        .sum();
    sum.try_normalize(1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::camera::Intrinsics;
    use crate::engine::geometry::rigid::Rigid3;

    #[test]
    fn up_is_the_mean_image_up() {
        // Cameras looking horizontally around a site whose up is +z.
        let k = Intrinsics::centred(64, 48, 50.0);
        let cams = (0..6).map(|i| {
            let a = f64::from(i);
            let eye = Point3::new(10.0 * a.cos(), 10.0 * a.sin(), 1.5);
            Camera::look_at(k, eye, Point3::new(0.0, 0.0, 1.5 + 0.3 * a.sin()), Vector3::z())
        });
        let up = up_from_cameras(cams).unwrap();
        assert!(up.dot(&Vector3::z()) > 0.99, "{up}");
        assert!(up_from_cameras(std::iter::empty()).is_none());
        // Opposite cameras cancel: no guess.
        let c = Camera::new(k, Rigid3::identity());
        let flipped = Camera::new(k, Rigid3::from_wxyz([0.0, 0.0, 0.0, 1.0], Vector3::zeros()));
        assert!(up_from_cameras([c, flipped].into_iter()).is_none());
    }
}
