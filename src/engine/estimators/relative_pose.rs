//! RANSAC estimators for two-view geometry, on the one driver of
//! [`crate::engine::ransac`]:
//!
//! - [`EssentialEstimator`]: calibrated views, five-point minimal samples.
//!   Residual: the Sampson distance on the normalised image planes times
//!   `focal_scale` (pass the focal length in pixels, e.g. the geometric mean of
//!   the two cameras', so `max_error` is in pixels). Local optimisation: LM on
//!   the inliers' Sampson distances (5 DoF pose, Cauchy loss at the threshold).
//! - [`FundamentalEstimator`]: uncalibrated views, seven-point minimal
//!   samples; residual the Sampson distance in pixels; local optimisation by the
//!   normalised eight-point algorithm on the inliers.
//!
//! [`estimate_relative_pose`] runs the first and turns the essential matrix
//! into a pose with cheirality; [`estimate_fundamental`] runs the second.

use nalgebra::{Matrix3, Point2, Point3, Vector2, Vector3};
use rand::Rng;

use crate::engine::deadline::Deadline;
use crate::engine::geometry::{Rigid3, essential_from_pose};
use crate::engine::optim::bundle::RobustLoss;
use crate::engine::optim::relative_pose::{
    RelativePoseRefineOptions, RelativePoseRefineReport, refine_relative_pose,
};
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::{Estimator, RansacError, RansacOptions, RansacReport, ransac};
use crate::engine::solvers::eight_point::{
    fundamental_eight_point, fundamental_seven_point_into, sampson_error_sq,
};
use crate::engine::solvers::essential::{EssentialError, closest_essential, pose_from_essential};
use crate::engine::solvers::five_point::five_point_into;
use crate::engine::solvers::triangulation::{
    triangulate_midpoint, triangulate_midpoint_depths, triangulation_angle,
};

/// Essential matrix from normalised correspondences (see the module docs).
#[derive(Clone, Debug)]
pub struct EssentialEstimator {
    x1: Vec<Vector3<f64>>,
    x2: Vec<Vector3<f64>>,
    focal_scale: f64,
}

impl EssentialEstimator {
    /// `x1[i]`, `x2[i]`: undistorted normalised coordinates `(x/z, y/z)` of
    /// correspondence i in views 1 and 2 (lengths must agree; extra entries of
    /// the longer one are ignored).
    pub fn new(x1: &[Vector2<f64>], x2: &[Vector2<f64>], focal_scale: f64) -> Self {
        let n = x1.len().min(x2.len());
        Self {
            x1: x1[..n].iter().map(|p| Vector3::new(p.x, p.y, 1.0)).collect(),
            x2: x2[..n].iter().map(|p| Vector3::new(p.x, p.y, 1.0)).collect(),
            focal_scale,
        }
    }

    fn gather(&self, idx: &[usize]) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        (
            idx.iter().map(|&i| self.x1[i]).collect(),
            idx.iter().map(|&i| self.x2[i]).collect(),
        )
    }
}

impl Estimator for EssentialEstimator {
    type Model = Matrix3<f64>;

    fn sample_size(&self) -> usize {
        5
    }

    fn num_data(&self) -> usize {
        self.x1.len()
    }

    fn estimate(&self, sample: &[usize], models: &mut Vec<Matrix3<f64>>) {
        let mut a = [Vector3::zeros(); 5];
        let mut b = [Vector3::zeros(); 5];
        for (k, &i) in sample.iter().enumerate() {
            a[k] = self.x1[i];
            b[k] = self.x2[i];
        }
        five_point_into(&a, &b, models);
    }

    fn residual_sq(&self, model: &Matrix3<f64>, i: usize) -> f64 {
        sampson_error_sq(model, &self.x1[i], &self.x2[i]) * self.focal_scale * self.focal_scale
    }

    fn refine(&self, model: &Matrix3<f64>, inliers: &[usize]) -> Option<Matrix3<f64>> {
        if inliers.len() < 6 {
            return None;
        }
        let (a, b) = self.gather(inliers);
        let (pose, _) = pose_from_essential(&closest_essential(model), &a, &b).ok()?;
        let options = RelativePoseRefineOptions {
            max_iterations: 10,
            focal_scale: self.focal_scale,
            ..Default::default()
        };
        let (refined, _) = refine_relative_pose(&pose, &a, &b, &options);
        let e = essential_from_pose(&refined);
        Some(e / e.norm())
    }
}

/// Fundamental matrix from pixel correspondences (see the module docs).
#[derive(Clone, Debug)]
pub struct FundamentalEstimator {
    p1: Vec<Point2<f64>>,
    p2: Vec<Point2<f64>>,
}

impl FundamentalEstimator {
    /// An estimator over the correspondences `p1[i] ↔ p2[i]`, pixels (the
    /// longer list is cut to the shorter).
    pub fn new(p1: &[Point2<f64>], p2: &[Point2<f64>]) -> Self {
        let n = p1.len().min(p2.len());
        Self {
            p1: p1[..n].to_vec(),
            p2: p2[..n].to_vec(),
        }
    }
}

fn h(p: &Point2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 1.0)
}

impl Estimator for FundamentalEstimator {
    type Model = Matrix3<f64>;

    fn sample_size(&self) -> usize {
        7
    }

    fn num_data(&self) -> usize {
        self.p1.len()
    }

    fn estimate(&self, sample: &[usize], models: &mut Vec<Matrix3<f64>>) {
        let a: Vec<Point2<f64>> = sample.iter().map(|&i| self.p1[i]).collect();
        let b: Vec<Point2<f64>> = sample.iter().map(|&i| self.p2[i]).collect();
        fundamental_seven_point_into(&a, &b, models);
    }

    fn residual_sq(&self, model: &Matrix3<f64>, i: usize) -> f64 {
        sampson_error_sq(model, &h(&self.p1[i]), &h(&self.p2[i]))
    }

    fn refine(&self, _model: &Matrix3<f64>, inliers: &[usize]) -> Option<Matrix3<f64>> {
        let a: Vec<Point2<f64>> = inliers.iter().map(|&i| self.p1[i]).collect();
        let b: Vec<Point2<f64>> = inliers.iter().map(|&i| self.p2[i]).collect();
        fundamental_eight_point(&a, &b).ok()
    }
}

/// Options of [`estimate_relative_pose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativePoseOptions {
    /// `max_error` is in pixels (see `focal_scale`).
    pub ransac: RansacOptions,
    /// Final LM refinement on the inliers.
    pub refine: bool,
    /// Loss scale and iterations of the final refinement (its `focal_scale` is
    /// overridden by the one passed to [`estimate_relative_pose`]; a zero loss
    /// scale means "the RANSAC threshold").
    pub refine_options: RelativePoseRefineOptions,
}

impl Default for RelativePoseOptions {
    fn default() -> Self {
        Self {
            ransac: RansacOptions {
                max_error: 2.0,
                ..Default::default()
            },
            refine: true,
            refine_options: RelativePoseRefineOptions {
                loss: RobustLoss::Cauchy { scale: 0.0 },
                ..Default::default()
            },
        }
    }
}

impl RelativePoseOptions {
    /// Checks the RANSAC and the refinement (whose zero loss scale is the
    /// RANSAC threshold).
    pub fn check(&self) -> Checked {
        opt::nested("ransac", self.ransac.check())?;
        opt::nested("refine_options", self.refine_options.check_loss(true))
    }
}

/// A relative pose found by [`estimate_relative_pose`].
#[derive(Clone, Debug)]
pub struct RelativePose {
    /// `x_in_cam2 = R·x_in_cam1 + t`, `|t| = 1`.
    pub cam2_from_cam1: Rigid3,
    /// `[t]× R`, unit Frobenius norm.
    pub essential: Matrix3<f64>,
    /// Correspondences within the threshold of `essential` that also
    /// triangulate in front of both cameras, ascending.
    pub inliers: Vec<usize>,
    /// Median over the inliers of the angle between the two viewing rays at the
    /// triangulated point (degrees). Near zero for a (near) pure rotation, where
    /// the translation direction is meaningless: check it before trusting `t`.
    pub median_triangulation_angle_deg: f64,
    /// RANSAC's samples.
    pub ransac_iterations: usize,
    /// RANSAC's MSAC score of the best model.
    pub ransac_score: f64,
    /// The deadline stopped RANSAC before it converged.
    pub stopped_by_deadline: bool,
    /// The final refinement's report (`None`: not run).
    pub refinement: Option<RelativePoseRefineReport>,
}

/// Why no relative pose was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RelativePoseError {
    /// The two point lists differ in length.
    #[error("{x1} points in view 1 but {x2} in view 2")]
    LengthMismatch {
        /// Points in view 1.
        x1: usize,
        /// Points in view 2.
        x2: usize,
    },
    /// RANSAC found no essential matrix.
    #[error(transparent)]
    Ransac(#[from] RansacError),
    /// The best essential matrix gave no pose with its points in front.
    #[error(transparent)]
    Essential(#[from] EssentialError),
}

/// Relative pose of two calibrated views from normalised correspondences:
/// five-point LO-RANSAC, cheirality, optional LM refinement.
pub fn estimate_relative_pose<R: Rng + ?Sized>(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    focal_scale: f64,
    options: &RelativePoseOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<RelativePose, RelativePoseError> {
    if x1.len() != x2.len() {
        return Err(RelativePoseError::LengthMismatch {
            x1: x1.len(),
            x2: x2.len(),
        });
    }
    let est = EssentialEstimator::new(x1, x2, focal_scale);
    let report = ransac(&est, &options.ransac, rng, deadline)?;
    let (a, b) = est.gather(&report.inliers);
    let (mut pose, _) = pose_from_essential(&closest_essential(&report.model), &a, &b)?;
    let mut refinement = None;
    if options.refine {
        let mut ro = options.refine_options;
        ro.focal_scale = focal_scale;
        ro.loss = match ro.loss {
            RobustLoss::Cauchy { scale } if scale <= 0.0 => RobustLoss::Cauchy {
                scale: options.ransac.max_error,
            },
            RobustLoss::Huber { scale } if scale <= 0.0 => RobustLoss::Huber {
                scale: options.ransac.max_error,
            },
            l => l,
        };
        let (refined, rep) = refine_relative_pose(&pose, &a, &b, &ro);
        pose = refined;
        refinement = Some(rep);
    }
    let essential = essential_from_pose(&pose);
    let essential = essential / essential.norm();
    let threshold_sq = options.ransac.max_error * options.ransac.max_error;
    let inliers: Vec<usize> = (0..est.num_data())
        .filter(|&i| {
            est.residual_sq(&essential, i) < threshold_sq
                && triangulate_midpoint_depths(&pose, &est.x1[i], &est.x2[i])
                    .is_some_and(|(d1, d2)| d1 > 0.0 && d2 > 0.0)
        })
        .collect();
    if inliers.len() < options.ransac.min_inliers.max(5) {
        return Err(RelativePoseError::Ransac(RansacError::NoModel {
            iterations: report.iterations,
            min_inliers: options.ransac.min_inliers.max(5),
        }));
    }
    let centre2 = -(pose.rotation.inverse() * pose.translation);
    let mut angles: Vec<f64> = inliers
        .iter()
        .filter_map(|&i| {
            let p = triangulate_midpoint(&pose, &est.x1[i], &est.x2[i])?;
            Some(triangulation_angle([Point3::origin(), Point3::from(centre2)].into_iter(), &p).to_degrees())
        })
        .collect();
    angles.sort_by(|a, b| a.total_cmp(b));
    let median_triangulation_angle_deg = angles.get(angles.len() / 2).copied().unwrap_or(0.0);
    Ok(RelativePose {
        cam2_from_cam1: pose,
        essential,
        inliers,
        median_triangulation_angle_deg,
        ransac_iterations: report.iterations,
        ransac_score: report.score,
        stopped_by_deadline: report.stopped_by_deadline,
        refinement,
    })
}

/// Fundamental matrix of two uncalibrated views from pixel correspondences:
/// seven-point LO-RANSAC (eight-point refits), Sampson distance in pixels.
pub fn estimate_fundamental<R: Rng + ?Sized>(
    p1: &[Point2<f64>],
    p2: &[Point2<f64>],
    options: &RansacOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<RansacReport<Matrix3<f64>>, RelativePoseError> {
    if p1.len() != p2.len() {
        return Err(RelativePoseError::LengthMismatch {
            x1: p1.len(),
            x2: p2.len(),
        });
    }
    Ok(ransac(
        &FundamentalEstimator::new(p1, p2),
        options,
        rng,
        deadline,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::deadline::NoDeadline;
    use crate::engine::solvers::test_support::{gaussian, random_relative_problem};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const F: f64 = 800.0;

    /// Points in both images, the true pose, and which points are inliers.
    type Problem = (Vec<Vector2<f64>>, Vec<Vector2<f64>>, Rigid3, Vec<bool>);

    /// Normalised correspondences, a share of them replaced by random points.
    fn with_outliers(seed: u64, n: usize, outlier_ratio: f64, sigma_px: f64) -> Problem {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p = random_relative_problem(&mut rng, n, sigma_px / F);
        let mut x1: Vec<Vector2<f64>> = p.x1.iter().map(|v| v.xy()).collect();
        let mut x2: Vec<Vector2<f64>> = p.x2.iter().map(|v| v.xy()).collect();
        let mut is_inlier = vec![true; n];
        let n_out = (n as f64 * outlier_ratio).round() as usize;
        for k in 0..n_out {
            x1[k] = Vector2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.5..0.5));
            x2[k] = Vector2::new(rng.random_range(-0.7..0.7), rng.random_range(-0.6..0.6));
            is_inlier[k] = false;
        }
        (x1, x2, p.cam2_from_cam1, is_inlier)
    }

    #[test]
    fn relative_pose_at_80_percent_outliers() {
        let (x1, x2, truth, is_inlier) = with_outliers(21, 200, 0.8, 0.5);
        let options = RelativePoseOptions {
            ransac: RansacOptions {
                max_error: 2.0,
                max_iterations: 30_000,
                confidence: 0.99,
                ..Default::default()
            },
            ..Default::default()
        };
        let rel = estimate_relative_pose(
            &x1,
            &x2,
            F,
            &options,
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        )
        .unwrap();
        let t = truth.translation.normalize();
        assert!(
            // 40 inliers with 0.5 px noise: a few tenths of a degree is the data's limit.
            rel.cam2_from_cam1.rotation.angle_to(&truth.rotation).to_degrees() < 0.5,
            "{:?} {}° {} inliers",
            rel.cam2_from_cam1,
            rel.cam2_from_cam1.rotation.angle_to(&truth.rotation).to_degrees(),
            rel.inliers.len()
        );
        assert!((rel.cam2_from_cam1.translation - t).norm() < 0.05);
        let true_inliers = rel.inliers.iter().filter(|&&i| is_inlier[i]).count();
        assert!(
            true_inliers >= 36,
            "{true_inliers} of {} inliers are true",
            rel.inliers.len()
        );
        assert!(rel.inliers.len() - true_inliers <= 3);
    }

    #[test]
    fn relative_pose_without_outliers_is_precise() {
        let (x1, x2, truth, _) = with_outliers(22, 200, 0.0, 0.0);
        let rel = estimate_relative_pose(
            &x1,
            &x2,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(2),
            &NoDeadline,
        )
        .unwrap();
        assert!(rel.cam2_from_cam1.rotation.angle_to(&truth.rotation) < 1e-8);
        assert!((rel.cam2_from_cam1.translation - truth.translation.normalize()).norm() < 1e-7);
        assert_eq!(rel.inliers.len(), 200);
    }

    fn to_pixels(x: &[Vector2<f64>]) -> Vec<Point2<f64>> {
        x.iter()
            .map(|v| Point2::new(F * v.x + 640.0, F * v.y + 480.0))
            .collect()
    }

    #[test]
    fn fundamental_at_60_percent_outliers() {
        // Seven-point samples: 80 % outliers would need ~360 000 iterations
        // for 99 % confidence; 60 % needs ~2 800.
        let (x1, x2, truth, is_inlier) = with_outliers(23, 300, 0.6, 0.5);
        let (p1, p2) = (to_pixels(&x1), to_pixels(&x2));
        let options = RansacOptions {
            max_error: 1.5,
            confidence: 0.999,
            ..Default::default()
        };
        let rep =
            estimate_fundamental(&p1, &p2, &options, &mut ChaCha8Rng::seed_from_u64(3), &NoDeadline).unwrap();
        let k = Matrix3::new(F, 0.0, 640.0, 0.0, F, 480.0, 0.0, 0.0, 1.0);
        let ki = k.try_inverse().unwrap();
        let f_true = ki.transpose() * essential_from_pose(&truth) * ki;
        let f_true = f_true / f_true.norm();
        // Compare through the inlier set and the Sampson error of the true inliers.
        let true_inliers = rep.inliers.iter().filter(|&&i| is_inlier[i]).count();
        assert!(true_inliers >= 110, "{true_inliers}");
        assert!(rep.inliers.len() - true_inliers <= 4);
        let est = FundamentalEstimator::new(&p1, &p2);
        let rms = ((0..300)
            .filter(|&i| is_inlier[i])
            .map(|i| est.residual_sq(&rep.model, i))
            .sum::<f64>()
            / 120.0)
            .sqrt();
        let rms_true = ((0..300)
            .filter(|&i| is_inlier[i])
            .map(|i| est.residual_sq(&f_true, i))
            .sum::<f64>()
            / 120.0)
            .sqrt();
        assert!(rms < 1.2 * rms_true + 0.1, "{rms} vs {rms_true}");
    }

    #[test]
    fn mismatched_lengths_and_too_few_points_are_errors() {
        let x = vec![Vector2::new(0.0, 0.0); 4];
        let r = estimate_relative_pose(
            &x,
            &x[..3],
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        );
        assert!(matches!(r, Err(RelativePoseError::LengthMismatch { .. })));
        let r = estimate_relative_pose(
            &x,
            &x,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        );
        assert!(matches!(
            r,
            Err(RelativePoseError::Ransac(RansacError::TooFewData { .. }))
        ));
    }

    #[test]
    fn pure_rotation_is_flagged_by_the_triangulation_angle() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let rot = crate::engine::solvers::test_support::random_rotation(&mut rng, 0.3);
        let (mut x1, mut x2) = (Vec::new(), Vec::new());
        for _ in 0..100 {
            let p = Vector3::new(rng.random_range(-0.5..0.5), rng.random_range(-0.4..0.4), 1.0);
            let q = rot * p;
            if q.z > 0.1 {
                x1.push(p.xy());
                x2.push(q.xy() / q.z);
            }
        }
        match estimate_relative_pose(
            &x1,
            &x2,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(4),
            &NoDeadline,
        ) {
            // Exact rays never meet: refused outright (no point in front).
            Err(e) => assert_eq!(e, RelativePoseError::Essential(EssentialError::NoPointInFront)),
            Ok(rel) => panic!("{:?}", rel.cam2_from_cam1),
        }
        // With 0.5 px of noise some rays meet, at tiny angles: flagged.
        let noisy = |x: &[Vector2<f64>], rng: &mut ChaCha8Rng| -> Vec<Vector2<f64>> {
            x.iter()
                .map(|v| v + Vector2::new(gaussian(rng), gaussian(rng)) * (0.5 / F))
                .collect()
        };
        let (n1, n2) = (noisy(&x1, &mut rng), noisy(&x2, &mut rng));
        let r = estimate_relative_pose(
            &n1,
            &n2,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(4),
            &NoDeadline,
        );
        if let Ok(rel) = r {
            assert!(
                rel.median_triangulation_angle_deg < 0.5,
                "{}",
                rel.median_triangulation_angle_deg
            );
        }
        let (x1, x2, _, _) = with_outliers(32, 100, 0.0, 0.5);
        let rel = estimate_relative_pose(
            &x1,
            &x2,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(4),
            &NoDeadline,
        )
        .unwrap();
        assert!(
            rel.median_triangulation_angle_deg > 2.0,
            "{}",
            rel.median_triangulation_angle_deg
        );
    }

    #[test]
    fn zero_baseline_gives_no_pose() {
        // Pure rotation: every essential matrix fits, the translation is noise.
        // The estimator must not report a confident pose with inliers in front
        // from points at random; here every point is identical across views.
        let x: Vec<Vector2<f64>> = (0..50)
            .map(|i| Vector2::new((i % 7) as f64 * 0.1 - 0.3, (i / 7) as f64 * 0.1 - 0.3))
            .collect();
        let r = estimate_relative_pose(
            &x,
            &x,
            F,
            &RelativePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        );
        assert!(r.is_err(), "{:?}", r.map(|p| p.cam2_from_cam1));
    }
}
