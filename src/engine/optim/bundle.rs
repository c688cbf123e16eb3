//! Sparse bundle adjustment (Schur complement) and the robust loss it shares
//! with the relative-pose refinement.
//!
//! Model: the project's camera (`Camera`: `cam_from_world`, pinhole with
//! Brown–Conrady distortion, COLMAP pixel convention). Per camera up to ten
//! parameters: a rotation increment `ω` (`R ← exp([ω]×)·R`), the translation,
//! the focal length (`fx`, `fy` scaled together), `k1` and the principal
//! point (with a Gaussian prior at the image centre); each can be held
//! fixed. Points are free. Residuals are reprojection errors in pixels,
//! weighted by a robust loss (iteratively reweighted: `√ρ'` on residual and
//! Jacobian), analytic Jacobians.
//!
//! Solver: Levenberg–Marquardt with Marquardt's diagonal scaling. Points are
//! eliminated (Schur complement); the reduced camera matrix is accumulated
//! block-sparse (10×10 blocks only for camera pairs that share a point) and
//! solved by dense Cholesky for up to 150 free cameras, or by block-Jacobi
//! preconditioned conjugate gradients beyond (or on request). Gauge: see
//! [`Gauge`].

/// The robust loss of the bundle adjuster (cost `½ Σ ρ(sᵢ)`), shared with
/// every refinement.
pub use super::loss::RobustLoss;

/// Why a Levenberg–Marquardt loop stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// The relative cost decrease fell below `function_tolerance`.
    FunctionTolerance,
    /// The largest gradient component fell below `gradient_tolerance`.
    GradientTolerance,
    /// The step fell below `parameter_tolerance` relative to the parameters.
    ParameterTolerance,
    MaxIterations,
    /// The deadline expired; the best state so far is kept.
    Deadline,
    /// No step lowered the cost even with heavy damping.
    NoProgress,
    /// Nothing to optimise (no residuals or no free parameters).
    NothingToDo,
}

use std::collections::HashMap;

use nalgebra::{
    DMatrix, DVector, Matrix2, Matrix2x3, Matrix3, Point2, Point3, SMatrix, SVector, UnitQuaternion, Vector2,
    Vector3,
};

use crate::engine::cmp::not_above;
use crate::engine::deadline::Deadline;
use crate::engine::geometry::Camera;
use crate::engine::options::{self as opt, Checked};

/// Parameters per camera: rotation increment (3), translation (3), focal, k1,
/// principal point (2).
const CP: usize = 10;
type CamBlock = SMatrix<f64, CP, CP>;
type CamVec = SVector<f64, CP>;
type CamPoint = SMatrix<f64, CP, 3>;

/// A camera of the adjustment and what may change about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundleCamera {
    pub camera: Camera,
    /// Hold `cam_from_world` fixed (e.g. the support cameras of a site).
    pub fix_pose: bool,
    /// Optimise the focal length (`fx` and `fy` together, their ratio kept).
    pub refine_focal: bool,
    /// Optimise the radial coefficient `k1` (other distortion terms stay as given).
    pub refine_k1: bool,
    /// Optimise the principal point, with a Gaussian prior of this standard
    /// deviation (pixels, per axis) at the image centre (`width / 2`,
    /// `height / 2` of the intrinsics): where the points pin it (a cropped
    /// photo) it moves, elsewhere it stays near the centre.
    pub principal_point_sigma_px: Option<f64>,
}

impl BundleCamera {
    /// A camera with a free pose and fixed intrinsics.
    pub fn free(camera: Camera) -> Self {
        Self {
            camera,
            fix_pose: false,
            refine_focal: false,
            refine_k1: false,
            principal_point_sigma_px: None,
        }
    }

    /// A camera held entirely fixed.
    pub fn fixed(camera: Camera) -> Self {
        Self {
            fix_pose: true,
            ..Self::free(camera)
        }
    }
}

/// Point `point` seen by camera `camera` at `pixel` (COLMAP pixel convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundleObservation {
    pub camera: usize,
    pub point: usize,
    pub pixel: Point2<f64>,
}

/// How the 7-degree-of-freedom similarity ambiguity of a reconstruction is removed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Gauge {
    /// With no camera pose held fixed: hold the first observed camera's pose.
    /// With exactly one fixed pose: also hold one translation component of the
    /// free camera farthest from it (fixes the scale). With two or more fixed
    /// poses nothing more is needed.
    #[default]
    Auto,
    /// The caller's fixed cameras define the gauge (LM damping keeps any
    /// remaining freedom bounded, but it may drift).
    AsGiven,
}

/// How the reduced camera system is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ReducedSolver {
    /// Dense Cholesky up to 1,200 camera parameters (150 cameras), else
    /// preconditioned conjugate gradients.
    #[default]
    Auto,
    DenseCholesky,
    /// Block-Jacobi preconditioned conjugate gradients on the block-sparse
    /// reduced system (never assembled densely).
    ConjugateGradient,
}

/// Options of [`bundle_adjust`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundleOptions {
    /// On reprojection errors in pixels.
    pub loss: RobustLoss,
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub function_tolerance: f64,
    /// Stop when the largest gradient component is below this.
    pub gradient_tolerance: f64,
    /// Stop when the step is below this fraction of the parameter vector norm.
    pub parameter_tolerance: f64,
    /// Initial LM damping, relative to the diagonal of JᵀJ.
    pub initial_damping: f64,
    pub gauge: Gauge,
    pub solver: ReducedSolver,
    /// Conjugate-gradient iterations and relative residual tolerance.
    pub cg_max_iterations: usize,
    pub cg_tolerance: f64,
}

impl Default for BundleOptions {
    fn default() -> Self {
        Self {
            loss: RobustLoss::Trivial,
            max_iterations: 50,
            function_tolerance: 1e-7,
            gradient_tolerance: 1e-10,
            parameter_tolerance: 1e-9,
            initial_damping: 1e-4,
            gauge: Gauge::Auto,
            solver: ReducedSolver::Auto,
            cg_max_iterations: 500,
            cg_tolerance: 1e-9,
        }
    }
}

impl BundleOptions {
    /// Checks the loss; refuses negative or NaN tolerances and an initial
    /// damping that is not a positive number.
    pub fn check(&self) -> Checked {
        opt::nested("loss", self.loss.check())?;
        opt::non_negative("function_tolerance", self.function_tolerance)?;
        opt::non_negative("gradient_tolerance", self.gradient_tolerance)?;
        opt::non_negative("parameter_tolerance", self.parameter_tolerance)?;
        opt::positive("initial_damping", self.initial_damping)?;
        opt::non_negative("cg_tolerance", self.cg_tolerance)
    }
}

/// What the adjustment did. Costs are `½ Σ ρ(|rᵢ|²)` over observations, in
/// pixels²; RMS values are of the plain reprojection errors (pixels, per
/// observation, both coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundleReport {
    pub initial_cost: f64,
    pub final_cost: f64,
    pub initial_rms_px: f64,
    pub final_rms_px: f64,
    pub iterations: usize,
    pub successful_steps: usize,
    pub termination: Termination,
    pub num_observations: usize,
    pub num_free_cameras: usize,
    pub num_points: usize,
}

/// Input the adjustment cannot use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BundleError {
    #[error("observation {observation} refers to camera {camera}, but there are {cameras}")]
    CameraIndex {
        observation: usize,
        camera: usize,
        cameras: usize,
    },
    #[error("observation {observation} refers to point {point}, but there are {points}")]
    PointIndex {
        observation: usize,
        point: usize,
        points: usize,
    },
}

/// Residual (projection − observation) and its Jacobians with respect to the
/// camera parameters (rotation increment, translation, focal, k1) and the point.
/// `None` when the point is (numerically) on the camera plane.
fn project_with_jacobians(
    camera: &Camera,
    aspect: f64,
    point: &Point3<f64>,
    observed: &Point2<f64>,
    jacobians: bool,
) -> Option<(Vector2<f64>, SMatrix<f64, 2, CP>, Matrix2x3<f64>)> {
    let k = &camera.intrinsics;
    let r = camera.cam_from_world.rotation_matrix();
    let rx = r * point.coords;
    let pc = rx + camera.cam_from_world.translation;
    if not_above(pc.z.abs(), 1e-12) {
        return None;
    }
    let iz = 1.0 / pc.z;
    let p = Vector2::new(pc.x * iz, pc.y * iz);
    let dist = &k.distortion;
    let d = dist.apply(p);
    let residual = Vector2::new(k.fx * d.x + k.cx - observed.x, k.fy * d.y + k.cy - observed.y);
    if !jacobians {
        return Some((residual, SMatrix::zeros(), Matrix2x3::zeros()));
    }
    // Jacobian of the distortion at p.
    let (x, y) = (p.x, p.y);
    let r2 = x * x + y * y;
    let radial = 1.0 + dist.k1 * r2 + dist.k2 * r2 * r2;
    let d_radial = dist.k1 + 2.0 * dist.k2 * r2;
    let jd = Matrix2::new(
        radial + 2.0 * x * x * d_radial + 2.0 * dist.p1 * y + 6.0 * dist.p2 * x,
        2.0 * x * y * d_radial + 2.0 * dist.p1 * x + 2.0 * dist.p2 * y,
        2.0 * x * y * d_radial + 2.0 * dist.p1 * x + 2.0 * dist.p2 * y,
        radial + 2.0 * y * y * d_radial + 6.0 * dist.p1 * y + 2.0 * dist.p2 * x,
    );
    let dp = Matrix2x3::new(iz, 0.0, -pc.x * iz * iz, 0.0, iz, -pc.y * iz * iz);
    let a = Matrix2::new(k.fx, 0.0, 0.0, k.fy) * jd * dp;
    let mut jc = SMatrix::<f64, 2, CP>::zeros();
    let skew = Matrix3::new(0.0, -rx.z, rx.y, rx.z, 0.0, -rx.x, -rx.y, rx.x, 0.0);
    jc.fixed_view_mut::<2, 3>(0, 0).copy_from(&(-a * skew));
    jc.fixed_view_mut::<2, 3>(0, 3).copy_from(&a);
    jc[(0, 6)] = d.x;
    jc[(1, 6)] = aspect * d.y;
    jc[(0, 7)] = k.fx * x * r2;
    jc[(1, 7)] = k.fy * y * r2;
    jc[(0, 8)] = 1.0;
    jc[(1, 9)] = 1.0;
    Some((residual, jc, a * r))
}

/// Apply a camera step (rotation increment, translation, focal, k1, principal point).
fn update_camera(camera: &Camera, aspect: f64, delta: &CamVec) -> Camera {
    let mut c = *camera;
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(delta[0], delta[1], delta[2]));
    c.cam_from_world.rotation = rot * c.cam_from_world.rotation;
    c.cam_from_world.translation += Vector3::new(delta[3], delta[4], delta[5]);
    if delta[6] != 0.0 {
        c.intrinsics.fx += delta[6];
        c.intrinsics.fy = c.intrinsics.fx * aspect;
    }
    c.intrinsics.distortion.k1 += delta[7];
    c.intrinsics.cx += delta[8];
    c.intrinsics.cy += delta[9];
    c
}

/// The principal point prior of a camera: its centre and 1/sigma.
fn principal_point_prior(c: &BundleCamera) -> Option<(Vector2<f64>, f64)> {
    let sigma = c.principal_point_sigma_px?;
    let k = &c.camera.intrinsics;
    Some((
        Vector2::new(k.width as f64 / 2.0, k.height as f64 / 2.0),
        1.0 / sigma.max(1e-9),
    ))
}

/// The prior's cost `½ Σ ((c − centre) / sigma)²` over the cameras that have one.
fn prior_cost(cameras: &[Camera], priors: &[Option<(Vector2<f64>, f64)>]) -> f64 {
    cameras
        .iter()
        .zip(priors)
        .filter_map(|(c, p)| {
            let (centre, inv_sigma) = (*p)?;
            let d = (Vector2::new(c.intrinsics.cx, c.intrinsics.cy) - centre) * inv_sigma;
            Some(0.5 * d.norm_squared())
        })
        .sum()
}

struct Structure {
    /// Slot of each camera in the reduced system (cameras with a free parameter).
    slot: Vec<Option<usize>>,
    /// Free-parameter mask per slot.
    mask: Vec<[bool; CP]>,
    /// Observations of each point (CSR).
    point_start: Vec<usize>,
    point_obs: Vec<usize>,
    /// Per point (CSR over `point_start` of pairs): (obs a, obs b, block) with
    /// slot(a) < slot(b) and `block` the index of the off-diagonal block.
    pair_start: Vec<usize>,
    pairs: Vec<(u32, u32, u32)>,
    /// (slot i, slot j), i < j, of each off-diagonal block.
    blocks: Vec<(usize, usize)>,
}

fn gauge_masks(
    cameras: &[BundleCamera],
    observations: &[BundleObservation],
    gauge: Gauge,
) -> Vec<[bool; CP]> {
    let mut masks: Vec<[bool; CP]> = cameras
        .iter()
        .map(|c| {
            let p = !c.fix_pose;
            let pp = c.principal_point_sigma_px.is_some();
            [p, p, p, p, p, p, c.refine_focal, c.refine_k1, pp, pp]
        })
        .collect();
    if gauge == Gauge::AsGiven {
        return masks;
    }
    let mut observed = vec![false; cameras.len()];
    for o in observations {
        observed[o.camera] = true;
    }
    let pose_fixed = |m: &[bool; CP]| !m[..6].iter().any(|&b| b);
    let mut fixed: Vec<usize> = (0..cameras.len())
        .filter(|&i| observed[i] && pose_fixed(&masks[i]))
        .collect();
    if fixed.is_empty() {
        let Some(first) = (0..cameras.len()).find(|&i| observed[i]) else {
            return masks;
        };
        masks[first][..6].iter_mut().for_each(|b| *b = false);
        fixed.push(first);
    }
    if fixed.len() == 1 {
        let anchor = cameras[fixed[0]].camera.position();
        let far = (0..cameras.len())
            .filter(|&i| observed[i] && !pose_fixed(&masks[i]))
            .map(|i| (i, (cameras[i].camera.position() - anchor).norm()))
            .fold(None, |best: Option<(usize, f64)>, c| match best {
                Some(b) if b.1 >= c.1 => Some(b),
                _ => Some(c),
            });
        if let Some((i, dist)) = far
            && dist > 0.0
        {
            // Scaling about the anchor changes t_i along R_i (c_anchor − c_i).
            let c = &cameras[i].camera;
            let dir = c.cam_from_world.rotation * (anchor - c.position());
            let k = dir.iamax();
            masks[i][3 + k] = false;
        }
    }
    masks
}

fn build_structure(
    cameras: &[BundleCamera],
    n_points: usize,
    observations: &[BundleObservation],
    gauge: Gauge,
) -> Structure {
    let masks = gauge_masks(cameras, observations, gauge);
    let mut slot = vec![None; cameras.len()];
    let mut mask = Vec::new();
    for (i, m) in masks.iter().enumerate() {
        if m.iter().any(|&b| b) {
            slot[i] = Some(mask.len());
            mask.push(*m);
        }
    }
    let mut counts = vec![0usize; n_points + 1];
    for o in observations {
        counts[o.point + 1] += 1;
    }
    for i in 0..n_points {
        counts[i + 1] += counts[i];
    }
    let point_start = counts.clone();
    let mut fill = counts;
    let mut point_obs = vec![0; observations.len()];
    for (k, o) in observations.iter().enumerate() {
        point_obs[fill[o.point]] = k;
        fill[o.point] += 1;
    }
    let mut block_of: HashMap<(usize, usize), u32> = HashMap::new();
    let mut blocks = Vec::new();
    let mut pair_start = Vec::with_capacity(n_points + 1);
    let mut pairs = Vec::new();
    pair_start.push(0);
    for p in 0..n_points {
        let obs = &point_obs[point_start[p]..point_start[p + 1]];
        for (ia, &a) in obs.iter().enumerate() {
            for &b in &obs[ia + 1..] {
                let (Some(sa), Some(sb)) = (slot[observations[a].camera], slot[observations[b].camera])
                else {
                    continue;
                };
                if sa == sb {
                    continue;
                }
                let (a, b, sa, sb) = if sa < sb { (a, b, sa, sb) } else { (b, a, sb, sa) };
                let idx = *block_of.entry((sa, sb)).or_insert_with(|| {
                    blocks.push((sa, sb));
                    (blocks.len() - 1) as u32
                });
                pairs.push((a as u32, b as u32, idx));
            }
        }
        pair_start.push(pairs.len());
    }
    Structure {
        slot,
        mask,
        point_start,
        point_obs,
        pair_start,
        pairs,
        blocks,
    }
}

/// `(cost, squared residual sum, count)` of the current state.
fn evaluate(
    cameras: &[Camera],
    aspects: &[f64],
    points: &[Point3<f64>],
    observations: &[BundleObservation],
    loss: &RobustLoss,
) -> (f64, f64) {
    let mut cost = 0.0;
    let mut sq = 0.0;
    for o in observations {
        if let Some((r, _, _)) = project_with_jacobians(
            &cameras[o.camera],
            aspects[o.camera],
            &points[o.point],
            &o.pixel,
            false,
        ) {
            let s = r.norm_squared();
            cost += loss.evaluate(s).0;
            sq += s;
        }
    }
    (0.5 * cost, sq)
}

/// Block-sparse reduced camera matrix.
struct Reduced {
    diag: Vec<CamBlock>,
    off: Vec<CamBlock>,
    rhs: Vec<CamVec>,
}

fn block_matvec(s: &Structure, r: &Reduced, x: &[CamVec], y: &mut [CamVec]) {
    for (i, d) in r.diag.iter().enumerate() {
        y[i] = d * x[i];
    }
    for (b, &(i, j)) in s.blocks.iter().enumerate() {
        y[i] += r.off[b] * x[j];
        y[j] += r.off[b].transpose() * x[i];
    }
}

fn solve_dense(s: &Structure, r: &Reduced) -> Option<Vec<CamVec>> {
    let n = r.diag.len() * CP;
    let mut m = DMatrix::<f64>::zeros(n, n);
    let mut b = DVector::<f64>::zeros(n);
    for (i, d) in r.diag.iter().enumerate() {
        m.fixed_view_mut::<CP, CP>(i * CP, i * CP).copy_from(d);
        b.fixed_rows_mut::<CP>(i * CP).copy_from(&r.rhs[i]);
    }
    for (k, &(i, j)) in s.blocks.iter().enumerate() {
        m.fixed_view_mut::<CP, CP>(i * CP, j * CP).copy_from(&r.off[k]);
        m.fixed_view_mut::<CP, CP>(j * CP, i * CP)
            .copy_from(&r.off[k].transpose());
    }
    let chol = m.cholesky()?;
    let x = chol.solve(&b);
    Some(
        (0..r.diag.len())
            .map(|i| x.fixed_rows::<CP>(i * CP).into_owned())
            .collect(),
    )
}

fn solve_cg(s: &Structure, r: &Reduced, max_iterations: usize, tolerance: f64) -> Option<Vec<CamVec>> {
    let n = r.diag.len();
    let precond: Vec<CamBlock> = r.diag.iter().map(|d| d.try_inverse()).collect::<Option<_>>()?;
    let mut x = vec![CamVec::zeros(); n];
    let mut res: Vec<CamVec> = r.rhs.clone();
    let dot = |a: &[CamVec], b: &[CamVec]| a.iter().zip(b).map(|(u, v)| u.dot(v)).sum::<f64>();
    let mut z: Vec<CamVec> = res.iter().zip(&precond).map(|(v, p)| p * v).collect();
    let mut p = z.clone();
    let mut rz = dot(&res, &z);
    let b_norm = dot(&r.rhs, &r.rhs).sqrt();
    if b_norm == 0.0 {
        return Some(x);
    }
    let mut ap = vec![CamVec::zeros(); n];
    for _ in 0..max_iterations {
        block_matvec(s, r, &p, &mut ap);
        let pap = dot(&p, &ap);
        if not_above(pap, 0.0) {
            return None;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += p[i] * alpha;
            res[i] -= ap[i] * alpha;
        }
        if dot(&res, &res).sqrt() <= tolerance * b_norm {
            break;
        }
        for i in 0..n {
            z[i] = precond[i] * res[i];
        }
        let rz_new = dot(&res, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + p[i] * beta;
        }
    }
    Some(x)
}

/// Sparse bundle adjustment: refines `cameras` (pose, optionally focal and
/// k1) and `points` in place to minimise the robust reprojection error of
/// `observations`, by Levenberg–Marquardt on the Schur complement (points
/// eliminated, the reduced camera system accumulated block-sparse). The
/// deadline is polled once per iteration; the best state so far is kept.
pub fn bundle_adjust(
    cameras: &mut [BundleCamera],
    points: &mut [Point3<f64>],
    observations: &[BundleObservation],
    options: &BundleOptions,
    deadline: &dyn Deadline,
) -> Result<BundleReport, BundleError> {
    for (k, o) in observations.iter().enumerate() {
        if o.camera >= cameras.len() {
            return Err(BundleError::CameraIndex {
                observation: k,
                camera: o.camera,
                cameras: cameras.len(),
            });
        }
        if o.point >= points.len() {
            return Err(BundleError::PointIndex {
                observation: k,
                point: o.point,
                points: points.len(),
            });
        }
    }
    let st = build_structure(cameras, points.len(), observations, options.gauge);
    let aspects: Vec<f64> = cameras
        .iter()
        .map(|c| c.camera.intrinsics.fy / c.camera.intrinsics.fx)
        .collect();
    let mut cams: Vec<Camera> = cameras.iter().map(|c| c.camera).collect();
    let n_slots = st.mask.len();
    let n_obs = observations.len();
    let priors: Vec<Option<(Vector2<f64>, f64)>> = cameras.iter().map(principal_point_prior).collect();
    let (mut cost, sq) = evaluate(&cams, &aspects, points, observations, &options.loss);
    cost += prior_cost(&cams, &priors);
    let rms = |sq: f64| {
        if n_obs > 0 {
            (sq / n_obs as f64).sqrt()
        } else {
            0.0
        }
    };
    let mut report = BundleReport {
        initial_cost: cost,
        final_cost: cost,
        initial_rms_px: rms(sq),
        final_rms_px: rms(sq),
        iterations: 0,
        successful_steps: 0,
        termination: Termination::MaxIterations,
        num_observations: n_obs,
        num_free_cameras: n_slots,
        num_points: points.len(),
    };
    if n_obs == 0 {
        report.termination = Termination::NothingToDo;
        return Ok(report);
    }
    let use_dense = match options.solver {
        ReducedSolver::DenseCholesky => true,
        ReducedSolver::ConjugateGradient => false,
        ReducedSolver::Auto => n_slots * CP <= 1200,
    };

    let mut w_obs = vec![CamPoint::zeros(); n_obs];
    // W V⁻¹ per observation, reused for every pair of cameras seeing the point.
    let mut y_obs = vec![CamPoint::zeros(); n_obs];
    let mut u = vec![CamBlock::zeros(); n_slots];
    let mut gc = vec![CamVec::zeros(); n_slots];
    let mut v = vec![Matrix3::<f64>::zeros(); points.len()];
    let mut gp = vec![Vector3::<f64>::zeros(); points.len()];
    let mut mu = options.initial_damping;
    let mut nu = 2.0;
    let mut sq_now = sq;

    'outer: while report.iterations < options.max_iterations {
        if deadline.expired() {
            report.termination = Termination::Deadline;
            break;
        }
        report.iterations += 1;
        // Linearise.
        u.iter_mut().for_each(|b| *b = CamBlock::zeros());
        gc.iter_mut().for_each(|b| *b = CamVec::zeros());
        v.iter_mut().for_each(|b| *b = Matrix3::zeros());
        gp.iter_mut().for_each(|b| *b = Vector3::zeros());
        for (k, o) in observations.iter().enumerate() {
            w_obs[k] = CamPoint::zeros();
            let Some((r, mut jc, jp)) = project_with_jacobians(
                &cams[o.camera],
                aspects[o.camera],
                &points[o.point],
                &o.pixel,
                true,
            ) else {
                continue;
            };
            let (_, weight) = options.loss.evaluate(r.norm_squared());
            let sw = weight.sqrt();
            let (r, jp) = (r * sw, jp * sw);
            gp[o.point] += jp.transpose() * r;
            v[o.point] += jp.transpose() * jp;
            if let Some(s) = st.slot[o.camera] {
                let m = &st.mask[s];
                for c in 0..CP {
                    if m[c] {
                        jc[(0, c)] *= sw;
                        jc[(1, c)] *= sw;
                    } else {
                        jc[(0, c)] = 0.0;
                        jc[(1, c)] = 0.0;
                    }
                }
                u[s] += jc.transpose() * jc;
                gc[s] += jc.transpose() * r;
                w_obs[k] = jc.transpose() * jp;
            }
        }
        for (i, prior) in priors.iter().enumerate() {
            let (Some((centre, inv_sigma)), Some(s)) = (*prior, st.slot[i]) else {
                continue;
            };
            let w = inv_sigma * inv_sigma;
            let k = &cams[i].intrinsics;
            u[s][(8, 8)] += w;
            u[s][(9, 9)] += w;
            gc[s][8] += (k.cx - centre.x) * w;
            gc[s][9] += (k.cy - centre.y) * w;
        }
        let gmax = gc
            .iter()
            .map(|g| g.amax())
            .chain(gp.iter().map(|g| g.amax()))
            .fold(0.0, f64::max);
        if gmax < options.gradient_tolerance {
            report.termination = Termination::GradientTolerance;
            break;
        }
        // Damped steps until one lowers the cost.
        loop {
            if deadline.expired() {
                report.termination = Termination::Deadline;
                break 'outer;
            }
            let clamp = |x: f64| x.clamp(1e-6, 1e32);
            let v_inv: Vec<Matrix3<f64>> = v
                .iter()
                .map(|b| {
                    let mut d = *b;
                    for i in 0..3 {
                        d[(i, i)] += mu * clamp(b[(i, i)]);
                    }
                    d.try_inverse().unwrap_or_else(Matrix3::zeros)
                })
                .collect();
            let mut red = Reduced {
                diag: u.clone(),
                off: vec![CamBlock::zeros(); st.blocks.len()],
                rhs: gc.iter().map(|g| -g).collect(),
            };
            for (s, d) in red.diag.iter_mut().enumerate() {
                for i in 0..CP {
                    if st.mask[s][i] {
                        d[(i, i)] += mu * clamp(u[s][(i, i)]);
                    } else {
                        d[(i, i)] = 1.0;
                    }
                }
            }
            for p in 0..points.len() {
                let vi = &v_inv[p];
                for &k in &st.point_obs[st.point_start[p]..st.point_start[p + 1]] {
                    let Some(s) = st.slot[observations[k].camera] else {
                        continue;
                    };
                    let y = w_obs[k] * vi;
                    y_obs[k] = y;
                    red.rhs[s] += y * gp[p];
                    red.diag[s] -= y * w_obs[k].transpose();
                }
                for &(a, b, blk) in &st.pairs[st.pair_start[p]..st.pair_start[p + 1]] {
                    red.off[blk as usize] -= y_obs[a as usize] * w_obs[b as usize].transpose();
                }
            }
            for (s, d) in red.diag.iter_mut().enumerate() {
                for i in 0..CP {
                    if !st.mask[s][i] {
                        d[(i, i)] = 1.0;
                    }
                }
            }
            let solved = if use_dense {
                solve_dense(&st, &red)
            } else {
                solve_cg(&st, &red, options.cg_max_iterations, options.cg_tolerance)
            };
            let Some(dc) = solved else {
                mu *= nu;
                nu *= 2.0;
                if mu > 1e32 {
                    report.termination = Termination::NoProgress;
                    break 'outer;
                }
                continue;
            };
            // Back-substitute the points.
            let mut dp = vec![Vector3::zeros(); points.len()];
            for p in 0..points.len() {
                let mut b = -gp[p];
                for &k in &st.point_obs[st.point_start[p]..st.point_start[p + 1]] {
                    if let Some(s) = st.slot[observations[k].camera] {
                        b -= w_obs[k].transpose() * dc[s];
                    }
                }
                dp[p] = v_inv[p] * b;
            }
            let new_cams: Vec<Camera> = cams
                .iter()
                .enumerate()
                .map(|(i, c)| match st.slot[i] {
                    Some(s) => update_camera(c, aspects[i], &dc[s]),
                    None => *c,
                })
                .collect();
            let new_points: Vec<Point3<f64>> = points.iter().zip(&dp).map(|(p, d)| p + d).collect();
            let (new_cost, new_sq) = evaluate(&new_cams, &aspects, &new_points, observations, &options.loss);
            let new_cost = new_cost + prior_cost(&new_cams, &priors);
            let step_sq: f64 = dc.iter().map(|d| d.norm_squared()).sum::<f64>()
                + dp.iter().map(|d| d.norm_squared()).sum::<f64>();
            let param_sq: f64 = cams
                .iter()
                .map(|c| c.cam_from_world.translation.norm_squared() + c.intrinsics.fx.powi(2))
                .sum::<f64>()
                + points.iter().map(|p| p.coords.norm_squared()).sum::<f64>();
            if new_cost < cost {
                let decrease = cost - new_cost;
                cams = new_cams;
                points.copy_from_slice(&new_points);
                cost = new_cost;
                sq_now = new_sq;
                report.successful_steps += 1;
                mu = (mu / 3.0).max(1e-12);
                nu = 2.0;
                if decrease < options.function_tolerance * cost.max(1e-300) {
                    report.termination = Termination::FunctionTolerance;
                    break 'outer;
                }
                if step_sq.sqrt()
                    < options.parameter_tolerance * (param_sq.sqrt() + options.parameter_tolerance)
                {
                    report.termination = Termination::ParameterTolerance;
                    break 'outer;
                }
                break;
            }
            if step_sq.sqrt() < options.parameter_tolerance * (param_sq.sqrt() + options.parameter_tolerance)
            {
                report.termination = Termination::ParameterTolerance;
                break 'outer;
            }
            mu *= nu;
            nu *= 2.0;
            if mu > 1e32 {
                report.termination = Termination::NoProgress;
                break 'outer;
            }
        }
    }
    for (c, new) in cameras.iter_mut().zip(&cams) {
        c.camera = *new;
    }
    report.final_cost = cost;
    report.final_rms_px = rms(sq_now);
    Ok(report)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::engine::deadline::{NoDeadline, PollBudget};
    use crate::engine::geometry::{Distortion, Intrinsics};
    use crate::engine::solvers::test_support::{gaussian, random_rotation};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    pub(crate) struct Scene {
        pub cameras: Vec<Camera>,
        pub points: Vec<Point3<f64>>,
        pub observations: Vec<BundleObservation>,
    }

    /// Cameras on an arc looking at a cloud of points; noisy observations.
    pub(crate) fn scene(n_cams: usize, n_points: usize, sigma_px: f64, seed: u64) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let k = Intrinsics::centred(1000, 800, 900.0);
        let cameras: Vec<Camera> = (0..n_cams)
            .map(|i| {
                let a = -0.9 + 1.8 * i as f64 / (n_cams.max(2) - 1) as f64;
                let eye = Point3::new(14.0 * a.sin(), -14.0 * a.cos(), 1.0 + 0.3 * (i % 3) as f64);
                Camera::look_at(k, eye, Point3::new(0.0, 0.0, 0.5), Vector3::z())
            })
            .collect();
        let points: Vec<Point3<f64>> = (0..n_points)
            .map(|_| {
                Point3::new(
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-1.0..2.5),
                )
            })
            .collect();
        let mut observations = Vec::new();
        for (p, x) in points.iter().enumerate() {
            for (c, cam) in cameras.iter().enumerate() {
                if let Some(px) = cam.project(x)
                    && cam.intrinsics.contains(&px)
                {
                    observations.push(BundleObservation {
                        camera: c,
                        point: p,
                        pixel: Point2::new(
                            px.x + sigma_px * gaussian(&mut rng),
                            px.y + sigma_px * gaussian(&mut rng),
                        ),
                    });
                }
            }
        }
        Scene {
            cameras,
            points,
            observations,
        }
    }

    fn perturbed(scene: &Scene, seed: u64, keep: &[usize]) -> (Vec<Camera>, Vec<Point3<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cams = scene
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if keep.contains(&i) {
                    return *c;
                }
                let mut c = *c;
                c.cam_from_world.rotation = random_rotation(&mut rng, 0.02) * c.cam_from_world.rotation;
                c.cam_from_world.translation +=
                    Vector3::new(gaussian(&mut rng), gaussian(&mut rng), gaussian(&mut rng)) * 0.1;
                c
            })
            .collect();
        let pts = scene
            .points
            .iter()
            .map(|p| p + Vector3::new(gaussian(&mut rng), gaussian(&mut rng), gaussian(&mut rng)) * 0.05)
            .collect();
        (cams, pts)
    }

    fn cost_of(cams: &[Camera], pts: &[Point3<f64>], obs: &[BundleObservation]) -> f64 {
        let aspects = vec![1.0; cams.len()];
        evaluate(cams, &aspects, pts, obs, &RobustLoss::Trivial).0
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let mut k = Intrinsics::centred(1000, 800, 900.0);
        k.fy = 910.0;
        k.distortion = Distortion {
            k1: -0.08,
            k2: 0.01,
            p1: 0.001,
            p2: -0.002,
        };
        let cam = Camera::look_at(
            k,
            Point3::new(1.0, -8.0, 1.5),
            Point3::new(0.0, 0.0, 0.5),
            Vector3::z(),
        );
        let aspect = k.fy / k.fx;
        let x = Point3::new(0.7, 0.4, 1.2);
        let obs = Point2::new(400.0, 300.0);
        let (_, jc, jp) = project_with_jacobians(&cam, aspect, &x, &obs, true).unwrap();
        let h = 1e-6;
        for i in 0..CP {
            let mut d = CamVec::zeros();
            d[i] = h;
            let plus = project_with_jacobians(&update_camera(&cam, aspect, &d), aspect, &x, &obs, false)
                .unwrap()
                .0;
            d[i] = -h;
            let minus = project_with_jacobians(&update_camera(&cam, aspect, &d), aspect, &x, &obs, false)
                .unwrap()
                .0;
            let num = (plus - minus) / (2.0 * h);
            let ana = jc.column(i);
            assert!(
                (num - ana).norm() < 1e-4 * (1.0 + ana.norm()),
                "camera param {i}: {num} vs {ana}"
            );
        }
        for i in 0..3 {
            let mut xp = x;
            xp[i] += h;
            let mut xm = x;
            xm[i] -= h;
            let num = (project_with_jacobians(&cam, aspect, &xp, &obs, false).unwrap().0
                - project_with_jacobians(&cam, aspect, &xm, &obs, false).unwrap().0)
                / (2.0 * h);
            assert!(
                (num - jp.column(i)).norm() < 1e-5 * (1.0 + num.norm()),
                "point {i}"
            );
        }
    }

    #[test]
    fn reduces_a_perturbed_reconstruction_to_the_noise_level() {
        let sigma = 0.5;
        let s = scene(8, 300, sigma, 1);
        let (cams, pts) = perturbed(&s, 2, &[]);
        let mut bc: Vec<BundleCamera> = cams.iter().map(|c| BundleCamera::free(*c)).collect();
        let mut points = pts;
        let rep = bundle_adjust(
            &mut bc,
            &mut points,
            &s.observations,
            &BundleOptions::default(),
            &NoDeadline,
        )
        .unwrap();
        let truth_cost = cost_of(&s.cameras, &s.points, &s.observations);
        assert!(rep.initial_rms_px > 10.0, "{rep:?}");
        // 2-D residual RMS of σ-noise is σ√2 (a little less after fitting).
        assert!(rep.final_rms_px < 1.02 * sigma * 2f64.sqrt(), "{rep:?}");
        assert!(
            rep.final_cost <= truth_cost * (1.0 + 1e-6),
            "{} vs truth {truth_cost}",
            rep.final_cost
        );
        assert!(
            matches!(
                rep.termination,
                Termination::FunctionTolerance
                    | Termination::ParameterTolerance
                    | Termination::GradientTolerance
            ),
            "{rep:?}"
        );
        // Camera 0 is the gauge anchor.
        assert_eq!(bc[0].camera, cams[0]);
    }

    #[test]
    fn fixed_cameras_stay_fixed_and_focal_and_k1_are_recovered() {
        let mut s = scene(7, 250, 0.3, 3);
        // Give the free cameras a radial distortion the BA must find.
        for c in s.cameras.iter_mut().skip(2) {
            c.intrinsics.distortion.k1 = -0.05;
        }
        let s = {
            let Scene { cameras, points, .. } = s;
            let mut rng = ChaCha8Rng::seed_from_u64(30);
            let mut observations = Vec::new();
            for (p, x) in points.iter().enumerate() {
                for (c, cam) in cameras.iter().enumerate() {
                    if let Some(px) = cam.project(x).filter(|px| cam.intrinsics.contains(px)) {
                        observations.push(BundleObservation {
                            camera: c,
                            point: p,
                            pixel: Point2::new(
                                px.x + 0.3 * gaussian(&mut rng),
                                px.y + 0.3 * gaussian(&mut rng),
                            ),
                        });
                    }
                }
            }
            Scene {
                cameras,
                points,
                observations,
            }
        };
        let (mut cams, pts) = perturbed(&s, 4, &[0, 1]);
        for c in cams.iter_mut().skip(2) {
            c.intrinsics.fx *= 1.03;
            c.intrinsics.fy *= 1.03;
            c.intrinsics.distortion.k1 = 0.0;
        }
        let mut bc: Vec<BundleCamera> = cams
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if i < 2 {
                    BundleCamera::fixed(*c)
                } else {
                    BundleCamera {
                        refine_focal: true,
                        refine_k1: true,
                        ..BundleCamera::free(*c)
                    }
                }
            })
            .collect();
        let mut points = pts;
        let rep = bundle_adjust(
            &mut bc,
            &mut points,
            &s.observations,
            &BundleOptions {
                max_iterations: 100,
                ..Default::default()
            },
            &NoDeadline,
        )
        .unwrap();
        assert!(rep.final_rms_px < 0.3 * 2f64.sqrt() * 1.05, "{rep:?}");
        assert_eq!(bc[0].camera, s.cameras[0]);
        assert_eq!(bc[1].camera, s.cameras[1]);
        for (b, truth) in bc.iter().zip(&s.cameras).skip(2) {
            let k = &b.camera.intrinsics;
            assert!(
                (k.fx / truth.intrinsics.fx - 1.0).abs() < 0.005,
                "focal {} vs {}",
                k.fx,
                truth.intrinsics.fx
            );
            assert_eq!(k.fy, k.fx);
            assert!((k.distortion.k1 + 0.05).abs() < 0.005, "k1 {}", k.distortion.k1);
            assert!((b.camera.position() - truth.position()).norm() < 0.05);
        }
    }

    #[test]
    fn an_off_centre_principal_point_is_recovered_and_a_tight_prior_holds_it() {
        // Camera 3 is a cropped photo: its principal point is 80 px and
        // −60 px from its image's centre. Cameras 0–2 are known.
        let mut s = scene(6, 300, 0.3, 11);
        s.cameras[3].intrinsics.cx += 80.0;
        s.cameras[3].intrinsics.cy -= 60.0;
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        s.observations.clear();
        for (p, x) in s.points.iter().enumerate() {
            for (c, cam) in s.cameras.iter().enumerate() {
                if let Some(px) = cam.project(x).filter(|px| cam.intrinsics.contains(px)) {
                    s.observations.push(BundleObservation {
                        camera: c,
                        point: p,
                        pixel: Point2::new(px.x + 0.3 * gaussian(&mut rng), px.y + 0.3 * gaussian(&mut rng)),
                    });
                }
            }
        }
        let run = |sigma_px: f64| {
            let (mut cams, pts) = perturbed(&s, 5, &[0, 1, 2]);
            cams[3].intrinsics.cx = 500.0;
            cams[3].intrinsics.cy = 400.0;
            let mut bc: Vec<BundleCamera> = cams
                .iter()
                .enumerate()
                .map(|(i, c)| match i {
                    0..=2 => BundleCamera::fixed(*c),
                    3 => BundleCamera {
                        refine_focal: true,
                        principal_point_sigma_px: Some(sigma_px),
                        ..BundleCamera::free(*c)
                    },
                    _ => BundleCamera::free(*c),
                })
                .collect();
            let mut points = pts;
            let options = BundleOptions {
                max_iterations: 100,
                ..Default::default()
            };
            let report = bundle_adjust(&mut bc, &mut points, &s.observations, &options, &NoDeadline).unwrap();
            (bc[3].camera, report)
        };
        let truth = &s.cameras[3];
        let (loose, report) = run(100.0);
        assert!(report.final_rms_px < 0.3 * 2f64.sqrt() * 1.1, "{report:?}");
        assert!(
            (loose.intrinsics.cx - truth.intrinsics.cx).abs() < 3.0,
            "cx {}",
            loose.intrinsics.cx
        );
        assert!(
            (loose.intrinsics.cy - truth.intrinsics.cy).abs() < 3.0,
            "cy {}",
            loose.intrinsics.cy
        );
        assert!((loose.position() - truth.position()).norm() < 0.05);
        // A prior of 0.01 px (its weight against some 300 observations of
        // unit weight) keeps it at the centre, whatever the points say.
        let (tight, _) = run(0.01);
        assert!(
            (tight.intrinsics.cx - 500.0).abs() < 3.0,
            "cx {}",
            tight.intrinsics.cx
        );
        assert!(
            (tight.intrinsics.cy - 400.0).abs() < 3.0,
            "cy {}",
            tight.intrinsics.cy
        );
    }

    #[test]
    fn one_fixed_camera_fixes_the_scale_with_one_translation_component() {
        let s = scene(5, 120, 0.5, 11);
        let (cams, pts) = perturbed(&s, 12, &[2]);
        let mut bc: Vec<BundleCamera> = cams
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if i == 2 {
                    BundleCamera::fixed(*c)
                } else {
                    BundleCamera::free(*c)
                }
            })
            .collect();
        let masks = gauge_masks(&bc, &s.observations, Gauge::Auto);
        let held: Vec<usize> = (0..5)
            .filter(|&i| i != 2 && masks[i][3..6].iter().any(|&b| !b))
            .collect();
        assert_eq!(held.len(), 1);
        let mut points = pts;
        let rep = bundle_adjust(
            &mut bc,
            &mut points,
            &s.observations,
            &BundleOptions::default(),
            &NoDeadline,
        )
        .unwrap();
        assert!(rep.final_rms_px < 0.5 * 2f64.sqrt() * 1.02, "{rep:?}");
        let i = held[0];
        let k = (3..6).find(|&k| !masks[i][k]).unwrap() - 3;
        assert_eq!(
            bc[i].camera.cam_from_world.translation[k],
            cams[i].cam_from_world.translation[k]
        );
        assert_eq!(bc[2].camera, cams[2]);
    }

    #[test]
    fn robust_loss_resists_gross_outliers() {
        let mut s = scene(6, 200, 0.5, 5);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for o in s.observations.iter_mut() {
            if rng.random::<f64>() < 0.05 {
                o.pixel.x += 40.0;
                o.pixel.y -= 25.0;
            }
        }
        let (cams, pts) = perturbed(&s, 7, &[0, 1]);
        let run = |loss: RobustLoss| {
            let mut bc: Vec<BundleCamera> = cams
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    if i < 2 {
                        BundleCamera::fixed(*c)
                    } else {
                        BundleCamera::free(*c)
                    }
                })
                .collect();
            let mut points = pts.clone();
            bundle_adjust(
                &mut bc,
                &mut points,
                &s.observations,
                &BundleOptions {
                    loss,
                    ..Default::default()
                },
                &NoDeadline,
            )
            .unwrap();
            bc.iter()
                .zip(&s.cameras)
                .map(|(b, t)| (b.camera.position() - t.position()).norm())
                .fold(0.0, f64::max)
        };
        let plain = run(RobustLoss::Trivial);
        let cauchy = run(RobustLoss::Cauchy { scale: 1.0 });
        let huber = run(RobustLoss::Huber { scale: 1.0 });
        assert!(
            cauchy < 0.5 * plain && cauchy < 0.02,
            "cauchy {cauchy} plain {plain}"
        );
        assert!(huber < plain, "huber {huber} plain {plain}");
    }

    #[test]
    fn conjugate_gradients_match_dense_cholesky() {
        let s = scene(10, 150, 0.5, 8);
        let (cams, pts) = perturbed(&s, 9, &[]);
        let run = |solver: ReducedSolver| {
            let mut bc: Vec<BundleCamera> = cams.iter().map(|c| BundleCamera::free(*c)).collect();
            let mut points = pts.clone();
            bundle_adjust(
                &mut bc,
                &mut points,
                &s.observations,
                &BundleOptions {
                    solver,
                    ..Default::default()
                },
                &NoDeadline,
            )
            .unwrap()
        };
        let dense = run(ReducedSolver::DenseCholesky);
        let cg = run(ReducedSolver::ConjugateGradient);
        assert!(
            (dense.final_cost - cg.final_cost).abs() < 1e-6 * dense.final_cost,
            "{dense:?} {cg:?}"
        );
    }

    #[test]
    fn bad_indices_deadline_and_empty_input() {
        let s = scene(3, 20, 0.0, 10);
        let mut bc: Vec<BundleCamera> = s.cameras.iter().map(|c| BundleCamera::free(*c)).collect();
        let mut pts = s.points.clone();
        let bad = [BundleObservation {
            camera: 5,
            point: 0,
            pixel: Point2::origin(),
        }];
        assert!(matches!(
            bundle_adjust(&mut bc, &mut pts, &bad, &BundleOptions::default(), &NoDeadline),
            Err(BundleError::CameraIndex { .. })
        ));
        let bad = [BundleObservation {
            camera: 0,
            point: 99,
            pixel: Point2::origin(),
        }];
        assert!(matches!(
            bundle_adjust(&mut bc, &mut pts, &bad, &BundleOptions::default(), &NoDeadline),
            Err(BundleError::PointIndex { .. })
        ));
        let rep = bundle_adjust(&mut bc, &mut pts, &[], &BundleOptions::default(), &NoDeadline).unwrap();
        assert_eq!(rep.termination, Termination::NothingToDo);
        let rep = bundle_adjust(
            &mut bc,
            &mut pts,
            &s.observations,
            &BundleOptions::default(),
            &PollBudget::new(0),
        )
        .unwrap();
        assert_eq!(rep.termination, Termination::Deadline);
        assert_eq!(rep.iterations, 0);
    }

    #[test]
    fn losses() {
        for loss in [
            RobustLoss::Huber { scale: 2.0 },
            RobustLoss::Cauchy { scale: 2.0 },
        ] {
            let (r0, d0) = loss.evaluate(0.01);
            assert!((r0 - 0.01).abs() < 1e-4 && (d0 - 1.0).abs() < 1e-2);
            let h = 1e-6;
            for s in [0.5, 3.0, 10.0, 100.0] {
                let num = (loss.evaluate(s + h).0 - loss.evaluate(s - h).0) / (2.0 * h);
                assert!((num - loss.evaluate(s).1).abs() < 1e-6, "{loss:?} at {s}");
                assert!(loss.evaluate(s).0 <= s + 1e-12);
            }
        }
    }
}
