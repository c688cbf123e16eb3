//! Robust similarity between corresponding 3-D points (the validation stage
//! aligns SfM camera centres, frame γ, with the support cameras' centres in
//! the mesh frame σ).
//!
//! Minimal sample: three non-collinear correspondences, closed form
//! ([`similarity_from_points`]); residual: the distance `|a_i − S·b_i|` in
//! frame-a units; local optimisation: the closed form on all inliers.
//!
//! A scale prior (the paper takes it from the bounding boxes of the two sets of
//! centres, [`scale_from_bounding_boxes`]) either fixes the scale, or bounds
//! the sampled scales to a factor around the prior.

use nalgebra::Point3;
use rand::Rng;

use crate::engine::deadline::Deadline;
use crate::engine::geometry::Sim3;
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::{Estimator, RansacError, RansacOptions, RansacReport, ransac};
use crate::engine::solvers::similarity::{
    SimilarityError, scale_from_bounding_boxes, similarity_from_points, similarity_with_scale,
};

/// Prior knowledge of the scale of `a_from_b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScalePrior {
    /// Fit rotation and translation only, at this scale.
    Fixed(f64),
    /// Refuse models whose scale is outside `[scale / max_ratio, scale · max_ratio]`.
    Bounded {
        /// The expected scale of `a_from_b`.
        scale: f64,
        /// The factor a model's scale may differ from it by (at least 1).
        max_ratio: f64,
    },
}

/// `a_from_b` from correspondences `a[i] ↔ b[i]` (see the module docs).
#[derive(Clone, Debug)]
pub struct SimilarityEstimator<'a> {
    a: &'a [Point3<f64>],
    b: &'a [Point3<f64>],
    prior: Option<ScalePrior>,
}

impl<'a> SimilarityEstimator<'a> {
    /// Uses the common prefix if the lengths differ.
    pub fn new(a: &'a [Point3<f64>], b: &'a [Point3<f64>], prior: Option<ScalePrior>) -> Self {
        let n = a.len().min(b.len());
        Self {
            a: &a[..n],
            b: &b[..n],
            prior,
        }
    }

    fn fit(&self, idx: &[usize]) -> Option<Sim3> {
        let a: Vec<Point3<f64>> = idx.iter().map(|&i| self.a[i]).collect();
        let b: Vec<Point3<f64>> = idx.iter().map(|&i| self.b[i]).collect();
        let sim = match self.prior {
            Some(ScalePrior::Fixed(s)) => similarity_with_scale(&a, &b, s).ok()?,
            _ => similarity_from_points(&a, &b).ok()?,
        };
        if let Some(ScalePrior::Bounded { scale, max_ratio }) = self.prior {
            let ratio = sim.scale / scale;
            if !(ratio <= max_ratio && ratio >= 1.0 / max_ratio) {
                return None;
            }
        }
        Some(sim)
    }
}

impl Estimator for SimilarityEstimator<'_> {
    type Model = Sim3;

    fn sample_size(&self) -> usize {
        3
    }

    fn num_data(&self) -> usize {
        self.a.len()
    }

    fn estimate(&self, sample: &[usize], models: &mut Vec<Sim3>) {
        if let Some(m) = self.fit(sample) {
            models.push(m);
        }
    }

    fn residual_sq(&self, model: &Sim3, i: usize) -> f64 {
        (self.a[i] - model.transform_point(&self.b[i])).norm_squared()
    }

    fn refine(&self, _model: &Sim3, inliers: &[usize]) -> Option<Sim3> {
        if inliers.len() < 4 {
            return None;
        }
        self.fit(inliers)
    }

    fn is_sample_valid(&self, sample: &[usize]) -> bool {
        // Non-collinear in both frames (relative to the triangle's size).
        let ok = |p: &[Point3<f64>]| {
            let (u, v) = (p[sample[1]] - p[sample[0]], p[sample[2]] - p[sample[0]]);
            let cross = u.cross(&v).norm();
            cross > 1e-6 * u.norm_squared().max(v.norm_squared()) && cross > 0.0
        };
        ok(self.a) && ok(self.b)
    }
}

/// Options of [`estimate_similarity`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimilarityRansacOptions {
    /// `max_error` is a distance in frame a.
    pub ransac: RansacOptions,
    /// What is known of the scale (`None`: nothing, any scale is fitted).
    pub scale_prior: Option<ScalePrior>,
}

impl Default for SimilarityRansacOptions {
    fn default() -> Self {
        Self {
            ransac: RansacOptions {
                max_error: 1.0,
                min_inliers: 3,
                ..Default::default()
            },
            scale_prior: None,
        }
    }
}

impl ScalePrior {
    /// Refuses a scale that is not a positive number and a ratio below 1
    /// (an empty range of scales).
    pub fn check(&self) -> Checked {
        match *self {
            ScalePrior::Fixed(scale) => opt::positive("scale", scale),
            ScalePrior::Bounded { scale, max_ratio } => {
                opt::positive("scale", scale)?;
                opt::at_least("max_ratio", max_ratio, 1.0)
            }
        }
    }
}

impl SimilarityRansacOptions {
    /// Checks the RANSAC and the scale prior.
    pub fn check(&self) -> Checked {
        opt::nested("ransac", self.ransac.check())?;
        if let Some(p) = &self.scale_prior {
            opt::nested("scale_prior", p.check())?;
        }
        Ok(())
    }
}

/// Why no similarity was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimilarityRansacError {
    /// The two point sets differ in length.
    #[error("{a} points in frame a but {b} in frame b")]
    LengthMismatch {
        /// Points in frame a.
        a: usize,
        /// Points in frame b.
        b: usize,
    },
    /// RANSAC found no model.
    #[error(transparent)]
    Ransac(#[from] RansacError),
    /// The closed-form fit on the final inliers failed.
    #[error(transparent)]
    Final(#[from] SimilarityError),
}

/// Robust `a_from_b` from correspondences by LO-RANSAC; the returned model is
/// the closed-form fit on the final inliers (respecting a fixed scale).
pub fn estimate_similarity<R: Rng + ?Sized>(
    a: &[Point3<f64>],
    b: &[Point3<f64>],
    options: &SimilarityRansacOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<RansacReport<Sim3>, SimilarityRansacError> {
    if a.len() != b.len() {
        return Err(SimilarityRansacError::LengthMismatch {
            a: a.len(),
            b: b.len(),
        });
    }
    let est = SimilarityEstimator::new(a, b, options.scale_prior);
    let mut report = ransac(&est, &options.ransac, rng, deadline)?;
    if report.inliers.len() >= 3
        && let Some(m) = est.fit(&report.inliers)
    {
        let t2 = options.ransac.max_error * options.ransac.max_error;
        let inliers: Vec<usize> = (0..a.len()).filter(|&i| est.residual_sq(&m, i) < t2).collect();
        if inliers.len() >= report.inliers.len() {
            report.model = m;
            report.inliers = inliers;
        }
    }
    Ok(report)
}

/// The paper's prior: scale from the bounding boxes, as a [`ScalePrior::Bounded`]
/// with the given tolerance factor. `None` when a set is a single point.
pub fn bounding_box_prior(a: &[Point3<f64>], b: &[Point3<f64>], max_ratio: f64) -> Option<ScalePrior> {
    scale_from_bounding_boxes(a, b).map(|scale| ScalePrior::Bounded { scale, max_ratio })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::deadline::NoDeadline;
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Points in both frames, the true similarity, and which points are inliers.
    type Problem = (Vec<Point3<f64>>, Vec<Point3<f64>>, Sim3, Vec<bool>);

    fn problem(seed: u64, n: usize, outliers: f64, noise: f64) -> Problem {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let truth = Sim3::new(
            7.5,
            UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0),
            Vector3::new(100.0, -20.0, 5.0),
        );
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut inl = Vec::new();
        for i in 0..n {
            let p = Point3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-1.0..1.0),
            );
            b.push(p);
            if (i as f64) < outliers * n as f64 {
                a.push(Point3::new(
                    rng.random_range(50.0..150.0),
                    rng.random_range(-70.0..30.0),
                    rng.random_range(-20.0..20.0),
                ));
                inl.push(false);
            } else {
                let q = truth.transform_point(&p);
                a.push(
                    q + Vector3::new(
                        rng.random_range(-noise..noise),
                        rng.random_range(-noise..noise),
                        rng.random_range(-noise..noise),
                    ),
                );
                inl.push(true);
            }
        }
        (a, b, truth, inl)
    }

    #[test]
    fn recovers_a_similarity_at_70_percent_outliers() {
        let (a, b, truth, inl) = problem(1, 60, 0.7, 0.1);
        let options = SimilarityRansacOptions {
            ransac: RansacOptions {
                max_error: 0.5,
                ..Default::default()
            },
            scale_prior: None,
        };
        let rep =
            estimate_similarity(&a, &b, &options, &mut ChaCha8Rng::seed_from_u64(5), &NoDeadline).unwrap();
        assert!(
            (rep.model.scale / truth.scale - 1.0).abs() < 0.01,
            "{:?}",
            rep.model
        );
        assert!(rep.model.rotation.angle_to(&truth.rotation) < 0.01);
        assert_eq!(rep.inliers.iter().filter(|&&i| inl[i]).count(), 18);
        assert!(rep.inliers.iter().all(|&i| inl[i]));
    }

    #[test]
    fn scale_priors() {
        let (a, b, truth, inl) = problem(2, 40, 0.5, 0.05);
        let fixed = SimilarityRansacOptions {
            ransac: RansacOptions {
                max_error: 0.5,
                ..Default::default()
            },
            scale_prior: Some(ScalePrior::Fixed(truth.scale)),
        };
        let rep =
            estimate_similarity(&a, &b, &fixed, &mut ChaCha8Rng::seed_from_u64(6), &NoDeadline).unwrap();
        assert_eq!(rep.model.scale, truth.scale);
        assert!(rep.inliers.iter().all(|&i| inl[i]) && rep.inliers.len() == 20);
        // The bounding boxes of the inliers give the scale roughly (not exactly:
        // boxes are not rotation invariant); a wide bound still finds the answer.
        let prior = bounding_box_prior(&a[20..], &b[20..], 2.0).unwrap();
        let bounded = SimilarityRansacOptions {
            scale_prior: Some(prior),
            ..fixed
        };
        let rep =
            estimate_similarity(&a, &b, &bounded, &mut ChaCha8Rng::seed_from_u64(7), &NoDeadline).unwrap();
        assert!((rep.model.scale / truth.scale - 1.0).abs() < 0.01);
        // A prior that excludes the truth finds nothing.
        let wrong = SimilarityRansacOptions {
            scale_prior: Some(ScalePrior::Bounded {
                scale: 1.0,
                max_ratio: 1.5,
            }),
            ..fixed
        };
        assert!(estimate_similarity(&a, &b, &wrong, &mut ChaCha8Rng::seed_from_u64(8), &NoDeadline).is_err());
    }

    #[test]
    fn collinear_centres_are_refused() {
        let b: Vec<Point3<f64>> = (0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        let a: Vec<Point3<f64>> = b.iter().map(|p| Point3::new(2.0 * p.x, 1.0, 0.0)).collect();
        let r = estimate_similarity(
            &a,
            &b,
            &SimilarityRansacOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(9),
            &NoDeadline,
        );
        assert!(
            matches!(r, Err(SimilarityRansacError::Ransac(RansacError::NoModel { .. }))),
            "{r:?}"
        );
    }
}
