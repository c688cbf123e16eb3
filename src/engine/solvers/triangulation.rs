//! Triangulation: a 3-D point from its images in two or more calibrated views.
//!
//! - [`triangulate_midpoint_depths`]: the depths along two rays of a relative
//!   pose (cheirality tests);
//! - [`triangulate_dlt`]: the linear (DLT) point from N poses and normalised
//!   coordinates, computed in a recentred, rescaled world for conditioning;
//! - [`triangulate`]: DLT, then optional Gauss–Newton/LM on the reprojection
//!   error, then the checks a structure-from-motion stage needs (positive depth,
//!   reprojection error, triangulation angle); a refusal says why.

use nalgebra::{Matrix3, Matrix4, Point2, Point3, Vector2, Vector3};

use crate::engine::cmp::{not_above, not_at_most};
use crate::engine::geometry::{Camera, Rigid3};
use crate::engine::options::{self as opt, Checked};

/// Depths `(d1, d2)` with `d1·x1` (camera 1) and `d2·x2` (camera 2) the closest
/// points of the two rays (midpoint method); `None` for parallel rays.
/// `x1`, `x2` are homogeneous normalised points or bearing vectors.
pub fn triangulate_midpoint_depths(
    cam2_from_cam1: &Rigid3,
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
) -> Option<(f64, f64)> {
    // d1·a − d2·b = −t with a = R x1, b = x2 (least squares).
    let a = cam2_from_cam1.rotation * x1;
    let b = *x2;
    let t = cam2_from_cam1.translation;
    let (aa, bb, ab) = (a.dot(&a), b.dot(&b), a.dot(&b));
    let det = aa * bb - ab * ab;
    if not_above(det, 1e-14 * aa * bb) {
        return None;
    }
    let (at, bt) = (a.dot(&t), b.dot(&t));
    let d1 = (-at * bb + ab * bt) / det;
    let d2 = (aa * bt - ab * at) / det;
    Some((d1, d2))
}

/// The midpoint of the closest points of two rays, in camera-1 coordinates.
pub fn triangulate_midpoint(
    cam2_from_cam1: &Rigid3,
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
) -> Option<Point3<f64>> {
    let (d1, d2) = triangulate_midpoint_depths(cam2_from_cam1, x1, x2)?;
    let p1 = x1 * d1;
    let p2_in_cam1 = cam2_from_cam1.inverse().transform_point(&Point3::from(x2 * d2));
    Some(Point3::from((p1 + p2_in_cam1.coords) * 0.5))
}

/// Lindstrom's two-iteration optimal correction ("Triangulation made easy",
/// CVPR 2010, niter2): the nearest pair `(x̂1, x̂2)` to normalised points
/// `(x1, x2)` (on the planes z = 1) with `x̂2ᵀ E x̂1 = 0`, in the sum of squared
/// distances. `None` for a non-finite result. Exact up to rounding after two
/// iterations in all but extreme configurations.
pub fn correct_correspondence(
    e: &Matrix3<f64>,
    x1: &Vector2<f64>,
    x2: &Vector2<f64>,
) -> Option<(Vector2<f64>, Vector2<f64>)> {
    // Lindstrom's form xᵀ E x' = 0 with x = x2, x' = x1.
    let (xh, xph) = (Vector3::new(x2.x, x2.y, 1.0), Vector3::new(x1.x, x1.y, 1.0));
    let e2 = e.fixed_view::<2, 2>(0, 0).into_owned();
    let mut n = (e * xph).xy();
    let mut np = (e.transpose() * xh).xy();
    let a = n.dot(&(e2 * np));
    let b = 0.5 * (n.norm_squared() + np.norm_squared());
    let c = xh.dot(&(e * xph));
    let d = (b * b - a * c).max(0.0).sqrt();
    let mut lambda = c / (b + d);
    let dx = n * lambda;
    let dxp = np * lambda;
    n -= e2 * dxp;
    np -= e2.transpose() * dx;
    let denom = n.norm_squared() + np.norm_squared();
    if denom > 0.0 {
        lambda *= 2.0 * d / denom;
    }
    let (c2, c1) = (x2 - n * lambda, x1 - np * lambda);
    (c1.iter().chain(c2.iter()).all(|v| v.is_finite())).then_some((c1, c2))
}

/// Optimal two-view triangulation for a relative pose: the correspondence is
/// corrected onto the epipolar geometry ([`correct_correspondence`]), then its
/// rays (which now meet) are intersected. Returns the point in camera-1
/// coordinates; `None` for parallel rays.
pub fn triangulate_two_view_optimal(
    cam2_from_cam1: &Rigid3,
    x1: &Vector2<f64>,
    x2: &Vector2<f64>,
) -> Option<Point3<f64>> {
    let e = crate::engine::geometry::essential_from_pose(cam2_from_cam1);
    let (c1, c2) = correct_correspondence(&e, x1, x2)?;
    triangulate_midpoint(
        cam2_from_cam1,
        &Vector3::new(c1.x, c1.y, 1.0),
        &Vector3::new(c2.x, c2.y, 1.0),
    )
}

/// Linear (DLT) triangulation from N ≥ 2 views: `cam_from_world[i]` and the
/// undistorted normalised coordinates `(x/z, y/z)` of the point in view i.
/// `None` when fewer than two views, or the solution is at infinity / not unique.
pub fn triangulate_dlt(cam_from_world: &[Rigid3], normalised: &[Vector2<f64>]) -> Option<Point3<f64>> {
    let n = cam_from_world.len();
    if n < 2 || normalised.len() != n {
        return None;
    }
    // Recentre on the camera centres and rescale to unit mean distance.
    let centres: Vec<Vector3<f64>> = cam_from_world
        .iter()
        .map(|p| -(p.rotation.inverse() * p.translation))
        .collect();
    let centroid = centres.iter().sum::<Vector3<f64>>() / n as f64;
    let spread = centres.iter().map(|c| (c - centroid).norm()).sum::<f64>() / n as f64;
    let scale = if spread > 1e-12 * (1.0 + centroid.norm()) {
        spread
    } else {
        1.0
    };
    // x = scale·x' + centroid ⇒ x_cam ∝ R x' + (R·centroid + t)/scale.
    let mut ata = Matrix4::zeros();
    for (pose, x) in cam_from_world.iter().zip(normalised) {
        let r = pose.rotation_matrix();
        let t = (r * centroid + pose.translation) / scale;
        let p = |i: usize| nalgebra::RowVector4::new(r[(i, 0)], r[(i, 1)], r[(i, 2)], t[i]);
        for row in [p(2) * x.x - p(0), p(2) * x.y - p(1)] {
            let norm = row.norm();
            if norm > 0.0 {
                let row = row / norm;
                ata += row.transpose() * row;
            }
        }
    }
    let eig = ata.symmetric_eigen();
    let mut order: Vec<usize> = (0..4).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].partial_cmp(&eig.eigenvalues[b]).unwrap());
    let next = eig.eigenvalues[order[1]];
    // A null space of dimension > 1: the rays do not pin the point down.
    if not_above(next, 1e-14 * eig.eigenvalues[order[3]].max(1e-300)) {
        return None;
    }
    let h = eig.eigenvectors.column(order[0]);
    if h[3].abs() < 1e-12 * h.norm() {
        return None;
    }
    let p = Vector3::new(h[0], h[1], h[2]) / h[3];
    Some(Point3::from(p * scale + centroid))
}

/// One observation of the point: a camera and the pixel where it is seen.
#[derive(Clone, Copy, Debug)]
pub struct TriangulationView<'a> {
    /// The view's camera (`cam_from_world`, intrinsics with their lens).
    pub camera: &'a Camera,
    /// Where the point is seen, pixels (distorted, as observed).
    pub pixel: Point2<f64>,
}

/// Options of [`triangulate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangulationOptions {
    /// Refuse points whose largest angle between two viewing rays is smaller (degrees).
    pub min_angle_deg: f64,
    /// Refuse points that reproject farther than this in any view (pixels).
    pub max_reprojection_error_px: f64,
    /// Refuse points at a depth (camera z) not above this in any view.
    pub min_depth: f64,
    /// Refine the DLT point by minimising the reprojection error.
    pub refine: bool,
    /// Gauss–Newton iterations of that refinement at most.
    pub max_refine_iterations: usize,
}

impl Default for TriangulationOptions {
    fn default() -> Self {
        Self {
            min_angle_deg: 1.5,
            max_reprojection_error_px: 4.0,
            min_depth: 0.0,
            refine: true,
            max_refine_iterations: 10,
        }
    }
}

impl TriangulationOptions {
    /// Refuses an angle outside [0°, 180°], a reprojection bound that is
    /// not a positive number and a depth bound that is NaN or infinite.
    pub fn check(&self) -> Checked {
        opt::in_closed("min_angle_deg", self.min_angle_deg, 0.0, 180.0)?;
        opt::positive("max_reprojection_error_px", self.max_reprojection_error_px)?;
        opt::finite("min_depth", self.min_depth)
    }
}

/// A triangulated point and its quality.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangulatedPoint {
    /// The point, in the cameras' world frame.
    pub point_in_world: Point3<f64>,
    /// Largest angle between two viewing rays, degrees.
    pub angle_deg: f64,
    /// Its largest reprojection error over the views, pixels.
    pub max_reprojection_error_px: f64,
    /// Its mean reprojection error over the views, pixels.
    pub mean_reprojection_error_px: f64,
}

/// Why a point was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TriangulationError {
    /// Fewer than two views.
    #[error("{views} views, at least 2 needed")]
    TooFewViews {
        /// Views given.
        views: usize,
    },
    /// A view's pixel cannot be undistorted by its lens.
    #[error("pixel of view {view} cannot be undistorted")]
    Unprojectable {
        /// Index of the view.
        view: usize,
    },
    /// The linear (DLT) solution is at infinity or not unique.
    #[error("the rays do not determine a finite point")]
    Degenerate,
    /// The point's depth in a view is not above `min_depth`.
    #[error("depth {depth} in view {view} is not above the minimum")]
    BehindCamera {
        /// Index of the view.
        view: usize,
        /// The point's camera z in that view.
        depth: f64,
    },
    /// The point reprojects beyond `max_reprojection_error_px` in a view.
    #[error("reprojection error {error_px:.2} px in view {view} exceeds the maximum")]
    ReprojectionError {
        /// Index of the view.
        view: usize,
        /// The reprojection error there, pixels (∞ where it does not project).
        error_px: f64,
    },
    /// The largest angle between two rays is below `min_angle_deg`.
    #[error("triangulation angle {angle_deg:.3}° is below the minimum")]
    SmallAngle {
        /// That angle, degrees.
        angle_deg: f64,
    },
}

/// Triangulate one point from two or more views, then check it.
pub fn triangulate(
    views: &[TriangulationView<'_>],
    options: &TriangulationOptions,
) -> Result<TriangulatedPoint, TriangulationError> {
    if views.len() < 2 {
        return Err(TriangulationError::TooFewViews { views: views.len() });
    }
    let mut normalised = Vec::with_capacity(views.len());
    for (i, v) in views.iter().enumerate() {
        normalised.push(
            v.camera
                .intrinsics
                .normalise(&v.pixel)
                .ok_or(TriangulationError::Unprojectable { view: i })?,
        );
    }
    let poses: Vec<Rigid3> = views.iter().map(|v| v.camera.cam_from_world).collect();
    let mut point = triangulate_dlt(&poses, &normalised).ok_or(TriangulationError::Degenerate)?;
    if options.refine {
        point = refine_point(views, &normalised, point, options.max_refine_iterations);
    }
    for (i, v) in views.iter().enumerate() {
        let depth = v.camera.depth_of(&point);
        if not_above(depth, options.min_depth) {
            return Err(TriangulationError::BehindCamera { view: i, depth });
        }
    }
    let (mut max_err, mut sum_err) = (0.0f64, 0.0);
    for (i, v) in views.iter().enumerate() {
        let err = match v.camera.project(&point) {
            Some(px) => (px - v.pixel).norm(),
            None => f64::INFINITY,
        };
        if not_at_most(err, options.max_reprojection_error_px) {
            return Err(TriangulationError::ReprojectionError {
                view: i,
                error_px: err,
            });
        }
        max_err = max_err.max(err);
        sum_err += err;
    }
    let angle_deg = triangulation_angle(views.iter().map(|v| v.camera.position()), &point).to_degrees();
    if not_at_most(options.min_angle_deg, angle_deg) {
        return Err(TriangulationError::SmallAngle { angle_deg });
    }
    Ok(TriangulatedPoint {
        point_in_world: point,
        angle_deg,
        max_reprojection_error_px: max_err,
        mean_reprojection_error_px: sum_err / views.len() as f64,
    })
}

/// Largest angle (radians) between the rays from the camera centres to the point.
pub fn triangulation_angle(centres: impl Iterator<Item = Point3<f64>>, point: &Point3<f64>) -> f64 {
    let dirs: Vec<Vector3<f64>> = centres
        .map(|c| point - c)
        .filter(|d| d.norm() > 0.0)
        .map(|d| d.normalize())
        .collect();
    let mut best = 0.0f64;
    for i in 0..dirs.len() {
        for j in i + 1..dirs.len() {
            // atan2 of |a×b|, a·b is accurate at small angles.
            let a = dirs[i].cross(&dirs[j]).norm().atan2(dirs[i].dot(&dirs[j]));
            best = best.max(a);
        }
    }
    best
}

/// Levenberg–Marquardt on the reprojection error measured on the undistorted
/// normalised plane, scaled by the focal lengths (so roughly in pixels).
fn refine_point(
    views: &[TriangulationView<'_>],
    normalised: &[Vector2<f64>],
    start: Point3<f64>,
    iterations: usize,
) -> Point3<f64> {
    let cost_and_normal = |p: &Point3<f64>, build: bool| {
        let mut cost = 0.0;
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for (v, x) in views.iter().zip(normalised) {
            let k = &v.camera.intrinsics;
            let pc = v.camera.cam_from_world.transform_point(p);
            if not_above(pc.z, 1e-12) {
                return (f64::INFINITY, jtj, jtr);
            }
            let r = Vector2::new(k.fx * (pc.x / pc.z - x.x), k.fy * (pc.y / pc.z - x.y));
            cost += r.norm_squared();
            if build {
                let iz = 1.0 / pc.z;
                let dproj = nalgebra::Matrix2x3::new(
                    k.fx * iz,
                    0.0,
                    -k.fx * pc.x * iz * iz,
                    0.0,
                    k.fy * iz,
                    -k.fy * pc.y * iz * iz,
                );
                let j = dproj * v.camera.cam_from_world.rotation_matrix();
                jtj += j.transpose() * j;
                jtr += j.transpose() * r;
            }
        }
        (cost, jtj, jtr)
    };
    let mut point = start;
    let (mut cost, mut jtj, mut jtr) = cost_and_normal(&point, true);
    if !cost.is_finite() {
        return start;
    }
    let mut lambda = 1e-4 * (jtj.trace() / 3.0).max(1e-12);
    for _ in 0..iterations {
        let mut a = jtj;
        for i in 0..3 {
            a[(i, i)] += lambda;
        }
        let Some(step) = a.cholesky().map(|c| c.solve(&-jtr)) else {
            lambda *= 10.0;
            continue;
        };
        let candidate = point + step;
        let (new_cost, _, _) = cost_and_normal(&candidate, false);
        if new_cost < cost {
            let done = cost - new_cost < 1e-12 * cost || step.norm() < 1e-12 * (1.0 + point.coords.norm());
            point = candidate;
            (cost, jtj, jtr) = cost_and_normal(&point, true);
            lambda = (lambda * 0.1).max(1e-12);
            if done {
                break;
            }
        } else {
            lambda *= 10.0;
        }
    }
    point
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use crate::engine::solvers::test_support::gaussian;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn ring_cameras(n: usize, radius: f64) -> Vec<Camera> {
        let k = Intrinsics::centred(1000, 800, 900.0);
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * 1.2 - 0.6;
                let eye = Point3::new(radius * a.sin(), -radius * a.cos(), 1.5);
                Camera::look_at(k, eye, Point3::new(0.0, 0.0, 1.0), Vector3::z())
            })
            .collect()
    }

    #[test]
    fn exact_and_noisy_points_are_recovered() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let cams = ring_cameras(5, 10.0);
        for sigma in [0.0, 0.5] {
            for _ in 0..50 {
                let p = Point3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(0.0..3.0),
                );
                let views: Vec<TriangulationView> = cams
                    .iter()
                    .map(|c| {
                        let px = c.project(&p).unwrap();
                        TriangulationView {
                            camera: c,
                            pixel: Point2::new(
                                px.x + sigma * gaussian(&mut rng),
                                px.y + sigma * gaussian(&mut rng),
                            ),
                        }
                    })
                    .collect();
                let t = triangulate(&views, &TriangulationOptions::default()).unwrap();
                let tol = if sigma == 0.0 { 1e-8 } else { 0.05 };
                assert!(
                    (t.point_in_world - p).norm() < tol,
                    "{} vs {}",
                    t.point_in_world,
                    p
                );
                assert!(t.max_reprojection_error_px <= 4.0 * sigma + 1e-6);
                // Two views only: the DLT is still exact.
                let two = triangulate(&views[..2], &TriangulationOptions::default());
                if sigma == 0.0 {
                    assert!((two.unwrap().point_in_world - p).norm() < 1e-7);
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2),
            ..proptest::test_runner::Config::default()
        })]
        #[test]
        fn projections_triangulate_back(x in -3.0f64..3.0, y in -3.0f64..3.0, z in -1.0f64..3.0, n in 2usize..6) {
            let cams = ring_cameras(n, 10.0);
            let p = Point3::new(x, y, z);
            let views: Vec<TriangulationView> = cams.iter().map(|c| TriangulationView { camera: c, pixel: c.project(&p).unwrap() }).collect();
            let t = triangulate(&views, &TriangulationOptions { min_angle_deg: 0.0, ..Default::default() }).unwrap();
            proptest::prop_assert!((t.point_in_world - p).norm() < 1e-7);
        }
    }

    #[test]
    fn refinement_does_not_hurt_and_helps_with_noise() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let cams = ring_cameras(4, 8.0);
        let (mut err_dlt, mut err_ref) = (0.0, 0.0);
        for _ in 0..100 {
            let p = Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(0.0..2.0),
            );
            let views: Vec<TriangulationView> = cams
                .iter()
                .map(|c| {
                    let px = c.project(&p).unwrap();
                    TriangulationView {
                        camera: c,
                        pixel: Point2::new(px.x + 2.0 * gaussian(&mut rng), px.y + 2.0 * gaussian(&mut rng)),
                    }
                })
                .collect();
            let reproj = |q: &Point3<f64>| {
                views
                    .iter()
                    .map(|v| (v.camera.project(q).unwrap() - v.pixel).norm_squared())
                    .sum::<f64>()
            };
            let lax = TriangulationOptions {
                max_reprojection_error_px: 100.0,
                refine: false,
                ..Default::default()
            };
            let a = triangulate(&views, &lax).unwrap().point_in_world;
            let b = triangulate(&views, &TriangulationOptions { refine: true, ..lax })
                .unwrap()
                .point_in_world;
            assert!(reproj(&b) <= reproj(&a) * (1.0 + 1e-9));
            err_dlt += reproj(&a);
            err_ref += reproj(&b);
        }
        assert!(err_ref <= err_dlt);
    }

    #[test]
    fn refusals_say_why() {
        let cams = ring_cameras(3, 10.0);
        let opts = TriangulationOptions::default();
        let p = Point3::new(0.3, 0.2, 1.0);
        fn view<'a>(c: &'a Camera, p: &Point3<f64>) -> TriangulationView<'a> {
            TriangulationView {
                camera: c,
                pixel: c.project(p).unwrap(),
            }
        }
        let one = [view(&cams[0], &p)];
        assert_eq!(
            triangulate(&one, &opts),
            Err(TriangulationError::TooFewViews { views: 1 })
        );
        // Zero baseline: the same camera twice.
        let same = [view(&cams[0], &p), view(&cams[0], &p)];
        assert!(matches!(
            triangulate(&same, &opts),
            Err(TriangulationError::Degenerate | TriangulationError::SmallAngle { .. })
        ));
        // A gross mismatch in one view.
        let mut bad = [view(&cams[0], &p), view(&cams[1], &p), view(&cams[2], &p)];
        bad[2].pixel.x += 40.0;
        assert!(matches!(
            triangulate(&bad, &opts),
            Err(TriangulationError::ReprojectionError { .. })
        ));
        // A far point seen from nearby cameras: too small an angle.
        let far = Point3::new(0.0, 3000.0, 1.0);
        let near: Vec<Camera> = ring_cameras(2, 10.0);
        let views: Vec<_> = near
            .iter()
            .map(|c| TriangulationView {
                camera: c,
                pixel: c.project(&far).unwrap_or(Point2::new(500.0, 400.0)),
            })
            .collect();
        let r = triangulate(&views, &opts);
        assert!(
            matches!(
                r,
                Err(TriangulationError::SmallAngle { .. }) | Err(TriangulationError::BehindCamera { .. })
            ),
            "{r:?}"
        );
        // A point behind both cameras (rays pointing away from it).
        let behind = Point3::new(0.0, -30.0, 1.5);
        let cam_a = Camera::look_at(
            Intrinsics::centred(1000, 800, 900.0),
            Point3::new(-1.0, -10.0, 1.5),
            Point3::new(-1.0, 0.0, 1.5),
            Vector3::z(),
        );
        let cam_b = Camera::look_at(
            Intrinsics::centred(1000, 800, 900.0),
            Point3::new(1.0, -10.0, 1.5),
            Point3::new(1.0, 0.0, 1.5),
            Vector3::z(),
        );
        // Mirror the point through each camera so its pixel is that of `behind`.
        let pix = |c: &Camera| {
            let q = c.cam_from_world.transform_point(&behind);
            c.intrinsics.project(&Point3::new(-q.x, -q.y, -q.z)).unwrap()
        };
        let views = [
            TriangulationView {
                camera: &cam_a,
                pixel: pix(&cam_a),
            },
            TriangulationView {
                camera: &cam_b,
                pixel: pix(&cam_b),
            },
        ];
        assert!(matches!(
            triangulate(&views, &opts),
            Err(TriangulationError::BehindCamera { .. })
        ));
    }

    #[test]
    fn optimal_two_view_correction() {
        use crate::engine::solvers::test_support::random_relative_problem;
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let p = random_relative_problem(&mut rng, 200, 1.0 / 800.0);
        let pose = p.cam2_from_cam1;
        let e = crate::engine::geometry::essential_from_pose(&pose);
        let reproj = |q: &Point3<f64>, a: &Vector3<f64>, b: &Vector3<f64>| {
            let q2 = pose.transform_point(q);
            (q.coords.xy() / q.z - a.xy()).norm_squared() + (q2.coords.xy() / q2.z - b.xy()).norm_squared()
        };
        let (mut opt, mut mid) = (0.0, 0.0);
        for (a, b) in p.x1.iter().zip(&p.x2) {
            let (c1, c2) = correct_correspondence(&e, &a.xy(), &b.xy()).unwrap();
            let h1 = Vector3::new(c1.x, c1.y, 1.0);
            let h2 = Vector3::new(c2.x, c2.y, 1.0);
            assert!((h2.transpose() * e * h1)[0].abs() < 1e-12);
            let q = triangulate_two_view_optimal(&pose, &a.xy(), &b.xy()).unwrap();
            // The corrected rays meet: the point reprojects onto the corrected points.
            assert!(reproj(&q, &h1, &h2) < 1e-18);
            opt += reproj(&q, a, b);
            mid += reproj(&triangulate_midpoint(&pose, a, b).unwrap(), a, b);
        }
        assert!(opt <= mid * (1.0 + 1e-9), "optimal {opt} midpoint {mid}");
        // Exact correspondences need no correction.
        let (c1, _) =
            correct_correspondence(&e, &(p.points_in_cam1[0].coords.xy() / p.points_in_cam1[0].z), &{
                let q = pose.transform_point(&p.points_in_cam1[0]);
                q.coords.xy() / q.z
            })
            .unwrap();
        assert!((c1 - p.points_in_cam1[0].coords.xy() / p.points_in_cam1[0].z).norm() < 1e-12);
    }

    #[test]
    fn midpoint_depths_of_a_relative_pose() {
        let pose = Rigid3::new(
            nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.1, 0.0),
            Vector3::new(-1.0, 0.0, 0.0),
        );
        let p = Point3::new(0.2, -0.1, 4.0);
        let q = pose.transform_point(&p);
        let (d1, d2) = triangulate_midpoint_depths(&pose, &(p.coords / p.z), &(q.coords / q.z)).unwrap();
        assert!((d1 - p.z).abs() < 1e-9 && (d2 - q.z).abs() < 1e-9);
        let m = triangulate_midpoint(&pose, &(p.coords / p.z), &(q.coords / q.z)).unwrap();
        assert!((m - p).norm() < 1e-9);
        // Parallel rays.
        assert!(
            triangulate_midpoint_depths(
                &Rigid3::new(Default::default(), Vector3::x()),
                &Vector3::z(),
                &Vector3::z()
            )
            .is_none()
        );
    }
}
