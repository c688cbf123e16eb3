//! The calibrated camera refined together with its points, the support
//! cameras held fixed.
//!
//! A correspondence's 3D point is a guess: a mesh lift carries the mesh's
//! error along the support ray, a triangulated point the depth noise of its
//! few support rays. Held fixed, either error moves the query's camera.
//! Freed, with every support observation it was made from and the query's
//! own, a point settles where all its rays meet, and the query's camera is
//! then tied to the support cameras by the matches alone, as the support
//! cameras are tied to each other by the adjustment that calibrated them.
//! The mesh has done its part by then: it chose the inliers and gave the
//! starting camera.
//!
//! That is only better where the support cameras are better than the mesh.
//! A site calibrated by a bundle adjustment of its own photos (sceaux,
//! COLMAP) reprojects its tracks at the keypoints' noise (0.54–0.64 px in
//! the adjustment here); a site whose poses came from elsewhere (fountain,
//! RGB-D odometry, its poses 1.9 cm from the sensor depth) does not
//! (1.8–2.2 px), and there the mesh is the better reference: freeing the
//! points moved fountain's known-K median from 0.0145 to 0.0163 m. So the
//! refined camera is kept only when the adjustment ends at
//! [`JointOptions::max_rms_px`] or below.

use std::collections::HashMap;

use nalgebra::Point3;

use super::Correspondences;
use crate::engine::cmp::not_at_most;
use crate::engine::deadline::Deadline;
use crate::engine::geometry::Camera;
use crate::engine::optim::bundle::{
    BundleCamera, BundleError, BundleObservation, BundleOptions, BundleReport, Gauge, RobustLoss,
    bundle_adjust,
};
use crate::engine::options::{self as opt, Checked};

/// Options of [`refine_with_support_rays`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointOptions {
    /// Huber scale on the reprojection errors, pixels (default 1.5).
    pub loss_scale_px: f64,
    /// Bundle adjustment iterations at most (default 30).
    pub max_iterations: usize,
    /// The refined camera is kept only if the RMS reprojection error of
    /// every observation (query and supports) ends at or below this, pixels
    /// (default 1.0: sceaux ends at 0.54–0.64, fountain at 1.8–2.2; see the
    /// module's documentation).
    pub max_rms_px: f64,
    /// … and it moved less than this share of its distance to the points'
    /// centroid (default 0.05, the validation's tolerance): the refinement
    /// polishes a camera, it does not find another.
    pub max_shift_ratio: f64,
}

impl Default for JointOptions {
    fn default() -> Self {
        Self {
            loss_scale_px: 1.5,
            max_iterations: 30,
            max_rms_px: 1.0,
            max_shift_ratio: 0.05,
        }
    }
}

impl JointOptions {
    /// Refuses a loss scale, an RMS bound or a shift bound that is not a
    /// positive number.
    pub fn check(&self) -> Checked {
        opt::positive("loss_scale_px", self.loss_scale_px)?;
        opt::positive("max_rms_px", self.max_rms_px)?;
        opt::positive("max_shift_ratio", self.max_shift_ratio)
    }
}

/// A refined camera and what the adjustment did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRefinement {
    /// The refined query camera (`cam_from_world` in the mesh frame).
    pub camera: Camera,
    /// What the bundle adjustment did.
    pub report: BundleReport,
}

/// Why the calibration's camera stays as it was.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JointError {
    /// `Correspondences::support_pixels` is not filled (mesh lifts made
    /// without their support observations).
    #[error("the correspondences record no support observations")]
    NoSupportObservations,
    /// The calibration kept no inlier.
    #[error("no inlier to refine on")]
    NoInliers,
    /// The bundle adjustment refused its problem.
    #[error("the adjustment refused its input: {0}")]
    Adjustment(#[from] BundleError),
    /// The adjustment ended above `JointOptions::max_rms_px`.
    #[error(
        "the adjustment ends at {rms_px:.2} px RMS (at most {max_px}): the support cameras do not agree with their own matches closely enough to be trusted over the mesh"
    )]
    Inconsistent {
        /// RMS reprojection error of every observation at the end, pixels.
        rms_px: f64,
        /// `JointOptions::max_rms_px`.
        max_px: f64,
    },
    /// The camera moved more than `JointOptions::max_shift_ratio`.
    #[error("the camera moved {ratio:.3} of its distance to the scene (at most {max_ratio})")]
    Drift {
        /// How far its centre moved, as a share of its distance to the
        /// points' centroid.
        ratio: f64,
        /// `JointOptions::max_shift_ratio`.
        max_ratio: f64,
    },
}

/// `camera` (the calibration's, over `inliers` of `corr`) refined with the
/// points of its inliers freed: one point per query feature, observed by the
/// query at its pixel and by every support view that made it
/// (`corr.support_pixels`, views indexing `support_cameras`), the support
/// cameras fixed. `refine_focal` frees the query's focal length too, and
/// `refine_k1` its radial `k1` (its principal point and other distortion
/// terms stay).
#[allow(clippy::too_many_arguments)]
pub fn refine_with_support_rays(
    camera: &Camera,
    corr: &Correspondences,
    inliers: &[usize],
    support_cameras: &[&Camera],
    refine_focal: bool,
    refine_k1: bool,
    options: &JointOptions,
    deadline: &dyn Deadline,
) -> Result<JointRefinement, JointError> {
    if corr.support_pixels.len() != corr.len() {
        return Err(JointError::NoSupportObservations);
    }
    let query = support_cameras.len();
    let mut cameras: Vec<BundleCamera> = support_cameras.iter().map(|c| BundleCamera::fixed(**c)).collect();
    cameras.push(BundleCamera {
        refine_focal,
        refine_k1,
        ..BundleCamera::free(*camera)
    });
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut observations: Vec<BundleObservation> = Vec::new();
    // One point per query feature (a feature matched in several support
    // photos is one scene point), with the views already observing it.
    let mut slot: HashMap<usize, (usize, Vec<usize>)> = HashMap::new();
    for &i in inliers {
        let (Some(supports), Some(&feature)) = (corr.support_pixels.get(i), corr.query_features.get(i))
        else {
            continue;
        };
        let (point, views) = slot.entry(feature).or_insert_with(|| {
            points.push(corr.points[i]);
            observations.push(BundleObservation {
                camera: query,
                point: points.len() - 1,
                pixel: corr.pixels[i],
            });
            (points.len() - 1, Vec::new())
        });
        for &(view, pixel) in supports {
            if view < query && !views.contains(&view) {
                views.push(view);
                observations.push(BundleObservation {
                    camera: view,
                    point: *point,
                    pixel,
                });
            }
        }
    }
    if points.is_empty() {
        return Err(JointError::NoInliers);
    }
    let centroid = points
        .iter()
        .fold(Point3::origin(), |acc, p| acc + p.coords / points.len() as f64);
    let bundle = BundleOptions {
        loss: RobustLoss::Huber {
            scale: options.loss_scale_px,
        },
        max_iterations: options.max_iterations,
        function_tolerance: 1e-8,
        // The fixed support cameras hold the frame.
        gauge: Gauge::AsGiven,
        ..BundleOptions::default()
    };
    let report = bundle_adjust(&mut cameras, &mut points, &observations, &bundle, deadline)?;
    if not_at_most(report.final_rms_px, options.max_rms_px) {
        return Err(JointError::Inconsistent {
            rms_px: report.final_rms_px,
            max_px: options.max_rms_px,
        });
    }
    let refined = cameras[query].camera;
    let ratio = (refined.position() - camera.position()).norm() / (centroid - camera.position()).norm();
    let focal = refined.intrinsics.fx;
    if !(ratio <= options.max_shift_ratio && focal.is_finite() && focal > 0.0) {
        return Err(JointError::Drift {
            ratio,
            max_ratio: options.max_shift_ratio,
        });
    }
    Ok(JointRefinement {
        camera: refined,
        report,
    })
}

#[cfg(test)]
mod tests;
