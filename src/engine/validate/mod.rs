//! The paper's unsupervised validation of a calibrated camera.
//!
//! Two independent estimates of the query camera exist: C_X, calibrated on
//! the mesh (frame σ), and B_X, the query's camera in the local structure
//! from motion (its own frame γ). [`validate`] brings B_X into σ and asks
//! whether both cameras see the same mesh:
//!
//! 1. `sigma_from_gamma`, a similarity, by RANSAC over camera centres: the
//!    support photos' SfM centres (γ) against their known calibrations' (σ),
//!    the scale bounded around the ratio of the two sets' bounding boxes,
//!    each sample solved in closed form (Horn/Umeyama), the best model the one
//!    with the least truncated sum of squared centre distances (MSAC);
//! 2. B_X mapped into σ: rotation composed, centre transformed, intrinsics
//!    kept (a similarity only rescales camera coordinates, which leaves the
//!    image unchanged);
//! 3. two low-resolution range maps of the mesh, from C_X and from the mapped
//!    B_X, at the same size; compared by [`compare_range_maps`] (normalised
//!    together, background = +∞): accept iff E_XOR and E_SSD are both under
//!    their thresholds.
//!
//! A photo that shows sky or ground beyond the mesh is no problem: both
//! cameras see the same background there, which E_XOR does not count. What
//! the check cannot see is an error along which the mesh looks the same
//! (sliding along a long uniform wall).
//!
//! The centre residuals, the rotation agreement of the support cameras and
//! the gap between the two query centres are returned with the verdict so a
//! caller can tell a bad similarity from a bad calibration.

mod maps;
pub mod model_fit;

pub use maps::{ValidationMetrics, ValidationOptions, compare_range_maps};
pub use model_fit::{RadialBias, RadialBiasOptions, RingSignificance, radial_bias};

use nalgebra::Point3;
use rand::Rng;

use crate::engine::cmp::not_at_most;
use crate::engine::deadline::NoDeadline;
use crate::engine::estimators::similarity::{
    SimilarityRansacError, SimilarityRansacOptions, bounding_box_prior, estimate_similarity,
};
use crate::engine::geometry::{Camera, Intrinsics, Sim3};
use crate::engine::mesh::{Aabb, DepthKind, DepthMap, DepthMapOptions, RayCaster, render_depth};
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::RansacOptions;

/// Options of [`validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValidateOptions {
    /// E_XOR and E_SSD thresholds (paper: 0.15 and 0.05).
    pub thresholds: ValidationOptions,
    /// Width of both range maps, pixels; the height keeps the calibrated
    /// camera's aspect. Default 64 (the paper's maps are low resolution: the
    /// check is about the silhouette and depth layout, not detail; on the
    /// synthetic plaza 96 px catch no more wrong cameras, at twice the time).
    pub map_width: u32,
    /// Fewer support cameras than this (and never fewer than 3, the minimal
    /// sample) is [`ValidationError::TooFewCameras`]. Default 3.
    pub min_cameras: usize,
    /// Share of the support cameras whose centres must agree with the
    /// similarity. Default 0.5: a model that only a minority supports is not
    /// trusted (any three centres fit some similarity almost exactly, even a
    /// mirror image of the scene).
    pub min_inlier_ratio: f64,
    /// Inlier threshold on centre distances, as a fraction of the diagonal of
    /// the bounding box of the support centres in σ (σ's unit is arbitrary:
    /// metres, or SfM units). Default 0.05. Replaces
    /// `similarity.ransac.max_error`.
    pub centre_tolerance: f64,
    /// The bounding-box scale prior admits scales within this factor of the
    /// ratio of the two boxes' diagonals. Default 2 (an axis-aligned box's
    /// diagonal changes by at most √3 under rotation). Used when
    /// `similarity.scale_prior` is `None`.
    pub scale_tolerance: f64,
    /// RANSAC over the centres. `ransac.min_inliers` is raised to what
    /// `min_cameras` and `min_inlier_ratio` require.
    pub similarity: SimilarityRansacOptions,
    /// Largest [`Validation::rotation_rms_deg`] accepted before the
    /// similarity is refused ([`ValidationError::RotationMismatch`]). Default
    /// 15°. Centres alone cannot tell a scene from its mirror image when the
    /// cameras stand on one plane (all at eye height): the support cameras'
    /// orientations can, and then disagree by up to 180°.
    pub max_rotation_rms_deg: f64,
    /// Also require the two camera estimates to agree directly (not in the
    /// paper; default `None`). The range maps are blind to some errors: a
    /// pan or roll of 20° in front of façades at similar distances changes
    /// them little once normalised by the full depth range (measured on the
    /// synthetic plaza: see the tests), so a caller that wants a tighter
    /// check sets this.
    pub agreement: Option<PoseAgreement>,
    /// Surfaces farther than this (σ units) are background in both maps.
    /// Default +∞.
    pub max_range: f64,
    /// The two camera estimates' principal points (C_X's, from the
    /// calibration, and B_X's, from the reconstruction, each estimated on
    /// its own) farther apart than this share of the longer image side:
    /// [`ValidationError::PrincipalPointDisagreement`] (`None`: not checked;
    /// default 0.04). The range maps compare poses, and a focal length the
    /// calibration borrowed from the reconstruction leaves them nothing to
    /// check the intrinsics with: on fountain at `crop:0.7` the one camera
    /// accepted was wrong (0.15 m off, focal 10 % long), its calibration's
    /// principal point at the centre and the reconstruction's 6.4 % away.
    /// With known intrinsics both are the same and the check passes.
    pub max_principal_point_gap: Option<f64>,
    /// Render the maps' rows in parallel (rayon). Default false: the maps are
    /// small, and the service already runs one localization per core.
    pub parallel: bool,
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self {
            thresholds: ValidationOptions::default(),
            map_width: 64,
            min_cameras: 3,
            min_inlier_ratio: 0.5,
            centre_tolerance: 0.05,
            scale_tolerance: 2.0,
            max_rotation_rms_deg: 15.0,
            similarity: SimilarityRansacOptions {
                ransac: RansacOptions {
                    // Replaced by `centre_tolerance`; kept finite for clarity.
                    max_error: 1.0,
                    min_inliers: 3,
                    // Support sets are small (the paper keeps 15 photos): a
                    // few hundred samples cover them many times over.
                    max_iterations: 1000,
                    ..Default::default()
                },
                scale_prior: None,
            },
            max_range: f64::INFINITY,
            parallel: false,
            agreement: None,
            max_principal_point_gap: Some(0.04),
        }
    }
}

impl ValidateOptions {
    /// Checks the thresholds, the similarity's RANSAC and the agreement;
    /// refuses empty maps, an inlier share outside [0, 1], a centre
    /// tolerance that is not a positive number, a scale tolerance below 1
    /// (no scale would pass), an angle outside [0°, 180°], a range bound
    /// that is not positive and a principal point gap that is not a positive
    /// number.
    pub fn check(&self) -> Checked {
        opt::nested("thresholds", self.thresholds.check())?;
        opt::count_at_least("map_width", self.map_width as usize, 1)?;
        opt::share("min_inlier_ratio", self.min_inlier_ratio)?;
        opt::positive("centre_tolerance", self.centre_tolerance)?;
        opt::at_least("scale_tolerance", self.scale_tolerance, 1.0)?;
        opt::nested("similarity", self.similarity.check())?;
        opt::in_closed("max_rotation_rms_deg", self.max_rotation_rms_deg, 0.0, 180.0)?;
        if let Some(a) = &self.agreement {
            opt::nested("agreement", a.check())?;
        }
        opt::positive_or_infinite("max_range", self.max_range)?;
        if let Some(gap) = self.max_principal_point_gap {
            opt::positive("max_principal_point_gap", gap)?;
        }
        Ok(())
    }
}

/// Thresholds on the direct agreement of C_X and the mapped B_X
/// ([`ValidateOptions::agreement`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseAgreement {
    /// Largest angle between the two orientations, degrees. Suggested 5.
    pub max_rotation_deg: f64,
    /// Largest centre gap as a fraction of [`Validation::scene_depth`].
    /// Suggested 0.05 (1 m sideways at 20 m passes the maps alone).
    pub max_position_ratio: f64,
}

impl PoseAgreement {
    /// Refuses an angle outside [0°, 180°] and a negative or NaN centre
    /// gap.
    pub fn check(&self) -> Checked {
        opt::in_closed("max_rotation_deg", self.max_rotation_deg, 0.0, 180.0)?;
        opt::non_negative("max_position_ratio", self.max_position_ratio)
    }
}

/// The verdict and everything that led to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// E_XOR, E_SSD and whether both are under their thresholds.
    pub metrics: ValidationMetrics,
    pub sigma_from_gamma: Sim3,
    /// B_X in σ (the query's SfM camera, intrinsics unchanged).
    pub mapped_query: Camera,
    /// Support cameras whose centre lies within the tolerance after mapping.
    pub centre_inliers: usize,
    /// Root mean square of the inliers' centre distances, σ units.
    pub centre_rms: f64,
    /// Per support camera: `|centre(S_i) − σ_from_γ(centre(B_i))|`, σ units.
    pub centre_residuals: Vec<f64>,
    /// Root mean square over the inliers of the angle between each support
    /// calibration's rotation and its mapped SfM rotation, degrees. The
    /// similarity is fitted to centres only, so this is an independent check
    /// of it: a few degrees at most when the reconstruction is sound.
    pub rotation_rms_deg: f64,
    /// `|centre(C_X) − centre(mapped B_X)|`, σ units.
    pub position_gap: f64,
    /// Angle between the orientations of C_X and the mapped B_X, degrees.
    pub rotation_gap_deg: f64,
    /// Median range of the mesh seen from C_X (its map's foreground), σ
    /// units; +∞ when it sees no mesh. The scale for `position_gap`.
    pub scene_depth: f64,
    /// The range map seen from the calibrated camera C_X.
    pub calibrated_map: DepthMap,
    /// The range map seen from the mapped SfM camera.
    pub mapped_map: DepthMap,
}

/// Why the two camera estimates fail the validation, in words
/// ([`Validation::disagreement`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Disagreement {
    /// The range maps disagree: E_XOR or E_SSD over its threshold, or no
    /// foreground pixel shared (the cameras' direct disagreement, if any, is
    /// among the reasons).
    RangeMaps(Vec<String>),
    /// The range maps agree, but the two cameras differ by more than
    /// [`ValidateOptions::agreement`] allows.
    Cameras(Vec<String>),
}

impl std::fmt::Display for Disagreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (Disagreement::RangeMaps(reasons) | Disagreement::Cameras(reasons)) = self;
        write!(
            f,
            "the calibrated camera and the reconstruction's camera disagree on the mesh: {}",
            reasons.join(", ")
        )
    }
}

impl Validation {
    /// Why the verdict is a refusal, each failed check with its figure and
    /// threshold (`None`: `metrics.passed`). `options` are those it was run with.
    pub fn disagreement(&self, options: &ValidateOptions) -> Option<Disagreement> {
        if self.metrics.passed {
            return None;
        }
        let (m, t) = (&self.metrics, &options.thresholds);
        let mut why = Vec::new();
        let maps_disagree = !(m.e_xor <= t.max_e_xor && m.e_ssd <= t.max_e_ssd);
        if m.e_xor > t.max_e_xor {
            why.push(format!("E_XOR {:.3} > {}", m.e_xor, t.max_e_xor));
        }
        if m.e_ssd > t.max_e_ssd {
            why.push(format!("E_SSD {:.4} > {}", m.e_ssd, t.max_e_ssd));
        }
        if let Some(a) = &options.agreement {
            let ratio = self.position_gap / self.scene_depth;
            if self.rotation_gap_deg > a.max_rotation_deg || not_at_most(ratio, a.max_position_ratio) {
                why.push(format!(
                    "the two cameras differ by {:.1}° (at most {}) and {:.1} % of the scene depth (at most {} %)",
                    self.rotation_gap_deg,
                    a.max_rotation_deg,
                    100.0 * ratio,
                    100.0 * a.max_position_ratio
                ));
            }
        }
        if !maps_disagree && !why.is_empty() {
            return Some(Disagreement::Cameras(why));
        }
        if why.is_empty() {
            why.push("the two range maps share no foreground pixel".into());
        }
        Some(Disagreement::RangeMaps(why))
    }
}

/// Why validation could not be carried out (a failed check is a
/// [`Validation`] with `metrics.passed == false`, not an error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValidationError {
    #[error("{have} support cameras, validation needs at least {need}")]
    TooFewCameras { have: usize, need: usize },
    #[error("no similarity between the SfM frame and the mesh frame from {cameras} camera centres: {cause}")]
    NoSimilarity {
        cameras: usize,
        // In the message, not a `source`: chained, it would print twice.
        cause: SimilarityRansacError,
    },
    #[error(
        "the similarity between the SfM frame and the mesh frame fits {inliers} of {cameras} camera centres, {need} needed"
    )]
    TooFewInliers {
        inliers: usize,
        cameras: usize,
        need: usize,
    },
    #[error(
        "the support cameras' orientations disagree with the similarity by {rms_deg:.1}° RMS (at most {max_deg}°): the SfM frame may be mirrored or the cameras mismatched"
    )]
    RotationMismatch { rms_deg: f64, max_deg: f64 },
    #[error("a support camera or the query camera has a non-finite pose")]
    NonFinite,
    #[error(
        "the calibrated camera's principal point ({calibrated_px:.1?}) and the reconstruction's ({reconstructed_px:.1?}) are {:.1} % of the image apart (at most {:.1} %): the two branches do not agree on the camera model (a cropped photo?)",
        100.0 * gap,
        100.0 * max_gap
    )]
    PrincipalPointDisagreement {
        calibrated_px: [f64; 2],
        reconstructed_px: [f64; 2],
        /// Share of the longer image side.
        gap: f64,
        max_gap: f64,
    },
}

/// Distance between the principal points of `a` and `b`, as a share of the
/// longer side of `a`'s image.
pub fn principal_point_gap(a: &Intrinsics, b: &Intrinsics) -> f64 {
    let size = a.width.max(a.height).max(1) as f64;
    (a.cx - b.cx).hypot(a.cy - b.cy) / size
}

/// Validate the calibrated camera `calibrated` (C_X, frame σ) against the
/// query's SfM camera `query_in_gamma` (B_X, frame γ), given the support
/// photos' SfM cameras paired with their calibrations (`(B_i, S_i)`), on the
/// mesh of `caster` (frame σ). See the module docs.
///
/// The similarity search is bounded by `options.similarity.ransac.max_iterations`
/// (a few hundred samples of a dozen centres: well under a millisecond), so
/// it takes no deadline.
pub fn validate<R: Rng + ?Sized>(
    support: &[(Camera, Camera)],
    query_in_gamma: &Camera,
    calibrated: &Camera,
    caster: &RayCaster,
    options: &ValidateOptions,
    rng: &mut R,
) -> Result<Validation, ValidationError> {
    if let Some(max_gap) = options.max_principal_point_gap {
        let (c, b) = (&calibrated.intrinsics, &query_in_gamma.intrinsics);
        let gap = principal_point_gap(c, b);
        // NaN (a broken camera) is refused too.
        if not_at_most(gap, max_gap) {
            return Err(ValidationError::PrincipalPointDisagreement {
                calibrated_px: [c.cx, c.cy],
                reconstructed_px: [b.cx, b.cy],
                gap,
                max_gap,
            });
        }
    }
    let cameras = support.len();
    let need = options.min_cameras.max(3);
    if cameras < need {
        return Err(ValidationError::TooFewCameras { have: cameras, need });
    }
    let in_gamma: Vec<Point3<f64>> = support.iter().map(|(b, _)| b.position()).collect();
    let in_sigma: Vec<Point3<f64>> = support.iter().map(|(_, s)| s.position()).collect();
    let finite = |p: &Point3<f64>| p.coords.iter().all(|c| c.is_finite());
    if !(in_gamma.iter().all(finite)
        && in_sigma.iter().all(finite)
        && finite(&query_in_gamma.position())
        && finite(&calibrated.position()))
    {
        return Err(ValidationError::NonFinite);
    }

    let sigma_from_gamma = fit_similarity(&in_sigma, &in_gamma, need, options, rng)?;
    let centre_residuals: Vec<f64> = in_sigma
        .iter()
        .zip(&in_gamma)
        .map(|(s, b)| (s - sigma_from_gamma.transform_point(b)).norm())
        .collect();
    let tolerance = options.centre_tolerance * Aabb::from_points(&in_sigma).diagonal();
    let inliers: Vec<usize> = (0..cameras)
        .filter(|&i| centre_residuals[i] < tolerance)
        .collect();
    let rms = |values: &mut dyn Iterator<Item = f64>| {
        let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
        if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
    };
    let centre_rms = rms(&mut inliers.iter().map(|&i| centre_residuals[i]));
    let rotation_rms_deg = rms(&mut inliers.iter().map(|&i| {
        let (b, s) = &support[i];
        let mapped = sigma_from_gamma.transform_cam_from(&b.cam_from_world);
        mapped.rotation.angle_to(&s.cam_from_world.rotation).to_degrees()
    }));
    // NaN (a degenerate rotation) is refused too.
    if rotation_rms_deg.is_nan() || rotation_rms_deg > options.max_rotation_rms_deg {
        return Err(ValidationError::RotationMismatch {
            rms_deg: rotation_rms_deg,
            max_deg: options.max_rotation_rms_deg,
        });
    }

    let mapped_query = Camera::new(
        query_in_gamma.intrinsics,
        sigma_from_gamma.transform_cam_from(&query_in_gamma.cam_from_world),
    );
    let position_gap = (calibrated.position() - mapped_query.position()).norm();

    let (width, height) = map_size(calibrated, options.map_width);
    let map_options = DepthMapOptions {
        width,
        height,
        kind: DepthKind::Range,
        max_range: options.max_range,
        parallel: options.parallel,
    };
    let calibrated_map = render_depth(caster, calibrated, &map_options);
    let mapped_map = render_depth(caster, &mapped_query, &map_options);
    let mut metrics = compare_range_maps(calibrated_map.data(), mapped_map.data(), &options.thresholds);
    let rotation_gap_deg = calibrated
        .cam_from_world
        .rotation
        .angle_to(&mapped_query.cam_from_world.rotation)
        .to_degrees();
    let scene_depth = median_foreground(&calibrated_map);
    if let Some(a) = options.agreement {
        metrics.passed &=
            rotation_gap_deg <= a.max_rotation_deg && position_gap <= a.max_position_ratio * scene_depth;
    }

    Ok(Validation {
        metrics,
        sigma_from_gamma,
        mapped_query,
        centre_inliers: inliers.len(),
        centre_rms,
        centre_residuals,
        rotation_rms_deg,
        position_gap,
        rotation_gap_deg,
        scene_depth,
        calibrated_map,
        mapped_map,
    })
}

/// `sigma_from_gamma` by LO-RANSAC over the centres, with the thresholds of
/// `options` turned into σ units and inlier counts.
fn fit_similarity<R: Rng + ?Sized>(
    in_sigma: &[Point3<f64>],
    in_gamma: &[Point3<f64>],
    need: usize,
    options: &ValidateOptions,
    rng: &mut R,
) -> Result<Sim3, ValidationError> {
    let cameras = in_sigma.len();
    let by_ratio = (options.min_inlier_ratio.clamp(0.0, 1.0) * cameras as f64).ceil() as usize;
    let min_inliers = need.max(by_ratio).max(options.similarity.ransac.min_inliers);
    let diagonal = Aabb::from_points(in_sigma).diagonal();
    let mut similarity = options.similarity;
    // A zero diagonal (all centres at one point) leaves a zero threshold:
    // every sample is then refused as degenerate and RANSAC reports it.
    similarity.ransac.max_error = options.centre_tolerance * diagonal;
    similarity.ransac.min_inliers = min_inliers;
    if similarity.scale_prior.is_none() {
        similarity.scale_prior = bounding_box_prior(in_sigma, in_gamma, options.scale_tolerance);
    }
    let report = estimate_similarity(in_sigma, in_gamma, &similarity, rng, &NoDeadline)
        .map_err(|cause| ValidationError::NoSimilarity { cameras, cause })?;
    if report.inliers.len() < min_inliers {
        return Err(ValidationError::TooFewInliers {
            inliers: report.inliers.len(),
            cameras,
            need: min_inliers,
        });
    }
    Ok(report.model)
}

fn median_foreground(map: &DepthMap) -> f64 {
    let mut v: Vec<f64> = map.data().iter().copied().filter(|d| d.is_finite()).collect();
    if v.is_empty() {
        return f64::INFINITY;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// `map_width` wide (at least 1), the height from the camera's aspect.
fn map_size(camera: &Camera, map_width: u32) -> (u32, u32) {
    let width = map_width.max(1);
    let k = &camera.intrinsics;
    let aspect = if k.width > 0 && k.height > 0 {
        k.height as f64 / k.width as f64
    } else {
        0.75
    };
    let height = ((width as f64 * aspect).round() as u32).max(1);
    (width, height)
}

#[cfg(test)]
mod tests;
