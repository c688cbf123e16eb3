//! The query's camera `C_X` on the mesh from 2D–3D correspondences: the
//! paper's method and the improved one (the paper's future work), with or
//! without known intrinsics.

use nalgebra::{Point2, Point3, Vector2};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::Correspondences;
use super::paper::{MeshRansacSettings, MeshScorer, mesh_ransac};
use crate::engine::deadline::Deadline;
use crate::engine::estimators::{
    AbsolutePoseError, AbsolutePoseOptions, P3pEstimator, PoseModel, TsaiEstimator, estimate_absolute_pose,
    estimate_absolute_pose_unknown_focal,
};
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::mesh::RayCaster;
use crate::engine::optim::abs_pose::principal_point_std;
use crate::engine::optim::{
    AbsolutePoseRefineOptions, LmOptions, PrincipalPointMode, RadialMode, RobustLoss, refine_absolute_pose,
};
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::RansacError;
use crate::engine::solvers::tsai::TSAI_MIN_POINTS;

/// Which calibration [`calibrate`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CalibrationMethod {
    /// The GAIL paper: RANSAC over Tsai calibrations of 20 correspondences,
    /// each candidate scored by casting every query feature onto the mesh.
    Paper,
    /// P4Pf in LO-RANSAC on reprojection errors, then non-linear refinement
    /// of pose, focal and (where the geometry pins it) principal point.
    /// The default: better on both real scenes (see `examples/calibration_eval.rs`).
    #[default]
    Improved,
}

/// Options of the paper's method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperOptions {
    /// Correspondences per Tsai sample, with distinct query features (the
    /// paper: 20). Known intrinsics sample 3 (P3P).
    pub sample_size: usize,
    /// RANSAC iterations: at least `min_iterations`, at most
    /// `max_iterations` (the paper: 250–1000), stopping in between once
    /// `confidence` is reached for the best candidate's inlier share.
    pub min_iterations: usize,
    pub max_iterations: usize,
    pub confidence: f64,
    /// The robust threshold on the hit-to-point distance, as an angle in
    /// pixels at the candidate's focal length, turned into a length at each
    /// point's range (see the `paper` module). Default 8 px, the
    /// reprojection threshold's default ([`default_pose_options`]); a 3D
    /// distance on an oblique surface grows as 1/cos of the incidence, so
    /// this is tighter than it looks.
    pub threshold_px: f64,
    /// A candidate with this share of misses or more is out (the paper: 10 %).
    pub max_miss_ratio: f64,
    /// Whether a hit beyond the threshold is a miss too (the paper's literal
    /// rule). Default false: the paper's correspondences come from
    /// Bundler-verified matches, ours may hold 40 % wrong matches, and with
    /// the literal rule every candidate, the true camera too, is out. Misses
    /// are then rays that meet no mesh, and far hits count in the mean at
    /// their threshold.
    pub far_counts_as_miss: bool,
    /// Refine each new best candidate on its mesh inliers (Tsai's or P3P's
    /// non-linear stage), kept if the mesh agrees better. Not in the paper;
    /// without it a 20-sample with an outlier is never repaired.
    pub local_optimization: bool,
    /// Refit each Tsai candidate on its own sample with a Cauchy loss
    /// (scale: the reprojection threshold) before scoring it. Not in the
    /// paper: Tsai's least squares on a sample of 20 with two or three wrong
    /// matches is far off, and at 40 % outliers nearly every sample has
    /// some (all 20 right: 4 in 100,000); the robust fit makes those near
    /// misses usable.
    pub robust_sample_fit: bool,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            sample_size: 20,
            min_iterations: 250,
            max_iterations: 1000,
            confidence: 0.99,
            threshold_px: 8.0,
            max_miss_ratio: 0.10,
            far_counts_as_miss: false,
            local_optimization: true,
            robust_sample_fit: true,
        }
    }
}

impl PaperOptions {
    /// Refuses samples smaller than Tsai's linear solver needs, no
    /// iteration or fewer at most than at least, a confidence or a miss
    /// share outside (0, 1] (at 0 every candidate is out), and a threshold
    /// that is not a positive number.
    pub fn check(&self) -> Checked {
        opt::count_at_least("sample_size", self.sample_size, TSAI_MIN_POINTS)?;
        opt::count_at_least("max_iterations", self.max_iterations, 1)?;
        opt::ordered_counts(
            "min_iterations",
            self.min_iterations,
            "max_iterations",
            self.max_iterations,
        )?;
        opt::probability("confidence", self.confidence)?;
        opt::positive("threshold_px", self.threshold_px)?;
        opt::probability("max_miss_ratio", self.max_miss_ratio)
    }
}

/// How the improved method treats the principal point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrincipalPointPolicy {
    /// At the image centre (the paper's 7-parameter camera).
    Centre,
    /// Free with a Gaussian prior at the centre, `sigma_ratio` × the longer
    /// image side per axis.
    Prior { sigma_ratio: f64 },
    /// Free (with the `sigma_ratio` prior) only where the geometry pins it
    /// and the data ask for it: the principal point's standard deviation from
    /// the inliers alone ([`principal_point_std`]) is at most `max_std_ratio`
    /// × the longer side, and freeing it lowers the RMS reprojection error
    /// on the centred fit's inliers by at least `min_rms_gain` (a share);
    /// at the centre otherwise. The second test is the one that decides on
    /// real data: the deviation assumes independent pixel noise, while the
    /// lifted points carry the support cameras' and the mesh's errors, so a
    /// deviation of 1 px can come with a principal point 20 px off. Where
    /// the calibration kept a lens (`CalibrationOptions::radial_min_gain`)
    /// the principal point is always freed: it is the distortion's centre.
    Auto {
        max_std_ratio: f64,
        sigma_ratio: f64,
        min_rms_gain: f64,
    },
}

impl PrincipalPointPolicy {
    /// Refuses a prior deviation that is not a positive number, a negative
    /// deviation bound and a gain above 1.
    pub fn check(&self) -> Checked {
        match *self {
            PrincipalPointPolicy::Centre => Ok(()),
            PrincipalPointPolicy::Prior { sigma_ratio } => opt::positive("sigma_ratio", sigma_ratio),
            PrincipalPointPolicy::Auto {
                max_std_ratio,
                sigma_ratio,
                min_rms_gain,
            } => {
                opt::non_negative("max_std_ratio", max_std_ratio)?;
                opt::positive("sigma_ratio", sigma_ratio)?;
                opt::gain("min_rms_gain", min_rms_gain)
            }
        }
    }
}

/// Options of the improved method (its RANSAC is `CalibrationOptions::pose`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImprovedOptions {
    pub principal_point: PrincipalPointPolicy,
    /// Loss of the principal point refinement.
    pub loss: RobustLoss,
}

impl Default for ImprovedOptions {
    fn default() -> Self {
        Self {
            principal_point: PrincipalPointPolicy::Auto {
                max_std_ratio: 0.005,
                sigma_ratio: 0.05,
                min_rms_gain: 0.08,
            },
            loss: RobustLoss::Huber { scale: 4.0 },
        }
    }
}

impl ImprovedOptions {
    /// Checks the principal point policy and the loss.
    pub fn check(&self) -> Checked {
        opt::nested("principal_point", self.principal_point.check())?;
        opt::nested("loss", self.loss.check())
    }
}

/// Options of [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationOptions {
    pub method: CalibrationMethod,
    /// The query camera's radial distortion (both methods, unknown
    /// intrinsics): `RadialMode::Prior` estimates `k1` (and `k2`) with a
    /// zero-mean prior after the method's pinhole camera, re-selecting the
    /// inliers with the distorted model, so that a photo as the camera wrote
    /// it (barrel distortion kept) is not fitted by a pinhole whose focal and
    /// centre absorb the distortion. `Fixed`: the paper's pinhole.
    pub radial: RadialMode,
    /// … kept only where it lowers the RMS reprojection error over the
    /// pinhole's inliers by at least this share (default 0.25): a lens the
    /// data do not ask for trades against the focal length and the pose.
    /// Measured by `gail eval` (lens always kept, the gain printed): the ten
    /// undistorted sceaux photos gain 1–14 % (keeping the lens moved their
    /// median position error from 0.0034 to 0.0074 units), the same photos
    /// as the camera wrote them (`k1` ≈ −0.25, `k2` ≈ 0.33) 50–56 %. At
    /// 0.1, sceaux at `distort:-0.05` (gains 4–37 %) registers 8 of 10
    /// instead of 3 (median 0.0123 units, plain 0.0037), but fountain at
    /// `distort:-0.12` and `-0.2` accepts 1 and 3 wrong cameras (none at
    /// 0.25): fountain's mesh points do not pin a lens of their own.
    pub radial_min_gain: f64,
    /// With `radial` asking for tangential terms, they are kept only where
    /// they lower the RMS over the radial camera's inliers by this share.
    pub tangential_min_gain: f64,
    /// [`with_borrowed_lens`] keeps a lens found elsewhere where it lowers
    /// the truncated RMS over every correspondence by this share.
    pub borrowed_lens_min_gain: f64,
    /// The reprojection RANSAC and its final refinement (improved method and
    /// the focal range of both; default [`default_pose_options`]).
    pub pose: AbsolutePoseOptions,
    pub paper: PaperOptions,
    pub improved: ImprovedOptions,
    /// Where the correspondences' 3D points come from (mesh lifts or
    /// triangulated support tracks): used by the caller that builds them
    /// ([`super::correspondences_from_matches`], the pipeline).
    pub points: super::PointOptions,
    /// The reconstruction's own estimate of the query's focal length (from
    /// its 2D–2D matches with the calibrated support photos, no mesh) pins
    /// the focal length when it is within this share of the calibration's
    /// (`None`: never), and the pose estimated with it as known (P3P,
    /// refinement) keeps at least 90 % of the free calibration's inliers.
    /// The pipeline does this (it holds the reconstruction). Default
    /// `Some(0.10)`, chosen by `gail eval` with triangulated points, after the
    /// SfM grew around the query and `gail synth` placed its photos along a
    /// walk: fountain 81.8 % → 93.9 % accepted, median 0.0254 → 0.0173 m,
    /// wrongly accepted 3 → 1 (5.3 % of its distance, 5.6 % focal error);
    /// sceaux 0.0053 → 0.0042; synthetic seeds 5 and 1 none wrongly
    /// accepted either way. On the earlier, sparser synthetic site it let
    /// one camera 7 % off through (its reconstruction's focal 7.6 % off).
    ///
    /// Why: on fountain (RGB-D keyframes of one object at about 1.2 m) the
    /// mesh correspondences barely separate focal length from distance: the
    /// free focal is 2.5 % off in the median and up to 18 %, and the
    /// position error follows it along the view (the sensor depth says so:
    /// `examples/fountain_depth_check.rs`). The reconstruction's focal,
    /// bundle-adjusted against support photos of known intrinsics, is 0.8 %
    /// off in the median. The price: the validation's two cameras then share
    /// the focal length, so it no longer checks that one dimension; the
    /// gap and the inlier test are what keep a reconstruction's wrong focal
    /// out (a focal the mesh contradicts loses inliers).
    pub reconstruction_focal_gap: Option<f64>,
    /// … and only when the free calibration's focal length is this
    /// uncertain or more: its standard deviation from the inliers
    /// ([`crate::engine::optim::abs_pose::focal_std`]) as a share of it.
    /// Default 0.001. Measured: sceaux 0.02–0.04 % (its focal is 0.05 % off:
    /// borrowing the reconstruction's, 1.4 % off, moved its median position
    /// error from 0.005 to 0.12 units), fountain 0.16–7 % (its focal 2.5 %
    /// off: the real error is 5–10 × this deviation, the residuals being
    /// correlated through the support poses and the mesh).
    pub reconstruction_focal_min_std: f64,
    /// Fewer correspondences than this is [`CalibrationError::TooFewCorrespondences`]
    /// (default 20, the paper's sample).
    pub min_correspondences: usize,
    /// With a focal prior (EXIF), only focal lengths within this factor of
    /// it are accepted (default 1.5: EXIF is seldom more than a few % off,
    /// but a crop or a digital zoom can be).
    pub focal_prior_factor: f64,
    /// Refine the calibrated camera with its inliers' points freed against
    /// the fixed support cameras, where those agree with their own matches
    /// ([`super::joint`]; `None`: never). The pipeline does this (it holds
    /// the support cameras). Measured with `gail eval` (default otherwise):
    /// sceaux known K median 0.0032 → 0.0026 (seeds 1–4 pooled: 0.0025),
    /// 7 parameters 0.0042 → 0.0033, both before the support's up-sampled
    /// octave ([`crate::engine::support::SupportOptions::upsample_downscaled`]
    /// then brought known K to 0.00225); fountain untouched (its
    /// adjustments end at 1.8–2.2 px, over the bound).
    pub joint: Option<super::joint::JointOptions>,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            method: CalibrationMethod::default(),
            radial: default_radial(),
            radial_min_gain: 0.25,
            tangential_min_gain: 0.005,
            borrowed_lens_min_gain: 0.02,
            pose: default_pose_options(),
            paper: PaperOptions::default(),
            improved: ImprovedOptions::default(),
            points: super::PointOptions::default(),
            reconstruction_focal_gap: Some(0.10),
            reconstruction_focal_min_std: 0.001,
            min_correspondences: 20,
            focal_prior_factor: 1.5,
            joint: Some(super::joint::JointOptions::default()),
        }
    }
}

impl CalibrationOptions {
    /// Checks every part; refuses lens priors that are not positive
    /// numbers, gains above 1, a focal gap that is not a positive number, a
    /// negative deviation bound and a focal prior factor below 1.
    pub fn check(&self) -> Checked {
        opt::nested("radial", self.radial.check())?;
        opt::gain("radial_min_gain", self.radial_min_gain)?;
        opt::gain("tangential_min_gain", self.tangential_min_gain)?;
        opt::gain("borrowed_lens_min_gain", self.borrowed_lens_min_gain)?;
        opt::nested("pose", self.pose.check())?;
        opt::nested("paper", self.paper.check())?;
        opt::nested("improved", self.improved.check())?;
        opt::nested("points", self.points.check())?;
        if let Some(gap) = self.reconstruction_focal_gap {
            opt::positive("reconstruction_focal_gap", gap)?;
        }
        opt::non_negative("reconstruction_focal_min_std", self.reconstruction_focal_min_std)?;
        opt::at_least("focal_prior_factor", self.focal_prior_factor, 1.0)?;
        if let Some(j) = &self.joint {
            opt::nested("joint", j.check())?;
        }
        Ok(())
    }
}

/// `calibration`, a pinhole (its lens test found no lens), refitted with
/// the lens `distortion` found elsewhere (the pipeline: the local
/// reconstruction's, whose features cover the whole photo where the mesh's
/// correspondences may cover its centre only): pose and focal length free,
/// the principal point and the lens held, the inliers re-selected. `None`
/// where it does not explain the correspondences better: a truncated RMS
/// ([`truncated_rms`], at the RANSAC threshold) over every one lower by at
/// least `CalibrationOptions::borrowed_lens_min_gain`. The validation's
/// model check then judges the lens on the calibration's own residuals.
pub fn with_borrowed_lens(
    calibration: &Calibration,
    corr: &Correspondences,
    distortion: crate::engine::geometry::Distortion,
    options: &CalibrationOptions,
) -> Option<(Calibration, f64)> {
    if !calibration.camera.intrinsics.distortion.is_zero() || distortion.is_zero() {
        return None;
    }
    let (pixels, points) = (&corr.pixels[..], &corr.points[..]);
    // The principal point stays the calibration's: freed with the borrowed
    // lens (the policy's prior), `gail eval` on fountain at `distort:-0.12`
    // and `-0.2` accepted 1 and 2 wrong cameras (none held).
    let mut start = calibration.camera;
    start.intrinsics.distortion = distortion;
    let max_error = options.pose.ransac.max_error;
    let (camera, inliers) = refit(
        &start,
        &calibration.inliers,
        pixels,
        points,
        PrincipalPointMode::Fixed,
        RadialMode::Fixed,
        options.improved.loss,
        max_error,
    );
    if camera == start || camera.intrinsics.distortion.is_zero() {
        return None;
    }
    let gain = 1.0
        - truncated_rms(&camera, pixels, points, max_error)
            / truncated_rms(&calibration.camera, pixels, points, max_error).max(1e-12);
    (gain >= options.borrowed_lens_min_gain).then(|| {
        let reprojection_rms_px = reprojection_rms(&camera, pixels, points, &inliers);
        (
            Calibration {
                camera,
                inliers,
                reprojection_rms_px,
                ..calibration.clone()
            },
            gain,
        )
    })
}

/// `calibration`'s pinhole camera refitted with the lens of
/// `CalibrationOptions::radial` (radial terms only), its focal length free
/// and its principal point freed with the policy's prior (unless the policy
/// is `Centre`): it is the lens's centre, as where the lens test keeps a
/// lens. Held where the pinhole's Auto test held it, the refit of sceaux
/// photo 6 at `distort:-0.05` (principal point 2.5 % off the centre) still
/// kept a radial structure and was refused. The inliers are re-selected. The
/// pipeline calls it when the validation's model check refuses the pinhole
/// (its residuals keep a radial structure) although the lens test did not
/// keep a lens: a mild lens whose gain stays under
/// `CalibrationOptions::radial_min_gain` (sceaux at `distort:-0.05`: 10–24 %)
/// is the likeliest cause, and the photo is refused without it. The
/// refitted camera then faces the same model check and validation. `None`
/// for a camera that already has a lens, a fixed lens mode, or a refit that
/// moves nothing.
pub fn with_lens_refit(
    calibration: &Calibration,
    corr: &Correspondences,
    width: u32,
    height: u32,
    options: &CalibrationOptions,
) -> Option<Calibration> {
    if !calibration.camera.intrinsics.distortion.is_zero() {
        return None;
    }
    let radial = match options.radial {
        RadialMode::Fixed => return None,
        RadialMode::Prior {
            sigma_k1, sigma_k2, ..
        } => RadialMode::Prior {
            sigma_k1,
            sigma_k2,
            sigma_tangential: None,
        },
    };
    let size = width.max(height) as f64;
    let principal_point = match options.improved.principal_point {
        PrincipalPointPolicy::Prior { sigma_ratio } | PrincipalPointPolicy::Auto { sigma_ratio, .. } => {
            PrincipalPointMode::Prior {
                sigma_px: sigma_ratio * size,
            }
        }
        PrincipalPointPolicy::Centre => PrincipalPointMode::Fixed,
    };
    let (pixels, points) = (&corr.pixels[..], &corr.points[..]);
    let (camera, inliers) = refit(
        &calibration.camera,
        &calibration.inliers,
        pixels,
        points,
        principal_point,
        radial,
        options.improved.loss,
        options.pose.ransac.max_error,
    );
    if camera == calibration.camera || camera.intrinsics.distortion.is_zero() || inliers.len() < 8 {
        return None;
    }
    let reprojection_rms_px = reprojection_rms(&camera, pixels, points, &inliers);
    Some(Calibration {
        camera,
        inliers,
        reprojection_rms_px,
        principal_point_free: !matches!(principal_point, PrincipalPointMode::Fixed),
        ..calibration.clone()
    })
}

/// The query camera's radial distortion prior: `k1` and `k2` free, each with
/// a zero-mean prior of standard deviation 0.25 (consumer lenses reach
/// `|k1|` ≈ 0.1–0.3 on normalised coordinates; the prior only matters where
/// the points leave a coefficient loose, as a photo seen at its centre does).
pub fn default_radial() -> RadialMode {
    RadialMode::Prior {
        sigma_k1: 0.25,
        sigma_k2: Some(0.25),
        sigma_tangential: Some(0.01),
    }
}

/// The reprojection RANSAC of the calibration: the estimators' defaults
/// with an 8 px inlier threshold and a Huber loss of 4 px in the final
/// refinement (instead of 4 and 2). Measured with `calibration_eval`: on
/// fountain, whose support poses reproject to 1–2 px, the median position
/// error falls from 0.044 to 0.034 m (7 parameters) and from 0.020 to
/// 0.015 m (known K); on sceaux it moves from 0.0047 to 0.0063 units
/// (7 parameters) and from 0.0032 to 0.0028 (known K), far within its goals.
pub fn default_pose_options() -> AbsolutePoseOptions {
    let mut pose = AbsolutePoseOptions::default();
    pose.ransac.max_error = 8.0;
    if let Some(r) = pose.final_refine.as_mut() {
        r.loss = RobustLoss::Huber { scale: 4.0 };
    }
    pose
}

/// The query's camera and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// `C_X` in the mesh frame σ.
    pub camera: Camera,
    /// Indices into the correspondences: within the reprojection threshold
    /// (improved, known intrinsics) or within the mesh distance threshold
    /// (paper), ascending.
    pub inliers: Vec<usize>,
    pub method: CalibrationMethod,
    /// RANSAC iterations.
    pub iterations: usize,
    /// RMS reprojection error over `inliers`, pixels.
    pub reprojection_rms_px: f64,
    /// The paper's score: mean hit-to-point distance over the mesh inliers
    /// (world units). `None` on the improved path.
    pub mean_mesh_distance: Option<f64>,
    pub stopped_by_deadline: bool,
    /// Standard deviation of the principal point from the geometry alone
    /// (improved path, unknown intrinsics, `Auto` policy), pixels.
    pub principal_point_std_px: Option<[f64; 2]>,
    /// Whether the principal point was left free (else at the centre or known).
    pub principal_point_free: bool,
    /// `1 − rms(free) / rms(centred)` on the centred fit's inliers (improved
    /// path, unknown intrinsics, `Auto` policy).
    pub principal_point_rms_gain: Option<f64>,
    /// `1 − rms(lens) / rms(pinhole)` on the pinhole's inliers (unknown
    /// intrinsics, radial distortion estimated): the lens was kept when it
    /// reached `CalibrationOptions::radial_min_gain`.
    pub radial_rms_gain: Option<f64>,
    /// How far the camera centre moves between the centred and the freed
    /// principal point fits, as a share of the inliers' mean distance
    /// (improved path, unknown intrinsics, `Auto` policy): large where the
    /// pose hangs on a principal point the geometry does not pin.
    pub principal_point_shift: Option<f64>,
    /// The improved method's freed principal point (`Auto`), kept or not.
    pub free_principal_point: Option<[f64; 2]>,
    /// Where the lens's tangential terms were tried (`RadialMode::Prior`
    /// with `sigma_tangential`): `1 − rms(with) / rms(radial only)` over the
    /// radial camera's inliers; kept at `CalibrationOptions::tangential_min_gain`.
    pub tangential_rms_gain: Option<f64>,
    /// The lens test's gain on every correspondence (truncated at the
    /// RANSAC threshold), beside `radial_rms_gain`'s on the pinhole's inliers.
    pub radial_robust_gain: Option<f64>,
    /// What freeing the lens did to the pinhole camera in the lens test:
    /// its centre's move as a share of the mean distance to the pinhole's
    /// inliers' points, and its focal length's relative change. A large move
    /// the gain does not decide means the camera depends on a lens the data
    /// cannot tell.
    pub lens_sensitivity: Option<LensSensitivity>,
}

/// Why no camera came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("{have} correspondences (or distinct query features), {need} needed")]
    TooFewCorrespondences { have: usize, need: usize },
    #[error("no camera: {reason}")]
    NoCamera { reason: String },
    #[error("invalid input: {reason}")]
    InvalidInput { reason: String },
}

/// The query's camera on the mesh from `corr` (pixels of a `width × height`
/// query image, no distortion). `known`: intrinsics the caller trusts (a
/// phone's fx, fy, cx, cy), then only the pose is estimated — by P3P in
/// LO-RANSAC with either method, the paper's scoring its candidates on the
/// mesh. `focal_prior`: a focal length in pixels (EXIF) that bounds the
/// accepted ones by `options.focal_prior_factor`.
#[allow(clippy::too_many_arguments)]
pub fn calibrate<R: Rng + ?Sized>(
    corr: &Correspondences,
    caster: &RayCaster,
    width: u32,
    height: u32,
    known: Option<&Intrinsics>,
    focal_prior: Option<f64>,
    options: &CalibrationOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Calibration, CalibrationError> {
    check_input(corr, width, height, known)?;
    if let Some(k) = known.filter(|k| !k.distortion.is_zero()) {
        return calibrate_undistorted(corr, caster, k, options, rng, deadline);
    }
    let need = options.min_correspondences.max(3);
    if corr.len() < need {
        return Err(CalibrationError::TooFewCorrespondences {
            have: corr.len(),
            need,
        });
    }
    let mut pose = options.pose;
    if let Some(f) = focal_prior.filter(|f| f.is_finite() && *f > 0.0) {
        let size = width.max(height) as f64;
        let factor = options.focal_prior_factor.max(1.0);
        pose.min_focal_ratio = pose.min_focal_ratio.max(f / factor / size);
        pose.max_focal_ratio = pose.max_focal_ratio.min(f * factor / size);
    }
    match options.method {
        CalibrationMethod::Improved => improved(corr, width, height, known, &pose, options, rng, deadline),
        CalibrationMethod::Paper => paper(corr, caster, width, height, known, &pose, options, rng, deadline),
    }
}

/// [`calibrate`] with known intrinsics that include radial distortion: the
/// pixels undistorted with them, the pose found for the pinhole part, the
/// distortion put back (the pose is the same: one model, two coordinates).
fn calibrate_undistorted<R: Rng + ?Sized>(
    corr: &Correspondences,
    caster: &RayCaster,
    known: &Intrinsics,
    options: &CalibrationOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Calibration, CalibrationError> {
    let pinhole = Intrinsics {
        distortion: Default::default(),
        ..*known
    };
    // Same indices as `corr`; a pixel the model cannot undistort (outside
    // where it is invertible) is put far off the image, an outlier.
    let mut ideal = corr.clone();
    for u in &mut ideal.pixels {
        *u = match known.normalise(u) {
            Some(n) => Point2::new(pinhole.fx * n.x + pinhole.cx, pinhole.fy * n.y + pinhole.cy),
            None => Point2::new(-1e9, -1e9),
        };
    }
    let mut c = calibrate(
        &ideal,
        caster,
        known.width,
        known.height,
        Some(&pinhole),
        None,
        options,
        rng,
        deadline,
    )?;
    c.camera.intrinsics = *known;
    c.reprojection_rms_px = reprojection_rms(&c.camera, &corr.pixels, &corr.points, &c.inliers);
    Ok(c)
}

fn check_input(
    corr: &Correspondences,
    width: u32,
    height: u32,
    known: Option<&Intrinsics>,
) -> Result<(), CalibrationError> {
    let invalid = |reason: String| Err(CalibrationError::InvalidInput { reason });
    if corr.points.len() != corr.pixels.len() || corr.query_features.len() != corr.pixels.len() {
        return invalid(format!(
            "{} pixels, {} points, {} query features: the lengths must agree",
            corr.pixels.len(),
            corr.points.len(),
            corr.query_features.len()
        ));
    }
    if width == 0 || height == 0 {
        return invalid(format!("image size {width}×{height}"));
    }
    if let Some(k) = known {
        if k.distortion.p1 != 0.0 || k.distortion.p2 != 0.0 {
            return invalid(
                "known intrinsics with tangential distortion (p1, p2): only radial k1, k2 are modelled"
                    .into(),
            );
        }
        if !(k.fx > 0.0 && k.fy > 0.0 && k.fx.is_finite() && k.fy.is_finite()) {
            return invalid(format!("known focal lengths fx {} fy {}", k.fx, k.fy));
        }
        if (k.width, k.height) != (width, height) {
            return invalid(format!(
                "known intrinsics are for {}×{}, the image is {width}×{height}",
                k.width, k.height
            ));
        }
    }
    if corr.pixels.iter().any(|p| !p.x.is_finite() || !p.y.is_finite())
        || corr
            .points
            .iter()
            .any(|p| !p.coords.iter().all(|v| v.is_finite()))
    {
        return invalid("non-finite pixel or point".into());
    }
    Ok(())
}

fn pose_error(e: AbsolutePoseError) -> CalibrationError {
    match e {
        AbsolutePoseError::Ransac(RansacError::TooFewData { have, need }) => {
            CalibrationError::TooFewCorrespondences { have, need }
        }
        AbsolutePoseError::Ransac(e @ RansacError::NoModel { .. }) => CalibrationError::NoCamera {
            reason: e.to_string(),
        },
        AbsolutePoseError::Pose(e) => CalibrationError::InvalidInput {
            reason: e.to_string(),
        },
    }
}

/// Correspondences within `max_error` px of their reprojection, ascending.
fn reprojection_inliers(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    max_error: f64,
) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            camera
                .project(&points[i])
                .is_some_and(|u| (u - pixels[i]).norm() < max_error)
        })
        .collect()
}

fn reprojection_rms(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: &[usize],
) -> f64 {
    if subset.is_empty() {
        return 0.0;
    }
    let sum: f64 = subset
        .iter()
        .map(|&i| {
            camera
                .project(&points[i])
                .map_or(f64::INFINITY, |u| (u - pixels[i]).norm_squared())
        })
        .sum();
    (sum / subset.len() as f64).sqrt()
}

/// `sqrt(mean(min(e², τ²)))` over every correspondence, `e` the
/// reprojection error of `camera` and `τ` = `truncate` (pixels): the
/// truncated-quadratic (MSAC) score as an RMS, which compares two models
/// fairly whatever inliers each chose.
fn truncated_rms(camera: &Camera, pixels: &[Point2<f64>], points: &[Point3<f64>], truncate: f64) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let cap = truncate * truncate;
    let sum: f64 = points
        .iter()
        .zip(pixels)
        .map(|(x, u)| camera.project(x).map_or(cap, |p| (p - u).norm_squared().min(cap)))
        .sum();
    (sum / points.len() as f64).sqrt()
}

/// `|a.centre − b.centre|` over the mean distance from `a` to the points `subset`.
fn centre_shift(a: &Camera, b: &Camera, points: &[Point3<f64>], subset: &[usize]) -> f64 {
    let c = a.position();
    let mean = subset.iter().map(|&i| (points[i] - c).norm()).sum::<f64>() / subset.len().max(1) as f64;
    (b.position() - c).norm() / mean.max(1e-12)
}

/// [`Calibration::lens_sensitivity`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensSensitivity {
    pub centre_shift: f64,
    pub focal_change: f64,
}

/// Whether the data ask for a lens: the RMS gain of `with_lens` over
/// `pinhole` on the pinhole's inliers, and whether it reaches
/// `radial_min_gain`. (The pinhole's radial residual structure,
/// [`crate::engine::validate::radial_bias`], was tried as a second trigger
/// for mild lenses: on sceaux the plain photos' centred pinholes, 2–3 % of
/// the image from their true principal point, show as much of it.)
fn lens_asked_for(
    pinhole: &(Camera, Vec<usize>),
    with_lens: &(Camera, Vec<usize>),
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    options: &CalibrationOptions,
) -> (f64, bool) {
    let gain = 1.0
        - reprojection_rms(&with_lens.0, pixels, points, &pinhole.1)
            / reprojection_rms(&pinhole.0, pixels, points, &pinhole.1).max(1e-12);
    let asks = with_lens.0 != pinhole.0 && gain >= options.radial_min_gain;
    (gain, asks)
}

/// The lens's gain over the pinhole on every correspondence
/// ([`truncated_rms`] at `truncate` pixels).
fn lens_robust_gain(
    pinhole: &Camera,
    with_lens: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    truncate: f64,
) -> f64 {
    1.0 - truncated_rms(with_lens, pixels, points, truncate)
        / truncated_rms(pinhole, pixels, points, truncate).max(1e-12)
}

/// `camera` refined on `inliers` with its focal length free, the principal
/// point as `principal_point` and the radial distortion as `radial`, the
/// inliers re-selected from every correspondence and the camera refined
/// again while they move (at most five rounds: a distorted photo's pinhole
/// inliers cluster at its centre and reach outwards as the lens is found).
/// The input back when the refinement fails or its lens is not a plausible
/// one ([`Intrinsics::has_plausible_radial`]).
#[allow(clippy::too_many_arguments)]
fn refit(
    camera: &Camera,
    inliers: &[usize],
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    principal_point: PrincipalPointMode,
    radial: RadialMode,
    loss: RobustLoss,
    max_error: f64,
) -> (Camera, Vec<usize>) {
    let ropts = AbsolutePoseRefineOptions {
        loss,
        refine_focal: true,
        principal_point,
        radial,
        ..AbsolutePoseRefineOptions::default()
    };
    let mut cam = *camera;
    let mut inl = inliers.to_vec();
    for _ in 0..5 {
        let Ok(r) = refine_absolute_pose(&cam, pixels, points, Some(&inl), &ropts) else {
            break;
        };
        if !r.camera.intrinsics.has_plausible_radial() {
            break;
        }
        cam = r.camera;
        let next = reprojection_inliers(&cam, pixels, points, max_error);
        if next == inl || next.len() < 8 {
            break;
        }
        inl = next;
    }
    if cam == *camera {
        return (*camera, inliers.to_vec());
    }
    let inl = reprojection_inliers(&cam, pixels, points, max_error);
    (cam, inl)
}

#[allow(clippy::too_many_arguments)]
fn improved<R: Rng + ?Sized>(
    corr: &Correspondences,
    width: u32,
    height: u32,
    known: Option<&Intrinsics>,
    pose: &AbsolutePoseOptions,
    options: &CalibrationOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Calibration, CalibrationError> {
    let (pixels, points) = (&corr.pixels[..], &corr.points[..]);
    let report = match known {
        Some(k) => estimate_absolute_pose(pixels, points, k, pose, rng, deadline),
        None => estimate_absolute_pose_unknown_focal(pixels, points, width, height, pose, rng, deadline),
    }
    .map_err(pose_error)?;
    let mut camera = report.camera;
    let mut inliers = report.inliers;
    let mut pp_std = None;
    let mut pp_free = false;
    let mut pp_gain = None;
    let mut radial_gain = None;
    let mut pp_shift = None;
    let mut free_pp = None;
    let mut robust_gain = None;
    let mut lens_sensitivity = None;
    // The radial part first; the tangential terms are tried last, with
    // the principal point as decided (held at the centre, they would
    // stand in for an off-centre principal point).
    let (radial_mode, tangential_mode) = match options.radial {
        RadialMode::Prior {
            sigma_k1,
            sigma_k2,
            sigma_tangential: Some(t),
        } => (
            RadialMode::Prior {
                sigma_k1,
                sigma_k2,
                sigma_tangential: None,
            },
            sigma_k2.map(|_| RadialMode::Prior {
                sigma_k1,
                sigma_k2,
                sigma_tangential: Some(t),
            }),
        ),
        mode => (mode, None),
    };
    if known.is_none() {
        let size = width.max(height) as f64;
        let fit_with = |camera: &Camera, inliers: &[usize], principal_point: PrincipalPointMode, radial| {
            refit(
                camera,
                inliers,
                pixels,
                points,
                principal_point,
                radial,
                options.improved.loss,
                pose.ransac.max_error,
            )
        };
        let fit = |camera: &Camera, inliers: &[usize], principal_point: PrincipalPointMode| {
            fit_with(camera, inliers, principal_point, radial_mode)
        };
        // The pinhole RANSAC's camera with its lens (principal point at the
        // centre): a distorted photo's inliers then reach its edges. The
        // pinhole is the reference: the lens is kept where the data ask for it.
        let mut lens = RadialMode::Fixed;
        if options.radial != RadialMode::Fixed {
            let pinhole = fit_with(&camera, &inliers, PrincipalPointMode::Fixed, RadialMode::Fixed);
            let with_lens = fit(&pinhole.0, &pinhole.1, PrincipalPointMode::Fixed);
            let (gain, asks) = lens_asked_for(&pinhole, &with_lens, pixels, points, options);
            radial_gain = Some(gain);
            lens_sensitivity = Some(LensSensitivity {
                centre_shift: centre_shift(&pinhole.0, &with_lens.0, points, &pinhole.1),
                focal_change: with_lens.0.intrinsics.fx / pinhole.0.intrinsics.fx - 1.0,
            });
            robust_gain = Some(lens_robust_gain(
                &pinhole.0,
                &with_lens.0,
                pixels,
                points,
                pose.ransac.max_error,
            ));
            // Otherwise the RANSAC's camera goes on as it came.
            if asks {
                (camera, inliers) = with_lens;
                lens = radial_mode;
            }
        }
        let pp_prior = |sigma_ratio: f64| PrincipalPointMode::Prior {
            sigma_px: sigma_ratio * size,
        };
        match options.improved.principal_point {
            PrincipalPointPolicy::Centre => {}
            PrincipalPointPolicy::Prior { sigma_ratio } => {
                (camera, inliers) = fit_with(&camera, &inliers, pp_prior(sigma_ratio), lens);
                pp_free = true;
            }
            PrincipalPointPolicy::Auto {
                max_std_ratio,
                sigma_ratio,
                min_rms_gain,
            } => {
                let (free, free_inliers) = fit_with(&camera, &inliers, pp_prior(sigma_ratio), lens);
                pp_shift = Some(centre_shift(&camera, &free, points, &inliers));
                let std = principal_point_std(&free, pixels, points, Some(&free_inliers));
                pp_std = std.map(|s| [s.x, s.y]);
                let centred_rms = reprojection_rms(&camera, pixels, points, &inliers);
                let gain = 1.0 - reprojection_rms(&free, pixels, points, &inliers) / centred_rms.max(1e-12);
                pp_gain = Some(gain);
                // A lens's distortion is centred on the principal point: with
                // a lens the pattern pins it, and held at the centre it pulls
                // the pose (sceaux as the camera wrote it: median position
                // error 0.086 units centred, 0.022 free).
                free_pp = Some([free.intrinsics.cx, free.intrinsics.cy]);
                if free_inliers.len() >= 8
                    && (lens != RadialMode::Fixed
                        || (std.is_some_and(|s| s.max() <= max_std_ratio * size) && gain >= min_rms_gain))
                {
                    (camera, inliers) = (free, free_inliers);
                    pp_free = true;
                }
            }
        }
    }
    let mut tangential_gain = None;
    if let Some(mode) = tangential_mode.filter(|_| known.is_none() && !camera.intrinsics.distortion.is_zero())
    {
        let size = width.max(height) as f64;
        let principal_point = match options.improved.principal_point {
            PrincipalPointPolicy::Prior { sigma_ratio } | PrincipalPointPolicy::Auto { sigma_ratio, .. }
                if pp_free =>
            {
                PrincipalPointMode::Prior {
                    sigma_px: sigma_ratio * size,
                }
            }
            _ => PrincipalPointMode::Fixed,
        };
        let with = refit(
            &camera,
            &inliers,
            pixels,
            points,
            principal_point,
            mode,
            options.improved.loss,
            pose.ransac.max_error,
        );
        let gain = 1.0
            - reprojection_rms(&with.0, pixels, points, &inliers)
                / reprojection_rms(&camera, pixels, points, &inliers).max(1e-12);
        tangential_gain = Some(gain);
        if with.0 != camera && gain >= options.tangential_min_gain {
            (camera, inliers) = with;
        }
    }
    let reprojection_rms_px = reprojection_rms(&camera, pixels, points, &inliers);
    Ok(Calibration {
        camera,
        inliers,
        method: CalibrationMethod::Improved,
        iterations: report.ransac_iterations,
        reprojection_rms_px,
        mean_mesh_distance: None,
        stopped_by_deadline: report.stopped_by_deadline,
        principal_point_std_px: pp_std,
        principal_point_free: pp_free,
        principal_point_rms_gain: pp_gain,
        radial_rms_gain: radial_gain,
        principal_point_shift: pp_shift,
        free_principal_point: free_pp,
        tangential_rms_gain: tangential_gain,
        radial_robust_gain: robust_gain,
        lens_sensitivity,
    })
}

#[allow(clippy::too_many_arguments)]
fn paper<R: Rng + ?Sized>(
    corr: &Correspondences,
    caster: &RayCaster,
    width: u32,
    height: u32,
    known: Option<&Intrinsics>,
    pose: &AbsolutePoseOptions,
    options: &CalibrationOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Calibration, CalibrationError> {
    let p = &options.paper;
    let scorer = MeshScorer::new(caster, corr, p.threshold_px);
    let sample_size = if known.is_some() { 3 } else { p.sample_size };
    if scorer.num_features() < sample_size {
        return Err(CalibrationError::TooFewCorrespondences {
            have: scorer.num_features(),
            need: sample_size,
        });
    }
    let settings = MeshRansacSettings {
        min_iterations: p.min_iterations,
        max_iterations: p.max_iterations.max(p.min_iterations),
        confidence: p.confidence,
        max_miss_ratio: p.max_miss_ratio,
        far_counts_as_miss: p.far_counts_as_miss,
        local_optimization: p.local_optimization,
        min_inliers: pose.ransac.min_inliers,
    };
    let (pixels, points) = (&corr.pixels[..], &corr.points[..]);
    let invalid = |e: crate::engine::solvers::PoseError| CalibrationError::InvalidInput {
        reason: e.to_string(),
    };
    let result = match known {
        Some(k) => {
            let est = P3pEstimator::new(pixels, points, k, pose.lo_max_iterations).map_err(invalid)?;
            mesh_ransac(&est, &scorer, &|_| *k, &|_, _| None, &settings, rng, deadline)
        }
        None => {
            let size = width.max(height) as f64;
            let est = TsaiEstimator::new(
                pixels,
                points,
                Vector2::new(width as f64 / 2.0, height as f64 / 2.0),
                Some(&corr.query_features),
                sample_size,
                (pose.min_focal_ratio * size, pose.max_focal_ratio * size),
                pose.lo_max_iterations,
            )
            .map_err(invalid)?;
            let intrinsics_of = |m: &PoseModel| Intrinsics::centred(width, height, m.focal);
            let (min_focal, max_focal) = (pose.min_focal_ratio * size, pose.max_focal_ratio * size);
            let robust = AbsolutePoseRefineOptions {
                loss: RobustLoss::Cauchy {
                    scale: pose.ransac.max_error,
                },
                refine_focal: true,
                principal_point: PrincipalPointMode::Fixed,
                radial: RadialMode::Fixed,
                lm: LmOptions {
                    max_iterations: 15,
                    ..AbsolutePoseRefineOptions::default().lm
                },
            };
            let polish = |m: &PoseModel, sample: &[usize]| -> Option<PoseModel> {
                if !p.robust_sample_fit {
                    return None;
                }
                let start = Camera::new(intrinsics_of(m), m.cam_from_world());
                let r = refine_absolute_pose(&start, pixels, points, Some(sample), &robust).ok()?;
                let f = r.camera.intrinsics.fx;
                (f >= min_focal && f <= max_focal).then(|| PoseModel::new(r.camera.cam_from_world, f))
            };
            mesh_ransac(&est, &scorer, &intrinsics_of, &polish, &settings, rng, deadline)
        }
    };
    let result = result.map_err(|f| CalibrationError::NoCamera {
        reason: format!(
            "{} of {} candidate cameras from {} iterations had {:.0} % misses or more, the others fewer than {} mesh inliers{}",
            f.rejected_by_misses,
            f.candidates,
            f.iterations,
            100.0 * p.max_miss_ratio,
            pose.ransac.min_inliers,
            if f.stopped_by_deadline {
                " (stopped by the deadline)"
            } else {
                ""
            }
        ),
    })?;
    // The paper's pinhole with its lens (Tsai's model has a radial term; a
    // photo as the camera wrote it needs it): refined on the mesh inliers,
    // the inliers then those within the reprojection threshold; kept where
    // it lowers their RMS by `radial_min_gain`, as on the improved path.
    let (mut camera, mut inliers) = (result.camera, result.score.inliers);
    let mut radial_gain = None;
    let mut pp_free = false;
    if known.is_none() && options.radial != RadialMode::Fixed {
        let with_lens = refit(
            &camera,
            &inliers,
            pixels,
            points,
            PrincipalPointMode::Fixed,
            options.radial,
            options.improved.loss,
            pose.ransac.max_error,
        );
        let (gain, asks) = lens_asked_for(&(camera, inliers.clone()), &with_lens, pixels, points, options);
        radial_gain = Some(gain);
        if asks {
            // With a lens the principal point is its centre: freed, as on
            // the improved path.
            let sigma_ratio = match options.improved.principal_point {
                PrincipalPointPolicy::Prior { sigma_ratio }
                | PrincipalPointPolicy::Auto { sigma_ratio, .. } => sigma_ratio,
                PrincipalPointPolicy::Centre => 0.05,
            };
            let size = width.max(height) as f64;
            pp_free = true;
            (camera, inliers) = refit(
                &with_lens.0,
                &with_lens.1,
                pixels,
                points,
                PrincipalPointMode::Prior {
                    sigma_px: sigma_ratio * size,
                },
                options.radial,
                options.improved.loss,
                pose.ransac.max_error,
            );
        }
    }
    let reprojection_rms_px = reprojection_rms(&camera, pixels, points, &inliers);
    Ok(Calibration {
        camera,
        inliers,
        method: CalibrationMethod::Paper,
        iterations: result.iterations,
        reprojection_rms_px,
        mean_mesh_distance: Some(result.score.mean_inlier_distance),
        stopped_by_deadline: result.stopped_by_deadline,
        principal_point_std_px: None,
        principal_point_free: pp_free,
        principal_point_rms_gain: None,
        radial_rms_gain: radial_gain,
        principal_point_shift: None,
        free_principal_point: None,
        tangential_rms_gain: None,
        radial_robust_gain: None,
        lens_sensitivity: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::deadline::{NoDeadline, PollBudget};
    use crate::engine::mesh::Mesh;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn add_box(pos: &mut Vec<Point3<f64>>, tris: &mut Vec<[u32; 3]>, lo: [f64; 3], hi: [f64; 3]) {
        let b = pos.len() as u32;
        for i in 0..8 {
            pos.push(Point3::new(
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ));
        }
        for q in [
            [0, 1, 3, 2],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 3, 7, 5],
        ] {
            tris.push([b + q[0], b + q[1], b + q[2]]);
            tris.push([b + q[0], b + q[2], b + q[3]]);
        }
    }

    /// A closed room 20 × 20 × 8 with three blocks in it.
    fn room() -> Mesh {
        let (mut pos, mut tris) = (Vec::new(), Vec::new());
        add_box(&mut pos, &mut tris, [-10.0, -10.0, 0.0], [10.0, 10.0, 8.0]);
        add_box(&mut pos, &mut tris, [2.0, 1.0, 0.0], [5.0, 4.0, 3.0]);
        add_box(&mut pos, &mut tris, [-4.0, 3.0, 0.0], [-1.0, 6.0, 5.0]);
        add_box(&mut pos, &mut tris, [4.0, -5.0, 0.0], [7.0, -2.0, 2.0]);
        Mesh::new(pos, tris).unwrap()
    }

    fn true_camera(k: Intrinsics) -> Camera {
        Camera::look_at(
            k,
            Point3::new(-7.0, -7.0, 1.7),
            Point3::new(3.0, 3.0, 2.0),
            Vector3::z(),
        )
    }

    /// `features` query features seen by `truth` on the mesh, 0.5 px noise;
    /// a share `outliers` of them gets a wrong mesh point; a share
    /// `duplicates` gets a second correspondence (a wrong point half the
    /// time, the right one re-lifted with 1 cm noise otherwise).
    fn correspondences(
        caster: &RayCaster,
        truth: &Camera,
        seed: u64,
        features: usize,
        outliers: f64,
        duplicates: f64,
    ) -> Correspondences {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let k = truth.intrinsics;
        let random_pixel = |rng: &mut ChaCha8Rng| {
            Point2::new(
                rng.random_range(0.0..k.width as f64),
                rng.random_range(0.0..k.height as f64),
            )
        };
        let seen = |rng: &mut ChaCha8Rng| loop {
            let u = random_pixel(rng);
            if let Some(h) = caster.closest_hit(&truth.ray_in_world(&u).unwrap(), f64::INFINITY) {
                return (u, h.point_in_world);
            }
        };
        let mut corr = Correspondences::default();
        for f in 0..features {
            let (u, p) = seen(&mut rng);
            let noisy = u + Vector2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
            let point = if rng.random::<f64>() < outliers {
                seen(&mut rng).1
            } else {
                p
            };
            corr.pixels.push(noisy);
            corr.points.push(point);
            corr.query_features.push(f);
            if rng.random::<f64>() < duplicates {
                let second = if rng.random::<bool>() {
                    seen(&mut rng).1
                } else {
                    p + Vector3::new(
                        rng.random_range(-0.01..0.01),
                        rng.random_range(-0.01..0.01),
                        rng.random_range(-0.01..0.01),
                    )
                };
                corr.pixels.push(noisy);
                corr.points.push(second);
                corr.query_features.push(f);
            }
        }
        corr
    }

    fn options(method: CalibrationMethod) -> CalibrationOptions {
        CalibrationOptions {
            method,
            ..CalibrationOptions::default()
        }
    }

    fn run(
        corr: &Correspondences,
        caster: &RayCaster,
        k: &Intrinsics,
        known: Option<&Intrinsics>,
        options: &CalibrationOptions,
        deadline: &dyn Deadline,
    ) -> Result<Calibration, CalibrationError> {
        calibrate(
            corr,
            caster,
            k.width,
            k.height,
            known,
            None,
            options,
            &mut ChaCha8Rng::seed_from_u64(7),
            deadline,
        )
    }

    #[test]
    fn both_methods_recover_the_camera_at_40_percent_outliers_with_duplicates() {
        let caster = RayCaster::new(&room(), &Default::default());
        let k = Intrinsics::centred(1200, 900, 1000.0);
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 1, 500, 0.4, 0.3);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let c = run(&corr, &caster, &k, None, &options(method), &NoDeadline).unwrap();
            let e = c.camera.error_to(&truth);
            assert!(
                e.position < 0.03 && e.rotation_deg < 0.15 && e.focal_rel < 0.005,
                "{method:?}: {e:?}"
            );
            assert_eq!(c.method, method);
            // About 60 % of the first correspondences plus half the duplicates.
            let share = c.inliers.len() as f64 / corr.len() as f64;
            assert!((0.45..0.75).contains(&share), "{method:?}: inlier share {share}");
            assert!(
                c.reprojection_rms_px < 3.0,
                "{method:?}: rms {}",
                c.reprojection_rms_px
            );
            assert_eq!(c.mean_mesh_distance.is_some(), method == CalibrationMethod::Paper);
            assert!(!c.stopped_by_deadline);
        }
    }

    #[test]
    fn improved_method_frees_an_off_centre_principal_point_the_geometry_pins() {
        let caster = RayCaster::new(&room(), &Default::default());
        let mut k = Intrinsics::centred(1200, 900, 1000.0);
        k.cx += 45.0;
        k.cy -= 35.0;
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 2, 800, 0.3, 0.0);
        let auto = run(
            &corr,
            &caster,
            &k,
            None,
            &options(CalibrationMethod::Improved),
            &NoDeadline,
        )
        .unwrap();
        assert!(auto.principal_point_free, "std {:?}", auto.principal_point_std_px);
        let ki = &auto.camera.intrinsics;
        let pp_error = Vector2::new(ki.cx - k.cx, ki.cy - k.cy).norm();
        let e = auto.camera.error_to(&truth);
        assert!(pp_error < 6.0, "principal point off by {pp_error} px");
        assert!(e.position < 0.03 && e.focal_rel < 0.005, "{e:?}");
        // At the centre the same data give a visibly worse camera.
        let mut centre = options(CalibrationMethod::Improved);
        centre.improved.principal_point = PrincipalPointPolicy::Centre;
        let c = run(&corr, &caster, &k, None, &centre, &NoDeadline).unwrap();
        assert!(!c.principal_point_free);
        assert_eq!((c.camera.intrinsics.cx, c.camera.intrinsics.cy), (600.0, 450.0));
        assert!(c.camera.error_to(&truth).position > 2.0 * e.position.max(0.005));
    }

    #[test]
    fn known_intrinsics_are_kept_and_the_pose_recovered_by_both_methods() {
        let caster = RayCaster::new(&room(), &Default::default());
        let mut k = Intrinsics::centred(1200, 900, 1000.0);
        k.cx += 45.0;
        k.cy -= 35.0;
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 3, 400, 0.4, 0.2);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let c = run(&corr, &caster, &k, Some(&k), &options(method), &NoDeadline).unwrap();
            assert_eq!(c.camera.intrinsics, k, "{method:?}");
            let e = c.camera.error_to(&truth);
            assert!(e.position < 0.02 && e.rotation_deg < 0.1, "{method:?}: {e:?}");
        }
    }

    /// A photo as the camera wrote it: barrel distortion k1 = −0.15,
    /// k2 = 0.05 and a principal point off the centre.
    fn distorted_truth() -> (Intrinsics, Camera) {
        let mut k = Intrinsics::centred(1200, 900, 1000.0);
        k.cx += 25.0;
        k.cy -= 20.0;
        k.distortion.k1 = -0.15;
        k.distortion.k2 = 0.05;
        (k, true_camera(k))
    }

    #[test]
    fn both_methods_find_the_lens_of_a_distorted_photo_and_a_pinhole_does_not_fit_it() {
        let caster = RayCaster::new(&room(), &Default::default());
        let (k, truth) = distorted_truth();
        let corr = correspondences(&caster, &truth, 4, 800, 0.3, 0.0);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let c = run(&corr, &caster, &k, None, &options(method), &NoDeadline).unwrap();
            let e = c.camera.error_to(&truth);
            let d = c.camera.intrinsics.distortion;
            assert!(
                c.radial_rms_gain.unwrap() > 0.25,
                "{method:?}: {:?}",
                c.radial_rms_gain
            );
            assert!((d.k1 + 0.15).abs() < 0.02, "{method:?}: {d:?}");
            assert!(
                e.position < 0.05 && e.rotation_deg < 0.2 && e.focal_rel < 0.01,
                "{method:?}: {e:?}"
            );
            assert!(
                c.reprojection_rms_px < 1.0,
                "{method:?}: rms {}",
                c.reprojection_rms_px
            );
            // The same data fitted by a pinhole: the focal and the pose
            // absorb the distortion, and the residuals show it.
            let pinhole = CalibrationOptions {
                radial: RadialMode::Fixed,
                ..options(method)
            };
            let p = run(&corr, &caster, &k, None, &pinhole, &NoDeadline).unwrap();
            assert!(p.camera.intrinsics.distortion.is_zero());
            let pe = p.camera.error_to(&truth);
            assert!(
                pe.position > 3.0 * e.position.max(0.01) || pe.focal_rel > 3.0 * e.focal_rel.max(0.003),
                "{method:?}: pinhole {pe:?} lens {e:?}"
            );
            assert!(p.reprojection_rms_px > 2.0 * c.reprojection_rms_px, "{method:?}");
        }
    }

    #[test]
    fn a_pinhole_calibration_takes_a_lens_found_elsewhere_only_where_it_explains_its_points() {
        let caster = RayCaster::new(&room(), &Default::default());
        // Barrel distortion about a centred principal point (held by the
        // borrowing).
        let mut k = Intrinsics::centred(1200, 900, 1000.0);
        k.distortion.k1 = -0.15;
        k.distortion.k2 = 0.05;
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 4, 800, 0.3, 0.0);
        let pinhole = CalibrationOptions {
            radial: RadialMode::Fixed,
            ..options(CalibrationMethod::Improved)
        };
        let own = run(&corr, &caster, &k, None, &pinhole, &NoDeadline).unwrap();
        assert!(own.camera.intrinsics.distortion.is_zero());
        // The true lens: taken, and the camera comes near the truth.
        let (borrowed, gain) =
            with_borrowed_lens(&own, &corr, k.distortion, &pinhole).expect("the true lens");
        assert!(gain > 0.2, "gain {gain}");
        assert_eq!(borrowed.camera.intrinsics.distortion, k.distortion);
        let (e, own_e) = (borrowed.camera.error_to(&truth), own.camera.error_to(&truth));
        assert!(
            e.position < 0.5 * own_e.position && e.focal_rel < 0.5 * own_e.focal_rel,
            "borrowed {e:?}, own {own_e:?}"
        );
        assert!(borrowed.reprojection_rms_px < own.reprojection_rms_px);
        // No lens, or a calibration that has its own: nothing to take.
        assert!(with_borrowed_lens(&own, &corr, Default::default(), &pinhole).is_none());
        assert!(with_borrowed_lens(&borrowed, &corr, k.distortion, &pinhole).is_none());
        // An undistorted photo offered a lens it does not have: refused.
        let plain = Intrinsics::centred(1200, 900, 1000.0);
        let plain_truth = true_camera(plain);
        let plain_corr = correspondences(&caster, &plain_truth, 5, 500, 0.3, 0.0);
        let plain_own = run(&plain_corr, &caster, &plain, None, &pinhole, &NoDeadline).unwrap();
        assert!(with_borrowed_lens(&plain_own, &plain_corr, k.distortion, &pinhole).is_none());
    }

    #[test]
    fn a_lens_refit_recovers_a_mild_lens_the_gain_test_left_out_and_passes_the_model_check() {
        use crate::engine::validate::{RadialBiasOptions, radial_bias};
        let caster = RayCaster::new(&room(), &Default::default());
        let mut k = Intrinsics::centred(1200, 900, 1000.0);
        k.distortion.k1 = -0.08;
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 4, 800, 0.3, 0.0);
        // A lens test that never keeps a lens: the pinhole goes on.
        let strict = CalibrationOptions {
            radial_min_gain: 2.0,
            ..options(CalibrationMethod::Improved)
        };
        let own = run(&corr, &caster, &k, None, &strict, &NoDeadline).unwrap();
        assert!(own.camera.intrinsics.distortion.is_zero());
        let bias_options = RadialBiasOptions::default();
        let bias =
            |c: &Calibration| radial_bias(&c.camera, &corr.pixels, &corr.points, &c.inliers, &bias_options);
        assert!(!bias(&own).fits(&bias_options), "{:?}", bias(&own));
        let refit = with_lens_refit(&own, &corr, 1200, 900, &strict).expect("a lens");
        assert!(bias(&refit).fits(&bias_options), "{:?}", bias(&refit));
        assert!(
            (refit.camera.intrinsics.distortion.k1 + 0.08).abs() < 0.02,
            "{:?}",
            refit.camera.intrinsics
        );
        let (e, own_e) = (refit.camera.error_to(&truth), own.camera.error_to(&truth));
        assert!(
            e.position < 0.5 * own_e.position,
            "refit {e:?}, pinhole {own_e:?}"
        );
        // A camera with a lens already, or no lens mode: nothing to refit.
        assert!(with_lens_refit(&refit, &corr, 1200, 900, &strict).is_none());
        let fixed = CalibrationOptions {
            radial: RadialMode::Fixed,
            ..strict
        };
        assert!(with_lens_refit(&own, &corr, 1200, 900, &fixed).is_none());
    }

    #[test]
    fn an_undistorted_photo_keeps_its_pinhole() {
        let caster = RayCaster::new(&room(), &Default::default());
        let k = Intrinsics::centred(1200, 900, 1000.0);
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 5, 500, 0.3, 0.0);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let c = run(&corr, &caster, &k, None, &options(method), &NoDeadline).unwrap();
            assert!(
                c.camera.intrinsics.distortion.is_zero(),
                "{method:?}: {:?}",
                c.camera.intrinsics
            );
            assert!(c.radial_rms_gain.unwrap() < 0.25, "{method:?}");
        }
    }

    #[test]
    fn known_intrinsics_with_radial_distortion_give_the_pose() {
        let caster = RayCaster::new(&room(), &Default::default());
        let (k, truth) = distorted_truth();
        let corr = correspondences(&caster, &truth, 6, 400, 0.4, 0.0);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let c = run(&corr, &caster, &k, Some(&k), &options(method), &NoDeadline).unwrap();
            assert_eq!(c.camera.intrinsics, k, "{method:?}");
            let e = c.camera.error_to(&truth);
            assert!(e.position < 0.02 && e.rotation_deg < 0.1, "{method:?}: {e:?}");
            assert!(
                c.reprojection_rms_px < 1.0,
                "{method:?}: rms {}",
                c.reprojection_rms_px
            );
        }
    }

    #[test]
    fn candidates_with_ten_percent_misses_are_out() {
        // A wall; 15 % of the query features see points just beyond its
        // edge, which the mesh does not hold: through the true camera their
        // rays miss, and so they do through every candidate near it.
        let mesh = Mesh::new(
            vec![
                Point3::new(-5.0, 0.0, 0.0),
                Point3::new(5.0, 0.0, 0.0),
                Point3::new(5.0, 0.0, 6.0),
                Point3::new(-5.0, 0.0, 6.0),
                // A second, slanted panel: the points are not coplanar.
                Point3::new(5.0, 0.0, 0.0),
                Point3::new(8.0, 4.0, 0.0),
                Point3::new(8.0, 4.0, 6.0),
                Point3::new(5.0, 0.0, 6.0),
            ],
            vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
        )
        .unwrap();
        let caster = RayCaster::new(&mesh, &Default::default());
        let k = Intrinsics::centred(1000, 800, 900.0);
        let truth = Camera::look_at(
            k,
            Point3::new(0.0, -12.0, 3.0),
            Point3::new(1.0, 0.0, 3.0),
            Vector3::z(),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut corr = Correspondences::default();
        while corr.len() < 300 {
            let u = Point2::new(rng.random_range(0.0..1000.0), rng.random_range(0.0..800.0));
            let ray = truth.ray_in_world(&u).unwrap();
            let point = match caster.closest_hit(&ray, f64::INFINITY) {
                Some(h) if corr.len() % 100 >= 15 => h.point_in_world,
                None if corr.len() % 100 < 15 => truth.unproject(&u, rng.random_range(10.0..14.0)).unwrap(),
                _ => continue,
            };
            corr.query_features.push(corr.len());
            corr.pixels.push(u);
            corr.points.push(point);
        }
        let scorer = MeshScorer::new(&caster, &corr, 8.0);
        let at_truth = scorer.score(&truth);
        assert_eq!((at_truth.misses, at_truth.far), (45, 0));
        assert!(at_truth.mean_inlier_distance < 1e-6);
        let strict = options(CalibrationMethod::Paper);
        let err = run(&corr, &caster, &k, None, &strict, &NoDeadline).unwrap_err();
        assert!(matches!(err, CalibrationError::NoCamera { .. }), "{err:?}");
        let mut lenient = strict;
        lenient.paper.max_miss_ratio = 0.2;
        let c = run(&corr, &caster, &k, None, &lenient, &NoDeadline).unwrap();
        assert!(c.camera.error_to(&truth).position < 0.01);
        // The literal rule (far hits are misses too) refuses 40 % wrong matches.
        let room_caster = RayCaster::new(&room(), &Default::default());
        let kr = Intrinsics::centred(1200, 900, 1000.0);
        let noisy = correspondences(&room_caster, &true_camera(kr), 5, 300, 0.4, 0.0);
        let mut literal = strict;
        literal.paper.far_counts_as_miss = true;
        literal.paper.max_iterations = 300;
        assert!(matches!(
            run(&noisy, &room_caster, &kr, None, &literal, &NoDeadline),
            Err(CalibrationError::NoCamera { .. })
        ));
    }

    #[test]
    fn deadline_stops_both_methods() {
        let caster = RayCaster::new(&room(), &Default::default());
        let k = Intrinsics::centred(1200, 900, 1000.0);
        let corr = correspondences(&caster, &true_camera(k), 6, 300, 0.4, 0.0);
        for method in [CalibrationMethod::Paper, CalibrationMethod::Improved] {
            let err = run(&corr, &caster, &k, None, &options(method), &PollBudget::new(0)).unwrap_err();
            assert!(
                matches!(err, CalibrationError::NoCamera { .. }),
                "{method:?}: {err:?}"
            );
        }
        let mut opts = options(CalibrationMethod::Paper);
        opts.paper.min_iterations = 1000;
        if let Ok(c) = run(&corr, &caster, &k, None, &opts, &PollBudget::new(40)) {
            assert!(c.stopped_by_deadline && c.iterations == 40, "{c:?}");
        }
        let mut opts = options(CalibrationMethod::Improved);
        opts.pose.ransac.min_iterations = 1000;
        let c = run(&corr, &caster, &k, None, &opts, &PollBudget::new(300)).unwrap();
        assert!(c.stopped_by_deadline && c.iterations == 300);
    }

    #[test]
    fn too_few_correspondences_or_features_and_bad_input_are_errors() {
        let caster = RayCaster::new(&room(), &Default::default());
        let k = Intrinsics::centred(1200, 900, 1000.0);
        let corr = correspondences(&caster, &true_camera(k), 7, 10, 0.0, 0.0);
        let err = run(
            &corr,
            &caster,
            &k,
            None,
            &options(CalibrationMethod::Improved),
            &NoDeadline,
        );
        assert_eq!(
            err.unwrap_err(),
            CalibrationError::TooFewCorrespondences { have: 10, need: 20 }
        );
        // 30 correspondences but 15 query features: too few for a Tsai sample.
        let mut dup = correspondences(&caster, &true_camera(k), 8, 15, 0.0, 0.0);
        let copy = dup.clone();
        dup.pixels.extend(copy.pixels);
        dup.points.extend(copy.points);
        dup.query_features.extend(copy.query_features);
        let err = run(
            &dup,
            &caster,
            &k,
            None,
            &options(CalibrationMethod::Paper),
            &NoDeadline,
        );
        assert_eq!(
            err.unwrap_err(),
            CalibrationError::TooFewCorrespondences { have: 15, need: 20 }
        );
        dup.query_features.pop();
        assert!(matches!(
            run(
                &dup,
                &caster,
                &k,
                None,
                &options(CalibrationMethod::Paper),
                &NoDeadline
            ),
            Err(CalibrationError::InvalidInput { .. })
        ));
        let mut distorted = k;
        distorted.distortion.p1 = 0.01;
        let corr = correspondences(&caster, &true_camera(k), 9, 50, 0.0, 0.0);
        assert!(matches!(
            run(
                &corr,
                &caster,
                &k,
                Some(&distorted),
                &options(CalibrationMethod::Improved),
                &NoDeadline
            ),
            Err(CalibrationError::InvalidInput { .. })
        ));
    }

    #[test]
    fn focal_prior_bounds_the_focal_and_methods_serialise_lowercase() {
        let caster = RayCaster::new(&room(), &Default::default());
        let k = Intrinsics::centred(1200, 900, 1000.0);
        let truth = true_camera(k);
        let corr = correspondences(&caster, &truth, 10, 300, 0.3, 0.0);
        let opts = options(CalibrationMethod::Improved);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let good = calibrate(
            &corr,
            &caster,
            1200,
            900,
            None,
            Some(1050.0),
            &opts,
            &mut rng,
            &NoDeadline,
        )
        .unwrap();
        assert!(good.camera.error_to(&truth).focal_rel < 0.005);
        // A prior three times too long admits no camera near the truth.
        let bad = calibrate(
            &corr,
            &caster,
            1200,
            900,
            None,
            Some(3000.0),
            &opts,
            &mut rng,
            &NoDeadline,
        );
        assert!(bad.is_err() || bad.unwrap().camera.intrinsics.fx >= 2000.0);
        assert_eq!(
            serde_json::to_string(&CalibrationMethod::Paper).unwrap(),
            "\"paper\""
        );
        assert_eq!(
            serde_json::from_str::<CalibrationMethod>("\"improved\"").unwrap(),
            CalibrationMethod::Improved
        );
        assert_eq!(CalibrationMethod::default(), CalibrationMethod::Improved);
    }
}
