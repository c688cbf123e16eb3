//! Local incremental structure from motion: the query photo and its support
//! photos → cameras in the reconstruction's own frame γ (the paper's B_i and
//! B_X), 3D points and their tracks.
//!
//! It never sees the mesh nor the support photos' poses: validation compares
//! the query camera found here with the mesh-based calibration, so the two
//! must be independent. It may use the support photos' intrinsics (they come
//! calibrated, like an EXIF prior) and a focal prior for views without them.
//!
//! - [`verify_pair`]: geometric verification of one pair's matches (essential
//!   matrix when both views are calibrated, fundamental matrix otherwise).
//! - [`reconstruct`]: tracks by union-find over the verified matches, an
//!   initial pair of calibrated views, then views registered one by one (P3P
//!   for calibrated views, P4Pf for the others, last), new points
//!   triangulated, local and global bundle adjustment, outlier filtering.
//!   [`reconstruct_around`] does it for one view (the query): initial pairs
//!   that see what it sees first, and further models grown from other pairs
//!   until one holds it.
//! - [`synthetic`]: seeded synthetic problems (cameras on an arc, noisy
//!   keypoints, outlier matches) for tests and `examples/sfm_timing.rs`.
//!
//! Pixels follow the project convention (pixel-corner origin). Views with
//! distortion are undistorted once, on entry; everything inside works on
//! ideal pinhole pixels and the returned cameras carry the given intrinsics.

mod reconstruct;
pub mod synthetic;
mod tracks;
mod verify;

use nalgebra::Point3;

use crate::engine::features::Keypoint;
use crate::engine::geometry::{Camera, Intrinsics, Rigid3};

pub use reconstruct::{SfmOptions, reconstruct, reconstruct_around};
pub use tracks::{Tracks, build_tracks};
pub use verify::{VerifyOptions, verify_pair};

/// One photo of the reconstruction.
#[derive(Clone, Copy, Debug)]
pub struct SfmView<'a> {
    /// The photo's keypoints (pixel-corner origin), indexed by the pairs' matches.
    pub keypoints: &'a [Keypoint],
    /// Image width, pixels (of the keypoints' resolution).
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Known intrinsics (support photos: from their calibration; may include distortion).
    pub intrinsics: Option<Intrinsics>,
    /// Focal prior in pixels for a view without intrinsics (EXIF), used to seed/regularise.
    pub focal_prior: Option<f64>,
}

/// Keypoint-index matches between views a and b, a's index first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ViewPair {
    /// Index of the first view.
    pub a: usize,
    /// Index of the second view.
    pub b: usize,
    /// `(keypoint of a, keypoint of b)`.
    pub matches: Vec<(u32, u32)>,
}

/// A pair whose matches passed geometric verification.
#[derive(Clone, Debug, PartialEq)]
pub struct VerifiedPair {
    /// Index of the first view.
    pub a: usize,
    /// Index of the second view.
    pub b: usize,
    /// The matches consistent with the two-view geometry, in input order.
    pub inliers: Vec<(u32, u32)>,
    /// When both views have intrinsics: the relative pose from the essential
    /// matrix (`|t| = 1`).
    pub b_from_a: Option<Rigid3>,
    /// Median over the inliers of the angle between the viewing rays (when
    /// `b_from_a` is known). Near zero for a pure rotation: `b_from_a`'s
    /// translation is then meaningless.
    pub median_triangulation_angle_deg: Option<f64>,
}

/// Where a view's freed principal point ended, and whether it was kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalPointTest {
    /// Distance from the image centre, as a share of the longer side.
    pub offset: f64,
    /// Its standard deviation along the offset from the geometry alone
    /// (same unit; `None`: not determined).
    pub std: Option<f64>,
    /// Kept (else refitted at the centre).
    pub kept: bool,
}

/// The result of [`reconstruct`], in its own frame γ (arbitrary similarity).
#[derive(Clone, Debug, PartialEq)]
pub struct Reconstruction {
    /// cam_from_gamma per view (None: not registered). The query's intrinsics
    /// are estimated (focal free, principal point at the centre); calibrated
    /// views keep the intrinsics they came with.
    pub cameras: Vec<Option<Camera>>,
    /// The triangulated points, in γ.
    pub points_in_gamma: Vec<Point3<f64>>,
    /// Per point, its observations (view, keypoint index).
    pub tracks: Vec<Vec<(usize, u32)>>,
    /// RMS reprojection error over all observations of `tracks` (pixels, per
    /// observation).
    pub reprojection_rms_px: f64,
    /// Per view without intrinsics (the query) whose adjustments found a
    /// radial `k1`: `1 − rms(lens) / rms(pinhole)` over its final
    /// observations, the pinhole refitted to the same points; below
    /// `SfmOptions::query_radial_min_gain` the pinhole was kept.
    pub radial_rms_gain: Vec<Option<f64>>,
    /// Per view without intrinsics (the query), with its principal point
    /// freed (`SfmOptions::query_principal_point_sigma`): the test that kept
    /// it or put it back at the centre.
    pub principal_point_tests: Vec<Option<PrincipalPointTest>>,
    /// The deadline stopped the reconstruction early: fewer views may be
    /// registered than could have been.
    pub stopped_by_deadline: bool,
}

impl Reconstruction {
    /// Views registered (with a camera).
    pub fn num_registered(&self) -> usize {
        self.cameras.iter().filter(|c| c.is_some()).count()
    }
}

/// Why [`reconstruct`] produced no reconstruction.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SfmError {
    /// Fewer than two views with intrinsics: no calibrated initial pair.
    #[error(
        "{views} views of which {calibrated} with intrinsics; an initial pair needs two calibrated views"
    )]
    TooFewViews {
        /// Views given.
        views: usize,
        /// Views with intrinsics among them.
        calibrated: usize,
    },
    /// No candidate pair gave an initial model.
    #[error(
        "no initial pair: {candidates} calibrated pairs with at least {min_matches} shared tracks, \
         none with a triangulation angle ≥ {min_angle_deg}° and {min_points} points"
    )]
    NoInitialPair {
        /// Calibrated pairs with enough shared tracks.
        candidates: usize,
        /// `SfmOptions::init_min_matches`.
        min_matches: usize,
        /// `SfmOptions::init_min_angle_deg`.
        min_angle_deg: f64,
        /// `SfmOptions::init_min_points`.
        min_points: usize,
    },
    /// The deadline expired before an initial model was built.
    #[error("the deadline expired before an initial reconstruction was built")]
    Interrupted,
    /// The query's index is not a view.
    #[error("the query is view {query}, but there are {views}")]
    QueryIndex {
        /// The index given.
        query: usize,
        /// Views given.
        views: usize,
    },
    /// A pair names a view that does not exist.
    #[error("pair {pair} refers to view {view}, but there are {views}")]
    ViewIndex {
        /// Index of the pair.
        pair: usize,
        /// The view it names.
        view: usize,
        /// Views given.
        views: usize,
    },
    /// A pair's match names a keypoint its view lacks.
    #[error("pair {pair} refers to keypoint {keypoint} of view {view}, which has {keypoints}")]
    KeypointIndex {
        /// Index of the pair.
        pair: usize,
        /// The view.
        view: usize,
        /// The keypoint index named.
        keypoint: u32,
        /// Keypoints of that view.
        keypoints: usize,
    },
    /// A view's intrinsics have a focal length that is not a positive number.
    #[error("view {view} has unusable intrinsics (focal lengths must be positive and finite)")]
    BadIntrinsics {
        /// Index of the view.
        view: usize,
    },
}

#[cfg(test)]
mod tests;
