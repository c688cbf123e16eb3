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
//! Each stage is one function of `stages` (private): it takes the run, what the
//! stages before it found and the trace, and returns what it found or a refusal
//! in its own words, which [`localize`] turns into the rejected result.
//!
//! Everything that depends only on the support set is in the
//! [`SupportSet`](crate::engine::support::SupportSet) of each [`Site`],
//! computed when the location was indexed. Deterministic for a given seed.

pub mod eval;
pub mod sites;
mod stages;

use crate::engine::calibrate::CalibrationOptions;
use crate::engine::calibrate::PointStats;
use crate::engine::calibrate::joint::JointError;
use crate::engine::cmp::not_at_most;
use crate::engine::deadline::{Deadline, Stopwatch};
use crate::engine::features::{GrayImage, MatchOptions, SiftOptions};
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::optim::bundle::BundleReport;
use crate::engine::options::{self as opt, Checked};
use crate::engine::result::{
    CameraResult, FocalSource, IntrinsicsResult, LocalizationResult, ParameterSource, PoseJson, Stage,
    Timings,
};
use crate::engine::retrieval::{MatchRerankOptions, PhotoId, SelectionOptions};
use crate::engine::sfm::{SfmOptions, VerifyOptions};
use crate::engine::validate::{PoseAgreement, RadialBias, RadialBiasOptions, ValidateOptions};
use stages::{Run, Stop};

pub use sites::{AddPhotoError, NewSupportPhoto, Site, Sites, SupportRef};

/// Every option of every stage.
#[derive(Clone, Debug)]
pub struct PipelineOptions {
    /// SIFT on the query photo (the support photos' features were extracted
    /// when the location was indexed). Default: SIFT's, on the whole rayon pool.
    pub sift: SiftOptions,
    /// Data selection: the tf-idf shortlist, the k nearest, the threshold
    /// and the location vote.
    pub selection: SelectionOptions,
    /// The full query–support matching of a selected photo that the
    /// re-ranking did not hand back.
    pub matching: MatchOptions,
    /// Re-ranking of the retrieval shortlist by exact matching.
    pub rerank: MatchRerankOptions,
    /// Geometric verification of the query–support and support–support
    /// pairs of the reconstruction.
    pub verify: VerifyOptions,
    /// The local reconstruction in its own frame γ.
    pub sfm: SfmOptions,
    /// The calibration of the query camera C_X on the mesh.
    pub calibration: CalibrationOptions,
    /// The paper's validation (range maps), with the direct agreement of
    /// the two cameras (3°, 5 % of the scene depth).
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
    /// Multiplies `σ`, the centre's deviation from the inliers.
    pub position_factor: f64,
    /// Multiplies `c`, the support cameras' RMS centre distance.
    pub support_share: f64,
    /// Multiplies `g`, the gap between the two branches' query centres.
    pub gap_share: f64,
    /// Multiplies the rotation's deviation (degrees).
    pub rotation_factor: f64,
    /// Multiplies the focal length's deviation (pixels).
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

impl AccuracyOptions {
    /// Refuses negative or NaN factors.
    pub fn check(&self) -> Checked {
        opt::non_negative("position_factor", self.position_factor)?;
        opt::non_negative("support_share", self.support_share)?;
        opt::non_negative("gap_share", self.gap_share)?;
        opt::non_negative("rotation_factor", self.rotation_factor)?;
        opt::non_negative("focal_factor", self.focal_factor)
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
    /// Multiplies the stated position accuracy.
    pub position: f64,
    /// Multiplies the stated rotation accuracy.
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BorrowLens {
    /// The reconstruction's lens test gain at least this share (default 0.3).
    pub min_reconstruction_gain: f64,
    /// The refitted focal length within this share of the reconstruction's
    /// (default 0.04).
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

impl BorrowLens {
    /// Refuses a gain above 1 (never reached: the lens would never be
    /// borrowed) and a focal gap that is not a positive number.
    pub fn check(&self) -> Checked {
        opt::gain("min_reconstruction_gain", self.min_reconstruction_gain)?;
        opt::positive("max_focal_gap", self.max_focal_gap)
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

impl PipelineOptions {
    /// Checks every stage's options: the first value its code cannot work
    /// with, named by its path from here (`validation.thresholds.max_e_xor`).
    /// The callers check at start (`gail serve`, `gail localize`, `gail
    /// eval`).
    pub fn check(&self) -> Checked {
        opt::nested("sift", self.sift.check())?;
        opt::nested("selection", self.selection.check())?;
        opt::nested("matching", self.matching.check())?;
        opt::nested("rerank", self.rerank.check())?;
        opt::nested("verify", self.verify.check())?;
        opt::nested("sfm", self.sfm.check())?;
        opt::nested("calibration", self.calibration.check())?;
        opt::nested("validation", self.validation.check())?;
        if let Some(m) = &self.model_fit {
            opt::nested("model_fit", m.check())?;
        }
        if let Some(b) = &self.borrow_reconstruction_lens {
            opt::nested("borrow_reconstruction_lens", b.check())?;
        }
        opt::nested("accuracy", self.accuracy.check())
    }
}

/// The photo to localize, decoded and at working resolution.
#[derive(Clone, Debug)]
pub struct QueryPhoto<'a> {
    /// The photo turned upright, grey, at working resolution.
    pub image: &'a GrayImage,
    /// `working = original * scale` (≤ 1): results are reported at the original size.
    pub scale: f64,
    /// Width of the photo as sent (upright), pixels.
    pub original_width: u32,
    /// Height of the photo as sent (upright), pixels.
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
    /// WGS84 latitude, degrees north.
    pub latitude_deg: f64,
    /// WGS84 longitude, degrees east.
    pub longitude_deg: f64,
    /// Radius of the search and of the camera check, metres.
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

    /// The hint's position on the ellipsoid (height 0).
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
    /// Polled by the stages: once expired, the run ends [`Interrupted`].
    pub deadline: &'a dyn Deadline,
    /// Reads the stage timings of the result.
    pub stopwatch: &'a dyn Stopwatch,
    /// Called with each stage as it begins.
    pub progress: &'a dyn Fn(Stage),
}

/// The deadline expired before a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("interrupted at {stage:?} (time limit or shutdown)")]
pub struct Interrupted {
    /// The stage that was running.
    pub stage: Stage,
}

/// What happened on the way, for evaluations and logs (the result is the contract).
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// SIFT features of the query.
    pub query_features: usize,
    /// The selected support photos (site, photo) and their match counts.
    pub selected: Vec<(SupportRef, usize)>,
    /// The site retrieval voted for (index into [`Sites::sites`]).
    pub site: Option<usize>,
    /// Query–support pairs that passed geometric verification, and their inliers.
    pub query_pairs_verified: usize,
    /// … and their inliers, summed.
    pub query_pair_inliers: usize,
    /// Verified support–support pairs among the selected photos.
    pub support_pairs: usize,
    /// Views registered in the reconstruction (the query among them, if it was).
    pub registered_views: usize,
    /// The reconstruction's RMS reprojection error, pixels.
    pub reconstruction_rms_px: Option<f64>,
    /// The reconstruction's lens test on the query (`Reconstruction::radial_rms_gain`).
    pub reconstruction_radial_gain: Option<f64>,
    /// The calibration took the reconstruction's lens
    /// (`calibrate::with_borrowed_lens`): its gain.
    pub borrowed_lens_gain: Option<f64>,
    /// The reconstruction's principal point test on the query
    /// (`Reconstruction::principal_point_tests`).
    pub reconstruction_principal_point: Option<crate::engine::sfm::PrincipalPointTest>,
    /// The reconstruction's query camera B_X, in its frame γ.
    pub query_in_gamma: Option<Camera>,
    /// 2D–3D correspondences handed to the calibration.
    pub correspondences: usize,
    /// Where the correspondences' points came from.
    pub points: Option<PointStats>,
    /// The free calibration's focal standard deviation, as a share of it.
    pub free_focal_std: Option<f64>,
    /// The calibrated camera C_X (working resolution), validated or not.
    pub calibrated: Option<Camera>,
    /// What the calibration found.
    pub calibration: Option<CalibrationSummary>,
    /// The refinement against the support cameras: what it did, or why the
    /// calibration's camera was kept (`None`: not run).
    pub joint: Option<Result<BundleReport, JointError>>,
    /// What the validation found.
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

/// The calibration's figures in the [`Trace`].
#[derive(Clone, Debug)]
pub struct CalibrationSummary {
    /// Correspondences within the reprojection threshold of C_X.
    pub inliers: usize,
    /// RANSAC iterations.
    pub iterations: usize,
    /// RMS reprojection error of the inliers, working pixels.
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

/// The validation's figures in the [`Trace`] (`Validation`'s, σ units:
/// the mesh frame's).
#[derive(Clone, Debug)]
pub struct ValidationSummary {
    /// Support cameras whose centre agrees with σ_from_γ.
    pub centre_inliers: usize,
    /// RMS of those centres' distances after mapping, σ units.
    pub centre_rms: f64,
    /// `|centre(C_X) − centre(mapped B_X)|`, σ units.
    pub position_gap: f64,
    /// B_X mapped into the mesh frame (working resolution).
    pub mapped_query: Camera,
}

/// The result (README.md, "The result JSON") and the trace.
#[derive(Clone, Debug)]
pub struct Localization {
    /// The result of the contract, accepted or rejected.
    pub result: LocalizationResult,
    /// What happened on the way.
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
            self.intrinsics_words(),
            self.lens_words(),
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
    /// The focal lengths and principal points of the two branches, in words.
    fn intrinsics_words(&self) -> String {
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
        }
    }

    /// The lens tests of the two branches, in words.
    fn lens_words(&self) -> String {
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

/// Localize one photo on the loaded sites: the four stages ([`stages`]) in turn;
/// the first that refuses the photo words the rejection.
pub fn localize(
    query: &QueryPhoto,
    sites: &Sites,
    scope: &Scope,
    options: &PipelineOptions,
    seed: u64,
    env: &Env,
) -> Result<Localization, Interrupted> {
    let run = Run {
        query,
        options,
        seed,
        env,
    };
    let mut clock = Clock::new(env.stopwatch);
    let mut trace = Trace::default();
    let outcome = run_stages(&run, sites, scope, &mut clock, &mut trace);
    let mut result = match outcome {
        Ok(result) => result,
        Err(Stop::Interrupted(i)) => return Err(i),
        Err(Stop::Refused(r)) => r.into_result(trace.site.map(|i| &*sites.sites[i])),
    };
    result.timings_ms = clock.finish();
    Ok(Localization { result, trace })
}

/// The stages in turn, each timed whether it passes or refuses.
fn run_stages(
    run: &Run,
    sites: &Sites,
    scope: &Scope,
    clock: &mut Clock,
    trace: &mut Trace,
) -> Result<LocalizationResult, Stop> {
    let retrieved = timed(run, clock, Stage::Retrieval, || {
        stages::retrieve(run, sites, scope, trace)
    })?;
    let site = &sites.sites[retrieved.site];
    let reconstructed = timed(run, clock, Stage::Reconstruction, || {
        stages::reconstruct(run, site, &retrieved, trace)
    })?;
    let mut calibrated = timed(run, clock, Stage::Calibration, || {
        stages::calibrate_photo(run, site, &retrieved, &reconstructed, trace)
    })?;
    let validation = timed(run, clock, Stage::Validation, || {
        stages::validate_photo(run, site, &reconstructed, &mut calibrated, trace)
    })?;
    Ok(stages::answer(
        run,
        site,
        &retrieved,
        &calibrated,
        &validation,
        trace,
    )?)
}

/// `stage` begun (the progress callback told), run, and its time recorded.
fn timed<T>(run: &Run, clock: &mut Clock, stage: Stage, f: impl FnOnce() -> T) -> T {
    (run.env.progress)(stage);
    let since = clock.now();
    let out = f();
    clock.record(stage, since);
    out
}

/// Where the principal point and the lens of a result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelSources {
    /// Where the principal point came from.
    pub principal_point: ParameterSource,
    /// Where the lens distortion came from.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::calibrate::PrincipalPointPolicy;
    use crate::engine::estimators::similarity::ScalePrior;
    use crate::engine::optim::{PrincipalPointMode, RadialMode, RobustLoss};

    type Change = fn(&mut PipelineOptions);

    /// Checks `change` of the defaults is refused, naming `field`.
    fn refused(change: Change, field: &str) {
        let mut o = PipelineOptions::default();
        change(&mut o);
        let e = o.check().expect_err(field);
        assert_eq!(e.field, field, "{e}");
        assert!(e.to_string().starts_with(&format!("`{field}` must be")), "{e}");
    }

    #[test]
    fn the_defaults_pass() {
        PipelineOptions::default().check().unwrap();
        // … and each part's own defaults, where the pipeline's differ.
        SiftOptions::default().check().unwrap();
        ValidateOptions::default().check().unwrap();
        RadialBiasOptions::default().check().unwrap();
        BorrowLens::default().check().unwrap();
        AccuracyOptions::default().check().unwrap();
        PoseAgreement {
            max_rotation_deg: 5.0,
            max_position_ratio: 0.05,
        }
        .check()
        .unwrap();
    }

    /// One bad value of every struct the pipeline holds, named by its full
    /// path; NaN wherever a number is checked.
    #[test]
    fn a_bad_value_is_refused_by_its_full_path() {
        let cases: &[(Change, &str)] = &[
            (|o| o.sift.sigma = 0.0, "sift.sigma"),
            (
                |o| o.sift.orientation_peak_ratio = f32::NAN,
                "sift.orientation_peak_ratio",
            ),
            (|o| o.selection.k = 0, "selection.k"),
            (|o| o.selection.min_photos = 16, "selection.k"),
            (
                |o| o.selection.min_bow_score = f32::NAN,
                "selection.min_bow_score",
            ),
            (|o| o.matching.ratio = f32::NAN, "matching.ratio"),
            (|o| o.rerank.matching.ratio = -0.8, "rerank.matching.ratio"),
            (|o| o.verify.min_inlier_ratio = 1.5, "verify.min_inlier_ratio"),
            (
                |o| o.verify.fundamental.confidence = 0.0,
                "verify.fundamental.confidence",
            ),
            (
                |o| o.verify.essential.ransac.max_error = f64::NAN,
                "verify.essential.ransac.max_error",
            ),
            (
                |o| o.verify.essential.ransac.min_iterations = 5000,
                "verify.essential.ransac.max_iterations",
            ),
            (
                |o| o.verify.essential.refine_options.loss = RobustLoss::Cauchy { scale: -1.0 },
                "verify.essential.refine_options.loss.scale",
            ),
            (
                |o| o.sfm.init_relative_pose.refine_options.gradient_tolerance = f64::NAN,
                "sfm.init_relative_pose.refine_options.gradient_tolerance",
            ),
            (
                |o| o.sfm.triangulation.min_angle_deg = 200.0,
                "sfm.triangulation.min_angle_deg",
            ),
            (
                |o| o.sfm.registration.max_focal_ratio = 0.05,
                "sfm.registration.max_focal_ratio",
            ),
            (
                |o| o.sfm.registration.tsai_sample_size = 6,
                "sfm.registration.tsai_sample_size",
            ),
            (
                |o| {
                    o.sfm
                        .registration
                        .final_refine
                        .as_mut()
                        .unwrap()
                        .lm
                        .initial_lambda = 0.0;
                },
                "sfm.registration.final_refine.lm.initial_lambda",
            ),
            (
                |o| {
                    o.sfm.registration.final_refine.as_mut().unwrap().principal_point =
                        PrincipalPointMode::Prior { sigma_px: f64::NAN };
                },
                "sfm.registration.final_refine.principal_point.sigma_px",
            ),
            (
                |o| o.sfm.focal_prior_range = (2.0, 0.5),
                "sfm.focal_prior_range.1",
            ),
            (|o| o.sfm.query_radial_min_gain = 1.5, "sfm.query_radial_min_gain"),
            (
                |o| o.sfm.query_principal_point_sigma = Some(0.0),
                "sfm.query_principal_point_sigma",
            ),
            (
                |o| o.sfm.loss = RobustLoss::Huber { scale: 0.0 },
                "sfm.loss.scale",
            ),
            (
                |o| {
                    o.calibration.radial = RadialMode::Prior {
                        sigma_k1: 0.25,
                        sigma_k2: Some(f64::NAN),
                        sigma_tangential: None,
                    };
                },
                "calibration.radial.sigma_k2",
            ),
            (
                |o| o.calibration.radial_min_gain = f64::NAN,
                "calibration.radial_min_gain",
            ),
            (
                |o| o.calibration.pose.ransac.max_iterations = 0,
                "calibration.pose.ransac.max_iterations",
            ),
            (
                |o| o.calibration.paper.sample_size = 5,
                "calibration.paper.sample_size",
            ),
            (
                |o| o.calibration.paper.max_miss_ratio = 0.0,
                "calibration.paper.max_miss_ratio",
            ),
            (
                |o| {
                    o.calibration.improved.principal_point =
                        PrincipalPointPolicy::Prior { sigma_ratio: -1.0 };
                },
                "calibration.improved.principal_point.sigma_ratio",
            ),
            (
                |o| o.calibration.improved.loss = RobustLoss::Cauchy { scale: f64::NAN },
                "calibration.improved.loss.scale",
            ),
            (
                |o| o.calibration.points.max_reprojection_px = 0.0,
                "calibration.points.max_reprojection_px",
            ),
            (
                |o| o.calibration.reconstruction_focal_gap = Some(f64::NAN),
                "calibration.reconstruction_focal_gap",
            ),
            (
                |o| o.calibration.focal_prior_factor = 0.5,
                "calibration.focal_prior_factor",
            ),
            (
                |o| o.calibration.joint.as_mut().unwrap().max_rms_px = -1.0,
                "calibration.joint.max_rms_px",
            ),
            (
                |o| o.validation.thresholds.max_e_xor = 1.5,
                "validation.thresholds.max_e_xor",
            ),
            (
                |o| o.validation.thresholds.max_e_ssd = f64::NAN,
                "validation.thresholds.max_e_ssd",
            ),
            (|o| o.validation.map_width = 0, "validation.map_width"),
            (
                |o| o.validation.scale_tolerance = 0.5,
                "validation.scale_tolerance",
            ),
            (
                |o| o.validation.similarity.ransac.confidence = 1.5,
                "validation.similarity.ransac.confidence",
            ),
            (
                |o| {
                    o.validation.similarity.scale_prior = Some(ScalePrior::Bounded {
                        scale: 1.0,
                        max_ratio: 0.5,
                    });
                },
                "validation.similarity.scale_prior.max_ratio",
            ),
            (
                |o| o.validation.agreement.as_mut().unwrap().max_rotation_deg = f64::NAN,
                "validation.agreement.max_rotation_deg",
            ),
            (|o| o.validation.max_range = 0.0, "validation.max_range"),
            (
                |o| o.model_fit.as_mut().unwrap().max_bias_share = f64::NAN,
                "model_fit.max_bias_share",
            ),
            (
                |o| {
                    o.model_fit
                        .as_mut()
                        .unwrap()
                        .significance
                        .as_mut()
                        .unwrap()
                        .max_bias_z = -5.0
                },
                "model_fit.significance.max_bias_z",
            ),
            (
                |o| {
                    o.borrow_reconstruction_lens
                        .as_mut()
                        .unwrap()
                        .min_reconstruction_gain = 1.5
                },
                "borrow_reconstruction_lens.min_reconstruction_gain",
            ),
            (
                |o| o.borrow_reconstruction_lens.as_mut().unwrap().max_focal_gap = f64::INFINITY,
                "borrow_reconstruction_lens.max_focal_gap",
            ),
            (
                |o| o.accuracy.rotation_factor = f64::NAN,
                "accuracy.rotation_factor",
            ),
        ];
        for &(change, field) in cases {
            refused(change, field);
        }
    }

    #[test]
    fn the_error_reads_as_the_rule_and_the_value() {
        let mut o = PipelineOptions::default();
        o.validation.thresholds.max_e_xor = 1.5;
        assert_eq!(
            o.check().unwrap_err().to_string(),
            "`validation.thresholds.max_e_xor` must be in (0, 1], is 1.5"
        );
        o.validation.thresholds.max_e_xor = 0.15;
        o.selection.min_photos = 20;
        assert_eq!(
            o.check().unwrap_err().to_string(),
            "`selection.k` must be at least `min_photos` (20), is 15"
        );
    }

    #[test]
    fn options_the_pipeline_leaves_out_are_not_checked() {
        let mut o = PipelineOptions::default();
        o.calibration.joint = None;
        o.model_fit = None;
        o.borrow_reconstruction_lens = None;
        o.validation.agreement = None;
        o.validation.max_principal_point_gap = None;
        o.check().unwrap();
    }
}
