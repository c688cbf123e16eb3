//! The pipeline seam: what the service needs from the localization pipeline.
//!
//! The service never computes; it hands photos to a [`Localizer`] on worker
//! threads and stores what comes back. The real implementation (the GAIL
//! pipeline holding every location's support data and BVH-indexed mesh in
//! memory) is [`super::pipeline_localizer::PipelineLocalizer`]; the integration tests
//! put stand-ins behind the same trait.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::engine::deadline::Deadline;
use crate::engine::result::{LocalizationResult, Stage};
use crate::io::IoError;

/// What the client asked for, plus what the service learnt from the upload.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalizeRequest {
    /// The job's id (for logs and for seeding randomness reproducibly).
    pub job_id: String,
    /// Restrict the search to this location (else every loaded location votes).
    pub location: Option<String>,
    /// A known focal length in pixels (else EXIF or estimation).
    pub focal_px: Option<f64>,
    /// The caller's position hint (else the photo's EXIF GPS, if any).
    pub hint: Option<crate::engine::pipeline::PositionHint>,
    /// The photo's media type (`image/jpeg`, `image/png`, …).
    pub media_type: String,
    pub width: u32,
    pub height: u32,
}

/// A location as the service shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct LocationInfo {
    pub name: String,
    /// "m" for metric sites, "sfm" for arbitrary SfM units.
    pub units: String,
    /// Support photos with calibrations.
    pub photos: usize,
    /// Triangles of the mesh, when it is loaded.
    pub triangles: Option<u64>,
    /// Whether the location's mesh and support data are loaded and ready to localize on.
    pub ready: bool,
    /// Whether the frame is geo-referenced (results then carry a GeoPose).
    pub geo_referenced: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum LocalizeError {
    #[error("unknown location {0:?}")]
    UnknownLocation(String),
    /// The photo cannot be decoded or used at all (a result can't even be a rejection).
    #[error("unusable photo: {0}")]
    BadPhoto(String),
    /// The deadline expired (job time limit or shutdown) before a result.
    #[error("interrupted before a result (time limit or shutdown)")]
    Interrupted,
    /// This localizer cannot do that (no pipeline, no overlay renderer, …).
    #[error("not available: {0}")]
    Unavailable(String),
    /// The request clashes with the current state (e.g. the photo is in the
    /// support set already, or the location changed on disk): HTTP 409.
    #[error("{0}")]
    Conflict(String),
    /// Promoting a photo that its location's support set holds already.
    #[error("this photo is in the support set of {location:?} already (as {photo})")]
    AlreadyInSupport { location: String, photo: String },
    #[error("location data: {0}")]
    Location(#[from] IoError),
    #[error("{0}")]
    Internal(String),
}

/// The localization pipeline, as the service drives it. Implementations are
/// shared by every worker thread, so they take `&self` and synchronise inside.
/// Every method may be slow (CPU-bound): the service calls them off the async
/// runtime.
pub trait Localizer: Send + Sync + 'static {
    /// Whether [`Localizer::localize`] can work at all. When false, the service
    /// answers submissions with `503 pipeline-unavailable` instead of queueing.
    fn can_localize(&self) -> bool;

    /// The loaded locations.
    fn locations(&self) -> Vec<LocationInfo>;

    /// Localize one photo (the encoded upload, with its EXIF). `progress` is
    /// called as each stage begins; `deadline` is polled and, once expired,
    /// the call returns soon (a rejection or [`LocalizeError::Interrupted`]).
    fn localize(
        &self,
        photo: &[u8],
        request: &LocalizeRequest,
        progress: &dyn Fn(Stage),
        deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError>;

    /// A PNG of the photo superimposed on the mesh rendered from `result.camera`.
    fn overlay(&self, photo: &[u8], result: &LocalizationResult) -> Result<Vec<u8>, LocalizeError>;

    /// Load (or reload) the location stored in `dir`, replacing one of the same name.
    fn load_location(&self, dir: &Path) -> Result<LocationInfo, LocalizeError>;

    /// Forget a location.
    fn remove_location(&self, name: &str) -> Result<(), LocalizeError>;

    /// Add an accepted photo (the encoded upload) to its location's support
    /// set with the camera `result` found (the paper's self-training): stored
    /// in the location's folder `dir` and used by the next localizations. A photo
    /// that is there already is [`LocalizeError::AlreadyInSupport`]. The service
    /// keeps the one registry of folders (`AppState::location_dirs`) and names
    /// the folder here (`None`: it knows none, a location a stand-in localizer
    /// holds of its own); the localizer keeps none.
    fn promote(
        &self,
        dir: Option<&Path>,
        photo: &[u8],
        result: &LocalizationResult,
    ) -> Result<LocationInfo, LocalizeError>;
}
