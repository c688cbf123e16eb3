//! The GAIL pipeline end to end (ARCHITECTURE.md, bird's-eye view): from one photo to a validated
//! camera on a location's mesh, or a rejection that names its stage and reason.
//!
//! 1. **Retrieval**: SIFT on the photo; tf-idf shortlist over every loaded
//!    location's support photos, re-ranked by exact ratio-test matching (the
//!    matches are kept: they are the query–support matches of the next stages);
//!    the k nearest vote for a location.
//! 2. **Reconstruction**: a local incremental SfM of the photo and the selected
//!    support photos in its own frame γ ([`crate::engine::sfm`]). It sees
//!    keypoints and the support photos' intrinsics only, never the mesh or the
//!    support poses, so its camera B_X is independent of the calibration's.
//! 3. **Calibration**: the verified query–support matches lifted onto the mesh
//!    through the support cameras S_i (cached per support keypoint when the
//!    location was indexed) give 2D–3D correspondences; a robust camera C_X
//!    ([`crate::engine::calibrate`]).
//! 4. **Validation**: γ→σ by the camera centres, two range maps of the mesh
//!    from C_X and the mapped B_X compared ([`crate::engine::validate`]).
//!
//! Everything that depends only on the support set is in the
//! [`SupportSet`](crate::engine::support::SupportSet) of each [`Site`],
//! computed when the location was indexed. Deterministic for a given seed.

pub mod eval;
pub mod sites;

use std::collections::HashMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::engine::calibrate::joint::{JointError, refine_with_support_rays};
use crate::engine::calibrate::{
    Calibration, CalibrationOptions, Correspondences, PointStats, SupportView, ViewMatches, calibrate,
    correspondences_from_matches,
};
use crate::engine::cmp::not_at_most;
use crate::engine::deadline::{Deadline, Stopwatch};
use crate::engine::features::{Features, GrayImage, Match, MatchOptions, SiftOptions, extract_sift};
use crate::engine::geometry::geo::geopose;
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::optim::bundle::BundleReport;
use crate::engine::result::{
    CameraResult, FocalSource, IntrinsicsResult, LocalizationResult, ParameterSource, PoseJson, Quality,
    RejectionCode, Stage, Status, Timings, Units, ValidationResult,
};
use crate::engine::retrieval::{MatchRerankOptions, PhotoId, RejectionReason, SelectionOptions};
use crate::engine::sfm::{
    Reconstruction, SfmOptions, SfmView, VerifiedPair, VerifyOptions, ViewPair, reconstruct_around,
    verify_pair,
};
use crate::engine::validate::{
    PoseAgreement, RadialBias, RadialBiasOptions, ValidateOptions, Validation, ValidationError, radial_bias,
    validate,
};

pub use sites::{AddPhotoError, NewSupportPhoto, Site, Sites, SupportRef};

/// Every option of every stage.
#[derive(Clone, Debug)]
pub struct PipelineOptions {
    pub sift: SiftOptions,
    pub selection: SelectionOptions,
    pub matching: MatchOptions,
    /// Re-ranking of the retrieval shortlist by exact matching.
    pub rerank: MatchRerankOptions,
    pub verify: VerifyOptions,
    pub sfm: SfmOptions,
    pub calibration: CalibrationOptions,
    pub validation: ValidateOptions,
    /// Fewer query features than this: rejected at retrieval. Default 50.
    pub min_query_features: usize,
    /// Support photos registered in the reconstruction below this: rejected
    /// there (the validation's similarity needs at least 3). Default 3.
    pub min_registered_support: usize,
    /// The validation's model check ([`crate::engine::validate::model_fit`]):
    /// a calibrated camera whose inliers' residuals keep a radial structure
    /// is refused, whatever the range maps say (`None`: not checked).
    pub model_fit: Option<RadialBiasOptions>,
    /// When a pinhole calibration takes the reconstruction's lens
    /// ([`BorrowLens`]; `None`: never).
    pub borrow_reconstruction_lens: Option<BorrowLens>,
    /// A pinhole calibration the model check refuses is refitted with a
    /// lens (`calibrate::with_lens_refit`) and checked again, instead of
    /// being refused at once, where the support cameras agree with their
    /// own matches (the refinement on them, `CalibrationOptions::joint`,
    /// ran). Default true. Measured with `gail eval`: sceaux at
    /// `distort:-0.05` 30 % → 100 % accepted, none wrong (median 0.0147);
    /// without the support condition fountain at `distort:-0.12` and `-0.2`
    /// accepted one more camera each, both wrong (5.2 % and 8.7 % of their
    /// distance off).
    pub lens_refit_on_model_failure: bool,
    /// … also where the support cameras do not agree with their own matches
    /// (the refinement on them refused). Default false. Measured with `gail
    /// eval` on fountain (support poses reproject to 2 px): at
    /// `distort:-0.05` 75.8 % → 81.8 % accepted, none wrong, but at
    /// `distort:-0.12` 69.7 % → 78.8 % with one wrong camera (photo 412).
    /// `gail eval --lens-refit-without-joint`.
    pub lens_refit_without_joint: bool,
    /// The factors from the calibration's covariance to the stated
    /// accuracies of `LocalizationResult::quality`.
    pub accuracy: AccuracyOptions,
}

/// A pinhole calibration takes the reconstruction's lens where the
/// reconstruction's lens test gained at least `min_reconstruction_gain`
/// (`Reconstruction::radial_rms_gain`), the lens explains the calibration's
/// own correspondences better (`calibrate::with_borrowed_lens`), and the
/// refitted focal length is within `max_focal_gap` (a share) of the
/// reconstruction's, which was estimated with that lens (a lens and a focal
/// length trade against each other: one without the other is a different
/// camera). The validation's model check then judges the lens on the
/// calibration's residuals.
///
/// Measured by `gail eval` on fountain at `distort:-0.12` (defaults 0.3 and
/// 0.04): the calibration's own lens test gains 1–12 % there (its mesh
/// covers the middle of the photos), the reconstruction's 46–73 %; plain
/// fountain photos gain 0–2 % in both. Borrowing took registration from
/// 21 % to 79 % but accepted two wrong cameras, their focal lengths 5.2 and
/// 5.3 % from the reconstruction's (focal 7 % off); the right ones were
/// within 4.9 % but one (6.8 %).
/// `PipelineOptions::accuracy`: the stated accuracies of
/// `LocalizationResult::quality`. The position's is
/// `√((position_factor·σ)² + (support_share·c)² + (gap_share·g)²)`: `σ` the
/// centre's deviation from the calibration's inliers
/// (`optim::pose_uncertainty`, pixel noise only), `c` the RMS distance of
/// the support cameras' centres from their mapped reconstruction centres
/// (the location's own calibration errors, which no pixel noise model
/// sees), `g` the distance between the two branches' query centres. The
/// rotation's and focal length's are their deviations times a factor.
///
/// Fitted with `gail eval` (the `quality` of every accepted photo against
/// its true error) on shared sceaux and fountain and the synthetic site,
/// with 7 parameters and with known intrinsics, for the least spread of the
/// share within its stated accuracy around 0.7: position 0.65–0.81 on
/// fountain, 0.80–1.00 on sceaux, 0.83–1.00 on the synthetic site, 0.70 on
/// the sceaux originals; rotation 0.65–1.00. The pixel-noise deviation
/// alone held for 1.0× (sceaux) to 11× (fountain, known intrinsics) of the
/// errors, one scalar cannot fit both: the statement errs on the safe side
/// where the location's calibration is good.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyOptions {
    pub position_factor: f64,
    pub support_share: f64,
    pub gap_share: f64,
    pub rotation_factor: f64,
    pub focal_factor: f64,
}

impl Default for AccuracyOptions {
    fn default() -> Self {
        Self {
            position_factor: 2.25,
            support_share: 1.5,
            gap_share: 0.1,
            rotation_factor: 9.0,
            focal_factor: 2.25,
        }
    }
}

/// A location's own scale of the stated accuracies (`Site::accuracy`),
/// measured by `gail eval --fit-accuracy` on its photos and stored in its
/// `location.json`: [`AccuracyOptions`] fits every location at once, and
/// errs on the safe side where a location's calibration is good (sceaux:
/// every error within the statement, at a third of it). `position` and
/// `rotation` multiply the stated position and rotation accuracies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyScale {
    pub position: f64,
    pub rotation: f64,
}

impl Default for AccuracyScale {
    fn default() -> Self {
        Self {
            position: 1.0,
            rotation: 1.0,
        }
    }
}

impl AccuracyScale {
    /// The range a stored scale must lie in: outside it the statement would
    /// be meaningless (a hundredth of the errors, or a hundred times them).
    pub const RANGE: (f64, f64) = (0.01, 100.0);

    /// Checked: both factors finite and within [`Self::RANGE`].
    pub fn new(position: f64, rotation: f64) -> Result<Self, String> {
        let (lo, hi) = Self::RANGE;
        for (name, v) in [("position", position), ("rotation", rotation)] {
            if !(lo..=hi).contains(&v) {
                return Err(format!(
                    "the accuracy scale's {name} factor {v} is not within {lo}–{hi}"
                ));
            }
        }
        Ok(Self { position, rotation })
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BorrowLens {
    pub min_reconstruction_gain: f64,
    pub max_focal_gap: f64,
}

impl Default for BorrowLens {
    fn default() -> Self {
        Self {
            min_reconstruction_gain: 0.3,
            max_focal_gap: 0.04,
        }
    }
}

impl Default for PipelineOptions {
    fn default() -> Self {
        Self {
            // One photo's latency is the product's figure: its SIFT uses the
            // whole rayon pool (same features; concurrent jobs share the pool).
            sift: SiftOptions {
                parallel: true,
                ..SiftOptions::default()
            },
            selection: SelectionOptions::default(),
            matching: MatchOptions::default(),
            rerank: MatchRerankOptions::default(),
            verify: VerifyOptions::default(),
            sfm: SfmOptions::default(),
            calibration: CalibrationOptions::default(),
            validation: ValidateOptions {
                // The paper's range maps alone pass a 10–20° pan or a slide
                // along a façade (measured: engine::validate's tests and
                // examples/validate_timing.rs); the two independent cameras
                // must also agree directly. We never answer a wrong camera.
                //
                // 3°, not 5°: measured by `gail eval` (three seeds on fountain,
                // seed 1 elsewhere), the calibrated camera and the mapped
                // reconstruction's part by at most 2.3° on every photo
                // accepted within tolerance on fountain, 1.4° on sceaux (its
                // reconstruction keeps the principal point at the centre, the
                // truth's is off it), 1.3° on the synthetic sites; fountain's
                // 0000896, wrongly accepted at 5.3–7.4 % of its distance with
                // the reconstruction's focal 5.6 % off, parts by 3.6–4.0°
                // (its calibrated rotation is 1.3° from the truth: the
                // reconstruction is the one off, and nothing then checks the
                // shared focal). The price: one fountain photo with known
                // intrinsics (3.9°, within tolerance) is rejected.
                agreement: Some(PoseAgreement {
                    max_rotation_deg: 3.0,
                    max_position_ratio: 0.05,
                }),
                ..ValidateOptions::default()
            },
            min_query_features: 50,
            min_registered_support: 3,
            model_fit: Some(RadialBiasOptions::default()),
            borrow_reconstruction_lens: Some(BorrowLens::default()),
            lens_refit_on_model_failure: true,
            lens_refit_without_joint: false,
            accuracy: AccuracyOptions::default(),
        }
    }
}

/// The photo to localize, decoded and at working resolution.
#[derive(Clone, Debug)]
pub struct QueryPhoto<'a> {
    pub image: &'a GrayImage,
    /// `working = original * scale` (≤ 1): results are reported at the original size.
    pub scale: f64,
    pub original_width: u32,
    pub original_height: u32,
    /// A focal length prior (EXIF or the caller), in working pixels.
    pub focal_prior: Option<f64>,
    /// Intrinsics the caller knows (phones' AR frameworks), at working
    /// resolution; `None` is the paper's 7-parameter camera.
    pub intrinsics: Option<Intrinsics>,
    /// Where the phone said it was (the photo's EXIF GPS), if it did.
    pub gps: Option<crate::engine::geometry::geo::GpsFix>,
    /// Where the caller says the photo was taken; the EXIF GPS stands in
    /// when `None` ([`QueryPhoto::effective_hint`]).
    pub hint: Option<PositionHint>,
}

impl QueryPhoto<'_> {
    /// The caller's hint, or one made of the photo's EXIF GPS: its
    /// horizontal error times 3 where it states one, at least
    /// [`PositionHint::MIN_GPS_RADIUS_M`], and [`PositionHint::GPS_RADIUS_M`]
    /// where it does not.
    pub fn effective_hint(&self) -> Option<PositionHint> {
        self.hint.or_else(|| {
            let g = self.gps?;
            Some(PositionHint {
                latitude_deg: g.latitude_deg,
                longitude_deg: g.longitude_deg,
                radius_m: g.horizontal_error_m.map_or(PositionHint::GPS_RADIUS_M, |e| {
                    (3.0 * e).max(PositionHint::MIN_GPS_RADIUS_M)
                }),
                from_gps: true,
            })
        })
    }
}

/// A position hint (issue 21): retrieval searches only the geo-referenced
/// locations within `radius_m` of it (a location without a geo reference is
/// searched only when no caller's hint narrows the search: a hint made of
/// the photo's EXIF GPS leaves such locations in), none near is the
/// rejection `no-location-near-hint` before any feature is extracted, and
/// an accepted camera farther from it than `radius_m` plus its stated
/// position accuracy is refused (`far-from-hint`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionHint {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub radius_m: f64,
    /// Made of the photo's EXIF GPS rather than given by the caller.
    pub from_gps: bool,
}

impl PositionHint {
    /// The radius of a hint made of an EXIF GPS fix that states no error:
    /// a phone's fix in a city street is seldom more than 50 m off, and a
    /// hint too tight would refuse right cameras.
    pub const GPS_RADIUS_M: f64 = 200.0;
    /// The least radius of a hint made of an EXIF GPS fix.
    pub const MIN_GPS_RADIUS_M: f64 = 50.0;

    pub fn geodetic(&self) -> crate::engine::geometry::geo::Geodetic {
        crate::engine::geometry::geo::Geodetic::new(self.latitude_deg, self.longitude_deg, 0.0)
    }

    /// A caller's hint, checked: latitude within ±90°, longitude within
    /// ±180°, a positive finite radius.
    pub fn new(latitude_deg: f64, longitude_deg: f64, radius_m: f64) -> Result<Self, String> {
        if not_at_most(latitude_deg.abs(), 90.0) {
            return Err(format!("the hint's latitude {latitude_deg} is not within ±90°"));
        }
        if not_at_most(longitude_deg.abs(), 180.0) {
            return Err(format!(
                "the hint's longitude {longitude_deg} is not within ±180°"
            ));
        }
        if !(radius_m > 0.0 && radius_m.is_finite()) {
            return Err(format!(
                "the hint's radius {radius_m} m is not a positive number of metres"
            ));
        }
        Ok(Self {
            latitude_deg,
            longitude_deg,
            radius_m,
            from_gps: false,
        })
    }
}

/// What to search.
#[derive(Clone, Debug, Default)]
pub struct Scope {
    /// Only this site (index into [`Sites::sites`]); `None`: every site votes.
    pub site: Option<usize>,
    /// Photos the retrieval must ignore (the query itself in a leave-one-out evaluation).
    pub exclude: Vec<PhotoId>,
}

/// The clock-free environment of one run: a deadline, a stopwatch for the
/// stage timings, and a progress callback called as each stage begins.
pub struct Env<'a> {
    pub deadline: &'a dyn Deadline,
    pub stopwatch: &'a dyn Stopwatch,
    pub progress: &'a dyn Fn(Stage),
}

/// The deadline expired before a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("interrupted at {stage:?} (time limit or shutdown)")]
pub struct Interrupted {
    pub stage: Stage,
}

/// What happened on the way, for evaluations and logs (the result is the contract).
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub query_features: usize,
    /// The selected support photos (site, photo) and their match counts.
    pub selected: Vec<(SupportRef, usize)>,
    pub site: Option<usize>,
    /// Query–support pairs that passed geometric verification, and their inliers.
    pub query_pairs_verified: usize,
    pub query_pair_inliers: usize,
    /// Verified support–support pairs among the selected photos.
    pub support_pairs: usize,
    pub registered_views: usize,
    pub reconstruction_rms_px: Option<f64>,
    /// The reconstruction's lens test on the query (`Reconstruction::radial_rms_gain`).
    pub reconstruction_radial_gain: Option<f64>,
    /// The calibration took the reconstruction's lens
    /// (`calibrate::with_borrowed_lens`): its gain.
    pub borrowed_lens_gain: Option<f64>,
    /// The reconstruction's principal point test on the query
    /// (`Reconstruction::principal_point_tests`).
    pub reconstruction_principal_point: Option<crate::engine::sfm::PrincipalPointTest>,
    pub query_in_gamma: Option<Camera>,
    pub correspondences: usize,
    /// Where the correspondences' points came from.
    pub points: Option<PointStats>,
    /// The free calibration's focal standard deviation, as a share of it.
    pub free_focal_std: Option<f64>,
    /// The calibrated camera C_X (working resolution), validated or not.
    pub calibrated: Option<Camera>,
    pub calibration: Option<CalibrationSummary>,
    /// The refinement against the support cameras: what it did, or why the
    /// calibration's camera was kept (`None`: not run).
    pub joint: Option<Result<BundleReport, JointError>>,
    pub validation: Option<ValidationSummary>,
    /// The calibrated camera's radial residual structure over its inliers.
    pub radial_bias: Option<RadialBias>,
    /// The model check refused the pinhole and a lens was refitted
    /// (`PipelineOptions::lens_refit_on_model_failure`): whether the refit
    /// passed it (and replaced the calibration).
    pub lens_refit: Option<bool>,
    /// The calibrated camera's uncertainty from its inliers, unscaled
    /// (`optim::pose_uncertainty`).
    pub uncertainty: Option<crate::engine::optim::PoseUncertainty>,
}

#[derive(Clone, Debug)]
pub struct CalibrationSummary {
    pub inliers: usize,
    pub iterations: usize,
    pub reprojection_rms_px: f64,
    /// The calibration's own focal length (working pixels) when the
    /// reconstruction's replaced it (`CalibrationOptions::reconstruction_focal_gap`).
    pub replaced_focal: Option<f64>,
    /// The calibration's lens test (`Calibration::radial_rms_gain`).
    pub radial_rms_gain: Option<f64>,
    /// `Calibration::principal_point_shift`.
    pub principal_point_shift: Option<f64>,
    /// `Calibration::free_principal_point`.
    pub free_principal_point: Option<[f64; 2]>,
    /// `Calibration::tangential_rms_gain`.
    pub tangential_rms_gain: Option<f64>,
    /// `Calibration::radial_robust_gain`.
    pub radial_robust_gain: Option<f64>,
    /// `Calibration::lens_sensitivity`.
    pub lens_sensitivity: Option<crate::engine::calibrate::LensSensitivity>,
}

#[derive(Clone, Debug)]
pub struct ValidationSummary {
    pub centre_inliers: usize,
    pub centre_rms: f64,
    pub position_gap: f64,
    /// B_X mapped into the mesh frame (working resolution).
    pub mapped_query: Camera,
}

/// The result (README.md, "The result JSON") and the trace.
#[derive(Clone, Debug)]
pub struct Localization {
    pub result: LocalizationResult,
    pub trace: Trace,
}

struct Clock<'a> {
    stopwatch: &'a dyn Stopwatch,
    start: f64,
    timings: Timings,
}

impl Trace {
    /// One line for logs and reports.
    pub fn summary(&self) -> String {
        let matches: usize = self.selected.iter().map(|(_, n)| n).sum();
        format!(
            "{} features; {} selected ({} matches); {} query pairs verified ({} inliers), {} support pairs; {} views registered; {} 2D–3D{}{}{}{}{}{}",
            self.query_features,
            self.selected.len(),
            matches,
            self.query_pairs_verified,
            self.query_pair_inliers,
            self.support_pairs,
            self.registered_views,
            self.correspondences,
            self.points
                .as_ref()
                .filter(|p| p.triangulated + p.dropped > 0)
                .map(|p| format!(" ({} triangulated, {} dropped)", p.triangulated, p.dropped))
                .unwrap_or_default(),
            self.calibration
                .as_ref()
                .map(|c| format!(
                    ", {} inliers at {:.2} px, focal std {:.2} %{}",
                    c.inliers,
                    c.reprojection_rms_px,
                    100.0 * self.free_focal_std.unwrap_or(f64::NAN),
                    if c.replaced_focal.is_some() {
                        " (reconstruction's focal)"
                    } else {
                        ""
                    }
                ))
                .unwrap_or_default(),
            match (&self.query_in_gamma, &self.calibrated, self.calibration.as_ref()) {
                (Some(b), Some(c), Some(summary)) => {
                    // Principal points as offsets from the image centre, in
                    // per cent of the longer side.
                    let offset = |k: &crate::engine::geometry::Intrinsics| {
                        let size = k.width.max(k.height).max(1) as f64 / 100.0;
                        format!(
                            "({:+.1}, {:+.1}) %",
                            (k.cx - k.width as f64 / 2.0) / size,
                            (k.cy - k.height as f64 / 2.0) / size
                        )
                    };
                    let test = self.reconstruction_principal_point.map_or(String::new(), |t| {
                        format!(
                            " (freed {:.2} % ± {:.2} %, {})",
                            100.0 * t.offset,
                            100.0 * t.std.unwrap_or(f64::NAN),
                            if t.kept { "kept" } else { "centred" }
                        )
                    });
                    let free = summary.free_principal_point.map_or(String::new(), |[x, y]| {
                        let size = c.intrinsics.width.max(c.intrinsics.height).max(1) as f64 / 100.0;
                        format!(
                            " (freed ({:+.1}, {:+.1}) %)",
                            (x - c.intrinsics.width as f64 / 2.0) / size,
                            (y - c.intrinsics.height as f64 / 2.0) / size
                        )
                    });
                    format!(
                        "; focal: calibration {:.1}, reconstruction {:.1} ({:+.1} %); principal point: calibration {}{}, reconstruction {}{}, shift {:.2} %",
                        summary.replaced_focal.unwrap_or(c.intrinsics.fx),
                        b.intrinsics.fx,
                        100.0 * (summary.replaced_focal.unwrap_or(c.intrinsics.fx) / b.intrinsics.fx - 1.0),
                        offset(&c.intrinsics),
                        free,
                        offset(&b.intrinsics),
                        test,
                        100.0 * summary.principal_point_shift.unwrap_or(f64::NAN)
                    )
                }
                _ => String::new(),
            },
            {
                let lens = |g: Option<f64>| g.map_or("–".to_string(), |g| format!("{:.0} %", 100.0 * g));
                let cal = self.calibration.as_ref().and_then(|c| c.radial_rms_gain);
                if cal.is_some() || self.reconstruction_radial_gain.is_some() {
                    format!(
                        "; lens gain: calibration {} (on all {}{}){}, reconstruction {}",
                        lens(cal),
                        lens(self.calibration.as_ref().and_then(|c| c.radial_robust_gain)),
                        self.calibration.as_ref().and_then(|c| c.lens_sensitivity).map_or(
                            String::new(),
                            |s| format!(
                                "; freed, centre {:.1} % and focal {:+.1} %",
                                100.0 * s.centre_shift,
                                100.0 * s.focal_change
                            )
                        ),
                        self.calibration
                            .as_ref()
                            .and_then(|c| c.tangential_rms_gain)
                            .map_or(String::new(), |g| format!(" (tangential {:.1} %)", 100.0 * g))
                            + &self.borrowed_lens_gain.map_or(String::new(), |g| format!(
                                " (the reconstruction's lens taken, gain {:.1} %)",
                                100.0 * g
                            )),
                        lens(self.reconstruction_radial_gain)
                    )
                } else {
                    String::new()
                }
            },
            match &self.joint {
                Some(Ok(r)) => format!(
                    "; refined on the support cameras, {:.2} → {:.2} px over {} points",
                    r.initial_rms_px, r.final_rms_px, r.num_points
                ),
                Some(Err(e)) => format!("; not refined on the support cameras: {e}"),
                None => String::new(),
            },
            self.radial_bias
                .as_ref()
                .map(|b| format!(
                    "; {}radial bias {:.2} px, {:.0} % of the RMS (ring {}; rings {})",
                    match self.lens_refit {
                        Some(true) => "the pinhole refused by the model check, refitted with a lens: ",
                        Some(false) => "the pinhole refused by the model check, a lens refit refused too: ",
                        None => "",
                    },
                    b.worst_px,
                    100.0 * b.share(),
                    b.worst_ring + 1,
                    b.rings
                        .iter()
                        .map(|(m, n)| format!("{m:+.2}/{n}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                ))
                .unwrap_or_default()
                + &self
                    .calibrated
                    .as_ref()
                    .filter(|c| !c.intrinsics.distortion.is_zero())
                    .map_or(String::new(), |c| {
                        let d = &c.intrinsics.distortion;
                        format!(
                            "; lens k1 {:+.4}, k2 {:+.4}, p1 {:+.5}, p2 {:+.5}",
                            d.k1, d.k2, d.p1, d.p2
                        )
                    })
                + &self.validation.as_ref().map_or(String::new(), |v| format!(
                    "; validation: {} support centres at {:.3e} RMS, the two query centres {:.3e} apart",
                    v.centre_inliers, v.centre_rms, v.position_gap
                ))
                + &self.uncertainty.map_or(String::new(), |u| format!(
                    "; uncertainty: centre {:.3e}, rotation {:.4}°, focal {:.3} %",
                    u.position,
                    u.rotation_deg,
                    100.0 * u.focal_rel.unwrap_or(f64::NAN)
                ))
        )
    }
}

impl<'a> Clock<'a> {
    fn new(stopwatch: &'a dyn Stopwatch) -> Self {
        Self {
            stopwatch,
            start: stopwatch.elapsed_ms(),
            timings: Timings::default(),
        }
    }

    fn now(&self) -> f64 {
        self.stopwatch.elapsed_ms()
    }

    fn record(&mut self, stage: Stage, since: f64) {
        let ms = (self.now() - since).max(0.0).round() as u64;
        match stage {
            Stage::Retrieval => self.timings.retrieval += ms,
            Stage::Reconstruction => self.timings.reconstruction += ms,
            Stage::Calibration => self.timings.calibration += ms,
            Stage::Validation => self.timings.validation += ms,
        }
    }

    fn finish(mut self) -> Timings {
        self.timings.total = (self.now() - self.start).max(0.0).round() as u64;
        self.timings
    }
}

/// A seed per purpose, so adding one random draw does not shift the others.
fn rng_for(seed: u64, purpose: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ purpose.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Localize one photo on the loaded sites.
pub fn localize(
    query: &QueryPhoto,
    sites: &Sites,
    scope: &Scope,
    options: &PipelineOptions,
    seed: u64,
    env: &Env,
) -> Result<Localization, Interrupted> {
    let mut clock = Clock::new(env.stopwatch);
    let mut trace = Trace::default();
    let check = |stage: Stage| {
        if env.deadline.expired() {
            Err(Interrupted { stage })
        } else {
            Ok(())
        }
    };
    let reject =
        |clock: Clock, trace: Trace, location: Option<String>, code: RejectionCode, reason: String| {
            let mut result = LocalizationResult::rejected(location, code, reason);
            result.timings_ms = clock.finish();
            // The chosen site's frame, once there is one.
            if let Some(site) = trace.site.map(|i| &sites.sites[i]) {
                (result.units, result.frame) = (Some(site.units()), Some(site.frame()));
            }
            Localization { result, trace }
        };

    // 1. Retrieval.
    (env.progress)(Stage::Retrieval);
    let t = clock.now();
    // A hint narrows the search to the geo-referenced sites near it, before
    // any feature is extracted.
    let hint = query.effective_hint();
    let mut far_sites: Vec<usize> = Vec::new();
    if let Some(h) = &hint {
        let near: Vec<bool> = sites
            .sites
            .iter()
            .map(|s| match s.distance_to_hint_m(h) {
                Some(d) => d <= h.radius_m,
                // A location without a geo reference cannot be placed: a
                // caller's hint leaves it out, a photo's own GPS does not
                // (most phone photos carry one, most locations are in SfM
                // units).
                None => h.from_gps,
            })
            .collect();
        far_sites = (0..near.len()).filter(|&i| !near[i]).collect();
        if !near.iter().any(|&n| n) {
            clock.record(Stage::Retrieval, t);
            let reason = format!(
                "no geo-referenced location lies within {:.0} m of the {} ({:.6}°, {:.6}°)",
                h.radius_m,
                if h.from_gps {
                    "photo's GPS position"
                } else {
                    "position hint"
                },
                h.latitude_deg,
                h.longitude_deg
            );
            return Ok(reject(
                clock,
                trace,
                None,
                RejectionCode::NoLocationNearHint,
                reason,
            ));
        }
    }
    let features = extract_sift(query.image, &options.sift);
    trace.query_features = features.len();
    if features.len() < options.min_query_features {
        clock.record(Stage::Retrieval, t);
        let reason = format!(
            "the photo has {} SIFT features; at least {} are needed (blank, blurred or tiny?)",
            features.len(),
            options.min_query_features
        );
        return Ok(reject(clock, trace, None, RejectionCode::TooFewFeatures, reason));
    }
    check(Stage::Retrieval)?;
    let mut exclude = scope.exclude.clone();
    if let Some(site) = scope.site {
        exclude.extend(sites.photos_outside(site));
    }
    if !far_sites.is_empty() {
        exclude.extend(sites.photos_of_sites(|s| far_sites.contains(&s)));
    }
    let Some(index) = &sites.index else {
        clock.record(Stage::Retrieval, t);
        let reason = "no location is loaded".to_string();
        return Ok(reject(
            clock,
            trace,
            None,
            RejectionCode::NoLocationLoaded,
            reason,
        ));
    };
    let support_descriptors = |id: PhotoId| -> Option<&[crate::engine::features::Descriptor]> {
        let r = sites.support_of(id)?;
        Some(&sites.sites[r.site].support.photos[r.photo].features.descriptors)
    };
    // Re-ranked by exact matching of the strongest features; the selected
    // photos' full matches come back with the selection.
    let selection = index.select_matched(
        &features.descriptors,
        &exclude,
        &options.selection,
        &options.rerank,
        &support_descriptors,
    );
    let mut matches_by_photo: HashMap<PhotoId, Vec<Match>> = selection.matches.iter().cloned().collect();
    clock.record(Stage::Retrieval, t);
    let selected = match &selection.decision {
        Ok(selected) => selected,
        Err(reason) => {
            let location = selection
                .votes
                .first()
                .and_then(|(l, _)| index.location_name(*l))
                .map(str::to_owned);
            let code = match reason {
                RejectionReason::EmptyIndex => RejectionCode::EmptyIndex,
                RejectionReason::NoSimilarPhoto => RejectionCode::NoSimilarPhoto,
                RejectionReason::TooFewSimilar { .. } => RejectionCode::TooFewSimilar,
            };
            return Ok(reject(clock, trace, location, code, reason.to_string()));
        }
    };
    let site_index = match sites.find(&selected.location_name) {
        Some(s) => s,
        None => {
            let reason = format!("location {:?} is indexed but not loaded", selected.location_name);
            return Ok(reject(
                clock,
                trace,
                None,
                RejectionCode::LocationNotLoaded,
                reason,
            ));
        }
    };
    let site = &sites.sites[site_index];
    trace.site = Some(site_index);
    let location = Some(site.name.clone());
    let mut chosen: Vec<(usize, Vec<Match>)> = Vec::new();
    for candidate in &selected.photos {
        let Some(r) = sites.support_of(candidate.photo) else {
            continue;
        };
        if r.site != site_index {
            continue;
        }
        let matches = matches_by_photo.remove(&candidate.photo).unwrap_or_else(|| {
            let support = &site.support.photos[r.photo];
            match_descriptors_serial(&features, &support.features, &options.matching)
        });
        trace.selected.push((r, matches.len()));
        chosen.push((r.photo, matches));
    }
    check(Stage::Reconstruction)?;

    // 2. Reconstruction.
    (env.progress)(Stage::Reconstruction);
    let t = clock.now();
    let (width, height) = (query.image.width() as u32, query.image.height() as u32);
    let mut views = Vec::with_capacity(chosen.len() + 1);
    views.push(SfmView {
        keypoints: &features.keypoints,
        width,
        height,
        intrinsics: query.intrinsics,
        focal_prior: query.focal_prior,
    });
    for (j, _) in &chosen {
        let photo = &site.support.photos[*j];
        views.push(SfmView {
            keypoints: &photo.features.keypoints,
            width: photo.camera.intrinsics.width,
            height: photo.camera.intrinsics.height,
            intrinsics: Some(photo.camera.intrinsics),
            focal_prior: None,
        });
    }
    // Query–support pairs: verified now (fundamental or essential matrix).
    let query_pairs: Vec<Option<VerifiedPair>> = chosen
        .par_iter()
        .enumerate()
        .map(|(i, (_, matches))| {
            let pair = ViewPair {
                a: 0,
                b: i + 1,
                matches: matches.iter().map(|m| (m.query, m.train)).collect(),
            };
            let mut rng = rng_for(seed, 1000 + i as u64);
            verify_pair(
                &views[0],
                &views[i + 1],
                &pair,
                &options.verify,
                &mut rng,
                env.deadline,
            )
        })
        .collect();
    // Support–support pairs: verified when the location was indexed.
    let mut pairs: Vec<VerifiedPair> = query_pairs.iter().flatten().cloned().collect();
    for (ia, (ja, _)) in chosen.iter().enumerate() {
        for (ib, (jb, _)) in chosen.iter().enumerate().skip(ia + 1) {
            if let Some(p) = site.verified_pair(*ja as u32, *jb as u32, ia + 1, ib + 1) {
                pairs.push(p);
            }
        }
    }
    trace.query_pairs_verified = query_pairs.iter().flatten().count();
    trace.query_pair_inliers = query_pairs.iter().flatten().map(|p| p.inliers.len()).sum();
    trace.support_pairs = pairs.len() - trace.query_pairs_verified;
    check(Stage::Reconstruction)?;
    let mut rng = rng_for(seed, 2);
    let reconstruction = reconstruct_around(&views, &pairs, 0, &options.sfm, &mut rng, env.deadline);
    clock.record(Stage::Reconstruction, t);
    check(Stage::Reconstruction)?;
    let reconstruction: Reconstruction = match reconstruction {
        Ok(r) => r,
        Err(e) => {
            let reason = format!("local structure from motion failed: {e}");
            return Ok(reject(
                clock,
                trace,
                location,
                RejectionCode::ReconstructionFailed,
                reason,
            ));
        }
    };
    trace.registered_views = reconstruction.cameras.iter().flatten().count();
    trace.reconstruction_rms_px = Some(reconstruction.reprojection_rms_px);
    trace.reconstruction_radial_gain = reconstruction.radial_rms_gain.first().copied().flatten();
    trace.reconstruction_principal_point = reconstruction.principal_point_tests.first().copied().flatten();
    let Some(query_in_gamma) = reconstruction.cameras[0] else {
        let reason = format!(
            "the photo could not be registered in the local reconstruction of {} support photos ({} registered)",
            chosen.len(),
            trace.registered_views
        );
        return Ok(reject(
            clock,
            trace,
            location,
            RejectionCode::QueryNotRegistered,
            reason,
        ));
    };
    trace.query_in_gamma = Some(query_in_gamma);
    let support_cameras: Vec<(Camera, Camera)> = chosen
        .iter()
        .enumerate()
        .filter_map(|(i, (j, _))| reconstruction.cameras[i + 1].map(|b| (b, site.support.photos[*j].camera)))
        .collect();
    if support_cameras.len() < options.min_registered_support {
        let reason = format!(
            "only {} support photo(s) registered with the photo in the local reconstruction; {} needed",
            support_cameras.len(),
            options.min_registered_support
        );
        return Ok(reject(
            clock,
            trace,
            location,
            RejectionCode::TooFewRegisteredSupport,
            reason,
        ));
    }

    // 3. Calibration: the verified query–support matches (the 2D–2D matches A)
    // lifted onto the mesh through the support cameras, or triangulated from
    // the selected support cameras where the verified support–support matches
    // track a feature through several of them (only selected photos: a
    // left-out photo never lends its camera).
    (env.progress)(Stage::Calibration);
    let t = clock.now();
    let support_views: Vec<SupportView> = chosen
        .iter()
        .map(|(j, _)| {
            let photo = &site.support.photos[*j];
            SupportView {
                camera: &photo.camera,
                keypoints: &photo.features.keypoints,
                points_in_world: &photo.points_in_world,
            }
        })
        .collect();
    let query_matches: Vec<&[(u32, u32)]> = query_pairs
        .iter()
        .map(|p| p.as_ref().map_or(&[][..], |p| &p.inliers[..]))
        .collect();
    // The support pairs of the reconstruction, views 1.. being `chosen` 0..
    let support_matches: Vec<ViewMatches> = pairs
        .iter()
        .filter(|p| p.a > 0 && p.b > 0)
        .map(|p| ViewMatches {
            a: p.a - 1,
            b: p.b - 1,
            matches: &p.inliers,
        })
        .collect();
    let (corr, point_stats) = correspondences_from_matches(
        &features.keypoints,
        &support_views,
        &query_matches,
        &support_matches,
        &options.calibration.points,
    );
    trace.points = Some(point_stats);
    trace.correspondences = corr.len();
    let mut rng = rng_for(seed, 3);
    let calibration = calibrate(
        &corr,
        &site.caster,
        width,
        height,
        query.intrinsics.as_ref(),
        query.focal_prior,
        &options.calibration,
        &mut rng,
        env.deadline,
    );
    clock.record(Stage::Calibration, t);
    check(Stage::Calibration)?;
    let calibration: Calibration = match calibration {
        Ok(c) => c,
        Err(e) => {
            let reason = format!("no camera from {} 2D–3D correspondences: {e}", corr.len());
            return Ok(reject(clock, trace, location, RejectionCode::NoCamera, reason));
        }
    };
    // The focal-length check and the refinement below count as calibration.
    let t = clock.now();
    // A pinhole calibration of a photo whose reconstruction found a lens
    // clearly: the mesh's correspondences may sit at the photo's centre,
    // where a lens barely shows, while the reconstruction's features cover
    // it all. The calibration takes that lens where it explains its own
    // correspondences better; the model check below judges it on them.
    let mut lens_borrowed = false;
    let calibration = match options.borrow_reconstruction_lens {
        Some(borrow)
            if query.intrinsics.is_none()
                && trace
                    .reconstruction_radial_gain
                    .is_some_and(|g| g >= borrow.min_reconstruction_gain) =>
        {
            match crate::engine::calibrate::with_borrowed_lens(
                &calibration,
                &corr,
                query_in_gamma.intrinsics.distortion,
                &options.calibration,
            ) {
                Some((borrowed, gain))
                    if (borrowed.camera.intrinsics.fx / query_in_gamma.intrinsics.fx - 1.0).abs()
                        <= borrow.max_focal_gap =>
                {
                    lens_borrowed = true;
                    trace.borrowed_lens_gain = Some(gain);
                    borrowed
                }
                _ => calibration,
            }
        }
        _ => calibration,
    };
    let free_focal = calibration.camera.intrinsics.fx;
    let principal_point_shift = calibration.principal_point_shift;
    let focal_std = crate::engine::optim::abs_pose::focal_std(
        &calibration.camera,
        &corr.pixels,
        &corr.points,
        Some(&calibration.inliers),
    )
    .map(|s| s / free_focal);
    trace.free_focal_std = focal_std;
    let calibration = match (query.intrinsics, options.calibration.reconstruction_focal_gap) {
        (None, Some(gap))
            if focal_std.is_none_or(|s| s >= options.calibration.reconstruction_focal_min_std) =>
        {
            with_reconstruction_focal(
                calibration,
                &query_in_gamma,
                gap,
                &corr,
                &site.caster,
                (width, height),
                &options.calibration,
                seed,
                env.deadline,
            )
        }
        _ => calibration,
    };
    let mut focal_borrowed = calibration.camera.intrinsics.fx != free_focal;
    // The calibrated camera and its inliers' points refined against the
    // fixed support cameras, where those agree with their own matches
    // (`calibrate::joint`). The focal length moves with it only when it is
    // the calibration's own: a borrowed one was checked as it is.
    let mut calibration = calibration;
    if let Some(joint) = &options.calibration.joint {
        let support: Vec<&Camera> = support_views.iter().map(|v| v.camera).collect();
        let refined = refine_with_support_rays(
            &calibration.camera,
            &corr,
            &calibration.inliers,
            &support,
            query.intrinsics.is_none() && !focal_borrowed,
            // k1 moves with it where the calibration found a lens.
            query.intrinsics.is_none() && !calibration.camera.intrinsics.distortion.is_zero(),
            joint,
            env.deadline,
        );
        if let Ok(r) = &refined {
            calibration.camera = r.camera;
        }
        trace.joint = Some(refined.map(|r| r.report));
    }
    clock.record(Stage::Calibration, t);
    check(Stage::Calibration)?;
    trace.calibrated = Some(calibration.camera);
    trace.calibration = Some(CalibrationSummary {
        inliers: calibration.inliers.len(),
        iterations: calibration.iterations,
        reprojection_rms_px: calibration.reprojection_rms_px,
        replaced_focal: focal_borrowed.then_some(free_focal),
        radial_rms_gain: calibration.radial_rms_gain,
        principal_point_shift,
        free_principal_point: calibration.free_principal_point,
        tangential_rms_gain: calibration.tangential_rms_gain,
        radial_robust_gain: calibration.radial_robust_gain,
        lens_sensitivity: calibration.lens_sensitivity,
    });

    // 4. Validation.
    (env.progress)(Stage::Validation);
    let t = clock.now();
    let bias_of = |c: &Calibration| {
        options.model_fit.as_ref().map(|o| {
            let b = radial_bias(&c.camera, &corr.pixels, &corr.points, &c.inliers, o);
            (b.fits(o), b)
        })
    };
    let mut bias = bias_of(&calibration);
    // Only where the support cameras agree with their own matches (the
    // refinement on them ran): on fountain, whose support poses reproject
    // to 2 px, the refit's lens chased their errors (`gail eval` at
    // `distort:-0.12` and `-0.2`: one more camera accepted each, both
    // wrong); on sceaux at `distort:-0.05` it took 7 refused photos to
    // right cameras.
    let supports_agree = matches!(trace.joint, Some(Ok(_)));
    if matches!(bias, Some((false, _)))
        && options.lens_refit_on_model_failure
        && (supports_agree || options.lens_refit_without_joint)
        && query.intrinsics.is_none()
        && let Some(refit) = crate::engine::calibrate::with_lens_refit(
            &calibration,
            &corr,
            width,
            height,
            &options.calibration,
        )
    {
        let refit_bias = bias_of(&refit);
        trace.lens_refit = Some(refit_bias.as_ref().is_some_and(|(fits, _)| *fits));
        if let Some((true, _)) = &refit_bias {
            calibration = refit;
            bias = refit_bias;
            focal_borrowed = false;
            lens_borrowed = false;
            trace.calibrated = Some(calibration.camera);
        }
    }
    trace.radial_bias = bias.as_ref().map(|(_, b)| b.clone());
    trace.uncertainty = crate::engine::optim::pose_uncertainty(
        &calibration.camera,
        &corr.pixels,
        &corr.points,
        Some(&calibration.inliers),
        query.intrinsics.is_none(),
        query.intrinsics.is_none() && calibration.principal_point_free,
    );
    if let Some((false, b)) = &bias {
        clock.record(Stage::Validation, t);
        let o = options.model_fit.as_ref().expect("checked");
        let structure = match (b.share() <= o.max_bias_share, b.significant_ring(o)) {
            (true, Some((ring, z))) => format!(
                "{:+.2} px mean along the radius in ring {} of {} over {} inliers, {:.0} % of their {:.2} px RMS and {:.1} standard errors, at most {:.1} beyond {:.0} %",
                b.rings[ring].0,
                ring + 1,
                b.rings.len(),
                b.rings[ring].1,
                100.0 * b.rings[ring].0.abs() / b.rms_px,
                b.rms_px,
                z,
                o.significance.map_or(f64::INFINITY, |s| s.max_bias_z),
                o.significance.map_or(0.0, |s| 100.0 * s.significant_share),
            ),
            _ => format!(
                "{:+.2} px mean along the radius in ring {} of {}, {:.0} % of their {:.2} px RMS, at most {:.0} %",
                b.rings[b.worst_ring].0,
                b.worst_ring + 1,
                b.rings.len(),
                100.0 * b.share(),
                b.rms_px,
                100.0 * o.max_bias_share
            ),
        };
        let reason = format!(
            "the calibrated camera's model does not explain its {} inliers: their residuals keep a radial structure ({structure}); a lens distortion the model lacks?",
            calibration.inliers.len(),
        );
        return Ok(reject(
            clock,
            trace,
            location,
            RejectionCode::LensModelMisfit,
            reason,
        ));
    }
    let mut rng = rng_for(seed, 4);
    let validation = validate(
        &support_cameras,
        &query_in_gamma,
        &calibration.camera,
        &site.caster,
        &options.validation,
        &mut rng,
    );
    clock.record(Stage::Validation, t);
    let validation: Validation = match validation {
        Ok(v) => v,
        // The validation words its own refusal of the camera model.
        Err(e @ ValidationError::PrincipalPointDisagreement { .. }) => {
            let code = RejectionCode::PrincipalPointDisagreement;
            return Ok(reject(clock, trace, location, code, e.to_string()));
        }
        Err(e) => {
            let reason = format!("the reconstruction cannot be aligned with the support cameras: {e}");
            return Ok(reject(clock, trace, location, RejectionCode::NoAlignment, reason));
        }
    };
    trace.validation = Some(ValidationSummary {
        centre_inliers: validation.centre_inliers,
        centre_rms: validation.centre_rms,
        position_gap: validation.position_gap,
        mapped_query: validation.mapped_query,
    });
    let metrics = validation.metrics;
    let camera = calibration.camera.scaled(1.0 / query.scale);
    let focal_source = if query.intrinsics.is_some() {
        FocalSource::Known
    } else if focal_borrowed {
        FocalSource::Reconstruction
    } else {
        FocalSource::Calibration
    };
    let known = query.intrinsics.is_some();
    let from_calibration = |free: bool| match (known, free) {
        (true, _) => ParameterSource::Known,
        (false, true) => ParameterSource::Calibration,
        (false, false) => ParameterSource::Prior,
    };
    let sources = ModelSources {
        principal_point: from_calibration(calibration.principal_point_free),
        distortion: if lens_borrowed {
            ParameterSource::Reconstruction
        } else {
            from_calibration(!calibration.camera.intrinsics.distortion.is_zero())
        },
    };
    let camera_result = camera_result(&camera, Some(focal_source), Some(sources));
    let validation_result = ValidationResult {
        e_xor: metrics.e_xor,
        e_ssd: metrics.e_ssd,
        passed: metrics.passed,
    };
    let timings = clock.finish();
    let quality = trace.uncertainty.map(|u| {
        let a = &options.accuracy;
        let scale = if query.intrinsics.is_some() {
            site.accuracy_known_intrinsics
        } else {
            site.accuracy
        };
        let position_accuracy = scale.position
            * (a.position_factor * u.position)
                .hypot(a.support_share * validation.centre_rms)
                .hypot(a.gap_share * validation.position_gap);
        Quality {
            position_accuracy,
            // Metres where the frame is metric or geo-referenced (its scale known).
            position_accuracy_m: match (&site.geo, site.units()) {
                (Some(g), _) => Some(position_accuracy * g.metres_per_unit),
                (None, Units::M) => Some(position_accuracy),
                (None, Units::Sfm) => None,
            },
            rotation_accuracy_deg: scale.rotation * a.rotation_factor * u.rotation_deg,
            focal_accuracy_pct: u.focal_rel.map(|f| 100.0 * a.focal_factor * f),
            inliers: calibration.inliers.len(),
            correspondences: corr.len(),
            inlier_rms_px: calibration.reprojection_rms_px / query.scale,
            max_e_xor: options.validation.thresholds.max_e_xor,
            max_e_ssd: options.validation.thresholds.max_e_ssd,
        }
    });
    // A camera farther from the hint than its radius and the camera's own
    // accuracy contradicts the caller (or the photo's GPS).
    let hint_distance_m = match (&hint, &site.geo) {
        (Some(h), Some(geo)) => {
            let centre = geo.ecef_of(&camera.position());
            let enu = crate::engine::geometry::geo::enu_from_ecef_point(&h.geodetic(), &centre);
            Some((h, enu.x.hypot(enu.y)))
        }
        _ => None,
    };
    if metrics.passed
        && let Some((h, d)) = hint_distance_m
    {
        let accuracy_m = quality
            .as_ref()
            .and_then(|q| q.position_accuracy_m)
            .unwrap_or(0.0);
        if d > h.radius_m + accuracy_m {
            let reason = format!(
                "the verified camera stands {d:.0} m from the {} ({:.0} m radius, its own accuracy {accuracy_m:.1} m)",
                if h.from_gps {
                    "photo's GPS position"
                } else {
                    "position hint"
                },
                h.radius_m
            );
            let mut result = LocalizationResult::rejected(location, RejectionCode::FarFromHint, reason);
            result.timings_ms = timings;
            (result.units, result.frame) = (Some(site.units()), Some(site.frame()));
            result.validation = Some(validation_result);
            return Ok(Localization { result, trace });
        }
    }
    let result = if metrics.passed {
        LocalizationResult {
            quality,
            status: Status::Accepted,
            location,
            stage: None,
            reason: None,
            code: None,
            units: Some(site.units()),
            frame: Some(site.frame()),
            geopose: site.geo.as_ref().map(|g| geopose(&camera, g)),
            camera: Some(camera_result),
            validation: Some(validation_result),
            timings_ms: timings,
        }
    } else {
        let thresholds = &options.validation.thresholds;
        let mut why = Vec::new();
        let maps_disagree = !(metrics.e_xor <= thresholds.max_e_xor && metrics.e_ssd <= thresholds.max_e_ssd);
        if metrics.e_xor > thresholds.max_e_xor {
            why.push(format!("E_XOR {:.3} > {}", metrics.e_xor, thresholds.max_e_xor));
        }
        if metrics.e_ssd > thresholds.max_e_ssd {
            why.push(format!("E_SSD {:.4} > {}", metrics.e_ssd, thresholds.max_e_ssd));
        }
        if let Some(a) = &options.validation.agreement {
            let ratio = validation.position_gap / validation.scene_depth;
            if validation.rotation_gap_deg > a.max_rotation_deg || not_at_most(ratio, a.max_position_ratio) {
                why.push(format!(
                    "the two cameras differ by {:.1}° (at most {}) and {:.1} % of the scene depth (at most {} %)",
                    validation.rotation_gap_deg,
                    a.max_rotation_deg,
                    100.0 * ratio,
                    100.0 * a.max_position_ratio
                ));
            }
        }
        let only_the_cameras = !maps_disagree && !why.is_empty();
        if why.is_empty() {
            why.push("the two range maps share no foreground pixel".into());
        }
        LocalizationResult {
            status: Status::Rejected,
            location,
            stage: Some(Stage::Validation),
            code: Some(if only_the_cameras {
                RejectionCode::CamerasDisagree
            } else {
                RejectionCode::RangeMapsDisagree
            }),
            units: Some(site.units()),
            frame: Some(site.frame()),
            reason: Some(format!(
                "the calibrated camera and the reconstruction's camera disagree on the mesh: {}",
                why.join(", ")
            )),
            camera: None,
            validation: Some(validation_result),
            quality: None,
            timings_ms: timings,
            geopose: None,
        }
    };
    Ok(Localization { result, trace })
}

/// The calibration again with the reconstruction's focal length as known,
/// when it is within `gap` of the calibration's own and explains nearly as
/// many correspondences; the first calibration otherwise.
#[allow(clippy::too_many_arguments)]
fn with_reconstruction_focal(
    calibration: Calibration,
    query_in_gamma: &Camera,
    gap: f64,
    corr: &Correspondences,
    caster: &crate::engine::mesh::RayCaster,
    (width, height): (u32, u32),
    options: &CalibrationOptions,
    seed: u64,
    deadline: &dyn Deadline,
) -> Calibration {
    let f_sfm = query_in_gamma.intrinsics.fx;
    let f_cal = calibration.camera.intrinsics.fx;
    if !(f_sfm.is_finite() && f_sfm > 0.0 && (f_sfm / f_cal - 1.0).abs() <= gap) {
        return calibration;
    }
    // The reconstruction's focal with the calibration's own principal
    // point and lens. Not the reconstruction's principal point: borrowed
    // with the focal, it left the validation nothing independent to check
    // the intrinsics with, and `gail eval` then accepted two wrong cameras
    // on the synthetic site (its principal point 4.5 % and 10.9 % off a
    // true centre), although it fixed most of fountain at crop:0.7.
    let own = &calibration.camera.intrinsics;
    let k = Intrinsics {
        distortion: own.distortion,
        cx: own.cx,
        cy: own.cy,
        ..Intrinsics::centred(width, height, f_sfm)
    };
    let mut rng = rng_for(seed, 5);
    // The mesh's correspondences must support the borrowed focal nearly as
    // well as their own: a focal they contradict is the reconstruction's error.
    match calibrate(
        corr,
        caster,
        width,
        height,
        Some(&k),
        None,
        options,
        &mut rng,
        deadline,
    ) {
        Ok(mut known) if 10 * known.inliers.len() >= 9 * calibration.inliers.len() => {
            // Its principal point and lens are the calibration's, as the
            // tests that chose them.
            known.principal_point_free = calibration.principal_point_free;
            known.radial_rms_gain = calibration.radial_rms_gain;
            known.tangential_rms_gain = calibration.tangential_rms_gain;
            known.radial_robust_gain = calibration.radial_robust_gain;
            known.lens_sensitivity = calibration.lens_sensitivity;
            known.free_principal_point = calibration.free_principal_point;
            known
        }
        _ => calibration,
    }
}

/// Full matching of a selected photo the retrieval did not hand matches back
/// for (serial: callers are already parallel or rare).
fn match_descriptors_serial(query: &Features, support: &Features, options: &MatchOptions) -> Vec<Match> {
    let options = MatchOptions {
        parallel: false,
        ..*options
    };
    crate::engine::features::match_descriptors(&query.descriptors, &support.descriptors, &options)
}

/// Where the principal point and the lens of a result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelSources {
    pub principal_point: ParameterSource,
    pub distortion: ParameterSource,
}

/// The JSON camera of the result contract (README, "Results").
pub fn camera_result(
    camera: &Camera,
    focal_source: Option<FocalSource>,
    sources: Option<ModelSources>,
) -> CameraResult {
    let k = &camera.intrinsics;
    let (rotation_wxyz, t) = (
        camera.cam_from_world.rotation_wxyz(),
        camera.cam_from_world.translation,
    );
    let c = camera.position();
    CameraResult {
        width: k.width,
        height: k.height,
        focal_px: 0.5 * (k.fx + k.fy),
        principal_point: [k.cx, k.cy],
        cam_from_world: PoseJson {
            rotation_wxyz,
            translation: [t.x, t.y, t.z],
        },
        position: [c.x, c.y, c.z],
        focal_source,
        intrinsics: sources.map(|s| IntrinsicsResult {
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
            k1: k.distortion.k1,
            k2: k.distortion.k2,
            p1: k.distortion.p1,
            p2: k.distortion.p2,
            principal_point_source: s.principal_point,
            distortion_source: s.distortion,
        }),
    }
}

/// The camera of a JSON result (the inverse of [`camera_result`]): its
/// whole model where the result has it, else square pixels of `focal_px`
/// and no distortion (results stored before the model was reported).
pub fn camera_from_result(c: &CameraResult) -> Camera {
    let k = match &c.intrinsics {
        Some(m) => Intrinsics {
            fx: m.fx,
            fy: m.fy,
            cx: m.cx,
            cy: m.cy,
            distortion: crate::engine::geometry::Distortion {
                k1: m.k1,
                k2: m.k2,
                p1: m.p1,
                p2: m.p2,
            },
            ..Intrinsics::centred(c.width, c.height, c.focal_px)
        },
        None => Intrinsics {
            cx: c.principal_point[0],
            cy: c.principal_point[1],
            ..Intrinsics::centred(c.width, c.height, c.focal_px)
        },
    };
    let t = c.cam_from_world.translation;
    let pose = crate::engine::geometry::Rigid3::from_wxyz(
        c.cam_from_world.rotation_wxyz,
        nalgebra::Vector3::new(t[0], t[1], t[2]),
    );
    Camera::new(k, pose)
}
