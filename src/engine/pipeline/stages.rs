//! The pipeline's four stages, one function each (ARCHITECTURE.md, "The pipeline"):
//! [`retrieve`] → [`reconstruct`] → [`calibrate_photo`] → [`validate_photo`], then
//! [`answer`]. Each takes the run ([`Run`]: the photo, the options, the seed, the
//! environment), what the stages before it found, and the trace it adds to; each
//! returns what it found or a [`Stop`]: the deadline, or a [`Refusal`] worded by the
//! stage that decided it. [`super::localize`] turns a refusal into a result, once.
//!
//! The random draws are seeded per purpose ([`rng_for`]), so a stage that draws once
//! more does not shift another's.

use std::collections::HashMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{CalibrationSummary, Env, Interrupted, ModelSources, PipelineOptions, QueryPhoto, Scope};
use super::{PositionHint, Site, Sites, Trace, ValidationSummary, camera_result};
use crate::engine::calibrate::joint::refine_with_support_rays;
use crate::engine::calibrate::{
    Calibration, CalibrationOptions, Correspondences, SupportView, ViewMatches, calibrate,
    correspondences_from_matches,
};
use crate::engine::deadline::Deadline;
use crate::engine::features::{Features, Match, MatchOptions, extract_sift};
use crate::engine::geometry::geo::geopose;
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::result::{
    FocalSource, LocalizationResult, ParameterSource, Quality, RejectionCode, Stage, Status, Timings, Units,
    ValidationResult,
};
use crate::engine::retrieval::{PhotoId, RejectionReason};
use crate::engine::sfm::{Reconstruction, SfmView, VerifiedPair, ViewPair, reconstruct_around, verify_pair};
use crate::engine::validate::{Disagreement, Validation, ValidationError, radial_bias, validate};

/// One run's fixed inputs, handed to every stage.
pub(super) struct Run<'a> {
    pub query: &'a QueryPhoto<'a>,
    pub options: &'a PipelineOptions,
    pub seed: u64,
    pub env: &'a Env<'a>,
}

impl Run<'_> {
    /// `Err` once the deadline has passed, naming `stage`.
    fn check(&self, stage: Stage) -> Result<(), Interrupted> {
        if self.env.deadline.expired() {
            Err(Interrupted { stage })
        } else {
            Ok(())
        }
    }
}

/// Why a run ended before a camera.
pub(super) enum Stop {
    Interrupted(Interrupted),
    Refused(Refusal),
}

impl From<Interrupted> for Stop {
    fn from(i: Interrupted) -> Self {
        Stop::Interrupted(i)
    }
}

impl From<Refusal> for Stop {
    fn from(r: Refusal) -> Self {
        Stop::Refused(r)
    }
}

/// A stage's refusal of the photo, as that stage worded it.
pub(super) struct Refusal {
    pub code: RejectionCode,
    pub reason: String,
    /// The location the retrieval's votes named before it refused (later stages:
    /// `None`, the chosen site names it).
    pub voted_location: Option<String>,
    /// The range maps' figures, where the validation got as far as comparing them.
    pub validation: Option<ValidationResult>,
}

impl Refusal {
    fn new(code: RejectionCode, reason: impl Into<String>) -> Self {
        Self {
            code,
            reason: reason.into(),
            voted_location: None,
            validation: None,
        }
    }

    /// The rejected result: on the chosen site's frame, once there is one.
    pub(super) fn into_result(self, site: Option<&Site>) -> LocalizationResult {
        let location = self.voted_location.or_else(|| site.map(|s| s.name.clone()));
        let mut result = LocalizationResult::rejected(location, self.code, self.reason);
        if let Some(site) = site {
            (result.units, result.frame) = (Some(site.units()), Some(site.frame()));
        }
        result.validation = self.validation;
        result
    }
}

/// A seed per purpose, so adding one random draw does not shift the others.
fn rng_for(seed: u64, purpose: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ purpose.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// What the retrieval found: the photo's features and the support photos chosen
/// on one site, with their matches.
pub(super) struct Retrieved {
    pub features: Features,
    /// The hint that narrowed the search (the caller's, or the photo's GPS).
    pub hint: Option<PositionHint>,
    /// Index into [`Sites::sites`].
    pub site: usize,
    /// The chosen support photos (indices into the site's support set) and their
    /// matches with the photo, best first.
    pub chosen: Vec<(usize, Vec<Match>)>,
}

/// 1. Retrieval: the hint's sites, SIFT, the shortlist re-ranked by exact
///    matching, the location vote, the support photos chosen on it.
pub(super) fn retrieve(
    run: &Run,
    sites: &Sites,
    scope: &Scope,
    trace: &mut Trace,
) -> Result<Retrieved, Stop> {
    let (query, options) = (run.query, run.options);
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
            let reason = format!(
                "no geo-referenced location lies within {:.0} m of the {} ({:.6}°, {:.6}°)",
                h.radius_m,
                hint_words(h),
                h.latitude_deg,
                h.longitude_deg
            );
            return Err(Refusal::new(RejectionCode::NoLocationNearHint, reason).into());
        }
    }
    let features = extract_sift(query.image, &options.sift);
    trace.query_features = features.len();
    if features.len() < options.min_query_features {
        let reason = format!(
            "the photo has {} SIFT features; at least {} are needed (blank, blurred or tiny?)",
            features.len(),
            options.min_query_features
        );
        return Err(Refusal::new(RejectionCode::TooFewFeatures, reason).into());
    }
    run.check(Stage::Retrieval)?;
    let mut exclude = scope.exclude.clone();
    if let Some(site) = scope.site {
        exclude.extend(sites.photos_outside(site));
    }
    if !far_sites.is_empty() {
        exclude.extend(sites.photos_of_sites(|s| far_sites.contains(&s)));
    }
    let Some(index) = &sites.index else {
        return Err(Refusal::new(RejectionCode::NoLocationLoaded, "no location is loaded").into());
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
    let selected = match &selection.decision {
        Ok(selected) => selected,
        Err(reason) => {
            let code = match reason {
                RejectionReason::EmptyIndex => RejectionCode::EmptyIndex,
                RejectionReason::NoSimilarPhoto => RejectionCode::NoSimilarPhoto,
                RejectionReason::TooFewSimilar { .. } => RejectionCode::TooFewSimilar,
            };
            let mut refusal = Refusal::new(code, reason.to_string());
            refusal.voted_location = selection
                .votes
                .first()
                .and_then(|(l, _)| index.location_name(*l))
                .map(str::to_owned);
            return Err(refusal.into());
        }
    };
    let Some(site_index) = sites.find(&selected.location_name) else {
        let reason = format!("location {:?} is indexed but not loaded", selected.location_name);
        return Err(Refusal::new(RejectionCode::LocationNotLoaded, reason).into());
    };
    let site = &sites.sites[site_index];
    trace.site = Some(site_index);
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
    run.check(Stage::Reconstruction)?;
    Ok(Retrieved {
        features,
        hint,
        site: site_index,
        chosen,
    })
}

/// How a rejection names where a hint came from.
fn hint_words(h: &PositionHint) -> &'static str {
    if h.from_gps {
        "photo's GPS position"
    } else {
        "position hint"
    }
}

/// What the local reconstruction found.
pub(super) struct Reconstructed {
    /// Per chosen support photo: its verified pair with the photo (views 0 and i + 1).
    pub query_pairs: Vec<Option<VerifiedPair>>,
    /// Every verified pair of the reconstruction: the query's, then the support pairs.
    pub pairs: Vec<VerifiedPair>,
    /// B_X: the photo's camera in the reconstruction's frame γ.
    pub query_in_gamma: Camera,
    /// The registered support photos: (their SfM camera B_i, their calibration S_i).
    pub support_cameras: Vec<(Camera, Camera)>,
}

/// 2. Reconstruction: the query–support pairs verified, the support pairs the
///    location holds, and a local SfM around the photo.
pub(super) fn reconstruct(
    run: &Run,
    site: &Site,
    retrieved: &Retrieved,
    trace: &mut Trace,
) -> Result<Reconstructed, Stop> {
    let (query, options, seed) = (run.query, run.options, run.seed);
    let (features, chosen) = (&retrieved.features, &retrieved.chosen);
    let (width, height) = (query.image.width() as u32, query.image.height() as u32);
    let mut views = Vec::with_capacity(chosen.len() + 1);
    views.push(SfmView {
        keypoints: &features.keypoints,
        width,
        height,
        intrinsics: query.intrinsics,
        focal_prior: query.focal_prior,
    });
    for (j, _) in chosen {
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
                run.env.deadline,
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
    run.check(Stage::Reconstruction)?;
    let mut rng = rng_for(seed, 2);
    let reconstruction = reconstruct_around(&views, &pairs, 0, &options.sfm, &mut rng, run.env.deadline);
    run.check(Stage::Reconstruction)?;
    let reconstruction: Reconstruction = reconstruction.map_err(|e| {
        Refusal::new(
            RejectionCode::ReconstructionFailed,
            format!("local structure from motion failed: {e}"),
        )
    })?;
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
        return Err(Refusal::new(RejectionCode::QueryNotRegistered, reason).into());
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
        return Err(Refusal::new(RejectionCode::TooFewRegisteredSupport, reason).into());
    }
    Ok(Reconstructed {
        query_pairs,
        pairs,
        query_in_gamma,
        support_cameras,
    })
}

/// What the calibration found.
pub(super) struct Calibrated {
    /// The photo's 2D–3D correspondences (working resolution).
    pub corr: Correspondences,
    /// C_X, its inliers and its tests.
    pub calibration: Calibration,
    /// The focal length is the reconstruction's (`with_reconstruction_focal`).
    pub focal_borrowed: bool,
    /// The lens is the reconstruction's (`calibrate::with_borrowed_lens`).
    pub lens_borrowed: bool,
}

/// 3. Calibration: the verified query–support matches (the 2D–2D matches A)
///    lifted onto the mesh through the support cameras, or triangulated from the
///    selected support cameras where the verified support–support matches track a
///    feature through several of them (only selected photos: a left-out photo
///    never lends its camera); a robust camera on them; the reconstruction's lens
///    and focal length where they explain the correspondences as well; the camera
///    refined against the support cameras.
pub(super) fn calibrate_photo(
    run: &Run,
    site: &Site,
    retrieved: &Retrieved,
    reconstructed: &Reconstructed,
    trace: &mut Trace,
) -> Result<Calibrated, Stop> {
    let (query, options, seed) = (run.query, run.options, run.seed);
    let (width, height) = (query.image.width() as u32, query.image.height() as u32);
    let query_in_gamma = &reconstructed.query_in_gamma;
    let support_views: Vec<SupportView> = retrieved
        .chosen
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
    let query_matches: Vec<&[(u32, u32)]> = reconstructed
        .query_pairs
        .iter()
        .map(|p| p.as_ref().map_or(&[][..], |p| &p.inliers[..]))
        .collect();
    // The support pairs of the reconstruction, views 1.. being `chosen` 0..
    let support_matches: Vec<ViewMatches> = reconstructed
        .pairs
        .iter()
        .filter(|p| p.a > 0 && p.b > 0)
        .map(|p| ViewMatches {
            a: p.a - 1,
            b: p.b - 1,
            matches: &p.inliers,
        })
        .collect();
    let (corr, point_stats) = correspondences_from_matches(
        &retrieved.features.keypoints,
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
        run.env.deadline,
    );
    run.check(Stage::Calibration)?;
    let calibration = calibration.map_err(|e| {
        let reason = format!("no camera from {} 2D–3D correspondences: {e}", corr.len());
        Refusal::new(RejectionCode::NoCamera, reason)
    })?;
    let (calibration, lens_borrowed) = borrow_lens(run, calibration, &corr, query_in_gamma, trace);
    let free_focal = calibration.camera.intrinsics.fx;
    let principal_point_shift = calibration.principal_point_shift;
    let mut calibration = pin_focal(run, site, calibration, &corr, query_in_gamma, trace);
    let focal_borrowed = calibration.camera.intrinsics.fx != free_focal;
    // The calibrated camera and its inliers' points refined against the
    // fixed support cameras, where those agree with their own matches
    // (`calibrate::joint`). The focal length moves with it only when it is
    // the calibration's own: a borrowed one was checked as it is.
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
            run.env.deadline,
        );
        if let Ok(r) = &refined {
            calibration.camera = r.camera;
        }
        trace.joint = Some(refined.map(|r| r.report));
    }
    run.check(Stage::Calibration)?;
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
    Ok(Calibrated {
        corr,
        calibration,
        focal_borrowed,
        lens_borrowed,
    })
}

/// A pinhole calibration of a photo whose reconstruction found a lens
/// clearly: the mesh's correspondences may sit at the photo's centre, where a
/// lens barely shows, while the reconstruction's features cover it all. The
/// calibration takes that lens where it explains its own correspondences
/// better (and whether it did); the validation's model check judges it on them.
fn borrow_lens(
    run: &Run,
    calibration: Calibration,
    corr: &Correspondences,
    query_in_gamma: &Camera,
    trace: &mut Trace,
) -> (Calibration, bool) {
    let options = run.options;
    let Some(borrow) = options.borrow_reconstruction_lens else {
        return (calibration, false);
    };
    if run.query.intrinsics.is_some()
        || !trace
            .reconstruction_radial_gain
            .is_some_and(|g| g >= borrow.min_reconstruction_gain)
    {
        return (calibration, false);
    }
    match crate::engine::calibrate::with_borrowed_lens(
        &calibration,
        corr,
        query_in_gamma.intrinsics.distortion,
        &options.calibration,
    ) {
        Some((borrowed, gain))
            if (borrowed.camera.intrinsics.fx / query_in_gamma.intrinsics.fx - 1.0).abs()
                <= borrow.max_focal_gap =>
        {
            trace.borrowed_lens_gain = Some(gain);
            (borrowed, true)
        }
        _ => (calibration, false),
    }
}

/// Focal pinning: the reconstruction's focal length where the calibration's
/// own is loosely pinned (its standard deviation at least
/// `reconstruction_focal_min_std`) and the two are close
/// ([`with_reconstruction_focal`]).
fn pin_focal(
    run: &Run,
    site: &Site,
    calibration: Calibration,
    corr: &Correspondences,
    query_in_gamma: &Camera,
    trace: &mut Trace,
) -> Calibration {
    let (query, options) = (run.query, run.options);
    let free_focal = calibration.camera.intrinsics.fx;
    let focal_std = crate::engine::optim::abs_pose::focal_std(
        &calibration.camera,
        &corr.pixels,
        &corr.points,
        Some(&calibration.inliers),
    )
    .map(|s| s / free_focal);
    trace.free_focal_std = focal_std;
    match (query.intrinsics, options.calibration.reconstruction_focal_gap) {
        (None, Some(gap))
            if focal_std.is_none_or(|s| s >= options.calibration.reconstruction_focal_min_std) =>
        {
            with_reconstruction_focal(
                calibration,
                query_in_gamma,
                gap,
                corr,
                &site.caster,
                (query.image.width() as u32, query.image.height() as u32),
                &options.calibration,
                run.seed,
                run.env.deadline,
            )
        }
        _ => calibration,
    }
}

/// 4. Validation: the model check on the camera's inliers (a lens refitted where
///    the pinhole fails it), the camera's uncertainty, then the two range maps
///    compared. Refuses with the validation's own words; the camera that passed
///    otherwise (`calibrated` is updated where a refit replaced it).
pub(super) fn validate_photo(
    run: &Run,
    site: &Site,
    reconstructed: &Reconstructed,
    calibrated: &mut Calibrated,
    trace: &mut Trace,
) -> Result<Validation, Stop> {
    let (query, options, seed) = (run.query, run.options, run.seed);
    let (width, height) = (query.image.width() as u32, query.image.height() as u32);
    let corr = &calibrated.corr;
    let bias_of = |c: &Calibration| {
        options.model_fit.as_ref().map(|o| {
            let b = radial_bias(&c.camera, &corr.pixels, &corr.points, &c.inliers, o);
            (b.fits(o), b)
        })
    };
    let mut bias = bias_of(&calibrated.calibration);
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
            &calibrated.calibration,
            corr,
            width,
            height,
            &options.calibration,
        )
    {
        let refit_bias = bias_of(&refit);
        trace.lens_refit = Some(refit_bias.as_ref().is_some_and(|(fits, _)| *fits));
        if let Some((true, _)) = &refit_bias {
            calibrated.calibration = refit;
            bias = refit_bias;
            calibrated.focal_borrowed = false;
            calibrated.lens_borrowed = false;
            trace.calibrated = Some(calibrated.calibration.camera);
        }
    }
    let calibration = &calibrated.calibration;
    trace.radial_bias = bias.as_ref().map(|(_, b)| b.clone());
    trace.uncertainty = crate::engine::optim::pose_uncertainty(
        &calibration.camera,
        &corr.pixels,
        &corr.points,
        Some(&calibration.inliers),
        query.intrinsics.is_none(),
        query.intrinsics.is_none() && calibration.principal_point_free,
    );
    if let (Some((false, b)), Some(o)) = (&bias, &options.model_fit) {
        let reason = format!(
            "the calibrated camera's model does not explain its {} inliers: their residuals keep a radial structure ({}); a lens distortion the model lacks?",
            calibration.inliers.len(),
            b.misfit(o),
        );
        return Err(Refusal::new(RejectionCode::LensModelMisfit, reason).into());
    }
    let mut rng = rng_for(seed, 4);
    let validation = validate(
        &reconstructed.support_cameras,
        &reconstructed.query_in_gamma,
        &calibration.camera,
        &site.caster,
        &options.validation,
        &mut rng,
    );
    let validation: Validation = validation.map_err(|e| match e {
        // The validation words its own refusal of the camera model.
        e @ ValidationError::PrincipalPointDisagreement { .. } => {
            Refusal::new(RejectionCode::PrincipalPointDisagreement, e.to_string())
        }
        e => Refusal::new(
            RejectionCode::NoAlignment,
            format!("the reconstruction cannot be aligned with the support cameras: {e}"),
        ),
    })?;
    trace.validation = Some(ValidationSummary {
        centre_inliers: validation.centre_inliers,
        centre_rms: validation.centre_rms,
        position_gap: validation.position_gap,
        mapped_query: validation.mapped_query,
    });
    if let Some(d) = validation.disagreement(&options.validation) {
        let code = match d {
            Disagreement::Cameras(_) => RejectionCode::CamerasDisagree,
            Disagreement::RangeMaps(_) => RejectionCode::RangeMapsDisagree,
        };
        let mut refusal = Refusal::new(code, d.to_string());
        refusal.validation = Some(validation_result(&validation));
        return Err(refusal.into());
    }
    Ok(validation)
}

/// The figures of the range maps' comparison, as the result states them.
fn validation_result(validation: &Validation) -> ValidationResult {
    ValidationResult {
        e_xor: validation.metrics.e_xor,
        e_ssd: validation.metrics.e_ssd,
        passed: validation.metrics.passed,
    }
}

/// The verified camera as the result states it (the photo's own resolution), with
/// where each part of its model came from and how far to trust it; refused where
/// it stands farther from the hint than the hint's radius and its own accuracy.
pub(super) fn answer(
    run: &Run,
    site: &Site,
    retrieved: &Retrieved,
    calibrated: &Calibrated,
    validation: &Validation,
    trace: &Trace,
) -> Result<LocalizationResult, Refusal> {
    let (query, options) = (run.query, run.options);
    let calibration = &calibrated.calibration;
    let camera = calibration.camera.scaled(1.0 / query.scale);
    let known = query.intrinsics.is_some();
    let focal_source = if known {
        FocalSource::Known
    } else if calibrated.focal_borrowed {
        FocalSource::Reconstruction
    } else {
        FocalSource::Calibration
    };
    let from_calibration = |free: bool| match (known, free) {
        (true, _) => ParameterSource::Known,
        (false, true) => ParameterSource::Calibration,
        (false, false) => ParameterSource::Prior,
    };
    let sources = ModelSources {
        principal_point: from_calibration(calibration.principal_point_free),
        distortion: if calibrated.lens_borrowed {
            ParameterSource::Reconstruction
        } else {
            from_calibration(!calibration.camera.intrinsics.distortion.is_zero())
        },
    };
    let quality = trace.uncertainty.map(|u| {
        let a = &options.accuracy;
        let scale = if known {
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
            correspondences: calibrated.corr.len(),
            inlier_rms_px: calibration.reprojection_rms_px / query.scale,
            max_e_xor: options.validation.thresholds.max_e_xor,
            max_e_ssd: options.validation.thresholds.max_e_ssd,
        }
    });
    // A camera farther from the hint than its radius and the camera's own
    // accuracy contradicts the caller (or the photo's GPS).
    if let (Some(h), Some(geo)) = (&retrieved.hint, &site.geo) {
        let centre = geo.ecef_of(&camera.position());
        let enu = crate::engine::geometry::geo::enu_from_ecef_point(&h.geodetic(), &centre);
        let d = enu.x.hypot(enu.y);
        let accuracy_m = quality
            .as_ref()
            .and_then(|q| q.position_accuracy_m)
            .unwrap_or(0.0);
        if d > h.radius_m + accuracy_m {
            let reason = format!(
                "the verified camera stands {d:.0} m from the {} ({:.0} m radius, its own accuracy {accuracy_m:.1} m)",
                hint_words(h),
                h.radius_m
            );
            let mut refusal = Refusal::new(RejectionCode::FarFromHint, reason);
            refusal.validation = Some(validation_result(validation));
            return Err(refusal);
        }
    }
    Ok(LocalizationResult {
        quality,
        status: Status::Accepted,
        location: Some(site.name.clone()),
        stage: None,
        reason: None,
        code: None,
        units: Some(site.units()),
        frame: Some(site.frame()),
        geopose: site.geo.as_ref().map(|g| geopose(&camera, g)),
        camera: Some(camera_result(&camera, Some(focal_source), Some(sources))),
        validation: Some(validation_result(validation)),
        timings_ms: Timings::default(),
    })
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
