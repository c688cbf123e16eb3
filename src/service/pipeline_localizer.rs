//! The real [`Localizer`]: every location's support set and BVH-indexed mesh
//! in memory, the engine's pipeline run on the worker threads.
//!
//! The served sites are a snapshot, an `Arc<Sites>`: a localization takes
//! the current one and runs on it holding no lock, so nothing that changes
//! the locations ever waits for a running localization, nor makes new ones
//! wait. A change (load, remove, promote) prepares everything off the
//! snapshot (mesh, BVH, support features; a promoted photo's features,
//! lifting, pairs, their verification, words), then builds the next snapshot
//! from a copy of the current one (`Sites` clones cheaply: its sites and
//! their BVHs are shared; a promotion copies only its own site's support
//! set) and swaps it in. Localizations still running finish on the snapshot
//! they began with. Changes run one at a time (`admin`), so a prepared photo
//! meets the site it was prepared against and no change is lost to another.

use std::path::Path;
use std::sync::{Arc, Mutex, RwLock};

use sha2::{Digest, Sha256};

use crate::engine::deadline::Deadline;
use crate::engine::options::OptionsError;
use crate::engine::pipeline::{
    AddPhotoError, Env, PipelineOptions, Scope, Sites, camera_from_result, localize,
};
use crate::engine::render::{OverlayOptions, render_overlay};
use crate::engine::result::{LocalizationResult, Stage};
use crate::io::clock::WallStopwatch;
use crate::io::image::{PhotoOptions, decode_photo, decode_rgb, encode_png};
use crate::io::location::{read_location_file, write_location_file};
use crate::io::sites::{SiteLoadOptions, SupportPhotoFeatures, open_site, support_photo_features};
use crate::io::support_cache::{VALIDATED_DIR, append_validated_photo, write_caches};

use super::localizer::{LocalizeError, LocalizeRequest, Localizer, LocationInfo};

pub struct PipelineLocalizer {
    /// The served snapshot; the lock is held only to copy or swap the `Arc`.
    sites: RwLock<Arc<Sites>>,
    /// Held by whatever changes the locations (load, remove, promote): one at a time.
    admin: Mutex<()>,
    options: PipelineOptions,
    photo_options: PhotoOptions,
    load_options: SiteLoadOptions,
}

impl PipelineLocalizer {
    /// A localizer with no location loaded, running the pipeline with
    /// `options`, which are checked here ([`PipelineOptions::check`]): a
    /// bad option is refused at start, not in the first localization.
    pub fn new(options: PipelineOptions) -> Result<Self, OptionsError> {
        options.check()?;
        Ok(Self {
            sites: RwLock::new(Arc::new(Sites::empty())),
            admin: Mutex::new(()),
            options,
            photo_options: PhotoOptions::default(),
            load_options: SiteLoadOptions::default(),
        })
    }

    /// Photos decoded with these limits and budget (`Settings::photo_options`).
    pub fn with_photo_options(mut self, options: PhotoOptions) -> Self {
        self.photo_options = options;
        self
    }

    /// The current snapshot.
    fn read(&self) -> Arc<Sites> {
        Arc::clone(&self.sites.read().unwrap_or_else(|e| e.into_inner()))
    }

    /// Apply `change` to a copy of the current snapshot and, if it succeeds,
    /// serve the copy. Callers hold `admin`, so no other change comes between
    /// the copy and the swap.
    fn change<R, E>(&self, change: impl FnOnce(&mut Sites) -> Result<R, E>) -> Result<(R, Arc<Sites>), E> {
        let mut next = Sites::clone(&self.read());
        let r = change(&mut next)?;
        let next = Arc::new(next);
        *self.sites.write().unwrap_or_else(|e| e.into_inner()) = Arc::clone(&next);
        Ok((r, next))
    }

    fn one_change_at_a_time(&self) -> std::sync::MutexGuard<'_, ()> {
        self.admin.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The support-set name of a promoted photo: `images/validated/` and its
/// content's SHA-256 (16 hex digits), so the same photo promoted twice,
/// from one job or two, is recognised.
fn promoted_name(photo: &[u8], extension: &str) -> String {
    let digest = Sha256::digest(photo);
    let hex: String = digest[..8].iter().map(|b| format!("{b:02x}")).collect();
    format!("{VALIDATED_DIR}/{hex}.{extension}")
}

fn info(sites: &Sites, index: usize) -> LocationInfo {
    let site = &sites.sites[index];
    LocationInfo {
        name: site.name.clone(),
        units: site.units.clone(),
        photos: site.support.photos.len(),
        triangles: Some(site.caster.mesh().num_triangles() as u64),
        ready: true,
        geo_referenced: site.geo.is_some(),
    }
}

/// A seed from the job id, so a job re-run after a crash gives the same answer.
fn seed_of(job_id: &str) -> u64 {
    job_id.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Localizer for PipelineLocalizer {
    fn can_localize(&self) -> bool {
        true
    }

    fn locations(&self) -> Vec<LocationInfo> {
        let sites = self.read();
        (0..sites.sites.len()).map(|i| info(&sites, i)).collect()
    }

    fn localize(
        &self,
        photo: &[u8],
        request: &LocalizeRequest,
        progress: &dyn Fn(Stage),
        deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError> {
        let decoded =
            decode_photo(photo, &self.photo_options).map_err(|e| LocalizeError::BadPhoto(e.to_string()))?;
        let sites = self.read();
        let site = match &request.location {
            Some(name) => Some(
                sites
                    .find(name)
                    .ok_or_else(|| LocalizeError::UnknownLocation(name.clone()))?,
            ),
            None => None,
        };
        let mut query = decoded.as_query(request.focal_px, None);
        query.hint = request.hint;
        let stopwatch = WallStopwatch::start();
        let env = Env {
            deadline,
            stopwatch: &stopwatch,
            progress,
        };
        let scope = Scope {
            site,
            exclude: Vec::new(),
        };
        localize(
            &query,
            &sites,
            &scope,
            &self.options,
            seed_of(&request.job_id),
            &env,
        )
        .map(|l| l.result)
        .map_err(|_| LocalizeError::Interrupted)
    }

    fn overlay(&self, photo: &[u8], result: &LocalizationResult) -> Result<Vec<u8>, LocalizeError> {
        let camera = result
            .camera
            .as_ref()
            .ok_or_else(|| LocalizeError::Unavailable("the photo was not localized: no overlay".into()))?;
        let name = result
            .location
            .as_deref()
            .ok_or_else(|| LocalizeError::Unavailable("the result names no location".into()))?;
        let (rgb, _) =
            decode_rgb(photo, &self.photo_options).map_err(|e| LocalizeError::BadPhoto(e.to_string()))?;
        // The camera at the original size: the renderer scales it to the photo's.
        let camera = camera_from_result(camera);
        let sites = self.read();
        let site = sites
            .find(name)
            .ok_or_else(|| LocalizeError::UnknownLocation(name.into()))?;
        let image = render_overlay(
            &rgb,
            &camera,
            &sites.sites[site].caster,
            &OverlayOptions::default(),
        )
        .map_err(|e| LocalizeError::Internal(e.to_string()))?;
        encode_png(&image).map_err(|e| LocalizeError::Internal(e.to_string()))
    }

    fn load_location(&self, dir: &Path) -> Result<LocationInfo, LocalizeError> {
        let _one = self.one_change_at_a_time();
        // The heavy part (mesh, BVH, support features) outside the lock.
        let site = open_site(dir, &self.load_options, &|_, _| {})?;
        let name = site.name.clone();
        let ((), sites) = self
            .change(|sites| sites.insert(site))
            .map_err(|e| LocalizeError::Internal(e.to_string()))?;
        let index = sites
            .find(&name)
            .ok_or_else(|| LocalizeError::Internal("lost a site".into()))?;
        Ok(info(&sites, index))
    }

    fn remove_location(&self, name: &str) -> Result<(), LocalizeError> {
        let _one = self.one_change_at_a_time();
        self.change(|sites| {
            if sites.remove(name) {
                Ok(())
            } else {
                Err(LocalizeError::UnknownLocation(name.into()))
            }
        })?;
        Ok(())
    }

    fn promote(
        &self,
        dir: Option<&Path>,
        photo: &[u8],
        result: &LocalizationResult,
    ) -> Result<LocationInfo, LocalizeError> {
        let camera = match (&result.camera, result.is_accepted()) {
            (Some(c), true) => camera_from_result(c),
            _ => {
                return Err(LocalizeError::Conflict(
                    "only an accepted photo, with its camera, can join a support set".into(),
                ));
            }
        };
        let location = result
            .location
            .clone()
            .ok_or_else(|| LocalizeError::Conflict("the result names no location".into()))?;
        let index_options = &self.load_options.index;
        // Decoded as support photos are (working size, EXIF orientation), and
        // extracted with the support set's SIFT options: off every lock.
        let SupportPhotoFeatures {
            features,
            size,
            extension,
        } = support_photo_features(photo, &camera, &self.load_options)
            .map_err(|e| LocalizeError::BadPhoto(e.to_string()))?;
        let name = promoted_name(photo, extension);

        let _one = self.one_change_at_a_time();
        let Some(dir) = dir.filter(|_| self.read().find(&location).is_some()) else {
            return Err(LocalizeError::UnknownLocation(location));
        };
        // location.json as it is on disk now: the photo is appended to it.
        let mut meta = read_location_file(dir)?;
        let prepared = {
            let sites = self.read();
            let site = sites
                .find(&location)
                .ok_or_else(|| LocalizeError::UnknownLocation(location.clone()))?;
            let support = &sites.sites[site].support;
            if support.find(&name).is_some() || meta.photos.iter().any(|p| p.image == name) {
                return Err(LocalizeError::AlreadyInSupport {
                    location: location.clone(),
                    photo: name.clone(),
                });
            }
            let same = meta.photos.len() == support.photos.len()
                && meta
                    .photos
                    .iter()
                    .zip(&support.photos)
                    .all(|(m, p)| m.image == p.name);
            if !same {
                return Err(LocalizeError::Conflict(format!(
                    "{}/location.json no longer lists the photos {location:?} was loaded with: reload the location first",
                    dir.display()
                )));
            }
            sites
                .prepare_photo(
                    site,
                    name.clone(),
                    &camera,
                    size,
                    features,
                    &index_options.support,
                    &self.load_options.verify,
                )
                .ok_or_else(|| LocalizeError::Internal("lost a site".into()))?
        };
        // On disk first (photo file, location.json), so a failure leaves the
        // served support set as it was.
        append_validated_photo(dir, &mut meta, &name, photo, &camera)?;
        let (added, sites) = match self.change(|sites| sites.add_photo(prepared)) {
            Ok(done) => done,
            Err(e) => {
                meta.photos.pop();
                if let Err(undo) = write_location_file(dir, &meta) {
                    tracing::error!(dir = %dir.display(), error = %undo, "could not take a promoted photo back out of location.json");
                }
                let _ = std::fs::remove_file(dir.join(&name));
                return Err(match e {
                    AddPhotoError::UnknownSite(n) => LocalizeError::UnknownLocation(n),
                    e => LocalizeError::Internal(e.to_string()),
                });
            }
        };
        let site = added.site;
        // The caches follow, from the snapshot just served; if they cannot be
        // written they are merely stale (location.json changed) and the next
        // load rebuilds them.
        let s = &sites.sites[site];
        if let Err(e) = write_caches(dir, &meta, &s.support, &s.index, index_options) {
            tracing::warn!(location = %location, error = %e, "promoted photo added, but the location's caches could not be rewritten");
        }
        Ok(info(&sites, site))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::result::{CameraResult, PoseJson, Status, Timings};
    use std::path::Path as FsPath;

    fn png(w: u32, h: u32) -> Vec<u8> {
        let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([x as u8, y as u8, 9]));
        let mut out = Vec::new();
        image::DynamicImage::ImageRgb8(img)
            .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .unwrap();
        out
    }

    fn accepted(location: &str, width: u32, height: u32) -> LocalizationResult {
        LocalizationResult {
            status: Status::Accepted,
            location: Some(location.into()),
            stage: None,
            reason: None,
            code: None,
            units: None,
            frame: None,
            camera: Some(CameraResult {
                width,
                height,
                focal_px: 100.0,
                principal_point: [width as f64 / 2.0, height as f64 / 2.0],
                cam_from_world: PoseJson {
                    rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
                    translation: [0.0, 0.0, 5.0],
                },
                position: [0.0, 0.0, -5.0],
                focal_source: None,
                intrinsics: None,
            }),
            validation: None,
            quality: None,
            timings_ms: Timings::default(),
            geopose: None,
        }
    }

    #[test]
    fn promoted_names_follow_the_content() {
        let (a, b) = (png(8, 6), png(6, 8));
        assert_eq!(promoted_name(&a, "png"), promoted_name(&a, "png"));
        assert_ne!(promoted_name(&a, "png"), promoted_name(&b, "png"));
        let name = promoted_name(&a, "png");
        assert!(
            name.starts_with("images/validated/") && name.ends_with(".png"),
            "{name}"
        );
        assert_eq!(name.len(), "images/validated/".len() + 16 + 4);
    }

    #[test]
    fn only_an_accepted_photo_of_a_loaded_location_of_its_size_is_promoted() {
        let localizer = PipelineLocalizer::new(PipelineOptions::default()).expect("the default options pass");
        let photo = png(40, 30);
        let rejected = LocalizationResult::rejected(
            Some("plaza".into()),
            crate::engine::result::RejectionCode::RangeMapsDisagree,
            "E_XOR too high",
        );
        assert!(matches!(
            localizer.promote(Some(FsPath::new("/nonexistent")), &photo, &rejected),
            Err(LocalizeError::Conflict(_))
        ));
        assert!(matches!(
            localizer.promote(
                Some(FsPath::new("/nonexistent")),
                &photo,
                &accepted("plaza", 80, 60)
            ),
            Err(LocalizeError::BadPhoto(_))
        ));
        assert!(matches!(
            localizer.promote(
                Some(FsPath::new("/nonexistent")),
                &photo,
                &accepted("plaza", 40, 30)
            ),
            Err(LocalizeError::UnknownLocation(_))
        ));
        assert!(matches!(
            localizer.promote(
                Some(FsPath::new("/nonexistent")),
                b"not a photo",
                &accepted("plaza", 40, 30)
            ),
            Err(LocalizeError::BadPhoto(_))
        ));
    }
}
