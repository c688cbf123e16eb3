//! Geometric verification of a pair's matches.

use nalgebra::{Point2, Vector2};
use rand::Rng;

use super::{SfmView, VerifiedPair, ViewPair};
use crate::engine::deadline::Deadline;
use crate::engine::estimators::relative_pose::{
    RelativePoseOptions, estimate_fundamental, estimate_relative_pose,
};
use crate::engine::geometry::Intrinsics;
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::RansacOptions;

/// Options of [`verify_pair`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifyOptions {
    /// Fewer inliers than this: the pair is rejected (default 15).
    pub min_inliers: usize,
    /// Fewer inliers than this share of the matches: rejected (default 0.1).
    /// Random matches fit some epipolar geometry with a handful of inliers
    /// by chance; a real pair of ratio-tested matches keeps far more.
    pub min_inlier_ratio: f64,
    /// Calibrated pairs: five-point RANSAC; `ransac.max_error` is the
    /// Sampson distance in pixels (default 2 px, 0.9999 confidence, at most
    /// 2,000 iterations). By default without local optimisation, with the
    /// final refinement: LO (LM on every inlier at every new best) made a
    /// pair 3–4× slower and changed the inliers by under 1 % on the
    /// synthetic and real scenes. The refinement is what makes `b_from_a`
    /// good (0.02° on a synthetic pair, against 0.7° with 5 iterations).
    pub essential: RelativePoseOptions,
    /// Other pairs: seven-point LO-RANSAC on pixels (eight-point refits,
    /// cheap); `max_error` is the Sampson distance in pixels (default 2 px,
    /// at most 2,000 iterations).
    pub fundamental: RansacOptions,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        let ransac = RansacOptions {
            max_error: 2.0,
            max_iterations: 2_000,
            ..RansacOptions::default()
        };
        Self {
            min_inliers: 15,
            min_inlier_ratio: 0.1,
            essential: RelativePoseOptions {
                ransac: RansacOptions {
                    local_optimization: false,
                    ..ransac
                },
                ..RelativePoseOptions::default()
            },
            fundamental: ransac,
        }
    }
}

impl VerifyOptions {
    /// Refuses an inlier share outside [0, 1] and checks both estimators.
    pub fn check(&self) -> Checked {
        opt::share("min_inlier_ratio", self.min_inlier_ratio)?;
        opt::nested("essential", self.essential.check())?;
        opt::nested("fundamental", self.fundamental.check())
    }
}

/// Ideal (undistorted) pixel of a keypoint under `k` (or as is without
/// intrinsics); `None` when it cannot be undistorted.
pub(super) fn ideal_pixel(k: Option<&Intrinsics>, x: f32, y: f32) -> Option<Point2<f64>> {
    let p = Point2::new(x as f64, y as f64);
    let Some(k) = k else {
        return Some(p);
    };
    if k.distortion.is_zero() {
        return Some(p);
    }
    let n = k.normalise(&p)?;
    Some(Point2::new(k.fx * n.x + k.cx, k.fy * n.y + k.cy))
}

fn usable(k: &Intrinsics) -> bool {
    k.fx.is_finite() && k.fy.is_finite() && k.fx > 0.0 && k.fy > 0.0 && k.cx.is_finite() && k.cy.is_finite()
}

/// Geometric verification: essential matrix when both views have intrinsics,
/// fundamental otherwise. `None` when the pair does not pass (too few
/// inliers, too small a share, no model), or the deadline stopped RANSAC
/// before it found one. Matches naming keypoints out of range are ignored.
pub fn verify_pair<R: Rng + ?Sized>(
    a: &SfmView,
    b: &SfmView,
    pair: &ViewPair,
    options: &VerifyOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Option<VerifiedPair> {
    let ka = a.intrinsics.filter(usable);
    let kb = b.intrinsics.filter(usable);
    // Matches usable in both views, with their ideal pixels.
    let mut kept: Vec<(u32, u32)> = Vec::with_capacity(pair.matches.len());
    let mut pa: Vec<Point2<f64>> = Vec::with_capacity(pair.matches.len());
    let mut pb: Vec<Point2<f64>> = Vec::with_capacity(pair.matches.len());
    for &(i, j) in &pair.matches {
        let (Some(ki), Some(kj)) = (a.keypoints.get(i as usize), b.keypoints.get(j as usize)) else {
            continue;
        };
        let (Some(u), Some(v)) = (
            ideal_pixel(ka.as_ref(), ki.x, ki.y),
            ideal_pixel(kb.as_ref(), kj.x, kj.y),
        ) else {
            continue;
        };
        kept.push((i, j));
        pa.push(u);
        pb.push(v);
    }
    let needed = options
        .min_inliers
        .max((options.min_inlier_ratio * pair.matches.len() as f64).ceil() as usize);
    if kept.len() < needed.max(8) {
        return None;
    }
    let (inliers, b_from_a, angle) = match (ka, kb) {
        (Some(ka), Some(kb)) => {
            let norm =
                |k: &Intrinsics, p: &Point2<f64>| Vector2::new((p.x - k.cx) / k.fx, (p.y - k.cy) / k.fy);
            let xa: Vec<Vector2<f64>> = pa.iter().map(|p| norm(&ka, p)).collect();
            let xb: Vec<Vector2<f64>> = pb.iter().map(|p| norm(&kb, p)).collect();
            // Sampson distances in pixels at the geometric mean focal length.
            let focal = (ka.fx * ka.fy * kb.fx * kb.fy).powf(0.25);
            let mut o = options.essential;
            o.ransac.min_inliers = o.ransac.min_inliers.max(needed);
            let rel = estimate_relative_pose(&xa, &xb, focal, &o, rng, deadline).ok()?;
            (
                rel.inliers,
                Some(rel.cam2_from_cam1),
                Some(rel.median_triangulation_angle_deg),
            )
        }
        _ => {
            let mut o = options.fundamental;
            o.min_inliers = o.min_inliers.max(needed);
            let rep = estimate_fundamental(&pa, &pb, &o, rng, deadline).ok()?;
            (rep.inliers, None, None)
        }
    };
    if inliers.len() < needed {
        return None;
    }
    Some(VerifiedPair {
        a: pair.a,
        b: pair.b,
        inliers: inliers.iter().map(|&k| kept[k]).collect(),
        b_from_a,
        median_triangulation_angle_deg: angle,
    })
}
