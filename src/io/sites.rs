//! Locations from disk to the pipeline's [`Sites`]: open each folder, build
//! its BVH, load (or build and cache) its support set and retrieval index,
//! verify the support pairs, and join everything into one index.

use std::path::{Path, PathBuf};

use crate::engine::mesh::RayCaster;
use crate::engine::pipeline::{Site, Sites};
use crate::engine::sfm::VerifyOptions;
use crate::engine::support::SupportStage;
use crate::io::error::{IoError, Result};
use crate::io::location::Location;
use crate::io::support_cache::{IndexOptions, load_or_build_support};

/// How locations are loaded.
#[derive(Clone, Debug, Default)]
pub struct SiteLoadOptions {
    pub index: IndexOptions,
    /// Geometric verification of the support pairs, done at load.
    pub verify: VerifyOptions,
    /// Rebuild the caches even when fresh.
    pub force: bool,
}

/// An accepted photo decoded and described as a support photo of a location
/// loaded with `options` is (working size, EXIF orientation, the support
/// set's SIFT for its camera): what [`Sites::prepare_photo`] takes, for a
/// promotion (the service's, and `gail eval --self-train`'s).
pub struct SupportPhotoFeatures {
    pub features: crate::engine::features::Features,
    /// The decoded working size.
    pub size: (usize, usize),
    /// The file extension of the photo's format (`jpg`, `png`, …).
    pub extension: &'static str,
}

/// See [`SupportPhotoFeatures`]. The photo must be of the camera's size.
pub fn support_photo_features(
    photo: &[u8],
    camera: &crate::engine::geometry::Camera,
    options: &SiteLoadOptions,
) -> Result<SupportPhotoFeatures> {
    use crate::engine::features::{SiftScratch, extract_sift_with};
    let decoded = crate::io::image::decode_photo(photo, &options.index.photo)?;
    if (decoded.original_width, decoded.original_height)
        != (camera.intrinsics.width, camera.intrinsics.height)
    {
        return Err(IoError::invalid(
            Path::new("photo"),
            format!(
                "the photo is {}×{} but its camera is of a {}×{} image",
                decoded.original_width,
                decoded.original_height,
                camera.intrinsics.width,
                camera.intrinsics.height
            ),
        ));
    }
    let size = (decoded.image.width(), decoded.image.height());
    let features = extract_sift_with(
        &mut SiftScratch::new(),
        &decoded.image,
        &options.index.support.sift_for(camera, decoded.image.width()),
    );
    Ok(SupportPhotoFeatures {
        features,
        size,
        extension: decoded.format.extension(),
    })
}

/// Open one location folder as a [`Site`]. `progress(done, total)` follows
/// the support photos while a stale cache is rebuilt.
pub fn open_site(
    dir: &Path,
    options: &SiteLoadOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Site> {
    let location = Location::open(dir)?;
    let caster = RayCaster::new(&location.mesh, &Default::default());
    let forward = |stage: SupportStage, done: usize, total: usize| {
        if stage == SupportStage::Features {
            progress(done, total);
        }
    };
    let (support, index, _report) =
        load_or_build_support(dir, &location, &caster, &options.index, options.force, &forward)?;
    let mut site = Site::new(
        location.meta.name.clone(),
        location.meta.units.clone(),
        support,
        caster,
        location.meta.geo.as_ref().map(Into::into),
        index,
        &options.verify,
    );
    if let Some(a) = &location.meta.accuracy {
        // Checked when location.json was read.
        site.accuracy = a.scale().unwrap_or_default();
        site.accuracy_known_intrinsics = a.known_intrinsics_scale().unwrap_or_default();
    }
    Ok(site)
}

/// Open every folder of `dirs` and join them (two locations of one name are an error).
pub fn open_sites(
    dirs: &[PathBuf],
    options: &SiteLoadOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Sites> {
    let mut sites = Vec::with_capacity(dirs.len());
    for dir in dirs {
        let site = open_site(dir, options, progress)?;
        if sites.iter().any(|s: &Site| s.name == site.name) {
            return Err(IoError::invalid(
                dir,
                format!("a second location named {:?}", site.name),
            ));
        }
        sites.push(site);
    }
    Sites::new(sites).map_err(|e| {
        let dir = dirs.first().cloned().unwrap_or_default();
        IoError::invalid(dir, format!("joining the locations' retrieval indexes: {e}"))
    })
}
