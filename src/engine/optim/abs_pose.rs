//! Refinement of an absolute pose, optionally with the focal length and the
//! principal point, by Levenberg–Marquardt on reprojection errors in pixels
//! with a robust loss.
//!
//! Parameters: a rotation update `ω` applied on the left
//! (`R ← exp(ω)·R`, in the camera frame), the translation, then optionally
//! the focal length `fx` (the aspect `fy/fx` is kept) and the principal point.
//! The principal point is either fixed or free with a Gaussian prior at the
//! image centre: the pipeline's "principal point where the geometry
//! constrains it, held near the centre otherwise". Radial lens distortion
//! (COLMAP's RADIAL: `k1`, `k2` on normalised coordinates) is either held
//! as the camera has it or free with a Gaussian prior at zero (the same
//! "where the data pin it" rule); tangential terms are refused.

use nalgebra::{DMatrix, DVector, Point2, Point3, UnitQuaternion, Vector2, Vector3, Vector4};

use super::lm::{LeastSquaresProblem, LmOptions, LmSummary, levenberg_marquardt};
use super::loss::RobustLoss;
use crate::engine::cmp::not_above;
use crate::engine::geometry::{Camera, Rigid3};
use crate::engine::options::{self as opt, Checked};
use crate::engine::solvers::PoseError;

/// How the principal point is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrincipalPointMode {
    /// Held where the initial camera has it.
    Fixed,
    /// Free, with a prior residual `(c − centre) / sigma_px` per axis pulling
    /// it towards the image centre: where the points constrain it weakly it
    /// stays near the centre.
    Prior {
        /// The prior's standard deviation per axis, pixels.
        sigma_px: f64,
    },
}

/// How the radial distortion is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RadialMode {
    /// Held where the initial camera has it (zero for a pinhole).
    Fixed,
    /// `k1` free with a prior residual `k1 / sigma_k1` pulling it to zero;
    /// `k2` likewise when `sigma_k2` is `Some`, held otherwise; and, when
    /// `sigma_tangential` is `Some` (with `sigma_k2`), the tangential `p1`,
    /// `p2` of COLMAP's OPENCV model, each with that prior.
    Prior {
        /// The prior's standard deviation of `k1`.
        sigma_k1: f64,
        /// … of `k2` (`None`: `k2` held).
        sigma_k2: Option<f64>,
        /// … of `p1` and `p2` (`None`: held).
        sigma_tangential: Option<f64>,
    },
}

/// Options of [`refine_absolute_pose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbsolutePoseRefineOptions {
    /// On the reprojection errors, pixels.
    pub loss: RobustLoss,
    /// Free the focal length (`fx`, the aspect `fy/fx` kept).
    pub refine_focal: bool,
    /// Held, or free with a prior at the image centre.
    pub principal_point: PrincipalPointMode,
    /// The lens: held, or free with zero-mean priors.
    pub radial: RadialMode,
    /// The Levenberg–Marquardt settings.
    pub lm: LmOptions,
}

impl Default for AbsolutePoseRefineOptions {
    fn default() -> Self {
        Self {
            loss: RobustLoss::Cauchy { scale: 2.0 },
            refine_focal: false,
            principal_point: PrincipalPointMode::Fixed,
            radial: RadialMode::Fixed,
            lm: LmOptions {
                max_iterations: 30,
                cost_tolerance: 1e-9,
                ..LmOptions::default()
            },
        }
    }
}

impl PrincipalPointMode {
    /// Refuses a prior deviation that is not a positive number (the prior
    /// residual divides by it).
    pub fn check(&self) -> Checked {
        match *self {
            PrincipalPointMode::Fixed => Ok(()),
            PrincipalPointMode::Prior { sigma_px } => opt::positive("sigma_px", sigma_px),
        }
    }
}

impl RadialMode {
    /// Refuses prior deviations that are not positive numbers (the prior
    /// residuals divide by them).
    pub fn check(&self) -> Checked {
        match *self {
            RadialMode::Fixed => Ok(()),
            RadialMode::Prior {
                sigma_k1,
                sigma_k2,
                sigma_tangential,
            } => {
                opt::positive("sigma_k1", sigma_k1)?;
                if let Some(s) = sigma_k2 {
                    opt::positive("sigma_k2", s)?;
                }
                if let Some(s) = sigma_tangential {
                    opt::positive("sigma_tangential", s)?;
                }
                Ok(())
            }
        }
    }
}

impl AbsolutePoseRefineOptions {
    /// Checks the loss, the principal point's and the lens's priors and the
    /// optimiser.
    pub fn check(&self) -> Checked {
        opt::nested("loss", self.loss.check())?;
        opt::nested("principal_point", self.principal_point.check())?;
        opt::nested("radial", self.radial.check())?;
        opt::nested("lm", self.lm.check())
    }
}

/// The refined camera and what the optimiser did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbsolutePoseRefinement {
    /// The refined camera (`cam_from_world` and intrinsics).
    pub camera: Camera,
    /// What the optimiser did.
    pub summary: LmSummary,
}

/// Squared residual standing in for a point behind the camera (pixels²).
const BEHIND_SQ: f64 = 1e8;

#[derive(Clone, Copy, Debug)]
pub(crate) struct Params {
    pub rotation: UnitQuaternion<f64>,
    pub translation: Vector3<f64>,
    pub fx: f64,
    pub c: Vector2<f64>,
    /// Distortion `(k1, k2, p1, p2)`.
    pub k: Vector4<f64>,
}

impl Params {
    pub(crate) fn of(camera: &Camera) -> Self {
        let k = &camera.intrinsics;
        Self {
            rotation: camera.cam_from_world.rotation,
            translation: camera.cam_from_world.translation,
            fx: k.fx,
            c: Vector2::new(k.cx, k.cy),
            k: Vector4::new(k.distortion.k1, k.distortion.k2, k.distortion.p1, k.distortion.p2),
        }
    }
}

/// At most: rotation 3, translation 3, focal 1, principal point 2,
/// distortion 4.
const MAX_PARAMS: usize = 13;

pub(crate) struct AbsPoseProblem<'a> {
    pub pixels: &'a [Point2<f64>],
    pub points: &'a [Point3<f64>],
    pub subset: Option<&'a [usize]>,
    pub loss: RobustLoss,
    pub aspect: f64,
    pub refine_focal: bool,
    /// Prior centre and 1/sigma when the principal point is free.
    pub pp_prior: Option<(Vector2<f64>, f64)>,
    /// 1/sigma of the zero priors of the free radial coefficients: `k1`
    /// alone (`k2` held) or both; empty when the distortion is held.
    pub radial_prior: RadialPrior,
}

/// The free radial coefficients and their priors' 1/sigma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum RadialPrior {
    Held,
    K1(f64),
    K1K2(f64, f64),
    /// `k1`, `k2`, then `p1` and `p2` with the third 1/sigma.
    K1K2P(f64, f64, f64),
}

impl RadialPrior {
    fn count(self) -> usize {
        match self {
            RadialPrior::Held => 0,
            RadialPrior::K1(_) => 1,
            RadialPrior::K1K2(..) => 2,
            RadialPrior::K1K2P(..) => 4,
        }
    }

    fn inv_sigmas(self) -> [f64; 4] {
        match self {
            RadialPrior::Held => [0.0; 4],
            RadialPrior::K1(a) => [a, 0.0, 0.0, 0.0],
            RadialPrior::K1K2(a, b) => [a, b, 0.0, 0.0],
            RadialPrior::K1K2P(a, b, t) => [a, b, t, t],
        }
    }

    pub(crate) fn of(mode: RadialMode) -> Self {
        let inv = |s: f64| 1.0 / s.max(1e-12);
        match mode {
            RadialMode::Fixed => RadialPrior::Held,
            RadialMode::Prior {
                sigma_k1,
                sigma_k2: None,
                ..
            } => RadialPrior::K1(inv(sigma_k1)),
            RadialMode::Prior {
                sigma_k1,
                sigma_k2: Some(s2),
                sigma_tangential: None,
            } => RadialPrior::K1K2(inv(sigma_k1), inv(s2)),
            RadialMode::Prior {
                sigma_k1,
                sigma_k2: Some(s2),
                sigma_tangential: Some(t),
            } => RadialPrior::K1K2P(inv(sigma_k1), inv(s2), inv(t)),
        }
    }
}

impl AbsPoseProblem<'_> {
    fn for_each_index(&self, mut f: impl FnMut(usize)) {
        match self.subset {
            Some(s) => s.iter().for_each(|&i| f(i)),
            None => (0..self.points.len()).for_each(f),
        }
    }

    fn prior_cost(&self, p: &Params) -> f64 {
        let pp = match self.pp_prior {
            Some((centre, inv_sigma)) => ((p.c - centre) * inv_sigma).norm_squared(),
            None => 0.0,
        };
        let inv = self.radial_prior.inv_sigmas();
        let radial: f64 = (0..self.radial_prior.count())
            .map(|i| (p.k[i] * inv[i]).powi(2))
            .sum();
        pp + radial
    }

    fn pp_index(&self) -> usize {
        6 + usize::from(self.refine_focal)
    }

    fn radial_index(&self) -> usize {
        self.pp_index() + if self.pp_prior.is_some() { 2 } else { 0 }
    }
}

/// Normalised coordinates after the distortion `(k1, k2, p1, p2)`
/// (COLMAP's OPENCV model; `Distortion::apply`), and `r²`.
#[inline]
fn distort(k: &Vector4<f64>, xn: f64, yn: f64) -> (f64, f64, f64) {
    let r2 = xn * xn + yn * yn;
    let d = 1.0 + k.x * r2 + k.y * r2 * r2;
    let (p1, p2) = (k.z, k.w);
    (
        xn * d + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn),
        yn * d + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn,
        r2,
    )
}

impl LeastSquaresProblem for AbsPoseProblem<'_> {
    type Params = Params;

    fn num_params(&self) -> usize {
        self.radial_index() + self.radial_prior.count()
    }

    fn cost(&self, p: &Params) -> f64 {
        let r = p.rotation.to_rotation_matrix().into_inner();
        let fy = p.fx * self.aspect;
        let mut cost = 0.0;
        self.for_each_index(|i| {
            let xc = r * self.points[i].coords + p.translation;
            let s = if xc.z > 1e-12 {
                let (xd, yd, _) = distort(&p.k, xc.x / xc.z, xc.y / xc.z);
                let u = p.fx * xd + p.c.x - self.pixels[i].x;
                let v = fy * yd + p.c.y - self.pixels[i].y;
                u * u + v * v
            } else {
                BEHIND_SQ
            };
            cost += self.loss.cost(s);
        });
        cost + self.prior_cost(p)
    }

    fn normal_equations(&self, p: &Params, jtj: &mut DMatrix<f64>, jtr: &mut DVector<f64>) -> f64 {
        let n = self.num_params();
        let r = p.rotation.to_rotation_matrix().into_inner();
        let fx = p.fx;
        let fy = p.fx * self.aspect;
        let pp_index = self.pp_index();
        let radial_index = self.radial_index();
        let radial_free = self.radial_prior.count();
        let mut a = [[0.0f64; MAX_PARAMS]; MAX_PARAMS];
        let mut g = [0.0f64; MAX_PARAMS];
        let mut cost = 0.0;
        self.for_each_index(|i| {
            let rx = r * self.points[i].coords;
            let xc = rx + p.translation;
            if not_above(xc.z, 1e-12) {
                cost += self.loss.cost(BEHIND_SQ);
                return;
            }
            let iz = 1.0 / xc.z;
            let (xn, yn) = (xc.x * iz, xc.y * iz);
            let (xd, yd, r2) = distort(&p.k, xn, yn);
            let ru = fx * xd + p.c.x - self.pixels[i].x;
            let rv = fy * yd + p.c.y - self.pixels[i].y;
            let (rho, w) = self.loss.evaluate(ru * ru + rv * rv);
            cost += rho;
            // d(xd, yd)/d(xn, yn): the radial factor and its derivative,
            // and the tangential terms' (the matrix is symmetric).
            let radial = 1.0 + p.k.x * r2 + p.k.y * r2 * r2;
            let d_radial = 2.0 * (p.k.x + 2.0 * p.k.y * r2); // d radial / d r, over r
            let (p1, p2) = (p.k.z, p.k.w);
            let dxx = radial + d_radial * xn * xn + 2.0 * p1 * yn + 6.0 * p2 * xn;
            let dxy = d_radial * xn * yn + 2.0 * p1 * xn + 2.0 * p2 * yn;
            let dyy = radial + d_radial * yn * yn + 6.0 * p1 * yn + 2.0 * p2 * xn;
            // d(xn, yn)/d xc, then d(u, v)/d xc.
            let dn_x = Vector3::new(iz, 0.0, -xn * iz);
            let dn_y = Vector3::new(0.0, iz, -yn * iz);
            let du = (dn_x * dxx + dn_y * dxy) * fx;
            let dv = (dn_x * dxy + dn_y * dyy) * fy;
            // d xc / d ω = −[R x]×  ⇒  du/dω = (R x) × du … written out:
            let du_w = rx.cross(&du);
            let dv_w = rx.cross(&dv);
            let mut ju = [0.0; MAX_PARAMS];
            let mut jv = [0.0; MAX_PARAMS];
            ju[..3].copy_from_slice(du_w.as_slice());
            jv[..3].copy_from_slice(dv_w.as_slice());
            ju[3..6].copy_from_slice(du.as_slice());
            jv[3..6].copy_from_slice(dv.as_slice());
            if self.refine_focal {
                ju[6] = xd;
                jv[6] = self.aspect * yd;
            }
            if self.pp_prior.is_some() {
                ju[pp_index] = 1.0;
                jv[pp_index + 1] = 1.0;
            }
            if radial_free > 0 {
                ju[radial_index] = fx * xn * r2;
                jv[radial_index] = fy * yn * r2;
            }
            if radial_free > 1 {
                ju[radial_index + 1] = fx * xn * r2 * r2;
                jv[radial_index + 1] = fy * yn * r2 * r2;
            }
            if radial_free > 2 {
                ju[radial_index + 2] = fx * 2.0 * xn * yn;
                jv[radial_index + 2] = fy * (r2 + 2.0 * yn * yn);
                ju[radial_index + 3] = fx * (r2 + 2.0 * xn * xn);
                jv[radial_index + 3] = fy * 2.0 * xn * yn;
            }
            for k in 0..n {
                let (wu, wv) = (w * ju[k], w * jv[k]);
                g[k] += wu * ru + wv * rv;
                for l in k..n {
                    a[k][l] += wu * ju[l] + wv * jv[l];
                }
            }
        });
        if let Some((centre, inv_sigma)) = self.pp_prior {
            let d = (p.c - centre) * inv_sigma;
            for axis in 0..2 {
                let k = pp_index + axis;
                a[k][k] += inv_sigma * inv_sigma;
                g[k] += inv_sigma * d[axis];
            }
            cost += d.norm_squared();
        }
        let inv = self.radial_prior.inv_sigmas();
        for (j, &s) in inv.iter().enumerate().take(radial_free) {
            let k = radial_index + j;
            a[k][k] += s * s;
            g[k] += s * s * p.k[j];
            cost += (p.k[j] * s).powi(2);
        }
        for k in 0..n {
            jtr[k] = g[k];
            for l in k..n {
                jtj[(k, l)] = a[k][l];
                jtj[(l, k)] = a[k][l];
            }
        }
        cost
    }

    fn apply_step(&self, p: &Params, step: &DVector<f64>) -> Params {
        let dw = Vector3::new(step[0], step[1], step[2]);
        let mut q = Params {
            rotation: UnitQuaternion::from_quaternion(
                *(UnitQuaternion::from_scaled_axis(dw) * p.rotation).quaternion(),
            ),
            translation: p.translation + Vector3::new(step[3], step[4], step[5]),
            ..*p
        };
        let mut k = 6;
        if self.refine_focal {
            // Keep the focal length positive.
            q.fx = (p.fx + step[6]).max(p.fx * 0.1);
            k = 7;
        }
        if self.pp_prior.is_some() {
            q.c = p.c + Vector2::new(step[k], step[k + 1]);
            k += 2;
        }
        for j in 0..self.radial_prior.count() {
            q.k[j] = p.k[j] + step[k + j];
        }
        q
    }
}

/// Refine `camera` on the correspondences `pixels[i] ↔ points[i]` (all, or
/// those in `subset`). Distortion the options hold (all of it with
/// `RadialMode::Fixed`) stays as the camera has it.
pub fn refine_absolute_pose(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
    options: &AbsolutePoseRefineOptions,
) -> Result<AbsolutePoseRefinement, PoseError> {
    if pixels.len() != points.len() {
        return Err(PoseError::LengthMismatch {
            pixels: pixels.len(),
            points: points.len(),
        });
    }
    let k = &camera.intrinsics;
    let used = subset.map_or(points.len(), <[usize]>::len);
    let radial_prior = RadialPrior::of(options.radial);
    let need = 3 + usize::from(options.refine_focal) + radial_prior.count();
    if used < need {
        return Err(PoseError::TooFewPoints { have: used, need });
    }
    if not_above(k.fx, 0.0) || not_above(k.fy, 0.0) {
        return Err(PoseError::BadFocal { focal: k.fx });
    }
    let pp_prior = match options.principal_point {
        PrincipalPointMode::Fixed => None,
        PrincipalPointMode::Prior { sigma_px } => Some((
            Vector2::new(k.width as f64 / 2.0, k.height as f64 / 2.0),
            1.0 / sigma_px.max(1e-9),
        )),
    };
    let problem = AbsPoseProblem {
        pixels,
        points,
        subset,
        loss: options.loss,
        aspect: k.fy / k.fx,
        refine_focal: options.refine_focal,
        pp_prior,
        radial_prior,
    };
    let initial = Params::of(camera);
    let (p, summary) = levenberg_marquardt(&problem, initial, &options.lm);
    if !p.fx.is_finite() || !p.translation.iter().all(|v| v.is_finite()) || !p.k.iter().all(|v| v.is_finite())
    {
        return Err(PoseError::NonFinite);
    }
    let mut intrinsics = *k;
    intrinsics.fx = p.fx;
    intrinsics.fy = p.fx * problem.aspect;
    intrinsics.cx = p.c.x;
    intrinsics.cy = p.c.y;
    intrinsics.distortion.k1 = p.k.x;
    intrinsics.distortion.k2 = p.k.y;
    intrinsics.distortion.p1 = p.k.z;
    intrinsics.distortion.p2 = p.k.w;
    Ok(AbsolutePoseRefinement {
        camera: Camera::new(intrinsics, Rigid3::new(p.rotation, p.translation)),
        summary,
    })
}

/// Standard deviations (pixels, per axis) of the principal point of a
/// camera fitted to `pixels[i] ↔ points[i]` (all, or `subset`) with pose,
/// focal length and principal point all free and no prior: the square roots
/// of the principal point block of `σ²·(JᵀJ)⁻¹` at `camera`, with the pixel
/// noise `σ` estimated from the residuals (plain least squares, so pass
/// inliers). It says how well the geometry alone pins the principal point:
/// a flat or narrow scene leaves it free to trade against the rotation,
/// and the deviation is large. `None` when the system is singular (no
/// constraint at all) or there are too few points.
pub fn principal_point_std(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
) -> Option<Vector2<f64>> {
    // Pose, focal and principal point free (9 unknowns): at least 6 points.
    let std = parameter_std(camera, pixels, points, subset, true, 6)?;
    let n = std.len();
    let s = Vector2::new(std[n - 2], std[n - 1]);
    s.iter().all(|v| v.is_finite()).then_some(s)
}

/// The standard deviations of every parameter of the plain least-squares
/// fit of `camera` (pose and focal, and the principal point when
/// `principal_point_free`) to `pixels[i] ↔ points[i]` (all, or `subset`):
/// the square roots of the diagonal of `σ²·(JᵀJ)⁻¹` at `camera`, `σ²` the
/// residual cost over the degrees of freedom. `None` with mismatched
/// inputs, fewer than `min_points` points, a non-positive focal, or a
/// singular `JᵀJ`.
fn parameter_std(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
    principal_point_free: bool,
    min_points: usize,
) -> Option<Vec<f64>> {
    let cov = parameter_covariance(
        camera,
        pixels,
        points,
        subset,
        true,
        principal_point_free,
        min_points,
    )?;
    Some((0..cov.nrows()).map(|i| cov[(i, i)].sqrt()).collect())
}

/// The covariance `σ²·(JᵀJ)⁻¹` of the plain least-squares fit of `camera`
/// to `pixels[i] ↔ points[i]` (all, or `subset`), over the rotation (a
/// left increment, radians), the translation, then the focal length when
/// `focal_free` and the principal point when `principal_point_free`; the
/// distortion held. `σ²` is the residual cost over the degrees of freedom.
/// `None` as [`parameter_std`].
fn parameter_covariance(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
    focal_free: bool,
    principal_point_free: bool,
    min_points: usize,
) -> Option<DMatrix<f64>> {
    let k = &camera.intrinsics;
    let used = subset.map_or(points.len(), <[usize]>::len);
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if pixels.len() != points.len() || used < min_points || !positive(k.fx) || !positive(k.fy) {
        return None;
    }
    let problem = AbsPoseProblem {
        pixels,
        points,
        subset,
        loss: RobustLoss::Trivial,
        aspect: k.fy / k.fx,
        refine_focal: focal_free,
        // A zero-weight prior frees the principal point without pulling it.
        pp_prior: principal_point_free.then(|| (Vector2::new(k.cx, k.cy), 0.0)),
        // The distortion is held as the camera has it.
        radial_prior: RadialPrior::Held,
    };
    let params = Params::of(camera);
    let n = problem.num_params();
    let mut jtj = DMatrix::zeros(n, n);
    let mut jtr = DVector::zeros(n);
    let cost = problem.normal_equations(&params, &mut jtj, &mut jtr);
    let dof = (2 * used).saturating_sub(n).max(1) as f64;
    let sigma_sq = cost / dof;
    // Equilibrate before inverting: the blocks are in radians, world units
    // and pixels, many orders of magnitude apart.
    let d: Vec<f64> = (0..n).map(|i| jtj[(i, i)].max(1e-300).sqrt().recip()).collect();
    let scaled = DMatrix::from_fn(n, n, |i, j| jtj[(i, j)] * d[i] * d[j]);
    let inv = scaled.cholesky()?.inverse();
    Some(DMatrix::from_fn(n, n, |i, j| {
        sigma_sq * inv[(i, j)] * d[i] * d[j]
    }))
}

/// How well the correspondences pin a camera, from
/// [`pose_uncertainty`]: one standard deviation each, before any scaling
/// to observed errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseUncertainty {
    /// `√trace` of the camera centre's covariance, world units: the RMS
    /// distance of the centre from its estimate.
    pub position: f64,
    /// `√trace` of the rotation increment's covariance, degrees.
    pub rotation_deg: f64,
    /// The focal length's standard deviation as a share of it (`None`:
    /// the focal length was held).
    pub focal_rel: Option<f64>,
}

/// The camera centre's, rotation's and focal length's uncertainty of the
/// least-squares fit of `camera` to `pixels[i] ↔ points[i]` (all, or
/// `subset`), the focal length free when `focal_free` and the principal
/// point when `principal_point_free` (the distortion held; a freed
/// principal point trades with the rotation): the covariance `σ²·(JᵀJ)⁻¹` propagated to the
/// centre `C = −Rᵀt` (`∂C/∂ω = −Rᵀ[t]×` for the left increment, `∂C/∂t =
/// −Rᵀ`). It sees the noise of the pixels only: errors shared by many
/// correspondences (the support cameras', the mesh's, a lens) come on top,
/// which is why callers scale it by a measured factor.
pub fn pose_uncertainty(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
    focal_free: bool,
    principal_point_free: bool,
) -> Option<PoseUncertainty> {
    let cov = parameter_covariance(
        camera,
        pixels,
        points,
        subset,
        focal_free,
        principal_point_free,
        6,
    )?;
    let r = camera.cam_from_world.rotation.to_rotation_matrix().into_inner();
    let t = camera.cam_from_world.translation;
    let rt = r.transpose();
    // J = [∂C/∂ω | ∂C/∂t], 3 × 6.
    let d_omega = -rt * t.cross_matrix();
    let mut j = DMatrix::zeros(3, 6);
    for a in 0..3 {
        for b in 0..3 {
            j[(a, b)] = d_omega[(a, b)];
            j[(a, b + 3)] = -rt[(a, b)];
        }
    }
    let pose_cov = cov.view((0, 0), (6, 6)).into_owned();
    let centre_cov = &j * pose_cov * j.transpose();
    let position = centre_cov.trace().max(0.0).sqrt();
    let rotation_deg = (cov[(0, 0)] + cov[(1, 1)] + cov[(2, 2)])
        .max(0.0)
        .sqrt()
        .to_degrees();
    let focal_rel = focal_free.then(|| cov[(6, 6)].max(0.0).sqrt() / camera.intrinsics.fx);
    (position.is_finite() && rotation_deg.is_finite()).then_some(PoseUncertainty {
        position,
        rotation_deg,
        focal_rel,
    })
}

/// Standard deviation (pixels) of the focal length of a camera fitted to
/// `pixels[i] ↔ points[i]` (all, or `subset`) with pose and focal free, the
/// principal point fixed: as [`principal_point_std`], the square root of the
/// focal entry of `σ²·(JᵀJ)⁻¹` with `σ` from the residuals. Large when the
/// scene's depth range cannot separate the focal length from the distance.
pub fn focal_std(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    subset: Option<&[usize]>,
) -> Option<f64> {
    // The focal is parameter 6 (after rotation and translation).
    let std = parameter_std(camera, pixels, points, subset, false, 5)?[6];
    std.is_finite().then_some(std)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn scene(rng: &mut ChaCha8Rng, n: usize, noise: f64) -> (Camera, Vec<Point2<f64>>, Vec<Point3<f64>>) {
        let k = Intrinsics::centred(1600, 1200, 1400.0);
        let cam = Camera::look_at(
            k,
            Point3::new(rng.random_range(-5.0..5.0), -20.0, rng.random_range(1.0..4.0)),
            Point3::new(0.0, 0.0, 2.0),
            Vector3::z(),
        );
        let mut px = Vec::new();
        let mut pts = Vec::new();
        while pts.len() < n {
            let u = Point2::new(rng.random_range(0.0..1600.0), rng.random_range(0.0..1200.0));
            let p = cam.unproject(&u, rng.random_range(15.0..30.0)).unwrap();
            px.push(u + Vector2::new(rng.random_range(-noise..=noise), rng.random_range(-noise..=noise)));
            pts.push(p);
        }
        (cam, px, pts)
    }

    fn perturbed(cam: &Camera, df: f64) -> Camera {
        let mut c = *cam;
        c.cam_from_world.rotation =
            UnitQuaternion::from_scaled_axis(Vector3::new(0.01, -0.02, 0.01)) * c.cam_from_world.rotation;
        c.cam_from_world.translation += Vector3::new(0.3, -0.2, 0.5);
        c.intrinsics.fx *= df;
        c.intrinsics.fy *= df;
        c
    }

    #[test]
    fn recovers_pose_and_focal_exactly_without_noise() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (cam, px, pts) = scene(&mut rng, 100, 0.0);
        let opts = AbsolutePoseRefineOptions {
            refine_focal: true,
            loss: RobustLoss::Trivial,
            ..Default::default()
        };
        let r = refine_absolute_pose(&perturbed(&cam, 1.1), &px, &pts, None, &opts).unwrap();
        assert!(r.camera.cam_from_world.rotation_angle_to(&cam.cam_from_world) < 1e-8);
        assert!(
            (r.camera.intrinsics.fx - 1400.0).abs() < 1e-5,
            "{}",
            r.camera.intrinsics.fx
        );
        assert!(r.summary.final_cost < 1e-12);
    }

    #[test]
    fn robust_loss_resists_outliers() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let (cam, mut px, pts) = scene(&mut rng, 200, 1.0);
        for u in px.iter_mut().take(30) {
            *u += Vector2::new(rng.random_range(-80.0..80.0), rng.random_range(-80.0..80.0));
        }
        let run = |loss| {
            let opts = AbsolutePoseRefineOptions {
                refine_focal: true,
                loss,
                ..Default::default()
            };
            let r = refine_absolute_pose(&perturbed(&cam, 0.95), &px, &pts, None, &opts).unwrap();
            (r.camera.position() - cam.position()).norm()
        };
        let plain = run(RobustLoss::Trivial);
        let huber = run(RobustLoss::Huber { scale: 2.0 });
        let cauchy = run(RobustLoss::Cauchy { scale: 2.0 });
        assert!(
            cauchy < 0.5 * plain && huber < plain,
            "plain {plain} huber {huber} cauchy {cauchy}"
        );
        assert!(cauchy < 0.3, "cauchy position error {cauchy}");
    }

    #[test]
    fn principal_point_prior_holds_it_near_the_centre() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut cam, px, pts) = scene(&mut rng, 300, 0.5);
        // The truth is off-centre by 20 px; with a strong prior the estimate
        // stays close to the centre, with a weak one it moves to the truth.
        cam.intrinsics.cx += 20.0;
        let px: Vec<Point2<f64>> = px.iter().map(|u| u + Vector2::new(20.0, 0.0)).collect();
        let run = |sigma_px| {
            let opts = AbsolutePoseRefineOptions {
                refine_focal: true,
                principal_point: PrincipalPointMode::Prior { sigma_px },
                loss: RobustLoss::Trivial,
                ..Default::default()
            };
            let mut start = cam;
            start.intrinsics.cx = 800.0;
            refine_absolute_pose(&start, &px, &pts, None, &opts)
                .unwrap()
                .camera
                .intrinsics
                .cx
        };
        let weak = run(1e3);
        let strong = run(1e-3);
        assert!((weak - 820.0).abs() < 3.0, "weak prior cx {weak}");
        assert!((strong - 800.0).abs() < 0.1, "strong prior cx {strong}");
    }

    #[test]
    fn tangential_distortion_is_recovered_with_the_principal_point() {
        // A compact camera's lens (sceaux's Kodak, fitted between its
        // photos and their undistorted twins): k1 −0.26, k2 0.35, p1 0.0018,
        // p2 −0.0009, principal point 40 px off centre.
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let (cam, _, pts) = scene(&mut rng, 400, 0.0);
        let mut truth = cam;
        truth.intrinsics.cx += 40.0;
        truth.intrinsics.cy -= 25.0;
        truth.intrinsics.distortion = crate::engine::geometry::Distortion {
            k1: -0.26,
            k2: 0.35,
            p1: 0.0018,
            p2: -0.0009,
        };
        let px: Vec<Point2<f64>> = pts
            .iter()
            .map(|p| {
                truth.project(p).unwrap()
                    + Vector2::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3))
            })
            .collect();
        let run = |sigma_tangential| {
            let opts = AbsolutePoseRefineOptions {
                refine_focal: true,
                principal_point: PrincipalPointMode::Prior { sigma_px: 100.0 },
                radial: RadialMode::Prior {
                    sigma_k1: 0.5,
                    sigma_k2: Some(0.5),
                    sigma_tangential,
                },
                loss: RobustLoss::Trivial,
                ..Default::default()
            };
            refine_absolute_pose(&perturbed(&cam, 1.03), &px, &pts, None, &opts)
                .unwrap()
                .camera
        };
        let opencv = run(Some(0.01));
        let d = opencv.intrinsics.distortion;
        assert!(
            (d.p1 - 0.0018).abs() < 2e-4 && (d.p2 + 0.0009).abs() < 2e-4,
            "{d:?}"
        );
        let pp_error =
            |c: &Camera| (c.intrinsics.cx - truth.intrinsics.cx).hypot(c.intrinsics.cy - truth.intrinsics.cy);
        assert!(
            pp_error(&opencv) < 2.0,
            "principal point off by {} px",
            pp_error(&opencv)
        );
        assert!((opencv.position() - truth.position()).norm() < 0.02);
        // The radial model alone leaves the tangential part to the
        // principal point and the pose.
        let radial = run(None);
        assert!(radial.intrinsics.distortion.p1 == 0.0 && radial.intrinsics.distortion.p2 == 0.0);
        assert!(
            pp_error(&radial) > 2.0 * pp_error(&opencv),
            "{} vs {}",
            pp_error(&radial),
            pp_error(&opencv)
        );
    }

    #[test]
    fn radial_distortion_is_recovered_where_the_points_pin_it_and_held_at_zero_otherwise() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (cam, _, pts) = scene(&mut rng, 300, 0.0);
        let mut truth = cam;
        truth.intrinsics.distortion.k1 = -0.12;
        truth.intrinsics.distortion.k2 = 0.03;
        let px: Vec<Point2<f64>> = pts
            .iter()
            .map(|p| {
                truth.project(p).unwrap()
                    + Vector2::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3))
            })
            .collect();
        let run = |radial, subset: Option<&[usize]>| {
            let opts = AbsolutePoseRefineOptions {
                refine_focal: true,
                radial,
                loss: RobustLoss::Trivial,
                ..Default::default()
            };
            refine_absolute_pose(&perturbed(&cam, 1.05), &px, &pts, subset, &opts)
                .unwrap()
                .camera
        };
        let free = run(
            RadialMode::Prior {
                sigma_k1: 0.3,
                sigma_k2: Some(0.3),
                sigma_tangential: None,
            },
            None,
        );
        let d = free.intrinsics.distortion;
        assert!((d.k1 + 0.12).abs() < 0.005 && (d.k2 - 0.03).abs() < 0.01, "{d:?}");
        assert!(
            (free.intrinsics.fx - 1400.0).abs() < 1.0,
            "{}",
            free.intrinsics.fx
        );
        assert!((free.position() - truth.position()).norm() < 0.02);
        // A pinhole fit of the same pixels is biased (the point of the model).
        let pinhole = run(RadialMode::Fixed, None);
        assert!(
            (pinhole.intrinsics.fx - 1400.0).abs() > 10.0,
            "{}",
            pinhole.intrinsics.fx
        );
        // Points near the centre only do not pin k1: the prior holds it near 0.
        let central: Vec<usize> = (0..pts.len())
            .filter(|&i| (px[i] - Point2::new(800.0, 600.0)).norm() < 200.0)
            .collect();
        assert!(central.len() >= 6, "{}", central.len());
        let held = run(
            RadialMode::Prior {
                sigma_k1: 0.01,
                sigma_k2: None,
                sigma_tangential: None,
            },
            Some(&central),
        );
        assert!(
            held.intrinsics.distortion.k1.abs() < 0.01,
            "{:?}",
            held.intrinsics.distortion
        );
    }

    #[test]
    fn principal_point_std_is_small_for_deep_scenes_and_large_for_flat_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (cam, px, pts) = scene(&mut rng, 400, 0.5);
        let deep = principal_point_std(&cam, &px, &pts, None).unwrap();
        // The same camera seeing a thin slab only (depths 20 ± 0.01): the
        // principal point trades against the rotation.
        let mut flat_px = Vec::new();
        let mut flat_pts = Vec::new();
        for _ in 0..400 {
            let u = Point2::new(rng.random_range(0.0..1600.0), rng.random_range(0.0..1200.0));
            flat_pts.push(cam.unproject(&u, 20.0 + rng.random_range(-0.01..0.01)).unwrap());
            flat_px.push(u + Vector2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)));
        }
        let flat = principal_point_std(&cam, &flat_px, &flat_pts, None).map_or(f64::INFINITY, |s| s.max());
        assert!(deep.max() < 2.0, "deep scene: std {deep}");
        assert!(flat > 10.0 * deep.max(), "flat {flat} vs deep {deep}");
    }

    #[test]
    fn focal_std_grows_as_the_depth_range_shrinks() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let (cam, px, pts) = scene(&mut rng, 400, 0.5);
        let deep = focal_std(&cam, &px, &pts, None).unwrap();
        // Depths 20 ± 0.5 (the scene's are 15–30): focal and distance trade.
        let (mut shallow_px, mut shallow_pts) = (Vec::new(), Vec::new());
        for _ in 0..400 {
            let u = Point2::new(rng.random_range(0.0..1600.0), rng.random_range(0.0..1200.0));
            shallow_pts.push(cam.unproject(&u, 20.0 + rng.random_range(-0.5..0.5)).unwrap());
            shallow_px.push(u + Vector2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)));
        }
        let shallow = focal_std(&cam, &shallow_px, &shallow_pts, None).unwrap();
        assert!(deep / 1400.0 < 0.002, "deep scene: std {deep} px");
        assert!(shallow > 5.0 * deep, "shallow {shallow} vs deep {deep}");
        assert_eq!(focal_std(&cam, &px[..4], &pts[..4], None), None);
    }

    #[test]
    fn the_pose_uncertainty_matches_the_spread_of_refits_on_noisy_pixels() {
        // The camera refitted to 60 independent draws of pixel noise: the
        // RMS distance of the refitted centres from the truth, and their
        // rotation and focal errors, against the predicted deviations at
        // the truth (the same noise, so the same σ).
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let (cam, clean_px, pts) = scene(&mut rng, 200, 0.0);
        let opts = AbsolutePoseRefineOptions {
            loss: RobustLoss::Trivial,
            refine_focal: true,
            ..AbsolutePoseRefineOptions::default()
        };
        let noisy = |rng: &mut ChaCha8Rng| -> Vec<Point2<f64>> {
            clean_px
                .iter()
                .map(|u| u + Vector2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)))
                .collect()
        };
        let predicted = pose_uncertainty(&cam, &noisy(&mut rng), &pts, None, true, false).unwrap();
        let (mut sq_pos, mut sq_rot, mut sq_focal) = (0.0, 0.0, 0.0);
        let draws = 60;
        for _ in 0..draws {
            let px = noisy(&mut rng);
            let r = refine_absolute_pose(&cam, &px, &pts, None, &opts).unwrap().camera;
            sq_pos += (r.position() - cam.position()).norm_squared();
            sq_rot += r
                .cam_from_world
                .rotation
                .angle_to(&cam.cam_from_world.rotation)
                .powi(2);
            sq_focal += (r.intrinsics.fx / cam.intrinsics.fx - 1.0).powi(2);
        }
        let n = draws as f64;
        let ratio = |observed: f64, stated: f64| (observed / n).sqrt() / stated;
        let pos = ratio(sq_pos, predicted.position);
        let rot = ratio(sq_rot.to_degrees().to_degrees(), predicted.rotation_deg);
        let focal = ratio(sq_focal, predicted.focal_rel.unwrap());
        for (name, r) in [("position", pos), ("rotation", rot), ("focal", focal)] {
            assert!(
                (0.7..1.4).contains(&r),
                "{name}: observed / predicted {r:.2} ({predicted:?})"
            );
        }
        // Held focal: smaller position uncertainty, no focal figure.
        let held = pose_uncertainty(&cam, &noisy(&mut rng), &pts, None, false, false).unwrap();
        assert!(held.focal_rel.is_none() && held.position < predicted.position);
        assert!(pose_uncertainty(&cam, &clean_px[..4], &pts[..4], None, true, false).is_none());
    }

    /// Tsai's third step (the solver gives steps 1–2): refining the linear
    /// estimate over `R`, `t`, `f` brings noisy pixels to their noise level.
    #[test]
    fn refining_tsais_linear_estimate_brings_noisy_estimates_to_the_noise_level() {
        use crate::engine::solvers::test_support::{centred_on_image, tsai_scene};
        use crate::engine::solvers::tsai_linear;
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        for _ in 0..20 {
            let (cam, px, pts) = tsai_scene(&mut rng, 20, 1.0, false);
            let pf = tsai_linear(&centred_on_image(&px, 1600, 1200), &pts).unwrap();
            let lin = Camera::new(Intrinsics::centred(1600, 1200, pf.focal), pf.cam_from_world);
            let opts = AbsolutePoseRefineOptions {
                loss: RobustLoss::Trivial,
                refine_focal: true,
                ..Default::default()
            };
            let c = refine_absolute_pose(&lin, &px, &pts, None, &opts).unwrap().camera;
            assert!(c.intrinsics.fx > 0.0);
            let rms = |c: &Camera| {
                (px.iter()
                    .zip(&pts)
                    .map(|(u, p)| (c.project(p).unwrap() - u).norm_squared())
                    .sum::<f64>()
                    / 20.0)
                    .sqrt()
            };
            assert!(rms(&c) <= rms(&lin) + 1e-9);
            assert!(rms(&c) < 1.0, "rms {}", rms(&c));
            assert!((c.intrinsics.fx - cam.intrinsics.fx).abs() < 0.05 * cam.intrinsics.fx);
        }
    }

    #[test]
    fn refuses_too_few_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (cam, px, pts) = scene(&mut rng, 10, 0.0);
        let opts = AbsolutePoseRefineOptions::default();
        assert!(matches!(
            refine_absolute_pose(&cam, &px, &pts, Some(&[0, 1]), &opts),
            Err(PoseError::TooFewPoints { .. })
        ));
    }
}
