//! Robust absolute pose: RANSAC over the minimal solvers with local
//! optimisation by Levenberg–Marquardt on the inliers, then a final robust
//! refinement.
//!
//! - known intrinsics: P3P ([`P3pEstimator`], [`estimate_absolute_pose`]);
//! - unknown focal length, principal point at the image centre: P4Pf
//!   ([`P4pfEstimator`], [`estimate_absolute_pose_unknown_focal`]);
//! - the paper's path: Tsai's calibration on samples of 20
//!   ([`TsaiEstimator`], [`estimate_absolute_pose_tsai`]).
//!
//! Residuals are reprojection errors in pixels; a point behind the camera
//! has an infinite residual (cheirality). Lens distortion is refused:
//! undistort the pixels first.

use nalgebra::{Matrix3, Point2, Point3, Vector2, Vector3};
use rand::Rng;

use crate::engine::cmp::not_above;
use crate::engine::deadline::Deadline;
use crate::engine::geometry::{Camera, Intrinsics, Rigid3};
use crate::engine::optim::abs_pose::{AbsPoseProblem, Params};
use crate::engine::optim::{
    AbsolutePoseRefineOptions, LmOptions, LmSummary, PrincipalPointMode, RobustLoss, levenberg_marquardt,
    refine_absolute_pose,
};
use crate::engine::options::{self as opt, Checked};
use crate::engine::ransac::{Estimator, RansacError, RansacOptions, ransac};
use crate::engine::solvers::p3p::p3p_matrices;
use crate::engine::solvers::tsai::TSAI_MIN_POINTS;
use crate::engine::solvers::{PoseError, PoseFocal, dlt, p4pf, quaternion_from_matrix, tsai_linear};

/// A RANSAC hypothesis: pose as a rotation matrix (for fast residuals) and
/// translation, and the focal length in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseModel {
    rotation: Matrix3<f64>,
    /// `t` of `cam_from_world`.
    pub translation: Vector3<f64>,
    /// The focal length, pixels (the known one for P3P).
    pub focal: f64,
}

impl PoseModel {
    /// The hypothesis `cam_from_world` with focal length `focal` (pixels).
    pub fn new(cam_from_world: Rigid3, focal: f64) -> Self {
        Self {
            rotation: cam_from_world.rotation_matrix(),
            translation: cam_from_world.translation,
            focal,
        }
    }

    /// The pose (the rotation re-orthonormalised).
    pub fn cam_from_world(&self) -> Rigid3 {
        let rotation = quaternion_from_matrix(&self.rotation);
        // The matrix is orthonormal to rounding, so t stays as it is.
        Rigid3::new(rotation, self.translation)
    }

    fn from_params(p: &Params) -> Self {
        Self::new(Rigid3::new(p.rotation, p.translation), p.fx)
    }

    fn params(&self, c: Vector2<f64>) -> Params {
        Params {
            rotation: quaternion_from_matrix(&self.rotation),
            translation: self.translation,
            fx: self.focal,
            c,
            k: nalgebra::Vector4::zeros(),
        }
    }

    /// Squared reprojection errors of a block of points stored as columns
    /// (`pts[0..3]` = x, y, z; `obs[0..2]` = u, v), written to `out`:
    /// branch-free so that it vectorises.
    #[inline]
    fn residuals_sq_soa(
        &self,
        fx: f64,
        fy: f64,
        c: &Vector2<f64>,
        pts: [&[f64]; 3],
        obs: [&[f64]; 2],
        out: &mut [f64],
    ) {
        let r = &self.rotation;
        let t = &self.translation;
        let n = out.len();
        let (xs, ys, zs) = (&pts[0][..n], &pts[1][..n], &pts[2][..n]);
        let (us, vs) = (&obs[0][..n], &obs[1][..n]);
        for k in 0..n {
            let (x, y, z) = (xs[k], ys[k], zs[k]);
            let xc = r[(0, 0)] * x + r[(0, 1)] * y + r[(0, 2)] * z + t.x;
            let yc = r[(1, 0)] * x + r[(1, 1)] * y + r[(1, 2)] * z + t.y;
            let zc = r[(2, 0)] * x + r[(2, 1)] * y + r[(2, 2)] * z + t.z;
            let iz = 1.0 / zc;
            let du = fx * xc * iz + c.x - us[k];
            let dv = fy * yc * iz + c.y - vs[k];
            let e = du * du + dv * dv;
            out[k] = if zc > 0.0 { e } else { f64::INFINITY };
        }
    }

    /// Squared reprojection error; infinite behind the camera.
    #[inline]
    fn residual_sq(
        &self,
        fx: f64,
        fy: f64,
        c: &Vector2<f64>,
        pixel: &Point2<f64>,
        point: &Point3<f64>,
    ) -> f64 {
        let xc: Vector3<f64> = self.rotation * point.coords + self.translation;
        if not_above(xc.z, 0.0) {
            return f64::INFINITY;
        }
        let iz = 1.0 / xc.z;
        let du = fx * xc.x * iz + c.x - pixel.x;
        let dv = fy * xc.y * iz + c.y - pixel.y;
        du * du + dv * dv
    }
}

/// Options of the robust estimators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbsolutePoseOptions {
    /// `max_error` is the inlier threshold in pixels.
    pub ransac: RansacOptions,
    /// Levenberg–Marquardt iterations per local optimisation (on the inliers,
    /// plain least squares: the truncation is the inlier set).
    pub lo_max_iterations: usize,
    /// The final refinement on the inliers of the best model (`None`: none).
    /// Its `refine_focal` is set by the entry point.
    pub final_refine: Option<AbsolutePoseRefineOptions>,
    /// Accepted focal lengths, as multiples of `max(width, height)` (unknown
    /// focal and Tsai paths).
    pub min_focal_ratio: f64,
    /// … and at most this multiple.
    pub max_focal_ratio: f64,
    /// Correspondences per Tsai sample (the paper: 20).
    pub tsai_sample_size: usize,
}

impl Default for AbsolutePoseOptions {
    fn default() -> Self {
        Self {
            ransac: RansacOptions {
                max_error: 4.0,
                // A model supported by little more than its own sample is
                // unverified: report no model instead.
                min_inliers: 8,
                ..RansacOptions::default()
            },
            lo_max_iterations: 8,
            final_refine: Some(AbsolutePoseRefineOptions {
                loss: RobustLoss::Huber { scale: 2.0 },
                ..AbsolutePoseRefineOptions::default()
            }),
            min_focal_ratio: 0.1,
            max_focal_ratio: 10.0,
            tsai_sample_size: 20,
        }
    }
}

impl AbsolutePoseOptions {
    /// Checks the RANSAC and the final refinement; refuses a focal range
    /// that is not positive or whose maximum is below its minimum, and Tsai
    /// samples smaller than its linear solver's 7 points.
    pub fn check(&self) -> Checked {
        opt::nested("ransac", self.ransac.check())?;
        if let Some(r) = &self.final_refine {
            opt::nested("final_refine", r.check())?;
        }
        opt::positive("min_focal_ratio", self.min_focal_ratio)?;
        opt::positive("max_focal_ratio", self.max_focal_ratio)?;
        opt::ordered(
            "min_focal_ratio",
            self.min_focal_ratio,
            "max_focal_ratio",
            self.max_focal_ratio,
        )?;
        opt::count_at_least("tsai_sample_size", self.tsai_sample_size, TSAI_MIN_POINTS)
    }
}

/// The result of a robust estimation.
#[derive(Clone, Debug, PartialEq)]
pub struct AbsolutePoseReport {
    /// The camera found (`cam_from_world`, intrinsics with the focal found).
    pub camera: Camera,
    /// Inliers of `camera` (within `max_error`), ascending.
    pub inliers: Vec<usize>,
    /// RANSAC's samples.
    pub ransac_iterations: usize,
    /// MSAC score of the best RANSAC model (before the final refinement).
    pub ransac_score: f64,
    /// The deadline stopped RANSAC before it converged.
    pub stopped_by_deadline: bool,
    /// The final refinement's summary (`None`: not run).
    pub refinement: Option<LmSummary>,
}

/// Why a robust estimation found no camera.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AbsolutePoseError {
    /// The input cannot be solved from (lengths, lens, focal, sample size).
    #[error(transparent)]
    Pose(#[from] PoseError),
    /// RANSAC found no camera.
    #[error(transparent)]
    Ransac(#[from] RansacError),
}

fn lo_options(iterations: usize) -> LmOptions {
    LmOptions {
        max_iterations: iterations,
        initial_lambda: 1e-4,
        cost_tolerance: 1e-8,
        ..LmOptions::default()
    }
}

// ----------------------------------------------------------------------------
// Known intrinsics: P3P

/// Correspondences as columns, for vectorised scoring.
struct Columns {
    pts: [Vec<f64>; 3],
    obs: [Vec<f64>; 2],
}

impl Columns {
    fn new(pixels: &[Point2<f64>], points: &[Point3<f64>]) -> Self {
        Self {
            pts: [0, 1, 2].map(|a| points.iter().map(|p| p[a]).collect()),
            obs: [0, 1].map(|a| pixels.iter().map(|p| p[a]).collect()),
        }
    }

    fn block(&self, start: usize) -> ([&[f64]; 3], [&[f64]; 2]) {
        (
            [
                &self.pts[0][start..],
                &self.pts[1][start..],
                &self.pts[2][start..],
            ],
            [&self.obs[0][start..], &self.obs[1][start..]],
        )
    }
}

/// P3P on `pixels[i] ↔ points[i]` with known pinhole intrinsics.
pub struct P3pEstimator<'a> {
    pixels: &'a [Point2<f64>],
    points: &'a [Point3<f64>],
    columns: Columns,
    bearings: Vec<Vector3<f64>>,
    fx: f64,
    fy: f64,
    c: Vector2<f64>,
    lo_max_iterations: usize,
}

impl<'a> P3pEstimator<'a> {
    /// An estimator over `pixels[i] ↔ points[i]` (world frame) with the known
    /// pinhole `intrinsics` (no distortion: undistort the pixels first),
    /// `lo_max_iterations` LM iterations per local optimisation.
    pub fn new(
        pixels: &'a [Point2<f64>],
        points: &'a [Point3<f64>],
        intrinsics: &Intrinsics,
        lo_max_iterations: usize,
    ) -> Result<Self, PoseError> {
        check(pixels, points, intrinsics)?;
        let bearings = pixels
            .iter()
            .map(|p| {
                Vector3::new(
                    (p.x - intrinsics.cx) / intrinsics.fx,
                    (p.y - intrinsics.cy) / intrinsics.fy,
                    1.0,
                )
                .normalize()
            })
            .collect();
        Ok(Self {
            pixels,
            points,
            columns: Columns::new(pixels, points),
            bearings,
            fx: intrinsics.fx,
            fy: intrinsics.fy,
            c: Vector2::new(intrinsics.cx, intrinsics.cy),
            lo_max_iterations,
        })
    }
}

fn check(pixels: &[Point2<f64>], points: &[Point3<f64>], k: &Intrinsics) -> Result<(), PoseError> {
    if pixels.len() != points.len() {
        return Err(PoseError::LengthMismatch {
            pixels: pixels.len(),
            points: points.len(),
        });
    }
    if !k.distortion.is_zero() {
        return Err(PoseError::DistortionNotSupported);
    }
    if !(k.fx > 0.0 && k.fy > 0.0) {
        return Err(PoseError::BadFocal { focal: k.fx });
    }
    Ok(())
}

/// LM on the inliers with the focal fixed or free; `None` if it is unusable.
#[allow(clippy::too_many_arguments)]
fn lo_refine(
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    model: &PoseModel,
    inliers: &[usize],
    aspect: f64,
    c: Vector2<f64>,
    refine_focal: bool,
    iterations: usize,
) -> Option<PoseModel> {
    if inliers.len() < 3 + usize::from(refine_focal) {
        return None;
    }
    let problem = AbsPoseProblem {
        pixels,
        points,
        subset: Some(inliers),
        loss: RobustLoss::Trivial,
        aspect,
        refine_focal,
        pp_prior: None,
        radial_prior: crate::engine::optim::abs_pose::RadialPrior::Held,
    };
    let (p, _) = levenberg_marquardt(&problem, model.params(c), &lo_options(iterations));
    (p.fx > 0.0 && p.fx.is_finite()).then(|| PoseModel::from_params(&p))
}

impl Estimator for P3pEstimator<'_> {
    type Model = PoseModel;

    fn sample_size(&self) -> usize {
        3
    }

    fn num_data(&self) -> usize {
        self.points.len()
    }

    fn estimate(&self, s: &[usize], models: &mut Vec<PoseModel>) {
        let b = [self.bearings[s[0]], self.bearings[s[1]], self.bearings[s[2]]];
        let p = [self.points[s[0]], self.points[s[1]], self.points[s[2]]];
        let (poses, n) = p3p_matrices(&b, &p);
        models.extend(poses[..n].iter().map(|&(rotation, translation)| PoseModel {
            rotation,
            translation,
            focal: self.fx,
        }));
    }

    #[inline]
    fn residual_sq(&self, m: &PoseModel, i: usize) -> f64 {
        m.residual_sq(self.fx, self.fy, &self.c, &self.pixels[i], &self.points[i])
    }

    fn residuals_sq(&self, m: &PoseModel, start: usize, out: &mut [f64]) {
        let (pts, obs) = self.columns.block(start);
        m.residuals_sq_soa(self.fx, self.fy, &self.c, pts, obs, out);
    }

    fn refine(&self, m: &PoseModel, inliers: &[usize]) -> Option<PoseModel> {
        lo_refine(
            self.pixels,
            self.points,
            m,
            inliers,
            self.fy / self.fx,
            self.c,
            false,
            self.lo_max_iterations,
        )
    }
}

// ----------------------------------------------------------------------------
// Unknown focal: P4Pf

/// P4Pf on `pixels[i] ↔ points[i]`, principal point `centre`, square pixels.
pub struct P4pfEstimator<'a> {
    pixels: &'a [Point2<f64>],
    points: &'a [Point3<f64>],
    columns: Columns,
    centred: Vec<Vector2<f64>>,
    centre: Vector2<f64>,
    focal_range: (f64, f64),
    max_error_sq: f64,
    lo_max_iterations: usize,
}

impl<'a> P4pfEstimator<'a> {
    /// `focal_range` in pixels; `max_error` is RANSAC's inlier threshold
    /// (pixels), used to drop inconsistent samples before scoring.
    pub fn new(
        pixels: &'a [Point2<f64>],
        points: &'a [Point3<f64>],
        centre: Vector2<f64>,
        focal_range: (f64, f64),
        max_error: f64,
        lo_max_iterations: usize,
    ) -> Result<Self, PoseError> {
        if pixels.len() != points.len() {
            return Err(PoseError::LengthMismatch {
                pixels: pixels.len(),
                points: points.len(),
            });
        }
        Ok(Self {
            pixels,
            points,
            columns: Columns::new(pixels, points),
            centred: pixels.iter().map(|p| p.coords - centre).collect(),
            centre,
            focal_range,
            max_error_sq: max_error * max_error,
            lo_max_iterations,
        })
    }

    fn focal_ok(&self, f: f64) -> bool {
        f >= self.focal_range.0 && f <= self.focal_range.1
    }
}

impl Estimator for P4pfEstimator<'_> {
    type Model = PoseModel;

    fn sample_size(&self) -> usize {
        4
    }

    fn num_data(&self) -> usize {
        self.points.len()
    }

    fn estimate(&self, s: &[usize], models: &mut Vec<PoseModel>) {
        let u = [
            self.centred[s[0]],
            self.centred[s[1]],
            self.centred[s[2]],
            self.centred[s[3]],
        ];
        let p = [
            self.points[s[0]],
            self.points[s[1]],
            self.points[s[2]],
            self.points[s[3]],
        ];
        let mut sols: Vec<PoseFocal> = Vec::with_capacity(4);
        p4pf(&u, &p, &mut sols);
        // Four points overdetermine the seven unknowns by one, so a sample
        // need not be consistent. Were the sample all inliers, the true
        // camera would fit it within 4·max_error² in total, and its
        // least-squares camera (what the solver aims at) at least as well:
        // a worse fit means an outlier in the sample, or a solver miss, and
        // the hypothesis is dropped before it is scored (margin 2). At 80 %
        // outliers this halves the time; P3P has no such spare equation.
        let budget = 8.0 * self.max_error_sq;
        models.extend(
            sols.into_iter()
                .filter(|pf| self.focal_ok(pf.focal))
                .map(|pf| PoseModel::new(pf.cam_from_world, pf.focal))
                .filter(|m| s.iter().map(|&i| self.residual_sq(m, i)).sum::<f64>() <= budget),
        );
    }

    #[inline]
    fn residual_sq(&self, m: &PoseModel, i: usize) -> f64 {
        m.residual_sq(m.focal, m.focal, &self.centre, &self.pixels[i], &self.points[i])
    }

    fn residuals_sq(&self, m: &PoseModel, start: usize, out: &mut [f64]) {
        let (pts, obs) = self.columns.block(start);
        m.residuals_sq_soa(m.focal, m.focal, &self.centre, pts, obs, out);
    }

    fn refine(&self, m: &PoseModel, inliers: &[usize]) -> Option<PoseModel> {
        let refined = lo_refine(
            self.pixels,
            self.points,
            m,
            inliers,
            1.0,
            self.centre,
            true,
            self.lo_max_iterations,
        )
        .filter(|r| self.focal_ok(r.focal));
        if refined.is_some() {
            return refined;
        }
        // Non-minimal fallback: the DLT on the inliers, then LM from it.
        let px: Vec<Point2<f64>> = inliers.iter().map(|&i| self.pixels[i]).collect();
        let pts: Vec<Point3<f64>> = inliers.iter().map(|&i| self.points[i]).collect();
        let start = dlt(&px, &pts).ok()?.pose_focal();
        lo_refine(
            self.pixels,
            self.points,
            &PoseModel::new(start.cam_from_world, start.focal),
            inliers,
            1.0,
            self.centre,
            true,
            self.lo_max_iterations,
        )
        .filter(|r| self.focal_ok(r.focal))
    }

    fn is_sample_valid(&self, s: &[usize]) -> bool {
        distinct_pixels(self.pixels, s)
    }
}

fn distinct_pixels(pixels: &[Point2<f64>], s: &[usize]) -> bool {
    for a in 0..s.len() {
        for b in a + 1..s.len() {
            if pixels[s[a]] == pixels[s[b]] {
                return false;
            }
        }
    }
    true
}

// ----------------------------------------------------------------------------
// The paper's path: Tsai on 20 correspondences

/// Tsai's calibration (linear stages plus a short LM on the sample) on
/// samples of `sample_size` correspondences with distinct query features;
/// principal point `centre`.
pub struct TsaiEstimator<'a> {
    pixels: &'a [Point2<f64>],
    points: &'a [Point3<f64>],
    centred: Vec<Vector2<f64>>,
    centre: Vector2<f64>,
    /// Query feature of each correspondence: samples never repeat one (the
    /// paper keeps duplicates of a feature, one per 3D point hit).
    feature_ids: Option<&'a [usize]>,
    sample_size: usize,
    focal_range: (f64, f64),
    lo_max_iterations: usize,
}

impl<'a> TsaiEstimator<'a> {
    /// An estimator over `pixels[i] ↔ points[i]` with the principal point
    /// at `centre`, samples of `sample_size` (at least 7) with distinct
    /// `feature_ids`, focal lengths within `focal_range` (pixels).
    pub fn new(
        pixels: &'a [Point2<f64>],
        points: &'a [Point3<f64>],
        centre: Vector2<f64>,
        feature_ids: Option<&'a [usize]>,
        sample_size: usize,
        focal_range: (f64, f64),
        lo_max_iterations: usize,
    ) -> Result<Self, PoseError> {
        if pixels.len() != points.len() || feature_ids.is_some_and(|f| f.len() != points.len()) {
            return Err(PoseError::LengthMismatch {
                pixels: pixels.len(),
                points: points.len(),
            });
        }
        if sample_size < TSAI_MIN_POINTS {
            return Err(PoseError::TooFewPoints {
                have: sample_size,
                need: TSAI_MIN_POINTS,
            });
        }
        Ok(Self {
            pixels,
            points,
            centred: pixels.iter().map(|p| p.coords - centre).collect(),
            centre,
            feature_ids,
            sample_size,
            focal_range,
            lo_max_iterations,
        })
    }
}

impl Estimator for TsaiEstimator<'_> {
    type Model = PoseModel;

    fn sample_size(&self) -> usize {
        self.sample_size
    }

    fn num_data(&self) -> usize {
        self.points.len()
    }

    fn estimate(&self, s: &[usize], models: &mut Vec<PoseModel>) {
        let u: Vec<Vector2<f64>> = s.iter().map(|&i| self.centred[i]).collect();
        let p: Vec<Point3<f64>> = s.iter().map(|&i| self.points[i]).collect();
        let Ok(pf) = tsai_linear(&u, &p) else {
            return;
        };
        // Tsai's non-linear stage on the sample.
        let m = lo_refine(
            self.pixels,
            self.points,
            &PoseModel::new(pf.cam_from_world, pf.focal),
            s,
            1.0,
            self.centre,
            true,
            5,
        )
        .unwrap_or(PoseModel::new(pf.cam_from_world, pf.focal));
        if m.focal >= self.focal_range.0 && m.focal <= self.focal_range.1 {
            models.push(m);
        }
    }

    #[inline]
    fn residual_sq(&self, m: &PoseModel, i: usize) -> f64 {
        m.residual_sq(m.focal, m.focal, &self.centre, &self.pixels[i], &self.points[i])
    }

    fn refine(&self, m: &PoseModel, inliers: &[usize]) -> Option<PoseModel> {
        lo_refine(
            self.pixels,
            self.points,
            m,
            inliers,
            1.0,
            self.centre,
            true,
            self.lo_max_iterations,
        )
        .filter(|r| r.focal >= self.focal_range.0 && r.focal <= self.focal_range.1)
    }

    fn is_sample_valid(&self, s: &[usize]) -> bool {
        match self.feature_ids {
            Some(ids) => {
                for a in 0..s.len() {
                    for b in a + 1..s.len() {
                        if ids[s[a]] == ids[s[b]] {
                            return false;
                        }
                    }
                }
                true
            }
            None => distinct_pixels(self.pixels, s),
        }
    }
}

// ----------------------------------------------------------------------------
// Entry points

fn finish(
    report: crate::engine::ransac::RansacReport<PoseModel>,
    intrinsics: Intrinsics,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    options: &AbsolutePoseOptions,
    refine_focal: bool,
) -> Result<AbsolutePoseReport, AbsolutePoseError> {
    let mut k = intrinsics;
    if refine_focal {
        let aspect = k.fy / k.fx;
        k.fx = report.model.focal;
        k.fy = report.model.focal * aspect;
    }
    let mut camera = Camera::new(k, report.model.cam_from_world());
    let threshold_sq = options.ransac.max_error * options.ransac.max_error;
    let inliers_of = |camera: &Camera| -> Vec<usize> {
        let model = PoseModel::new(camera.cam_from_world, camera.intrinsics.fx);
        let c = Vector2::new(camera.intrinsics.cx, camera.intrinsics.cy);
        (0..points.len())
            .filter(|&i| {
                model.residual_sq(
                    camera.intrinsics.fx,
                    camera.intrinsics.fy,
                    &c,
                    &pixels[i],
                    &points[i],
                ) < threshold_sq
            })
            .collect()
    };
    let msac = |camera: &Camera| -> f64 {
        let model = PoseModel::new(camera.cam_from_world, camera.intrinsics.fx);
        let c = Vector2::new(camera.intrinsics.cx, camera.intrinsics.cy);
        (0..points.len())
            .map(|i| {
                model
                    .residual_sq(
                        camera.intrinsics.fx,
                        camera.intrinsics.fy,
                        &c,
                        &pixels[i],
                        &points[i],
                    )
                    .min(threshold_sq)
            })
            .sum()
    };
    let ransac_camera = camera;
    let mut inliers = report.inliers.clone();
    let mut refinement = None;
    if let Some(mut ropts) = options.final_refine {
        ropts.refine_focal = refine_focal;
        if !refine_focal {
            ropts.principal_point = PrincipalPointMode::Fixed;
        }
        // Refine, re-select the inliers of the refined camera, and refine
        // again while the set changes (at most three rounds).
        for _ in 0..3 {
            let Ok(r) = refine_absolute_pose(&camera, pixels, points, Some(&inliers), &ropts) else {
                break;
            };
            camera = r.camera;
            refinement = Some(r.summary);
            let next = inliers_of(&camera);
            if next == inliers || next.len() < 4 {
                break;
            }
            inliers = next;
        }
    }
    // The refinement minimises a robust cost on the inliers; should it end
    // worse than the RANSAC model on the MSAC score, keep that model.
    if refinement.is_some() && msac(&camera) > msac(&ransac_camera) {
        camera = ransac_camera;
        refinement = None;
    }
    let inliers = inliers_of(&camera);
    Ok(AbsolutePoseReport {
        camera,
        inliers,
        ransac_iterations: report.iterations,
        ransac_score: report.score,
        stopped_by_deadline: report.stopped_by_deadline,
        refinement,
    })
}

/// Robust pose of a camera with known intrinsics (no distortion).
pub fn estimate_absolute_pose<R: Rng + ?Sized>(
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    intrinsics: &Intrinsics,
    options: &AbsolutePoseOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<AbsolutePoseReport, AbsolutePoseError> {
    let est = P3pEstimator::new(pixels, points, intrinsics, options.lo_max_iterations)?;
    let report = ransac(&est, &options.ransac, rng, deadline)?;
    finish(report, *intrinsics, pixels, points, options, false)
}

fn focal_range(width: u32, height: u32, options: &AbsolutePoseOptions) -> (f64, f64) {
    let size = width.max(height) as f64;
    (options.min_focal_ratio * size, options.max_focal_ratio * size)
}

/// Robust pose and focal length of a `width × height` camera with the
/// principal point at the image centre (P4Pf); the final refinement frees the
/// principal point too if `options.final_refine` asks for a prior.
pub fn estimate_absolute_pose_unknown_focal<R: Rng + ?Sized>(
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    width: u32,
    height: u32,
    options: &AbsolutePoseOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<AbsolutePoseReport, AbsolutePoseError> {
    let centre = Vector2::new(width as f64 / 2.0, height as f64 / 2.0);
    let est = P4pfEstimator::new(
        pixels,
        points,
        centre,
        focal_range(width, height, options),
        options.ransac.max_error,
        options.lo_max_iterations,
    )?;
    let report = ransac(&est, &options.ransac, rng, deadline)?;
    let k = Intrinsics::centred(width, height, report.model.focal);
    finish(report, k, pixels, points, options, true)
}

/// The paper's calibration: RANSAC over Tsai calibrations of
/// `options.tsai_sample_size` correspondences (distinct `feature_ids` when
/// given), principal point at the centre, then the final refinement.
#[allow(clippy::too_many_arguments)]
pub fn estimate_absolute_pose_tsai<R: Rng + ?Sized>(
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    feature_ids: Option<&[usize]>,
    width: u32,
    height: u32,
    options: &AbsolutePoseOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<AbsolutePoseReport, AbsolutePoseError> {
    let centre = Vector2::new(width as f64 / 2.0, height as f64 / 2.0);
    let est = TsaiEstimator::new(
        pixels,
        points,
        centre,
        feature_ids,
        options.tsai_sample_size,
        focal_range(width, height, options),
        options.lo_max_iterations,
    )?;
    let report = ransac(&est, &options.ransac, rng, deadline)?;
    let k = Intrinsics::centred(width, height, report.model.focal);
    finish(report, k, pixels, points, options, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::deadline::{NoDeadline, PollBudget};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A camera looking at a 3D scene, `n` correspondences with `noise` px
    /// uniform noise, a share `outliers` replaced by random pixels.
    pub(crate) fn problem(
        seed: u64,
        n: usize,
        noise: f64,
        outliers: f64,
    ) -> (Camera, Vec<Point2<f64>>, Vec<Point3<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let k = Intrinsics::centred(1600, 1200, rng.random_range(900.0..2400.0));
        let cam = Camera::look_at(
            k,
            Point3::new(rng.random_range(-8.0..8.0), -25.0, rng.random_range(0.0..6.0)),
            Point3::new(0.0, 0.0, 2.0),
            Vector3::z(),
        );
        let mut px = Vec::new();
        let mut pts = Vec::new();
        while pts.len() < n {
            let u = Point2::new(rng.random_range(0.0..1600.0), rng.random_range(0.0..1200.0));
            let p = cam.unproject(&u, rng.random_range(20.0..35.0)).unwrap();
            let obs = if rng.random::<f64>() < outliers {
                Point2::new(rng.random_range(0.0..1600.0), rng.random_range(0.0..1200.0))
            } else {
                u + Vector2::new(rng.random_range(-noise..=noise), rng.random_range(-noise..=noise))
            };
            px.push(obs);
            pts.push(p);
        }
        (cam, px, pts)
    }

    fn errors(est: &Camera, truth: &Camera) -> (f64, f64, f64) {
        (
            est.cam_from_world
                .rotation_angle_to(&truth.cam_from_world)
                .to_degrees(),
            (est.position() - truth.position()).norm(),
            (est.intrinsics.fx - truth.intrinsics.fx).abs() / truth.intrinsics.fx,
        )
    }

    #[test]
    fn p3p_ransac_recovers_the_pose_at_80_percent_outliers() {
        let (cam, px, pts) = problem(1, 1000, 1.0, 0.8);
        let r = estimate_absolute_pose(
            &px,
            &pts,
            &cam.intrinsics,
            &AbsolutePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(2),
            &NoDeadline,
        )
        .unwrap();
        let (dr, dp, _) = errors(&r.camera, &cam);
        assert!(dr < 0.1 && dp < 0.1, "rotation {dr}° position {dp}");
        assert!(
            r.inliers.len() > 180 && r.inliers.len() < 260,
            "{} inliers",
            r.inliers.len()
        );
    }

    #[test]
    fn p4pf_ransac_recovers_pose_and_focal_at_80_percent_outliers() {
        let (cam, px, pts) = problem(3, 800, 1.0, 0.8);
        let r = estimate_absolute_pose_unknown_focal(
            &px,
            &pts,
            1600,
            1200,
            &AbsolutePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(4),
            &NoDeadline,
        )
        .unwrap();
        let (dr, dp, df) = errors(&r.camera, &cam);
        assert!(
            dr < 0.2 && dp < 0.5 && df < 0.01,
            "rotation {dr}° position {dp} focal {df}"
        );
    }

    #[test]
    fn block_residuals_match_single_residuals() {
        let (cam, px, mut pts) = problem(15, 70, 1.0, 0.3);
        // One point behind the camera.
        pts[5] = cam
            .cam_from_world
            .inverse()
            .transform_point(&Point3::new(0.5, 0.2, -3.0));
        let model = PoseModel::new(cam.cam_from_world, cam.intrinsics.fx);
        let p3 = P3pEstimator::new(&px, &pts, &cam.intrinsics, 4).unwrap();
        let p4 = P4pfEstimator::new(&px, &pts, Vector2::new(800.0, 600.0), (1.0, 1e5), 4.0, 4).unwrap();
        let mut out = vec![0.0; 40];
        for start in [0, 30] {
            p3.residuals_sq(&model, start, &mut out);
            for (k, r) in out.iter().enumerate() {
                assert_eq!(*r, p3.residual_sq(&model, start + k));
            }
            p4.residuals_sq(&model, start, &mut out);
            for (k, r) in out.iter().enumerate() {
                assert_eq!(*r, p4.residual_sq(&model, start + k));
            }
        }
        assert_eq!(p3.residual_sq(&model, 5), f64::INFINITY);
    }

    #[test]
    fn p4pf_sample_consistency_test_keeps_inlier_samples() {
        // 1 px noise against a 4 px threshold: all-inlier samples survive the
        // early consistency test (up to the solver's own misses), while
        // samples with an outlier are dropped.
        let (_, px, pts) = problem(13, 400, 1.0, 0.0);
        let (_, bad_px, _) = problem(13, 400, 1.0, 1.0);
        let est =
            P4pfEstimator::new(&px, &pts, Vector2::new(800.0, 600.0), (100.0, 20000.0), 4.0, 8).unwrap();
        let mixed: Vec<Point2<f64>> = px
            .iter()
            .zip(&bad_px)
            .enumerate()
            .map(|(i, (g, b))| if i % 4 == 0 { *b } else { *g })
            .collect();
        let est_bad =
            P4pfEstimator::new(&mixed, &pts, Vector2::new(800.0, 600.0), (100.0, 20000.0), 4.0, 8).unwrap();
        let est_all =
            P4pfEstimator::new(&px, &pts, Vector2::new(800.0, 600.0), (100.0, 20000.0), 1e9, 8).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        let (mut kept, mut kept_bad, mut solved) = (0, 0, 0);
        let mut models = Vec::new();
        for _ in 0..500 {
            let s: Vec<usize> = (0..4)
                .map(|_| rng.random_range(0..100usize) * 4 + rng.random_range(1..4usize))
                .collect();
            models.clear();
            est.estimate(&s, &mut models);
            kept += usize::from(!models.is_empty());
            models.clear();
            est_all.estimate(&s, &mut models);
            solved += usize::from(!models.is_empty());
            // The same sample with its first point replaced by an outlier.
            let mut sb = s.clone();
            sb[0] = rng.random_range(0..100usize) * 4;
            models.clear();
            est_bad.estimate(&sb, &mut models);
            kept_bad += usize::from(!models.is_empty());
        }
        // Inlier samples are lost only where the solver missed the sample's
        // least-squares camera (then even 64× the budget keeps few more).
        assert!(
            kept * 100 >= solved * 85,
            "{kept} of {solved} solved inlier samples kept"
        );
        assert!(
            kept_bad * 10 < 500,
            "{kept_bad} of 500 samples with an outlier kept"
        );
    }

    #[test]
    fn tsai_ransac_recovers_the_camera_at_50_percent_outliers() {
        let (cam, px, pts) = problem(5, 300, 1.0, 0.5);
        let opts = AbsolutePoseOptions {
            ransac: RansacOptions {
                max_iterations: 3000,
                ..AbsolutePoseOptions::default().ransac
            },
            ..AbsolutePoseOptions::default()
        };
        // The paper samples 20: at 50 % outliers an all-inlier sample is
        // one in a million, but LO from near-misses finds the camera.
        let r = estimate_absolute_pose_tsai(
            &px,
            &pts,
            None,
            1600,
            1200,
            &opts,
            &mut ChaCha8Rng::seed_from_u64(6),
            &NoDeadline,
        );
        let opts10 = AbsolutePoseOptions {
            tsai_sample_size: 10,
            ..opts
        };
        let r10 = estimate_absolute_pose_tsai(
            &px,
            &pts,
            None,
            1600,
            1200,
            &opts10,
            &mut ChaCha8Rng::seed_from_u64(6),
            &NoDeadline,
        )
        .unwrap();
        let (dr, dp, df) = errors(&r10.camera, &cam);
        assert!(
            dr < 0.2 && dp < 0.5 && df < 0.01,
            "rotation {dr}° position {dp} focal {df}"
        );
        // With samples of 20 the paper's path needs mostly-right data: at 50 %
        // outliers whatever it returns must at least be supported by inliers.
        if let Ok(r) = &r {
            assert!(r.inliers.len() >= 8, "{} inliers", r.inliers.len());
        }
        let (cam20, px20, pts20) = problem(16, 300, 1.0, 0.2);
        let r20 = estimate_absolute_pose_tsai(
            &px20,
            &pts20,
            None,
            1600,
            1200,
            &opts,
            &mut ChaCha8Rng::seed_from_u64(17),
            &NoDeadline,
        )
        .unwrap();
        let (dr, dp, df) = errors(&r20.camera, &cam20);
        assert!(
            dr < 0.2 && dp < 0.5 && df < 0.01,
            "20 % outliers: rotation {dr}° position {dp} focal {df}"
        );
    }

    #[test]
    fn tsai_ransac_with_clean_data_and_feature_ids() {
        let (cam, px, pts) = problem(7, 200, 1.0, 0.1);
        let ids: Vec<usize> = (0..px.len()).map(|i| i / 2).collect();
        let r = estimate_absolute_pose_tsai(
            &px,
            &pts,
            Some(&ids),
            1600,
            1200,
            &AbsolutePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(8),
            &NoDeadline,
        )
        .unwrap();
        let (dr, dp, df) = errors(&r.camera, &cam);
        assert!(
            dr < 0.2 && dp < 0.5 && df < 0.01,
            "rotation {dr}° position {dp} focal {df}"
        );
    }

    #[test]
    fn principal_point_prior_in_final_refinement() {
        let (cam, px, pts) = problem(9, 500, 1.0, 0.3);
        let opts = AbsolutePoseOptions {
            final_refine: Some(AbsolutePoseRefineOptions {
                principal_point: PrincipalPointMode::Prior { sigma_px: 20.0 },
                ..AbsolutePoseRefineOptions::default()
            }),
            ..AbsolutePoseOptions::default()
        };
        let r = estimate_absolute_pose_unknown_focal(
            &px,
            &pts,
            1600,
            1200,
            &opts,
            &mut ChaCha8Rng::seed_from_u64(10),
            &NoDeadline,
        )
        .unwrap();
        let c = Vector2::new(r.camera.intrinsics.cx, r.camera.intrinsics.cy);
        assert!(
            (c - Vector2::new(800.0, 600.0)).norm() < 30.0,
            "principal point {c}"
        );
        let (dr, _, df) = errors(&r.camera, &cam);
        assert!(dr < 0.5 && df < 0.03, "rotation {dr}° focal {df}");
    }

    #[test]
    fn errors_and_deadline() {
        let (cam, px, pts) = problem(11, 100, 1.0, 0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut k = cam.intrinsics;
        k.distortion.k1 = 0.1;
        assert_eq!(
            estimate_absolute_pose(
                &px,
                &pts,
                &k,
                &AbsolutePoseOptions::default(),
                &mut rng,
                &NoDeadline
            )
            .unwrap_err(),
            AbsolutePoseError::Pose(PoseError::DistortionNotSupported)
        );
        assert!(matches!(
            estimate_absolute_pose(
                &px[..2],
                &pts[..2],
                &cam.intrinsics,
                &AbsolutePoseOptions::default(),
                &mut rng,
                &NoDeadline
            ),
            Err(AbsolutePoseError::Ransac(RansacError::TooFewData { .. }))
        ));
        let (_, px, pts) = problem(12, 300, 1.0, 0.95);
        let opts = AbsolutePoseOptions {
            ransac: RansacOptions {
                min_iterations: 1000,
                ..AbsolutePoseOptions::default().ransac
            },
            ..AbsolutePoseOptions::default()
        };
        let r = estimate_absolute_pose(&px, &pts, &cam.intrinsics, &opts, &mut rng, &PollBudget::new(5));
        if let Ok(r) = r {
            assert!(r.stopped_by_deadline && r.ransac_iterations == 5);
        }
    }
}
