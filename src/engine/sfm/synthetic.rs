//! Seeded synthetic structure-from-motion problems with a known answer:
//! calibrated support cameras on an arc around a cloud of oriented points,
//! one query of another focal length, noisy keypoints, distractor keypoints
//! and wrong matches. For the tests and `examples/sfm_timing.rs`.

use nalgebra::{Point2, Point3, Vector3};
use rand::Rng;
use rand::seq::SliceRandom;

use super::{SfmView, ViewPair};
use crate::engine::features::Keypoint;
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::options::{self as opt, Checked};

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SyntheticSfmOptions {
    /// Views, the last one the query (default 16).
    pub num_views: usize,
    pub num_points: usize,
    pub width: u32,
    pub height: u32,
    /// Support views' focal length (pixels) and radial k1 (0: none).
    pub focal_px: f64,
    pub support_k1: f64,
    /// The query's true focal length, and the prior handed to the
    /// reconstruction as a multiple of it (`None`: no prior).
    pub query_focal_px: f64,
    pub query_focal_prior_ratio: Option<f64>,
    /// The arc of support cameras (degrees) and its radius; the scene spans
    /// about 10 × 6 × 5 units about the origin.
    pub arc_deg: f64,
    pub radius: f64,
    /// Gaussian noise per keypoint coordinate (pixels).
    pub noise_px: f64,
    /// Share of each pair's matches that are wrong.
    pub outlier_ratio: f64,
    /// A point is detected only from within this angle of its normal, and
    /// then with this probability.
    pub max_view_angle_deg: f64,
    pub detection_rate: f64,
    /// Keypoints per view, distractors filling up (default 3,000).
    pub keypoints_per_view: usize,
    /// Share of the true correspondences of a pair that are matched.
    pub match_rate: f64,
    /// Pairs with fewer true matches are not listed.
    pub min_pair_matches: usize,
    /// Only the pairs (support, query) are listed, as a pipeline matching
    /// the query alone against its support photos would.
    pub star: bool,
}

impl Default for SyntheticSfmOptions {
    fn default() -> Self {
        Self {
            num_views: 16,
            num_points: 6_000,
            width: 1600,
            height: 1200,
            focal_px: 1400.0,
            support_k1: 0.0,
            query_focal_px: 1100.0,
            query_focal_prior_ratio: None,
            arc_deg: 100.0,
            radius: 14.0,
            noise_px: 0.5,
            outlier_ratio: 0.25,
            max_view_angle_deg: 55.0,
            detection_rate: 0.85,
            keypoints_per_view: 3_000,
            match_rate: 0.9,
            min_pair_matches: 30,
            star: false,
        }
    }
}

impl SyntheticSfmOptions {
    /// Refuses an empty image, focal lengths, a prior ratio and a radius
    /// that are not positive, a NaN or infinite `support_k1` or arc, negative
    /// or NaN noise, an angle outside [0°, 180°] and shares outside [0, 1].
    pub fn check(&self) -> Checked {
        opt::count_at_least("width", self.width as usize, 1)?;
        opt::count_at_least("height", self.height as usize, 1)?;
        opt::positive("focal_px", self.focal_px)?;
        opt::finite("support_k1", self.support_k1)?;
        opt::positive("query_focal_px", self.query_focal_px)?;
        if let Some(r) = self.query_focal_prior_ratio {
            opt::positive("query_focal_prior_ratio", r)?;
        }
        opt::finite("arc_deg", self.arc_deg)?;
        opt::positive("radius", self.radius)?;
        opt::non_negative("noise_px", self.noise_px)?;
        opt::share("outlier_ratio", self.outlier_ratio)?;
        opt::in_closed("max_view_angle_deg", self.max_view_angle_deg, 0.0, 180.0)?;
        opt::share("detection_rate", self.detection_rate)?;
        opt::share("match_rate", self.match_rate)
    }
}

/// A generated problem and its answer.
#[derive(Clone, Debug)]
pub struct SyntheticSfm {
    /// True cameras (the query's with its true focal length).
    pub cameras: Vec<Camera>,
    pub points: Vec<Point3<f64>>,
    pub keypoints: Vec<Vec<Keypoint>>,
    /// Per view, per keypoint, the true point it images (`None`: distractor).
    pub point_of: Vec<Vec<Option<u32>>>,
    /// What the reconstruction is told: support intrinsics, none for the query.
    pub intrinsics: Vec<Option<Intrinsics>>,
    pub focal_priors: Vec<Option<f64>>,
    pub pairs: Vec<ViewPair>,
    pub query: usize,
    /// Diagonal of the cameras' bounding box.
    pub scene_size: f64,
}

impl SyntheticSfm {
    pub fn views(&self) -> Vec<SfmView<'_>> {
        (0..self.cameras.len())
            .map(|v| SfmView {
                keypoints: &self.keypoints[v],
                width: self.cameras[v].intrinsics.width,
                height: self.cameras[v].intrinsics.height,
                intrinsics: self.intrinsics[v],
                focal_prior: self.focal_priors[v],
            })
            .collect()
    }

    /// Number of listed matches that are true correspondences, per pair.
    pub fn true_matches(&self, pair: &ViewPair) -> usize {
        pair.matches
            .iter()
            .filter(|&&(i, j)| {
                let p = self.point_of[pair.a][i as usize];
                p.is_some() && p == self.point_of[pair.b][j as usize]
            })
            .count()
    }
}

fn gaussian<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u: f64 = rng.random_range(1e-300..1.0);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

fn keypoint<R: Rng + ?Sized>(rng: &mut R, p: Point2<f64>) -> Keypoint {
    Keypoint {
        x: p.x as f32,
        y: p.y as f32,
        scale: rng.random_range(1.6..6.0),
        orientation: rng.random_range(-3.1..3.1),
        response: rng.random_range(0.02..0.2),
        octave: 0,
    }
}

/// Generate a problem (deterministic for the RNG's seed).
pub fn generate<R: Rng + ?Sized>(o: &SyntheticSfmOptions, rng: &mut R) -> SyntheticSfm {
    let n = o.num_views.max(2);
    let query = n - 1;
    let mut cameras = Vec::with_capacity(n);
    let half = o.arc_deg.to_radians() / 2.0;
    for i in 0..n {
        let (angle, focal, k1) = if i == query {
            (rng.random_range(-0.8 * half..0.8 * half), o.query_focal_px, 0.0)
        } else {
            let a = -half + 2.0 * half * i as f64 / (n - 2).max(1) as f64;
            (a + rng.random_range(-0.02..0.02), o.focal_px, o.support_k1)
        };
        let radius = o.radius * rng.random_range(0.85..1.15);
        let eye = Point3::new(
            radius * angle.sin(),
            -radius * angle.cos(),
            rng.random_range(0.5..2.5),
        );
        let target = Point3::new(rng.random_range(-1.0..1.0), 0.0, rng.random_range(0.5..1.5));
        let mut k = Intrinsics::centred(o.width, o.height, focal);
        k.distortion.k1 = k1;
        cameras.push(Camera::look_at(k, eye, target, Vector3::z()));
    }
    let points: Vec<Point3<f64>> = (0..o.num_points)
        .map(|_| {
            Point3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-1.0..4.0),
            )
        })
        .collect();
    // Normals facing the arc (−y), spread.
    let normals: Vec<Vector3<f64>> = (0..o.num_points)
        .map(|_| {
            (Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * 0.5 + Vector3::new(0.0, -1.0, 0.0))
                .normalize()
        })
        .collect();
    let cos_max = o.max_view_angle_deg.to_radians().cos();
    let mut keypoints = Vec::with_capacity(n);
    let mut point_of = Vec::with_capacity(n);
    let mut kp_of_point: Vec<Vec<u32>> = Vec::with_capacity(n);
    for cam in &cameras {
        let mut seen: Vec<(Option<u32>, Point2<f64>)> = Vec::new();
        for (p, x) in points.iter().enumerate() {
            let to_cam = (cam.position() - x).normalize();
            if to_cam.dot(&normals[p]) < cos_max || cam.depth_of(x) < 0.5 {
                continue;
            }
            let Some(px) = cam.project(x) else {
                continue;
            };
            if !cam.intrinsics.contains(&px) || rng.random::<f64>() >= o.detection_rate {
                continue;
            }
            let noisy = Point2::new(
                px.x + o.noise_px * gaussian(rng),
                px.y + o.noise_px * gaussian(rng),
            );
            seen.push((Some(p as u32), noisy));
        }
        seen.shuffle(rng);
        seen.truncate(o.keypoints_per_view);
        while seen.len() < o.keypoints_per_view {
            let px = Point2::new(
                rng.random_range(0.0..o.width as f64),
                rng.random_range(0.0..o.height as f64),
            );
            seen.push((None, px));
        }
        seen.shuffle(rng);
        let mut index = vec![u32::MAX; o.num_points];
        for (k, (p, _)) in seen.iter().enumerate() {
            if let Some(p) = p {
                index[*p as usize] = k as u32;
            }
        }
        kp_of_point.push(index);
        point_of.push(seen.iter().map(|s| s.0).collect::<Vec<_>>());
        keypoints.push(seen.iter().map(|s| keypoint(rng, s.1)).collect::<Vec<_>>());
    }
    let mut pairs = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            if o.star && b != query && a != query {
                continue;
            }
            let mut matches: Vec<(u32, u32)> = (0..o.num_points)
                .filter(|&p| kp_of_point[a][p] != u32::MAX && kp_of_point[b][p] != u32::MAX)
                .filter(|_| rng.random::<f64>() < o.match_rate)
                .map(|p| (kp_of_point[a][p], kp_of_point[b][p]))
                .collect();
            if matches.len() < o.min_pair_matches {
                continue;
            }
            let r = o.outlier_ratio.clamp(0.0, 0.95);
            let wrong = (matches.len() as f64 * r / (1.0 - r)).round() as usize;
            for _ in 0..wrong {
                matches.push((
                    rng.random_range(0..keypoints[a].len() as u32),
                    rng.random_range(0..keypoints[b].len() as u32),
                ));
            }
            matches.shuffle(rng);
            pairs.push(ViewPair { a, b, matches });
        }
    }
    let intrinsics = (0..n)
        .map(|v| (v != query).then_some(cameras[v].intrinsics))
        .collect();
    let focal_priors = (0..n)
        .map(|v| {
            (v == query)
                .then_some(o.query_focal_prior_ratio)
                .flatten()
                .map(|r| r * o.query_focal_px)
        })
        .collect();
    let centres: Vec<Point3<f64>> = cameras.iter().map(|c| c.position()).collect();
    let (mut lo, mut hi) = (centres[0].coords, centres[0].coords);
    for c in &centres {
        lo = lo.inf(&c.coords);
        hi = hi.sup(&c.coords);
    }
    SyntheticSfm {
        cameras,
        points,
        keypoints,
        point_of,
        intrinsics,
        focal_priors,
        pairs,
        query,
        scene_size: (hi - lo).norm(),
    }
}
